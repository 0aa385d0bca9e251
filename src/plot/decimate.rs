//! Preparing series for drawing: dropping non-finite values, clipping to the visible window and
//! min/max decimation to the pixel grid.
//!
//! plotters does not clip paths (it clamps every point onto the plot rectangle, which would draw
//! out-of-range data along the frame), and it draws every point it is given (a 100 000-point
//! series would make a 100 000-segment path and, in SVG, megabytes of text). So each series is
//! cut to the window here and then reduced to at most about two points per pixel column.

use std::collections::HashSet;

/// Normalised coordinates further out than this are clamped (keeps the arithmetic finite; only
/// data more than 10¹² window widths away is affected).
const FAR: f64 = 1e12;

/// Reduces a series to at most about two points per pixel column, for drawing.
///
/// The x range `x_range` is cut into `columns` equal columns (one per horizontal pixel of the
/// plot area). Within each run of consecutive points that fall into the same column only the
/// point with the smallest and the one with the largest `y` are kept, in their original order, so
/// peaks and troughs survive; the very first and very last point are always kept. Points that are
/// not finite are dropped. For x increasing with the index (a time series) this leaves at most
/// `2 × columns + 2` points; for a curve that goes back and forth (a phase portrait) it is still
/// correct — runs are just shorter — and nothing is reordered.
///
/// Points with `x` outside `x_range` count into the first or last column. If `x_range` is not a
/// usable range (not finite, or empty) the range of the finite data is used. Inputs that are
/// already short (at most `2 × columns + 2` finite points) are returned unchanged.
///
/// ```
/// let x: Vec<f64> = (0..10_000).map(|i| i as f64).collect();
/// let y: Vec<f64> = x.iter().map(|v| (v / 100.0).sin()).collect();
/// let d = pendulum::plot::decimate_min_max(&x, &y, (0.0, 9_999.0), 500);
/// assert!(d.len() <= 1002);
/// assert_eq!(d.first(), Some(&(0.0, 0.0)));
/// ```
pub fn decimate_min_max(x: &[f64], y: &[f64], x_range: (f64, f64), columns: usize) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = finite_points(x, y).collect();
    let columns = columns.max(1);
    if pts.len() <= 2 * columns + 2 {
        return pts;
    }
    let (mut lo, mut hi) = x_range;
    if !(lo.is_finite() && hi.is_finite() && hi > lo && (hi - lo).is_finite()) {
        let (a, b) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
        lo = a;
        hi = b;
    }
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        // All x equal (or a span too large for f64): one column.
        return min_max_runs(&pts, |_| 0);
    }
    let cols = columns as f64;
    min_max_runs(&pts, |p| column_of((p.0 - lo) / span, cols))
}

/// Column index of a normalised x (0..1) among `cols` columns, clamped to the ends.
fn column_of(t: f64, cols: f64) -> i64 {
    ((t * cols).floor()).clamp(0.0, cols - 1.0) as i64
}

/// Finite (x, y) pairs, in order; the longer slice is cut to the shorter.
pub(crate) fn finite_points<'a>(x: &'a [f64], y: &'a [f64]) -> impl Iterator<Item = (f64, f64)> + 'a {
    x.iter().zip(y.iter()).map(|(&a, &b)| (a, b)).filter(|(a, b)| a.is_finite() && b.is_finite())
}

/// Keeps the min-y and max-y point of each run of consecutive points that share a column, plus
/// the first and last point overall.
pub(crate) fn min_max_runs(pts: &[(f64, f64)], column: impl Fn((f64, f64)) -> i64) -> Vec<(f64, f64)> {
    let n = pts.len();
    if n <= 2 {
        return pts.to_vec();
    }
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        let c = column(pts[i]);
        let start = i;
        let (mut imin, mut imax) = (i, i);
        let mut j = i + 1;
        while j < n && column(pts[j]) == c {
            if pts[j].1 < pts[imin].1 {
                imin = j;
            }
            if pts[j].1 > pts[imax].1 {
                imax = j;
            }
            j += 1;
        }
        let end = j - 1;
        let mut keep = [usize::MAX; 4];
        let mut k = 0;
        if start == 0 {
            keep[k] = 0;
            k += 1;
        }
        keep[k] = imin.min(imax);
        keep[k + 1] = imin.max(imax);
        k += 2;
        if end == n - 1 {
            keep[k] = end;
            k += 1;
        }
        // In order already: the run's first sample (start ≤ both), its extremes in time order,
        // its last (end ≥ both); no sort (a `sort_unstable` costs the page's wasm 3 KB).
        let keep = &keep[..k];
        let mut last = usize::MAX;
        for &idx in keep.iter() {
            if idx != last {
                out.push(pts[idx]);
                last = idx;
            }
        }
        i = j;
    }
    out
}

