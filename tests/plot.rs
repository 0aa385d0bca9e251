//! Tests of `pendulum::plot`: rendering to pixels, PNG and SVG; robustness on awkward data.
//!
//! Set `PLOT_DEMO_DIR=/some/dir` to also write the demo figures there for a look by eye.
#![cfg(not(target_arch = "wasm32"))]

use std::f64::consts::PI;
use std::time::Instant;

use pendulum::plot::*;

const W: u32 = 800;
const H: u32 = 500;

fn sine(n: usize) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 10.0 / (n - 1).max(1) as f64).collect();
    let y: Vec<f64> = t.iter().map(|t| (2.0 * PI * 0.5 * t).sin()).collect();
    (t, y)
}

fn line(label: &str, x: &'static [f64], y: &'static [f64], color: (u8, u8, u8)) -> Series<'static> {
    Series { label: label.into(), x, y, style: SeriesStyle::Line { color, width: 2, dashed: false } }
}

fn leak(v: Vec<f64>) -> &'static [f64] {
    Box::leak(v.into_boxed_slice())
}

fn pixel(buf: &[u8], x: u32, y: u32) -> (u8, u8, u8) {
    let i = (y as usize * W as usize + x as usize) * 3;
    (buf[i], buf[i + 1], buf[i + 2])
}

/// Rows (top = 0) containing at least `min_count` pixels of exactly `color`.
fn rows_with(buf: &[u8], color: (u8, u8, u8), min_count: usize) -> Vec<u32> {
    (0..H).filter(|&y| (0..W).filter(|&x| pixel(buf, x, y) == color).count() >= min_count).collect()
}

fn mean(v: &[u32]) -> f64 {
    v.iter().map(|&r| r as f64).sum::<f64>() / v.len() as f64
}

fn sine_chart() -> LineChart<'static> {
    let (t, y) = sine(2000);
    let (t, y) = (leak(t), leak(y));
    let y2 = leak(y.iter().map(|v| 0.8 * v * v - 0.4).collect());
    LineChart {
        title: "Plate swing".into(),
        x_label: "t [s]".into(),
        y_label: "φ [rad]".into(),
        series: vec![
            line("measured", t, y, (31, 119, 180)),
            Series { label: "model".into(), x: t, y: y2, style: SeriesStyle::Line { color: (214, 39, 40), width: 2, dashed: true } },
        ],
        cursor_x: Some(6.25),
        ..Default::default()
    }
}

#[test]
fn png_of_a_sine_chart_has_ink_and_is_a_png() {
    let chart = sine_chart();
    let buf = render_rgb(W, H, |a| draw_line_chart(a, &chart)).unwrap();
    let ink = buf.chunks(3).filter(|p| p != &[255, 255, 255]).count();
    let total = (W * H) as usize;
    assert!(ink > total / 50, "only {ink} of {total} pixels are not white");
    assert!(ink < total / 2, "{ink} of {total} pixels are not white: background not white?");
    // Both series colours are present.
    assert!(buf.chunks(3).any(|p| p == [31, 119, 180]));
    assert!(buf.chunks(3).any(|p| p == [214, 39, 40]));

    let png = render_png_bytes(W, H, |a| draw_line_chart(a, &chart)).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&png[12..16], b"IHDR");
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), W);
    assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), H);

    let path = std::env::temp_dir().join(format!("pendulum-plot-test-{}.png", std::process::id()));
    save_png(&path, W, H, |a| draw_line_chart(a, &chart)).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn horizontal_lines_land_where_expected() {
    let x = leak(vec![0.0, 10.0]);
    let (red, green, blue) = ((255, 0, 0), (0, 200, 0), (0, 0, 255));
    let chart = LineChart {
        title: "Levels".into(),
        x_label: "x".into(),
        y_label: "y".into(),
        series: vec![
            // No labels, so no legend icons in these colours.
            line("", x, leak(vec![0.0, 0.0]), red),
            line("", x, leak(vec![0.9, 0.9]), green),
            line("", x, leak(vec![-0.9, -0.9]), blue),
        ],
        x_range: Some((0.0, 10.0)),
        y_range: Some((-1.0, 1.0)),
        ..Default::default()
    };
    let buf = render_rgb(W, H, |a| draw_line_chart(a, &chart)).unwrap();
    // Lines cross most of the width.
    let (r, g, b) = (rows_with(&buf, red, 400), rows_with(&buf, green, 400), rows_with(&buf, blue, 400));
    assert!(!r.is_empty() && !g.is_empty() && !b.is_empty(), "{r:?} {g:?} {b:?}");
    let (r, g, b) = (mean(&r), mean(&g), mean(&b));
    assert!(g < r && r < b, "green {g} above red {r} above blue {b}");
    assert!((r - (g + b) / 2.0).abs() <= 1.5, "y=0 at row {r}, midway would be {}", (g + b) / 2.0);
    // y = ±0.9 of a ±1 range: the plot area is the middle part of the image.
    let plot_h = (b - g) / 0.9;
    assert!(plot_h > H as f64 * 0.5 && plot_h < H as f64 * 0.95, "plot height {plot_h}");
}

