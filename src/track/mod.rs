//! Video tracking of a pendulum's bob (issue 15): from frames and their times to φ(t).
//!
//! The input is a stream of pixel buffers ([`Frame`]: grey, grey + alpha, RGB or RGBA, 8 bits)
//! with each frame's time in seconds — a measurement, passed in, never derived from an index. The
//! output ([`Track`]) is the bob's position per frame, an honest quality per frame, the pivot
//! (given, or the centre of the circle fitted to the clean part of the track with the importer's
//! own [`fit_circle`]) and φ about it.
//!
//! # Method
//! 1. **Template** from the first frame: a disc of radius h centred on the clicked bob, h from
//!    the bob's size (the radius r where the ring-averaged brightness about the click changes
//!    fastest, plus max(3, r/6) px of what is around it) unless
//!    [`TrackOptions::template_half_px`] sets it. A disc, not a square: the square's corners
//!    would hold background the bob leaves behind. A bob of 80 px radius or more is tracked on
//!    frames scaled down by 2 ([`LARGE_BOB_PX`]; after the shake is undone at full size), every
//!    position converted back at the API's edge: the NCC's cost goes as the template's area
//!    times the window's.
//! 2. **Prediction** from the pendulum's own motion: the quadratic (constant acceleration) through
//!    the last three good positions, extrapolated to the frame's time (linear with two, constant
//!    with one). Frame times need not be uniform.
//! 3. **Search**: normalised cross-correlation (formula in `ncc.rs`) of the template over a
//!    window ±[`TrackOptions::search_margin_px`] about the prediction; when the best score lies on
//!    the window's border, the window doubles (up to [`TrackOptions::max_margin_px`]) and the
//!    search is repeated. The peak is refined to sub-pixel by the least-squares quadratic through
//!    the 5 × 5 scores about it ([`TrackOptions::subpixel_half`]; the parabola through the peak
//!    and its two neighbours, in x and in y, where that fit has no maximum).
//! 4. **Coverage centroid** ([`TrackOptions::background`], on by default; `background.rs`): the
//!    fixed camera's background B is learned from the frames (each pixel from frames in which
//!    the bob is far from it), and the position becomes the centroid of the bob's coverage
//!    c = (I/g − B)/(β − B) (g the frame's gain, β the bob's grey) over the stadium that holds
//!    its motion blur. NCC alone is pulled by up to ~1.5 px by a textured background seen
//!    through a blurred bob (0.07° RMS at 720p, 0.2–0.4° at the worst frames); the centroid is
//!    not (0.01–0.04° RMS). Frames where B is not yet known (about the starting position) are
//!    kept as small crops and refined in [`Tracker::finish`].
//! 5. **Quality** in 0..1: q_match = clamp((NCC − NCC_lost) / (NCC_good − NCC_lost), 0, 1) ·
//!    clamp(sharpness / (0.05 · s_T), 0, 1), sharpness being the peak's NCC minus the mean of its
//!    four neighbours' and s_T the same for the template against itself (~0.2 for a small bob,
//!    falling as 1/radius for a large one). With the centroid, q = q_cov · (½ + ½ q_match), q_cov saying how far the
//!    coverage Σc is from the recent frames' median (a hand over the bob lowers it); a coverage
//!    that cannot be the bob's (pixels a mix of bob and background cannot give) halves q. NCC
//!    below [`TrackOptions::lost_ncc`] marks the frame **lost**: quality 0, position NaN, no
//!    guess. After lost frames the window widens about the extrapolated motion, then (after
//!    three) waits at its widest about the last position seen, where a swinging bob returns; it
//!    is taken again only at NCC ≥ [`TrackOptions::reacquire_ncc`] and, where the background is
//!    known, a coverage that is the bob's.
//! 6. **Template update without drift**: the template used is ½ (first-frame template) + ½
//!    (running template); the running one blends in the patch at the sub-pixel match, with
//!    weight [`TrackOptions::blend`], only on frames of quality ≥ 0.8. At least half the weight
//!    always stays on the first frame, so errors cannot accumulate without bound.
//! 7. **Pivot and φ**: the given pivot, or the centre of the circle fitted to the points of
//!    quality ≥ [`TrackOptions::clean_quality`]; φ = atan2(x − p_x, y − p_y) in image
//!    coordinates (origin top left, y down), degrees from the hanging vertical, positive toward
//!    the image's right.
//!
//! Memory: one frame-sized background (4 bytes + 1 per pixel) and up to 600 small crops; the
//! frames themselves are streamed ([`Tracker::push`] borrows each one).
//!
//! Every failure on input (a click outside the frame, frames of different sizes, times not
//! increasing, too few clean points for the pivot) is an `Err` with a message; nothing panics.
//! The module knows nothing of the browser: the bindings or the CLI hand it pixel buffers.

pub mod agree;
mod background;
pub mod clock;
mod ncc;
pub mod render;
mod stabilise;

use background::{Background, Refine};
use ncc::{Crop, Luma, Scratch, Template};
use stabilise::Stabiliser;

use crate::data::{CircleFit, fit_circle};

/// One video frame: 8-bit pixels, row-major, `channels` bytes per pixel, no row padding.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    /// Width, px.
    pub width: usize,
    /// Height, px.
    pub height: usize,
    /// Bytes per pixel: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA (alpha is ignored).
    pub channels: usize,
    /// width × height × channels bytes.
    pub data: &'a [u8],
}

