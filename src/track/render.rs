//! Synthetic video frames with a known truth: a bob on a string swinging about a pivot over a
//! textured background, the motion from the project's own simulator.
//!
//! What a phone adds, each switchable ([`Scene`]): motion blur (the mean of
//! [`Scene::subframes`] renders spread over the shutter time, centred on the frame time), sensor
//! noise (Gaussian-like, [`Scene::noise_grey`] grey levels RMS per pixel), lighting flicker (a
//! gain 1 + [`Scene::flicker`]·N(0, 1) on the whole frame), auto-exposure drifting
//! ([`Scene::exposure_drift_per_s`], a gain ramp), a slightly tilted camera (the image's
//! vertical [`Scene::tilt_deg`] off gravity's: the image angle is φ + tilt) and a hand
//! ([`Occluder`]) passing over the bob.
//!
//! The truth: the pendulum hangs at rest at φ0 until t = 0 and is released then; φ(t) comes from
//! [`crate::sim::sample_at`] (dense output of the adaptive integrator, exact to its tolerance) at
//! every frame and sub-frame time. Frame i is at t = t_first + i / fps. Everything is seeded: the
//! same scene gives the same bytes.
//!
//! Drawing: anti-aliased coverage (clamp(R + ½ − d, 0, 1) for the disc of radius R at distance d
//! from its centre, clamp(w/2 + ½ − d, 0, 1) for the string of width w), composited string, then
//! bob, over the background, only inside the bounding box of the pendulum's sub-frame positions.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::model::{Initial, Model, Params};
use crate::sim::{Sensor, sample_at};
use crate::trig;

/// A hand (an ellipse of uniform grey) passing left to right over the bob.
#[derive(Clone, Debug)]
pub struct Occluder {
    /// It enters (touching the bob's disc) at this time, s.
    pub t_start_s: f64,
    /// It leaves (touching the disc on the other side) at this time, s.
    pub t_end_s: f64,
    /// Half axes, px.
    pub radii_px: (f64, f64),
    /// Grey level 0..255.
    pub grey: f64,
}

/// What to render.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Frame width, px.
    pub width_px: usize,
    /// Frame height, px.
    pub height_px: usize,
    /// Frames per second.
    pub fps: f64,
    /// Number of frames.
    pub frames: usize,
    /// Time of frame 0, s (the release is at t = 0).
    pub t_first_s: f64,
    /// Seed of the texture, noise and flicker.
    pub seed: u64,
    /// Pivot, px (origin top left, y down).
    pub pivot_px: (f64, f64),
    /// Pivot to bob centre, px.
    pub length_px: f64,
    /// Bob radius, px.
    pub bob_radius_px: f64,
    /// String width, px.
    pub string_px: f64,
    /// Exposure, s (≤ 1 / fps); 0 renders without motion blur.
    pub shutter_s: f64,
    /// Renders averaged over the exposure.
    pub subframes: usize,
    /// Sensor noise, grey levels RMS.
    pub noise_grey: f64,
    /// Lighting flicker, relative RMS of the per-frame gain.
    pub flicker: f64,
    /// Auto-exposure drift: the gain changes by this fraction per second, linearly from the
    /// first frame (0.1: 10 % brighter each second; negative darker), held at ≥ 0.2.
    pub exposure_drift_per_s: f64,
    /// Camera shake (a phone held in the hand): the whole picture moves by whole pixels, a
    /// random walk pulled back to the start (each frame 0.9 × the last offset plus a step),
    /// of this RMS per axis, px (0: a fixed camera).
    pub shake_px: f64,
    /// Camera tilt, degrees (the image's vertical is this far from gravity's).
    pub tilt_deg: f64,
    /// A hand passing over the bob.
    pub occluder: Option<Occluder>,
    /// A background that moves a little: the lower half of the picture (behind the bob's path:
    /// a curtain, a branch, a screen) sways sideways by ± this many px, sinusoidally at
    /// 0.4 Hz, sub-pixel. 0: a still background.
    pub background_sway_px: f64,
    /// The pendulum simulated (default: the paper's plate in still air).
    pub params: Params,
    /// Release (default: the paper's 29.7° from rest).
    pub init: Initial,
}

