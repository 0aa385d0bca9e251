//! Frame slips in a record whose file times are nominal: dropped frames and doubled frames.
//!
//! A phone records at a variable frame rate; a tracking program (or a converter to a constant
//! rate) that writes time = frame number / nominal rate then puts every frame after a dropped one
//! a frame too early, and shows a doubled frame (the picture repeated) at its own time with the
//! previous frame's position. No effect in the library is a clock that jumps: read as physics,
//! the jumps become a hinge or damping (the misspecified blind series). They are visible where
//! the swing is fast. About every sample i, the ten samples i − 4 … i + 5 are fitted by a quartic
//! in time (least squares; over ten frames a quartic misses a sine by 0.12 % of its amplitude at
//! 24 samples a period, 0.001 % at 60) under each reading of the clock:
//!
//! - **no slip**: the samples at their file times;
//! - **k frames dropped** between i and i + 1 (k = 1…3): the five after the gap k frames later;
//! - **a doubled frame** at i + 1: that sample (within noise of sample i) left out;
//! - **a run of doubled frames** (1–3) just before or just after the gap: those samples, each
//!   within noise of the one before the run, left out.
//!
//! A slip is taken where its reading lowers the residual by [`MIN_GAIN_SIGMA2`] σ² and leaves no
//! more than [`MAX_RSS_SIGMA2`] σ²: a drop needs a swing that moves ~15 noise levels a frame, so
//! near the turning points, or in a noisy video track, most drops are not seen (and stay in the
//! clock: on the misspecified series, 0.2–0.6° of noise, about a fifth of the drops are found).
//! After a drop every later sample is moved k frames later; a doubled sample is left out (the
//! clock after it is right). Records whose times are not nominal (a real clock: the
//! steps vary by more than 0.1 %, or by a gap) are left alone: their times already say where
//! frames are missing. Hand-written: no crate finds clock slips in a sampled signal.

/// The slip's reading must lower the residual sum of squares over the ten samples by this many
/// σ² (a χ² of one degree of freedom: 2·10⁻⁹ by chance in a window).
pub const MIN_GAIN_SIGMA2: f64 = 36.0;
/// And leave no more than this many σ² (five degrees of freedom, with room for the quartic's
/// misfit of a fast swing).
pub const MAX_RSS_SIGMA2: f64 = 25.0;
/// At most this many frames dropped at one place.
const MAX_RUN: usize = 3;
/// Samples each side of the slip in a window.
const HALF: usize = 5;

/// What [`find_frame_slips`] found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameSlips {
    /// The record's times with the clock repaired, s (as many as given).
    pub t_s: Vec<f64>,
    /// Indices of the doubled samples (left out of the fit).
    pub doubled: Vec<usize>,
    /// Where frames were dropped: (index of the first sample after the gap, frames dropped).
    pub dropped: Vec<(usize, usize)>,
    /// The nominal frame interval, s.
    pub frame_s: f64,
    /// The drops were found where the swing is slowest too (the last swings), so the clock was
    /// repaired; `false`: the drops are reported, the clock left as it was (see the module docs).
    pub clock_repaired: bool,
}

impl FrameSlips {
    /// Frames dropped in all.
    pub fn dropped_frames(&self) -> usize {
        self.dropped.iter().map(|d| d.1).sum()
    }

    /// The note for the report: what was found, where, and what was done.
    pub fn describe(&self, t_file: &[f64]) -> String {
        let at = |v: &[usize]| -> String {
            let mut s: Vec<String> = v.iter().take(4).filter_map(|&i| t_file.get(i)).map(|t| format!("{t:.2}")).collect();
            if v.len() > 4 {
                s.push("…".into());
            }
            s.join(", ")
        };
        let mut parts = vec![];
        if !self.dropped.is_empty() {
            let idx: Vec<usize> = self.dropped.iter().map(|d| d.0).collect();
            let n = self.dropped_frames();
            let done = if self.clock_repaired {
                format!("later samples moved by {:.2} ms per frame", 1e3 * self.frame_s)
            } else {
                "clock left as is: the slow last swings hide drops, and a partial repair would fake an amplitude-dependent period".to_owned()
            };
            parts.push(format!("{n} dropped frame(s) at t = {} s (phase jumps; the file's times are nominal): {done}", at(&idx)));
        }
        if !self.doubled.is_empty() {
            parts.push(format!("{} doubled frame(s) at t = {} s: left out", self.doubled.len(), at(&self.doubled)));
        }
        let head = if self.clock_repaired || !self.doubled.is_empty() { "frame clock repaired" } else { "frame clock" };
        format!("{head}: {}", parts.join("; "))
    }
}