impl<'a> Frame<'a> {
    /// A checked frame: `Err` when the sizes and the buffer disagree.
    pub fn new(width: usize, height: usize, channels: usize, data: &'a [u8]) -> Result<Frame<'a>, String> {
        if !(1..=4).contains(&channels) {
            return Err(format!("a frame has 1 to 4 channels (grey, grey + alpha, RGB, RGBA), not {channels}"));
        }
        if width == 0 || height == 0 {
            return Err(format!("a frame of {width} × {height} px is empty"));
        }
        let need = width.checked_mul(height).and_then(|n| n.checked_mul(channels));
        if need != Some(data.len()) {
            return Err(format!(
                "a {width} × {height} px frame with {channels} channel(s) needs {} bytes, the buffer has {}",
                width * height * channels,
                data.len()
            ));
        }
        Ok(Frame { width, height, channels, data })
    }

    /// The same checks for a frame built field by field.
    fn check(&self) -> Result<(), String> {
        Frame::new(self.width, self.height, self.channels, self.data).map(|_| ())
    }
}

impl Luma for Frame<'_> {
    fn width(&self) -> usize {
        self.width
    }
    fn height(&self) -> usize {
        self.height
    }
    /// Rec. 601 luma for colour frames: Y = 0.299 R + 0.587 G + 0.114 B.
    fn row(&self, y: usize, x0: usize, x1: usize, out: &mut [f32]) {
        let c = self.channels;
        let row = &self.data[(y * self.width + x0) * c..(y * self.width + x1) * c];
        match c {
            1 => {
                for (o, &v) in out.iter_mut().zip(row) {
                    *o = v as f32;
                }
            }
            2 => {
                for (o, p) in out.iter_mut().zip(row.chunks_exact(2)) {
                    *o = p[0] as f32;
                }
            }
            _ => {
                for (o, p) in out.iter_mut().zip(row.chunks_exact(c)) {
                    *o = 0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32;
                }
            }
        }
    }
}

/// Luminance at (x, y), bilinear between pixel centres; `x`, `y` inside the frame.
fn bilinear(f: &Frame, x: f64, y: f64) -> f32 {
    let (x0, y0) = (x.floor().clamp(0.0, (f.width - 1) as f64) as usize, y.floor().clamp(0.0, (f.height - 1) as f64) as usize);
    let (x1, y1) = ((x0 + 1).min(f.width - 1), (y0 + 1).min(f.height - 1));
    let (fx, fy) = ((x - x0 as f64).clamp(0.0, 1.0) as f32, (y - y0 as f64).clamp(0.0, 1.0) as f32);
    let mut r = [0.0f32; 2];
    let mut px = |x: usize, y: usize| {
        f.row(y, x, x + 1, &mut r[..1]);
        r[0]
    };
    let (a, b, c, d) = (px(x0, y0), px(x1, y0), px(x0, y1), px(x1, y1));
    (a * (1.0 - fx) + b * fx) * (1.0 - fy) + (c * (1.0 - fx) + d * fx) * fy
}

/// A tracked point of quality below this is doubtful; defined with the importer, which skips
/// such rows, since this module is not compiled into the page's main wasm.
pub use crate::data::TRACK_DOUBTFUL_BELOW as DOUBTFUL_BELOW;

/// Tuning of the tracker; the defaults suit bobs of 3–150 px radius (tested 5–150: the bob's
/// edge is looked for out to a fifth of the frame's smaller side) at 30–240 fps.
#[derive(Clone, Debug)]
pub struct TrackOptions {
    /// Radius of the disc template, px (None: from the bob's size in the first frame).
    pub template_half_px: Option<usize>,
    /// Search window about the predicted position, ± px.
    pub search_margin_px: usize,
    /// Largest search window (re-acquisition after lost frames, peaks on the border), ± px.
    pub max_margin_px: usize,
    /// NCC below this marks a frame lost.
    pub lost_ncc: f64,
    /// NCC needed to take the bob again after lost frames (stricter: no false lock on the
    /// background with a wide window).
    pub reacquire_ncc: f64,
    /// NCC of full quality.
    pub good_ncc: f64,
    /// Weight of the newest patch in the running template, per frame of quality ≥ 0.8.
    pub blend: f64,
    /// Points of at least this quality are the clean track the pivot is fitted to.
    pub clean_quality: f64,
    /// Sub-pixel peak from the quadratic fitted to the (2k + 1)² scores about the peak (k ≥ 1;
    /// 0: the 1-D parabolas through the peak and its neighbours only). A wider fit resists the
    /// flat-topped peak of a motion-blurred bob.
    pub subpixel_half: usize,
    /// Learn the fixed camera's background and take the bob's position as the centroid of its
    /// coverage about the NCC match (see `background.rs`): immune to the pull of a textured
    /// background on a motion-blurred bob. Off: NCC positions only.
    pub background: bool,
    /// Follow camera shake (`stabilise.rs`): each frame's whole-pixel shift against the first,
    /// found from textured patches near the border, is undone before tracking. A still camera's
    /// frames are left as they are.
    pub stabilise: bool,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            template_half_px: None,
            search_margin_px: 12,
            max_margin_px: 160,
            lost_ncc: 0.6,
            reacquire_ncc: 0.75,
            good_ncc: 0.9,
            blend: 0.05,
            clean_quality: DOUBTFUL_BELOW,
            subpixel_half: 2,
            background: true,
            stabilise: true,
        }
    }
}

