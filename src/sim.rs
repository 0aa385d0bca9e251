//! Running a model: a sampled trajectory with energy bookkeeping, extrema and periods.
//!
//! The state integrated is `[φ, φ̇, W_fluid, E_harvested, E_dissipated]`, so the energy balance
//! ΔE_mech = W_fluid − E_harvested − E_dissipated holds to the integration tolerance and can be
//! checked on any run ([`Trajectory::energy_balance_error_j`]).
//!
//! Observation effects (`angle_offset`, `time_scale`, `zero_drift`, `conical_swing`) are applied
//! here: output times are those of the recording clock (t_rec = s·t), output angles those the
//! sensor reads (φ_seen + δ + ε·(t_rec − t_start), with t_start the run's start: 0 in
//! [`simulate`], `t0_s` in [`sample_at`], and φ_seen the swing's projection when its plane turns,
//! [`crate::model::conical`]). Angular velocity and energies stay those of the true motion.

use serde::Serialize;

use crate::integrate::{self, Dense, Flow as Go, IntegrateError, Options, Report, Stats};
use crate::model::conical::{ConicalView, PlaneTurn};
use crate::model::{Effect, Initial, Model, Motion, Observable, ParamError, Params, check_range};

/// The most samples one run may produce (memory bound: 10⁷ rows × 9 columns × 8 B ≈ 0.7 GB).
pub const MAX_SAMPLES: usize = 10_000_000;

/// How to run a simulation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct SimOptions {
    /// End time on the recording clock, s.
    pub t_end_s: f64,
    /// Output interval, s.
    pub dt_out_s: f64,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// Step budget.
    pub max_steps: u64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions { t_end_s: 10.0, dt_out_s: 0.001, rtol: 1e-8, max_steps: 5_000_000 }
    }
}

impl SimOptions {
    /// Check the options; the message names the flag and its range.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("--t-end", self.t_end_s, 0.0, false, 1e6, true, "s")?;
        check_range("--dt-out", self.dt_out_s, 0.0, false, 1e6, true, "s")?;
        check_range("--rtol", self.rtol, 1e-14, true, 1e-2, true, "")?;
        let n = (self.t_end_s / self.dt_out_s).floor() + 1.0;
        if n > MAX_SAMPLES as f64 {
            return Err(ParamError::new(
                "--dt-out",
                self.dt_out_s,
                format!("at least --t-end / {MAX_SAMPLES} = {:.3e} s (at most {MAX_SAMPLES} output rows)", self.t_end_s / MAX_SAMPLES as f64),
            ));
        }
        Ok(())
    }

    /// Integrator settings for these options.
    pub fn integrator(&self) -> Options {
        Options { rtol: self.rtol, atol: self.rtol * 1e-2, max_steps: self.max_steps, h_max: 0.05, ..Options::default() }
    }
}

/// An extremum of φ (φ̇ = 0), located exactly by the integrator.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Extremum {
    /// Time on the recording clock, s.
    pub t_s: f64,
    /// Recorded angle, rad.
    pub phi_rad: f64,
}

/// A change of motion (stick, slip, tip lock) or of the control state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeChange {
    /// Time on the recording clock, s.
    pub t_s: f64,
    /// What happened, e.g. "stick", "slip", "tip lock", "tip release", "control on".
    pub what: &'static str,
}

/// A simulated run sampled at fixed intervals.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Trajectory {
    /// Time on the recording clock, s.
    pub t_s: Vec<f64>,
    /// Recorded angle φ (+ angle offset + zero drift), rad.
    pub phi_rad: Vec<f64>,
    /// Angular velocity φ̇ (per recorded second), rad/s.
    pub omega_rad_s: Vec<f64>,
    /// Flow speed V0(t) (with draft), m/s.
    pub v0_m_s: Vec<f64>,
    /// Generator power P = b·φ̇², W.
    pub power_w: Vec<f64>,
    /// Harvested energy ∫P dt, J.
    pub energy_j: Vec<f64>,
    /// Work done by the fluid on the plate, J.
    pub fluid_work_j: Vec<f64>,
    /// Energy dissipated by viscous damping and pivot friction, J.
    pub dissipated_j: Vec<f64>,
    /// Mechanical energy ½Jφ̇² + potential, J.
    pub mech_energy_j: Vec<f64>,
    /// Extrema of φ in time order (the release point, when released from rest, is the first).
    pub extrema: Vec<Extremum>,
    /// Changes of motion and of the control state.
    pub mode_changes: Vec<ModeChange>,
    /// Integrator counters.
    #[serde(skip)]
    pub stats: Stats,
}