/// Whether the times step by one interval throughout (within 0.1 %, and 2 µs for rounding).
fn nominal_interval(t: &[f64]) -> Option<f64> {
    let n = t.len();
    if n < 8 {
        return None;
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let tol = (1e-3 * dt).max(2e-6);
    (dt > 0.0 && t.windows(2).all(|w| ((w[1] - w[0]) - dt).abs() <= tol)).then_some(dt)
}

/// Residual sum of squares of the least-squares quartic in time through the window's samples
/// (2·[`HALF`] of them) read with `k` frames dropped at its centre (the samples from HALF on `k`
/// frames later) and the samples `skip.0 .. skip.1` left out; infinite where the fit cannot be
/// made. Plain loops over fixed arrays: this runs for every sample of a record, in the page too.
fn rss_reading(phi: &[f64], k: usize, skip: (usize, usize)) -> f64 {
    const P: usize = 5;
    let mut a = [0.0f64; P * P];
    let mut b = [0.0f64; P];
    let mut pw = [[0.0f64; P]; 2 * HALF];
    for (j, row) in pw.iter_mut().enumerate() {
        let x = j as f64 - (HALF as f64 - 0.5) + if j >= HALF { k as f64 } else { 0.0 };
        let u = x / HALF as f64;
        *row = [1.0, u, u * u, u * u * u, u * u * u * u];
        if (skip.0..skip.1).contains(&j) || j >= phi.len() {
            continue;
        }
        for r in 0..P {
            b[r] += row[r] * phi[j];
            for c in 0..P {
                a[r * P + c] += row[r] * row[c];
            }
        }
    }
    let Some(coef) = super::lm::cholesky_solve(&a, &b, P) else { return f64::INFINITY };
    let mut rss = 0.0;
    for (j, row) in pw.iter().enumerate() {
        if (skip.0..skip.1).contains(&j) || j >= phi.len() {
            continue;
        }
        let f: f64 = row.iter().zip(&coef).map(|(p, c)| p * c).sum();
        rss += (phi[j] - f) * (phi[j] - f);
    }
    rss
}

/// One window's best reading of the clock, if it is a slip.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Slip {
    /// k frames dropped between the window's samples HALF − 1 and HALF.
    Dropped(usize),
    /// The window's samples from this position on, this many, are doubled frames.
    Doubled(usize, usize),
}

/// The reading of the window phi[i − 4 ..= i + 5] (a slip between i and i + 1), if a slip.
fn classify(phi: &[f64], sigma: f64) -> Option<Slip> {
    let rss0 = rss_reading(phi, 0, (0, 0));
    let mut best: Option<(f64, Slip)> = None;
    for k in 1..=MAX_RUN {
        let r = rss_reading(phi, k, (0, 0));
        if best.is_none_or(|(b, _)| r < b) {
            best = Some((r, Slip::Dropped(k)));
        }
    }
    // A doubled frame repeats the sample before it, within noise, and may repeat again (a run
    // of up to three): the run ends just before the gap or starts just after it (a doubled frame
    // read as a drop leaves samples a frame off, which leaving them out removes, so the two
    // readings are told apart).
    for len in 1..=MAX_RUN {
        for a in [HALF - len, HALF] {
            let repeats = (a..a + len).all(|j| (phi[j] - phi[a - 1]).abs() <= 4.0 * sigma);
            if a == 0 || !repeats {
                continue;
            }
            let r = rss_reading(phi, 0, (a, a + len));
            if best.is_none_or(|(b, _)| r < b) {
                best = Some((r, Slip::Doubled(a, len)));
            }
        }
    }
    best.filter(|(r, _)| rss0 - *r > MIN_GAIN_SIGMA2 * sigma * sigma && *r < MAX_RSS_SIGMA2 * sigma * sigma).map(|(_, s)| s)
}

