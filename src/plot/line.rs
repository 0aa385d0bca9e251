//! Line charts and vertical stacks of them.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::decimate::{clamp_far, clip_polyline, dedup_cells, finite_points, min_max_runs, split_sharp_turns};
use super::scale::{Axis, X_PAD, Y_PAD, finite_min_max, union, usable_range, widen};
use super::theme::*;
use super::{LineChart, PlotError, PlotFrame, SeriesStyle};

/// Layout decided before drawing, so that a stack can align its charts.
pub(crate) struct Plan {
    x: Axis,
    y: Axis,
    fonts: Fonts,
    x_area: u32,
    y_area: u32,
    right_margin: u32,
    show_x_desc: bool,
}

fn data_x_range(chart: &LineChart) -> Option<(f64, f64)> {
    chart.series.iter().map(|s| finite_min_max(finite_points(s.x, s.y).map(|p| p.0))).fold(None, union)
}

fn data_y_range(chart: &LineChart, xwin: (f64, f64)) -> Option<(f64, f64)> {
    chart.series.iter().map(|s| finite_min_max(finite_points(s.x, s.y).filter(|p| p.0 >= xwin.0 && p.0 <= xwin.1).map(|p| p.1))).fold(None, union)
}

fn plan<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, chart: &LineChart, shared_x: Option<(f64, f64)>, show_x_desc: bool) -> Plan {
    let (w, h) = area.dim_in_pixel();
    let fonts = Fonts::for_size(w, h);
    let xr = usable_range(chart.x_range).or(shared_x).unwrap_or_else(|| data_x_range(chart).map(|(a, b)| widen(a, b, X_PAD)).unwrap_or((0.0, 1.0)));
    let yr = usable_range(chart.y_range).unwrap_or_else(|| data_y_range(chart, xr).map(|(a, b)| widen(a, b, Y_PAD)).unwrap_or((0.0, 1.0)));

    let y = Axis::new(yr, &label_text::<DB>(&chart.y_label), (h as usize / 60).clamp(2, 8));
    let y_area = y_label_area(&fonts, max_tick_width(area, &y, fonts.tick), !y.label.is_empty());
    // Fewer x ticks if their labels are wide.
    let plot_w = w.saturating_sub(y_area + 3 * fonts.margin).max(1) as usize;
    let mut target = (plot_w / 90).clamp(2, 10);
    let x_label = label_text::<DB>(&chart.x_label);
    let mut x = Axis::new(xr, &x_label, target);
    for _ in 0..4 {
        let tw = max_tick_width(area, &x, fonts.tick) as usize + fonts.tick as usize * 2;
        if x.ticks.len() * tw <= plot_w || target <= 2 {
            break;
        }
        target = (plot_w / tw.max(1)).clamp(2, target - 1);
        x = Axis::new(xr, &x_label, target);
    }
    let show_x_desc = show_x_desc && !x.label.is_empty();
    let x_area = x_label_area(&fonts, show_x_desc);
    let right_margin = fonts.margin.max(max_tick_width(area, &x, fonts.tick) / 2 + 4);
    Plan { x, y, fonts, x_area, y_area, right_margin, show_x_desc }
}

pub(crate) fn draw_one<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, chart: &LineChart) -> Result<PlotFrame, PlotError> {
    let p = plan(area, chart, None, true);
    render(area, chart, &p)
}

pub(crate) fn draw_stack<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, charts: &[LineChart]) -> Result<Vec<PlotFrame>, PlotError> {
    area.fill(&WHITE)?;
    if charts.is_empty() {
        return Ok(vec![]);
    }
    let n = charts.len();
    let areas = area.split_evenly((n, 1));
    let shared = n > 1 && charts.iter().all(|c| usable_range(c.x_range).is_none() && c.x_label == charts[0].x_label);
    let shared_x = if shared { charts.iter().map(data_x_range).fold(None, union).map(|(a, b)| widen(a, b, X_PAD)) } else { None };
    let mut plans: Vec<Plan> = charts.iter().zip(&areas).enumerate().map(|(i, (c, a))| plan(a, c, shared_x, !shared || i == n - 1)).collect();
    let y_area = plans.iter().map(|p| p.y_area).max().unwrap_or(0);
    let right = plans.iter().map(|p| p.right_margin).max().unwrap_or(0);
    for p in &mut plans {
        p.y_area = y_area;
        p.right_margin = right;
    }
    charts.iter().zip(&areas).zip(&plans).map(|((c, a), p)| render(a, c, p)).collect()
}

