//! A pass-through drawing backend that measures text with the canvas' own `measureText` and lays
//! charts out in CSS pixels.
//!
//! plotters' default text measurement on wasm32 inserts a `<span style=…>` into the page for
//! every string, which a strict Content-Security-Policy (no inline styles) blocks, and which
//! forces a page layout each time. Everything `pendulum::plot` draws measures text through the
//! backend (its legends too: they are plain `Text` elements), so this backend is all it takes.
//!
//! The plot windows come from `pendulum::plot` itself ([`pendulum::plot::PlotFrame`]).

use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind};

/// Forwards everything to `inner`; measures text with `measure` when given; reports a size
/// `scale` times smaller than the inner backend's (the caller has scaled the canvas context by
/// `scale`, so charts are laid out in CSS-like pixels and rendered at full backing-store
/// resolution).
pub struct Measure<B> {
    pub inner: B,
    pub measure: Option<web_sys::CanvasRenderingContext2d>,
    pub scale: f64,
}

impl<B> Measure<B> {
    pub fn new(inner: B, measure: Option<web_sys::CanvasRenderingContext2d>, scale: f64) -> Self {
        let scale = if scale.is_finite() && scale > 0.0 { scale } else { 1.0 };
        Measure { inner, measure, scale }
    }
}

/// Width and height of `text` in `ctx`'s units, as the canvas backend will draw it.
fn measure_text<T: BackendTextStyle>(ctx: &web_sys::CanvasRenderingContext2d, text: &str, s: &T) -> Option<(u32, u32)> {
    ctx.set_font(&format!("{} {}px {}", s.style().as_str(), s.size(), s.family().as_str()));
    let m = ctx.measure_text(text).ok()?;
    let h = m.font_bounding_box_ascent() + m.font_bounding_box_descent();
    let h = if h.is_finite() && h > 0.0 { h } else { 1.2 * s.size() };
    Some((m.width().ceil().max(0.0) as u32, h.ceil() as u32))
}

impl<B: DrawingBackend> DrawingBackend for Measure<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        let (w, h) = self.inner.get_size();
        ((w as f64 / self.scale).ceil() as u32, (h as f64 / self.scale).ceil() as u32)
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(&mut self, p: BackendCoord, c: BackendColor) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_pixel(p, c)
    }
    fn draw_line<S: BackendStyle>(&mut self, a: BackendCoord, b: BackendCoord, s: &S) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_line(a, b, s)
    }
    fn draw_rect<S: BackendStyle>(&mut self, a: BackendCoord, b: BackendCoord, s: &S, fill: bool) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_rect(a, b, s, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(&mut self, path: I, s: &S) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_path(path, s)
    }
    fn draw_circle<S: BackendStyle>(&mut self, c: BackendCoord, r: u32, s: &S, fill: bool) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_circle(c, r, s, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(&mut self, v: I, s: &S) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.fill_polygon(v, s)
    }
    fn draw_text<T: BackendTextStyle>(&mut self, text: &str, s: &T, pos: BackendCoord) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_text(text, s, pos)
    }
    fn estimate_text_size<T: BackendTextStyle>(&self, text: &str, s: &T) -> Result<(u32, u32), DrawingErrorKind<B::ErrorType>> {
        if let Some(size) = self.measure.as_ref().and_then(|ctx| measure_text(ctx, text, s)) {
            return Ok(size);
        }
        self.inner.estimate_text_size(text, s)
    }
    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }
}
