//! Multiple shooting (`fit::shooting`): known answers where single shooting from the same start
//! loses the phase, continuity at the solution, the sensor's terms counted from the record's
//! start, lumped mode with a hinge (the fit's changed coordinates), and a gyroscope record.

use pendulum::diagnose::blind;
use pendulum::fit::lm::LmOptions;
use pendulum::fit::robust::{phase_check, swing_start};
use pendulum::fit::shooting::fit_shooting;
use pendulum::fit::{Free, Prepared, Setup, fit_with, initial_state, prepare};
use pendulum::model::{Effect, Effects, Initial, Params};
use pendulum::sim::{SimOptions, simulate};

/// `truth` released at rest from `phi0_rad`, every 20 ms for `t_end_s`, 0.1° of white noise on
/// the angle (or, `rate`, only φ̇ recorded, with 0.01 rad/s of noise).
fn record(truth: &Params, phi0_rad: f64, t_end_s: f64, rate: bool) -> pendulum::data::Measurement {
    let init = Initial { phi_rad: phi0_rad, omega_rad_s: 0.0 };
    let tr = simulate(truth, &init, &SimOptions { t_end_s, dt_out_s: 0.02, rtol: 1e-11, ..SimOptions::default() }).unwrap();
    let (mut phi, mut w) = (tr.phi_rad.clone(), tr.omega_rad_s.clone());
    blind::add_noise(&mut phi, 0.1f64.to_radians(), 7);
    blind::add_noise(&mut w, 0.01, 8);
    if rate {
        pendulum::data::Measurement { t_s: tr.t_s.clone(), omega_rad_s: w, ..Default::default() }
    } else {
        pendulum::data::Measurement { t_s: tr.t_s.clone(), phi_rad: phi, ..Default::default() }
    }
}

/// The paper's plate 20 × as heavy (a light decay over hundreds of periods).
fn heavy() -> Params {
    Params { interaction_c: 0.5, mass_kg: 20.0 * Params::default().mass_kg, ..Params::default() }
}

fn plate_start(data: &Prepared, params: &Params, effect: Effect) -> Setup {
    let mut s = Setup::plate(params, initial_state(data), data.t_start_s);
    s.set(Free::Effect(effect), effect.info().neutral);
    s
}

fn period(data: &Prepared) -> f64 {
    swing_start(data).unwrap().first_period_s
}

/// The joined segments are the polished fit's trajectory (the same RSS within 2 %: a boundary
/// sample counted twice, or a sensor term counted from a segment's start, would break it), and
/// the joint fit ended on a tolerance.
fn joined(shot: &pendulum::fit::shooting::Shot) {
    assert!((shot.shooting_rss / shot.fit.rss - 1.0).abs() < 0.02, "joined {} against polished {}", shot.shooting_rss, shot.fit.rss);
    assert!(shot.converged, "the joint fit ran out of iterations ({})", shot.iterations);
}

/// 50 % added inertia over 300 s (about 280 periods; the period 22 % longer than the start
/// model's): single shooting from the paper's model falls into a minimum many cycles off, multiple
/// shooting from the same start returns ΔJ within 0.1 %, holds the phase, and joins its segments
/// to far below the noise.
#[test]
fn a_period_a_fifth_off_is_found_where_single_shooting_is_lost() {
    let base = heavy();
    let added = 0.5 * base.plate_inertia_kgm2();
    let truth = Params { effects: Effects { added_inertia_kgm2: added, ..Effects::default() }, ..base.clone() };
    let data = prepare(&record(&truth, 1.4, 300.0, false), None).unwrap();
    let s = plate_start(&data, &base, Effect::AddedInertia);
    let free = [Free::Phi0, Free::Omega0, Free::InteractionC, Free::Effect(Effect::AddedInertia)];
    let single = fit_with(&data, &s, &free, &LmOptions::default()).unwrap();
    assert!(single.rms_rad.to_degrees() > 5.0, "single shooting was expected to lose the phase: {:.3}°", single.rms_rad.to_degrees());
    let shot = fit_shooting(&data, &s, &free, period(&data), &LmOptions::default()).unwrap();
    let dj = shot.fit.setup.params.effects.added_inertia_kgm2;
    assert!((dj / added - 1.0).abs() < 1e-3, "ΔJ {dj} against {added}");
    assert!(shot.fit.rms_rad.to_degrees() < 0.11, "RMS {:.4}° (noise 0.1°)", shot.fit.rms_rad.to_degrees());
    assert!(phase_check(&data, &shot.fit.model_observed, period(&data)).passed);
    assert!(shot.segments > 100 && shot.max_defect_rad < 0.05 * data.noise_rad, "{} segments, defect {:e} rad", shot.segments, shot.max_defect_rad);
    joined(&shot);
}

