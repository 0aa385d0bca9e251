//! What the numbers say when the header does not: a time that rises by a steady step, an angle
//! that swings through zero, an (x, y) track whose points stay at one distance from a pivot, a
//! radius that hardly changes, uncertainties that are small and positive; and the unit of integer
//! time stamps from their step.
//!
//! Everything here works on a bounded profile of the data (the first [`PROFILE_ROWS`] rows), except
//! the circle fit, which is linear in the number of points it is given.

use serde::{Deserialize, Serialize};

use super::TimeUnit;

use crate::trig;

/// Data rows profiled for the content decisions.
pub(crate) const PROFILE_ROWS: usize = 20_000;
/// Columns profiled (a wide multi-track file is decided by its first columns).
pub(crate) const PROFILE_COLS: usize = 64;
/// Columns tried pairwise as an (x, y) track.
const TRACK_COLS: usize = 8;

/// Sampling a pendulum plausibly: 1 Hz to 10 kHz.
const RATE_MIN_HZ: f64 = 1.0;
const RATE_MAX_HZ: f64 = 10_000.0;
/// The most common rate (video 30–240 fps, sensors 100–1000 Hz): ties go to the unit nearer it.
const RATE_TYPICAL_HZ: f64 = 100.0;
/// A record shorter than this (s) is not a swing record.
const DURATION_MIN_S: f64 = 0.5;
/// Nor one longer than a day (s).
const DURATION_MAX_S: f64 = 86_400.0;

/// A track is on a circle when the RMS of (distance − radius) is at most this fraction of the radius.
pub(crate) const CIRCLE_MAX_SCATTER: f64 = 0.05;
/// …and the pivot is located to within this fraction of the radius (one standard error).
pub(crate) const CIRCLE_MAX_CENTRE_SE: f64 = 0.05;
/// …and the arc spans at least this many degrees.
pub(crate) const CIRCLE_MIN_SPAN_DEG: f64 = 3.0;

/// A column's values over the profiled rows (finite values only; missing cells are NaN).
#[derive(Clone, Debug, Default)]
pub(crate) struct Stats {
    /// Finite values.
    pub n: usize,
    pub min: f64,
    pub max: f64,
    pub mean: f64,
    /// Standard deviation about the mean.
    pub sd: f64,
    /// Sign changes between consecutive non-zero values (a swinging angle crosses zero twice a cycle).
    pub zero_crossings: usize,
    /// Median step between consecutive finite values, when the column rises by a steady step
    /// (at least 99 % of steps positive, at least 80 % within half to one and a half of the median).
    pub steady_step: Option<f64>,
    /// Every finite value is a whole number.
    pub integers: bool,
    /// Median positive step between consecutive finite values.
    pub median_step: Option<f64>,
    /// Last minus first finite value.
    pub span: f64,
}

impl Stats {
    /// Varies at all (not empty, not constant).
    pub fn live(&self) -> bool {
        self.n >= 2 && self.sd > 0.0
    }
    /// Swings through zero at least twice a cycle for two cycles, with values an angle can take.
    pub fn swings(&self) -> bool {
        self.zero_crossings >= 4 && self.min.abs().max(self.max.abs()) <= 360.0 && self.steady_step.is_none()
    }
    /// Coefficient of variation (sd / |mean|); infinite for a zero mean.
    pub fn cv(&self) -> f64 {
        if self.mean != 0.0 { self.sd / self.mean.abs() } else { f64::INFINITY }
    }
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mid = v.len() / 2;
    Some(crate::order::kth(v, mid))
}

