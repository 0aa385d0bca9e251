//! Diagnosing the sim-to-real gap: where the paper's model departs from a measurement, which
//! unmodelled effect causes it, and how far the gap shrinks once that effect is added.
//!
//! The procedure, for a free-decay record φ(t) and the plate's geometry:
//! 1. **Baseline**: the paper's model with C and the state at the first sample fitted
//!    ([`crate::fit`]); also the paper's two values C = 0.25 and C = 0.5 (state fitted).
//! 2. **Gap map** ([`gap`]): per half-swing, data against the baseline — amplitude, half-period,
//!    oscillation centre — decomposed into period, decay, offset and start-up parts, in numbers
//!    and words; and the damping-law evidence (decrement regressed on amplitude).
//! 3. **Sensor terms** (zero offset and drift, a gyroscope's bias): decided once on the
//!    baseline ([`sensor_terms`]), then fitted in every hypothesis as nuisance parameters.
//! 4. **Effects**: each physical effect of the model layer, and every pair of them, is added
//!    and the model refitted; reported are its parameter ± uncertainty in physical units, RMS,
//!    ΔBIC against the baseline, a forecast error (fit the first 60 % of the record, predict the
//!    rest) and whether the fitted magnitude is physically plausible for this geometry.
//! 5. **Verdict** ([`hypothesis`]): posteriors from the BICs under a prior on model size, twins
//!    merged into classes, `none` while its class holds P ≥ 0.5, else the most probable class;
//!    the probabilities stated recalibrated on records whose physics the library lacks
//!    ([`recalibrate`]); the confidence words from the verdict's stated probability alone.
//!
//! BIC uses an effective number of samples n_eff = n/τ, τ the integrated autocorrelation time
//! of the best fit's residual ([`effective_n`]): quantised or oversampled records have
//! correlated errors, and a misfit that no hypothesis removes is correlated over a swing;
//! counting either as independent samples would make every small improvement look decisive.

pub mod advice;
// Native only, as `fit::shooting`.
#[cfg(not(target_arch = "wasm32"))]
pub mod audit;
pub mod blind;
pub mod gap;
pub mod hypothesis;
pub mod limits;
pub mod loss;
pub mod misspec;
pub mod plots;
pub mod realism;
pub mod recalibrate;
pub mod report;

use std::fmt;

use serde::Serialize;

use crate::data::Measurement;
use crate::fit::lm::LmOptions;
use crate::fit::robust::{LockedFit, PhaseCheck, best_locked, fit_locked, phase_check, plate_period_note, plate_starts, swing_start, window};
use crate::fit::{Fit, FitError, Free, Prepared, Setup, fit_seeded, fit_with, initial_state, median, prepare, swing_estimates};
use crate::model::{Effect, Observable, Params};
use crate::par::par_map;
use crate::trig;

pub use gap::{DampingEvidence, Gap};
pub use hypothesis::{Confidence, Hypothesis};
pub use report::Report;

/// "Very strong" evidence (Kass & Raftery): a sensor term is kept, a detection limit is drawn
/// and an experiment is said to settle twins at a ΔBIC this far below zero.
pub const CLAIM_DELTA_BIC: f64 = -10.0;
/// Two hypotheses whose fitted predictions the record could separate by less than this ΔBIC
/// are twins ([`hypothesis::twins`]; the bound of "positive" evidence).
pub const TIE_DELTA_BIC: f64 = 6.0;
/// The blind tests' bound on a verdict's twins (a verdict that twins everything says nothing).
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
    /// Effects the rig cannot have, as its owner knows (a rigid arm makes no conical swing; an
    /// encoder on the axle has no zero offset worth fitting): never fitted, weighed or given a
    /// limit; a note says so ([`ruled_out_note`]).
    pub ruled_out: Vec<Effect>,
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
    /// `plate` or `lumped`.
    pub mode: Mode,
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
    /// The hypothesis: one effect (`viscous_damping`, …) or a pair (serialised as the two names
    /// joined by `+`).
    pub effect: Hypothesis,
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
    /// False when the magnitude is physically impossible (see [`impossible`]) or an effect
    /// fitted to its neutral value (`nested_in`): only then is it disqualified.
    pub possible: bool,
    /// Why it is impossible.
    pub impossible_because: Option<String>,
    /// The smaller hypothesis this fit is, where an effect of it fitted to its neutral value,
    /// the edge of its range (no friction at all): disqualified here, it is scored there.
    pub nested_in: Option<Hypothesis>,
    /// True when the fit passed the phase check over the whole record.
    pub phase_locked: bool,
    /// True when the optimiser converged.
    pub converged: bool,
    /// Probability that this hypothesis is the truth, among none, every single effect and every
    /// pair: its posterior ([`hypothesis::posteriors`]) rescaled with the verdict's
    /// ([`recalibrate::Rescale`]); 0 for an impossible fit.
    pub probability: f64,
}

/// What a fit's magnitude says of its hypothesis, as the reports show it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FitStatus {
    /// In its typical range.
    Typical,
    /// Outside its typical range: flagged, not vetoed.
    Unusual,
    /// Physically impossible: disqualified.
    Impossible,
    /// An effect fitted to its neutral value: the smaller hypothesis, scored there.
    Nested,
    /// The refit did not hold the record's phase.
    PhaseLost,
}

impl FitStatus {
    /// `typical`, `unusual`, `impossible`, `nested`, `phase lost`.
    pub fn name(self) -> &'static str {
        match self {
            FitStatus::Typical => "typical",
            FitStatus::Unusual => "unusual",
            FitStatus::Impossible => "impossible",
            FitStatus::Nested => "nested",
            FitStatus::PhaseLost => "phase lost",
        }
    }
}

/// Serialised as its name ([`FitStatus::name`]).
impl Serialize for FitStatus {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl EffectReport {
    /// Its status and why, in words: the one rule the text report and the page both show.
    pub fn status(&self) -> (FitStatus, String) {
        if let Some(why) = &self.impossible_because {
            (FitStatus::Impossible, why.clone())
        } else if let Some(n) = self.nested_in {
            let gone: Vec<String> = self.effect.effects().filter(|&x| !n.contains(x)).map(|x| x.to_string()).collect();
            (FitStatus::Nested, format!("{} fitted to its neutral value (none of it): the same fit as {n}, scored there", gone.join(" and ")))
        } else if !self.phase_locked {
            (FitStatus::PhaseLost, format!("the refitted model does not hold the record's phase; {}", self.plausibility))
        } else if self.plausible {
            (FitStatus::Typical, self.plausibility.clone())
        } else {
            (FitStatus::Unusual, self.plausibility.clone())
        }
    }
}

/// What the baseline is: the paper's plate model (C fitted) or, for pendulums that are not the
/// paper's plate, the lumped model (ω_n and a drag factor fitted). Serialised as `plate`,
/// `lumped`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    Plate,
    Lumped,
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(match self {
            Mode::Plate => "plate",
            Mode::Lumped => "lumped",
        })
    }
}

/// The conclusion.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Verdict {
    /// The effect that explains the gap, or `none` (serialised as its name).
    pub effect: Hypothesis,
    /// A second effect needed with it (pairs), if any.
    pub combined_with: Option<Effect>,
    /// Effects the record cannot tell from the verdict's (its class' other members: their
    /// fitted predictions differ by less than the record can show, [`hypothesis::twins`]).
    pub ambiguous_with: Vec<Effect>,
    /// Every hypothesis in the verdict's class, most probable first.
    pub class: Vec<Hypothesis>,
    /// RMS after adding the effect, degrees (the baseline's for `none`).
    pub rms_deg: f64,
    /// RMS of the baseline, degrees.
    pub baseline_rms_deg: f64,
    /// (1 − rms/baseline) × 100.
    pub shrink_pct: f64,
    /// What measurement would tell the twins apart.
    pub separate_by: Option<String>,
    /// For twins: candidate experiments with the ΔBIC each is expected to put between the
    /// verdict's effect and its twins, best first ([`advice`]); empty without twins.
    pub advice: Vec<advice::Advice>,
    /// For a damping verdict: the loss it adds to, e.g. "the paper's quadratic drag (62 % …)".
    pub on_top_of: Option<String>,
    /// The probability that the verdict is right: its class' posterior ([`hypothesis::decide`])
    /// recalibrated on records whose physics the library lacks ([`recalibrate`]).
    pub probability: f64,
    /// The verdict class' posterior as the library's hypotheses weigh it, before the
    /// recalibration (what [`recalibrate::fit`] is fitted on).
    pub posterior: f64,
    /// The probability that something beyond the paper's model is at work: 1 − P(none).
    pub something_probability: f64,
    /// `high` (P ≥ 0.9), `moderate` (≥ 0.6) or `low`, from the probability alone.
    pub confidence: Confidence,
    /// What to keep in mind with it, in words (does not change the confidence).
    pub flags: Vec<String>,
    /// The sensor's own terms the record needs (fitted in every hypothesis, never the verdict).
    pub sensor: Vec<SensorTerm>,
    /// The verdict in words.
    pub summary: String,
}

