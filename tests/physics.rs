//! Physics tests with known answers: conservation laws, analytic limits, the paper's periods.
//! Each would fail if the equations or the integrator were wrong.

use pendulum::model::{Effects, Flow, FluidTorque, Initial, Model, Params, PulseShape, theoretical_added_inertia};
use pendulum::sim::{SimOptions, Trajectory, sample_at, simulate};

fn run(p: &Params, init: Initial, t_end: f64, dt: f64, rtol: f64) -> Trajectory {
    simulate(p, &init, &SimOptions { t_end_s: t_end, dt_out_s: dt, rtol, ..SimOptions::default() }).expect("simulation runs")
}

fn from_deg(deg: f64) -> Initial {
    Initial { phi_rad: deg.to_radians(), omega_rad_s: 0.0 }
}

/// The paper's starting periods with the inferred parameter set (docs/physics.md):
/// T_s = 1.0774 s for C = 0.5 and 1.0764 s for C = 0.25, to 4 digits.
#[test]
fn first_period_matches_the_paper_for_both_interaction_coefficients() {
    for (c, expected) in [(0.5, 1.0774), (0.25, 1.0764)] {
        let p = Params { interaction_c: c, ..Params::default() };
        let tr = run(&p, Initial::default(), 1.5, 0.01, 1e-11);
        let t = tr.first_period_s().expect("a full period");
        assert!((t - expected).abs() < 0.00005, "C = {c}: first period {t:.6} s, paper {expected}");
    }
}

/// No drag (C = −1), no spring, no generator: energy conserved to 1e-9 relative over 100 periods.
#[test]
fn energy_is_conserved_without_drag_over_100_periods() {
    let p = Params { interaction_c: -1.0, ..Params::default() };
    let tr = run(&p, Initial::default(), 110.0, 0.01, 1e-12);
    assert!(tr.periods().len() >= 100, "{} periods", tr.periods().len());
    let e0 = tr.mech_energy_j[0];
    let worst = tr.mech_energy_j.iter().map(|e| ((e - e0) / e0).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "relative energy drift {worst:e}");
    // And the amplitude does not decay.
    let a = tr.amplitudes_rad();
    assert!((a[a.len() - 1] - a[0]).abs() < 1e-8, "{} vs {}", a[a.len() - 1], a[0]);
}

/// Small-angle period of an edge-pivoted plate: T₀ = 2π·√(2L/3g), with the amplitude series
/// T = T₀·(1 + A²/16 + 11A⁴/3072) (the A² term alone is 2e-9 s here, so the test resolves it).
#[test]
fn small_angle_period_is_analytic() {
    let p = Params { interaction_c: -1.0, ..Params::default() };
    let a = 0.01f64.to_radians();
    let tr = run(&p, from_deg(0.01), 5.0, 0.01, 1e-12);
    let t0 = 2.0 * std::f64::consts::PI * (2.0 * p.length_m / (3.0 * p.gravity_m_s2)).sqrt();
    let t = tr.first_period_s().unwrap();
    let series = t0 * (1.0 + a * a / 16.0 + 11.0 * a.powi(4) / 3072.0);
    assert!((t - series).abs() < 2e-11, "{t} vs {series} (T₀ = {t0})");
    assert!((p.small_angle_period_s() - t0).abs() < 1e-12);
}

/// Large-amplitude period against the complete elliptic integral: T = T₀·(2/π)·K(sin²(A/2)).
#[test]
fn large_amplitude_period_matches_the_elliptic_integral() {
    let p = Params { interaction_c: -1.0, ..Params::default() };
    let amp = 60f64.to_radians();
    let tr = run(&p, Initial { phi_rad: amp, omega_rad_s: 0.0 }, 3.0, 0.01, 1e-12);
    // K(m) by the arithmetic–geometric mean: K = π / (2·AGM(1, √(1−m))).
    let m = (amp / 2.0).sin().powi(2);
    let (mut a, mut g) = (1.0f64, (1.0 - m).sqrt());
    for _ in 0..30 {
        let (an, gn) = (0.5 * (a + g), (a * g).sqrt());
        a = an;
        g = gn;
    }
    let k = std::f64::consts::PI / (2.0 * a);
    let t_exact = p.small_angle_period_s() * 2.0 / std::f64::consts::PI * k;
    let t = tr.first_period_s().unwrap();
    assert!((t - t_exact).abs() < 1e-9, "{t} vs {t_exact}");
}

