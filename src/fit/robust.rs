//! A fit that cannot lose the swing: start values measured from the swings, a window that grows
//! only while the model's phase stays locked to the data, and a phase check over the whole record.
//!
//! Why not fit the whole record at once: the residual of an oscillation is a periodic function
//! of the period, so single shooting over N cycles from a period that is off by more than
//! ~1/(2N) falls into a local minimum a whole cycle away (seen on 170-cycle Tracker records:
//! RMS 40° on swings of 80°). Multiple shooting (a start state per segment, [`super::shooting`])
//! removes that too, and is what these fits are checked against (`diagnose::audit`); the growing
//! window costs about 1.7 × one fit of the whole record (the windows grow geometrically), and each
//! window starts from a solution whose period error is ~1/window, which keeps the next,
//! 2.5 × longer window inside the basin of the right minimum.
//!
//! Start values: the natural frequency from every half-period against its amplitude, through
//! the exact pendulum period T(A) = 4K(sin(A/2))/ω_n (so an 80° release, 13 % slower than a small
//! swing, does not bias it); the drag factor from the decay of 1/A.
//!
//! The check ([`phase_check`]): every centre crossing of the data, matched in order with the
//! model's, must lie within a tenth of a period of it, over every half-swing whose amplitude is
//! well above the noise. A fit that fails it is not a baseline.

use serde::Serialize;

use super::{Fit, FitError, Free, Prepared, Setup, fit_with, half_swings, lm::LmOptions, median};
use crate::model::{Initial, Params};

use crate::trig;

/// Largest crossing-time error accepted by the phase check, in periods.
pub const MAX_PHASE_ERROR_PERIODS: f64 = 0.1;
/// Optimiser settings of every fit in a diagnosis, and of the comparison's best fit of C: the
/// relative cost change of 1e-5 that stops it moves a BIC by about n·1e-5, far below any
/// threshold used.
pub const FIT_OPTIONS: LmOptions = LmOptions { max_iter: 25, ftol: 1e-5, xtol: 1e-8, fd_step: 1e-5, covariance: true };
/// The first window, in (estimated) periods.
pub const FIRST_WINDOW_PERIODS: f64 = 2.0;
/// Each window is this many times the last.
pub const WINDOW_GROWTH: f64 = 2.5;

/// Complete elliptic integral of the first kind K(k), by the arithmetic–geometric mean.
pub fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).max(0.0).sqrt());
    for _ in 0..30 {
        let (an, bn) = (0.5 * (a + b), (a * b).sqrt());
        a = an;
        b = bn;
        if (a - b).abs() < 1e-15 * a {
            break;
        }
    }
    std::f64::consts::FRAC_PI_2 / a
}

/// Period of an undamped pendulum of small-angle frequency `omega_n` at amplitude `amp_rad`, s.
pub fn pendulum_period_s(omega_n: f64, amp_rad: f64) -> f64 {
    4.0 * elliptic_k(trig::sin(0.5 * amp_rad)) / omega_n
}

/// What the swings say before any fit.
#[derive(Clone, Debug, Serialize)]
pub struct SwingStart {
    /// Small-angle natural frequency, rad/s (median over half-swings of 2K(sin(A/2))/H).
    pub omega_n_rad_s: f64,
    /// Its scatter (median absolute deviation), rad/s.
    pub omega_n_scatter: f64,
    /// Period at the first amplitude, s.
    pub first_period_s: f64,
    /// Half-swings used.
    pub half_swings: usize,
}

/// ω_n from half-periods against amplitude. `None` when no complete half-swing stands above the
/// noise.
pub fn swing_start(data: &Prepared) -> Option<SwingStart> {
    let centre = median(&data.phi_rad);
    let band = (3.0 * data.noise_rad).max(1e-4);
    let sw = half_swings(&data.t_s, &data.phi_rad, centre, band);
    let mut w: Vec<f64> = vec![];
    let mut first_amp = f64::NAN;
    for s in &sw {
        let a = s.peak_rad.abs();
        if first_amp.is_nan() && a > 5.0 * band {
            first_amp = a;
        }
        if s.duration_s.is_finite() && s.duration_s > 0.0 && a > 5.0 * band && a < 3.0 {
            w.push(2.0 * elliptic_k(trig::sin(0.5 * a)) / s.duration_s);
        }
    }
    if w.is_empty() {
        return None;
    }
    let m = median(&w);
    let dev: Vec<f64> = w.iter().map(|x| (x - m).abs()).collect();
    Some(SwingStart { omega_n_rad_s: m, omega_n_scatter: median(&dev), first_period_s: pendulum_period_s(m, first_amp), half_swings: w.len() })
}