/// The noise of a uniformly sampled record, rad, as a quartic over ten samples sees it: the
/// median residual of such fits over the record (every third window) on five degrees of freedom
/// (the median of χ²₅/5 is 0.87). A second-difference estimate ([`crate::fit::noise_rad`]) also
/// holds the swing's curvature at video rates, up to 5× the noise at 30 fps; this one does not
/// (a quartic misses a sine by 0.12 % of its amplitude at 24 samples a period). `None` for fewer
/// than 20 samples.
pub fn window_noise_rad(phi: &[f64]) -> Option<f64> {
    let n = phi.len();
    if n < 4 * HALF {
        return None;
    }
    let mut rss: Vec<f64> = Vec::with_capacity(n / 3 + 1);
    for a in (0..=n - 2 * HALF).step_by(3) {
        let r = rss_reading(&phi[a..a + 2 * HALF], 0, (0, 0));
        if r.is_finite() {
            rss.push(r);
        }
    }
    if rss.is_empty() {
        return None;
    }
    let mid = rss.len() / 2;
    let median = crate::order::kth(&mut rss, mid);
    Some((median / (5.0 * 0.87)).sqrt())
}

/// Dropped and doubled frames in a record `t` (s), `phi` (rad) of noise at most `sigma` (rad)
/// whose times are nominal; `None` when the times are not nominal or no slip is seen.
pub fn find_frame_slips(t: &[f64], phi: &[f64], sigma: f64) -> Option<FrameSlips> {
    let n = t.len().min(phi.len());
    let dt = nominal_interval(&t[..n])?;
    if n < 4 * HALF {
        return None;
    }
    // The noise as the windows see it ([`window_noise_rad`]); where the caller's is the smaller,
    // it is used.
    let sigma = window_noise_rad(&phi[..n]).map_or(sigma, |w| w.min(sigma)).max(1e-5);
    let mut doubled = vec![];
    let mut dropped = vec![];
    let mut i = HALF - 1;
    while i + HALF < n {
        // Only where the swing moves: a slip is invisible where it does not.
        let step = (phi[i + 1] - phi[i]).abs().max((phi[i] - phi[i - 1]).abs());
        if step > 3.0 * sigma
            && let Some(slip) = classify(&phi[i + 1 - HALF..=i + HALF], sigma)
        {
            match slip {
                Slip::Dropped(k) => dropped.push((i + 1, k)),
                Slip::Doubled(at, len) => doubled.extend((0..len).map(|j| i + 1 - HALF + at + j)),
            }
            i += HALF;
            continue;
        }
        i += 1;
    }
    if doubled.is_empty() && dropped.is_empty() {
        return None;
    }
    // A drop is seen where the swing moves at least `v_seen` a frame. Where the last swings move
    // slower than that over much of each half-swing, drops are found early in the record and
    // missed late: repairing only those would leave a clock that runs slow more and more as the
    // swing decays, which reads as an amplitude-dependent period (a hinge). The clock is then
    // left as it is and the drops only reported.
    let v_seen = (MIN_GAIN_SIGMA2 / rss_reading(&UNIT_STEP, 0, (0, 0))).sqrt() * sigma;
    let tail = &phi[n - (n / 7).max(2 * HALF)..n];
    let mut speeds: Vec<f64> = tail.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    let k95 = ((speeds.len() * 95) / 100).min(speeds.len() - 1);
    let v_end = crate::order::kth(&mut speeds, k95);
    let clock_repaired = dropped.is_empty() || v_seen <= SEEN_FRACTION * v_end;
    let mut t_s = t[..n].to_vec();
    if clock_repaired {
        let mut shift = 0.0;
        let mut next = dropped.iter().peekable();
        for (j, tj) in t_s.iter_mut().enumerate() {
            while let Some(&&(at, k)) = next.peek() {
                if at > j {
                    break;
                }
                shift += k as f64 * dt;
                next.next();
            }
            *tj += shift;
        }
    }
    Some(FrameSlips { t_s, doubled, dropped, frame_s: dt, clock_repaired })
}