#[test]
fn out_of_range_parts_are_clipped_not_squashed_onto_the_frame() {
    // A line from (0, 0) to (10, 10) shown in y ∈ [0, 1]: only its first tenth is visible, and
    // nothing may be drawn along the top edge.
    let red = (255, 0, 0);
    let chart = LineChart {
        series: vec![line("", leak(vec![0.0, 10.0]), leak(vec![0.0, 10.0]), red)],
        x_range: Some((0.0, 10.0)),
        y_range: Some((0.0, 1.0)),
        ..Default::default()
    };
    let buf = render_rgb(W, H, |a| draw_line_chart(a, &chart)).unwrap();
    let red_cols: Vec<u32> = (0..W).filter(|&x| (0..H).any(|y| pixel(&buf, x, y) == red)).collect();
    assert!(!red_cols.is_empty());
    let span = red_cols.last().unwrap() - red_cols.first().unwrap();
    assert!(span < W / 6, "red spans {span} columns; clipped line should cover ~1/10 of the plot");
}

#[test]
fn svg_contains_title_axis_labels_and_legend() {
    let chart = sine_chart();
    let svg = render_svg_string(W, H, |a| draw_line_chart(a, &chart)).unwrap();
    assert!(svg.starts_with("<svg"));
    for text in ["Plate swing", "t [s]", "φ [rad]", "measured", "model"] {
        assert!(svg.contains(text), "SVG lacks {text:?}");
    }
    // A single series: no legend.
    let one = LineChart { series: vec![chart.series[0].clone()], ..chart.clone() };
    let svg = render_svg_string(W, H, |a| draw_line_chart(a, &one)).unwrap();
    assert!(!svg.contains("measured"), "no legend for a single series");
}

#[test]
fn long_series_draw_fast_small_and_keep_their_peaks() {
    let n = 100_000;
    let t = leak((0..n).map(|i| i as f64 * 1e-3).collect());
    let calm: Vec<f64> = t.iter().map(|t| (2.0 * PI * 0.7 * t).sin()).collect();
    let mut spiky = calm.clone();
    spiky[54_321] = 3.0; // one sample
    let red = (255, 0, 0);
    let chart = |y: &'static [f64]| LineChart { series: vec![line("", t, y, red)], y_range: Some((-1.2, 3.2)), ..Default::default() };
    let (calm, spiky) = (chart(leak(calm)), chart(leak(spiky)));

    let start = Instant::now();
    let buf = render_rgb(W, H, |a| draw_line_chart(a, &spiky)).unwrap();
    let elapsed = start.elapsed();
    assert!(elapsed.as_secs_f64() < 5.0, "100k points took {elapsed:?}");
    let top = |buf: &[u8]| (0..H).find(|&y| (0..W).any(|x| pixel(buf, x, y) == red)).unwrap();
    let calm_buf = render_rgb(W, H, |a| draw_line_chart(a, &calm)).unwrap();
    assert!(top(&buf) + 100 < top(&calm_buf), "the spike (top row {}) should reach far above the sine (top row {})", top(&buf), top(&calm_buf));

    let svg = render_svg_string(W, H, |a| draw_line_chart(a, &spiky)).unwrap();
    assert!(svg.len() < 150_000, "SVG of 100k points is {} bytes: not decimated?", svg.len());
}