/// A sensor term: nuisance, not physics.
#[derive(Clone, Debug, Serialize)]
pub struct SensorTerm {
    pub effect: Effect,
    /// Fitted value in the verdict's model, SI (the unit is the effect's parameter suffix).
    pub value: f64,
    /// Its standard uncertainty.
    pub sigma: f64,
    /// In words, e.g. "sensor zero off by 0.46° (plausible below 5°)".
    pub words: String,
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
    /// Probability of `none`'s class: its posterior ([`hypothesis::decide`]) rescaled with the
    /// verdict's ([`recalibrate::Rescale`]).
    pub none_probability: f64,
    /// Probability of `none` alone (its class may hold effects the record cannot tell from it),
    /// rescaled the same way: with the effects' and the pairs' it sums to one, or to the
    /// verdict's probability where nothing outside its class has any posterior.
    pub none_own_probability: f64,
    /// Every pair of candidate effects, best first.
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
    /// The power of the tempered likelihood the posteriors use ([`tempering`]): 1, or below it
    /// when even the best fit leaves more than 3 × the noise.
    pub tempering: f64,
    /// The model discrepancy at the middle of its scale, degrees ([`DISCREPANCY`] × the best
    /// model's swing RMS): added in quadrature to every hypothesis' residual.
    pub discrepancy_deg: f64,
    /// Data time at which the model starts, s.
    pub t_start_s: f64,
    /// Where the free decay ends before the record does (a hand, a knock, a second lift, rest,
    /// a lost track): its time and why; the rest of the record is not fitted. `null` when the
    /// record runs free to its end.
    pub free_decay_end: Option<crate::fit::FreeDecayEnd>,
    /// Where the model starts and why ("released at t = 0.256 s (…)", or "model starts at
    /// t = … s (set by hand)"); `null` when it starts at the first sample with no lead-in.
    pub release: Option<String>,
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
    pub effect_rad: Vec<(Hypothesis, Vec<f64>)>,
    /// The verdict's model (none for a `none` verdict), rad.
    pub verdict_rad: Option<(Hypothesis, Vec<f64>)>,
}

/// BIC with an effective sample count.
pub fn bic(rss: f64, n: usize, p: usize, n_eff: f64) -> f64 {
    let n = n as f64;
    n_eff * (rss / n).max(1e-300).ln() + p as f64 * n_eff.max(2.0).ln()
}

/// Lags summed at most by [`effective_n`] (a misfit correlated longer than this is counted as
/// correlated over this many samples: fewer samples than that would be too soft).
const MAX_ACF_LAG: usize = 4000;

/// Effective number of independent samples of a residual: n/τ, with τ = 1 + 2 Σₖ ρₖ its
/// integrated autocorrelation time, summed by Geyer's initial positive sequence (lags taken in
/// pairs, ρ₂ₘ + ρ₂ₘ₊₁, while the pair sums stay positive; Geyer 1992, "Practical Markov chain
/// Monte Carlo", Statist. Sci. 7). White noise gives n; a quantised or oversampled record, or a
/// misfit that no model removes and that is correlated over a swing, gives the few independent
/// pieces of evidence it holds. Hand-written: an autocovariance over a bounded number of lags,
/// no crate needed.
pub fn effective_n(residual: &[f64]) -> f64 {
    let n = residual.len();
    if n < 3 {
        return n as f64;
    }
    let mean = residual.iter().sum::<f64>() / n as f64;
    let d: Vec<f64> = residual.iter().map(|r| r - mean).collect();
    let c0: f64 = d.iter().map(|x| x * x).sum();
    if c0 <= 0.0 {
        return n as f64;
    }
    let rho = |k: usize| d[..n - k].iter().zip(&d[k..]).map(|(a, b)| a * b).sum::<f64>() / c0;
    let mut tau = -1.0;
    let mut m = 0;
    while 2 * m + 1 < (n / 2).min(MAX_ACF_LAG) {
        let g = if m == 0 { 1.0 + rho(1) } else { rho(2 * m) + rho(2 * m + 1) };
        if g <= 0.0 {
            break;
        }
        tau += 2.0 * g;
        m += 1;
    }
    (n as f64 / tau.max(1.0)).clamp(10.0_f64.min(n as f64), n as f64)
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
    let pred = p.predict(setup, setup.rtol_for(p.rtol, &[])).ok()?;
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
/// …and of its two screening fits on the first periods, which only compare their RSS.
const SCREEN_OPTIONS: LmOptions = LmOptions { covariance: false, ..REFIT_OPTIONS };

/// Optimiser settings of a forecast's fit to the head of the record: it starts at the full fit's
/// solution, and a forecast RMS needs two digits, not the last 1e-7 of the cost (nor a covariance).
const FORECAST_OPTIONS: LmOptions = LmOptions { max_iter: 12, ftol: 1e-5, covariance: false, ..FIT_OPTIONS };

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
    /// The verdict the limits are on top of and the advice separates (for their report).
    pub verdict: report::VerdictModel,
    /// The record's noise, in the verdict's unit.
    pub noise_deg: f64,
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
    /// Their part of the report ([`Report::limits`], [`Report::advice`]).
    pub limits_report: report::LimitsReport,
    pub advice_report: Option<report::AdviceReport>,
}

impl FollowUp {
    /// The limits (unless `with_limits` is false) and the advice.
    pub fn run(&self, with_limits: bool) -> FollowUpResult {
        let before = self.data.sims.get();
        let limits = if with_limits { self.limits.run(&self.data) } else { vec![] };
        let advice = self.advice.as_ref().map(|a| a.run(&self.data)).unwrap_or_default();
        let limits_report = report::limits_report(self.verdict, self.noise_deg, &limits);
        let advice_report = report::advice_report(self.verdict, &advice);
        FollowUpResult { limits, advice, simulations: self.data.sims.get() - before, limits_report, advice_report }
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
    let mut d = Diagnoser::new(m, params, opts)?;
    d.run_rounds()?;
    let (d, follow) = d.finish()?;
    Ok((d, Some(follow)))
}

/// A diagnosis ([`diagnose_staged`]) as rounds of independent jobs: each candidate effect
/// alone, then each pair, then the forecasts. A job's result depends only on the job and the
/// rounds before it, so the jobs of a round can run anywhere, in any order:
/// [`Diagnoser::run_rounds`] shares them between threads ([`par_map`]); the page, whose wasm has
/// one thread, between two workers, each holding a `Diagnoser` of the same record, which pass
/// each other what their jobs found before either advances. What a job finds is always passed
/// as numbers ([`Fit::to_f64s`]), here as in the page, so the two give the same diagnosis.
pub struct Diagnoser {
    opts: DiagnoseOptions,
    b: Baselined,
    round: Round,
}

/// Where a [`Diagnoser`] is.
enum Round {
    /// Stage 2a: each candidate effect on top of the baseline.
    Singles { candidates: Vec<Effect>, dec: (Vec<f64>, Vec<f64>) },
    /// Stage 2b: the pairs ([`pair_jobs`]).
    Pairs { candidates: Vec<Effect>, dec: (Vec<f64>, Vec<f64>), singles: Vec<(Effect, Fit)>, jobs: Vec<(Effect, Effect)> },
    /// Stages 3 and 4 done; the forecasts of the baseline and of the `fits` (indices into the
    /// weighed reports, [`forecast_fits`]).
    Forecasts { weighed: Box<Weighed>, decided: Box<Decided>, fits: Vec<usize> },
    /// Everything but the report, which [`Diagnoser::finish`] writes.
    Report { weighed: Box<Weighed>, decided: Box<Decided>, forecasts: Vec<Option<f64>> },
    /// After a round that could not be advanced ([`Diagnoser::advance`]'s error).
    Failed,
}

impl Diagnoser {
    /// Stage 1, the baseline ([`baselined`]), and the first round's jobs.
    pub fn new(m: &Measurement, params: &Params, opts: &DiagnoseOptions) -> Result<Diagnoser, FitError> {
        let b = baselined(m, params, opts)?;
        let round = Round::Singles { candidates: candidate_effects(&b, opts), dec: gap::decrements(&b.data) };
        let mut d = Diagnoser { opts: opts.clone(), b, round };
        if d.jobs() == 0 {
            d.advance(&[])?;
        }
        Ok(d)
    }

    /// The current round's jobs (0: [`Diagnoser::finish`] is next).
    pub fn jobs(&self) -> usize {
        match &self.round {
            Round::Singles { candidates, .. } => candidates.len(),
            Round::Pairs { jobs, .. } => jobs.len(),
            Round::Forecasts { fits, .. } => 1 + fits.len(),
            Round::Report { .. } | Round::Failed => 0,
        }
    }

    /// Run job `i` of the current round (`None` past its last): what it found, as numbers for
    /// [`Diagnoser::advance`] (a fit as [`Fit::to_f64s`], a forecast's RMS in degrees as one
    /// number; nothing where there is none).
    pub fn run(&self, i: usize) -> Option<Vec<f64>> {
        let b = &self.b;
        let numbers = |f: Option<Fit>| f.as_ref().map(Fit::to_f64s).unwrap_or_default();
        match &self.round {
            Round::Singles { candidates, dec } => candidates.get(i).map(|&e| numbers(fit_single(b, e, dec))),
            Round::Pairs { jobs, singles, .. } => jobs.get(i).map(|&j| numbers(fit_pair(b, j, singles))),
            Round::Forecasts { weighed, fits, .. } => {
                let fit = if i == 0 { Some(&b.base) } else { fits.get(i - 1).map(|&k| &weighed.reports[k].1) };
                fit.map(|f| forecast(&b.data, f).into_iter().collect())
            }
            Round::Report { .. } | Round::Failed => None,
        }
    }

    /// Simulations run against the record so far (by this worker, and by others as
    /// [`Diagnoser::add_simulations`] tells it).
    pub fn simulations(&self) -> usize {
        self.b.data.sims.get()
    }

    /// Count `n` simulations another worker ran for this diagnosis (its jobs').
    pub fn add_simulations(&self, n: usize) {
        self.b.data.sims.add_n(n);
    }

