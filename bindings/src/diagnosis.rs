//! The page's diagnosis panel and its "mystery measurement" mode, around the core's
//! `pendulum::diagnose`.
//!
//! The diagnosis runs in the Web Worker ([`run`], called through `diagnose_record`); the main
//! thread gets three things back: the core's [`Diagnosis`] as a plain object (exported as JSON
//! by the page), a [`DiagnosisView`] with every number the panel shows already formatted with its unit,
//! and the [`DiagCharts`] series the charts are drawn from (the core's `curves` are not part of
//! its JSON). All text here is plain text: the page sets it with `textContent`.

use pendulum::plot::superscript;
use serde::{Deserialize, Serialize};

use pendulum::data::Measurement;
use pendulum::diagnose::loss::LossBudget;
use pendulum::diagnose::{DiagnoseOptions, Diagnosis, EffectReport, FitStatus, FollowUp, Hypothesis, Verdict, blind, diagnose_staged};
use pendulum::model::{Effect, Params};

/// Line colour of each effect's improved fit, in [`Effect::ALL`] order (the paper's model is
/// drawn in [`BASELINE_COLOR`], the data in grey): distinct from each other and from those two.
pub const EFFECT_COLORS: [(u8, u8, u8); Effect::ALL.len()] = [
    (255, 127, 14),  // viscous_damping: orange
    (44, 160, 44),   // coulomb_friction: green
    (214, 39, 40),   // hinge_stiffness: red
    (148, 103, 189), // added_inertia: purple
    (140, 86, 75),   // angle_offset: brown
    (227, 119, 194), // time_scale: pink
    (23, 190, 207),  // pivot_offset: cyan
    (188, 189, 34),  // background_draft: olive
    (128, 0, 64),    // zero_drift: maroon
    (0, 128, 96),    // gyro_bias: teal
    (230, 171, 2),   // conical_swing: amber
];
/// The paper's model (C fitted).
pub const BASELINE_COLOR: (u8, u8, u8) = (31, 119, 180);

/// The colour of effect `name` (grey for an unknown name).
pub fn effect_color(h: Hypothesis) -> (u8, u8, u8) {
    match h {
        Hypothesis::One(e) => EFFECT_COLORS[e as usize],
        _ => (100, 100, 100),
    }
}

/// `#rrggbb`.
pub fn hex(c: (u8, u8, u8)) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// How an effect's parameter is shown: symbol, unit, and the factor from the core's SI value
/// (rad → °, m → mm), from the effect's descriptor.
pub fn display_unit(e: Effect) -> (&'static str, &'static str, f64) {
    let info = e.info();
    (info.symbol, info.page_unit.0, info.page_unit.1)
}

/// Minus sign instead of hyphen (for formatted numbers).
fn minus(s: String) -> String {
    s.replace('-', "−")
}

/// Minus sign instead of the hyphen of a negative number inside a sentence (`-0.12°`, `(-3`),
/// hyphens between words (`half-swing`) kept.
pub fn minus_numbers(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut prev: Option<char> = None;
    let mut it = s.chars().peekable();
    while let Some(c) = it.next() {
        let number_follows = it.peek().is_some_and(|n| n.is_ascii_digit() || *n == '.');
        if c == '-' && number_follows && !prev.is_some_and(|p| p.is_alphanumeric() || p == '_') {
            out.push('−');
        } else {
            out.push(c);
        }
        prev = Some(c);
    }
    out
}

/// `v ± s` with the value rounded to the uncertainty's second significant digit; a common
/// power of ten for small or large magnitudes: `(1.186 ± 0.004)·10⁻²`. Without a usable `s`,
/// four significant digits.
pub fn value_pm(v: f64, s: Option<f64>) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    let mag = v.abs().max(s.filter(|s| s.is_finite()).unwrap_or(0.0));
    let exp = if mag > 0.0 && !(1e-2..1e4).contains(&mag) { mag.log10().floor() as i32 } else { 0 };
    let k = 10f64.powi(exp);
    let (m, ms) = (v / k, s.map(|s| s / k));
    let body = match ms.filter(|s| s.is_finite() && *s > 0.0) {
        Some(ms) => {
            let d = (1 - ms.log10().floor() as i32).clamp(0, 8) as usize;
            format!("{m:.d$} ± {ms:.d$}")
        }
        None => {
            let d = if m == 0.0 { 3 } else { (3 - m.abs().log10().floor() as i32).clamp(0, 8) as usize };
            format!("{m:.d$}")
        }
    };
    let body = minus(body);
    if exp == 0 {
        body
    } else if s.is_some_and(|s| s.is_finite() && s > 0.0) {
        format!("({body})·10{}", superscript(exp))
    } else {
        format!("{body}·10{}", superscript(exp))
    }
}

