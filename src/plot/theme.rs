//! Shared look: colours, font sizes scaled to the drawing area, text measuring.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::scale::Axis;

pub(crate) const INK: RGBColor = RGBColor(30, 30, 30);
pub(crate) const MUTED: RGBColor = RGBColor(120, 120, 120);
pub(crate) const FRAME: RGBColor = RGBColor(110, 110, 110);
pub(crate) const GRID: RGBColor = RGBColor(215, 215, 215);
pub(crate) const GRID_MINOR: RGBColor = RGBColor(238, 238, 238);
pub(crate) const MISSING: RGBColor = RGBColor(215, 215, 215);
/// The font family: sans-serif (the bundled DejaVu Sans natively, the browser's in the page).
/// Named by its variant, not by the string "sans-serif": plotters parses a family name with
/// `str::to_lowercase`, which brings Unicode's case tables into the page's wasm.
pub(crate) const FAMILY: FontFamily<'static> = FontFamily::SansSerif;

/// Length of tick marks; plotters puts labels at twice this distance from the axis.
pub(crate) const TICK: i32 = 4;

/// Font sizes (px) for an area of the given size.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fonts {
    pub tick: f64,
    pub label: f64,
    pub title: f64,
    /// Outer margin of the chart.
    pub margin: u32,
}

impl Fonts {
    pub fn for_size(w: u32, h: u32) -> Fonts {
        let base = (w as f64 / 56.0).min(h as f64 / 26.0).clamp(10.0, 22.0).round();
        Fonts { tick: base, label: (base * 1.1).round(), title: (base * 1.3).round(), margin: (base * 0.8).round() as u32 }
    }
}

pub(crate) fn text_style(size: f64) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size)).color(&INK)
}

/// Width in pixels of `text` at `size` on `area`'s backend (a rough estimate if the backend
/// cannot measure).
pub(crate) fn text_width<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, text: &str, size: f64) -> u32 {
    if text.is_empty() {
        return 0;
    }
    area.estimate_text_size(text, &text_style(size)).map(|(w, _)| w).unwrap_or((text.chars().count() as f64 * size * 0.6) as u32)
}

/// Widest tick label of an axis.
pub(crate) fn max_tick_width<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, axis: &Axis, size: f64) -> u32 {
    axis.tick_labels().iter().map(|s| text_width(area, s, size)).max().unwrap_or(0)
}

/// Height of a bottom label area: tick labels, and the axis description if any.
pub(crate) fn x_label_area(fonts: &Fonts, with_desc: bool) -> u32 {
    let ticks = 2.0 * TICK as f64 + fonts.tick * 1.05;
    let desc = if with_desc { fonts.label * 1.05 + 8.0 } else { 0.0 };
    (ticks + desc + 4.0).round() as u32
}

/// Width of a side label area for tick labels `tick_w` wide, plus the description if any.
pub(crate) fn y_label_area(fonts: &Fonts, tick_w: u32, with_desc: bool) -> u32 {
    let desc = if with_desc { fonts.label * 1.05 + 10.0 } else { 0.0 };
    (2 * TICK) as u32 + tick_w + desc.round() as u32 + 4
}

/// `(r, g, b)` as a plotters colour.
pub(crate) fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Text as it should be drawn on backend `DB`.
///
/// plotters' native text renderer (used by `BitMapBackend`) places every glyph at the pen
/// position, ignoring side bearings, so a combining mark lands *beside* its letter ("φ˙"). For
/// that backend Newton's dots are written the Leibniz way — `φ̇` as `dφ/dt`, `φ̈` as `d²φ/dt²` —
/// which reads the same. SVG viewers and the browser canvas shape text properly and get the
/// text unchanged.
pub(crate) fn label_text<DB: DrawingBackend>(s: &str) -> String {
    if cfg!(not(target_arch = "wasm32")) && std::any::type_name::<DB>().contains("BitMapBackend") { newton_to_leibniz(s) } else { s.to_string() }
}

fn newton_to_leibniz(s: &str) -> String {
    if !s.contains(['\u{307}', '\u{308}']) {
        return s.to_string();
    }
    let chars: Vec<char> = s.chars().collect();
    let mut out = String::with_capacity(s.len() + 8);
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        match chars.get(i + 1) {
            Some('\u{307}') => {
                out.push('d');
                out.push(c);
                out.push_str("/dt");
                i += 2;
            }
            Some('\u{308}') => {
                out.push_str("d²");
                out.push(c);
                out.push_str("/dt²");
                i += 2;
            }
            _ => {
                out.push(c);
                i += 1;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dots_become_derivatives() {
        assert_eq!(newton_to_leibniz("φ̇ [rad/s]"), "dφ/dt [rad/s]");
        assert_eq!(newton_to_leibniz("φ̈"), "d²φ/dt²");
        assert_eq!(newton_to_leibniz("plain φ"), "plain φ");
    }
}
