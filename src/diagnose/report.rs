//! The report of a diagnosis in sentences: one model, written once from the [`Diagnosis`]'s
//! numbers, that every reader renders as it is. The text report ([`Diagnosis::to_text`]) prints
//! it line by line; the page's panel gets it from the bindings (which only turn the hyphen of a
//! negative number into a minus sign) and places each sentence in its element. Every rule that
//! turns a number into a word (the misfit of 3 × the noise, a tie's ΔBIC of 10, the confidence
//! words) is applied here or in the diagnosis, never again by a renderer.
//!
//! Numbers are written with ASCII hyphens; superscript exponents come from
//! [`crate::plot::superscript`].

use serde::Serialize;

use super::advice::Advice;
use super::limits::Limit;
use super::{CLAIM_DELTA_BIC, DISCREPANCY, DISCREPANCY_SPREAD, Diagnosis, EffectReport, FitStatus, Hypothesis, MISFIT_RATIO, Mode, Verdict};
use crate::model::{Effect, Observable};
use crate::plot::superscript;

/// A diagnosis in sentences (see the module's doc). Each field is a whole sentence, or a table
/// row of formatted cells, as a reader shows it.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The unit of the RMS, noise and forecast figures: "°", or "°/s" for an angular-velocity
    /// record.
    pub unit: &'static str,
    /// "Release: released at t = … s (…)." or where the model starts without one.
    pub release: String,
    /// The diagnosis' other notes, each a sentence.
    pub notes: Vec<String>,
    /// "Baseline (paper's model, C fitted): C = …, RMS …° (noise ≈ …°, n samples from t = … s)",
    /// with the paper's two C values ("…, fitted on the angular velocity)" for a rate record).
    pub baseline: String,
    /// "Baseline check: …" (the phase held or where it is lost, the windows fitted).
    pub baseline_check: String,
    /// "Where the gap lies: …".
    pub gap: String,
    /// "Damping-law evidence: …".
    pub damping: String,
    /// "Loss budget: …", where there is one.
    pub loss: Option<String>,
    /// "At the end: …" when the pendulum comes to rest.
    pub rest: Option<String>,
    /// Every fitted effect, then every pair, each best first.
    pub rows: Vec<Row>,
    /// Whether `none` is in the verdict's class (the rows say it of each hypothesis).
    pub none_in_class: bool,
    /// "Every pair of candidates, best first: …" (empty without pairs).
    pub pairs: String,
    /// "Verdict: … (on top of …)".
    pub verdict: String,
    /// "Sensor (fitted in every hypothesis, not physics): …", where the record needs sensor terms.
    pub sensor: Option<String>,
    /// "Confidence: high (probability that the verdict is right: …, recalibrated from a posterior
    /// of …)".
    pub confidence: String,
    /// "Keep in mind: …" (the verdict's flags), where there are any.
    pub keep_in_mind: Option<String>,
    /// "To separate them: …" for twins.
    pub separate: Option<String>,
    /// "How sure: the verdict's class (…) has a posterior of …": how the probability was
    /// reached ([`Report::evidence`]).
    pub evidence: String,
    /// The detection limits, once computed (`None` before the follow-up has run, and with
    /// `--no-limits`).
    pub limits: Option<LimitsReport>,
    /// A tie's advice, where there is any.
    pub advice: Option<AdviceReport>,
}

/// One fitted hypothesis as a table row, every number formatted.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub effect: Hypothesis,
    /// Its name as the table shows it: `viscous_damping`, or `viscous_damping (fit did not
    /// converge)` when the optimiser stopped at its iteration limit.
    pub name: String,
    /// The effect's parameter(s) ± uncertainty with unit: `k_h = (1.19 ± 0.04)·10⁻² N·m/rad`.
    pub param: String,
    /// RMS residual, `0.123`.
    pub rms: String,
    /// ΔBIC against the baseline, `-12.3`.
    pub delta_bic: String,
    /// Forecast RMS of the last 40 %, `0.123` or `–`.
    pub forecast: String,
    /// Its own posterior probability, `0.703`.
    pub probability: String,
    /// In the verdict's class ([`Verdict::class`]): the hypotheses the record cannot tell
    /// apart, whose probabilities add up to the verdict's.
    pub in_class: bool,
    /// Serialised as [`FitStatus::name`].
    pub status: FitStatus,
    /// Why, in words.
    pub why: String,
}