/// Liang–Barsky: the parameter interval of segment p→q inside the unit square, if any.
fn clip_segment(p: (f64, f64), q: (f64, f64)) -> Option<(f64, f64)> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (pk, qk) in [(-dx, p.0), (dx, 1.0 - p.0), (-dy, p.1), (dy, 1.0 - p.1)] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let r = qk / pk;
            if pk < 0.0 {
                if r > t1 {
                    return None;
                }
                t0 = t0.max(r);
            } else {
                if r < t0 {
                    return None;
                }
                t1 = t1.min(r);
            }
        }
    }
    Some((t0, t1))
}

fn inside(p: (f64, f64)) -> bool {
    (0.0..=1.0).contains(&p.0) && (0.0..=1.0).contains(&p.1)
}

fn lerp(p: (f64, f64), q: (f64, f64), t: f64) -> (f64, f64) {
    (p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t)
}

/// Clamp a normalised point so that differences stay finite.
pub(crate) fn clamp_far(p: (f64, f64)) -> (f64, f64) {
    (p.0.clamp(-FAR, FAR), p.1.clamp(-FAR, FAR))
}

/// Cuts a polyline in normalised coordinates (the window is the unit square) into the pieces
/// inside the window. Isolated points inside stay as one-point pieces.
pub(crate) fn clip_polyline(pts: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    if pts.is_empty() {
        return out;
    }
    if pts.iter().all(|&p| inside(p)) {
        out.push(pts.to_vec());
        return out;
    }
    let mut cur: Vec<(f64, f64)> = Vec::new();
    if inside(pts[0]) {
        cur.push(pts[0]);
    }
    let flush = |cur: &mut Vec<(f64, f64)>, out: &mut Vec<Vec<(f64, f64)>>| {
        if !cur.is_empty() {
            out.push(std::mem::take(cur));
        }
    };
    for w in pts.windows(2) {
        let (p, q) = (w[0], w[1]);
        if inside(p) && inside(q) {
            cur.push(q);
            continue;
        }
        match clip_segment(p, q) {
            None => flush(&mut cur, &mut out),
            Some((t0, t1)) => {
                if t0 > 0.0 {
                    flush(&mut cur, &mut out);
                    cur.push(lerp(p, q, t0));
                } else if cur.is_empty() {
                    cur.push(p);
                }
                cur.push(if t1 >= 1.0 { q } else { lerp(p, q, t1) });
                if t1 < 1.0 {
                    flush(&mut cur, &mut out);
                }
            }
        }
    }
    flush(&mut cur, &mut out);
    out
}

/// Splits a polyline (normalised coordinates) at hairpin turns, for thick lines.
///
/// plotters rasterises lines wider than 1 px by turning the whole path into one polygon with
/// mitred joins, and at a near-reversal (which min/max decimation produces all the time) the
/// inner mitre point shoots far beyond the segments. Cutting the path at every turn sharper than
/// 120° (measured on the pixel grid the path will land on) avoids that; the pieces share the
/// turning point, so the line stays continuous.
pub(crate) fn split_sharp_turns(piece: &[(f64, f64)], pw: u32, ph: u32) -> Vec<Vec<(f64, f64)>> {
    if piece.len() < 3 {
        return vec![piece.to_vec()];
    }
    let (sx, sy) = (pw as f64, ph as f64);
    // Pixel position as plotters computes it (floor for x; y grows downwards).
    let px = |p: (f64, f64)| ((p.0 * sx + 1e-3).floor() as i64, (-(p.1 * sy) - 1e-3).ceil() as i64);
    let mut out = Vec::new();
    let mut cur = vec![piece[0]];
    // Last two distinct pixel positions on the current piece.
    let mut prev: Option<(i64, i64)> = None;
    let mut last = px(piece[0]);
    for &p in &piece[1..] {
        let q = px(p);
        if q == last {
            cur.push(p);
            continue;
        }
        if let Some(a) = prev {
            let (u, v) = ((last.0 - a.0) as f64, (last.1 - a.1) as f64);
            let (w, z) = ((q.0 - last.0) as f64, (q.1 - last.1) as f64);
            if u * w + v * z < -0.5 * u.hypot(v) * w.hypot(z) {
                let joint = *cur.last().unwrap_or(&p);
                out.push(std::mem::take(&mut cur));
                cur.push(joint);
            }
        }
        cur.push(p);
        prev = Some(last);
        last = q;
    }
    if cur.len() >= 2 || out.is_empty() {
        out.push(cur);
    }
    out
}