/// Quadratic drag: for φ̈ + k·φ̇|φ̇| + ω²φ = 0 the amplitude after n full cycles obeys
/// 1/A_n = 1/A₀ + (8/3)·k·n (first order in k·A). The plate's k = (1+C)Bρ·3L²/(4m).
#[test]
fn quadratic_drag_envelope_follows_the_inverse_amplitude_law() {
    let p = Params::default();
    let k = (1.0 + p.interaction_c) * p.width_m * p.density_kg_m3 * 3.0 * p.length_m.powi(2) / (4.0 * p.mass_kg);
    let tr = run(&p, from_deg(6.0), 40.0, 0.01, 1e-11);
    // Positive maxima only: every other extremum, starting with the release.
    let maxima: Vec<f64> = tr.extrema.iter().step_by(2).map(|e| e.phi_rad).collect();
    assert!(maxima.len() > 30);
    // Least-squares slope of 1/A_n against n.
    let n = maxima.len() as f64;
    let xs: Vec<f64> = (0..maxima.len()).map(|i| i as f64).collect();
    let ys: Vec<f64> = maxima.iter().map(|a| 1.0 / a).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let slope = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum::<f64>() / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
    let expected = 8.0 / 3.0 * k;
    assert!((slope / expected - 1.0).abs() < 0.01, "slope {slope} vs (8/3)k = {expected}");
}

/// Energy balance with flow, spring and generator: ΔE_mech = W_fluid − E_harvested − E_dissipated.
#[test]
fn energy_balance_holds_with_flow_spring_generator_and_effects() {
    let mut p = Params { flow: Flow::paper_fig8(), spring_nm_per_rad: 0.5, damper_nms_per_rad: 0.01, ..Params::default() };
    p.effects.viscous_damping_nms = 1e-3;
    for form in [FluidTorque::Exact, FluidTorque::PaperTipSign] {
        p.fluid_torque = form;
        let tr = run(&p, Initial::default(), 30.0, 0.01, 1e-10);
        let scale = tr.fluid_work_j.iter().map(|w| w.abs()).fold(0.0, f64::max);
        assert!(scale > 1e-3, "the fluid does work");
        let err = tr.energy_balance_error_j();
        assert!(err < 1e-7 * scale, "{form:?}: balance error {err:e} J of {scale} J");
        assert!(tr.energy_j.last().unwrap() > &0.0, "energy harvested");
        // Power is b·φ̇² at every sample.
        for i in (0..tr.len()).step_by(97) {
            assert!((tr.power_w[i] - 0.01 * tr.omega_rad_s[i].powi(2)).abs() < 1e-12);
        }
    }
}

/// Harvested energy is the integral of the power column (trapezoid on a fine grid).
#[test]
fn harvested_energy_is_the_integral_of_power() {
    let p = Params { flow: Flow::paper_fig8(), spring_nm_per_rad: 0.5, damper_nms_per_rad: 0.02, ..Params::default() };
    let tr = run(&p, Initial::default(), 10.0, 0.0005, 1e-10);
    let mut e = 0.0;
    for i in 1..tr.len() {
        e += 0.5 * (tr.power_w[i] + tr.power_w[i - 1]) * (tr.t_s[i] - tr.t_s[i - 1]);
    }
    let last = *tr.energy_j.last().unwrap();
    assert!((e - last).abs() < 1e-4 * last, "{e} vs {last}");
    let mean = tr.mean_power_w(0.0, 10.0).unwrap();
    assert!((mean - last / 10.0).abs() < 1e-12);
}