#[test]
fn degenerate_line_charts_do_not_fail() {
    let nan = leak(vec![f64::NAN; 5]);
    let x5 = leak(vec![0.0, 1.0, 2.0, 3.0, 4.0]);
    type Case = (&'static str, Vec<Series<'static>>, Option<(f64, f64)>, Option<(f64, f64)>);
    let cases: Vec<Case> = vec![
        ("no series", vec![], None, None),
        ("empty series", vec![line("a", &[], &[], (0, 0, 0)), line("b", &[], &[], (9, 9, 9))], None, None),
        ("nan only", vec![line("a", nan, nan, (0, 0, 0))], None, None),
        ("nan and good", vec![line("a", nan, nan, (0, 0, 0)), line("b", x5, x5, (1, 2, 3))], None, None),
        ("single point", vec![line("a", leak(vec![2.0]), leak(vec![3.0]), (0, 0, 0))], None, None),
        ("constant", vec![line("a", x5, leak(vec![7.0; 5]), (0, 0, 0))], None, None),
        ("all zero", vec![line("a", leak(vec![0.0; 5]), leak(vec![0.0; 5]), (0, 0, 0))], None, None),
        ("infinities", vec![line("a", x5, leak(vec![f64::INFINITY, 1.0, f64::NEG_INFINITY, 2.0, f64::NAN]), (0, 0, 0))], None, None),
        ("huge", vec![line("a", x5, leak(vec![1e300, -1e300, 1e308, 0.0, 5e307]), (0, 0, 0))], None, None),
        ("tiny", vec![line("a", leak(vec![0.0, 1e-300, 2e-300]), leak(vec![1e-310, 0.0, 3e-310]), (0, 0, 0))], None, None),
        ("offset", vec![line("a", x5, leak(vec![1e9, 1e9 + 1e-3, 1e9, 1e9, 1e9]), (0, 0, 0))], None, None),
        ("mismatched lengths", vec![line("a", x5, leak(vec![1.0, 2.0]), (0, 0, 0))], None, None),
        ("reversed range", vec![line("a", x5, x5, (0, 0, 0))], Some((4.0, 0.0)), Some((3.0, 3.0))),
        ("nan range", vec![line("a", x5, x5, (0, 0, 0))], Some((f64::NAN, 1.0)), Some((0.0, f64::INFINITY))),
        ("range misses data", vec![line("a", x5, x5, (0, 0, 0))], Some((100.0, 200.0)), None),
        (
            "points",
            vec![
                Series { label: "p".into(), x: x5, y: nan, style: SeriesStyle::Points { color: (0, 0, 0), size: 0 } },
                Series { label: "q".into(), x: x5, y: x5, style: SeriesStyle::Points { color: (0, 0, 0), size: 500 } },
            ],
            None,
            None,
        ),
        (
            "absurd widths",
            vec![
                Series { label: "a".into(), x: x5, y: x5, style: SeriesStyle::Line { color: (0, 0, 0), width: 0, dashed: true } },
                Series { label: "b".into(), x: x5, y: x5, style: SeriesStyle::Line { color: (0, 0, 0), width: 10_000, dashed: false } },
            ],
            None,
            None,
        ),
    ];
    for (name, series, x_range, y_range) in cases {
        let chart = LineChart { title: name.into(), x_label: "x".into(), y_label: "y".into(), series, cursor_x: Some(f64::NAN), x_range, y_range };
        for (w, h) in [(W, H), (1, 1), (40, 30), (200, 120), (3000, 200)] {
            render_rgb(w, h, |a| draw_line_chart(a, &chart)).unwrap_or_else(|e| panic!("{name} {w}×{h}: {e}"));
        }
        render_svg_string(W, H, |a| draw_line_chart(a, &chart)).unwrap_or_else(|e| panic!("{name}: {e}"));
        render_rgb(W, H, |a| draw_stack(a, &[chart.clone(), chart.clone()])).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    render_rgb(W, H, |a| draw_stack(a, &[])).unwrap();
}

#[test]
fn empty_chart_says_no_data() {
    let chart = LineChart { title: "Empty".into(), ..Default::default() };
    let svg = render_svg_string(W, H, |a| draw_line_chart(a, &chart)).unwrap();
    assert!(svg.contains("no data"));
}

#[test]
fn tiny_values_get_an_exponent_in_the_axis_label() {
    let x = leak(vec![0.0, 1.0, 2.0]);
    let chart = LineChart { y_label: "P [W]".into(), series: vec![line("", x, leak(vec![1e-7, 3e-7, 2e-7]), (0, 0, 0))], ..Default::default() };
    let svg = render_svg_string(W, H, |a| draw_line_chart(a, &chart)).unwrap();
    assert!(svg.contains("P [W]  (×10⁻⁹)"), "axis label should carry the scale");
}

fn heat_data() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let x: Vec<f64> = (0..40).map(|i| i as f64 * 0.05).collect(); // damping [N·m·s]
    let y: Vec<f64> = (0..25).map(|j| 0.5 + j as f64 * 0.1).collect(); // stiffness [N·m/rad]
    let mut z = Vec::new();
    for yv in &y {
        for xv in &x {
            z.push(3.0 * (-((xv - 1.2f64).powi(2) / 0.3 + (yv - 1.8f64).powi(2) / 0.8)).exp());
        }
    }
    (x, y, z)
}

