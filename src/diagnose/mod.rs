//! Diagnosing the sim-to-real gap: where the paper's model departs from a measurement, which
//! unmodelled effect causes it, and how far the gap shrinks once that effect is added.
//!
//! The procedure, for a free-decay record φ(t) and the plate's geometry:
//! 1. **Baseline**: the paper's model with C and the state at the first sample fitted
//!    ([`crate::fit`]); also the paper's two values C = 0.25 and C = 0.5 (state fitted).
//! 2. **Gap map** ([`gap`]): per half-swing, data against the baseline — amplitude, half-period,
//!    oscillation centre — decomposed into period, decay, offset and start-up parts, in numbers
//!    and words; and the damping-law evidence (decrement regressed on amplitude).
//! 3. **Effects**: each unmodelled effect of the model layer is added in turn and the model
//!    refitted; reported are its parameter ± uncertainty in physical units, RMS, ΔBIC against
//!    the baseline, a forecast error (fit the first 60 % of the record, predict the rest) and
//!    whether the fitted magnitude is physically plausible for this geometry.
//! 4. **Verdict**: the effect with the lowest BIC if it beats the baseline by more than
//!    [`CLAIM_DELTA_BIC`]; otherwise `none`. Effects within [`TIE_DELTA_BIC`] of the best are
//!    reported as tied (at most three), with what measurement would separate them. When the best
//!    single effect leaves the residual well above the noise, pairs are tried.
//!
//! BIC uses an effective number of samples n_eff = n(1 − ρ₁)/(1 + ρ₁) from the lag-1
//! autocorrelation ρ₁ of the baseline residual: quantised or oversampled records have correlated
//! errors, and counting them as independent would make every tiny improvement look significant.

pub mod advice;
pub mod blind;
pub mod gap;
pub mod limits;
pub mod loss;
pub mod plots;
pub mod realism;

use serde::Serialize;

use crate::data::Measurement;
use crate::fit::lm::LmOptions;
use crate::fit::robust::{LockedFit, PhaseCheck, SwingStart, fit_locked, phase_check, swing_start, window};
use crate::fit::{Fit, FitError, Free, Prepared, Setup, fit_seeded, fit_with, initial_state, median, prepare, swing_estimates};
use crate::model::{Effect, Initial, Observable, Params};

pub use gap::{DampingEvidence, Gap};

/// An effect is claimed when its BIC is at least this much below the baseline's.
pub const CLAIM_DELTA_BIC: f64 = -10.0;
/// Effects within this much of the best BIC are tied with it ("positive" evidence bound).
pub const TIE_DELTA_BIC: f64 = 6.0;
/// At most this many effects in a tied set (a verdict that ties everything says nothing).
pub const MAX_TIED: usize = 3;
/// Fraction of the record used to fit before forecasting the rest.
pub const FORECAST_FRACTION: f64 = 0.6;

/// The candidate effects: every effect in plate mode; in lumped mode those the descriptor table
/// marks as lumped candidates (inertia, clock and pivot position are absorbed into the fitted
/// natural frequency there, so they cannot be told from it without the geometry).
pub fn candidates(lumped: bool) -> Vec<Effect> {
    Effect::candidates(lumped, crate::model::Observable::Angle)
}

/// How to diagnose.
#[derive(Clone, Debug, Default, serde::Deserialize, Serialize)]
#[serde(default)]
pub struct DiagnoseOptions {
    /// Geometry-free mode: fit natural frequency and drag factor instead of C.
    pub lumped: bool,
    /// Manual start of the model (data time, s); `None`: automatic release detection.
    pub t_start_s: Option<f64>,
    /// Skip the forecast fits (faster; forecast errors are then absent).
    pub no_forecast: bool,
    /// Lumped mode only: no plate geometry was given, so the paper's C values cannot be tried
    /// (their RMS is reported as null).
    pub no_geometry: bool,
    /// Skip the detection limits (faster; `limits` is then empty).
    pub no_limits: bool,
}

/// A fitted parameter with its uncertainty.
#[derive(Clone, Debug, Serialize)]
pub struct Param {
    /// Name with unit suffix, e.g. `viscous_damping_nms_per_rad`.
    pub name: String,
    /// Value, SI (the unit is in the name).
    pub value: f64,
    /// Standard uncertainty, same unit.
    pub sigma: f64,
}

/// The baseline fit.
#[derive(Clone, Debug, Serialize)]
pub struct Baseline {
    /// Fitted C (plate mode; the virtual plate's C in lumped mode).
    #[serde(rename = "C")]
    pub c: f64,
    /// Its uncertainty.
    #[serde(rename = "C_sigma")]
    pub c_sigma: f64,
    /// RMS residual, degrees.
    pub rms_deg: f64,
    /// BIC.
    pub bic: f64,
    /// "plate" or "lumped".
    pub mode: &'static str,
    /// Fitted parameters (state, C or ω_n and k).
    pub params: Vec<Param>,
    /// Forecast RMS on the last 40 % after fitting the first 60 %, degrees.
    pub forecast_rms_deg: Option<f64>,
    /// True when the fit passed its phase check (only then is it a baseline).
    pub converged: bool,
    /// The phase check over the whole record.
    pub phase: PhaseCheck,
    /// Plate mode, when the paper's model cannot hold the phase with the geometry's period: the
    /// phase check of the reference fit with the clock free, which shows that the record can be
    /// followed (the baseline is then the best the paper's model can do, and its phase drift is
    /// part of the gap). `None` when the baseline holds the phase itself.
    pub reference_phase: Option<PhaseCheck>,
    /// The natural frequency measured from the swings before any fit, rad/s.
    pub omega_n_start_rad_s: f64,
    /// End times of the growing fit windows, s.
    pub windows_s: Vec<f64>,
}

/// The paper's model at one of its C values.
#[derive(Clone, Debug, Serialize)]
pub struct PaperFit {
    /// The paper's C.
    #[serde(rename = "C")]
    pub c: f64,
    /// RMS residual, degrees.
    pub rms_deg: f64,
}

/// One candidate effect, refitted.
#[derive(Clone, Debug, Serialize)]
pub struct EffectReport {
    /// Effect name (`viscous_damping`, …), or two joined by `+` for a pair.
    pub effect: String,
    /// RMS residual, degrees.
    pub rms_deg: f64,
    /// BIC − baseline BIC (negative: better).
    pub delta_bic: f64,
    /// The effect's parameter(s) and the refitted C, SI units ± standard uncertainty.
    pub params: Vec<Param>,
    /// Forecast RMS on the last 40 %, degrees.
    pub forecast_rms_deg: Option<f64>,
    /// Whether the fitted magnitude lies in its typical range (documented per effect in
    /// [`crate::model::EffectInfo`]); outside it the verdict is flagged, not vetoed.
    pub plausible: bool,
    /// The magnitude against its typical range, in words.
    pub plausibility: String,
    /// False when the magnitude is physically impossible (see [`impossible`]): only then is it
    /// disqualified.
    pub possible: bool,
    /// Why it is impossible.
    pub impossible_because: Option<String>,
    /// True when the fit passed the phase check over the whole record.
    pub phase_locked: bool,
    /// True when the optimiser converged.
    pub converged: bool,
    /// Posterior probability that this hypothesis is the truth, among none, every single effect
    /// and every pair tried ([`posteriors`]); 0 for an impossible fit or one that lost the phase.
    pub probability: f64,
}

