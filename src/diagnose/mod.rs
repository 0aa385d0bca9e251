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

pub mod blind;
pub mod gap;
pub mod plots;

use serde::Serialize;

use crate::data::Measurement;
use crate::fit::{Fit, FitError, Free, Prepared, Setup, fit, initial_state, prepare, swing_estimates};
use crate::model::{Effect, Initial, Params};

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
    Effect::candidates(lumped)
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
    /// Whether the fitted magnitude is physically plausible for this geometry.
    pub plausible: bool,
    /// Why (or why not), in words.
    pub plausibility: String,
    /// True when the optimiser converged.
    pub converged: bool,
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
    /// Every candidate effect, best first.
    pub effects: Vec<EffectReport>,
    /// Pairs tried (when no single effect closed the gap).
    pub pairs: Vec<EffectReport>,
    /// The conclusion.
    pub verdict: Verdict,
    /// Estimated measurement noise, degrees.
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
    /// Data, rad.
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
    let t_cut = p.t_s[0] + fraction * (p.t_s[p.t_s.len() - 1] - p.t_s[0]);
    let k = p.t_s.partition_point(|&t| t <= t_cut).max(20).min(p.t_s.len());
    Prepared { t_s: p.t_s[..k].to_vec(), phi_rad: p.phi_rad[..k].to_vec(), ..p.clone() }
}

/// RMS of data − prediction after `k` samples, degrees.
fn forecast_rms(p: &Prepared, setup: &Setup, k: usize) -> Option<f64> {
    let (pred, _) = setup.predict(&p.t_s).ok()?;
    let n = p.t_s.len();
    if k >= n {
        return None;
    }
    let ss: f64 = (k..n).map(|i| (p.phi_rad[i] - pred[i]).powi(2)).sum();
    Some((ss / (n - k) as f64).sqrt().to_degrees())
}

/// Fit on the head of the record starting from `full`'s solution; forecast the rest.
fn forecast(p: &Prepared, full: &Fit) -> Option<f64> {
    let h = head(p, FORECAST_FRACTION);
    let f = fit(&h, &full.setup, &full.free).ok()?;
    forecast_rms(p, &f.setup, h.t_s.len())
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
        _ => format!("a record over a wider amplitude range and a longer time, or an independent measurement of {a} or {b}"),
    }
}

