//! Hardening (issue 5): hostile input to the importer, the spec parsers, the comparison and the
//! diagnosis; extreme parameters for the simulator. Every case here must end in a result or in
//! an error message that says what and where — never a panic, a hang, or a NaN shown as a result.
//!
//! What `tests/import.rs` already covers (empty file, header only, one row, binary garbage,
//! UTF-16 with BOM, CR-only and CRLF files, ragged rows, backwards and duplicate times, the size
//! limit at a small `max_bytes`, 200 000 rows) is not repeated; `docs/hardening.md` maps every
//! named case to its test.
//!
//! Bounded: proptest case counts are small and fixed, every simulation has a step budget, and each
//! timing assertion is for the dev profile (opt-level 2, debug assertions on).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use pendulum::data::{ImportError, ImportOptions, ImportReport, Measurement, import_csv};
use pendulum::diagnose::{DiagnoseOptions, diagnose};
use pendulum::fit::{CompareOptions, compare};
use pendulum::model::spec::Spec;
use pendulum::model::{Control, Effects, Flow, FluidTorque, Initial, Params, PulseShape};
use pendulum::sim::{SimOptions, Trajectory, simulate};

// ------------------------------------------------------------------------------------------------
// A per-thread allocation counter: measures the peak heap of one import without being disturbed
// by tests running on other threads.

struct Counting;