/// What the record rules out.
#[derive(Clone, Debug, Default, Serialize)]
pub struct LimitsReport {
    /// "What this record rules out: the smallest magnitude … (ΔBIC -10) on top of …", with the
    /// misfit's warning where the residual is over 3 × the noise.
    pub caption: String,
    /// One per effect.
    pub rows: Vec<LimitRow>,
}

/// One detection limit.
#[derive(Clone, Debug, Serialize)]
pub struct LimitRow {
    pub effect: Effect,
    /// `1.3·10^-5 N·m`, or `–` where the search found none.
    pub magnitude: String,
    /// The limit in words.
    pub words: String,
}

/// How a tie could be settled.
#[derive(Clone, Debug, Serialize)]
pub struct AdviceReport {
    /// "To tell the twins apart: … would separate … by ΔBIC ≈ …", or that none is expected to.
    pub caption: String,
    /// "a release from 30°: ΔBIC ≈ 14 (time_scale 14, …)", best first.
    pub lines: Vec<String>,
}

impl Report {
    /// The report of `d`.
    pub fn of(d: &Diagnosis) -> Report {
        let b = &d.baseline;
        let u = d.unit_deg();
        let rate = d.observable == Observable::AngularVelocity;
        let what = if b.converged { "Baseline" } else { "Best attempt at a baseline" };
        let mut baseline = if b.mode == Mode::Lumped {
            let get = |n: &str| b.params.iter().find(|p| p.name == n).map(|p| value_pm(p.value, Some(p.sigma))).unwrap_or_else(|| "–".into());
            format!(
                "{what} (lumped φ̈ = −ω_n² sin φ − k φ̇|φ̇|, fitted): ω_n = {} rad/s, k = {} 1/rad, RMS {:.3}{u}",
                get("omega_n_rad_s"),
                get("drag_factor_per_rad"),
                b.rms_deg
            )
        } else {
            format!("{what} (paper's model, C fitted): C = {}, RMS {:.3}{u}", value_pm(b.c, Some(b.c_sigma)), b.rms_deg)
        };
        for p in d.paper.iter().filter(|p| p.rms_deg.is_finite()) {
            baseline.push_str(&format!("; with C = {}: RMS {:.3}{u}", p.c, p.rms_deg));
        }
        let fitted_on = if rate { ", fitted on the angular velocity" } else { "" };
        baseline.push_str(&format!(" (noise ≈ {:.3}{u}, {} samples from t = {:.3} s{fitted_on})", d.noise_deg, d.n, d.t_start_s));
        let check = match &b.reference_phase {
            Some(r) => format!(
                "the paper's model cannot hold the phase with its own period ({}); with the clock free it does ({}), so the record can be followed and the period is part of the gap",
                b.phase.summary, r.summary
            ),
            None => b.phase.summary.clone(),
        };
        let windows: Vec<String> = b.windows_s.iter().map(|w| format!("{w:.1}")).collect();
        let baseline_check = format!(
            "Baseline check{}: {check} (ω_n from the swings {:.4} rad/s; windows to {} s).",
            if b.converged { "" } else { " failed" },
            b.omega_n_start_rad_s,
            windows.join(", ")
        );
        let release = match &d.release {
            Some(r) => format!("Release: {r}."),
            None => format!("Release: the model starts at the first sample (t = {:.3} s); no hold or lead-in before the release was found.", d.t_start_s),
        };
        let v = &d.verdict;
        let mut verdict = format!("Verdict: {}", v.summary);
        if let Some(o) = v.on_top_of.as_deref().filter(|o| !v.summary.contains(*o)) {
            verdict.push_str(&format!(" (on top of {o})"));
        }
        let mut rows = Vec::with_capacity(d.effects.len() + d.pairs.len());
        for e in d.effects.iter().chain(&d.pairs) {
            rows.push(row(e, &v.class));
        }
        let mut pairs = vec![];
        for p in &d.pairs {
            let (st, _) = p.status();
            let flag = if st == FitStatus::Typical { String::new() } else { format!(" ({})", st.name()) };
            pairs.push(format!("{} RMS {}{u}, ΔBIC {}{flag}", p.effect, fixed(Some(p.rms_deg), 3), fixed(Some(p.delta_bic), 1)));
        }
        let pairs = if pairs.is_empty() { String::new() } else { format!("Every pair of candidates, best first: {}.", pairs.join("; ")) };
        Report {
            unit: u,
            release,
            notes: d.notes.clone(),
            baseline,
            baseline_check,
            gap: format!("Where the gap lies: {}", d.gap.summary),
            damping: format!("Damping-law evidence: {}", d.damping.summary),
            loss: d.loss.as_ref().map(|l| format!("Loss budget: {}.", l.summary)),
            rest: d.rest.as_ref().map(|r| format!("At the end: {}.", r.summary)),
            rows,
            none_in_class: v.class.contains(&Hypothesis::None),
            pairs,
            verdict,
            sensor: (!v.sensor.is_empty()).then(|| format!("{}.", v.sensor_line())),
            confidence: format!(
                "Confidence: {} (probability that the verdict is right: {:.3}, recalibrated from a posterior of {:.3})",
                v.confidence, v.probability, v.posterior
            ),
            keep_in_mind: (!v.flags.is_empty()).then(|| format!("Keep in mind: {}.", v.flags.join("; "))),
            separate: v.separate_by.as_ref().map(|s| format!("To separate them: {s}.")),
            evidence: Report::evidence(d),
            limits: (!d.limits.is_empty()).then(|| limits_report(VerdictModel::of(v), d.noise_deg, &d.limits)),
            advice: advice_report(VerdictModel::of(v), &v.advice),
        }
    }
}