/// The bob in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackPoint {
    /// Frame time, s (as given).
    pub t_s: f64,
    /// Bob centre, px from the left edge (NaN when lost).
    pub x_px: f64,
    /// Bob centre, px from the top edge, y down (NaN when lost).
    pub y_px: f64,
    /// Quality 0..1 (0: lost).
    pub quality: f64,
    /// NCC of the best match, −1..1 (the first frame: 1).
    pub ncc: f64,
}

impl TrackPoint {
    /// The frame was lost (no position).
    pub fn lost(&self) -> bool {
        self.quality == 0.0
    }
    /// The frame was kept but its quality is below [`DOUBTFUL_BELOW`].
    pub fn doubtful(&self) -> bool {
        !self.lost() && self.quality < DOUBTFUL_BELOW
    }
}

/// A finished track: points, pivot, φ.
#[derive(Clone, Debug)]
pub struct Track {
    /// One point per frame, in frame order.
    pub points: Vec<TrackPoint>,
    /// φ per frame, degrees from the hanging vertical about the pivot, positive toward the
    /// image's right (NaN when lost).
    pub phi_deg: Vec<f64>,
    /// Pivot, px (origin top left, y down).
    pub pivot_px: (f64, f64),
    /// The pivot was fitted (not given).
    pub pivot_fitted: bool,
    /// Pivot-to-bob distance, px (the fitted radius, or the median distance about a given pivot).
    pub radius_px: f64,
    /// The circle fit when the pivot was fitted.
    pub circle: Option<CircleFit>,
    /// The template disc's diameter (2·radius + 1), px.
    pub template_px: usize,
    /// Per frame, the camera's shift against the first frame that was undone, whole px (all
    /// (0, 0) for a still camera or with [`TrackOptions::stabilise`] off).
    pub camera_shift_px: Vec<(i64, i64)>,
}

impl Track {
    /// The frame clock of this track ([`clock::FrameClock`]): its points' times, and as doubled
    /// the frames whose picture repeated the previous one (`repeated[i]`, from
    /// [`clock::repeats`]) while the bob moved.
    pub fn frame_clock(&self, repeated: &[bool]) -> Result<clock::FrameClock, String> {
        let times: Vec<f64> = self.points.iter().map(|p| p.t_s).collect();
        let xs: Vec<f64> = self.points.iter().map(|p| p.x_px).collect();
        let ys: Vec<f64> = self.points.iter().map(|p| p.y_px).collect();
        clock::FrameClock::from_times(&times, &clock::doubled(repeated, &xs, &ys))
    }

    /// The largest camera shift undone, px.
    pub fn max_camera_shift_px(&self) -> f64 {
        self.camera_shift_px.iter().map(|&(x, y)| (x as f64).hypot(y as f64)).fold(0.0, f64::max)
    }

    /// Number of lost frames.
    pub fn lost_frames(&self) -> usize {
        self.points.iter().filter(|p| p.lost()).count()
    }

    /// Number of frames kept but doubtful (quality below [`DOUBTFUL_BELOW`]).
    pub fn doubtful_frames(&self) -> usize {
        self.points.iter().filter(|p| p.doubtful()).count()
    }

    /// CSV with header `t_s,x_px,y_px,phi_deg,quality`, one row per frame; NaN where lost.
    pub fn to_csv(&self) -> String {
        let mut s = String::with_capacity(48 * (self.points.len() + 1));
        s.push_str("t_s,x_px,y_px,phi_deg,quality\n");
        for (p, phi) in self.points.iter().zip(&self.phi_deg) {
            s.push_str(&format!("{:.6},{:.3},{:.3},{:.4},{:.3}\n", p.t_s, p.x_px, p.y_px, phi, p.quality));
        }
        s
    }
}

/// The streaming tracker: built on the first frame, fed one frame at a time, then finished.
#[derive(Debug)]
pub struct Tracker {
    opts: TrackOptions,
    /// The frames' size as given, px.
    full_w: usize,
    full_h: usize,
    /// Frames are tracked at 1/scale of their size (a large bob: [`LARGE_BOB_PX`]); every
    /// position inside is in those pixels, and converted at the API's edge.
    scale: usize,
    /// The downscaled frame, reused.
    down_buf: Vec<u8>,
    /// The size tracked at, px.
    width: usize,
    height: usize,
    half: usize,
    first: Vec<f32>,
    running: Vec<f32>,
    used: Template,
    points: Vec<TrackPoint>,
    lost_run: usize,
    scratch: Scratch,
    patch: Vec<f32>,
    bg: Option<Background>,
    /// Per point: (refined by the coverage centroid, NCC position before refinement).
    refined: Vec<(bool, f64, f64)>,
    /// Frames found but not refined (the background about the bob not yet seen): the point's
    /// index, the part of the frame about it and the half smear, refined again in `finish`.
    pending: Vec<(usize, Crop, (f64, f64))>,
    /// Coverage Σ c of the refined frames, px² (the newest last).
    coverages: Vec<f64>,
    /// The camera-shake follower (None: off, or nothing textured to follow).
    stab: Option<Stabiliser>,
    /// The stabilised frame's buffer, reused.
    stab_buf: Vec<u8>,
    /// Per frame, the shift undone.
    shifts: Vec<(i64, i64)>,
}