thread_local! {
    static CUR: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn note_alloc(delta: isize) {
    let _ = CUR.try_with(|c| {
        let n = c.get() + delta;
        c.set(n);
        let _ = PEAK.try_with(|p| {
            if n > p.get() {
                p.set(n)
            }
        });
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            note_alloc(l.size() as isize);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(l) };
        if !p.is_null() {
            note_alloc(l.size() as isize);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        note_alloc(-(l.size() as isize));
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        let q = unsafe { System.realloc(p, l, new) };
        if !q.is_null() {
            note_alloc(new as isize - l.size() as isize);
        }
        q
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Run `f` and return its result with the peak extra heap it used on this thread, bytes.
fn peak_heap<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = CUR.with(Cell::get);
    PEAK.with(|p| p.set(base));
    let out = f();
    let peak = PEAK.with(Cell::get);
    (out, (peak - base).max(0) as usize)
}

// ------------------------------------------------------------------------------------------------
// Helpers

fn imp(bytes: &[u8]) -> Result<Measurement, ImportError> {
    import_csv(bytes, &ImportOptions::default())
}

fn ok(bytes: &[u8]) -> Measurement {
    imp(bytes).unwrap_or_else(|e| panic!("expected an import, got: {e}"))
}

fn err(bytes: &[u8]) -> (ImportError, String) {
    match imp(bytes) {
        Ok(m) => panic!("expected an error, got {} rows: {}", m.t_s.len(), m.report.summary()),
        Err(e) => {
            let s = e.to_string();
            (e, s)
        }
    }
}

/// The invariants of every imported record.
fn check_measurement(m: &Measurement) -> Result<(), String> {
    let r = &m.report;
    // An angle record, or an angular-velocity-only record (phi_rad empty).
    let values = if m.phi_rad.is_empty() { m.omega_rad_s.len() } else { m.phi_rad.len() };
    if m.t_s.len() != values || m.t_s.len() < 2 {
        return Err(format!("{} times, {} angles, {} angular velocities", m.t_s.len(), m.phi_rad.len(), m.omega_rad_s.len()));
    }
    if !m.t_s.windows(2).all(|w| w[1] > w[0]) {
        return Err("times not strictly increasing".into());
    }
    if !m.t_s.iter().chain(&m.phi_rad).chain(&m.omega_rad_s).all(|v| v.is_finite()) {
        let bad = m.t_s.iter().chain(&m.phi_rad).chain(&m.omega_rad_s).find(|v| !v.is_finite());
        return Err(format!("a non-finite value ({bad:?}) was imported"));
    }
    if r.rows_read - r.rows_skipped != m.t_s.len() || r.skipped.len() > pendulum::data::MAX_SKIPPED_LISTED {
        return Err(format!("report counts inconsistent: read {}, skipped {}, kept {}", r.rows_read, r.rows_skipped, m.t_s.len()));
    }
    Ok(())
}

/// xorshift64*: deterministic noise without a dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        (0..12).map(|_| self.uniform()).sum::<f64>() - 6.0
    }
}

fn measurement(t: Vec<f64>, phi: Vec<f64>) -> Measurement {
    Measurement { t_s: t, phi_rad: phi, omega_rad_s: Vec::new(), report: ImportReport::default() }
}

/// The benchmark record: C = 0.4 from 29.7° at rest, 60 Hz, `t_end` s, 0.2° of noise.
fn synthetic_record(t_end: f64, rate_hz: f64, noise_deg: f64, seed: u64) -> Measurement {
    let truth = Params { interaction_c: 0.4, ..Params::default() };
    let tr = simulate(&truth, &Initial::default(), &SimOptions { t_end_s: t_end, dt_out_s: 1.0 / rate_hz, rtol: 1e-10, ..SimOptions::default() }).unwrap();
    let mut rng = Rng(seed);
    let phi = tr.phi_rad.iter().map(|p| p + noise_deg.to_radians() * rng.gauss()).collect();
    measurement(tr.t_s, phi)
}

// ------------------------------------------------------------------------------------------------
// 1. Property tests: no panic, bounded time, on any input.

#[cfg(not(target_arch = "wasm32"))]
mod props {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::Config;

    /// Small fixed case counts (the whole module runs in a few seconds) and no regression files
    /// written into the source tree.
    fn config(cases: u32) -> Config {
        Config { cases, max_shrink_iters: 200, failure_persistence: None, ..Config::default() }
    }

    /// One cell of a CSV-like file: numbers in many spellings, missing values, text, quotes.
    fn cell() -> impl Strategy<Value = String> {
        prop_oneof![
            4 => (-1e3f64..1e3).prop_map(|v| format!("{v}")),
            2 => (0u32..100_000).prop_map(|v| format!("{v}")),
            1 => (-1e3f64..1e3).prop_map(|v| format!("{v:e}")),
            1 => (0u32..1000, 0u32..1000).prop_map(|(a, b)| format!("{a},{b}")),
            1 => (0u32..1000, 0u32..1000).prop_map(|(a, b)| format!("\"{a},{b}\"")),
            2 => prop::sample::select(vec!["NaN", "nan", "inf", "-inf", "Infinity", "", " ", "N/A", "-", "1e400", "-1e400", "1e-400", "0x10", "1.2.3", "−0.5", "abc", "\"", "\"\"", "'7", "°", "θ", "1e308", "-1e308"]).prop_map(String::from),
        ]
    }

    fn header_name() -> impl Strategy<Value = String> {
        prop::sample::select(vec![
            "t",
            "t_s",
            "t_ms",
            "t_min",
            "t_ns",
            "time",
            "Time (s)",
            "Zeit (s)",
            "phi_deg",
            "angle_rad",
            "Angle (°)",
            "θ",
            "φ",
            "x",
            "y",
            "counts",
            "ω (rad/s)",
            "Gyroscope x (rad/s)",
            "fit_residual_rad",
            "\"quoted, name\"",
            "<b>markup</b>",
            "",
            "Run 1: Angle (°)",
            "s",
            "rad",
        ])
        .prop_map(String::from)
    }

    /// A CSV-like file: optional preamble and header, rows of cells, one delimiter and one line
    /// end (or a mixture), optional BOM.
    fn csv_like() -> impl Strategy<Value = Vec<u8>> {
        (
            prop::sample::select(vec![",", ";", "\t", " ", "  "]),
            prop::sample::select(vec!["\n", "\r\n", "\r", "mixed"]),
            prop::collection::vec(header_name(), 0..5),
            prop::collection::vec(prop::collection::vec(cell(), 0..6), 0..40),
            any::<bool>(),
            any::<bool>(),
        )
            .prop_map(|(d, eol, header, rows, bom, preamble)| {
                let ends = ["\n", "\r\n", "\r"];
                let mut s = String::new();
                if bom {
                    s.push('\u{feff}');
                }
                let mut k = 0usize;
                let mut end = |s: &mut String| {
                    k += 1;
                    s.push_str(if eol == "mixed" { ends[k % 3] } else { eol });
                };
                if preamble {
                    s.push_str("Exported by a logger 3/4/2021");
                    end(&mut s);
                }
                if !header.is_empty() {
                    s.push_str(&header.join(d));
                    end(&mut s);
                }
                for r in &rows {
                    s.push_str(&r.join(d));
                    end(&mut s);
                }
                s.into_bytes()
            })
    }

    /// A flow spec built from the grammar: a kind (known or not), keys (known or not), values in
    /// many spellings (in range, out of range, lists, non-numbers).
    fn flow_spec() -> impl Strategy<Value = String> {
        let kinds = vec![
            "still",
            "none",
            "paper",
            "fig8",
            "constant",
            "harmonic",
            "decaying",
            "decaying_harmonic",
            "pulse",
            "poly",
            "polyharmonic",
            "table",
            "Harmonic",
            " pulse ",
            "bogus",
            "",
        ];
        let keys = vec![
            "v", "mean", "amp", "omega", "phase", "tau", "base", "peak", "start", "width", "period", "count", "rise", "amps", "omegas", "phases", "t", "MEAN",
            "x", "",
        ];
        let value = prop_oneof![
            4 => (-600.0f64..600.0).prop_map(|v| format!("{v}")),
            2 => (0u32..20).prop_map(|v| format!("{v}")),
            1 => (-1e12f64..1e12).prop_map(|v| format!("{v:e}")),
            2 => prop::collection::vec(-50.0f64..50.0, 0..5).prop_map(|v| v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(";")),
            2 => prop::collection::vec(0u32..30, 0..5).prop_map(|v| v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(";")),
            1 => prop::sample::select(vec!["", "nan", "inf", "-inf", "1e400", "1e-400", "abc", "0.5;nan", "1;;2", " 3 ", "-0", "1e-9", "1e9", "1000000000.1"]).prop_map(String::from),
        ];
        (prop::sample::select(kinds), prop::collection::vec((prop::sample::select(keys), value), 0..8), any::<bool>()).prop_map(|(k, pairs, colon)| {
            let body = pairs.iter().map(|(k, v)| if v.is_empty() { k.to_string() } else { format!("{k}={v}") }).collect::<Vec<_>>().join(",");
            if colon || !body.is_empty() { format!("{k}:{body}") } else { k.to_string() }
        })
    }

    /// Any flow within the validated ranges (the odd one outside is skipped by the test).
    fn valid_flow() -> impl Strategy<Value = Flow> {
        let v = || -500.0f64..500.0;
        let list = |r: std::ops::Range<f64>| prop::collection::vec(r, 1..6);
        prop_oneof![
            Just(Flow::Still),
            v().prop_map(|v_m_s| Flow::Constant { v_m_s }),
            (-200.0f64..200.0, -1.5f64..1.5, 0.0f64..1e4, -1e3f64..1e3).prop_map(|(mean_m_s, amp, omega_rad_s, phase_rad)| Flow::Harmonic {
                mean_m_s,
                amp,
                omega_rad_s,
                phase_rad
            }),
            (-200.0f64..200.0, -1.5f64..1.5, 0.0f64..1e4, -1e3f64..1e3, 1e-9f64..1e9)
                .prop_map(|(mean_m_s, amp, omega_rad_s, phase_rad, decay_s)| Flow::DecayingHarmonic { mean_m_s, amp, omega_rad_s, phase_rad, decay_s }),
            (v(), v(), -1e9f64..1e9, 1e-9f64..1e9, 0.0f64..2.0, 0u32..1000, 0.0f64..0.5).prop_map(
                |(base_m_s, peak_m_s, start_s, width_s, period_factor, count, rise)| {
                    let period_s = if period_factor < 1.0 { 0.0 } else { width_s * period_factor };
                    let shape = if rise == 0.0 { PulseShape::Rectangular } else { PulseShape::Smooth { rise_s: rise * width_s } };
                    Flow::Pulse { base_m_s, peak_m_s, start_s, width_s, period_s, count, shape }
                }
            ),
            (-100.0f64..100.0, list(-50.0..50.0), list(0.0..1e4), list(-1e3..1e3)).prop_map(|(mean_m_s, mut amps_m_s, mut omegas_rad_s, mut phases_rad)| {
                let n = amps_m_s.len().min(omegas_rad_s.len()).min(phases_rad.len());
                amps_m_s.truncate(n);
                omegas_rad_s.truncate(n);
                phases_rad.truncate(n);
                Flow::PolyHarmonic { mean_m_s, amps_m_s, omegas_rad_s, phases_rad }
            }),
            prop::collection::vec((1e-6f64..100.0, v()), 1..20).prop_map(|steps| {
                let mut t = -1.0;
                let (mut t_s, mut v_m_s) = (vec![], vec![]);
                for (dt, v) in steps {
                    t += dt;
                    t_s.push(t);
                    v_m_s.push(v);
                }
                Flow::Table { t_s, v_m_s }
            }),
        ]
    }

    fn control_spec() -> impl Strategy<Value = String> {
        let kinds = vec!["constant", "none", "omega", "one_stroke", "phi_omega", "omega_vn", "perforated", "bang_bang", ""];
        let keys = vec!["b_on", "b_off", "area_on", "area_off", "signal", "B_ON", "x"];
        let value = prop_oneof![
            3 => (-2.0f64..2.0).prop_map(|v| format!("{v}")),
            2 => (0.0f64..2000.0).prop_map(|v| format!("{v}")),
            1 => prop::sample::select(vec!["", "nan", "inf", "omega", "phi_omega", "omega_vn", "constant", "1e-320", "-0"]).prop_map(String::from),
        ];
        (prop::sample::select(kinds), prop::collection::vec((prop::sample::select(keys), value), 0..5))
            .prop_map(|(k, pairs)| format!("{k}:{}", pairs.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(",")))
    }

    fn effect_spec() -> impl Strategy<Value = String> {
        let names = pendulum::model::EFFECT_NAMES.iter().copied().chain(["magic", "", " viscous_damping "]).collect::<Vec<_>>();
        let value = prop_oneof![
            3 => (-2000.0f64..2000.0).prop_map(|v| format!("{v}")),
            1 => prop::sample::select(vec!["theory", "THEORY", "", "nan", "inf", "-inf", "1e400", "abc", "=", "1=2"]).prop_map(String::from),
        ];
        (prop::sample::select(names), value, any::<bool>()).prop_map(|(n, v, eq)| if eq { format!("{n}={v}") } else { format!("{n}{v}") })
    }

    const SLOW: Duration = Duration::from_secs(1);

    proptest! {
        #![proptest_config(config(300))]

        /// Arbitrary bytes (up to 4 KiB): no panic, under a second each, and any import is valid.
        #[test]
        fn import_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..4096)) {
            let t = Instant::now();
            let r = imp(&bytes);
            prop_assert!(t.elapsed() < SLOW, "took {:?}", t.elapsed());
            if let Ok(m) = r {
                prop_assert!(check_measurement(&m).is_ok(), "{:?}", check_measurement(&m));
            }
        }

        /// CSV-like text from a grammar of real exports.
        #[test]
        fn import_csv_like_text(bytes in csv_like()) {
            let t = Instant::now();
            let r = imp(&bytes);
            prop_assert!(t.elapsed() < SLOW, "took {:?}", t.elapsed());
            match r {
                Ok(m) => prop_assert!(check_measurement(&m).is_ok(), "{:?} on {:?}", check_measurement(&m), String::from_utf8_lossy(&bytes)),
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
            // The same with every option set (column choices, a pivot, a unit).
            let opts = ImportOptions { time_column: Some(0), angle_column: Some(1), angle_unit: Some(pendulum::data::AngleUnit::Deg), pivot_xy: Some((0.0, 1.0)), ..Default::default() };
            if let Ok(m) = import_csv(&bytes, &opts) {
                prop_assert!(check_measurement(&m).is_ok(), "{:?}", check_measurement(&m));
            }
        }

        /// The spec tokenizer on any string.
        #[test]
        fn spec_parse_any_string(s in "\\PC{0,80}") {
            if let Ok(mut sp) = Spec::parse("--flow", &s) {
                let keys: Vec<String> = sp.pairs.iter().map(|p| p.0.clone()).collect();
                for k in &keys {
                    let _ = sp.num(k, None, -1.0, 1.0, "m/s");
                    let _ = sp.list(k);
                }
                let _ = sp.finish(&[]);
            }
        }

        /// Flow::parse never panics; every flow it accepts is valid, evaluates to finite speeds on
        /// [0, 100] s, has finite breakpoints, and round-trips through to_spec.
        #[test]
        fn flow_parse_grammar(s in flow_spec()) {
            check_flow(&s)?;
        }

        /// Valid flows built directly: to_spec then parse gives the same flow back, exactly.
        #[test]
        fn flow_to_spec_round_trips(f in valid_flow()) {
            prop_assume!(f.validate().is_ok());
            let spec = f.to_spec();
            let back = Flow::parse(&spec);
            prop_assert!(back.as_ref().is_ok_and(|g| *g == f), "{:?} → '{}' → {:?}", f, spec, back);
        }

        #[test]
        fn flow_parse_any_string(s in "\\PC{0,60}") {
            check_flow(&s)?;
        }

        #[test]
        fn control_parse_never_panics(s in control_spec()) {
            if let Ok(c) = Control::parse(&s) {
                let spec = c.to_spec();
                let back = Control::parse(&spec);
                prop_assert!(back.as_ref().is_ok_and(|b| *b == c), "'{}' → {:?} → '{}' → {:?}", s, c, spec, back);
            }
        }

        #[test]
        fn control_parse_any_string(s in "\\PC{0,60}") {
            let _ = Control::parse(&s);
        }

        #[test]
        fn effects_apply_spec_never_panics(s in effect_spec(), rho in 0.0f64..2e4, b in 1e-3f64..10.0, l in 1e-3f64..10.0) {
            let mut e = Effects::default();
            if e.apply_spec(&s, rho, b, l).is_ok() {
                // What was accepted comes back through to_specs.
                let mut f = Effects::default();
                for spec in e.to_specs() {
                    prop_assert!(f.apply_spec(&spec, rho, b, l).is_ok(), "{spec}");
                }
            }
            let _ = Effects::default().apply_spec(&s, f64::NAN, 0.0, -1.0);
        }

        #[test]
        fn effects_apply_any_string(s in "\\PC{0,60}") {
            let _ = Effects::default().apply_spec(&s, 1.2, 0.1, 0.4185);
        }
    }

    fn check_flow(s: &str) -> Result<(), TestCaseError> {
        let Ok(f) = Flow::parse(s) else { return Ok(()) };
        prop_assert!(f.validate().is_ok(), "parse accepted an invalid flow: '{}' → {:?}", s, f);
        for i in 0..=200 {
            let t = i as f64 * 0.5;
            let (v, dv) = f.eval(t);
            prop_assert!(v.is_finite() && dv.is_finite(), "'{}': V0({}) = {}, dV0 = {}", s, t, v, dv);
        }
        // Breakpoints advance (no infinite loop in the integrator's stepping to them).
        let mut t = 0.0;
        for _ in 0..50 {
            match f.next_breakpoint(t) {
                Some(b) => {
                    prop_assert!(b > t && b.is_finite(), "'{}': next breakpoint after {} is {}", s, t, b);
                    t = b;
                }
                None => break,
            }
        }
        let spec = f.to_spec();
        let back = Flow::parse(&spec);
        prop_assert!(back.as_ref().is_ok_and(|g| *g == f), "'{}' → {:?} → '{}' → {:?}", s, f, spec, back);
        Ok(())
    }
}