/// Statistics of one profiled column.
pub(crate) fn stats(values: &[f64]) -> Stats {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let n = finite.len();
    if n == 0 {
        return Stats { min: f64::NAN, max: f64::NAN, mean: f64::NAN, sd: f64::NAN, span: f64::NAN, ..Stats::default() };
    }
    let (min, max) = finite.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    // Mean and spread about the first value, then shifted: no overflow for values near f64::MAX
    // matters little here, but a NaN must never come out of finite input.
    let mean = finite.iter().map(|v| v / n as f64).sum::<f64>();
    let var = finite.iter().map(|v| ((v - mean) / n as f64) * (v - mean)).sum::<f64>();
    let sd = if var.is_finite() { var.max(0.0).sqrt() } else { f64::INFINITY };
    let mut zero_crossings = 0usize;
    let mut last_sign = 0i8;
    for &v in &finite {
        let s = if v > 0.0 {
            1
        } else if v < 0.0 {
            -1
        } else {
            0
        };
        if s != 0 {
            if last_sign != 0 && s != last_sign {
                zero_crossings += 1;
            }
            last_sign = s;
        }
    }
    let mut steps: Vec<f64> = finite.windows(2).map(|w| w.get(1).copied().unwrap_or(0.0) - w.first().copied().unwrap_or(0.0)).collect();
    let rising = steps.iter().filter(|&&s| s > 0.0).count();
    let mut positive: Vec<f64> = steps.iter().copied().filter(|&s| s > 0.0 && s.is_finite()).collect();
    let median_step = median(&mut positive);
    let steady_step = match median_step {
        Some(m) if n >= 3 && rising * 100 >= steps.len() * 99 => {
            let near = steps.iter().filter(|&&s| s >= 0.5 * m && s <= 1.5 * m).count();
            (near * 10 >= steps.len() * 8).then_some(m)
        }
        _ => None,
    };
    steps.clear();
    let integers = finite.iter().all(|v| v.fract() == 0.0);
    let span = finite.last().copied().unwrap_or(0.0) - finite.first().copied().unwrap_or(0.0);
    Stats { n, min, max, mean, sd, zero_crossings, steady_step, integers, median_step, span }
}

// ------------------------------------------------------------------------------------------------
// Integer time stamps

/// The unit read for integer time stamps without a unit, and the sampling it implies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TimeGuess {
    pub unit: TimeUnit,
    /// Median step in the file's numbers.
    pub step: f64,
    pub rate_hz: f64,
    /// Duration of the profiled rows, s (a lower bound for a long file).
    pub duration_s: f64,
}

/// For a time column without a unit holding whole numbers that step by at least 1: the unit among
/// s, ms and µs for which the sampling rate is plausible for a pendulum (1 Hz–10 kHz) and the
/// record lasts 0.5 s to a day; of several, the one whose rate is nearest 100 Hz (in ratio). So steps
/// of thousands to hundreds of thousands are µs, steps of about 1–100 are ms.
/// `None` when the rule does not apply (not integers, steps below 1, or under ten rows that no unit
/// makes plausible); `Some(Err(step))` when no unit is plausible.
pub(crate) fn integer_time_unit(s: &Stats) -> Option<Result<TimeGuess, f64>> {
    let step = s.median_step?;
    if !s.integers || step < 1.0 || s.n < 2 {
        return None;
    }
    let guesses = [TimeUnit::S, TimeUnit::Ms, TimeUnit::Us].map(|unit| {
        let f = unit.factor();
        TimeGuess { unit, step, rate_hz: 1.0 / (step * f), duration_s: s.span * f }
    });
    let plausible =
        |g: &TimeGuess| (RATE_MIN_HZ * 0.999..=RATE_MAX_HZ * 1.001).contains(&g.rate_hz) && (DURATION_MIN_S..=DURATION_MAX_S).contains(&g.duration_s);
    let best = guesses.iter().filter(|g| plausible(g)).min_by(|a, b| {
        let da = (a.rate_hz / RATE_TYPICAL_HZ).log10().abs();
        let db = (b.rate_hz / RATE_TYPICAL_HZ).log10().abs();
        da.total_cmp(&db)
    });
    match best {
        Some(g) => Some(Ok(*g)),
        // A handful of rows says too little to refuse: seconds, as for any time without a unit.
        None if s.n < MIN_ROWS_TO_JUDGE => None,
        None => Some(Err(step)),
    }
}

/// Fewer rows than this are read as seconds when no unit is plausible, rather than refused.
const MIN_ROWS_TO_JUDGE: usize = 10;