/// An effect's value as the page shows it: `k_h = (1.186 ± 0.004)·10⁻² N·m/rad`.
pub fn param_text(effect: Effect, value: f64, sigma: Option<f64>) -> String {
    let (sym, unit, f) = display_unit(effect);
    let unit = match unit {
        "" => String::new(),
        "°" | "°/s" => unit.to_string(),
        u => format!(" {u}"),
    };
    format!("{sym} = {}{unit}", value_pm(value * f, sigma.map(|s| s * f)))
}

/// One row of the ranked effects table (every number formatted).
#[derive(Clone, Debug, Serialize)]
pub struct EffectRow {
    pub effect: Hypothesis,
    /// Line colour of its overlay, `#rrggbb` (empty for pairs, which have no curve).
    pub color: String,
    /// The effect's parameter(s) ± uncertainty with unit.
    pub param: String,
    /// RMS residual, `0.123`.
    pub rms: String,
    /// ΔBIC against the baseline, `−12.3`.
    pub delta_bic: String,
    /// Forecast RMS of the last 40 %, `0.123` or `–`.
    pub forecast: String,
    /// Posterior probability of this hypothesis, `0.703`.
    pub probability: String,
    /// [`FitStatus::name`]: `typical`, `unusual` (outside its typical range: flagged, not
    /// vetoed), `impossible` (physically impossible, disqualified), `nested` (an effect fitted to
    /// its neutral value: the smaller hypothesis, scored there) or `phase lost` (the refit did
    /// not hold the phase).
    pub status: String,
    /// Why, in words (the impossibility, or the plausibility reasoning).
    pub why: String,
    pub converged: bool,
}

/// `x` with `d` decimals and a minus sign, `–` when absent or not finite.
pub fn fixed(x: Option<f64>, d: usize) -> String {
    match x {
        Some(x) if x.is_finite() => minus(format!("{x:.d$}")),
        _ => "–".into(),
    }
}

fn row(e: &EffectReport) -> EffectRow {
    let param = e
        .effect
        .effects()
        .filter_map(|n| e.params.iter().find(|p| p.name == n.param_name()).map(|p| param_text(n, p.value, Some(p.sigma))))
        .collect::<Vec<_>>()
        .join("; ");
    let (status, why) = e.status();
    EffectRow {
        effect: e.effect,
        color: if e.effect.size() == 1 { hex(effect_color(e.effect)) } else { String::new() },
        param,
        rms: fixed(Some(e.rms_deg), 3),
        delta_bic: fixed(Some(e.delta_bic), 1),
        forecast: fixed(e.forecast_rms_deg, 3),
        probability: fixed(Some(e.probability), 3),
        status: status.name().into(),
        why: minus_numbers(&why),
        converged: e.converged,
    }
}

/// One row of the loss budget (loss per half-swing at the reference amplitude).
#[derive(Clone, Debug, Serialize)]
pub struct LossRow {
    /// The term's core name (`coulomb_friction`).
    pub key: String,
    /// In words (`coulomb friction`).
    pub term: String,
    /// The fitted model's loss, `0.123`.
    pub model: String,
    /// The decrement regression's, `0.120 ± 0.004` (`–` when it could not be regressed).
    pub regression: String,
    /// The model's share of the total loss, `84`.
    pub share: String,
    /// The model's coefficient with its SI unit, `τ_f = 2.345·10⁻⁴ N·m`.
    pub si: String,
    /// `yes` or `no`.
    pub agrees: String,
}

/// The loss budget as a table.
#[derive(Clone, Debug, Serialize)]
pub struct LossView {
    /// "Loss per half-swing at A = 12.3° (fit: baseline); dominant: coulomb friction".
    pub caption: String,
    pub dominant: String,
    pub rows: Vec<LossRow>,
    /// The core's sentence.
    pub summary: String,
}