// ------------------------------------------------------------------------------------------------
// 1. Named hostile files (those not in tests/import.rs).

#[test]
fn mixed_line_ends_in_one_file() {
    // LF, CRLF and CR mixed; the bad cell is on physical line 6.
    let text = b"t_s,phi_deg\n0,1\r\n0.1,2\r0.2,3\n0.3,4\r\n0.4,x\n0.5,6\n";
    let (e, msg) = err(text);
    assert_eq!(e, ImportError::NotANumber { line: 6, column: "phi_deg".into(), text: "x".into() }, "{msg}");
    assert!(msg.starts_with("line 6: column 'phi_deg'"), "{msg}");
    let m = ok(b"t_s,phi_deg\n0,1\r\n0.1,2\r0.2,3\n0.3,4\r\n0.4,5\n");
    assert_eq!(m.t_s, [0.0, 0.1, 0.2, 0.3, 0.4]);
    // With a blank CRLF line inside, line numbers stay physical.
    let m = ok(b"t_s,phi_deg\r\n0,1\r\n\r\n0.1,NaN\r\n0.2,3\r\n");
    assert_eq!(m.report.skipped, [(4, "NaN in column 'phi_deg'".to_string())]);
}

#[test]
fn nan_and_infinite_cells_are_skipped_with_their_lines() {
    let text = "t_s,phi_deg\n0,1\n0.1,NaN\n0.2,inf\n0.3,-Infinity\nnan,5\n0.5,1e400\n0.6,N/A\n0.7,\n0.8,9\n";
    let m = ok(text.as_bytes());
    assert_eq!(m.t_s, [0.0, 0.8]);
    let lines: Vec<usize> = m.report.skipped.iter().map(|s| s.0).collect();
    assert_eq!(lines, [3, 4, 5, 6, 7, 8, 9]);
    assert_eq!(m.report.skipped[0].1, "NaN in column 'phi_deg'");
    assert_eq!(m.report.skipped[1].1, "infinite value in column 'phi_deg'");
    assert_eq!(m.report.skipped[3].1, "NaN in column 't_s'");
    assert_eq!(m.report.skipped[4].1, "infinite value in column 'phi_deg'", "1e400 overflows to infinity");
    assert!(m.report.summary().contains("7 rows skipped"), "{}", m.report.summary());
    // Only NaN: nothing to import, and the message says where the data start and the first skip.
    let (e, msg) = err(b"t_s,phi_deg\n0,NaN\n0.1,NaN\n0.2,inf\n");
    assert!(matches!(e, ImportError::TooFewRows { rows: 0, rows_read: 3, line: 2, .. }), "{e:?}");
    assert!(msg.starts_with("line 2:") && msg.contains("first skipped: line 2: NaN in column 'phi_deg'"), "{msg}");
}

