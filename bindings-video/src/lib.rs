//! WebAssembly bindings of the video tracker (`pendulum::track`, issue 15), a module of its own:
//! the page loads it only when a video is dropped, so the main wasm does not grow.
//!
//! Thin by design: the page's video worker (`www/video-worker.js`) demuxes and decodes the video
//! and hands this module each frame's luma plane (the Y plane of the decoded I420/NV12 frame,
//! with its row stride) and its presentation time in seconds; the tracking, the pivot fit, φ and
//! the frame clock are the core's. Errors are JS `Error`s carrying the core's message.
//!
//! [`SyntheticVideo`] renders the core's synthetic swing (`pendulum::track::render`) as I420
//! frames, for the browser tests that encode it with WebCodecs and drop it on the page.

use serde::Serialize;
use wasm_bindgen::prelude::*;

use pendulum::track::clock::repeats;
use pendulum::track::render::{Occluder, Render, Scene};
use pendulum::track::{Frame, TrackOptions, Tracker};

/// Every this-many luma samples are compared to tell a repeated picture (a doubled frame).
const REPEAT_STEP: usize = 7;

/// The tracker fed one decoded frame at a time.
#[wasm_bindgen]
pub struct VideoTrack {
    tracker: Option<Tracker>,
    /// The coded picture's size, px.
    width: usize,
    height: usize,
    rot: Rotation,
    repeated: Vec<bool>,
    /// The previous frame's luma (to tell a repeated picture) and the packed current one.
    prev: Vec<u8>,
    cur: Vec<u8>,
}

/// The display orientation: the container's clockwise rotation of the coded picture (a phone
/// held upright records landscape frames marked "rotate 90°").
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rotation {
    R0,
    R90,
    R180,
    R270,
}

impl Rotation {
    fn parse(deg: u32) -> Result<Rotation, String> {
        match deg {
            0 => Ok(Rotation::R0),
            90 => Ok(Rotation::R90),
            180 => Ok(Rotation::R180),
            270 => Ok(Rotation::R270),
            d => Err(format!("a rotation of {d}°: a video is rotated by 0, 90, 180 or 270°")),
        }
    }

    /// The displayed picture's size for a coded `w` × `h`.
    fn display(self, w: usize, h: usize) -> (usize, usize) {
        match self {
            Rotation::R0 | Rotation::R180 => (w, h),
            Rotation::R90 | Rotation::R270 => (h, w),
        }
    }
}

/// The coded `plane` (`width` × `height` px, rows `stride` bytes apart) packed into `out` as the
/// displayed picture, rotated clockwise by `rot`: `out` is row-major, no padding, of the size
/// [`Rotation::display`] gives. Displayed pixel (x′, y′) is coded pixel (y′, H−1−x′) at 90°,
/// (W−1−x′, H−1−y′) at 180° and (W−1−y′, x′) at 270°.
fn pack(plane: &[u8], width: usize, height: usize, stride: usize, rot: Rotation, out: &mut Vec<u8>) -> Result<(), String> {
    if width == 0 || height == 0 || stride < width {
        return Err(format!("a luma plane of {width} × {height} px with a row stride of {stride} bytes"));
    }
    let need = stride * (height - 1) + width;
    if plane.len() < need {
        return Err(format!("a {width} × {height} px luma plane with stride {stride} needs {need} bytes, the buffer has {}", plane.len()));
    }
    out.clear();
    let at = |x: usize, y: usize| plane[y * stride + x];
    let (dw, dh) = rot.display(width, height);
    match rot {
        Rotation::R0 => {
            for r in 0..height {
                out.extend_from_slice(&plane[r * stride..r * stride + width]);
            }
        }
        Rotation::R90 => out.extend((0..dh).flat_map(|y| (0..dw).map(move |x| (y, height - 1 - x))).map(|(x, y)| at(x, y))),
        Rotation::R180 => out.extend((0..dh).flat_map(|y| (0..dw).map(move |x| (width - 1 - x, height - 1 - y))).map(|(x, y)| at(x, y))),
        Rotation::R270 => out.extend((0..dh).flat_map(|y| (0..dw).map(move |x| (width - 1 - y, x))).map(|(x, y)| at(x, y))),
    }
    Ok(())
}

fn err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