/// Coulomb friction without drag: the amplitude falls by 2τ_f/(m·g·L/2) per half-swing (exact for
/// a linear restoring torque, here small angles), and the plate ends stuck inside the friction band.
#[test]
fn coulomb_friction_gives_linear_decay_and_true_sticking() {
    let mut p = Params { interaction_c: -1.0, ..Params::default() };
    let tau = 2e-4;
    p.effects.coulomb_friction_nm = tau;
    let tr = run(&p, from_deg(3.0), 30.0, 0.01, 1e-11);
    let k = p.mass_kg * p.gravity_m_s2 * p.length_m / 2.0;
    let step = 2.0 * tau / k;
    let a = tr.amplitudes_rad();
    assert!(a.len() > 5);
    for w in a.windows(2).take(5) {
        assert!(((w[0] - w[1]) / step - 1.0).abs() < 2e-3, "decrement {} vs {step}", w[0] - w[1]);
    }
    assert!(tr.mode_changes.iter().any(|m| m.what == "stick"), "{:?}", tr.mode_changes);
    let phi_end = *tr.phi_rad.last().unwrap();
    assert!(k * phi_end.sin().abs() <= tau * (1.0 + 1e-9), "stuck at {phi_end} outside the band");
    let last = tr.len() - 1;
    assert_eq!(tr.omega_rad_s[last], 0.0);
    assert_eq!(tr.phi_rad[last], tr.phi_rad[last - 100], "it stays put");
}

/// A plate held beyond the friction band slips; one inside it never moves.
#[test]
fn static_friction_holds_a_plate_released_inside_the_band() {
    let mut p = Params::default();
    let k = p.mass_kg * p.gravity_m_s2 * p.length_m / 2.0;
    p.effects.coulomb_friction_nm = k * 0.01f64.sin() * 1.5;
    let tr = run(&p, Initial { phi_rad: 0.01, omega_rad_s: 0.0 }, 2.0, 0.1, 1e-9);
    assert!(tr.phi_rad.iter().all(|&x| x == 0.01), "held");
}

/// Observation effects: a clock error rescales time exactly; an angle offset shifts φ.
#[test]
fn time_scale_and_angle_offset_change_only_the_recording() {
    let p = Params::default();
    let base = run(&p, Initial::default(), 3.0, 0.01, 1e-11);
    let mut q = p.clone();
    q.effects.time_scale = 1.05;
    q.effects.angle_offset_rad = 0.02;
    let tr = run(&q, Initial::default(), 3.0, 0.01, 1e-11);
    let (t0, t1) = (base.first_period_s().unwrap(), tr.first_period_s().unwrap());
    assert!((t1 / t0 - 1.05).abs() < 1e-9, "{t1} / {t0}");
    assert!((tr.extrema[1].phi_rad - base.extrema[1].phi_rad - 0.02).abs() < 1e-9);
}

