//! The diagnosis, checked on data whose effect is withheld from it.

use pendulum::data::{ImportOptions, import_csv};
use pendulum::diagnose::blind::{self, effect_for};
use pendulum::diagnose::{DiagnoseOptions, MAX_TIED, diagnose};
use pendulum::model::Effect;

/// 40 synthetic records (four of each of the nine hidden effects and four with none) at a fixed
/// seed: the
/// verdict is right or the truth is in its tied set in ≥ 95 %; `none` gets `none` in ≥ 95 %;
/// the hidden parameter comes back within 30 % in ≥ 95 %; no tied set is larger than three.
#[test]
fn blind_diagnosis_meets_its_accuracy_contract() {
    let start = std::time::Instant::now();
    let now = move || start.elapsed().as_secs_f64() * 1e3;
    let count = 4 * blind::cycle();
    let report = blind::run(20261213, count, &now, |_, _| {});
    assert!(report.truth_unfitted().is_empty(), "the truth is not among the fitted hypotheses (issue 14 §3): {:?}", report.truth_unfitted());
    eprintln!("{}", report.to_text());
    assert_eq!(report.results.len(), 40);
    assert!(report.results.iter().all(|r| r.error.is_none()), "a diagnosis failed");
    assert!(report.accuracy >= 0.95, "accuracy {}", report.accuracy);
    assert!(report.none_accuracy >= 0.95, "none accuracy {}", report.none_accuracy);
    assert!(report.param_within_30pct >= 0.95, "parameters within 30 %: {}", report.param_within_30pct);
    for r in &report.results {
        assert!(r.ambiguous_with.len() < MAX_TIED, "tied set too large: {:?}", r.ambiguous_with);
    }
    // The effects that are separable from everything else must come out alone at least half
    // the time (a diagnoser that always ties would pass the accuracy test but say nothing).
    let alone = report
        .results
        .iter()
        .filter(|r| {
            ["angle_offset", "viscous_damping", "coulomb_friction", "background_draft"].contains(&r.case.truth.effect.to_string().as_str())
                && r.correct
                && r.ambiguous_with.is_empty()
        })
        .count();
    assert!(alone >= 8, "only {alone} of 16 separable cases named alone");
}

#[test]
fn the_generator_cycles_through_none_and_all_effects() {
    let cycle = blind::cycle();
    let effects: Vec<Option<Effect>> = (0..cycle).map(effect_for).collect();
    assert_eq!(effects[0], None);
    for e in pendulum::diagnose::candidates(false) {
        assert!(effects.contains(&Some(e)));
    }
    for (i, e) in effects.iter().enumerate() {
        assert_eq!(blind::generate(1, i).truth.effect.to_string(), e.map_or("none", Effect::name));
    }
    // Same seed, same case.
    assert_eq!(blind::generate(5, 3).csv, blind::generate(5, 3).csv);
    assert_ne!(blind::generate(5, 3).csv, blind::generate(6, 3).csv);
}