// ------------------------------------------------------------------------------------------------
// Circle fit

/// The circle an (x, y) track lies on: the pivot found from the track. Lengths in the track's units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CircleFit {
    /// Centre (the pivot), in the track's units.
    pub centre: (f64, f64),
    /// Radius (pivot to bob), in the track's units.
    pub radius: f64,
    /// RMS of (distance from the centre − radius), in the track's units.
    pub rms: f64,
    /// Standard error of the centre (√(σx² + σy²)), in the track's units.
    pub centre_se: f64,
    /// Angle the track spans about the centre, degrees.
    pub span_deg: f64,
    /// Points fitted.
    pub points: usize,
    /// The bob is above the centre on average: the y axis points down (image coordinates).
    pub y_down: bool,
}

impl CircleFit {
    /// Whether the track is a pendulum's arc about one pivot; `Err` says why not, in words.
    pub(crate) fn judge(&self) -> Result<(), String> {
        let pct = |v: f64| format!("{} %", sig(100.0 * v / self.radius));
        if self.rms > CIRCLE_MAX_SCATTER * self.radius {
            return Err(format!(
                "the points do not lie on a circle: the best circle has radius {} and the distances from its centre scatter by {} RMS ({} of the radius, more than {} %)",
                sig(self.radius),
                sig(self.rms),
                pct(self.rms),
                100.0 * CIRCLE_MAX_SCATTER
            ));
        }
        if self.span_deg < CIRCLE_MIN_SPAN_DEG || self.centre_se > CIRCLE_MAX_CENTRE_SE * self.radius {
            return Err(format!(
                "the arc is too short or too noisy to locate the pivot: it spans {:.1}° and the centre is uncertain by ±{} ({} of the radius {})",
                self.span_deg,
                sig(self.centre_se),
                pct(self.centre_se),
                sig(self.radius)
            ));
        }
        Ok(())
    }
}

/// Four significant digits, for messages.
pub(crate) fn sig(x: f64) -> String {
    significant(x, 4, 1e-3, 1e6)
}

/// `digits` significant digits: fixed point for lo ≤ |x| < hi, else exponential.
pub(crate) fn significant(x: f64, digits: i32, lo: f64, hi: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if !(lo..hi).contains(&x.abs()) {
        let e = (digits - 1).max(0) as usize;
        return format!("{x:.e$e}");
    }
    let places = (digits - 1 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    format!("{x:.places$}")
}

/// Solves a symmetric 3×3 system; `None` when singular. Also returns the inverse.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<([f64; 3], [[f64; 3]; 3])> {
    let [[a00, a01, a02], [a10, a11, a12], [a20, a21, a22]] = a;
    let c00 = a11 * a22 - a12 * a21;
    let c01 = a12 * a20 - a10 * a22;
    let c02 = a10 * a21 - a11 * a20;
    let det = a00 * c00 + a01 * c01 + a02 * c02;
    let scale = a00.abs().max(a11.abs()).max(a22.abs());
    if !det.is_finite() || det.abs() <= 1e-14 * scale * scale * scale {
        return None;
    }
    let inv = [
        [c00 / det, (a02 * a21 - a01 * a22) / det, (a01 * a12 - a02 * a11) / det],
        [c01 / det, (a00 * a22 - a02 * a20) / det, (a02 * a10 - a00 * a12) / det],
        [c02 / det, (a01 * a20 - a00 * a21) / det, (a00 * a11 - a01 * a10) / det],
    ];
    let x = [0, 1, 2].map(|i| inv[i][0] * b[0] + inv[i][1] * b[1] + inv[i][2] * b[2]);
    x.iter().all(|v| v.is_finite()).then_some((x, inv))
}