impl Report {
    /// How the probability was reached (the text report prints it after the verdict; the page
    /// under its bars): the verdict's class and its posterior, P(none), the hypotheses fitted,
    /// the model discrepancy, the tempering, the rule of the confidence words.
    fn evidence(d: &Diagnosis) -> String {
        let v = &d.verdict;
        let u = d.unit_deg();
        let class = if v.class.len() > 1 {
            let names: Vec<String> = v.class.iter().map(|h| h.to_string()).collect();
            format!(" ({})", names.join(", "))
        } else {
            String::new()
        };
        let tempered = if d.tempering < 1.0 {
            format!("; evidence tempered by η = {}: even the best fit leaves {:.1} × the noise", two_digits(d.tempering), MISFIT_RATIO / d.tempering.sqrt())
        } else {
            String::new()
        };
        // P(none) is none's class'; where that holds twins, none's own share too (the page's bar).
        let none_alone = if (d.none_probability - d.none_own_probability).abs() >= 5e-4 {
            format!(" with the hypotheses the record cannot tell from it, {:.3} alone", d.none_own_probability)
        } else {
            String::new()
        };
        format!(
            "How sure: the verdict's class{class} has a posterior of {:.3}, recalibrated to {:.3} on records whose physics the library lacks; P(none) = {:.3}{none_alone}; {} hypotheses fitted: none, {} effects alone, {} pairs; a model discrepancy of {:.2}{u} ({} % of the swing, its scale averaged over {}–{} %){tempered}; the confidence word from the probability alone: high ≥ 0.9, moderate ≥ 0.6, low below.",
            v.posterior,
            v.probability,
            d.none_probability,
            1 + d.effects.len() + d.pairs.len(),
            d.effects.len(),
            d.pairs.len(),
            d.discrepancy_deg,
            DISCREPANCY * 100.0,
            DISCREPANCY * 100.0 / DISCREPANCY_SPREAD,
            DISCREPANCY * 100.0 * DISCREPANCY_SPREAD,
        )
    }
}

