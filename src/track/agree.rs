//! How far two records of the same swing agree: a video tracked here and the same video tracked
//! in Tracker or OpenCV, or a track and a sensor on the same pendulum (issue 15, "the track must
//! agree with an independent tracking of the same video").
//!
//! The two records rarely share a clock origin, a sign convention or a zero: Tracker counts from
//! its first frame, the page from the container's; one tool's φ is positive to the right, the
//! other's to the left; each fits its own pivot. So B is matched to A as
//!
//! ```text
//! φ_A(t) ≈ g · φ_B(t + τ) + c
//! ```
//!
//! with the time shift τ found by a search (the RMS over A's samples, B interpolated by a cubic,
//! on a grid of A's median step over ±`max_shift_s`, refined by golden section within a step),
//! and the gain g (its sign the convention; its size, ≠ 1, a scale or pivot difference) and the
//! offset c by least squares at each τ. What is left, RMS and worst, is the disagreement, set
//! beside each record's own noise ([`crate::fit::noise_rad`]). A second minimum at least half a
//! period away whose RMS is within 1.5× of the best means the shift is ambiguous by a swing (the
//! decay too slow to tell one swing from the next): that is said.

use crate::data::Measurement;
use crate::fit::noise_rad;
use crate::fit::slips::window_noise_rad;

/// What [`agree`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Agreement {
    /// Samples of A compared (those inside B's span after the shift; every `stride`-th of A's).
    pub samples: usize,
    /// A's samples are taken every this many (at most ~3000 are compared).
    pub stride: usize,
    /// The time span of A compared, s.
    pub span_s: (f64, f64),
    /// B's clock minus A's at the best match, s: φ_A(t) ≈ g·φ_B(t + τ) + c.
    pub time_shift_s: f64,
    /// The gain g (−1: the opposite sign convention).
    pub gain: f64,
    /// The offset c, degrees (the two zeros' difference).
    pub offset_deg: f64,
    /// RMS of φ_A − (g·φ_B + c) over the samples compared, degrees.
    pub rms_deg: f64,
    /// The largest |φ_A − (g·φ_B + c)|, degrees, and A's time there, s.
    pub worst_deg: (f64, f64),
    /// Each record's own noise, degrees.
    pub noise_a_deg: f64,
    pub noise_b_deg: f64,
    /// A's RMS about its mean, degrees (the swing's size, for scale).
    pub swing_rms_deg: f64,
    /// Another shift, at least half a period away, that matches within 1.5× the best RMS.
    pub ambiguous_shift_s: Option<f64>,
}

impl Agreement {
    /// The report in words.
    pub fn describe(&self) -> String {
        let noise = (self.noise_a_deg.powi(2) + self.noise_b_deg.powi(2)).sqrt();
        let verdict = if self.rms_deg <= 2.0 * noise {
            format!("they agree within their noise ({:.3}° combined)", noise)
        } else {
            format!("they differ by {:.1} × their combined noise ({:.3}°)", self.rms_deg / noise.max(1e-12), noise)
        };
        let convention = if self.gain < 0.0 { " (B's φ has the opposite sign)" } else { "" };
        let mut s = format!(
            "compared {} samples of A{} from t = {:.3} to {:.3} s: B's clock is {:+.4} s from A's; φ_A ≈ {:.4} · φ_B {:+.3}°{convention}; \
             the difference is {:.4}° RMS, {:.3}° at worst (A's t = {:.3} s), on a swing of {:.2}° RMS; noise: A {:.3}°, B {:.3}°: {verdict}",
            self.samples,
            if self.stride > 1 { format!(" (every {})", ordinal(self.stride)) } else { String::new() },
            self.span_s.0,
            self.span_s.1,
            self.time_shift_s,
            self.gain,
            self.offset_deg,
            self.rms_deg,
            self.worst_deg.0,
            self.worst_deg.1,
            self.swing_rms_deg,
            self.noise_a_deg,
            self.noise_b_deg
        );
        if (self.gain.abs() - 1.0).abs() > 0.01 {
            s.push_str(&format!("; the gain differs from 1 by {:.1} %: a different pivot or scale in one of them", 100.0 * (self.gain.abs() - 1.0)));
        }
        if let Some(t) = self.ambiguous_shift_s {
            s.push_str(&format!("; a shift of {t:+.4} s matches almost as well: the clocks may differ by a swing"));
        }
        s
    }
}

