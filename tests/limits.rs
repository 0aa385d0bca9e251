//! Detection limits: what a record rules out (`Diagnosis::limits`), against an analytic answer
//! and on blind records with the effect injected at twice and half the stated limit.

use pendulum::data::{ImportOptions, import_csv};
use pendulum::diagnose::{CLAIM_DELTA_BIC, DiagnoseOptions, blind, diagnose};
use pendulum::model::{Effect, Initial, Params};
use pendulum::sim::{SimOptions, simulate};

/// A clean record of the paper's plate with white noise of `noise_deg`: (CSV, geometry).
fn clean_record(noise_deg: f64, rate_hz: f64, periods: f64) -> (String, Params) {
    let p = Params { interaction_c: 0.4, ..Params::default() };
    let t_end = periods * p.small_angle_period_s();
    let tr = simulate(
        &p,
        &Initial { phi_rad: 0.5, omega_rad_s: 0.0 },
        &SimOptions { t_end_s: t_end, dt_out_s: 1.0 / rate_hz, rtol: 1e-11, ..SimOptions::default() },
    )
    .unwrap();
    let mut phi: Vec<f64> = tr.phi_rad.iter().map(|x| x.to_degrees()).collect();
    blind::add_noise(&mut phi, noise_deg, 7);
    let mut csv = String::from("t_s,phi_deg\n");
    for (t, x) in tr.t_s.iter().zip(&phi) {
        csv.push_str(&format!("{t:.6},{x:.6}\n"));
    }
    (csv, Params { interaction_c: 0.25, ..p })
}

/// An angle offset is exactly linear: its limit has a closed form. With white noise σ over n
/// samples, the offset column (a constant) is almost orthogonal to the baseline's oscillating
/// columns, so the claim threshold ΔBIC = −10 is reached at an offset m* = σ·√((10 + ln n_eff)/
/// n_eff) in the record; the limit adds the record's own unclaimed offset reading |δ̂| (the search
/// goes against it). The limit must match within 10 %, converge, and sit at the threshold.
#[test]
fn angle_offset_limit_matches_the_closed_form() {
    let noise_deg = 0.2;
    let (csv, geometry) = clean_record(noise_deg, 100.0, 10.0);
    let m = import_csv(csv.as_bytes(), &ImportOptions::default()).unwrap();
    let d = diagnose(&m, &geometry, &DiagnoseOptions { no_forecast: true, ..DiagnoseOptions::default() }).unwrap();
    assert_eq!(d.verdict.effect.to_string(), "none", "{}", d.verdict.summary);
    // A `none` verdict rules out every candidate it tried and every sensor term it did not keep.
    let sensor_terms = Effect::ALL.iter().filter(|e| e.info().sensor == Some(pendulum::model::Observable::Angle)).count();
    assert!(d.verdict.sensor.is_empty(), "{:?}", d.verdict.sensor);
    assert_eq!(d.limits.len(), d.effects.len() + sensor_terms);
    let l = d.limits.iter().find(|l| l.effect == Effect::AngleOffset).expect("an angle-offset limit");
    assert!(l.converged, "{l:?}");
    assert!((l.delta_bic_at_limit - CLAIM_DELTA_BIC).abs() < 2.5, "ΔBIC at the limit {}", l.delta_bic_at_limit);
    let sigma = d.noise_deg.to_radians();
    let m_star = sigma * ((10.0 + d.n_eff.ln()) / d.n_eff).sqrt();
    // The record's own offset reading: the mean of the baseline's residual (the offset column
    // is nearly orthogonal to the oscillating ones).
    let c = &d.curves;
    let delta_hat = c.data_rad.iter().zip(&c.baseline_rad).map(|(x, m)| x - m).sum::<f64>() / c.data_rad.len() as f64;
    let expected = m_star + delta_hat.abs();
    let got = l.magnitude.unwrap();
    assert!((got / expected - 1.0).abs() < 0.1, "limit {got:.3e} rad, closed form {expected:.3e} rad (m* {m_star:.3e}, δ̂ {delta_hat:.3e})");
    assert!(l.words.starts_with("no sensor angle offset δ above ") && l.words.contains("° of sensor zero"), "{}", l.words);
    // Against its own ê, so the direction is the opposite of the record's reading.
    assert_eq!(l.direction, if delta_hat > 0.0 { -1.0 } else { 1.0 });
    // Every limit is a positive magnitude in its SI unit, or says why there is none.
    for l in &d.limits {
        match l.magnitude {
            Some(m) => assert!(m > 0.0 && m.is_finite(), "{l:?}"),
            None => assert!(l.words.contains(':'), "{l:?}"),
        }
    }
    // JSON contract: limits: [{effect, magnitude, unit, words}].
    let v = serde_json::to_value(&d).unwrap();
    let first = &v["limits"][0];
    for key in ["effect", "magnitude", "unit", "words"] {
        assert!(!first[key].is_null(), "limits[0].{key} missing: {first}");
    }
    assert!(d.to_text().contains("What this record rules out: the smallest magnitude"), "{}", d.to_text());
}

/// Dry friction, friction-like: more noise, a higher limit. The claim is made on the residual
/// plus the model discrepancy (a fixed share of the swing), so the limit grows as
/// √(noise² + discrepancy²): the same record at four times the noise must give a limit larger by
/// that factor, within 25 % (the refits differ).
#[test]
fn friction_limit_scales_with_the_noise() {
    let limit = |noise: f64| {
        let (csv, geometry) = clean_record(noise, 100.0, 10.0);
        let m = import_csv(csv.as_bytes(), &ImportOptions::default()).unwrap();
        let d = diagnose(&m, &geometry, &DiagnoseOptions { no_forecast: true, ..DiagnoseOptions::default() }).unwrap();
        assert_eq!(d.verdict.effect.to_string(), "none", "{}", d.verdict.summary);
        let l = d.limits.iter().find(|l| l.effect == Effect::CoulombFriction).and_then(|l| l.magnitude).expect("a friction limit");
        (l, d.noise_deg.hypot(d.discrepancy_deg))
    };
    let ((a, sa), (b, sb)) = (limit(0.05), limit(0.2));
    assert!(sb / sa > 1.5, "the noise must matter: {sa:.3}° and {sb:.3}°");
    assert!((b / a / (sb / sa) - 1.0).abs() < 0.25, "friction limits {a:.3e} and {b:.3e} N·m at a scale of {sa:.3}° and {sb:.3}°");
}

/// The proof: realistic blind records without a hidden effect; every limit a `none` verdict
/// states, injected into the same record at twice the limit, is found in ≥ 90 % of the trials,
/// and at half the limit in ≤ 20 %. Measured (`pendulum blind --limits --seed 1 --count 30`): see
/// docs/diagnosis.md, "What a record rules out".
#[test]
fn limits_hold_on_blind_records() {
    let start = std::time::Instant::now();
    let now = move || start.elapsed().as_secs_f64() * 1e3;
    let proof = blind::limits_proof(1, 8, &now, |_, _| {});
    assert!(proof.trials.len() >= 40, "{} trials\n{}", proof.trials.len(), proof.to_text());
    assert!(proof.found_at_double >= 0.9, "{}", proof.to_text());
    assert!(proof.found_at_half <= 0.2, "{}", proof.to_text());
}