#[derive(Serialize)]
struct ClockOut {
    fps: f64,
    median_dt_s: f64,
    min_dt_s: f64,
    max_dt_s: f64,
    variable: bool,
    dropped: usize,
    doubled: usize,
    text: String,
}

/// The finished track, as the page uses it (NaN crosses as `null`).
#[derive(Serialize)]
struct TrackOut {
    /// `t_s,x_px,y_px,phi_deg,quality`: the export, and the record the page imports.
    csv: String,
    pivot_px: (f64, f64),
    pivot_fitted: bool,
    radius_px: f64,
    /// Scatter of the clean points about the fitted circle, px RMS (null for a given pivot).
    circle_rms_px: Option<f64>,
    template_px: usize,
    lost: usize,
    /// Frames kept but of quality below `doubtful_below` (doubtful).
    doubtful: usize,
    /// The quality below which a frame is doubtful ([`pendulum::track::DOUBTFUL_BELOW`]): the
    /// page colours and words its strip and summary with it.
    doubtful_below: f64,
    /// The largest camera shift undone (shake), px, and in how many frames there was one.
    camera_shift_max_px: f64,
    shaken_frames: usize,
    clock: Option<ClockOut>,
    /// Why there is no clock (fewer than two frames, times not increasing).
    clock_error: Option<String>,
    t_s: Vec<f64>,
    x_px: Vec<f64>,
    y_px: Vec<f64>,
    phi_deg: Vec<f64>,
    quality: Vec<f64>,
}

#[wasm_bindgen]
impl VideoTrack {
    /// Start on the first frame: its coded luma plane (`width` × `height` px, rows `stride`
    /// bytes apart), shown rotated clockwise by `rotation_deg` (0, 90, 180, 270: the
    /// container's), its time `t_s` (s) and the clicked bob (px of the *displayed* picture,
    /// origin top left). Positions and φ are in the displayed picture.
    #[allow(clippy::too_many_arguments)]
    #[wasm_bindgen(constructor)]
    pub fn new(
        luma: &[u8],
        width: usize,
        height: usize,
        stride: usize,
        rotation_deg: u32,
        t_s: f64,
        bob_x_px: f64,
        bob_y_px: f64,
    ) -> Result<VideoTrack, JsError> {
        let rot = Rotation::parse(rotation_deg).map_err(err)?;
        let mut cur = Vec::with_capacity(width * height);
        pack(luma, width, height, stride, rot, &mut cur).map_err(err)?;
        let (dw, dh) = rot.display(width, height);
        let f = Frame::new(dw, dh, 1, &cur).map_err(err)?;
        let tracker = Tracker::new(&f, t_s, (bob_x_px, bob_y_px), &TrackOptions::default()).map_err(err)?;
        Ok(VideoTrack { tracker: Some(tracker), width, height, rot, repeated: vec![false], prev: cur, cur: Vec::new() })
    }

    /// The circle fitted to the clean points so far, `[centre_x_px, centre_y_px, radius_px]`
    /// (empty until they make an arc), for drawing while the track is made.
    pub fn circle_so_far(&self) -> Vec<f64> {
        self.tracker.as_ref().and_then(Tracker::circle_so_far).map_or_else(Vec::new, |c| vec![c.centre.0, c.centre.1, c.radius])
    }

    /// The template disc's diameter, px.
    pub fn template_px(&self) -> usize {
        self.tracker.as_ref().map_or(0, Tracker::template_px)
    }

    /// Track the next frame; returns `[x_px, y_px, quality]` (x, y NaN and quality 0 when lost).
    pub fn push(&mut self, luma: &[u8], stride: usize, t_s: f64) -> Result<Vec<f64>, JsError> {
        let tracker = self.tracker.as_mut().ok_or_else(|| err("the track is finished"))?;
        pack(luma, self.width, self.height, stride, self.rot, &mut self.cur).map_err(err)?;
        let (dw, dh) = self.rot.display(self.width, self.height);
        let f = Frame::new(dw, dh, 1, &self.cur).map_err(err)?;
        let p = tracker.push(&f, t_s).map_err(err)?;
        self.repeated.push(repeats(&self.prev, &self.cur, REPEAT_STEP));
        std::mem::swap(&mut self.prev, &mut self.cur);
        Ok(vec![p.x_px, p.y_px, p.quality])
    }

