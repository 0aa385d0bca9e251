//! The page's charts, built from the session's data and drawn with `pendulum::plot` on any
//! backend (the page: plotters-canvas; tests: a null backend).
//!
//! Every chart gets explicit axis ranges, so that the plot window found by [`crate::probe`] and
//! these ranges give the data-to-pixel mapping the page's cursor overlay needs ([`Layout`]).

use plotters::prelude::{DrawingBackend, IntoDrawingArea};
use serde::{Deserialize, Serialize};

use pendulum::data::Measurement;
use pendulum::plot::{HeatMap, LineChart, PALETTE, PlotError, Series, SeriesStyle, draw_heat_map, draw_line_chart, draw_stack};
use pendulum::sim::Trajectory;

use crate::probe::Probe;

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

/// One model curve of a comparison, as the core serialises `pendulum::fit::Curve`.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct CurveView {
    pub label: String,
    pub interaction_c: f64,
    pub t_s: Vec<f64>,
    pub model_phi_rad: Vec<f64>,
    pub residual_rad: Vec<f64>,
    pub rms_deg: f64,
    pub period_error_pct: f64,
    pub amplitude_error_deg: Vec<f64>,
}

/// A comparison as the core serialises `pendulum::fit::Comparison` (read back on the main
/// thread from the worker's JSON; unknown fields are ignored).
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct CompareView {
    pub t_start_s: f64,
    #[serde(default)]
    pub best_c: f64,
    pub curves: Vec<CurveView>,
    #[serde(default)]
    pub notes: Vec<String>,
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
    pub comparison: Option<&'a CompareView>,
    pub sweep: Option<&'a SweepView>,
    /// Backing-store pixels per layout pixel (devicePixelRatio × zoom); charts are laid out in
    /// the backend's size divided by this.
    pub scale: f64,
}

/// The chart names the page may ask for.
pub const CHARTS: [&str; 7] = ["phi", "omega", "power", "phase", "compare", "residual", "heat"];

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

fn no_data<'a>(title: &str) -> Result<Vec<LineChart<'a>>, PlotError> {
    Ok(vec![chart(title, "", "", vec![], (0.0, 1.0), (0.0, 1.0))])
}

/// The charts for `which`; one, or several for a stack.
fn build<'a>(which: &str, d: &Data<'a>, omega_ref: &'a [f64]) -> Result<Vec<LineChart<'a>>, PlotError> {
    let label_c = |c: f64| format!("C = {c}");
    match which {
        "phi" | "omega" | "power" | "phase" => {
            let Some(tr) = d.traj else { return no_data("no simulation") };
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
                        s.push(Series { label: label_c(c), x: &r.t_s, y: omega_ref, style: line(1, true) });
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
            let Some((m, phi_deg)) = d.meas else { return no_data("no measurement: drop a CSV file on the page") };
            let tx = time_range(&m.t_s);
            let dot = SeriesStyle::Points { color: (60, 60, 60), size: 2 };
            let curves: &[CurveView] = d.comparison.map(|c| &c.curves[..]).unwrap_or(&[]);
            if which == "compare" {
                let mut s = vec![Series { label: "measured".into(), x: &m.t_s, y: phi_deg, style: dot }];
                for (i, c) in curves.iter().enumerate() {
                    s.push(Series { label: c.label.clone(), x: &c.t_s, y: &[], style: line(i, i < 2) });
                }
                // The model curves' y (degrees) is filled in by `draw`, which owns the arrays.
                let y = y_of(&s[..1]);
                Ok(vec![chart("Measured φ(t) and the model", "t [s]", "φ [deg]", s, tx, y)])
            } else {
                if curves.is_empty() {
                    return no_data("residuals: no comparison yet");
                }
                let s: Vec<Series> = curves.iter().enumerate().map(|(i, c)| Series { label: c.label.clone(), x: &c.t_s, y: &[], style: line(i, false) }).collect();
                Ok(vec![chart("Residual: measured − model", "t [s]", "residual [deg]", s, tx, (0.0, 1.0))])
            }
        }
        other => Err(PlotError(format!("unknown chart '{other}' (one of {})", CHARTS.join(", ")))),
    }
}

/// Draws chart `which` onto `backend`, returning the plot windows' mappings.
/// `measure`: the canvas' 2D context, to measure text with (see [`crate::probe`]).
pub fn draw<B: DrawingBackend>(backend: B, measure: Option<web_sys::CanvasRenderingContext2d>, which: &str, d: &Data) -> Result<Vec<Layout>, PlotError> {
    let scale = d.scale;
    let (probe, rects) = Probe::new(backend, measure, scale);
    let area = probe.into_drawing_area();
    if which == "heat" {
        let Some(sw) = d.sweep else {
            let charts = no_data("no sweep yet: press “Run sweep”")?;
            draw_line_chart(&area, &charts[0])?;
            return Ok(vec![]);
        };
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
        area.present().map_err(|e| PlotError(e.to_string()))?;
        return Ok(vec![]);
    }
    let omega_ref: &[f64] = d.reference.map(|r| &r.0.omega_rad_s[..]).unwrap_or(&[]);
    // Comparison curves in degrees (owned here, borrowed by the series).
    let curves: &[CurveView] = d.comparison.map(|c| &c.curves[..]).unwrap_or(&[]);
    let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<f64>>();
    let model_deg: Vec<Vec<f64>> = curves.iter().map(|c| deg(&c.model_phi_rad)).collect();
    let resid_deg: Vec<Vec<f64>> = curves.iter().map(|c| deg(&c.residual_rad)).collect();
    let mut charts = build(which, d, omega_ref)?;
    if which == "compare" && d.meas.is_some() {
        for (s, y) in charts[0].series.iter_mut().skip(1).zip(&model_deg) {
            s.y = y;
        }
        charts[0].y_range = Some(y_of(&charts[0].series));
    }
    if which == "residual" && !curves.is_empty() {
        for (s, y) in charts[0].series.iter_mut().zip(&resid_deg) {
            s.y = y;
        }
        let r = range(resid_deg.iter().flatten().copied().chain([0.0]), 0.06);
        charts[0].y_range = Some(r);
    }
    if charts.len() == 1 {
        draw_line_chart(&area, &charts[0])?;
    } else {
        draw_stack(&area, &charts)?;
    }
    area.present().map_err(|e| PlotError(e.to_string()))?;
    let rects = rects.borrow();
    Ok(charts
        .iter()
        .zip(rects.iter())
        .map(|(c, r)| {
            let (x0, x1) = c.x_range.unwrap_or((0.0, 1.0));
            let (y0, y1) = c.y_range.unwrap_or((0.0, 1.0));
            let px = |v: i32| (v as f64 * scale).round() as i32;
            Layout { left: px(r.left), top: px(r.top), right: px(r.right), bottom: px(r.bottom), x0, x1, y0, y1 }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use pendulum::model::{Initial, Params};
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