    /// The next round with jobs (or the report), from what every job of this one found, in
    /// job order, as [`Diagnoser::run`] gave it. An error (results that are not this round's)
    /// leaves the diagnosis unable to go on.
    pub fn advance(&mut self, found: &[Vec<f64>]) -> Result<(), FitError> {
        let mut found = found;
        loop {
            if found.len() != self.jobs() {
                self.round = Round::Failed;
                return Err(FitError("the results passed are not those of the diagnosis' current round".into()));
            }
            self.round = match std::mem::replace(&mut self.round, Round::Failed) {
                Round::Singles { candidates, dec } => {
                    let mut singles = vec![];
                    for (&e, v) in candidates.iter().zip(found) {
                        if let Some(f) = self.fit_from(&[e], v)? {
                            singles.push((e, f));
                        }
                    }
                    let jobs = pair_jobs(&candidates, &singles);
                    Round::Pairs { candidates, dec, singles, jobs }
                }
                Round::Pairs { candidates, dec, singles, jobs } => {
                    let mut pairs = vec![];
                    for (&(a, b), v) in jobs.iter().zip(found) {
                        if let Some(f) = self.fit_from(&[a, b], v)? {
                            pairs.push((Hypothesis::pair(a, b), f));
                        }
                    }
                    let b = &self.b;
                    let singles = singles_from_pairs(&b.data, &b.free, singles, &pairs);
                    let n_pairs_space = candidates.len() * candidates.len().saturating_sub(1) / 2;
                    let weighed = weigh(b, Fitted { candidates, n_pairs_space, singles, pairs, dec }, self.opts.lumped)?;
                    let decided = Box::new(decide_verdict(b, &weighed, self.opts.lumped));
                    let fits = forecast_fits(&weighed);
                    let weighed = Box::new(weighed);
                    if self.opts.no_forecast { Round::Report { weighed, decided, forecasts: vec![] } } else { Round::Forecasts { weighed, decided, fits } }
                }
                Round::Forecasts { weighed, decided, .. } => Round::Report { weighed, decided, forecasts: found.iter().map(|v| v.first().copied()).collect() },
                r => r,
            };
            found = &[];
            if self.jobs() > 0 || matches!(self.round, Round::Report { .. } | Round::Failed) {
                return Ok(());
            }
        }
    }

    /// The fit of the unknowns of the baseline and `effects` that a job found (`None`: none).
    fn fit_from(&self, effects: &[Effect], v: &[f64]) -> Result<Option<Fit>, FitError> {
        if v.is_empty() {
            return Ok(None);
        }
        let mut free = self.b.free.clone();
        free.extend(effects.iter().map(|&e| Free::Effect(e)));
        Fit::from_f64s(free, &self.b.base.setup, v).map(Some)
    }

    /// Run every round here, its jobs shared between threads ([`par_map`]).
    pub fn run_rounds(&mut self) -> Result<(), FitError> {
        while self.jobs() > 0 {
            let jobs: Vec<usize> = (0..self.jobs()).collect();
            let found: Vec<Vec<f64>> = par_map(&jobs, |&i| self.run(i).unwrap_or_default());
            self.advance(&found)?;
        }
        Ok(())
    }

    /// Once the hypotheses are fitted: the baseline, and each hypothesis with its fit, in
    /// fitting order (singles, then pairs).
    #[cfg(not(target_arch = "wasm32"))]
    fn fitted(&self) -> Option<(&Baselined, Vec<(Hypothesis, &Fit)>)> {
        let w = match &self.round {
            Round::Forecasts { weighed, .. } | Round::Report { weighed, .. } => weighed,
            _ => return None,
        };
        Some((&self.b, w.reports.iter().map(|(_, f, h)| (*h, f)).collect()))
    }

    /// Stage 5, the report, once every round is done; and the follow-up left to run.
    pub fn finish(self) -> Result<(Diagnosis, FollowUp), FitError> {
        match self.round {
            Round::Report { weighed, decided, forecasts } => Ok(assemble(self.b, *weighed, *decided, &forecasts, &self.opts)),
            _ => Err(FitError("the diagnosis has rounds still to run".into())),
        }
    }
}

/// Stage 1 of a diagnosis ([`diagnose_staged`]): the record as fitted (from the release to the
/// end of the free decay), the baseline through growing windows, the sensor's nuisance terms
/// decided on it, the paper's two C values.
struct Baselined {
    data: Prepared,
    /// The first swing's period, s.
    period: f64,
    /// ω_n from the swings, rad/s.
    omega_n_start_rad_s: f64,
    /// The paper's (or the lumped) model as fitted, with its phase check over the whole record.
    locked: LockedFit,
    /// In plate mode, the check of a fit with the clock free, where the model cannot hold the
    /// phase with its own period.
    reference: Option<PhaseCheck>,
    /// The baseline with the kept sensor terms, and its unknowns: every hypothesis adds to it.
    base: Fit,
    free: Vec<Free>,
    /// The sensor terms kept ([`sensor_terms`]), and every term's RSS fitted alone.
    sensor: Vec<Effect>,
    sensor_alone: Vec<(Effect, f64)>,
    paper: Vec<PaperFit>,
    /// The release's size, rad.
    release_rad: f64,
    /// In plate mode, where the record's period is far from the plate's ([`plate_period_note`]).
    geometry_note: Option<String>,
}

fn baselined(m: &Measurement, params: &Params, opts: &DiagnoseOptions) -> Result<Baselined, FitError> {
    let data = prepare(m, opts.t_start_s)?;
    let init = initial_state(&data);
    let (_, k_est, _, _) = swing_estimates(&data);
    let Some(start) = swing_start(&data) else {
        return Err(FitError("the record shows no complete swing above the noise: nothing to diagnose".into()));
    };
    let period = start.first_period_s;
    let lumped = opts.lumped;

    // 1. Baseline: start values from the swings (ω_n from half-periods against amplitude, the
    // drag from the decay of 1/A), then windows that grow while the phase stays locked
    // (fit::robust); multi-start on C in plate mode.
    let free = base_free(lumped);
    let starts = if lumped { vec![Setup::lumped(start.omega_n_rad_s, k_est, init, data.t_start_s)] } else { plate_starts(params, init, data.t_start_s, k_est) };
    let mut locked = best_locked(&data, &starts, &free, period, &FIT_OPTIONS)?;
    // In plate mode the period is the geometry's: a model whose period is off cannot hold the
    // phase of a long record, and that is the gap to diagnose, not a failed fit. Whether the
    // record can be followed at all is checked with the clock free (a reference fit); if that
    // locks, the baseline is the paper's model refitted from the reference's phase-locked state
    // (the best it can do), and its own phase drift is reported as part of the gap.
    let mut reference: Option<PhaseCheck> = None;
    if !locked.check.passed && !lumped {
        let mut rfree = free.clone();
        rfree.push(Free::Effect(Effect::TimeScale));
        let mut rs = starts[0].clone();
        rs.set(Free::Effect(Effect::TimeScale), 1.0);
        if let Ok(r) = fit_locked(&data, &rs, &rfree, period, &FIT_OPTIONS)
            && r.check.passed
        {
            let mut bs = r.fit.setup.clone();
            bs.set(Free::Effect(Effect::TimeScale), 1.0);
            if let Ok(f) = fit_with(&data, &bs, &free, &FIT_OPTIONS)
                && f.rss < locked.fit.rss
            {
                locked.check = phase_check(&data, &f.model_observed, period);
                locked.fit = f;
            }
            reference = Some(r.check);
        }
    }
    // No gate: a baseline that cannot hold the phase is the best the paper's model does on this
    // record, and its drift is part of the gap (the baseline check says where it is lost); every
    // hypothesis is still fitted and weighed against it.
    let mut free = free;
    let mut base = locked.fit.clone();
    let release_rad = (data.phi_rad[0] - median(&data.phi_rad)).abs().max(base.setup.init.phi_rad.abs());

    // 1b. The sensor's own terms (zero offset and drift, a gyroscope's bias): nuisance
    // parameters, decided once on the baseline and then fitted in every hypothesis.
    let (sensor, sensor_alone) = sensor_terms(&data, &base, &opts.ruled_out);
    if let Some(f) = sensor.fit {
        free = f.free.clone();
        base = f;
    }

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
            paper.push(PaperFit { c, rms_deg: f.rms_rad.to_degrees() });
        }
    }

    Ok(Baselined {
        data,
        period,
        omega_n_start_rad_s: start.omega_n_rad_s,
        geometry_note: if lumped { None } else { plate_period_note(params, start.omega_n_rad_s) },
        locked,
        reference,
        base,
        free,
        sensor: sensor.effects,
        sensor_alone,
        paper,
        release_rad,
    })
}

/// Stage 2: every candidate effect alone and every pair of them, fitted on top of the baseline.
struct Fitted {
    /// The candidate effects (the mode's physical ones less those ruled out).
    candidates: Vec<Effect>,
    /// How many pairs the candidates make (the prior's count, whether or not each was fitted).
    n_pairs_space: usize,
    singles: Vec<(Effect, Fit)>,
    pairs: Vec<(Hypothesis, Fit)>,
    /// The decrements per half-swing against amplitude ([`gap::decrements`]).
    dec: (Vec<f64>, Vec<f64>),
}

/// Stage 2's candidate effects: the mode's physical ones less those ruled out.
fn candidate_effects(b: &Baselined, opts: &DiagnoseOptions) -> Vec<Effect> {
    Effect::candidates(opts.lumped, b.data.observable).into_iter().filter(|e| e.info().sensor.is_none() && !opts.ruled_out.contains(e)).collect()
}

