//! A background model for the fixed camera, and the bob's position refined as the centroid of its
//! coverage.
//!
//! Why: motion blur smears the bob along its path (at 60 fps and a 1/60 s shutter, by about its
//! radius), which flattens the NCC peak along the motion; the background seen through the
//! smear's semi-transparent ends then pulls the peak by up to ~1.5 px, differently at each
//! place of a textured background. Knowing the background B removes that pull: a pixel that
//! the bob (grey β) covers for a fraction c of the exposure reads I = g·((1 − c)·B + c·β), g
//! the frame's gain (flicker, auto-exposure), so
//!
//! ```text
//! c = (I/g − B) / (β − B),       centre = Σ c·x / Σ c   over a disc about the NCC match,
//! ```
//!
//! the mean of the bob's positions over the exposure, whatever the blur and the texture. The
//! string adds coverage along the radius only, so it moves the centre along the radius, never in
//! φ.
//!
//! B is learned from the frames themselves: each pixel keeps its latest value (divided by the
//! frame's gain) from a frame in which the bob was more than [`Background::exclusion_px`] away.
//! That distance also keeps the string out of the pixels near the bob (the string is radial,
//! so where it passes within that distance of a later bob it was within that distance of its own
//! bob). Pixels never seen without the bob (where it hung at the start) are unknown, and there
//! the NCC position stands.

use super::Frame;
use super::ncc::Luma;

/// A pixel differing from the background, against the bob's sign, by more than this many grey
/// levels cannot be a mix of bob and background: more than 2 % such pixels reject the frame.
const IMPOSSIBLE_GREY: f64 = 25.0;

/// What the coverage centroid found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Refine {
    /// The background about the bob has not been seen yet (or lies outside the kept part).
    Unknown,
    /// The coverage does not look like the bob (occluded, or the background too like the bob).
    Rejected,
    /// The centroid, and the coverage Σ c it summed (px²: the bob's area, its smear's included).
    Found { x_px: f64, y_px: f64, coverage_px2: f64 },
}

/// The background model; see the module docs.
#[derive(Debug)]
pub(crate) struct Background {
    w: usize,
    h: usize,
    b: Vec<f32>,
    ok: Vec<bool>,
    row: Vec<f32>,
    /// The bob's radius, px (the edge found about the click).
    pub r_edge: f64,
    /// The bob's grey, first frame's gain.
    pub beta: f64,
    /// Pixels nearer the bob than this are not learned, px.
    pub exclusion_px: f64,
}

impl Background {
    /// Learn the first frame except about the bob; β from the bob's inner disc.
    pub fn new(first: &Frame, bob: (f64, f64), r_edge: f64) -> Background {
        let (w, h) = (first.width, first.height);
        let mut bg = Background { w, h, b: vec![0.0; w * h], ok: vec![false; w * h], row: vec![0.0; w], r_edge, beta: 0.0, exclusion_px: 2.0 * r_edge + 30.0 };
        let (mut s, mut n) = (0.0, 0usize);
        let (e2, i2) = (bg.exclusion_px * bg.exclusion_px, 0.49 * r_edge * r_edge);
        for y in 0..h {
            first.row(y, 0, w, &mut bg.row);
            let dy = y as f64 - bob.1;
            for x in 0..w {
                let dx = x as f64 - bob.0;
                let d2 = dx * dx + dy * dy;
                if d2 > e2 {
                    bg.b[y * w + x] = bg.row[x];
                    bg.ok[y * w + x] = true;
                } else if d2 <= i2 {
                    s += bg.row[x] as f64;
                    n += 1;
                }
            }
        }
        bg.beta = if n > 0 { s / n as f64 } else { f64::NAN };
        bg
    }

    /// Clipped pixel range of the square ±`reach` about `c`.
    fn square(&self, c: (f64, f64), reach: f64) -> (usize, usize, usize, usize) {
        let clip = |v: f64, n: usize| v.clamp(0.0, n as f64) as usize;
        (clip(c.0 - reach, self.w), clip(c.1 - reach, self.h), clip(c.0 + reach + 1.0, self.w), clip(c.1 + reach + 1.0, self.h))
    }

    /// The frame's gain relative to the background, from the known pixels of the square ±`reach`
    /// about the bob, farther than `exclude_px` from it: Σ I / Σ B.
    pub fn gain<L: Luma>(&mut self, f: &L, bob: (f64, f64), reach: f64, exclude_px: f64) -> Option<f64> {
        let (x0, y0, x1, y1) = self.square(bob, reach);
        if !f.covers(x0, y0, x1, y1) {
            return None;
        }
        let (mut si, mut sb) = (0.0f64, 0.0f64);
        for y in y0..y1 {
            f.row(y, x0, x1, &mut self.row[..x1 - x0]);
            for x in x0..x1 {
                if self.ok[y * self.w + x] && (x as f64 - bob.0).hypot(y as f64 - bob.1) > exclude_px {
                    si += self.row[x - x0] as f64;
                    sb += self.b[y * self.w + x] as f64;
                }
            }
        }
        (sb > 0.0 && si > 0.0).then(|| si / sb)
    }