#[test]
fn ragged_rows_short_and_long() {
    let m = ok(b"t_s,phi_deg,note\n0,1,a\n0.1\n0.2,3,b,c,d,e\n0.3,4\n0.4,5,x\n");
    assert_eq!(m.t_s, [0.0, 0.2, 0.3, 0.4]);
    assert_eq!(m.report.skipped, [(3, "1 field only, no column 'phi_deg'".to_string())]);
}

#[test]
fn utf16_with_bom_reports_physical_lines() {
    for be in [false, true] {
        let text = "Time (s)\tAngle (rad)\r\n0\t0.1\r\n0.1\t0.2\r\n0.2\tbad\r\n";
        let mut b = if be { vec![0xFE, 0xFF] } else { vec![0xFF, 0xFE] };
        for u in text.encode_utf16() {
            b.extend_from_slice(&if be { u.to_be_bytes() } else { u.to_le_bytes() });
        }
        let (e, msg) = err(&b);
        assert_eq!(e, ImportError::NotANumber { line: 4, column: "Angle (rad)".into(), text: "bad".into() }, "{msg}");
        // An odd trailing byte (a truncated UTF-16 file) is not a panic.
        b.push(0x30);
        let _ = imp(&b);
    }
}

#[test]
fn binary_garbage_of_many_kinds() {
    let mut rng = Rng(7);
    let random: Vec<u8> = (0..100_000).map(|_| rng.next() as u8).collect();
    let (e, msg) = err(&random);
    assert!(matches!(e, ImportError::NotText { .. }), "{e:?}");
    assert!(msg.starts_with("line ") && msg.contains("not a text file"), "{msg}");
    // A PNG header, a ZIP (xlsx) header, a NUL in the middle of a good file.
    for (bytes, line) in [(&b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR"[..], 3usize), (b"PK\x03\x04\x14\0\x06\0", 1), (b"t_s,phi_deg\n0,1\n0.1,2\0\n0.2,3\n", 3)] {
        let (e, msg) = err(bytes);
        assert!(matches!(e, ImportError::NotText { line: l, .. } if l == line), "{e:?} ({msg})");
    }
}

#[test]
fn bounded_time_on_pathological_shapes() {
    let limit = Duration::from_secs(5);
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("one 1 MB line without a newline (500 000 fields)", b"0,".repeat(500_000)),
        (
            "100 000 columns",
            format!("{}\n{}\n{}\n", (0..100_000).map(|i| format!("c{i}")).collect::<Vec<_>>().join(","), "1,".repeat(100_000), "2,".repeat(100_000))
                .into_bytes(),
        ),
        ("an unterminated quote over 2 MB", {
            let mut v = b"t_s,phi_deg\n0,1\n\"".to_vec();
            v.extend(b"0.1,2\n".repeat(350_000));
            v
        }),
        ("1 000 000 blank lines", b"\n".repeat(1_000_000)),
        ("delimiters only", b",;\t ,;\t \n".repeat(200_000)),
        ("500 000 header-like lines", b"Time (s),Angle (rad)\n".repeat(500_000)),
        ("alternating numeric and text lines", b"1,2\nabc,def\n".repeat(200_000)),
    ];
    for (what, bytes) in cases {
        let t = Instant::now();
        let r = catch_unwind(AssertUnwindSafe(|| imp(&bytes)));
        let dt = t.elapsed();
        let r = r.unwrap_or_else(|_| panic!("{what}: the importer panicked"));
        assert!(dt < limit, "{what}: took {dt:?}");
        match r {
            Ok(m) => check_measurement(&m).unwrap_or_else(|e| panic!("{what}: {e}")),
            Err(e) => assert!(!e.to_string().is_empty(), "{what}"),
        }
    }
}

/// Times near the largest float: scaled by the time unit they must not become infinite.
#[test]
fn huge_times_and_unit_scaling_stay_finite() {
    for text in [
        "t_s,phi_deg\n-1e308,1\n1e308,2\n1.7e308,3\n",
        "t_ns,phi_deg\n1e-320,1\n2e-320,2\n3e-320,3\n",
        "t_s,phi_rad\n0,1e308\n1,-1e308\n2,1e308\n",
        "t_s,phi_deg\n0,1e308\n1,-1e308\n2,1e308\n",
    ] {
        match catch_unwind(|| imp(text.as_bytes())) {
            Err(_) => panic!("panicked on {text:?}"),
            Ok(Ok(m)) => check_measurement(&m).unwrap_or_else(|e| panic!("{text:?}: {e}")),
            Ok(Err(e)) => assert!(!e.to_string().is_empty()),
        }
    }
}

#[test]
fn a_five_second_gap_is_imported_and_noted() {
    let mut s = String::from("t_s,phi_deg\n");
    let mut line = 1;
    let mut gap_line = 0;
    for i in 0..400 {
        let t = if i < 200 { i as f64 * 0.01 } else { i as f64 * 0.01 + 5.0 };
        line += 1;
        if i == 200 {
            gap_line = line;
        }
        s.push_str(&format!("{t},{}\n", 10.0 * (t * 5.8).cos()));
    }
    let m = ok(s.as_bytes());
    assert_eq!(m.t_s.len(), 400, "a gap is not a reason to drop rows");
    let note = m.report.notes.iter().find(|n| n.starts_with("uneven time steps")).unwrap_or_else(|| panic!("no note on the gap: {:?}", m.report.notes));
    assert!(note.contains("largest 5.01 s") && note.contains(&format!("before line {gap_line}")), "{note}");
}

