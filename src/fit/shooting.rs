//! Multiple shooting (issue 14 §1): the record cut into segments of a few periods, each started
//! from its own state (φ_k, φ̇_k), the model's parameters shared by all of them, and continuity
//! held by the fit: the end state of each segment must meet the next one's start.
//!
//! Why: the residual of an oscillation is periodic in its phase, so a fit that integrates the
//! whole record from one start state (single shooting) has a local minimum a cycle away for every
//! cycle of a long record ([`super::robust`]). A segment a few periods long has none nearby: each
//! segment's start is measured from the data around it, so no segment drifts by more than its
//! 1.5 periods times the model's period error (under half a period while that error is below about
//! a third; the tests go to 22 %), and the fit pulls the parameters towards the values
//! that join the segments up. At the solution the defects are far below the noise, the segments
//! are one trajectory, and a last single-shooting fit from segment 0's state polishes it into an
//! ordinary [`Fit`] (same unknowns, same RSS, same uncertainties as any other fit).
//!
//! In the diagnosis this is the reference the growing windows are checked against
//! (`pendulum diagnose FILE --audit-shooting`, [`crate::diagnose::audit`]): for every hypothesis, does
//! the diagnosis' fit reach the optimum multiple shooting reaches from the data's own states?
//!
//! The segments' Jacobian is block-sparse: a segment's residuals depend on the shared
//! parameters, its own start state, and (its continuity rows) the next start. So a Jacobian costs
//! each segment one simulation per shared parameter and two for its state, about (p + 2) whole
//! records, as single shooting's does; the normal equations are dense in (p + 2S) unknowns
//! (S ≤ [`MAX_SEGMENTS`]), which a dense Cholesky solves in 13 ms at 380 unknowns and 45 ms at
//! 600 (a review's measurement), up to 12 times an iteration: a tenth of the simulations' time on
//! the longest records. Written here (not with a sparse solver crate): the block structure is only
//! used to skip simulations, and a banded solve would be the next step if the algebra ever
//! mattered.
//!
//! Restrictions, each an error that says so: the start state must be among the unknowns
//! (φ0, φ̇0 are segment 0's state); a conical swing's camera turn is carried from the start of a
//! run, which a segment cannot restart; a flow that varies in time would restart at each
//! segment's start (a steady one is allowed; the diagnosis' fits are in still air).

use super::lm::{LmOptions, Search, cholesky_solve, iterate};
use super::{Coords, Fit, FitError, Free, Prepared, Setup, fit_with};
use crate::model::{Effect, Flow, Initial, Observable};
use crate::par::par_map;
use crate::sim::sensor_term_slope;

/// A segment's length, in periods.
pub const SEGMENT_PERIODS: f64 = 1.5;
/// At most this many segments (longer segments on a record of more than 1.5 × this many, 450,
/// periods).
pub const MAX_SEGMENTS: usize = 300;
/// Each segment holds at least this many samples.
const MIN_SEGMENT_SAMPLES: usize = 12;
/// Weight of a continuity defect against a sample's residual: a defect of one noise σ costs as
/// much as this squared many samples σ off, so at the solution the defects are a small fraction
/// of σ and the joined segments are one trajectory.
const CONTINUITY_WEIGHT: f64 = 30.0;

/// A multiple-shooting fit.
#[derive(Clone, Debug)]
pub struct Shot {
    /// The single-shooting fit polished from the joined segments (an ordinary fit of `free`).
    pub fit: Fit,
    /// The segments the record was cut into.
    pub segments: usize,
    /// Iterations of the joint fit.
    pub iterations: usize,
    /// The data's residual sum of squares at the joint fit's solution (before the polish).
    pub shooting_rss: f64,
    /// The largest continuity defect in φ at the joint fit's solution, rad.
    pub max_defect_rad: f64,
    /// True when a tolerance (not the iteration limit, nor twelve rejected trials) ended the joint
    /// fit.
    pub converged: bool,
}

