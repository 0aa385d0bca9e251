//! Half-swing analysis of a sampled angle record: zero crossings, extrema, amplitudes, periods and
//! oscillation centres, robust to noise and quantisation.
//!
//! A half-swing runs from one crossing of the oscillation centre to the next. Crossings are found
//! with hysteresis (the signal must leave a noise band before a new crossing counts) and placed by
//! linear interpolation; the extremum of each half-swing is the vertex of a least-squares parabola
//! through the samples near its largest |φ|, so that a 0.3° encoder step or 0.2° of noise does not
//! bias the amplitude.

use serde::Serialize;

use crate::order::kth;

/// One half-swing of a record.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HalfSwing {
    /// Time of the extremum, s.
    pub t_peak_s: f64,
    /// Angle at the extremum relative to the centre, rad (signed).
    pub peak_rad: f64,
    /// Time of the centre crossing that starts this half-swing, s.
    pub t_start_s: f64,
    /// Duration to the next centre crossing, s (NaN for the last, unfinished one).
    pub duration_s: f64,
    /// Mean of φ over the half-swing (its oscillation centre), rad.
    pub centre_rad: f64,
}

/// Noise level of a record from its second differences: σ ≈ std(Δ²φ)/√6 (exact for white noise
/// on a smooth signal sampled fast), rad.
///
/// A swing sampled coarsely (a 12 Hz video of a 0.8 s period: 10 frames a swing) has second
/// differences of its own, c·(φ − centre) with c = 4 sin²(ω·Δt/2) for a sinusoid at any sampling
/// rate, which can bury the noise and the swing with it. Below 14 samples a period (c > 0.2) they
/// are taken out by regressing Δ²φ on φ − centre, and the smaller of the two estimates is kept:
/// the residual of a white noise e is e₋ − (2 − c)e₀ + e₊, variance (2 + (2 − c)²)σ². (Above 14
/// samples a period the plain estimate still carries part of the curvature — about 10× the
/// corrected one on the 12 Hz Tracker records, 24 samples a period — and is kept as it is: every
/// band, tolerance and threshold of the diagnosis was set against it.)
pub fn noise_rad(phi: &[f64]) -> f64 {
    if phi.len() < 5 {
        return 0.0;
    }
    let d2: Vec<f64> = phi.windows(3).map(|w| w[0] - 2.0 * w[1] + w[2]).collect();
    // Median absolute deviation: robust to the few large second differences at turning points.
    let mad = |v: &mut Vec<f64>| {
        v.iter_mut().for_each(|x| *x = x.abs());
        let k = v.len() / 2;
        kth(v, k)
    };
    let plain = 1.4826 * mad(&mut d2.clone()) / 6f64.sqrt();
    let centre = median(phi);
    let x: Vec<f64> = phi[1..phi.len() - 1].iter().map(|p| p - centre).collect();
    let (sxx, sxy) = x.iter().zip(&d2).fold((0.0, 0.0), |(a, b), (x, d)| (a + x * x, b + x * d));
    let c = if sxx > 0.0 { (-sxy / sxx).clamp(0.0, 4.0) } else { 0.0 };
    let mut resid: Vec<f64> = x.iter().zip(&d2).map(|(x, d)| d + c * x).collect();
    let regressed = 1.4826 * mad(&mut resid) / (2.0 + (2.0 - c).powi(2)).sqrt();
    let white = if c > 0.2 { plain.min(regressed) } else { plain };
    // A quantised record (an encoder, a rounded export) moves in multiples of a step q: its noise
    // floor is then at least q/√12, which second differences (mostly 0 or ±q) underestimate.
    let mut steps: Vec<f64> = phi.windows(2).map(|w| (w[1] - w[0]).abs()).filter(|d| *d > 1e-12).collect();
    if steps.len() >= 10 {
        let k = steps.len() / 50;
        let q = kth(&mut steps, k);
        let on_lattice = steps.iter().filter(|d| {
            let k = *d / q;
            (k - k.round()).abs() < 0.05 * k.round().max(1.0)
        });
        if on_lattice.count() * 10 >= steps.len() * 9 {
            return white.max(q / 12f64.sqrt());
        }
    }
    white
}

/// Median of a slice (NaN-free).
pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    let n = s.len();
    let upper = kth(&mut s, n / 2);
    // After the selection the lower half holds the smaller values: its largest is the one below.
    if n % 2 == 1 { upper } else { 0.5 * (s[..n / 2].iter().copied().fold(f64::NEG_INFINITY, f64::max) + upper) }
}