/// The phase check of a model against the data.
#[derive(Clone, Debug, Serialize)]
pub struct PhaseCheck {
    /// True when every checked crossing is within [`MAX_PHASE_ERROR_PERIODS`].
    pub passed: bool,
    /// The largest crossing-time error, periods.
    pub max_error_periods: f64,
    /// Where it occurred (data time), s.
    pub at_t_s: f64,
    /// Turning points compared (the JSON name is kept from when centre crossings were compared).
    pub crossings_checked: usize,
    /// Data crossings without a model partner (the model stopped or ran ahead), among those
    /// checked.
    pub unmatched: usize,
    /// The check in words.
    pub summary: String,
}

/// Compare the turning points of data and model (matched in order, half-swing by half-swing)
/// over the half-swings whose data amplitude exceeds 5 × the noise band. `period_s` scales the
/// errors. `model` is the model's counterpart of what was fitted ([`crate::fit::Fit::model_observed`]):
/// for an angular-velocity record the extrema compared are the rate's (the passes through the
/// bottom), measured directly rather than through the analysis angle.
pub fn phase_check(data: &Prepared, model: &[f64], period_s: f64) -> PhaseCheck {
    let band = (3.0 * data.fit_noise).max(1e-4);
    let observed = data.observed();
    let d = half_swings(&data.t_s, observed, median(observed), band);
    let m = half_swings(&data.t_s, model, median(model), band);
    // Turning-point times of every half-swing after the first (a drifting zero moves the centre
    // crossings of small swings, not their turning points), with the half-swing's amplitude.
    let dc: Vec<(f64, f64)> = d.iter().filter(|s| s.t_start_s.is_finite()).map(|s| (s.t_peak_s, s.peak_rad.abs())).collect();
    let d_side: Vec<bool> = d.iter().filter(|s| s.t_start_s.is_finite()).map(|s| s.peak_rad > 0.0).collect();
    let mc: Vec<f64> = m.iter().filter(|s| s.t_start_s.is_finite()).map(|s| s.t_peak_s).collect();
    let m_side: Vec<bool> = m.iter().filter(|s| s.t_start_s.is_finite()).map(|s| s.peak_rad > 0.0).collect();
    // Matched in order (so that a slip by a whole cycle shows), from the model turning point
    // nearest the data's first: where the record starts at rest (a rate record's release, ω = 0)
    // the noise decides whether a first short half-swing is seen, in the data or in the model.
    // Only onto a turning point on the same side: a model half a period off is never re-paired.
    let shift = match (dc.first(), mc.len()) {
        (Some(&(t0, _)), k) if k > 1 && (mc[1] - t0).abs() < (mc[0] - t0).abs() && m_side[1] == d_side[0] => 1isize,
        (Some(&(t0, _)), _)
            if dc.len() > 1
                && d_side[1] == m_side.first().copied().unwrap_or(!d_side[1])
                && mc.first().is_some_and(|&m0| (dc[1].0 - m0).abs() < (t0 - m0).abs()) =>
        {
            -1
        }
        _ => 0,
    };
    // A data turning point less than a quarter period before the record's end may belong to a
    // half-swing the record cuts short, whose model partner falls after the last sample.
    let t_end = data.t_s.last().copied().unwrap_or(f64::NAN);
    let (mut worst, mut at, mut checked, mut unmatched) = (0.0f64, f64::NAN, 0usize, 0usize);
    for (i, &(t, a)) in dc.iter().enumerate() {
        if a < 5.0 * band || t > t_end - 0.25 * period_s {
            continue;
        }
        let Some(j) = (i as isize + shift).try_into().ok() else { continue };
        checked += 1;
        match mc.get::<usize>(j) {
            Some(&tm) => {
                // A partner on the other side is half a period off, whatever its time says (a
                // model in antiphase turns at the same instants).
                let e = ((t - tm) / period_s).abs().max(if m_side[j] == d_side[i] { 0.0 } else { 0.5 });
                if e > worst {
                    worst = e;
                    at = t;
                }
            }
            None => {
                unmatched += 1;
                if at.is_nan() || worst < 1.0 {
                    worst = worst.max(1.0);
                    at = t;
                }
            }
        }
    }
    let passed = checked > 0 && worst <= MAX_PHASE_ERROR_PERIODS && unmatched == 0;
    let summary = if checked == 0 {
        "no swing stands above the noise: the phase cannot be checked".to_string()
    } else if passed {
        format!("phase locked: {checked} turning points, the largest off by {:.3} of a period (limit {MAX_PHASE_ERROR_PERIODS})", worst)
    } else if unmatched > 0 {
        format!(
            "phase lost: {unmatched} of {checked} turning points of the data have no model partner (the model stops or runs ahead), first trouble at t = {at:.2} s"
        )
    } else {
        format!(
            "phase lost: a turning point at t = {at:.2} s is off by {worst:.2} of a period (limit {MAX_PHASE_ERROR_PERIODS}); {checked} turning points checked"
        )
    };
    PhaseCheck { passed, max_error_periods: worst, at_t_s: at, crossings_checked: checked, unmatched, summary }
}