/// Stage 2a, one job: the effect `e` fitted on top of the baseline (`dec`: the decrements per
/// half-swing against amplitude, [`gap::decrements`], for a damping effect's second start).
fn fit_single(b: &Baselined, e: Effect, dec: &(Vec<f64>, Vec<f64>)) -> Option<Fit> {
    let Baselined { data, period, locked, base, free, .. } = b;
    let (period, (dec_x, dec_y)) = (*period, dec);
    let mut s = base.setup.clone();
    s.set(Free::Effect(e), e.info().neutral);
    let mut fr = free.clone();
    fr.push(Free::Effect(e));
    let mut f = fit_seeded(data, &s, &fr, &FIT_OPTIONS, Some(base)).ok()?;
    // A damping effect also starts from what the decrements say (the two-term regression of
    // the drag with this loss): from the baseline, where the drag has absorbed all the loss,
    // a large friction is a long way off and the fit can stall short of it.
    for s2 in damping_starts(e, &base.setup, dec_x, dec_y) {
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
        let screen = window(data, data.t_s[0] + REFIT_SCREEN_PERIODS * period);
        if screen.t_s.len() < data.t_s.len() {
            let first = fit_seeded(&screen, &f.setup, &fr, &SCREEN_OPTIONS, f.prefix_seed(screen.t_s.len()).as_ref());
            let other = fit_locked(&screen, &s2, &fr, period, &SCREEN_OPTIONS);
            if let (Ok(a), Ok(b)) = (&first, &other)
                && !(b.fit.rss < (1.0 - REFIT_SCREEN_GAIN) * a.rss)
            {
                continue;
            }
        }
        if let Ok(g) = fit_locked(data, &s2, &fr, period, &REFIT_OPTIONS)
            && g.fit.rss < f.rss
        {
            f = g.fit;
        }
    }
    // From a baseline that cannot hold the phase, an effect that fixes the period may need
    // the growing windows too.
    if !locked.check.passed
        && !phase_check(data, &f.model_observed, period).passed
        && let Ok(g) = fit_locked(data, &s, &fr, period, &FIT_OPTIONS)
    {
        return Some(if g.fit.rss < f.rss { g.fit } else { f });
    }
    Some(f)
}

/// Stage 2b's jobs: every pair of candidates, each as (the effect whose single fit is the
/// better, the other): the pair starts from that single (the other effect added at its
/// neutral value), and again from the other single where that does better (screened on the
/// first periods of a long record). A pair neither of whose singles could be fitted is left out.
fn pair_jobs(candidates: &[Effect], singles: &[(Effect, Fit)]) -> Vec<(Effect, Effect)> {
    let single_of = |e: Effect| single_of(singles, e);
    let mut jobs = vec![];
    for (i, &a) in candidates.iter().enumerate() {
        for &b in &candidates[i + 1..] {
            jobs.push(match (single_of(a), single_of(b)) {
                (Some(x), Some(y)) if y.rss < x.rss => (b, a),
                (Some(_), _) => (a, b),
                (None, Some(_)) => (b, a),
                (None, None) => continue,
            });
        }
    }
    jobs
}

/// The fit of `e` among `singles`.
fn single_of(singles: &[(Effect, Fit)], e: Effect) -> Option<&Fit> {
    singles.iter().find(|(x, _)| *x == e).map(|(_, f)| f)
}

/// Stage 2b, one job: the pair (`a`, `b`) of [`pair_jobs`] fitted from `a`'s single fit and,
/// where that promises better, from `b`'s.
fn fit_pair(bl: &Baselined, (a, b): (Effect, Effect), singles: &[(Effect, Fit)]) -> Option<Fit> {
    let Baselined { data, period, free, .. } = bl;
    let period = *period;
    let single_of = |e: Effect| single_of(singles, e);
    let seed = single_of(a)?;
    let mut fr = free.clone();
    fr.push(Free::Effect(a));
    fr.push(Free::Effect(b));
    let mut s = seed.setup.clone();
    s.set(Free::Effect(b), b.info().neutral);
    let mut best = fit_seeded(data, &s, &fr, &PAIR_OPTIONS, Some(seed)).ok();
    // A second start, from the other effect's single fit (the first effect added at
    // neutral): from one start a pair can stop at a nearby optimum. On a long record it
    // must first do better on the first periods, both fitted there.
    if let (Some(other), Some(f)) = (single_of(b), best.as_ref()) {
        let mut s2 = other.setup.clone();
        s2.set(Free::Effect(a), a.info().neutral);
        let screen = window(data, data.t_s[0] + REFIT_SCREEN_PERIODS * period);
        let promising = screen.t_s.len() == data.t_s.len() || {
            let first = fit_seeded(&screen, &f.setup, &fr, &SCREEN_OPTIONS, f.prefix_seed(screen.t_s.len()).as_ref());
            let second = fit_seeded(&screen, &s2, &fr, &SCREEN_OPTIONS, other.prefix_seed(screen.t_s.len()).as_ref());
            matches!((&first, &second), (Ok(x), Ok(y)) if y.rss < (1.0 - REFIT_SCREEN_GAIN) * x.rss)
        };
        if promising
            && let Ok(g) = fit_seeded(data, &s2, &fr, &PAIR_OPTIONS, Some(other))
            && g.rss < f.rss
        {
            best = Some(g);
        }
    }
    best
}

/// A pair that fits better than one of its singles, with the other effect within
/// [`NEUTRAL_SIGMAS`] of its neutral value and more RSS gained than that effect explains, is
/// that single at a better optimum, one the single's
/// own fit did not reach (dry friction on a record that comes to rest: the pair's second
/// unknown gave the search a way round a stick that stalled it). The single is refitted from
/// the pair's solution with the partner at neutral, and kept where it does better; else the
/// single would lose to a pair that is itself with nothing added, at full weight.
fn singles_from_pairs(data: &Prepared, free: &[Free], mut singles: Vec<(Effect, Fit)>, pairs: &[(Hypothesis, Fit)]) -> Vec<(Effect, Fit)> {
    // A plain loop, not `par_map`: the case is rare, and each instantiation of it is code in the
    // page's wasm, which has a size budget.
    for (h, pf) in pairs {
        let Hypothesis::Pair(a, b) = *h else { continue };
        for (m, o) in [(a, b), (b, a)] {
            let Some(k) = singles.iter().position(|(e, _)| *e == m) else { continue };
            let Some((v, sigma)) = pf.value(Free::Effect(o)) else { continue };
            let t = (v - o.info().neutral).abs() / sigma;
            // At the single's optimum the pair gains about t²·s² (s² its residual variance, t
            // the partner's own t-statistic: the F-test's identity); a gain of twice that and
            // more is an optimum the single missed.
            let s2 = pf.rss / pf.n.saturating_sub(pf.free.len()).max(1) as f64;
            if !(t <= NEUTRAL_SIGMAS && singles[k].1.rss - pf.rss > 2.0 * (1.0 + t * t) * s2) {
                continue;
            }
            let mut s = pf.setup.clone();
            s.set(Free::Effect(o), o.info().neutral);
            let mut fr = free.to_vec();
            fr.push(Free::Effect(m));
            if let Ok(f) = fit_seeded(data, &s, &fr, &FIT_OPTIONS, None)
                && f.rss < singles[k].1.rss
            {
                singles[k].1 = f;
            }
        }
    }
    singles
}

/// Stage 3: every hypothesis scored on one effective sample count and tempered by the misfit,
/// its posterior averaged over the discrepancy's scales, the classes of twins, the decision and
/// its recalibration.
struct Weighed {
    /// Each fitted hypothesis' report, fit and name, in fitting order (singles, then pairs); the
    /// probabilities recalibrated.
    reports: Vec<(EffectReport, Fit, Hypothesis)>,
    /// `none` first, then `reports`' hypotheses.
    scores: Vec<hypothesis::Score>,
    /// The decided class' members (indices into `scores`), most probable first.
    class: Vec<usize>,
    decision: hypothesis::Decision,
    rescale: recalibrate::Rescale,
    none_probability: f64,
    none_own_probability: f64,
    n_eff: f64,
    /// The model discrepancy at the middle of its scale, as an RSS.
    floor: f64,
    /// The tempering η.
    eta: f64,
    /// The decrements per half-swing against amplitude ([`gap::decrements`]).
    dec: (Vec<f64>, Vec<f64>),
}

