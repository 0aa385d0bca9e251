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
//! A conical swing ([`crate::model::conical`]) is seen through the camera's turn Ψ, carried from
//! the model's start: it does not act on the motion, so a segment is simulated planar and seen
//! with Ψ at its start = the sum of the earlier segments' own turns (each integrated over its
//! samples by the trapezoid rule; the polish uses the simulation's exact quadrature). Ψ is thus
//! eliminated, not a segment unknown (an unknown Ψ_k per segment was tried, 2026-12-22: within a
//! segment the view's angle and the swing's amplitude trade off, and the joint fit left for
//! σ = 0 even from the truth). Then a segment's samples also depend on every earlier segment's
//! state, through its turn: a rank-one coupling u·zᵀ (u = ∂r/∂Ψ over the segment's samples, from
//! the view alone; z the earlier turns' derivatives, from the segments' own differences), added
//! to the normal equations without a simulation more; under a step of a shared parameter every
//! segment's turn moves, so those columns are differenced with all of them moved together.
//! `tests::the_assembled_normal_equations_are_the_differenced_ones` checks the assembly against
//! the whole joint residual differenced column by column.
//!
//! Restrictions, each an error that says so: the start state must be among the unknowns
//! (φ0, φ̇0 are segment 0's state); a flow that varies in time would restart at each segment's
//! start (a steady one is allowed; the diagnosis' fits are in still air).

use super::lm::{LmOptions, Search, cholesky_solve, iterate};
use super::{Coords, Fit, FitError, Free, Prepared, Setup, fit_with};
use crate::model::conical::ConicalView;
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

/// One segment simulated: its data residuals and its end state (φ, φ̇); for a conical swing also
/// the swing as the model integrates it and the camera's turn along it ([`Turned`]), from which
/// the residuals are made once the turn at the segment's start is known ([`Layout::project`]).
struct Leg {
    r: Vec<f64>,
    end: (f64, f64),
    /// The plane's turn over the segment, rad (0 for a planar swing).
    turn: f64,
    turned: Option<Turned>,
}

/// A conical swing's segment before the camera's view: per sample the planar φ and φ̇ and the
/// plane's turn since the segment's start.
struct Turned {
    phi: Vec<f64>,
    omega: Vec<f64>,
    psi: Vec<f64>,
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

    /// The camera's view of model `s`'s swing: `None` for a planar swing, and for a rate record
    /// (a gyroscope turns with the pendulum and reads φ̇ whatever the plane does).
    fn view(&self, s: &Setup) -> Option<ConicalView> {
        let omega_n = std::f64::consts::TAU / s.params.small_angle_period_s();
        ConicalView::new(s.params.effects.conical_swing_ratio2, omega_n).filter(|_| self.data.observable == Observable::Angle)
    }

    /// Segment `k` of model `s` started from the state at `x`'s columns for it. A conical swing's
    /// segment is simulated planar (the turn is the camera's, not the motion's) and its residuals
    /// are left to [`Layout::project`].
    fn leg(&self, s: &Setup, x: &[f64], k: usize) -> Option<Leg> {
        let (a, b) = (self.bounds[k], self.bounds[k + 1]);
        let (cp, cw) = self.state_cols(k);
        let mut seg = s.clone();
        let fx = &mut seg.params.effects;
        (fx.angle_offset_rad, fx.zero_drift_rad_s, fx.gyro_bias_rad_s, fx.conical_swing_ratio2) = (0.0, 0.0, 0.0, 0.0);
        seg.init = Initial { phi_rad: x[cp] * self.scales[self.i_phi].0, omega_rad_s: x[cw] * self.scales[self.i_omega].0 };
        // Segment 0 starts where the model does (the first sample can lie after it).
        seg.t0_s = if k == 0 { s.t0_s } else { self.data.t_s[a] };
        // Up to the next segment's first sample, where continuity is measured.
        let last = if k + 1 < self.segments() { b } else { b - 1 };
        let got = self.data.simulate(&seg, &self.data.t_s[a..=last], self.rtol).ok()?;
        let j = last - a;
        let end = (got.phi_rad[j], got.omega_rad_s[j]);
        if let Some(view) = self.view(s) {
            // The turn Ψ = ∫ Ψ̇ dt on the model's clock, by the trapezoid rule over the samples
            // from the segment's start state: Ψ̇ follows the swing's amplitude, which changes
            // slowly (a lighter quadrature than the simulation's own, `sim`'s PlaneTurn; the
            // polish that ends every fit is an ordinary fit of the exact model).
            let scale = s.params.effects.time_scale;
            let times = std::iter::once(seg.t0_s).chain(self.data.t_s[a..=last].iter().copied());
            let rates = std::iter::once(view.turn_rate(seg.init.phi_rad, seg.init.omega_rad_s))
                .chain(got.phi_rad.iter().zip(&got.omega_rad_s).map(|(&p, &w)| view.turn_rate(p, w)));
            let mut psi = Vec::with_capacity(j + 1);
            let (mut acc, mut prev) = (0.0, None);
            for (t, rate) in times.zip(rates) {
                if let Some((t0, r0)) = prev {
                    acc += 0.5 * (rate + r0) * (t - t0) / scale;
                    psi.push(acc);
                }
                prev = Some((t, rate));
            }
            let turn = psi[j];
            return Some(Leg { r: Vec::new(), end, turn, turned: Some(Turned { phi: got.phi_rad, omega: got.omega_rad_s, psi }) });
        }
        let model = match self.data.observable {
            Observable::Angle => &got.phi_rad,
            Observable::AngularVelocity => &got.omega_rad_s,
        };
        let observed = self.data.observed();
        let r = (a..b).map(|i| observed[i] - model[i - a] - self.sensor_at(s, i)).collect();
        Some(Leg { r, end, turn: 0.0, turned: None })
    }

