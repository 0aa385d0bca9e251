//! One adaptive integrator for every model: Dormand–Prince 5(4) with dense output, event location
//! and hybrid modes.
//!
//! Written here rather than taken from a crate: no maintained Rust ODE crate combines dense output
//! with event location *and* mode switching (Filippov sliding for stick–slip, sign-switched
//! control) on wasm32, and the solver is small. The method is the one of Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §II.5 and §II.6 (`DOPRI5`): FSAL, PI step-size control, the 4th-order
//! continuous extension for dense output.
//!
//! # How discontinuities are handled
//! A right-hand side with `sign(·)` in it is not smooth, and a Runge–Kutta step across a kink loses
//! its order. Systems here therefore carry a discrete *mode* (the signs, "stuck" or "sliding"); inside
//! one mode the right-hand side is smooth, and each sign is evaluated from the mode, never from the
//! state. The system names *switching functions* `g_k(t, y, mode)`; after each accepted step the
//! solver looks for sign changes of every `g_k` along the dense output, locates the first root to
//! ~1e-13 s, cuts the step there, lets the system pick the new mode (and project the state, e.g.
//! φ̇ = 0 when the plate sticks), and restarts. Discontinuities in time (a rectangular pulse edge, a
//! table knot) are named by [`OdeSystem::next_breakpoint`] and stepped to exactly.
//!
//! # Budgets
//! Every run is bounded: a maximum step count, a minimum step size and a maximum number of
//! consecutive events at one instant (chattering). Each failure is an [`IntegrateError`] saying at
//! what time and why; nothing hangs and nothing panics.

use std::fmt;

/// The largest number of switching functions a system may declare.
pub const MAX_SWITCHES: usize = 4;

/// A first-order system y' = f(t, y; mode) with discrete modes and switching functions.
pub trait OdeSystem<const N: usize> {
    /// Discrete state: which smooth branch of the right-hand side is active.
    type Mode: Copy + PartialEq + fmt::Debug;

    /// The mode at the start, or after a breakpoint in time; may project `y` onto a constraint.
    fn initial_mode(&self, t: f64, y: &mut [f64; N]) -> Self::Mode;

    /// The right-hand side in the given mode (smooth in `t` and `y` within a mode).
    fn rhs(&self, t: f64, y: &[f64; N], mode: &Self::Mode, dy: &mut [f64; N]);

    /// Switching functions; returns how many of `g` are in use (≤ [`MAX_SWITCHES`]).
    fn switches(&self, _t: f64, _y: &[f64; N], _mode: &Self::Mode, _g: &mut [f64; MAX_SWITCHES]) -> usize {
        0
    }

    /// Called when switching function `k` has changed sign at `t` (just past the root): returns the
    /// new mode and may project `y`.
    fn on_switch(&self, _k: usize, _t: f64, _y: &mut [f64; N], mode: Self::Mode) -> Self::Mode {
        mode
    }

    /// The first time strictly after `t` at which the right-hand side is discontinuous in time.
    fn next_breakpoint(&self, _t: f64) -> Option<f64> {
        None
    }
}

/// Solver settings. Tolerances are per component: `atol + rtol·|y|`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance (dimensionless).
    pub rtol: f64,
    /// Absolute tolerance, in the units of each state component.
    pub atol: f64,
    /// First step size in s; `None` picks one (Hairer's `HINIT`).
    pub h_init: Option<f64>,
    /// Largest step in s.
    pub h_max: f64,
    /// Smallest step in s; a step that would have to be smaller is an error.
    pub h_min: f64,
    /// Step budget (accepted + rejected).
    pub max_steps: u64,
    /// How many events may follow one another within `h_min·1e3` before it counts as chattering.
    pub max_chatter: u32,
}

impl Default for Options {
    fn default() -> Self {
        Options { rtol: 1e-8, atol: 1e-10, h_init: None, h_max: 0.1, h_min: 1e-12, max_steps: 2_000_000, max_chatter: 200 }
    }
}

/// Counters of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Located switching events.
    pub events: u64,
    /// Switching-function evaluations (including root finding).
    pub switch_evals: u64,
}