/// Take the coverage centroid's outcome into a point: its position when found, and its quality
/// q = q_cov · (½ + ½ q_match), q_cov = clamp(1 − |Σc / Σc_ref − 1| / 0.25, 0, 1) with Σc_ref the
/// median coverage of the last 31 refined frames (a hand over the bob lowers the coverage, a
/// reflection or a second object raises it); when the coverage is not the bob's, q = ½ q_match.
fn apply_refine(p: &mut TrackPoint, refined: &mut bool, outcome: Refine, coverages: &mut Vec<f64>) {
    match outcome {
        Refine::Unknown => {}
        Refine::Rejected => p.quality = (0.5 * p.quality).max(1e-3),
        Refine::Found { x_px, y_px, coverage_px2 } => {
            coverages.push(coverage_px2);
            let mut last: Vec<f64> = coverages[coverages.len().saturating_sub(31)..].to_vec();
            last.sort_by(f64::total_cmp);
            let reference = last[last.len() / 2];
            let q_cov = (1.0 - (coverage_px2 / reference - 1.0).abs() / 0.25).clamp(0.0, 1.0);
            p.quality = (q_cov * (0.5 + 0.5 * p.quality)).max(1e-3);
            (p.x_px, p.y_px) = (x_px, y_px);
            *refined = true;
        }
    }
}

/// A match's peak is fully sharp when its drop (peak NCC minus its four neighbours' mean) is at
/// least this fraction of the template's own ([`ncc::Template::self_drop`]). Matches of a clean
/// bob have 0.14–0.28 of it, bobs 6 to 150 px in radius alike; the old fixed 0.01 (this fraction
/// of an 18 px bob's 0.21) marked every frame of a bob over ~60 px doubtful, its NCC peak being
/// as wide as the bob's edge is a small part of it.
const SHARP_FRACTION: f64 = 0.05;

/// Frames kept for refinement in [`Tracker::finish`], at most (a few seconds' worth: the
/// background about the bob is seen once the bob has left its starting place).
const MAX_PENDING: usize = 600;

/// Reach of a kept part beyond the bob's edge and smear, px (the centroid's iterations and the
/// gain's ring).
const PENDING_MARGIN_PX: f64 = 20.0;

/// Radius, px, where the ring-averaged brightness about (x, y) changes fastest (the bob's edge),
/// looked for up to `max_r` px.
fn edge_radius(f: &Frame, x: f64, y: f64, max_r: usize) -> Option<usize> {
    let mut sum = vec![0.0f64; max_r + 2];
    let mut cnt = vec![0usize; max_r + 2];
    let mut px = [0.0f32; 1];
    let (cx, cy) = (x.round() as i64, y.round() as i64);
    let r = max_r as i64 + 1;
    for j in (cy - r).max(0)..=(cy + r).min(f.height as i64 - 1) {
        for i in (cx - r).max(0)..=(cx + r).min(f.width as i64 - 1) {
            let d = ((i - cx) as f64).hypot((j - cy) as f64).round() as usize;
            if d <= max_r + 1 {
                f.row(j as usize, i as usize, i as usize + 1, &mut px);
                sum[d] += px[0] as f64;
                cnt[d] += 1;
            }
        }
    }
    let mean: Vec<f64> = sum.iter().zip(&cnt).map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN }).collect();
    let g = |r: usize| (mean[r + 1] - mean[r - 1]).abs();
    // No edge of at least 2 grey levels: no size to read.
    (2..=max_r).filter(|&r| mean[r - 1].is_finite() && mean[r + 1].is_finite()).max_by(|&a, &b| g(a).total_cmp(&g(b))).filter(|&r| g(r) >= 2.0)
}

/// A bob whose radius is at least twice this is tracked on frames scaled down by 2 (at most
/// [`MAX_SCALE`]): a bob 300 px across at 1080p, 75 px in radius as tracked, costs 53 frames/s
/// at full size (docs/track.md, "Bob size").
pub const LARGE_BOB_PX: usize = 40;

/// The largest scale-down. At 3 the 300 px bob's φ was off by 0.05° on average and 0.086° RMS
/// about the true pivot (0.048° at 2, 0.044° at full size), so 2 it is.
pub const MAX_SCALE: usize = 2;

/// A position in the frames as given from one in frames scaled down by `s` (pixel k of the
/// scaled frame averages pixels s·k … s·k + s − 1: its centre is s·k + (s − 1)/2).
fn to_outer(v: f64, s: usize) -> f64 {
    v * s as f64 + 0.5 * (s as f64 - 1.0)
}

/// The inverse of [`to_outer`], for a position pair.
fn to_inner((x, y): (f64, f64), s: usize) -> (f64, f64) {
    let o = 0.5 * (s as f64 - 1.0);
    ((x - o) / s as f64, (y - o) / s as f64)
}

fn point_to_outer(p: TrackPoint, s: usize) -> TrackPoint {
    if s == 1 {
        return p;
    }
    TrackPoint { x_px: to_outer(p.x_px, s), y_px: to_outer(p.y_px, s), ..p }
}

fn circle_to_outer(c: CircleFit, s: usize) -> CircleFit {
    if s == 1 {
        return c;
    }
    let k = s as f64;
    CircleFit { centre: (to_outer(c.centre.0, s), to_outer(c.centre.1, s)), radius: c.radius * k, rms: c.rms * k, centre_se: c.centre_se * k, ..c }
}

