//! The page's charts, built from the session's data and drawn with `pendulum::plot` on any
//! backend (the page: plotters-canvas; tests: a null backend).
//!
//! `pendulum::plot` returns each plot window and its ranges ([`PlotFrame`]); [`draw`] hands them
//! to the page in backing-store pixels ([`Layout`]) for the cursor overlay.

use plotters::prelude::{DrawingBackend, IntoDrawingArea};
use serde::Serialize;

use pendulum::data::Measurement;
use pendulum::diagnose::Hypothesis;
use pendulum::fit::{Comparison, Curve};
use pendulum::plot::{HeatMap, LineChart, PALETTE, PlotError, PlotFrame, Series, SeriesStyle, draw_heat_map, draw_line_chart, draw_stack};
use pendulum::sim::Trajectory;

use crate::diagnosis::{BASELINE_COLOR, DiagCharts, effect_color};
use crate::measure::Measure;

/// Data-to-pixel mapping of one plot window, in the canvas' backing-store pixels:
/// x_px = left + (x − x0)/(x1 − x0)·(right − left), y_px = bottom − (y − y0)/(y1 − y0)·(bottom − top).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Layout {
    pub left: i32,
    pub top: i32,
    pub right: i32,
    pub bottom: i32,
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl Layout {
    /// A frame of `pendulum::plot` (in layout pixels) in backing-store pixels.
    pub fn new(f: &PlotFrame, scale: f64) -> Layout {
        let px = |v: i32| (v as f64 * scale).round() as i32;
        Layout {
            left: px(f.left),
            top: px(f.top),
            right: px(f.right),
            bottom: px(f.bottom),
            x0: f.x_range.0,
            x1: f.x_range.1,
            y0: f.y_range.0,
            y1: f.y_range.1,
        }
    }
}

/// A finished (b, c) sweep.
#[derive(Clone, Debug, Default)]
pub struct SweepView {
    pub b: Vec<f64>,
    pub c: Vec<f64>,
    pub power_w: Vec<f64>,
    pub best: Option<(f64, f64)>,
}

/// What a chart draws from.
#[derive(Default)]
pub struct Data<'a> {
    pub traj: Option<&'a Trajectory>,
    /// φ in degrees of `traj`, and of the reference run.
    pub phi_deg: &'a [f64],
    pub reference: Option<(&'a Trajectory, &'a [f64], f64)>,
    pub c: f64,
    pub meas: Option<(&'a Measurement, &'a [f64])>,
    /// The core's comparison (read back from the worker's JSON).
    pub comparison: Option<&'a Comparison>,
    pub sweep: Option<&'a SweepView>,
    /// The diagnosis' series, and the effects whose improved fit is overlaid.
    pub diagnosis: Option<&'a DiagCharts>,
    pub overlay: &'a [Hypothesis],
    /// Backing-store pixels per layout pixel (devicePixelRatio × zoom); charts are laid out in
    /// the backend's size divided by this.
    pub scale: f64,
}

/// The chart names the page may ask for.
pub const CHARTS: [&str; 10] = ["phi", "omega", "power", "phase", "compare", "residual", "heat", "diag-fit", "diag-residual", "diag-gap"];

/// A padded range over the finite values that is never degenerate.
pub fn range(values: impl IntoIterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let mag = lo.abs().max(hi.abs());
    if span <= mag * 1e-6 || span == 0.0 {
        let half = if mag == 0.0 { 1.0 } else { mag * 0.1 };
        let mid = 0.5 * (lo + hi);
        return (mid - half, mid + half);
    }
    (lo - pad * span, hi + pad * span)
}

fn line(i: usize, dashed: bool) -> SeriesStyle {
    SeriesStyle::Line { color: PALETTE[i % PALETTE.len()], width: 2, dashed }
}

fn chart<'a>(title: &str, x_label: &str, y_label: &str, series: Vec<Series<'a>>, x: (f64, f64), y: (f64, f64)) -> LineChart<'a> {
    LineChart { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), series, cursor_x: None, x_range: Some(x), y_range: Some(y) }
}

fn y_of(series: &[Series]) -> (f64, f64) {
    range(series.iter().flat_map(|s| s.y.iter().copied()), 0.06)
}

fn time_range(t: &[f64]) -> (f64, f64) {
    match (t.first(), t.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b),
        _ => (0.0, 1.0),
    }
}

