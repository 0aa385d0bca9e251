//! Black-box tests of the `pendulum` binary (issue 2, "Command line"): help, CSV output, input
//! validation (exit code 2, a message naming the parameter and its range, never a panic),
//! integration failures (exit code 1, with the time and the reason), every flow form, control law
//! and effect, the energy bookkeeping as the CSV shows it, `sweep` and `paper`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use pendulum::model::EFFECT_NAMES;

const BIN: &str = env!("CARGO_BIN_EXE_pendulum");

/// The default release angle, 29.7°, in rad.
fn phi0() -> f64 {
    29.7f64.to_radians()
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("the pendulum binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn show(args: &[&str], o: &Output) -> String {
    format!(
        "pendulum {}\nexit: {:?}\nstderr:\n{}\nstdout (start):\n{}",
        args.join(" "),
        o.status.code(),
        text(&o.stderr),
        text(&o.stdout).chars().take(600).collect::<String>()
    )
}

fn no_panic(args: &[&str], o: &Output) {
    let err = text(&o.stderr);
    assert!(!err.contains("panicked") && !err.contains("RUST_BACKTRACE"), "panic:\n{}", show(args, o));
    // 101 is Rust's exit code for a panic.
    assert_ne!(o.status.code(), Some(101), "{}", show(args, o));
}

/// Run and expect success; returns (stdout, stderr).
fn ok(args: &[&str]) -> (String, String) {
    let o = run(args);
    no_panic(args, &o);
    assert!(o.status.success(), "expected success:\n{}", show(args, &o));
    (text(&o.stdout), text(&o.stderr))
}

/// Run and expect exit code `code`; returns stderr.
fn fails(code: i32, args: &[&str]) -> String {
    let o = run(args);
    no_panic(args, &o);
    assert_eq!(o.status.code(), Some(code), "expected exit code {code}:\n{}", show(args, &o));
    text(&o.stderr)
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli").join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Parsed CSV: header and numeric rows.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn parse(s: &str) -> Csv {
        let mut lines = s.lines();
        let header: Vec<String> = lines.next().expect("a header row").split(',').map(str::to_string).collect();
        let rows: Vec<Vec<f64>> = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                let r: Vec<f64> = l.split(',').map(|x| x.trim().parse::<f64>().unwrap_or_else(|_| panic!("not a number '{x}' in row '{l}'"))).collect();
                assert_eq!(r.len(), header.len(), "row '{l}' has {} fields, header {}", r.len(), header.len());
                r
            })
            .collect();
        Csv { header, rows }
    }

    fn col(&self, name: &str) -> Vec<f64> {
        let i = self.header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {:?}", self.header));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

fn simulate(extra: &[&str]) -> Csv {
    let mut args = vec!["simulate"];
    args.extend_from_slice(extra);
    Csv::parse(&ok(&args).0)
}

/// The "first full period: X s" line of `--summary`.
fn first_period(extra: &[&str]) -> f64 {
    let mut args = vec!["simulate", "--summary", "--t-end", "3", "--dt-out", "0.1"];
    args.extend_from_slice(extra);
    let (_, err) = ok(&args);
    let line = err.lines().find(|l| l.starts_with("first full period:")).unwrap_or_else(|| panic!("no period line in:\n{err}"));
    line.trim_start_matches("first full period:").trim().trim_end_matches('s').trim().parse().unwrap_or_else(|_| panic!("cannot parse '{line}'"))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

// ---------------------------------------------------------------------------------------------
// Help

#[test]
fn help_on_the_binary_and_every_subcommand() {
    let (top, _) = ok(&["--help"]);
    for sub in ["simulate", "paper", "sweep"] {
        assert!(top.contains(sub), "top-level help lists {sub}:\n{top}");
    }
    let (short, _) = ok(&["-h"]);
    assert!(short.contains("Usage"), "{short}");
    for sub in ["simulate", "sweep"] {
        for form in [vec![sub, "--help"], vec!["help", sub]] {
            let (h, _) = ok(&form);
            for unit in [" m", "kg", "kg/m³", "rad/s", "N·m/rad", "N·m·s/rad", "deg", " s"] {
                assert!(h.contains(unit), "`{}` mentions the unit '{unit}'", form.join(" "));
            }
            for flag in [
                "--length",
                "--width",
                "--mass",
                "--density",
                "--interaction",
                "--phi0-deg",
                "--omega0",
                "--t-end",
                "--dt-out",
                "--rtol",
                "--flow",
                "--flow-table",
                "--spring",
                "--damper",
                "--control",
                "--effect",
                "--out",
            ] {
                assert!(h.contains(flag), "`{}` lists {flag}", form.join(" "));
            }
        }
    }
    let (h, _) = ok(&["simulate", "--help"]);
    assert!(h.contains("t_s, phi_rad, omega_rad_s, v0_m_s, power_w, energy_j") || h.contains("CSV"), "{h}");
    for name in EFFECT_NAMES {
        assert!(h.contains(name), "simulate --help names the effect {name}");
    }
    let (h, _) = ok(&["sweep", "--help"]);
    for flag in ["--b-range", "--c-range", "--settle", "--heat-map"] {
        assert!(h.contains(flag), "sweep --help lists {flag}");
    }
    for form in [vec!["paper", "--help"], vec!["help", "paper"]] {
        let (h, _) = ok(&form);
        for word in ["--out-dir", "--numbers", "PNG", "SVG"] {
            assert!(h.contains(word), "`{}` mentions {word}:\n{h}", form.join(" "));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// simulate: CSV

#[test]
fn simulate_writes_csv_with_the_promised_header_and_rows() {
    let (out, _) = ok(&["simulate", "--t-end", "2", "--dt-out", "0.01"]);
    assert!(out.starts_with("t_s,phi_rad,omega_rad_s,v0_m_s,power_w,energy_j"), "{}", out.lines().next().unwrap_or(""));
    let csv = Csv::parse(&out);
    assert_eq!(csv.rows.len(), 201);
    let t = csv.col("t_s");
    for (i, t) in t.iter().enumerate() {
        assert!(close(*t, i as f64 * 0.01, 1e-12), "row {i}: t = {t}");
    }
    let phi = csv.col("phi_rad");
    assert!(close(phi[0], phi0(), 1e-12), "φ(0) = {} rad, expected 29.7° = {} rad", phi[0], phi0());
    assert_eq!(csv.col("omega_rad_s")[0], 0.0);
    // Still air: no flow, no generator.
    assert!(csv.col("v0_m_s").iter().all(|&v| v == 0.0));
    assert!(csv.col("power_w").iter().all(|&p| p == 0.0));
    assert!(csv.col("energy_j").iter().all(|&e| e == 0.0));
    // It swings: φ changes sign within the first period, and decays (drag).
    assert!(phi.iter().any(|&p| p < -0.3));
    assert!(phi.iter().map(|p| p.abs()).fold(0.0, f64::max) <= phi0() + 1e-12);
}

#[test]
fn rows_follow_t_end_and_dt_out() {
    for (t_end, dt, rows) in [("1", "0.3", 4), ("1", "0.25", 5), ("0.5", "1", 1), ("3", "0.001", 3001)] {
        let csv = simulate(&["--t-end", t_end, "--dt-out", dt]);
        assert_eq!(csv.rows.len(), rows, "--t-end {t_end} --dt-out {dt}");
    }
    // The default: 10 s every 1 ms.
    assert_eq!(simulate(&[]).rows.len(), 10_001);
}

#[test]
fn out_writes_the_same_csv_to_a_file() {
    let d = scratch("out");
    let f = d.join("run.csv");
    let args = ["simulate", "--t-end", "1", "--dt-out", "0.05", "--out", f.to_str().unwrap()];
    let (stdout, _) = ok(&args);
    assert!(stdout.is_empty(), "with --out nothing goes to standard output: {stdout}");
    let file = std::fs::read_to_string(&f).expect("--out wrote the file");
    let (direct, _) = ok(&args[..args.len() - 2]);
    assert_eq!(file, direct);
    assert_eq!(Csv::parse(&file).rows.len(), 21);
    // The short form.
    let g = d.join("short.csv");
    ok(&["simulate", "--t-end", "1", "--dt-out", "0.05", "-o", g.to_str().unwrap()]);
    assert_eq!(std::fs::read_to_string(&g).unwrap(), direct);
}

#[test]
fn summary_gives_the_first_period_of_the_notes() {
    let t = first_period(&["--rtol", "1e-11"]);
    assert!(close(t, 1.0774, 5e-5), "C = 0.5: first full period {t} s, expected 1.0774 s");
    let t = first_period(&["--rtol", "1e-11", "--interaction", "0.25"]);
    assert!(close(t, 1.0764, 5e-5), "C = 0.25: first full period {t} s, expected 1.0764 s");
    let (_, err) = ok(&["simulate", "--summary", "--t-end", "2"]);
    for word in ["rows: 2001", "steps", "evaluations", "energy balance error"] {
        assert!(err.contains(word), "summary mentions '{word}':\n{err}");
    }
}

// ---------------------------------------------------------------------------------------------
// Invalid input: exit code 2, the parameter and its range, never a panic

/// Expect exit 2 and every needle in standard error.
fn rejects(args: &[&str], needles: &[&str]) {
    let mut full = vec!["simulate"];
    full.extend_from_slice(args);
    let err = fails(2, &full);
    for n in needles {
        assert!(err.contains(n), "`pendulum {}`: stderr should contain '{n}':\n{err}", full.join(" "));
    }
    assert!(run(&full).stdout.is_empty(), "no CSV on bad input: {}", full.join(" "));
}

#[test]
fn bad_parameters_are_named_with_their_range() {
    rejects(&["--mass=-1"], &["--mass", "(0, 1e6] kg"]);
    rejects(&["--mass", "0"], &["--mass", "kg"]);
    rejects(&["--length", "0"], &["--length", "(0, 100] m"]);
    rejects(&["--width=-0.1"], &["--width", "m"]);
    rejects(&["--density", "NaN"], &["--density", "[0, 20000] kg/m³"]);
    rejects(&["--interaction", "-3"], &["--interaction", "[-1, 100]"]);
    rejects(&["--spring=-1"], &["--spring", "N·m/rad"]);
    rejects(&["--damper=-1"], &["--damper", "N·m·s/rad"]);
    rejects(&["--t-end=-1"], &["--t-end", "(0, 1e6] s"]);
    rejects(&["--t-end", "0"], &["--t-end"]);
    rejects(&["--dt-out", "0"], &["--dt-out", "(0, 1e6] s"]);
    rejects(&["--dt-out", "1e-9", "--t-end", "1000"], &["--dt-out", "output rows"]);
    rejects(&["--rtol", "0"], &["--rtol"]);
    rejects(&["--phi0-deg", "200"], &["--phi0-deg", "[-180, 180] deg"]);
    rejects(&["--omega0", "nan"], &["--omega0", "rad/s"]);
    rejects(&["--window", "3,1", "--summary"], &["--window", "T0 < T1"]);
}

#[test]
fn bad_flows_controls_and_effects_are_named() {
    rejects(&["--flow", "gust:v=1"], &["--flow", "unknown flow form 'gust'", "harmonic", "paper"]);
    rejects(&["--flow", "harmonic:mean=10"], &["--flow", "omega", "required"]);
    rejects(&["--flow", "constant:v=1e9"], &["--flow", "v", "[-500, 500] m/s"]);
    rejects(&["--flow", "constant:v=3,x=1"], &["--flow", "unknown key 'x'"]);
    rejects(&["--flow", "decaying:mean=10,omega=1,tau=0"], &["tau", "s"]);
    rejects(&["--flow", "pulse:peak=5"], &["--flow pulse", "width"]);
    rejects(&["--flow", "poly:mean=1,amps=1;2,omegas=1"], &["poly", "equal length"]);
    rejects(&["--flow", "table:t=0;0,v=1;2"], &["flow table", "strictly increasing"]);
    rejects(&["--flow", ""], &["--flow"]);
    rejects(&["--effect", "magic=1"], &["--effect", "unknown effect 'magic'", "viscous_damping", "time_scale"]);
    rejects(&["--effect", "time_scale=9"], &["--effect time_scale", "[0.5, 2]"]);
    rejects(&["--effect", "viscous_damping"], &["--effect", "name=value"]);
    rejects(&["--effect", "added_inertia=abc"], &["--effect added_inertia", "a number"]);
    rejects(&["--effect", "added_inertia=-0.003"], &["--effect added_inertia", "total inertia must stay positive"]);
    rejects(&["--effect", "pivot_offset=0.3"], &["--effect pivot_offset", "L/2"]);
    rejects(&["--control", "bang"], &["--control", "unknown control law 'bang'", "omega", "perforated"]);
    rejects(&["--control", "perforated:area_off=2"], &["--control perforated", "area_off", "[0, 1]"]);
    rejects(&["--control", "omega:b_on=-1"], &["--control", "b_on", "[0, 1000] N·m·s/rad"]);
}

#[test]
fn bad_flow_tables_are_named_with_the_line() {
    let missing = fails(2, &["simulate", "--flow-table", "/nonexistent/flow.csv"]);
    assert!(missing.contains("--flow-table") && missing.contains("/nonexistent/flow.csv"), "{missing}");
    let d = scratch("bad-table");
    for (name, body, needle) in [
        ("word.csv", "t,v\n0,0\n1,5\nabc,3\n", "line 4"),
        ("number.csv", "0,0\n1,x\n", "line 2"),
        ("short.csv", "0 1\n1\n", "line 2"),
        ("order.csv", "0,1\n2,3\n1,4\n", "row 3"),
        ("empty.csv", "time,speed\n", "flow table"),
    ] {
        let f = d.join(name);
        std::fs::write(&f, body).unwrap();
        let err = fails(2, &["simulate", "--flow-table", f.to_str().unwrap()]);
        assert!(err.contains(needle) && err.contains("flow table"), "{name}: stderr should name '{needle}':\n{err}");
    }
}

/// Bug report: a negative value after a space (`--mass -1`) is refused by the argument parser
/// ("unexpected argument '-1' found"), so the message names neither the parameter nor its range;
/// `--mass=-1` works. The example of invalid input is "a negative mass".
#[test]
fn negative_values_after_a_space_are_validated_like_the_rest() {
    for (flag, value) in [
        ("--mass", "-1"),
        ("--length", "-0.4"),
        ("--width", "-0.1"),
        ("--density", "-1"),
        ("--spring", "-1"),
        ("--damper", "-1"),
        ("--t-end", "-1"),
        ("--dt-out", "-0.1"),
        ("--rtol", "-1e-8"),
    ] {
        let err = fails(2, &["simulate", flag, value]);
        assert!(err.contains(flag) && err.contains("expected"), "`pendulum simulate {flag} {value}` should name {flag} and its range:\n{err}");
    }
}

// ---------------------------------------------------------------------------------------------
// Integration failures: exit code 1, the time and the reason

#[test]
fn a_failed_integration_says_when_and_why() {
    let err = fails(1, &["simulate", "--max-steps", "10"]);
    assert!(err.contains("step budget") && err.contains("10 steps"), "{err}");
    let t: f64 = err.split("t = ").nth(1).and_then(|s| s.split_whitespace().next()).and_then(|s| s.parse().ok()).unwrap_or_else(|| panic!("no time in: {err}"));
    assert!(t > 0.0 && t < 10.0, "stopped at t = {t} s");
    // A step budget of 0 stops at the start.
    let err = fails(1, &["simulate", "--max-steps", "0"]);
    assert!(err.contains("t = 0") && err.contains("step budget"), "{err}");
    // Forces so large the derivative overflows: the reason is named, nothing panics.
    let err = fails(1, &["simulate", "--length", "100", "--mass", "1e-6", "--density", "2e4", "--flow", "constant:v=500", "--t-end", "1"]);
    assert!(err.contains("integration stopped at t ="), "{err}");
}

// ---------------------------------------------------------------------------------------------
// Flows, control laws, effects

#[test]
fn every_flow_form_parses_and_runs() {
    let d = scratch("flows");
    let table = d.join("wind.csv");
    std::fs::write(&table, "time_s,speed_m_s\n0,0\n1,5\n2,5\n").unwrap();
    let pi = std::f64::consts::PI;
    type Formula = Box<dyn Fn(f64) -> f64>;
    let cases: Vec<(&str, Formula)> = vec![
        ("still", Box::new(|_| 0.0)),
        ("constant:v=3", Box::new(|_| 3.0)),
        ("paper", Box::new(|t: f64| 10.0 * (1.0 + (1.12 * t).sin()))),
        ("harmonic:mean=8,amp=0.5,omega=2,phase=0.3", Box::new(|t: f64| 8.0 * (1.0 + 0.5 * (2.0 * t + 0.3).sin()))),
        ("harmonic:mean=10,omega=1.12", Box::new(|t: f64| 10.0 * (1.0 + (1.12 * t).sin()))),
        ("decaying:mean=10,amp=0.5,omega=1.12,tau=2", Box::new(|t: f64| 10.0 * (-t / 2.0).exp() * (1.0 + 0.5 * (1.12 * t).sin()))),
        ("pulse:base=1,peak=6,start=1,width=1", Box::new(|t: f64| if (1.0..2.0).contains(&t) { 6.0 } else { 1.0 })),
        (
            "pulse:base=0,peak=4,start=0.5,width=0.5,period=1,count=2",
            Box::new(|t: f64| if (0.5..1.0).contains(&t) || (1.5..2.0).contains(&t) { 4.0 } else { 0.0 }),
        ),
        (
            "pulse:base=1,peak=6,start=1,width=1,rise=0.2",
            Box::new(move |t: f64| {
                let tau = t - 1.0;
                if !(0.0..=1.0).contains(&tau) {
                    1.0
                } else if tau < 0.2 {
                    1.0 + 5.0 * 0.5 * (1.0 - (pi * tau / 0.2).cos())
                } else if tau > 0.8 {
                    1.0 + 5.0 * 0.5 * (1.0 - (pi * (1.0 - tau) / 0.2).cos())
                } else {
                    6.0
                }
            }),
        ),
        ("poly:mean=5,amps=1;2,omegas=1;3", Box::new(|t: f64| 5.0 + t.sin() + 2.0 * (3.0 * t).sin())),
        ("poly:mean=5,amps=1;2,omegas=1;3,phases=0;1", Box::new(|t: f64| 5.0 + t.sin() + 2.0 * (3.0 * t + 1.0).sin())),
        ("table:t=0;1;2,v=0;5;5", Box::new(|t: f64| if t < 1.0 { 5.0 * t } else { 5.0 })),
    ];
    let check = |label: &str, csv: &Csv, f: &dyn Fn(f64) -> f64| {
        assert_eq!(csv.rows.len(), 301, "{label}");
        for (t, v) in csv.col("t_s").iter().zip(csv.col("v0_m_s")) {
            // Away from the rectangular edges, V0(t) is the formula.
            let near_edge = [0.5, 1.0, 1.5, 2.0].iter().any(|e| (t - e).abs() < 1e-9);
            if !near_edge {
                assert!(close(v, f(*t), 1e-9 * (1.0 + f(*t).abs())), "{label}: V0({t}) = {v}, expected {}", f(*t));
            }
        }
        assert!(csv.col("phi_rad").iter().all(|p| p.is_finite()));
    };
    for (spec, f) in &cases {
        let csv = simulate(&["--flow", spec, "--t-end", "3", "--dt-out", "0.01"]);
        check(spec, &csv, f.as_ref());
    }
    let csv = simulate(&["--flow-table", table.to_str().unwrap(), "--t-end", "3", "--dt-out", "0.01"]);
    check("--flow-table", &csv, &|t: f64| if t < 1.0 { 5.0 * t } else { 5.0 });
    // --flow-table overrides --flow.
    let csv = simulate(&["--flow", "constant:v=9", "--flow-table", table.to_str().unwrap(), "--t-end", "3", "--dt-out", "0.01"]);
    check("--flow-table over --flow", &csv, &|t: f64| if t < 1.0 { 5.0 * t } else { 5.0 });
    // Both fluid-torque forms run the paper's case.
    for form in ["exact", "paper"] {
        let csv = simulate(&["--flow", "paper", "--spring", "0.5", "--damper", "0.05", "--fluid-torque", form, "--t-end", "3", "--dt-out", "0.01"]);
        assert_eq!(csv.rows.len(), 301, "--fluid-torque {form}");
    }
}

#[test]
fn every_control_law_runs_with_a_generator() {
    let base = ["--flow", "paper", "--spring", "0.5", "--damper", "0.05", "--t-end", "10", "--dt-out", "0.01"];
    for law in [
        "constant",
        "omega:b_off=0",
        "omega:b_on=0.1,b_off=0.01",
        "phi_omega",
        "phi_omega:b_off=0",
        "omega_vn",
        "omega_vn:b_off=0",
        "perforated:area_off=0.5",
        "perforated:area_off=0.2,signal=phi_omega",
    ] {
        let mut args = base.to_vec();
        args.extend(["--control", law]);
        let csv = simulate(&args);
        assert_eq!(csv.rows.len(), 1001, "{law}");
        let p = csv.col("power_w");
        assert!(p.iter().all(|&x| x >= 0.0 && x.is_finite()), "{law}: power non-negative");
        assert!(csv.col("energy_j").last().unwrap() > &0.0, "{law}: some energy harvested");
    }
    // Harvest on one stroke: no power while φ̇ < 0.
    let mut args = base.to_vec();
    args.extend(["--control", "omega:b_off=0"]);
    let csv = simulate(&args);
    let (w, p) = (csv.col("omega_rad_s"), csv.col("power_w"));
    let mut on = 0;
    for (w, p) in w.iter().zip(&p) {
        if *w < -1e-6 {
            assert_eq!(*p, 0.0, "power {p} W while φ̇ = {w} < 0 with omega:b_off=0");
        } else if *w > 1e-3 {
            assert!(close(*p, 0.05 * w * w, 1e-12 * (1.0 + p)), "P = b·φ̇² on the harvesting stroke");
            on += 1;
        }
    }
    assert!(on > 100, "the harvesting stroke occurs ({on} rows)");
}

fn effect_value(name: &str) -> &'static str {
    match name {
        "viscous_damping" => "1e-4",
        "coulomb_friction" => "1e-4",
        "hinge_stiffness" => "0.01",
        "added_inertia" => "1e-4",
        "angle_offset" => "2",
        "time_scale" => "1.01",
        "pivot_offset" => "0.01",
        "background_draft" => "0.5",
        "zero_drift" => "0.5",
        "gyro_bias" => "0.5",
        "conical_swing" => "4e-4",
        other => panic!("a new effect '{other}': give it a test value here"),
    }
}

#[test]
fn every_effect_runs() {
    for name in EFFECT_NAMES {
        let spec = format!("{name}={}", effect_value(name));
        let csv = simulate(&["--effect", &spec, "--t-end", "3", "--dt-out", "0.01"]);
        assert_eq!(csv.rows.len(), 301, "{spec}");
        assert!(csv.col("phi_rad").iter().all(|p| p.is_finite()), "{spec}");
    }
    // All at once, and in flow with a generator.
    let mut args = vec!["simulate", "--flow", "paper", "--spring", "0.5", "--damper", "0.05", "--t-end", "3", "--dt-out", "0.01"];
    let specs: Vec<String> = EFFECT_NAMES.iter().map(|n| format!("{n}={}", effect_value(n))).collect();
    for s in &specs {
        args.extend(["--effect", s.as_str()]);
    }
    let csv = Csv::parse(&ok(&args).0);
    assert_eq!(csv.rows.len(), 301);
}

#[test]
fn effects_are_visible_in_the_output() {
    let t0 = first_period(&["--rtol", "1e-10"]);
    // The sensor's zero shifts every recorded angle, the first one included.
    let csv = simulate(&["--effect", "angle_offset=2", "--t-end", "1", "--dt-out", "0.1"]);
    assert!(close(csv.col("phi_rad")[0], 31.7f64.to_radians(), 1e-12));
    // A drifting zero (deg/s on the CLI) adds ε·t to the recorded angle and nothing else.
    let base = simulate(&["--t-end", "1", "--dt-out", "0.1"]);
    let csv = simulate(&["--effect", "zero_drift=0.5", "--t-end", "1", "--dt-out", "0.1"]);
    for ((p, q), t) in csv.col("phi_rad").iter().zip(base.col("phi_rad")).zip(csv.col("t_s")) {
        assert!(close(p - q, 0.5f64.to_radians() * t, 1e-12), "t = {t}: {p} − {q}");
    }
    // A conical swing changes what the camera sees, growing with time, not the motion: φ̇ is the
    // swing's own, and at t = 0 the plane has not turned.
    let base = simulate(&["--t-end", "10", "--dt-out", "0.01"]);
    let cone = simulate(&["--effect", "conical_swing=0.01", "--t-end", "10", "--dt-out", "0.01"]);
    assert_eq!(cone.col("phi_rad")[0], base.col("phi_rad")[0]);
    assert_eq!(cone.col("omega_rad_s"), base.col("omega_rad_s"));
    let gap = |from: usize, to: usize| (from..to).map(|i| (cone.col("phi_rad")[i] - base.col("phi_rad")[i]).abs()).fold(0.0, f64::max);
    assert!(gap(0, 10) < 0.1 * gap(200, 400) && gap(200, 400) > 1e-3, "{} then {}", gap(0, 10), gap(200, 400));
    // A fast recording clock stretches the recorded period; the rows stay on the recording grid.
    let t = first_period(&["--rtol", "1e-10", "--effect", "time_scale=1.01"]);
    assert!(close(t, 1.01 * t0, 1e-6), "time_scale 1.01: {t} vs {}", 1.01 * t0);
    assert_eq!(simulate(&["--effect", "time_scale=1.01", "--t-end", "1", "--dt-out", "0.25"]).rows.len(), 5);
    // The flat plate's added inertia (7.9 % of J for this plate) lengthens the period.
    let t = first_period(&["--rtol", "1e-10", "--effect", "added_inertia=theory"]);
    assert!(t > t0 * 1.03 && t < t0 * 1.045, "added_inertia=theory: {t} s vs {t0} s");
    // Pivot friction large enough to hold the plate: it never moves.
    let csv = simulate(&["--effect", "coulomb_friction=1", "--t-end", "1", "--dt-out", "0.1"]);
    assert!(csv.col("phi_rad").iter().all(|&p| p == phi0()));
}

// ---------------------------------------------------------------------------------------------
// Physics through the CLI

#[test]
fn energy_columns_balance_and_power_is_b_omega_squared() {
    let b = 0.05;
    for extra in [&[][..], &["--fluid-torque", "paper"][..], &["--effect", "viscous_damping=1e-4", "--effect", "coulomb_friction=1e-4"][..]] {
        let mut args = vec!["--flow", "paper", "--spring", "0.5", "--damper", "0.05", "--t-end", "20", "--dt-out", "0.01"];
        args.extend_from_slice(extra);
        let csv = simulate(&args);
        let (em, wf, eh, ed) = (csv.col("mech_energy_j"), csv.col("fluid_work_j"), csv.col("energy_j"), csv.col("dissipated_j"));
        let scale = em.iter().chain(&wf).chain(&eh).chain(&ed).map(|x| x.abs()).fold(0.0, f64::max);
        assert!(*eh.last().unwrap() > 0.0, "the generator harvests");
        for i in 0..csv.rows.len() {
            let lhs = em[i] - em[0];
            let rhs = wf[i] - eh[i] - ed[i];
            assert!(
                (lhs - rhs).abs() <= 1e-6 * scale,
                "{extra:?} row {i}: ΔE_mech = {lhs} J, W_fluid − E_harvested − E_dissipated = {rhs} J (scale {scale} J)"
            );
        }
        let (w, p) = (csv.col("omega_rad_s"), csv.col("power_w"));
        for (w, p) in w.iter().zip(&p) {
            assert!(close(*p, b * w * w, 1e-12 * (1.0 + p)), "P = {p} W, b·φ̇² = {} W", b * w * w);
        }
        // Harvested energy is the integral of the power: monotone.
        assert!(eh.windows(2).all(|x| x[1] >= x[0]));
    }
}

// ---------------------------------------------------------------------------------------------
// sweep

#[test]
fn sweep_prints_a_table_and_the_best_point() {
    let args = ["sweep", "--flow", "paper", "--b-range", "0.01,0.1,3", "--c-range", "0.5,1,2", "--t-end", "15", "--settle", "5"];
    let (out, err) = ok(&args);
    let csv = Csv::parse(&out);
    assert_eq!(csv.rows.len(), 6, "{out}");
    let (b, c, p) = (csv.col(&csv.header[0]), csv.col(&csv.header[1]), csv.col(&csv.header[2]));
    for (i, (bb, cc)) in [(0.01, 0.5), (0.055, 0.5), (0.1, 0.5), (0.01, 1.0), (0.055, 1.0), (0.1, 1.0)].iter().enumerate() {
        assert!(b.iter().zip(&c).any(|(x, y)| close(*x, *bb, 1e-9) && close(*y, *cc, 1e-9)), "grid point {i}: b = {bb}, c = {cc} in {out}");
    }
    assert!(p.iter().all(|x| x.is_finite() && *x >= 0.0));
    let best = err.lines().find(|l| l.starts_with("best:")).unwrap_or_else(|| panic!("no best: line in\n{err}"));
    // The best line names the largest power of the table.
    let pmax = p.iter().cloned().fold(f64::MIN, f64::max);
    let i = p.iter().position(|&x| x == pmax).unwrap();
    assert!(
        best.contains(&format!("b = {:.5}", b[i])) && best.contains(&format!("c = {:.5}", c[i])),
        "{best} vs the table's maximum at b = {}, c = {}",
        b[i],
        c[i]
    );
    // Still air too (the brief's grid).
    let (out, err) = ok(&["sweep", "--b-range", "0.01,0.1,3", "--c-range", "0.5,1,2", "--t-end", "15", "--settle", "5"]);
    assert_eq!(Csv::parse(&out).rows.len(), 6);
    assert!(err.lines().any(|l| l.starts_with("best:")), "{err}");
}

#[test]
fn sweep_writes_the_table_and_a_heat_map() {
    let d = scratch("sweep");
    let (table, png, svg) = (d.join("sweep.csv"), d.join("heat.png"), d.join("heat.svg"));
    for map in [&png, &svg] {
        let (out, _) = ok(&[
            "sweep",
            "--flow",
            "paper",
            "--b-range",
            "0.01,0.1,2",
            "--c-range",
            "0.5,1,2",
            "--t-end",
            "4",
            "--settle",
            "1",
            "--out",
            table.to_str().unwrap(),
            "--heat-map",
            map.to_str().unwrap(),
        ]);
        assert!(out.is_empty());
        assert_eq!(Csv::parse(&std::fs::read_to_string(&table).unwrap()).rows.len(), 4);
    }
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "PNG signature");
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn bad_sweep_input_is_exit_2() {
    let base = ["sweep", "--t-end", "3"];
    for (flag, value, needle) in [
        ("--b-range", "0.01,0.1", "--b-range"),
        ("--b-range", "0.1,0.01,3", "--b-range"),
        ("--b-range", "a,b,c", "--b-range"),
        ("--b-range", "0,1,0", "--b-range"),
        ("--c-range", "0,1,500", "--c-range"),
        ("--settle", "20", "--settle"),
        ("--settle", "3", "--settle"),
        ("--mass", "0", "--mass"),
        ("--flow", "gust", "--flow"),
    ] {
        let mut args = base.to_vec();
        args.extend([flag, value]);
        if flag != "--settle" {
            args.extend(["--settle", "1"]);
        }
        let err = fails(2, &args);
        assert!(err.contains(needle) && err.contains("expected"), "`pendulum {}`:\n{err}", args.join(" "));
    }
}

/// Bug report: when every run of the sweep fails, `sweep` exits 0 and prints
/// "best: b = NaN N·m·s/rad, c = NaN N·m/rad, mean power -inf W (4 runs, 4 failed)". A sweep
/// with no successful run has no best point: it should fail (exit 1) and say why.
#[test]
fn a_sweep_whose_runs_all_fail_is_an_error() {
    let err = fails(1, &["sweep", "--flow", "paper", "--b-range", "0.01,0.1,2", "--c-range", "0.5,1,2", "--t-end", "3", "--settle", "1", "--max-steps", "10"]);
    assert!(!err.contains("NaN"), "{err}");
    assert!(err.contains("step budget"), "the reason is given:\n{err}");
}

/// Bug report: `--heat-map out.txt` runs the whole sweep, then fails with exit 1 and a raw
/// plotters error ("ImageError(Unsupported(…PathExtension(\"txt\")…"). It is bad input: exit 2
/// before the sweep, naming --heat-map and the allowed extensions.
#[test]
fn a_heat_map_with_an_unknown_extension_is_bad_input() {
    let d = scratch("heat-txt");
    let f = d.join("heat.txt");
    let err = fails(2, &["sweep", "--b-range", "0.01,0.1,2", "--c-range", "0.5,1,2", "--t-end", "3", "--settle", "1", "--heat-map", f.to_str().unwrap()]);
    assert!(err.contains("--heat-map") && err.contains(".png") && err.contains(".svg"), "{err}");
}

// ---------------------------------------------------------------------------------------------
// paper

#[test]
fn paper_writes_the_figures_and_the_numbers() {
    let d = scratch("paper");
    let numbers = d.join("numbers.md");
    let (_, _) = ok(&["paper", "--out-dir", d.to_str().unwrap(), "--numbers", numbers.to_str().unwrap()]);
    for fig in ["fig2_decay", "fig5_start_c050", "fig6_start_c025", "fig8_flow", "fig9_power"] {
        let png = d.join(format!("{fig}.png"));
        let bytes = std::fs::read(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        assert!(bytes.len() > 8 && bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{} is a PNG", png.display());
        let svg = d.join(format!("{fig}.svg"));
        let s = std::fs::read_to_string(&svg).unwrap_or_else(|e| panic!("{}: {e}", svg.display()));
        assert!(s.contains("<svg"), "{} is an SVG", svg.display());
    }
    let n = std::fs::read_to_string(&numbers).expect("the numbers file");
    for v in ["1.0774", "1.0764"] {
        assert!(n.contains(v), "numbers mention {v}:\n{n}");
    }
    // Without --numbers the table goes to standard output.
    let (out, _) = ok(&["paper", "--out-dir", d.to_str().unwrap()]);
    assert!(out.contains("1.0774"), "{out}");
}

/// `blind --misspecified`: the per-mechanism table and the wrong verdicts are printed; a case's
/// record can be written and diagnosed in lumped mode.
#[test]
fn blind_misspecified_prints_its_mechanisms_and_writes_a_case() {
    let (out, _) = ok(&["blind", "--misspecified", "--seed", "5", "--count", "4"]);
    assert!(out.contains("per mechanism") && out.contains("accuracy") && out.contains("4 cases"), "{out}");
    let path = scratch("misspecified").join("case.csv");
    let p = path.to_str().unwrap();
    let (_, err) = ok(&["blind", "--misspecified", "--seed", "5", "--case", "1", "--write-csv", p]);
    assert!(err.contains("truth viscous_damping") && err.contains("mechanisms"), "{err}");
    let (report, _) = ok(&["diagnose", p, "--lumped"]);
    assert!(report.contains("Verdict"), "{report}");
}

/// `diagnose --rule-out`: effects the rig cannot have are neither fitted, nor weighed, nor given a
/// limit, and the notes say so; a name that is not an effect is refused with the list of names.
#[test]
fn diagnose_rules_out_what_the_rig_cannot_have() {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/data/realdata/rotary_arm_encoder_1kHz_63deg.csv");
    let (out, _) = ok(&["diagnose", p, "--lumped", "--no-forecast", "--json", "--rule-out", "conical_swing,zero_drift"]);
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
    let names =
        |k: &str| -> Vec<String> { v[k].as_array().unwrap_or_else(|| panic!("{k}")).iter().map(|e| e["effect"].as_str().unwrap_or("").to_string()).collect() };
    assert!(names("effects").contains(&"coulomb_friction".to_string()), "{:?}", names("effects"));
    assert!(!names("limits").is_empty(), "the other effects still get their limits");
    for k in ["effects", "pairs", "limits"] {
        assert!(names(k).iter().all(|n| !n.contains("conical_swing") && !n.contains("zero_drift")), "{k}: {:?}", names(k));
    }
    let notes: Vec<&str> = v["notes"].as_array().unwrap().iter().filter_map(|n| n.as_str()).collect();
    assert!(notes.iter().any(|n| n.contains("ruled out by the settings") && n.contains("conical_swing, zero_drift")), "{notes:?}");
    let err = fails(2, &["diagnose", p, "--lumped", "--rule-out", "conical"]);
    assert!(err.contains("unknown effect 'conical'") && err.contains("conical_swing"), "{err}");
}

/// `diagnose --audit-shooting --json`: the multiple-shooting audit's contract (docs/diagnosis.md,
/// "Command-line contract"): every hypothesis the diagnosis fitted, each with its RSS both ways
/// (the conical ones too), and no miss on this record (the 63° arm).
#[test]
fn diagnose_audit_shooting_json_holds_its_contract() {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/data/realdata/rotary_arm_encoder_1kHz_63deg.csv");
    let (out, _) = ok(&["diagnose", p, "--lumped", "--audit-shooting", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
    assert!(v["n_eff"].as_f64().is_some_and(|n| n > 1.0), "{out}");
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 11, "none, 4 singles and 6 pairs: {out}");
    assert_eq!(rows[0]["hypothesis"], "none");
    for r in rows {
        assert!(r["rss_diagnosis"].as_f64().is_some_and(|x| x > 0.0) && r["phase_locked_diagnosis"].is_boolean(), "{r}");
        match (&r["shooting"]["Ok"], &r["shooting"]["Err"]) {
            (ok, serde_json::Value::Null) => {
                for k in ["rss", "gain_dbic", "behind_best_dbic"] {
                    assert!(ok[k].as_f64().is_some(), "{k}: {r}");
                }
                assert!(ok["segments"].as_u64().is_some_and(|s| s >= 2) && ok["phase_locked"].is_boolean() && ok["converged"].is_boolean(), "{r}");
                assert!(!(ok["gain_dbic"].as_f64().unwrap() > 2.0 && ok["behind_best_dbic"].as_f64().unwrap() < 10.0), "a miss: {r}");
            }
            (_, err) => panic!("every hypothesis of this record can be fitted by multiple shooting, conical swings too: {err} in {r}"),
        }
    }
    // The audit writes no plots: asking for them is a usage error, not a silent no-op.
    let err = fails(2, &["diagnose", p, "--lumped", "--audit-shooting", "--plots", "/tmp/x"]);
    assert!(err.contains("--audit-shooting") && err.contains("--plots"), "{err}");
}