#[test]
fn heat_map_draws_colour_scale_bar_and_labels() {
    let (x, y, z) = heat_data();
    let map = HeatMap {
        title: "Mean power".into(),
        x_label: "c [N·m·s]".into(),
        y_label: "k [N·m/rad]".into(),
        z_label: "P [mW]".into(),
        x: &x,
        y: &y,
        z: &z,
        mark: Some((1.2, 1.8)),
    };
    let buf = render_rgb(W, H, |a| draw_heat_map(a, &map)).unwrap();
    let near = |c: (u8, u8, u8)| {
        buf.chunks(3)
            .filter(|p| (p[0] as i32 - c.0 as i32).abs() < 12 && (p[1] as i32 - c.1 as i32).abs() < 12 && (p[2] as i32 - c.2 as i32).abs() < 12)
            .count()
    };
    assert!(near(viridis(0.0)) > 1000, "low end of the scale missing");
    assert!(near(viridis(1.0)) > 50, "high end of the scale missing");
    let svg = render_svg_string(W, H, |a| draw_heat_map(a, &map)).unwrap();
    for text in ["Mean power", "c [N·m·s]", "k [N·m/rad]", "P [mW]"] {
        assert!(svg.contains(text), "SVG lacks {text:?}");
    }
}

#[test]
fn degenerate_heat_maps_do_not_fail_and_bad_shapes_are_errors() {
    let nan = [f64::NAN; 6];
    type Case = (&'static str, Vec<f64>, Vec<f64>, Vec<f64>);
    let cases: Vec<Case> = vec![
        ("empty", vec![], vec![], vec![]),
        ("no rows", vec![1.0, 2.0], vec![], vec![]),
        ("one cell", vec![1.0], vec![2.0], vec![3.0]),
        ("constant", vec![1.0, 2.0, 3.0], vec![0.0, 1.0], vec![5.0; 6]),
        ("nan z", vec![1.0, 2.0, 3.0], vec![0.0, 1.0], nan.to_vec()),
        ("nan axes", vec![f64::NAN, 2.0, 3.0], vec![f64::NAN, f64::NAN], vec![1.0; 6]),
        ("huge", vec![0.0, 1e300, 2e300], vec![-1e-300, 1e-300], vec![1e300, -1e300, 0.0, 1.0, f64::INFINITY, 2.0]),
    ];
    for (name, x, y, z) in cases {
        let map =
            HeatMap { title: name.into(), x_label: "x".into(), y_label: "y".into(), z_label: "z".into(), x: &x, y: &y, z: &z, mark: Some((2.0, f64::NAN)) };
        for (w, h) in [(W, H), (1, 1), (100, 80), (300, 150)] {
            render_rgb(w, h, |a| draw_heat_map(a, &map)).unwrap_or_else(|e| panic!("{name} {w}×{h}: {e}"));
        }
        render_svg_string(W, H, |a| draw_heat_map(a, &map)).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let bad = HeatMap { x: &[1.0, 2.0], y: &[1.0], z: &[1.0], ..Default::default() };
    let err = render_rgb(W, H, |a| draw_heat_map(a, &bad)).unwrap_err();
    assert!(err.to_string().contains("expected"), "{err}");
}

#[test]
fn stack_shares_the_time_axis_and_aligns_plots() {
    let (t, phi) = sine(3000);
    let (t, phi) = (leak(t), leak(phi));
    let omega = leak(phi.iter().enumerate().map(|(i, _)| PI * (PI * t[i]).cos()).collect());
    let power = leak(omega.iter().map(|w| 0.02 * w * w).collect());
    let mk = |title: &str, y_label: &str, y: &'static [f64], c| LineChart {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: y_label.into(),
        series: vec![line(title, t, y, c)],
        ..Default::default()
    };
    let charts = [
        mk("Angle", "φ [rad]", phi, (31, 119, 180)),
        mk("Angular velocity", "φ̇ [rad/s]", omega, (214, 39, 40)),
        mk("Generator power", "P [W]", power, (44, 160, 44)),
    ];
    let svg = render_svg_string(W, 1000, |a| draw_stack(a, &charts)).unwrap();
    for text in ["Angle", "Angular velocity", "Generator power", "φ̇ [rad/s]", "P [W]"] {
        assert!(svg.contains(text), "SVG lacks {text:?}");
    }
    assert_eq!(svg.matches("t [s]").count(), 1, "shared x label should be shown once");
}

#[test]
fn output_errors_are_reported_not_panicked() {
    let chart = sine_chart();
    let bad = std::path::Path::new("/nonexistent-dir/for/sure/x.png");
    assert!(save_png(bad, W, H, |a| draw_line_chart(a, &chart)).is_err());
    assert!(save_svg(bad, W, H, |a| draw_line_chart(a, &chart)).is_err());
    assert!(render_rgb(0, 10, |a| draw_line_chart(a, &chart)).is_err());
    // Errors from the drawing closure are passed through.
    let e = render_rgb(10, 10, |_| Err(PlotError("mine".into()))).unwrap_err();
    assert_eq!(e, PlotError("mine".into()));
}

/// Writes the demo figures to `$PLOT_DEMO_DIR` (if set) for a look by eye.
#[test]
fn demo_figures() {
    let Some(dir) = std::env::var_os("PLOT_DEMO_DIR") else {
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&dir).unwrap();
    let chart = sine_chart();
    save_png(&dir.join("line.png"), W, H, |a| draw_line_chart(a, &chart)).unwrap();
    save_svg(&dir.join("line.svg"), W, H, |a| draw_line_chart(a, &chart)).unwrap();

    let (x, y, z) = heat_data();
    let map = HeatMap {
        title: "Mean harvested power".into(),
        x_label: "damping c [N·m·s]".into(),
        y_label: "stiffness k [N·m/rad]".into(),
        z_label: "P [mW]".into(),
        x: &x,
        y: &y,
        z: &z,
        mark: Some((1.2, 1.8)),
    };
    save_png(&dir.join("heat.png"), W, H, |a| draw_heat_map(a, &map)).unwrap();

    let (t, phi) = sine(3000);
    let omega: Vec<f64> = t.iter().map(|t| PI * (PI * t).cos()).collect();
    let power: Vec<f64> = omega.iter().map(|w| 2e-5 * w * w).collect();
    let mk = |title: &str, y_label: &str, y: &'static [f64], c| LineChart {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: y_label.into(),
        series: vec![line(title, leak(t.clone()), y, c)],
        ..Default::default()
    };
    let charts = [
        mk("Angle", "φ [rad]", leak(phi), (31, 119, 180)),
        mk("Angular velocity", "φ̇ [rad/s]", leak(omega), (214, 39, 40)),
        mk("Generator power", "P [W]", leak(power), (44, 160, 44)),
    ];
    save_png(&dir.join("stack.png"), W, 1100, |a| draw_stack(a, &charts)).unwrap();

    let n = 100_000;
    let t = leak((0..n).map(|i| i as f64 * 1e-3).collect());
    let noisy =
        leak(t.iter().enumerate().map(|(i, t)| (-t / 60.0).exp() * (2.0 * PI * 0.7 * t).sin() + 0.05 * ((i * 7919 % 1000) as f64 / 500.0 - 1.0)).collect());
    let pts_x = leak((0..40).map(|i| i as f64 * 2.5).collect());
    let pts_y = leak(pts_x.iter().map(|t| (-t / 60.0).exp() * (2.0 * PI * 0.7 * t).sin()).collect());
    let big = LineChart {
        title: "100 000 samples, decimated".into(),
        x_label: "t [s]".into(),
        y_label: "φ [rad]".into(),
        series: vec![
            line("measured (100k)", t, noisy, (31, 119, 180)),
            Series { label: "sampled".into(), x: pts_x, y: pts_y, style: SeriesStyle::Points { color: (255, 127, 14), size: 4 } },
        ],
        cursor_x: Some(42.0),
        ..Default::default()
    };
    save_png(&dir.join("long.png"), W, H, |a| draw_line_chart(a, &big)).unwrap();
}

