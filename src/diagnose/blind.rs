//! Synthetic experiments whose effect is withheld from the diagnoser, and the blind test.
//!
//! Each case draws a random plate (length, width, thickness of a PMMA sheet), C, release angle,
//! frame rate (25–240 Hz), noise, optional quantisation (an encoder's 0.1° steps), a recording
//! that starts up to half a second after the release, and one hidden effect (or none) at a random
//! but realistic magnitude. The record is written as CSV; the diagnoser gets only that CSV
//! (through the importer) and the geometry (L, B, m, ρ). Effects cycle with the case index, so
//! any [`cycle`] (10) consecutive cases cover `none` and every effect an angle record can show. Magnitudes
//! come from each effect's descriptor ([`crate::model::EffectInfo::draw`]); the record runs ten
//! small-angle periods from its first sample, which `zero_drift`'s magnitude (a total drift of
//! 1–5° over the record) is expressed against.
//!
//! Seeded with ChaCha8: the same seed gives the same cases on every platform.

use std::collections::BTreeMap;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::{DiagnoseOptions, Hypothesis, diagnose};
use crate::data::{ImportOptions, import_csv};
use crate::model::{Effect, Initial, Observable, Params, Scale};
use crate::sim::{SimOptions, simulate};
use crate::trig;

/// The hidden truth of a case.
#[derive(Clone, Debug, Serialize)]
pub struct Truth {
    /// The hidden effect, or `none` (serialised as its name).
    pub effect: Hypothesis,
    /// Its value in SI (the unit of its descriptor's `si_suffix`); NaN for `none`.
    pub value: f64,
}

/// One synthetic experiment.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    /// Case number.
    pub index: usize,
    /// The full true model (with the hidden effect).
    #[serde(skip)]
    pub truth_params: Params,
    /// What the diagnoser is told: geometry and fluid only.
    #[serde(skip)]
    pub geometry: Params,
    /// Diagnosed in lumped mode, without the geometry (the gyroscope series: a phone is no plate).
    pub lumped: bool,
    /// The hidden effect.
    pub truth: Truth,
    /// True C.
    pub interaction_c: f64,
    /// Release angle, degrees.
    pub phi0_deg: f64,
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Noise (standard deviation), degrees.
    pub noise_deg: f64,
    /// Quantisation step, degrees (0: none).
    pub quant_deg: f64,
    /// Time from release to the first sample, s.
    pub skip_s: f64,
    /// The record as CSV (`t_s,phi_deg`).
    #[serde(skip)]
    pub csv: String,
}

/// The effects an angle record can show: those the classic and realistic series hide.
pub fn angle_effects() -> Vec<Effect> {
    Style::Classic.effects()
}

/// How many consecutive cases of an angle series cover `none` and every effect once.
pub fn cycle() -> usize {
    Style::Classic.cycle()
}

/// The effect of case `index` of an angle series: `None` (no hidden effect) and every effect of
/// [`angle_effects`] in turn.
pub fn effect_for(index: usize) -> Option<Effect> {
    Style::Classic.effect_for(index)
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    // Box–Muller (two uniforms in (0, 1]).
    let u1: f64 = 1.0 - rng.r#gen::<f64>();
    let u2: f64 = rng.r#gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * trig::cos(std::f64::consts::TAU * u2)
}

/// Add seeded Gaussian noise of standard deviation `sigma` to `values`.
pub fn add_noise(values: &mut [f64], sigma: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for v in values.iter_mut() {
        *v += sigma * normal(&mut rng);
    }
}

/// A random PMMA plate in air (length, width, thickness) and its C: (what the diagnoser is told,
/// the true parameters, C).
fn draw_plate(rng: &mut ChaCha8Rng) -> (Params, Params, f64) {
    let length = rng.gen_range(0.25..0.55);
    let width = rng.gen_range(0.06..0.14);
    let thickness = rng.gen_range(0.001..0.003);
    let mass = 1190.0 * length * width * thickness;
    let c = rng.gen_range(0.2..0.8);
    let geometry = Params { length_m: length, width_m: width, mass_kg: mass, density_kg_m3: 1.2, ..Params::default() };
    let p = Params { interaction_c: c, ..geometry.clone() };
    (geometry, p, c)
}

/// Generate case `index` of the series `seed`.
pub fn generate(seed: u64, index: usize) -> Case {
    generate_at(seed, index, None)
}

/// [`generate`]'s case `index` made again under the experiment `x` (a larger release, a longer
/// record, a higher frame rate, a longer plate from the same sheet): the same plate, C, hidden
/// effect and magnitude and noise level; the advice check uses it.
pub fn generate_under(seed: u64, index: usize, x: super::advice::Experiment) -> Case {
    generate_at(seed, index, Some(x))
}