/// The conclusion.
#[derive(Clone, Debug, Serialize)]
pub struct Verdict {
    /// The effect that explains the gap, or `none`.
    pub effect: String,
    /// A second effect needed with it (pairs), if any.
    pub combined_with: Option<String>,
    /// Effects the data cannot separate from `effect` (within ΔBIC 6), at most two.
    pub ambiguous_with: Vec<String>,
    /// RMS after adding the effect, degrees (the baseline's for `none`).
    pub rms_deg: f64,
    /// RMS of the baseline, degrees.
    pub baseline_rms_deg: f64,
    /// (1 − rms/baseline) × 100.
    pub shrink_pct: f64,
    /// What measurement would tell the tied effects apart.
    pub separate_by: Option<String>,
    /// For a tie: candidate experiments with the ΔBIC each is expected to put between the
    /// verdict's effect and its tied rivals, best first ([`advice`]); empty without a tie.
    pub advice: Vec<advice::Advice>,
    /// For a damping verdict: the loss it adds to, e.g. "the paper's quadratic drag (62 % …)".
    pub on_top_of: Option<String>,
    /// The probability that the truth is what the verdict claims ([`verdict_probability`]);
    /// null without a baseline.
    pub probability: f64,
    /// `high`, `reduced` (see `flags`), or `none` when there is no baseline.
    pub confidence: &'static str,
    /// What lowers the confidence, in words.
    pub flags: Vec<String>,
    /// The verdict in words.
    pub summary: String,
}

/// The full report.
#[derive(Clone, Debug, Serialize)]
pub struct Diagnosis {
    /// Baseline: the paper's model with C fitted.
    pub baseline: Baseline,
    /// The paper's C = 0.25 and C = 0.5.
    pub paper: Vec<PaperFit>,
    /// Where the gap lies.
    pub gap: Gap,
    /// Damping-law evidence.
    pub damping: DampingEvidence,
    /// Each loss term per half-swing, fitted against regressed (absent without a baseline).
    pub loss: Option<loss::LossBudget>,
    /// The pendulum at rest after its last swing, if it stops within the record.
    pub rest: Option<loss::RestAtEnd>,
    /// Every candidate effect, best first.
    pub effects: Vec<EffectReport>,
    /// Posterior probability of `none`: the baseline alone ([`posteriors`]); null without one.
    pub none_probability: f64,
    /// Pairs tried (when no single effect closed the gap).
    pub pairs: Vec<EffectReport>,
    /// The conclusion.
    pub verdict: Verdict,
    /// What the record rules out: for every candidate effect the verdict does not name (neither
    /// its effect, its partner nor its tied set), the smallest magnitude it would have detected
    /// on top of the verdict's model ([`limits`]). Empty without a baseline.
    pub limits: Vec<limits::Limit>,
    /// What the record measures and the diagnosis fitted: `angle`, or `angular_velocity` (a
    /// gyroscope record, whose RMS, noise and forecast figures — every `*_deg` field except
    /// amplitudes and parameters — are then in °/s).
    pub observable: Observable,
    /// Estimated measurement noise of what was fitted, degrees (°/s for an angular-velocity record).
    pub noise_deg: f64,
    /// Samples used, and the effective number for BIC.
    pub n: usize,
    /// Effective independent samples.
    pub n_eff: f64,
    /// Data time at which the model starts, s.
    pub t_start_s: f64,
    /// Remarks.
    pub notes: Vec<String>,
    /// Simulations run.
    pub simulations: usize,
    /// The data as fitted and the curves, for plots.
    #[serde(skip)]
    pub curves: Curves,
}

/// Series for plotting the diagnosis.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Curves {
    /// Data times, s.
    pub t_s: Vec<f64>,
    /// Data as fitted, rad (rad/s for an angular-velocity record, as every curve here).
    pub data_rad: Vec<f64>,
    /// Baseline model, rad.
    pub baseline_rad: Vec<f64>,
    /// Each effect's improved model (same order as `effects`), rad.
    pub effect_rad: Vec<(String, Vec<f64>)>,
}

/// Map `f` over `items`, in order. Natively the work is shared between two threads (the effect
/// fits are independent; this machine class has two cores); on wasm32 it runs in sequence.
fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).min(2);
        if threads > 1 && items.len() > 1 {
            let mid = items.len().div_ceil(2);
            let (a, b) = items.split_at(mid);
            let f = &f;
            return std::thread::scope(|sc| {
                let h = sc.spawn(move || b.iter().map(f).collect::<Vec<R>>());
                let mut out: Vec<R> = a.iter().map(f).collect();
                match h.join() {
                    Ok(rest) => out.extend(rest),
                    // A panic in the other half is a bug; redo that half here rather than lose it.
                    Err(_) => out.extend(b.iter().map(f)),
                }
                out
            });
        }
    }
    items.iter().map(f).collect()
}

/// BIC with an effective sample count.
pub fn bic(rss: f64, n: usize, p: usize, n_eff: f64) -> f64 {
    let n = n as f64;
    n_eff * (rss / n).max(1e-300).ln() + p as f64 * n_eff.max(2.0).ln()
}

/// Effective number of independent samples from the lag-1 autocorrelation of a residual.
pub fn effective_n(residual: &[f64]) -> f64 {
    let n = residual.len();
    if n < 3 {
        return n as f64;
    }
    let mean = residual.iter().sum::<f64>() / n as f64;
    let var: f64 = residual.iter().map(|r| (r - mean).powi(2)).sum();
    if var <= 0.0 {
        return n as f64;
    }
    let cov: f64 = residual.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum();
    let rho = (cov / var).clamp(0.0, 0.99);
    (n as f64 * (1.0 - rho) / (1.0 + rho)).max(10.0)
}

fn params_of(f: &Fit) -> Vec<Param> {
    f.free.iter().zip(&f.values).zip(&f.sigma).map(|((fr, v), s)| Param { name: fr.name(), value: *v, sigma: *s }).collect()
}

/// The baseline unknowns of a mode.
fn base_free(lumped: bool) -> Vec<Free> {
    if lumped { vec![Free::Phi0, Free::Omega0, Free::NaturalFreq, Free::DragFactor] } else { vec![Free::Phi0, Free::Omega0, Free::InteractionC] }
}

/// The first `fraction` of a prepared record (by time).
fn head(p: &Prepared, fraction: f64) -> Prepared {
    window(p, p.t_s[0] + fraction * (p.t_s[p.t_s.len() - 1] - p.t_s[0]))
}

/// RMS of data − prediction after `k` samples, degrees.
fn forecast_rms(p: &Prepared, setup: &Setup, k: usize) -> Option<f64> {
    let pred = p.model_observed(setup.predict(&p.t_s, setup.rtol_for(p.rtol, &[])).ok()?);
    let n = p.t_s.len();
    if k >= n {
        return None;
    }
    let data = p.observed();
    let ss: f64 = (k..n).map(|i| (data[i] - pred[i]).powi(2)).sum();
    Some((ss / (n - k) as f64).sqrt().to_degrees())
}

/// A damping effect's second fit is screened on the first this many periods of a longer record…
const REFIT_SCREEN_PERIODS: f64 = 10.0;
/// …and goes on to the whole record only if it lowers the RSS there by this fraction.
const REFIT_SCREEN_GAIN: f64 = 0.02;
/// Optimiser settings of a damping effect's second fit, from the decrement regression's values.
const REFIT_OPTIONS: LmOptions = LmOptions { max_iter: 6, ..FIT_OPTIONS };

/// Optimiser settings of a forecast's fit to the head of the record: it starts at the full fit's
/// solution, and a forecast RMS needs two digits, not the last 1e-7 of the cost.
const FORECAST_OPTIONS: LmOptions = LmOptions { max_iter: 12, ftol: 1e-5, ..FIT_OPTIONS };

