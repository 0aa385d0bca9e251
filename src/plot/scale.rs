//! Axis ranges, "nice" tick positions and tick-label formatting.
//!
//! Everything here is plain arithmetic on `f64`, independent of any backend, so it is easy to test
//! and behaves the same on PNG, SVG and canvas.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

/// Fraction of the data span added on each side of an automatic range.
pub(crate) const X_PAD: f64 = 0.02;
/// Fraction of the data span added on each side of an automatic range.
pub(crate) const Y_PAD: f64 = 0.06;

/// Largest magnitude an axis end may have; keeps `hi - lo` finite.
const LIMIT: f64 = f64::MAX / 8.0;

/// Min and max of the finite values, or `None` when there are none.
pub(crate) fn finite_min_max(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let mut out: Option<(f64, f64)> = None;
    for v in values.into_iter().filter(|v| v.is_finite()) {
        out = Some(match out {
            None => (v, v),
            Some((lo, hi)) => (lo.min(v), hi.max(v)),
        });
    }
    out
}

/// Union of two optional ranges.
pub(crate) fn union(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, None) => a,
        (None, b) => b,
    }
}

/// An explicit range as given by a caller, if it is usable (both ends finite). Reversed ends are
/// swapped; equal ends are widened like constant data.
pub(crate) fn usable_range(r: Option<(f64, f64)>) -> Option<(f64, f64)> {
    let (a, b) = r?;
    if !a.is_finite() || !b.is_finite() {
        return None;
    }
    Some(widen(a.min(b), a.max(b), 0.0))
}

/// Turn a data range into a drawable one: pads by `pad` × span on each side, gives an (almost)
/// constant range a non-zero span, and keeps both ends and the span finite.
pub(crate) fn widen(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    if !lo.is_finite() || !hi.is_finite() || lo > hi {
        return (0.0, 1.0);
    }
    let (lo, hi) = (lo.clamp(-LIMIT, LIMIT), hi.clamp(-LIMIT, LIMIT));
    let mag = lo.abs().max(hi.abs());
    let span = hi - lo;
    let (lo, hi) = if span <= mag * 1e-9 || span == 0.0 {
        // Constant (to within rounding): centre on the value with a span of 20 % of it.
        let mid = lo + span / 2.0;
        let half = if mid == 0.0 || mid.abs() < 1e-300 { 1.0 } else { mid.abs() * 0.1 };
        (mid - half, mid + half)
    } else {
        (lo - span * pad, hi + span * pad)
    };
    let (lo, hi) = (lo.clamp(-LIMIT, LIMIT), hi.clamp(-LIMIT, LIMIT));
    if hi > lo && (hi - lo).is_finite() { (lo, hi) } else { (0.0, 1.0) }
}

/// One axis, ready to draw: its range in *display units* (data × `factor`), tick positions and
/// label text.
#[derive(Clone, Debug)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    /// Data values are multiplied by this before drawing (a power of ten, 1 for ordinary
    /// magnitudes); the label then says `×10ⁿ`.
    pub factor: f64,
    pub ticks: Vec<f64>,
    pub minor: Vec<f64>,
    pub decimals: usize,
    pub label: String,
}

impl Axis {
    /// `range` in data units (already widened/validated), `label` as given by the caller,
    /// `target_ticks` roughly how many labelled ticks fit.
    pub fn new(range: (f64, f64), label: &str, target_ticks: usize) -> Axis {
        let (lo, hi) = range;
        let mag = lo.abs().max(hi.abs());
        // Engineering exponent (multiple of 3) when the labels would otherwise be long.
        let mut exp = 0i32;
        if mag > 0.0 && mag.is_finite() {
            let k = mag.log10().floor() as i32;
            if !(-3..5).contains(&k) {
                exp = (k.div_euclid(3) * 3).clamp(-300, 300);
            }
        }
        let mut factor = 10f64.powi(-exp);
        let (mut slo, mut shi) = (lo * factor, hi * factor);
        if !(factor.is_finite() && slo.is_finite() && shi.is_finite() && shi > slo) {
            exp = 0;
            factor = 1.0;
            slo = lo;
            shi = hi;
        }
        let (ticks, step) = nice_ticks(slo, shi, target_ticks.max(2));
        let minor = minor_ticks(slo, shi, step);
        let decimals = decimals_for(step);
        let label = if exp != 0 {
            let unit = format!("×10{}", superscript(exp));
            if label.is_empty() { unit } else { format!("{label}  ({unit})") }
        } else {
            label.to_string()
        };
        Axis { lo: slo, hi: shi, factor, ticks, minor, decimals, label }
    }

    /// A data value in display units.
    pub fn scale(&self, v: f64) -> f64 {
        v * self.factor
    }

    /// Tick label for a value in display units.
    pub fn format(&self, v: f64) -> String {
        format_fixed(v, self.decimals)
    }