/// A differenced column of one segment: the unknown, its data rows, its end state (φ, φ̇).
type Column = (usize, Vec<f64>, (f64, f64));

/// Where everything sits in the joint fit.
struct Layout<'a> {
    data: &'a Prepared,
    start: &'a Setup,
    free: &'a [Free],
    scales: Vec<(f64, f64, f64)>,
    coords: Coords,
    /// First sample of each segment, and `n` at the end.
    bounds: Vec<usize>,
    /// Positions of φ0 and φ̇0 in `free`.
    i_phi: usize,
    i_omega: usize,
    /// Positions in `free` of the unknowns a simulation must difference (not the start state,
    /// not a sensor term).
    motion: Vec<usize>,
    /// The sensor's own terms among the unknowns (position in `free`, the term, its scale):
    /// known slopes, no simulation (residual = data − model − sensor).
    sensor: Vec<(usize, Effect, f64)>,
    rtol: f64,
    /// Continuity rows' units: a rate record's residuals are rad/s, so its φ defect is scaled by
    /// ω (and φ̇'s by 1); an angle record's φ̇ defect is scaled by 1/ω.
    omega_s: f64,
}

/// One segment simulated: its data residuals and its end state (φ, φ̇).
struct Leg {
    r: Vec<f64>,
    end: (f64, f64),
}

