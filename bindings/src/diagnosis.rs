//! The page's diagnosis panel and its "mystery measurement" mode, around the core's
//! `pendulum::diagnose`.
//!
//! The diagnosis runs in the Web Workers ([`begin`], [`finish`], called through `diagnosis_begin` …); the main
//! thread gets three things back: the core's [`Diagnosis`] as a plain object (exported as JSON
//! by the page), a [`DiagnosisView`]: the core's [`Report`], every sentence the panel shows,
//! and the [`DiagCharts`] series the charts are drawn from (the core's `curves` are not part of
//! its JSON). All text here is plain text: the page sets it with `textContent`.

use serde::{Deserialize, Serialize};

use pendulum::data::Measurement;
use pendulum::diagnose::loss::LossBudget;
use pendulum::diagnose::report::{AdviceReport, LimitsReport, fixed, param_text, value_pm};
use pendulum::diagnose::{Confidence, DiagnoseOptions, Diagnoser, Diagnosis, FollowUp, Hypothesis, Report, Verdict, blind};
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

/// One row of the loss budget (loss per half-swing at the reference amplitude).
#[derive(Clone, Debug, Serialize)]
pub struct LossRow {
    /// The term's core name (`coulomb_friction`).
    pub key: &'static str,
    /// In words (`coulomb friction`).
    pub term: &'static str,
    /// The term with the largest share.
    pub dominant: bool,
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

/// The loss budget as a table (the report's sentence is `Report::loss`).
#[derive(Clone, Debug, Serialize)]
pub struct LossView {
    /// "Loss per half-swing at A = 12.3° (fit: baseline); dominant: coulomb friction".
    pub caption: String,
    pub rows: Vec<LossRow>,
}

fn loss_view(l: &LossBudget) -> LossView {
    let mut rows = Vec::with_capacity(l.terms.len());
    for t in &l.terms {
        rows.push(LossRow {
            key: t.term.name(),
            term: t.term.words(),
            dominant: t.term == l.dominant,
            model: minus_numbers(&fixed(Some(t.model_deg), 3)),
            regression: if t.regression_deg.is_finite() { minus_numbers(&value_pm(t.regression_deg, Some(t.regression_sigma_deg))) } else { "–".into() },
            share: minus_numbers(&fixed(Some(t.share_pct), 0)),
            si: minus_numbers(&format!("{} = {} {}", t.term.symbol(), value_pm(t.si_value, None), t.si_unit)),
            agrees: if t.agrees { "yes" } else { "no" }.into(),
        });
    }
    LossView { caption: format!("Loss per half-swing at A = {:.1}° (fit: {}); dominant: {}", l.amplitude_deg, l.fit_words(), l.dominant.words()), rows }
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
    /// The probability it stated that it is right (`verdict.probability`).
    pub probability: f64,
    /// The probability it gave `none` (its class'), for the reveal; each effect's is in
    /// [`DiagCharts::probabilities`].
    pub none_probability: f64,
}

impl VerdictNames {
    /// What the reveal needs of diagnosis `d`.
    pub fn of_diagnosis(d: &Diagnosis) -> VerdictNames {
        VerdictNames { probability: d.verdict.probability, none_probability: d.none_probability, ..VerdictNames::of(&d.verdict) }
    }

    pub fn of(v: &Verdict) -> VerdictNames {
        let mut said = v.short();
        if !v.sensor.is_empty() {
            said.push_str(&format!(", with the sensor's {}", v.sensor.iter().map(|s| s.effect.name()).collect::<Vec<_>>().join(", ")));
        }
        VerdictNames {
            effect: v.effect,
            combined_with: v.combined_with,
            named: Effect::ALL.into_iter().filter(|&e| v.names(e)).collect(),
            said,
            probability: v.probability,
            none_probability: f64::NAN,
        }
    }