/// What the follow-up's part of the report needs of the verdict: the model the limits are on top
/// of, and its misfit.
#[derive(Clone, Copy, Debug, Default)]
pub struct VerdictModel {
    pub effect: Hypothesis,
    pub combined_with: Option<Effect>,
    /// The verdict's RMS, in the record's unit.
    pub rms_deg: f64,
}

impl VerdictModel {
    pub fn of(v: &Verdict) -> VerdictModel {
        VerdictModel { effect: v.effect, combined_with: v.combined_with, rms_deg: v.rms_deg }
    }
}

/// What the record rules out, on top of the verdict `v`'s model, from the `limits` found on a
/// record of noise `noise_deg` (the verdict's unit): the page fills this in when the follow-up
/// is done ([`super::FollowUp::run`]).
pub fn limits_report(v: VerdictModel, noise_deg: f64, limits: &[Limit]) -> LimitsReport {
    if limits.is_empty() {
        return LimitsReport { caption: "What this record rules out: every candidate effect is in the verdict".into(), rows: vec![] };
    }
    let on = match (v.combined_with, v.effect) {
        (_, Hypothesis::None) => "the baseline".to_string(),
        (Some(o), e) => format!("the verdict's model ({e} + {o})"),
        (None, e) => format!("the verdict's model ({e})"),
    };
    // Limits scale with the residual: where the model leaves far more than the noise, it is the
    // misfit that hides an effect, and a better model would rule out more.
    let misfit = if v.rms_deg > MISFIT_RATIO * noise_deg {
        format!("; the residual is {:.1} × the noise, so they are set by what the model misses, not by the noise", v.rms_deg / noise_deg.max(1e-12))
    } else {
        String::new()
    };
    let mut rows = Vec::with_capacity(limits.len());
    for l in limits {
        let magnitude = match l.magnitude {
            Some(m) => format!("{}{}", two_digits(m), if l.unit == "1" { String::new() } else { format!(" {}", l.unit) }),
            None => "–".into(),
        };
        rows.push(LimitRow { effect: l.effect, magnitude, words: l.words.clone() });
    }
    LimitsReport {
        caption: format!(
            "What this record rules out: the smallest magnitude of each effect it would have detected (ΔBIC {CLAIM_DELTA_BIC}) on top of {on}{misfit}"
        ),
        rows,
    }
}

/// A tie's `advice` for the verdict `v`, best first, and whether any experiment is expected to
/// settle it (ΔBIC ≥ 10 against every twin).
pub fn advice_report(v: VerdictModel, advice: &[Advice]) -> Option<AdviceReport> {
    let best = advice.first()?;
    let twins: Vec<String> = best.against.iter().map(|x| x.effect.to_string()).collect();
    let caption = if best.delta_bic >= -CLAIM_DELTA_BIC {
        format!(
            "To tell the twins apart: {} would separate {} from {} by ΔBIC ≈ {} (expected, simulated with the fitted models; diagnose the new record on its own):",
            best.experiment,
            v.effect,
            twins.join(" and "),
            settling(best.delta_bic)
        )
    } else {
        format!(
            "No candidate experiment is expected to settle the tie (ΔBIC ≥ {}; best: {}, ΔBIC ≈ {}): an independent measurement is needed.",
            -CLAIM_DELTA_BIC,
            best.experiment,
            settling(best.delta_bic)
        )
    };
    let mut lines = Vec::with_capacity(advice.len());
    for a in advice {
        let each: Vec<String> = a.against.iter().map(|x| format!("{} {}", x.effect, settling(x.delta_bic))).collect();
        lines.push(format!("{}: ΔBIC ≈ {} ({})", a.experiment, settling(a.delta_bic), each.join(", ")));
    }
    Some(AdviceReport { caption, lines })
}

