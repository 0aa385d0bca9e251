//! Detection limits: what a record rules out.
//!
//! For an effect the verdict does not name, the limit is the smallest magnitude that this record
//! — its noise, length, sampling and the verdict's fitted model — would have detected at the
//! verdict's own threshold: adding the effect to the model lowers the BIC by
//! |[`CLAIM_DELTA_BIC`]|. It is found by injection, with a linearised start:
//!
//! 1. **Linearised.** The effect's column j = ∂(model)/∂m at m = 0 (one simulation), projected
//!    off the columns of the fitted unknowns (the fit's own Jacobian, no simulation): what the
//!    refitted model cannot absorb costs ΔRSS ≈ m²‖j⊥‖². With BIC = n_eff·ln(RSS/n) + p·ln n_eff,
//!    the effect is claimed once ln(1 + ΔRSS/RSS) ≥ (10 + ln n_eff)/n_eff, so
//!    m₀ = √(RSS·(e^((10 + ln n_eff)/n_eff) − 1)/‖j⊥‖²).
//! 2. **Injected.** The effect at m is added to the data (data + model with it − model without
//!    it, so the record's own residual, its noise, stays), the model without it is refitted, and
//!    the excess RSS is measured against the same refit of the uninjected record. The excess
//!    grows as m² while the refit cannot absorb the effect, so m is rescaled by
//!    √(target/measured) (by 4 where the refit absorbed it all), and once the target is
//!    bracketed m is the geometric mean of the brackets, until within 20 % (at most
//!    [`MAX_INJECTIONS`]): where the refit absorbs the effect non-linearly (dry friction into the
//!    drag, a hinge into the frequency), or the effect's signature grows faster than linearly (a
//!    phase drift), the limit moves accordingly. (A regula falsi on the measured log–log slope
//!    was tried, 2026-12-22, and kept out: the refits' excess is not monotone in m to better than
//!    a factor of a few, and on the six measured records it settled one more limit and lost
//!    another, for 5 % more simulations.)
//!
//! The magnitude is a departure from the effect's neutral value, in the positive direction (a
//! clock ratio 1 + m). Where the limit would lie beyond the effect's fit range the record cannot
//! detect it at all, and the limit says so instead of giving a number.

use serde::Serialize;

use super::{CLAIM_DELTA_BIC, FIT_OPTIONS, par_map};
use crate::fit::lm::{LmOptions, cholesky_solve, normal_equations};
use crate::fit::robust::{fit_locked, phase_check};
use crate::fit::{Fit, Free, Prepared, fit_seeded};
use crate::model::Effect;

/// At most this many injections per effect.
pub const MAX_INJECTIONS: usize = 6;
/// A record longer than this many periods gets the cheaper search (see `limit_of`).
pub const LONG_RECORD_PERIODS: f64 = 60.0;
/// An injection within this fraction of the target excess RSS ends the search (ΔBIC within
/// about ±2 of the threshold).
const CONVERGED: f64 = 0.2;
/// Optimiser settings of the refit without the injected effect (it starts at the solution; only
/// its RSS is used, so no covariance).
const INJECT_OPTIONS: LmOptions = LmOptions { max_iter: 12, covariance: false, ..FIT_OPTIONS };
/// The same refit through growing windows, where the refit from the solution lost the phase.
const INJECT_LOCKED_OPTIONS: LmOptions = LmOptions { covariance: false, ..FIT_OPTIONS };

/// What a record rules out about one effect.
#[derive(Clone, Debug, Serialize)]
pub struct Limit {
    /// The effect.
    pub effect: Effect,
    /// The smallest magnitude this record would have detected: departure from the effect's
    /// neutral value, SI (`unit`); null when the record cannot detect it within its fit range.
    pub magnitude: Option<f64>,
    /// The direction searched, +1 or −1: the limit is for the effect at neutral + direction ×
    /// magnitude. For an effect of either sign, the direction in which this record hides more
    /// (against its own unclaimed reading of the effect); +1 for one-sided effects.
    pub direction: f64,
    /// SI unit of `magnitude`.
    pub unit: &'static str,
    /// The limit in words, with the effect's own measure ("no pivot friction τ_f above …").
    pub words: String,
    /// The linearised first estimate, SI.
    pub linear_magnitude: f64,
    /// ΔBIC of the effect at the reported magnitude, measured by the last injection (target
    /// [`CLAIM_DELTA_BIC`]).
    pub delta_bic_at_limit: f64,
    /// Injections (refits) made.
    pub injections: usize,
    /// True when an injection came within 20 % of the threshold's excess RSS; false when the
    /// search ran out and `magnitude` is the smallest injection seen detected (an upper bound).
    pub converged: bool,
}