/// Fit on the head of the record starting from `full`'s solution; forecast the rest.
///
/// The head is a prefix of the record at the same unknowns, so the first rows of `full`'s
/// Jacobian are the head fit's first Jacobian: no simulation is spent on it.
fn forecast(p: &Prepared, full: &Fit) -> Option<f64> {
    let h = head(p, FORECAST_FRACTION);
    let k = h.t_s.len();
    let f = fit_seeded(&h, &full.setup, &full.free, &FORECAST_OPTIONS, full.prefix_seed(k).as_ref()).ok()?;
    forecast_rms(p, &f.setup, k)
}

/// Is a fitted effect magnitude physically plausible for this plate? (yes/no, why) The typical
/// range comes from the effect's descriptor ([`crate::model::EffectInfo::typical`]).
pub fn plausibility(effect: Effect, value: f64, setup: &Setup, lumped: bool) -> (bool, String) {
    let (_, lo, hi) = setup.scale_and_bounds(Free::Effect(effect));
    let at_bound = (value - lo).abs() < 1e-9 * (1.0 + lo.abs()) || (value - hi).abs() < 1e-9 * (1.0 + hi.abs());
    if at_bound {
        return (false, "the fit ran into its bound".into());
    }
    let typical = &effect.info().typical;
    if typical.needs_geometry && lumped {
        return (true, "no geometry: no theoretical value to compare".into());
    }
    let scale = setup.scale();
    let measure = (typical.measure)(value, &scale);
    (typical.contains(measure), (typical.words)(value, measure, typical.range, &scale))
}

/// What would separate two effects.
pub fn separating_measurement(a: Effect, b: Effect) -> String {
    use Effect::*;
    let (x, y) = if a <= b { (a, b) } else { (b, a) };
    match (x, y) {
        (AddedInertia, TimeScale) => "with C fitted, extra inertia is exactly a rescaling of time: check the camera's frame rate against a reference clock, or fix C from an independent measurement (another fluid or plate)".into(),
        (HingeStiffness, TimeScale | AddedInertia | PivotOffset) => "a hinge spring dilutes the amplitude dependence of the period: record a release from a larger angle (≥ 45°) and let it run long".into(),
        (TimeScale | AddedInertia, PivotOffset) => "measure the pivot position on the plate, or check the clock against a reference".into(),
        (ViscousDamping, CoulombFriction) => "record the decay over a wider amplitude range (release higher, record until it stops): friction loses a constant amount per swing, viscous damping a constant fraction".into(),
        (AngleOffset, BackgroundDraft) => "record with the draft source (fan, door, air conditioning) switched off, or read the rest angle before release".into(),
        (AngleOffset, ZeroDrift) => "a longer record (the drift grows with time, an offset does not)".into(),
        _ => format!("a record over a wider amplitude range and a longer time, or an independent measurement of {a} or {b}"),
    }
}

/// Diagnose a record. `params` gives the geometry and fluid (plate mode); in lumped mode only
/// its gravity is used.
pub fn diagnose(m: &Measurement, params: &Params, opts: &DiagnoseOptions) -> Result<Diagnosis, FitError> {
    let (mut d, job) = diagnose_staged(m, params, opts)?;
    if let Some(job) = job {
        job.run_into(&mut d, !opts.no_limits);
    }
    Ok(d)
}

/// What a diagnosis leaves to compute after its verdict: the detection limits and, for a tie,
/// the advice ([`diagnose_staged`]).
#[derive(Clone, Debug)]
pub struct FollowUp {
    /// The record as fitted (both jobs use it).
    pub data: Prepared,
    pub limits: limits::LimitsJob,
    pub advice: Option<advice::AdviceJob>,
}

/// What a [`FollowUp`] found.
#[derive(Clone, Debug, Serialize)]
pub struct FollowUpResult {
    /// The diagnosis' `limits`.
    pub limits: Vec<limits::Limit>,
    /// Its `verdict.advice`.
    pub advice: Vec<advice::Advice>,
    /// Simulations run.
    pub simulations: usize,
}

impl FollowUp {
    /// The limits (unless `with_limits` is false) and the advice.
    pub fn run(&self, with_limits: bool) -> FollowUpResult {
        let (limits, s1) = if with_limits { self.limits.run(&self.data) } else { (vec![], 0) };
        let (advice, s2) = self.advice.as_ref().map(|a| a.run(&self.data)).unwrap_or_default();
        FollowUpResult { limits, advice, simulations: s1 + s2 }
    }

    /// [`FollowUp::run`] into `d`: its `limits`, `verdict.advice` and `simulations`.
    pub fn run_into(&self, d: &mut Diagnosis, with_limits: bool) {
        let r = self.run(with_limits);
        d.limits = r.limits;
        d.verdict.advice = r.advice;
        d.simulations += r.simulations;
    }
}