fn generate_at(seed: u64, index: usize, under: Option<super::advice::Experiment>) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let (mut geometry, mut p, c) = draw_plate(&mut rng);
    let effect = effect_for(index);
    let sign = if rng.r#gen::<bool>() { 1.0 } else { -1.0 };
    // Ten small-angle periods from the first sample (no effect in the table changes the period
    // of the one whose magnitude depends on the duration, zero_drift).
    let record_s = 10.0 * p.small_angle_period_s();
    let value = match effect {
        Some(e) => {
            let draw = e.info().draw;
            let v = (draw.value)(rng.gen_range(draw.range.0..draw.range.1), sign, &Scale::of(&p), record_s);
            *p.effects.field_mut(e) = v;
            v
        }
        None => f64::NAN,
    };
    let mut phi0_deg = rng.gen_range(20.0..40.0) * sign;
    let mut rate_hz = rng.gen_range(25.0f64..240.0).round();
    let noise_deg = rng.gen_range(0.05..0.3);
    let quant_deg = if rng.gen_range(0.0..1.0) < 0.3 { 0.1 } else { 0.0 };
    let skip_s = rng.gen_range(0.0..0.5);
    let period = p.small_angle_period_s();
    let mut periods = 10.0;
    under_experiment(under, &mut phi0_deg, &mut periods, &mut rate_hz, [&mut p, &mut geometry]);
    let t_end = skip_s + periods * period;
    let t_origin = if rng.r#gen::<bool>() { 0.0 } else { rng.gen_range(1.0..40.0) };
    let dt = 1.0 / rate_hz;
    let tr = simulate(
        &p,
        &Initial { phi_rad: phi0_deg.to_radians(), omega_rad_s: 0.0 },
        &SimOptions { t_end_s: t_end, dt_out_s: dt / 4.0, rtol: 1e-11, ..SimOptions::default() },
    );
    let mut csv = String::from("t_s,phi_deg\n");
    if let Ok(tr) = tr {
        // Frames at the camera rate, from skip_s on (every 4th sample of the fine run).
        for i in (0..tr.len()).step_by(4) {
            let t = tr.t_s[i];
            if t < skip_s {
                continue;
            }
            let mut phi = tr.phi_rad[i].to_degrees() + noise_deg * normal(&mut rng);
            if quant_deg > 0.0 {
                phi = (phi / quant_deg).round() * quant_deg;
            }
            csv.push_str(&format!("{:.6},{:.5}\n", t + t_origin - skip_s, phi));
        }
    }
    Case {
        index,
        truth_params: p,
        geometry,
        lumped: false,
        truth: Truth { effect: effect.map_or(Hypothesis::None, Hypothesis::One), value },
        interaction_c: c,
        phi0_deg,
        rate_hz,
        noise_deg,
        quant_deg,
        skip_s,
        csv,
    }
}

/// A case's conditions changed by the experiment `x`, after every draw of the case (so the rest
/// of it stays): the release (its sign kept), the record's length (`span`, in periods or
/// seconds), the frame rate, and the plate (true and told) cut 1.5 × as long from the same sheet.
fn under_experiment(x: Option<super::advice::Experiment>, phi0_deg: &mut f64, span: &mut f64, rate_hz: &mut f64, plates: [&mut Params; 2]) {
    use super::advice::Experiment;
    match x {
        Some(Experiment::LargerRelease { release_deg }) => *phi0_deg = release_deg.abs() * phi0_deg.signum(),
        Some(Experiment::LongerRecord { factor }) => *span *= factor,
        Some(Experiment::HigherFrameRate { factor }) => *rate_hz *= factor,
        Some(Experiment::SecondLength { factor }) => {
            for q in plates {
                q.length_m *= factor;
                q.mass_kg *= factor;
            }
        }
        None => {}
    }
}

/// Which series of synthetic experiments.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Style {
    /// Shaped like the paper's experiment: 10 cycles, releases of 20–40°, 25–240 Hz.
    #[default]
    Classic,
    /// Shaped like the real records people bring (see [`generate_realistic`]).
    Realistic,
    /// A phone's gyroscope swinging with the pendulum: angular velocity only (see
    /// [`generate_gyroscope`]).
    Gyroscope,
    /// The realistic series with effects from clearly visible down to below the detection limit
    /// (see [`generate_calibration`]).
    Calibration,
}

impl Style {
    /// What the series' records measure.
    pub fn observable(self) -> Observable {
        match self {
            Style::Classic | Style::Realistic | Style::Calibration => Observable::Angle,
            Style::Gyroscope => Observable::AngularVelocity,
        }
    }

    /// Whether its cases are diagnosed in lumped mode (the gyroscope series: the phone swinging
    /// as the bob is no plate of known geometry).
    pub fn lumped(self) -> bool {
        self == Style::Gyroscope
    }

    /// The effects its cases hide, in [`Effect::ALL`] order: those a diagnosis of a record of its
    /// kind, in its mode, can name.
    pub fn effects(self) -> Vec<Effect> {
        Effect::candidates(self.lumped(), self.observable())
    }

    /// How many consecutive cases cover `none` and each of its effects once.
    pub fn cycle(self) -> usize {
        self.effects().len() + 1
    }

    /// The effect of case `index`: `None`, then each of [`Style::effects`] in turn.
    pub fn effect_for(self, index: usize) -> Option<Effect> {
        let k = index % self.cycle();
        if k == 0 { None } else { Some(self.effects()[k - 1]) }
    }
}

/// Case `index` of series `seed` in `style`.
pub fn generate_styled(seed: u64, index: usize, style: Style) -> Case {
    match style {
        Style::Classic => generate(seed, index),
        Style::Realistic => generate_realistic(seed, index),
        Style::Gyroscope => generate_gyroscope(seed, index),
        Style::Calibration => generate_calibration(seed, index),
    }
}

/// A phone swinging as the bob, its gyroscope recorded by phyphox: angular velocity only, in
/// phyphox's export (`"Time (s)","Gyroscope x (rad/s)","Gyroscope y (rad/s)","Gyroscope z
/// (rad/s)","Absolute (rad/s)"`, z the swing axis, x and y noise, so the importer must pick the
/// axis). 8–40 cycles, releases of 20–80°, 100 or 200 Hz with the gyroscope's 0.3–1.5°/s of
/// noise, quadratic drag always (C), and one hidden effect of [`Style::Gyroscope`]'s, the
/// gyroscope's bias among them. Diagnosed in lumped mode (a phone is no plate of known geometry).
pub fn generate_gyroscope(seed: u64, index: usize) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6779_726f_u64 ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let (geometry, mut p, c) = draw_plate(&mut rng);
    let effect = Style::Gyroscope.effect_for(index);
    let sign = if rng.r#gen::<bool>() { 1.0 } else { -1.0 };
    let cycles = rng.gen_range(8.0..40.0);
    let record_s = cycles * p.small_angle_period_s();
    let phi0_deg: f64 = rng.gen_range(20.0..80.0) * sign;
    let value = draw_realistic(&mut rng, effect, &mut p, sign, phi0_deg, record_s, 1.0);
    let rate_hz = [100.0, 200.0][rng.gen_range(0..2usize)];
    let noise = rng.gen_range(0.3f64..1.5).to_radians();
    let t_origin = rng.gen_range(0.0..2.0);
    let times: Vec<f64> = (0..(record_s * rate_hz) as usize).map(|i| i as f64 / rate_hz).collect();
    let release = Initial { phi_rad: phi0_deg.to_radians(), omega_rad_s: 0.0 };
    let model = crate::model::Model::new(p.clone());
    let omega = model.ok().and_then(|m| crate::sim::sample_at(&m, &release, 0.0, &times, 1e-11, 5_000_000).ok()).map(|r| r.omega_rad_s).unwrap_or_default();
    let mut csv = String::from("\"Time (s)\",\"Gyroscope x (rad/s)\",\"Gyroscope y (rad/s)\",\"Gyroscope z (rad/s)\",\"Absolute (rad/s)\"\n");
    for (t, w) in times.iter().zip(&omega) {
        let (x, y, z) = (noise * normal(&mut rng), noise * normal(&mut rng), w + noise * normal(&mut rng));
        csv.push_str(&format!("{:.9E},{x:.9E},{y:.9E},{z:.9E},{:.9E}\n", t + t_origin, (x * x + y * y + z * z).sqrt()));
    }
    Case {
        index,
        truth_params: p,
        geometry,
        lumped: true,
        truth: Truth { effect: effect.map_or(Hypothesis::None, Hypothesis::One), value },
        interaction_c: c,
        phi0_deg,
        rate_hz,
        noise_deg: noise.to_degrees(),
        quant_deg: 0.0,
        skip_s: 0.0,
        csv,
    }
}

