//! Browser tests of the bindings: `cargo test -p pendulum-web --target wasm32-unknown-unknown`
//! (runner wasm-bindgen-test-runner from .cargo/config.toml; CHROMEDRIVER=/usr/bin/chromedriver).
#![cfg(target_arch = "wasm32")]

use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

use pendulum_web::{Session, compare_record, diagnose_record, diagnosis_effects, diagnosis_follow_up, sweep_row};

wasm_bindgen_test_configure!(run_in_browser);

fn get(v: &JsValue, key: &str) -> JsValue {
    js_sys::Reflect::get(v, &JsValue::from_str(key)).unwrap()
}
fn num(v: &JsValue, key: &str) -> f64 {
    get(v, key).as_f64().unwrap_or_else(|| panic!("{key} is not a number: {:?}", get(v, key)))
}
fn message(e: &JsValue) -> String {
    e.dyn_ref::<js_sys::Error>().map(|e| String::from(e.message())).unwrap_or_else(|| format!("{e:?}"))
}

#[wasm_bindgen_test]
fn version_is_not_empty() {
    assert!(!pendulum_web::version().is_empty());
}

#[wasm_bindgen_test]
fn simulate_default_gives_the_papers_first_period() {
    let mut s = Session::new();
    let summary = s.simulate().unwrap();
    // Default: t_end 20 s, dt 0.002 s.
    assert_eq!(num(&summary, "samples"), 10_001.0);
    for name in ["t", "phi", "phi_deg", "omega", "v0", "power", "energy"] {
        assert_eq!(s.series(name).unwrap().len(), 10_001, "{name}");
    }
    let t = s.series("t").unwrap();
    assert_eq!((t[0], *t.last().unwrap()), (0.0, 20.0));
    // The paper: starting period 1.0774 s for C = 0.5 (seed, section 2).
    let p = num(&summary, "first_period_s");
    assert!((p - 1.0774).abs() < 5e-4, "first period {p}");
    assert!(s.series("nope").is_err());
    assert!(s.csv().unwrap().starts_with("t_s,phi_rad,omega_rad_s"));
}

#[wasm_bindgen_test]
fn configure_errors_name_the_key_and_keep_the_settings() {
    let mut s = Session::new();
    let q = s.configure("C=0.25&t_end=3").unwrap();
    assert!(q.contains("C=0.25") && q.contains("t_end=3"), "{q}");
    let e = s.configure("m=-1").unwrap_err();
    assert_eq!(get(&e, "key").as_string().unwrap(), "m");
    assert!(message(&e).contains("--mass"), "{}", message(&e));
    assert_eq!(s.query(), q, "a bad query changes nothing");
    let summary = s.simulate().unwrap();
    assert_eq!(num(&summary, "samples"), 1501.0);
}