    /// Position of a display value within the axis, 0 at `lo`, 1 at `hi`.
    pub fn norm(&self, v: f64) -> f64 {
        (v - self.lo) / (self.hi - self.lo)
    }

    /// Inverse of [`Axis::norm`].
    pub fn denorm(&self, t: f64) -> f64 {
        self.lo + t * (self.hi - self.lo)
    }

    /// The tick labels, for layout (width estimation).
    pub fn tick_labels(&self) -> Vec<String> {
        self.ticks.iter().map(|&t| self.format(t)).collect()
    }
}

/// A linear f64 axis for plotters with our own tick positions: bold key points are the labelled
/// ticks, light ones the minor grid. (plotters' `WithKeyPoints` over f64 ranges cannot take a
/// label formatter in 0.3.7, hence this small type.)
#[derive(Clone, Debug)]
pub(crate) struct Ticked {
    lo: f64,
    hi: f64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.lo) / (self.hi - self.lo);
        let len = (limit.1 - limit.0) as f64;
        if !t.is_finite() {
            return if t > 0.0 {
                limit.1
            } else if t < 0.0 {
                limit.0
            } else {
                (limit.0 + limit.1) / 2
            };
        }
        // Same rounding as plotters' own f64 axes; far-away values are clamped (plotters clamps
        // to the plot rectangle afterwards anyway).
        let t = t.clamp(-1e6, 1e6);
        let px = if len >= 0.0 { (len * t + 1e-3).floor() } else { (len * t - 1e-3).ceil() };
        limit.0.saturating_add(px as i32)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() { self.light.clone() } else { self.bold.clone() }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl Axis {
    /// The plotters coordinate for this axis, with its ticks (`minor`: draw the minor grid).
    pub fn coord(&self, minor: bool) -> Ticked {
        Ticked { lo: self.lo, hi: self.hi, bold: self.ticks.clone(), light: if minor { self.minor.clone() } else { vec![] } }
    }
}

/// Step of the form {1, 2, 5} × 10ⁿ closest to (and not below) `raw`.
fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let n = if m <= 1.0 + 1e-9 {
        1.0
    } else if m <= 2.0 + 1e-9 {
        2.0
    } else if m <= 5.0 + 1e-9 {
        5.0
    } else {
        10.0
    };
    n * p
}

/// The next {1, 2, 5} × 10ⁿ step below `step` (itself such a step).
fn smaller_step(step: f64) -> f64 {
    let p = 10f64.powf((step.log10() + 1e-9).floor());
    let m = step / p;
    if m > 4.5 {
        2.0 * p
    } else if m > 1.5 {
        p
    } else {
        0.5 * p
    }
}

/// Multiples of `step` inside `[lo, hi]` (with a little tolerance), or `None` when there would
/// be absurdly many.
fn multiples(lo: f64, hi: f64, step: f64) -> Option<Vec<f64>> {
    let first = (lo / step).ceil();
    let last = (hi / step).floor();
    let count = last - first + 1.0;
    if !(first.is_finite() && last.is_finite()) || count > 200.0 {
        return None;
    }
    Some(
        (0..count.max(0.0) as usize)
            .map(|i| {
                let v = (first + i as f64) * step;
                // Snap values like 1e-17 to zero so the label reads "0".
                if v.abs() < step * 1e-9 { 0.0 } else { v }
            })
            .filter(|v| *v >= lo - step * 1e-9 && *v <= hi + step * 1e-9)
            .collect(),
    )
}

/// Ticks at multiples of a nice step inside `[lo, hi]`, about `target` of them; also the step.
///
/// Any finite range with `hi > lo` gets at least two labelled ticks (a single label would not
/// tell the scale): when the step closest to `span / target` leaves fewer than two multiples in
/// the range, the next smaller 1-2-5 step is used. An empty or non-finite range gives `[lo]`.
pub(crate) fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return (vec![lo], 1.0);
    }
    let mut step = nice_step(span / target.max(1) as f64);
    for _ in 0..4 {
        let count = (hi / step).floor() - (lo / step).ceil() + 1.0;
        if count.is_finite() && count > target as f64 * 1.5 + 1.0 {
            step = nice_step(step * 1.01);
            continue;
        }
        break;
    }
    // At most three halvings-ish are needed (a step ≤ span/2 always has two multiples inside).
    for _ in 0..6 {
        match multiples(lo, hi, step) {
            Some(t) if t.len() >= 2 => return (t, step),
            Some(_) => step = smaller_step(step),
            None => break,
        }
    }
    (vec![lo, hi], span)
}

/// Unlabelled grid positions between the ticks.
fn minor_ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let mantissa = step / 10f64.powf(step.log10().floor());
    let div = if (mantissa - 2.0).abs() < 0.1 { 4.0 } else { 5.0 };
    let (ticks, _) = fixed_step_ticks(lo, hi, step / div);
    ticks
}