/// The JSON contract scripts depend on.
#[test]
fn diagnosis_json_has_the_contract_fields() {
    let case = blind::generate(11, 5); // angle_offset
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &case.geometry, &DiagnoseOptions::default()).unwrap();
    let v = serde_json::to_value(&d).unwrap();
    assert!(v["baseline"]["C"].is_number() && v["baseline"]["rms_deg"].is_number());
    assert_eq!(v["paper"][0]["C"], 0.25);
    assert_eq!(v["paper"][1]["C"], 0.5);
    assert!(v["paper"][1]["rms_deg"].is_number());
    assert!(v["gap"].is_object() && v["gap"]["summary"].is_string());
    let effects = v["effects"].as_array().unwrap();
    let physical = blind::angle_effects().into_iter().filter(|e| e.info().sensor.is_none()).count();
    assert_eq!(effects.len(), physical, "every physical effect (the sensor's terms are fitted in each)");
    assert_eq!(v["pairs"].as_array().unwrap().len(), physical * (physical - 1) / 2, "every pair");
    for e in effects {
        assert!(e["effect"].is_string() && e["rms_deg"].is_number() && e["delta_bic"].is_number() && e["params"].is_array());
        assert!(e["possible"].is_boolean() && e["phase_locked"].is_boolean() && e["plausibility"].is_string());
    }
    // Forecasts for the three best effects (the verdict among them), none for the rest.
    let with_forecast = effects.iter().take_while(|e| e["forecast_rms_deg"].is_number()).count();
    assert_eq!(with_forecast, 3, "forecasts of the three best");
    assert!(effects[3..].iter().all(|e| e["forecast_rms_deg"].is_null()));
    let verdict = &v["verdict"];
    // An offset is the sensor's: the physics verdict is none, the offset on the sensor line, and
    // the gap map (of the paper's model as it stands) shows it.
    assert_eq!(verdict["effect"], "none");
    assert_eq!(verdict["sensor"][0]["effect"], "angle_offset");
    assert!(verdict["sensor"][0]["value"].is_number() && verdict["sensor"][0]["words"].is_string());
    assert!(v["gap"]["summary"].as_str().unwrap().contains("oscillation centre offset"), "{}", v["gap"]["summary"]);
    assert!(verdict["ambiguous_with"].is_array() && verdict["rms_deg"].is_number() && verdict["shrink_pct"].is_number());
    assert!(verdict["class"].is_array() && verdict["probability"].is_number() && verdict["something_probability"].is_number());
    assert!(verdict["confidence"].is_string() && verdict["flags"].is_array());
    assert!(v["baseline"]["converged"] == true && v["baseline"]["phase"]["passed"] == true);
    assert!(v["loss"]["terms"].is_array() && v["loss"]["dominant"].is_string());
}

/// A record of the paper's own model: the verdict is `none`, and it says why.
#[test]
fn a_clean_record_gets_none() {
    let case = blind::generate(3, 0);
    assert_eq!(case.truth.effect.to_string(), "none");
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &case.geometry, &DiagnoseOptions::default()).unwrap();
    assert_eq!(d.verdict.effect.to_string(), "none", "{}", d.to_text());
    assert!(d.verdict.summary.contains("already fits"), "{}", d.verdict.summary);
    // The fitted C is the true one within 3σ.
    assert!((d.baseline.c - case.interaction_c).abs() < 3.0 * d.baseline.c_sigma + 0.01, "{} ± {} vs {}", d.baseline.c, d.baseline.c_sigma, case.interaction_c);
}

/// Added inertia and a clock error are the same thing when C is fitted: they must come out tied,
/// with a measurement that would separate them.
#[test]
fn added_inertia_and_time_scale_are_reported_as_tied() {
    let case = blind::generate(20261213, 4);
    assert_eq!(case.truth.effect.to_string(), "added_inertia");
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &case.geometry, &DiagnoseOptions { no_forecast: true, ..DiagnoseOptions::default() }).unwrap();
    let v = &d.verdict;
    assert!(v.names(Effect::AddedInertia) && v.names(Effect::TimeScale), "{}", v.summary);
    assert!(v.class.len() >= 2, "one class: {:?}", v.class);
    assert!(v.separate_by.is_some());
}

/// A drifting sensor zero: the blind generator's zero_drift case is named as the sensor's (a
/// nuisance fitted in every hypothesis, not the physics verdict), its rate comes back, and the
/// gap map sees the centre trend.
#[test]
fn a_drifting_zero_is_diagnosed_as_zero_drift() {
    let index = (0..).find(|&i| effect_for(i) == Some(Effect::ZeroDrift)).unwrap();
    let case = blind::generate(20261213, index);
    assert_eq!(case.truth.effect.to_string(), "zero_drift");
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &case.geometry, &DiagnoseOptions { no_forecast: true, ..DiagnoseOptions::default() }).unwrap();
    let text = d.to_text();
    eprintln!("{text}");
    assert_eq!(d.verdict.effect, pendulum::diagnose::Hypothesis::None, "{text}");
    let fitted = d.verdict.sensor.iter().find(|s| s.effect == Effect::ZeroDrift).expect("the sensor's drift");
    assert!(text.contains("Sensor (fitted in every hypothesis, not physics): sensor zero drifting"), "{text}");
    assert!((fitted.value / case.truth.value - 1.0).abs() < 0.3, "{} vs {}", fitted.value, case.truth.value);
    let trend_true = case.truth.value.to_degrees() * 60.0;
    assert!(d.gap.offset_trend_deg_per_min.signum() == trend_true.signum(), "{} vs {trend_true} °/min", d.gap.offset_trend_deg_per_min);
    assert!(d.gap.summary.contains("drifting"), "{}", d.gap.summary);
}