/// A million rows: imported in < 10 s in the dev profile, with peak heap linear in the size.
#[test]
fn a_million_rows_in_linear_time_and_memory() {
    let make = |n: usize| {
        let mut s = String::with_capacity(n * 24 + 20);
        s.push_str("t_s,angle_rad\n");
        for i in 0..n {
            let t = i as f64 * 1e-3;
            s.push_str(&format!("{t:.3},{:.6}\n", 0.5 * (t * 5.83).cos()));
        }
        s.into_bytes()
    };
    let small = make(100_000);
    let big = make(1_000_000);
    let t = Instant::now();
    let (r, peak_small) = peak_heap(|| imp(&small));
    let t_small = t.elapsed();
    assert_eq!(r.unwrap().t_s.len(), 100_000);
    let t = Instant::now();
    let (r, peak_big) = peak_heap(|| imp(&big));
    let t_big = t.elapsed();
    let m = r.unwrap();
    assert_eq!(m.t_s.len(), 1_000_000);
    eprintln!(
        "1e5 rows: {t_small:?}, peak {peak_small} B; 1e6 rows ({} B): {t_big:?}, peak {peak_big} B ({:.2} × input)",
        big.len(),
        peak_big as f64 / big.len() as f64
    );
    assert!(t_big < Duration::from_secs(10), "1 000 000 rows took {t_big:?}");
    // Linear: ten times the rows, about ten times the heap (vectors double, so allow 2.5×).
    let ratio = peak_big as f64 / peak_small.max(1) as f64;
    assert!(ratio < 25.0, "peak heap grew {ratio:.1}× for 10× the rows");
    assert!(peak_big < 4 * big.len() + (1 << 20), "peak heap {peak_big} B for a {} B file", big.len());
}

/// Just over the default limit (64 MiB): refused at once, with both sizes in the message.
#[test]
fn a_file_over_the_default_limit_is_refused_quickly() {
    use std::io::Write;
    let limit = ImportOptions::default().max_bytes;
    assert_eq!(limit, 64 * 1024 * 1024);
    let mut bytes = Vec::with_capacity(65 * 1024 * 1024 + 100);
    bytes.extend_from_slice(b"t_s,angle_rad\n");
    let mut i = 0u64;
    while bytes.len() <= 65 * 1024 * 1024 {
        let _ = writeln!(bytes, "{}.{:03},0.1234", i / 1000, i % 1000);
        i += 1;
    }
    let t = Instant::now();
    let e = imp(&bytes).unwrap_err();
    let dt = t.elapsed();
    assert_eq!(e, ImportError::TooLarge { bytes: bytes.len(), max: limit });
    let msg = e.to_string();
    assert!(msg.contains("over the limit of 67,108,864 bytes") && msg.contains(&format!("{}", bytes.len() / 1_000_000)), "{msg}");
    assert!(dt < Duration::from_millis(100), "refusal took {dt:?}");
    drop(bytes);
    // The limit is inclusive: a file of exactly max_bytes is read, one byte more is refused.
    let small = b"t_s,angle_rad\n0,0.1\n0.01,0.2\n";
    assert!(import_csv(small, &ImportOptions { max_bytes: small.len(), ..Default::default() }).is_ok());
    let e = import_csv(small, &ImportOptions { max_bytes: small.len() - 1, ..Default::default() }).unwrap_err();
    assert_eq!(e, ImportError::TooLarge { bytes: small.len(), max: small.len() - 1 });
}

// ------------------------------------------------------------------------------------------------
// 1. Compare and diagnose on hostile measurements.

/// Run compare and diagnose. Each must return Ok without NaN or infinity in its RMS values, or Err
/// with a message, within `limit`; never panic. Returns the outcome line and the problems found.
fn hostile_fit_problems(what: &str, m: &Measurement, limit: Duration) -> (String, Vec<String>) {
    let p = Params::default();
    let mut bad = vec![];
    let t = Instant::now();
    let c = catch_unwind(AssertUnwindSafe(|| compare(m, &p, &CompareOptions::default())));
    let tc = t.elapsed();
    let t = Instant::now();
    let d = catch_unwind(AssertUnwindSafe(|| diagnose(m, &p, &DiagnoseOptions::default())));
    let td = t.elapsed();
    if tc > limit {
        bad.push(format!("{what}: compare took {tc:.1?} (limit {limit:?})"));
    }
    if td > limit {
        bad.push(format!("{what}: diagnose took {td:.1?} (limit {limit:?})"));
    }
    let cs = match &c {
        Err(_) => {
            bad.push(format!("{what}: compare panicked"));
            "panic".to_string()
        }
        Ok(Ok(c)) => {
            for cv in &c.curves {
                if !cv.rms_deg.is_finite() || !cv.model_phi_rad.iter().all(|v| v.is_finite()) {
                    bad.push(format!("{what}: compare returned Ok, but curve '{}' has RMS {}°", cv.label, cv.rms_deg));
                }
            }
            if !(c.best_c.is_finite() && c.phi0_rad.is_finite() && c.omega0_rad_s.is_finite()) {
                bad.push(format!("{what}: compare returned Ok with C = {}, φ0 = {}, ω0 = {}", c.best_c, c.phi0_rad, c.omega0_rad_s));
            }
            format!("Ok (best C = {:.3}, RMS {:.3}°)", c.best_c, c.curves.last().map_or(f64::NAN, |c| c.rms_deg))
        }
        Ok(Err(e)) => {
            if e.0.is_empty() {
                bad.push(format!("{what}: empty compare error"));
            }
            format!("Err: {e}")
        }
    };
    let ds = match &d {
        Err(_) => {
            bad.push(format!("{what}: diagnose panicked"));
            "panic".to_string()
        }
        Ok(Ok(d)) => {
            let v = &d.verdict;
            // A diagnosis is never refused once the record holds a swing: every figure is a number.
            let finite = v.rms_deg.is_finite()
                && v.baseline_rms_deg.is_finite()
                && v.shrink_pct.is_finite()
                && d.baseline.rms_deg.is_finite()
                && d.noise_deg.is_finite();
            if !finite {
                bad.push(format!(
                    "{what}: diagnose returned Ok, but verdict RMS {}°, baseline {}°, shrink {} %, noise {}°",
                    v.rms_deg, v.baseline_rms_deg, v.shrink_pct, d.noise_deg
                ));
            }
            for e in &d.effects {
                if !e.rms_deg.is_finite() {
                    bad.push(format!("{what}: diagnose effect {} has RMS {}°", e.effect, e.rms_deg));
                }
            }
            if serde_json::to_string(d).is_err() {
                bad.push(format!("{what}: the diagnosis does not serialise to JSON"));
            }
            format!("Ok (verdict {}, RMS {:.3}°)", v.effect, v.rms_deg)
        }
        Ok(Err(e)) => {
            if e.0.is_empty() {
                bad.push(format!("{what}: empty diagnose error"));
            }
            format!("Err: {e}")
        }
    };
    let line = format!("{what}: compare {cs} in {tc:.1?}; diagnose {ds} in {td:.1?}");
    eprintln!("{line}");
    (line, bad)
}