/// Fits the circle the points (x, y) lie on: Kåsa's algebraic least squares for a start, then
/// Gauss–Newton iterations of the geometric fit (minimising Σ (distance − radius)²). Non-finite
/// points are ignored. `Err` says why no circle could be fitted.
pub fn fit_circle(xs: &[f64], ys: &[f64]) -> Result<CircleFit, String> {
    let pts: Vec<(f64, f64)> = xs.iter().zip(ys).map(|(&x, &y)| (x, y)).filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
    let n = pts.len();
    if n < 5 {
        return Err(format!("only {n} points, at least 5 are needed"));
    }
    let nf = n as f64;
    let (mx, my) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x / nf, b + y / nf));
    let sx = (pts.iter().map(|(x, _)| (x - mx).powi(2) / nf).sum::<f64>()).sqrt();
    let sy = (pts.iter().map(|(_, y)| (y - my).powi(2) / nf).sum::<f64>()).sqrt();
    let scale = sx.max(sy);
    if !(scale > 0.0 && scale.is_finite() && mx.is_finite() && my.is_finite()) {
        return Err("the points do not move (or are too large to fit)".to_owned());
    }
    // Centred and scaled coordinates: the fit is done in units of the track's spread.
    let uv: Vec<(f64, f64)> = pts.iter().map(|(x, y)| ((x - mx) / scale, (y - my) / scale)).collect();
    let (mut suu, mut suv, mut svv, mut suuu, mut svvv, mut suvv, mut svuu) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for &(u, v) in &uv {
        suu += u * u;
        suv += u * v;
        svv += v * v;
        suuu += u * u * u;
        svvv += v * v * v;
        suvv += u * v * v;
        svuu += v * u * u;
    }
    let det = suu * svv - suv * suv;
    if det.abs() <= 1e-10 * suu * svv {
        return Err("the points lie on a straight line".to_owned());
    }
    let (b1, b2) = (0.5 * (suuu + suvv), 0.5 * (svvv + svuu));
    let mut a = (svv * b1 - suv * b2) / det;
    let mut b = (suu * b2 - suv * b1) / det;
    let mut r = (a * a + b * b + (suu + svv) / nf).sqrt();
    // Gauss–Newton on r_i = |p_i − c| − R.
    let mut inv = [[0.0; 3]; 3];
    let mut ok = false;
    for _ in 0..20 {
        let mut jtj = [[0.0; 3]; 3];
        let mut jtr = [0.0; 3];
        for &(u, v) in &uv {
            let (dx, dy) = (u - a, v - b);
            let d = dx.hypot(dy);
            if d == 0.0 {
                continue;
            }
            let j = [-dx / d, -dy / d, -1.0];
            let res = d - r;
            for p in 0..3 {
                jtr[p] += j[p] * res;
                for q in 0..3 {
                    jtj[p][q] += j[p] * j[q];
                }
            }
        }
        let Some((delta, i)) = solve3(jtj, [-jtr[0], -jtr[1], -jtr[2]]) else {
            break;
        };
        inv = i;
        ok = true;
        a += delta[0];
        b += delta[1];
        r += delta[2];
        if delta.iter().map(|d| d.abs()).fold(0.0, f64::max) < 1e-13 * (1.0 + r.abs()) {
            break;
        }
    }
    if !ok || !(r.is_finite() && r > 0.0 && a.is_finite() && b.is_finite()) {
        return Err("no circle fits the points".to_owned());
    }
    let res: Vec<f64> = uv.iter().map(|&(u, v)| (u - a).hypot(v - b) - r).collect();
    let ss: f64 = res.iter().map(|e| e * e).sum();
    let rms = (ss / nf).sqrt();
    let sigma2 = ss / (nf - 3.0).max(1.0);
    let centre_se = (sigma2 * (inv[0][0] + inv[1][1])).max(0.0).sqrt();
    let y_down = uv.iter().map(|&(_, v)| v - b).sum::<f64>() > 0.0;
    // Span: angles about the centre relative to the mean direction.
    let ang: Vec<f64> = uv.iter().map(|&(u, v)| (u - a).atan2(v - b)).collect();
    let (s, c) = ang.iter().fold((0.0, 0.0), |(s, c), &t| (s + trig::sin(t), c + trig::cos(t)));
    let mid = s.atan2(c);
    let dev = |t: f64| {
        let d = t - mid;
        trig::sin(d).atan2(trig::cos(d))
    };
    let (lo, hi) = ang.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &t| (lo.min(dev(t)), hi.max(dev(t))));
    Ok(CircleFit {
        centre: (mx + a * scale, my + b * scale),
        radius: r * scale,
        rms: rms * scale,
        centre_se: centre_se * scale,
        span_deg: (hi - lo).to_degrees(),
        points: n,
        y_down,
    })
}