/// "2nd", "3rd", "4th", …
fn ordinal(k: usize) -> String {
    let suffix = match (k % 10, k % 100) {
        (1, 11) | (2, 12) | (3, 13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{k}{suffix}")
}

/// Cubic (four-point Lagrange) interpolation of (t, y) at `x`, t increasing, any spacing;
/// `None` outside. Linear interpolation would miss a 0.8 Hz swing by 0.14° between samples 40 ms
/// apart; the cubic by 10⁻³°.
fn interp(t: &[f64], y: &[f64], x: f64) -> Option<f64> {
    let n = t.len();
    if n < 4 || !(x >= t[0] && x <= t[n - 1]) {
        return None;
    }
    let j = t.partition_point(|&v| v <= x).clamp(2, n - 2);
    let idx = [j - 2, j - 1, j, j + 1];
    let mut v = 0.0;
    for &a in &idx {
        let mut w = 1.0;
        for &b in &idx {
            if a != b {
                let d = t[a] - t[b];
                if d == 0.0 {
                    return None;
                }
                w *= (x - t[b]) / d;
            }
        }
        v += w * y[a];
    }
    Some(v)
}

/// A record's noise, rad: the smaller of the two estimates.
fn noise_of(phi: &[f64]) -> f64 {
    let s = noise_rad(phi);
    window_noise_rad(phi).map_or(s, |w| w.min(s))
}

/// At shift τ: (samples, gain, offset rad, rms rad) of the least-squares match of A by B.
fn match_at(ta: &[f64], pa: &[f64], tb: &[f64], pb: &[f64], tau: f64) -> Option<(usize, f64, f64, f64)> {
    let (mut n, mut sx, mut sy, mut sxx, mut sxy, mut syy) = (0usize, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (&t, &y) in ta.iter().zip(pa) {
        if let Some(x) = interp(tb, pb, t + tau) {
            n += 1;
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
            syy += y * y;
        }
    }
    if n < 10 {
        return None;
    }
    let nf = n as f64;
    let vx = sxx - sx * sx / nf;
    if !(vx > 0.0) {
        return None;
    }
    let g = (sxy - sx * sy / nf) / vx;
    let c = (sy - g * sx) / nf;
    let rss = (syy - sy * sy / nf) - g * (sxy - sx * sy / nf);
    Some((n, g, c, (rss.max(0.0) / nf).sqrt()))
}

/// Match record `b` to record `a` (both angle records) over time shifts within ±`max_shift_s`.
/// `Err` with a message when either has no angle, or they do not overlap at any shift.
pub fn agree(a: &Measurement, b: &Measurement, max_shift_s: f64) -> Result<Agreement, String> {
    for (name, m) in [("A", a), ("B", b)] {
        if m.phi_rad.len() < 10 || m.phi_rad.len() != m.t_s.len() {
            return Err(format!("record {name} holds no angle column with at least 10 samples (an angular-velocity record cannot be compared here)"));
        }
    }
    if !(max_shift_s >= 0.0 && max_shift_s.is_finite()) {
        return Err(format!("the largest time shift {max_shift_s} s must be a finite number ≥ 0"));
    }
    // A's samples compared: at most ~3000, evenly.
    let stride = a.t_s.len().div_ceil(3000).max(1);
    let ta: Vec<f64> = a.t_s.iter().step_by(stride).copied().collect();
    let pa: Vec<f64> = a.phi_rad.iter().step_by(stride).copied().collect();
    let mut steps: Vec<f64> = a.t_s.windows(2).map(|w| w[1] - w[0]).collect();
    let mid = steps.len() / 2;
    let (_, step, _) = steps.select_nth_unstable_by(mid, f64::total_cmp);
    let step = step.max(1e-4);
    let k = (max_shift_s / step).ceil().min(200_000.0) as i64;
    let grid: Vec<(f64, f64)> = (-k..=k)
        .filter_map(|i| {
            let tau = i as f64 * step;
            // A match over fewer than a fifth of A's samples is not a match of the record.
            match_at(&ta, &pa, &b.t_s, &b.phi_rad, tau).filter(|m| m.0 * 5 >= ta.len()).map(|m| (tau, m.3))
        })
        .collect();
    let &(tau0, best) =
        grid.iter().min_by(|x, y| x.1.total_cmp(&y.1)).ok_or("the records do not overlap in time at any shift within the limit (give a larger --max-shift)")?;
    // Refined by a golden-section search over the grid step either side (the RMS is V-shaped
    // about a clean match, which a parabola through grid points misplaces).
    let cost = |x: f64| match_at(&ta, &pa, &b.t_s, &b.phi_rad, x).filter(|m| m.0 * 5 >= ta.len()).map_or(f64::INFINITY, |m| m.3);
    let (mut lo_t, mut hi_t) = (tau0 - step, tau0 + step);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi_t - r * (hi_t - lo_t), lo_t + r * (hi_t - lo_t));
    let (mut f1, mut f2) = (cost(x1), cost(x2));
    for _ in 0..40 {
        if f1 <= f2 {
            (hi_t, x2, f2) = (x2, x1, f1);
            x1 = hi_t - r * (hi_t - lo_t);
            f1 = cost(x1);
        } else {
            (lo_t, x1, f1) = (x1, x2, f2);
            x2 = lo_t + r * (hi_t - lo_t);
            f2 = cost(x2);
        }
    }
    let tau = if f1.min(f2) <= best { if f1 <= f2 { x1 } else { x2 } } else { tau0 };
    let (n, g, c, rms) = match_at(&ta, &pa, &b.t_s, &b.phi_rad, tau).ok_or("no match at the best shift")?;
    // The worst sample, on all of A.
    let mut worst = (0.0f64, f64::NAN);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (&t, &y) in a.t_s.iter().zip(&a.phi_rad) {
        if let Some(x) = interp(&b.t_s, &b.phi_rad, t + tau) {
            let e = (y - (g * x + c)).abs();
            if e > worst.0 {
                worst = (e, t);
            }
            (lo, hi) = (lo.min(t), hi.max(t));
        }
    }
    // A half period from A's zero crossings about its mean.
    let mean = pa.iter().sum::<f64>() / pa.len() as f64;
    let crossings = pa.windows(2).filter(|w| (w[0] - mean) * (w[1] - mean) < 0.0).count();
    let half_period = if crossings >= 2 { (ta[ta.len() - 1] - ta[0]) / crossings as f64 } else { f64::INFINITY };
    let ambiguous = grid
        .iter()
        .filter(|(t, r)| (t - tau).abs() >= 0.5 * half_period && *r <= 1.5 * rms.max(1e-12))
        .map(|(t, _)| *t)
        .min_by(|x, y| (x - tau).abs().total_cmp(&(y - tau).abs()));
    let swing = (pa.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / pa.len() as f64).sqrt();
    Ok(Agreement {
        samples: n,
        stride,
        span_s: (lo, hi),
        time_shift_s: tau,
        gain: g,
        offset_deg: c.to_degrees(),
        rms_deg: rms.to_degrees(),
        worst_deg: (worst.0.to_degrees(), worst.1),
        noise_a_deg: noise_of(&a.phi_rad).to_degrees(),
        noise_b_deg: noise_of(&b.phi_rad).to_degrees(),
        swing_rms_deg: swing.to_degrees(),
        ambiguous_shift_s: ambiguous,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::ImportReport;

    fn rec(t: Vec<f64>, phi: Vec<f64>) -> Measurement {
        Measurement { t_s: t, phi_rad: phi, omega_rad_s: vec![], report: ImportReport::default() }
    }

    /// A decaying 0.8 Hz swing.
    fn swing(t: f64) -> f64 {
        0.5 * (-0.05 * t).exp() * (std::f64::consts::TAU * 0.8 * t).cos()
    }

    #[test]
    fn a_shifted_flipped_offset_copy_is_matched() {
        let ta: Vec<f64> = (0..600).map(|i| i as f64 / 30.0).collect();
        let a = rec(ta.clone(), ta.iter().map(|&t| swing(t)).collect());
        // B: its clock 0.37 s ahead, the other sign, a zero 0.5° off, sampled at 25 fps.
        let tb: Vec<f64> = (0..560).map(|i| i as f64 / 25.0).collect();
        let b = rec(tb.clone(), tb.iter().map(|&t| -swing(t - 0.37) + 0.5f64.to_radians()).collect());
        let r = agree(&a, &b, 2.0).unwrap();
        assert!((r.time_shift_s - 0.37).abs() < 2e-3, "{r:?}");
        assert!((r.gain + 1.0).abs() < 1e-3, "{r:?}");
        assert!((r.offset_deg - 0.5).abs() < 0.02, "{r:?}");
        assert!(r.rms_deg < 0.02, "{r:?}");
        assert_eq!(r.ambiguous_shift_s, None, "{r:?}");
        let d = r.describe();
        assert!(d.contains("B's clock is +0.37") && d.contains("opposite sign") && d.contains("agree within their noise"), "{d}");
    }

    #[test]
    fn bad_input_gets_a_message() {
        let a = rec((0..50).map(|i| i as f64).collect(), vec![0.0; 50]);
        let b = rec(vec![0.0, 1.0], vec![0.0, 1.0]);
        assert!(agree(&a, &b, 1.0).unwrap_err().contains("record B holds no angle"));
        let far = rec((0..50).map(|i| 1000.0 + i as f64).collect(), (0..50).map(|i| (i as f64).sin()).collect());
        assert!(agree(&a, &far, 1.0).unwrap_err().contains("do not overlap"));
        assert!(agree(&a, &a, f64::NAN).unwrap_err().contains("finite"));
    }
}