/// [`diagnose`] up to its verdict, and what is left to compute (`None` without a baseline):
/// the page shows the verdict first and fills the limits and the advice in when
/// [`FollowUp::run`] is done.
pub fn diagnose_staged(m: &Measurement, params: &Params, opts: &DiagnoseOptions) -> Result<(Diagnosis, Option<FollowUp>), FitError> {
    let data = prepare(m, opts.t_start_s)?;
    let init = initial_state(&data);
    let (_, k_est, _, _) = swing_estimates(&data);
    let Some(start) = swing_start(&data) else {
        return Err(FitError("the record shows no complete swing above the noise: nothing to diagnose".into()));
    };
    let period = start.first_period_s;
    let mut sims = 0usize;
    let lumped = opts.lumped;

    // 1. Baseline: start values from the swings (ω_n from half-periods against amplitude, the
    // drag from the decay of 1/A), then windows that grow while the phase stays locked
    // (fit::robust); multi-start on C in plate mode.
    let base_setup = |c: f64, init: Initial| -> Setup {
        if lumped {
            Setup::lumped(start.omega_n_rad_s, k_est, init, data.t_start_s)
        } else {
            let mut s = Setup::plate(params, init, data.t_start_s);
            s.params.interaction_c = c;
            s
        }
    };
    let free = base_free(lumped);
    let c_est = {
        let p = params;
        (4.0 * p.mass_kg * k_est / (3.0 * p.width_m * p.density_kg_m3 * p.length_m.powi(2)) - 1.0).clamp(-0.9, 5.0)
    };
    let starts: Vec<f64> = if lumped { vec![0.0] } else { vec![c_est, 0.5] };
    let mut baseline: Option<LockedFit> = None;
    let mut last_err = None;
    for c in starts {
        match fit_locked(&data, &base_setup(c, init), &free, period, &FIT_OPTIONS) {
            Ok(f) => {
                sims += f.evals;
                let better = match &baseline {
                    None => true,
                    Some(b) => (f.check.passed && !b.check.passed) || (f.check.passed == b.check.passed && f.fit.rss < b.fit.rss),
                };
                if better {
                    baseline = Some(f);
                }
            }
            Err(e) => last_err = Some(e),
        }
    }
    let mut locked =
        baseline.ok_or_else(|| FitError(format!("the paper's model could not be fitted to this record: {}", last_err.map(|e| e.0).unwrap_or_default())))?;
    // In plate mode the period is the geometry's: a model whose period is off cannot hold the
    // phase of a long record, and that is the gap to diagnose, not a failed fit. Whether the
    // record can be followed at all is checked with the clock free (a reference fit); if that
    // locks, the baseline is the paper's model refitted from the reference's phase-locked state
    // (the best it can do), and its own phase drift is reported as part of the gap.
    let mut reference: Option<PhaseCheck> = None;
    if !locked.check.passed && !lumped {
        let mut rfree = free.clone();
        rfree.push(Free::Effect(Effect::TimeScale));
        let mut rs = base_setup(c_est, init);
        rs.set(Free::Effect(Effect::TimeScale), 1.0);
        if let Ok(r) = fit_locked(&data, &rs, &rfree, period, &FIT_OPTIONS) {
            sims += r.evals;
            if r.check.passed {
                let mut bs = r.fit.setup.clone();
                bs.set(Free::Effect(Effect::TimeScale), 1.0);
                if let Ok(f) = fit_with(&data, &bs, &free, &FIT_OPTIONS) {
                    sims += f.evals;
                    if f.rss < locked.fit.rss {
                        locked.check = phase_check(&data, &f.model_observed, period);
                        locked.fit = f;
                    }
                }
                reference = Some(r.check);
            }
        }
    }
    if !locked.check.passed && reference.is_none() {
        return Ok((failed_baseline(&data, &locked, lumped, &start, sims), None));
    }
    let base = locked.fit.clone();
    let n = base.n;
    let n_eff = effective_n(&base.residual_rad);
    let base_bic = bic(base.rss, n, free.len(), n_eff);
    let release_rad = (data.phi_rad[0] - median(&data.phi_rad)).abs().max(base.setup.init.phi_rad.abs());

    // The paper's two C values (plate geometry as given).
    let mut paper = vec![];
    for c in [0.25, 0.5] {
        if lumped && opts.no_geometry {
            paper.push(PaperFit { c, rms_deg: f64::NAN });
            continue;
        }
        let mut s = Setup::plate(params, base.setup.init, data.t_start_s);
        s.params.interaction_c = c;
        if let Ok(f) = fit_with(&data, &s, &[Free::Phi0, Free::Omega0], &FIT_OPTIONS) {
            sims += f.evals;
            paper.push(PaperFit { c, rms_deg: f.rms_rad.to_degrees() });
        }
    }

    // 2. Gap map, damping evidence, a rest at the end.
    let gap = gap::gap_map(&data, &base);
    let damping = gap::damping_evidence(&data, &base.setup);
    // Where a rate record's pendulum rests is not measured (its angle is known only up to a constant).
    let rest = if data.observable == Observable::Angle { loss::rest_at_end(&data, &base.setup, period) } else { None };

    // 3. Each effect, refitted from the locked baseline.
    let (dec_x, dec_y) = gap::decrements(&data);
    let candidates = Effect::candidates(lumped, data.observable);
    let mut reports: Vec<(EffectReport, Fit, Effect)> = vec![];
    let effect_fits = par_map(&candidates, |&e| {
        let mut s = base.setup.clone();
        s.set(Free::Effect(e), e.info().neutral);
        let mut fr = free.clone();
        fr.push(Free::Effect(e));
        let mut f = fit_seeded(&data, &s, &fr, &FIT_OPTIONS, Some(&base)).ok()?;
        // A damping effect also starts from what the decrements say (the two-term regression of
        // the drag with this loss): from the baseline, where the drag has absorbed all the loss,
        // a large friction is a long way off and the fit can stall short of it.
        for s2 in damping_starts(e, &base.setup, &dec_x, &dec_y) {
            // Only where the fit from the baseline stalled short of what the decrements say.
            let (found, hinted) = (f.setup.get(Free::Effect(e)), s2.get(Free::Effect(e)));
            if found >= 0.5 * hinted {
                continue;
            }
            // Through the growing windows: on a long record a start with other damping has
            // another amplitude history, so another period, and would lose the phase at once.
            // A second opinion, on a budget: it mostly confirms the first (on all five measured
            // records it ends at the same optimum), so it is not let crawl, and on a long record
            // it must first do better on the first swings, both fitted there.
            let screen = window(&data, data.t_s[0] + REFIT_SCREEN_PERIODS * period);
            let mut screened = 0;
            if screen.t_s.len() < data.t_s.len() {
                let first = fit_seeded(&screen, &f.setup, &fr, &REFIT_OPTIONS, f.prefix_seed(screen.t_s.len()).as_ref());
                let other = fit_locked(&screen, &s2, &fr, period, &REFIT_OPTIONS);
                screened = first.as_ref().map_or(0, |x| x.evals) + other.as_ref().map_or(0, |x| x.evals);
                if let (Ok(a), Ok(b)) = (&first, &other)
                    && !(b.fit.rss < (1.0 - REFIT_SCREEN_GAIN) * a.rss)
                {
                    f.evals += screened;
                    continue;
                }
            }
            if let Ok(g) = fit_locked(&data, &s2, &fr, period, &REFIT_OPTIONS).map(|l| Fit { evals: l.evals + screened, ..l.fit }) {
                let evals = f.evals + g.evals;
                if g.rss < f.rss {
                    f = g;
                }
                f.evals = evals;
            }
        }
        // From a baseline that cannot hold the phase, an effect that fixes the period may need
        // the growing windows too.
        if !locked.check.passed
            && !phase_check(&data, &f.model_observed, period).passed
            && let Ok(g) = fit_locked(&data, &s, &fr, period, &FIT_OPTIONS)
        {
            let evals = f.evals + g.evals;
            let mut g = if g.fit.rss < f.rss { g.fit } else { f };
            g.evals = evals;
            return Some((e, fr.len(), g));
        }
        Some((e, fr.len(), f))
    });
    for (e, p, f) in effect_fits.into_iter().flatten() {
        sims += f.evals;
        let d_bic = bic(f.rss, n, p, n_eff) - base_bic;
        let report = effect_report(e.to_string(), &[e], &f, d_bic, &data, period, lumped, release_rad);
        reports.push((report, f, e));
    }
    reports.sort_by(|a, b| a.0.delta_bic.total_cmp(&b.0.delta_bic));

    // 4. Verdict: the best claimable effect (ΔBIC ≤ −10, physically possible, phase locked);
    // a magnitude outside its typical range is flagged and lowers the confidence, never vetoes.
    let base_rms = base.rms_rad.to_degrees();
    let noise_deg = data.fit_noise.to_degrees();
    let claims: Vec<usize> = (0..reports.len()).filter(|&i| claimable(&reports[i].0)).collect();
    let mut pairs = vec![];
    let mut verdict_fit: Option<Fit> = None;
    let mut verdict = if let Some(&best) = claims.first() {
        let best_bic = reports[best].0.delta_bic;
        let tied: Vec<Effect> =
            claims.iter().skip(1).filter(|&&i| reports[i].0.delta_bic - best_bic <= TIE_DELTA_BIC).take(MAX_TIED - 1).map(|&i| reports[i].2).collect();
        let r = &reports[best].0;
        verdict_fit = Some(reports[best].1.clone());
        let mut v = Verdict {
            effect: r.effect.clone(),
            combined_with: None,
            ambiguous_with: tied.iter().map(|t| t.to_string()).collect(),
            rms_deg: r.rms_deg,
            baseline_rms_deg: base_rms,
            shrink_pct: (1.0 - r.rms_deg / base_rms) * 100.0,
            separate_by: tied.first().map(|&t| separating_measurement(reports[best].2, t)),
            advice: vec![],
            on_top_of: None,
            probability: f64::NAN,
            confidence: "high",
            flags: vec![],
            summary: String::new(),
        };
        // Pairs, when the best single effect leaves the residual well above the noise: the
        // three best possible effects, two at a time.
        let resid_ratio = reports[best].1.rms_rad / data.fit_noise.max(1e-12);
        if resid_ratio > 1.5 {
            let top: Vec<usize> = (0..reports.len()).filter(|&i| reports[i].0.possible && reports[i].0.delta_bic < 0.0).take(3).collect();
            let mut jobs = vec![];
            for a in 0..top.len() {
                for b in a + 1..top.len() {
                    jobs.push((top[a], top[b]));
                }
            }
            let pair_fits = par_map(&jobs, |&(ia, ib)| {
                let (ea, eb) = (reports[ia].2, reports[ib].2);
                let mut fr = free.clone();
                fr.push(Free::Effect(ea));
                fr.push(Free::Effect(eb));
                let mut s = reports[ia].1.setup.clone();
                s.set(Free::Effect(eb), eb.info().neutral);
                fit_seeded(&data, &s, &fr, &LmOptions { max_iter: 15, ..FIT_OPTIONS }, Some(&reports[ia].1)).ok().map(|f| (ea, eb, fr.len(), f))
            });
            let mut pair_fit_of = vec![];
            for (ea, eb, p, f) in pair_fits.into_iter().flatten() {
                sims += f.evals;
                let d_bic = bic(f.rss, n, p, n_eff) - base_bic;
                pairs.push(effect_report(format!("{ea}+{eb}"), &[ea, eb], &f, d_bic, &data, period, lumped, release_rad));
                pair_fit_of.push(f);
            }
            let mut order: Vec<usize> = (0..pairs.len()).collect();
            order.sort_by(|&a, &b| pairs[a].delta_bic.total_cmp(&pairs[b].delta_bic));
            pairs = order.iter().map(|&i| pairs[i].clone()).collect();
            let pair_fit_of: Vec<Fit> = order.iter().map(|&i| pair_fit_of[i].clone()).collect();
            if let Some(p) = pairs.first().filter(|p| claimable(p) && p.delta_bic < best_bic + CLAIM_DELTA_BIC) {
                let (a, b) = p.effect.split_once('+').unwrap_or((&p.effect, ""));
                let (main, other) = if b == v.effect { (b, a) } else { (a, b) };
                v.effect = main.to_string();
                v.combined_with = Some(other.to_string());
                v.ambiguous_with.clear();
                v.separate_by = None;
                v.rms_deg = p.rms_deg;
                v.shrink_pct = (1.0 - p.rms_deg / base_rms) * 100.0;
                verdict_fit = pair_fit_of.first().cloned();
            }
        }
        v
    } else {
        Verdict {
            effect: "none".into(),
            combined_with: None,
            ambiguous_with: vec![],
            rms_deg: base_rms,
            baseline_rms_deg: base_rms,
            shrink_pct: 0.0,
            separate_by: None,
            advice: vec![],
            on_top_of: None,
            probability: f64::NAN,
            confidence: "high",
            flags: vec![],
            summary: String::new(),
        }
    };

    // Forecasts (baseline and each effect).
    let mut base_forecast = None;
    if !opts.no_forecast {
        base_forecast = forecast(&data, &base);
        // The three best effects (the verdict is among them, and its flags use its forecast).
        let k = reports.len().min(3);
        let fc = par_map(&reports[..k], |(_, f, _)| forecast(&data, f));
        for ((r, _, _), f) in reports.iter_mut().zip(fc) {
            r.forecast_rms_deg = f;
        }
    }

    // What the record rules out, on top of the verdict's model: prepared here, run by the caller.
    let limits_job = {
        // On the baseline (a `none` verdict) each effect's own fit gives the RSS with it fitted.
        let on_base = verdict_fit.is_none();
        let effects: Vec<(Effect, Option<f64>)> =
            reports.iter().filter(|r| !verdict.names(r.2.name())).map(|r| (r.2, (on_base && r.0.phase_locked).then_some(r.1.rss))).collect();
        limits::LimitsJob { reference: verdict_fit.clone().unwrap_or_else(|| base.clone()), effects, n_eff, period_s: period }
    };
    // A tie: the verdict's effect against each tied rival, under the candidate experiments.
    let advice_job = (!verdict.ambiguous_with.is_empty() && verdict.combined_with.is_none())
        .then(|| {
            let of = |name: &str| reports.iter().find(|r| r.2.name() == name).map(|r| (r.2, r.1.clone()));
            let rivals: Vec<(Effect, Fit)> = verdict.ambiguous_with.iter().filter_map(|n| of(n)).collect();
            of(&verdict.effect).map(|v| advice::AdviceJob { verdict: v, rivals, n_eff, release_rad })
        })
        .flatten();

    // The damping law: the loss budget of the verdict's model (the baseline's for `none` or an
    // effect that does not touch the damping), term by term against the regression.
    let damping_verdict = [verdict.effect.as_str(), verdict.combined_with.as_deref().unwrap_or("")]
        .iter()
        .any(|e| matches!(e.parse::<Effect>(), Ok(Effect::CoulombFriction | Effect::ViscousDamping)));
    let budget_fit = if damping_verdict { verdict_fit.as_ref().unwrap_or(&base) } else { &base };
    let label = if damping_verdict { verdict.effect.clone() } else { "baseline".to_string() };
    let loss = loss::loss_budget(&label, &budget_fit.setup, loss::reference_amplitude(&data), (&dec_x, &dec_y));
    if damping_verdict && let Some(q) = loss.terms.iter().find(|t| t.term == "quadratic_drag").filter(|t| t.share_pct >= 10.0) {
        verdict.on_top_of = Some(format!("the paper's quadratic drag ({:.0} % of the loss per half-swing at {:.0}°)", q.share_pct, loss.amplitude_deg));
    }
    let none_probability = {
        let mut singles: Vec<EffectReport> = reports.iter().map(|r| r.0.clone()).collect();
        let p_none = posteriors(&mut singles, &mut pairs);
        for (r, s) in reports.iter_mut().zip(singles) {
            r.0.probability = s.probability;
        }
        p_none
    };
    verdict.probability = verdict_probability(&verdict, &reports.iter().map(|r| r.0.clone()).collect::<Vec<_>>(), &pairs, none_probability);
    verdict_flags(&mut verdict, &reports, &pairs, &loss, rest.as_ref(), base_forecast, noise_deg);
    verdict.summary = verdict_words(&verdict, &reports.iter().map(|r| r.0.clone()).collect::<Vec<_>>(), noise_deg, data.unit_deg());

    let curves = Curves {
        t_s: data.t_s.clone(),
        data_rad: data.observed().to_vec(),
        baseline_rad: base.model_observed.clone(),
        effect_rad: reports.iter().map(|(r, f, _)| (r.effect.clone(), f.model_observed.clone())).collect(),
    };
    // In lumped mode there is no C: report the drag factor's equivalent for the given plate.
    let (c, c_sigma) = if lumped { (f64::NAN, f64::NAN) } else { base.value(Free::InteractionC).unwrap_or((f64::NAN, f64::NAN)) };
    let mut notes = data.notes.clone();
    if lumped {
        notes.push(lumped_note());
    }
    let d = Diagnosis {
        baseline: Baseline {
            c,
            c_sigma,
            rms_deg: base_rms,
            bic: base_bic,
            mode: if lumped { "lumped" } else { "plate" },
            params: params_of(&base),
            forecast_rms_deg: base_forecast,
            converged: true,
            phase: locked.check.clone(),
            reference_phase: reference.clone(),
            omega_n_start_rad_s: start.omega_n_rad_s,
            windows_s: locked.windows_s.clone(),
        },
        paper,
        gap,
        damping,
        loss: Some(loss),
        rest,
        effects: reports.into_iter().map(|r| r.0).collect(),
        none_probability,
        pairs,
        verdict,
        limits: vec![],
        observable: data.observable,
        noise_deg,
        n,
        n_eff,
        t_start_s: data.t_start_s,
        notes,
        simulations: sims,
        curves,
    };
    Ok((d, Some(FollowUp { data, limits: limits_job, advice: advice_job })))
}

