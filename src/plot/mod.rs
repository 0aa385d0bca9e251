//! Drawing charts against any plotters backend.
//!
//! # Design
//!
//! Every chart is drawn by one piece of code written against plotters'
//! [`DrawingBackend`] trait: [`draw_line_chart`], [`draw_stack`] and [`draw_heat_map`] take a
//! [`DrawingArea`] of *any* backend and plain data (slices of `f64`, labels, colours — nothing
//! from the rest of the crate). The CLI hands them a `BitMapBackend` (PNG) or an `SVGBackend`
//! through [`save_png`] / [`save_svg`]; the web page hands them plotters-canvas' `CanvasBackend`,
//! so the browser shows exactly the charts the CLI writes. Only the thin native wrappers
//! (`save_*`, `render_*`, the bundled font) are compiled out on `wasm32`.
//!
//! Text: on native targets plotters renders glyphs with `ab_glyph`, which needs a font in memory;
//! DejaVu Sans is bundled (`assets/fonts/`, see its licence there) and registered as
//! `"sans-serif"` the first time anything is drawn ([`register_bundled_font`]). In the browser
//! the canvas uses the page's own `sans-serif`.
//!
//! Data handling, the same on every backend:
//! - values that are not finite are skipped; a series with no finite point is left out (and a
//!   chart with nothing to show says "no data");
//! - automatic ranges cover the finite data with a little padding; constant data gets a
//!   non-zero span; very large or small magnitudes are shown in engineering units (`×10⁻⁶` in
//!   the axis label) so tick labels stay short; tick positions are 1-2-5 multiples;
//! - lines are clipped to the plot window (plotters itself would squash out-of-range points
//!   onto the frame) and then **decimated**: within each pixel column only the lowest and the
//!   highest point are kept ([`decimate_min_max`]), so a 100 000-sample record draws as about
//!   two points per pixel — fast on a canvas, small in SVG — and every peak is still visible;
//! - scatter series keep one point per pixel; heat maps finer than the plot's pixels are averaged
//!   down to about one cell per pixel, and equal-coloured neighbours in a row are merged into one
//!   rectangle;
//! - legends are drawn from plain elements (a box, line samples, one `Text` per label), so all
//!   text goes through the backend's `draw_text`/`estimate_text_size` (plotters' own series
//!   labels measure text with `MultiLineText`, which on wasm32 inserts a styled `<span>` into the
//!   page: blocked by a strict Content-Security-Policy);
//! - plotters' native glyph renderer cannot place combining marks, so in PNG output `φ̇` is
//!   written `dφ/dt` (SVG and canvas show it as given);
//! - nothing here panics on awkward data; drawing failures of the backend come back as
//!   [`PlotError`].

mod color;
mod decimate;
mod heat;
mod line;
#[cfg(not(target_arch = "wasm32"))]
mod native;
mod scale;
mod theme;

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend};

pub use color::{PALETTE, viridis};
pub use decimate::decimate_min_max;
#[cfg(not(target_arch = "wasm32"))]
pub use native::{register_bundled_font, render_png_bytes, render_rgb, render_svg_string, save_png, save_svg};
pub use scale::superscript;

/// One curve or point cloud of a [`LineChart`]. `x` and `y` are paired by index (the longer one
/// is cut to the shorter); pairs with a non-finite value are skipped.
#[derive(Clone, Debug)]
pub struct Series<'a> {
    /// Legend text (the legend is shown when a chart has more than one series).
    pub label: String,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub style: SeriesStyle,
}

/// How a [`Series`] is drawn. Colours are sRGB; sizes are pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SeriesStyle {
    /// A polyline through the points in order (`width` 1–12 px).
    Line { color: (u8, u8, u8), width: u32, dashed: bool },
    /// A filled circle per point (`size` = radius, 1–30 px).
    Points { color: (u8, u8, u8), size: u32 },
}

impl SeriesStyle {
    /// A solid line of the `i`-th [`PALETTE`] colour.
    pub fn line(i: usize) -> SeriesStyle {
        SeriesStyle::Line { color: PALETTE[i % PALETTE.len()], width: 2, dashed: false }
    }
}

/// An x–y chart of one or more series.
#[derive(Clone, Debug, Default)]
pub struct LineChart<'a> {
    pub title: String,
    /// Axis labels, with units as the caller wants them shown, e.g. `"t [s]"`.
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series<'a>>,
    /// A vertical marker line at this x (e.g. the current time of an animation).
    pub cursor_x: Option<f64>,
    /// Fixed ranges; `None` (or an unusable range, e.g. with NaN) means automatic.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
}