/// Two significant digits (exponential below 0.01 and from 10⁴).
fn sig2(x: f64) -> String {
    crate::data::significant(x, 2, 1e-2, 1e4)
}

/// "no {label} above {m} {unit} ({measure} {what})", from the effect's descriptor. In lumped
/// mode (`lumped`) an SI value measured against the plate (a torque, a damping) belongs to the
/// model's virtual plate, so the measure leads:
/// "no {label} above {measure} {what} ({m} {unit} on the lumped model's virtual plate)".
pub fn limit_words(e: Effect, magnitude: Option<f64>, scale: &crate::model::Scale, lumped: bool) -> String {
    let info = e.info();
    let unit = if info.si_unit == "1" { String::new() } else { format!(" {}", info.si_unit) };
    match magnitude {
        Some(m) => {
            let measure = (info.typical.measure)(info.neutral + m, scale);
            let mu = info.typical.measure_unit;
            let sep = if mu.starts_with('°') { "" } else { " " };
            // Does the SI value depend on the plate? (Its measure changes with a plate twice as big.)
            let bigger = crate::model::Scale {
                inertia_kgm2: 2.0 * scale.inertia_kgm2,
                gravity_stiffness_nm_per_rad: 2.0 * scale.gravity_stiffness_nm_per_rad,
                length_m: 2.0 * scale.length_m,
                ..*scale
            };
            let plate_bound = ((info.typical.measure)(info.neutral + m, &bigger) - measure).abs() > 1e-9 * measure.abs();
            if lumped && plate_bound {
                format!("no {} above {}{sep}{mu} ({}{unit} on the lumped model's virtual plate)", info.label, sig2(measure), sig2(m))
            } else {
                format!("no {} above {}{unit} ({}{sep}{mu})", info.label, sig2(m), sig2(measure))
            }
        }
        None => format!("{}: this record cannot detect it anywhere in its fit range", info.label),
    }
}

/// The excess RSS at which an added unknown is claimed: RSS·(e^((−CLAIM + ln n_eff)/n_eff) − 1).
pub fn target_excess(rss: f64, n_eff: f64) -> f64 {
    rss * (((-CLAIM_DELTA_BIC) + n_eff.max(2.0).ln()) / n_eff).exp_m1()
}

/// ΔBIC of an added unknown that lowers the RSS from `without` to `with`.
fn delta_bic(with: f64, without: f64, n_eff: f64) -> f64 {
    n_eff * (with / without).ln() + n_eff.max(2.0).ln()
}

/// The part of `j` off the columns of `jac` (n × q, row-major): j − J(JᵀJ)⁻¹Jᵀj.
fn off_columns(jac: &[f64], q: usize, j: &[f64]) -> Vec<f64> {
    let n = j.len();
    if q == 0 || jac.len() != n * q {
        return j.to_vec();
    }
    let (a, b) = normal_equations(jac, q, j);
    match cholesky_solve(&a, &b, q) {
        Some(c) => (0..n).map(|i| j[i] - (0..q).map(|k| jac[i * q + k] * c[k]).sum::<f64>()).collect(),
        None => j.to_vec(),
    }
}

/// The detection limits of a diagnosis still to compute: what they need, taken from it by
/// [`super::diagnose_staged`] (part of its [`super::FollowUp`]).
#[derive(Clone, Debug)]
pub struct LimitsJob {
    /// The verdict's fit (the baseline's for `none`).
    pub reference: Fit,
    /// The effects to rule out, each with its RSS fitted on top of `reference` where known.
    pub effects: Vec<(Effect, Option<f64>)>,
    /// Effective samples of the diagnosis.
    pub n_eff: f64,
    /// The model discrepancy's share of every RSS, rad² ([`super::discrepancy_floor`]): the
    /// claim is made on RSS + floor, as the diagnosis scores every hypothesis.
    pub floor_rss: f64,
    /// The swing's period, s.
    pub period_s: f64,
}

impl LimitsJob {
    /// The limits on the record `data` (as fitted; its simulations counted in `data.sims`).
    pub fn run(&self, data: &Prepared) -> Vec<Limit> {
        detection_limits(data, &self.reference, &self.effects, self.n_eff, self.floor_rss, self.period_s)
    }
}