/// The hidden effect's magnitude at real-rig values (its descriptor's realistic draw, or the
/// classic one), set in `p`; friction capped so that at least six half-swings remain from a release
/// of `phi0_deg`, then moved toward neutral by `strength` (1: as drawn). Returns the SI value (NaN
/// for no effect).
fn draw_realistic(rng: &mut ChaCha8Rng, effect: Option<Effect>, p: &mut Params, sign: f64, phi0_deg: f64, record_s: f64, strength: f64) -> f64 {
    let Some(e) = effect else { return f64::NAN };
    let draw = e.info().draw_realistic.unwrap_or(e.info().draw);
    let mut u = rng.gen_range(draw.range.0..draw.range.1);
    if e == Effect::CoulombFriction {
        u = u.min(phi0_deg.abs() / 8.0);
    }
    let neutral = e.info().neutral;
    let v = neutral + strength * ((draw.value)(u, sign, &Scale::of(p), record_s) - neutral);
    *p.effects.field_mut(e) = v;
    v
}

/// A case shaped like the real records people bring: 8–80 cycles (log-uniform), releases of
/// 20–90°, either a phone video (12–60 Hz, 0.2–0.8° of noise, frame times jittering by up to
/// 3 ms and 0–3 % of the frames dropped) or an encoder rig (1 kHz, 0.09° steps), quadratic drag
/// always (C) with dry friction at the magnitudes of real rigs (0.3–3° per half-swing, capped so
/// that at least six half-swings remain) when friction is the hidden effect, and in a third of
/// the cases a hand that holds the pendulum at rest, lifts it and holds it before letting go.
/// The hidden effects cycle as in [`generate`].
pub fn generate_realistic(seed: u64, index: usize) -> Case {
    generate_realistic_at(seed, index, 1.0, None, None)
}

/// [`generate_realistic`]'s case `index` made again under the experiment `x` (a larger release,
/// a longer record, a higher frame rate, a longer plate from the same sheet): the same plate, C,
/// hidden effect and magnitude, sampling style and noise level; the advice check uses it.
pub fn generate_realistic_under(seed: u64, index: usize, x: super::advice::Experiment) -> Case {
    generate_realistic_at(seed, index, 1.0, None, Some(x))
}

/// [`generate_realistic`]'s case `index` with `effect` set to `value` (SI) in the true model:
/// every other draw — plate, release, sampling, noise — as in the original case. For a case
/// without a hidden effect (index a multiple of [`cycle`]) this is the same record with one
/// effect injected; the detection-limit proof uses it.
pub fn generate_realistic_with(seed: u64, index: usize, effect: Effect, value: f64) -> Case {
    generate_realistic_at(seed, index, 1.0, Some((effect, value)), None)
}

/// The calibration series: [`generate_realistic`]'s case with its hidden effect at a strength
/// log-uniform in [0.03, 1] of the drawn magnitude (its own seeded draw), so that effects run from
/// clearly visible down to below the detection limit.
pub fn generate_calibration(seed: u64, index: usize) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xCA11_B4A7_u64 ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let strength = 10f64.powf(-1.5 * rng.r#gen::<f64>());
    generate_realistic_at(seed, index, strength, None, None)
}

