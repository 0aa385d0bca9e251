//! WebAssembly bindings of the `pendulum` crate for the static web page (`index.html`, `www/`).
//!
//! Thin by design: the physics, the importer, the fitter and the drawing code are the core's; this
//! crate holds the page's long-lived state behind one opaque handle ([`Session`]), hands bulk
//! numbers to JavaScript as `Float64Array`s, and turns every error into a JS `Error` whose
//! message is the core's (with a `key` or `kind` property where the page can act on it).
//!
//! - [`settings`]: the model settings and their URL form (the only settings format the page uses);
//! - [`charts`]: the page's charts from the session's data, drawn by `pendulum::plot` (which
//!   also returns each plot window, for the cursor overlay);
//! - [`measure`]: a pass-through backend that measures text with the canvas;
//! - [`diagnosis`]: the diagnosis panel's view and series, and the mystery measurement;
//! - free functions [`compare_record`], [`diagnosis_begin`] … [`diagnosis_finish`], [`diagnosis_follow_up`] and
//!   [`sweep_row`]: the heavy work, called from the Web Worker (or from the main thread when no
//!   worker can start). Reports cross as JSON-shaped objects; no JSON text is written or parsed
//!   in the wasm;
//! - [`effect_table`] and [`diagnosis_effects`]: the page's tables of effects, from the core's
//!   descriptor table (the page keeps no copy).

/// The page's allocator: talc in place of the Rust default's dlmalloc, for size (the page's wasm
/// has a budget) and speed (a diagnosis allocates a residual vector per simulation).
#[cfg(all(target_arch = "wasm32", not(target_feature = "atomics")))]
#[global_allocator]
static ALLOC: talc::wasm::WasmDynamicTalc = talc::wasm::new_wasm_dynamic_allocator();

pub mod charts;
pub mod diagnosis;
pub mod measure;
pub mod settings;

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use pendulum::data::{AngleUnit, ImportError, ImportOptions, ImportReport, Measurement, TimeUnit, import_csv};
use pendulum::diagnose::Hypothesis;
use pendulum::fit::{CompareOptions, Comparison, compare};
use pendulum::model::{Effect, Observable, Params, Scale};
use pendulum::sim::{SimOptions, Trajectory, simulate};

use charts::{Data, SweepView};
use diagnosis::{DiagCharts, Mystery};
pub use settings::{Settings, SettingsError};

/// Version of this crate, e.g. for the page's footer.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// Runs once when the module is instantiated: in a debugging build (`PANIC_HOOK=1 bash
/// scripts/build-web.sh`), route Rust panics to the browser console.
#[wasm_bindgen(start)]
pub fn start() {
    #[cfg(feature = "console_error_panic_hook")]
    console_error_panic_hook::set_once();
}

/// A JS `Error` with `message` and extra string properties (e.g. `key`, `kind`).
fn js_error(message: &str, props: &[(&str, &str)]) -> JsValue {
    let e = js_sys::Error::new(message);
    for (k, v) in props {
        let _ = js_sys::Reflect::set(&e, &JsValue::from_str(k), &JsValue::from_str(v));
    }
    e.into()
}

fn settings_error(e: &SettingsError) -> JsValue {
    js_error(&e.to_string(), &[("key", &e.key)])
}

fn to_js<T: Serialize>(v: &T) -> Result<JsValue, JsValue> {
    serde_wasm_bindgen::to_value(v).map_err(|e| js_error(&format!("internal: {e}"), &[]))
}

/// A JSON-shaped JS object (`None` as null, maps as objects): what the page exports with
/// `JSON.stringify`, with the keys and nulls of the CLI's `--json`. The page's wasm has one
/// serialiser (serde_wasm_bindgen's) instead of a second, serde_json's, for these reports: that
/// second one cost 8.4 KB gzipped.
fn to_plain_js<T: Serialize>(v: &T) -> Result<JsValue, JsValue> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).map_err(|e| js_error(&format!("internal: {e}"), &[]))
}

/// Charts are laid out this many times smaller than their CSS size and scaled up when rendered:
/// the core sizes fonts to the drawing area (at least 10 px), which would be small on a page.
pub const ZOOM: f64 = 1.0;

/// The import choices the page offers (all optional; `null`/absent = automatic).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct ImportChoice {
    pub time_column: Option<usize>,
    pub angle_column: Option<usize>,
    /// `"deg"` or `"rad"`.
    pub angle_unit: Option<String>,
    pub pivot_x: Option<f64>,
    pub pivot_y: Option<f64>,
    /// `"s"`, `"ms"` or `"us"`: the time column's unit, over the header and the integer-step guess.
    pub time_unit: Option<String>,
}

impl ImportChoice {
    fn from_js(v: JsValue) -> Result<ImportChoice, JsValue> {
        if v.is_undefined() || v.is_null() {
            return Ok(ImportChoice::default());
        }
        serde_wasm_bindgen::from_value(v).map_err(|e| js_error(&format!("import options: {e}"), &[("kind", "options")]))
    }