/// The frame scaled down by `s` (the mean luma of each s × s block; a partial last row or
/// column dropped), grey, into `buf`. Hand-written: one box filter, no image crate in the core.
fn downscale<'b>(f: &Frame, s: usize, buf: &'b mut Vec<u8>) -> Frame<'b> {
    let (w, h) = (f.width / s, f.height / s);
    buf.resize(w * h, 0);
    let mut row = vec![0.0f32; w * s];
    let mut acc = vec![0.0f32; w];
    let inv = 1.0 / (s * s) as f32;
    for j in 0..h {
        acc.iter_mut().for_each(|a| *a = 0.0);
        for r in 0..s {
            f.row(j * s + r, 0, w * s, &mut row);
            for (a, block) in acc.iter_mut().zip(row.chunks_exact(s)) {
                *a += block.iter().sum::<f32>();
            }
        }
        for (o, a) in buf[j * w..(j + 1) * w].iter_mut().zip(&acc) {
            *o = (a * inv).round().clamp(0.0, 255.0) as u8;
        }
    }
    Frame { width: w, height: h, channels: 1, data: buf }
}

/// Lagrange extrapolation of the last (up to three) good points to time `t`.
fn predict(good: &[(f64, f64, f64)], t: f64) -> (f64, f64) {
    match good {
        [] => (f64::NAN, f64::NAN),
        [p] => (p.1, p.2),
        [a, b] => {
            let w = (t - a.0) / (b.0 - a.0);
            (a.1 + w * (b.1 - a.1), a.2 + w * (b.2 - a.2))
        }
        _ => {
            let [a, b, c] = [good[good.len() - 3], good[good.len() - 2], good[good.len() - 1]];
            let la = (t - b.0) * (t - c.0) / ((a.0 - b.0) * (a.0 - c.0));
            let lb = (t - a.0) * (t - c.0) / ((b.0 - a.0) * (b.0 - c.0));
            let lc = (t - a.0) * (t - b.0) / ((c.0 - a.0) * (c.0 - b.0));
            (la * a.1 + lb * b.1 + lc * c.1, la * a.2 + lb * b.2 + lc * c.2)
        }
    }
}

impl Tracker {
    /// Start on the first frame at time `t_s`, the bob clicked at `bob_px` (px, origin top
    /// left). `Err` when the click is outside the frame, too near its edge for the template, or
    /// on a flat patch.
    pub fn new(first: &Frame, t_s: f64, bob_px: (f64, f64), opts: &TrackOptions) -> Result<Tracker, String> {
        first.check().map_err(|e| format!("the first frame: {e}"))?;
        let (w, h) = (first.width, first.height);
        let (bx, by) = bob_px;
        if !t_s.is_finite() {
            return Err(format!("the first frame's time is {t_s}, not a finite number of seconds"));
        }
        if !(bx >= 0.0 && by >= 0.0 && bx <= (w - 1) as f64 && by <= (h - 1) as f64) {
            return Err(format!("the bob position ({bx}, {by}) px is outside the {w} × {h} px frame (x 0..{}, y 0..{}, origin top left)", w - 1, h - 1));
        }
        if opts.search_margin_px == 0 || opts.max_margin_px < opts.search_margin_px {
            return Err(format!("search margins {} px and max {} px: need 0 < margin ≤ max", opts.search_margin_px, opts.max_margin_px));
        }
        // The bob's edge is looked for out to a fifth of the frame's smaller side (a phone held
        // close to a large bob: 200 px across at 1080p), at least 64 px.
        let max_r = (w.min(h) / 5).max(64);
        let r_full = edge_radius(first, bx, by, max_r).unwrap_or(10);
        // A large bob is tracked on frames scaled down to keep it ~LARGE_BOB_PX in radius: the
        // NCC's cost goes as the template's area times the window's, 1/scale⁴.
        let scale = if opts.template_half_px.is_none() { (r_full / LARGE_BOB_PX).clamp(1, MAX_SCALE) } else { 1 };
        let full = first;
        let mut down_buf = Vec::new();
        let down;
        let first: &Frame = if scale > 1 {
            down = downscale(full, scale, &mut down_buf);
            &down
        } else {
            full
        };
        let (w, h) = (first.width, first.height);
        let (bx, by) = to_inner(bob_px, scale);
        let r_edge = r_full / scale;
        let max_r = max_r / scale;
        let half = match opts.template_half_px {
            Some(h) if h >= 2 => h,
            Some(h) => return Err(format!("a template radius of {h} px is too small (at least 2)")),
            None => (r_edge + (r_edge / 6).max(3)).clamp(5, max_r + max_r / 6),
        };
        let (ix, iy) = (bx.round() as usize, by.round() as usize);
        if ix < half || iy < half || ix + half >= w || iy + half >= h {
            let (fx, fy) = bob_px;
            return Err(format!(
                "the bob at ({fx}, {fy}) px is too near the edge of the {} × {} px frame for the template disc {s} px across (keep it {k} px inside, or set a smaller template)",
                full.width,
                full.height,
                s = (2 * half + 1) * scale,
                k = half * scale
            ));
        }
        let side = 2 * half + 1;
        let mut vals = vec![0.0f32; side * side];
        for j in 0..side {
            first.row(iy + j - half, ix - half, ix + half + 1, &mut vals[j * side..(j + 1) * side]);
        }
        let used = Template::from_values(&vals, half)
            .ok_or_else(|| format!("the first frame is flat about the bob at ({}, {}) px: nothing to track (click the bob itself)", bob_px.0, bob_px.1))?;
        let p = TrackPoint { t_s, x_px: ix as f64, y_px: iy as f64, quality: 1.0, ncc: 1.0 };
        Ok(Tracker {
            opts: opts.clone(),
            full_w: full.width,
            full_h: full.height,
            scale,
            down_buf: Vec::new(),
            width: w,
            height: h,
            half,
            running: vals.clone(),
            first: vals,
            used,
            points: vec![p],
            lost_run: 0,
            scratch: Scratch::default(),
            patch: vec![0.0; side * side],
            bg: opts.background.then(|| Background::new(first, (ix as f64, iy as f64), r_edge as f64)),
            refined: vec![(false, ix as f64, iy as f64)],
            pending: if opts.background {
                vec![(0, Crop::of(first, (ix as f64, iy as f64), r_edge as f64 + 3.0 + PENDING_MARGIN_PX), (0.0, 0.0))]
            } else {
                Vec::new()
            },
            coverages: Vec::new(),
            stab: if opts.stabilise { Stabiliser::new(full) } else { None },
            stab_buf: Vec::new(),
            shifts: vec![(0, 0)],
        })
    }