impl Scene {
    /// A scene for a `width` × `height` frame: pivot at the top centre, swing filling ~60 % of
    /// the height, bob radius 2.5 % of the height (18 px at 720p), blur over a 1/60 s shutter,
    /// mild noise, no flicker, tilt or hand.
    pub fn new(width_px: usize, height_px: usize, fps: f64, seconds: f64, seed: u64) -> Scene {
        let h = height_px as f64;
        Scene {
            width_px,
            height_px,
            fps,
            frames: (seconds * fps).round().max(0.0) as usize,
            t_first_s: 0.0,
            seed,
            pivot_px: (0.5 * width_px as f64, 0.16 * h),
            length_px: 0.58 * h,
            bob_radius_px: 0.025 * h,
            string_px: (0.002 * h).max(1.0),
            shutter_s: (1.0 / 60.0f64).min(1.0 / fps),
            subframes: 8,
            noise_grey: 2.0,
            flicker: 0.0,
            exposure_drift_per_s: 0.0,
            shake_px: 0.0,
            tilt_deg: 0.0,
            occluder: None,
            background_sway_px: 0.0,
            params: Params::default(),
            init: Initial::default(),
        }
    }

    fn validate(&self) -> Result<(), String> {
        let (w, h) = (self.width_px, self.height_px);
        if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
            return Err(format!("frame size {w} × {h} px: each side 16..8192"));
        }
        if !(self.fps > 0.0 && self.fps <= 10_000.0) {
            return Err(format!("fps {}: need 0 < fps ≤ 10000", self.fps));
        }
        if self.frames == 0 || self.frames > 1_000_000 {
            return Err(format!("{} frames: need 1..1000000", self.frames));
        }
        if !(self.shutter_s >= 0.0 && self.shutter_s <= 1.0 / self.fps + 1e-12) {
            return Err(format!("shutter {} s: need 0 ≤ shutter ≤ 1/fps = {} s", self.shutter_s, 1.0 / self.fps));
        }
        if !(1..=64).contains(&self.subframes) {
            return Err(format!("{} sub-frames: need 1..64", self.subframes));
        }
        let finite = [
            self.t_first_s,
            self.pivot_px.0,
            self.pivot_px.1,
            self.length_px,
            self.bob_radius_px,
            self.string_px,
            self.noise_grey,
            self.flicker,
            self.exposure_drift_per_s,
            self.shake_px,
            self.background_sway_px,
            self.tilt_deg,
        ];
        if finite.iter().any(|v| !v.is_finite()) || !(self.bob_radius_px > 0.5 && self.length_px > 0.0 && self.noise_grey >= 0.0 && self.flicker >= 0.0) {
            return Err("scene geometry and noise must be finite, the bob radius > 0.5 px, the length > 0, noise and flicker ≥ 0".to_owned());
        }
        Ok(())
    }
}

/// A scene with its truth computed and background drawn, ready to render frames.
#[derive(Debug)]
pub struct Render {
    /// The scene.
    pub scene: Scene,
    /// Frame times, s.
    pub times_s: Vec<f64>,
    /// φ at the frame times as the image shows it (physical φ + tilt), degrees.
    pub phi_image_deg: Vec<f64>,
    /// Physical φ at the frame times (from gravity's vertical), degrees.
    pub phi_deg: Vec<f64>,
    /// Bob centre at the frame times, px.
    pub bob_px: Vec<(f64, f64)>,
    /// The camera's offset per frame: the picture moved by this many whole px (shake).
    pub camera_px: Vec<(i64, i64)>,
    /// Fraction of the bob's disc the hand covers at each frame time, 0..1.
    pub occluded: Vec<f64>,
    sub_phi_rad: Vec<f64>,
    background: Vec<f32>,
    gains: Vec<f64>,
}