impl Layout<'_> {
    fn p(&self) -> usize {
        self.free.len()
    }

    fn segments(&self) -> usize {
        self.bounds.len() - 1
    }

    fn unknowns(&self) -> usize {
        self.p() + 2 * (self.segments() - 1)
    }

    /// The columns of segment `k`'s start state.
    fn state_cols(&self, k: usize) -> (usize, usize) {
        if k == 0 { (self.i_phi, self.i_omega) } else { (self.p() + 2 * (k - 1), self.p() + 2 * (k - 1) + 1) }
    }

    /// The model (and segment 0's state) at `x`.
    fn setup_of(&self, x: &[f64]) -> Setup {
        self.coords.build(self.start, self.free, &self.scales, &x[..self.p()])
    }

    /// What the sensor adds at sample `i` (the setup's offset, drift from the model's start, or a
    /// gyroscope's bias), so that segments run without it and continuity is the motion's.
    fn sensor_at(&self, s: &Setup, i: usize) -> f64 {
        let fx = &s.params.effects;
        match self.data.observable {
            Observable::Angle => fx.angle_offset_rad + fx.zero_drift_rad_s * (self.data.t_s[i] - s.t0_s),
            Observable::AngularVelocity => fx.gyro_bias_rad_s,
        }
    }

    /// The weights of the continuity rows of φ and φ̇ (residual units per rad and per rad/s).
    fn continuity_weights(&self) -> (f64, f64) {
        match self.data.observable {
            Observable::Angle => (CONTINUITY_WEIGHT, CONTINUITY_WEIGHT / self.omega_s),
            Observable::AngularVelocity => (CONTINUITY_WEIGHT * self.omega_s, CONTINUITY_WEIGHT),
        }
    }

    /// Segment `k` of model `s` started from the state at `x`'s columns for it.
    fn leg(&self, s: &Setup, x: &[f64], k: usize) -> Option<Leg> {
        let (a, b) = (self.bounds[k], self.bounds[k + 1]);
        let (cp, cw) = self.state_cols(k);
        let mut seg = s.clone();
        let fx = &mut seg.params.effects;
        (fx.angle_offset_rad, fx.zero_drift_rad_s, fx.gyro_bias_rad_s) = (0.0, 0.0, 0.0);
        seg.init = Initial { phi_rad: x[cp] * self.scales[self.i_phi].0, omega_rad_s: x[cw] * self.scales[self.i_omega].0 };
        // Segment 0 starts where the model does (the first sample can lie after it).
        seg.t0_s = if k == 0 { s.t0_s } else { self.data.t_s[a] };
        // Up to the next segment's first sample, where continuity is measured.
        let last = if k + 1 < self.segments() { b } else { b - 1 };
        let got = self.data.simulate(&seg, &self.data.t_s[a..=last], self.rtol).ok()?;
        let model = match self.data.observable {
            Observable::Angle => &got.phi_rad,
            Observable::AngularVelocity => &got.omega_rad_s,
        };
        let observed = self.data.observed();
        let r = (a..b).map(|i| observed[i] - model[i - a] - self.sensor_at(s, i)).collect();
        let j = last - a;
        Some(Leg { r, end: (got.phi_rad[j], got.omega_rad_s[j]) })
    }

    /// Every segment at `x`.
    fn legs(&self, x: &[f64]) -> Option<Vec<Leg>> {
        let s = self.setup_of(x);
        let ks: Vec<usize> = (0..self.segments()).collect();
        par_map(&ks, |&k| self.leg(&s, x, k)).into_iter().collect()
    }

    /// The continuity defects of `legs` at `x` (φ, φ̇), before weighting.
    fn defects(&self, x: &[f64], legs: &[Leg]) -> Vec<(f64, f64)> {
        (0..legs.len() - 1)
            .map(|k| {
                let (cp, cw) = self.state_cols(k + 1);
                (legs[k].end.0 - x[cp] * self.scales[self.i_phi].0, legs[k].end.1 - x[cw] * self.scales[self.i_omega].0)
            })
            .collect()
    }

    /// ½ of the weighted sum of squares: data and continuity.
    fn cost(&self, x: &[f64], legs: &[Leg]) -> f64 {
        let (wp, ww) = self.continuity_weights();
        let data: f64 = legs.iter().flat_map(|l| &l.r).map(|r| r * r).sum();
        let cont: f64 = self.defects(x, legs).iter().map(|(p, w)| (wp * p).powi(2) + (ww * w).powi(2)).sum();
        0.5 * (data + cont)
    }

    /// JᵀJ and Jᵀr of the joint residuals at `x` (whose segments are `legs`), by forward
    /// differences segment by segment; `None` where a differenced segment cannot be simulated.
    fn normal_equations(&self, x: &[f64], legs: &[Leg], opts: &LmOptions, hi: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
        let (p, m) = (self.p(), self.unknowns());
        let s = self.setup_of(x);
        let (wp, ww) = self.continuity_weights();
        let defects = self.defects(x, legs);
        let ks: Vec<usize> = (0..self.segments()).collect();
        // Per segment: the differenced columns (index, data column, end-state column).
        let blocks = par_map(&ks, |&k| -> Option<Vec<Column>> {
            let (cp, cw) = self.state_cols(k);
            let mut cols: Vec<usize> = self.motion.clone();
            cols.extend([cp, cw]);
            cols.into_iter()
                .map(|c| {
                    let h = if x[c] + opts.fd_step <= hi[c] { opts.fd_step } else { -opts.fd_step };
                    let mut xc = x.to_vec();
                    xc[c] += h;
                    let sc = if c < p && c != self.i_phi && c != self.i_omega { self.setup_of(&xc) } else { s.clone() };
                    let l = self.leg(&sc, &xc, k)?;
                    let col = l.r.iter().zip(&legs[k].r).map(|(a, b)| (a - b) / h).collect();
                    Some((c, col, ((l.end.0 - legs[k].end.0) / h, (l.end.1 - legs[k].end.1) / h)))
                })
                .collect()
        });
        let mut jtj = vec![0.0; m * m];
        let mut g = vec![0.0; m];
        let mut add_row = |row: &[(usize, f64)], r: f64| {
            for &(a, va) in row {
                g[a] += va * r;
                for &(b, vb) in row {
                    jtj[a * m + b] += va * vb;
                }
            }
        };
        let mut row: Vec<(usize, f64)> = Vec::with_capacity(p + 4);
        for (k, block) in blocks.into_iter().enumerate() {
            let block = block?;
            let a = self.bounds[k];
            for (i, &r) in legs[k].r.iter().enumerate() {
                row.clear();
                row.extend(block.iter().map(|(c, col, _)| (*c, col[i])));
                let t = self.data.t_s[a + i] - s.t0_s;
                row.extend(self.sensor.iter().map(|&(c, e, sc)| (c, -sc * sensor_term_slope(e, self.data.observable, t).unwrap_or(0.0))));
                add_row(&row, r);
            }
            if k + 1 < self.segments() {
                let (np, nw) = self.state_cols(k + 1);
                let (dp, dw) = defects[k];
                for (which, w, d, next, next_scale) in [(0, wp, dp, np, self.scales[self.i_phi].0), (1, ww, dw, nw, self.scales[self.i_omega].0)] {
                    row.clear();
                    row.extend(block.iter().map(|(c, _, end)| (*c, w * if which == 0 { end.0 } else { end.1 })));
                    row.push((next, -w * next_scale));
                    add_row(&row, w * d);
                }
            }
        }
        Some((jtj, g))
    }
}