    /// The core's options; a pivot needs both coordinates.
    pub fn options(&self) -> Result<ImportOptions, String> {
        let angle_unit = match self.angle_unit.as_deref() {
            None | Some("") | Some("auto") => None,
            Some("deg") => Some(AngleUnit::Deg),
            Some("rad") => Some(AngleUnit::Rad),
            Some(o) => return Err(format!("angle unit '{o}': expected deg, rad or auto")),
        };
        let pivot_xy = match (self.pivot_x, self.pivot_y) {
            (Some(x), Some(y)) if x.is_finite() && y.is_finite() => Some((x, y)),
            (None, None) => None,
            _ => return Err("pivot: give both x and y (in the track's units)".into()),
        };
        let time_unit = match self.time_unit.as_deref() {
            None | Some("") | Some("auto") => None,
            Some(u) => Some(TimeUnit::parse(u).ok_or_else(|| format!("time unit '{u}': expected s, ms, us or auto"))?),
        };
        Ok(ImportOptions { time_column: self.time_column, angle_column: self.angle_column, angle_unit, pivot_xy, time_unit, ..ImportOptions::default() })
    }
}

fn import_kind(e: &ImportError) -> &'static str {
    match e {
        ImportError::PivotNeeded { .. } => "pivot_needed",
        ImportError::CountsNeedUnit { .. } => "counts_need_unit",
        ImportError::TimeUnitUnclear { .. } => "time_unit_unclear",
        ImportError::NoTimeColumn { .. } => "no_time_column",
        ImportError::NoAngleColumn { .. } => "no_angle_column",
        ImportError::ColumnOutOfRange { .. } | ImportError::SameColumn { .. } => "bad_column",
        _ => "unreadable",
    }
}

/// Import `bytes`; errors as JS `Error`s with the core's message (line numbers included) and a
/// `kind` the page uses to offer the right input (pivot, unit, columns).
fn import(bytes: &[u8], choice: &ImportChoice) -> Result<Measurement, JsValue> {
    let opts = choice.options().map_err(|m| js_error(&m, &[("kind", "options")]))?;
    import_csv(bytes, &opts).map_err(|e| {
        let err = js_error(&import_message(&e), &[("kind", import_kind(&e))]);
        // The columns, so the page can offer its column pickers (and the candidates, marked).
        let (columns, candidates): (&[String], &[usize]) = match &e {
            ImportError::NoAngleColumn { columns, candidates } => (columns, candidates),
            ImportError::NoTimeColumn { columns } => (columns, &[]),
            _ => (&[], &[]),
        };
        if !columns.is_empty() {
            let set = |k: &str, v: js_sys::Array| js_sys::Reflect::set(&err, &JsValue::from_str(k), &v);
            let _ = set("columns", columns.iter().map(|c| JsValue::from_str(c)).collect());
            let _ = set("candidates", candidates.iter().map(|&i| JsValue::from_f64(i as f64)).collect());
        }
        err
    })
}

/// The core's message, with the page's control named where the CLI's flag is.
fn import_message(e: &ImportError) -> String {
    let m = e.to_string();
    match e {
        ImportError::TimeUnitUnclear { .. } => format!("{m}; on this page: pick the unit in the “Time unit” picker below"),
        ImportError::CountsNeedUnit { .. } => format!("{m}; on this page: pick the unit in the “Angle unit” picker below"),
        _ => m,
    }
}

/// Angular-velocity-only records (a gyroscope) import and are diagnosed (on the rate); the
/// comparison of angles needs an angle.
fn angle_record(m: &Measurement, what: &str) -> Result<(), JsValue> {
    if m.phi_rad.is_empty() && !m.omega_rad_s.is_empty() {
        return Err(js_error(&omega_only_message(m, what), &[("kind", "omega_only")]));
    }
    Ok(())
}

fn omega_only_message(m: &Measurement, what: &str) -> String {
    let col = m.report.omega_column.as_deref().unwrap_or("angular velocity");
    format!(
        "this record holds angular velocity only ('{col}', rad/s, no angle): {what} needs an angle record; Diagnose fits the model's φ̇ to the rate directly"
    )
}

/// What the page shows about an import.
#[derive(Serialize)]
struct ReportView<'a> {
    /// The core's one-line "what was read".
    summary: String,
    rows_read: usize,
    rows_skipped: usize,
    /// Rows imported.
    rows: usize,
    dialect: &'a str,
    /// Column names exactly as read (display as text only).
    columns: &'a [String],
    column_units: &'a [String],
    time_column: &'a str,
    angle_column: &'a str,
    /// Indices of the columns used, when they are single columns of `columns`.
    time_index: Option<usize>,
    angle_index: Option<usize>,
    candidates: &'a [usize],
    notes: &'a [String],
    skipped: &'a [(usize, String)],
    pivot: Option<(f64, f64)>,
    t_first_s: f64,
    t_last_s: f64,
    /// The unit the time column was read in ("s", "ms", "µs", …).
    time_unit: &'a str,
    /// Sample rate, Hz, when the time came from a stated rate.
    time_rate_hz: Option<f64>,
    /// Angular velocity only: no angle to compare or diagnose; then the reason, in words.
    omega_only: Option<String>,
}