    /// A conical swing's segment `k` of model `s` seen by the camera with the plane turned by
    /// `psi_start` at the segment's start: its residuals (a planar segment's are already made).
    fn project(&self, s: &Setup, k: usize, leg: &mut Leg, psi_start: f64) {
        let (Some(t), Some(view)) = (&leg.turned, self.view(s)) else { return };
        let observed = self.data.observed();
        let a = self.bounds[k];
        leg.r =
            (a..self.bounds[k + 1]).map(|i| observed[i] - view.seen(psi_start + t.psi[i - a], t.phi[i - a], t.omega[i - a]) - self.sensor_at(s, i)).collect();
    }

    /// ∂(residual)/∂(the turn at the start) of segment `k`'s samples (empty for a planar swing):
    /// − ∂(seen)/∂Ψ, by a central difference of the view (no simulation).
    fn turn_slopes(&self, s: &Setup, k: usize, leg: &Leg, psi_start: f64) -> Vec<f64> {
        let (Some(t), Some(view)) = (&leg.turned, self.view(s)) else { return Vec::new() };
        const H: f64 = 1e-6;
        (0..self.bounds[k + 1] - self.bounds[k])
            .map(|i| {
                let psi = psi_start + t.psi[i];
                -(view.seen(psi + H, t.phi[i], t.omega[i]) - view.seen(psi - H, t.phi[i], t.omega[i])) / (2.0 * H)
            })
            .collect()
    }

    /// Every segment at `x`.
    fn legs(&self, x: &[f64]) -> Option<Vec<Leg>> {
        let s = self.setup_of(x);
        let ks: Vec<usize> = (0..self.segments()).collect();
        let mut legs: Vec<Leg> = par_map(&ks, |&k| self.leg(&s, x, k)).into_iter().collect::<Option<_>>()?;
        for (k, psi) in Self::turns_at_start(&legs).into_iter().enumerate() {
            self.project(&s, k, &mut legs[k], psi);
        }
        Some(legs)
    }