/// The realistic series (long records, releases to 90°, video with jitter and dropped frames or a
/// 1 kHz encoder, real-rig dry friction on top of quadratic drag, a hand that lifts and holds
/// first): ≥ 95 % right, and a verdict that is wrong without a tie stays rare (≤ 5 %).
#[test]
fn realistic_blind_series_meets_its_contract() {
    let start = std::time::Instant::now();
    let now = move || start.elapsed().as_secs_f64() * 1e3;
    let report = blind::run_styled(1, 40, blind::Style::Realistic, &now, |_, _| {});
    assert!(report.truth_unfitted().is_empty(), "the truth is not among the fitted hypotheses (issue 14 §3): {:?}", report.truth_unfitted());
    eprintln!("{}", report.to_text());
    assert!(report.results.iter().all(|r| r.error.is_none()), "a diagnosis failed");
    assert!(report.accuracy >= 0.95, "accuracy {}", report.accuracy);
    assert!(report.wrong_untied <= 0.05, "wrong without a tie {}", report.wrong_untied);
    assert!(report.none_accuracy >= 0.75, "none accuracy {}", report.none_accuracy);
    // The series really is what it claims: some records long, some released high, some with a
    // lead-in by hand (the diagnosis found a release after it).
    let long = report.results.iter().filter(|r| r.case.csv.lines().count() > 2000).count();
    let high = report.results.iter().filter(|r| r.case.phi0_deg.abs() > 60.0).count();
    assert!(long >= 10 && high >= 10, "{long} long, {high} released above 60°");
}

/// A pendulum simulated for an hour with 400 cycles (period 9 s, a 20 m pendulum's), light drag:
/// the baseline locks over the whole record and the fitted natural frequency is the true one.
#[test]
fn an_hour_of_400_cycles_gets_a_locked_baseline() {
    use pendulum::model::{Initial, Params};
    use pendulum::sim::{SimOptions, simulate};
    let length = 3.0 * 9.81 * (9.0 / std::f64::consts::TAU).powi(2) / 2.0; // plate with T0 = 9 s
    let p = Params { length_m: length, width_m: 0.1, mass_kg: 20.0, density_kg_m3: 0.001, interaction_c: 0.5, ..Params::default() };
    let tr = simulate(&p, &Initial { phi_rad: 0.5, omega_rad_s: 0.0 }, &SimOptions { t_end_s: 3600.0, dt_out_s: 0.5, rtol: 1e-11, ..SimOptions::default() })
        .unwrap();
    let mut phi = tr.phi_rad.clone();
    blind::add_noise(&mut phi, 0.2f64.to_radians(), 3);
    let m = pendulum::data::Measurement { t_s: tr.t_s.clone(), phi_rad: phi, ..Default::default() };
    let opts = DiagnoseOptions { lumped: true, no_geometry: true, no_forecast: true, ..DiagnoseOptions::default() };
    let d = diagnose(&m, &Params::default(), &opts).unwrap();
    assert!(d.baseline.converged && d.baseline.phase.passed, "{}", d.baseline.phase.summary);
    assert!(d.baseline.phase.crossings_checked >= 600, "{}", d.baseline.phase.summary);
    let wn = d.baseline.params.iter().find(|q| q.name == "omega_n_rad_s").unwrap().value;
    assert!((wn / (std::f64::consts::TAU / 9.0) - 1.0).abs() < 1e-3, "ω_n {wn}");
    assert!(d.baseline.rms_deg < 0.3, "{}", d.baseline.rms_deg);
}