/// What was drawn of one series, for the legend.
struct Drawn {
    label: String,
    style: SeriesStyle,
}

/// The data ranges of an axis (display units back to data units).
fn data_range(a: &Axis) -> (f64, f64) {
    (a.lo / a.factor, a.hi / a.factor)
}

fn render<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, chart: &LineChart, plan: &Plan) -> Result<PlotFrame, PlotError> {
    area.fill(&WHITE)?;
    let (w, h) = area.dim_in_pixel();
    let (x, y, fonts) = (&plan.x, &plan.y, &plan.fonts);
    let title_h = if chart.title.is_empty() { 0 } else { (fonts.title * 1.6) as u32 };
    if w < plan.y_area + plan.right_margin + fonts.margin + 20 || h < plan.x_area + title_h + 2 * fonts.margin + 20 {
        // Too small for a chart; leave it blank rather than fail (an empty frame).
        let (px, py) = area.get_base_pixel();
        return Ok(PlotFrame { left: px, top: py, right: px, bottom: py, x_range: data_range(x), y_range: data_range(y) });
    }

    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(fonts.margin)
        .margin_bottom(fonts.margin)
        .margin_left(fonts.margin)
        .margin_right(plan.right_margin)
        .x_label_area_size(plan.x_area)
        .y_label_area_size(plan.y_area);
    if !chart.title.is_empty() {
        builder.caption(label_text::<DB>(&chart.title), text_style(fonts.title));
    }
    let xs = x.coord(true);
    let ys = y.coord(true);
    let mut cc = builder.build_cartesian_2d(xs, ys)?;
    let (pw, ph) = cc.plotting_area().dim_in_pixel();

    let fx = |v: &f64| x.format(*v);
    let fy = |v: &f64| y.format(*v);
    {
        let mut mesh = cc.configure_mesh();
        mesh.x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .x_labels(x.ticks.len().max(1))
            .y_labels(y.ticks.len().max(1))
            .bold_line_style(GRID.stroke_width(1))
            .light_line_style(GRID_MINOR.stroke_width(1))
            .axis_style(FRAME.stroke_width(1))
            .set_all_tick_mark_size(TICK)
            .label_style(text_style(fonts.tick))
            .axis_desc_style(text_style(fonts.label));
        if plan.show_x_desc {
            mesh.x_desc(x.label.clone());
        }
        if !y.label.is_empty() {
            mesh.y_desc(y.label.clone());
        }
        mesh.draw()?;
    }

    let back = |p: (f64, f64)| (x.denorm(p.0), y.denorm(p.1));
    let mut drawn: Vec<Drawn> = Vec::new();
    // Everything drawn, in normalised coordinates, to find a free corner for the legend.
    let mut occupied: Vec<Vec<(f64, f64)>> = Vec::new();
    for s in &chart.series {
        let pts: Vec<(f64, f64)> = finite_points(s.x, s.y).map(|(a, b)| clamp_far((x.norm(x.scale(a)), y.norm(y.scale(b))))).collect();
        if pts.is_empty() {
            continue; // nothing finite: left out
        }
        let mut any = false;
        match s.style {
            SeriesStyle::Line { color, width, dashed } => {
                let width = width.clamp(1, 12);
                let st = rgb(color).stroke_width(width);
                for piece in clip_polyline(&pts) {
                    let cols = pw.max(1) as f64;
                    let piece = min_max_runs(&piece, |p| (p.0 * cols).floor().clamp(0.0, cols - 1.0) as i64);
                    any = true;
                    if piece.len() == 1 {
                        cc.draw_series(std::iter::once(Circle::new(back(piece[0]), width + 1, rgb(color).filled())))?;
                    } else {
                        let parts = if width > 1 { split_sharp_turns(&piece, pw, ph) } else { vec![piece.clone()] };
                        for part in parts {
                            let coords: Vec<(f64, f64)> = part.iter().map(|&p| back(p)).collect();
                            if dashed {
                                let dash = (3 * width + 5) as i32;
                                let gap = (2 * width + 3) as i32;
                                cc.draw_series(DashedLineSeries::new(coords, dash, gap, st))?;
                            } else {
                                cc.draw_series(LineSeries::new(coords, st))?;
                            }
                        }
                    }
                    occupied.push(piece);
                }
            }
            SeriesStyle::Points { color, size } => {
                let size = size.clamp(1, 30);
                let inside: Vec<(f64, f64)> = pts.into_iter().filter(|p| (0.0..=1.0).contains(&p.0) && (0.0..=1.0).contains(&p.1)).collect();
                let kept = dedup_cells(&inside, pw as usize, ph as usize);
                if !kept.is_empty() {
                    any = true;
                    let st = rgb(color).filled();
                    cc.draw_series(kept.iter().map(|&p| Circle::new(back(p), size, st)))?;
                    occupied.push(kept);
                }
            }
        }
        if any {
            drawn.push(Drawn { label: label_text::<DB>(&s.label), style: s.style });
        }
    }

    if let Some(cx) = chart.cursor_x.filter(|v| v.is_finite()) {
        let cx = x.scale(cx);
        if cx >= x.lo && cx <= x.hi {
            cc.draw_series(DashedLineSeries::new(vec![(cx, y.lo), (cx, y.hi)], 6, 4, RGBColor(70, 70, 70).stroke_width(1)))?;
        }
    }

    let plot = cc.plotting_area();
    // Top and right edges; the axes drawn with the mesh are the other two.
    plot.draw(&PathElement::new(vec![(x.lo, y.hi), (x.hi, y.hi), (x.hi, y.lo)], FRAME.stroke_width(1)))?;
    if drawn.is_empty() {
        plot.draw(&Text::new("no data", back((0.5, 0.5)), text_style(fonts.label).color(&MUTED).pos(Pos::new(HPos::Center, VPos::Center))))?;
    }

    let (left, top) = cc.backend_coord(&(x.lo, y.hi));
    let (right, bottom) = cc.backend_coord(&(x.hi, y.lo));
    let frame = PlotFrame { left, top, right, bottom, x_range: data_range(x), y_range: data_range(y) };

    let labelled: Vec<&Drawn> = drawn.iter().filter(|d| !d.label.is_empty()).collect();
    if drawn.len() > 1 && !labelled.is_empty() {
        let lay = LegendLayout::new(area, &labelled, fonts);
        let position = free_corner(&occupied, (lay.w + fonts.margin) as f64 / pw.max(1) as f64, (lay.h + fonts.margin) as f64 / ph.max(1) as f64, pw, ph);
        draw_legend(&cc.plotting_area().strip_coord_spec(), &labelled, &lay, position, fonts)?;
    }
    Ok(frame)
}

