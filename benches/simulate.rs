//! Speed of the physics core (issue 2, "Speed"): whole simulations, the integrator without output
//! sampling, and the cost of one right-hand-side evaluation, so that the run time can be set
//! against the arithmetic floor `evaluations × cost per evaluation`.
//!
//! Run: `cargo bench --bench simulate` (about a minute on 2 cores). After criterion's own report
//! the bench prints a table (steps, evaluations, ns per evaluation, floor ratio) computed from the
//! medians criterion has just written; `docs/benchmarks.md` quotes one such run.

use std::collections::BTreeSet;
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Duration;

use criterion::{BenchmarkGroup, Criterion, SamplingMode, measurement::WallTime};

use pendulum::integrate::{self, Flow as Go, OdeSystem, Stats};
use pendulum::model::{Flow, Initial, Mode, Model, Params};
use pendulum::sim::{self, SimOptions, Trajectory};

/// Benchmark ids that ran in this process (a filter may skip some).
static RAN: Mutex<BTreeSet<String>> = Mutex::new(BTreeSet::new());

fn mark(id: &str) {
    RAN.lock().unwrap().insert(id.to_string());
}

/// One benchmarked case: a model, a run length and an output interval.
struct Case {
    name: &'static str,
    what: &'static str,
    params: Params,
    t_end: f64,
    dt_out: f64,
}

impl Case {
    fn opts(&self, dt_out: f64) -> SimOptions {
        SimOptions { t_end_s: self.t_end, dt_out_s: dt_out, rtol: 1e-8, ..SimOptions::default() }
    }
}

fn cases() -> Vec<Case> {
    let flow = |b: f64, c: f64| Params { flow: Flow::paper_fig8(), spring_nm_per_rad: c, damper_nms_per_rad: b, ..Params::default() };
    vec![
        Case { name: "still_air_10s", what: "still air, 10 s, output every 1 ms", params: Params::default(), t_end: 10.0, dt_out: 1e-3 },
        Case {
            name: "flow_generator_60s",
            what: "Fig. 8 flow, c = 0.5, b = 0.05, 60 s, output every 10 ms",
            params: flow(0.05, 0.5),
            t_end: 60.0,
            dt_out: 1e-2,
        },
        Case {
            name: "stiff_generator_60s",
            what: "Fig. 8 flow, c = 3.6, b = 4.8 (stiff), 60 s, output every 10 ms",
            params: flow(4.8, 3.6),
            t_end: 60.0,
            dt_out: 1e-2,
        },
    ]
}

/// The integrator alone: no sampling, an observer that does nothing.
fn integrate_only(model: &Model, t_end: f64, opts: &SimOptions) -> Stats {
    let init = Initial::default();
    let y0 = [init.phi_rad, init.omega_rad_s, 0.0, 0.0, 0.0];
    let out = integrate::integrate(model, 0.0, y0, t_end, &opts.integrator(), |_| Go::Continue).expect("integrates");
    out.stats
}

/// States (t, y, mode) along a trajectory, for a representative right-hand-side cost.
fn states(model: &Model, tr: &Trajectory, n: usize) -> Vec<(f64, [f64; 5], Mode)> {
    let stride = (tr.len() / n).max(1);
    (0..tr.len())
        .step_by(stride)
        .take(n)
        .map(|i| {
            let mut y = [tr.phi_rad[i], tr.omega_rad_s[i], 0.0, 0.0, 0.0];
            let mode = <Model as OdeSystem<5>>::initial_mode(model, tr.t_s[i], &mut y);
            (tr.t_s[i], y, mode)
        })
        .collect()
}

const RHS_BATCH: usize = 1000;

/// Small samples: the whole bench should finish in a minute or two on 2 cores.
fn configure(g: &mut BenchmarkGroup<'_, WallTime>) {
    g.sample_size(20);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(2));
}

fn bench_simulate(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulate");
    configure(&mut g);
    for case in cases() {
        if case.name.starts_with("stiff") {
            // Tens of ms per run: equal-size samples instead of criterion's linear ramp.
            g.sampling_mode(SamplingMode::Flat);
            g.sample_size(10);
        }
        let model = Model::new(case.params.clone()).unwrap();
        let fine = case.opts(case.dt_out);
        let coarse = case.opts(case.t_end);
        g.bench_function(case.name, |b| {
            mark(&format!("simulate/{}", case.name));
            b.iter(|| sim::simulate(black_box(&case.params), black_box(&Initial::default()), black_box(&fine)).unwrap())
        });
        g.bench_function(format!("{}_coarse", case.name), |b| {
            mark(&format!("simulate/{}_coarse", case.name));
            b.iter(|| sim::simulate(black_box(&case.params), black_box(&Initial::default()), black_box(&coarse)).unwrap())
        });
        g.bench_function(format!("{}_integrate_only", case.name), |b| {
            mark(&format!("simulate/{}_integrate_only", case.name));
            b.iter(|| integrate_only(black_box(&model), case.t_end, &fine))
        });
    }
    g.finish();
}

