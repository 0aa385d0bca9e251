//! The measured records in data/realdata (MIT- and Apache-licensed, see data/realdata/SOURCES.md)
//! and the three raw originals in tests/fixtures/import/raw: what the diagnosis must find on each,
//! as their provenance notes describe them; none is refused. All are diagnosed in lumped mode
//! (none is the paper's plate with a known geometry).

use pendulum::data::{ImportOptions, Measurement, import_csv};
use pendulum::diagnose::loss::LossLaw;
use pendulum::diagnose::{Confidence, DiagnoseOptions, Diagnosis, Hypothesis, Report, diagnose};
use pendulum::model::{Effect, Params};

/// The lumped diagnosis of the file `name` in the folder `dir` of the project, as imported.
fn diagnosed(dir: &str, name: &str) -> Diagnosis {
    let path = format!("{}/{dir}/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let m = import_csv(&bytes, &ImportOptions::default()).unwrap_or_else(|e| panic!("{path}: {e}"));
    let opts = DiagnoseOptions { lumped: true, no_geometry: true, no_forecast: true, ..DiagnoseOptions::default() };
    let d = diagnose(&m, &Params::default(), &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
    eprintln!("==== {dir}/{name}\n{}", d.to_text());
    d
}

/// A measured record of data/realdata.
fn lumped(name: &str) -> Diagnosis {
    diagnosed("data/realdata", name)
}

/// A raw original, as its author saved it.
fn raw(name: &str) -> Diagnosis {
    diagnosed("tests/fixtures/import/raw", name)
}

/// The baseline is locked: phase check passed over the whole record, every crossing within a
/// tenth of a period.
fn assert_locked(name: &str, d: &Diagnosis) {
    let b = &d.baseline;
    assert!(b.converged && b.phase.passed, "{name}: {}", b.phase.summary);
    assert!(b.phase.max_error_periods < 0.1, "{name}: {}", b.phase.summary);
    assert!(b.phase.crossings_checked >= 10, "{name}: {}", b.phase.summary);
}

/// Every sentence of the report follows from its numbers: the confidence word from the
/// probability, no "within noise" over a misfit, none only at P(none) ≥ 0.5.
fn assert_words_follow_numbers(name: &str, d: &Diagnosis) {
    let v = &d.verdict;
    assert_eq!(v.confidence, Confidence::of(v.probability), "{name}");
    assert_eq!(v.effect == Hypothesis::None, d.none_probability >= 0.5, "{name}: {}", v.summary);
    if d.baseline.rms_deg > 3.0 * d.noise_deg {
        assert!(!d.gap.summary.contains("within noise"), "{name}: {}", d.gap.summary);
        assert!(d.gap.summary.contains("the model leaves"), "{name}: {}", d.gap.summary);
    }
    // The gap map describes the misfit; which sensor terms it holds is the sensor rule's to say,
    // on its own line: the heavy bob's centre drifts at 3.5 σ while the rule keeps no zero drift.
    assert!(!d.gap.summary.contains("sensor zero"), "{name}: {}", d.gap.summary);
    let text = d.to_text();
    assert!(text.contains(&format!("Confidence: {}", v.confidence)), "{name}");
    assert!(!text.contains("no diagnosis"), "{name}: refused");
    // A fit with an effect at its neutral value (a pair whose friction went to 0) is the
    // smaller hypothesis, which was fitted too: "nested" there, never "impossible".
    let all: Vec<_> = d.effects.iter().chain(&d.pairs).collect();
    for r in &all {
        let at_neutral: Vec<Effect> =
            r.effect.effects().filter(|&e| r.params.iter().any(|p| p.name == e.param_name() && p.value == e.info().neutral)).collect();
        let (status, why) = r.status();
        if at_neutral.is_empty() {
            assert_eq!(r.nested_in, None, "{name}: {}", r.effect);
            continue;
        }
        let smaller = at_neutral.iter().fold(r.effect, |h, &e| h.without(e));
        assert_eq!(r.nested_in, Some(smaller), "{name}: {}", r.effect);
        assert!(!r.possible && r.probability == 0.0, "{name}: {} is scored in {smaller}", r.effect);
        assert!(smaller == Hypothesis::None || all.iter().any(|o| o.effect == smaller), "{name}: {smaller} was not fitted");
        if r.impossible_because.is_none() {
            assert_eq!(status, pendulum::diagnose::FitStatus::Nested, "{name}: {}: {why}", r.effect);
            assert!(text.contains(&format!("nested ({why})")), "{name}: {}", r.effect);
        }
    }
    // The report marks the verdict's class (the page's bars in bold), and what it marks adds up
    // to the verdict's probability; its evidence line (the text's and the page's) names them.
    let report = Report::of(d);
    assert_eq!(report.rows.len(), all.len(), "{name}");
    assert_eq!(report.none_in_class, v.class.contains(&Hypothesis::None), "{name}");
    let mut marked = if report.none_in_class { d.none_own_probability } else { 0.0 };
    for (row, r) in report.rows.iter().zip(&all) {
        assert_eq!((row.effect, row.in_class), (r.effect, v.class.contains(&r.effect)), "{name}");
        if row.in_class {
            marked += r.probability;
        }
    }
    assert!((marked - v.probability).abs() < 1e-9, "{name}: the class {:?} marks {marked}, the verdict says {}", v.class, v.probability);
    let names: Vec<String> = v.class.iter().map(|h| h.to_string()).collect();
    let class = if names.len() > 1 { format!(" ({})", names.join(", ")) } else { String::new() };
    assert!(
        report
            .evidence
            .starts_with(&format!("How sure: the verdict's class{class} has a posterior of {:.3}, recalibrated to {:.3}", v.posterior, v.probability)),
        "{name}: {}",
        report.evidence
    );
    assert!(text.contains(&report.evidence), "{name}");
    // One misfit, one figure: the keep-in-mind flag and the limits' caption give the verdict's
    // residual against the noise to the same digits.
    let figure = |after: &str| text.split(after).nth(1).and_then(|t| t.split(' ').next()).map(str::to_string);
    if let (Some(flag), Some(limits)) = (figure("the residual stays at "), figure("the residual is ")) {
        assert_eq!(flag, limits, "{name}: the residual against the noise");
    }
    // The loss budget is the verdict's own fit's, and named so (a pair's, not its first effect's).
    let loss = d.loss.as_ref().expect("a loss budget");
    assert!(loss.model == Hypothesis::None || loss.model == v.class[0], "{name}: the budget of {} under the verdict {}", loss.model, v.class[0]);
    // The P(none) it states is none's alone, or is said to hold none's twins and gives none's
    // own share beside it (the page's bar): on the 90° arm 0.984 with seven twins, 0.503 alone.
    let stated = format!("P(none) = {:.3}", d.none_probability);
    assert!(report.evidence.contains(&stated), "{name}: {}", report.evidence);
    let twinned = format!("{stated} with the hypotheses the record cannot tell from it, {:.3} alone", d.none_own_probability);
    assert!(
        format!("{:.3}", d.none_probability) == format!("{:.3}", d.none_own_probability) || report.evidence.contains(&twinned),
        "{name}: {}",
        report.evidence
    );
}

/// A rotary-encoder arm hand-released from about 63°: the amplitude falls by a near-constant
/// step and it stops off zero. Dry friction is the verdict, at 2–2.5° per half-swing, on top of
/// a little quadratic drag, and the fitted loss agrees with the decrement regression.
#[test]
fn encoder_63deg_is_dry_friction_of_two_degrees_per_half_swing() {
    let name = "rotary_arm_encoder_1kHz_63deg.csv";
    let d = lumped(name);
    assert_locked(name, &d);
    assert_words_follow_numbers(name, &d);
    assert_eq!(d.verdict.effect, Hypothesis::One(Effect::CoulombFriction), "{}", d.verdict.summary);
    // Posterior 0.886 (a conical swing, which a rigid arm cannot make but an angle record
    // alone cannot rule out, takes 5 %); stated 0.863 after the recalibration
    // (diagnose::recalibrate): moderate.
    assert!(d.verdict.posterior > 0.85 && d.verdict.probability > 0.8, "{} ({})", d.verdict.probability, d.verdict.posterior);
    let loss = d.loss.as_ref().expect("a loss budget");
    let friction = loss.terms.iter().find(|t| t.term == LossLaw::CoulombFriction).unwrap();
    assert!((2.0..=2.5).contains(&friction.model_deg), "{} ° per half-swing", friction.model_deg);
    assert_eq!(loss.dominant, LossLaw::CoulombFriction);
    assert!(friction.agrees, "{}", loss.summary);
    assert!(d.verdict.on_top_of.as_deref().unwrap_or("").contains("quadratic drag"), "{:?}", d.verdict.on_top_of);
    assert!(d.verdict.shrink_pct > 80.0, "{}", d.verdict.summary);
}

/// The same arm, diagnosed with what its owner knows: it is rigid, so it cannot swing conically
/// (`ruled_out`, the CLI's `--rule-out conical_swing`). The conical swing is neither fitted nor
/// given a limit (the CLI's notes say so: tests/cli.rs), and the verdict is the same dry friction,
/// surer: the posterior share a conical start took without that knowledge goes back to it.
#[test]
fn a_rigid_arm_rules_out_the_conical_swing() {
    let name = "rotary_arm_encoder_1kHz_63deg.csv";
    let path = format!("{}/data/realdata/{name}", env!("CARGO_MANIFEST_DIR"));
    let m = import_csv(&std::fs::read(&path).unwrap(), &ImportOptions::default()).unwrap();
    let opts = DiagnoseOptions { lumped: true, no_geometry: true, no_forecast: true, ..DiagnoseOptions::default() };
    let free = diagnose(&m, &Params::default(), &opts).unwrap();
    let rigid = diagnose(&m, &Params::default(), &DiagnoseOptions { ruled_out: vec![Effect::ConicalSwing], ..opts }).unwrap();
    assert_words_follow_numbers(name, &rigid);
    assert_eq!(rigid.verdict.effect, Hypothesis::One(Effect::CoulombFriction), "{}", rigid.verdict.summary);
    assert!(rigid.effects.iter().all(|r| !r.effect.contains(Effect::ConicalSwing)));
    assert!(rigid.pairs.iter().all(|r| !r.effect.contains(Effect::ConicalSwing)));
    assert!(rigid.limits.iter().all(|l| l.effect != Effect::ConicalSwing) && !rigid.limits.is_empty());
    assert!(free.effects.iter().any(|r| r.effect.contains(Effect::ConicalSwing)), "the control has it");
    assert!(
        rigid.verdict.posterior > free.verdict.posterior + 0.02,
        "posterior {} with the arm known rigid, {} without",
        rigid.verdict.posterior,
        free.verdict.posterior
    );
}

/// Tracker, heavy bob released at 80°, 375 s, 174 cycles: the baseline locks, its RMS is a few
/// times the noise, and quadratic drag dominates the loss.
#[test]
fn tracker_heavy_bob_375s_locks_and_quadratic_drag_dominates() {
    let name = "tracker_heavy_bob_80deg_375s.csv";
    let d = lumped(name);
    assert_locked(name, &d);
    assert_words_follow_numbers(name, &d);
    assert!(d.baseline.rms_deg < 6.0 * d.noise_deg, "{} vs noise {}", d.baseline.rms_deg, d.noise_deg);
    assert!(d.verdict.rms_deg < 2.0 * d.noise_deg, "{}", d.verdict.summary);
    assert_eq!(d.loss.as_ref().unwrap().dominant, LossLaw::QuadraticDrag, "{}", d.loss.as_ref().unwrap().summary);
    // The whole record is fitted (no 150 s cap).
    assert!(d.curves.t_s.last().copied().unwrap_or(0.0) > 370.0);
}

/// Tracker's autotracker, string pendulum released at 86°, 371 s, 326 cycles: the baseline locks,
/// quadratic drag dominates, and the centre drifting by about −1.6° over the record is found.
#[test]
fn tracker_string_371s_locks_and_its_drifting_centre_is_found() {
    let name = "tracker_string_86deg_371s.csv";
    let d = lumped(name);
    assert_locked(name, &d);
    assert!(d.baseline.rms_deg < 10.0 * d.noise_deg, "{} vs noise {}", d.baseline.rms_deg, d.noise_deg);
    assert_eq!(d.loss.as_ref().unwrap().dominant, LossLaw::QuadraticDrag, "{}", d.loss.as_ref().unwrap().summary);
    assert_words_follow_numbers(name, &d);
    // The drift is the sensor's (camera or track), fitted in every hypothesis, not the physics.
    assert!(d.verdict.names(Effect::ZeroDrift) && !d.verdict.effect.contains(Effect::ZeroDrift), "{}", d.verdict.summary);
    let drift = d.verdict.sensor.iter().find(|s| s.effect == Effect::ZeroDrift).unwrap();
    let total_deg = drift.value.to_degrees() * 371.0;
    assert!((-3.0..=-1.0).contains(&total_deg), "drift over the record {total_deg}°");
}

/// OpenCV track of a string pendulum: locked, and the offset of the tracked pivot is found.
#[test]
fn opencv_string_pendulum_keeps_its_offset_verdict() {
    let name = "opencv_simple_L065.csv";
    let d = lumped(name);
    assert_locked(name, &d);
    assert_words_follow_numbers(name, &d);
    assert!(d.verdict.sensor.iter().any(|s| s.effect == Effect::AngleOffset), "{}", d.verdict.summary);
    assert_eq!(d.loss.as_ref().unwrap().dominant, LossLaw::QuadraticDrag);
    // hinge_stiffness with dry friction, tied with hinge_stiffness + viscous_damping: the twin
    // stands in for the partner, not for the named hinge spring, so the measurement that separates
    // them is friction's against viscous damping's.
    let v = &d.verdict;
    assert_eq!((v.effect, v.combined_with), (Hypothesis::One(Effect::HingeStiffness), Some(Effect::CoulombFriction)), "{}", v.summary);
    assert_eq!(v.ambiguous_with.first(), Some(&Effect::ViscousDamping), "{}", v.summary);
    let want = pendulum::diagnose::separating_measurement(Effect::ViscousDamping, Effect::CoulombFriction);
    assert_eq!(v.separate_by.as_deref(), Some(want.as_str()));
    assert!(d.to_text().contains(&format!("To separate them: {want}.")));
}

/// The 90° rotary arm's first swing is driven by its coupled rotary base (it climbs from −90° to
/// −136°): the library cannot explain it, and the report says so rather than claiming an effect.
#[test]
fn rotary_arm_90deg_first_swing_is_honestly_unexplained() {
    let name = "rotary_arm_encoder_1kHz_90deg.csv";
    let d = lumped(name);
    assert_words_follow_numbers(name, &d);
    assert_eq!(d.verdict.effect, Hypothesis::None, "{}", d.verdict.summary);
    assert!(d.verdict.summary.contains("not in the effect library"), "{}", d.verdict.summary);
    // The record starts after the trigger while the arm is still being pushed out (it gains
    // energy to −136°): the model starts at that turning point, and the report says why.
    assert!((0.2..0.3).contains(&d.t_start_s), "{}", d.t_start_s);
    let release = d.release.as_deref().unwrap_or_default();
    assert!(release.contains("released at t = 0.2") && release.contains("by hand"), "{release}");
}

/// The raw original of the 63° record, as its author saved it (a `trigger_start_deg,
/// sample_rate, duration_sec` preamble, one angle column, the arm still pushed out for the first
/// 0.12 s): imported with no choices, released at the turning point, dry friction of 2–2.5° per
/// half-swing as for the converted record.
#[test]
fn raw_encoder_export_is_diagnosed_as_saved() {
    let d = raw("rotary_arm_pendulum_free_swing_data_03.txt");
    assert_locked("raw 63°", &d);
    assert_words_follow_numbers("raw 63°", &d);
    assert!((0.1..0.16).contains(&d.t_start_s), "{}", d.t_start_s);
    assert_eq!(d.verdict.effect.to_string(), "coulomb_friction", "{}", d.verdict.summary);
    let friction = d.loss.as_ref().unwrap().terms.iter().find(|t| t.term == LossLaw::CoulombFriction).unwrap().model_deg;
    assert!((2.0..=2.5).contains(&friction), "{friction}");
}

/// A record the model cannot follow (the pendulum's length changes half-way: period 1.0 s, then
/// 1.4 s): no refusal. The baseline's phase drift is reported as information (where it is lost),
/// every hypothesis is weighed, and no verdict is stated with high confidence (nothing in the
/// library is a length that changes).
#[test]
fn a_record_the_model_cannot_follow_is_diagnosed_with_its_drift_reported() {
    let (mut t, mut phi) = (vec![], vec![]);
    let mut phase = 0.0;
    for i in 0..3000 {
        let ti = i as f64 / 100.0;
        let period = if ti < 15.0 { 1.0 } else { 1.4 };
        phase += std::f64::consts::TAU / period / 100.0;
        t.push(ti);
        phi.push(0.4 * (-0.02 * ti).exp() * phase.cos());
    }
    let m = Measurement { t_s: t, phi_rad: phi, ..Measurement::default() };
    let opts = DiagnoseOptions { lumped: true, no_geometry: true, no_forecast: true, ..DiagnoseOptions::default() };
    let d = diagnose(&m, &Params::default(), &opts).unwrap();
    assert_words_follow_numbers("length change", &d);
    assert!(!d.baseline.phase.passed);
    assert!(d.baseline.phase.at_t_s > 14.0, "{}", d.baseline.phase.summary);
    assert!(!d.effects.is_empty() && !d.pairs.is_empty(), "every hypothesis is weighed");
    assert!(d.notes.iter().any(|n| n.contains("the baseline does not hold the phase")), "{:?}", d.notes);
    assert!(d.to_text().contains("phase lost"), "{}", d.to_text());
}

/// The PASCO rotary sensor with a paper baffle (a real plate in air, 40 cycles, 0.18° encoder
/// steps): its provenance regression finds no dry friction and a linear loss as large as the
/// quadratic drag near 30°. The verdict is viscous damping on top of the paper's quadratic drag,
/// its posterior near one (stated 0.93 after the recalibration); friction is not named.
#[test]
fn pasco_paper_baffle_is_viscous_damping_on_top_of_quadratic_drag() {
    let name = "pasco_rotary_sensor_paper_baffle_20Hz.csv";
    let d = lumped(name);
    assert_locked(name, &d);
    assert_words_follow_numbers(name, &d);
    assert_eq!(d.verdict.effect, Hypothesis::One(Effect::ViscousDamping), "{}", d.verdict.summary);
    assert!(!d.verdict.names(Effect::CoulombFriction), "{}", d.verdict.summary);
    // Posterior 0.987, stated 0.928 after the recalibration (diagnose::recalibrate).
    assert!(d.verdict.posterior > 0.98 && d.verdict.probability > 0.85, "{} ({})", d.verdict.probability, d.verdict.posterior);
    // Released at about 3.57 s after a hand lift and hold.
    assert!((3.4..3.8).contains(&d.t_start_s), "{}", d.t_start_s);
    let loss = d.loss.as_ref().unwrap();
    let share = |t: LossLaw| loss.terms.iter().find(|x| x.term == t).map_or(0.0, |x| x.share_pct);
    assert!(share(LossLaw::ViscousDamping) > 25.0 && share(LossLaw::QuadraticDrag) > 25.0, "{}", loss.summary);
    assert!(d.verdict.on_top_of.as_deref().unwrap_or("").contains("quadratic drag"), "{:?}", d.verdict.on_top_of);
}

/// The two raw Tracker exports, as their authors saved them, get the verdicts of their
/// converted twins.
#[test]
fn raw_tracker_exports_are_diagnosed_as_their_converted_twins() {
    for (raw_name, converted) in
        [("jlefebvre_q2_data.csv", "tracker_heavy_bob_80deg_375s.csv"), ("yyzcr_pendulum_data_from_tracker.txt", "tracker_string_86deg_371s.csv")]
    {
        let (r, c) = (raw(raw_name), lumped(converted));
        assert_words_follow_numbers(raw_name, &r);
        assert_eq!(r.verdict.short(), c.verdict.short(), "{raw_name}: {} vs {}", r.verdict.summary, c.verdict.summary);
        assert_eq!(r.loss.as_ref().unwrap().dominant, LossLaw::QuadraticDrag, "{raw_name}");
    }
}