fn generate_realistic_at(seed: u64, index: usize, strength: f64, inject: Option<(Effect, f64)>, under: Option<super::advice::Experiment>) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xA5A5_5A5A_u64 ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let (mut geometry, mut p, c) = draw_plate(&mut rng);
    let effect = effect_for(index);
    let sign = if rng.r#gen::<bool>() { 1.0 } else { -1.0 };
    let cycles = (8f64.ln() + rng.gen_range(0.0..1.0) * (80f64 / 8.0).ln()).exp();
    let period = p.small_angle_period_s();
    let mut record_s = cycles * period;
    let mut phi0_deg: f64 = rng.gen_range(20.0..90.0) * sign;
    let mut value = draw_realistic(&mut rng, effect, &mut p, sign, phi0_deg, record_s, strength);
    let mut effect = effect;
    if let Some((e, v)) = inject {
        // After the draws, so that the rest of the case is unchanged.
        *p.effects.field_mut(e) = v;
        (effect, value) = (Some(e), v);
    }
    let video = rng.gen_range(0.0..1.0) < 0.7;
    let (mut rate_hz, noise_deg, quant_deg, jitter_s, drop) = if video {
        let rate = [12.0, 15.0, 24.0, 25.0, 30.0, 50.0, 60.0][rng.gen_range(0..7usize)];
        let jitter = if rng.r#gen::<bool>() { rng.gen_range(0.0..0.003) } else { 0.0 };
        let drop = if rng.gen_range(0.0..1.0) < 0.4 { rng.gen_range(0.0..0.03) } else { 0.0 };
        (rate, rng.gen_range(0.2..0.8), 0.0, jitter, drop)
    } else {
        (1000.0, rng.gen_range(0.0..0.02), 0.09, 0.0, 0.0)
    };
    under_experiment(under, &mut phi0_deg, &mut record_s, &mut rate_hz, [&mut p, &mut geometry]);
    let lead = if rng.gen_range(0.0..1.0) < 1.0 / 3.0 { Some((rng.gen_range(0.3..1.5), rng.gen_range(0.8..2.0), rng.gen_range(0.1..0.8))) } else { None };
    let skip_s = if lead.is_some() { 0.0 } else { rng.gen_range(0.0..0.5) };
    let t_origin = if rng.r#gen::<bool>() { 0.0 } else { rng.gen_range(1.0..40.0) };
    let release = Initial { phi_rad: phi0_deg.to_radians(), omega_rad_s: 0.0 };
    let lead_s = lead.map_or(0.0, |(a, b, c)| a + b + c);
    // Frame times from the release: nominal (what the file says) and actual (when the frame was
    // taken), dropped frames removed.
    let count = ((record_s - skip_s) * rate_hz).floor() as usize;
    let (actual, nominal) = super::realism::jittered_times(&mut rng, skip_s, count, rate_hz, jitter_s);
    let mut keep = vec![true; count];
    super::realism::drop_frames(&mut rng, &mut keep, drop);
    let mut times: Vec<(f64, f64)> = actual.iter().zip(&nominal).zip(&keep).filter(|(_, k)| **k).map(|((a, n), _)| (a.max(0.0), *n)).collect();
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    let sample_times: Vec<f64> = times.iter().map(|x| x.0).collect();
    let model = crate::model::Model::new(p.clone());
    let phi = model.ok().and_then(|m| crate::sim::sample_at(&m, &release, 0.0, &sample_times, 1e-11, 5_000_000).ok()).map(|r| r.phi_rad).unwrap_or_default();
    let mut csv = String::from("t_s,phi_deg\n");
    let mut push = |t: f64, phi_deg: f64, rng: &mut ChaCha8Rng| {
        csv.push_str(&format!("{:.6},{:.5}\n", t + t_origin, super::realism::reading_deg(rng, phi_deg, noise_deg, quant_deg)));
    };
    if let Some((rest, lift, hold)) = lead {
        for (t, x) in super::realism::lead_in(release.phi_rad, rest, lift, hold, rate_hz) {
            push(t, x.to_degrees(), &mut rng);
        }
    }
    for ((_, nominal), x) in times.iter().zip(&phi) {
        push(nominal + lead_s - skip_s, x.to_degrees(), &mut rng);
    }
    Case {
        index,
        truth_params: p,
        geometry,
        lumped: false,
        truth: Truth { effect: effect.map_or(Hypothesis::None, Hypothesis::One), value },
        interaction_c: c,
        phi0_deg,
        rate_hz,
        noise_deg,
        quant_deg,
        skip_s,
        csv,
    }
}

/// What the diagnoser said about one case.
#[derive(Clone, Debug, Serialize)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// The verdict's effect (`none` on an error: see `error`).
    pub verdict: Hypothesis,
    /// Its twins (the other members of its class).
    pub ambiguous_with: Vec<Effect>,
    /// A pair partner, if any.
    pub combined_with: Option<Effect>,
    /// The sensor terms the diagnosis kept.
    pub sensor: Vec<Effect>,
    /// True when the truth is the verdict, in its class or pair, or a sensor term it kept.
    pub correct: bool,
    /// True when the truth was among the hypotheses fitted (a physical effect with a fit of its
    /// own, a sensor term of the record's kind; `none` always): every effect and pair is
    /// fitted, so a false here is a fit that failed.
    pub truth_fitted: bool,
    /// Relative error of the truth effect's fitted parameter (its own fit), percent.
    pub param_error_pct: Option<f64>,
    /// Wall time of the diagnosis, ms.
    pub millis: f64,
    /// Error message, if the diagnosis failed.
    pub error: Option<String>,
    /// The verdict's stated probability of being right (`verdict.probability`; NaN without a
    /// baseline or on an error).
    pub probability: f64,
    /// The verdict class' posterior before the recalibration (`verdict.posterior`; NaN as above).
    pub posterior: f64,
}

/// The blind test over many cases.
#[derive(Clone, Debug, Serialize)]
pub struct BlindReport {
    /// Series seed.
    pub seed: u64,
    /// Every case.
    pub results: Vec<CaseResult>,
    /// Fraction of cases with a correct verdict.
    pub accuracy: f64,
    /// Fraction of `none` cases diagnosed `none`.
    pub none_accuracy: f64,
    /// Fraction of effect cases whose parameter came back within 30 % (identifiable ones:
    /// all but a tied added_inertia/time_scale pair, where each is fitted alone and so is
    /// identifiable too).
    pub param_within_30pct: f64,
    /// Counts of (truth, verdict).
    pub confusion: BTreeMap<String, BTreeMap<String, usize>>,
    /// Fraction of cases whose verdict names a wrong effect with no tie or pair that contains
    /// the truth (the worst outcome: confidently wrong; `none` for a real effect counts too).
    pub wrong_untied: f64,
    /// Median wall time per case, ms.
    pub median_ms: f64,
    /// Total wall time, ms.
    pub total_ms: f64,
}

/// Diagnose one case and score it. `now_ms` is a clock (ms); pass `|| 0.0` where none exists.
/// The diagnosis of a case's record as the blind tests run it: imported from its CSV, no
/// forecasts and, unless `limits`, no detection limits.
pub(super) fn diagnosed(case: &Case, limits: bool) -> Result<super::Diagnosis, String> {
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).map_err(|e| e.to_string())?;
    diagnose(&m, &case.geometry, &DiagnoseOptions { no_forecast: true, no_limits: !limits, lumped: case.lumped, ..DiagnoseOptions::default() }).map_err(|e| e.0)
}