/// The detection limit of each effect of `effects` on top of `reference` (the verdict's fit, or
/// the baseline's for `none`) on the record `data` with `n_eff` effective samples, the model
/// discrepancy's `floor_rss` added to every RSS, and swings of period `period_s`. `known_rss`
/// gives, where the diagnosis has it, the RSS of `reference` with the effect fitted (its own
/// effect fit when `reference` is the baseline).
///
/// The excess RSS of an injection is measured against a control: the same refit, from the same
/// start, on the record without an injection. A long record's fit stops at a relative cost change
/// of 1e-5, which there can be worth a few units of BIC; against the control that slack cancels.
pub fn detection_limits(data: &Prepared, reference: &Fit, effects: &[(Effect, Option<f64>)], n_eff: f64, floor_rss: f64, period_s: f64) -> Vec<Limit> {
    let control = fit_seeded(data, &reference.setup, &reference.free, &INJECT_OPTIONS, Some(reference)).ok();
    let rss0 = control.as_ref().map_or(reference.rss, |c| c.rss.min(reference.rss));
    par_map(effects, |&(e, known)| limit_of(data, reference, rss0, e, known, n_eff, floor_rss, period_s))
}

#[allow(clippy::too_many_arguments)]
fn limit_of(data: &Prepared, reference: &Fit, rss0: f64, e: Effect, known_rss: Option<f64>, n_eff: f64, floor_rss: f64, period_s: f64) -> Limit {
    let info = e.info();
    let scale = reference.setup.scale();
    let (h, lo, hi) = reference.setup.scale_and_bounds(Free::Effect(e));
    let free_e: Vec<Free> = reference.free.iter().copied().chain([Free::Effect(e)]).collect();
    let rtol = reference.setup.rtol_for(data.rtol, &free_e);
    let model_at = |v: f64| -> Option<Vec<f64>> {
        let mut s = reference.setup.clone();
        s.set(Free::Effect(e), info.neutral + v);
        data.predict(&s, rtol).ok()
    };
    let fail = |why: &str, lin: f64, k: usize| Limit {
        effect: e,
        magnitude: None,
        direction: 1.0,
        unit: info.si_unit,
        words: format!("{}: {why}", info.label),
        linear_magnitude: lin,
        delta_bic_at_limit: f64::NAN,
        injections: k,
        converged: false,
    };
    // The model without the effect at the same tolerance as with it (one solver error in both).
    let Some(base) = model_at(0.0) else { return fail("the fitted model could not be simulated", f64::NAN, 0) };
    let Some(plus) = model_at(h) else { return fail("the model with it could not be simulated", f64::NAN, 0) };
    let observed = data.observed();
    let j: Vec<f64> = plus.iter().zip(&base).map(|(a, b)| (a - b) / h).collect();
    // The fit's Jacobian is of the residual in scaled units; a projection ignores both the sign
    // and the column scales.
    let jp = off_columns(&reference.jacobian, reference.free.len(), &j);
    let q2: f64 = jp.iter().map(|v| v * v).sum();
    if q2 <= 0.0 {
        return fail("the fitted model absorbs it completely", f64::INFINITY, 0);
    }
    // The record's own reading of the effect, ê = j⊥·r/‖j⊥‖² (not claimed, but not zero), and
    // the RSS with it fitted.
    let e_hat = jp.iter().zip(observed.iter().zip(&base)).map(|(a, (d, b))| a * (d - b)).sum::<f64>() / q2;
    let rss_e = known_rss.unwrap_or(f64::INFINITY).min(rss0).min((rss0 - q2 * e_hat * e_hat).max(0.5 * rss0));
    let target = target_excess(rss_e + floor_rss, n_eff);
    // Claimed once the effect in the injected record, ê + v, reaches m* = √(target/‖j⊥‖²) in
    // size. The direction searched is the one against ê (the record hides more that way); a
    // one-sided effect (friction, damping, a pivot below the edge) has only the positive one.
    let m_star = (target / q2).sqrt();
    // Either sign only where the negative one is physically possible (a negative added inertia
    // is in the fit range but not in nature: `impossible`).
    let two_sided = lo < info.neutral && super::impossible(e, info.neutral - m_star.min(info.neutral - lo), 0.0, &reference.setup, 1.0).is_none();
    let direction = if two_sided && e_hat > 0.0 { -1.0 } else { 1.0 };
    let linear = m_star + direction * -e_hat;
    let max_m = if direction > 0.0 { hi - info.neutral } else { info.neutral - lo };
    let mut m = if linear > 0.0 { linear.min(max_m) } else { 0.25 * m_star };
    // Bracketed search: below (excess short of the target) and above; each new magnitude from
    // the last excess by its square law, or between the brackets geometrically once both exist.
    let (mut below, mut above): (Option<f64>, Option<(f64, f64)>) = (None, None); // m; (m, ΔBIC)
    let mut k = 0;
    let mut done: Option<(f64, f64)> = None;
    // A long record's refits cost in proportion: there the search has half the injections and
    // no refit in growing windows, and ends as an upper bound sooner (marked so).
    let long = (data.t_s[data.t_s.len() - 1] - data.t_s[0]) / period_s > LONG_RECORD_PERIODS;
    let budget = if long { MAX_INJECTIONS / 2 } else { MAX_INJECTIONS };
    while k < budget {
        let Some(with) = model_at(direction * m) else { break };
        k += 1;
        let d = data.with_observed(observed.iter().zip(with.iter().zip(&base)).map(|(d, (w, b))| d + w - b).collect());
        let Ok(mut refit) = fit_seeded(&d, &reference.setup, &reference.free, &INJECT_OPTIONS, Some(reference)) else { break };
        // A refit that loses the phase has not shown that the model without the effect fails:
        // the diagnosis would refit it in growing windows, so this does too.
        if !long
            && (!refit.converged || !phase_check(&d, &refit.model_observed, period_s).passed)
            && let Ok(g) = fit_locked(&d, &reference.setup, &reference.free, period_s, &INJECT_LOCKED_OPTIONS)
            && g.fit.rss < refit.rss
        {
            refit = g.fit;
        }
        let without = refit.rss.max(rss_e);
        let excess = without - rss_e;
        let dbic = delta_bic(rss_e + floor_rss, without + floor_rss, n_eff);
        if excess > 0.0 && (excess / target - 1.0).abs() < CONVERGED {
            done = Some((m, dbic));
            break;
        }
        if excess < target {
            below = Some(below.map_or(m, |b: f64| b.max(m)));
        } else if above.is_none_or(|(a, _)| m < a) {
            above = Some((m, dbic));
        }
        m = match (below, above) {
            (Some(b), Some((a, _))) => (a * b).sqrt(),
            _ if excess > 0.0 => m * (target / excess).sqrt().clamp(0.125, 8.0),
            _ => m * 4.0,
        };
        if m > max_m {
            if below.is_some_and(|b| b >= max_m) {
                return fail("this record cannot detect it anywhere in its fit range", linear, k);
            }
            m = max_m;
        }
    }
    // Not within 20 % after the budget: the smallest magnitude seen detected (an upper bound).
    let Some((m_last, last_dbic)) = done.or(above) else {
        let why = if k == 0 { "the injection could not be refitted" } else { "no injection tried was detected" };
        return fail(why, linear, k);
    };
    Limit {
        effect: e,
        magnitude: Some(m_last),
        direction,
        unit: info.si_unit,
        words: if done.is_some() {
            limit_words(e, Some(m_last), &scale, reference.setup.lumped.is_some())
        } else {
            format!("{} (an upper bound: the search did not settle)", limit_words(e, Some(m_last), &scale, reference.setup.lumped.is_some()))
        },
        linear_magnitude: linear,
        delta_bic_at_limit: last_dbic,
        injections: k,
        converged: done.is_some(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_removes_what_the_columns_span() {
        // Columns 1 and t; j = 2 + 3t + t² keeps only the part of t² off the plane.
        let t: Vec<f64> = (0..50).map(|i| i as f64 / 49.0).collect();
        let jac: Vec<f64> = t.iter().flat_map(|&x| [1.0, x]).collect();
        let in_plane: Vec<f64> = t.iter().map(|&x| 2.0 + 3.0 * x).collect();
        let norm2 = |v: Vec<f64>| v.iter().map(|x| x * x).sum::<f64>();
        assert!(norm2(off_columns(&jac, 2, &in_plane)) < 1e-9);
        let quad: Vec<f64> = t.iter().map(|&x| x * x).collect();
        // t² minus its best line in [0, 1]: variance of the residual of a quadratic about its
        // chord, ≈ 1/180 per sample for a dense grid.
        let per = norm2(off_columns(&jac, 2, &quad)) / 50.0;
        assert!((per - 1.0 / 180.0).abs() < 0.1 / 180.0, "{per}");
    }

    #[test]
    fn threshold_matches_the_claim() {
        let (rss, n_eff) = (2.0, 400.0);
        let x = target_excess(rss, n_eff);
        assert!((delta_bic(rss, rss + x, n_eff) - CLAIM_DELTA_BIC).abs() < 1e-9);
    }

    #[test]
    fn words_carry_both_units() {
        let s = crate::model::Scale::of(&crate::model::Params::default());
        let w = limit_words(Effect::CoulombFriction, Some(2.1e-4), &s, false);
        assert!(w.starts_with("no pivot friction τ_f above 2.1e-4 N·m ("), "{w}");
        assert!(w.contains("° lost per half-swing)"), "{w}");
        let w = limit_words(Effect::TimeScale, Some(0.003), &s, false);
        assert_eq!(w, "no clock scale s above 3.0e-3 (0.30 % clock error)");
        let w = limit_words(Effect::CoulombFriction, Some(2.1e-4), &s, true);
        assert!(w.starts_with("no pivot friction τ_f above ") && w.ends_with("(2.1e-4 N·m on the lumped model's virtual plate)"), "{w}");
    }
}