fn report_view<'a>(m: &'a Measurement, r: &'a ImportReport) -> ReportView<'a> {
    let idx = |name: &str| r.columns.iter().position(|c| c == name);
    ReportView {
        summary: r.summary(),
        rows_read: r.rows_read,
        rows_skipped: r.rows_skipped,
        rows: m.t_s.len(),
        dialect: &r.dialect,
        columns: &r.columns,
        column_units: &r.column_units,
        time_column: &r.time_column,
        angle_column: &r.angle_column,
        time_index: idx(&r.time_column),
        angle_index: if r.pivot.is_some() { None } else { idx(&r.angle_column) },
        candidates: &r.candidates,
        notes: &r.notes,
        skipped: &r.skipped,
        pivot: r.pivot,
        t_first_s: m.t_s.first().copied().unwrap_or(f64::NAN),
        t_last_s: m.t_s.last().copied().unwrap_or(f64::NAN),
        time_unit: &r.time_unit,
        time_rate_hz: r.time_rate_hz,
        omega_only: (m.phi_rad.is_empty() && !m.omega_rad_s.is_empty()).then(|| omega_only_message(m, "comparing angles with the model")),
    }
}

/// What the page shows about a simulation.
#[derive(Serialize)]
struct SimSummary {
    samples: usize,
    t_end_s: f64,
    first_period_s: Option<f64>,
    ref_first_period_s: Option<f64>,
    ref_c: Option<f64>,
    /// |φ| at the last extremum, degrees.
    last_amplitude_deg: Option<f64>,
    extrema: usize,
    mean_power_w: Option<f64>,
    energy_j: f64,
    energy_balance_error_j: f64,
    mode_changes: usize,
    steps: u64,
    rhs_evals: u64,
    /// For the animation.
    length_m: f64,
    spring_nm_per_rad: f64,
    damper_nms_per_rad: f64,
    max_abs_v0_m_s: f64,
}

/// The page's state: settings, the last good simulation, the measurement, the comparison and
/// the sweep. A failed call leaves everything as it was.
#[wasm_bindgen]
#[derive(Default)]
pub struct Session {
    settings: Settings,
    traj: Option<Trajectory>,
    phi_deg: Vec<f64>,
    /// (run, φ in degrees, its C).
    reference: Option<(Trajectory, Vec<f64>, f64)>,
    meas: Option<(Measurement, Vec<f64>)>,
    comparison: Option<Comparison>,
    sweep: Option<SweepView>,
    diagnosis: Option<DiagCharts>,
    /// Effects whose improved fit is overlaid on the diagnosis charts.
    overlay: Vec<Hypothesis>,
    mystery: Option<Mystery>,
}