fn fixed_step_ticks(lo: f64, hi: f64, step: f64) -> (Vec<f64>, f64) {
    if !(step.is_finite() && step > 0.0) {
        return (vec![], step);
    }
    let first = (lo / step).ceil();
    let last = (hi / step).floor();
    let count = last - first + 1.0;
    if !(0.0..=1000.0).contains(&count) {
        return (vec![], step);
    }
    ((0..count as usize).map(|i| (first + i as f64) * step).collect(), step)
}

/// Decimals needed to tell ticks `step` apart.
fn decimals_for(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 0;
    }
    let d = -(step.log10() + 1e-9).floor();
    d.clamp(0.0, 12.0) as usize
}

/// Fixed-point text without a negative zero.
pub(crate) fn format_fixed(v: f64, decimals: usize) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') { s[1..].to_string() } else { s.replace('-', "−") }
}

/// `-6` → `⁻⁶`.
pub fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            '9' => '⁹',
            c => c,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widen_pads_and_handles_constants() {
        let (lo, hi) = widen(0.0, 10.0, 0.1);
        assert!((lo + 1.0).abs() < 1e-12 && (hi - 11.0).abs() < 1e-12);
        assert_eq!(widen(0.0, 0.0, 0.1), (-1.0, 1.0));
        let (lo, hi) = widen(5.0, 5.0, 0.1);
        assert!(lo < 5.0 && hi > 5.0);
        let (lo, hi) = widen(-1e308, 1e308, 0.1);
        assert!(lo < hi && (hi - lo).is_finite());
        assert_eq!(widen(f64::NAN, 1.0, 0.1), (0.0, 1.0));
        let (lo, hi) = widen(1e-300, 1e-300, 0.0);
        assert!(lo < hi);
    }

    #[test]
    fn ticks_are_nice_and_inside() {
        let (t, step) = nice_ticks(-1.1, 1.1, 5);
        assert_eq!(step, 0.5);
        assert_eq!(t, vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        let (t, _) = nice_ticks(0.0, 10.0, 5);
        assert_eq!(t, vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let (t, _) = nice_ticks(3.0, 3.0000001, 5);
        assert!(t.len() >= 2);
    }

    #[test]
    fn every_range_gets_at_least_two_labelled_ticks() {
        // Ranges whose closest step has only one multiple inside, e.g. 0.15..0.95 with two
        // ticks wanted (step 0.5: only 0.5 inside).
        let (t, step) = nice_ticks(0.15, 0.95, 2);
        assert!(t.len() >= 2, "{t:?}");
        assert_eq!(step, 0.2);
        // −0.3..0.45: step 0.5 has only 0 inside; 0.2 gives −0.2, 0, 0.2, 0.4.
        assert_eq!(nice_ticks(-0.3, 0.45, 2).0, vec![-0.2, 0.0, 0.2, 0.4]);
        // A sweep over many offsets, spans and targets.
        let mut worst = usize::MAX;
        for i in 0..400 {
            for target in 2..=10 {
                let span = 10f64.powf(-6.0 + i as f64 * 0.031);
                let lo = (i as f64 * 0.377).sin() * 3.0 * span - 1e-3 * span;
                let (t, step) = nice_ticks(lo, lo + span, target);
                worst = worst.min(t.len());
                assert!(t.len() >= 2, "lo {lo} span {span} target {target}: {t:?}");
                assert!(t.len() <= 2 * target + 2, "too many: lo {lo} span {span} target {target}: {t:?}");
                assert!(t.iter().all(|v| *v >= lo - step * 1e-6 && *v <= lo + span + step * 1e-6), "{t:?}");
                assert!(t.windows(2).all(|w| w[1] > w[0]));
            }
        }
        assert_eq!(worst, 2);
        // Degenerate ranges: one value, no panic.
        assert_eq!(nice_ticks(1.0, 1.0, 5).0, vec![1.0]);
        assert_eq!(nice_ticks(f64::NAN, 1.0, 5).0.len(), 1);
    }

    #[test]
    fn axis_uses_exponent_for_tiny_and_huge() {
        let a = Axis::new((0.0, 3e-9), "P [W]", 5);
        assert!(a.label.contains("10⁻⁹"), "{}", a.label);
        assert!(a.hi > 2.0 && a.hi < 4.0);
        let a = Axis::new((-2e12, 2e12), "", 5);
        assert_eq!(a.label, "×10¹²");
        let a = Axis::new((0.0, 100.0), "t [s]", 5);
        assert_eq!(a.factor, 1.0);
        assert_eq!(a.label, "t [s]");
        assert_eq!(a.tick_labels()[1], "20");
    }

    #[test]
    fn formatting() {
        assert_eq!(format_fixed(-0.0001, 2), "0.00");
        assert_eq!(format_fixed(-1.5, 1), "−1.5");
        assert_eq!(decimals_for(0.5), 1);
        assert_eq!(decimals_for(2.0), 0);
        assert_eq!(decimals_for(0.001), 3);
    }
}