/// A drifting sensor zero adds exactly ε·(t − t_start) to the recorded angle and nothing else: the
/// motion (ω, energies, the extrema's times) is that of the plain model. t_start is t = 0 of a
/// simulation and the start time `t0_s` of the fitter's forward model.
#[test]
fn zero_drift_shifts_the_recorded_angle_by_rate_times_time_only() {
    let p = Params::default();
    let base = run(&p, Initial::default(), 3.0, 0.01, 1e-11);
    let mut q = p.clone();
    q.effects.zero_drift_rad_s = 0.004;
    let tr = run(&q, Initial::default(), 3.0, 0.01, 1e-11);
    assert_eq!(tr.t_s, base.t_s);
    for i in 0..tr.t_s.len() {
        assert!((tr.phi_rad[i] - base.phi_rad[i] - 0.004 * tr.t_s[i]).abs() < 1e-15, "t = {}", tr.t_s[i]);
    }
    assert_eq!(tr.omega_rad_s, base.omega_rad_s, "dynamics unchanged");
    assert_eq!(tr.mech_energy_j, base.mech_energy_j);
    assert_eq!(tr.extrema.len(), base.extrema.len());
    for (a, b) in tr.extrema.iter().zip(&base.extrema) {
        assert_eq!(a.t_s, b.t_s);
        assert!((a.phi_rad - b.phi_rad - 0.004 * a.t_s).abs() < 1e-15);
    }
    // The fitter's forward model: the drift counts from its start time t0.
    let (t0, times) = (5.0, [5.0, 5.5, 6.25, 7.0]);
    let plain = sample_at(&Model::new(p.clone()).unwrap(), &Initial::default(), t0, &times, 1e-10, 100_000).unwrap();
    let drift = sample_at(&Model::new(q).unwrap(), &Initial::default(), t0, &times, 1e-10, 100_000).unwrap();
    for ((d, b), t) in drift.phi_rad.iter().zip(&plain.phi_rad).zip(times) {
        assert!((d - b - 0.004 * (t - t0)).abs() < 1e-15, "t = {t}");
    }
    // A drifting angle sensor does not touch a gyroscope's reading.
    assert_eq!(drift.omega_rad_s, plain.omega_rad_s);
    // A gyroscope's bias shifts its reading by b_g and nothing else; the rate is the derivative
    // of the angle (central difference of the sampled φ, against the sampled φ̇).
    let mut g = p;
    g.effects.gyro_bias_rad_s = 0.03;
    let biased = sample_at(&Model::new(g).unwrap(), &Initial::default(), t0, &times, 1e-10, 100_000).unwrap();
    assert_eq!(biased.phi_rad, plain.phi_rad);
    for (b, w) in biased.omega_rad_s.iter().zip(&plain.omega_rad_s) {
        assert!((b - w - 0.03).abs() < 1e-15);
    }
    let h = 1e-5;
    let fine = [5.7 - h, 5.7, 5.7 + h];
    let s = sample_at(&Model::new(Params::default()).unwrap(), &Initial::default(), t0, &fine, 1e-12, 100_000).unwrap();
    let rate = (s.phi_rad[2] - s.phi_rad[0]) / (2.0 * h);
    assert!((rate - s.omega_rad_s[1]).abs() < 1e-6 * s.omega_rad_s[1].abs().max(1.0), "{rate} vs {}", s.omega_rad_s[1]);
}

/// Added inertia lengthens the small-angle period by √(1 + ΔJ/J); the pivot offset follows the
/// physical-pendulum formula T = 2π√(J/(m·g·(L/2 − d))).
#[test]
fn added_inertia_and_pivot_offset_periods() {
    let p = Params { interaction_c: -1.0, ..Params::default() };
    let mut q = p.clone();
    q.effects.added_inertia_kgm2 = theoretical_added_inertia(p.density_kg_m3, p.width_m, p.length_m);
    let t_p = run(&p, from_deg(0.01), 3.0, 0.01, 1e-11).first_period_s().unwrap();
    let t_q = run(&q, from_deg(0.01), 3.0, 0.01, 1e-11).first_period_s().unwrap();
    let ratio = (1.0 + q.effects.added_inertia_kgm2 / p.plate_inertia_kgm2()).sqrt();
    assert!((t_q / t_p - ratio).abs() < 1e-8, "{} vs {ratio}", t_q / t_p);
    let mut r = p.clone();
    r.effects = Effects { pivot_offset_m: 0.03, ..Effects::default() };
    let t_r = run(&r, from_deg(0.01), 3.0, 0.01, 1e-11).first_period_s().unwrap();
    let expected = 2.0 * std::f64::consts::PI * (r.plate_inertia_kgm2() / (r.mass_kg * r.gravity_m_s2 * (r.length_m / 2.0 - 0.03))).sqrt();
    assert!((t_r - expected).abs() < 1e-8, "{t_r} vs {expected}");
}

/// A hinge spring adds to gravity's restoring torque: small-angle period 2π√(J/(mgL/2 + k_h)).
#[test]
fn hinge_stiffness_shortens_the_period() {
    let mut p = Params { interaction_c: -1.0, ..Params::default() };
    p.effects.hinge_stiffness_nm_per_rad = 0.02;
    let t = run(&p, from_deg(0.01), 3.0, 0.01, 1e-11).first_period_s().unwrap();
    assert!((t - p.small_angle_period_s()).abs() < 1e-8);
    assert!(t < Params::default().small_angle_period_s());
}