/// An expected ΔBIC as the advice words it: whole units, except just below the threshold that
/// settles a tie (10), where it is rounded down to a tenth, so that no figure short of it reads
/// as reaching it (9.96 is `9.9`, not `10`).
fn settling(x: f64) -> String {
    let claim = -CLAIM_DELTA_BIC;
    if x < claim && x.round() >= claim { format!("{:.1}", (x * 10.0).floor() / 10.0) } else { format!("{x:.0}") }
}

fn row(e: &EffectReport, class: &[Hypothesis]) -> Row {
    let mut param = vec![];
    for n in e.effect.effects() {
        if let Some(p) = e.params.iter().find(|p| p.name == n.param_name()) {
            param.push(param_text(n, p.value, Some(p.sigma)));
        }
    }
    let (status, why) = e.status();
    Row {
        effect: e.effect,
        param: param.join("; "),
        rms: fixed(Some(e.rms_deg), 3),
        delta_bic: fixed(Some(e.delta_bic), 1),
        forecast: fixed(e.forecast_rms_deg, 3),
        probability: fixed(Some(e.probability), 3),
        in_class: class.contains(&e.effect),
        status,
        why,
        name: if e.converged { e.effect.to_string() } else { format!("{} (fit did not converge)", e.effect) },
    }
}

/// `x` with `d` decimals, `–` when absent or not finite.
pub fn fixed(x: Option<f64>, d: usize) -> String {
    match x {
        Some(x) if x.is_finite() => format!("{x:.d$}"),
        _ => "–".into(),
    }
}

/// `m` to two significant digits, with a power of ten below 0.01 and from 10⁴: `1.3·10⁻⁵`.
fn two_digits(m: f64) -> String {
    if !m.is_finite() || m == 0.0 {
        return fixed(Some(m), 1);
    }
    let mut exp = m.abs().log10().floor() as i32;
    // Rounded to two digits first: 9.96·10⁻⁶ is 1.0·10⁻⁵, not 10.0·10⁻⁶.
    if (m.abs() / 10f64.powi(exp) * 10.0).round() >= 100.0 {
        exp += 1;
    }
    if (-2..4).contains(&exp) {
        let d = (1 - exp).max(0) as usize;
        return format!("{m:.d$}");
    }
    format!("{:.1}·10{}", m / 10f64.powi(exp), superscript(exp))
}

/// `v ± s` with the value rounded to the uncertainty's second significant digit; a common
/// power of ten for small or large magnitudes: `(1.186 ± 0.004)·10⁻²`. Without a usable `s`,
/// four significant digits.
pub fn value_pm(v: f64, s: Option<f64>) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    let s = s.filter(|s| s.is_finite() && *s > 0.0);
    let mag = v.abs().max(s.unwrap_or(0.0));
    let exp = if mag > 0.0 && !(1e-2..1e4).contains(&mag) { mag.log10().floor() as i32 } else { 0 };
    let k = 10f64.powi(exp);
    let m = v / k;
    let body = match s.map(|s| s / k) {
        Some(ms) => {
            let d = (1 - ms.log10().floor() as i32).clamp(0, 8) as usize;
            format!("{m:.d$} ± {ms:.d$}")
        }
        None => {
            let d = if m == 0.0 { 3 } else { (3 - m.abs().log10().floor() as i32).clamp(0, 8) as usize };
            format!("{m:.d$}")
        }
    };
    match (exp, s) {
        (0, _) => body,
        (_, Some(_)) => format!("({body})·10{}", superscript(exp)),
        (_, None) => format!("{body}·10{}", superscript(exp)),
    }
}