#[wasm_bindgen_test]
fn import_counts_rows_and_bad_files_say_the_line() {
    let mut s = Session::new();
    let csv = b"t_s,phi_deg\n0,10\n0.01,9.5\n0.02,8.9\nnan,1\n0.04,7.5\n";
    let r = s.import_file(csv, JsValue::UNDEFINED).unwrap();
    assert_eq!(num(&r, "rows_read"), 5.0);
    assert_eq!(num(&r, "rows"), 4.0);
    assert!(get(&r, "summary").as_string().unwrap().starts_with("5 rows, time from 't_s'"));
    assert_eq!(s.measured("t").unwrap().len(), 4);

    let e = s.import_file(b"t_s,phi_deg\n0,10\n0.01,abc\n0.02,3\n", JsValue::UNDEFINED).unwrap_err();
    assert!(message(&e).contains("line 3"), "{}", message(&e));
    assert_eq!(s.measured("t").unwrap().len(), 4, "the previous measurement stays");

    let track = b"t,x,y\n0,0.1,0\n0.1,0.05,0\n0.2,0,0\n";
    let e = s.import_file(track, JsValue::UNDEFINED).unwrap_err();
    assert_eq!(get(&e, "kind").as_string().unwrap(), "pivot_needed");
    let choice = js_sys::JSON::parse(r#"{"pivot_x": 0, "pivot_y": 0.5}"#).unwrap();
    let r = s.import_file(track, choice).unwrap();
    assert_eq!(num(&r, "rows"), 3.0);
}

#[wasm_bindgen_test]
fn charts_draw_onto_a_canvas_and_report_their_windows() {
    let doc = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement = doc.create_element("canvas").unwrap().dyn_into().unwrap();
    canvas.set_width(1200);
    canvas.set_height(750);
    doc.body().unwrap().append_child(&canvas).unwrap();
    let mut s = Session::new();
    s.simulate().unwrap();
    for (which, n) in [
        ("phi", 1),
        ("omega", 1),
        ("power", 2),
        ("phase", 1),
        ("compare", 1),
        ("residual", 1),
        ("heat", 0),
        ("diag-fit", 1),
        ("diag-residual", 1),
        ("diag-gap", 1),
    ] {
        let layouts = s.draw(canvas.clone(), which, 2.0).unwrap_or_else(|e| panic!("{which}: {}", message(&e)));
        let arr: js_sys::Array = layouts.dyn_into().unwrap();
        assert_eq!(arr.length(), n, "{which}");
        if which == "phi" {
            let l = arr.get(0);
            assert!(num(&l, "left") > 40.0 && num(&l, "right") < 1200.0 && num(&l, "bottom") < 750.0, "{l:?}");
            assert_eq!((num(&l, "x0"), num(&l, "x1")), (0.0, 20.0));
        }
    }
    // Something was drawn: not every pixel is white.
    let ctx: web_sys::CanvasRenderingContext2d = canvas.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
    let _ = s.draw(canvas.clone(), "phi", 1.0).unwrap();
    let data = ctx.get_image_data(0.0, 0.0, 1200.0, 750.0).unwrap().data();
    let dark = data.chunks(4).filter(|p| p[0] < 128 && p[3] > 0).count();
    assert!(dark > 1000, "only {dark} dark pixels");
    assert!(s.draw(canvas, "nope", 1.0).is_err());
}

#[wasm_bindgen_test]
fn sweep_row_and_compare_are_values_or_errors() {
    let q = "flow=harmonic:mean=10,amp=1,omega=1.12&c=0.5&t_end=10";
    let row = sweep_row(q, &[0.01, 0.05], 0.5, 2.0, 0.01).unwrap();
    assert_eq!(row.len(), 2);
    assert!(row.iter().all(|p| p.is_finite() && *p > 0.0), "{row:?}");
    assert!(sweep_row(q, &[0.01], 0.5, 20.0, 0.01).is_err(), "settle beyond t_end");
    // compare: a result, or (until the core's fit lands) an error with its message.
    let csv = b"t_s,phi_deg\n0,10\n0.01,9.5\n0.02,8.9\n0.03,8\n";
    match compare_record(csv, JsValue::UNDEFINED, "", None) {
        Ok(c) => assert!(js_sys::Array::is_array(&get(&c, "curves"))),
        Err(e) => assert!(!message(&e).is_empty()),
    }
}

fn string(v: &JsValue, key: &str) -> String {
    get(v, key).as_string().unwrap_or_else(|| panic!("{key} is not a string: {:?}", get(v, key)))
}

#[wasm_bindgen_test]
fn mystery_records_are_deterministic_for_a_seed() {
    let a = Session::new().mystery_new(42, 7).unwrap();
    let b = Session::new().mystery_new(42, 7).unwrap();
    let c = Session::new().mystery_new(43, 7).unwrap();
    assert_eq!(string(&a, "csv"), string(&b, "csv"));
    assert_eq!(num(&a, "length_m"), num(&b, "length_m"));
    assert_ne!(string(&a, "csv"), string(&c, "csv"), "another seed, another record");
    assert!(string(&a, "csv").starts_with("t_s,phi_deg\n"));
    assert_eq!(string(&a, "name"), "mystery measurement", "the name gives nothing away");
    assert!(num(&a, "rows") > 100.0);
    assert_eq!(diagnosis_effects(false, false).len(), pendulum::diagnose::blind::angle_effects().len(), "every effect an angle record can show");
    let has = |v: &[String], n: &str| v.iter().any(|x| x == n);
    let lumped = diagnosis_effects(true, false);
    assert!(has(&lumped, "conical_swing") && !has(&lumped, "time_scale"), "{lumped:?}: lumped mode absorbs the clock");
    let gyro = diagnosis_effects(true, true);
    assert!(has(&gyro, "gyro_bias") && !has(&gyro, "angle_offset") && !has(&gyro, "zero_drift"), "{gyro:?}: a gyroscope's sensor term is its bias");
}

#[wasm_bindgen_test]
fn import_choices_time_unit_and_angular_velocity_only() {
    let mut s = Session::new();
    // Integer µs stamps (5 ms steps): guessed as µs; the time-unit choice reads them as ms.
    let csv: String = (0..200).map(|i| format!("{},{:.3}\n", i * 5000, 30.0 * (i as f64 * 0.03).cos())).collect();
    let r = s.import_file(csv.as_bytes(), JsValue::UNDEFINED).unwrap();
    assert_eq!(string(&r, "time_unit"), "µs");
    assert!((num(&r, "t_last_s") - 0.995).abs() < 1e-9);
    let r = s.import_file(csv.as_bytes(), js_sys::JSON::parse(r#"{"time_unit": "ms"}"#).unwrap()).unwrap();
    assert_eq!(string(&r, "time_unit"), "ms");
    assert!((num(&r, "t_last_s") - 995.0).abs() < 1e-6);
    let e = s.import_file(csv.as_bytes(), js_sys::JSON::parse(r#"{"time_unit": "h"}"#).unwrap()).unwrap_err();
    assert_eq!(get(&e, "kind").as_string().unwrap(), "options");

    // Whole-number stamps no unit makes plausible: the message names the page's picker.
    let bad: String = (0..20).map(|i| format!("{},{}\n", i as u64 * 1_000_000_000, i % 3)).collect();
    let e = s.import_file(bad.as_bytes(), JsValue::UNDEFINED).unwrap_err();
    assert_eq!(get(&e, "kind").as_string().unwrap(), "time_unit_unclear");
    assert!(message(&e).contains("“Time unit” picker"), "{}", message(&e));

    // A gyroscope record imports, but is neither compared nor diagnosed (yet), and says so.
    let gyro = "\"Time (s)\",\"Gyroscope x (rad/s)\",\"Gyroscope y (rad/s)\",\"Gyroscope z (rad/s)\",\"Absolute (rad/s)\"\n".to_string()
        + &(0..300)
            .map(|i| {
                let w = 2.0 * (i as f64 * 0.06).sin();
                format!("{},0.01,0.02,{w},{}\n", i as f64 * 0.01, w.abs())
            })
            .collect::<String>();
    let r = s.import_file(gyro.as_bytes(), JsValue::UNDEFINED).unwrap();
    assert!(string(&r, "omega_only").contains("Diagnose fits"), "{}", string(&r, "omega_only"));
    let e = compare_record(gyro.as_bytes(), JsValue::UNDEFINED, "", None).unwrap_err();
    assert_eq!(get(&e, "kind").as_string().unwrap(), "omega_only");
    assert!(message(&e).contains("angular velocity only") && !message(&e).contains("0 samples"), "{}", message(&e));
    // The diagnosis fits the rate: its figures are in °/s.
    let out = diagnose_record(gyro.as_bytes(), JsValue::UNDEFINED, "", true, None, vec![]).unwrap_or_else(|e| panic!("{}", message(&e)));
    let report = get(&get(&out, "view"), "report");
    assert_eq!(string(&report, "unit"), "°/s");
    assert!(
        string(&report, "baseline").contains("°/s") && string(&report, "baseline").contains("fitted on the angular velocity"),
        "{}",
        string(&report, "baseline")
    );
}

#[wasm_bindgen_test]
fn diagnose_a_small_generated_case_in_the_browser_and_reveal_it() {
    // Case 5 of a series hides an angle offset (effects cycle with the index).
    let mut s = Session::new();
    assert!(!s.mystery_open());
    let r = s.mystery_new(20261213, 5).unwrap();
    assert!(s.mystery_open());
    assert!(s.mystery_reveal("none").is_err(), "no reveal before a diagnosis");
    let csv = string(&r, "csv");
    s.import_file(csv.as_bytes(), JsValue::UNDEFINED).unwrap();
    let q = format!("L={}&B={}&m={}&rho={}", num(&r, "length_m"), num(&r, "width_m"), num(&r, "mass_kg"), num(&r, "density_kg_m3"));
    // A name the core does not know is refused, naming the ones it does.
    let bad = diagnose_record(csv.as_bytes(), JsValue::UNDEFINED, &q, false, None, vec!["wind".into()]).unwrap_err();
    assert!(message(&bad).contains("unknown effect 'wind'") && message(&bad).contains("conical_swing"), "{}", message(&bad));
    let out = diagnose_record(csv.as_bytes(), JsValue::UNDEFINED, &q, false, None, vec![]).unwrap_or_else(|e| panic!("{}", message(&e)));
    let view = get(&out, "view");
    let report = get(&view, "report");
    // An offset is the sensor's: the physics verdict is none, the offset on the sensor line.
    let verdict = get(&get(&out, "diagnosis"), "verdict");
    assert_eq!(string(&verdict, "effect"), "none", "{}", string(&verdict, "summary"));
    assert!(string(&report, "sensor").contains("sensor zero off by"), "{}", string(&report, "sensor"));
    let physical = pendulum::diagnose::blind::angle_effects().iter().filter(|e| e.info().sensor.is_none()).count();
    assert_eq!(num(&view, "singles") as usize, physical);
    let effects: js_sys::Array = get(&report, "rows").dyn_into().unwrap();
    let colors: js_sys::Array = get(&view, "colors").dyn_into().unwrap();
    assert_eq!(colors.length(), effects.length(), "a colour per row");
    assert!(colors.get(0).as_string().is_some_and(|c| c.starts_with('#')));
    assert!(string(&effects.get(0), "probability").starts_with("0.") || string(&effects.get(0), "probability").starts_with("1."));
    assert!(string(&effects.get(0), "param").contains(" = "));
    assert!(["typical", "unusual", "impossible", "nested", "phase lost"].contains(&string(&effects.get(0), "status").as_str()));
    assert!(string(&report, "verdict").starts_with("Verdict: none"), "{}", string(&report, "verdict"));
    assert!(string(&report, "baseline_check").starts_with("Baseline check: "));
    assert!(string(&report, "confidence").starts_with("Confidence: "));
    // The core's diagnosis as a JSON-shaped object: what the page exports with JSON.stringify.
    let json: String = js_sys::JSON::stringify(&get(&out, "diagnosis")).unwrap().into();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["verdict"]["sensor"][0]["effect"], "angle_offset", "the core's JSON");
    assert_eq!(v["limits"], serde_json::json!([]), "the limits come in a second call");
    assert!(v["verdict"]["combined_with"].is_null(), "None as null, as the CLI's --json writes it");
    assert!(string(&out, "import").contains("rows"));
    // The detection limits of that diagnosis, once: every physical candidate and the sensor term
    // it did not keep (the drift), not the offset it kept.
    let limits = diagnosis_follow_up().unwrap_or_else(|e| panic!("{}", message(&e)));
    let text: String = js_sys::JSON::stringify(&limits).unwrap().into();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let list = v["limits"].as_array().unwrap();
    assert_eq!(list.len(), physical + 1, "{text}");
    assert!(list.iter().all(|l| l["effect"] != "angle_offset" && l["words"].as_str().is_some_and(|w| !w.is_empty())), "{text}");
    assert!(v["simulations"].as_u64().unwrap() > 0);
    assert_eq!(v["advice"], serde_json::json!([]), "no tie, no advice");
    // Their part of the report, worded by the core: the caption on top of the baseline, a row each.
    assert!(
        v["limits_report"]["caption"].as_str().is_some_and(|c| c.starts_with("What this record rules out: the smallest magnitude") && c.contains("ΔBIC −10")),
        "{text}"
    );
    assert_eq!(v["limits_report"]["rows"].as_array().map(|r| r.len()), Some(list.len()), "{text}");
    assert!(v["advice_report"].is_null(), "{text}");
    assert!(diagnosis_follow_up().is_err(), "computed once: nothing is waiting any more");

    s.set_diagnosis(get(&out, "charts")).unwrap();
    assert!(s.overlay().is_empty(), "a none verdict has no curve of its own to overlay");
    let reveal = s.mystery_reveal("angle_offset").unwrap();
    assert_eq!(string(&reveal, "truth"), "angle_offset");
    assert_eq!(get(&reveal, "guess_right").as_bool(), Some(true));
    assert_eq!(get(&reveal, "diagnoser_right").as_bool(), Some(true));
    assert!(string(&reveal, "summary").starts_with("The hidden effect was angle_offset: δ = "));

    // The diagnosis charts draw on a canvas; the overlay changes the fit chart.
    let doc = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement = doc.create_element("canvas").unwrap().dyn_into().unwrap();
    canvas.set_width(900);
    canvas.set_height(500);
    let ctx: web_sys::CanvasRenderingContext2d = canvas.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
    let pixels = |s: &Session, which: &str| {
        s.draw(canvas.clone(), which, 1.0).unwrap();
        ctx.get_image_data(0.0, 0.0, 900.0, 500.0).unwrap().data().to_vec()
    };
    let gap: js_sys::Array = s.draw(canvas.clone(), "diag-gap", 1.0).unwrap().dyn_into().unwrap();
    assert_eq!(gap.length(), 2, "amplitude and half-period");
    let without = pixels(&s, "diag-fit");
    s.set_overlay(vec!["hinge_stiffness".to_string(), "no_such_effect".to_string()]);
    assert_eq!(s.overlay(), vec!["hinge_stiffness".to_string()], "a name the core does not know is dropped");
    let with = pixels(&s, "diag-fit");
    assert_ne!(without, with);
    s.set_overlay(vec![]);
    assert_ne!(pixels(&s, "diag-fit"), with);

    // Errors: a record with no swing says so.
    let e = diagnose_record(b"t_s,phi_deg\n0,1\n0.1,1\n0.2,1\n", JsValue::UNDEFINED, "", false, None, vec![]).unwrap_err();
    assert!(!message(&e).is_empty());
    s.mystery_forget();
    assert!(!s.mystery_open());
}