pub fn score(case: Case, now_ms: &dyn Fn() -> f64) -> CaseResult {
    let t0 = now_ms();
    let outcome = diagnosed(&case, false);
    let millis = now_ms() - t0;
    match outcome {
        Err(e) => CaseResult::failed(case, millis, e),
        Ok(d) => {
            let v = &d.verdict;
            let truth = case.truth.effect;
            let correct = match truth {
                Hypothesis::One(e) => v.names(e),
                _ => v.effect == Hypothesis::None,
            };
            let truth_effect = match truth {
                Hypothesis::One(e) => Some(e),
                _ => None,
            };
            let param_error_pct = truth_effect.and_then(|effect| {
                let key = effect.param_name();
                let neutral = effect.info().neutral;
                // A sensor term is in every fit, and the plate does not scale it: the verdict's value.
                if effect.info().sensor.is_some() {
                    let s = v.sensor.iter().find(|s| s.effect == effect)?;
                    return Some(((s.value - case.truth.value) / (case.truth.value - neutral)).abs() * 100.0);
                }
                let report = d.effects.iter().find(|e| e.effect == truth)?;
                let p = report.params.iter().find(|p| p.name == key)?;
                let (fitted, true_v) = if case.lumped {
                    // A lumped fit's SI values belong to its virtual plate: compare the measure
                    // the typical range uses (β/J, % of gravity's stiffness, ° per half-swing, …),
                    // each against its own plate.
                    let get = |n: &str| report.params.iter().find(|q| q.name == n).map(|q| q.value);
                    let (w, k) = (get("omega_n_rad_s")?, get("drag_factor_per_rad")?);
                    let virtual_plate = crate::fit::Setup::lumped(w, k, Initial::default(), 0.0).scale();
                    let measure = effect.info().typical.measure;
                    (
                        measure(p.value, &virtual_plate) - measure(neutral, &virtual_plate),
                        measure(case.truth.value, &Scale::of(&case.truth_params)) - measure(neutral, &Scale::of(&case.truth_params)),
                    )
                } else {
                    (p.value - neutral, case.truth.value - neutral)
                };
                Some(((fitted - true_v) / true_v).abs() * 100.0)
            });
            CaseResult::scored(case, &d, correct, param_error_pct, millis)
        }
    }
}

impl CaseResult {
    /// A case whose diagnosis failed with `error`.
    pub fn failed(case: Case, millis: f64, error: String) -> CaseResult {
        CaseResult {
            case,
            verdict: Hypothesis::None,
            ambiguous_with: vec![],
            combined_with: None,
            sensor: vec![],
            correct: false,
            truth_fitted: false,
            param_error_pct: None,
            millis,
            error: Some(error),
            probability: f64::NAN,
            posterior: f64::NAN,
        }
    }

    /// A case diagnosed as `d`, scored `correct`.
    pub fn scored(case: Case, d: &super::Diagnosis, correct: bool, param_error_pct: Option<f64>, millis: f64) -> CaseResult {
        let v = &d.verdict;
        let truth_fitted = match case.truth.effect {
            Hypothesis::One(e) if e.info().sensor.is_some() => e.info().sensor == Some(d.observable),
            h @ (Hypothesis::One(_) | Hypothesis::Pair(..)) => d.effects.iter().chain(&d.pairs).any(|r| r.effect == h),
            Hypothesis::None => true,
        };
        CaseResult {
            truth_fitted,
            verdict: v.effect,
            probability: v.probability,
            posterior: v.posterior,
            ambiguous_with: v.ambiguous_with.clone(),
            combined_with: v.combined_with,
            sensor: v.sensor.iter().map(|s| s.effect).collect(),
            correct,
            param_error_pct,
            millis,
            error: None,
            case,
        }
    }
}

/// Run `count` cases of series `seed`.
pub fn run(seed: u64, count: usize, now_ms: &dyn Fn() -> f64, progress: impl FnMut(usize, usize)) -> BlindReport {
    run_styled(seed, count, Style::Classic, now_ms, progress)
}

/// Run `count` cases of series `seed` in `style`.
pub fn run_styled(seed: u64, count: usize, style: Style, now_ms: &dyn Fn() -> f64, mut progress: impl FnMut(usize, usize)) -> BlindReport {
    let t0 = now_ms();
    let mut results = vec![];
    for i in 0..count {
        results.push(score(generate_styled(seed, i, style), now_ms));
        progress(i + 1, count);
    }
    BlindReport::of(seed, results, now_ms() - t0)
}

impl BlindReport {
    /// The cases diagnosed whose truth was not among the hypotheses fitted (case index, truth):
    /// empty when every effect and pair was fitted, as issue 14 §3 asks.
    pub fn truth_unfitted(&self) -> Vec<(usize, Hypothesis)> {
        self.results.iter().filter(|r| r.error.is_none() && !r.truth_fitted).map(|r| (r.case.index, r.case.truth.effect)).collect()
    }

    /// The summary of scored cases: accuracy, confusion matrix, timing.
    pub fn of(seed: u64, results: Vec<CaseResult>, total_ms: f64) -> BlindReport {
        let n = results.len().max(1) as f64;
        let accuracy = results.iter().filter(|r| r.correct).count() as f64 / n;
        let nones: Vec<&CaseResult> = results.iter().filter(|r| r.case.truth.effect == Hypothesis::None).collect();
        let none_accuracy = if nones.is_empty() {
            f64::NAN
        } else {
            nones.iter().filter(|r| r.error.is_none() && r.verdict == Hypothesis::None).count() as f64 / nones.len() as f64
        };
        let with_param: Vec<f64> = results.iter().filter_map(|r| r.param_error_pct).collect();
        let param_within_30pct =
            if with_param.is_empty() { f64::NAN } else { with_param.iter().filter(|e| **e <= 30.0).count() as f64 / with_param.len() as f64 };
        let mut confusion: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
        for r in &results {
            let said = if r.error.is_some() { "error".to_string() } else { r.verdict.to_string() };
            *confusion.entry(r.case.truth.effect.to_string()).or_default().entry(said).or_default() += 1;
        }
        let mut ms: Vec<f64> = results.iter().map(|r| r.millis).collect();
        ms.sort_by(f64::total_cmp);
        let median_ms = if ms.is_empty() { f64::NAN } else { ms[ms.len() / 2] };
        let wrong_untied = results.iter().filter(|r| !r.correct && r.ambiguous_with.is_empty()).count() as f64 / n;
        BlindReport { seed, results, accuracy, none_accuracy, param_within_30pct, confusion, wrong_untied, median_ms, total_ms }
    }
}

