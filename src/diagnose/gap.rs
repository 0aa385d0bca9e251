//! Where the gap lies: per half-swing comparison of data and model, its decomposition into
//! period, decay, offset (and its trend: a drifting sensor zero) and start-up parts, and the
//! damping-law evidence of the data.

use serde::Serialize;

use crate::fit::{Fit, Prepared, Setup, half_swings, median};
use crate::model::Observable;

/// One half-swing, data against model.
#[derive(Clone, Debug, Serialize)]
pub struct SwingGap {
    /// Half-swing number from the start.
    pub index: usize,
    /// Time of the data's extremum, s.
    pub t_s: f64,
    /// Amplitudes about the centre, degrees.
    pub amp_data_deg: f64,
    /// Model amplitude, degrees.
    pub amp_model_deg: f64,
    /// Durations, s (NaN for an unfinished half-swing).
    pub half_period_data_s: f64,
    /// Model half-period, s.
    pub half_period_model_s: f64,
    /// Oscillation centres, degrees.
    pub centre_data_deg: f64,
    /// Model centre, degrees.
    pub centre_model_deg: f64,
}

/// The gap map and its decomposition.
#[derive(Clone, Debug, Serialize)]
pub struct Gap {
    /// Per half-swing.
    pub swings: Vec<SwingGap>,
    /// Mean (data − model)/model of the half-periods, percent, and its standard error.
    pub period_error_pct: f64,
    /// Standard error of `period_error_pct`.
    pub period_error_sigma_pct: f64,
    /// Trend of the period error, percent per cycle.
    pub period_trend_pct_per_cycle: f64,
    /// Mean amplitude mismatch ln(A_data/A_model) × 100, percent.
    pub amplitude_error_pct: f64,
    /// Decay mismatch: slope of ln(A_data/A_model) × 100 per cycle (negative: the data decay
    /// faster than the model).
    pub decay_mismatch_pct_per_cycle: f64,
    /// Standard error of `decay_mismatch_pct_per_cycle`.
    pub decay_mismatch_sigma: f64,
    /// Mean centre difference data − model, degrees (NaN, as its trend, for an angular-velocity
    /// record, whose angle is known only up to a constant).
    pub offset_deg: f64,
    /// Standard error of `offset_deg`.
    pub offset_sigma_deg: f64,
    /// Trend of the centre difference data − model over time, degrees per minute (a drifting
    /// sensor zero, `zero_drift`, makes it grow linearly); NaN with fewer than four pairs.
    pub offset_trend_deg_per_min: f64,
    /// Standard error of `offset_trend_deg_per_min`.
    pub offset_trend_sigma_deg_per_min: f64,
    /// An angular-velocity record's mean rate difference data − model over whole cycles, °/s
    /// (a gyroscope bias's signature; NaN for an angle record).
    pub rate_offset_deg_s: f64,
    /// Standard error of `rate_offset_deg_s` (from the scatter of the cycle means).
    pub rate_offset_sigma_deg_s: f64,
    /// RMS residual over the first full cycle, degrees (°/s for an angular-velocity record).
    pub startup_rms_deg: f64,
    /// RMS residual after the first cycle, degrees (°/s for an angular-velocity record).
    pub later_rms_deg: f64,
    /// The gap in words.
    pub summary: String,
}

/// Least-squares line y = a + b·x: (a, b, σ_a, σ_b).
pub fn line_fit(x: &[f64], y: &[f64]) -> (f64, f64, f64, f64) {
    let n = x.len().min(y.len());
    if n < 2 {
        let a = if n == 1 { y[0] } else { f64::NAN };
        return (a, 0.0, f64::INFINITY, f64::INFINITY);
    }
    let nf = n as f64;
    let mx = x[..n].iter().sum::<f64>() / nf;
    let my = y[..n].iter().sum::<f64>() / nf;
    let sxx: f64 = x[..n].iter().map(|v| (v - mx).powi(2)).sum();
    let sxy: f64 = x[..n].iter().zip(&y[..n]).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let a = my - b * mx;
    let rss: f64 = x[..n].iter().zip(&y[..n]).map(|(u, v)| (v - a - b * u).powi(2)).sum();
    let s2 = if n > 2 { rss / (nf - 2.0) } else { 0.0 };
    let sb = if sxx > 0.0 { (s2 / sxx).sqrt() } else { f64::INFINITY };
    let sa = (s2 * (1.0 / nf + mx * mx / sxx.max(1e-300))).sqrt();
    (a, b, sa, sb)
}