/// The data up to time `t_end_s` (at least 20 samples).
pub fn window(p: &Prepared, t_end_s: f64) -> Prepared {
    let k = p.t_s.partition_point(|&t| t <= t_end_s).max(20).min(p.t_s.len());
    p.prefix(k)
}

/// A fit of the whole record by growing windows, with its phase check.
#[derive(Clone, Debug)]
pub struct LockedFit {
    /// The fit over the whole record.
    pub fit: Fit,
    /// Its phase check over the whole record.
    pub check: PhaseCheck,
    /// Windows fitted (end times, s).
    pub windows_s: Vec<f64>,
}

/// Fit `free` of `start` to the whole of `data` through windows that start at
/// [`FIRST_WINDOW_PERIODS`] periods and grow by [`WINDOW_GROWTH`]; a window whose fit loses the
/// phase is refitted once from the last locked solution with half the growth. `period_s` is the
/// expected period (from [`swing_start`]).
pub fn fit_locked(data: &Prepared, start: &Setup, free: &[Free], period_s: f64, opts: &LmOptions) -> Result<LockedFit, FitError> {
    let t0 = data.t_s[0];
    let t_last = *data.t_s.last().unwrap_or(&t0);
    let mut setup = start.clone();
    let mut span = FIRST_WINDOW_PERIODS * period_s;
    let mut windows = vec![];
    loop {
        let full = t0 + span >= t_last;
        let w = if full { data.clone() } else { window(data, t0 + span) };
        // An intermediate window only has to lock the phase for the next: a loose stop will do,
        // and no covariance.
        let wopts = if full { *opts } else { LmOptions { ftol: opts.ftol.max(1e-4), covariance: false, ..*opts } };
        let mut f = fit_with(&w, &setup, free, &wopts)?;
        let mut check = phase_check(&w, &f.model_observed, period_s);
        if !check.passed && !windows.is_empty() {
            // Grow more slowly from the last locked solution.
            let last = *windows.last().unwrap_or(&t0);
            let shorter = window(data, last + 0.5 * (t0 + span - last));
            if let Ok(g) = fit_with(&shorter, &setup, free, &wopts)
                && phase_check(&shorter, &g.model_observed, period_s).passed
            {
                setup = g.setup.clone();
                windows.push(*shorter.t_s.last().unwrap_or(&t0));
                f = fit_with(&w, &setup, free, &wopts)?;
                check = phase_check(&w, &f.model_observed, period_s);
            }
        }
        windows.push(*w.t_s.last().unwrap_or(&t0));
        if full || !check.passed {
            if !full {
                // Report the check over the whole record from the last solution.
                let model = data.predict(&f.setup, f.setup.rtol_for(data.rtol, free))?;
                check = phase_check(data, &model, period_s);
                if check.passed {
                    // The window failed only at its cut (a half-swing cut short at its end), and
                    // the solution holds the whole record: fit the whole record from it.
                    let f_all = fit_with(data, &f.setup, free, opts)?;
                    let check = phase_check(data, &f_all.model_observed, period_s);
                    windows.push(*data.t_s.last().unwrap_or(&t0));
                    return Ok(LockedFit { fit: f_all, check, windows_s: windows });
                }
                // The last solution over the whole record, not refitted (a fit cannot recover a
                // lost phase; it is returned so the report can show where it went wrong).
                let f_all = fit_with(data, &f.setup, free, &LmOptions { max_iter: 0, ..*opts })?;
                return Ok(LockedFit { fit: f_all, check, windows_s: windows });
            }
            return Ok(LockedFit { fit: f, check, windows_s: windows });
        }
        setup = f.setup;
        span *= WINDOW_GROWTH;
    }
}

/// The interaction coefficient C that the swings' decay suggests, a plate fit's first start:
/// the plate's drag factor is k = 3·(1 + C)·ρ·B·L²/(4·m) (1/rad; the relation
/// [`Setup::lumped`] maps a lumped fit onto a plate by), so C = 4·m·k/(3·B·ρ·L²) − 1 for the
/// `k_est_per_rad` that the decay of 1/A gives ([`super::swing_estimates`]), kept within
/// [−0.9, 5].
pub fn c_from_drag(p: &Params, k_est_per_rad: f64) -> f64 {
    (4.0 * p.mass_kg * k_est_per_rad / (3.0 * p.width_m * p.density_kg_m3 * p.length_m.powi(2)) - 1.0).clamp(-0.9, 5.0)
}