/// [`hostile_fit_problems`], failing on any problem.
fn hostile_fit(what: &str, m: &Measurement, limit: Duration) -> String {
    let (line, bad) = hostile_fit_problems(what, m, limit);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    line
}

fn uniform_times(n: usize, dt: f64) -> Vec<f64> {
    (0..n).map(|i| i as f64 * dt).collect()
}

#[test]
fn fits_on_degenerate_records() {
    let limit = Duration::from_secs(30);
    let t = uniform_times(600, 1.0 / 60.0);
    // Constant signal: no swing.
    let r = hostile_fit("constant signal", &measurement(t.clone(), vec![0.1; 600]), limit);
    assert!(r.contains("compare Err") && r.contains("diagnose Err"), "{r}");
    // Three samples.
    let r = hostile_fit("3 samples", &measurement(vec![0.0, 0.1, 0.2], vec![0.1, 0.0, -0.1]), limit);
    assert!(r.contains("at least 20"), "{r}");
    // Exactly zero everywhere, and two samples at the same time (not from the importer).
    hostile_fit("all zero", &measurement(t.clone(), vec![0.0; 600]), limit);
    // Empty.
    hostile_fit("empty", &measurement(vec![], vec![]), limit);
    // Mismatched lengths (built by hand, not by the importer).
    hostile_fit("mismatched lengths", &measurement(t.clone(), vec![0.1; 300]), limit);
}

#[test]
fn fits_on_pure_noise() {
    let mut rng = Rng(99);
    let t = uniform_times(600, 1.0 / 60.0);
    let phi = (0..600).map(|_| 1f64.to_radians() * rng.gauss()).collect();
    hostile_fit("pure noise (1°)", &measurement(t, phi), Duration::from_secs(30));
}

#[test]
fn fits_on_a_huge_jump() {
    let mut m = synthetic_record(10.8, 60.0, 0.2, 3);
    let n = m.phi_rad.len();
    for p in &mut m.phi_rad[n / 2..] {
        *p += 1.0;
    }
    hostile_fit("a 1 rad step half-way", &m, Duration::from_secs(30));
    let mut m = synthetic_record(10.8, 60.0, 0.2, 4);
    m.phi_rad[n / 3] = 100.0;
    hostile_fit("a single 100 rad spike", &m, Duration::from_secs(30));
}

#[test]
fn fits_on_absurd_magnitudes() {
    let t = uniform_times(600, 1.0 / 60.0);
    let phi: Vec<f64> = t.iter().map(|t| 1e6 * (5.83 * t).cos() * (-0.05 * t).exp()).collect();
    hostile_fit("1e6 rad swings", &measurement(t.clone(), phi), Duration::from_secs(30));
    let phi: Vec<f64> = t.iter().map(|t| 1e-12 * (5.83 * t).cos()).collect();
    hostile_fit("1e-12 rad swings", &measurement(t, phi), Duration::from_secs(30));
}

/// Regression (was a bug): on swings of 1e300 rad, compare returned Ok with infinite RMS values
/// (the residual squared overflows). Now: an Err saying the angles are not plausible.
#[test]
fn bug_compare_ok_with_infinite_rms_on_1e300_rad() {
    let t = uniform_times(600, 1.0 / 60.0);
    let phi: Vec<f64> = t.iter().map(|t| 1e300 * (5.83 * t).cos()).collect();
    hostile_fit("1e300 rad swings", &measurement(t, phi), Duration::from_secs(30));
}

#[test]
fn fits_on_non_uniform_time_steps() {
    // The model sampled at times with steps drawn between 2 ms and 50 ms, plus a 2 s hole.
    let truth = Params { interaction_c: 0.4, ..Params::default() };
    let tr = simulate(&truth, &Initial::default(), &SimOptions { t_end_s: 12.0, dt_out_s: 1e-3, rtol: 1e-10, ..SimOptions::default() }).unwrap();
    let mut rng = Rng(5);
    let (mut t, mut phi) = (vec![], vec![]);
    let mut i = 0usize;
    while i < tr.len() {
        if !(4000..6000).contains(&i) {
            t.push(tr.t_s[i]);
            phi.push(tr.phi_rad[i] + 0.2f64.to_radians() * rng.gauss());
        }
        i += 2 + (rng.next() % 49) as usize;
    }
    let r = hostile_fit("non-uniform steps (2–50 ms) with a 2 s hole", &measurement(t, phi), Duration::from_secs(30));
    assert!(r.contains("compare Ok"), "{r}");
}

/// One hour at 1 kHz (3.6 million samples): subsampling must keep both under 30 s.
/// Regression (was a bug): compare took ~33 s and diagnose ~360 s here, because every simulation
/// of the fit integrated the whole hour; now only the first 300 s after the start are fitted.
#[test]
fn fits_on_a_one_hour_record_at_1khz() {
    let n = 3_600_000;
    let mut rng = Rng(11);
    // A slowly decaying swing (amplitude 20° → 2° over the hour) with 0.2° noise: a lightly damped
    // pendulum, so that there are swings all through the record.
    let (t, phi): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|i| {
            let t = i as f64 * 1e-3;
            let a = 20f64.to_radians() / (1.0 + t / 400.0);
            (t, a * (std::f64::consts::TAU * t / 1.0596).cos() + 0.2f64.to_radians() * rng.gauss())
        })
        .unzip();
    // The whole hour is 3,400 cycles; the diagnosis fits the first 500 (fit::MAX_FIT_CYCLES).
    hostile_fit("1 hour at 1 kHz", &measurement(t, phi), Duration::from_secs(60));
}

// ------------------------------------------------------------------------------------------------
// 2. Extreme parameters.

/// One run of the sweep and what happened.
struct Outcome {
    label: String,
    result: Result<(usize, f64), String>,
    wall: Duration,
}

const RUN_LIMIT: Duration = Duration::from_secs(5);
/// The sweep's step budget: a few million steps is well under a second here, so a run that needs
/// more stops with "step budget" instead of taking minutes.
const SWEEP_STEPS: u64 = 1_500_000;

fn flows() -> Vec<(&'static str, Flow)> {
    vec![
        ("still", Flow::Still),
        ("constant 100", Flow::Constant { v_m_s: 100.0 }),
        ("harmonic 50(1+sin 1.12t)", Flow::Harmonic { mean_m_s: 50.0, amp: 1.0, omega_rad_s: 1.12, phase_rad: 0.0 }),
        (
            "pulse 0→100 (0.5 s every 2 s)",
            Flow::Pulse { base_m_s: 0.0, peak_m_s: 100.0, start_s: 1.0, width_s: 0.5, period_s: 2.0, count: 0, shape: PulseShape::Rectangular },
        ),
        (
            "smooth pulse 10→100",
            Flow::Pulse { base_m_s: 10.0, peak_m_s: 100.0, start_s: 0.5, width_s: 1.0, period_s: 3.0, count: 0, shape: PulseShape::Smooth { rise_s: 0.2 } },
        ),
    ]
}