fn mean_and_se(v: &[f64]) -> (f64, f64) {
    let n = v.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (m, f64::INFINITY);
    }
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64;
    (m, (var / n as f64).sqrt())
}

/// The gap map of `data` against the fitted model `fit` (its angle for the swings; what was
/// fitted, the angle or the rate, for the residuals). `with_sensor_rms_deg`: where `fit` is the
/// model before the sensor's terms that the baseline holds, the baseline's RMS with them (the
/// misfit clause gives both, so that the report's two RMS figures are told apart).
pub fn gap_map(data: &Prepared, fit: &Fit, with_sensor_rms_deg: Option<f64>) -> Gap {
    let model = &fit.model_phi_rad[..];
    let rate_record = data.observable == Observable::AngularVelocity;
    let centre = median(&data.phi_rad);
    let band = (3.0 * data.noise_rad).max(1e-4);
    let d = half_swings(&data.t_s, &data.phi_rad, centre, band);
    let m = half_swings(&data.t_s, model, centre, band);
    let k = d.len().min(m.len());
    let swings: Vec<SwingGap> = (0..k)
        .map(|i| SwingGap {
            index: i,
            t_s: d[i].t_peak_s,
            amp_data_deg: d[i].peak_rad.abs().to_degrees(),
            amp_model_deg: m[i].peak_rad.abs().to_degrees(),
            half_period_data_s: d[i].duration_s,
            half_period_model_s: m[i].duration_s,
            centre_data_deg: d[i].centre_rad.to_degrees(),
            centre_model_deg: m[i].centre_rad.to_degrees(),
        })
        .collect();
    // Period: relative half-period errors, and their trend per full cycle.
    let (mut cyc, mut perr) = (vec![], vec![]);
    for s in &swings {
        if s.half_period_data_s.is_finite() && s.half_period_model_s.is_finite() && s.half_period_model_s > 0.0 {
            cyc.push(s.index as f64 / 2.0);
            perr.push((s.half_period_data_s / s.half_period_model_s - 1.0) * 100.0);
        }
    }
    let (period_error_pct, period_error_sigma_pct) = mean_and_se(&perr);
    let (_, period_trend, _, _) = line_fit(&cyc, &perr);
    // Amplitude: ln(A_data/A_model), skipping swings lost in the noise.
    let (mut ac, mut ae) = (vec![], vec![]);
    for s in &swings {
        if s.amp_data_deg > 3.0 * band.to_degrees() && s.amp_model_deg > 0.0 {
            ac.push(s.index as f64 / 2.0);
            ae.push((s.amp_data_deg / s.amp_model_deg).ln() * 100.0);
        }
    }
    let (amp0, decay, _, decay_sigma) = line_fit(&ac, &ae);
    let amplitude_error_pct = if ae.is_empty() { f64::NAN } else { ae.iter().sum::<f64>() / ae.len() as f64 };
    let _ = amp0;
    // Offset: centres of complete half-swings (pairs of half-swings balance the asymmetry).
    let offs: Vec<f64> =
        swings.windows(2).map(|w| 0.5 * (w[0].centre_data_deg + w[1].centre_data_deg) - 0.5 * (w[0].centre_model_deg + w[1].centre_model_deg)).collect();
    let (offset_deg, offset_sigma_deg) = if rate_record { (f64::NAN, f64::NAN) } else { mean_and_se(&offs) };
    // Its trend: a line through the pair centres against the pairs' mean time.
    let offs_t: Vec<f64> = swings.windows(2).map(|w| 0.5 * (w[0].t_s + w[1].t_s)).collect();
    let (offset_trend_deg_per_min, offset_trend_sigma_deg_per_min) = if offs.len() >= 4 && !rate_record {
        let (_, b, _, sb) = line_fit(&offs_t, &offs);
        (b * 60.0, sb * 60.0)
    } else {
        (f64::NAN, f64::INFINITY)
    };
    // Start-up: residual over the first cycle against the rest.
    let t_cycle = data.t_s[0] + 2.0 * swings.get(1).map(|s| s.half_period_data_s).filter(|x| x.is_finite()).unwrap_or(0.5);
    let (mut s1, mut n1, mut s2, mut n2) = (0.0, 0usize, 0.0, 0usize);
    for ((&t, &d), &m) in data.t_s.iter().zip(data.observed()).zip(&fit.model_observed) {
        let r = (d - m).powi(2);
        if t <= t_cycle {
            s1 += r;
            n1 += 1;
        } else {
            s2 += r;
            n2 += 1;
        }
    }
    let startup_rms_deg = if n1 > 0 { (s1 / n1 as f64).sqrt().to_degrees() } else { f64::NAN };
    let later_rms_deg = if n2 > 0 { (s2 / n2 as f64).sqrt().to_degrees() } else { f64::NAN };
    // A rate record's mean rate residual, cycle by cycle (from one data turning point to the one
    // two half-swings later: whole cycles, where the swing itself averages out).
    let (rate_offset_deg_s, rate_offset_sigma_deg_s) = if rate_record {
        let cycle_means: Vec<f64> = swings
            .windows(3)
            .step_by(2)
            .filter_map(|w| {
                let (a, b) = (data.t_s.partition_point(|&t| t < w[0].t_s), data.t_s.partition_point(|&t| t < w[2].t_s));
                (b > a + 2).then(|| (a..b).map(|i| data.rate_rad_s[i] - fit.model_observed[i]).sum::<f64>() / (b - a) as f64)
            })
            .collect();
        let (m, se) = mean_and_se(&cycle_means);
        (m.to_degrees(), se.to_degrees())
    } else {
        (f64::NAN, f64::NAN)
    };
    let u = data.unit_deg();

    let mut words = vec![];
    if period_error_pct.is_finite() && period_error_pct.abs() > 2.0 * period_error_sigma_pct && period_error_pct.abs() > 0.05 {
        let trend_sig = period_trend.abs() > 0.05 && period_error_sigma_pct.is_finite();
        words.push(format!(
            "measured period {:.2} % {} than the model's{}",
            period_error_pct.abs(),
            if period_error_pct < 0.0 { "shorter" } else { "longer" },
            if trend_sig { format!(", changing by {period_trend:+.2} % per cycle") } else { " from the first cycle on".into() }
        ));
    } else {
        words.push(format!("no period error beyond its uncertainty (± {:.2} %)", 2.0 * period_error_sigma_pct));
    }
    // Swing by swing, the amplitude data − model, degrees (where the swing is above the noise).
    let amp_gaps: Vec<(f64, f64)> = swings
        .iter()
        .filter(|s| s.amp_data_deg > 3.0 * band.to_degrees() && s.amp_model_deg > 0.0)
        .map(|s| (s.t_s, s.amp_data_deg - s.amp_model_deg))
        .collect();
    let amp_gap_rms = (amp_gaps.iter().map(|g| g.1 * g.1).sum::<f64>() / amp_gaps.len().max(1) as f64).sqrt();
    let noise_deg = data.fit_noise.to_degrees();
    let misfit = super::MISFIT_RATIO * noise_deg;
    if decay.is_finite() && decay.abs() > 2.0 * decay_sigma && decay.abs() > 0.2 {
        words.push(format!("measured amplitude decays {} than the model's by {:.2} % per cycle", if decay < 0.0 { "faster" } else { "slower" }, decay.abs()));
    } else if amp_gap_rms > misfit && !rate_record {
        let worst = amp_gaps.iter().copied().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())).unwrap_or((f64::NAN, f64::NAN));
        words.push(format!(
            "measured amplitudes depart from the model's swing by swing without a steady rate (RMS {amp_gap_rms:.3}°, {:+.3}° at t = {:.1} s, against {noise_deg:.3}° of noise): the decay has another shape, another damping law",
            worst.1, worst.0
        ));
    } else {
        words.push(format!(
            "no decay mismatch beyond its uncertainty (± {:.2} % per cycle), swing amplitudes within {amp_gap_rms:.3}° RMS of the model's",
            2.0 * decay_sigma
        ));
    }
    if offset_deg.is_finite() && offset_deg.abs() > 2.0 * offset_sigma_deg && offset_deg.abs() > 0.5 * band.to_degrees() {
        words.push(format!("oscillation centre offset by {offset_deg:+.3}°"));
    }
    // The drift is stated, not its cause: a sensor zero that moves and a rest position that
    // shifts (a pivot that creeps, a camera that turns) draw the same line, and whether the
    // record needs a zero drift is the sensor rule's to say (the report's sensor line).
    if offset_trend_deg_per_min.is_finite() && offset_trend_deg_per_min.abs() > 3.0 * offset_trend_sigma_deg_per_min {
        words.push(format!("oscillation centre drifting by {offset_trend_deg_per_min:+.3}° per minute (± {offset_trend_sigma_deg_per_min:.3})"));
    }
    if rate_offset_deg_s.is_finite() && rate_offset_deg_s.abs() > 3.0 * rate_offset_sigma_deg_s {
        words.push(format!("measured rate {rate_offset_deg_s:+.3}°/s (± {rate_offset_sigma_deg_s:.3}) off the model's over whole cycles: a gyroscope bias"));
    }
    if startup_rms_deg.is_finite() && later_rms_deg.is_finite() && startup_rms_deg > 2.0 * later_rms_deg && startup_rms_deg > 3.0 * data.fit_noise.to_degrees()
    {
        words.push(format!("start-up misfit: first-cycle RMS {startup_rms_deg:.3}{u} against {later_rms_deg:.3}{u} later"));
    }
    // Whatever the clauses found, the whole record's misfit is stated when it is one.
    let rms_deg = fit.rms_rad.to_degrees();
    if rms_deg > misfit {
        let with = with_sensor_rms_deg.map(|r| format!(" (before the sensor's terms; with them the baseline leaves {r:.3}{u})")).unwrap_or_default();
        words.push(format!("the model leaves {rms_deg:.3}{u} RMS against {noise_deg:.3}{u} of noise over the record{with}"));
    }
    Gap {
        swings,
        period_error_pct,
        period_error_sigma_pct,
        period_trend_pct_per_cycle: period_trend,
        amplitude_error_pct,
        decay_mismatch_pct_per_cycle: decay,
        decay_mismatch_sigma: decay_sigma,
        offset_deg,
        offset_sigma_deg,
        offset_trend_deg_per_min,
        offset_trend_sigma_deg_per_min,
        rate_offset_deg_s,
        rate_offset_sigma_deg_s,
        startup_rms_deg,
        later_rms_deg,
        summary: words.join("; "),
    }
}