/// The sensor's terms run outside the segments and count from the record's start: a zero that
/// drifts 0.5° a minute and sits 1° off, with viscous damping, all fitted from nothing.
#[test]
fn a_drifting_zero_is_counted_from_the_records_start() {
    let base = heavy();
    let (offset, drift) = (1f64.to_radians(), 0.5f64.to_radians() / 60.0);
    let beta = 2e-4;
    let truth =
        Params { effects: Effects { angle_offset_rad: offset, zero_drift_rad_s: drift, viscous_damping_nms: beta, ..Effects::default() }, ..base.clone() };
    let data = prepare(&record(&truth, 0.8, 120.0, false), None).unwrap();
    let mut s = plate_start(&data, &base, Effect::ViscousDamping);
    s.set(Free::Effect(Effect::AngleOffset), 0.0);
    s.set(Free::Effect(Effect::ZeroDrift), 0.0);
    let free = [
        Free::Phi0,
        Free::Omega0,
        Free::InteractionC,
        Free::Effect(Effect::ViscousDamping),
        Free::Effect(Effect::AngleOffset),
        Free::Effect(Effect::ZeroDrift),
    ];
    let shot = fit_shooting(&data, &s, &free, period(&data), &LmOptions::default()).unwrap();
    let fx = &shot.fit.setup.params.effects;
    let t0 = data.t_start_s;
    // The release is found a little after t = 0: the offset is read at the model's start.
    let offset_at_start = offset + drift * t0;
    assert!(
        (fx.angle_offset_rad - offset_at_start).abs() < 0.02f64.to_radians(),
        "offset {}° against {}°",
        fx.angle_offset_rad.to_degrees(),
        offset_at_start.to_degrees()
    );
    assert!((fx.zero_drift_rad_s / drift - 1.0).abs() < 0.05, "drift {} against {drift}", fx.zero_drift_rad_s);
    assert!((fx.viscous_damping_nms / beta - 1.0).abs() < 0.05, "β {} against {beta}", fx.viscous_damping_nms);
    assert!(shot.max_defect_rad < 0.05 * data.noise_rad, "defect {:e}", shot.max_defect_rad);
    joined(&shot);
}

/// Lumped mode, where ω_n and a hinge stiffness are fitted in changed coordinates (the small-angle
/// frequency and the hinge's share): from a natural frequency 8 % off and no hinge, over 200 s.
#[test]
fn a_lumped_hinge_from_a_period_well_off() {
    let base = heavy();
    let kg = 0.5 * base.mass_kg * base.gravity_m_s2 * base.length_m;
    let truth = Params { effects: Effects { hinge_stiffness_nm_per_rad: 0.15 * kg, ..Effects::default() }, ..base.clone() };
    let data = prepare(&record(&truth, 1.2, 200.0, false), None).unwrap();
    let omega_n = (kg / base.plate_inertia_kgm2()).sqrt();
    let mut s = Setup::lumped(0.92 * omega_n, 0.01, initial_state(&data), data.t_start_s);
    s.set(Free::Effect(Effect::HingeStiffness), 0.0);
    let free = [Free::Phi0, Free::Omega0, Free::NaturalFreq, Free::DragFactor, Free::Effect(Effect::HingeStiffness)];
    let shot = fit_shooting(&data, &s, &free, period(&data), &LmOptions::default()).unwrap();
    assert!(shot.fit.rms_rad.to_degrees() < 0.12, "RMS {:.4}°", shot.fit.rms_rad.to_degrees());
    assert!(phase_check(&data, &shot.fit.model_observed, period(&data)).passed);
    let share = shot.fit.setup.params.effects.hinge_stiffness_nm_per_rad / shot.fit.setup.gravity_stiffness();
    assert!((share - 0.15).abs() < 0.02, "hinge share {share}");
    joined(&shot);
}