/// Diagnose a record. `params` gives the geometry and fluid (plate mode); in lumped mode only
/// its gravity is used.
pub fn diagnose(m: &Measurement, params: &Params, opts: &DiagnoseOptions) -> Result<Diagnosis, FitError> {
    let data = prepare(m, opts.t_start_s)?;
    let init = initial_state(&data);
    let (period, k_est, _, _) = swing_estimates(&data);
    if !period.is_finite() {
        return Err(FitError("the record shows no complete swing: nothing to diagnose".into()));
    }
    let mut sims = 0usize;
    let lumped = opts.lumped;

    // 1. Baseline (multi-start on C in plate mode).
    let base_setup = |c: f64, init: Initial| -> Setup {
        if lumped {
            let wn = std::f64::consts::TAU / period;
            Setup::lumped(wn, k_est, init, data.t_start_s)
        } else {
            let mut s = Setup::plate(params, init, data.t_start_s);
            s.params.interaction_c = c;
            s
        }
    };
    let free = base_free(lumped);
    let mut baseline: Option<Fit> = None;
    let mut last_err = None;
    let c_est = {
        let p = params;
        (4.0 * p.mass_kg * k_est / (3.0 * p.width_m * p.density_kg_m3 * p.length_m.powi(2)) - 1.0).clamp(-0.9, 5.0)
    };
    let starts: Vec<f64> = if lumped { vec![0.0] } else { vec![c_est, 0.5] };
    // Progressive: fit the first 30 % (a few cycles, where a wrong phase cannot hide), then the
    // whole record from there. This avoids the local minima of long oscillatory records.
    let first = head(&data, 0.3);
    for c in starts {
        let start = match fit(&first, &base_setup(c, init), &free) {
            Ok(f) => {
                sims += f.evals;
                f.setup
            }
            Err(_) => base_setup(c, init),
        };
        match fit(&data, &start, &free) {
            Ok(f) => {
                sims += f.evals;
                if baseline.as_ref().is_none_or(|b| f.rss < b.rss) {
                    baseline = Some(f);
                }
            }
            Err(e) => last_err = Some(e),
        }
    }
    let base =
        baseline.ok_or_else(|| FitError(format!("the paper's model could not be fitted to this record: {}", last_err.map(|e| e.0).unwrap_or_default())))?;
    let n = base.n;
    let n_eff = effective_n(&base.residual_rad);
    let base_bic = bic(base.rss, n, free.len(), n_eff);

    // The paper's two C values (plate geometry as given).
    let mut paper = vec![];
    for c in [0.25, 0.5] {
        if lumped && opts.no_geometry {
            paper.push(PaperFit { c, rms_deg: f64::NAN });
            continue;
        }
        let mut s = Setup::plate(params, base.setup.init, data.t_start_s);
        s.params.interaction_c = c;
        if let Ok(f) = fit(&data, &s, &[Free::Phi0, Free::Omega0]) {
            sims += f.evals;
            paper.push(PaperFit { c, rms_deg: f.rms_rad.to_degrees() });
        }
    }

    // 2. Gap map and damping evidence.
    let gap = gap::gap_map(&data, &base.model_phi_rad);
    let damping = gap::damping_evidence(&data, &base.setup);

    // 3. Each effect.
    let candidates = candidates(lumped);
    let mut reports: Vec<(EffectReport, Fit, Effect)> = vec![];
    let effect_fits = par_map(&candidates, |&e| {
        let mut s = base.setup.clone();
        s.set(Free::Effect(e), e.info().neutral);
        let mut fr = free.clone();
        fr.push(Free::Effect(e));
        fit(&data, &s, &fr).ok().map(|f| (e, fr.len(), f))
    });
    for (e, p, f) in effect_fits.into_iter().flatten() {
        sims += f.evals;
        let v = f.value(Free::Effect(e)).map(|x| x.0).unwrap_or(f64::NAN);
        let (plausible, why) = plausibility(e, v, &f.setup, lumped);
        let d_bic = bic(f.rss, n, p, n_eff) - base_bic;
        reports.push((
            EffectReport {
                effect: e.to_string(),
                rms_deg: f.rms_rad.to_degrees(),
                delta_bic: d_bic,
                params: params_of(&f),
                forecast_rms_deg: None,
                plausible,
                plausibility: why,
                converged: f.converged,
            },
            f,
            e,
        ));
    }
    reports.sort_by(|a, b| a.0.delta_bic.total_cmp(&b.0.delta_bic));

    // 4. Verdict.
    let base_rms = base.rms_rad.to_degrees();
    let noise_deg = data.noise_rad.to_degrees();
    let claimable: Vec<usize> = (0..reports.len()).filter(|&i| reports[i].0.delta_bic <= CLAIM_DELTA_BIC && reports[i].0.plausible).collect();
    let mut pairs = vec![];
    let verdict = if let Some(&best) = claimable.first() {
        let best_bic = reports[best].0.delta_bic;
        let tied: Vec<Effect> =
            claimable.iter().skip(1).filter(|&&i| reports[i].0.delta_bic - best_bic <= TIE_DELTA_BIC).take(MAX_TIED - 1).map(|&i| reports[i].2).collect();
        let r = &reports[best].0;
        let mut v = Verdict {
            effect: r.effect.clone(),
            combined_with: None,
            ambiguous_with: tied.iter().map(|t| t.to_string()).collect(),
            rms_deg: r.rms_deg,
            baseline_rms_deg: base_rms,
            shrink_pct: (1.0 - r.rms_deg / base_rms) * 100.0,
            separate_by: tied.first().map(|&t| separating_measurement(reports[best].2, t)),
            summary: String::new(),
        };
        // Pairs, when the best single effect leaves the residual well above the noise.
        let resid_ratio = reports[best].1.rms_rad / data.noise_rad.max(1e-12);
        if resid_ratio > 1.5 {
            let top: Vec<usize> = (0..reports.len().min(4)).collect();
            for a in 0..top.len() {
                for b in a + 1..top.len() {
                    let (ea, eb) = (reports[top[a]].2, reports[top[b]].2);
                    let mut fr = free.clone();
                    fr.push(Free::Effect(ea));
                    fr.push(Free::Effect(eb));
                    let mut s = reports[top[a]].1.setup.clone();
                    s.set(Free::Effect(eb), eb.info().neutral);
                    let Ok(f) = fit(&data, &s, &fr) else { continue };
                    sims += f.evals;
                    let d_bic = bic(f.rss, n, fr.len(), n_eff) - base_bic;
                    let pa = plausibility(ea, f.value(Free::Effect(ea)).map(|x| x.0).unwrap_or(f64::NAN), &f.setup, lumped);
                    let pb = plausibility(eb, f.value(Free::Effect(eb)).map(|x| x.0).unwrap_or(f64::NAN), &f.setup, lumped);
                    pairs.push(EffectReport {
                        effect: format!("{ea}+{eb}"),
                        rms_deg: f.rms_rad.to_degrees(),
                        delta_bic: d_bic,
                        params: params_of(&f),
                        forecast_rms_deg: None,
                        plausible: pa.0 && pb.0,
                        plausibility: format!("{}; {}", pa.1, pb.1),
                        converged: f.converged,
                    });
                }
            }
            pairs.sort_by(|a, b| a.delta_bic.total_cmp(&b.delta_bic));
            if let Some(p) = pairs.first().filter(|p| p.plausible && p.delta_bic < best_bic + CLAIM_DELTA_BIC) {
                let (a, b) = p.effect.split_once('+').unwrap_or((&p.effect, ""));
                let (main, other) = if a == v.effect {
                    (a, b)
                } else if b == v.effect {
                    (b, a)
                } else {
                    (a, b)
                };
                v.effect = main.to_string();
                v.combined_with = Some(other.to_string());
                v.ambiguous_with.clear();
                v.separate_by = None;
                v.rms_deg = p.rms_deg;
                v.shrink_pct = (1.0 - p.rms_deg / base_rms) * 100.0;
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
            summary: String::new(),
        }
    };

    // Forecasts (baseline and each effect).
    let mut base_forecast = None;
    if !opts.no_forecast {
        base_forecast = forecast(&data, &base);
        let fc = par_map(&reports, |(_, f, _)| forecast(&data, f));
        for ((r, _, _), f) in reports.iter_mut().zip(fc) {
            r.forecast_rms_deg = f;
        }
    }

    let mut verdict = verdict;
    verdict.summary = verdict_words(&verdict, &reports.iter().map(|r| r.0.clone()).collect::<Vec<_>>(), noise_deg);

    let curves = Curves {
        t_s: data.t_s.clone(),
        data_rad: data.phi_rad.clone(),
        baseline_rad: base.model_phi_rad.clone(),
        effect_rad: reports.iter().map(|(r, f, _)| (r.effect.clone(), f.model_phi_rad.clone())).collect(),
    };
    // In lumped mode there is no C: report the drag factor's equivalent for the given plate.
    let (c, c_sigma) = if lumped { (f64::NAN, f64::NAN) } else { base.value(Free::InteractionC).unwrap_or((f64::NAN, f64::NAN)) };
    let mut notes = data.notes.clone();
    if lumped {
        let untested: Vec<&str> = Effect::ALL.into_iter().filter(|e| !e.info().lumped_candidate).map(Effect::name).collect();
        let untested = match untested.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
            _ => untested.join(""),
        };
        notes.push(format!("lumped mode: inertia, clock and pivot position are absorbed into the fitted natural frequency, so {untested} are not tested"));
    }
    Ok(Diagnosis {
        baseline: Baseline {
            c,
            c_sigma,
            rms_deg: base_rms,
            bic: base_bic,
            mode: if lumped { "lumped" } else { "plate" },
            params: params_of(&base),
            forecast_rms_deg: base_forecast,
        },
        paper,
        gap,
        damping,
        effects: reports.into_iter().map(|r| r.0).collect(),
        pairs,
        verdict,
        noise_deg,
        n,
        n_eff,
        t_start_s: data.t_start_s,
        notes,
        simulations: sims,
        curves,
    })
}