impl Trajectory {
    /// The column names of [`Trajectory::to_csv`], with units.
    pub const CSV_HEADER: &'static str = "t_s,phi_rad,omega_rad_s,v0_m_s,power_w,energy_j,fluid_work_j,dissipated_j,mech_energy_j";

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// The samples as CSV with a header row.
    pub fn to_csv(&self) -> String {
        let mut s = String::with_capacity(self.len() * 120 + 100);
        s.push_str(Self::CSV_HEADER);
        s.push('\n');
        for i in 0..self.len() {
            use std::fmt::Write;
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{}",
                self.t_s[i],
                self.phi_rad[i],
                self.omega_rad_s[i],
                self.v0_m_s[i],
                self.power_w[i],
                self.energy_j[i],
                self.fluid_work_j[i],
                self.dissipated_j[i],
                self.mech_energy_j[i]
            );
        }
        s
    }

    /// Periods from every other extremum: (time of the later extremum, period) in s.
    pub fn periods(&self) -> Vec<(f64, f64)> {
        self.extrema.windows(3).map(|w| (w[2].t_s, w[2].t_s - w[0].t_s)).collect()
    }

    /// The first full period, s: from the first extremum (the release, when from rest) to the third.
    pub fn first_period_s(&self) -> Option<f64> {
        self.periods().first().map(|p| p.1)
    }

    /// Half-swing amplitudes |φ| at successive extrema, rad.
    pub fn amplitudes_rad(&self) -> Vec<f64> {
        self.extrema.iter().map(|e| e.phi_rad.abs()).collect()
    }

    /// Mean generator power over [t0, t1] (recording clock), W: harvested energy / duration.
    pub fn mean_power_w(&self, t0: f64, t1: f64) -> Option<f64> {
        if self.is_empty() || !(t1 > t0) {
            return None;
        }
        let at = |t: f64| -> f64 {
            let i = self.t_s.partition_point(|&x| x < t).min(self.len() - 1);
            if i == 0 {
                return self.energy_j[0];
            }
            let (ta, tb) = (self.t_s[i - 1], self.t_s[i]);
            let f = if tb > ta { ((t - ta) / (tb - ta)).clamp(0.0, 1.0) } else { 1.0 };
            self.energy_j[i - 1] + f * (self.energy_j[i] - self.energy_j[i - 1])
        };
        Some((at(t1) - at(t0)) / (t1 - t0))
    }

    /// Largest |ΔE_mech − (W_fluid − E_harvested − E_dissipated)| over the run, J.
    pub fn energy_balance_error_j(&self) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        let e0 = self.mech_energy_j[0];
        (0..self.len()).map(|i| ((self.mech_energy_j[i] - e0) - (self.fluid_work_j[i] - self.energy_j[i] - self.dissipated_j[i])).abs()).fold(0.0, f64::max)
    }
}