fn bench_rhs(c: &mut Criterion) {
    let mut g = c.benchmark_group("rhs");
    configure(&mut g);
    for case in cases() {
        let model = Model::new(case.params.clone()).unwrap();
        let tr = sim::simulate(&case.params, &Initial::default(), &case.opts(case.dt_out)).unwrap();
        let st = states(&model, &tr, RHS_BATCH);
        assert_eq!(st.len(), RHS_BATCH);
        // Model::eval: the equation of motion alone (φ̈ and the torques).
        g.bench_function(format!("{}_eval_x{RHS_BATCH}", case.name), |b| {
            mark(&format!("rhs/{}_eval_x{RHS_BATCH}", case.name));
            b.iter(|| {
                let mut acc = 0.0;
                for (t, y, mode) in &st {
                    acc += model.eval(black_box(*t), black_box(y[0]), black_box(y[1]), black_box(mode)).alpha;
                }
                acc
            })
        });
        // OdeSystem::rhs with N = 5: what the integrator calls (adds the three energy rates).
        g.bench_function(format!("{}_rhs5_x{RHS_BATCH}", case.name), |b| {
            mark(&format!("rhs/{}_rhs5_x{RHS_BATCH}", case.name));
            b.iter(|| {
                let mut dy = [0.0; 5];
                let mut acc = 0.0;
                for (t, y, mode) in &st {
                    OdeSystem::<5>::rhs(&model, black_box(*t), black_box(y), black_box(mode), &mut dy);
                    acc += dy[1] + dy[2];
                }
                acc
            })
        });
    }
    g.finish();
}

/// Where criterion writes its results (the same rule criterion uses).
fn criterion_dir() -> Option<PathBuf> {
    if let Some(h) = std::env::var_os("CRITERION_HOME") {
        return Some(PathBuf::from(h));
    }
    if let Some(t) = std::env::var_os("CARGO_TARGET_DIR") {
        return Some(PathBuf::from(t).join("criterion"));
    }
    let cargo = std::env::var_os("CARGO")?;
    let out = std::process::Command::new(cargo).args(["metadata", "--format-version", "1", "--no-deps"]).output().ok()?;
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
    Some(PathBuf::from(v["target_directory"].as_str()?).join("criterion"))
}

/// Median of a benchmark that ran in this process, ns.
fn median_ns(dir: &std::path::Path, id: &str) -> Option<f64> {
    if !RAN.lock().unwrap().contains(id) {
        return None;
    }
    let text = std::fs::read_to_string(dir.join(id).join("new").join("estimates.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["median"]["point_estimate"].as_f64()
}

fn fmt_time(ns: f64) -> String {
    if ns >= 1e6 { format!("{:.3} ms", ns / 1e6) } else { format!("{:.1} µs", ns / 1e3) }
}

/// The table of docs/benchmarks.md, from the medians just measured.
fn summary() {
    let Some(dir) = criterion_dir() else { return };
    println!("\n## Summary (medians of this run; floor = RHS evaluations × median ns per evaluation)\n");
    println!(
        "| case | steps (rejected) | RHS evals | switch evals | events | ns/eval (eval, rhs N=5) | floor | simulate | ratio | coarse output | ratio | integrate only | ratio | solver overhead per step |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for case in cases() {
        let tr = sim::simulate(&case.params, &Initial::default(), &case.opts(case.dt_out)).unwrap();
        let s = tr.stats;
        let coarse = sim::simulate(&case.params, &Initial::default(), &case.opts(case.t_end)).unwrap().stats;
        assert_eq!(coarse.rhs_evals, s.rhs_evals, "output sampling must not change the steps");
        let model = Model::new(case.params.clone()).unwrap();
        assert_eq!(integrate_only(&model, case.t_end, &case.opts(case.dt_out)).rhs_evals, s.rhs_evals, "the integrator alone takes the same steps");
        let per = |kind: &str| median_ns(&dir, &format!("rhs/{}_{kind}_x{RHS_BATCH}", case.name)).map(|t| t / RHS_BATCH as f64);
        let (ev, r5) = (per("eval"), per("rhs5"));
        let floor = r5.map(|c| c * s.rhs_evals as f64);
        let cell = |suffix: &str| -> (String, String) {
            match median_ns(&dir, &format!("simulate/{}{suffix}", case.name)) {
                Some(t) => (fmt_time(t), floor.map(|f| format!("{:.2}", t / f)).unwrap_or("–".into())),
                None => ("–".into(), "–".into()),
            }
        };
        let (t_fine, r_fine) = cell("");
        let (t_coarse, r_coarse) = cell("_coarse");
        let (t_int, r_int) = cell("_integrate_only");
        let o = |x: Option<f64>| x.map(|v| format!("{v:.1}")).unwrap_or("–".into());
        // Integrator time beyond the RHS evaluations, per step (error norm, step control,
        // dense-output coefficients, switching functions).
        let overhead = match (median_ns(&dir, &format!("simulate/{}_integrate_only", case.name)), floor) {
            (Some(t), Some(f)) => format!("{:.0} ns", (t - f) / s.steps() as f64),
            _ => "–".into(),
        };
        println!(
            "| {} | {} ({}) | {} | {} | {} | {}, {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            case.what,
            s.steps(),
            s.rejected,
            s.rhs_evals,
            s.switch_evals,
            s.events,
            o(ev),
            o(r5),
            floor.map(fmt_time).unwrap_or("–".into()),
            t_fine,
            r_fine,
            t_coarse,
            r_coarse,
            t_int,
            r_int,
            overhead
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let has = |a: &str| args.iter().any(|x| x == a);
    let benchmarking = has("--bench") && !has("--test") && !has("--list") && !args.iter().any(|x| x.starts_with("--profile-time"));
    let mut c = Criterion::default().configure_from_args();
    bench_simulate(&mut c);
    bench_rhs(&mut c);
    c.final_summary();
    if benchmarking {
        summary();
    }
}