// ------------------------------------------------------------------------------------------------
// Roles of unnamed or misnamed columns

/// What the content says about the columns left after the time.
#[derive(Clone, Debug)]
pub(crate) enum Decision {
    Angle(usize),
    Track {
        x: usize,
        y: usize,
    },
    /// Nothing unambiguous; the columns that could be the angle (or a track), best first.
    Unclear(Vec<usize>),
}

/// How a column left out was understood, for the notes.
fn role_of(s: &Stats, angle_amp: f64) -> Option<&'static str> {
    if !s.live() && s.n > 0 {
        return Some("constant");
    }
    if s.n == 0 {
        return Some("empty");
    }
    if s.min >= 0.0 && s.max <= 0.2 * angle_amp {
        return Some("small, positive and not oscillating: an uncertainty");
    }
    if s.min > 0.0 && s.cv() < 0.05 {
        return Some("hardly changes: a radius, not an angle");
    }
    None
}

/// Decides the angle among `cands` (column indices, the time excluded) from their content:
/// first two columns whose points stay at one distance from a point (an (x, y) track, the circle
/// fit judged as in [`CircleFit::judge`]); else the one column that swings through zero, the rest
/// being uncertainties (small, positive, not oscillating) or a radius (hardly changes). `name`
/// gives a column's display name; notes say what was decided and why.
pub(crate) fn decide(cands: &[usize], stats: &[Stats], profile: &[Vec<f64>], name: &dyn Fn(usize) -> String, notes: &mut Vec<String>) -> Decision {
    let get = |j: usize| stats.get(j);
    let live: Vec<usize> = cands.iter().copied().filter(|&j| get(j).is_some_and(Stats::live)).collect();
    // A track: two live columns on a circle.
    let tried: Vec<usize> = live.iter().copied().take(TRACK_COLS).collect();
    let mut best: Option<(usize, usize, CircleFit)> = None;
    for (i, &x) in tried.iter().enumerate() {
        for &y in tried.iter().skip(i + 1) {
            let (Some(px), Some(py)) = (profile.get(x), profile.get(y)) else { continue };
            if let Ok(f) = fit_circle(px, py)
                && f.judge().is_ok()
                && best.as_ref().is_none_or(|b| f.rms / f.radius < b.2.rms / b.2.radius)
            {
                best = Some((x, y, f));
            }
        }
    }
    if let Some((x, y, f)) = best {
        notes.push(format!(
            "columns '{}' and '{}' are an (x, y) track: their points stay at one distance ({} ± {} RMS) from a point; set angle_column (--angle-column) to read an angle column instead",
            name(x),
            name(y),
            sig(f.radius),
            sig(f.rms)
        ));
        return Decision::Track { x, y };
    }
    let swinging: Vec<usize> = live.iter().copied().filter(|&j| get(j).is_some_and(Stats::swings)).collect();
    if let [a] = swinging.as_slice() {
        let a = *a;
        let amp = get(a).map_or(0.0, |s| s.min.abs().max(s.max.abs()));
        let mut others = Vec::new();
        for &j in cands.iter().filter(|&&j| j != a) {
            match get(j).and_then(|s| role_of(s, amp)) {
                Some(role) => others.push(format!("'{}' {role}", name(j))),
                None => return Decision::Unclear(std::iter::once(a).chain(live.iter().copied().filter(|&k| k != a)).collect()),
            }
        }
        let mut n = format!("angle from '{}': it swings through zero ({} sign changes)", name(a), get(a).map_or(0, |s| s.zero_crossings));
        if !others.is_empty() {
            n.push_str(&format!("; not read: {}", others.join("; ")));
        }
        n.push_str("; set angle_column (--angle-column) to choose another");
        notes.push(n);
        return Decision::Angle(a);
    }
    let mut unclear = swinging.clone();
    unclear.extend(live.iter().copied().filter(|j| !swinging.contains(j)));
    Decision::Unclear(unclear)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_through_noisy_arc() {
        let (cx, cy, r) = (3.0, 10.0, 2.5);
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for i in 0..400 {
            let th = 0.6 * (i as f64 * 0.05).sin();
            let e = 0.002 * ((i * 7919 % 97) as f64 / 97.0 - 0.5);
            xs.push(cx + (r + e) * th.sin());
            ys.push(cy - (r + e) * th.cos());
        }
        let f = fit_circle(&xs, &ys).unwrap();
        assert!((f.centre.0 - cx).abs() < 1e-3 && (f.centre.1 - cy).abs() < 1e-3, "{f:?}");
        assert!((f.radius - r).abs() < 1e-3 && f.rms < 1e-3 && !f.y_down, "{f:?}");
        assert!((f.span_deg - 2.0 * 0.6f64.to_degrees()).abs() < 0.5, "{f:?}");
        assert!(f.judge().is_ok());
        // A line and a cloud.
        assert!(fit_circle(&[0.0, 1.0, 2.0, 3.0, 4.0], &[1.0, 1.0, 1.0, 1.0, 1.0]).is_err());
        let cloud: Vec<f64> = (0..50).map(|i| ((i * 37 % 11) as f64).sin()).collect();
        let cloud2: Vec<f64> = (0..50).map(|i| ((i * 53 % 13) as f64).cos()).collect();
        assert!(fit_circle(&cloud, &cloud2).is_ok_and(|f| f.judge().is_err()));
        // Huge values: an answer or an error, never a panic or a NaN centre.
        if let Ok(f) = fit_circle(&[f64::MAX, -f64::MAX, 0.0, 1.0, 2.0], &[0.0, 1.0, f64::MAX, 3.0, -f64::MAX]) {
            assert!(f.centre.0.is_finite() && f.radius.is_finite());
        }
    }

    #[test]
    fn integer_steps_to_units() {
        let guess = |step: f64, n: usize| {
            let v: Vec<f64> = (0..n).map(|i| i as f64 * step).collect();
            integer_time_unit(&stats(&v)).map(|r| r.map(|g| g.unit))
        };
        assert_eq!(guess(5000.0, 1000), Some(Ok(TimeUnit::Us)));
        assert_eq!(guess(1000.0, 1000), Some(Ok(TimeUnit::Us)));
        assert_eq!(guess(200_000.0, 100), Some(Ok(TimeUnit::Us)));
        assert_eq!(guess(10.0, 1000), Some(Ok(TimeUnit::Ms)));
        assert_eq!(guess(1.0, 5000), Some(Ok(TimeUnit::Ms)));
        assert_eq!(guess(100.0, 1000), Some(Ok(TimeUnit::Ms)));
        // Few rows stepping by 1: seconds (as ms the record would last a few milliseconds).
        assert_eq!(guess(1.0, 3), Some(Ok(TimeUnit::S)));
        assert_eq!(guess(1e9, 10), Some(Err(1e9)));
        assert_eq!(guess(1e9, 9), None, "too few rows to refuse");
        assert_eq!(integer_time_unit(&stats(&[0.0, 0.5, 1.0])), None);
    }

    #[test]
    fn stats_of_columns() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.083 + if i % 3 == 0 { 0.001 } else { 0.0 }).collect();
        assert!(stats(&t).steady_step.is_some());
        let phi: Vec<f64> = (0..100).map(|i| (i as f64 * 0.3).sin()).collect();
        let s = stats(&phi);
        assert!(s.swings() && s.steady_step.is_none());
        let s = stats(&[f64::NAN, f64::NAN]);
        assert!(!s.live() && s.n == 0);
        assert!(stats(&[1.0, 1.0, 1.0]).steady_step.is_none());
    }
}