fn degrees(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

#[wasm_bindgen]
impl Session {
    /// A session with the paper's still-air settings (nothing simulated yet).
    #[wasm_bindgen(constructor)]
    pub fn new() -> Session {
        Session::default()
    }

    /// Replace the settings by those of `query` (the URL form, see [`settings`]); strict: on an
    /// error (`Error` with `key`) nothing changes. Returns the canonical query.
    pub fn configure(&mut self, query: &str) -> Result<String, JsValue> {
        let s = Settings::from_query(query).map_err(|e| settings_error(&e))?;
        self.settings = s;
        Ok(self.settings.to_query())
    }

    /// Settings from a link, leniently: returns `{ query, errors: [{ key, message }] }`, bad
    /// items left at their defaults.
    pub fn load_url(&mut self, fragment: &str) -> Result<JsValue, JsValue> {
        #[derive(Serialize)]
        struct Item {
            key: String,
            message: String,
        }
        #[derive(Serialize)]
        struct Out {
            query: String,
            errors: Vec<Item>,
        }
        let (s, errors) = Settings::from_query_lenient(fragment);
        self.settings = s;
        to_js(&Out { query: self.settings.to_query(), errors: errors.into_iter().map(|e| Item { key: e.key, message: e.message }).collect() })
    }

    /// The canonical query of the current settings.
    pub fn query(&self) -> String {
        self.settings.to_query()
    }

    /// The default settings' query.
    pub fn default_query() -> String {
        Settings::default().to_query()
    }

    /// Simulate the current settings (and the dashed reference run when `cref` is set). On an
    /// error the previous simulation stays.
    pub fn simulate(&mut self) -> Result<JsValue, JsValue> {
        let s = &self.settings;
        let init = s.initial();
        let tr = simulate(&s.params, &init, &s.sim).map_err(|e| js_error(&e.to_string(), &[("key", "simulation")]))?;
        let reference = match s.c_ref {
            Some(c) => {
                let p = Params { interaction_c: c, ..s.params.clone() };
                let r = simulate(&p, &init, &s.sim).map_err(|e| js_error(&format!("reference run C = {c}: {e}"), &[("key", "cref")]))?;
                let deg = degrees(&r.phi_rad);
                Some((r, deg, c))
            }
            None => None,
        };
        self.phi_deg = degrees(&tr.phi_rad);
        self.traj = Some(tr);
        self.reference = reference;
        self.summary()
    }

    /// The summary of the last simulation.
    pub fn summary(&self) -> Result<JsValue, JsValue> {
        let tr = self.traj.as_ref().ok_or_else(|| js_error("nothing simulated yet", &[]))?;
        let p = &self.settings.params;
        let t_end = tr.t_s.last().copied().unwrap_or(0.0);
        to_js(&SimSummary {
            samples: tr.len(),
            t_end_s: t_end,
            first_period_s: tr.first_period_s(),
            ref_first_period_s: self.reference.as_ref().and_then(|r| r.0.first_period_s()),
            ref_c: self.reference.as_ref().map(|r| r.2),
            last_amplitude_deg: tr.extrema.last().map(|e| e.phi_rad.abs().to_degrees()),
            extrema: tr.extrema.len(),
            mean_power_w: tr.mean_power_w(0.0, t_end),
            energy_j: tr.energy_j.last().copied().unwrap_or(0.0),
            energy_balance_error_j: tr.energy_balance_error_j(),
            mode_changes: tr.mode_changes.len(),
            steps: tr.stats.steps(),
            rhs_evals: tr.stats.rhs_evals,
            length_m: p.length_m,
            spring_nm_per_rad: p.spring_nm_per_rad,
            damper_nms_per_rad: p.damper_nms_per_rad,
            max_abs_v0_m_s: tr.v0_m_s.iter().fold(0.0, |a: f64, v| a.max(v.abs())),
        })
    }

    /// One series of the last simulation as a `Float64Array`: `t` [s], `phi_deg`, `phi` [rad],
    /// `omega` [rad/s], `v0` [m/s], `power` [W], `energy` [J].
    pub fn series(&self, name: &str) -> Result<Vec<f64>, JsValue> {
        let tr = self.traj.as_ref().ok_or_else(|| js_error("nothing simulated yet", &[]))?;
        Ok(match name {
            "t" => tr.t_s.clone(),
            "phi_deg" => self.phi_deg.clone(),
            "phi" => tr.phi_rad.clone(),
            "omega" => tr.omega_rad_s.clone(),
            "v0" => tr.v0_m_s.clone(),
            "power" => tr.power_w.clone(),
            "energy" => tr.energy_j.clone(),
            o => return Err(js_error(&format!("unknown series '{o}' (t, phi_deg, phi, omega, v0, power, energy)"), &[])),
        })
    }

    /// The last simulation as CSV (`Trajectory::to_csv`).
    pub fn csv(&self) -> Result<String, JsValue> {
        self.traj.as_ref().map(|t| t.to_csv()).ok_or_else(|| js_error("nothing simulated yet", &[]))
    }

    /// Draw chart `which` (`phi`, `omega`, `power`, `phase`, `compare`, `residual`, `heat`,
    /// `diag-fit`, `diag-residual`, `diag-gap`) on
    /// `canvas`, whose backing store the page has sized to CSS size × `dpr`. The chart is laid out
    /// in CSS pixels / [`ZOOM`] and rendered through a scaled context, so it is sharp at any
    /// devicePixelRatio and its text stays legible. Returns the plot windows' data-to-pixel
    /// mappings in backing-store pixels (see [`charts::Layout`]) for the cursor overlay.
    pub fn draw(&self, canvas: web_sys::HtmlCanvasElement, which: &str, dpr: f64) -> Result<JsValue, JsValue> {
        use wasm_bindgen::JsCast;
        let ctx = canvas
            .get_context("2d")
            .ok()
            .flatten()
            .and_then(|c| c.dyn_into::<web_sys::CanvasRenderingContext2d>().ok())
            .ok_or_else(|| js_error("this canvas has no 2D context", &[]))?;
        let dpr = if dpr.is_finite() && dpr > 0.0 { dpr.clamp(0.5, 4.0) } else { 1.0 };
        let scale = dpr * ZOOM;
        ctx.set_transform(scale, 0.0, 0.0, scale, 0.0, 0.0).map_err(|_| js_error("cannot scale the canvas", &[]))?;
        let backend = plotters_canvas::CanvasBackend::with_canvas_object(canvas).ok_or_else(|| js_error("this canvas has no 2D context", &[]))?;
        let result = charts::draw(backend, Some(ctx.clone()), which, &self.data(scale));
        let _ = ctx.set_transform(1.0, 0.0, 0.0, 1.0, 0.0, 0.0);
        to_js(&result.map_err(|e| js_error(&e.to_string(), &[]))?)
    }

    /// Import a measured record; on success it replaces the previous one (and drops the
    /// comparison), on error (an `Error` with the line and reason, and a `kind`) nothing changes.
    /// `choice`: `{ time_column, angle_column, angle_unit: "deg"|"rad", pivot_x, pivot_y,
    /// time_unit: "s"|"ms"|"us" }` (the CLI's `--time-column`, `--angle-column`, `--angle-unit`,
    /// `--pivot X,Y`, `--time-unit`).
    pub fn import_file(&mut self, bytes: &[u8], choice: JsValue) -> Result<JsValue, JsValue> {
        let choice = ImportChoice::from_js(choice)?;
        let m = import(bytes, &choice)?;
        let deg = degrees(&m.phi_rad);
        self.meas = Some((m, deg));
        self.comparison = None;
        self.diagnosis = None;
        self.report()
    }

    /// The report of the current measurement (see `import_file`).
    pub fn report(&self) -> Result<JsValue, JsValue> {
        let (m, _) = self.meas.as_ref().ok_or_else(|| js_error("no measurement", &[]))?;
        to_js(&report_view(m, &m.report))
    }

    /// The measurement's `t` [s] or `phi_deg` as a `Float64Array`.
    pub fn measured(&self, name: &str) -> Result<Vec<f64>, JsValue> {
        let (m, deg) = self.meas.as_ref().ok_or_else(|| js_error("no measurement", &[]))?;
        match name {
            "t" => Ok(m.t_s.clone()),
            "phi_deg" => Ok(deg.clone()),
            o => Err(js_error(&format!("unknown measured series '{o}' (t, phi_deg)"), &[])),
        }
    }

    /// Show a comparison computed elsewhere: the worker's [`compare_record`] output.
    pub fn set_comparison(&mut self, comparison: JsValue) -> Result<(), JsValue> {
        let c: Comparison = serde_wasm_bindgen::from_value(comparison).map_err(|e| js_error(&format!("comparison: {e}"), &[]))?;
        self.comparison = Some(c);
        Ok(())
    }

    /// Forget the comparison.
    pub fn clear_comparison(&mut self) {
        self.comparison = None;
    }

    /// Show a sweep computed elsewhere: `b` (columns), `c` (rows), row-major mean power [W]
    /// (NaN where a run failed). Marks the best cell.
    pub fn set_sweep(&mut self, b: Vec<f64>, c: Vec<f64>, power_w: Vec<f64>) -> Result<JsValue, JsValue> {
        if power_w.len() != b.len() * c.len() {
            return Err(js_error(&format!("sweep: {} values for {} × {} cells", power_w.len(), b.len(), c.len()), &[]));
        }
        let best =
            power_w.iter().enumerate().filter(|(_, p)| p.is_finite()).max_by(|a, b| a.1.total_cmp(b.1)).map(|(k, &p)| (b[k % b.len()], c[k / b.len()], p));
        self.sweep = Some(SweepView { b, c, power_w, best: best.map(|x| (x.0, x.1)) });
        #[derive(Serialize)]
        struct Best {
            b: f64,
            c: f64,
            mean_power_w: f64,
        }
        to_js(&best.map(|(b, c, p)| Best { b, c, mean_power_w: p }))
    }
}

/// The diagnosis panel and the mystery measurement.
#[wasm_bindgen]
impl Session {
    /// Show a diagnosis computed elsewhere: the `charts` of the worker's [`diagnosis_finish`]
    /// output. The overlay starts with the verdict's effect (and its pair partner).
    pub fn set_diagnosis(&mut self, charts: JsValue) -> Result<(), JsValue> {
        let g: DiagCharts = serde_wasm_bindgen::from_value(charts).map_err(|e| js_error(&format!("diagnosis: {e}"), &[]))?;
        let v = &g.verdict;
        self.overlay = std::iter::once(v.effect).chain(v.combined_with.map(Hypothesis::One)).filter(|&e| g.effect(e).is_some()).collect();
        self.diagnosis = Some(g);
        Ok(())
    }

    /// Forget the diagnosis.
    pub fn clear_diagnosis(&mut self) {
        self.diagnosis = None;
        self.overlay.clear();
    }

    /// The effects whose improved fit the diagnosis charts overlay (names the diagnosis did not
    /// try are kept but draw nothing).
    pub fn set_overlay(&mut self, effects: Vec<String>) {
        // Read once here, at the edge: a name the core does not know draws nothing.
        self.overlay = effects.iter().filter_map(|n| n.parse().ok()).collect();
    }

    /// The overlaid effects.
    pub fn overlay(&self) -> Vec<String> {
        self.overlay.iter().map(|h| h.to_string()).collect()
    }

    /// A new mystery measurement: case `index` of the blind generator's series `seed` (one
    /// hidden effect, or none; effects cycle with the index). Returns what the page may show
    /// before the reveal: `{ csv, name, length_m, width_m, mass_kg, density_kg_m3, rows }`;
    /// the truth stays here until [`Session::mystery_reveal`].
    pub fn mystery_new(&mut self, seed: u32, index: u32) -> Result<JsValue, JsValue> {
        let m = Mystery::new(seed, index);
        let r = to_js(&m.record())?;
        self.mystery = Some(m);
        Ok(r)
    }

    /// Whether a mystery measurement is open.
    pub fn mystery_open(&self) -> bool {
        self.mystery.is_some()
    }

    /// Leave the mystery mode (e.g. when the user imports a file of their own).
    pub fn mystery_forget(&mut self) {
        self.mystery = None;
    }

    /// The truth of the open mystery against `guess` (`none` or an effect name) and the shown
    /// diagnosis' verdict: `{ truth, truth_text, guess, guess_right, diagnoser_right, summary,
    /// conditions }`.
    pub fn mystery_reveal(&self, guess: &str) -> Result<JsValue, JsValue> {
        let m = self.mystery.as_ref().ok_or_else(|| js_error("no mystery measurement is open", &[]))?;
        let g = self.diagnosis.as_ref().ok_or_else(|| js_error("diagnose the mystery measurement first", &[]))?;
        to_js(&m.reveal(guess, g))
    }
}

impl Session {
    fn data(&self, scale: f64) -> Data<'_> {
        Data {
            traj: self.traj.as_ref(),
            phi_deg: &self.phi_deg,
            reference: self.reference.as_ref().map(|(r, d, c)| (r, &d[..], *c)),
            c: self.settings.params.interaction_c,
            meas: self.meas.as_ref().map(|(m, d)| (m, &d[..])),
            comparison: self.comparison.as_ref(),
            sweep: self.sweep.as_ref(),
            diagnosis: self.diagnosis.as_ref(),
            overlay: &self.overlay,
            scale,
        }
    }
}