/// A colour-coded grid `z(x, y)`, e.g. mean power over two generator parameters.
#[derive(Clone, Debug, Default)]
pub struct HeatMap<'a> {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Label of the colour bar.
    pub z_label: String,
    /// Cell centres along x (columns) and y (rows), increasing.
    pub x: &'a [f64],
    pub y: &'a [f64],
    /// Row-major values: `z[j * x.len() + i]` belongs to `(x[i], y[j])`. Non-finite cells are
    /// drawn light grey.
    pub z: &'a [f64],
    /// A marked point, e.g. the optimum.
    pub mark: Option<(f64, f64)>,
}

/// Why a chart could not be drawn (a backend failure, an output file that cannot be written, or
/// inconsistent heat-map dimensions).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "plot: {}", self.0)
    }
}

impl std::error::Error for PlotError {}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError(format!("drawing failed: {e}"))
    }
}

/// Where one chart's plot window landed and what it shows: the data-to-pixel mapping a caller
/// needs to draw on top of a chart (a cursor, a marker) without redrawing it.
///
/// Pixels are the backend's (the same coordinates as the `DrawingArea` handed in, absolute within
/// its backend); `left`/`top` are the pixels of (x₀, y₁), `right`/`bottom` those of (x₁, y₀), so
/// x_px = left + (x − x₀)/(x₁ − x₀)·(right − left) and
/// y_px = bottom − (y − y₀)/(y₁ − y₀)·(bottom − top). Ranges are in data units (as the series are
/// given, before any `×10ⁿ` display factor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotFrame {
    pub left: i32,
    pub top: i32,
    pub right: i32,
    pub bottom: i32,
    /// (x₀, x₁) shown.
    pub x_range: (f64, f64),
    /// (y₀, y₁) shown.
    pub y_range: (f64, f64),
}

impl PlotFrame {
    /// True when the chart was too small to draw (its frame has no area).
    pub fn is_empty(&self) -> bool {
        self.right <= self.left || self.bottom <= self.top
    }

    /// Horizontal pixel of data `x` (fractional; not clamped to the window).
    pub fn x_px(&self, x: f64) -> f64 {
        let (x0, x1) = self.x_range;
        self.left as f64 + (x - x0) / (x1 - x0) * (self.right - self.left) as f64
    }

    /// Vertical pixel of data `y` (fractional; not clamped to the window).
    pub fn y_px(&self, y: f64) -> f64 {
        let (y0, y1) = self.y_range;
        self.bottom as f64 - (y - y0) / (y1 - y0) * (self.bottom - self.top) as f64
    }
}

/// What [`draw_line_chart`] and [`draw_stack`] give back: `Vec<PlotFrame>` (one frame per chart,
/// in order), or `()` for a caller that only draws. The type follows from the context, e.g.
/// `let frames: Vec<PlotFrame> = draw_stack(area, &charts)?;` or a closure that must return
/// `Result<(), PlotError>` (as [`save_png`] takes); a bare `draw_stack(area, &charts)?;`
/// statement needs `::<_, ()>` or a type annotation.
pub trait FromFrames {
    /// Builds the result from the frames of the charts drawn.
    fn from_frames(frames: Vec<PlotFrame>) -> Self;
}

impl FromFrames for () {
    fn from_frames(_: Vec<PlotFrame>) -> Self {}
}

impl FromFrames for Vec<PlotFrame> {
    fn from_frames(frames: Vec<PlotFrame>) -> Self {
        frames
    }
}

/// Draws `chart` filling `area` (white background, title, axes with labels, light grid, the
/// series, a legend when there is more than one series, the cursor line). Returns its
/// [`PlotFrame`] (as a one-element `Vec`) or `()`, see [`FromFrames`].
pub fn draw_line_chart<DB: DrawingBackend, R: FromFrames>(area: &DrawingArea<DB, Shift>, chart: &LineChart) -> Result<R, PlotError> {
    ensure_font();
    line::draw_one(area, chart).map(|f| R::from_frames(vec![f]))
}

/// Draws several charts stacked vertically in `area`, one above the other with equal heights
/// (for figures like φ above φ̇ above power). Their plot areas are aligned; when all charts have
/// the same x label and no fixed x range they share one x range, and only the bottom one
/// repeats the x label. Returns one [`PlotFrame`] per chart, or `()`, see [`FromFrames`].
pub fn draw_stack<DB: DrawingBackend, R: FromFrames>(area: &DrawingArea<DB, Shift>, charts: &[LineChart]) -> Result<R, PlotError> {
    ensure_font();
    line::draw_stack(area, charts).map(R::from_frames)
}

/// Draws `map` filling `area`: the cells coloured on a [`viridis`] scale, a colour bar labelled
/// with `z_label`, and a marker at `mark`. Fails only if `z.len() != x.len() × y.len()` or the
/// backend fails.
pub fn draw_heat_map<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, map: &HeatMap) -> Result<(), PlotError> {
    ensure_font();
    heat::draw(area, map)
}

fn ensure_font() {
    #[cfg(not(target_arch = "wasm32"))]
    register_bundled_font();
}