/// Damping-law evidence: the per-half-swing decrement ΔA regressed on the mean amplitude Ā,
/// ΔA = a₀ + a₁·Ā + a₂·Ā² (radians). a₀: Coulomb friction; a₁: viscous damping; a₂: quadratic drag.
#[derive(Clone, Debug, Serialize)]
pub struct DampingEvidence {
    /// Coefficients [a₀ rad, a₁ 1, a₂ 1/rad].
    pub coef: [f64; 3],
    /// Their standard errors.
    pub sigma: [f64; 3],
    /// Half-swings used.
    pub n: usize,
    /// a₂ predicted by the baseline model, (4/3)·k with k from its C.
    pub a2_baseline: f64,
    /// Friction torque implied by a₀, N·m (a₀ = 2τ_f/(m·g·L/2)).
    pub coulomb_nm: f64,
    /// Viscous coefficient implied by a₁, N·m·s/rad (a₁ = πβ/(2Jω)).
    pub viscous_nms: f64,
    /// The evidence in words.
    pub summary: String,
}

/// Regress decrements on amplitude.
pub fn damping_evidence(data: &Prepared, setup: &Setup) -> DampingEvidence {
    let (xs, ys) = decrements(data);
    let p = &setup.params;
    let k_model = (1.0 + p.interaction_c) * p.width_m * p.density_kg_m3 * 3.0 * p.length_m.powi(2) / (4.0 * p.mass_kg);
    let a2_baseline = 4.0 / 3.0 * k_model;
    let kg = setup.gravity_stiffness();
    let j = setup.plate_inertia();
    let omega = (kg / j).sqrt();
    let n = xs.len();
    let (coef, sigma) = if n >= 4 { quadratic_fit(&xs, &ys) } else { ([f64::NAN; 3], [f64::INFINITY; 3]) };
    let coulomb_nm = coef[0] * kg / 2.0;
    let viscous_nms = coef[1] * 2.0 * j * omega / std::f64::consts::PI;
    let summary = if n < 4 {
        format!("too few half-swings ({n} decrements) to regress the decrement on amplitude")
    } else {
        format!("{}; the baseline's drag predicts a₂ = {a2_baseline:.3}", damping_words(&coef, &sigma, &xs))
    };
    DampingEvidence { coef, sigma, n, a2_baseline, coulomb_nm, viscous_nms, summary }
}