    /// The template disc's diameter (2·radius + 1), px of the frames as given.
    pub fn template_px(&self) -> usize {
        (2 * self.half + 1) * self.scale
    }

    /// Points so far (the first frame's included).
    pub fn points(&self) -> &[TrackPoint] {
        &self.points
    }

    /// The circle fitted to the clean points so far (the pivot [`Tracker::finish`] would fit
    /// now), for showing while the track is made; `None` until they make a judged arc.
    pub fn circle_so_far(&self) -> Option<CircleFit> {
        let clean = self.points.iter().filter(|p| p.quality >= self.opts.clean_quality);
        let (xs, ys): (Vec<f64>, Vec<f64>) = clean.map(|p| (p.x_px, p.y_px)).unzip();
        fit_circle(&xs, &ys).ok().filter(|f| f.judge().is_ok()).map(|f| circle_to_outer(f, self.scale))
    }

    /// Track the bob in the next frame, at time `t_s` (after the previous frame's).
    pub fn push(&mut self, frame: &Frame, t_s: f64) -> Result<TrackPoint, String> {
        let n = self.points.len();
        frame.check().map_err(|e| format!("frame {n}: {e}"))?;
        if frame.width != self.full_w || frame.height != self.full_h {
            return Err(format!("frame {n} is {} × {} px, the first frame {} × {} px", frame.width, frame.height, self.full_w, self.full_h));
        }
        let prev = self.points[n - 1].t_s;
        if !(t_s.is_finite() && t_s > prev) {
            return Err(format!("frame {n}'s time {t_s} s is not after frame {}'s ({prev} s): times must increase", n - 1));
        }
        // Camera shake undone first: everything below sees the picture as the first frame held it.
        let shift = self.stab.as_mut().map_or((0, 0), |st| st.estimate(frame));
        self.shifts.push(shift);
        let mut stab_buf = std::mem::take(&mut self.stab_buf);
        let shifted;
        let frame: &Frame = if shift == (0, 0) {
            frame
        } else {
            stabilise::shift_back(frame, shift, &mut stab_buf);
            shifted = Frame { width: frame.width, height: frame.height, channels: 1, data: &stab_buf };
            &shifted
        };
        let point = if self.scale > 1 {
            let mut buf = std::mem::take(&mut self.down_buf);
            let down = downscale(frame, self.scale, &mut buf);
            let p = self.track_frame(&down, t_s, n);
            self.down_buf = buf;
            p
        } else {
            self.track_frame(frame, t_s, n)
        };
        self.stab_buf = stab_buf;
        Ok(point_to_outer(point, self.scale))
    }