fn loss_view(l: &LossBudget) -> LossView {
    let words = |t: &str| t.replace('_', " ");
    let rows = l
        .terms
        .iter()
        .map(|t| {
            let sym = match t.term {
                "quadratic_drag" => "k",
                "coulomb_friction" => "τ_f",
                "viscous_damping" => "β",
                _ => "",
            };
            LossRow {
                key: t.term.to_string(),
                term: words(t.term),
                model: fixed(Some(t.model_deg), 3),
                regression: if t.regression_deg.is_finite() { value_pm(t.regression_deg, Some(t.regression_sigma_deg)) } else { "–".into() },
                share: fixed(Some(t.share_pct), 0),
                si: format!("{sym} = {} {}", value_pm(t.si_value, None), t.si_unit),
                agrees: if t.agrees { "yes" } else { "no" }.into(),
            }
        })
        .collect();
    LossView {
        caption: format!("Loss per half-swing at A = {:.1}° (fit: {}); dominant: {}", l.amplitude_deg, words(&l.model), words(l.dominant)),
        dominant: l.dominant.to_string(),
        rows,
        summary: minus_numbers(&l.summary.clone()),
    }
}

/// What the main thread keeps of the verdict (inside [`DiagCharts`], which crosses back from
/// the worker): the overlay's start and the mystery reveal. The panel shows the core's
/// [`Verdict`] itself ([`DiagnosisView::verdict`]).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct VerdictNames {
    /// The verdict's effect, or `none`.
    pub effect: Hypothesis,
    pub combined_with: Option<Effect>,
    /// Every effect it names: its effect, partner, twins and sensor terms ([`Verdict::names`]).
    pub named: Vec<Effect>,
    /// In words, for the reveal: "hinge_stiffness (twins: time_scale)", "none, with the sensor's
    /// angle_offset".
    pub said: String,
}

impl VerdictNames {
    pub fn of(v: &Verdict) -> VerdictNames {
        let mut said = v.short();
        if !v.sensor.is_empty() {
            said.push_str(&format!(", with the sensor's {}", v.sensor.iter().map(|s| s.effect.name()).collect::<Vec<_>>().join(", ")));
        }
        VerdictNames { effect: v.effect, combined_with: v.combined_with, named: Effect::ALL.into_iter().filter(|&e| v.names(e)).collect(), said }
    }

    /// Whether the verdict names `truth` (`none` only as the verdict itself).
    pub fn names(&self, truth: Hypothesis) -> bool {
        match truth {
            Hypothesis::One(e) => self.named.contains(&e),
            _ => self.effect == truth,
        }
    }
}

/// Everything the diagnosis panel shows, formatted.
#[derive(Clone, Debug, Serialize)]
pub struct DiagnosisView {
    /// The unit of the RMS and forecast figures: "°", or "°/s" for an angular-velocity record.
    pub unit: &'static str,
    /// The verdict line: "Verdict: coulomb_friction explains the gap (P = …), on top of …: RMS …".
    pub verdict_text: String,
    /// "Sensor (fitted in every hypothesis, not physics): …", empty without sensor terms.
    pub sensor_text: String,
    /// "Confidence: high (probability that the verdict is right: 0.959, recalibrated from a
    /// posterior of 1.000); keep in mind: notes."
    pub confidence_text: String,
    /// "Baseline (paper's model, C fitted): C = … , RMS …°" and the paper's two C values.
    pub baseline: String,
    /// "Baseline check: phase locked: …" (with the clock-free reference when the paper's model
    /// cannot hold the phase with its own period).
    pub baseline_check: String,
    /// Where the model starts: the release found (and why), or the first sample.
    pub release: String,
    pub gap_summary: String,
    pub damping_summary: String,
    pub loss: Option<LossView>,
    /// "At the end: …" when the pendulum comes to rest.
    pub rest: Option<String>,
    /// The notes other than the release.
    pub notes: Vec<String>,
    /// Best first (by ΔBIC), as the core ranks them.
    pub effects: Vec<EffectRow>,
    /// Every pair in one sentence, best first.
    pub pairs_text: String,
    pub noise_deg: f64,
    pub n: usize,
    pub t_start_s: f64,
    /// `plate` or `lumped`.
    pub mode: String,
}

fn is_release_note(n: &str) -> bool {
    n.starts_with("released at t =") || n.starts_with("model starts at t =")
}