/// Optimiser settings of every fit in a diagnosis: the relative cost change of 1e-7 that stops
/// it moves a BIC by n_eff·1e-7, far below any threshold used.
pub const FIT_OPTIONS: LmOptions = LmOptions { max_iter: 25, ftol: 1e-5, xtol: 1e-8, fd_step: 1e-5 };

fn lumped_note() -> String {
    let untested: Vec<&str> = Effect::ALL.into_iter().filter(|e| !e.info().lumped_candidate).map(Effect::name).collect();
    let untested = match untested.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => untested.join(""),
    };
    format!("lumped mode: inertia, clock and pivot position are absorbed into the fitted natural frequency, so {untested} are not tested")
}

/// Starts of a damping effect's fit from the decrements: the two-term regression
/// ΔA = a₂Ā² + (a₀ or a₁Ā) gives the drag (k = 3a₂/4, through C in plate mode) and the effect
/// (τ_f = a₀K/2; β = 2Jωa₁/π); for friction also the all-friction reading of the decay (a
/// constant loss per half-swing from the first amplitude to the last, no drag), which noisy
/// decrements over few swings cannot give by regression. Empty for other effects.
fn damping_starts(e: Effect, base: &Setup, xs: &[f64], ys: &[f64]) -> Vec<Setup> {
    let basis: [fn(f64) -> f64; 2] = match e {
        Effect::CoulombFriction => [|a| a * a, |_| 1.0],
        Effect::ViscousDamping => [|a| a * a, |a| a],
        _ => return vec![],
    };
    let kg = base.gravity_stiffness();
    let mut guesses: Vec<(f64, f64)> = vec![]; // (drag factor k 1/rad, effect loss coefficient)
    if let Some((c, _)) = gap::basis_fit(xs, ys, &basis).filter(|(c, _)| c[1] > 0.0) {
        guesses.push((0.75 * c[0].max(0.0), c[1]));
    }
    if e == Effect::CoulombFriction && xs.len() >= 2 {
        let a0 = (xs[0] - xs[xs.len() - 1]) / (xs.len() - 1) as f64;
        if a0 > 0.0 {
            guesses.push((0.0, a0));
        }
    }
    guesses
        .into_iter()
        .map(|(k, coef)| {
            let mut s = base.clone();
            let value = match e {
                Effect::CoulombFriction => coef * kg / 2.0,
                _ => coef * 2.0 * (kg * s.params.inertia_kgm2()).sqrt() / std::f64::consts::PI,
            };
            if s.lumped.is_some() {
                s.set(Free::DragFactor, k);
            } else {
                let p = &s.params;
                let cc = 4.0 * p.mass_kg * k / (3.0 * p.width_m * p.density_kg_m3 * p.length_m.powi(2)) - 1.0;
                let (_, lo, hi) = s.scale_and_bounds(Free::InteractionC);
                s.set(Free::InteractionC, cc.clamp(lo, hi));
            }
            let (_, lo, hi) = s.scale_and_bounds(Free::Effect(e));
            s.set(Free::Effect(e), value.clamp(lo, 0.9 * hi));
            s
        })
        .collect()
}