/// Why a simulation could not run.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A parameter was out of range.
    Param(ParamError),
    /// The integrator failed (at a time, for a reason).
    Integrate(IntegrateError),
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimError::Param(e) => e.fmt(f),
            SimError::Integrate(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for SimError {}

impl From<ParamError> for SimError {
    fn from(e: ParamError) -> Self {
        SimError::Param(e)
    }
}

impl From<IntegrateError> for SimError {
    fn from(e: IntegrateError) -> Self {
        SimError::Integrate(e)
    }
}

/// Check an initial state.
pub fn validate_initial(init: &Initial) -> Result<(), ParamError> {
    check_range("--phi0-deg", init.phi_rad.to_degrees(), -180.0, true, 180.0, true, "deg")?;
    check_range("--omega0", init.omega_rad_s, -1e3, true, 1e3, true, "rad/s")?;
    Ok(())
}

/// Simulate `params` from `init` (at t = 0) with output every `opts.dt_out_s`.
pub fn simulate(params: &Params, init: &Initial, opts: &SimOptions) -> Result<Trajectory, SimError> {
    let model = Model::new(params.clone())?;
    simulate_model(&model, init, opts)
}

/// [`simulate`] for a model already built.
pub fn simulate_model(model: &Model, init: &Initial, opts: &SimOptions) -> Result<Trajectory, SimError> {
    opts.validate()?;
    validate_initial(init)?;
    let fx = &model.params.effects;
    let (scale, sensor) = (fx.time_scale, Sensor::of(model));
    let mut camera = Camera::of(model);
    let n = (opts.t_end_s / opts.dt_out_s).floor() as usize + 1;
    let mut tr = Trajectory {
        t_s: Vec::with_capacity(n),
        phi_rad: Vec::with_capacity(n),
        omega_rad_s: Vec::with_capacity(n),
        v0_m_s: Vec::with_capacity(n),
        power_w: Vec::with_capacity(n),
        energy_j: Vec::with_capacity(n),
        fluid_work_j: Vec::with_capacity(n),
        dissipated_j: Vec::with_capacity(n),
        mech_energy_j: Vec::with_capacity(n),
        ..Trajectory::default()
    };
    if init.omega_rad_s == 0.0 {
        tr.extrema.push(Extremum { t_s: 0.0, phi_rad: sensor.angle(init.phi_rad, 0.0) });
    }
    let t_end_true = opts.t_end_s / scale;
    let needs_eval = model.params.damper_nms_per_rad > 0.0 || model.params.control.b_on.is_some_and(|b| b > 0.0);
    let mut next = 0usize;
    let y0 = [init.phi_rad, init.omega_rad_s, 0.0, 0.0, 0.0];
    let iopts = opts.integrator();
    let out = integrate::integrate(model, 0.0, y0, t_end_true, &iopts, |r| {
        match r {
            Report::Segment(d, mode) => {
                let t1 = d.t1();
                while next < n {
                    let t_rec = next as f64 * opts.dt_out_s;
                    let t = t_rec / scale;
                    if t > t1 * (1.0 + 1e-14) + 1e-14 {
                        break;
                    }
                    let y = d.eval(t.min(t1));
                    let seen = camera.seen(d, t.min(t1), y[0], y[1]);
                    let (omega, power) = if needs_eval || mode.motion != Motion::Free {
                        let e = model.eval(t, y[0], y[1], mode);
                        (e.omega, -e.torques.generator * e.omega)
                    } else {
                        (y[1], 0.0)
                    };
                    tr.t_s.push(t_rec);
                    tr.phi_rad.push(sensor.angle(seen, t_rec));
                    tr.omega_rad_s.push(omega / scale);
                    tr.v0_m_s.push(model.params.flow.v0(t) + model.params.effects.background_draft_m_s);
                    tr.power_w.push(power);
                    tr.energy_j.push(y[3]);
                    tr.fluid_work_j.push(y[2]);
                    tr.dissipated_j.push(y[4]);
                    tr.mech_energy_j.push(model.mechanical_energy(y[0], omega));
                    next += 1;
                }
                camera.step_done(d);
            }
            Report::Switch { k, t, y, from, to } => {
                let t_rec = t * scale;
                if k == 0 && from.motion == Motion::Free {
                    let seen = camera.at_turning_point(y[0]);
                    tr.extrema.push(Extremum { t_s: t_rec, phi_rad: sensor.angle(seen, t_rec) });
                }
                let what = match (from.motion, to.motion) {
                    (Motion::Free, Motion::Stuck) => Some("stick"),
                    (Motion::Stuck, Motion::Free) => Some("slip"),
                    (Motion::Free, Motion::TipLocked) => Some("tip lock"),
                    (Motion::TipLocked, Motion::Free) => Some("tip release"),
                    _ if from.ctrl_on != to.ctrl_on => Some(if to.ctrl_on { "control on" } else { "control off" }),
                    _ => None,
                };
                if let Some(what) = what {
                    tr.mode_changes.push(ModeChange { t_s: t_rec, what });
                }
            }
        }
        Go::Continue
    })?;
    tr.stats = out.stats;
    Ok(tr)
}

/// What a sensor reads at the sample times of a fit: [`sample_at`]'s output.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Samples {
    /// φ as an angle sensor records it (+ angle offset + zero drift ε·(t − t0)), rad.
    pub phi_rad: Vec<f64>,
    /// φ̇ as a gyroscope records it (the true rate, per true second, + gyroscope bias), rad/s.
    pub omega_rad_s: Vec<f64>,
    /// Extrema of φ (recording clock), for period and amplitude statistics.
    pub extrema: Vec<Extremum>,
}