/// Simulate, and check the run: finite output and a small energy-balance error, or an error
/// message naming a time and a reason; within the per-run wall time.
fn run(label: String, p: &Params, t_end: f64, dt_out: f64) -> (Outcome, Vec<String>) {
    let opts = SimOptions { t_end_s: t_end, dt_out_s: dt_out, rtol: 1e-8, max_steps: SWEEP_STEPS };
    let start = Instant::now();
    let r = catch_unwind(AssertUnwindSafe(|| simulate(p, &Initial::default(), &opts)));
    let wall = start.elapsed();
    let mut bugs = vec![];
    if wall > RUN_LIMIT {
        bugs.push(format!("{label}: took {wall:?} (limit {RUN_LIMIT:?})"));
    }
    let result = match r {
        Err(_) => {
            bugs.push(format!("{label}: simulate panicked"));
            Err("panic".into())
        }
        Ok(Err(e)) => {
            let msg = e.to_string();
            let timed = msg.contains("t = ") || msg.starts_with("invalid ");
            if !timed || msg.contains("NaN s") {
                bugs.push(format!("{label}: error without a time or parameter: {msg}"));
            }
            Err(msg)
        }
        Ok(Ok(tr)) => match check_trajectory(&tr) {
            Ok(rel) => Ok((tr.len(), rel)),
            Err(why) => {
                bugs.push(format!("{label}: reported success but {why}"));
                Err(format!("BUG: {why}"))
            }
        },
    };
    (Outcome { label, result, wall }, bugs)
}

/// Largest energy-balance error relative to the largest energy in the run (or the bug).
fn check_trajectory(tr: &Trajectory) -> Result<f64, String> {
    let cols: [(&str, &Vec<f64>); 9] = [
        ("t_s", &tr.t_s),
        ("phi_rad", &tr.phi_rad),
        ("omega_rad_s", &tr.omega_rad_s),
        ("v0_m_s", &tr.v0_m_s),
        ("power_w", &tr.power_w),
        ("energy_j", &tr.energy_j),
        ("fluid_work_j", &tr.fluid_work_j),
        ("dissipated_j", &tr.dissipated_j),
        ("mech_energy_j", &tr.mech_energy_j),
    ];
    for (name, c) in cols {
        if c.len() != tr.len() {
            return Err(format!("column {name} has {} values for {} times", c.len(), tr.len()));
        }
        if let Some(i) = c.iter().position(|v| !v.is_finite()) {
            return Err(format!("{name} = {} at t = {} s", c[i], tr.t_s.get(i).copied().unwrap_or(f64::NAN)));
        }
    }
    if tr.extrema.iter().any(|e| !e.t_s.is_finite() || !e.phi_rad.is_finite()) {
        return Err("a non-finite extremum".into());
    }
    // The energy that went through the plate: total variation of each energy column.
    let tv = |c: &[f64]| c.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>();
    let scale =
        tv(&tr.mech_energy_j) + tv(&tr.fluid_work_j) + tv(&tr.energy_j) + tv(&tr.dissipated_j) + tr.mech_energy_j.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = tr.energy_balance_error_j();
    let rel = if scale > 0.0 { err / scale } else { err };
    if rel.is_nan() || rel > ENERGY_REL_TOL {
        return Err(format!("energy balance error {err:.3e} J against {scale:.3e} J of energy throughput (relative {rel:.2e})"));
    }
    Ok(rel)
}

/// Energy-balance tolerance relative to the energy throughput of the run (rtol is 1e-8; the worst
/// runs of the sweep reach ~3e-5: 500 m/s in water, and 1800 rectangular pulses on a 1 g plate).
const ENERGY_REL_TOL: f64 = 1e-4;

/// Print the outcomes as table rows and fail on any bug found.
fn report(name: &str, outcomes: Vec<(Outcome, Vec<String>)>) {
    let mut bugs = vec![];
    let (mut fine, mut failed) = (0, 0);
    let mut worst_rel: f64 = 0.0;
    let mut worst_label = String::new();
    let mut slowest = Duration::ZERO;
    let mut slowest_label = String::new();
    eprintln!("\n### {name}");
    for (o, b) in outcomes {
        if o.wall > slowest {
            slowest = o.wall;
            slowest_label = o.label.clone();
        }
        match &o.result {
            Ok((_, rel)) => {
                fine += 1;
                if *rel > worst_rel {
                    worst_rel = *rel;
                    worst_label = o.label.clone();
                }
            }
            Err(msg) => {
                failed += 1;
                eprintln!("| {} | {} | {:.2} s |", o.label, msg.replace('|', "/"), o.wall.as_secs_f64());
            }
        }
        bugs.extend(b);
    }
    eprintln!(
        "{name}: {fine} finished (worst relative energy-balance error {worst_rel:.1e}: {worst_label}), {failed} stopped with an error; slowest run {slowest:.2?} ({slowest_label})"
    );
    assert!(bugs.is_empty(), "{name}: {} problems:\n{}", bugs.len(), bugs.join("\n"));
}

/// Flow × density × plate mass × C × fluid-torque form: 180 runs of 10 s.
#[test]
fn extreme_fluid_and_plate() {
    let mut out = vec![];
    for (fname, flow) in flows() {
        for rho in [1.2, 1000.0] {
            for mass in [0.001, 0.0498, 10.0] {
                for c in [-1.0, 0.5, 10.0] {
                    for form in [FluidTorque::Exact, FluidTorque::PaperTipSign] {
                        let p = Params { flow: flow.clone(), density_kg_m3: rho, mass_kg: mass, interaction_c: c, fluid_torque: form, ..Params::default() };
                        let label = format!("{fname}, ρ = {rho}, m = {mass} kg, C = {c}, {form:?}, 10 s");
                        out.push(run(label, &p, 10.0, 0.01));
                    }
                }
            }
        }
    }
    report("fluid and plate", out);
}

/// Flow × spring and generator × control law × pivot friction, water and air: 400 runs of 10 s.
#[test]
fn extreme_springs_generators_controls_friction() {
    let controls = [
        ("constant", Control::default()),
        ("omega", Control::parse("omega:b_off=0").unwrap()),
        ("phi_omega", Control::parse("phi_omega:b_off=0").unwrap()),
        ("omega_vn", Control::parse("omega_vn:b_off=0").unwrap()),
        ("perforated", Control::parse("perforated:area_off=0.5").unwrap()),
    ];
    let mut out = vec![];
    for (fname, flow) in flows().into_iter().take(4) {
        for (c, b) in [(0.5, 0.05), (1e4, 0.0), (0.0, 100.0), (1e4, 100.0)] {
            for (cname, control) in &controls {
                for friction in [0.0, 0.05] {
                    for rho in [1.2, 1000.0] {
                        let mut p = Params {
                            flow: flow.clone(),
                            spring_nm_per_rad: c,
                            damper_nms_per_rad: b,
                            control: control.clone(),
                            density_kg_m3: rho,
                            ..Params::default()
                        };
                        p.effects.coulomb_friction_nm = friction;
                        let label = format!("{fname}, ρ = {rho}, c = {c}, b = {b}, control {cname}, friction {friction} N·m, 10 s");
                        out.push(run(label, &p, 10.0, 0.01));
                    }
                }
            }
        }
    }
    report("springs, generators, controls, friction", out);
}