/// One bin of a reliability table: verdicts whose stated probability lies in [lo, hi).
#[derive(Clone, Debug, Serialize)]
pub struct CalibrationBin {
    /// Bin edges (stated probability).
    pub lo: f64,
    pub hi: f64,
    /// Verdicts in the bin.
    pub count: usize,
    /// Their mean stated probability.
    pub stated: f64,
    /// How often they were right.
    pub observed: f64,
}

impl BlindReport {
    /// The reliability table of the verdicts' stated probabilities in `bins` equal bins over
    /// [0, 1] (the last closed), cases without a probability left out.
    pub fn calibration(&self, bins: usize) -> Vec<CalibrationBin> {
        let bins = bins.max(1);
        (0..bins)
            .map(|b| {
                let (lo, hi) = (b as f64 / bins as f64, (b + 1) as f64 / bins as f64);
                let inside: Vec<&CaseResult> = self
                    .results
                    .iter()
                    .filter(|r| r.probability.is_finite() && r.probability >= lo && (r.probability < hi || (b + 1 == bins && r.probability <= hi)))
                    .collect();
                let n = inside.len();
                let mean = |f: &dyn Fn(&CaseResult) -> f64| if n == 0 { f64::NAN } else { inside.iter().map(|r| f(r)).sum::<f64>() / n as f64 };
                CalibrationBin { lo, hi, count: n, stated: mean(&|r| r.probability), observed: mean(&|r| if r.correct { 1.0 } else { 0.0 }) }
            })
            .collect()
    }

    /// The recalibration map's maximum-likelihood fit (a, b) to these verdicts' posteriors and
    /// outcomes ([`super::recalibrate::fit`]): on the misspecified series at seed 1, the
    /// constants of [`super::recalibrate`].
    pub fn recalibration_fit(&self) -> Option<(f64, f64)> {
        let cases: Vec<(f64, bool)> = self.results.iter().filter(|r| r.posterior.is_finite()).map(|r| (r.posterior, r.correct)).collect();
        super::recalibrate::fit(&cases)
    }