/// Compare a measured record (imported with `choice`) with the model of `query` at C = 0.25,
/// C = 0.5 and the best-fit C (`pendulum::fit::compare`); `t_start_s` aligns by hand (`None`:
/// automatic). Returns the comparison as a JSON-shaped object (the page exports it with
/// `JSON.stringify`). Runs in the worker.
#[wasm_bindgen]
pub fn compare_record(bytes: &[u8], choice: JsValue, query: &str, t_start_s: Option<f64>) -> Result<JsValue, JsValue> {
    let choice = ImportChoice::from_js(choice)?;
    let m = import(bytes, &choice)?;
    angle_record(&m, "comparing with the model")?;
    let s = Settings::from_query(query).map_err(|e| settings_error(&e))?;
    let c = compare(&m, &s.params, &CompareOptions { t_start_s }).map_err(|e| js_error(&e.to_string(), &[("kind", "fit")]))?;
    to_plain_js(&c)
}

/// An object of `(key, value)` pairs.
fn object(pairs: &[(&str, JsValue)]) -> JsValue {
    let o = js_sys::Object::new();
    for (k, v) in pairs {
        let _ = js_sys::Reflect::set(&o, &JsValue::from_str(k), v);
    }
    o.into()
}

/// Begin diagnosing a measured record (imported with `choice`) with the geometry, fluid and
/// gravity of `query` (`pendulum::diagnose`, forecasts included); `lumped`: not a plate (the
/// form's geometry is not used); `t_start_s` as for [`compare_record`]; `rule_out`: names of
/// effects the rig cannot have (`pendulum::diagnose::DiagnoseOptions::ruled_out`, the CLI's
/// `--rule-out`; an unknown name is an error naming the known ones). Runs the baseline in this
/// worker and returns the first round's job count. Then, round by round, each job runs in one
/// worker ([`diagnosis_job`]; the page has one or two, each with its own `diagnosis_begin` of the
/// same record) and every worker is told what all of them found ([`diagnosis_advance`]); when a
/// round has no jobs, [`diagnosis_finish`] gives the diagnosis (`pendulum::diagnose::Diagnoser`:
/// the same, to the bit, however the jobs were shared).
#[wasm_bindgen]
pub fn diagnosis_begin(bytes: &[u8], choice: JsValue, query: &str, lumped: bool, t_start_s: Option<f64>, rule_out: Vec<String>) -> Result<u32, JsValue> {
    let choice = ImportChoice::from_js(choice)?;
    let ruled_out =
        rule_out.iter().map(|n| n.parse::<Effect>()).collect::<Result<Vec<_>, _>>().map_err(|e| js_error(&e.to_string(), &[("kind", "options")]))?;
    let m = import(bytes, &choice)?;
    let s = Settings::from_query(query).map_err(|e| settings_error(&e))?;
    let d = diagnosis::begin(&m, &s.params, lumped, t_start_s, ruled_out).map_err(|e| js_error(&e, &[("kind", "fit")]))?;
    let jobs = d.jobs() as u32;
    SHARED.with(|p| *p.borrow_mut() = Some((d, m.report.summary())));
    Ok(jobs)
}

