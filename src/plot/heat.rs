//! Heat maps with a colour bar.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::color::viridis;
use super::scale::{Axis, finite_min_max, widen};
use super::theme::*;
use super::{HeatMap, PlotError};

/// Cell edges around the given centres: midpoints between neighbours, half a step beyond the
/// ends. Only finite centres take part; returns (original index, low edge, high edge).
fn edges(centres: &[f64]) -> Vec<(usize, f64, f64)> {
    let c: Vec<(usize, f64)> = centres.iter().copied().enumerate().filter(|(_, v)| v.is_finite()).collect();
    match c.len() {
        0 => vec![],
        1 => {
            let v = c[0].1;
            let half = if v == 0.0 { 0.5 } else { v.abs() * 0.1 };
            vec![(c[0].0, v - half, v + half)]
        }
        n => (0..n)
            .map(|k| {
                let lo = if k == 0 { c[0].1 - (c[1].1 - c[0].1) / 2.0 } else { (c[k - 1].1 + c[k].1) / 2.0 };
                let hi = if k == n - 1 { c[n - 1].1 + (c[n - 1].1 - c[n - 2].1) / 2.0 } else { (c[k].1 + c[k + 1].1) / 2.0 };
                (c[k].0, lo.min(hi), lo.max(hi))
            })
            .filter(|(_, lo, hi)| lo.is_finite() && hi.is_finite())
            .collect(),
    }
}

/// The rectangles to draw, `(x0, x1, y0, y1, colour level)` in data units, level 0–255 or -1
/// for "no value".
///
/// A grid finer than the plot's pixels is first averaged down to about one cell per pixel, then
/// horizontal runs of cells with the same colour level are merged into one rectangle, so a large
/// smooth map stays cheap to draw (and small as SVG).
fn cells(xe: &[(usize, f64, f64)], ye: &[(usize, f64, f64)], level_at: impl Fn(usize, usize) -> i32, pw: u32, ph: u32) -> Vec<(f64, f64, f64, f64, i32)> {
    let groups = |e: &[(usize, f64, f64)], px: u32| -> Vec<(f64, f64, Vec<usize>)> {
        let size = e.len().div_ceil(px.max(1) as usize).max(1);
        e.chunks(size)
            .map(|c| {
                let lo = c.iter().map(|g| g.1).fold(f64::INFINITY, f64::min);
                let hi = c.iter().map(|g| g.2).fold(f64::NEG_INFINITY, f64::max);
                (lo, hi, c.iter().map(|g| g.0).collect())
            })
            .collect()
    };
    let (cols, rows) = (groups(xe, pw), groups(ye, ph));
    let mut out = Vec::new();
    for (y0, y1, js) in &rows {
        let mut run: Option<(f64, f64, i32)> = None;
        for (x0, x1, is) in &cols {
            // Mean level of the block's cells that have a value.
            let (mut sum, mut n) = (0i64, 0i64);
            for &j in js {
                for &i in is {
                    let q = level_at(i, j);
                    if q >= 0 {
                        sum += q as i64;
                        n += 1;
                    }
                }
            }
            let q = if n > 0 { ((sum as f64) / (n as f64)).round() as i32 } else { -1 };
            run = match run {
                Some((a, _, rq)) if rq == q => Some((a, *x1, q)),
                Some((a, b, rq)) => {
                    out.push((a, b, *y0, *y1, rq));
                    Some((*x0, *x1, q))
                }
                None => Some((*x0, *x1, q)),
            };
        }
        if let Some((a, b, q)) = run {
            out.push((a, b, *y0, *y1, q));
        }
    }
    out
}

fn edge_range(e: &[(usize, f64, f64)]) -> (f64, f64) {
    let r = e.iter().fold(None, |acc: Option<(f64, f64)>, &(_, lo, hi)| {
        Some(match acc {
            None => (lo, hi),
            Some((a, b)) => (a.min(lo), b.max(hi)),
        })
    });
    match r {
        Some((a, b)) => widen(a, b, 0.0),
        None => (0.0, 1.0),
    }
}