    /// The confusion matrix, accuracy and timing as text.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let mut cols: Vec<String> = vec!["none".into()];
        cols.extend(Effect::ALL.iter().map(|c| c.to_string()).filter(|c| self.confusion.contains_key(c)));
        for m in self.confusion.values() {
            for k in m.keys() {
                if !cols.contains(k) {
                    cols.push(k.clone());
                }
            }
        }
        let short = |c: &str| c.split('_').map(|w| &w[..w.len().min(4)]).collect::<Vec<_>>().join("_");
        let _ = write!(s, "{:<18}", "truth \\ verdict");
        for c in &cols {
            let _ = write!(s, " {:>10}", short(c));
        }
        let _ = writeln!(s);
        for (truth, row) in &self.confusion {
            let _ = write!(s, "{truth:<18}");
            for c in &cols {
                let _ = write!(s, " {:>10}", row.get(c).copied().unwrap_or(0));
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(s, "\n(a verdict counts as right when the truth is its effect, its pair partner, one of its twins, or a sensor term it kept)");
        for r in &self.results {
            let mark = if r.correct { "ok " } else { "BAD" };
            let list = super::names_joined;
            let mut extra = if r.ambiguous_with.is_empty() { String::new() } else { format!(" (twins: {})", list(&r.ambiguous_with)) };
            if !r.sensor.is_empty() {
                extra.push_str(&format!(" [sensor: {}]", list(&r.sensor)));
            }
            let pair = r.combined_with.map(|c| format!(" + {c}")).unwrap_or_default();
            let pe = r.param_error_pct.map(|e| format!(", parameter error {e:.1} %")).unwrap_or_default();
            let err = r.error.as_ref().map(|e| format!(" error: {e}")).unwrap_or_default();
            let _ = writeln!(
                s,
                "{mark} case {:>3}: truth {:<17} verdict {}{pair}{extra}{pe} [{:.0} Hz, noise {:.2}°{}, release {:.0}°, {:.0} ms]{err}",
                r.case.index,
                r.case.truth.effect,
                r.verdict,
                r.case.rate_hz,
                r.case.noise_deg,
                if r.case.quant_deg > 0.0 { format!(", {}° steps", r.case.quant_deg) } else { String::new() },
                r.case.phi0_deg.abs(),
                r.millis
            );
        }
        let _ = writeln!(
            s,
            "\naccuracy {:.1} % ({} cases), none → none {:.1} %, parameters within 30 %: {:.1} %, wrong without a tie {:.1} %",
            self.accuracy * 100.0,
            self.results.len(),
            self.none_accuracy * 100.0,
            self.param_within_30pct * 100.0,
            self.wrong_untied * 100.0
        );
        let _ = writeln!(s, "time: median {:.0} ms per case, total {:.1} s", self.median_ms, self.total_ms / 1e3);
        s
    }
}

/// One detection limit put to the test: the effect injected into the same record at twice and at
/// half the stated limit, and whether the diagnosis then found it.
#[derive(Clone, Debug, Serialize)]
pub struct LimitTrial {
    /// The base case (a realistic case without a hidden effect).
    pub index: usize,
    /// The effect.
    pub effect: Effect,
    /// The stated limit, SI, and its direction (±1).
    pub limit: f64,
    pub direction: f64,
    /// Whether the limit's search converged (else it is an upper bound).
    pub converged: bool,
    /// Found at twice the limit: its own fit claimable (ΔBIC ≤ −10, possible, phase locked) or
    /// named by the verdict…
    pub found_at_double: bool,
    /// …and named by the verdict (its effect, partner or tied set) there: identified, not only
    /// detected. (An effect that is exactly another one, such as added inertia and a clock
    /// error with C fitted, is detected but can fall outside a tied set of three.)
    pub named_at_double: bool,
    /// …and at half of it.
    pub found_at_half: bool,
    /// The verdict at twice the limit (with its tied set or partner).
    pub verdict_at_double: String,
}

/// The detection-limit proof over many base cases.
#[derive(Clone, Debug, Serialize)]
pub struct LimitsProof {
    /// Series seed (the realistic series).
    pub seed: u64,
    /// Base cases diagnosed.
    pub cases: usize,
    /// Base cases whose verdict was not `none` (their limits are on top of another effect and
    /// are not tested here), and cases that failed.
    pub skipped: usize,
    /// Every limit tested.
    pub trials: Vec<LimitTrial>,
    /// Fraction found at twice the limit (target ≥ 0.9)…
    pub found_at_double: f64,
    /// …and at half of it (target ≤ 0.2).
    pub found_at_half: f64,
    /// Fraction named by the verdict at twice the limit.
    pub named_at_double: f64,
    /// Total wall time, ms.
    pub total_ms: f64,
}

/// Does a diagnosis of `case` detect `effect` — its own fit claimable (ΔBIC ≤ −10, possible,
/// phase locked), or the verdict names it? Does the verdict name it (effect, partner or tied
/// set)? And the verdict in words (`error: …` on a failure).
fn finds(case: &Case, effect: Effect) -> (bool, bool, String) {
    let d = match diagnosed(case, false) {
        Ok(d) => d,
        Err(e) => return (false, false, format!("error: {e}")),
    };
    let named = d.verdict.names(effect);
    let claimed = d.effects.iter().any(|r| r.effect == Hypothesis::One(effect) && r.delta_bic <= super::CLAIM_DELTA_BIC && r.possible);
    (claimed || named, named, d.verdict.short())
}

/// Prove the detection limits on `count` base cases of the realistic series `seed` (its cases
/// without a hidden effect): diagnose each; for every limit it states, inject the effect into
/// the same record (same plate, release, sampling and noise: [`generate_realistic_with`]) at
/// twice and at half the limit, and diagnose again. Limits that the diagnosis could not put a
/// number on are not tested.
pub fn limits_proof(seed: u64, count: usize, now_ms: &dyn Fn() -> f64, mut progress: impl FnMut(usize, usize)) -> LimitsProof {
    let t0 = now_ms();
    let (mut trials, mut skipped) = (vec![], 0);
    for i in 0..count {
        let index = i * cycle();
        let base = generate_realistic(seed, index);
        match diagnosed(&base, true).ok().filter(|d| d.verdict.effect == Hypothesis::None) {
            None => skipped += 1,
            Some(d) => {
                for l in &d.limits {
                    let Some(m) = l.magnitude else { continue };
                    let neutral = l.effect.info().neutral;
                    let at = |k: f64| finds(&generate_realistic_with(seed, index, l.effect, neutral + l.direction * k * m), l.effect);
                    let (found_at_double, named_at_double, verdict_at_double) = at(2.0);
                    trials.push(LimitTrial {
                        index,
                        effect: l.effect,
                        limit: m,
                        direction: l.direction,
                        converged: l.converged,
                        found_at_double,
                        named_at_double,
                        found_at_half: at(0.5).0,
                        verdict_at_double,
                    });
                }
            }
        }
        progress(i + 1, count);
    }
    let n = trials.len().max(1) as f64;
    LimitsProof {
        seed,
        cases: count,
        skipped,
        found_at_double: trials.iter().filter(|t| t.found_at_double).count() as f64 / n,
        found_at_half: trials.iter().filter(|t| t.found_at_half).count() as f64 / n,
        named_at_double: trials.iter().filter(|t| t.named_at_double).count() as f64 / n,
        trials,
        total_ms: now_ms() - t0,
    }
}

impl LimitsProof {
    /// Per effect and in all: trials, found at twice and at half the limit.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "{:<18} {:>6} {:>12} {:>12} {:>12}", "effect", "trials", "found at 2×", "found at ½×", "named at 2×");
        for e in Effect::ALL {
            let t: Vec<&LimitTrial> = self.trials.iter().filter(|t| t.effect == e).collect();
            if t.is_empty() {
                continue;
            }
            let frac = |f: &dyn Fn(&LimitTrial) -> bool| t.iter().filter(|x| f(x)).count() as f64 / t.len() as f64 * 100.0;
            let _ = writeln!(
                s,
                "{:<18} {:>6} {:>11.0} % {:>11.0} % {:>11.0} %",
                e.name(),
                t.len(),
                frac(&|x| x.found_at_double),
                frac(&|x| x.found_at_half),
                frac(&|x| x.named_at_double)
            );
        }
        let _ = writeln!(
            s,
            "{:<18} {:>6} {:>11.1} % {:>11.1} % {:>11.1} %   (targets: found ≥ 90 % at 2×, ≤ 20 % at ½×)",
            "all",
            self.trials.len(),
            self.found_at_double * 100.0,
            self.found_at_half * 100.0,
            self.named_at_double * 100.0
        );
        let _ = writeln!(s, "{} base cases, {} skipped (verdict not none, or failed); {:.1} s", self.cases, self.skipped, self.total_ms / 1e3);
        for t in self.trials.iter().filter(|t| !t.found_at_double || t.found_at_half) {
            let _ = writeln!(
                s,
                "  case {:>4} {:<17} limit {:.3e}{}: at 2× {} ({}), at ½× {}",
                t.index,
                t.effect.name(),
                t.limit,
                if t.converged { "" } else { " (upper bound)" },
                if t.found_at_double { "found" } else { "MISSED" },
                t.verdict_at_double,
                if t.found_at_half { "FOUND" } else { "not found" }
            );
        }
        s
    }
}