/// Smoothstep-interpolated value noise, octaves of lattice spacing 64, 32, 16, 8, 4 px.
fn texture(w: usize, h: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let mut out = vec![0.0f32; w * h];
    let mut total = 0.0;
    for (cell, amp) in [(64usize, 1.0f32), (32, 0.6), (16, 0.4), (8, 0.25), (4, 0.15)] {
        let (gw, gh) = (w / cell + 2, h / cell + 2);
        let lattice: Vec<f32> = (0..gw * gh).map(|_| rng.r#gen::<f32>()).collect();
        let s = |f: f32| f * f * (3.0 - 2.0 * f);
        for j in 0..h {
            let (gy, fy) = (j / cell, s((j % cell) as f32 / cell as f32));
            for i in 0..w {
                let (gx, fx) = (i / cell, s((i % cell) as f32 / cell as f32));
                let l = |x: usize, y: usize| lattice[y * gw + x];
                let top = l(gx, gy) * (1.0 - fx) + l(gx + 1, gy) * fx;
                let bot = l(gx, gy + 1) * (1.0 - fx) + l(gx + 1, gy + 1) * fx;
                out[j * w + i] += amp * (top * (1.0 - fy) + bot * fy);
            }
        }
        total += amp;
    }
    // Grey 80..220: a busy, mid-bright background against the dark bob.
    for v in &mut out {
        *v = 80.0 + 140.0 * *v / total;
    }
    out
}

/// Distance from p to the segment a–b.
fn seg_dist(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 { (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
}

impl Render {
    /// Simulate the swing and draw the background. `Err` on a bad scene or a failed simulation.
    pub fn new(scene: &Scene) -> Result<Render, String> {
        scene.validate()?;
        let sc = scene.clone();
        let times_s: Vec<f64> = (0..sc.frames).map(|i| sc.t_first_s + i as f64 / sc.fps).collect();
        let k = sc.subframes;
        let sub_t: Vec<f64> = times_s.iter().flat_map(|&t| (0..k).map(move |j| t + sc.shutter_s * ((j as f64 + 0.5) / k as f64 - 0.5))).collect();
        let model = Model::new(sc.params.clone()).map_err(|e| e.to_string())?;
        // At rest at φ0 before the release at t = 0, read as the swing after it is: with the
        // angle sensor's effects (offset δ, zero drift ε counted from the release), which
        // `sample_at` applies from t = 0 on — else a sensor effect would make the bob jump by δ at
        // the release.
        let sensor = Sensor::of(&model);
        let phi_at = |ts: &[f64]| -> Result<Vec<f64>, String> {
            let start = ts.partition_point(|&t| t < 0.0);
            let s = sample_at(&model, &sc.init, 0.0, &ts[start..], 1e-10, 10_000_000).map_err(|e| e.to_string())?;
            let mut v: Vec<f64> = ts[..start].iter().map(|&t| sensor.angle(sc.init.phi_rad, t)).collect();
            v.extend(s.phi_rad);
            Ok(v)
        };
        let phi_rad = phi_at(&times_s)?;
        let sub_phi_rad = phi_at(&sub_t)?;
        let tilt = sc.tilt_deg.to_radians();
        let bob_at = |phi: f64| (sc.pivot_px.0 + sc.length_px * trig::sin(phi + tilt), sc.pivot_px.1 + sc.length_px * trig::cos(phi + tilt));
        let bob_px: Vec<(f64, f64)> = phi_rad.iter().map(|&p| bob_at(p)).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(sc.seed);
        let background = texture(sc.width_px, sc.height_px, &mut rng);
        // Irwin–Hall of 4 uniforms: mean 0, unit variance after scaling by √3.
        let gains: Vec<f64> = (0..sc.frames)
            .map(|i| {
                let flicker = 1.0 + sc.flicker * (0..4).map(|_| rng.r#gen::<f64>() - 0.5).sum::<f64>() * 3f64.sqrt();
                flicker * (1.0 + sc.exposure_drift_per_s * i as f64 / sc.fps).max(0.2)
            })
            .collect();
        // Shake from its own stream, so that a still scene renders as it always did.
        let camera_px: Vec<(i64, i64)> = {
            let mut shake_rng = ChaCha8Rng::seed_from_u64(sc.seed ^ 0x5348_414B_4500_0001);
            // AR(1) with coefficient a: stationary RMS = step / √(1 − a²).
            let (a, step) = (0.9f64, sc.shake_px * (1.0 - 0.81f64).sqrt());
            let (mut x, mut y) = (0.0f64, 0.0f64);
            let mut uniform = || (0..4).map(|_| shake_rng.r#gen::<f64>() - 0.5).sum::<f64>() * 3f64.sqrt();
            (0..sc.frames)
                .map(|i| {
                    if sc.shake_px > 0.0 && i > 0 {
                        x = a * x + step * uniform();
                        y = a * y + step * uniform();
                    }
                    (x.round() as i64, y.round() as i64)
                })
                .collect()
        };
        let mut r = Render {
            camera_px,
            phi_image_deg: phi_rad.iter().map(|p| (p + tilt).to_degrees()).collect(),
            phi_deg: phi_rad.iter().map(|p| p.to_degrees()).collect(),
            occluded: vec![0.0; sc.frames],
            bob_px,
            times_s,
            sub_phi_rad,
            background,
            gains,
            scene: sc,
        };
        for i in 0..r.scene.frames {
            r.occluded[i] = r.occluded_fraction(i);
        }
        Ok(r)
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.scene.frames
    }

    /// The hand's centre at time `t_s`, if it is in frame then.
    fn hand_at(&self, t_s: f64) -> Option<((f64, f64), &Occluder)> {
        let o = self.scene.occluder.as_ref()?;
        let span = o.t_end_s - o.t_start_s;
        if !(span > 0.0) {
            return None;
        }
        let mid = 0.5 * (o.t_start_s + o.t_end_s);
        let i_mid = ((mid - self.scene.t_first_s) * self.scene.fps).round().clamp(0.0, (self.scene.frames - 1) as f64) as usize;
        let c = self.bob_px[i_mid];
        let travel = 2.0 * (o.radii_px.0 + self.scene.bob_radius_px);
        let x = c.0 + travel * (t_s - mid) / span;
        let dx = 2.0 * travel;
        // In frame from well before it reaches the bob to well after it leaves.
        if (x - c.0).abs() > dx {
            return None;
        }
        Some(((x, c.1), o))
    }

    fn occluded_fraction(&self, i: usize) -> f64 {
        let Some(((hx, hy), o)) = self.hand_at(self.times_s[i]) else { return 0.0 };
        let (bx, by) = self.bob_px[i];
        let r = self.scene.bob_radius_px;
        let (mut inside, mut all) = (0usize, 0usize);
        for j in -20..=20 {
            for k in -20..=20 {
                let (dx, dy) = (k as f64 / 20.0 * r, j as f64 / 20.0 * r);
                if dx * dx + dy * dy > r * r {
                    continue;
                }
                all += 1;
                let (ex, ey) = ((bx + dx - hx) / o.radii_px.0, (by + dy - hy) / o.radii_px.1);
                if ex * ex + ey * ey <= 1.0 {
                    inside += 1;
                }
            }
        }
        inside as f64 / all as f64
    }

    /// Render frame `i` as 8-bit grey into `out` (resized to width × height).
    pub fn frame(&self, i: usize, out: &mut Vec<u8>) {
        let sc = &self.scene;
        let (w, h) = (sc.width_px, sc.height_px);
        let mut img = self.background.clone();
        if sc.background_sway_px != 0.0 {
            // The lower half moved by s px to the right: img(x) = background(x − s), linear.
            let s = sc.background_sway_px * trig::sin(2.0 * std::f64::consts::PI * 0.4 * self.times_s[i]);
            let (si, sf) = (s.floor() as i64, (s - s.floor()) as f32);
            for y in h / 2..h {
                let row = &self.background[y * w..(y + 1) * w];
                let at = |x: i64| row[x.clamp(0, w as i64 - 1) as usize];
                for x in 0..w {
                    let xs = x as i64 - si;
                    img[y * w + x] = (1.0 - sf) * at(xs) + sf * at(xs - 1);
                }
            }
        }
        let k = sc.subframes;
        let tilt = sc.tilt_deg.to_radians();
        let subs: Vec<(f64, f64)> = self.sub_phi_rad[i * k..(i + 1) * k]
            .iter()
            .map(|&p| (sc.pivot_px.0 + sc.length_px * trig::sin(p + tilt), sc.pivot_px.1 + sc.length_px * trig::cos(p + tilt)))
            .collect();
        let (r, sw) = (sc.bob_radius_px, sc.string_px);
        let pad = r + sw + 2.0;
        let (mut x0, mut y0, mut x1, mut y1) = (sc.pivot_px.0, sc.pivot_px.1, sc.pivot_px.0, sc.pivot_px.1);
        for &(x, y) in &subs {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
        let clip = |v: f64, n: usize| v.clamp(0.0, n as f64) as usize;
        let (ix0, iy0, ix1, iy1) = (clip(x0 - pad, w), clip(y0 - pad, h), clip(x1 + pad + 1.0, w), clip(y1 + pad + 1.0, h));
        let (bob_grey, string_grey) = (35.0f64, 55.0f64);
        for y in iy0..iy1 {
            for x in ix0..ix1 {
                let p = (x as f64, y as f64);
                let bg = img[y * w + x] as f64;
                let mut acc = 0.0;
                for &b in &subs {
                    let cs = (0.5 * sw + 0.5 - seg_dist(p, sc.pivot_px, b)).clamp(0.0, 1.0);
                    let d = (p.0 - b.0).hypot(p.1 - b.1);
                    let cb = (r + 0.5 - d).clamp(0.0, 1.0);
                    // A little shading: brighter towards the centre.
                    let bob = bob_grey + 25.0 * (1.0 - (d / r).min(1.0).powi(2));
                    let v = bg + cs * (string_grey - bg);
                    acc += v + cb * (bob - v);
                }
                img[y * w + x] = (acc / k as f64) as f32;
            }
        }
        if let Some(((hx, hy), o)) = self.hand_at(self.times_s[i]) {
            let (ax, ay) = o.radii_px;
            let (hx0, hy0, hx1, hy1) = (clip(hx - ax - 1.0, w), clip(hy - ay - 1.0, h), clip(hx + ax + 2.0, w), clip(hy + ay + 2.0, h));
            for y in hy0..hy1 {
                for x in hx0..hx1 {
                    let (ex, ey) = ((x as f64 - hx) / ax, (y as f64 - hy) / ay);
                    // Anti-aliased edge: distance to the ellipse ≈ (1 − ρ)·min radius.
                    let c = ((1.0 - (ex * ex + ey * ey).sqrt()) * ax.min(ay) + 0.5).clamp(0.0, 1.0);
                    let v = img[y * w + x] as f64;
                    img[y * w + x] = (v + c * (o.grey - v)) as f32;
                }
            }
        }
        let (cx, cy) = self.camera_px[i];
        if (cx, cy) != (0, 0) {
            // The picture moved by (cx, cy): out(x, y) = in(x − cx, y − cy), edges repeated.
            let src = img.clone();
            for y in 0..h {
                let sy = (y as i64 - cy).clamp(0, h as i64 - 1) as usize;
                for x in 0..w {
                    let sx = (x as i64 - cx).clamp(0, w as i64 - 1) as usize;
                    img[y * w + x] = src[sy * w + sx];
                }
            }
        }
        let gain = self.gains[i] as f32;
        let mut rng = ChaCha8Rng::seed_from_u64(sc.seed ^ (0x9E37_79B9_7F4A_7C15u64.wrapping_mul(i as u64 + 1)));
        let sd = (sc.noise_grey * 3f64.sqrt() / 65536.0) as f32;
        out.resize(w * h, 0);
        for (o, &v) in out.iter_mut().zip(&img) {
            // Irwin–Hall of 4 uniform 16-bit draws from one 64-bit word: near-Gaussian noise.
            let n = if sd > 0.0 {
                let u: u64 = rng.r#gen();
                let s = (u & 0xFFFF) + ((u >> 16) & 0xFFFF) + ((u >> 32) & 0xFFFF) + (u >> 48);
                (s as f32 - 2.0 * 65535.0) * sd
            } else {
                0.0
            };
            *o = (v * gain + n).round().clamp(0.0, 255.0) as u8;
        }
    }

    /// Truth as CSV: `t_s,x_px,y_px,phi_deg,phi_true_deg,occluded` (x, y: the bob's centre in
    /// the picture, shake included; phi_deg: the image angle,
    /// what a tracker should measure; phi_true_deg: from gravity's vertical; occluded: fraction
    /// of the bob the hand covers).
    pub fn truth_csv(&self) -> String {
        let mut s = String::from("t_s,x_px,y_px,phi_deg,phi_true_deg,occluded\n");
        for i in 0..self.frames() {
            let (x, y) = (self.bob_px[i].0 + self.camera_px[i].0 as f64, self.bob_px[i].1 + self.camera_px[i].1 as f64);
            s.push_str(&format!("{:.6},{:.4},{:.4},{:.6},{:.6},{:.3}\n", self.times_s[i], x, y, self.phi_image_deg[i], self.phi_deg[i], self.occluded[i]));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sensor_offset_does_not_jump_at_the_release() {
        let mut sc = Scene::new(320, 180, 60.0, 0.5, 3);
        sc.t_first_s = -0.2;
        sc.params.effects.angle_offset_rad = 0.05;
        let r = Render::new(&sc).unwrap();
        // The frames about the release (t = 0 is frame 12) move by no more than the swing does.
        let jump = (r.phi_deg[12] - r.phi_deg[11]).abs();
        assert!(jump < 0.01, "φ at the release moves {jump}°: {:?}", &r.phi_deg[10..14]);
        assert!((r.phi_deg[0] - (29.7 + 0.05f64.to_degrees())).abs() < 1e-9);
    }

    #[test]
    fn renders_deterministically_with_the_bob_where_the_truth_says() {
        let mut sc = Scene::new(320, 180, 60.0, 0.5, 3);
        sc.noise_grey = 0.0;
        let r = Render::new(&sc).unwrap();
        assert_eq!(r.frames(), 30);
        assert!((r.times_s[29] - 29.0 / 60.0).abs() < 1e-12);
        assert!((r.phi_deg[0] - 29.7).abs() < 1e-9, "released from 29.7°: {}", r.phi_deg[0]);
        let (mut a, mut b) = (Vec::new(), Vec::new());
        r.frame(0, &mut a);
        Render::new(&sc).unwrap().frame(0, &mut b);
        assert_eq!(a, b);
        let (x, y) = r.bob_px[0];
        let at = |x: f64, y: f64| a[y.round() as usize * 320 + x.round() as usize];
        assert!(at(x, y) < 70, "the bob is dark: {}", at(x, y));
        assert!(at(x + 3.0 * sc.bob_radius_px, y) > 70, "beside it, the background");
        assert!(Render::new(&Scene { fps: 0.0, ..sc.clone() }).is_err());
        assert!(Render::new(&Scene { shutter_s: 1.0, ..sc }).unwrap_err().contains("shutter"));
    }
}