fn no_data<'a>(title: &str) -> Vec<LineChart<'a>> {
    vec![chart(title, "", "", vec![], (0.0, 1.0), (0.0, 1.0))]
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

/// Series computed for a chart (the charts borrow from these).
#[derive(Default)]
struct Owned {
    /// Comparison: each curve's model and residual, degrees.
    model_deg: Vec<Vec<f64>>,
    resid_deg: Vec<Vec<f64>>,
    /// Diagnosis: the baseline's residual and each overlaid effect's (name, residual).
    base_resid: Vec<f64>,
    effect_resid: Vec<(Hypothesis, Vec<f64>)>,
}

impl Owned {
    fn new(which: &str, d: &Data) -> Owned {
        let mut o = Owned::default();
        let curves: &[Curve] = d.comparison.map(|c| &c.curves[..]).unwrap_or(&[]);
        match which {
            "compare" | "residual" => {
                o.model_deg = curves.iter().map(|c| deg(&c.model_phi_rad)).collect();
                o.resid_deg = curves.iter().map(|c| deg(&c.residual_rad)).collect();
            }
            "diag-residual" => {
                if let Some(g) = d.diagnosis {
                    let minus = |m: &[f64]| g.data_deg.iter().zip(m).map(|(a, b)| a - b).collect::<Vec<f64>>();
                    o.base_resid = minus(&g.baseline_deg);
                    o.effect_resid = overlaid(g, d.overlay).map(|(n, v)| (n, minus(v))).collect();
                }
            }
            _ => {}
        }
        o
    }
}

/// The overlaid effects that the diagnosis has a curve for, in the table's order.
fn overlaid<'a>(g: &'a DiagCharts, overlay: &'a [Hypothesis]) -> impl Iterator<Item = (Hypothesis, &'a [f64])> {
    g.effects.iter().filter(|(n, _)| overlay.contains(n)).map(|(n, v)| (*n, &v[..]))
}

fn effect_line(h: Hypothesis) -> SeriesStyle {
    SeriesStyle::Line { color: effect_color(h), width: 2, dashed: false }
}