/// One piece of advice put to the test: a tie between the verdict's effect and a rival, the
/// experiment the advice expects to separate them best, and whether it did when the case was
/// made again under it.
#[derive(Clone, Debug, Serialize)]
pub struct AdviceTrial {
    /// The case.
    pub index: usize,
    /// The truth.
    pub truth: Hypothesis,
    /// The verdict's effect and the twin tied with it.
    pub verdict: Effect,
    pub rival: Effect,
    /// The experiment, and the ΔBIC it was expected to put between them.
    pub experiment: String,
    pub expected_delta_bic: f64,
    /// The verdict on the new record (with its tied set).
    pub new_verdict: String,
    /// The tie resolved: the new verdict names one of the two and not the other.
    pub resolved: bool,
    /// …and the one it names is the truth.
    pub resolved_to_truth: bool,
}

/// The advice check over many cases.
#[derive(Clone, Debug, Serialize)]
pub struct AdviceProof {
    /// Series seed.
    pub seed: u64,
    /// The realistic series (else the classic one).
    pub realistic: bool,
    /// Cases diagnosed.
    pub cases: usize,
    /// Tied pairs (the verdict's effect and one rival) among them.
    pub tied_pairs: usize,
    /// Every tied pair, its best experiment followed.
    pub trials: Vec<AdviceTrial>,
    /// Fraction of the trials expected to separate (ΔBIC ≥ 10) that were resolved (target ≥ 0.8).
    pub resolved: f64,
    /// Trials expected to separate, of all.
    pub expected_to_settle: usize,
    /// Fraction of the other trials (expected ΔBIC < 10, the advice says "not enough") resolved
    /// all the same.
    pub resolved_unexpected: f64,
    /// Total wall time, ms.
    pub total_ms: f64,
}

/// Check the advice on `count` cases of the series `seed` (the classic one, or with `realistic`
/// the realistic one): for every tie between the
/// verdict's effect and a rival whose best experiment is expected to separate them by ΔBIC ≥ 10
/// (the claim threshold), make the case again under that experiment
/// ([`generate_realistic_under`]) and diagnose the new record alone.
pub fn advice_proof(seed: u64, count: usize, realistic: bool, now_ms: &dyn Fn() -> f64, mut progress: impl FnMut(usize, usize)) -> AdviceProof {
    let t0 = now_ms();
    let (mut trials, mut tied_pairs) = (vec![], 0);
    let make = |index: usize, x: Option<super::advice::Experiment>| match (realistic, x) {
        (true, None) => generate_realistic(seed, index),
        (true, Some(x)) => generate_realistic_under(seed, index, x),
        (false, None) => generate(seed, index),
        (false, Some(x)) => generate_under(seed, index, x),
    };
    for index in 0..count {
        let case = make(index, None);
        if let Ok(v) = diagnosed(&case, false).map(|d| d.verdict)
            && let Hypothesis::One(main) = v.effect
        {
            for &rival in &v.ambiguous_with {
                tied_pairs += 1;
                let best =
                    v.advice.iter().filter_map(|a| a.against.iter().find(|s| s.effect == rival).map(|s| (a, s.delta_bic))).max_by(|p, q| p.1.total_cmp(&q.1));
                // Every tie's best experiment is followed; the target is on those it was expected
                // to settle (ΔBIC ≥ 10), the others show what the advice's "not enough" means.
                let Some((a, expected)) = best else { continue };
                let again = make(index, Some(a.change));
                let nv = diagnosed(&again, false).map(|d| d.verdict);
                let names = |e: Effect| nv.as_ref().is_ok_and(|n| n.names(e));
                let (one, other) = (names(main), names(rival));
                let named = if one { main } else { rival };
                let new_verdict = nv.as_ref().map_or_else(|e| format!("error: {e}"), |n| n.short());
                trials.push(AdviceTrial {
                    index,
                    truth: case.truth.effect,
                    verdict: main,
                    rival,
                    experiment: a.experiment.clone(),
                    expected_delta_bic: expected,
                    new_verdict,
                    resolved: one != other,
                    resolved_to_truth: one != other && case.truth.effect == Hypothesis::One(named),
                });
            }
        }
        progress(index + 1, count);
    }
    let settles = |t: &&AdviceTrial| t.expected_delta_bic >= -super::CLAIM_DELTA_BIC;
    let (yes, no): (Vec<&AdviceTrial>, Vec<&AdviceTrial>) = trials.iter().partition(settles);
    let frac = |v: &[&AdviceTrial]| v.iter().filter(|t| t.resolved).count() as f64 / v.len().max(1) as f64;
    AdviceProof {
        seed,
        realistic,
        cases: count,
        tied_pairs,
        resolved: frac(&yes),
        expected_to_settle: yes.len(),
        resolved_unexpected: frac(&no),
        total_ms: now_ms() - t0,
        trials,
    }
}

impl AdviceProof {
    /// Every trial and the totals.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        for t in self.trials.iter().filter(|t| t.expected_delta_bic >= -super::CLAIM_DELTA_BIC) {
            let _ = writeln!(
                s,
                "{} case {:>4}: truth {:<16} tie {} / {}: {} (expected ΔBIC {:.0}) → {}",
                if t.resolved { "ok " } else { "NOT" },
                t.index,
                t.truth,
                t.verdict,
                t.rival,
                t.experiment,
                t.expected_delta_bic,
                t.new_verdict
            );
        }
        let _ = writeln!(
            s,
            "\n{} cases, {} tied pairs, each followed under its best experiment.\n{} expected to be separated (ΔBIC ≥ 10): resolved {:.1} % (target ≥ 80 %), to the truth {:.1} %.\n{} with the advice \"not enough\" (ΔBIC < 10): resolved all the same {:.1} %.\n{:.1} s",
            self.cases,
            self.tied_pairs,
            self.expected_to_settle,
            self.resolved * 100.0,
            self.trials.iter().filter(|t| t.expected_delta_bic >= -super::CLAIM_DELTA_BIC && t.resolved_to_truth).count() as f64
                / self.expected_to_settle.max(1) as f64
                * 100.0,
            self.trials.len() - self.expected_to_settle,
            self.resolved_unexpected * 100.0,
            self.total_ms / 1e3
        );
        s
    }
}
