//! Camera shake: a phone held in the hand moves the whole picture by a few pixels. The tracker
//! measures φ about a pivot fixed in the picture and learns a background per pixel, so it needs
//! the picture held still: this module finds each frame's shift against the first frame and
//! shifts the frame back.
//!
//! # Method
//! - **Patches**: on the first frame, up to [`PATCHES`] disc templates of radius [`HALF`] px on a
//!   ring inside the frame's border (where a pendulum hanging from the top rarely is), the most
//!   textured first (a flat patch cannot be matched).
//! - **Per frame**: each patch is searched (the tracker's own NCC, `ncc::search`) within ±[`STEP`]
//!   px of where the last shift puts it (the window doubling up to ±[`MAX_SHIFT`] when the peak
//!   is on its border); patches matching at NCC ≥ 0.8 give a displacement each, and the shift is
//!   their median in x and in y, **in whole pixels**, once at least three agree within 1 px of
//!   it; an axis moves to a new whole pixel only when the median is more than 0.75 px from the
//!   current one (hysteresis: compression noise about ±0.5 px must not flip a still camera's
//!   shift). Whole pixels keep a still camera's frames untouched (no resampling blur, so
//!   nothing changes for the fixed camera the tracker was built for) and leave at most 0.75 px
//!   of shake (≤ 0.11° on a 400 px pendulum). A bob, a hand or the string crossing a patch
//!   spoils that patch only: the median ignores it. With fewer than three agreeing, the last
//!   shift is kept.
//! - **Shift back**: the stabilised frame is S(x, y) = F(x + sₓ, y + s_y), grey, edges repeated.

use super::Frame;
use super::ncc::{self, Luma, Scratch, Template};

/// Patch radius, px.
pub(crate) const HALF: usize = 12;
/// How many patches at most.
pub(crate) const PATCHES: usize = 10;
/// Search window per frame about the last shift, ± px.
const STEP: usize = 4;
/// The largest shift followed, px.
pub(crate) const MAX_SHIFT: usize = 24;
/// How far (px) the measured shift must move from the current whole pixel before it is followed.
const HYSTERESIS_PX: f64 = 0.75;

/// The shake follower: patches of the first frame and the last shift.
#[derive(Debug)]
pub(crate) struct Stabiliser {
    patches: Vec<(Template, f64, f64)>,
    shift: (i64, i64),
    scratch: Scratch,
}

impl Stabiliser {
    /// Patches from the first frame; `None` when it holds fewer than three textured ones (then the
    /// frames are used as they are).
    pub fn new(first: &Frame) -> Option<Stabiliser> {
        let (w, h) = (first.width, first.height);
        let inset = HALF + MAX_SHIFT + 2;
        if w < 2 * inset + 8 || h < 2 * inset + 8 {
            return None;
        }
        // Candidates on the ring inside the border: the top row and the two sides, every ~h/8.
        let step = (h / 8).max(2 * HALF + 2);
        let mut cands: Vec<(usize, usize)> = (inset..w - inset).step_by(step).map(|x| (x, inset)).collect();
        for y in (inset + step..h - inset).step_by(step) {
            cands.push((inset, y));
            cands.push((w - 1 - inset, y));
        }
        let side = 2 * HALF + 1;
        let mut vals = vec![0.0f32; side * side];
        let mut scored: Vec<(f64, Template, f64, f64)> = cands
            .into_iter()
            .filter_map(|(x, y)| {
                for j in 0..side {
                    first.row(y + j - HALF, x - HALF, x + HALF + 1, &mut vals[j * side..(j + 1) * side]);
                }
                let t = Template::from_values(&vals, HALF)?;
                let texture = t.norm / (t.n as f64).sqrt(); // grey levels RMS over the disc
                (texture >= 3.0).then_some((texture, t, x as f64, y as f64))
            })
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        scored.truncate(PATCHES);
        (scored.len() >= 3).then(|| Stabiliser {
            patches: scored.into_iter().map(|(_, t, x, y)| (t, x, y)).collect(),
            shift: (0, 0),
            scratch: Scratch::default(),
        })
    }