#[test]
fn frames_give_each_plot_window_and_its_data_to_pixel_mapping() {
    let red = (255, 0, 0);
    let x = leak(vec![0.0, 10.0]);
    let chart = LineChart {
        title: "Frame".into(),
        x_label: "x".into(),
        y_label: "y".into(),
        series: vec![line("", x, leak(vec![0.5, 0.5]), red)],
        x_range: Some((0.0, 10.0)),
        y_range: Some((-1.0, 1.0)),
        ..Default::default()
    };
    let mut frames: Vec<PlotFrame> = vec![];
    let buf = render_rgb(W, H, |a| {
        frames = draw_line_chart(a, &chart)?;
        Ok(())
    })
    .unwrap();
    assert_eq!(frames.len(), 1);
    let f = frames[0];
    assert!(!f.is_empty());
    assert_eq!((f.x_range, f.y_range), ((0.0, 10.0), (-1.0, 1.0)));
    assert!(f.left > 30 && f.right < W as i32 && f.top > 10 && f.bottom < H as i32, "{f:?}");
    // The red line at y = 0.5 is where the frame says.
    let rows = rows_with(&buf, red, 300);
    assert!((mean(&rows) - f.y_px(0.5)).abs() <= 1.5, "line at {} vs frame {}", mean(&rows), f.y_px(0.5));
    assert_eq!(f.x_px(0.0), f.left as f64);
    assert_eq!(f.x_px(10.0), f.right as f64);
    // The frame's edges are drawn in the frame colour there.
    let frame_rgb = (110, 110, 110);
    let mid_y = ((f.top + f.bottom) / 2) as u32;
    assert_eq!(pixel(&buf, f.right as u32, mid_y), frame_rgb);
    assert_eq!(pixel(&buf, ((f.left + f.right) / 2) as u32, f.top as u32), frame_rgb);

    // A stack: one frame per chart, aligned, top to bottom; data units despite a ×10⁻⁹ axis.
    let tiny = leak(vec![0.0, 3e-9]);
    let charts = [chart.clone(), LineChart { series: vec![line("", x, tiny, red)], y_range: None, ..chart.clone() }];
    let mut frames: Vec<PlotFrame> = vec![];
    render_rgb(W, H, |a| {
        frames = draw_stack(a, &charts)?;
        Ok(())
    })
    .unwrap();
    assert_eq!(frames.len(), 2);
    assert_eq!((frames[0].left, frames[0].right), (frames[1].left, frames[1].right));
    assert!(frames[0].bottom < frames[1].top && frames[1].bottom < H as i32);
    let (y0, y1) = frames[1].y_range;
    assert!(y0 < 0.0 && y1 > 3e-9 && y1 < 4e-9, "{:?}", frames[1].y_range);

    // Too small to draw: an empty frame, no error.
    let frames: Vec<PlotFrame> = {
        let mut out = vec![];
        render_rgb(40, 30, |a| {
            out = draw_line_chart(a, &chart)?;
            Ok(())
        })
        .unwrap();
        out
    };
    assert!(frames[0].is_empty());
}

#[test]
fn legend_is_drawn_from_plain_text_in_a_free_corner() {
    // Data fill the upper half: the legend goes to a lower corner; its labels are plain text.
    let x = leak((0..200).map(|i| i as f64 / 20.0).collect());
    let high = leak(x.iter().map(|t| 0.6 + 0.3 * (t * 3.0).sin()).collect());
    let chart = LineChart {
        series: vec![line("upper curve", x, high, (255, 0, 0)), line("other", x, leak(vec![0.8; 200]), (0, 0, 255))],
        x_range: Some((0.0, 10.0)),
        y_range: Some((-1.0, 1.0)),
        ..Default::default()
    };
    let svg = render_svg_string(W, H, |a| draw_line_chart(a, &chart)).unwrap();
    assert!(svg.contains("upper curve") && svg.contains("other"), "labels as text");
    let buf = render_rgb(W, H, |a| draw_line_chart(a, &chart)).unwrap();
    // Legend samples: short red and blue runs below the middle (the lower legend box).
    let red_rows: Vec<u32> = rows_with(&buf, (255, 0, 0), 10).into_iter().filter(|&r| r > H / 2).collect();
    assert!(!red_rows.is_empty(), "a legend sample in the lower half");
}