fn weigh(b: &Baselined, fitted: Fitted, lumped: bool) -> Result<Weighed, FitError> {
    let Baselined { data, period, base, free, release_rad, .. } = b;
    let (period, release_rad, n) = (*period, *release_rad, base.n);
    let Fitted { candidates, n_pairs_space, singles, pairs: pair_list, dec } = fitted;
    // 4. Scores on one effective sample count: that of the best fit's residual (its
    // integrated autocorrelation time), so that a misfit no hypothesis removes, correlated over
    // a swing, counts as the few independent pieces of evidence it is.
    // Plain loops over the fits here and below: each `collect` over its own iterator is another
    // copy of the collecting code in the page's wasm, which has a size budget.
    let mut fitted: Vec<(Hypothesis, Fit)> = Vec::with_capacity(singles.len() + pair_list.len());
    for (e, f) in singles {
        fitted.push((Hypothesis::One(e), f));
    }
    fitted.extend(pair_list);
    let best_rss = fitted.iter().map(|(_, f)| f.rss).fold(base.rss, f64::min);
    let best_fit = fitted.iter().map(|(_, f)| f).find(|f| f.rss == best_rss).unwrap_or(base);
    let n_eff = effective_n(&best_fit.residual_rad);
    let swing_ss = discrepancy_floor(&best_fit.model_observed, 1.0);
    let floor_at = |d: f64| d * d * swing_ss;
    let floor = floor_at(DISCREPANCY);
    let sigma2 = (best_rss + floor) / n as f64;
    // Where even the best fit leaves more than the noise, the record holds physics no hypothesis
    // has: the evidence between hypotheses is tempered ([`tempering`]).
    let eta = tempering(best_fit.rms_rad, data.fit_noise);
    let dbic_at = |rss: f64, p: usize, floor: f64| bic(rss + floor, n, p, n_eff) - bic(base.rss + floor, n, free.len(), n_eff);
    // The tempered ΔBIC: the likelihood raised to η, the parameter penalty on η·n_eff samples
    // ([`tempered_dbic`]).
    let tempered_at = |rss: f64, p: usize, floor: f64| tempered_dbic(eta, dbic_at(rss, p, floor), p as f64 - free.len() as f64, n_eff);
    let mut reports: Vec<(EffectReport, Fit, Hypothesis)> = Vec::with_capacity(fitted.len());
    let mut scores = vec![hypothesis::Score { hypothesis: Hypothesis::None, delta_bic: 0.0, possible: true }];
    for (h, f) in fitted {
        let d_bic = dbic_at(f.rss, f.free.len(), floor);
        let r = effect_report(h, &f, d_bic, data, period, lumped, release_rad);
        scores.push(hypothesis::Score { hypothesis: h, delta_bic: tempered_at(f.rss, f.free.len(), floor), possible: r.possible });
        reports.push((r, f, h));
    }
    // The posteriors, averaged over the discrepancy's scale (log-uniform over DISCREPANCY_SCALES).
    let mut post = vec![0.0; scores.len()];
    let scales = discrepancy_scales();
    for &d in &scales {
        let mut at = scores.clone();
        for (sc, (_, f, _)) in at[1..].iter_mut().zip(&reports) {
            sc.delta_bic = tempered_at(f.rss, f.free.len(), floor_at(d));
        }
        for (p, q) in post.iter_mut().zip(hypothesis::posteriors(&at, candidates.len(), n_pairs_space)) {
            *p += q / scales.len() as f64;
        }
    }
    for ((r, _, _), p) in reports.iter_mut().zip(&post[1..]) {
        r.probability = *p;
    }
    let prediction = |i: usize| if i == 0 { &base.model_observed } else { &reports[i - 1].1.model_observed };
    let classes = hypothesis::classes(&scores, &post, |i, j| hypothesis::twins(prediction(i), prediction(j), sigma2, eta * n_eff));
    let decision = hypothesis::decide(&scores, &classes).ok_or_else(|| FitError("no hypothesis could be scored on this record".into()))?;
    let class = &classes[decision.class];
    // The probabilities stated: the posteriors recalibrated on records whose physics the
    // library lacks (`recalibrate`), the verdict's class to its map, the rest in proportion.
    let in_class = |i: usize| class.members.contains(&i);
    let outside: f64 = post.iter().enumerate().filter(|&(i, _)| !in_class(i)).map(|(_, p)| p).sum();
    let rescale = recalibrate::Rescale::new(decision.probability, outside);
    for (k, (r, _, _)) in reports.iter_mut().enumerate() {
        r.probability = rescale.apply(r.probability, in_class(k + 1));
    }
    let none_probability = rescale.apply(decision.none_probability, in_class(0));
    let none_own_probability = rescale.apply(post[0], in_class(0));
    let class = class.members.clone();
    Ok(Weighed { reports, scores, class, decision, rescale, none_probability, none_own_probability, n_eff, floor, eta, dec })
}

/// Stage 4: the verdict: the decided class' leader, the effect named first and its partner, its
/// twins, the sensor's terms in its fit.
struct Decided {
    verdict: Verdict,
    /// The leader's fit (`None` for `none`).
    verdict_fit: Option<Fit>,
    leader: Hypothesis,
    main: Option<Effect>,
}

fn decide_verdict(b: &Baselined, w: &Weighed, lumped: bool) -> Decided {
    let Baselined { base, sensor, .. } = b;
    let Weighed { reports, scores, class, decision, rescale, none_probability, .. } = w;
    let none_probability = *none_probability;
    let leader = scores[class[0]].hypothesis;
    let fit_of = |h: Hypothesis| reports.iter().find(|r| r.2 == h);
    let verdict_fit: Option<Fit> = (leader != Hypothesis::None).then(|| fit_of(leader).map(|r| r.1.clone())).flatten();
    // The effect named first: a pair's member whose single fit scored better.
    let single_bic = |e: Effect| fit_of(Hypothesis::One(e)).map_or(f64::INFINITY, |r| r.0.delta_bic);
    let (main, partner) = match leader {
        Hypothesis::None => (None, None),
        Hypothesis::One(e) => (Some(e), None),
        Hypothesis::Pair(a, b) if single_bic(b) < single_bic(a) => (Some(b), Some(a)),
        Hypothesis::Pair(a, b) => (Some(a), Some(b)),
    };
    // Twins: the effects of the class' other members, except those of a member that only adds
    // to a simpler member (a pair holding an effect that is in the class alone: the record does
    // not show its second effect).
    let mut in_class: Vec<Hypothesis> = Vec::with_capacity(class.len());
    for &i in class {
        in_class.push(scores[i].hypothesis);
    }
    // `stands_for`: the verdict's effect that the first twin takes the place of (the one its
    // member lacks: a pair twin of a pair verdict may share the named effect and replace the
    // partner), which the measurement that separates them is for.
    let mut twins_of: Vec<Effect> = vec![];
    let mut stands_for = None;
    if main.is_some() {
        for &h in &in_class[1..] {
            if in_class.iter().any(|m| m.size() < h.size() && m.effects().all(|e| h.contains(e))) {
                continue;
            }
            for e in h.effects() {
                if Some(e) != main && Some(e) != partner && !twins_of.contains(&e) {
                    if twins_of.is_empty() {
                        stands_for = [main, partner].into_iter().flatten().find(|&x| !h.contains(x));
                    }
                    twins_of.push(e);
                }
            }
        }
    }
    let base_rms = base.rms_rad.to_degrees();
    let rms_deg = verdict_fit.as_ref().map_or(base_rms, |f| f.rms_rad.to_degrees());
    let sensor_fit = verdict_fit.as_ref().unwrap_or(base);
    let mut verdict = Verdict {
        effect: main.map_or(Hypothesis::None, Hypothesis::One),
        combined_with: partner,
        ambiguous_with: twins_of.clone(),
        class: in_class,
        rms_deg,
        baseline_rms_deg: base_rms,
        shrink_pct: (1.0 - rms_deg / base_rms) * 100.0,
        separate_by: stands_for.zip(twins_of.first()).map(|(m, &t)| separating_measurement(m, t)),
        advice: vec![],
        on_top_of: None,
        probability: rescale.verdict,
        posterior: decision.probability,
        something_probability: 1.0 - none_probability,
        confidence: Confidence::of(rescale.verdict),
        flags: vec![],
        sensor: vec![],
        summary: String::new(),
    };
    for &e in sensor {
        verdict.sensor.push(sensor_term(e, sensor_fit, lumped));
    }
    Decided { verdict, verdict_fit, leader, main }
}

/// The fits whose forecasts the report gives besides the baseline's: the three best singles
/// (the verdict is among them, and its flags use its forecast), best first, as indices into
/// `w.reports`.
fn forecast_fits(w: &Weighed) -> Vec<usize> {
    let by_bic = crate::order::order_by(&w.scores[1..].iter().map(|s| s.delta_bic).collect::<Vec<_>>());
    by_bic.into_iter().filter(|&i| w.reports[i].2.size() == 1).take(3).collect()
}