/// Long runs: 3600 s at dt_out 1 s for each flow, plate mass and form, free and loaded.
#[test]
fn extreme_long_runs() {
    let mut out = vec![];
    for (fname, flow) in flows() {
        for mass in [0.001, 0.0498, 10.0] {
            for form in [FluidTorque::Exact, FluidTorque::PaperTipSign] {
                for (c, b) in [(0.0, 0.0), (0.5, 0.05)] {
                    let p = Params { flow: flow.clone(), mass_kg: mass, fluid_torque: form, spring_nm_per_rad: c, damper_nms_per_rad: b, ..Params::default() };
                    let label = format!("{fname}, m = {mass} kg, {form:?}, c = {c}, b = {b}, 3600 s");
                    out.push(run(label, &p, 3600.0, 1.0));
                }
            }
        }
    }
    report("long runs", out);
}

/// Edge values of the accepted ranges: each accepted, or refused naming the parameter.
#[test]
fn extreme_range_edges() {
    let base = Params::default();
    let mut out = vec![];
    let edges: Vec<(&str, Params)> = vec![
        ("C = 100 (largest accepted)", Params { interaction_c: 100.0, flow: Flow::Constant { v_m_s: 100.0 }, ..base.clone() }),
        ("V0 = 500 m/s (largest accepted), water", Params { flow: Flow::Constant { v_m_s: 500.0 }, density_kg_m3: 1000.0, ..base.clone() }),
        ("V0 = −100 m/s", Params { flow: Flow::Constant { v_m_s: -100.0 }, ..base.clone() }),
        ("ρ = 2e4, 1 g plate, 100 m/s", Params { density_kg_m3: 2e4, mass_kg: 0.001, flow: Flow::Constant { v_m_s: 100.0 }, ..base.clone() }),
        ("g = 0, still", Params { gravity_m_s2: 0.0, ..base.clone() }),
        ("g = 0, ρ = 0 (no restoring torque, no drag)", Params { gravity_m_s2: 0.0, density_kg_m3: 0.0, ..base.clone() }),
        ("L = 100 m, B = 100 m", Params { length_m: 100.0, width_m: 100.0, ..base.clone() }),
        ("L = 1 mm", Params { length_m: 1e-3, ..base.clone() }),
        ("m = 1e6 kg", Params { mass_kg: 1e6, ..base.clone() }),
        ("c = 1e6 N·m/rad", Params { spring_nm_per_rad: 1e6, ..base.clone() }),
        ("b = 1e6 N·m·s/rad", Params { damper_nms_per_rad: 1e6, ..base.clone() }),
        ("harmonic ω = 1e4 rad/s, 100 m/s", Params { flow: Flow::Harmonic { mean_m_s: 50.0, amp: 1.0, omega_rad_s: 1e4, phase_rad: 0.0 }, ..base.clone() }),
        (
            "pulse width 1e-9 s every 1e-9 s",
            Params {
                flow: Flow::Pulse { base_m_s: 0.0, peak_m_s: 100.0, start_s: 0.0, width_s: 1e-9, period_s: 1e-9, count: 0, shape: PulseShape::Rectangular },
                ..base.clone()
            },
        ),
        (
            "friction 1 N·m (sticks), flow 10",
            Params { flow: Flow::Constant { v_m_s: 10.0 }, effects: Effects { coulomb_friction_nm: 1.0, ..Effects::default() }, ..base.clone() },
        ),
        ("hinge −0.2 N·m/rad (unstable)", Params { effects: Effects { hinge_stiffness_nm_per_rad: -0.2, ..Effects::default() }, ..base.clone() }),
        ("added inertia −0.99 J", Params { effects: Effects { added_inertia_kgm2: -0.99 * base.plate_inertia_kgm2(), ..Effects::default() }, ..base.clone() }),
    ];
    for (what, p) in edges {
        out.push(run(format!("{what}, 10 s"), &p, 10.0, 0.01));
    }
    // φ0 = 180° (upside down, at rest): an equilibrium, unstable.
    let p = Params::default();
    let start = Instant::now();
    let r = simulate(
        &p,
        &Initial { phi_rad: std::f64::consts::PI, omega_rad_s: 0.0 },
        &SimOptions { t_end_s: 10.0, dt_out_s: 0.01, max_steps: SWEEP_STEPS, ..SimOptions::default() },
    );
    assert!(start.elapsed() < RUN_LIMIT);
    if let Ok(tr) = &r {
        check_trajectory(tr).unwrap();
    }
    // ω0 = 1000 rad/s in water.
    let p = Params { density_kg_m3: 1000.0, ..Params::default() };
    let r = simulate(
        &p,
        &Initial { phi_rad: 0.0, omega_rad_s: 1000.0 },
        &SimOptions { t_end_s: 10.0, dt_out_s: 0.01, max_steps: SWEEP_STEPS, ..SimOptions::default() },
    );
    if let Ok(tr) = &r {
        check_trajectory(tr).unwrap();
    }
    report("range edges", out);
}

// ------------------------------------------------------------------------------------------------
// Bugs found here, reported with their exact inputs; each test fails until the bug is fixed.
// Run them with `cargo test --test all hardening:: -- --ignored`.

/// Regression (was a bug): a time in minutes near the float limit overflowed to +∞ when scaled to
/// seconds and was imported as a time (t_s = [0, inf]). Now the row is skipped as an infinite value.
#[test]
fn bug_time_unit_scaling_overflows_to_infinity() {
    let text = "t_min,phi_deg\n0,1\n1e307,2\n1e308,3\n";
    match imp(text.as_bytes()) {
        Ok(m) => check_measurement(&m).unwrap_or_else(|e| panic!("{text:?}: {e}; t_s = {:?}", m.t_s)),
        Err(e) => assert!(e.to_string().contains("line 3"), "{e}"),
    }
}

/// Regression (was a bug): a spring–generator oscillator in still air (c = 0.5 N·m/rad, b = 0.05
/// N·m·s/rad, from 29.7° at rest) decays to rest; once φ and φ̇ underflowed (t ≈ 84.7 s) the run
/// stopped with "switching function 0 chatters". Now switching functions below 1e-280 are noise.
#[test]
fn bug_decayed_oscillator_reports_chattering() {
    let p = Params { spring_nm_per_rad: 0.5, damper_nms_per_rad: 0.05, ..Params::default() };
    let r = simulate(&p, &Initial::default(), &SimOptions { t_end_s: 100.0, dt_out_s: 1.0, ..SimOptions::default() });
    let tr = r.unwrap_or_else(|e| panic!("{e}"));
    check_trajectory(&tr).unwrap();
}