/// The charts for `which`; one, or several for a stack.
fn build<'a>(which: &str, d: &Data<'a>, o: &'a Owned) -> Result<Vec<LineChart<'a>>, PlotError> {
    let label_c = |c: f64| format!("C = {c}");
    match which {
        "phi" | "omega" | "power" | "phase" => {
            let Some(tr) = d.traj else { return Ok(no_data("no simulation")) };
            let tx = time_range(&tr.t_s);
            match which {
                "phi" => {
                    let mut s = vec![Series { label: label_c(d.c), x: &tr.t_s, y: d.phi_deg, style: line(0, false) }];
                    if let Some((r, phi_ref, c)) = d.reference {
                        s.push(Series { label: label_c(c), x: &r.t_s, y: phi_ref, style: line(1, true) });
                    }
                    let y = y_of(&s);
                    Ok(vec![chart("Angle φ(t)", "t [s]", "φ [deg]", s, tx, y)])
                }
                "omega" => {
                    let mut s = vec![Series { label: label_c(d.c), x: &tr.t_s, y: &tr.omega_rad_s, style: line(0, false) }];
                    if let Some((r, _, c)) = d.reference {
                        s.push(Series { label: label_c(c), x: &r.t_s, y: &r.omega_rad_s, style: line(1, true) });
                    }
                    let y = y_of(&s);
                    Ok(vec![chart("Angular velocity φ̇(t)", "t [s]", "φ̇ [rad/s]", s, tx, y)])
                }
                "power" => {
                    let p = vec![Series { label: String::new(), x: &tr.t_s, y: &tr.power_w, style: line(2, false) }];
                    let e = vec![Series { label: String::new(), x: &tr.t_s, y: &tr.energy_j, style: line(3, false) }];
                    let (yp, ye) = (y_of(&p), y_of(&e));
                    Ok(vec![chart("Generator power P = b·φ̇²", "", "P [W]", p, tx, yp), chart("Harvested energy ∫P dt", "t [s]", "E [J]", e, tx, ye)])
                }
                _ => {
                    let s = vec![Series { label: String::new(), x: d.phi_deg, y: &tr.omega_rad_s, style: line(4, false) }];
                    let x = range(d.phi_deg.iter().copied(), 0.06);
                    let y = y_of(&s);
                    Ok(vec![chart("Phase portrait", "φ [deg]", "φ̇ [rad/s]", s, x, y)])
                }
            }
        }
        "compare" | "residual" => {
            let Some((m, phi_deg)) = d.meas else { return Ok(no_data("no measurement: drop a CSV file on the page")) };
            if phi_deg.is_empty() {
                return Ok(no_data("angular velocity only: no angle to compare (not supported yet)"));
            }
            let tx = time_range(&m.t_s);
            let curves: &[Curve] = d.comparison.map(|c| &c.curves[..]).unwrap_or(&[]);
            if which == "compare" {
                let mut s = vec![Series { label: "measured".into(), x: &m.t_s, y: phi_deg, style: SeriesStyle::Points { color: (60, 60, 60), size: 2 } }];
                for (i, (c, y)) in curves.iter().zip(&o.model_deg).enumerate() {
                    s.push(Series { label: c.label.clone(), x: &c.t_s, y, style: line(i, i < 2) });
                }
                let y = y_of(&s);
                Ok(vec![chart("Measured φ(t) and the model", "t [s]", "φ [deg]", s, tx, y)])
            } else {
                if curves.is_empty() {
                    return Ok(no_data("residuals: no comparison yet"));
                }
                let s: Vec<Series> = curves
                    .iter()
                    .zip(&o.resid_deg)
                    .enumerate()
                    .map(|(i, (c, y))| Series { label: c.label.clone(), x: &c.t_s, y, style: line(i, false) })
                    .collect();
                let r = range(o.resid_deg.iter().flatten().copied().chain([0.0]), 0.06);
                Ok(vec![chart("Residual: measured − model", "t [s]", "residual [deg]", s, tx, r)])
            }
        }
        "diag-fit" | "diag-residual" | "diag-gap" => {
            let Some(g) = d.diagnosis else { return Ok(no_data("no diagnosis yet: press “Diagnose”")) };
            let tx = time_range(&g.t_s);
            let base = SeriesStyle::Line { color: BASELINE_COLOR, width: 2, dashed: false };
            match which {
                "diag-fit" => {
                    let mut s = vec![
                        Series { label: "measured".into(), x: &g.t_s, y: &g.data_deg, style: SeriesStyle::Points { color: (90, 90, 90), size: 1 } },
                        Series {
                            label: if g.lumped { "lumped model, fitted" } else { "paper's model, C fitted" }.into(),
                            x: &g.t_s,
                            y: &g.baseline_deg,
                            style: base,
                        },
                    ];
                    for (n, v) in overlaid(g, d.overlay) {
                        s.push(Series { label: format!("with {n}"), x: &g.t_s, y: v, style: effect_line(n) });
                    }
                    let y = y_of(&s[..1]);
                    let (title, axis) = if g.rate { ("Measured φ̇(t) and the fits", "φ̇ [deg/s]") } else { ("Measured φ(t) and the fits", "φ [deg]") };
                    Ok(vec![chart(title, "t [s]", axis, s, tx, y)])
                }
                "diag-residual" => {
                    let label = if g.lumped { "lumped model" } else { "paper's model" };
                    let mut s = vec![Series { label: label.into(), x: &g.t_s, y: &o.base_resid, style: base }];
                    for (n, v) in &o.effect_resid {
                        s.push(Series { label: format!("with {n}"), x: &g.t_s, y: v, style: effect_line(*n) });
                    }
                    let y = range(s.iter().flat_map(|s| s.y.iter().copied()).chain([0.0]), 0.06);
                    Ok(vec![chart("Residual, data − model", "t [s]", if g.rate { "residual [deg/s]" } else { "residual [deg]" }, s, tx, y)])
                }
                _ => {
                    let pts = |c| SeriesStyle::Points { color: c, size: 3 };
                    let a = vec![Series { label: "amplitude".into(), x: &g.swing_t_s, y: &g.amp_gap_deg, style: pts((200, 80, 40)) }];
                    let p = vec![Series { label: "half-period".into(), x: &g.swing_t_s, y: &g.half_period_gap_pct, style: pts((40, 120, 200)) }];
                    let (ya, yp) = (range(g.amp_gap_deg.iter().copied().chain([0.0]), 0.1), range(g.half_period_gap_pct.iter().copied().chain([0.0]), 0.1));
                    Ok(vec![
                        chart(
                            if g.lumped { "Gap map per half-swing (data − lumped model)" } else { "Gap map per half-swing (data − paper's model)" },
                            "",
                            "amplitude [deg]",
                            a,
                            tx,
                            ya,
                        ),
                        chart("", "t [s]", "half-period [%]", p, tx, yp),
                    ])
                }
            }
        }
        other => Err(PlotError(format!("unknown chart '{other}' (one of {})", CHARTS.join(", ")))),
    }
}