/// A gyroscope record (only φ̇): the rate is fitted, the states come from the rate and its
/// analysis angle.
#[test]
fn a_gyroscope_record_is_fitted_on_its_rate() {
    let base = heavy();
    let added = 0.2 * base.plate_inertia_kgm2();
    let truth = Params { effects: Effects { added_inertia_kgm2: added, ..Effects::default() }, ..base.clone() };
    let data = prepare(&record(&truth, 1.0, 150.0, true), None).unwrap();
    let s = plate_start(&data, &base, Effect::AddedInertia);
    let free = [Free::Phi0, Free::Omega0, Free::InteractionC, Free::Effect(Effect::AddedInertia)];
    let shot = fit_shooting(&data, &s, &free, period(&data), &LmOptions::default()).unwrap();
    let dj = shot.fit.setup.params.effects.added_inertia_kgm2;
    assert!((dj / added - 1.0).abs() < 0.01, "ΔJ {dj} against {added}");
    assert!(shot.fit.rms_rad < 1.1 * 0.01, "RMS {} rad/s", shot.fit.rms_rad);
    joined(&shot);
}

/// A conical swing whose plane turns by about 70° over 200 s, with a period 9 % longer than the
/// start model's (20 % added inertia), fitted from a planar swing of the paper's plate: each
/// segment is seen with the turn of all the segments before it (the camera's turn is carried
/// across the joints), and σ, ΔJ and the phase are found where single shooting from the same start
/// ends 11.7° RMS off.
#[test]
fn a_conical_swing_is_seen_with_the_turn_carried_across_segments() {
    let base = heavy();
    let (added, sigma) = (0.2 * base.plate_inertia_kgm2(), 1e-5);
    let truth = Params { effects: Effects { added_inertia_kgm2: added, conical_swing_ratio2: sigma, ..Effects::default() }, ..base.clone() };
    let data = prepare(&record(&truth, 1.0, 200.0, false), None).unwrap();
    let mut s = plate_start(&data, &base, Effect::AddedInertia);
    s.set(Free::Effect(Effect::ConicalSwing), 0.0);
    let free = [Free::Phi0, Free::Omega0, Free::InteractionC, Free::Effect(Effect::AddedInertia), Free::Effect(Effect::ConicalSwing)];
    let single = fit_with(&data, &s, &free, &LmOptions::default()).unwrap();
    assert!(single.rms_rad.to_degrees() > 1.0, "single shooting was expected to lose the phase: {:.3}°", single.rms_rad.to_degrees());
    let shot = fit_shooting(&data, &s, &free, period(&data), &LmOptions::default()).unwrap();
    let fx = &shot.fit.setup.params.effects;
    assert!((fx.added_inertia_kgm2 / added - 1.0).abs() < 0.01, "ΔJ {} against {added}", fx.added_inertia_kgm2);
    assert!((fx.conical_swing_ratio2 / sigma - 1.0).abs() < 0.05, "σ {} against {sigma}", fx.conical_swing_ratio2);
    assert!(shot.fit.rms_rad.to_degrees() < 0.11, "RMS {:.4}° (noise 0.1°)", shot.fit.rms_rad.to_degrees());
    assert!(phase_check(&data, &shot.fit.model_observed, period(&data)).passed);
    joined(&shot);
}

