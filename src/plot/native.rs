//! Native output: PNG and SVG files, in-memory renders, and the bundled font.

use std::path::Path;
use std::sync::Once;
use std::sync::atomic::{AtomicUsize, Ordering};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use super::PlotError;

/// DejaVu Sans (see `assets/fonts/LICENSE-DejaVu.txt`).
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled DejaVu Sans as plotters' `"sans-serif"` (once per process). plotters
/// renders and measures text with it on native targets; the drawing functions call this
/// themselves, so it is only needed when drawing text with plotters directly.
pub fn register_bundled_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Cannot fail for a valid font file; if it did, text drawing would report an error.
        let _ = register_font("sans-serif", FontStyle::Normal, DEJAVU_SANS);
    });
}

/// Largest accepted image side, in pixels.
const MAX_SIDE: u32 = 16_384;
/// Largest accepted image area (an RGB buffer of at most 192 MiB).
const MAX_PIXELS: u64 = 64 << 20;

fn check_size(width: u32, height: u32) -> Result<(), PlotError> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(PlotError(format!("image size {width}×{height} is not between 1×1 and {MAX_SIDE}×{MAX_SIDE}")));
    }
    if width as u64 * height as u64 > MAX_PIXELS {
        return Err(PlotError(format!("image size {width}×{height} has more than {MAX_PIXELS} pixels")));
    }
    Ok(())
}

/// Renders `draw` into a `width × height` PNG file at `path`.
///
/// ```no_run
/// use pendulum::plot::*;
/// let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
/// let phi: Vec<f64> = t.iter().map(|t| t.sin()).collect();
/// let chart = LineChart {
///     title: "Swing".into(),
///     x_label: "t [s]".into(),
///     y_label: "φ [rad]".into(),
///     series: vec![Series { label: "φ".into(), x: &t, y: &phi, style: SeriesStyle::line(0) }],
///     ..Default::default()
/// };
/// save_png(std::path::Path::new("swing.png"), 800, 500, |area| draw_line_chart(area, &chart))?;
/// # Ok::<(), PlotError>(())
/// ```
pub fn save_png(
    path: &Path,
    width: u32,
    height: u32,
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    check_size(width, height)?;
    register_bundled_font();
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    draw(&root)?;
    root.present().map_err(|e| PlotError(format!("cannot write {}: {e}", path.display())))
}

/// Renders `draw` into a `width × height` SVG file at `path`.
pub fn save_svg(
    path: &Path,
    width: u32,
    height: u32,
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    let svg = render_svg_string(width, height, draw)?;
    std::fs::write(path, svg).map_err(|e| PlotError(format!("cannot write {}: {e}", path.display())))
}

/// Renders `draw` into an SVG document, returned as a string.
pub fn render_svg_string(
    width: u32,
    height: u32,
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    check_size(width, height)?;
    register_bundled_font();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        draw(&root)?;
        root.present()?;
    }
    Ok(out)
}

/// Renders `draw` into a raw RGB buffer (`width × height × 3` bytes, row-major, top row
/// first); handy for tests and for handing pixels to other code.
pub fn render_rgb(width: u32, height: u32, draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), PlotError>) -> Result<Vec<u8>, PlotError> {
    check_size(width, height)?;
    register_bundled_font();
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        draw(&root)?;
        root.present()?;
    }
    Ok(buf)
}

/// Renders `draw` into PNG file contents.
///
/// plotters encodes PNG only when writing a file, so this goes through a uniquely named
/// temporary file that is removed again.
pub fn render_png_bytes(
    width: u32,
    height: u32,
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), PlotError>,
) -> Result<Vec<u8>, PlotError> {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let path = std::env::temp_dir().join(format!("pendulum-plot-{}-{}.png", std::process::id(), COUNTER.fetch_add(1, Ordering::Relaxed)));
    let result = save_png(&path, width, height, draw).and_then(|()| std::fs::read(&path).map_err(|e| PlotError(format!("cannot read back PNG: {e}"))));
    let _ = std::fs::remove_file(&path);
    result
}