    /// Learn the square ±`reach` about the bob, outside the exclusion disc: B = I / gain.
    pub fn learn(&mut self, f: &Frame, bob: (f64, f64), reach: f64, gain: f64) {
        let (x0, y0, x1, y1) = self.square(bob, reach);
        let e2 = self.exclusion_px * self.exclusion_px;
        for y in y0..y1 {
            f.row(y, x0, x1, &mut self.row[..x1 - x0]);
            let dy = y as f64 - bob.1;
            for x in x0..x1 {
                let dx = x as f64 - bob.0;
                if dx * dx + dy * dy > e2 {
                    self.b[y * self.w + x] = (self.row[x - x0] as f64 / gain) as f32;
                    self.ok[y * self.w + x] = true;
                }
            }
        }
    }

    /// The coverage centroid over the stadium of radius `rho` px about the segment (x, y) ±
    /// `half_smear` px (the bob's smear over one exposure, at most half the displacement per
    /// frame each way), iterated three times about the newest estimate. The stadium is symmetric
    /// about its centre, so its edge biases nothing, and it holds little of the string (which
    /// would pull the centre toward the pivot). `None` where the background is unknown, too
    /// like the bob, or the coverage does not look like one bob (then the NCC position stands).
    pub fn refine<L: Luma>(&mut self, f: &L, x: f64, y: f64, half_smear: (f64, f64), rho: f64, gain: f64) -> Refine {
        let (mut cx, mut cy) = (x, y);
        let area = std::f64::consts::PI * self.r_edge * self.r_edge;
        let (hx, hy) = half_smear;
        let l2 = hx * hx + hy * hy;
        let reach = rho + hx.abs().max(hy.abs());
        let rho2 = rho * rho;
        let mut coverage = 0.0;
        for _ in 0..3 {
            // The whole stadium must be in the frame (a clipped one would bias the centroid).
            if !(cx - reach >= 0.0 && cy - reach >= 0.0 && cx + reach + 1.0 <= self.w as f64 && cy + reach + 1.0 <= self.h as f64) {
                return Refine::Unknown;
            }
            let (x0, y0, x1, y1) = self.square((cx, cy), reach);
            if !f.covers(x0, y0, x1, y1) {
                return Refine::Unknown;
            }
            let (mut sc, mut scx, mut scy, mut n, mut skipped, mut impossible) = (0.0f64, 0.0f64, 0.0f64, 0usize, 0usize, 0usize);
            for py in y0..y1 {
                f.row(py, x0, x1, &mut self.row[..x1 - x0]);
                let dy = py as f64 - cy;
                for px in x0..x1 {
                    let dx = px as f64 - cx;
                    // Squared distance to the segment −half_smear..half_smear.
                    let t = if l2 > 0.0 { ((dx * hx + dy * hy) / l2).clamp(-1.0, 1.0) } else { 0.0 };
                    let (ex, ey) = (dx - t * hx, dy - t * hy);
                    if ex * ex + ey * ey > rho2 {
                        continue;
                    }
                    let k = py * self.w + px;
                    if !self.ok[k] {
                        return Refine::Unknown;
                    }
                    n += 1;
                    let b = self.b[k] as f64;
                    let contrast = self.beta - b;
                    if contrast.abs() < 20.0 {
                        skipped += 1;
                        continue;
                    }
                    let diff = self.row[px - x0] as f64 / gain - b;
                    // Darker than the background where the bob is brighter, or the reverse, by
                    // more than noise: no mix of bob and background reads so (a hand, a shadow).
                    if diff * contrast.signum() < -IMPOSSIBLE_GREY {
                        impossible += 1;
                    }
                    let c = diff / contrast;
                    sc += c;
                    scx += c * dx;
                    scy += c * dy;
                }
            }
            if n == 0 || skipped * 10 > n || impossible * 50 > n || !(sc > 0.5 * area && sc < 2.0 * area) {
                return Refine::Rejected;
            }
            (cx, cy) = (cx + scx / sc, cy + scy / sc);
            coverage = sc;
        }
        if (cx - x).hypot(cy - y) <= 0.5 * self.r_edge + l2.sqrt() { Refine::Found { x_px: cx, y_px: cy, coverage_px2: coverage } } else { Refine::Rejected }
    }
}