/// The panel's view of a diagnosis.
pub fn view(d: &Diagnosis) -> DiagnosisView {
    let b = &d.baseline;
    // "°", or "°/s" for an angular-velocity record (RMS, noise and forecasts are then rates).
    let u = d.unit_deg();
    let mut baseline = if b.mode == "lumped" {
        let get = |n: &str| b.params.iter().find(|p| p.name == n).map(|p| value_pm(p.value, Some(p.sigma))).unwrap_or_else(|| "–".into());
        format!(
            "Baseline (lumped φ̈ = −ω_n² sin φ − k φ̇|φ̇|, fitted): ω_n = {} rad/s, k = {} 1/rad, RMS {:.3}{u}",
            get("omega_n_rad_s"),
            get("drag_factor_per_rad"),
            b.rms_deg
        )
    } else {
        format!("Baseline (paper's model, C fitted): C = {}, RMS {:.3}{u}", value_pm(b.c, Some(b.c_sigma)), b.rms_deg)
    };
    for p in d.paper.iter().filter(|p| p.rms_deg.is_finite()) {
        baseline.push_str(&format!("; with C = {}: RMS {:.3}{u}", p.c, p.rms_deg));
    }
    let fitted = if d.observable == pendulum::model::Observable::AngularVelocity { ", fitted on the angular velocity" } else { "" };
    baseline.push_str(&format!(" (noise ≈ {:.3}{u}, {} samples from t = {:.3} s{fitted})", d.noise_deg, d.n, d.t_start_s));
    if !b.converged {
        baseline = baseline.replacen("Baseline (", "Best attempt at a baseline (", 1);
    }
    let baseline_check = match &b.reference_phase {
        Some(r) => format!(
            "Baseline check: the paper's model cannot hold the phase with its own period ({}); with the clock free it does ({}), so the record can be followed and the period is part of the gap.",
            b.phase.summary, r.summary
        ),
        None if b.converged => format!("Baseline check: {}.", b.phase.summary),
        None => format!("Baseline check failed: {}.", b.phase.summary),
    };
    let release = d.notes.iter().find(|n| is_release_note(n)).map(|n| format!("Release: {n}.")).unwrap_or_else(|| {
        format!("Release: the model starts at the first sample (t = {:.3} s); no hold or lead-in before the release was found.", d.t_start_s)
    });
    let v = &d.verdict;
    let mut summary = v.summary.clone();
    if let Some(o) = v.on_top_of.as_deref().filter(|o| !summary.contains(*o)) {
        summary.push_str(&format!(" (on top of {o})"));
    }
    let verdict_text = format!("Verdict: {summary}");
    let sensor_text = if v.sensor.is_empty() { String::new() } else { format!("{}.", v.sensor_line()) };
    let head = format!(
        "Confidence: {} (probability that the verdict is right: {:.3}, recalibrated from a posterior of {:.3})",
        v.confidence, v.probability, v.posterior
    );
    let confidence_text = if v.flags.is_empty() { format!("{head}.") } else { format!("{head}; keep in mind: {}.", v.flags.join("; ")) };
    let pairs_text = if d.pairs.is_empty() {
        String::new()
    } else {
        let p: Vec<String> = d
            .pairs
            .iter()
            .map(|p| {
                let (st, _) = p.status();
                format!(
                    "{} RMS {}{u}, ΔBIC {}{}",
                    p.effect,
                    fixed(Some(p.rms_deg), 3),
                    fixed(Some(p.delta_bic), 1),
                    if st == FitStatus::Typical { String::new() } else { format!(" ({})", st.name()) }
                )
            })
            .collect();
        format!("Every pair of candidates, best first: {}.", p.join("; "))
    };
    DiagnosisView {
        unit: u,
        verdict_text: minus_numbers(&verdict_text),
        sensor_text: minus_numbers(&sensor_text),
        confidence_text: minus_numbers(&confidence_text),
        baseline,
        baseline_check: minus_numbers(&baseline_check),
        release: minus_numbers(&release),
        gap_summary: d.gap.summary.clone(),
        damping_summary: d.damping.summary.clone(),
        loss: d.loss.as_ref().map(loss_view),
        rest: d.rest.as_ref().map(|r| minus_numbers(&format!("At the end: {}.", r.summary))),
        notes: d.notes.iter().filter(|n| !is_release_note(n)).cloned().collect(),
        effects: d.effects.iter().map(row).collect(),
        pairs_text: minus_numbers(&pairs_text),
        noise_deg: d.noise_deg,
        n: d.n,
        t_start_s: d.t_start_s,
        mode: b.mode.to_string(),
    }
}