/// Split a record into half-swings about `centre` (rad), with a hysteresis band `band` (rad).
pub fn half_swings(t: &[f64], phi: &[f64], centre: f64, band: f64) -> Vec<HalfSwing> {
    let n = t.len().min(phi.len());
    let mut crossings: Vec<(usize, f64)> = vec![]; // (index after the crossing, time)
    let mut state = 0i8; // −1 below the band, +1 above, 0 not yet known
    let mut last_out = 0usize;
    for i in 0..n {
        let x = phi[i] - centre;
        let s = if x > band {
            1
        } else if x < -band {
            -1
        } else {
            0
        };
        if s != 0 {
            if state != 0 && s != state {
                // The crossing lies between the last sample outside the band on the old side and
                // this one: find the sign change of x in between and interpolate.
                let mut j = last_out;
                while j + 1 < i && (phi[j + 1] - centre) * (state as f64) > 0.0 {
                    j += 1;
                }
                let (x0, x1) = (phi[j] - centre, phi[j + 1] - centre);
                let f = if x1 != x0 { (x0 / (x0 - x1)).clamp(0.0, 1.0) } else { 0.5 };
                crossings.push((j + 1, t[j] + f * (t[j + 1] - t[j])));
            }
            state = s;
            last_out = i;
        }
    }
    let mut out = vec![];
    // A leading partial half-swing (before the first crossing) is kept when it has a clear peak:
    // a release from rest starts at its extremum.
    let mut bounds: Vec<(usize, usize, f64)> = vec![];
    if let Some(&(i0, _)) = crossings.first() {
        bounds.push((0, i0, f64::NAN));
    } else if n > 0 {
        bounds.push((0, n, f64::NAN));
    }
    for k in 0..crossings.len() {
        let (i0, t0) = crossings[k];
        let i1 = crossings.get(k + 1).map(|c| c.0).unwrap_or(n);
        bounds.push((i0, i1, t0));
    }
    for (k, &(i0, i1, t0)) in bounds.iter().enumerate() {
        if i1 <= i0 + 1 {
            continue;
        }
        let seg = i0..i1;
        let (mut im, mut am) = (i0, 0.0f64);
        for i in seg.clone() {
            let a = (phi[i] - centre).abs();
            if a > am {
                am = a;
                im = i;
            }
        }
        // Parabola through the samples within the top part of the peak.
        let (tp, pp) = peak_vertex(t, phi, im, i0, i1, centre, band);
        let duration = if t0.is_nan() { f64::NAN } else { bounds.get(k + 1).map(|b| b.2 - t0).unwrap_or(f64::NAN) };
        let mean = phi[seg.clone()].iter().sum::<f64>() / (i1 - i0) as f64;
        // Skip a leading segment that is only noise (no swing yet).
        if t0.is_nan() && am <= 2.0 * band {
            continue;
        }
        out.push(HalfSwing { t_peak_s: tp, peak_rad: pp - centre, t_start_s: t0, duration_s: duration, centre_rad: mean });
    }
    out
}

/// Vertex of the least-squares parabola through the samples around `im` whose |φ − c| is within
/// the top 15 % (at least 3 samples, widened past quantisation plateaus); falls back to the sample.
fn peak_vertex(t: &[f64], phi: &[f64], im: usize, i0: usize, i1: usize, c: f64, band: f64) -> (f64, f64) {
    let a = (phi[im] - c).abs();
    let thresh = a - (0.15 * a).max(3.0 * band);
    let (mut lo, mut hi) = (im, im);
    while lo > i0 && (phi[lo - 1] - c).abs() >= thresh {
        lo -= 1;
    }
    while hi + 1 < i1 && (phi[hi + 1] - c).abs() >= thresh {
        hi += 1;
    }
    while hi - lo < 4 && (lo > i0 || hi + 1 < i1) {
        if lo > i0 {
            lo -= 1;
        }
        if hi + 1 < i1 {
            hi += 1;
        }
    }
    if hi - lo < 2 {
        return (t[im], phi[im]);
    }
    // Fit φ = p0 + p1·τ + p2·τ² with τ = t − t[im].
    let (mut s0, mut s1, mut s2, mut s3, mut s4, mut y0, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for i in lo..=hi {
        let x = t[i] - t[im];
        let y = phi[i];
        let x2 = x * x;
        s0 += 1.0;
        s1 += x;
        s2 += x2;
        s3 += x2 * x;
        s4 += x2 * x2;
        y0 += y;
        y1 += x * y;
        y2 += x2 * y;
    }
    let m = [[s0, s1, s2], [s1, s2, s3], [s2, s3, s4]];
    let Some(p) = solve3(m, [y0, y1, y2]) else { return (t[im], phi[im]) };
    if p[2] == 0.0 {
        return (t[im], phi[im]);
    }
    let xv = -p[1] / (2.0 * p[2]);
    // Accept the vertex only inside the fitted window and curving the right way.
    let (xl, xh) = (t[lo] - t[im], t[hi] - t[im]);
    let curving_right = (phi[im] - c).signum() * p[2] < 0.0;
    if xv >= xl && xv <= xh && curving_right { (t[im] + xv, p[0] + p[1] * xv + p[2] * xv * xv) } else { (t[im], phi[im]) }
}

/// Solve a 3×3 system by Cramer's rule; `None` if singular.
fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    if d.abs() < 1e-300 || !d.is_finite() {
        return None;
    }
    let mut x = [0.0; 3];
    for k in 0..3 {
        let mut mk = m;
        for r in 0..3 {
            mk[r][k] = b[r];
        }
        x[k] = det(&mk) / d;
    }
    Some(x)
}