/// Can this fit be claimed as a verdict: better by ΔBIC ≤ −10, physically possible, its phase
/// locked to the data.
fn claimable(r: &EffectReport) -> bool {
    r.delta_bic <= CLAIM_DELTA_BIC && r.possible && r.phase_locked
}

/// Why a fitted magnitude is physically impossible (not merely unusual), if it is: at a bound of
/// the fit (so not determined by the data), friction that would have held the pendulum at its
/// release angle, a fluid that removes inertia, a hinge that cancels gravity's restoring torque.
pub fn impossible(e: Effect, value: f64, sigma: f64, setup: &Setup, release_rad: f64) -> Option<String> {
    let (_, lo, hi) = setup.scale_and_bounds(Free::Effect(e));
    if (value - lo).abs() < 1e-9 * (1.0 + lo.abs()) || (value - hi).abs() < 1e-9 * (1.0 + hi.abs()) {
        return Some("the fit ran into its bound: the data do not determine it".into());
    }
    let kg = setup.gravity_stiffness();
    match e {
        Effect::CoulombFriction => {
            let hold = kg * release_rad.sin().abs();
            (value >= hold).then(|| {
                format!("a friction torque of {value:.3e} N·m would have held the pendulum at its release angle (gravity's torque there is {hold:.3e} N·m)")
            })
        }
        Effect::ViscousDamping => (value < 0.0).then(|| "negative damping would feed energy into the swing".into()),
        Effect::AddedInertia => (value + 2.0 * sigma < 0.0 || setup.plate_inertia() + value <= 0.0)
            .then(|| format!("added inertia {value:.3e} kg·m² is negative beyond its uncertainty: a fluid can only add inertia")),
        Effect::HingeStiffness => (kg + value <= 0.0)
            .then(|| format!("a hinge stiffness of {value:.3e} N·m/rad cancels gravity's restoring {kg:.3e} N·m/rad: there would be no swing")),
        _ => None,
    }
}

/// The report of one fit with effects `effects` added.
#[allow(clippy::too_many_arguments)]
fn effect_report(name: String, effects: &[Effect], f: &Fit, delta_bic: f64, data: &Prepared, period: f64, lumped: bool, release_rad: f64) -> EffectReport {
    let mut typical = true;
    let mut words = vec![];
    let mut why_not = vec![];
    for &e in effects {
        let (v, sg) = f.value(Free::Effect(e)).unwrap_or((f64::NAN, f64::NAN));
        if let Some(w) = impossible(e, v, sg, &f.setup, release_rad) {
            why_not.push(format!("{e}: {w}"));
        }
        let (ok, w) = plausibility(e, v, &f.setup, lumped);
        typical &= ok;
        words.push(if ok { w } else { format!("outside the typical range: {w}") });
    }
    let check = phase_check(data, &f.model_observed, period);
    EffectReport {
        effect: name,
        rms_deg: f.rms_rad.to_degrees(),
        delta_bic,
        params: params_of(f),
        forecast_rms_deg: None,
        plausible: typical,
        plausibility: words.join("; "),
        possible: why_not.is_empty(),
        impossible_because: if why_not.is_empty() { None } else { Some(why_not.join("; ")) },
        phase_locked: check.passed,
        converged: f.converged,
        probability: 0.0,
    }
}

/// Posterior probabilities of the hypotheses the diagnosis weighs — `none` (the baseline), each
/// single effect, each pair tried — from their BIC on the effective sample count: P(h) ∝
/// exp(−ΔBIC_h/2), equal prior odds. BIC's e^(−BIC/2) approximates each model's marginal
/// likelihood (Schwarz), which is what a posterior needs, from fits already made; a Laplace
/// approximation would add the Hessian's determinant and a prior on every magnitude, which the
/// effect library does not have. An impossible fit, or one that lost the phase, gets 0 (it is
/// not a description of this record). Sets `probability` on every report; returns P(none).
pub fn posteriors(effects: &mut [EffectReport], pairs: &mut [EffectReport]) -> f64 {
    let admissible = |r: &EffectReport| r.possible && r.phase_locked && r.delta_bic.is_finite();
    // Relative to the best, so that no weight overflows.
    let best = effects.iter().chain(pairs.iter()).filter(|r| admissible(r)).map(|r| r.delta_bic).fold(0.0f64, f64::min);
    let w = |d: f64| (-(d - best) / 2.0).exp();
    let w_none = w(0.0);
    let total = w_none + effects.iter().chain(pairs.iter()).filter(|r| admissible(r)).map(|r| w(r.delta_bic)).sum::<f64>();
    for r in effects.iter_mut().chain(pairs.iter_mut()) {
        r.probability = if admissible(r) { w(r.delta_bic) / total } else { 0.0 };
    }
    w_none / total
}