/// A unit step between the window's halves: what a one-frame drop of a unit step per frame adds
/// to the no-slip residual is `rss_reading(&UNIT_STEP, 0, (0, 0))`.
const UNIT_STEP: [f64; 2 * HALF] = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0];

/// Drops are repaired only where a drop is seen at this fraction of the last swings' top speed
/// (over 80 % of a sinusoid's half-swing moves faster).
const SEEN_FRACTION: f64 = 0.3;

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1 Hz swing of 30° sampled at 30 fps, with the true times of the frames kept.
    fn swing(true_t: &[f64]) -> Vec<f64> {
        true_t.iter().map(|&t| 30f64.to_radians() * (std::f64::consts::TAU * t).cos()).collect()
    }

    #[test]
    fn dropped_and_doubled_frames_are_found_and_the_clock_repaired() {
        let dt = 1.0 / 30.0;
        // Frames 40 and 41 dropped (two at once), 100 dropped, 80 a copy of 79; the file's
        // times nominal.
        let frames: Vec<usize> = (0..200).filter(|f| ![40, 41, 100].contains(f)).collect();
        let true_t: Vec<f64> = frames.iter().map(|&f| f as f64 * dt).collect();
        let mut phi = swing(&true_t);
        let file_t: Vec<f64> = (0..frames.len()).map(|i| i as f64 * dt).collect();
        let d = frames.iter().position(|&f| f == 80).unwrap();
        phi[d] = phi[d - 1];
        let sigma = 0.02f64.to_radians();
        let mut seed = 11u64;
        for p in &mut phi {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *p += sigma * (((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5) * 12f64.sqrt();
        }
        let r = find_frame_slips(&file_t, &phi, sigma).expect("slips found");
        // Slips where the swing is slow cannot be seen; these are all at speed.
        assert_eq!(r.doubled, [d]);
        assert_eq!(r.dropped, [(40, 2), (98, 1)]);
        assert_eq!(r.dropped_frames(), 3);
        for (j, &tt) in true_t.iter().enumerate() {
            if j != d {
                assert!((r.t_s[j] - tt).abs() < 1e-9, "sample {j}: repaired {} s, true {tt} s", r.t_s[j]);
            }
        }
        let note = r.describe(&file_t);
        assert!(note.starts_with("frame clock repaired: 3 dropped frame(s) at t = 1.33, 3.27 s"), "{note}");
        assert!(note.contains("1 doubled frame(s) at t = 2.60 s: left out"), "{note}");
    }

    #[test]
    fn clean_and_real_clocks_are_left_alone() {
        let dt = 1.0 / 30.0;
        let t: Vec<f64> = (0..300).map(|i| i as f64 * dt).collect();
        let sigma = 0.05f64.to_radians();
        // Noise of 0.05° on a clean swing: nothing found.
        let mut phi = swing(&t);
        let mut seed = 7u64;
        for p in &mut phi {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *p += sigma * (((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5) * 12f64.sqrt();
        }
        assert_eq!(find_frame_slips(&t, &phi, sigma), None);
        // A record whose times say where the gap is: not nominal, not touched.
        let t_gap: Vec<f64> = (0..300).filter(|&i| i != 50).map(|i| i as f64 * dt).collect();
        assert_eq!(find_frame_slips(&t_gap, &swing(&t_gap), sigma), None);
        // Too short, or noise too large for any step: None, no panic.
        assert_eq!(find_frame_slips(&t[..5], &phi[..5], sigma), None);
        assert_eq!(find_frame_slips(&t, &phi, 1.0), None);
    }
}