/// Case 1 of the misspecified series (seed 1: viscous damping seen through a conical start): its
/// pair viscous_damping + hinge_stiffness, fitted from its better single (viscous damping) only,
/// stopped 4.2 ΔBIC short of the optimum multiple shooting reaches, with the phase held; fitted
/// again from its other single (the hinge), it reaches it, and the audit finds no miss.
#[test]
fn a_pair_is_fitted_from_its_other_single_too() {
    use pendulum::data::{ImportOptions, import_csv};
    use pendulum::diagnose::audit::shooting_audit;
    use pendulum::diagnose::{DiagnoseOptions, Hypothesis};
    let case = pendulum::diagnose::misspec::generate(1, 1);
    let m = import_csv(case.case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let a =
        shooting_audit(&m, &Params::default(), &DiagnoseOptions { lumped: true, no_forecast: true, no_limits: true, ..DiagnoseOptions::default() }).unwrap();
    let text = a.to_text();
    assert!(a.missed().is_empty(), "{text}");
    let pair = a.rows.iter().find(|r| r.hypothesis == Hypothesis::pair(Effect::ViscousDamping, Effect::HingeStiffness)).expect("the pair fitted");
    let shot = pair.shooting.as_ref().expect("the pair audited");
    assert!(shot.gain_dbic.abs() < 1.0 && pair.phase_locked_diagnosis, "{text}");
}

/// What it cannot do is an error that says so, not a wrong fit.
#[test]
fn what_it_cannot_restart_is_refused_with_a_reason() {
    let data = prepare(&record(&heavy(), 1.0, 30.0, false), None).unwrap();
    let s = plate_start(&data, &heavy(), Effect::ConicalSwing);
    let e = fit_shooting(&data, &s, &[Free::InteractionC], period(&data), &LmOptions::default()).unwrap_err();
    assert!(e.0.contains("start state"), "{e}");
    let mut gusty = plate_start(&data, &heavy(), Effect::ViscousDamping);
    gusty.params.flow = pendulum::model::Flow::Harmonic { mean_m_s: 1.0, amp: 0.5, omega_rad_s: 1.0, phase_rad: 0.0 };
    let e = fit_shooting(&data, &gusty, &[Free::Phi0, Free::Omega0], period(&data), &LmOptions::default()).unwrap_err();
    assert!(e.0.contains("varies in time"), "{e}");
}

/// The multiple-shooting audit of a diagnosis (`diagnose::audit`), on 20 % added inertia over
/// 300 s (the baseline, C fitted, loses the phase in plate mode): in lumped mode every
/// hypothesis the diagnosis fitted is at the optimum multiple shooting reaches; in plate mode the
/// truth is, and where multiple shooting finds a better optimum within reach of the best
/// (a miss), the diagnosis' fit of that hypothesis has lost the phase, which its report says
/// (`phase_locked: false`), so no miss is silent.
#[test]
fn the_audit_finds_no_silent_miss() {
    use pendulum::diagnose::audit::shooting_audit;
    use pendulum::diagnose::{DiagnoseOptions, Hypothesis};
    let base = heavy();
    let truth = Params { effects: Effects { added_inertia_kgm2: 0.2 * base.plate_inertia_kgm2(), ..Effects::default() }, ..base.clone() };
    let m = record(&truth, 1.4, 300.0, false);
    for lumped in [true, false] {
        let a = shooting_audit(&m, &base, &DiagnoseOptions { lumped, no_forecast: true, no_limits: true, ..DiagnoseOptions::default() }).unwrap();
        let text = a.to_text();
        assert!(a.rows.len() >= if lumped { 11 } else { 29 }, "every hypothesis audited:\n{text}");
        let shot = |h: Hypothesis| a.rows.iter().find(|r| r.hypothesis == h).and_then(|r| r.shooting.as_ref().ok());
        if !lumped {
            let t = shot(Hypothesis::One(Effect::AddedInertia)).expect("the truth audited");
            assert!(t.gain_dbic.abs() < 2.0 && t.phase_locked, "{text}");
        }
        for r in &a.rows {
            if let Ok(s) = &r.shooting {
                assert!(!s.missed() || !r.phase_locked_diagnosis, "a silent miss: {}\n{text}", r.hypothesis);
                assert!(!lumped || !s.missed(), "lumped: {}\n{text}", r.hypothesis);
            }
        }
    }
}

/// The stress sweep of docs/diagnosis.md's audit table, a measurement rather than a check (run
/// it with `cargo test --release --test all -- --ignored --nocapture shooting::stress_sweep`): a plate
/// 20 × the paper's mass released from 80° for 300 s (some 280 periods) with 20 % and 50 % added
/// inertia, a hinge of 20 % of m·g·L/2, dry friction, viscous damping with a hinge; each
/// audited in plate and lumped mode. It prints every miss and every audit's counts, and holds
/// the claim the docs make of it: no miss could change which hypothesis leads. Each is a fit the
/// report marks as having lost the phase, or one that even at its multiple-shooting optimum
/// scores worse than the diagnosis' best (BIC on the audit's n_eff: n_eff·ln RSS + k·ln n_eff,
/// k its effects).
#[test]
#[ignore = "a measurement of a few minutes: docs/diagnosis.md's stress sweep"]
fn stress_sweep() {
    use pendulum::diagnose::DiagnoseOptions;
    use pendulum::diagnose::audit::shooting_audit;
    let base = heavy();
    let kg = 0.5 * base.mass_kg * base.gravity_m_s2 * base.length_m;
    let j = base.plate_inertia_kgm2();
    let cases = [
        ("20 % added inertia", Effects { added_inertia_kgm2: 0.2 * j, ..Effects::default() }),
        ("50 % added inertia", Effects { added_inertia_kgm2: 0.5 * j, ..Effects::default() }),
        ("hinge 20 % of m·g·L/2", Effects { hinge_stiffness_nm_per_rad: 0.2 * kg, ..Effects::default() }),
        ("dry friction, 0.2 % of m·g·L/2", Effects { coulomb_friction_nm: 2e-3 * kg, ..Effects::default() }),
        ("viscous damping + hinge 10 %", Effects { viscous_damping_nms: 2e-4, hinge_stiffness_nm_per_rad: 0.1 * kg, ..Effects::default() }),
    ];
    let mut silent = vec![];
    for (name, effects) in cases {
        let m = record(&Params { effects, ..base.clone() }, 80f64.to_radians(), 300.0, false);
        for lumped in [false, true] {
            let t = std::time::Instant::now();
            let a = shooting_audit(&m, &base, &DiagnoseOptions { lumped, no_forecast: true, no_limits: true, ..DiagnoseOptions::default() }).unwrap();
            let compared = a.rows.iter().filter(|r| r.shooting.is_ok()).count();
            let conical = a.rows.iter().filter(|r| r.shooting.is_ok() && r.hypothesis.contains(Effect::ConicalSwing)).count();
            println!(
                "{name}, {} mode: {compared} of {} compared ({conical} conical), {} missed, {:.1} s",
                if lumped { "lumped" } else { "plate" },
                a.rows.len(),
                a.missed().len(),
                t.elapsed().as_secs_f64()
            );
            let bic = |rss: f64, h: pendulum::diagnose::Hypothesis| a.n_eff * rss.ln() + h.effects().count() as f64 * a.n_eff.ln();
            let best = a.rows.iter().map(|r| bic(r.rss_diagnosis, r.hypothesis)).fold(f64::INFINITY, f64::min);
            for r in a.missed() {
                let s = r.shooting.as_ref().unwrap();
                let ahead = best - bic(s.rss, r.hypothesis);
                println!(
                    "  miss: {} gain {:.1} ΔBIC, {:.1} behind the best RSS, {ahead:.1} ΔBIC ahead of the best score, diagnosis' fit phase-locked: {}",
                    r.hypothesis, s.gain_dbic, s.behind_best_dbic, r.phase_locked_diagnosis
                );
                if r.phase_locked_diagnosis && ahead > 0.0 {
                    silent.push(format!("{name}, lumped {lumped}: {}", r.hypothesis));
                }
            }
        }
    }
    assert!(silent.is_empty(), "misses that could lead, unreported: {silent:?}");
}