    /// The pivot (given, or fitted when `pivot_x_px`/`pivot_y_px` are undefined), φ and the
    /// frame clock, as JSON (`TrackOut`). The tracker is spent afterwards.
    pub fn finish(&mut self, pivot_x_px: Option<f64>, pivot_y_px: Option<f64>) -> Result<String, JsError> {
        let tracker = self.tracker.take().ok_or_else(|| err("the track is finished"))?;
        let pivot = match (pivot_x_px, pivot_y_px) {
            (Some(x), Some(y)) => Some((x, y)),
            _ => None,
        };
        let tr = tracker.finish(pivot).map_err(err)?;
        let (clock, clock_error) = match tr.frame_clock(&self.repeated) {
            Ok(c) => (
                Some(ClockOut {
                    fps: c.fps,
                    median_dt_s: c.median_dt_s,
                    min_dt_s: c.min_dt_s,
                    max_dt_s: c.max_dt_s,
                    variable: c.variable,
                    dropped: c.dropped,
                    doubled: c.doubled,
                    text: c.describe(),
                }),
                None,
            ),
            Err(e) => (None, Some(e)),
        };
        let out = TrackOut {
            csv: tr.to_csv(),
            pivot_px: tr.pivot_px,
            pivot_fitted: tr.pivot_fitted,
            radius_px: tr.radius_px,
            circle_rms_px: tr.circle.as_ref().map(|c| c.rms),
            template_px: tr.template_px,
            lost: tr.lost_frames(),
            doubtful: tr.doubtful_frames(),
            doubtful_below: pendulum::track::DOUBTFUL_BELOW,
            camera_shift_max_px: tr.max_camera_shift_px(),
            shaken_frames: tr.camera_shift_px.iter().filter(|&&s| s != (0, 0)).count(),
            clock,
            clock_error,
            t_s: tr.points.iter().map(|p| p.t_s).collect(),
            x_px: tr.points.iter().map(|p| p.x_px).collect(),
            y_px: tr.points.iter().map(|p| p.y_px).collect(),
            phi_deg: tr.phi_deg.clone(),
            quality: tr.points.iter().map(|p| p.quality).collect(),
        };
        serde_json::to_string(&out).map_err(err)
    }
}

/// The core's synthetic swing (`pendulum::track::render`) as I420 frames with a known truth.
#[wasm_bindgen]
pub struct SyntheticVideo {
    render: Render,
    width: usize,
    height: usize,
    grey: Vec<u8>,
    /// For [`SyntheticVideo::blind`]: the plate the diagnoser is told, and the hidden truth.
    geometry: Option<pendulum::model::Params>,
    truth: Option<String>,
}

#[wasm_bindgen]
impl SyntheticVideo {
    /// A `width` × `height` px swing (both even) at `fps` for `seconds`, seeded; `noise_grey`
    /// (grey levels RMS), `flicker` (relative gain RMS), `tilt_deg`, and a hand passing over the
    /// bob from `hand_start_s` to `hand_end_s` when `hand_end_s > hand_start_s`. `t_first_s`:
    /// the first frame's time (the release is at 0; negative to show the bob held first).
    /// `shake_px`: camera shake, RMS per axis, whole px (0: a fixed camera).
    #[allow(clippy::too_many_arguments)]
    #[wasm_bindgen(constructor)]
    pub fn new(
        width: usize,
        height: usize,
        fps: f64,
        seconds: f64,
        seed: u64,
        noise_grey: f64,
        flicker: f64,
        tilt_deg: f64,
        hand_start_s: f64,
        hand_end_s: f64,
        t_first_s: f64,
        shake_px: f64,
    ) -> Result<SyntheticVideo, JsError> {
        if !width.is_multiple_of(2) || !height.is_multiple_of(2) {
            return Err(err(format!("an I420 frame has an even width and height, not {width} × {height} px")));
        }
        let mut sc = Scene { noise_grey, flicker, tilt_deg, t_first_s, shake_px, ..Scene::new(width, height, fps, seconds, seed) };
        if hand_end_s > hand_start_s {
            sc.occluder = Some(Occluder { t_start_s: hand_start_s, t_end_s: hand_end_s, radii_px: (0.06 * height as f64, 0.1 * height as f64), grey: 200.0 });
        }
        let render = Render::new(&sc).map_err(err)?;
        Ok(SyntheticVideo { render, width, height, grey: Vec::new(), geometry: None, truth: None })
    }

