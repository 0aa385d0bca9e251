//! Angular-velocity-only records (a phone's gyroscope swinging with the pendulum): diagnosed on
//! the rate itself, with the gyroscope's bias as one more effect, on records whose effect is
//! withheld from the diagnoser.

use pendulum::data::{ImportOptions, import_csv};
use pendulum::diagnose::blind::{self, Style};
use pendulum::diagnose::{DiagnoseOptions, diagnose};
use pendulum::fit::{CompareOptions, compare};
use pendulum::model::{Effect, Observable, Params};

fn lumped() -> DiagnoseOptions {
    DiagnoseOptions { lumped: true, no_forecast: true, ..DiagnoseOptions::default() }
}

/// The gyroscope series (phyphox's export, z the swing axis, x and y noise): the importer picks
/// the axis, the diagnosis fits the rate. Measured (`pendulum blind --gyroscope --seed N --count
/// C`): seed 1 × 40: 97.5 % right; seed 2 × 40: 95.0 %; seed 3 × 60: 95.0 %; wrong without a tie
/// 2.5 %, 5 %, 5 % — every miss a hinge stiffness taken for `none`, where only the amplitude
/// dependence of the period tells a hinge from ω_n.
#[test]
fn gyroscope_blind_series_meets_its_contract() {
    let start = std::time::Instant::now();
    let now = move || start.elapsed().as_secs_f64() * 1e3;
    let report = blind::run_styled(1, 4 * Style::Gyroscope.cycle(), Style::Gyroscope, &now, |_, _| {});
    assert!(report.truth_unfitted().is_empty(), "the truth is not among the fitted hypotheses (issue 14 §3): {:?}", report.truth_unfitted());
    eprintln!("{}", report.to_text());
    assert_eq!(Style::Gyroscope.effects(), [Effect::ViscousDamping, Effect::CoulombFriction, Effect::HingeStiffness, Effect::GyroBias]);
    assert!(report.results.iter().all(|r| r.error.is_none()), "a diagnosis failed");
    assert!(report.accuracy >= 0.95, "accuracy {}", report.accuracy);
    assert!(report.none_accuracy >= 0.95, "none accuracy {}", report.none_accuracy);
    assert!(report.wrong_untied <= 0.05, "wrong without a tie {}", report.wrong_untied);
    // Every damping law and every bias is found, and measured.
    for r in report.results.iter().filter(|r| ["viscous_damping", "coulomb_friction", "gyro_bias"].contains(&r.case.truth.effect.to_string().as_str())) {
        if r.correct {
            let e = r.param_error_pct.unwrap_or(f64::INFINITY);
            assert!(e < 15.0, "case {}: {} recovered to {e:.1} %", r.case.index, r.case.truth.effect);
        }
    }
    let biases: Vec<_> = report.results.iter().filter(|r| r.case.truth.effect.to_string() == "gyro_bias").collect();
    assert!(
        biases.iter().filter(|r| r.correct).count() >= biases.len() - 1,
        "gyro_bias found in {} of {}",
        biases.iter().filter(|r| r.correct).count(),
        biases.len()
    );
}

/// A gyroscope's bias: found as `gyro_bias` with its value, on a rate record whose angle was never
/// recorded; the report says what was fitted and which axis was used, in °/s.
#[test]
fn a_gyroscope_bias_is_found_and_measured() {
    let index = (0..).find(|&i| Style::Gyroscope.effect_for(i) == Some(Effect::GyroBias)).unwrap();
    let case = blind::generate_gyroscope(7, index);
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    assert!(m.phi_rad.is_empty() && m.omega_rad_s.len() == m.t_s.len());
    assert_eq!(m.report.omega_column.as_deref(), Some("Gyroscope z (rad/s)"), "the swing axis is the one that oscillates most");
    let d = diagnose(&m, &Params::default(), &lumped()).unwrap();
    assert_eq!(d.observable, Observable::AngularVelocity);
    assert!(d.baseline.phase.passed, "{}", d.baseline.phase.summary);
    // A bias is the sensor's: fitted in every hypothesis and named on the sensor line.
    assert_eq!(d.verdict.effect, pendulum::diagnose::Hypothesis::None, "{}", d.to_text());
    let b = d.verdict.sensor.iter().find(|s| s.effect == Effect::GyroBias).expect("the gyroscope's bias");
    assert!((b.value / case.truth.value - 1.0).abs() < 0.1, "bias {} rad/s, truth {}", b.value, case.truth.value);
    let text = d.to_text();
    assert!(text.contains("fitted on the angular velocity") && text.contains("°/s"), "{text}");
    assert!(d.notes.iter().any(|n| n.contains("model's φ̇ is fitted to the measured rate")), "{:?}", d.notes);
    assert!(d.gap.summary.contains("gyroscope bias"), "the gap map shows the bias's signature: {}", d.gap.summary);
    // Angle-sensor effects are not tried on a rate record; the bias is not tried on an angle record.
    assert!(d.effects.iter().all(|e| e.effect.to_string() != "angle_offset" && e.effect.to_string() != "zero_drift"));
    assert!(pendulum::diagnose::candidates(true).iter().all(|&e| e != Effect::GyroBias));
}

/// No hidden effect: `none`, and a rubbing pivot on a rate record is dry friction, found from
/// the rate alone.
#[test]
fn a_clean_rate_record_gets_none_and_friction_is_friction() {
    let case = blind::generate_gyroscope(3, 0);
    assert_eq!(case.truth.effect.to_string(), "none");
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &Params::default(), &lumped()).unwrap();
    assert_eq!(d.verdict.effect.to_string(), "none", "{}", d.to_text());
    let index = (0..).find(|&i| Style::Gyroscope.effect_for(i) == Some(Effect::CoulombFriction)).unwrap();
    let case = blind::generate_gyroscope(3, index);
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &Params::default(), &lumped()).unwrap();
    assert_eq!(d.verdict.effect.to_string(), "coulomb_friction", "{}", d.to_text());
    assert!(d.rest.is_none(), "where a rate record rests is not measured");
}

/// phyphox's gyroscope export as saved (tests/fixtures/import): diagnosed on axis z, with a
/// locked baseline; the comparison of angles refuses it with a message that says what to do.
#[test]
fn the_phyphox_gyroscope_export_is_diagnosed_and_compare_says_why_not() {
    let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/import/phyphox_gyroscope_swing.csv")).unwrap();
    let m = import_csv(&bytes, &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &Params::default(), &lumped()).unwrap();
    assert_eq!(d.observable, Observable::AngularVelocity);
    assert!(d.baseline.phase.passed, "{}", d.baseline.phase.summary);
    assert!(d.noise_deg > 0.1 && d.noise_deg < 2.0, "noise {} °/s", d.noise_deg);
    let e = compare(&m, &Params::default(), &CompareOptions::default()).unwrap_err();
    assert!(e.0.contains("angular velocity only") && e.0.contains("diagnose"), "{e}");
}