/// A regressed loss term is resolved where it lies more than 2σ above zero: the one rule of the
/// damping-law words ([`damping_words`]) and of the loss budget's ([`super::loss::loss_budget`]).
pub(crate) fn resolved(value: f64, sigma: f64) -> bool {
    value.is_finite() && value > 2.0 * sigma
}

/// The damping-law evidence in words, from the regression's coefficients and their standard
/// errors (ΔA = a₀ + a₁·Ā + a₂·Ā², over the mean amplitudes `amps_rad`). The rule: a term is
/// resolved where it lies more than 2σ above zero, and only resolved terms name a law. A term
/// more than 2σ below zero is no damping law (every law takes energy out): the three terms are
/// then trading against each other over the amplitudes there are, and the regression cannot
/// tell the laws apart. Where none is resolved, the words say over how many decrements and
/// which amplitudes, not why.
fn damping_words(coef: &[f64; 3], sigma: &[f64; 3], amps_rad: &[f64]) -> String {
    let above = |i: usize| resolved(coef[i], sigma[i]);
    let below = |i: usize| resolved(-coef[i], sigma[i]);
    let name = ["constant (Coulomb friction)", "linear (viscous damping)", "quadratic (the paper's drag)"];
    let mut parts = vec![];
    for i in 0..3 {
        let verdict = if above(i) {
            "significant"
        } else if below(i) {
            "significantly below zero"
        } else {
            "not significant"
        };
        parts.push(format!("{} term {verdict} ({:.2e} ± {:.1e})", name[i], coef[i], sigma[i]));
    }
    let law = if (0..3).any(below) {
        "the three-term regression trades its terms against each other (a term below zero is no damping law): it cannot tell the laws apart here".to_string()
    } else {
        match (above(0), above(1), above(2)) {
            (false, false, true) => "only the quadratic (drag) term is resolved".to_string(),
            (true, false, false) => "only the constant term is resolved: a constant loss per swing, as dry friction gives".to_string(),
            (false, true, false) => "only the linear term is resolved: a constant fraction per swing, as viscous damping gives".to_string(),
            (false, false, false) => {
                let (lo, hi) = amps_rad.iter().fold((f64::INFINITY, 0.0_f64), |(l, h), &a| (l.min(a), h.max(a)));
                format!("no term is resolved ({} decrements at amplitudes {:.1}–{:.1}°)", amps_rad.len(), lo.to_degrees(), hi.to_degrees())
            }
            _ => "more than one damping law is at work".to_string(),
        }
    };
    format!("{law}; {}", parts.join(", "))
}

