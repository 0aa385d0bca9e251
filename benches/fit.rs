//! Speed of the comparison and the diagnosis (issue 5, benchmark report): `fit::compare` and
//! `diagnose::diagnose` on a 10-cycle, 60 Hz synthetic record (C = 0.4 simulated with
//! `sim::simulate`, 0.2° of noise). Target: diagnose < 0.3 s median, native; with its detection
//! limits (and, for the tied variant, its advice) within 3× of the verdict alone (issue 9).
//!
//! Run: `cargo bench --bench fit` (about 40 s after the build on 2 cores); `scripts/bench-report.sh`
//! runs it with every other benchmark and writes `docs/benchmarks.md`. With
//! `PENDULUM_BENCH_OUT=<dir>` it also writes the record (`record.csv`, for the SciPy reference)
//! and the answers of this build (`rust_reference.json`: first period, fitted C, …) there.
//! `cargo test --bench fit` runs each benchmark once as a smoke test.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, SamplingMode};

#[path = "common/workloads.rs"]
mod workloads;

use workloads::*;

fn bench_fit(c: &mut Criterion) {
    let m = record();
    let mut g = c.benchmark_group("fit");
    // Tens to hundreds of ms per run: equal-size samples.
    g.sampling_mode(SamplingMode::Flat);
    g.warm_up_time(Duration::from_millis(500));
    g.sample_size(20);
    g.measurement_time(Duration::from_secs(4));
    g.bench_function("compare_10cycles_60hz", |b| b.iter(|| compare_record(black_box(&m))));
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(8));
    g.bench_function("diagnose_10cycles_60hz", |b| b.iter(|| diagnose_record(black_box(&m))));
    // Issue 9's budget: everything (limits, a tie's advice) within 3× of the verdict alone.
    g.bench_function("diagnose_10cycles_60hz_verdict_only", |b| b.iter(|| diagnose_record_verdict_only(black_box(&m))));
    g.bench_function("diagnose_10cycles_60hz_tied", |b| b.iter(|| diagnose_record_tied(black_box(&m))));
    g.finish();
}

/// The answers of this build, for the report to set beside SciPy's.
fn write_reference(dir: &std::path::Path) {
    let m = record();
    std::fs::create_dir_all(dir).expect("output directory");
    std::fs::write(dir.join("record.csv"), record_csv(&m)).expect("record.csv");
    let still = still_air();
    let flow = flow_generator();
    let cmp = compare_record(&m);
    let d = diagnose_record(&m);
    let last = |v: &[f64]| *v.last().unwrap();
    let v = serde_json::json!({
        "record": { "c": RECORD_C, "t_end_s": RECORD_T_END_S, "rate_hz": RECORD_RATE_HZ, "noise_deg": RECORD_NOISE_DEG, "samples": m.t_s.len() },
        "still_air": { "first_period_s": still.first_period_s(), "phi_end_rad": last(&still.phi_rad), "rows": still.len(), "rhs_evals": still.stats.rhs_evals, "steps": still.stats.steps() },
        "flow_generator": { "phi_end_rad": last(&flow.phi_rad), "omega_end_rad_s": last(&flow.omega_rad_s), "energy_end_j": last(&flow.energy_j), "rows": flow.len(), "rhs_evals": flow.stats.rhs_evals, "steps": flow.stats.steps() },
        "compare": { "best_c": cmp.best_c, "best_c_sigma": cmp.best_c_sigma, "phi0_rad": cmp.phi0_rad, "omega0_rad_s": cmp.omega0_rad_s, "rms_deg": cmp.curves.iter().map(|c| c.rms_deg).collect::<Vec<_>>(), "labels": cmp.curves.iter().map(|c| c.label.clone()).collect::<Vec<_>>() },
        "diagnose": { "verdict": d.verdict.effect, "baseline_c": d.baseline.c, "baseline_rms_deg": d.baseline.rms_deg, "simulations": d.simulations },
    });
    std::fs::write(dir.join("rust_reference.json"), serde_json::to_string_pretty(&v).unwrap()).expect("rust_reference.json");
    println!("wrote {}/record.csv and rust_reference.json", dir.display());
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench_fit(&mut c);
    c.final_summary();
    if let Some(dir) = std::env::var_os("PENDULUM_BENCH_OUT") {
        write_reference(std::path::Path::new(&dir));
    }
}