/// Stage 5: the report: hypotheses best first, forecasts, the gap and the loss budget, the
/// verdict's words and flags, notes, curves; and the follow-up (limits, advice) left to run.
fn assemble(b: Baselined, w: Weighed, v: Decided, forecasts: &[Option<f64>], opts: &DiagnoseOptions) -> (Diagnosis, FollowUp) {
    let Baselined { data, period, omega_n_start_rad_s, locked, reference, base, free, sensor, sensor_alone, paper, release_rad, geometry_note } = b;
    let Weighed { reports, scores, none_probability, none_own_probability, n_eff, floor, eta, dec: (dec_x, dec_y), .. } = w;
    let Decided { mut verdict, verdict_fit, leader, main } = v;
    let lumped = opts.lumped;
    let n = base.n;
    let base_rms = base.rms_rad.to_degrees();
    let noise_deg = data.fit_noise.to_degrees();
    // 2. Gap map (of the paper's model as it stands, so that it shows what the sensor terms
    // take up too), damping evidence, a rest at the end.
    let gap = gap::gap_map(&data, &locked.fit, (!sensor.is_empty()).then_some(base_rms));
    let damping = gap::damping_evidence(&data, &base.setup);
    // Where a rate record's pendulum rests is not measured (its angle is known only up to a constant).
    let rest = if data.observable == Observable::Angle { loss::rest_at_end(&data, &base.setup, period) } else { None };

    // Best first: the singles keep their fits (forecasts, limits, advice, curves), the pairs
    // only their reports.
    let by_bic = crate::order::order_by(&scores[1..].iter().map(|s| s.delta_bic).collect::<Vec<_>>());
    let mut slots: Vec<Option<(EffectReport, Fit, Hypothesis)>> = Vec::with_capacity(reports.len());
    for r in reports {
        slots.push(Some(r));
    }
    let (mut singles_r, mut pairs) = (vec![], vec![]);
    for i in by_bic {
        match slots[i].take() {
            Some(r) if r.2.size() == 1 => singles_r.push(r),
            Some(r) => pairs.push(r.0),
            None => {}
        }
    }

    // Forecasts: the baseline's and the best singles' ([`forecast_fits`]: `singles_r` begins
    // with them, in the same order).
    let base_forecast = forecasts.first().copied().flatten();
    for ((r, _, _), f) in singles_r.iter_mut().zip(forecasts.iter().skip(1)) {
        r.forecast_rms_deg = *f;
    }

    // What the record rules out, on top of the verdict's model: prepared here, run by the caller.
    let limits_job = {
        // On the baseline (a `none` verdict) each effect's own fit gives the RSS with it fitted.
        let on_base = verdict_fit.is_none();
        let mut effects: Vec<(Effect, Option<f64>)> = vec![];
        for (r, f, h) in &singles_r {
            if let Hypothesis::One(e) = *h
                && !verdict.names(e)
            {
                effects.push((e, (on_base && r.phase_locked).then_some(f.rss)));
            }
        }
        // The sensor terms the record did not need.
        for &(e, rss) in &sensor_alone {
            if !verdict.names(e) {
                effects.push((e, on_base.then_some(rss)));
            }
        }
        limits::LimitsJob { reference: verdict_fit.clone().unwrap_or_else(|| base.clone()), effects, n_eff, floor_rss: floor, period_s: period }
    };
    // Twins: the verdict's effect against each, under the candidate experiments.
    let advice_job = (!verdict.ambiguous_with.is_empty() && verdict.combined_with.is_none())
        .then(|| {
            let of = |e: Effect| singles_r.iter().find(|r| r.2 == Hypothesis::One(e)).map(|r| (e, r.1.clone()));
            let rivals: Vec<(Effect, Fit)> = verdict.ambiguous_with.iter().filter_map(|&e| of(e)).collect();
            main.and_then(of).map(|v| advice::AdviceJob { verdict: v, rivals, n_eff, floor_per_sample: floor / n as f64, release_rad })
        })
        .flatten();

    // The damping law: the loss budget of the verdict's model (the baseline's for `none` or an
    // effect that does not touch the damping), term by term against the regression.
    let damping_verdict = [Effect::CoulombFriction, Effect::ViscousDamping].into_iter().any(|e| leader.contains(e));
    let budget_fit = if damping_verdict { verdict_fit.as_ref().unwrap_or(&base) } else { &base };
    let budget_of = if damping_verdict { leader } else { Hypothesis::None };
    let loss = loss::loss_budget(budget_of, &budget_fit.setup, loss::reference_amplitude(&data), (&dec_x, &dec_y));
    if damping_verdict && let Some(q) = loss.terms.iter().find(|t| t.term == loss::LossLaw::QuadraticDrag).filter(|t| t.share_pct >= 10.0) {
        verdict.on_top_of = Some(format!("the paper's quadratic drag ({:.0} % of the loss per half-swing at {:.0}°)", q.share_pct, loss.amplitude_deg));
    }
    let single_reports: Vec<EffectReport> = singles_r.iter().map(|r| r.0.clone()).collect();
    verdict_flags(&mut verdict, &single_reports, &pairs, &loss, rest.as_ref(), base_forecast, noise_deg);
    verdict.summary = verdict_words(&verdict, &single_reports, noise_deg, data.unit_deg());
    let phase_note = (!locked.check.passed).then(|| {
        let with = verdict_fit.as_ref().map(|f| phase_check(&data, &f.model_observed, period));
        match with {
            Some(w) => format!(
                "the baseline does not hold the phase ({}); with {} the model {}",
                locked.check.summary,
                verdict.short(),
                if w.passed { "does" } else { "does not either" }
            ),
            None => format!("the baseline does not hold the phase ({}), and no hypothesis in the library does better", locked.check.summary),
        }
    });

    let curves = Curves {
        t_s: data.t_s.clone(),
        data_rad: data.observed().to_vec(),
        baseline_rad: base.model_observed.clone(),
        effect_rad: singles_r.iter().map(|(r, f, _)| (r.effect, f.model_observed.clone())).collect(),
        verdict_rad: verdict_fit.as_ref().map(|f| (leader, f.model_observed.clone())),
    };
    // In lumped mode there is no C: report the drag factor's equivalent for the given plate.
    let (c, c_sigma) = if lumped { (f64::NAN, f64::NAN) } else { base.value(Free::InteractionC).unwrap_or((f64::NAN, f64::NAN)) };
    let mut notes = data.notes.clone();
    notes.extend(geometry_note);
    if lumped {
        notes.push(lumped_note());
    }
    if !opts.ruled_out.is_empty() {
        notes.push(ruled_out_note(&opts.ruled_out));
    }
    notes.extend(phase_note);
    let d = Diagnosis {
        baseline: Baseline {
            c,
            c_sigma,
            rms_deg: base_rms,
            bic: bic(base.rss + floor, n, free.len(), n_eff),
            mode: if lumped { Mode::Lumped } else { Mode::Plate },
            params: params_of(&base),
            forecast_rms_deg: base_forecast,
            converged: true,
            phase: locked.check.clone(),
            reference_phase: reference.clone(),
            omega_n_start_rad_s,
            windows_s: locked.windows_s.clone(),
        },
        paper,
        gap,
        damping,
        loss: Some(loss),
        rest,
        effects: single_reports,
        none_probability,
        none_own_probability,
        pairs,
        verdict,
        limits: vec![],
        observable: data.observable,
        noise_deg,
        n,
        n_eff,
        tempering: eta,
        discrepancy_deg: (floor / n as f64).sqrt().to_degrees(),
        t_start_s: data.t_start_s,
        free_decay_end: data.end.clone(),
        release: data.release.clone(),
        notes,
        simulations: data.sims.get(),
        curves,
    };
    let follow = FollowUp { verdict: report::VerdictModel::of(&d.verdict), noise_deg, data, limits: limits_job, advice: advice_job };
    (d, follow)
}

/// The note of a diagnosis with effects ruled out by its settings ([`DiagnoseOptions::ruled_out`]).
pub fn ruled_out_note(ruled_out: &[Effect]) -> String {
    let names: Vec<&str> = ruled_out.iter().map(|e| e.name()).collect();
    format!("ruled out by the settings (the rig cannot have them): {}; not fitted, weighed or given a limit", names.join(", "))
}

pub use crate::fit::robust::FIT_OPTIONS;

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
            let hold = kg * trig::sin(release_rad).abs();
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

/// The report of one fit of hypothesis `h`.
fn effect_report(h: Hypothesis, f: &Fit, delta_bic: f64, data: &Prepared, period: f64, lumped: bool, release_rad: f64) -> EffectReport {
    let mut typical = true;
    let mut words = vec![];
    let mut why_not = vec![];
    let mut nested = h;
    for e in h.effects() {
        let (v, sg) = f.value(Free::Effect(e)).unwrap_or((f64::NAN, f64::NAN));
        // At its neutral value (a one-sided effect's bound) the fit is the smaller hypothesis.
        let neutral = e.info().neutral;
        if (v - neutral).abs() <= 1e-9 * (1.0 + neutral.abs()) {
            nested = nested.without(e);
        } else if let Some(w) = impossible(e, v, sg, &f.setup, release_rad) {
            why_not.push(format!("{e}: {w}"));
        }
        let (ok, w) = plausibility(e, v, &f.setup, lumped);
        typical &= ok;
        words.push(if ok { w } else { format!("outside the typical range: {w}") });
    }
    let check = phase_check(data, &f.model_observed, period);
    EffectReport {
        effect: h,
        rms_deg: f.rms_rad.to_degrees(),
        delta_bic,
        params: params_of(f),
        forecast_rms_deg: None,
        plausible: typical,
        plausibility: words.join("; "),
        possible: why_not.is_empty() && nested == h,
        impossible_because: if why_not.is_empty() { None } else { Some(why_not.join("; ")) },
        nested_in: (nested != h).then_some(nested),
        phase_locked: check.passed,
        converged: f.converged,
        probability: 0.0,
    }
}

/// What to keep in mind with a verdict (listed with it; its confidence comes from its
/// probability alone): a magnitude outside its typical range, twins the record cannot tell
/// apart, a forecast worse than the baseline's, a loss budget the decrement regression does not
/// confirm, a residual far above the noise, a rest off centre.
fn verdict_flags(
    v: &mut Verdict,
    effects: &[EffectReport],
    pairs: &[EffectReport],
    loss: &loss::LossBudget,
    rest: Option<&loss::RestAtEnd>,
    base_forecast: Option<f64>,
    noise_deg: f64,
) {
    let Some(&leader) = v.class.first().filter(|h| **h != Hypothesis::None) else {
        return;
    };
    if let Some(r) = effects.iter().chain(pairs).find(|r| r.effect == leader) {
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
        v.flags.push(format!("the record cannot tell it from {}", names_joined(&v.ambiguous_with)));
    }
    if loss.model != Hypothesis::None && !loss.agrees {
        v.flags.push("the decrement regression does not confirm the fitted loss budget term by term".into());
    }
    if v.rms_deg > MISFIT_RATIO * noise_deg {
        v.flags.push(format!("the residual stays at {:.1} × the noise: something else is at work too", v.rms_deg / noise_deg.max(1e-12)));
    }
    if let Some(r) = rest.filter(|r| r.off_centre)
        && v.sensor.iter().any(|s| s.effect == Effect::AngleOffset)
        && !leader.contains(Effect::CoulombFriction)
    {
        v.flags.push(format!("the pendulum comes to rest {:+.2}° off centre, which dry friction explains and a sensor offset alone does not", r.offset_deg));
    }
}