/// The model sampled at the given recording-clock times, started at recording time `t0_s` in
/// state `init`. Times must be sorted and ≥ `t0_s`. This is the fitter's forward model: state
/// `[φ, φ̇]` only, dense output evaluated at each time, no energy columns.
///
/// The angle carries the angle sensor's effects (offset, zero drift counted from `t0_s`); the
/// rate is the gyroscope's: a gyroscope turns with the pendulum and reads the true φ̇, plus its
/// bias, whatever the recording clock does.
pub fn sample_at(model: &Model, init: &Initial, t0_s: f64, times_s: &[f64], rtol: f64, max_steps: u64) -> Result<Samples, SimError> {
    validate_initial(init)?;
    let fx = &model.params.effects;
    let (scale, sensor) = (fx.time_scale, Sensor::of(model));
    let mut camera = Camera::of(model);
    // The motion last sampled (seen, φ̇), which a time a rounding error past the end repeats.
    let mut last = (init.phi_rad, init.omega_rad_s);
    // Filled in place rather than pushed: on the page, built for size, `Vec::push` stayed a call
    // per sample (1 % of a diagnosis).
    let mut out = Samples { phi_rad: vec![0.0; times_s.len()], omega_rad_s: vec![0.0; times_s.len()], extrema: Vec::new() };
    let Some(&t_last) = times_s.last() else { return Ok(out) };
    if times_s[0] < t0_s || !t_last.is_finite() {
        return Err(SimError::Param(ParamError::new("sample times", times_s[0], format!("sorted finite times ≥ the start time {t0_s} s"))));
    }
    // In still air nothing in the forcing needs resolving: the step is limited only by a tenth
    // of the small-angle period (so no swing, and no sign change of φ̇, fits inside one step).
    let period = model.params.small_angle_period_s();
    let h_max = if model.params.flow.is_still() && period.is_finite() && period > 0.0 { (0.1 * period).clamp(0.005, 0.5) } else { 0.05 };
    let iopts = Options { max_steps, h_max, ..sample_tolerance(rtol, init, period) };
    let t_end = (t_last - t0_s) / scale;
    let mut next = 0usize;
    let (phi, omega, extrema) = (&mut out.phi_rad[..], &mut out.omega_rad_s[..], &mut out.extrema);
    integrate::integrate(model, 0.0, [init.phi_rad, init.omega_rad_s], t_end, &iopts, |r| {
        match r {
            Report::Segment(d, _) => {
                let t1 = d.t1();
                while next < times_s.len() {
                    let t = (times_s[next] - t0_s) / scale;
                    if t > t1 * (1.0 + 1e-14) + 1e-14 {
                        break;
                    }
                    // Not `t.min(t1)`: on wasm32 that is a call of libm's fmin (NaN rules),
                    // and neither is NaN.
                    let t = if t < t1 { t } else { t1 };
                    let (p, w) = (d.eval_component(t, 0), d.eval_component(t, 1));
                    let seen = camera.seen(d, t, p, w);
                    phi[next] = sensor.angle(seen, times_s[next] - t0_s);
                    omega[next] = sensor.rate(w);
                    last = (seen, w);
                    next += 1;
                }
                camera.step_done(d);
            }
            Report::Switch { k, t, y, from, .. } => {
                if k == 0 && from.motion == Motion::Free {
                    let seen = camera.at_turning_point(y[0]);
                    extrema.push(Extremum { t_s: t0_s + t * scale, phi_rad: sensor.angle(seen, t * scale) });
                }
            }
        }
        Go::Continue
    })?;
    // The last time can fall a rounding error past the final segment.
    // Indexed: the zipped form is 0.25 KB more of the page's wasm.
    #[allow(clippy::needless_range_loop)]
    for k in next..times_s.len() {
        out.phi_rad[k] = sensor.angle(last.0, times_s[k] - t0_s);
        out.omega_rad_s[k] = sensor.rate(last.1);
    }
    Ok(out)
}