/// The probability that the truth is what `v` claims: that its effect, one of its tied set or,
/// for a pair, its partner is at work — the posteriors of those single effects and of every pair
/// tried that holds one of them; for `none`, P(none).
pub fn verdict_probability(v: &Verdict, effects: &[EffectReport], pairs: &[EffectReport], p_none: f64) -> f64 {
    if v.effect == "none" {
        return p_none;
    }
    let singles: f64 = effects.iter().filter(|e| v.names(&e.effect)).map(|e| e.probability).sum();
    let with_one: f64 = pairs.iter().filter(|q| q.effect.split('+').any(|e| v.names(e))).map(|q| q.probability).sum();
    (singles + with_one).min(1.0)
}

/// What lowers the confidence in a verdict: a magnitude outside its typical range, a tie, a
/// forecast worse than the baseline's, a loss budget the decrement regression does not confirm,
/// a residual far above the noise, a rest off centre read as an offset.
fn verdict_flags(
    v: &mut Verdict,
    effects: &[(EffectReport, Fit, Effect)],
    pairs: &[EffectReport],
    loss: &loss::LossBudget,
    rest: Option<&loss::RestAtEnd>,
    base_forecast: Option<f64>,
    noise_deg: f64,
) {
    if v.effect == "none" {
        return;
    }
    let name = match &v.combined_with {
        Some(o) => [format!("{}+{o}", v.effect), format!("{o}+{}", v.effect)],
        None => [v.effect.clone(), v.effect.clone()],
    };
    let report = effects.iter().map(|r| &r.0).chain(pairs).find(|r| name.contains(&r.effect));
    if let Some(r) = report {
        if !r.plausible {
            v.flags.push(r.plausibility.clone());
        }
        if let (Some(fc), Some(bf)) = (r.forecast_rms_deg, base_forecast)
            && fc > bf
        {
            v.flags.push(format!("its forecast of the last 40 % ({fc:.3}°) is worse than the baseline's ({bf:.3}°)"));
        }
    }
    if !v.ambiguous_with.is_empty() {
        v.flags.push(format!("tied with {}", v.ambiguous_with.join(", ")));
    }
    if loss.model != "baseline" && !loss.agrees {
        v.flags.push("the decrement regression does not confirm the fitted loss budget term by term".into());
    }
    if v.rms_deg > 3.0 * noise_deg {
        v.flags.push(format!("the residual stays at {:.1} × the noise: something else is at work too", v.rms_deg / noise_deg.max(1e-12)));
    }
    if let Some(r) = rest.filter(|r| r.off_centre)
        && v.effect == "angle_offset"
        && v.combined_with.is_none()
    {
        v.flags.push(format!("the pendulum comes to rest {:+.2}° off centre, which dry friction explains and an offset alone does not", r.offset_deg));
    }
    if !v.flags.is_empty() {
        v.confidence = "reduced";
    }
}

/// The report when the baseline could not be locked to the record's phase: what failed and
/// where; no effect is compared against it.
fn failed_baseline(data: &Prepared, locked: &LockedFit, lumped: bool, start: &SwingStart, sims: usize) -> Diagnosis {
    let base = &locked.fit;
    let damping = gap::damping_evidence(data, &base.setup);
    let gap = gap::gap_map(data, base);
    let base_rms = base.rms_rad.to_degrees();
    let summary = format!(
        "no diagnosis: the {} model could not be locked to this record ({}); nothing is compared against it. Set a later start (--t-start) past a disturbed beginning, or check the time column and its unit",
        if lumped { "lumped" } else { "paper's" },
        locked.check.summary
    );
    let mut notes = data.notes.clone();
    if lumped {
        notes.push(lumped_note());
    }
    let (c, c_sigma) = if lumped { (f64::NAN, f64::NAN) } else { base.value(Free::InteractionC).unwrap_or((f64::NAN, f64::NAN)) };
    Diagnosis {
        baseline: Baseline {
            c,
            c_sigma,
            rms_deg: base_rms,
            bic: f64::NAN,
            mode: if lumped { "lumped" } else { "plate" },
            params: params_of(base),
            forecast_rms_deg: None,
            converged: false,
            phase: locked.check.clone(),
            reference_phase: None,
            omega_n_start_rad_s: start.omega_n_rad_s,
            windows_s: locked.windows_s.clone(),
        },
        paper: vec![],
        gap,
        damping,
        loss: None,
        rest: None,
        effects: vec![],
        none_probability: f64::NAN,
        pairs: vec![],
        verdict: Verdict {
            effect: NO_BASELINE.into(),
            combined_with: None,
            ambiguous_with: vec![],
            rms_deg: f64::NAN,
            baseline_rms_deg: base_rms,
            shrink_pct: f64::NAN,
            separate_by: None,
            advice: vec![],
            on_top_of: None,
            probability: f64::NAN,
            confidence: "none",
            flags: vec![locked.check.summary.clone()],
            summary,
        },
        limits: vec![],
        observable: data.observable,
        noise_deg: data.fit_noise.to_degrees(),
        n: base.n,
        n_eff: f64::NAN,
        t_start_s: data.t_start_s,
        notes,
        simulations: sims + locked.evals,
        curves: Curves { t_s: data.t_s.clone(), data_rad: data.observed().to_vec(), baseline_rad: base.model_observed.clone(), effect_rad: vec![] },
    }
}

/// `verdict.effect` when the baseline failed its phase check.
pub const NO_BASELINE: &str = "no_baseline";

fn verdict_words(v: &Verdict, effects: &[EffectReport], noise_deg: f64, unit: &str) -> String {
    if v.effect == "none" {
        let best = effects
            .first()
            .map(|e| {
                if e.delta_bic < 0.0 {
                    format!(" (the best candidate, {}, improves BIC by only {:.1})", e.effect, -e.delta_bic)
                } else {
                    format!(" (no candidate improves BIC; the best, {}, changes it by {:+.1})", e.effect, e.delta_bic)
                }
            })
            .unwrap_or_default();
        if v.baseline_rms_deg > 2.0 * noise_deg {
            return format!(
                "none of the candidate effects explains the gap: the model leaves {:.3}{unit} RMS against {:.3}{unit} of noise{best}; something not in the effect library is at work (see the gap map)",
                v.baseline_rms_deg, noise_deg
            );
        }
        return format!(
            "none: the paper's model with C fitted already fits to {:.3}{unit} RMS against {:.3}{unit} of noise{best}",
            v.baseline_rms_deg, noise_deg
        );
    }
    let mut s = match &v.combined_with {
        Some(o) => format!("{} together with {} explain the gap", v.effect, o),
        None => format!("{} explains the gap", v.effect),
    };
    if let Some(base) = &v.on_top_of {
        s = format!("{s}, on top of {base}");
    }
    s.push_str(&format!(": RMS {:.3}{unit} → {:.3}{unit} ({:.0} % smaller; noise {:.3}{unit})", v.baseline_rms_deg, v.rms_deg, v.shrink_pct, noise_deg));
    if !v.ambiguous_with.is_empty() {
        s.push_str(&format!("; the data cannot tell it from {} (within ΔBIC {TIE_DELTA_BIC})", v.ambiguous_with.join(", ")));
    }
    s
}