    /// The turn at each segment's start, rad.
    fn turns_at_start(legs: &[Leg]) -> Vec<f64> {
        legs.iter()
            .scan(0.0, |psi, l| {
                let at = *psi;
                *psi += l.turn;
                Some(at)
            })
            .collect()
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
        let psi = Self::turns_at_start(legs);
        let ks: Vec<usize> = (0..self.segments()).collect();
        let is_motion = |c: usize| c < p && c != self.i_phi && c != self.i_omega;
        // Per segment: each differenced unknown, its step, the model it was simulated with, and
        // the segment so simulated (its residuals still to make for a conical swing).
        let raw = par_map(&ks, |&k| -> Option<Vec<(usize, f64, Setup, Leg)>> {
            let (cp, cw) = self.state_cols(k);
            let mut cols: Vec<usize> = self.motion.clone();
            cols.extend([cp, cw]);
            cols.into_iter()
                .map(|c| {
                    let h = if x[c] + opts.fd_step <= hi[c] { opts.fd_step } else { -opts.fd_step };
                    let mut xc = x.to_vec();
                    xc[c] += h;
                    let sc = if is_motion(c) { self.setup_of(&xc) } else { s.clone() };
                    let l = self.leg(&sc, &xc, k)?;
                    Some((c, h, sc, l))
                })
                .collect()
        });
        // The differenced columns (index, data column, end-state column) per segment, and how
        // each segment's turn moves with its own state. A conical swing's segment is seen with
        // the turn of every segment before it: under a step of a shared parameter every one of
        // them moved, so its start is their moved turns' sum; under a step of its own state only
        // it moved (how its turn moves the later segments is the coupling u·zᵀ below).
        let mut moved_psi = vec![0.0; p];
        let mut blocks: Vec<Vec<Column>> = Vec::with_capacity(ks.len());
        let mut own_turn: Vec<[(usize, f64); 2]> = Vec::with_capacity(ks.len());
        for (k, cols) in raw.into_iter().enumerate() {
            let mut block = Vec::new();
            let (cp, cw) = self.state_cols(k);
            let mut turn = [(cp, 0.0), (cw, 0.0)];
            for (c, h, sc, mut l) in cols? {
                let at = if is_motion(c) {
                    let at = moved_psi[c];
                    moved_psi[c] += l.turn;
                    at
                } else {
                    psi[k]
                };
                self.project(&sc, k, &mut l, at);
                let d_turn = (l.turn - legs[k].turn) / h;
                if c == cp {
                    turn[0].1 = d_turn;
                } else if c == cw {
                    turn[1].1 = d_turn;
                }
                let col = l.r.iter().zip(&legs[k].r).map(|(a, b)| (a - b) / h).collect();
                block.push((c, col, ((l.end.0 - legs[k].end.0) / h, (l.end.1 - legs[k].end.1) / h)));
            }
            blocks.push(block);
            own_turn.push(turn);
        }
        let mut jtj = vec![0.0; m * m];
        let mut g = vec![0.0; m];
        let add_row = |jtj: &mut [f64], g: &mut [f64], row: &[(usize, f64)], r: f64| {
            for &(a, va) in row {
                g[a] += va * r;
                for &(b, vb) in row {
                    jtj[a * m + b] += va * vb;
                }
            }
        };
        let mut row: Vec<(usize, f64)> = Vec::with_capacity(p + 4);
        // A conical swing's samples also depend on every earlier segment's state through the
        // turn at their segment's start: row = direct part d + u·z, with u = ∂r/∂Ψ per sample
        // (`turn_slopes`) and z the earlier segments' ∂(turn)/∂(state), so segment k adds
        // Σdᵢdᵢᵀ + a·zᵀ + z·aᵀ + (Σuᵢ²)·z·zᵀ to JᵀJ (a = Σuᵢdᵢ) and (Σuᵢrᵢ)·z to Jᵀr.
        let mut z: Vec<(usize, f64)> = Vec::new();
        let mut a_k = vec![0.0; m];
        for (k, block) in blocks.iter().enumerate() {
            let a = self.bounds[k];
            let u = if z.is_empty() { Vec::new() } else { self.turn_slopes(&s, k, &legs[k], psi[k]) };
            let (mut uu, mut ur) = (0.0, 0.0);
            a_k.iter_mut().for_each(|v| *v = 0.0);
            for (i, &r) in legs[k].r.iter().enumerate() {
                row.clear();
                row.extend(block.iter().map(|(c, col, _)| (*c, col[i])));
                let t = self.data.t_s[a + i] - s.t0_s;
                row.extend(self.sensor.iter().map(|&(c, e, sc)| (c, -sc * sensor_term_slope(e, self.data.observable, t).unwrap_or(0.0))));
                if let Some(&ui) = u.get(i) {
                    row.iter().for_each(|&(c, v)| a_k[c] += ui * v);
                    (uu, ur) = (uu + ui * ui, ur + ui * r);
                }
                add_row(&mut jtj, &mut g, &row, r);
            }
            if !u.is_empty() {
                for &(zc, zv) in &z {
                    g[zc] += ur * zv;
                    for &(c, _) in &row {
                        jtj[c * m + zc] += a_k[c] * zv;
                        jtj[zc * m + c] += a_k[c] * zv;
                    }
                    for &(zc2, zv2) in &z {
                        jtj[zc * m + zc2] += uu * zv * zv2;
                    }
                }
            }
            if legs[k].turned.is_some() {
                z.extend(own_turn[k]);
            }
            if k + 1 < self.segments() {
                let (np, nw) = self.state_cols(k + 1);
                let (dp, dw) = defects[k];
                for (which, w, d, next, next_scale) in [(0, wp, dp, np, self.scales[self.i_phi].0), (1, ww, dw, nw, self.scales[self.i_omega].0)] {
                    row.clear();
                    row.extend(block.iter().map(|(c, _, end)| (*c, w * if which == 0 { end.0 } else { end.1 })));
                    row.push((next, -w * next_scale));
                    add_row(&mut jtj, &mut g, &row, w * d);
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

/// The segments of `data` for a fit of `free` from `start` over segments of [`SEGMENT_PERIODS`]
/// periods of `period_s`, with the joint unknowns' start values (segment k's state from the
/// data, [`state_from_data`]) and bounds, scaled.
#[allow(clippy::type_complexity)]
fn layout<'a>(
    data: &'a Prepared,
    start: &'a Setup,
    free: &'a [Free],
    period_s: f64,
    i_phi: usize,
    i_omega: usize,
) -> Result<(Layout<'a>, Vec<f64>, Vec<f64>, Vec<f64>), FitError> {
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
    let l = Layout {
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
    let segments = l.segments();
    let mut lo: Vec<f64> = l.scales.iter().map(|s| s.1 / s.0).collect();
    let mut hi: Vec<f64> = l.scales.iter().map(|s| s.2 / s.0).collect();
    let mut x = l.coords.to_x(start, free, &l.scales);
    for k in 1..segments {
        let st = state_from_data(&l, start, l.bounds[k], period_s);
        x.push(st.phi_rad / l.scales[i_phi].0);
        x.push(st.omega_rad_s / l.scales[i_omega].0);
        lo.extend([lo[i_phi], lo[i_omega]]);
        hi.extend([hi[i_phi], hi[i_omega]]);
    }
    x.iter_mut().zip(lo.iter().zip(&hi)).for_each(|(v, (a, b))| *v = v.clamp(*a, *b));
    Ok((l, x, lo, hi))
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
    let (layout, mut x, lo, hi) = layout(data, start, free, period_s, i_phi, i_omega)?;
    let l = &layout;
    let (p, segments) = (l.p(), l.segments());
    let clamp = |x: &mut [f64]| x.iter_mut().zip(lo.iter().zip(&hi)).for_each(|(v, (a, b))| *v = v.clamp(*a, *b));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::{initial_state, prepare};
    use crate::model::{Effects, Params};
    use crate::sim::{SimOptions, simulate};

    /// Every joint residual at `x`: the data rows of each segment, then each joint's weighted
    /// defects (the rows [`Layout::cost`] sums).
    fn residuals(l: &Layout<'_>, x: &[f64]) -> Vec<f64> {
        let legs = l.legs(x).unwrap();
        let (wp, ww) = l.continuity_weights();
        let mut r: Vec<f64> = legs.iter().flat_map(|g| g.r.iter().copied()).collect();
        r.extend(l.defects(x, &legs).iter().flat_map(|&(p, w)| [wp * p, ww * w]));
        r
    }

    /// The block-assembled normal equations, with a conical swing's coupling of every segment to
    /// the turns before it, are those of the whole joint residual differenced column by column.
    #[test]
    fn the_assembled_normal_equations_are_the_differenced_ones() {
        for sigma in [0.0, 0.02] {
            let truth = Params { effects: Effects { conical_swing_ratio2: 0.02, viscous_damping_nms: 2e-4, ..Effects::default() }, ..Params::default() };
            let init = Initial { phi_rad: 0.6, omega_rad_s: 0.0 };
            let tr = simulate(&truth, &init, &SimOptions { t_end_s: 12.0, dt_out_s: 0.02, rtol: 1e-11, ..SimOptions::default() }).unwrap();
            let m = crate::data::Measurement { t_s: tr.t_s.clone(), phi_rad: tr.phi_rad.clone(), ..Default::default() };
            let data = prepare(&m, None).unwrap();
            let mut start = Setup::plate(&Params::default(), initial_state(&data), data.t_start_s);
            start.set(Free::Effect(Effect::ConicalSwing), sigma);
            let free = [Free::Phi0, Free::Omega0, Free::InteractionC, Free::Effect(Effect::ConicalSwing)];
            let period = truth.small_angle_period_s();
            let (l, x, _, hi) = layout(&data, &start, &free, period, 0, 1).unwrap();
            assert!(l.segments() >= 5, "{} segments", l.segments());
            let opts = LmOptions::default();
            let legs = l.legs(&x).unwrap();
            assert_eq!(legs.iter().any(|g| g.turned.is_some()), sigma > 0.0);
            let (jtj, g) = l.normal_equations(&x, &legs, &opts, &hi).unwrap();
            let (m, r0) = (l.unknowns(), residuals(&l, &x));
            let cols: Vec<Vec<f64>> = (0..m)
                .map(|c| {
                    let mut xc = x.clone();
                    xc[c] += opts.fd_step;
                    residuals(&l, &xc).iter().zip(&r0).map(|(a, b)| (a - b) / opts.fd_step).collect()
                })
                .collect();
            let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(u, v)| u * v).sum::<f64>();
            for a in 0..m {
                let ga = dot(&cols[a], &r0);
                assert!((g[a] - ga).abs() <= 1e-6 * ga.abs().max(1e-3 * dot(&cols[a], &cols[a]).sqrt()), "σ {sigma}: Jᵀr[{a}] {} against {ga}", g[a]);
                for b in 0..m {
                    let want = dot(&cols[a], &cols[b]);
                    let scale = (dot(&cols[a], &cols[a]) * dot(&cols[b], &cols[b])).sqrt();
                    assert!((jtj[a * m + b] - want).abs() <= 1e-6 * scale.max(1e-12), "σ {sigma}: JᵀJ[{a}, {b}] {} against {want}", jtj[a * m + b]);
                }
            }
        }
    }
}