/// Drops points (normalised coordinates) that land on an already used cell of a
/// `cols × rows` grid; for scatter series, where order does not matter.
pub(crate) fn dedup_cells(pts: &[(f64, f64)], cols: usize, rows: usize) -> Vec<(f64, f64)> {
    let (c, r) = (cols.max(1) as f64, rows.max(1) as f64);
    let mut seen = HashSet::new();
    pts.iter().copied().filter(|p| seen.insert((column_of(p.0, c), column_of(p.1, r)))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_min_max_per_column_and_endpoints() {
        // 10 columns over [0, 100), 10 points per column, with a spike in column 3.
        let x: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let mut y: Vec<f64> = x.iter().map(|v| (v * 0.1).sin()).collect();
        y[37] = 50.0;
        y[62] = -40.0;
        let d = decimate_min_max(&x, &y, (0.0, 100.0), 10);
        assert!(d.len() <= 2 * 10 + 2, "{}", d.len());
        assert_eq!(d.first(), Some(&(0.0, y[0])));
        assert_eq!(d.last(), Some(&(99.0, y[99])));
        assert!(d.contains(&(37.0, 50.0)));
        assert!(d.contains(&(62.0, -40.0)));
        for c in 0..10 {
            let col: Vec<f64> = (c * 10..c * 10 + 10).map(|i| y[i]).collect();
            let lo = col.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = col.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let kept: Vec<f64> = d.iter().filter(|p| p.0 >= (c * 10) as f64 && p.0 < (c * 10 + 10) as f64).map(|p| p.1).collect();
            assert!(kept.contains(&lo) && kept.contains(&hi), "column {c}");
        }
        // Order is preserved.
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn decimation_drops_non_finite_and_keeps_short_input() {
        let x = [0.0, 1.0, f64::NAN, 3.0];
        let y = [1.0, f64::INFINITY, 2.0, 3.0];
        assert_eq!(decimate_min_max(&x, &y, (0.0, 3.0), 100), vec![(0.0, 1.0), (3.0, 3.0)]);
        assert!(decimate_min_max(&[], &[], (0.0, 1.0), 10).is_empty());
        assert_eq!(decimate_min_max(&[2.0], &[5.0], (f64::NAN, 1.0), 0), vec![(2.0, 5.0)]);
    }

    #[test]
    fn decimation_bounds_long_series() {
        let n = 100_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> = x.iter().map(|t| (t * 7.0).sin() + 0.1 * (t * 1000.0).sin()).collect();
        let d = decimate_min_max(&x, &y, (f64::NAN, f64::NAN), 800);
        assert!(d.len() <= 1602, "{}", d.len());
        let max = y.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let min = y.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(d.iter().any(|p| p.1 == max) && d.iter().any(|p| p.1 == min));
        // Constant x: everything in one column.
        let d = decimate_min_max(&vec![1.0; 1000], &y[..1000], (1.0, 1.0), 10);
        assert!(d.len() <= 4);
    }

    #[test]
    fn clipping_cuts_at_the_window() {
        // Inside → outside (right) → inside again.
        let pts = [(0.5, 0.5), (1.5, 0.5), (0.5, 0.25)];
        let pieces = clip_polyline(&pts);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.5, 0.5), (1.0, 0.5)]);
        assert_eq!(pieces[1][1], (0.5, 0.25));
        assert!((pieces[1][0].0 - 1.0).abs() < 1e-12);
        // Entirely outside, crossing the window.
        let pieces = clip_polyline(&[(-1.0, 0.5), (2.0, 0.5)]);
        assert_eq!(pieces, vec![vec![(0.0, 0.5), (1.0, 0.5)]]);
        // Entirely outside, not crossing.
        assert!(clip_polyline(&[(-1.0, 2.0), (2.0, 3.0)]).is_empty());
        // A single inside point stays.
        assert_eq!(clip_polyline(&[(0.2, 0.3)]), vec![vec![(0.2, 0.3)]]);
    }

    #[test]
    fn hairpins_split_thick_lines() {
        // Up, then straight back down (a decimated spike), then on to the right.
        let pts = [(0.0, 0.0), (0.1, 0.9), (0.1, 0.1), (0.9, 0.2)];
        let parts = split_sharp_turns(&pts, 100, 100);
        assert_eq!(parts.len(), 2, "{parts:?}");
        assert_eq!(parts[0], vec![(0.0, 0.0), (0.1, 0.9)]);
        assert_eq!(parts[1], vec![(0.1, 0.9), (0.1, 0.1), (0.9, 0.2)]);
        // A gentle curve is left alone.
        let smooth: Vec<(f64, f64)> = (0..50).map(|i| (i as f64 / 50.0, (i as f64 / 8.0).sin() / 2.0 + 0.5)).collect();
        assert_eq!(split_sharp_turns(&smooth, 500, 300).len(), 1);
    }

    #[test]
    fn dedup_keeps_one_point_per_cell() {
        let pts = [(0.01, 0.01), (0.02, 0.02), (0.9, 0.9)];
        assert_eq!(dedup_cells(&pts, 10, 10), vec![(0.01, 0.01), (0.9, 0.9)]);
    }
}
