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
    let count = 4 * (Effect::ALL.len() + 1);
    let report = blind::run(20261213, count, &now, |_, _| {});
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
            ["angle_offset", "viscous_damping", "coulomb_friction", "background_draft"].contains(&r.case.truth.effect.as_str())
                && r.correct
                && r.ambiguous_with.is_empty()
        })
        .count();
    assert!(alone >= 8, "only {alone} of 16 separable cases named alone");
}

#[test]
fn the_generator_cycles_through_none_and_all_effects() {
    let cycle = Effect::ALL.len() + 1;
    let effects: Vec<Option<Effect>> = (0..cycle).map(effect_for).collect();
    assert_eq!(effects[0], None);
    for e in pendulum::diagnose::candidates(false) {
        assert!(effects.contains(&Some(e)));
    }
    for (i, e) in effects.iter().enumerate() {
        assert_eq!(blind::generate(1, i).truth.effect, e.map_or("none", Effect::name));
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
    assert_eq!(effects.len(), Effect::ALL.len());
    for e in effects {
        assert!(e["effect"].is_string() && e["rms_deg"].is_number() && e["delta_bic"].is_number() && e["params"].is_array());
        assert!(e["forecast_rms_deg"].is_number(), "forecast computed");
    }
    let verdict = &v["verdict"];
    assert_eq!(verdict["effect"], "angle_offset");
    assert!(verdict["ambiguous_with"].is_array() && verdict["rms_deg"].is_number() && verdict["shrink_pct"].as_f64().unwrap() > 10.0);
}

/// A record of the paper's own model: the verdict is `none`, and it says why.
#[test]
fn a_clean_record_gets_none() {
    let case = blind::generate(3, 0);
    assert_eq!(case.truth.effect, "none");
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &case.geometry, &DiagnoseOptions::default()).unwrap();
    assert_eq!(d.verdict.effect, "none", "{}", d.to_text());
    assert!(d.verdict.summary.contains("already fits"), "{}", d.verdict.summary);
    // The fitted C is the true one within 3σ.
    assert!((d.baseline.c - case.interaction_c).abs() < 3.0 * d.baseline.c_sigma + 0.01, "{} ± {} vs {}", d.baseline.c, d.baseline.c_sigma, case.interaction_c);
}

/// Added inertia and a clock error are the same thing when C is fitted: they must come out tied,
/// with a measurement that would separate them.
#[test]
fn added_inertia_and_time_scale_are_reported_as_tied() {
    let case = blind::generate(20261213, 4);
    assert_eq!(case.truth.effect, "added_inertia");
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &case.geometry, &DiagnoseOptions { no_forecast: true, ..DiagnoseOptions::default() }).unwrap();
    let v = &d.verdict;
    let set: Vec<&str> = std::iter::once(v.effect.as_str()).chain(v.ambiguous_with.iter().map(|s| s.as_str())).collect();
    assert!(set.contains(&"added_inertia") && set.contains(&"time_scale"), "{set:?}");
    assert!(v.separate_by.is_some());
}

/// A drifting sensor zero: the blind generator's zero_drift case is diagnosed as such, its rate
/// comes back, and the gap map sees the centre trend.
#[test]
fn a_drifting_zero_is_diagnosed_as_zero_drift() {
    let index = (0..).find(|&i| effect_for(i) == Some(Effect::ZeroDrift)).unwrap();
    let case = blind::generate(20261213, index);
    assert_eq!(case.truth.effect, "zero_drift");
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &case.geometry, &DiagnoseOptions { no_forecast: true, ..DiagnoseOptions::default() }).unwrap();
    let text = d.to_text();
    eprintln!("{text}");
    assert_eq!(d.verdict.effect, "zero_drift", "{text}");
    let fitted = d.effects.iter().find(|e| e.effect == "zero_drift").and_then(|e| e.params.iter().find(|p| p.name == "zero_drift_rad_s")).unwrap();
    assert!((fitted.value / case.truth.value - 1.0).abs() < 0.3, "{} vs {}", fitted.value, case.truth.value);
    let trend_true = case.truth.value.to_degrees() * 60.0;
    assert!(d.gap.offset_trend_deg_per_min.signum() == trend_true.signum(), "{} vs {trend_true} °/min", d.gap.offset_trend_deg_per_min);
    assert!(d.gap.summary.contains("drifting"), "{}", d.gap.summary);
}