/// The start state at sample `b` measured from the data: a quadratic through the samples within
/// a tenth of a period of it (at least three on each side where the record has them), its value
/// and slope, less the sensor's terms, the slope turned from the recording clock to the model's.
fn state_from_data(l: &Layout<'_>, s: &Setup, b: usize, period_s: f64) -> Initial {
    let t = &l.data.t_s;
    let tb = t[b];
    let half = 0.1 * period_s;
    let lo = t[..b].partition_point(|&x| x < tb - half).min(b.saturating_sub(3));
    let hi = (b + t[b..].partition_point(|&x| x <= tb + half)).max((b + 4).min(t.len()));
    let local = |y: &[f64]| -> (f64, f64) {
        let mut a = [0.0; 9];
        let mut v = [0.0; 3];
        for i in lo..hi {
            let d = t[i] - tb;
            let basis = [1.0, d, d * d];
            for (r, br) in basis.iter().enumerate() {
                v[r] += br * y[i];
                for (c, bc) in basis.iter().enumerate() {
                    a[r * 3 + c] += br * bc;
                }
            }
        }
        cholesky_solve(&a, &v, 3).map_or((y[b], 0.0), |c| (c[0], c[1]))
    };
    let scale = s.params.effects.time_scale;
    match l.data.observable {
        Observable::Angle => {
            let (phi, slope) = local(&l.data.phi_rad);
            Initial { phi_rad: phi - l.sensor_at(s, b), omega_rad_s: (slope - s.params.effects.zero_drift_rad_s) * scale }
        }
        Observable::AngularVelocity => {
            let (phi, _) = local(&l.data.phi_rad);
            let (rate, _) = local(&l.data.rate_rad_s);
            Initial { phi_rad: phi, omega_rad_s: rate - l.sensor_at(s, b) }
        }
    }
}