pub(crate) fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, map: &HeatMap) -> Result<(), PlotError> {
    let (nx, ny) = (map.x.len(), map.y.len());
    match nx.checked_mul(ny) {
        Some(n) if n == map.z.len() => {}
        _ => {
            return Err(PlotError(format!("heat map: z has {} values, expected x.len() × y.len() = {nx} × {ny}", map.z.len())));
        }
    }
    area.fill(&WHITE)?;
    let (w, h) = area.dim_in_pixel();
    let fonts = Fonts::for_size(w, h);
    if w < 160 || h < 100 {
        return Ok(());
    }
    let inner = if map.title.is_empty() { area.clone() } else { area.titled(&label_text::<DB>(&map.title), text_style(fonts.title))? };

    let xe = edges(map.x);
    let ye = edges(map.y);
    let z_at = |i: usize, j: usize| map.z[j * nx + i];
    let zr = finite_min_max(ye.iter().flat_map(|&(j, _, _)| xe.iter().map(move |&(i, _, _)| (i, j))).map(|(i, j)| z_at(i, j)));
    let zr = zr.map(|(a, b)| widen(a, b, 0.0)).unwrap_or((0.0, 1.0));

    let (iw, ih) = inner.dim_in_pixel();
    let x = Axis::new(edge_range(&xe), &label_text::<DB>(&map.x_label), (iw as usize / 100).clamp(2, 8));
    let y = Axis::new(edge_range(&ye), &label_text::<DB>(&map.y_label), (ih as usize / 60).clamp(2, 8));
    let z = Axis::new(zr, &label_text::<DB>(&map.z_label), (ih as usize / 60).clamp(2, 8));

    let x_area = x_label_area(&fonts, !x.label.is_empty());
    let y_area = y_label_area(&fonts, max_tick_width(area, &y, fonts.tick), !y.label.is_empty());
    let bar_px = (fonts.tick * 1.4).round() as u32;
    let z_area = y_label_area(&fonts, max_tick_width(area, &z, fonts.tick), !z.label.is_empty());
    let bar_total = bar_px + z_area + 2 * fonts.margin;
    let right_margin = fonts.margin.max(max_tick_width(area, &x, fonts.tick) / 2 + 4);
    if iw < bar_total + y_area + right_margin + 60 || ih < x_area + 2 * fonts.margin + 30 {
        return Ok(());
    }
    let (main, bar) = inner.split_horizontally(iw - bar_total);

    // Main panel.
    let xs = x.coord(false);
    let ys = y.coord(false);
    let mut cc = ChartBuilder::on(&main)
        .margin_top(fonts.margin)
        .margin_bottom(fonts.margin)
        .margin_left(fonts.margin)
        .margin_right(right_margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(xs, ys)?;
    let fx = |v: &f64| x.format(*v);
    let fy = |v: &f64| y.format(*v);
    {
        let mut mesh = cc.configure_mesh();
        mesh.disable_mesh()
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .x_labels(x.ticks.len().max(1))
            .y_labels(y.ticks.len().max(1))
            .axis_style(FRAME.stroke_width(1))
            .set_all_tick_mark_size(TICK)
            .label_style(text_style(fonts.tick))
            .axis_desc_style(text_style(fonts.label));
        if !x.label.is_empty() {
            mesh.x_desc(x.label.clone());
        }
        if !y.label.is_empty() {
            mesh.y_desc(y.label.clone());
        }
        mesh.draw()?;
    }
    let zspan = z.hi - z.lo;
    let level = |v: f64| -> i32 { if v.is_finite() { (((z.scale(v) - z.lo) / zspan).clamp(0.0, 1.0) * 255.0).round() as i32 } else { -1 } };
    let (pw, ph) = cc.plotting_area().dim_in_pixel();
    let rects = cells(&xe, &ye, |i, j| level(z_at(i, j)), pw, ph);
    cc.draw_series(rects.iter().map(|&(x0, x1, y0, y1, q)| {
        let c = if q < 0 { MISSING } else { rgb(viridis(q as f64 / 255.0)) };
        Rectangle::new([(x.scale(x0), y.scale(y0)), (x.scale(x1), y.scale(y1))], c.filled())
    }))?;
    let plot = cc.plotting_area();
    plot.draw(&PathElement::new(vec![(x.lo, y.hi), (x.hi, y.hi), (x.hi, y.lo)], FRAME.stroke_width(1)))?;
    if xe.is_empty() || ye.is_empty() {
        plot.draw(&Text::new("no data", (x.denorm(0.5), y.denorm(0.5)), text_style(fonts.label).color(&MUTED).pos(Pos::new(HPos::Center, VPos::Center))))?;
    }
    if let Some((mx, my)) = map.mark.filter(|(a, b)| a.is_finite() && b.is_finite()) {
        let (mx, my) = (x.scale(mx), y.scale(my));
        if mx >= x.lo && mx <= x.hi && my >= y.lo && my <= y.hi {
            let r = (fonts.tick * 0.55).round() as i32;
            let ring = |style: ShapeStyle, grow: i32| {
                EmptyElement::at((mx, my))
                    + Circle::new((0, 0), r, style)
                    + PathElement::new(vec![(-r - grow - 4, 0), (-r + 2, 0)], style)
                    + PathElement::new(vec![(r - 2, 0), (r + grow + 4, 0)], style)
                    + PathElement::new(vec![(0, -r - grow - 4), (0, -r + 2)], style)
                    + PathElement::new(vec![(0, r - 2), (0, r + grow + 4)], style)
            };
            plot.draw(&ring(WHITE.stroke_width(4), 1))?;
            plot.draw(&ring(BLACK.stroke_width(2), 0))?;
        }
    }

    // Colour bar: same vertical layout as the main panel, labels on the right.
    let zs = Axis::new((0.0, 1.0), "", 2).coord(false);
    let zy = z.coord(false);
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(fonts.margin)
        .margin_bottom(fonts.margin)
        .margin_left(fonts.margin)
        .margin_right(fonts.margin)
        .x_label_area_size(x_area)
        .right_y_label_area_size(z_area)
        .build_cartesian_2d(zs, zy)?;
    let fz = |v: &f64| z.format(*v);
    {
        let mut mesh = cb.configure_mesh();
        mesh.disable_mesh()
            .disable_x_axis()
            .y_label_formatter(&fz)
            .y_labels(z.ticks.len().max(1))
            .axis_style(FRAME.stroke_width(1))
            .set_all_tick_mark_size(TICK)
            .label_style(text_style(fonts.tick))
            .axis_desc_style(text_style(fonts.label));
        if !z.label.is_empty() {
            mesh.y_desc(z.label.clone());
        }
        mesh.draw()?;
    }
    let (_, bar_h) = cb.plotting_area().dim_in_pixel();
    let steps = (bar_h as usize).clamp(2, 256);
    cb.draw_series((0..steps).map(|k| {
        let t0 = k as f64 / steps as f64;
        let t1 = (k + 1) as f64 / steps as f64;
        Rectangle::new([(0.0, z.denorm(t0)), (1.0, z.denorm(t1))], rgb(viridis((t0 + t1) / 2.0)).filled())
    }))?;
    cb.plotting_area().draw(&Rectangle::new([(0.0, z.lo), (1.0, z.hi)], FRAME.stroke_width(1)))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_merge_runs_and_average_down() {
        let xe = edges(&[0.0, 1.0, 2.0, 3.0]);
        let ye = edges(&[0.0, 1.0]);
        // Row 0: 5 5 7 -1; row 1: all 9.
        let grid = [[5, 5, 7, -1], [9, 9, 9, 9]];
        let c = cells(&xe, &ye, |i, j| grid[j][i], 100, 100);
        assert_eq!(c, vec![(-0.5, 1.5, -0.5, 0.5, 5), (1.5, 2.5, -0.5, 0.5, 7), (2.5, 3.5, -0.5, 0.5, -1), (-0.5, 3.5, 0.5, 1.5, 9)]);
        // Two pixels wide, one high: 2×2 blocks of cells are averaged (missing ones ignored).
        let c = cells(&xe, &ye, |i, j| grid[j][i], 2, 1);
        assert_eq!(c, vec![(-0.5, 1.5, -0.5, 1.5, 7), (1.5, 3.5, -0.5, 1.5, 8)]);
    }

    #[test]
    fn edges_around_centres() {
        assert_eq!(edges(&[0.0, 1.0, 2.0]), vec![(0, -0.5, 0.5), (1, 0.5, 1.5), (2, 1.5, 2.5)]);
        assert_eq!(edges(&[0.0]), vec![(0, -0.5, 0.5)]);
        assert_eq!(edges(&[f64::NAN, 1.0, 3.0]), vec![(1, 0.0, 2.0), (2, 2.0, 4.0)]);
        assert!(edges(&[]).is_empty());
    }
}
