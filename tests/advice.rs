//! The measurement that would settle a tie (`verdict.advice`), checked on blind cases.

use pendulum::data::{ImportOptions, import_csv};
use pendulum::diagnose::{DiagnoseOptions, Diagnosis, blind, diagnose};

fn diagnosed(case: &blind::Case) -> Diagnosis {
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    diagnose(&m, &case.geometry, &DiagnoseOptions { no_forecast: true, no_limits: true, ..DiagnoseOptions::default() }).unwrap()
}

/// Followed, the best experiment resolves the tie it was expected to separate (ΔBIC ≥ 10) in
/// ≥ 80 % of the trials: 100 cases of the classic series, each tie's best experiment followed by
/// making the case again under it and diagnosing the new record alone. Measured: see
/// docs/diagnosis.md, "The measurement that would settle a tie".
#[test]
fn followed_advice_resolves_ties() {
    let start = std::time::Instant::now();
    let now = move || start.elapsed().as_secs_f64() * 1e3;
    let proof = blind::advice_proof(1, 100, false, &now, |_, _| {});
    assert!(proof.expected_to_settle >= 5, "{}", proof.to_text());
    assert!(proof.resolved >= 0.8, "{}", proof.to_text());
    assert!(proof.trials.len() * 10 >= proof.tied_pairs * 9, "nearly every tie has advice to follow: {} of {}", proof.trials.len(), proof.tied_pairs);
}

/// The advice of a tie: every candidate experiment once, best first, each with the ΔBIC against
/// every tied rival and the smallest as its own; and where two tied effects are the same model
/// (with C fitted, an added inertia is exactly a slower clock), no experiment separates them
/// (expected ΔBIC within 2 of 0), which a diagnosis of one record cannot do either.
#[test]
fn advice_is_ranked_and_exact_twins_stay_tied() {
    let mut checked_twins = false;
    let mut checked_any = false;
    for index in 0..60 {
        let case = blind::generate(1, index);
        let d = diagnosed(&case);
        let v = &d.verdict;
        if v.ambiguous_with.is_empty() || v.combined_with.is_some() {
            assert!(v.advice.is_empty(), "case {index}: advice without twins (or for a pair)");
            continue;
        }
        checked_any = true;
        assert!(!v.advice.is_empty(), "case {index}: a tie without advice");
        let kinds: Vec<String> = v.advice.iter().map(|a| format!("{:?}", a.change).split([' ', '{']).next().unwrap_or("").to_string()).collect();
        let mut unique = kinds.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), kinds.len(), "each experiment once: {kinds:?}");
        for w in v.advice.windows(2) {
            assert!(w[0].delta_bic >= w[1].delta_bic, "best first");
        }
        for a in &v.advice {
            assert_eq!(a.against.len(), v.ambiguous_with.len());
            let min = a.against.iter().map(|s| s.delta_bic).fold(f64::INFINITY, f64::min);
            assert_eq!(a.delta_bic, min, "the smallest separation is the advice's");
        }
        use pendulum::model::Effect::{AddedInertia, TimeScale};
        let main = if v.effect.contains(TimeScale) {
            Some(TimeScale)
        } else if v.effect.contains(AddedInertia) {
            Some(AddedInertia)
        } else {
            None
        };
        if let Some(main) = main.filter(|_| v.names(TimeScale) && v.names(AddedInertia)) {
            let twin = if main == TimeScale { AddedInertia } else { TimeScale };
            for a in &v.advice {
                let s = a.against.iter().find(|s| s.effect == twin).unwrap();
                assert!(s.delta_bic.abs() < 2.0, "case {index}: {} separates the exact twins by {:.1}", a.experiment, s.delta_bic);
            }
            checked_twins = true;
        }
        let json = serde_json::to_value(&d).unwrap();
        let first = &json["verdict"]["advice"][0];
        assert!(first["experiment"].is_string() && first["delta_bic"].is_number(), "{first}");
    }
    assert!(checked_any && checked_twins, "no tie, or no time_scale/added_inertia tie, in the first 60 cases");
}