impl Stats {
    /// Accepted plus rejected steps.
    pub fn steps(&self) -> u64 {
        self.accepted + self.rejected
    }
}

/// Why an integration failed, and when.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegrateError {
    /// Time at which the solver gave up, s.
    pub t: f64,
    /// What went wrong.
    pub kind: ErrorKind,
}

/// The kinds of integration failure.
#[derive(Clone, Debug, PartialEq)]
pub enum ErrorKind {
    /// The step budget ran out.
    StepBudget(u64),
    /// The step size fell below `h_min` (stiff, or a singularity).
    StepTooSmall(f64),
    /// The right-hand side returned NaN or infinity.
    NonFinite,
    /// Events followed each other without time advancing (Zeno / chattering).
    Chattering(usize),
    /// Invalid solver settings or initial values.
    BadInput(String),
}

impl fmt::Display for IntegrateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            ErrorKind::StepBudget(n) => write!(
                f,
                "integration stopped at t = {:.6} s: step budget of {n} steps used up (the motion is too fast or too long for this tolerance)",
                self.t
            ),
            ErrorKind::StepTooSmall(h) => {
                write!(f, "integration stopped at t = {:.6} s: step size {h:.3e} s below the minimum (the equations are too stiff or singular here)", self.t)
            }
            ErrorKind::NonFinite => write!(f, "integration stopped at t = {:.6} s: the state or its derivative became NaN or infinite", self.t),
            ErrorKind::Chattering(k) => {
                write!(f, "integration stopped at t = {:.6} s: switching function {k} chatters (switches again and again without time advancing)", self.t)
            }
            ErrorKind::BadInput(m) => write!(f, "integration not started: {m}"),
        }
    }
}

impl std::error::Error for IntegrateError {}

/// Dense output over one accepted step: a 4th-order polynomial in θ = (t − t0)/h.
#[derive(Clone, Copy, Debug)]
pub struct Dense<const N: usize> {
    /// Start of the step, s.
    pub t0: f64,
    /// Step size the polynomial was built on, s.
    pub h: f64,
    /// End of the valid piece, s: `t0 + h`, or the event time when an event cut the step.
    end: f64,
    r: [[f64; N]; 5],
}

impl<const N: usize> Dense<N> {
    /// End of the valid piece, s.
    pub fn t1(&self) -> f64 {
        self.end
    }

    /// The interpolated state at time `t` (valid for t in [t0, t0 + h]).
    #[inline(always)]
    pub fn eval(&self, t: f64) -> [f64; N] {
        let th = if self.h != 0.0 { (t - self.t0) / self.h } else { 0.0 };
        let th1 = 1.0 - th;
        let mut y = [0.0; N];
        for i in 0..N {
            let r = &self.r;
            y[i] = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
        }
        y
    }

    /// The interpolated component `i` at time `t`.
    #[inline(always)]
    pub fn eval_component(&self, t: f64, i: usize) -> f64 {
        let th = if self.h != 0.0 { (t - self.t0) / self.h } else { 0.0 };
        let th1 = 1.0 - th;
        let r = &self.r;
        r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])))
    }
}

/// What the solver reports to its observer as it goes.
pub enum Report<'a, const N: usize, M> {
    /// An accepted piece of the solution (a step, or the part of one before an event), and the mode
    /// it was computed in.
    Segment(&'a Dense<N>, &'a M),
    /// Switching function `k` changed sign at `t`; the mode went from `from` to `to`.
    Switch { k: usize, t: f64, y: &'a [f64; N], from: M, to: M },
}

/// What the observer wants next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Keep integrating.
    Continue,
    /// Stop now (the run ends successfully at the current time).
    Stop,
}

/// How a run ended.
#[derive(Clone, Copy, Debug)]
pub struct Outcome<const N: usize, M> {
    /// Final time, s.
    pub t: f64,
    /// Final state.
    pub y: [f64; N],
    /// Final mode.
    pub mode: M,
    /// Counters.
    pub stats: Stats,
    /// True when the observer asked to stop before `t_end`.
    pub stopped_early: bool,
}