/// The series of the diagnosis charts, in degrees (the core's `Diagnosis::curves` and gap map).
/// Crosses from the worker as a JS object (NaN stays NaN).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct DiagCharts {
    /// Data times as fitted, s.
    pub t_s: Vec<f64>,
    pub data_deg: Vec<f64>,
    /// The paper's model with C fitted.
    pub baseline_deg: Vec<f64>,
    /// Each effect's improved fit (best first, as the table).
    pub effects: Vec<(Hypothesis, Vec<f64>)>,
    /// Per half-swing: time of the data's extremum, s; amplitude data − model, °; half-period
    /// (data/model − 1) × 100, %.
    pub swing_t_s: Vec<f64>,
    pub amp_gap_deg: Vec<f64>,
    pub half_period_gap_pct: Vec<f64>,
    /// For the overlay and the mystery reveal.
    pub verdict: VerdictNames,
    /// The baseline is the lumped model (natural frequency and drag fitted), not the paper's.
    #[serde(default)]
    pub lumped: bool,
    /// An angular-velocity record: the series are rates, °/s (the data as fitted).
    #[serde(default)]
    pub rate: bool,
}

impl DiagCharts {
    /// From a diagnosis (the gap-map series as `pendulum::diagnose::plots` computes them).
    pub fn new(d: &Diagnosis) -> DiagCharts {
        let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
        let c = &d.curves;
        let sw = &d.gap.swings;
        DiagCharts {
            t_s: c.t_s.clone(),
            data_deg: deg(&c.data_rad),
            baseline_deg: deg(&c.baseline_rad),
            effects: c.effect_rad.iter().map(|(n, v)| (*n, deg(v))).collect(),
            swing_t_s: sw.iter().map(|s| s.t_s).collect(),
            amp_gap_deg: sw.iter().map(|s| s.amp_data_deg - s.amp_model_deg).collect(),
            half_period_gap_pct: sw
                .iter()
                .map(|s| if s.half_period_model_s > 0.0 { (s.half_period_data_s / s.half_period_model_s - 1.0) * 100.0 } else { f64::NAN })
                .collect(),
            verdict: VerdictNames::of(&d.verdict),
            lumped: d.baseline.mode == "lumped",
            rate: d.observable == pendulum::model::Observable::AngularVelocity,
        }
    }

    /// The improved fit of `effect`, if it was tried.
    pub fn effect(&self, effect: Hypothesis) -> Option<&[f64]> {
        self.effects.iter().find(|(n, _)| *n == effect).map(|(_, v)| &v[..])
    }
}

/// What the diagnoser is told of the plate: geometry, fluid and gravity from the page's model,
/// nothing else (no flow, spring, generator or effects of the form).
pub fn geometry(p: &Params) -> Params {
    Params { length_m: p.length_m, width_m: p.width_m, mass_kg: p.mass_kg, density_kg_m3: p.density_kg_m3, gravity_m_s2: p.gravity_m_s2, ..Params::default() }
}

/// Diagnose `m` with the plate of `params` (see [`geometry`]). `lumped`: the pendulum is not a
/// plate; the form's geometry is then not used (the paper's C values are not tried).
/// `ruled_out`: effects the rig cannot have ([`DiagnoseOptions::ruled_out`]). Returns
/// the core's diagnosis, the panel's view, the chart series and what is left to compute after
/// the verdict (the detection limits and a tie's advice: `limits` and `verdict.advice` are empty
/// in the diagnosis).
#[allow(clippy::type_complexity)]
pub fn run(
    m: &Measurement,
    params: &Params,
    lumped: bool,
    t_start_s: Option<f64>,
    ruled_out: Vec<Effect>,
) -> Result<(Diagnosis, DiagnosisView, DiagCharts, Option<FollowUp>), String> {
    let opts = DiagnoseOptions { lumped, t_start_s, no_forecast: false, no_limits: false, no_geometry: lumped, ruled_out };
    let (d, job) = diagnose_staged(m, &geometry(params), &opts).map_err(|e| e.to_string())?;
    let (v, charts) = (view(&d), DiagCharts::new(&d));
    Ok((d, v, charts, job))
}

/// A mystery measurement: one case of the blind generator.
#[derive(Clone, Debug)]
pub struct Mystery {
    pub seed: u32,
    pub index: u32,
    pub case: blind::Case,
}