/// Draws chart `which` onto `backend`, returning the plot windows' mappings in the backend's
/// pixels. `measure`: the canvas' 2D context, to measure text with (see [`crate::measure`]).
pub fn draw<B: DrawingBackend>(backend: B, measure: Option<web_sys::CanvasRenderingContext2d>, which: &str, d: &Data) -> Result<Vec<Layout>, PlotError> {
    let scale = if d.scale.is_finite() && d.scale > 0.0 { d.scale } else { 1.0 };
    let area = Measure::new(backend, measure, scale).into_drawing_area();
    if which == "heat" {
        match d.sweep {
            None => draw_line_chart::<_, ()>(&area, &no_data("no sweep yet: press “Run sweep”")[0])?,
            Some(sw) => {
                let map = HeatMap {
                    title: "Mean harvested power".into(),
                    x_label: "generator b [N·m·s/rad]".into(),
                    y_label: "spring c [N·m/rad]".into(),
                    z_label: "mean power [W]".into(),
                    x: &sw.b,
                    y: &sw.c,
                    z: &sw.power_w,
                    mark: sw.best,
                };
                draw_heat_map(&area, &map)?;
            }
        }
        area.present().map_err(|e| PlotError(e.to_string()))?;
        return Ok(vec![]);
    }
    let owned = Owned::new(which, d);
    let charts = build(which, d, &owned)?;
    let frames: Vec<PlotFrame> = if charts.len() == 1 { draw_line_chart(&area, &charts[0])? } else { draw_stack(&area, &charts)? };
    area.present().map_err(|e| PlotError(e.to_string()))?;
    Ok(frames.iter().filter(|f| !f.is_empty()).map(|f| Layout::new(f, scale)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use pendulum::model::{Effect, Initial, Params};
    use pendulum::sim::{SimOptions, simulate};
    use plotters_backend::{BackendColor, BackendCoord, DrawingErrorKind};

    /// Counts pixels; draws nothing.
    struct Null(u32, u32);
    #[derive(Debug)]
    struct NoError;
    impl std::fmt::Display for NoError {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("none")
        }
    }
    impl std::error::Error for NoError {}
    impl DrawingBackend for Null {
        type ErrorType = NoError;
        fn get_size(&self) -> (u32, u32) {
            (self.0, self.1)
        }
        fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<NoError>> {
            Ok(())
        }
        fn present(&mut self) -> Result<(), DrawingErrorKind<NoError>> {
            Ok(())
        }
        fn draw_pixel(&mut self, _: BackendCoord, _: BackendColor) -> Result<(), DrawingErrorKind<NoError>> {
            Ok(())
        }
    }

    #[test]
    fn layouts_are_found_for_every_time_chart() {
        let tr = simulate(&Params::default(), &Initial::default(), &SimOptions { t_end_s: 3.0, dt_out_s: 0.01, ..SimOptions::default() }).unwrap();
        let deg: Vec<f64> = tr.phi_rad.iter().map(|x| x.to_degrees()).collect();
        let d = Data { traj: Some(&tr), phi_deg: &deg, c: 0.5, scale: 1.0, ..Data::default() };
        for (which, n) in [("phi", 1), ("omega", 1), ("power", 2), ("phase", 1)] {
            let l = draw(Null(800, 400), None, which, &d).unwrap();
            assert_eq!(l.len(), n, "{which}");
            for r in &l {
                assert!(r.left > 20 && r.right < 800 && r.right - r.left > 400, "{which}: {r:?}");
                assert!(r.top >= 0 && r.bottom < 400 && r.bottom > r.top, "{which}: {r:?}");
            }
            if which == "phi" {
                assert_eq!((l[0].x0, l[0].x1), (0.0, 3.0));
                assert!(l[0].y1 > 29.7 && l[0].y0 < -25.0, "{:?}", l[0]);
            }
        }
        assert!(draw(Null(800, 400), None, "nope", &d).unwrap_err().0.contains("unknown chart"));
        // No data: drawn as an empty chart, not an error.
        assert!(draw(Null(800, 400), None, "compare", &Data { scale: 1.0, ..Data::default() }).is_ok());
        assert!(draw(Null(800, 400), None, "heat", &Data { scale: 1.0, ..Data::default() }).is_ok());
        for which in ["diag-fit", "diag-residual", "diag-gap"] {
            assert_eq!(draw(Null(800, 400), None, which, &Data { scale: 1.0, ..Data::default() }).unwrap().len(), 1, "{which} without a diagnosis");
        }
        // Layouts are in backing-store pixels: twice the layout pixels at scale 2.
        let l1 = draw(Null(800, 400), None, "phi", &d).unwrap()[0];
        let l2 = draw(Null(1600, 800), None, "phi", &Data { scale: 2.0, ..Data { traj: Some(&tr), phi_deg: &deg, c: 0.5, ..Data::default() } }).unwrap()[0];
        assert_eq!((l2.left, l2.right, l2.bottom), (2 * l1.left, 2 * l1.right, 2 * l1.bottom));
    }

    fn small_diagnosis() -> DiagCharts {
        let t: Vec<f64> = (0..300).map(|i| i as f64 * 0.04).collect();
        let data: Vec<f64> = t.iter().map(|t| 30.0 * (-0.05 * t).exp() * (5.8 * t).cos() + 0.5).collect();
        let base: Vec<f64> = t.iter().map(|t| 30.0 * (-0.05 * t).exp() * (5.8 * t).cos()).collect();
        let swings: Vec<f64> = (0..20).map(|k| k as f64 * 0.54).collect();
        DiagCharts {
            effects: vec![
                (Hypothesis::One(Effect::AngleOffset), data.clone()),
                (Hypothesis::One(Effect::HingeStiffness), base.iter().map(|v| v + 0.3).collect()),
            ],
            amp_gap_deg: swings.iter().map(|_| 0.1).collect(),
            half_period_gap_pct: swings.iter().enumerate().map(|(i, _)| if i == 19 { f64::NAN } else { -0.5 }).collect(),
            swing_t_s: swings,
            t_s: t,
            data_deg: data,
            baseline_deg: base,
            ..DiagCharts::default()
        }
    }

    #[test]
    fn diagnosis_charts_overlay_the_toggled_effects() {
        let g = small_diagnosis();
        let overlay = vec![Hypothesis::One(Effect::HingeStiffness), Hypothesis::One(Effect::PivotOffset)];
        let d = Data { diagnosis: Some(&g), overlay: &overlay, scale: 1.0, ..Data::default() };
        for (which, n) in [("diag-fit", 1), ("diag-residual", 1), ("diag-gap", 2)] {
            let l = draw(Null(900, 450), None, which, &d).unwrap();
            assert_eq!(l.len(), n, "{which}");
            assert_eq!((l[0].x0, l[0].x1), (0.0, g.t_s[299]), "{which}: the record's time range");
        }
        let series = |which: &str, overlay: &[Hypothesis]| {
            let d = Data { diagnosis: Some(&g), overlay, scale: 1.0, ..Data::default() };
            let o = Owned::new(which, &d);
            let c = build(which, &d, &o).unwrap();
            c[0].series.iter().map(|s| s.label.clone()).collect::<Vec<_>>()
        };
        assert_eq!(series("diag-fit", &[]), ["measured", "paper's model, C fitted"]);
        assert_eq!(series("diag-fit", &overlay), ["measured", "paper's model, C fitted", "with hinge_stiffness"]);
        let both = vec![Hypothesis::One(Effect::HingeStiffness), Hypothesis::One(Effect::AngleOffset)];
        // In the table's order, whatever the toggling order.
        assert_eq!(series("diag-residual", &both), ["paper's model", "with angle_offset", "with hinge_stiffness"]);
        // The residual of angle_offset (a perfect fit here) is zero.
        let d = Data { diagnosis: Some(&g), overlay: &both, scale: 1.0, ..Data::default() };
        let o = Owned::new("diag-residual", &d);
        assert!(o.effect_resid[0].1.iter().all(|r| r.abs() < 1e-12));
        assert!(o.base_resid.iter().all(|r| (r - 0.5).abs() < 1e-12));
    }

    #[test]
    fn ranges_are_never_degenerate() {
        assert_eq!(range([0.0, 0.0], 0.06), (-1.0, 1.0));
        assert_eq!(range([f64::NAN], 0.06), (0.0, 1.0));
        let (a, b) = range([2.0, 2.0], 0.0);
        assert!(a < 2.0 && b > 2.0);
        assert_eq!(range([0.0, 10.0], 0.1), (-1.0, 11.0));
    }
}