    /// [`Tracker::push`]'s work on the (stabilised) frame `n`.
    fn track_frame(&mut self, frame: &Frame, t_s: f64, n: usize) -> TrackPoint {
        let good: Vec<(f64, f64, f64)> =
            self.points.iter().rev().filter(|p| !p.lost()).take(3).map(|p| (p.t_s, p.x_px, p.y_px)).collect::<Vec<_>>().into_iter().rev().collect();
        // Extrapolate the motion over a few lost frames at most; after that, the bob will come
        // back through where it was last seen (it swings), so wait for it there.
        let (mut px, mut py) = if self.lost_run <= 3 { predict(&good, t_s) } else { predict(&good[good.len().saturating_sub(1)..], t_s) };
        if !(px.is_finite() && py.is_finite()) {
            let last = good.last().map_or((self.points[0].x_px, self.points[0].y_px), |p| (p.1, p.2));
            (px, py) = last;
        }
        // Keep the prediction where the template fits.
        px = px.clamp(self.half as f64, (self.width - 1 - self.half) as f64);
        py = py.clamp(self.half as f64, (self.height - 1 - self.half) as f64);
        let o = &self.opts;
        let mut margin = if self.lost_run <= 3 { o.search_margin_px * (1 + self.lost_run) } else { o.max_margin_px }.min(o.max_margin_px);
        let mut peak = ncc::search(frame, &self.used, px, py, margin, o.subpixel_half, &mut self.scratch);
        while let Some(p) = peak {
            if !p.on_edge || margin >= o.max_margin_px {
                break;
            }
            margin = (2 * margin).min(o.max_margin_px);
            peak = ncc::search(frame, &self.used, px, py, margin, o.subpixel_half, &mut self.scratch);
        }
        let threshold = if self.lost_run > 0 { o.reacquire_ncc } else { o.lost_ncc };
        let mut point = match peak {
            Some(p) if p.ncc >= threshold && !p.on_edge => {
                let q_ncc = ((p.ncc - o.lost_ncc) / (o.good_ncc - o.lost_ncc)).clamp(0.0, 1.0);
                let q_sharp = (p.drop / (SHARP_FRACTION * self.used.self_drop)).clamp(0.0, 1.0);
                // Never exactly 0 for a frame that was found: 0 means lost.
                let quality = (q_ncc * q_sharp).max(1e-3);
                TrackPoint { t_s, x_px: p.x_px, y_px: p.y_px, quality, ncc: p.ncc }
            }
            p => TrackPoint { t_s, x_px: f64::NAN, y_px: f64::NAN, quality: 0.0, ncc: p.map_or(f64::NAN, |p| p.ncc) },
        };
        let mut refined = (false, point.x_px, point.y_px);
        if let Some(bg) = self.bg.as_mut().filter(|_| !point.lost()) {
            let reach = bg.exclusion_px + 48.0;
            let pos = (point.x_px, point.y_px);
            // The stadium holds the whole smear: at most half the displacement per frame each
            // way (the exposure is at most the frame interval), per frame since the last found.
            let half_smear = match self.points.iter().rev().position(|p| !p.lost()) {
                Some(k) => {
                    let last = self.points[n - 1 - k];
                    let per = 0.5 / (k + 1) as f64;
                    (per * (pos.0 - last.x_px), per * (pos.1 - last.y_px))
                }
                None => (0.0, 0.0),
            };
            let mut outcome = Refine::Unknown;
            if let Some(g) = bg.gain(frame, pos, reach, bg.exclusion_px) {
                outcome = bg.refine(frame, pos.0, pos.1, half_smear, bg.r_edge + 3.0, g);
                if outcome == Refine::Rejected && self.lost_run > 0 {
                    // Taken again only where the coverage says the bob is.
                    point = TrackPoint { x_px: f64::NAN, y_px: f64::NAN, quality: 0.0, ..point };
                } else {
                    apply_refine(&mut point, &mut refined.0, outcome, &mut self.coverages);
                    bg.learn(frame, (point.x_px, point.y_px), reach, g);
                }
            }
            if outcome == Refine::Unknown && !point.lost() && self.pending.len() < MAX_PENDING {
                let r = bg.r_edge + 3.0 + half_smear.0.abs().max(half_smear.1.abs()) + PENDING_MARGIN_PX;
                self.pending.push((n, Crop::of(frame, pos, r), half_smear));
            }
        }
        self.refined.push(refined);
        if point.lost() {
            self.lost_run += 1;
        } else {
            self.lost_run = 0;
            if point.quality >= 0.8 && o.blend > 0.0 {
                self.update_template(frame, point.x_px, point.y_px);
            }
        }
        self.points.push(point);
        point
    }

    /// Blend the patch at the sub-pixel match into the running template; the template used is
    /// the mean of the first and the running one.
    fn update_template(&mut self, frame: &Frame, x: f64, y: f64) {
        let half = self.half as f64;
        if x - half < 0.0 || y - half < 0.0 || x + half + 1.0 > (self.width - 1) as f64 || y + half + 1.0 > (self.height - 1) as f64 {
            return;
        }
        let side = 2 * self.half + 1;
        for j in 0..side {
            for i in 0..side {
                self.patch[j * side + i] = bilinear(frame, x - half + i as f64, y - half + j as f64);
            }
        }
        let a = self.opts.blend as f32;
        for (r, &p) in self.running.iter_mut().zip(&self.patch) {
            *r = (1.0 - a) * *r + a * p;
        }
        let mixed: Vec<f32> = self.first.iter().zip(&self.running).map(|(f, r)| 0.5 * (f + r)).collect();
        if let Some(t) = Template::from_values(&mixed, self.half) {
            self.used = t;
        }
    }