/// Size of a legend box, in pixels.
struct LegendLayout {
    w: u32,
    h: u32,
    row: u32,
    pad: u32,
}

/// Width of a legend entry's sample (line or marker), pixels.
const SAMPLE_W: u32 = 24;

impl LegendLayout {
    fn new<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[&Drawn], fonts: &Fonts) -> Self {
        let label_w = entries.iter().map(|d| text_width(area, &d.label, fonts.tick)).max().unwrap_or(0);
        let pad = (fonts.tick * 0.5).round().max(4.0) as u32;
        let row = (fonts.tick * 1.45).round() as u32;
        LegendLayout { w: pad + SAMPLE_W + pad + label_w + pad, h: pad + row * entries.len() as u32 + pad / 2, row, pad }
    }
}

/// Draws the legend in a corner of the plot window `plot` (pixel coordinates relative to it):
/// a translucent box, then per entry its line sample or marker and its label as plain `Text`.
fn draw_legend<DB: DrawingBackend>(
    plot: &DrawingArea<DB, Shift>,
    entries: &[&Drawn],
    lay: &LegendLayout,
    corner: Corner,
    fonts: &Fonts,
) -> Result<(), PlotError> {
    let (pw, ph) = plot.dim_in_pixel();
    let m = fonts.margin as i32;
    let (w, h) = (lay.w as i32, lay.h as i32);
    let x0 = match corner {
        Corner::UpperLeft | Corner::LowerLeft => m,
        _ => pw as i32 - m - w,
    };
    let y0 = match corner {
        Corner::UpperLeft | Corner::UpperRight => m,
        _ => ph as i32 - m - h,
    };
    plot.draw(&Rectangle::new([(x0, y0), (x0 + w, y0 + h)], WHITE.mix(0.88).filled()))?;
    plot.draw(&Rectangle::new([(x0, y0), (x0 + w, y0 + h)], GRID.stroke_width(1)))?;
    let pad = lay.pad as i32;
    for (i, d) in entries.iter().enumerate() {
        let cy = y0 + pad + i as i32 * lay.row as i32 + lay.row as i32 / 2;
        let sx = x0 + pad;
        match d.style {
            SeriesStyle::Line { color, width, dashed } => {
                let st = rgb(color).stroke_width(width.clamp(1, 6));
                if dashed {
                    for (a, b) in [(0, 7), (11, 18), (22, 24)] {
                        plot.draw(&PathElement::new(vec![(sx + a, cy), (sx + b, cy)], st))?;
                    }
                } else {
                    plot.draw(&PathElement::new(vec![(sx, cy), (sx + SAMPLE_W as i32, cy)], st))?;
                }
            }
            SeriesStyle::Points { color, size } => {
                let r = size.clamp(2, 6) as i32;
                plot.draw(&Circle::new((sx + SAMPLE_W as i32 / 2, cy), r, rgb(color).filled()))?;
            }
        }
        plot.draw(&Text::new(d.label.clone(), (sx + SAMPLE_W as i32 + pad, cy), text_style(fonts.tick).pos(Pos::new(HPos::Left, VPos::Center))))?;
    }
    Ok(())
}