/// A release from 170° (the period there is 2.4 × the small-angle one): the swing analysis reads
/// the natural frequency through the elliptic period, and the baseline locks.
#[test]
fn a_release_from_170_degrees_gets_a_locked_baseline() {
    use pendulum::model::{Initial, Params};
    use pendulum::sim::{SimOptions, simulate};
    let p = Params { interaction_c: 0.5, ..Params::default() };
    let tr = simulate(
        &p,
        &Initial { phi_rad: 170f64.to_radians(), omega_rad_s: 0.0 },
        &SimOptions { t_end_s: 40.0, dt_out_s: 1.0 / 60.0, rtol: 1e-11, ..SimOptions::default() },
    )
    .unwrap();
    let mut phi = tr.phi_rad.clone();
    blind::add_noise(&mut phi, 0.2f64.to_radians(), 4);
    let m = pendulum::data::Measurement { t_s: tr.t_s.clone(), phi_rad: phi, ..Default::default() };
    let d = diagnose(&m, &p, &DiagnoseOptions { no_forecast: true, ..DiagnoseOptions::default() }).unwrap();
    assert!(d.baseline.converged && d.baseline.phase.passed, "{}", d.baseline.phase.summary);
    assert!((d.baseline.c - 0.5).abs() < 0.05, "C {}", d.baseline.c);
    assert_eq!(d.verdict.effect.to_string(), "none", "{}", d.verdict.summary);
}

/// 17 % more inertia than the plate's (the issue-14 case the old gate refused): over 100 s the
/// paper's model with its own period drifts by periods. The growing windows bring the hypothesis
/// that holds the truth into its basin: the verdict names the added inertia (or its exact twin
/// once C is fitted, a slower clock), its fit holds the phase over the whole record, and the
/// inertia comes back within 5 %.
#[test]
fn seventeen_percent_more_inertia_is_found_though_the_baseline_drifts_by_periods() {
    use pendulum::diagnose::Hypothesis;
    use pendulum::model::{Effects, Params};
    let plate = Params { interaction_c: 0.5, ..Params::default() };
    let added = 0.17 * plate.plate_inertia_kgm2();
    let truth = Params { effects: Effects { added_inertia_kgm2: added, ..Effects::default() }, ..plate.clone() };
    let m = noisy_record(&truth, 0.6, 100.0);
    let d = diagnose(&m, &plate, &DiagnoseOptions { no_forecast: true, no_limits: true, ..DiagnoseOptions::default() }).unwrap();
    eprintln!("{}", d.to_text());
    // The case as claimed: the paper's model, C fitted, loses the phase by more than a period.
    assert!(!d.baseline.phase.passed && d.baseline.phase.max_error_periods > 1.0, "{}", d.baseline.phase.summary);
    let inertia = Hypothesis::One(Effect::AddedInertia);
    assert!(d.verdict.class.contains(&inertia), "{}", d.verdict.summary);
    let fit = d.effects.iter().find(|e| e.effect == inertia).unwrap();
    assert!(fit.phase_locked, "the added inertia's fit holds the phase");
    let value = fit.params.iter().find(|p| p.name == Effect::AddedInertia.param_name()).unwrap().value;
    assert!((value / added - 1.0).abs() < 0.05, "ΔJ {value} against {added}");
}