/// The power η of a tempered likelihood: 1 while the best fit's residual is within
/// [`MISFIT_RATIO`] × the noise, else (MISFIT_RATIO · noise / residual)². Every hypothesis'
/// ΔBIC is tempered by η before it becomes a posterior ([`tempered_dbic`]), and the twin test
/// counts η·n_eff samples: a
/// record that no hypothesis fits holds physics outside the library, and a misfit r times the
/// noise makes the likelihood of each wrong model r² times too confident. This is the "power"
/// or generalised posterior (Grünwald & van Ommen 2017, "Inconsistency of Bayesian inference for
/// misspecified linear models, and a proposal for repairing it", Bayesian Anal. 12:1069), with the
/// learning rate set from the misfit instead of by SafeBayes' search.
pub fn tempering(best_rms: f64, noise: f64) -> f64 {
    let r = best_rms / noise.max(1e-300);
    if r.is_finite() && r > MISFIT_RATIO { (MISFIT_RATIO / r).powi(2) } else { 1.0 }
}

/// A ΔBIC under the tempered likelihood L^η: −2 ln ∫ L^η π dθ ≈ −2η ln L̂ + p ln(η n) (the
/// Laplace approximation of the power posterior's evidence: its curvature is η n I), so the
/// misfit part of `dbic` is multiplied by η and the `dp` extra parameters are charged
/// ln(η·n_eff) each, not η·ln(n_eff): a tempered record still pays for a second effect that it
/// hardly shows. η = 1 gives `dbic` back.
pub fn tempered_dbic(eta: f64, dbic: f64, dp: f64, n_eff: f64) -> f64 {
    if eta >= 1.0 {
        return dbic;
    }
    let penalty = n_eff.max(2.0).ln();
    eta * (dbic - dp * penalty) + dp * (eta * n_eff).max(2.0).ln()
}

/// The model discrepancy's share of an RSS, rad²: n·(δ·s)², with s the RMS about its mean of
/// the `model` prediction (the swing) and δ the discrepancy as a fraction of it.
pub fn discrepancy_floor(model: &[f64], delta: f64) -> f64 {
    let n = model.len().max(1) as f64;
    let mean = model.iter().sum::<f64>() / n;
    delta * delta * model.iter().map(|x| (x - mean).powi(2)).sum::<f64>()
}

/// The scales the posteriors are averaged over: [`DISCREPANCY_SCALES`] values log-uniform from
/// δ/[`DISCREPANCY_SPREAD`] to δ·[`DISCREPANCY_SPREAD`] (factors of √8 apart; written out, as
/// `powf` would bring libm's `pow` into the page's wasm, 3 KB of its size budget).
fn discrepancy_scales() -> [f64; DISCREPANCY_SCALES] {
    const ROOT_SPREAD: f64 = 2.828_427_124_746_190_1;
    [1.0 / DISCREPANCY_SPREAD, 1.0 / ROOT_SPREAD, 1.0, ROOT_SPREAD, DISCREPANCY_SPREAD].map(|f| f * DISCREPANCY)
}

/// The model discrepancy: no model in the library is exact, and a real record departs from the
/// best of them by some fraction δ of its swing whatever the noise (a lens, a frame clock, a
/// friction law, a string that stretches). Every hypothesis' likelihood carries it as variance
/// (δ·swing RMS)² added to its residual's (Kennedy & O'Hagan 2001, "Bayesian calibration of
/// computer models", J. R. Stat. Soc. B 63:425): differences between hypotheses smaller than
/// the discrepancy are not evidence. The scale is not known, so the posteriors are averaged
/// over a log-uniform prior on it ([`discrepancy_scales`]); the ΔBIC reported, the twin test
/// and the detection limits use its middle. Chosen on the misspecified series (seed 1) and
/// checked on seed 2 and on the calibration series (docs/diagnosis.md, "How sure").
pub const DISCREPANCY: f64 = 0.01;

/// The discrepancy's scale spans δ/8 to 8δ (0.125 % to 8 % of the swing's RMS).
pub const DISCREPANCY_SPREAD: f64 = 8.0;

/// Scales the posteriors are averaged over.
pub const DISCREPANCY_SCALES: usize = 5;

/// A residual above this many times the noise is a misfit: something beyond the fitted model
/// is at work (the flag, the limits' caveat and the gap map's words use this one rule).
pub const MISFIT_RATIO: f64 = 3.0;

/// "a, b, c": effects by name.
pub(crate) fn names_joined(effects: &[Effect]) -> String {
    effects.iter().map(|e| e.name()).collect::<Vec<_>>().join(", ")
}

/// The verdict in words, each clause from its numbers: the class' probability sets how firmly
/// it is said ([`Confidence::of`]), the residual against the noise whether the library explains
/// all of the gap.
fn verdict_words(v: &Verdict, effects: &[EffectReport], noise_deg: f64, unit: &str) -> String {
    let Hypothesis::One(main) = v.effect else {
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
        let twins = v.class.len().saturating_sub(1);
        let with = if twins > 0 { format!(", with the {twins} hypotheses the record cannot tell from it") } else { String::new() };
        let p = format!("P(none) = {:.3}{with}", 1.0 - v.something_probability);
        if v.baseline_rms_deg > MISFIT_RATIO * noise_deg {
            return format!(
                "none of the candidate effects explains the gap ({p}): the model leaves {:.3}{unit} RMS against {:.3}{unit} of noise{best}; something not in the effect library is at work (see the gap map)",
                v.baseline_rms_deg, noise_deg
            );
        }
        return format!(
            "none ({p}): the paper's model with C fitted already fits to {:.3}{unit} RMS against {:.3}{unit} of noise{best}",
            v.baseline_rms_deg, noise_deg
        );
    };
    let what = match v.combined_with {
        Some(o) => format!("{main} together with {o}"),
        None => main.to_string(),
    };
    let verb = if v.combined_with.is_some() { "explain" } else { "explains" };
    let mut s = match v.confidence {
        Confidence::High => format!("{what} {verb} the gap (P = {:.3})", v.probability),
        Confidence::Moderate => format!("{what} probably {verb} the gap (P = {:.3})", v.probability),
        Confidence::Low => format!(
            "something beyond the paper's model is at work (P = {:.3}), but the record cannot say what: the most probable is {what} (P = {:.3})",
            v.something_probability, v.probability
        ),
    };
    if let Some(base) = &v.on_top_of {
        s = format!("{s}, on top of {base}");
    }
    s.push_str(&format!(": RMS {:.3}{unit} → {:.3}{unit} ({:.0} % smaller; noise {:.3}{unit})", v.baseline_rms_deg, v.rms_deg, v.shrink_pct, noise_deg));
    if !v.ambiguous_with.is_empty() {
        s.push_str(&format!(
            "; the record cannot tell it from {} (their fitted predictions differ by less than ΔBIC {TIE_DELTA_BIC} can show)",
            names_joined(&v.ambiguous_with)
        ));
    }
    s
}

impl Verdict {
    /// Does the verdict name `effect` — as its effect, its pair partner, one of its twins or a
    /// sensor term?
    pub fn names(&self, effect: Effect) -> bool {
        self.effect == Hypothesis::One(effect)
            || self.combined_with == Some(effect)
            || self.ambiguous_with.contains(&effect)
            || self.sensor.iter().any(|s| s.effect == effect)
    }

    /// Its physics in a few words: "a + b", "a (twins: b, c)", "none".
    pub fn short(&self) -> String {
        let mut s = self.effect.to_string();
        if let Some(p) = &self.combined_with {
            s.push_str(&format!(" + {p}"));
        }
        if !self.ambiguous_with.is_empty() {
            s.push_str(&format!(" (twins: {})", names_joined(&self.ambiguous_with)));
        }
        s
    }

    /// The sensor line of the report: "Sensor (fitted in every hypothesis, not physics): sensor
    /// zero off by 0.40° …; sensor zero drifting …", or "" without sensor terms (the text
    /// report and the page say it in these words).
    pub fn sensor_line(&self) -> String {
        if self.sensor.is_empty() {
            return String::new();
        }
        format!("Sensor (fitted in every hypothesis, not physics): {}", self.sensor.iter().map(|s| s.words.as_str()).collect::<Vec<_>>().join("; "))
    }
}

/// A sensor term of the verdict's fit, in words.
fn sensor_term(e: Effect, f: &Fit, lumped: bool) -> SensorTerm {
    let (value, sigma) = f.value(Free::Effect(e)).unwrap_or((f64::NAN, f64::NAN));
    let (_, words) = plausibility(e, value, &f.setup, lumped);
    SensorTerm { effect: e, value, sigma, words }
}

/// A pair's second effect within this many standard errors of its neutral value makes the pair
/// its first effect alone ([`singles_from_pairs`]).
const NEUTRAL_SIGMAS: f64 = 2.0;

/// Optimiser settings of a pair's fit (it starts at one of its singles' solutions).
const PAIR_OPTIONS: LmOptions = LmOptions { max_iter: 15, ..FIT_OPTIONS };