fn verdict_words(v: &Verdict, effects: &[EffectReport], noise_deg: f64) -> String {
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
                "none of the candidate effects explains the gap: the model leaves {:.3}° RMS against {:.3}° of noise{best}; something not in the effect library is at work (see the gap map)",
                v.baseline_rms_deg, noise_deg
            );
        }
        return format!("none: the paper's model with C fitted already fits to {:.3}° RMS against {:.3}° of noise{best}", v.baseline_rms_deg, noise_deg);
    }
    let mut s = match &v.combined_with {
        Some(o) => format!("{} together with {} explain the gap", v.effect, o),
        None => format!("{} explains the gap", v.effect),
    };
    s.push_str(&format!(": RMS {:.3}° → {:.3}° ({:.0} % smaller; noise {:.3}°)", v.baseline_rms_deg, v.rms_deg, v.shrink_pct, noise_deg));
    if !v.ambiguous_with.is_empty() {
        s.push_str(&format!("; the data cannot tell it from {} (within ΔBIC {TIE_DELTA_BIC})", v.ambiguous_with.join(", ")));
    }
    s
}

impl Diagnosis {
    /// A readable report.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let b = &self.baseline;
        let _ = writeln!(s, "Diagnosis ({} mode), {} samples from t = {:.3} s, noise ≈ {:.3}°", b.mode, self.n, self.t_start_s, self.noise_deg);
        for n in &self.notes {
            let _ = writeln!(s, "  note: {n}");
        }
        if b.mode == "lumped" {
            let get = |n: &str| b.params.iter().find(|p| p.name == n).map(|p| format!("{:.5} ± {:.5}", p.value, p.sigma)).unwrap_or_default();
            let _ = writeln!(
                s,
                "\nBaseline (φ̈ = −ω_n² sin φ − k φ̇|φ̇|, fitted): ω_n = {} rad/s, k = {} 1/rad, RMS {:.3}°",
                get("omega_n_rad_s"),
                get("drag_factor_per_rad"),
                b.rms_deg
            );
        } else {
            let _ = writeln!(s, "\nBaseline (paper's model, C fitted): C = {:.4} ± {:.4}, RMS {:.3}°", b.c, b.c_sigma, b.rms_deg);
        }
        for p in self.paper.iter().filter(|p| p.rms_deg.is_finite()) {
            let _ = writeln!(s, "Paper's model with C = {}: RMS {:.3}°", p.c, p.rms_deg);
        }
        let _ = writeln!(s, "\nWhere the gap lies: {}", self.gap.summary);
        let _ = writeln!(s, "Damping-law evidence: {}", self.damping.summary);
        let _ = writeln!(s, "\n{:<20} {:>9} {:>9} {:>10}  {:<40} plausible", "effect", "RMS [°]", "ΔBIC", "forecast°", "parameter");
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
                "{:<20} {:>9.3} {:>9.1} {:>10}  {:<40} {} ({})",
                e.effect,
                e.rms_deg,
                e.delta_bic,
                fc,
                par,
                if e.plausible { "yes" } else { "no" },
                e.plausibility
            );
        }
        let _ = writeln!(s, "\nVerdict: {}", self.verdict.summary);
        if let Some(sep) = &self.verdict.separate_by {
            let _ = writeln!(s, "To separate them: {sep}");
        }
        s
    }
}