/// A constant flow with no drag sign change: the plate settles where gravity balances the fluid
/// torque of the exact integral: m·g·(L/2)·sin φ = (1+C)Bρ·V²cos²φ·L²/2 (at φ̇ = 0).
#[test]
fn constant_flow_settles_at_the_static_balance() {
    let p = Params { flow: Flow::Constant { v_m_s: 3.0 }, ..Params::default() };
    let tr = run(&p, Initial { phi_rad: 0.0, omega_rad_s: 0.0 }, 60.0, 0.01, 1e-10);
    let phi = *tr.phi_rad.last().unwrap();
    let lhs = p.mass_kg * p.gravity_m_s2 * p.length_m / 2.0 * phi.sin();
    let rhs = (1.0 + p.interaction_c) * p.width_m * p.density_kg_m3 * 9.0 * phi.cos().powi(2) * p.length_m.powi(2) / 2.0;
    assert!((lhs - rhs).abs() < 1e-6 * rhs, "φ = {phi}: {lhs} vs {rhs}");
}

/// Steps to the edges of a rectangular pulse: tightening the tolerance changes the answer by no
/// more than the tolerance (no order loss at the discontinuities).
#[test]
fn rectangular_pulses_lose_no_accuracy() {
    let p = Params {
        flow: Flow::Pulse { base_m_s: 0.0, peak_m_s: 8.0, start_s: 0.5, width_s: 0.3, period_s: 1.3, count: 5, shape: PulseShape::Rectangular },
        ..Params::default()
    };
    let a = run(&p, Initial::default(), 8.0, 0.01, 1e-9);
    let b = run(&p, Initial::default(), 8.0, 0.01, 1e-12);
    let d = a.phi_rad.iter().zip(&b.phi_rad).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(d < 1e-7, "difference {d}");
}

/// Where V0 = 0 the tip-sign form is eq. (2) as well: both forms agree to the tolerance through
/// every extremum (a regression test: the tip sign once failed to flip at φ̇ = 0 in zero flow).
#[test]
fn tip_sign_form_in_zero_flow_is_still_air() {
    let late = Flow::Pulse { base_m_s: 0.0, peak_m_s: 5.0, start_s: 100.0, width_s: 1.0, period_s: 0.0, count: 1, shape: PulseShape::Rectangular };
    let mut p = Params { flow: late, fluid_torque: FluidTorque::PaperTipSign, ..Params::default() };
    let tip = run(&p, Initial::default(), 10.0, 0.01, 1e-11);
    p.fluid_torque = FluidTorque::Exact;
    let exact = run(&p, Initial::default(), 10.0, 0.01, 1e-11);
    let still = run(&Params::default(), Initial::default(), 10.0, 0.01, 1e-11);
    for i in 0..tip.len() {
        assert!((tip.phi_rad[i] - still.phi_rad[i]).abs() < 1e-8, "t = {}: {} vs {}", tip.t_s[i], tip.phi_rad[i], still.phi_rad[i]);
        assert!((exact.phi_rad[i] - still.phi_rad[i]).abs() < 1e-8);
    }
}

/// The paper's tip-sign form against the exact integral. On the Fig. 8 case (with the chosen spring
/// and generator) V_n hardly ever changes sign along the plate, so the two agree to ~1e-6°; with
/// pulses into a freely swinging plate V_n does change sign inside the plate and they part by
/// degrees. Both numbers are in docs/paper-numbers.md.
#[test]
fn tip_sign_and_exact_forms_on_fig8_and_on_pulses() {
    let diff = |mut p: Params, t_end: f64| {
        p.fluid_torque = FluidTorque::Exact;
        let exact = run(&p, Initial::default(), t_end, 0.01, 1e-10);
        p.fluid_torque = FluidTorque::PaperTipSign;
        let tip = run(&p, Initial::default(), t_end, 0.01, 1e-10);
        exact.phi_rad.iter().zip(&tip.phi_rad).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max).to_degrees()
    };
    let fig8 = diff(pendulum::paper::fig8_params(FluidTorque::Exact), 30.0);
    assert!(fig8 < 1e-4, "Fig. 8: {fig8}°");
    let pulses = Params { flow: Flow::parse("pulse:base=0,peak=6,start=1,width=0.3,period=2").unwrap(), ..Params::default() };
    let d = diff(pulses, 20.0);
    assert!(d > 1.0 && d.is_finite(), "pulses: {d}°");
}
