//! The diagnosis as charts (same drawing code for PNG, SVG and the page's canvas): the fit with
//! the best effect, the residuals, and the gap map per half-swing.

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};

use super::Diagnosis;
use crate::plot::{LineChart, PlotError, Series, SeriesStyle, draw_stack};

/// Owned series for the charts (the chart structs borrow from these).
pub struct ChartData {
    t: Vec<f64>,
    data: Vec<f64>,
    base: Vec<f64>,
    best: Option<(String, Vec<f64>)>,
    res_base: Vec<f64>,
    res_best: Vec<f64>,
    swing_t: Vec<f64>,
    amp_err: Vec<f64>,
    per_err: Vec<f64>,
}

impl ChartData {
    /// Gather the series of a diagnosis (angles in degrees).
    pub fn new(d: &Diagnosis) -> ChartData {
        let c = &d.curves;
        let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
        let best = c.verdict_rad.as_ref().map(|(h, v)| (h.to_string(), deg(v)));
        let data = deg(&c.data_rad);
        let base = deg(&c.baseline_rad);
        let res_base = data.iter().zip(&base).map(|(a, b)| a - b).collect();
        let res_best = best.as_ref().map(|(_, v)| data.iter().zip(v).map(|(a, b)| a - b).collect()).unwrap_or_default();
        let sw = &d.gap.swings;
        ChartData {
            t: c.t_s.clone(),
            data,
            base,
            best,
            res_base,
            res_best,
            swing_t: sw.iter().map(|s| s.t_s).collect(),
            amp_err: sw.iter().map(|s| s.amp_data_deg - s.amp_model_deg).collect(),
            per_err: sw
                .iter()
                .map(|s| if s.half_period_model_s > 0.0 { (s.half_period_data_s / s.half_period_model_s - 1.0) * 100.0 } else { f64::NAN })
                .collect(),
        }
    }

    /// The charts: fit, residuals, amplitude gap, half-period gap.
    pub fn charts(&self) -> Vec<LineChart<'_>> {
        let mut fit = vec![
            Series { label: "measured".into(), x: &self.t, y: &self.data, style: SeriesStyle::Points { color: (90, 90, 90), size: 1 } },
            Series { label: "paper's model, C fitted".into(), x: &self.t, y: &self.base, style: SeriesStyle::line(0) },
        ];
        let mut res = vec![Series { label: "paper's model".into(), x: &self.t, y: &self.res_base, style: SeriesStyle::line(0) }];
        if let Some((name, v)) = &self.best {
            fit.push(Series { label: format!("with {name}"), x: &self.t, y: v, style: SeriesStyle::line(1) });
            res.push(Series { label: format!("with {name}"), x: &self.t, y: &self.res_best, style: SeriesStyle::line(1) });
        }
        vec![
            LineChart { title: "Measured φ(t) and the fits".into(), x_label: "t [s]".into(), y_label: "φ [deg]".into(), series: fit, ..LineChart::default() },
            LineChart {
                title: "Residual, data − model".into(),
                x_label: "t [s]".into(),
                y_label: "residual [deg]".into(),
                series: res,
                ..LineChart::default()
            },
            LineChart {
                title: "Gap map per half-swing (data − paper's model)".into(),
                x_label: "t [s]".into(),
                y_label: "amplitude [deg]".into(),
                series: vec![Series {
                    label: "amplitude".into(),
                    x: &self.swing_t,
                    y: &self.amp_err,
                    style: SeriesStyle::Points { color: (200, 80, 40), size: 3 },
                }],
                ..LineChart::default()
            },
            LineChart {
                title: String::new(),
                x_label: "t [s]".into(),
                y_label: "half-period [%]".into(),
                series: vec![Series {
                    label: "half-period".into(),
                    x: &self.swing_t,
                    y: &self.per_err,
                    style: SeriesStyle::Points { color: (40, 120, 200), size: 3 },
                }],
                ..LineChart::default()
            },
        ]
    }
}

/// Draw all diagnosis charts stacked in `area`.
pub fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, d: &Diagnosis) -> Result<(), PlotError> {
    let cd = ChartData::new(d);
    draw_stack(area, &cd.charts())
}

/// Save the charts as `PREFIX.png` and `PREFIX.svg`; returns the file names.
#[cfg(not(target_arch = "wasm32"))]
pub fn save(d: &Diagnosis, prefix: &std::path::Path) -> Result<Vec<String>, String> {
    let png = prefix.with_extension("png");
    let svg = prefix.with_extension("svg");
    crate::plot::save_png(&png, 1100, 1300, |a| draw(a, d)).map_err(|e| e.to_string())?;
    crate::plot::save_svg(&svg, 1100, 1300, |a| draw(a, d)).map_err(|e| e.to_string())?;
    Ok(vec![png.display().to_string(), svg.display().to_string()])
}