/// A whole diagnosis in this wasm instance: [`diagnosis_begin`], every round's jobs here, and
/// [`diagnosis_finish`], as the page's www/work.js runs it with one worker (not exported to the
/// page: for the tests that drive the wasm from Rust).
pub fn diagnose_record(bytes: &[u8], choice: JsValue, query: &str, lumped: bool, t_start_s: Option<f64>, rule_out: Vec<String>) -> Result<JsValue, JsValue> {
    let mut jobs = diagnosis_begin(bytes, choice, query, lumped, t_start_s, rule_out)?;
    while jobs > 0 {
        let (mut found, mut lens) = (vec![], vec![]);
        for i in 0..jobs {
            let mut v = diagnosis_job(i)?;
            v.pop();
            lens.push(v.len() as u32);
            found.extend(v);
        }
        jobs = diagnosis_advance(&found, &lens, 0)?;
    }
    diagnosis_finish()
}

/// Run job `i` of the current round of this worker's diagnosis ([`diagnosis_begin`]): what it
/// found, as numbers (`pendulum::diagnose::Diagnoser::run`), followed by the number of
/// simulations it ran.
#[wasm_bindgen]
pub fn diagnosis_job(i: u32) -> Result<Vec<f64>, JsValue> {
    SHARED.with(|p| {
        let p = p.borrow();
        let (d, _) = p.as_ref().ok_or_else(no_diagnosis)?;
        let before = d.simulations();
        let mut v = d.run(i as usize).ok_or_else(|| js_error("no such job in this round of the diagnosis", &[]))?;
        v.push((d.simulations() - before) as f64);
        Ok(v)
    })
}

/// The next round of this worker's diagnosis: `found` is every job's result of this round as
/// [`diagnosis_job`] gave it less its last number, one after the other in job order, `lens`
/// their lengths; `other_simulations` how many simulations the jobs run by the other worker took.
/// Returns the next round's job count (0: [`diagnosis_finish`] is next).
#[wasm_bindgen]
pub fn diagnosis_advance(found: &[f64], lens: &[u32], other_simulations: u32) -> Result<u32, JsValue> {
    SHARED.with(|p| {
        let mut p = p.borrow_mut();
        let (d, _) = p.as_mut().ok_or_else(no_diagnosis)?;
        let mut all = Vec::with_capacity(lens.len());
        let mut at = 0;
        for &l in lens {
            all.push(found.get(at..at + l as usize).ok_or_else(|| js_error("the jobs' results are shorter than their lengths say", &[]))?.to_vec());
            at += l as usize;
        }
        d.add_simulations(other_simulations as usize);
        d.advance(&all).map_err(|e| js_error(&e.to_string(), &[("kind", "fit")]))?;
        Ok(d.jobs() as u32)
    })
}

