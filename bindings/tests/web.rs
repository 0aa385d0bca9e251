//! Browser tests of the bindings: `cargo test -p pendulum-web --target wasm32-unknown-unknown`
//! (runner wasm-bindgen-test-runner from .cargo/config.toml; CHROMEDRIVER=/usr/bin/chromedriver).
#![cfg(target_arch = "wasm32")]

use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

use pendulum_web::{Session, compare_json, sweep_row};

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
    for (which, n) in [("phi", 1), ("omega", 1), ("power", 2), ("phase", 1), ("compare", 1), ("residual", 1), ("heat", 0)] {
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
    match compare_json(csv, JsValue::UNDEFINED, "", None) {
        Ok(json) => assert!(json.contains("\"curves\"")),
        Err(e) => assert!(!message(&e).is_empty()),
    }
}