    /// Whether the verdict names `truth` (`none` only as the verdict itself).
    pub fn names(&self, truth: Hypothesis) -> bool {
        match truth {
            Hypothesis::One(e) => self.named.contains(&e),
            _ => self.effect == truth,
        }
    }
}

/// Everything the diagnosis panel shows: the core's [`Report`], every sentence and table cell
/// of it with the minus sign of a negative number ([`minus_numbers`]), the overlay colour of
/// each row and the loss budget as a table.
#[derive(Clone, Debug, Serialize)]
pub struct DiagnosisView {
    pub report: Report,
    /// `#rrggbb` per row of `report.rows` (empty for a pair, which has no curve of its own).
    pub colors: Vec<String>,
    /// How many of `report.rows` are effects alone (the table); the rest are pairs.
    pub singles: usize,
    pub loss: Option<LossView>,
}

/// The report of `d` for the page: [`minus_numbers`] applied to every sentence and cell.
pub fn page_report(mut r: Report) -> Report {
    let m = |s: &mut String| *s = minus_numbers(s);
    for s in
        [&mut r.release, &mut r.baseline, &mut r.baseline_check, &mut r.gap, &mut r.damping, &mut r.pairs, &mut r.verdict, &mut r.confidence, &mut r.evidence]
    {
        m(s);
    }
    for s in [&mut r.loss, &mut r.rest, &mut r.sensor, &mut r.keep_in_mind, &mut r.separate].into_iter().flatten() {
        m(s);
    }
    r.notes.iter_mut().for_each(m);
    for w in &mut r.rows {
        for s in [&mut w.param, &mut w.rms, &mut w.delta_bic, &mut w.forecast, &mut w.probability, &mut w.why] {
            m(s);
        }
    }
    r.limits = r.limits.map(page_limits);
    r.advice = r.advice.map(page_advice);
    r
}

/// [`page_report`]'s treatment of the detection limits (which arrive after the verdict).
pub fn page_limits(mut l: LimitsReport) -> LimitsReport {
    l.caption = minus_numbers(&l.caption);
    for row in &mut l.rows {
        row.magnitude = minus_numbers(&row.magnitude);
        row.words = minus_numbers(&row.words);
    }
    l
}

/// [`page_report`]'s treatment of a tie's advice.
pub fn page_advice(mut a: AdviceReport) -> AdviceReport {
    a.caption = minus_numbers(&a.caption);
    a.lines.iter_mut().for_each(|s| *s = minus_numbers(s));
    a
}

/// The panel's view of a diagnosis.
pub fn view(d: &Diagnosis) -> DiagnosisView {
    let mut colors = Vec::with_capacity(d.effects.len() + d.pairs.len());
    for e in d.effects.iter().chain(&d.pairs) {
        colors.push(if e.effect.size() == 1 { hex(effect_color(e.effect)) } else { String::new() });
    }
    DiagnosisView { report: page_report(Report::of(d)), colors, singles: d.effects.len(), loss: d.loss.as_ref().map(loss_view) }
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
    /// Each effect's own probability, in `effects`' order (for the mystery reveal).
    #[serde(default)]
    pub probabilities: Vec<f64>,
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
            probabilities: d.effects.iter().map(|e| e.probability).collect(),
            swing_t_s: sw.iter().map(|s| s.t_s).collect(),
            amp_gap_deg: sw.iter().map(|s| s.amp_data_deg - s.amp_model_deg).collect(),
            half_period_gap_pct: sw
                .iter()
                .map(|s| if s.half_period_model_s > 0.0 { (s.half_period_data_s / s.half_period_model_s - 1.0) * 100.0 } else { f64::NAN })
                .collect(),
            verdict: VerdictNames::of_diagnosis(d),
            lumped: d.baseline.mode == pendulum::diagnose::Mode::Lumped,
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

/// Begin diagnosing `m` with the plate of `params` (see [`geometry`]): the baseline, and the
/// rounds left to run ([`Diagnoser`]). `lumped`: the pendulum is not a plate; the form's
/// geometry is then not used (the paper's C values are not tried). `ruled_out`: effects the rig
/// cannot have ([`DiagnoseOptions::ruled_out`]). Forecasts are on; the detection limits and a
/// tie's advice are left to the follow-up ([`finish`]).
pub fn begin(m: &Measurement, params: &Params, lumped: bool, t_start_s: Option<f64>, ruled_out: Vec<Effect>) -> Result<Diagnoser, String> {
    let opts = DiagnoseOptions { lumped, t_start_s, no_forecast: false, no_limits: false, no_geometry: lumped, ruled_out };
    Diagnoser::new(m, &geometry(params), &opts).map_err(|e| e.to_string())
}

/// A diagnosis whose rounds are done: the core's diagnosis (`limits` and `verdict.advice` still
/// empty), the panel's view, the chart series and the follow-up left to run.
#[allow(clippy::type_complexity)]
pub fn finish(d: Diagnoser) -> Result<(Diagnosis, DiagnosisView, DiagCharts, FollowUp), String> {
    let (d, job) = d.finish().map_err(|e| e.to_string())?;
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
    /// How sure the diagnosis was, whether that was honest here, and what it gave the truth.
    pub honesty: String,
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
    pub fn reveal(&self, guess: &str, charts: &DiagCharts) -> Reveal {
        let verdict = &charts.verdict;
        let t = &self.case.truth;
        let truth_text = match t.effect {
            Hypothesis::One(e) => minus_numbers(&format!("{e}: {}", param_text(e, t.value, None))),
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
        let given = match t.effect {
            Hypothesis::None => Some(verdict.none_probability),
            h => charts.effects.iter().position(|(e, _)| *e == h).and_then(|i| charts.probabilities.get(i).copied()),
        };
        let honesty = honesty(verdict.probability, given, t.effect, diagnoser_right);
        Reveal {
            truth: t.effect,
            truth_text,
            guess: guess.to_string(),
            guess_right,
            diagnoser_right,
            summary: minus_numbers(&summary),
            conditions: minus_numbers(&conditions),
            honesty,
        }
    }
}

/// How sure the diagnosis said it was against whether it was right (`right`) about `truth`: right
/// at a probability more than even, right though unsure, wrong at a high confidence
/// ([`Confidence::High`]: overconfident), wrong though not certain, wrong and unsure (honest).
/// One case cannot show calibration, so the words say what a stated probability means over many.
fn honesty(p: f64, given: Option<f64>, truth: Hypothesis, right: bool) -> String {
    if !p.is_finite() {
        return String::new();
    }
    // One decimal only near 0 and 1 (99.9 %, 0.1 %), where whole percents would read as certain.
    let pct = |x: f64| if !(0.001..0.999).contains(&x) { format!("{:.1} %", x * 100.0) } else { format!("{:.0} %", x * 100.0) };
    let more_than_even = p >= 0.5;
    let judged = match (right, Confidence::of(p)) {
        (true, _) if more_than_even => "right, as it said it probably was".to_string(),
        (true, _) => "right, though it said it was unsure (under-confident here)".to_string(),
        (false, Confidence::High) => format!("wrong despite stating {}: overconfident here", pct(p)),
        (false, _) if more_than_even => "wrong, and it had said it was not certain".to_string(),
        (false, _) => "wrong, and it had said it was unsure (honest)".to_string(),
    };
    let gave = match given {
        Some(q) if q.is_finite() => format!(" It gave the truth, {truth}, a probability of {}.", pct(q)),
        _ => String::new(),
    };
    format!(
        "How sure it was: {} that its verdict was right, and it was {judged}.{gave} One case cannot prove a probability honest: over many, verdicts stated at {} should be right about that often (the calibration table in docs/diagnosis.md).",
        pct(p),
        pct(p)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use pendulum::data::{ImportOptions, import_csv};

    #[test]
    fn the_page_gets_minus_signs_and_colours() {
        assert_eq!(minus_numbers(&value_pm(-0.57, Some(0.02))), "−0.570 ± 0.020");
        assert_eq!(minus_numbers(&value_pm(-3.0e-4, None)), "−3.000·10⁻⁴");
        assert_eq!(hex(effect_color(Hypothesis::One(Effect::AddedInertia))), "#9467bd");
        assert_eq!(minus_numbers("off by -0.12° at a half-swing (-3 s), x-2"), "off by −0.12° at a half-swing (−3 s), x-2");
        assert_eq!(minus_numbers(&fixed(Some(-1.26), 1)), "−1.3");
        let mut seen = EFFECT_COLORS.to_vec();
        seen.push(BASELINE_COLOR);
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), Effect::ALL.len() + 1, "every overlay has its own colour");
    }

    /// The reveal's words follow its two numbers: the stated probability and the outcome.
    #[test]
    fn the_reveal_judges_the_stated_probability_by_one_rule() {
        let hinge = Hypothesis::One(Effect::HingeStiffness);
        let h = |p: f64, right: bool| honesty(p, Some(0.0004), hinge, right);
        assert!(h(0.95, false).contains("wrong despite stating 95 %: overconfident here"));
        assert!(h(0.89, false).contains("wrong, and it had said it was not certain"));
        assert!(h(0.4, false).contains("wrong, and it had said it was unsure (honest)"));
        assert!(h(0.5, true).contains("right, as it said it probably was"));
        assert!(h(0.49, true).contains("under-confident here"));
        assert!(h(0.9995, true).starts_with("How sure it was: 100.0 % that"));
        assert!(h(0.7, true).contains("It gave the truth, hinge_stiffness, a probability of 0.0 %."));
        assert!(!honesty(0.7, None, hinge, true).contains("It gave the truth"), "nothing given, nothing said");
        assert_eq!(h(f64::NAN, true), "");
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
        let mut diagnoser = begin(&meas, &m.case.geometry, false, None, vec![]).unwrap();
        diagnoser.run_rounds().unwrap();
        let (d, view, charts, _job) = finish(diagnoser).unwrap();
        assert!(d.limits.is_empty(), "the limits are left to compute");
        // An offset is the sensor's, not physics: fitted in every hypothesis and named there.
        assert_eq!(d.verdict.effect, Hypothesis::None, "{}", d.verdict.summary);
        let sensor = view.report.sensor.clone().unwrap_or_default();
        assert_eq!(d.verdict.sensor.iter().map(|s| s.effect).collect::<Vec<_>>(), vec![Effect::AngleOffset], "{sensor}");
        assert!(sensor.contains("sensor zero off by"), "{sensor}");
        let physical = Effect::candidates(false, pendulum::model::Observable::Angle).iter().filter(|e| e.info().sensor.is_none()).count();
        assert_eq!(view.singles, physical, "every physical effect of plate mode");
        let rows = &view.report.rows[..view.singles];
        assert!(rows.iter().zip(&view.colors).all(|(e, c)| !e.param.is_empty() && c.starts_with('#')), "{rows:?}");
        assert!(view.colors[view.singles..].iter().all(|c| c.is_empty()), "pairs have no curve of their own");
        // The page's text has minus signs, never a hyphen before a digit.
        let all = format!("{:?}", view.report);
        assert!(!all.contains(" -0") && !all.contains("(-"), "{all}");
        assert_eq!(charts.effects.len(), physical);
        assert_eq!(charts.t_s.len(), charts.data_deg.len());
        assert!(charts.effect(Hypothesis::One(Effect::ViscousDamping)).is_some_and(|v| v.len() == charts.t_s.len()));
        assert!(!charts.swing_t_s.is_empty() && charts.swing_t_s.len() == charts.amp_gap_deg.len());

        let rv = m.reveal("angle_offset", &charts);
        assert!(rv.guess_right && rv.diagnoser_right, "{rv:?}");
        assert!(rv.truth_text.starts_with("angle_offset: δ = "), "{}", rv.truth_text);
        assert!(rv.summary.contains("was right") && rv.summary.contains(": right."), "{}", rv.summary);
        let rv = m.reveal("none", &charts);
        assert!(!rv.guess_right && rv.summary.contains("was wrong"), "{}", rv.summary);
    }
}