/// The step controller's tolerances for a sampled run asked for accuracy `rtol`: a global error
/// about that of DOPRI5 under a relative control at `rtol` (the measure [`crate::fit::fit_rtol`]
/// is calibrated in), reached with fewer steps.
///
/// A relative control (`atol` ≪ `rtol`·|y|) tightens at every zero of φ and of φ̇, twice a
/// swing each, though the error that matters to a fit is absolute, on the scale of the swing: on
/// the string record's fits 16 % of its steps were rejected there. Here the absolute part is
/// the swing's amplitude A (from the start state, A = √(φ0² + (φ̇0/ω_n)²), ω_n = 2π/period) times
/// the relative one, and both are a third of `rtol`, which keeps the raw error where it was.
/// Measured on the string record's first long fit evaluation (251 s, against rtol 1e-12, a probe
/// outside the tree): relative control at 6.9e-7, 9.9e-4 rad RMS in 52,863 right-hand sides,
/// 1,446 steps rejected; this one, 9.4e-4 rad in 42,993, 119 rejected (1.23 × fewer; at half the
/// error 1.25 ×). Where the swing decays to a fraction of a degree the relative control is the
/// more accurate late in the record; on the test's two decays
/// (`tests::the_fits_step_control_keeps_the_error_with_fewer_evaluations`) both stay inside half
/// of rtol·A a cycle, the measure [`crate::fit::fit_rtol`] is built on (the string record's raw
/// error is about 3 rtol·A a cycle under either control, nearly all of it a clock error the
/// fitted ω_n takes up: `fit_rtol`'s doc).
fn sample_tolerance(rtol: f64, init: &Initial, period_s: f64) -> Options {
    let omega_n = if period_s.is_finite() && period_s > 0.0 { std::f64::consts::TAU / period_s } else { f64::INFINITY };
    // √ rather than hypot: a wasm instruction, where hypot links libm into the page.
    let amplitude_rad = (init.phi_rad * init.phi_rad + (init.omega_rad_s / omega_n).powi(2)).sqrt();
    let rtol = rtol / 3.0;
    // The floor (0.03 rad, where this atol meets the old rtol/100) for a start at rest in the
    // zero, which only a flow or a control moves; on φ̇ the same atol in rad/s, which a slow
    // pendulum (ω_n < 1 rad/s) scales down so that it is no looser on φ̇ than on φ.
    Options { rtol, atol: rtol * amplitude_rad.max(0.03) * omega_n.min(1.0), ..Options::default() }
}

/// What a sensor adds to the motion it records, the one place its terms enter a recording (the
/// samples a fit compares, [`sample_at`]; a simulation's angle column, [`simulate_model`]; a
/// synthetic video's bob, `track::render`): an angle sensor records φ + δ + ε·(t − t0) (angle
/// offset δ, zero drift ε, t − t0 the data time since the model's start), a gyroscope φ̇ + b_g
/// (bias b_g; a simulation's φ̇ column is the true motion, as its help says). [`sensor_term_slope`]
/// is the derivative of these by each term.
#[derive(Clone, Copy, Debug)]
pub struct Sensor {
    offset_rad: f64,
    drift_rad_s: f64,
    bias_rad_s: f64,
}

impl Sensor {
    /// The sensor terms of `model`'s effects.
    pub fn of(model: &Model) -> Sensor {
        let fx = &model.params.effects;
        Sensor { offset_rad: fx.angle_offset_rad, drift_rad_s: fx.zero_drift_rad_s, bias_rad_s: fx.gyro_bias_rad_s }
    }

    /// The angle recorded of the angle `seen`, `t_since_start_s` after the model's start.
    #[inline]
    pub fn angle(&self, seen: f64, t_since_start_s: f64) -> f64 {
        seen + self.offset_rad + self.drift_rad_s * t_since_start_s
    }

    /// The rate a gyroscope records of φ̇ = `w`.
    #[inline]
    pub fn rate(&self, w: f64) -> f64 {
        w + self.bias_rad_s
    }
}

/// How what a sensor records changes with one of its own terms: ∂(recorded)/∂θ at a sample
/// `t_since_start_s` after the model's start, for the terms [`Sensor`] adds to the motion
/// (φ + δ + ε·(t − t0) for an angle record, φ̇ + b_g for a rate record): 1 for the angle offset
/// δ and the gyroscope bias b_g, t − t0 for the zero drift ε. `None` for anything else (the
/// motion's own parameters, the clock, a term the record's sensor does not add), which only a
/// simulation can tell. The recorded value is affine in these terms and the motion does not
/// depend on them, so a fit need not simulate to difference them.
pub fn sensor_term_slope(effect: Effect, observable: Observable, t_since_start_s: f64) -> Option<f64> {
    match (effect, observable) {
        (Effect::AngleOffset, Observable::Angle) | (Effect::GyroBias, Observable::AngularVelocity) => Some(1.0),
        (Effect::ZeroDrift, Observable::Angle) => Some(t_since_start_s),
        _ => None,
    }
}