/// Fit `free` of `start` to `data` by multiple shooting over segments of [`SEGMENT_PERIODS`]
/// periods of `period_s`, each segment after the first started from the state the data show
/// there (a quadratic through the samples around it), then polish the joined solution by an ordinary fit.
pub fn fit_shooting(data: &Prepared, start: &Setup, free: &[Free], period_s: f64, opts: &LmOptions) -> Result<Shot, FitError> {
    let (Some(i_phi), Some(i_omega)) = (free.iter().position(|&f| f == Free::Phi0), free.iter().position(|&f| f == Free::Omega0)) else {
        return Err(FitError("multiple shooting fits the start state: φ0 and φ̇0 must be among the unknowns".into()));
    };
    if !matches!(start.params.flow, Flow::Still | Flow::Constant { .. }) {
        return Err(FitError(
            "multiple shooting restarts every segment at its own time zero: a flow that varies in time cannot be fitted so, only still air or a steady flow"
                .into(),
        ));
    }
    if start.params.effects.conical_swing_ratio2 != 0.0 || free.contains(&Free::Effect(Effect::ConicalSwing)) {
        return Err(FitError("multiple shooting cannot restart a conical swing's camera turn inside the record".into()));
    }
    let n = data.t_s.len();
    if !(period_s.is_finite() && period_s > 0.0) || n < 2 * MIN_SEGMENT_SAMPLES {
        return Err(FitError(format!("multiple shooting needs a period and at least {} samples", 2 * MIN_SEGMENT_SAMPLES)));
    }
    let (t0, t_last) = (data.t_s[0], data.t_s[n - 1]);
    let wanted = ((t_last - t0) / (SEGMENT_PERIODS * period_s)).ceil().clamp(1.0, MAX_SEGMENTS as f64) as usize;
    let length = (t_last - t0) / wanted as f64;
    let mut bounds = vec![0];
    for k in 1..wanted {
        let b = data.t_s.partition_point(|&t| t < t0 + k as f64 * length);
        if b >= bounds[bounds.len() - 1] + MIN_SEGMENT_SAMPLES && n - b >= MIN_SEGMENT_SAMPLES {
            bounds.push(b);
        }
    }
    bounds.push(n);
    let scales: Vec<(f64, f64, f64)> = free.iter().map(|&f| start.scale_and_bounds(f)).collect();
    let sensor: Vec<(usize, Effect, f64)> = (0..free.len())
        .filter_map(|c| match free[c] {
            Free::Effect(e) if sensor_term_slope(e, data.observable, 0.0).is_some() => Some((c, e, scales[c].0)),
            _ => None,
        })
        .collect();
    let motion = (0..free.len()).filter(|&c| c != i_phi && c != i_omega && !sensor.iter().any(|s| s.0 == c)).collect();
    let layout = Layout {
        data,
        start,
        free,
        coords: Coords::of(start, free, &scales),
        scales,
        bounds,
        i_phi,
        i_omega,
        motion,
        sensor,
        rtol: start.rtol_for(data.rtol, free),
        omega_s: std::f64::consts::TAU / period_s,
    };
    let l = &layout;
    let (p, segments) = (l.p(), l.segments());
    let mut lo: Vec<f64> = l.scales.iter().map(|s| s.1 / s.0).collect();
    let mut hi: Vec<f64> = l.scales.iter().map(|s| s.2 / s.0).collect();
    let mut x = l.coords.to_x(start, free, &l.scales);
    for k in 1..segments {
        let st = state_from_data(l, start, l.bounds[k], period_s);
        x.push(st.phi_rad / l.scales[i_phi].0);
        x.push(st.omega_rad_s / l.scales[i_omega].0);
        lo.extend([lo[i_phi], lo[i_omega]]);
        hi.extend([hi[i_phi], hi[i_omega]]);
    }
    let clamp = |x: &mut [f64]| x.iter_mut().zip(lo.iter().zip(&hi)).for_each(|(v, (a, b))| *v = v.clamp(*a, *b));
    clamp(&mut x);
    let mut legs = l.legs(&x).ok_or_else(|| FitError("multiple shooting: a segment cannot be simulated at the start values".into()))?;
    let mut c = l.cost(&x, &legs);
    let normal = |x: &[f64], legs: &Vec<Leg>| {
        l.normal_equations(x, legs, opts, &hi).ok_or_else(|| FitError("multiple shooting: a segment cannot be simulated near the current values".into()))
    };
    let trial = |xn: &[f64]| l.legs(xn).map(|ln| (l.cost(xn, &ln), ln));
    // Converged only on a tolerance: a search that stalled (twelve trials without a decrease)
    // is reported as not converged.
    let Search { iterations, converged, .. } = iterate(&mut x, &mut c, &mut legs, opts, &clamp, normal, trial)?;
    let shooting_rss: f64 = legs.iter().flat_map(|l| &l.r).map(|r| r * r).sum();
    let max_defect_rad = l.defects(&x, &legs).iter().fold(0.0f64, |a, d| a.max(d.0.abs()));
    let joined = l.setup_of(&x[..p]);
    let fit = fit_with(data, &joined, free, opts)?;
    Ok(Shot { fit, segments, iterations, shooting_rss, max_defect_rad, converged })
}