/// What the page may show before the reveal: the record and the plate.
#[derive(Clone, Debug, Serialize)]
pub struct MysteryRecord {
    /// The record as CSV (`t_s,phi_deg`), to import like a file.
    pub csv: String,
    /// A name to show for it.
    pub name: String,
    pub length_m: f64,
    pub width_m: f64,
    pub mass_kg: f64,
    pub density_kg_m3: f64,
    pub rows: usize,
}

/// The reveal.
#[derive(Clone, Debug, Serialize)]
pub struct Reveal {
    /// The hidden effect (`none` or an effect name).
    pub truth: Hypothesis,
    /// "hinge_stiffness: k_h = 1.23·10⁻² N·m/rad" (or "none: no hidden effect").
    pub truth_text: String,
    pub guess: String,
    pub guess_right: bool,
    /// The verdict names the truth (see [`VerdictNames::names`]).
    pub diagnoser_right: bool,
    /// The whole outcome in one sentence.
    pub summary: String,
    /// How the record was made (C, release, frame rate, noise, …).
    pub conditions: String,
}

impl Mystery {
    /// Case `index` of series `seed` (deterministic: the same on every machine).
    pub fn new(seed: u32, index: u32) -> Mystery {
        Mystery { seed, index, case: blind::generate(seed as u64, index as usize) }
    }

    pub fn record(&self) -> MysteryRecord {
        let g = &self.case.geometry;
        MysteryRecord {
            csv: self.case.csv.clone(),
            // Neither seed nor index: the index would give the effect away (they cycle with it).
            name: "mystery measurement".into(),
            length_m: g.length_m,
            width_m: g.width_m,
            mass_kg: g.mass_kg,
            density_kg_m3: g.density_kg_m3,
            rows: self.case.csv.lines().count().saturating_sub(1),
        }
    }

    /// The truth against `guess` and the diagnosis' verdict.
    /// `guess` is the name the page's guess list holds (`none` or an effect's), read here once.
    pub fn reveal(&self, guess: &str, verdict: &VerdictNames) -> Reveal {
        let t = &self.case.truth;
        let truth_text = match t.effect {
            Hypothesis::One(e) => format!("{e}: {}", param_text(e, t.value, None)),
            _ => "none: no hidden effect".to_string(),
        };
        let guess_right = guess.parse::<Hypothesis>().is_ok_and(|g| g == t.effect);
        let diagnoser_right = verdict.names(t.effect);
        let said = &verdict.said;
        let summary = format!(
            "The hidden effect was {truth_text}. Your guess, {guess}, was {}. The diagnoser said {said}: {}.",
            if guess_right { "right" } else { "wrong" },
            if diagnoser_right { "right" } else { "wrong" }
        );
        let c = &self.case;
        let conditions = format!(
            "Case {} of series {}: C = {:.3}, released from {:.1}°, {:.0} Hz, noise {:.2}°{}, recording from {:.2} s after the release.",
            self.index,
            self.seed,
            c.interaction_c,
            c.phi0_deg,
            c.rate_hz,
            c.noise_deg,
            if c.quant_deg > 0.0 { format!(", {}° steps", c.quant_deg) } else { String::new() },
            c.skip_s
        );
        Reveal { truth: t.effect, truth_text, guess: guess.to_string(), guess_right, diagnoser_right, summary: minus(summary), conditions: minus(conditions) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pendulum::data::{ImportOptions, import_csv};

    #[test]
    fn values_with_uncertainties_read_well() {
        assert_eq!(value_pm(1.1862e-2, Some(3.8e-5)), "0.011862 ± 0.000038");
        assert_eq!(value_pm(1.1862e-3, Some(3.8e-6)), "(1.1862 ± 0.0038)·10⁻³");
        assert_eq!(value_pm(0.946, Some(0.012)), "0.946 ± 0.012");
        assert_eq!(value_pm(-0.57, Some(0.02)), "−0.570 ± 0.020");
        assert_eq!(value_pm(2.5, None), "2.500");
        assert_eq!(value_pm(-3.0e-4, None), "−3.000·10⁻⁴");
        assert_eq!(value_pm(f64::NAN, Some(1.0)), "–");
        assert_eq!(param_text(Effect::AngleOffset, 0.01, Some(0.001)), "δ = 0.573 ± 0.057°");
        assert_eq!(param_text(Effect::PivotOffset, 0.0525, None), "d = 52.50 mm");
        assert_eq!(param_text(Effect::ZeroDrift, 0.001, None), "ε = 0.05730°/s");
        assert_eq!(hex(effect_color(Hypothesis::One(Effect::AddedInertia))), "#9467bd");
        assert_eq!(minus_numbers("off by -0.12° at a half-swing (-3 s), x-2"), "off by −0.12° at a half-swing (−3 s), x-2");
        assert_eq!((fixed(Some(-1.26), 1), fixed(None, 3), fixed(Some(f64::NAN), 2)), ("−1.3".to_string(), "–".to_string(), "–".to_string()));
        let mut seen = EFFECT_COLORS.to_vec();
        seen.push(BASELINE_COLOR);
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), Effect::ALL.len() + 1, "every overlay has its own colour");
    }