/// A corner of the plot window.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Corner {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
}

/// The plot corner whose legend-sized box covers the fewest drawn points (sampled along lines).
fn free_corner(occupied: &[Vec<(f64, f64)>], box_w: f64, box_h: f64, pw: u32, ph: u32) -> Corner {
    use Corner::*;
    let (bw, bh) = (box_w.min(1.0), box_h.min(1.0));
    // (position, u range, v range) with v = 1 at the top.
    let corners = [
        (UpperRight, (1.0 - bw, 1.0), (1.0 - bh, 1.0)),
        (UpperLeft, (0.0, bw), (1.0 - bh, 1.0)),
        (LowerRight, (1.0 - bw, 1.0), (0.0, bh)),
        (LowerLeft, (0.0, bw), (0.0, bh)),
    ];
    let mut counts = [0usize; 4];
    let mut hit = |p: (f64, f64)| {
        for (k, (_, u, v)) in corners.iter().enumerate() {
            if p.0 >= u.0 && p.0 <= u.1 && p.1 >= v.0 && p.1 <= v.1 {
                counts[k] += 1;
            }
        }
    };
    let (sx, sy) = (pw.max(1) as f64, ph.max(1) as f64);
    for piece in occupied {
        if let Some(&p0) = piece.first() {
            hit(p0);
        }
        for seg in piece.windows(2) {
            let (a, b) = (seg[0], seg[1]);
            let len_px = ((b.0 - a.0) * sx).hypot((b.1 - a.1) * sy);
            let steps = (len_px / 4.0).ceil().clamp(1.0, 400.0) as usize;
            for i in 1..=steps {
                let t = i as f64 / steps as f64;
                hit((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t));
            }
        }
    }
    let best = (0..4).min_by_key(|&k| (counts[k], k)).unwrap_or(0);
    match best {
        1 => UpperLeft,
        2 => LowerRight,
        3 => LowerLeft,
        _ => UpperRight,
    }
}