    /// Case `index` of the classic blind series `seed` (`pendulum::diagnose::blind::generate`: a
    /// random plate in air, a hidden effect at a random strength) as a video: its true model and
    /// release, ten small-angle periods at `fps`, the bob held still `held_s` before the
    /// release; the texture and noise seeded by the case. [`SyntheticVideo::geometry`] is what
    /// the diagnoser may be told; [`SyntheticVideo::truth`] is for scoring afterwards.
    pub fn blind(seed: u64, index: usize, width: usize, height: usize, fps: f64, held_s: f64) -> Result<SyntheticVideo, JsError> {
        use pendulum::diagnose::blind;
        let case = blind::generate(seed, index);
        let period = case.truth_params.small_angle_period_s();
        let mut sc = Scene::new(width, height, fps, 10.0 * period + held_s, seed.wrapping_mul(1000).wrapping_add(index as u64));
        sc.t_first_s = -held_s;
        sc.params = case.truth_params.clone();
        sc.init = pendulum::model::Initial { phi_rad: case.phi0_deg.to_radians(), omega_rad_s: 0.0 };
        let render = Render::new(&sc).map_err(err)?;
        Ok(SyntheticVideo { render, width, height, grey: Vec::new(), geometry: Some(case.geometry), truth: Some(case.truth.effect.to_string()) })
    }

    /// The plate the diagnoser is told, `[L_m, B_m, m_kg]` (empty unless made by
    /// [`SyntheticVideo::blind`]).
    pub fn geometry(&self) -> Vec<f64> {
        self.geometry.as_ref().map_or_else(Vec::new, |g| vec![g.length_m, g.width_m, g.mass_kg])
    }

    /// The hidden effect's name (`none` or the effect), for scoring after the verdict.
    pub fn truth(&self) -> Option<String> {
        self.truth.clone()
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.render.frames()
    }

    /// Frame `i`'s time, s.
    pub fn time_s(&self, i: usize) -> f64 {
        self.render.times_s.get(i).copied().unwrap_or(f64::NAN)
    }

    /// Frame `i` as I420: the grey picture as Y, then neutral U and V planes (128).
    pub fn frame_i420(&mut self, i: usize) -> Result<Vec<u8>, JsError> {
        if i >= self.render.frames() {
            return Err(err(format!("frame {i} of {}", self.render.frames())));
        }
        self.render.frame(i, &mut self.grey);
        let mut out = Vec::with_capacity(self.width * self.height * 3 / 2);
        out.extend_from_slice(&self.grey);
        out.resize(self.width * self.height * 3 / 2, 128);
        Ok(out)
    }

    /// The truth (`t_s,x_px,y_px,phi_deg,phi_true_deg,occluded`).
    pub fn truth_csv(&self) -> String {
        self.render.truth_csv()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pack_removes_the_stride_and_checks_sizes() {
        let plane: Vec<u8> = (0..20).collect();
        let mut out = Vec::new();
        pack(&plane, 3, 4, 5, Rotation::R0, &mut out).unwrap();
        assert_eq!(out, vec![0, 1, 2, 5, 6, 7, 10, 11, 12, 15, 16, 17]);
        assert!(pack(&plane, 6, 4, 5, Rotation::R0, &mut out).is_err());
        assert!(pack(&plane[..17], 3, 4, 5, Rotation::R0, &mut out).unwrap_err().contains("needs 18 bytes"));
        assert!(Rotation::parse(45).is_err());
    }

    #[test]
    fn rotations_turn_the_picture_clockwise() {
        // Coded 3 × 2: a b c / d e f (stride 3).
        let p = b"abcdef";
        let mut out = Vec::new();
        pack(p, 3, 2, 3, Rotation::R90, &mut out).unwrap();
        assert_eq!(&out, b"daebfc"); // 2 wide, 3 high: d a / e b / f c
        pack(p, 3, 2, 3, Rotation::R180, &mut out).unwrap();
        assert_eq!(&out, b"fedcba");
        pack(p, 3, 2, 3, Rotation::R270, &mut out).unwrap();
        assert_eq!(&out, b"cfbead"); // c f / b e / a d
        assert_eq!(Rotation::R90.display(3, 2), (2, 3));
    }
}