/// What the sensor adds: which of its terms (`angle_offset` and `zero_drift` on an angle,
/// `gyro_bias` on a rate) the record needs, decided once on the baseline. The rule: each term is
/// fitted alone on top of the baseline; in order of their gain, a term is kept when it lowers
/// the BIC by at least 10 ([`CLAIM_DELTA_BIC`]) over the baseline with the terms kept before it.
/// The gain is on the n_eff of the fit with the term and tempered by its misfit ([`tempering`],
/// [`tempered_dbic`]).
/// Returns the decision (with the baseline refitted with the kept terms), the RSS of every
/// term's fit alone (for the limits of those not kept).
fn sensor_terms(data: &Prepared, base: &Fit, ruled_out: &[Effect]) -> (SensorDecision, Vec<(Effect, f64)>) {
    let terms: Vec<Effect> = Effect::ALL.into_iter().filter(|e| e.info().sensor == Some(data.observable) && !ruled_out.contains(e)).collect();
    let n = base.n;
    let with = |from: &Fit, e: Effect| {
        let mut s = from.setup.clone();
        s.set(Free::Effect(e), e.info().neutral);
        let mut fr = from.free.clone();
        fr.push(Free::Effect(e));
        fit_seeded(data, &s, &fr, &FIT_OPTIONS, Some(from)).ok()
    };
    let alone: Vec<(Effect, Fit)> = par_map(&terms, |&e| with(base, e).map(|f| (e, f))).into_iter().flatten().collect();
    let order: Vec<&(Effect, Fit)> = crate::order::order_by(&alone.iter().map(|a| a.1.rss).collect::<Vec<_>>()).into_iter().map(|i| &alone[i]).collect();
    let (mut kept, mut current): (Vec<Effect>, Option<Fit>) = (vec![], None);
    for (e, f) in order {
        let now = current.as_ref().unwrap_or(base);
        let next = if current.is_none() { Some(f.clone()) } else { with(now, *e) };
        let Some(next) = next else { continue };
        // On the effective sample count of the better fit's residual and tempered by its misfit,
        // as every score is.
        let n_eff = effective_n(&next.residual_rad);
        let floor = discrepancy_floor(&base.model_observed, DISCREPANCY);
        let dbic = bic(next.rss + floor, n, next.free.len(), n_eff) - bic(now.rss + floor, n, now.free.len(), n_eff);
        let gain = tempered_dbic(tempering(next.rms_rad, data.fit_noise), dbic, next.free.len() as f64 - now.free.len() as f64, n_eff);
        if gain <= CLAIM_DELTA_BIC {
            kept.push(*e);
            current = Some(next);
        }
    }
    (SensorDecision { effects: kept, fit: current }, alone.into_iter().map(|(e, f)| (e, f.rss)).collect())
}

/// Which sensor terms a record needs, and the baseline refitted with them.
struct SensorDecision {
    effects: Vec<Effect>,
    fit: Option<Fit>,
}

impl Diagnosis {
    /// The unit of the RMS, noise and forecast figures: "°", or "°/s" for an angular-velocity record.
    pub fn unit_deg(&self) -> &'static str {
        match self.observable {
            Observable::Angle => "°",
            Observable::AngularVelocity => "°/s",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Initial;

    fn report(h: Hypothesis) -> EffectReport {
        EffectReport {
            effect: h,
            rms_deg: 1.0,
            delta_bic: -20.0,
            params: vec![],
            forecast_rms_deg: None,
            plausible: true,
            plausibility: "in range".into(),
            possible: true,
            impossible_because: None,
            nested_in: None,
            phase_locked: true,
            converged: true,
            probability: 0.5,
        }
    }

    #[test]
    fn status_follows_one_rule_in_order() {
        let pair = Hypothesis::pair(Effect::ViscousDamping, Effect::CoulombFriction);
        let r = report(pair);
        assert_eq!(r.status(), (FitStatus::Typical, "in range".to_string()));
        let unusual = EffectReport { plausible: false, ..report(pair) };
        assert_eq!(unusual.status().0, FitStatus::Unusual);
        let lost = EffectReport { phase_locked: false, ..unusual.clone() };
        assert_eq!(lost.status().0, FitStatus::PhaseLost);
        // An effect at its neutral value: the smaller hypothesis, named with the effect that went.
        let nested = EffectReport { possible: false, nested_in: Some(Hypothesis::One(Effect::ViscousDamping)), ..lost.clone() };
        let (st, why) = nested.status();
        assert_eq!(st, FitStatus::Nested);
        assert!(why.starts_with("coulomb_friction fitted to its neutral value") && why.ends_with("the same fit as viscous_damping, scored there"), "{why}");
        // Impossibility outranks everything.
        let bad = EffectReport { impossible_because: Some("negative damping".into()), ..nested };
        assert_eq!(bad.status(), (FitStatus::Impossible, "negative damping".to_string()));
        assert_eq!(FitStatus::PhaseLost.name(), "phase lost");
    }

    /// A single whose fit stopped short of its optimum is refitted from a pair that holds it
    /// with the partner at its neutral value, and a single at its optimum is left as it was.
    #[test]
    fn a_single_short_of_its_optimum_is_refitted_from_its_pair() {
        use crate::sim::{SimOptions, simulate};
        let plate = Params { interaction_c: 0.5, mass_kg: 20.0 * Params::default().mass_kg, ..Params::default() };
        let tau = 1e-3;
        let mut truth = plate.clone();
        truth.effects.coulomb_friction_nm = tau;
        let tr =
            simulate(&truth, &Initial { phi_rad: 1.0, omega_rad_s: 0.0 }, &SimOptions { t_end_s: 30.0, dt_out_s: 0.02, rtol: 1e-11, ..SimOptions::default() })
                .unwrap();
        let mut phi = tr.phi_rad.clone();
        blind::add_noise(&mut phi, 0.1f64.to_radians(), 3);
        let data = prepare(&Measurement { t_s: tr.t_s.clone(), phi_rad: phi, ..Default::default() }, None).unwrap();
        let free = base_free(false);
        let setup = Setup::plate(&plate, initial_state(&data), data.t_start_s);
        let (friction, viscous) = (Free::Effect(Effect::CoulombFriction), Free::Effect(Effect::ViscousDamping));
        let with = |extra: &[Free]| free.iter().chain(extra).copied().collect::<Vec<_>>();
        // The single, stopped after one step from a fifth of the friction.
        let mut far = setup.clone();
        far.set(friction, 0.2 * tau);
        let poor = fit_seeded(&data, &far, &with(&[friction]), &LmOptions { max_iter: 1, ..FIT_OPTIONS }, None).unwrap();
        // The pair, from near the truth, with no viscous damping in it.
        let mut near = setup.clone();
        near.set(friction, tau);
        let pair = fit_seeded(&data, &near, &with(&[friction, viscous]), &FIT_OPTIONS, None).unwrap();
        let (beta, beta_sigma) = pair.value(viscous).unwrap();
        assert!(beta.abs() <= NEUTRAL_SIGMAS * beta_sigma && pair.rss < 0.5 * poor.rss, "β {beta:e} ± {beta_sigma:e}, RSS {} against {}", pair.rss, poor.rss);
        let pairs = [(Hypothesis::pair(Effect::CoulombFriction, Effect::ViscousDamping), pair.clone())];
        let out = singles_from_pairs(&data, &free, vec![(Effect::CoulombFriction, poor.clone())], &pairs);
        let refitted = &out[0].1;
        assert!(refitted.rss <= pair.rss * 1.01, "RSS {} against the pair's {}", refitted.rss, pair.rss);
        let got = refitted.value(friction).unwrap().0;
        assert!((got / tau - 1.0).abs() < 0.02, "τ_f {got:e} against {tau:e}");
        // At its optimum the single gains from the pair no more than the partner explains.
        let again = singles_from_pairs(&data, &free, out.clone(), &pairs);
        assert_eq!(again[0].1.rss, refitted.rss);
        assert_eq!(again[0].1.values, refitted.values);
        // No refit from a pair whose partner is significant (t > 2: a pair of two effects), nor
        // from one whose gain is no more than its partner explains.
        let k = pair.free.iter().position(|&f| f == viscous).unwrap();
        let mut significant = pair.clone();
        significant.sigma[k] = beta.abs().max(1e-12) / 3.0;
        let mut small_gain = pair.clone();
        small_gain.rss = poor.rss - 1.5 * poor.rss / poor.n as f64;
        for (what, p) in [("significant partner", significant), ("small gain", small_gain)] {
            let kept = singles_from_pairs(&data, &free, vec![(Effect::CoulombFriction, poor.clone())], &[(pairs[0].0, p)]);
            assert_eq!(kept[0].1.values, poor.values, "{what}: refitted");
        }
    }

    /// Every fit a diagnosis' jobs pass between workers comes back as it was, to the bit
    /// (setup, model, residual, Jacobian and all): singles and pairs, in plate mode (every
    /// effect, the conical swing and the clock among them) and on a lumped gyroscope record.
    #[test]
    fn a_job_fit_passes_between_workers_unchanged() {
        let plate = blind::generate(20261213, 5);
        let gyro = blind::generate_gyroscope(20261213, 2);
        for (case, lumped) in [(plate, false), (gyro, true)] {
            let m = crate::data::import_csv(case.csv.as_bytes(), &crate::data::ImportOptions::default()).unwrap();
            let opts = DiagnoseOptions { lumped, no_geometry: lumped, ..DiagnoseOptions::default() };
            let d = Diagnoser::new(&m, &case.geometry, &opts).unwrap();
            let Round::Singles { candidates, dec } = &d.round else { panic!("no singles round") };
            let mut singles = vec![];
            for &e in candidates {
                let Some(f) = fit_single(&d.b, e, dec) else { continue };
                let back = d.fit_from(&[e], &f.to_f64s()).unwrap().unwrap();
                assert_eq!(format!("{f:?}"), format!("{back:?}"), "{e}");
                singles.push((e, f));
            }
            assert!(singles.len() >= 3, "{} singles", singles.len());
            for job in pair_jobs(candidates, &singles).into_iter().take(4) {
                let f = fit_pair(&d.b, job, &singles).unwrap();
                let back = d.fit_from(&[job.0, job.1], &f.to_f64s()).unwrap().unwrap();
                assert_eq!(format!("{f:?}"), format!("{back:?}"), "{job:?}");
            }
        }
    }
}