    #[test]
    fn verdict_names_its_effect_partner_and_ties() {
        use Effect::*;
        let one = Hypothesis::One;
        let names = |effect: Hypothesis, named: Vec<Effect>| VerdictNames { effect, named, ..VerdictNames::default() };
        let v = names(one(AddedInertia), vec![AddedInertia, TimeScale]);
        assert!(v.names(one(AddedInertia)) && v.names(one(TimeScale)) && !v.names(Hypothesis::None) && !v.names(one(HingeStiffness)));
        let v = names(one(ViscousDamping), vec![ViscousDamping, HingeStiffness, AngleOffset]);
        assert!(v.names(one(HingeStiffness)) && v.names(one(AngleOffset)) && !v.names(one(ZeroDrift)));
        let v = names(Hypothesis::None, vec![AngleOffset]);
        assert!(v.names(Hypothesis::None) && v.names(one(AngleOffset)));
    }

    #[test]
    fn a_mystery_case_is_diagnosed_and_revealed() {
        // Case 5 of any series hides an angle offset (effects cycle with the index).
        let m = Mystery::new(20261213, 5);
        assert_eq!(m.case.truth.effect, Hypothesis::One(Effect::AngleOffset));
        let r = m.record();
        assert_eq!(r.name, "mystery measurement");
        assert!(r.csv.starts_with("t_s,phi_deg\n") && r.rows > 100, "{} rows", r.rows);
        let again = Mystery::new(20261213, 5).record();
        assert_eq!((again.csv, again.length_m), (r.csv.clone(), r.length_m), "deterministic");

        let meas = import_csv(r.csv.as_bytes(), &ImportOptions::default()).unwrap();
        let (d, view, charts, job) = run(&meas, &m.case.geometry, false, None, vec![]).unwrap();
        assert!(d.limits.is_empty() && job.is_some(), "the limits are left to compute");
        // An offset is the sensor's, not physics: fitted in every hypothesis and named there.
        assert_eq!(d.verdict.effect, Hypothesis::None, "{}", d.verdict.summary);
        assert_eq!(d.verdict.sensor.iter().map(|s| s.effect).collect::<Vec<_>>(), vec![Effect::AngleOffset], "{}", view.sensor_text);
        assert!(view.sensor_text.contains("sensor zero off by"), "{}", view.sensor_text);
        let physical = Effect::candidates(false, pendulum::model::Observable::Angle).iter().filter(|e| e.info().sensor.is_none()).count();
        assert_eq!(view.effects.len(), physical, "every physical effect of plate mode");
        assert!(view.effects.iter().all(|e| !e.param.is_empty() && e.color.starts_with('#')), "{:?}", view.effects);
        assert_eq!(charts.effects.len(), physical);
        assert_eq!(charts.t_s.len(), charts.data_deg.len());
        assert!(charts.effect(Hypothesis::One(Effect::ViscousDamping)).is_some_and(|v| v.len() == charts.t_s.len()));
        assert!(!charts.swing_t_s.is_empty() && charts.swing_t_s.len() == charts.amp_gap_deg.len());

        let rv = m.reveal("angle_offset", &charts.verdict);
        assert!(rv.guess_right && rv.diagnoser_right, "{rv:?}");
        assert!(rv.truth_text.starts_with("angle_offset: δ = "), "{}", rv.truth_text);
        assert!(rv.summary.contains("was right") && rv.summary.contains(": right."), "{}", rv.summary);
        let rv = m.reveal("none", &charts.verdict);
        assert!(!rv.guess_right && rv.summary.contains("was wrong"), "{}", rv.summary);
    }
}