    /// The pivot (given, or fitted to the clean points) and φ per frame.
    pub fn finish(mut self, pivot_px: Option<(f64, f64)>) -> Result<Track, String> {
        // The frames kept unrefined, refined now against the background seen since.
        if let Some(bg) = self.bg.as_mut() {
            for (i, crop, hs) in std::mem::take(&mut self.pending) {
                let p = self.points[i];
                let smear = hs.0.abs().max(hs.1.abs());
                let reach = bg.r_edge + 3.0 + smear + PENDING_MARGIN_PX;
                let Some(g) = bg.gain(&crop, (p.x_px, p.y_px), reach, bg.r_edge + smear + 8.0) else { continue };
                let outcome = bg.refine(&crop, p.x_px, p.y_px, hs, bg.r_edge + 3.0, g);
                apply_refine(&mut self.points[i], &mut self.refined[i].0, outcome, &mut self.coverages);
            }
        }
        // Points the coverage centroid could not refine (where the background was never seen,
        // as about the starting position) are NCC template centres: move them by the median
        // offset (centroid − template centre) of the refined points, so that all points are the
        // bob's centre and not the click's offset from it.
        let (mut ox, mut oy): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
        for (p, r) in self.points.iter().zip(&self.refined) {
            if r.0 {
                ox.push(p.x_px - r.1);
                oy.push(p.y_px - r.2);
            }
        }
        if ox.len() >= 5 {
            let median = |v: &mut Vec<f64>| {
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            let (mx, my) = (median(&mut ox), median(&mut oy));
            for (p, r) in self.points.iter_mut().zip(&self.refined) {
                if !r.0 && !p.lost() {
                    p.x_px += mx;
                    p.y_px += my;
                }
            }
        }
        let scale = self.scale;
        for p in &mut self.points {
            *p = point_to_outer(*p, scale);
        }
        let clean: Vec<&TrackPoint> = self.points.iter().filter(|p| p.quality >= self.opts.clean_quality).collect();
        let (pivot, fitted, radius, circle) = match pivot_px {
            Some((x, y)) => {
                if !(x.is_finite() && y.is_finite()) {
                    return Err(format!("the pivot ({x}, {y}) px is not a finite position"));
                }
                let mut d: Vec<f64> = clean.iter().map(|p| (p.x_px - x).hypot(p.y_px - y)).collect();
                d.sort_by(f64::total_cmp);
                let r = if d.is_empty() { f64::NAN } else { d[d.len() / 2] };
                ((x, y), false, r, None)
            }
            None => {
                let xs: Vec<f64> = clean.iter().map(|p| p.x_px).collect();
                let ys: Vec<f64> = clean.iter().map(|p| p.y_px).collect();
                let f = fit_circle(&xs, &ys).map_err(|e| format!("cannot fit the pivot to the {} clean track points: {e}; give the pivot", xs.len()))?;
                f.judge().map_err(|e| format!("cannot fit the pivot to the {} clean track points: {e}; give the pivot", xs.len()))?;
                (f.centre, true, f.radius, Some(f))
            }
        };
        let phi_deg = self.points.iter().map(|p| if p.lost() { f64::NAN } else { (p.x_px - pivot.0).atan2(p.y_px - pivot.1).to_degrees() }).collect();
        Ok(Track {
            template_px: (2 * self.half + 1) * scale,
            points: self.points,
            phi_deg,
            pivot_px: pivot,
            pivot_fitted: fitted,
            radius_px: radius,
            circle,
            camera_shift_px: self.shifts,
        })
    }
}

/// Track frames held in memory (tests, small clips): `frames[i]` at `times_s[i]`.
pub fn track_frames(frames: &[Frame], times_s: &[f64], bob_px: (f64, f64), pivot_px: Option<(f64, f64)>, opts: &TrackOptions) -> Result<Track, String> {
    if frames.is_empty() {
        return Err("no frames".to_owned());
    }
    if frames.len() != times_s.len() {
        return Err(format!("{} frames but {} times: one time per frame", frames.len(), times_s.len()));
    }
    let mut t = Tracker::new(&frames[0], times_s[0], bob_px, opts)?;
    for (f, &ts) in frames.iter().zip(times_s).skip(1) {
        t.push(f, ts)?;
    }
    t.finish(pivot_px)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_checks_its_buffer() {
        assert!(Frame::new(2, 2, 1, &[0; 4]).is_ok());
        assert!(Frame::new(2, 2, 3, &[0; 4]).unwrap_err().contains("needs 12 bytes"));
        assert!(Frame::new(2, 2, 5, &[0; 20]).is_err());
        assert!(Frame::new(0, 2, 1, &[]).is_err());
    }

    #[test]
    fn rgb_luma_is_rec601() {
        let d = [255u8, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30];
        let f = Frame::new(4, 1, 3, &d).unwrap();
        let mut out = [0.0f32; 4];
        f.row(0, 0, 4, &mut out);
        assert!((out[0] - 76.245).abs() < 1e-3 && (out[1] - 149.685).abs() < 1e-3 && (out[2] - 29.07).abs() < 1e-3);
        let f = Frame::new(2, 1, 4, &[1, 1, 1, 9, 2, 2, 2, 9]).unwrap();
        f.row(0, 0, 2, &mut out[..2]);
        assert!((out[1] - 2.0).abs() < 1e-5);
    }

    #[test]
    fn csv_has_the_header_and_nan_where_lost() {
        let p = |t: f64, x: f64, q: f64| TrackPoint { t_s: t, x_px: x, y_px: 2.0 * x, quality: q, ncc: 0.9 };
        let tr = Track {
            points: vec![p(0.0, 10.0, 0.9), p(0.5, f64::NAN, 0.0)],
            phi_deg: vec![1.25, f64::NAN],
            pivot_px: (0.0, 0.0),
            pivot_fitted: false,
            radius_px: 1.0,
            circle: None,
            template_px: 9,
            camera_shift_px: vec![(0, 0); 2],
        };
        assert_eq!(tr.to_csv(), "t_s,x_px,y_px,phi_deg,quality\n0.000000,10.000,20.000,1.2500,0.900\n0.500000,NaN,NaN,NaN,0.000\n");
        assert_eq!(tr.lost_frames(), 1);
    }

    #[test]
    fn prediction_is_exact_for_constant_acceleration() {
        let p = |t: f64| (1.0 + 2.0 * t + 3.0 * t * t, 5.0 - t * t);
        let good: Vec<(f64, f64, f64)> = [0.0, 0.1, 0.25].iter().map(|&t| (t, p(t).0, p(t).1)).collect();
        let (x, y) = predict(&good, 0.4);
        assert!((x - p(0.4).0).abs() < 1e-12 && (y - p(0.4).1).abs() < 1e-12);
        assert_eq!(predict(&good[..1], 3.0), (good[0].1, good[0].2));
    }
}