// Dormand–Prince 5(4) coefficients (Hairer, Nørsett & Wanner, Table II.5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
/// Rows 2–7 of the tableau, a_s1 … a_s,s−1 (row 7 is the 5th-order solution, b).
const A: [&[f64]; 6] = [&[A21], &[A31, A32], &[A41, A42, A43], &[A51, A52, A53, A54], &[A61, A62, A63, A64, A65], &[A71, 0.0, A73, A74, A75, A76]];
/// The nodes of stages 2–7.
const C: [f64; 6] = [C2, C3, C4, C5, 1.0, 1.0];
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Shampine's 4th-order continuous extension, as in DOPRI5's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// max(a, b) for numbers that are not NaN (the step's sizes and error weights). `f64::max`
/// keeps the other operand of a NaN, which wasm32's `f64.max` does not do, so on the page it is a
/// call to libm's `fmax`: on every step of every simulation that call cost 2 % of a diagnosis.
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// min(a, b) for numbers that are not NaN ([`larger`]).
#[inline(always)]
fn smaller(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

#[inline(always)]
fn finite<const N: usize>(y: &[f64; N]) -> bool {
    y.iter().all(|v| v.is_finite())
}

/// Below this magnitude a switching function's sign is rounding noise (a motion decayed to
/// ~1e-300 has extrema that mean nothing and would fire endlessly).
const SWITCH_FLOOR: f64 = 1e-280;

#[inline(always)]
fn sign_change(a: f64, b: f64) -> bool {
    (a.abs() > SWITCH_FLOOR || b.abs() > SWITCH_FLOOR) && ((a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0))
}

/// Integrate `sys` from (`t0`, `y0`) to `t_end`, reporting accepted segments and events to `observe`.
///
/// The observer sees the solution as a sequence of [`Dense`] segments covering [t0, t_end] without
/// gaps, interleaved with [`Report::Switch`] events in time order.
pub fn integrate<const N: usize, S, F>(
    sys: &S,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    opts: &Options,
    mut observe: F,
) -> Result<Outcome<N, S::Mode>, IntegrateError>
where
    S: OdeSystem<N>,
    F: FnMut(Report<'_, N, S::Mode>) -> Flow,
{
    let bad = |m: String| IntegrateError { t: t0, kind: ErrorKind::BadInput(m) };
    if !(t0.is_finite() && t_end.is_finite()) || t_end < t0 {
        return Err(bad(format!("time span [{t0}, {t_end}] s must be finite and increasing")));
    }
    if !(opts.rtol > 0.0 && opts.rtol < 1.0) || !(opts.atol > 0.0 && opts.atol.is_finite()) {
        return Err(bad(format!("tolerances rtol = {} and atol = {} must be in (0, 1) and positive", opts.rtol, opts.atol)));
    }
    if !(opts.h_min > 0.0 && opts.h_max > opts.h_min) {
        return Err(bad(format!("step limits h_min = {} s, h_max = {} s must satisfy 0 < h_min < h_max", opts.h_min, opts.h_max)));
    }
    if !finite(&y0) {
        return Err(bad("the initial state is not finite".into()));
    }

    let mut stats = Stats::default();
    let mut t = t0;
    let mut y = y0;
    let mut mode = sys.initial_mode(t, &mut y);
    let mut k1 = [0.0; N];
    rhs_cold(sys, t, &y, &mode, &mut k1);
    stats.rhs_evals += 1;
    if !finite(&k1) {
        return Err(IntegrateError { t, kind: ErrorKind::NonFinite });
    }
    let mut g_old = [0.0; MAX_SWITCHES];
    let mut n_sw = sys.switches(t, &y, &mode, &mut g_old);
    stats.switch_evals += 1;

    let span = t_end - t0;
    let mut h = match opts.h_init {
        Some(h) if h > 0.0 => h,
        _ => initial_step(sys, t, &y, &mode, &k1, opts, &mut stats),
    }
    .min(opts.h_max)
    .max(opts.h_min);
    // err_old^(1/16), err_old no smaller than 1e-4 (as DOPRI5's facold).
    const FACOLD16_MIN: f64 = 0.562_341_325_190_349_1; // (1e-4)^(1/16)
    let mut facold16: f64 = FACOLD16_MIN;
    let mut last_rejected = false;
    let mut bp = sys.next_breakpoint(t).filter(|&b| b > t);
    let mut chatter = 0u32;
    let mut last_event_t = f64::NEG_INFINITY;
    let mut stopped_early = false;

    // The stages k1–k7 of a step (k1 from the last one's k7, FSAL).
    let mut k = [[0.0; N]; 7];
    k[0] = k1;
    let mut yt = [0.0; N];

    while t < t_end && span > 0.0 {
        if stats.steps() >= opts.max_steps {
            return Err(IntegrateError { t, kind: ErrorKind::StepBudget(opts.max_steps) });
        }
        // Stop exactly at the end or at the next breakpoint in time.
        let stop_at = match bp {
            Some(b) if b < t_end => b,
            _ => t_end,
        };
        // Stretch by up to 1 % rather than leave a sliver before the stop (as DOPRI5 does).
        let mut hit_stop = false;
        if t + 1.01 * h >= stop_at {
            h = stop_at - t;
            hit_stop = true;
        }
        if h < opts.h_min && !hit_stop {
            return Err(IntegrateError { t, kind: ErrorKind::StepTooSmall(h) });
        }

        // One Dormand–Prince step: stages 2–7 from the tableau's rows, the last one at the new
        // state y1 (FSAL). A loop, not six copies: one call site of the right-hand side, which
        // is inlined there (`OdeSystem::rhs`). The sums run in the tableau's order, as they did
        // written out stage by stage; only stage 2's h·a₂₁·k₁ now rounds as h·(a₂₁·k₁).
        for s in 0..6 {
            let (done, rest) = k.split_at_mut(s + 1);
            for i in 0..N {
                let mut acc = 0.0;
                for (a, kj) in A[s].iter().zip(done.iter()) {
                    acc += a * kj[i];
                }
                yt[i] = y[i] + h * acc;
            }
            sys.rhs(t + C[s] * h, &yt, &mode, &mut rest[0]);
        }
        let y1 = yt;
        let [k1, _, k3, k4, k5, k6, k7] = &k;
        stats.rhs_evals += 6;

        let mut err = 0.0;
        for i in 0..N {
            let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sk = opts.atol + opts.rtol * larger(y[i].abs(), y1[i].abs());
            err += (e / sk) * (e / sk);
        }
        err = (err / N as f64).sqrt();
        if !err.is_finite() || !finite(k7) {
            // Treat a non-finite trial like a failed step: shrink hard, give up only below h_min.
            stats.rejected += 1;
            if h <= opts.h_min * 1.0001 {
                return Err(IntegrateError { t, kind: ErrorKind::NonFinite });
            }
            h = (h * 0.1).max(opts.h_min);
            last_rejected = true;
            continue;
        }

        // PI step-size control (Hairer's DOPRI5: safety 0.9, factors in [0.2, 10], the exponents
        // related by α = 1/5 − 0.75β): h_new = h·0.9/(err^α · err_old^−β), with α = 3/16 and
        // β = 1/64 (DOPRI5 has 0.17 and 0.04) so that both powers are square roots, a machine
        // instruction, where two `powf` cost 14 % of a long record's simulation.
        let s16 = err.sqrt().sqrt().sqrt().sqrt(); // err^(1/16)
        let fac11 = s16 * s16 * s16;
        let mut fac = fac11 / facold16.sqrt().sqrt();
        fac = (fac / 0.9).clamp(0.1, 5.0);
        let mut h_new = h / fac;

        if err > 1.0 {
            stats.rejected += 1;
            h_new = h / (fac11 / 0.9).min(5.0);
            if h_new < opts.h_min {
                return Err(IntegrateError { t, kind: ErrorKind::StepTooSmall(h_new) });
            }
            h = h_new;
            last_rejected = true;
            continue;
        }

        // Accepted.
        stats.accepted += 1;
        facold16 = larger(s16, FACOLD16_MIN);
        if last_rejected {
            h_new = smaller(h_new, h);
        }
        last_rejected = false;

        let mut dense = Dense { t0: t, h, end: t + h, r: [[0.0; N]; 5] };
        for i in 0..N {
            let ydiff = y1[i] - y[i];
            let bspl = h * k1[i] - ydiff;
            dense.r[0][i] = y[i];
            dense.r[1][i] = ydiff;
            dense.r[2][i] = bspl;
            dense.r[3][i] = ydiff - h * k7[i] - bspl;
            dense.r[4][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }

        // Events: the first sign change of any switching function along the step.
        let mut g_new = [0.0; MAX_SWITCHES];
        if n_sw > 0 {
            sys.switches(t + h, &y1, &mode, &mut g_new);
            stats.switch_evals += 1;
        }
        let mut first: Option<(f64, usize)> = None;
        for k in 0..n_sw {
            if sign_change(g_old[k], g_new[k]) {
                let tb = locate_root(sys, &dense, &mode, k, g_old[k], &mut stats);
                if first.is_none_or(|(tf, _)| tb < tf) {
                    first = Some((tb, k));
                }
            }
        }

        if let Some((te, _)) = first {
            // Cut the step just past the root, report the piece, switch, restart.
            let piece = Dense { end: te, ..dense };
            if observe(Report::Segment(&piece, &mode)) == Flow::Stop {
                stopped_early = true;
                t = te;
                y = piece.eval(te);
                break;
            }
            let mut ye = piece.eval(te);
            let mut g_at = [0.0; MAX_SWITCHES];
            sys.switches(te, &ye, &mode, &mut g_at);
            stats.switch_evals += 1;
            let mut fired = None;
            for k in 0..n_sw {
                if sign_change(g_old[k], g_at[k]) {
                    let before = mode;
                    mode = sys.on_switch(k, te, &mut ye, mode);
                    stats.events += 1;
                    fired = Some(k);
                    if observe(Report::Switch { k, t: te, y: &ye, from: before, to: mode }) == Flow::Stop {
                        stopped_early = true;
                    }
                }
            }
            if !finite(&ye) {
                return Err(IntegrateError { t: te, kind: ErrorKind::NonFinite });
            }
            // Chattering guard: many events with (almost) no time between them.
            if te - last_event_t <= opts.h_min * 1e3 {
                chatter += 1;
                if chatter > opts.max_chatter {
                    return Err(IntegrateError { t: te, kind: ErrorKind::Chattering(fired.unwrap_or(0)) });
                }
            } else {
                chatter = 0;
            }
            last_event_t = te;
            t = te;
            y = ye;
            if stopped_early {
                break;
            }
            rhs_cold(sys, t, &y, &mode, &mut k[0]);
            stats.rhs_evals += 1;
            n_sw = sys.switches(t, &y, &mode, &mut g_old);
            stats.switch_evals += 1;
            // Restart with a step no larger than the one that found the event.
            h = h_new.min(h).max(opts.h_min * 10.0).min(opts.h_max);
            facold16 = FACOLD16_MIN;
            continue;
        }

        if observe(Report::Segment(&dense, &mode)) == Flow::Stop {
            stopped_early = true;
            t += h;
            y = y1;
            break;
        }
        t = if hit_stop { stop_at } else { t + h };
        y = y1;
        k[0] = k[6]; // FSAL
        g_old = g_new;

        if hit_stop && bp.is_some_and(|b| b <= t) {
            // A discontinuity in time: re-decide the mode and restart the stages.
            mode = sys.initial_mode(t, &mut y);
            rhs_cold(sys, t, &y, &mode, &mut k[0]);
            stats.rhs_evals += 1;
            n_sw = sys.switches(t, &y, &mode, &mut g_old);
            stats.switch_evals += 1;
            bp = sys.next_breakpoint(t).filter(|&b| b > t);
            facold16 = FACOLD16_MIN;
        }
        h = larger(smaller(h_new, opts.h_max), opts.h_min);
    }
    Ok(Outcome { t, y, mode, stats, stopped_early })
}

/// `sys.rhs` where a run starts or restarts (after an event or a breakpoint), kept out of line:
/// a system may inline its right-hand side, and the stages' one call site is where it pays.
#[inline(never)]
fn rhs_cold<const N: usize, S: OdeSystem<N>>(sys: &S, t: f64, y: &[f64; N], mode: &S::Mode, dy: &mut [f64; N]) {
    sys.rhs(t, y, mode, dy);
}

/// Locate the root of switching function `k` along `dense` by the Illinois method.
/// Returns a time just past the root (on the new side), so that the new mode starts there.
fn locate_root<const N: usize, S: OdeSystem<N>>(sys: &S, dense: &Dense<N>, mode: &S::Mode, k: usize, g0: f64, stats: &mut Stats) -> f64 {
    let mut g = [0.0; MAX_SWITCHES];
    let mut eval = |t: f64, stats: &mut Stats| {
        let y = dense.eval(t);
        sys.switches(t, &y, mode, &mut g);
        stats.switch_evals += 1;
        g[k]
    };
    let (mut a, mut fa) = (dense.t0, g0);
    let mut b = dense.t1();
    let mut fb = eval(b, stats);
    let tol = 1e-13 * dense.t1().abs().max(1.0);
    let mut side = 0i8;
    for _ in 0..100 {
        if (b - a).abs() <= tol {
            break;
        }
        let mut c = if fb != fa { (a * fb - b * fa) / (fb - fa) } else { 0.5 * (a + b) };
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let fc = eval(c, stats);
        if fc == 0.0 || (fc < 0.0) != (fa < 0.0) {
            // Root in [a, c]: c is on the new side.
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    b
}

/// Hairer's HINIT: a first step from the size of y and y'.
fn initial_step<const N: usize, S: OdeSystem<N>>(sys: &S, t: f64, y: &[f64; N], mode: &S::Mode, f0: &[f64; N], opts: &Options, stats: &mut Stats) -> f64 {
    let mut dnf = 0.0;
    let mut dny = 0.0;
    for i in 0..N {
        let sk = opts.atol + opts.rtol * y[i].abs();
        dnf += (f0[i] / sk).powi(2);
        dny += (y[i] / sk).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
    h = h.min(opts.h_max);
    let mut y1 = [0.0; N];
    for i in 0..N {
        y1[i] = y[i] + h * f0[i];
    }
    let mut f1 = [0.0; N];
    rhs_cold(sys, t + h, &y1, mode, &mut f1);
    stats.rhs_evals += 1;
    let mut der2 = 0.0;
    for i in 0..N {
        let sk = opts.atol + opts.rtol * y[i].abs();
        der2 += ((f1[i] - f0[i]) / sk).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 { (h * 1e-3).max(1e-6) } else { (0.01 / der12).powf(0.2) };
    (100.0 * h).min(h1).min(opts.h_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = −y: exact solution cos t.
    struct Harmonic;
    impl OdeSystem<2> for Harmonic {
        type Mode = ();
        fn initial_mode(&self, _t: f64, _y: &mut [f64; 2]) {}
        fn rhs(&self, _t: f64, y: &[f64; 2], _m: &(), dy: &mut [f64; 2]) {
            dy[0] = y[1];
            dy[1] = -y[0];
        }
    }

    #[test]
    fn harmonic_oscillator_global_error_scales_with_tolerance() {
        let mut errs = vec![];
        for &rtol in &[1e-6, 1e-9, 1e-12] {
            let opts = Options { rtol, atol: rtol, h_max: 1.0, ..Options::default() };
            let out = integrate(&Harmonic, 0.0, [1.0, 0.0], 20.0, &opts, |_| Flow::Continue).unwrap();
            let e = (out.y[0] - 20f64.cos()).abs().max((out.y[1] + 20f64.sin()).abs());
            errs.push(e);
        }
        assert!(errs[0] < 1e-4 && errs[1] < 1e-7 && errs[2] < 1e-10, "{errs:?}");
        assert!(errs[0] > errs[1] && errs[1] > errs[2]);
    }

    #[test]
    fn dense_output_is_accurate_between_steps() {
        let opts = Options { rtol: 1e-10, atol: 1e-10, h_max: 1.0, ..Options::default() };
        let mut worst: f64 = 0.0;
        integrate(&Harmonic, 0.0, [1.0, 0.0], 10.0, &opts, |r| {
            if let Report::Segment(d, _) = r {
                for j in 0..=10 {
                    let t = d.t0 + d.h * j as f64 / 10.0;
                    let y = d.eval(t);
                    worst = worst.max((y[0] - t.cos()).abs());
                }
            }
            Flow::Continue
        })
        .unwrap();
        assert!(worst < 1e-8, "dense output error {worst}");
    }

    /// y' = 1 with a switching function y − 0.5: the event must be found at t = 0.5.
    struct Ramp;
    impl OdeSystem<1> for Ramp {
        type Mode = i8;
        fn initial_mode(&self, _t: f64, _y: &mut [f64; 1]) -> i8 {
            -1
        }
        fn rhs(&self, _t: f64, _y: &[f64; 1], m: &i8, dy: &mut [f64; 1]) {
            dy[0] = if *m < 0 { 1.0 } else { -2.0 };
        }
        fn switches(&self, _t: f64, y: &[f64; 1], m: &i8, g: &mut [f64; MAX_SWITCHES]) -> usize {
            g[0] = if *m < 0 { y[0] - 0.5 } else { 1.0 };
            1
        }
        fn on_switch(&self, _k: usize, _t: f64, _y: &mut [f64; 1], _m: i8) -> i8 {
            1
        }
    }

    #[test]
    fn event_is_located_and_mode_switches() {
        let opts = Options { h_max: 0.3, ..Options::default() };
        let mut te = None;
        let out = integrate(&Ramp, 0.0, [0.0], 1.0, &opts, |r| {
            if let Report::Switch { t, .. } = r {
                te = Some(t);
            }
            Flow::Continue
        })
        .unwrap();
        let te = te.expect("event found");
        assert!((te - 0.5).abs() < 1e-12, "event at {te}");
        // After the switch y' = −2: y(1) = 0.5 − 2·0.5 = −0.5.
        assert!((out.y[0] + 0.5).abs() < 1e-10, "y(1) = {}", out.y[0]);
        assert_eq!(out.stats.events, 1);
    }

    #[test]
    fn segments_cover_the_span_without_gaps() {
        let opts = Options { h_max: 0.3, ..Options::default() };
        let mut last = 0.0;
        integrate(&Ramp, 0.0, [0.0], 1.0, &opts, |r| {
            if let Report::Segment(d, _) = r {
                assert!((d.t0 - last).abs() < 1e-15, "gap at {}", d.t0);
                last = d.t1();
            }
            Flow::Continue
        })
        .unwrap();
        assert!((last - 1.0).abs() < 1e-14);
    }

    /// y' = y²: blows up at t = 1 from y(0) = 1.
    struct Blowup;
    impl OdeSystem<1> for Blowup {
        type Mode = ();
        fn initial_mode(&self, _t: f64, _y: &mut [f64; 1]) {}
        fn rhs(&self, _t: f64, y: &[f64; 1], _m: &(), dy: &mut [f64; 1]) {
            dy[0] = y[0] * y[0];
        }
    }

    #[test]
    fn a_singularity_is_an_error_with_its_time_not_a_hang() {
        let err = integrate(&Blowup, 0.0, [1.0], 2.0, &Options::default(), |_| Flow::Continue).unwrap_err();
        assert!(err.t > 0.99 && err.t <= 1.0 + 1e-6, "{err}");
        assert!(err.to_string().contains("t = 0.99") || err.to_string().contains("t = 1.0"), "{err}");
    }

    #[test]
    fn the_step_budget_bounds_the_work() {
        let opts = Options { max_steps: 50, ..Options::default() };
        let err = integrate(&Harmonic, 0.0, [1.0, 0.0], 1e6, &opts, |_| Flow::Continue).unwrap_err();
        assert_eq!(err.kind, ErrorKind::StepBudget(50));
    }

    #[test]
    fn bad_settings_are_errors() {
        let opts = Options { rtol: -1.0, ..Options::default() };
        assert!(integrate(&Harmonic, 0.0, [1.0, 0.0], 1.0, &opts, |_| Flow::Continue).is_err());
        assert!(integrate(&Harmonic, 0.0, [f64::NAN, 0.0], 1.0, &Options::default(), |_| Flow::Continue).is_err());
        assert!(integrate(&Harmonic, 1.0, [1.0, 0.0], 0.0, &Options::default(), |_| Flow::Continue).is_err());
    }
}