/// Mean period from the half-swing durations, s (2 × mean half-period), or NaN.
pub fn mean_period_s(swings: &[HalfSwing]) -> f64 {
    let d: Vec<f64> = swings.iter().map(|s| s.duration_s).filter(|d| d.is_finite()).collect();
    if d.is_empty() { f64::NAN } else { 2.0 * d.iter().sum::<f64>() / d.len() as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn damped(n: usize, dt: f64, noise: f64) -> (Vec<f64>, Vec<f64>) {
        // A decaying cosine of period 1 s with deterministic pseudo-noise.
        let mut s = 12345u64;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let phi = t.iter().map(|&t| 0.5 * (-0.1 * t).exp() * (std::f64::consts::TAU * t).cos() + noise * rnd()).collect();
        (t, phi)
    }

    #[test]
    fn finds_periods_and_amplitudes_of_a_decaying_cosine() {
        let (t, phi) = damped(600, 1.0 / 60.0, 0.0);
        let sw = half_swings(&t, &phi, 0.0, 1e-4);
        assert!(sw.len() >= 19, "{}", sw.len());
        let per = mean_period_s(&sw);
        assert!((per - 1.0).abs() < 2e-3, "period {per}");
        // Peaks near t = k/2 with amplitude 0.5·e^(−0.1 t) (the vertex of a damped cosine sits a
        // hair before k/2).
        for s in &sw[1..6] {
            let expect = 0.5 * (-0.1 * s.t_peak_s).exp();
            assert!((s.peak_rad.abs() - expect).abs() < 2e-3, "{s:?} vs {expect}");
        }
        assert!(sw[0].t_start_s.is_nan() && sw[0].t_peak_s.abs() < 0.02, "release counted: {:?}", sw[0]);
    }

    #[test]
    fn noise_estimate_recovers_white_noise() {
        let (_, phi) = damped(3000, 1.0 / 240.0, 0.01);
        let sigma = noise_rad(&phi);
        let expected = 0.01 / 12f64.sqrt(); // uniform noise of width 0.01
        assert!((sigma / expected - 1.0).abs() < 0.2, "{sigma} vs {expected}");
        let (t, phi) = damped(3000, 1.0 / 240.0, 0.01);
        let sw = half_swings(&t, &phi, 0.0, 3.0 * sigma);
        assert!((mean_period_s(&sw) - 1.0).abs() < 5e-3);
    }

    #[test]
    fn a_coarsely_sampled_swing_is_not_taken_for_noise() {
        // Ten samples a period (a 12 Hz video of a 0.8 s pendulum): the second differences of
        // the swing itself are 0.38 of its amplitude, twenty times the noise.
        let (_, phi) = damped(200, 0.1, 0.02);
        let sigma = noise_rad(&phi);
        let expected = 0.02 / 12f64.sqrt();
        assert!((sigma / expected - 1.0).abs() < 0.35, "{sigma} vs {expected}");
        // Without the regression the estimate would be the swing's own curvature.
        let d2: Vec<f64> = phi.windows(3).map(|w| (w[0] - 2.0 * w[1] + w[2]).abs()).collect();
        let plain = 1.4826 * median(&d2) / 6f64.sqrt();
        assert!(plain > 3.0 * expected, "{plain} vs {expected}");
    }

    #[test]
    fn quantised_records_have_a_noise_floor() {
        // A slow sine rounded to 0.1° steps: second differences are mostly zero.
        let q = 0.1f64.to_radians();
        let phi: Vec<f64> = (0..5000).map(|i| ((0.5 * (i as f64 * 5e-5 * std::f64::consts::TAU).sin()) / q).round() * q).collect();
        let sigma = noise_rad(&phi);
        assert!((sigma / (q / 12f64.sqrt()) - 1.0).abs() < 0.2, "{sigma} vs {}", q / 12f64.sqrt());
    }

    #[test]
    fn degenerate_input_does_not_panic() {
        assert!(half_swings(&[], &[], 0.0, 0.0).is_empty());
        assert!(half_swings(&[0.0], &[1.0], 0.0, 0.0).len() <= 1);
        assert!(mean_period_s(&[]).is_nan());
        assert_eq!(noise_rad(&[1.0, 2.0]), 0.0);
    }
}