/// The starts of a plate fit of C ([`best_locked`]): the plate `p` from `init` at `t0_s`, with
/// C from the swings' decay ([`c_from_drag`]) and with C = 0.5.
pub fn plate_starts(p: &Params, init: Initial, t0_s: f64, k_est_per_rad: f64) -> Vec<Setup> {
    let at = |c: f64| {
        let mut s = Setup::plate(p, init, t0_s);
        s.params.interaction_c = c;
        s
    };
    vec![at(c_from_drag(p, k_est_per_rad)), at(0.5)]
}

/// The paper's model fitted to the whole record by [`fit_locked`] from each start in turn; the
/// best is the one that holds the phase, then the one of lower RSS. The plate's C fitted this
/// way is the diagnosis' baseline and the comparison's best fit: one definition of "the paper's
/// model with C fitted".
pub fn best_locked(data: &Prepared, starts: &[Setup], free: &[Free], period_s: f64, opts: &LmOptions) -> Result<LockedFit, FitError> {
    let mut best: Option<LockedFit> = None;
    let mut last_err = None;
    for start in starts {
        match fit_locked(data, start, free, period_s, opts) {
            Ok(f) => {
                let better = match &best {
                    None => true,
                    Some(b) => (f.check.passed && !b.check.passed) || (f.check.passed == b.check.passed && f.fit.rss < b.fit.rss),
                };
                if better {
                    best = Some(f);
                }
            }
            Err(e) => last_err = Some(e),
        }
    }
    best.ok_or_else(|| FitError(format!("the paper's model could not be fitted to this record: {}", last_err.map(|e| e.0).unwrap_or_default())))
}

/// The plate given against the record's own period: a note where the record's small-angle
/// period (2π/`omega_n_data_rad_s`, [`SwingStart`]) is outside [0.8, 1.25] × the plate's
/// (`Params::small_angle_period_s`; C, a drag coefficient, does not enter it). Within their
/// plausible ranges the library's effects move the period by −12 % (a hinge at 30 % of
/// gravity's stiffness) to +11 % (added inertia at 3 × the flat plate's), −7 % for a pivot 20 %
/// of L down, −18 % to +11 % for a pair; so beyond these bounds the plate entered is most likely
/// not the rig's, a fit of C can only chase the drag, and a diagnosis explains the wrong
/// geometry. The record is still compared and diagnosed: the note says what to do.
pub fn plate_period_note(params: &Params, omega_n_data_rad_s: f64) -> Option<String> {
    let (t_data, t_plate) = (std::f64::consts::TAU / omega_n_data_rad_s, params.small_angle_period_s());
    let ratio = t_data / t_plate;
    // Not `!(0.8..=1.25).contains(..)`, which holds for NaN (no period: no note).
    #[allow(clippy::manual_range_contains)]
    (ratio < 0.8 || ratio > 1.25).then(|| {
        format!(
            "small-angle period {t_data:.3} s, {ratio:.2} × the plate's {t_plate:.3} s: more than any effect in the library changes it, so L, B or m are likely not the rig's; enter the rig's, or diagnose in lumped mode (it fits ω_n)"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_half_a_period_off_fails_the_phase_check() {
        // A record starting mid-swing (φ = 0.3 sin ωt, so the first half-swing is short), a model
        // in phase, and one in antiphase whose nearest first turning point is on the other side.
        let t: Vec<f64> = (0..1200).map(|i| i as f64 / 100.0).collect();
        let w = std::f64::consts::TAU;
        let phi: Vec<f64> = t.iter().map(|t| 0.3 * (w * t).sin()).collect();
        let m = crate::data::Measurement { t_s: t.clone(), phi_rad: phi.clone(), ..Default::default() };
        let data = crate::fit::prepare(&m, Some(0.0)).unwrap();
        let same: Vec<f64> = data.t_s.iter().map(|t| 0.3 * (w * t).sin()).collect();
        let anti: Vec<f64> = data.t_s.iter().map(|t| -0.3 * (w * t).sin()).collect();
        assert!(phase_check(&data, &same, 1.0).passed);
        let c = phase_check(&data, &anti, 1.0);
        assert!(!c.passed && c.max_error_periods >= 0.4, "{}", c.summary);
    }

    #[test]
    fn elliptic_period_matches_the_series() {
        // T/T0 = 1 + A²/16 + 11A⁴/3072 + … ; at 10° the series to A⁴ is exact to 1e-8.
        let a = 10f64.to_radians();
        let ratio = pendulum_period_s(1.0, a) / std::f64::consts::TAU;
        let series = 1.0 + a * a / 16.0 + 11.0 * a.powi(4) / 3072.0;
        assert!((ratio - series).abs() < 1e-7, "{ratio} vs {series}");
        // At 90°: T/T0 = 1.18034 (tabulated).
        let r90 = pendulum_period_s(1.0, std::f64::consts::FRAC_PI_2) / std::f64::consts::TAU;
        assert!((r90 - 1.18034).abs() < 1e-5, "{r90}");
    }
}