/// The diagnosis of [`diagnosis_begin`] once its rounds are done: `{ diagnosis, import, view,
/// charts }`: the core's diagnosis as a JSON-shaped object (the page exports it, with `import`,
/// what was read), the panel's formatted view, and the chart series for
/// [`Session::set_diagnosis`]. The detection limits and a tie's advice are not in it: they are
/// kept for [`diagnosis_follow_up`], which the page calls next.
#[wasm_bindgen]
pub fn diagnosis_finish() -> Result<JsValue, JsValue> {
    let (d, summary) = SHARED.with(|p| p.borrow_mut().take()).ok_or_else(no_diagnosis)?;
    let (d, view, charts, job) = diagnosis::finish(d).map_err(|e| js_error(&e, &[("kind", "fit")]))?;
    PENDING.with(|p| *p.borrow_mut() = Some(job));
    Ok(object(&[("diagnosis", to_plain_js(&d)?), ("import", JsValue::from_str(&summary)), ("view", to_js(&view)?), ("charts", to_js(&charts)?)]))
}

fn no_diagnosis() -> JsValue {
    js_error("no diagnosis is under way in this worker", &[])
}

thread_local! {
    /// The diagnosis under way in this wasm instance (a worker's), with what its import read.
    static SHARED: std::cell::RefCell<Option<(pendulum::diagnose::Diagnoser, String)>> = const { std::cell::RefCell::new(None) };
    /// What the last [`diagnosis_finish`] in this wasm instance (the worker's) left to compute.
    static PENDING: std::cell::RefCell<Option<pendulum::diagnose::FollowUp>> = const { std::cell::RefCell::new(None) };
}

/// What the last [`diagnosis_finish`] left to compute (`pendulum::diagnose::FollowUp`):
/// `{ limits: […], advice: […], simulations, limits_report, advice_report }`, the diagnosis'
/// `limits` and `verdict.advice`, the simulations they added and their part of the report (the
/// panel's `report.limits` and `report.advice`, minus signs as in the view); an error when there is nothing to compute (no diagnosis yet,
/// already computed, or a diagnosis without a baseline). Runs in the worker, after the verdict
/// is on screen.
#[wasm_bindgen]
pub fn diagnosis_follow_up() -> Result<JsValue, JsValue> {
    let job = PENDING.with(|p| p.borrow_mut().take()).ok_or_else(|| js_error("no diagnosis is waiting for its detection limits", &[]))?;
    let mut r = job.run(true);
    r.limits_report = diagnosis::page_limits(r.limits_report);
    r.advice_report = r.advice_report.map(diagnosis::page_advice);
    to_plain_js(&r)
}

/// The candidate effects of the diagnosis (plate mode, or `lumped`) of an angle record, or of an
/// angular-velocity one (`rate`: a gyroscope, whose sensor term is its bias), in the core's
/// order: the mystery mode's guess list (plate mode, angle) and the effects the page offers to
/// rule out.
#[wasm_bindgen]
pub fn diagnosis_effects(lumped: bool, rate: bool) -> Vec<String> {
    let observable = if rate { Observable::AngularVelocity } else { Observable::Angle };
    Effect::candidates(lumped, observable).iter().map(|e| e.to_string()).collect()
}

/// One unmodelled effect as the page's form shows it ([`effect_table`]): the effect's row of the
/// core's descriptor table (`Effect::info`), with values in its CLI unit (the unit of
/// `effect=name=value` in the page's query string, as of `--effect`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EffectRow {
    /// Its name, the key of `effect=name=value`.
    pub name: &'static str,
    /// The form field's label.
    pub label: &'static str,
    /// The CLI unit (empty for the clock ratio).
    pub unit: &'static str,
    /// The accepted CLI range (inclusive): smallest value…
    pub min: f64,
    /// … and largest.
    pub max: f64,
    /// The input's step, in the CLI unit: the table has none, so it is the power of ten at or
    /// below the fit's start scale (`EffectInfo::fit`) for the default plate, the size at which
    /// the effect starts to show (e.g. 1e-4 N·m·s/rad for viscous damping, 0.1° for the angle
    /// offset).
    pub step: f64,
    /// The value meaning "absent", in the CLI unit (a field at it is left out of the query).
    pub neutral: f64,
    /// The one kind of record it shows in, in words (`angle`, `angular velocity`:
    /// [`Observable::words`]), `None` for any record.
    pub sensor: Option<&'static str>,
}

/// The page's effect fields, one row per effect in `Effect::ALL` order (see [`effect_table`]).
pub fn effect_rows() -> Vec<EffectRow> {
    let plate = Scale::of(&Params::default());
    Effect::ALL
        .iter()
        .map(|e| {
            let i = e.info();
            let start = i.cli.from_si((i.fit)(&plate).0).abs();
            EffectRow {
                name: i.name,
                label: i.label,
                unit: i.cli_unit,
                min: i.cli_range.0,
                max: i.cli_range.1,
                step: 10f64.powi(start.log10().floor() as i32),
                neutral: i.cli.from_si(i.neutral),
                sensor: i.shows_in().map(Observable::words),
            }
        })
        .collect()
}