/// The decrements of a record: per pair of consecutive amplitudes (half the peak-to-peak swing
/// between consecutive extrema, free of any offset of the centre, which would make one-sided
/// amplitudes alternate; only those above the noise) their mean Ā and their difference ΔA, rad.
pub fn decrements(data: &Prepared) -> (Vec<f64>, Vec<f64>) {
    let centre = median(&data.phi_rad);
    let band = (3.0 * data.noise_rad).max(1e-4);
    let sw = half_swings(&data.t_s, &data.phi_rad, centre, band);
    let peaks: Vec<f64> = sw.iter().map(|s| s.peak_rad + centre).collect();
    let amps: Vec<f64> = peaks.windows(2).map(|w| 0.5 * (w[0] - w[1]).abs()).filter(|a| *a > 3.0 * band).collect();
    amps.windows(2).map(|w| (0.5 * (w[0] + w[1]), w[0] - w[1])).unzip()
}

/// Least-squares fit of y on the basis functions `basis` (each x ↦ value): coefficients and
/// standard errors; `None` when singular or fewer points than unknowns + 1.
pub fn basis_fit(x: &[f64], y: &[f64], basis: &[fn(f64) -> f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    let q = basis.len();
    if x.len() <= q {
        return None;
    }
    let mut a = vec![0.0; q * q];
    let mut b = vec![0.0; q];
    for (&xi, &yi) in x.iter().zip(y) {
        let r: Vec<f64> = basis.iter().map(|f| f(xi)).collect();
        for i in 0..q {
            b[i] += r[i] * yi;
            for j in 0..q {
                a[i * q + j] += r[i] * r[j];
            }
        }
    }
    let c = crate::fit::lm::cholesky_solve(&a, &b, q)?;
    let rss: f64 = x.iter().zip(y).map(|(&xi, &yi)| (yi - basis.iter().zip(&c).map(|(f, c)| c * f(xi)).sum::<f64>()).powi(2)).sum();
    let s2 = rss / (x.len() - q) as f64;
    let inv = crate::fit::lm::spd_inverse(&a, q)?;
    Some((c, (0..q).map(|i| (s2 * inv[i * q + i]).max(0.0).sqrt()).collect()))
}

/// Least-squares quadratic y = c₀ + c₁x + c₂x² with standard errors.
fn quadratic_fit(x: &[f64], y: &[f64]) -> ([f64; 3], [f64; 3]) {
    let mut a = [0.0; 9];
    let mut b = [0.0; 3];
    for (&xi, &yi) in x.iter().zip(y) {
        let r = [1.0, xi, xi * xi];
        for i in 0..3 {
            b[i] += r[i] * yi;
            for j in 0..3 {
                a[i * 3 + j] += r[i] * r[j];
            }
        }
    }
    let Some(c) = crate::fit::lm::cholesky_solve(&a, &b, 3) else { return ([f64::NAN; 3], [f64::INFINITY; 3]) };
    let rss: f64 = x.iter().zip(y).map(|(&xi, &yi)| (yi - c[0] - c[1] * xi - c[2] * xi * xi).powi(2)).sum();
    let s2 = rss / (x.len() as f64 - 3.0).max(1.0);
    let inv = crate::fit::lm::spd_inverse(&a, 3);
    let sig = match inv {
        Some(inv) => [(s2 * inv[0]).sqrt(), (s2 * inv[4]).sqrt(), (s2 * inv[8]).sqrt()],
        None => [f64::INFINITY; 3],
    };
    ([c[0], c[1], c[2]], sig)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_fit_recovers_a_line() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [1.0, 3.0, 5.0, 7.0];
        let (a, b, _, sb) = line_fit(&x, &y);
        assert!((a - 1.0).abs() < 1e-12 && (b - 2.0).abs() < 1e-12 && sb < 1e-9);
    }

    /// Only a term resolved above zero names a law; one below zero says the terms trade off.
    #[test]
    fn damping_words_follow_the_coefficients_signs() {
        let amps = [0.2, 0.5, 1.0];
        let words = |coef: [f64; 3], sigma: [f64; 3]| damping_words(&coef, &sigma, &amps);
        // The 90° arm's regression: all three beyond 2σ, the linear one negative.
        let traded = words([0.443, -0.789, 0.400], [0.089, 0.16, 0.067]);
        assert!(traded.starts_with("the three-term regression trades its terms") && !traded.contains("more than one"), "{traded}");
        assert!(traded.contains("linear (viscous damping) term significantly below zero"), "{traded}");
        assert!(words([0.01, 0.02, 0.4], [0.001, 0.005, 0.05]).starts_with("more than one damping law is at work"));
        assert!(words([0.0, 0.001, 0.05], [0.01, 0.01, 0.01]).starts_with("only the quadratic (drag) term is resolved"));
        assert!(words([0.03, 0.0, 0.0], [0.01, 0.01, 0.01]).starts_with("only the constant term is resolved"));
        assert!(words([0.0, 0.03, 0.0], [0.01, 0.01, 0.01]).starts_with("only the linear term is resolved"));
        let none = words([0.001, 0.001, 0.001], [0.01, 0.01, 0.01]);
        assert!(none.starts_with("no term is resolved (3 decrements at amplitudes 11.5–57.3°)"), "{none}");
    }

    #[test]
    fn quadratic_fit_recovers_coefficients() {
        let x: Vec<f64> = (0..10).map(|i| 0.05 + 0.05 * i as f64).collect();
        let y: Vec<f64> = x.iter().map(|x| 0.002 + 0.01 * x + 0.6 * x * x).collect();
        let (c, _) = quadratic_fit(&x, &y);
        assert!((c[0] - 0.002).abs() < 1e-9 && (c[1] - 0.01).abs() < 1e-8 && (c[2] - 0.6).abs() < 1e-7, "{c:?}");
    }
}
