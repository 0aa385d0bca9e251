//! The benchmark workloads, shared by `benches/fit.rs` (native) and `benches/wasm-harness`
//! (the same code compiled to WebAssembly), so that both time exactly the same work.

#![allow(dead_code)]

use pendulum::data::{ImportReport, Measurement};
use pendulum::diagnose::{DiagnoseOptions, Diagnosis, diagnose};
use pendulum::fit::{CompareOptions, Comparison, compare};
use pendulum::model::{Flow, Initial, Params};
use pendulum::sim::{SimOptions, Trajectory, simulate};

/// The interaction coefficient hidden in the synthetic record.
pub const RECORD_C: f64 = 0.4;
/// Ten cycles of the ~1.07 s period.
pub const RECORD_T_END_S: f64 = 10.8;
/// Sampling rate of the record, Hz.
pub const RECORD_RATE_HZ: f64 = 60.0;
/// Standard deviation of the added noise, degrees.
pub const RECORD_NOISE_DEG: f64 = 0.2;

/// Still air, the paper's plate (C = 0.5), from 29.7° at rest, 10 s, rtol 1e-8, output every 1 ms.
pub fn still_air() -> Trajectory {
    simulate(&Params::default(), &Initial::default(), &SimOptions { t_end_s: 10.0, dt_out_s: 1e-3, rtol: 1e-8, ..SimOptions::default() })
        .expect("still air runs")
}

/// The paper's flow V0 = 10(1 + sin 1.12t), spring c = 0.5 N·m/rad, generator b = 0.05 N·m·s/rad,
/// 60 s, rtol 1e-8, output every 10 ms (the exact split fluid integral).
pub fn flow_generator_params() -> Params {
    Params { flow: Flow::paper_fig8(), spring_nm_per_rad: 0.5, damper_nms_per_rad: 0.05, ..Params::default() }
}

pub fn flow_generator() -> Trajectory {
    simulate(&flow_generator_params(), &Initial::default(), &SimOptions { t_end_s: 60.0, dt_out_s: 1e-2, rtol: 1e-8, ..SimOptions::default() })
        .expect("flow + generator runs")
}

/// xorshift64 with a sum of 12 uniforms: portable, seeded, no dependency.
fn gauss(s: &mut u64) -> f64 {
    let mut acc = 0.0;
    for _ in 0..12 {
        *s ^= *s << 13;
        *s ^= *s >> 7;
        *s ^= *s << 17;
        acc += (*s >> 11) as f64 / (1u64 << 53) as f64;
    }
    acc - 6.0
}

/// The synthetic measurement: C = 0.4 simulated with `sim::simulate` from 29.7° at rest,
/// sampled at 60 Hz for 10.8 s (ten cycles), plus 0.2° of Gaussian noise (fixed seed).
pub fn record() -> Measurement {
    let truth = Params { interaction_c: RECORD_C, ..Params::default() };
    let opts = SimOptions { t_end_s: RECORD_T_END_S, dt_out_s: 1.0 / RECORD_RATE_HZ, rtol: 1e-10, ..SimOptions::default() };
    let tr = simulate(&truth, &Initial::default(), &opts).expect("record simulates");
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let phi = tr.phi_rad.iter().map(|p| p + RECORD_NOISE_DEG.to_radians() * gauss(&mut s)).collect();
    Measurement { t_s: tr.t_s, phi_rad: phi, omega_rad_s: Vec::new(), report: ImportReport::default() }
}

/// The record as CSV (`t_s,phi_rad`, shortest round-trip decimal form).
pub fn record_csv(m: &Measurement) -> String {
    let mut s = String::from("t_s,phi_rad\n");
    for (t, p) in m.t_s.iter().zip(&m.phi_rad) {
        s.push_str(&format!("{t},{p}\n"));
    }
    s
}

/// Compare the record with C = 0.25, C = 0.5 and the best-fit C (the paper's plate, still air).
pub fn compare_record(m: &Measurement) -> Comparison {
    compare(m, &Params::default(), &CompareOptions::default()).expect("compare runs")
}

/// The full diagnosis of the record (plate mode, with forecasts).
pub fn diagnose_record(m: &Measurement) -> Diagnosis {
    diagnose(m, &Params::default(), &DiagnoseOptions::default()).expect("diagnose runs")
}

/// The same diagnosis up to its verdict only: no detection limits (what the diagnosis was before
/// issue 9's limits; a tie's advice would still run, this record has none).
pub fn diagnose_record_verdict_only(m: &Measurement) -> Diagnosis {
    diagnose(m, &Params::default(), &DiagnoseOptions { no_limits: true, ..DiagnoseOptions::default() }).expect("diagnose runs")
}

/// The same record with the wrong plate (0.5 m × 0.1 m, 0.25 kg): the period is off, the verdict
/// a tie of a clock error with a hinge, so the advice runs too.
pub fn diagnose_record_tied(m: &Measurement) -> Diagnosis {
    let wrong = Params { length_m: 0.5, width_m: 0.1, mass_kg: 0.25, ..Params::default() };
    diagnose(m, &wrong, &DiagnoseOptions::default()).expect("diagnose runs")
}