/// The unmodelled effects of the model form, from the core's descriptor table: an array of
/// `{ name, label, unit, min, max, step, neutral, sensor }` ([`EffectRow`], `sensor` null for an
/// effect that shows in any record). The page builds its effect fields from it.
#[wasm_bindgen]
pub fn effect_table() -> Result<JsValue, JsValue> {
    to_plain_js(&effect_rows())
}

/// One row of a (b, c) sweep: the mean generator power [W] over [settle_s, t_end] for each `b` at
/// spring `c`, with the model of `query` and output every `dt_out_s` (NaN where a run failed).
/// Runs in the worker, row by row, so that it can report progress.
#[wasm_bindgen]
pub fn sweep_row(query: &str, b: &[f64], c: f64, settle_s: f64, dt_out_s: f64) -> Result<Vec<f64>, JsValue> {
    let s = Settings::from_query(query).map_err(|e| settings_error(&e))?;
    let opts = SimOptions { dt_out_s: dt_out_s.max(s.sim.dt_out_s), ..s.sim };
    if !(settle_s >= 0.0 && settle_s < opts.t_end_s) {
        return Err(js_error(&format!("settle time {settle_s} s: expected 0 ≤ settle < t_end = {} s", opts.t_end_s), &[("key", "settle")]));
    }
    let r = pendulum::sweep::sweep(&s.params, &s.initial(), &opts, b, &[c], settle_s, false).map_err(|e| js_error(&e.to_string(), &[]))?;
    Ok(r.power_w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn version_is_cargo_version() {
        assert_eq!(version(), env!("CARGO_PKG_VERSION"));
    }

    #[test]
    fn import_choice_needs_both_pivot_coordinates() {
        let c = ImportChoice { pivot_x: Some(1.0), ..ImportChoice::default() };
        assert!(c.options().unwrap_err().contains("both"));
        let c = ImportChoice { pivot_x: Some(0.0), pivot_y: Some(0.5), angle_unit: Some("deg".into()), ..ImportChoice::default() };
        let o = c.options().unwrap();
        assert_eq!((o.pivot_xy, o.angle_unit), (Some((0.0, 0.5)), Some(AngleUnit::Deg)));
    }

    #[test]
    fn import_choice_time_unit() {
        let unit = |u: &str| ImportChoice { time_unit: Some(u.into()), ..ImportChoice::default() }.options().map(|o| o.time_unit);
        assert_eq!(unit("us"), Ok(Some(TimeUnit::Us)));
        assert_eq!(unit("ms"), Ok(Some(TimeUnit::Ms)));
        assert_eq!(unit("auto"), Ok(None));
        assert!(unit("h").unwrap_err().contains("expected s, ms, us"));
        // The same µs file read as µs (auto) and as ms: the record lasts 1000 times longer.
        let csv = (0..200).map(|i| format!("{},{:.3}\n", i * 5000, 30.0 * (i as f64 * 0.03).cos())).collect::<String>();
        let auto = import(csv.as_bytes(), &ImportChoice::default()).unwrap();
        let ms = import(csv.as_bytes(), &ImportChoice { time_unit: Some("ms".into()), ..ImportChoice::default() }).unwrap();
        let last = |m: &Measurement| *m.t_s.last().unwrap();
        assert!((last(&auto) - 0.995).abs() < 1e-9 && (last(&ms) - 995.0).abs() < 1e-6, "{} {}", last(&auto), last(&ms));
    }

    #[test]
    fn effect_table_has_every_effect_in_order() {
        let rows = effect_rows();
        let names: Vec<&str> = rows.iter().map(|r| r.name).collect();
        assert_eq!(names, Effect::ALL.map(Effect::name), "one row per Effect::ALL entry, in order");
        assert!(names.contains(&"gyro_bias"), "{names:?}");
        for r in &rows {
            assert!(r.min <= r.neutral && r.neutral <= r.max && r.step > 0.0 && r.step < r.max - r.min, "{r:?}");
            assert!(!r.label.is_empty(), "{r:?}");
        }
        let row = |n: &str| rows.iter().find(|r| r.name == n).unwrap();
        // The steps the page's hand-written table had, where the derivation gives the same.
        let steps = [("viscous_damping", 1e-4), ("coulomb_friction", 1e-4), ("hinge_stiffness", 1e-3), ("added_inertia", 1e-5), ("angle_offset", 0.1)];
        for (n, step) in steps {
            assert!((row(n).step / step - 1.0).abs() < 1e-12, "{n}: {:?}", row(n));
        }
        let g = row("gyro_bias");
        assert_eq!((g.label, g.unit, g.min, g.max, g.neutral, g.sensor), ("gyroscope bias b_g", "deg/s", -100.0, 100.0, 0.0, Some("angular velocity")));
        assert_eq!((row("time_scale").neutral, row("time_scale").unit), (1.0, ""));
        assert_eq!(row("angle_offset").sensor, Some("angle"));
        assert_eq!(row("viscous_damping").sensor, None);
    }

    #[test]
    fn unclear_time_unit_names_the_picker() {
        let csv = (0..20).map(|i| format!("{},{}\n", i * 1_000_000_000u64, i % 3)).collect::<String>();
        let e = import_csv(csv.as_bytes(), &ImportOptions::default()).unwrap_err();
        assert_eq!(import_kind(&e), "time_unit_unclear", "{e}");
        assert!(import_message(&e).contains("“Time unit” picker"), "{}", import_message(&e));
    }
}