impl Verdict {
    /// Does the verdict name `effect` — as its effect, its pair partner or in its tied set?
    pub fn names(&self, effect: &str) -> bool {
        self.effect == effect || self.combined_with.as_deref() == Some(effect) || self.ambiguous_with.iter().any(|a| a == effect)
    }

    /// Its effect, partner and tied set in a few words: "a + b", "a (tied: b, c)".
    pub fn short(&self) -> String {
        let mut s = self.effect.clone();
        if let Some(p) = &self.combined_with {
            s.push_str(&format!(" + {p}"));
        }
        if !self.ambiguous_with.is_empty() {
            s.push_str(&format!(" (tied: {})", self.ambiguous_with.join(", ")));
        }
        s
    }
}

impl Diagnosis {
    /// The unit of the RMS, noise and forecast figures: "°", or "°/s" for an angular-velocity record.
    pub fn unit_deg(&self) -> &'static str {
        match self.observable {
            Observable::Angle => "°",
            Observable::AngularVelocity => "°/s",
        }
    }

    /// A readable report.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let b = &self.baseline;
        let u = self.unit_deg();
        let what = match self.observable {
            Observable::Angle => "",
            Observable::AngularVelocity => ", fitted on the angular velocity",
        };
        let _ = writeln!(s, "Diagnosis ({} mode{what}), {} samples from t = {:.3} s, noise ≈ {:.3}{u}", b.mode, self.n, self.t_start_s, self.noise_deg);
        for n in &self.notes {
            let _ = writeln!(s, "  note: {n}");
        }
        if b.mode == "lumped" {
            let get = |n: &str| b.params.iter().find(|p| p.name == n).map(|p| format!("{:.5} ± {:.5}", p.value, p.sigma)).unwrap_or_default();
            let _ = writeln!(
                s,
                "\nBaseline (φ̈ = −ω_n² sin φ − k φ̇|φ̇|, fitted): ω_n = {} rad/s, k = {} 1/rad, RMS {:.3}{u}",
                get("omega_n_rad_s"),
                get("drag_factor_per_rad"),
                b.rms_deg
            );
        } else {
            let _ = writeln!(s, "\nBaseline (paper's model, C fitted): C = {:.4} ± {:.4}, RMS {:.3}{u}", b.c, b.c_sigma, b.rms_deg);
        }
        for p in self.paper.iter().filter(|p| p.rms_deg.is_finite()) {
            let _ = writeln!(s, "Paper's model with C = {}: RMS {:.3}{u}", p.c, p.rms_deg);
        }
        let _ = writeln!(
            s,
            "Baseline check: {} (ω_n from the swings {:.4} rad/s; windows to {} s)",
            match &b.reference_phase {
                Some(r) => format!(
                    "the paper's model cannot hold the phase with its own period ({}); with the clock free it does ({}), so the record can be followed and the period is part of the gap",
                    b.phase.summary, r.summary
                ),
                None => b.phase.summary.clone(),
            },
            b.omega_n_start_rad_s,
            b.windows_s.iter().map(|w| format!("{w:.1}")).collect::<Vec<_>>().join(", ")
        );
        if !b.converged {
            let _ = writeln!(s, "\nVerdict: {}", self.verdict.summary);
            let _ = writeln!(s, "Damping-law evidence (from the data alone): {}", self.damping.summary);
            return s;
        }
        let _ = writeln!(s, "\nWhere the gap lies: {}", self.gap.summary);
        let _ = writeln!(s, "Damping-law evidence: {}", self.damping.summary);
        if let Some(l) = &self.loss {
            let _ = writeln!(s, "Loss budget: {}", l.summary);
        }
        if let Some(r) = &self.rest {
            let _ = writeln!(s, "At the end: {}", r.summary);
        }
        let _ = writeln!(
            s,
            "\n{:<20} {:>9} {:>9} {:>7} {:>10}  {:<40} plausible",
            "effect",
            format!("RMS [{u}]"),
            "ΔBIC",
            "P",
            format!("forecast{u}"),
            "parameter"
        );
        for e in self.effects.iter().chain(&self.pairs) {
            let par = e
                .params
                .iter()
                .filter(|p| !matches!(p.name.as_str(), "phi0_rad" | "omega0_rad_s" | "C" | "omega_n_rad_s" | "drag_factor_per_rad"))
                .map(|p| format!("{} = {:.4e} ± {:.1e}", p.name, p.value, p.sigma))
                .collect::<Vec<_>>()
                .join(", ");
            let fc = e.forecast_rms_deg.map(|f| format!("{f:.3}")).unwrap_or_else(|| "—".into());
            let _ = writeln!(
                s,
                "{:<20} {:>9.3} {:>9.1} {:>7.3} {:>10}  {:<40} {} ({})",
                e.effect,
                e.rms_deg,
                e.delta_bic,
                e.probability,
                fc,
                par,
                if !e.possible {
                    "IMPOSSIBLE"
                } else if !e.phase_locked {
                    "phase lost"
                } else if e.plausible {
                    "typical"
                } else {
                    "unusual"
                },
                e.impossible_because.as_deref().unwrap_or(&e.plausibility)
            );
        }
        let _ = writeln!(s, "\nVerdict: {}", self.verdict.summary);
        if self.verdict.effect != NO_BASELINE {
            let _ = writeln!(
                s,
                "Probability that the verdict is right: {:.3} (BIC weights over none ({:.3}), every effect and every pair tried)",
                self.verdict.probability, self.none_probability
            );
            let _ = writeln!(s, "Confidence: {}", self.verdict.confidence);
            for f in &self.verdict.flags {
                let _ = writeln!(s, "  flag: {f}");
            }
        }
        if let Some(sep) = &self.verdict.separate_by {
            let _ = writeln!(s, "To separate them: {sep}");
        }
        if !self.verdict.advice.is_empty() {
            let _ = writeln!(s, "To settle the tie (expected ΔBIC between {} and the closest of its rivals, simulated):", self.verdict.effect);
            for a in &self.verdict.advice {
                let each: Vec<String> = a.against.iter().map(|x| format!("{} {:.0}", x.effect, x.delta_bic)).collect();
                let _ = writeln!(s, "  {}: ΔBIC ≈ {:.0} ({})", a.experiment, a.delta_bic, each.join(", "));
            }
            if self.verdict.advice[0].delta_bic < -CLAIM_DELTA_BIC {
                let _ = writeln!(
                    s,
                    "  none is expected to settle it (ΔBIC ≥ {}): an independent measurement is needed (see \"To separate them\")",
                    -CLAIM_DELTA_BIC
                );
            }
        }
        if !self.limits.is_empty() {
            let v = &self.verdict;
            let on = match (&v.combined_with, v.effect.as_str()) {
                (_, "none") => "the baseline".to_string(),
                (Some(o), e) => format!("the verdict's model ({e} + {o})"),
                (None, e) => format!("the verdict's model ({e})"),
            };
            let _ = writeln!(s, "\nRuled out (the smallest magnitude this record would have detected, at ΔBIC {CLAIM_DELTA_BIC}, on top of {on}):");
            // Limits scale with the residual: where the model leaves far more than the noise, it
            // is the misfit that hides an effect, and a better model would rule out more.
            if v.rms_deg > 3.0 * self.noise_deg {
                let _ = writeln!(
                    s,
                    "  (the residual is {:.0} × the noise, so these limits are set by what the model misses, not by the noise)",
                    v.rms_deg / self.noise_deg.max(1e-12)
                );
            }
            for l in &self.limits {
                let _ = writeln!(s, "  {}", l.words);
            }
        }
        s
    }
}