/// What a camera records of the swing's angle: the swing itself, or its projection once its
/// plane turns (`conical_swing`, [`crate::model::conical`]), the turn carried from the run's
/// t = 0 along the integrator's accepted steps.
struct Camera(Option<PlaneTurn>);

impl Camera {
    fn of(model: &Model) -> Camera {
        let omega_n = std::f64::consts::TAU / model.params.small_angle_period_s();
        Camera(ConicalView::new(model.params.effects.conical_swing_ratio2, omega_n).map(|v| PlaneTurn::new(v, 0.0)))
    }

    /// The angle seen at time `t` (the model's clock) inside the step `d`, with the state
    /// (φ, φ̇) there.
    fn seen<const N: usize>(&mut self, d: &Dense<N>, t: f64, phi: f64, omega: f64) -> f64 {
        match &mut self.0 {
            Some(turn) => {
                turn.advance(t, |s| (d.eval_component(s, 0), d.eval_component(s, 1)));
                turn.seen(phi, omega)
            }
            None => phi,
        }
    }

    /// Carry the turn to the end of step `d`, before the next step begins there.
    fn step_done<const N: usize>(&mut self, d: &Dense<N>) {
        if let Some(turn) = &mut self.0 {
            turn.advance(d.t1(), |s| (d.eval_component(s, 0), d.eval_component(s, 1)));
        }
    }