    /// This frame's shift against the first, whole px (rule in the module doc).
    pub fn estimate(&mut self, f: &Frame) -> (i64, i64) {
        let (sx, sy) = (self.shift.0 as f64, self.shift.1 as f64);
        let mut dx = Vec::with_capacity(self.patches.len());
        let mut dy = Vec::with_capacity(self.patches.len());
        for (t, x, y) in &self.patches {
            let mut margin = STEP;
            let mut peak = ncc::search(f, t, x + sx, y + sy, margin, 1, &mut self.scratch);
            while let Some(p) = peak {
                if !p.on_edge || margin >= MAX_SHIFT {
                    break;
                }
                margin = (2 * margin).min(MAX_SHIFT);
                peak = ncc::search(f, t, x + sx, y + sy, margin, 1, &mut self.scratch);
            }
            if let Some(p) = peak.filter(|p| p.ncc >= 0.8 && !p.on_edge) {
                dx.push(p.x_px - x);
                dy.push(p.y_px - y);
            }
        }
        if dx.len() < 3 {
            return self.shift;
        }
        let median = |v: &[f64]| {
            let mut s = v.to_vec();
            s.sort_by(f64::total_cmp);
            s[s.len() / 2]
        };
        let (mx, my) = (median(&dx), median(&dy));
        let agree = dx.iter().zip(&dy).filter(|(a, b)| (*a - mx).abs() <= 1.0 && (*b - my).abs() <= 1.0).count();
        if agree >= 3 && mx.abs() <= MAX_SHIFT as f64 && my.abs() <= MAX_SHIFT as f64 {
            // Hysteresis: an axis moves to a new whole pixel only when the median is more than
            // 0.75 px from the current one. Rounding alone would flip a still camera's shift
            // between 0 and ±1 px whenever compression noise puts the median near ±0.5 px.
            let follow = |cur: i64, m: f64| if (m - cur as f64).abs() > HYSTERESIS_PX { m.round() as i64 } else { cur };
            self.shift = (follow(self.shift.0, mx), follow(self.shift.1, my));
        }
        self.shift
    }
}

/// `f` shifted back by `shift` into `out` (grey, `f`'s size): out(x, y) = f(x + sₓ, y + s_y),
/// the nearest edge pixel where that falls outside.
pub(crate) fn shift_back(f: &Frame, shift: (i64, i64), out: &mut Vec<u8>) {
    let (w, h) = (f.width, f.height);
    out.resize(w * h, 0);
    let mut row = vec![0.0f32; w];
    for y in 0..h {
        let sy = (y as i64 + shift.1).clamp(0, h as i64 - 1) as usize;
        f.row(sy, 0, w, &mut row);
        for x in 0..w {
            let sx = (x as i64 + shift.0).clamp(0, w as i64 - 1) as usize;
            out[y * w + x] = row[sx].round().clamp(0.0, 255.0) as u8;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A textured picture, and the same moved by (3, −2) px: the shift is found, and shifting
    /// back gives the first picture again (away from the edges).
    #[test]
    fn finds_and_undoes_a_whole_pixel_shift() {
        let (w, h) = (240usize, 160usize);
        let tex = |x: i64, y: i64| (((x * 37 + y * 11) % 23) * 5 + ((x / 7 + y / 5) % 3) * 40) as u8;
        let a: Vec<u8> = (0..h as i64).flat_map(|y| (0..w as i64).map(move |x| tex(x, y))).collect();
        let b: Vec<u8> = (0..h as i64).flat_map(|y| (0..w as i64).map(move |x| tex(x - 3, y + 2))).collect();
        let fa = Frame::new(w, h, 1, &a).unwrap();
        let fb = Frame::new(w, h, 1, &b).unwrap();
        let mut s = Stabiliser::new(&fa).expect("textured patches");
        assert_eq!(s.estimate(&fa), (0, 0));
        assert_eq!(s.estimate(&fb), (3, -2));
        let mut out = Vec::new();
        shift_back(&fb, (3, -2), &mut out);
        for y in 10..h - 10 {
            for x in 10..w - 10 {
                assert_eq!(out[y * w + x], a[y * w + x], "({x}, {y})");
            }
        }
    }

    #[test]
    fn a_flat_picture_has_no_patches() {
        let v = vec![128u8; 200 * 150];
        assert!(Stabiliser::new(&Frame::new(200, 150, 1, &v).unwrap()).is_none());
    }
}