/// An effect's value as the reports show it, in the effect's display unit
/// ([`crate::model::EffectInfo::page_unit`]): `k_h = (1.186 ± 0.004)·10⁻² N·m/rad`.
pub fn param_text(effect: Effect, value: f64, sigma: Option<f64>) -> String {
    let info = effect.info();
    let (unit, f) = info.page_unit;
    let unit = match unit {
        "" => String::new(),
        "°" | "°/s" => unit.to_string(),
        u => format!(" {u}"),
    };
    format!("{} = {}{unit}", info.symbol, value_pm(value * f, sigma.map(|s| s * f)))
}

impl Diagnosis {
    /// The report as text: [`Report`] line by line, the fitted hypotheses as a table.
    pub fn to_text(&self) -> String {
        let r = Report::of(self);
        let mut s = String::new();
        let mut line = |t: &str| {
            s.push_str(t);
            s.push('\n');
        };
        line(&format!("Diagnosis ({} mode)", self.baseline.mode));
        line(&r.release);
        for n in &r.notes {
            line(&format!("  note: {n}"));
        }
        line("");
        line(&r.baseline);
        line(&r.baseline_check);
        line("");
        line(&r.gap);
        line(&r.damping);
        for t in [&r.loss, &r.rest].into_iter().flatten() {
            line(t);
        }
        line("");
        let u = r.unit;
        line(&format!("{:<34} {:>9} {:>9} {:>7} {:>10}  {:<44} status", "hypothesis", format!("RMS [{u}]"), "ΔBIC", "P", format!("forecast{u}"), "parameter"));
        for w in &r.rows {
            line(&format!(
                "{:<34} {:>9} {:>9} {:>7} {:>10}  {:<44} {} ({})",
                w.name,
                w.rms,
                w.delta_bic,
                w.probability,
                w.forecast,
                w.param,
                if w.status == FitStatus::Impossible { "IMPOSSIBLE" } else { w.status.name() },
                w.why
            ));
        }
        line("");
        line(&r.verdict);
        for t in [&r.sensor].into_iter().flatten() {
            line(t);
        }
        line(&r.confidence);
        for t in [&r.keep_in_mind, &r.separate].into_iter().flatten() {
            line(t);
        }
        line(&r.evidence);
        if let Some(a) = &r.advice {
            line(&a.caption);
            for l in &a.lines {
                line(&format!("  {l}"));
            }
        }
        if let Some(l) = &r.limits {
            line("");
            line(&format!("{}:", l.caption));
            for row in &l.rows {
                line(&format!("  {}", row.words));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_with_uncertainties_read_well() {
        assert_eq!(value_pm(1.1862e-2, Some(3.8e-5)), "0.011862 ± 0.000038");
        assert_eq!(value_pm(1.1862e-3, Some(3.8e-6)), "(1.1862 ± 0.0038)·10⁻³");
        assert_eq!(value_pm(0.946, Some(0.012)), "0.946 ± 0.012");
        assert_eq!(value_pm(-0.57, Some(0.02)), "-0.570 ± 0.020");
        assert_eq!(value_pm(2.5, None), "2.500");
        assert_eq!(value_pm(-3.0e-4, None), "-3.000·10⁻⁴");
        assert_eq!(value_pm(f64::NAN, Some(1.0)), "–");
        assert_eq!(param_text(Effect::AngleOffset, 0.01, Some(0.001)), "δ = 0.573 ± 0.057°");
        assert_eq!(param_text(Effect::PivotOffset, 0.0525, None), "d = 52.50 mm");
        assert_eq!(param_text(Effect::ZeroDrift, 0.001, None), "ε = 0.05730°/s");
        assert_eq!((fixed(Some(-1.26), 1), fixed(None, 3), fixed(Some(f64::NAN), 2)), ("-1.3".to_string(), "–".to_string(), "–".to_string()));
    }

    fn limit(e: Effect, m: Option<f64>) -> Limit {
        Limit {
            effect: e,
            magnitude: m,
            direction: 1.0,
            unit: "N·m",
            words: "no pivot friction above …".into(),
            linear_magnitude: 0.0,
            delta_bic_at_limit: -10.0,
            injections: 3,
            converged: true,
        }
    }

    /// The misfit clause follows the 3 × noise rule, on the verdict's model; a missing limit is `–`.
    #[test]
    fn the_limits_caption_follows_its_numbers() {
        let friction = VerdictModel { effect: Hypothesis::One(Effect::CoulombFriction), rms_deg: 0.29, ..VerdictModel::default() };
        let ls = [limit(Effect::ViscousDamping, Some(1.34e-5)), limit(Effect::HingeStiffness, None)];
        let at = |rms: f64, noise: f64| limits_report(VerdictModel { rms_deg: rms, ..friction }, noise, &ls);
        let fits = at(0.29, 0.1);
        assert!(fits.caption.ends_with("(ΔBIC -10) on top of the verdict's model (coulomb_friction)"), "{}", fits.caption);
        // To the keep-in-mind flag's precision (one decimal): the same figure in both places.
        assert!(at(0.31, 0.1).caption.contains("the residual is 3.1 × the noise, so they are set by what the model misses"));
        assert!(!at(0.30, 0.1).caption.contains("residual"), "at 3 × the noise exactly, not over it");
        assert_eq!((fits.rows[0].magnitude.as_str(), fits.rows[1].magnitude.as_str()), ("1.3·10⁻⁵ N·m", "–"));
        let none = limits_report(VerdictModel::default(), 0.1, &ls);
        assert!(none.caption.ends_with("on top of the baseline"), "{}", none.caption);
        assert_eq!(limits_report(friction, 0.1, &[]).caption, "What this record rules out: every candidate effect is in the verdict");
    }

    /// A tie is settled by an experiment expected to reach ΔBIC 10 against every twin, no less.
    #[test]
    fn the_advice_says_whether_it_settles_the_tie() {
        use super::super::advice::{Experiment, Separation};
        let v = VerdictModel { effect: Hypothesis::One(Effect::HingeStiffness), ..VerdictModel::default() };
        let advice = |d: f64| Advice {
            experiment: "a release from 60°".into(),
            change: Experiment::LargerRelease { release_deg: 60.0 },
            delta_bic: d,
            weakest_against: "time_scale".into(),
            against: vec![Separation { effect: Effect::TimeScale, delta_bic: d }],
        };
        assert!(advice_report(v, &[]).is_none());
        let settles = advice_report(v, &[advice(10.0)]).unwrap();
        assert!(
            settles.caption.starts_with("To tell the twins apart: a release from 60° would separate hinge_stiffness from time_scale by ΔBIC ≈ 10"),
            "{}",
            settles.caption
        );
        assert_eq!(settles.lines, vec!["a release from 60°: ΔBIC ≈ 10 (time_scale 10)".to_string()]);
        let short = advice_report(v, &[advice(9.96)]).unwrap();
        assert!(
            short.caption.starts_with("No candidate experiment is expected to settle the tie (ΔBIC ≥ 10; best: a release from 60°, ΔBIC ≈ 9.9)"),
            "{}",
            short.caption
        );
        assert_eq!(short.lines, vec!["a release from 60°: ΔBIC ≈ 9.9 (time_scale 9.9)".to_string()], "no figure short of 10 reads as 10");
        assert_eq!(settling(9.4), "9");
        assert_eq!(settling(10.4), "10");
    }

    #[test]
    fn limits_have_two_digits() {
        assert_eq!(two_digits(1.34e-5), "1.3·10⁻⁵");
        assert_eq!(two_digits(0.0123), "0.012");
        assert_eq!(two_digits(2.345), "2.3");
        assert_eq!(two_digits(345.0), "345");
        assert_eq!(two_digits(12345.0), "1.2·10⁴");
        assert_eq!(two_digits(9.96e-6), "1.0·10⁻⁵", "rounded before its power of ten is chosen");
        assert_eq!(two_digits(0.00999), "0.010");
        assert_eq!(two_digits(9999.7), "1.0·10⁴");
        assert_eq!(two_digits(0.996), "1.0");
    }
}