    /// The angle seen at a turning point (φ̇ = 0) at the last time reached.
    fn at_turning_point(&self, phi: f64) -> f64 {
        self.0.as_ref().map_or(phi, |turn| turn.seen(phi, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_land_on_the_grid_including_both_ends() {
        let opts = SimOptions { t_end_s: 1.0, dt_out_s: 0.25, ..SimOptions::default() };
        let tr = simulate(&Params::default(), &Initial::default(), &opts).unwrap();
        assert_eq!(tr.t_s, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert!((tr.phi_rad[0] - 29.7f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn bad_options_are_errors_naming_the_flag() {
        let e = simulate(&Params::default(), &Initial::default(), &SimOptions { t_end_s: -1.0, ..SimOptions::default() }).unwrap_err();
        assert!(e.to_string().contains("--t-end"), "{e}");
        let e = simulate(&Params::default(), &Initial::default(), &SimOptions { t_end_s: 1e5, dt_out_s: 1e-5, ..SimOptions::default() }).unwrap_err();
        assert!(e.to_string().contains("--dt-out"), "{e}");
        let e = simulate(&Params::default(), &Initial { phi_rad: f64::NAN, omega_rad_s: 0.0 }, &SimOptions::default()).unwrap_err();
        assert!(e.to_string().contains("--phi0-deg"), "{e}");
    }

    /// The slopes a fit uses instead of simulating are those of the simulation itself: each
    /// sensor term moved by h moves every recorded sample by h·slope, and the motion not at all.
    #[test]
    fn sensor_term_slopes_are_the_samples_differences() {
        let mut params = Params::default();
        params.effects.viscous_damping_nms = 2e-4;
        let init = Initial { phi_rad: 0.5, omega_rad_s: 0.0 };
        let (t0, times): (f64, Vec<f64>) = (0.3, (0..200).map(|i| 0.3 + 0.05 * i as f64).collect());
        let base = sample_at(&Model::new(params.clone()).unwrap(), &init, t0, &times, 1e-9, 1_000_000).unwrap();
        let terms = [(Effect::AngleOffset, Observable::Angle), (Effect::ZeroDrift, Observable::Angle), (Effect::GyroBias, Observable::AngularVelocity)];
        for (effect, observable) in terms {
            let h = 1e-3;
            let mut moved = params.clone();
            *moved.effects.field_mut(effect) += h;
            let s = sample_at(&Model::new(moved).unwrap(), &init, t0, &times, 1e-9, 1_000_000).unwrap();
            let (a, b, other_a, other_b) = match observable {
                Observable::Angle => (&s.phi_rad, &base.phi_rad, &s.omega_rad_s, &base.omega_rad_s),
                Observable::AngularVelocity => (&s.omega_rad_s, &base.omega_rad_s, &s.phi_rad, &base.phi_rad),
            };
            for (i, &t) in times.iter().enumerate() {
                let slope = sensor_term_slope(effect, observable, t - t0).unwrap();
                assert!(((a[i] - b[i]) / h - slope).abs() < 1e-9, "{effect}: sample {i}: {} against {slope}", (a[i] - b[i]) / h);
                assert_eq!(other_a[i], other_b[i], "{effect} moved the other channel");
            }
        }
        // Every other unknown needs a simulation, and a term the sensor does not add has no slope.
        for e in Effect::ALL.into_iter().filter(|e| !terms.iter().any(|t| t.0 == *e)) {
            assert_eq!(sensor_term_slope(e, Observable::Angle, 1.0), None, "{e}");
            assert_eq!(sensor_term_slope(e, Observable::AngularVelocity, 1.0), None, "{e}");
        }
        assert_eq!(sensor_term_slope(Effect::GyroBias, Observable::Angle, 1.0), None);
        assert_eq!(sensor_term_slope(Effect::AngleOffset, Observable::AngularVelocity, 1.0), None);
    }

    /// The step control of the fits' simulations ([`sample_tolerance`]) keeps the error on the
    /// scale of the swing that [`crate::fit::fit_rtol`] is calibrated in (that of a relative
    /// control at the same `rtol`, about rtol·A a cycle) and takes fewer right-hand sides: free
    /// decays of 100 periods from 80° with the paper's drag, a light plate (down to half a degree)
    /// and a twenty times heavier one (still 8° at the end), sampled 20 times a period against
    /// rtol 1e-12.
    #[test]
    fn the_fits_step_control_keeps_the_error_with_fewer_evaluations() {
        for (mass_factor, name) in [(1.0, "light"), (20.0, "heavy")] {
            let mut params = Params::default();
            params.mass_kg *= mass_factor;
            let model = Model::new(params).unwrap();
            let init = Initial { phi_rad: 80f64.to_radians(), omega_rad_s: 0.0 };
            let period = model.params.small_angle_period_s();
            let (cycles, h_max) = (100.0, 0.1 * period);
            let times: Vec<f64> = (1..=2000).map(|i| i as f64 * cycles * period / 2000.0).collect();
            let run = |o: Options| {
                let (mut phi, mut next) = (Vec::new(), 0);
                let out =
                    integrate::integrate(&model, 0.0, [init.phi_rad, init.omega_rad_s], cycles * period, &Options { h_max, max_steps: 10_000_000, ..o }, |r| {
                        if let Report::Segment(d, _) = r {
                            while next < times.len() && times[next] <= d.t1() * (1.0 + 1e-14) {
                                phi.push(d.eval_component(times[next].min(d.t1()), 0));
                                next += 1;
                            }
                        }
                        Go::Continue
                    })
                    .unwrap();
                (phi, out.stats)
            };
            let (truth, _) = run(Options { rtol: 1e-12, atol: 1e-14, ..Options::default() });
            let error = |phi: &[f64]| phi.iter().zip(&truth).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            for rtol in [1e-6, 1e-7] {
                let (relative, rel_stats) = run(Options { rtol, atol: rtol * 1e-2, ..Options::default() });
                let (ours, our_stats) = run(sample_tolerance(rtol, &init, period));
                let (e_rel, e_ours) = (error(&relative), error(&ours));
                let stats =
                    format!("{} and {} right-hand sides, {} and {} rejected", our_stats.rhs_evals, rel_stats.rhs_evals, our_stats.rejected, rel_stats.rejected);
                // fit_rtol's budget: rtol·A per cycle (5 % of the noise over the record).
                assert!(e_ours < 0.5 * rtol * init.phi_rad * cycles, "{name}, rtol {rtol}: error {e_ours:.2e} rad past the budget");
                if name == "heavy" {
                    assert!(e_ours < 1.5 * e_rel, "{name}, rtol {rtol}: error {e_ours:.2e} rad against the relative control's {e_rel:.2e}");
                }
                assert!((our_stats.rhs_evals as f64) < 0.85 * rel_stats.rhs_evals as f64, "{name}, rtol {rtol}: {stats}");
            }
        }
    }
}