/// A heavy plate (20 × the paper's mass, released from 80°, 300 s: some 280 periods) in which the
/// paper's model drifts by tens of periods: with 50 % more inertia the baseline, C fitted, ends
/// more than 30 periods off, yet the growing windows bring the hypothesis that holds the truth
/// into its basin: its fit holds the phase over the whole record and returns ΔJ within 1 %,
/// and the verdict's class holds it.
#[test]
fn a_baseline_tens_of_periods_off_loses_no_hypothesis() {
    use pendulum::diagnose::Hypothesis;
    use pendulum::model::{Effects, Params};
    let heavy = Params { interaction_c: 0.5, mass_kg: 20.0 * Params::default().mass_kg, ..Params::default() };
    let added = 0.5 * heavy.plate_inertia_kgm2();
    let truth = Params { effects: Effects { added_inertia_kgm2: added, ..Effects::default() }, ..heavy.clone() };
    let m = noisy_record(&truth, 1.4, 300.0);
    let d = diagnose(&m, &heavy, &DiagnoseOptions { no_forecast: true, no_limits: true, ..DiagnoseOptions::default() }).unwrap();
    assert!(!d.baseline.phase.passed && d.baseline.phase.max_error_periods > 30.0, "{}", d.baseline.phase.summary);
    let inertia = Hypothesis::One(Effect::AddedInertia);
    assert!(d.verdict.class.contains(&inertia), "{}", d.verdict.summary);
    let fit = d.effects.iter().find(|e| e.effect == inertia).unwrap();
    assert!(fit.phase_locked, "the added inertia's fit holds the phase");
    let value = fit.params.iter().find(|p| p.name == Effect::AddedInertia.param_name()).unwrap().value;
    assert!((value / added - 1.0).abs() < 0.01, "ΔJ {value} against {added}");
}

/// Dry friction that brings a long swing to rest (the heavy plate from 80°, τ_f = 1e-3 N·m: at
/// rest after about 135 s of a 300 s record), in plate and in lumped mode. The swing goes on
/// below the crossing band for some periods before friction holds it; the rest is found there
/// and cut (with one period of it kept), and the verdict is the friction, at its value. (Before
/// the rest was found below the band, the 165 s of rest were fitted, the friction fit stalled on
/// where the swing stops, and a pair with a draft of nothing won at P = 0.98.)
#[test]
fn dry_friction_that_brings_a_long_swing_to_rest_is_found_at_its_value() {
    use pendulum::diagnose::Hypothesis;
    use pendulum::model::{Effects, Params};
    let heavy = Params { interaction_c: 0.5, mass_kg: 20.0 * Params::default().mass_kg, ..Params::default() };
    let tau = 1e-3;
    let truth = Params { effects: Effects { coulomb_friction_nm: tau, ..Effects::default() }, ..heavy.clone() };
    let m = noisy_record(&truth, 1.4, 300.0);
    for lumped in [false, true] {
        let d = diagnose(&m, &heavy, &DiagnoseOptions { no_forecast: true, no_limits: true, lumped, ..DiagnoseOptions::default() }).unwrap();
        let end = d.free_decay_end.as_ref().expect("the rest is cut");
        assert!(end.why.contains("at rest") && (128.0..142.0).contains(&end.t_s), "lumped {lumped}: {end:?}");
        let friction = Hypothesis::One(Effect::CoulombFriction);
        assert_eq!(d.verdict.class[0], friction, "lumped {lumped}: {}", d.verdict.summary);
        assert!(d.verdict.probability >= 0.9, "lumped {lumped}: {}", d.verdict.summary);
        let fit = d.effects.iter().find(|e| e.effect == friction).unwrap();
        let value = fit.params.iter().find(|p| p.name == Effect::CoulombFriction.param_name()).unwrap().value;
        assert!((value / tau - 1.0).abs() < 0.02, "lumped {lumped}: τ_f {value} against {tau}");
    }
}

/// A record of `truth` released at rest from `phi0_rad`, every 20 ms for `t_end_s`, with 0.1° of
/// white noise (seed 7).
fn noisy_record(truth: &pendulum::model::Params, phi0_rad: f64, t_end_s: f64) -> pendulum::data::Measurement {
    use pendulum::sim::{SimOptions, simulate};
    let init = pendulum::model::Initial { phi_rad: phi0_rad, omega_rad_s: 0.0 };
    let tr = simulate(truth, &init, &SimOptions { t_end_s, dt_out_s: 0.02, rtol: 1e-11, ..SimOptions::default() }).unwrap();
    let mut phi = tr.phi_rad.clone();
    blind::add_noise(&mut phi, 0.1f64.to_radians(), 7);
    pendulum::data::Measurement { t_s: tr.t_s.clone(), phi_rad: phi, ..Default::default() }
}
