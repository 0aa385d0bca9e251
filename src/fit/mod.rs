//! Fitting the model to a measured φ(t), and comparing the paper's C values with a record.
//!
//! One way to fit everything: a [`Setup`] (the model's parameters and the state at the record's
//! first sample) and a list of [`Free`] unknowns; [`fit`] runs Levenberg–Marquardt ([`lm`]) on
//! the residual *data − model* at the data times, each evaluation a simulation at rtol 1e-10, and
//! returns values with standard uncertainties from the Jacobian.
//!
//! Two ways to describe the pendulum:
//! - **plate** (the paper's): geometry L, B, m, ρ given; C free or fixed;
//! - **lumped** (geometry-free, for pendulums that are not the paper's plate): the natural
//!   frequency ω_n [rad/s] and the drag factor k [1/rad] of φ̈ = −ω_n² sin φ − k φ̇|φ̇| are
//!   fitted. They are mapped onto a virtual plate (L = 3g/2ω_n², m = 1 kg, B = 0.1 m, C = 0 and
//!   fluid density ρ = 4mk/(3BL²)) so that every effect of the model applies unchanged; effect
//!   parameters are then per this virtual plate (J = mL²/3), and are best read as ratios
//!   (β/J, τ_f/(m·g·L/2), …), which the diagnosis reports.

pub mod lm;
pub mod robust;
// Native only: the page does not run it, and its callers of this module's helpers change how
// the page's wasm inlines them (+0.4 KB gzipped though nothing there reaches it).
#[cfg(not(target_arch = "wasm32"))]
pub mod shooting;
pub mod slips;
pub mod swings;

use serde::Serialize;

use crate::data::Measurement;
use crate::model::{Effect, Flow, Initial, Model, Observable, Params, Scale};
use crate::sim::{Extremum, Samples, sample_at, sensor_term_slope};
use crate::trig;
pub use swings::{HalfSwing, half_swings, mean_period_s, median, noise_rad};

/// The tightest tolerance a fit integrates at (a record with no measurable noise).
pub const FIT_RTOL: f64 = 1e-8;
/// The loosest tolerance a fit integrates at, where the right-hand side is smooth inside each
/// mode (still air, no dry friction): the forward-difference Jacobian (step 1e-5 in scaled units)
/// is still smooth there; on the five measured records every ΔBIC, RMS and verdict is the same as
/// at 1e-8 to three digits, in 2.3× less time (`scripts/bench-realdata.sh`).
pub const FIT_RTOL_LOOSEST: f64 = 1e-6;
/// The loosest tolerance with dry friction or a flow: stick events and the fluid torque's
/// change of form along the plate make the solution less smooth in the parameters, and at 1e-6
/// the realistic blind series lost 3 of 40 cases (friction and draft fits stalled); at 1e-7 none.
pub const FIT_RTOL_LOOSEST_NONSMOOTH: f64 = 1e-7;

/// The integration tolerance of the fits to a record: as loose as keeps the solver's global error
/// at most 5 % of the measurement noise `noise_rad` over `cycles` swings of amplitude
/// `amplitude_rad`, within [[`FIT_RTOL`], [`FIT_RTOL_LOOSEST`]] (a fit tightens it to
/// [`FIT_RTOL_LOOSEST_NONSMOOTH`] where the model is not smooth, [`Setup::rtol_for`]).
///
/// The phase error of DOPRI5 grows about linearly with the swing count, by about `rtol · A` per
/// cycle (measured: 6.2e-4 rad after 337 cycles of 86° at rtol 1e-6, against rtol 1e-8), so
/// `rtol = 0.05 σ / (A · cycles)`. A solver error that small moves no fit by more than a twentieth
/// of its noise. Measured again 2026-12-22 against rtol 1e-12, on the lumped model of the 371 s
/// string record (86°, ω_n 5.7 rad/s, k 0.0028/rad, 325 cycles, σ = 6.9e-3 rad, so rtol 6.9e-7):
/// the raw error is larger, 7.1e-4 rad RMS (≈ 3 rtol·A per cycle, 10 % of σ), but nearly all of
/// it is a clock error of 2e-6 that the fitted ω_n takes up; what is left after that rescaling is
/// 6.1e-5 rad RMS (0.9 % of σ; with dry or viscous friction 4.3e-5 and 2.8e-5 rad).
pub fn fit_rtol(noise_rad: f64, amplitude_rad: f64, cycles: f64) -> f64 {
    let r = 0.05 * noise_rad / (amplitude_rad.abs().max(1e-3) * cycles.max(1.0));
    if r.is_finite() { r.clamp(FIT_RTOL, FIT_RTOL_LOOSEST) } else { FIT_RTOL }
}
/// Records longer than this are subsampled evenly for fitting (speed; the fit quality is set by
/// the number of cycles, not the sample rate).
pub const MAX_FIT_POINTS: usize = 1500;

/// Angles beyond this are not a pendulum record (≈ 160 turns), rad.
pub const MAX_ANGLE_RAD: f64 = 1e3;
/// At most this many cycles are fitted (a record of more is cut there, with a note), so that a
/// diagnosis of an hour at 1 Hz takes seconds, not minutes.
pub const MAX_FIT_CYCLES: usize = 500;
/// A subsampled record keeps at least this many samples per period (peaks and crossings stay
/// resolved however long the record).
pub const SAMPLES_PER_PERIOD: usize = 24;

/// Virtual plate of the lumped model: mass, kg.
const LUMPED_MASS_KG: f64 = 1.0;
/// Virtual plate of the lumped model: width, m.
const LUMPED_WIDTH_M: f64 = 0.1;

/// An unknown of a fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Free {
    /// φ at the first sample, rad.
    Phi0,
    /// φ̇ at the first sample, rad/s.
    Omega0,
    /// The interaction coefficient C (plate mode).
    InteractionC,
    /// ω_n, rad/s (lumped mode).
    NaturalFreq,
    /// k, 1/rad (lumped mode).
    DragFactor,
    /// An effect (see [`crate::model::Effect`]), in SI units.
    Effect(Effect),
}

impl Free {
    /// A number for the unknown (an effect's from its place in the enum), for [`Fit::to_f64s`].
    fn code(self) -> f64 {
        match self {
            Free::Phi0 => 0.0,
            Free::Omega0 => 1.0,
            Free::InteractionC => 2.0,
            Free::NaturalFreq => 3.0,
            Free::DragFactor => 4.0,
            Free::Effect(e) => 5.0 + e as u8 as f64,
        }
    }

    /// A display name with unit.
    pub fn name(&self) -> String {
        match self {
            Free::Phi0 => "phi0_rad".into(),
            Free::Omega0 => "omega0_rad_s".into(),
            Free::InteractionC => "C".into(),
            Free::NaturalFreq => "omega_n_rad_s".into(),
            Free::DragFactor => "drag_factor_per_rad".into(),
            Free::Effect(e) => e.param_name(),
        }
    }
}

/// The model being fitted and its state at the first sample.
#[derive(Clone, Debug, Serialize)]
pub struct Setup {
    /// Parameters (geometry, fluid, effects). In lumped mode the geometry is derived.
    pub params: Params,
    /// Lumped mode: (ω_n rad/s, k 1/rad); `None` in plate mode.
    pub lumped: Option<(f64, f64)>,
    /// State at `t0_s`.
    pub init: Initial,
    /// Data time at which the model starts, s.
    pub t0_s: f64,
}

impl Setup {
    /// Plate mode: `params` as given, still air.
    pub fn plate(params: &Params, init: Initial, t0_s: f64) -> Setup {
        let mut p = params.clone();
        p.flow = Flow::Still;
        Setup { params: p, lumped: None, init, t0_s }
    }

    /// Lumped mode with natural frequency `omega_n` and drag factor `k`.
    pub fn lumped(omega_n: f64, k: f64, init: Initial, t0_s: f64) -> Setup {
        let mut s = Setup { params: Params::default(), lumped: Some((omega_n, k)), init, t0_s };
        s.sync_lumped();
        s
    }

    fn sync_lumped(&mut self) {
        if let Some((w, k)) = self.lumped {
            let p = &mut self.params;
            p.length_m = 3.0 * p.gravity_m_s2 / (2.0 * w * w);
            p.mass_kg = LUMPED_MASS_KG;
            p.width_m = LUMPED_WIDTH_M;
            p.interaction_c = 0.0;
            p.density_kg_m3 = 4.0 * LUMPED_MASS_KG * k / (3.0 * LUMPED_WIDTH_M * p.length_m * p.length_m);
        }
    }

    /// The plate's own inertia J, kg·m² (virtual in lumped mode).
    pub fn plate_inertia(&self) -> f64 {
        self.params.plate_inertia_kgm2()
    }

    /// Gravity's small-angle stiffness m·g·L/2, N·m/rad.
    pub fn gravity_stiffness(&self) -> f64 {
        self.scale().gravity_stiffness_nm_per_rad
    }

    /// The plate's scales (J, m·g·L/2, L, …) effect magnitudes are measured against.
    pub fn scale(&self) -> Scale {
        Scale::of(&self.params)
    }

    /// Current value of an unknown.
    pub fn get(&self, f: Free) -> f64 {
        let e = &self.params.effects;
        match f {
            Free::Phi0 => self.init.phi_rad,
            Free::Omega0 => self.init.omega_rad_s,
            Free::InteractionC => self.params.interaction_c,
            Free::NaturalFreq => self.lumped.map(|l| l.0).unwrap_or(f64::NAN),
            Free::DragFactor => self.lumped.map(|l| l.1).unwrap_or(f64::NAN),
            Free::Effect(effect) => e.si(effect),
        }
    }

    /// Set an unknown (no range check: the fitter keeps it inside [`Setup::bounds`]).
    pub fn set(&mut self, f: Free, v: f64) {
        let e = &mut self.params.effects;
        match f {
            Free::Phi0 => self.init.phi_rad = v,
            Free::Omega0 => self.init.omega_rad_s = v,
            Free::InteractionC => self.params.interaction_c = v,
            Free::NaturalFreq => {
                if let Some(l) = &mut self.lumped {
                    l.0 = v;
                }
                self.sync_lumped();
            }
            Free::DragFactor => {
                if let Some(l) = &mut self.lumped {
                    l.1 = v;
                }
                self.sync_lumped();
            }
            Free::Effect(effect) => *e.field_mut(effect) = v,
        }
    }

    /// A typical size of each unknown (for scaling) and its bounds, SI units (an effect's from
    /// its descriptor, [`crate::model::EffectInfo::fit`]).
    pub fn scale_and_bounds(&self, f: Free) -> (f64, f64, f64) {
        match f {
            Free::Phi0 => (0.1, -3.0, 3.0),
            Free::Omega0 => (1.0, -50.0, 50.0),
            Free::InteractionC => (0.1, -1.0, 50.0),
            Free::NaturalFreq => (1.0, 0.05, 500.0),
            Free::DragFactor => (0.1, 0.0, 1e3),
            Free::Effect(effect) => (effect.info().fit)(&self.scale()),
        }
    }

    /// The tolerance of a fit of unknowns `free` from this setup to a record whose own
    /// tolerance is `rtol` ([`Prepared::rtol`]): at most [`FIT_RTOL_LOOSEST_NONSMOOTH`] where dry
    /// friction or a flow is present or fitted. One tolerance for the whole fit: the Jacobian's
    /// differences must not mix two solver errors.
    pub fn rtol_for(&self, rtol: f64, free: &[Free]) -> f64 {
        let p = &self.params;
        let rough = p.effects.coulomb_friction_nm != 0.0
            || !p.flow.is_still()
            || p.effects.background_draft_m_s != 0.0
            || free.iter().any(|f| matches!(f, Free::Effect(Effect::CoulombFriction | Effect::BackgroundDraft)));
        if rough { rtol.min(FIT_RTOL_LOOSEST_NONSMOOTH) } else { rtol }
    }

    /// The model at the data times, integrated at relative tolerance `rtol`: φ as an angle
    /// sensor records it, φ̇ as a gyroscope does, and the model's extrema. Private: against a
    /// record, [`Prepared::simulate`] runs it and counts it.
    fn predict(&self, t: &[f64], rtol: f64) -> Result<Samples, FitError> {
        let model = Model::new(self.params.clone()).map_err(|e| FitError(e.to_string()))?;
        sample_at(&model, &self.init, self.t0_s, t, rtol, 2_000_000).map_err(|e| FitError(e.to_string()))
    }
}

/// The simulations run against one record, counted in one place ([`Prepared::simulate`], the
/// only way a fit, a check or a follow-up simulates the model at a record's times). Every copy
/// and window of the record ([`Prepared::prefix`], [`Prepared::with_observed`]) shares the
/// count, so a diagnosis reads its total as the difference of two [`SimCount::get`]s, on any
/// number of threads.
#[derive(Clone, Debug, Default)]
pub struct SimCount(std::sync::Arc<std::sync::atomic::AtomicUsize>);

impl SimCount {
    /// Simulations so far.
    pub fn get(&self) -> usize {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }

    fn add(&self) {
        self.add_n(1);
    }

    /// Count `n` simulations run elsewhere for this record (another worker's, for a diagnosis
    /// shared between two).
    pub fn add_n(&self, n: usize) {
        self.0.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
    }
}

/// A record prepared for fitting.
///
/// An angular-velocity record (a gyroscope swinging with the pendulum) is fitted on its rate,
/// `rate_rad_s`: the model's φ̇ against the measured φ̇, so no integral, and no integration drift,
/// enters the fit. Its `phi_rad` is then an *analysis angle*, the rate's integral less its running
/// one-period mean: it gives the start values, the swing analysis (half-periods, amplitudes,
/// decrements, the release) and the phase check the same way an angle record does, and is never
/// fitted (a slow drift of the integral shifts the centre the swing analysis measures about, not
/// the half-periods or amplitudes it measures).
#[derive(Clone, Debug, Serialize)]
pub struct Prepared {
    /// Times from the model's start on (release detected), s.
    pub t_s: Vec<f64>,
    /// Angles, rad (an angular-velocity record's analysis angle).
    pub phi_rad: Vec<f64>,
    /// Estimated noise of `phi_rad`, rad.
    pub noise_rad: f64,
    /// What the record measures, and so what is fitted.
    pub observable: Observable,
    /// The measured φ̇ of an angular-velocity record, rad/s (empty for an angle record).
    pub rate_rad_s: Vec<f64>,
    /// Estimated noise of what is fitted: rad for an angle record, rad/s for a rate record.
    pub fit_noise: f64,
    /// Relative tolerance of every simulation fitted to this record ([`fit_rtol`]).
    pub rtol: f64,
    /// Where the model starts (data time), s.
    pub t_start_s: f64,
    /// True when a hold before release was detected.
    pub released_from_hold: bool,
    /// Where the free decay ends before the record does ([`find_end`]), the rest cut.
    pub end: Option<FreeDecayEnd>,
    /// Where the model starts and why, where that is not simply the first sample: the release
    /// found ([`find_release`]) or the start set by hand.
    pub release: Option<String>,
    /// Remarks for the report.
    pub notes: Vec<String>,
    /// The simulations run against this record and its copies.
    #[serde(skip)]
    pub sims: SimCount,
}

impl Prepared {
    /// `setup` simulated at the times `t_s` (the record's, or a planned experiment's), counted
    /// in [`Prepared::sims`].
    pub fn simulate(&self, setup: &Setup, t_s: &[f64], rtol: f64) -> Result<Samples, FitError> {
        self.sims.add();
        setup.predict(t_s, rtol)
    }

    /// `setup`'s counterpart of [`Prepared::observed`] at the record's times (counted).
    pub fn predict(&self, setup: &Setup, rtol: f64) -> Result<Vec<f64>, FitError> {
        Ok(self.model_observed(self.simulate(setup, &self.t_s, rtol)?))
    }

    /// The fitted data: the angle (rad), or an angular-velocity record's rate (rad/s).
    pub fn observed(&self) -> &[f64] {
        match self.observable {
            Observable::Angle => &self.phi_rad,
            Observable::AngularVelocity => &self.rate_rad_s,
        }
    }

    /// The model's counterpart of [`Prepared::observed`] in a prediction.
    pub fn model_observed(&self, s: Samples) -> Vec<f64> {
        match self.observable {
            Observable::Angle => s.phi_rad,
            Observable::AngularVelocity => s.omega_rad_s,
        }
    }

    /// The first `k` samples.
    pub fn prefix(&self, k: usize) -> Prepared {
        let k = k.min(self.t_s.len());
        Prepared {
            t_s: self.t_s[..k].to_vec(),
            phi_rad: self.phi_rad[..k].to_vec(),
            rate_rad_s: self.rate_rad_s[..k.min(self.rate_rad_s.len())].to_vec(),
            ..self.clone()
        }
    }

    /// The same record with `values` in place of what is fitted ([`Prepared::observed`]): the
    /// angle, or an angular-velocity record's rate. The swing analysis' angle of a rate record
    /// is kept.
    pub fn with_observed(&self, values: Vec<f64>) -> Prepared {
        let mut p = self.clone();
        match self.observable {
            Observable::Angle => p.phi_rad = values,
            Observable::AngularVelocity => p.rate_rad_s = values,
        }
        p
    }

    /// The unit of what is fitted, in degrees: "°" or "°/s".
    pub fn unit_deg(&self) -> &'static str {
        match self.observable {
            Observable::Angle => "°",
            Observable::AngularVelocity => "°/s",
        }
    }
}

/// The analysis angle of an angular-velocity record (see [`Prepared`]): the trapezoid integral of
/// `rate`, less its running mean over one period (the period from the rate's zero crossings);
/// and that period, s (NaN when the rate does not cross zero twice).
fn analysis_angle(t: &[f64], rate: &[f64]) -> (Vec<f64>, f64) {
    let n = t.len();
    let mut theta = vec![0.0; n];
    for i in 1..n {
        theta[i] = theta[i - 1] + 0.5 * (rate[i] + rate[i - 1]) * (t[i] - t[i - 1]);
    }
    // Zero crossings of the rate about its median, with hysteresis, are half a period apart.
    let at: Vec<f64> = crossings(rate, noise_rad(rate)).into_iter().map(|i| t[i]).collect();
    let gaps: Vec<f64> = at.windows(2).map(|w| w[1] - w[0]).collect();
    if gaps.is_empty() {
        return (theta, f64::NAN);
    }
    let period = 2.0 * median(&gaps);
    // Running mean over one whole period (prefix sums of the trapezoid areas): centred on the
    // sample, and shifted inside the record near its ends, so that it always spans a whole swing
    // (a half-period window at an end would average half a swing, off by up to 2A/π).
    let mut area = vec![0.0; n];
    for i in 1..n {
        area[i] = area[i - 1] + 0.5 * (theta[i] + theta[i - 1]) * (t[i] - t[i - 1]);
    }
    let (first, last) = (t[0], t[n - 1]);
    let angle = (0..n)
        .map(|i| {
            let a = (t[i] - 0.5 * period).min(last - period).max(first);
            let (lo, hi) = (t.partition_point(|&x| x < a), t.partition_point(|&x| x <= a + period).saturating_sub(1));
            let span = t[hi] - t[lo.min(hi)];
            let mean = if span > 0.0 { (area[hi] - area[lo.min(hi)]) / span } else { theta[i] };
            theta[i] - mean
        })
        .collect();
    (angle, period)
}

/// Rows of a rate record (times and rates both present).
fn t_len_rate(m: &Measurement, rate_only: bool) -> usize {
    if rate_only { m.t_s.len().min(m.omega_rad_s.len()) } else { 0 }
}

/// Detect the release (a record that starts with the pendulum held still), cut the record there
/// or at `t_start_s` if given, and subsample long records to [`MAX_FIT_POINTS`]. An
/// angular-velocity record is fitted on its rate (see [`Prepared`]).
pub fn prepare(m: &Measurement, t_start_s: Option<f64>) -> Result<Prepared, FitError> {
    prepare_with(m, t_start_s, true)
}

/// [`prepare`], with the end of the free decay found and cut ([`find_end`]) only if `cut_end`
/// (the misspecified series' visibility fits a known free span whole).
pub fn prepare_with(m: &Measurement, t_start_s: Option<f64>, cut_end: bool) -> Result<Prepared, FitError> {
    let rate_only = m.phi_rad.is_empty() && !m.omega_rad_s.is_empty();
    if let Some(bad) = m.omega_rad_s.iter().position(|x| !x.is_finite()).filter(|_| rate_only) {
        return Err(FitError(format!("sample {} has φ̇ = {} rad/s: every rate must be a finite number", bad + 1, m.omega_rad_s[bad])));
    }
    let n_rate = t_len_rate(m, rate_only);
    let (analysis, rate_period) = if rate_only { analysis_angle(&m.t_s[..n_rate], &m.omega_rad_s[..n_rate]) } else { (vec![], f64::NAN) };
    let (t, phi) = (&m.t_s, if rate_only { &analysis } else { &m.phi_rad });
    let n = t.len().min(phi.len());
    if n < 20 {
        return Err(FitError(format!("the record has {n} samples; a fit needs at least 20")));
    }
    if let Some(bad) = phi[..n].iter().position(|x| !x.is_finite() || x.abs() > MAX_ANGLE_RAD) {
        return Err(FitError(format!(
            "sample {} has φ = {:e} rad: a pendulum record stays within ±{MAX_ANGLE_RAD} rad (wrong column or unit?)",
            bad + 1,
            phi[bad]
        )));
    }
    let mut sigma = noise_rad(&phi[..n.min(200_000)]);
    if rate_only && n > 1 {
        // The integral of the rate's noise wanders by σ_ω·√(Δt·T) over a period: the noise the
        // swing analysis must not take for swings (once a rubbing pendulum has stopped, say).
        let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
        let wander = noise_rad(&m.omega_rad_s[..n]) * (dt * rate_period).sqrt();
        if wander.is_finite() {
            sigma = sigma.max(wander);
        }
    }
    let mut notes = vec![];
    let mut release = None;
    let mut start = 0usize;
    let mut released_from_hold = false;
    if let Some(ts) = t_start_s {
        if !ts.is_finite() || ts >= t[n - 1] {
            return Err(FitError(format!("the start time {ts} s is not inside the record ({} s to {} s)", t[0], t[n - 1])));
        }
        start = t.partition_point(|&x| x < ts);
        release = Some(format!("model starts at t = {:.4} s (set by hand)", t[start]));
    } else if let Some(r) = find_release(&t[..n], &phi[..n], sigma) {
        start = r.index;
        released_from_hold = r.index > 0;
        release = r.why;
    }
    // Where the free decay ends (a hand, a knock, a second lift, rest, a lost track): the rest
    // is cut. Angle records only: a rate record's analysis angle is an integral.
    let end = if rate_only || !cut_end || n - start < 20 {
        None
    } else {
        find_end(&t[start..n], &phi[start..n], sigma).map(|e| FreeDecayEnd { index: start + e.index, ..e })
    };
    // A cut that would leave less than 20 samples or two crossings of free swing is not made:
    // the record is fitted whole, and the note says what was seen.
    let end = end.filter(|e| {
        let enough = e.index - start >= 20 && crossings(&phi[start..e.index], sigma).len() >= 2;
        if !enough {
            notes.push(format!("at t = {:.3} s {}; too little free swing comes before it to cut there, so the whole record is fitted", e.t_s, e.why));
        }
        enough
    });
    let n = match &end {
        Some(e) => {
            notes.push(format!("the free decay ends at t = {:.3} s: {}; the {:.1} s after it are cut", e.t_s, e.why, t[n - 1] - e.t_s));
            e.index
        }
        None => n,
    };
    // Dropped and doubled frames under nominal file times (`slips`): the clock repaired, the
    // doubled samples left out. Angle records only.
    let slips = if rate_only { None } else { slips::find_frame_slips(&t[start..n], &phi[start..n], sigma) };
    let t_repaired: Vec<f64>;
    let mut doubled = vec![false; n];
    let t: &[f64] = match &slips {
        Some(s) => {
            notes.push(s.describe(&t[start..n]));
            for &d in &s.doubled {
                doubled[start + d] = true;
            }
            t_repaired = t[..start].iter().chain(&s.t_s).copied().collect();
            &t_repaired
        }
        None => t,
    };
    // The swing count sets how densely a long record must be kept (≥ 24 samples a period).
    let rest = n - start;
    if rest < 20 {
        return Err(FitError(format!("only {rest} samples after the start at t = {:.3} s; a fit needs at least 20", t[start])));
    }
    let cross = crossings(&phi[start..n], sigma);
    // Every evaluation integrates the whole fitted span: beyond MAX_FIT_CYCLES the rest of the
    // record adds time, not information about the effects in the library.
    let (n, rest) = match cross.get(2 * MAX_FIT_CYCLES) {
        Some(&k) => {
            notes.push(format!(
                "the record holds {} cycles: the first {MAX_FIT_CYCLES} (to t = {:.1} s) are fitted (set a later start time to fit another part)",
                cross.len() / 2,
                t[start + k]
            ));
            (start + k, k)
        }
        None => (n, rest),
    };
    let keep = MAX_FIT_POINTS.max(cross.len().min(2 * MAX_FIT_CYCLES) / 2 * SAMPLES_PER_PERIOD);
    let stride = rest.div_ceil(keep).max(1);
    let idx: Vec<usize> = (start..n).step_by(stride).filter(|&i| !doubled[i]).collect();
    if stride > 1 {
        notes.push(format!("{rest} samples subsampled every {stride} for fitting ({} used)", idx.len()));
    }
    let cycles = cross.len().min(2 * MAX_FIT_CYCLES) as f64 / 2.0;
    let (observable, rate_rad_s, fit_noise, rtol) = if rate_only {
        let rate = &m.omega_rad_s[start..n];
        let noise = noise_rad(rate);
        let peak = rate.iter().fold(0.0f64, |a, w| a.max(w.abs()));
        notes.push(
            "angular-velocity record: the model's φ̇ is fitted to the measured rate (no integral is fitted, so nothing drifts); the swing analysis, start values and phase check use the rate's integral less its running one-period mean"
                .into(),
        );
        (Observable::AngularVelocity, idx.iter().map(|&i| m.omega_rad_s[i]).collect(), noise, fit_rtol(noise, peak, cycles))
    } else {
        let centre = median(&phi[start..n]);
        let amplitude = phi[start..n].iter().map(|&x| (x - centre).abs()).fold(0.0, f64::max);
        (Observable::Angle, vec![], sigma, fit_rtol(sigma, amplitude, cycles))
    };
    Ok(Prepared {
        t_s: idx.iter().map(|&i| t[i]).collect(),
        phi_rad: idx.iter().map(|&i| phi[i]).collect(),
        noise_rad: sigma,
        observable,
        rate_rad_s,
        fit_noise,
        rtol,
        t_start_s: t[start],
        released_from_hold,
        end,
        release,
        notes,
        sims: SimCount::default(),
    })
}

/// Where the free swing starts, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Release {
    /// Index of the release sample.
    pub index: usize,
    /// The reason in words, when the record does not simply start with the swing.
    pub why: Option<String>,
}

/// Indices of the sign changes of φ about its median, with a hysteresis band of 6σ (at least
/// 0.2°).
fn crossings(phi: &[f64], sigma: f64) -> Vec<usize> {
    let c = median(phi);
    let band = (6.0 * sigma).max(0.2f64.to_radians());
    let (mut state, mut at) = (0i8, vec![]);
    for (i, &x) in phi.iter().enumerate() {
        let s = if x - c > band {
            1
        } else if x - c < -band {
            -1
        } else {
            0
        };
        if s != 0 && s != state {
            if state != 0 {
                at.push(i);
            }
            state = s;
        }
    }
    at
}

/// Find the release in a record that may start with the pendulum hanging at rest, being lifted
/// by hand, held, and let go.
///
/// The release is the turning point of largest |φ − centre| before the first full swing through
/// the centre, taken at the end of any hold there (the last sample within a band of 6σ, at
/// least 0.2°, of that angle). Everything before it is the hand's doing, and is cut when it
/// lasts longer than a free swing could take to reach that turning point (0.6 of the first
/// half-period), or a push (the lead-in gains energy on its way to the turning point, which a
/// free pendulum cannot): a record that starts mid-swing keeps its first samples. The centre is the
/// median of the record after the release candidate. `None` when no swing crosses the centre.
pub fn find_release(t: &[f64], phi: &[f64], sigma: f64) -> Option<Release> {
    let n = t.len().min(phi.len());
    if n < 3 {
        return None;
    }
    let band = (6.0 * sigma).max(0.2f64.to_radians());
    let c0 = median(&phi[..n]);
    let amax = phi[..n].iter().map(|x| (x - c0).abs()).fold(0.0, f64::max);
    if amax <= 2.0 * band {
        return None;
    }
    // The first large excursion, and the first crossing to the other side after it.
    let i1 = (0..n).find(|&i| (phi[i] - c0).abs() >= 0.5 * amax)?;
    let side = (phi[i1] - c0).signum();
    let i2 = (i1..n).find(|&i| (phi[i] - c0) * side < -band)?;
    // The turning point before the crossing: largest excursion on this side, end of its hold.
    let (mut ip, mut ap) = (i1, 0.0);
    for (i, &x) in phi[..i2].iter().enumerate() {
        let a = (x - c0) * side;
        if a > ap {
            ap = a;
            ip = i;
        }
    }
    // The end of the hold: the last sample within `band` of that excursion before the crossing.
    // A hand's tremor (0.1–0.5°, 8–12 Hz) takes a held pendulum in and out of the band, so the
    // hold is not one run; once let go, a free pendulum leaves the band for good.
    let r = (ip..i2).rev().find(|&i| (phi[i] - c0) * side >= ap - band).unwrap_or(ip);
    // The start of the hold: the largest excursion may fall anywhere inside a hold (the noise
    // picks it), so the hold is the run within `band` of it on both sides of `ip`.
    let mut ih = ip;
    while ih > 0 && (phi[ih - 1] - c0) * side >= ap - band {
        ih -= 1;
    }
    if r == 0 {
        return Some(Release { index: 0, why: None });
    }
    // First half-period after the release: crossing i2 to the next crossing back.
    let i3 = (i2..n).find(|&i| (phi[i] - c0) * side > band).unwrap_or(n - 1);
    let half = (t[i3] - t[i2]).max(t[i2] - t[r]);
    // A free pendulum dwells within `band` of a turning point φ_r for about
    // 2·√(2·band/(ω²·|sin φ_r|)); a hand holds it far longer. A free approach to the turning point
    // takes at most a quarter period; a lift by hand takes far longer. Only a hold or a lift is
    // cut: a fast lead-in (a record that starts mid-swing, a driven first swing) stays in the
    // record for the model to explain or fail on.
    let w = std::f64::consts::PI / half.max(1e-9);
    let free_dwell = 2.0 * (2.0 * band / (w * w * trig::sin(phi[r] - c0).abs().max(0.05))).sqrt();
    let held_long = t[r] - t[ih] > 3.0 * free_dwell && r - ih >= 5;
    let lifted = t[r] - t[0] > 1.5 * half;
    // A lead-in that gains energy on its way to the turning point is still being pushed (a
    // hand that has not let go yet): E = ½φ̇² + ω²(1 − cos(φ − c)), φ̇ from the first samples.
    let k = (1..r.min(n - 1) + 1).find(|&i| t[i] - t[0] >= 0.05 * half).unwrap_or(r.min(1));
    let pushed = k > 0 && k < r && {
        let w0 = (phi[k] - phi[0]) / (t[k] - t[0]);
        let e0 = 0.5 * w0 * w0 + w * w * (1.0 - trig::cos(phi[k / 2] - c0));
        let e1 = w * w * (1.0 - trig::cos(phi[r] - c0));
        e1 > 1.2 * e0 && (phi[r] - phi[0]).abs() > 4.0 * band
    };
    if !held_long && !lifted && !pushed {
        return Some(Release { index: 0, why: None });
    }
    // Describe what came before.
    let rest = (0..r).take_while(|&i| (phi[i] - phi[0]).abs() <= band).count();
    let mut parts = vec![];
    if rest >= 10 && rest + 1 < ip {
        parts.push(format!("at rest near {:.1}° until t = {:.2} s", phi[0].to_degrees(), t[rest.saturating_sub(1)]));
    }
    if ip > rest + 1 {
        parts.push(format!("moved by hand from {:.1}° to {:.1}° until t = {:.2} s", phi[rest.min(r)].to_degrees(), phi[ip].to_degrees(), t[ip]));
    }
    if held_long {
        parts.push(format!("held at {:.1}° for {:.2} s", phi[r].to_degrees(), t[r] - t[ih]));
    }
    if parts.is_empty() && pushed {
        parts.push(format!("a swing from {:.1}° that gains energy on its way out (still being pushed by hand)", phi[0].to_degrees()));
    }
    let what = if parts.is_empty() { "a lead-in that is not a free swing".to_string() } else { parts.join(", then ") };
    Some(Release {
        index: r,
        why: Some(format!(
            "released at t = {:.3} s (φ = {:.1}°, the turning point before the first swing through the centre); before that the record shows {what}: the model starts at the release",
            t[r],
            phi[r].to_degrees()
        )),
    })
}

/// Where the free swing ends, and why: an index into the record (from the release) and words.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FreeDecayEnd {
    /// Index of the first sample cut (into the record from the release).
    #[serde(skip)]
    pub index: usize,
    /// Time of the first sample cut, s (the record's clock).
    pub t_s: f64,
    /// What ends the free decay there, in words.
    pub why: String,
}

/// Find where the free decay of a record that starts at its release ends, as [`find_release`]
/// finds where it starts. A pendulum left alone in still air can only lose amplitude, a little
/// each swing, and goes on crossing its centre until friction holds it. So the free decay ends
///
/// - where the track is lost: φ leaves the last good sample faster than 3 × the swing's peak rate
///   (the 90th percentile of the first period's, × 1.1) plus 8σ, and stays away for the next
///   three samples (one bad sample is not a loss);
/// - where the swing stops crossing its centre for 1.5 periods and lies still (φ spreads no more
///   than its noise over the period after the last half-swing's first half): stopped (by a hand or a catch)
///   when its last amplitude was more than 5 × the typical loss per period and 5 × the
///   crossing band, else at rest (friction holds it; one period of the rest is kept, where it
///   stopped is part of the diagnosis);
/// - where two successive amplitudes each exceed the one a period before by more than 4σ + 5 %
///   (a push, a knock, a second lift: energy a free pendulum cannot gain; amplitudes are compared
///   on one side of the centre, so an off-centre zero does not count, and two in a row, so one
///   swing's tracking error at its peak does not), after a period that neither gained nor lost
///   more than 3 × the typical loss, and with no gain a period later (a swing seen in projection whose plane turns, a
///   conical start, loses faster and faster before it gains back, and goes on gaining);
/// - where two successive amplitudes each fall, in one period, by more than 40 % and by more
///   than 6 × the typical loss + 4σ (a hand slowing it).
///
/// The typical loss is the median loss per period before. `None` when the record runs free to
/// its end (or holds fewer than four half-swings).
pub fn find_end(t: &[f64], phi: &[f64], sigma: f64) -> Option<FreeDecayEnd> {
    let n = t.len().min(phi.len());
    if n < 20 {
        return None;
    }
    // The centre and the noise from the start of the free swing (the record may end in a long
    // hold or in garbage), refined once the period is known: the first three periods.
    let at = |time: f64| t[..n].partition_point(|&x| x < time).min(n - 1);
    let quarter = (n / 4).max(20).min(n);
    let sigma = sigma.min(noise_rad(&phi[..quarter])).max(1e-12);
    let band = (6.0 * sigma).max(0.2f64.to_radians());
    let swings = |centre: f64| half_swings(&t[..n], &phi[..n], centre, band);
    let period_of = |hs: &[HalfSwing]| {
        let d: Vec<f64> = hs.iter().map(|h| h.duration_s).filter(|d| d.is_finite() && *d > 0.0).collect();
        (d.len() >= 2).then(|| 2.0 * median(&d))
    };
    let prelim = median(&phi[..quarter]);
    let first_swings = swings(prelim);
    let period = period_of(&first_swings)?;
    // The centre: midway between successive extremes over the first three periods, three at a
    // time ((p₀ + 2p₁ + p₂)/4, which a steady decay does not move). (Not the median of φ there: a
    // large swing's values crowd at its extremes, and a fraction of a period more of one side
    // moves that median by degrees, 9° on a release from 80°.)
    let mut mids = vec![];
    for w in first_swings.windows(3).take_while(|w| w[2].t_peak_s <= t[0] + 3.0 * period) {
        mids.push(prelim + 0.25 * (w[0].peak_rad + 2.0 * w[1].peak_rad + w[2].peak_rad));
    }
    let centre = if mids.len() >= 2 { median(&mids) } else { median(&phi[..at(t[0] + 3.0 * period).max(quarter.min(20))]) };
    let hs = swings(centre);
    if hs.len() < 4 {
        return None;
    }
    let period = period_of(&hs)?;
    // Still: over a period, φ spreads no more than its noise (1.5σ RMS: a swing below the
    // crossing band, which the half-swings cannot see, is not rest).
    let still = |from: f64| {
        let (i, j) = (at(from), at(from + period));
        j > i + 4 && {
            let m = median(&phi[i..j]);
            (phi[i..j].iter().map(|x| (x - m).powi(2)).sum::<f64>() / (j - i) as f64).sqrt() < 1.5 * sigma
        }
    };
    let cut = |time: f64, why: String| {
        let i = at(time);
        (i > 0 && i + 1 < n).then(|| FreeDecayEnd { index: i, t_s: t[i], why })
    };
    // A lost track: a step no swing of this record could make.
    let first = at(t[0] + period);
    // The first period's peak rate, robustly: its 90th percentile (one glitch must not raise it).
    let mut rates: Vec<f64> = (1..=first).map(|i| ((phi[i] - phi[i - 1]) / (t[i] - t[i - 1]).max(1e-12)).abs()).collect();
    let k90 = rates.len() * 9 / 10;
    let peak_rate = if k90 < rates.len() { crate::order::kth(&mut rates, k90) } else { 0.0 } * 1.1;
    // Lost: φ leaves the last good sample faster than any swing could, and does not come back
    // within the next three samples (a single bad sample, a tracker's mis-hit, is not a loss).
    let implausible = |from: usize, to: usize| (phi[to] - phi[from]).abs() > 3.0 * peak_rate * (t[to] - t[from]).max(1e-12) + 8.0 * sigma;
    let lost = (first + 1..n).find(|&i| implausible(i - 1, i) && (i + 1..(i + 4).min(n)).all(|j| implausible(i - 1, j)));
    let amps: Vec<f64> = hs.iter().map(|h| h.peak_rad.abs()).collect();
    let deg = |x: f64| x.to_degrees();
    let typical = |k: usize| -> f64 {
        let losses: Vec<f64> = (2..k).map(|j| amps[j - 2] - amps[j]).collect();
        if losses.is_empty() { 0.0 } else { median(&losses).max(0.0) }
    };
    let mut found: Option<FreeDecayEnd> = None;
    for k in 0..hs.len() {
        // Half-swing k does not reach the next crossing within 1.5 periods, and lies still.
        let began = if hs[k].t_start_s.is_finite() { hs[k].t_start_s } else { t[0] };
        let next_start = hs.get(k + 1).map_or(t[n - 1], |h| h.t_start_s);
        // Dry friction takes the swing below the crossing band, where the half-swings no longer
        // see it, some periods before it holds the pendulum: the rest begins where it lies still.
        // (Still over the period from half a period on, as at the last half-swing's start.) The
        // search goes on only while the swing stays within twice the band (a swing the
        // half-swings lost sight of is one that went below it, not one round another centre),
        // and for as long as a steady loss, the typical one, takes to use up twice the band:
        // friction stops a swing in that time, while a swing that loses in proportion to its
        // amplitude (viscous damping, drag) fades below the noise far more slowly, and still
        // swings, though the noise hides it.
        let below_band = |from: f64| phi[at(from)..at(from + 0.5 * period)].iter().all(|x| (x - centre).abs() <= 2.0 * band);
        let rest_from = if !(next_start - began > 1.5 * period) {
            None
        } else if still(began + 0.5 * period) {
            Some(began)
        } else {
            let loss = typical(k);
            let search_end = began + if loss > 0.0 { (2.0 * band / loss).min(1e3) * period } else { 0.0 };
            // Counted in half-periods, at most 2,000: `search_end` is at most 1,000 periods on.
            let mut found = None;
            let mut from = began;
            for _ in 0..2000 {
                from += 0.5 * period;
                if from + 2.0 * period > next_start || from + 0.5 * period >= search_end || !below_band(from + 0.5 * period) {
                    break;
                }
                if still(from + 0.5 * period) {
                    found = Some(from);
                    break;
                }
            }
            found
        };
        if let Some(rest_from) = rest_from {
            // What it had left: its largest excursion before it lies still.
            let left = phi[at(began)..=at(began + 0.5 * period)].iter().map(|x| (x - centre).abs()).fold(0.0, f64::max);
            let loss = typical(k);
            let before = if k > 0 { hs[k - 1].t_peak_s } else { began };
            found = if left > 5.0 * loss.max(band) && left > 5.0 * band {
                cut(
                    before,
                    format!(
                        "the swing stops at t = {:.2} s with {:.1}° of amplitude left, far more than it loses in a period ({:.2}°): stopped by a hand or a catch, not by friction",
                        began,
                        deg(left),
                        deg(loss)
                    ),
                )
            } else {
                cut(
                    rest_from + 1.5 * period,
                    format!(
                        "the pendulum is at rest from t = {:.2} s (its last swing {:.2}°): one period of the rest is kept",
                        rest_from + 0.5 * period,
                        deg(left)
                    ),
                )
            };
            if found.is_some() {
                break;
            }
        }
        if k + 1 >= hs.len() || k < 2 {
            continue;
        }
        // A change that lasts: this half-swing and the next, each against its own side a period
        // before (one swing's amplitude can be off by a tracking error at its peak).
        let (before, now) = (amps[k - 2], amps[k]);
        let gains = |j: usize| amps[j] > amps[j - 2] + 4.0 * sigma + 0.05 * amps[j - 2];
        // …after a calm period: a swing seen in projection whose plane turns (a conical start)
        // loses amplitude faster and faster before it gains it back; a push comes on a decay
        // that was going as usual.
        // (Closures, evaluated only once the cheap tests pass: `typical` takes a median.)
        let calm = || k < 4 || (!gains(k - 2) && !gains(k - 1) && amps[k - 4] - amps[k - 2] <= 3.0 * typical(k - 2) + 4.0 * sigma + 0.02 * amps[k - 4]);
        let falls = |j: usize| {
            let drop = amps[j - 2] - amps[j];
            drop > 0.4 * amps[j - 2] && drop > 6.0 * typical(k) + 4.0 * sigma
        };
        // …and a step, not a trend: a period later the swing no longer gains (a push is over;
        // a turning plane goes on bringing its swing back into view).
        let settles = || k + 3 < hs.len() && !gains(k + 2) && !gains(k + 3);
        if gains(k) && gains(k + 1) && settles() && calm() {
            found = cut(
                hs[k - 1].t_peak_s,
                format!(
                    "the swing gains amplitude ({:.2}° → {:.2}° in a period, at t = {:.2} s): a push, a knock or a second lift, which a free pendulum cannot do",
                    deg(before),
                    deg(now),
                    hs[k].t_peak_s
                ),
            );
            break;
        }
        if k >= 4 && falls(k) && falls(k + 1) {
            found = cut(
                hs[k - 1].t_peak_s,
                format!(
                    "the swing loses {:.0} % of its amplitude in one period ({:.2}° → {:.2}°, at t = {:.2} s; typically {:.2}°): slowed by a hand",
                    (before - now) / before * 100.0,
                    deg(before),
                    deg(now),
                    hs[k].t_peak_s,
                    deg(typical(k))
                ),
            );
            break;
        }
    }
    match (lost, found) {
        (Some(i), f) if f.as_ref().is_none_or(|f| i < f.index) => Some(FreeDecayEnd {
            index: i,
            t_s: t[i],
            why: format!(
                "the angle jumps by {:.1}° between t = {:.3} s and {:.3} s, faster than any swing of this record: the track is lost",
                deg(phi[i] - phi[i - 1]),
                t[i - 1],
                t[i]
            ),
        }),
        (_, f) => f,
    }
}

/// Value and slope at the first sample from a least-squares quadratic over the first samples.
pub fn initial_state(p: &Prepared) -> Initial {
    let k = p.t_s.len().min(9);
    let t0 = p.t_s[0];
    let (mut s0, mut s1, mut s2, mut s3, mut s4, mut y0, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..k {
        let x = p.t_s[i] - t0;
        let y = p.phi_rad[i];
        s0 += 1.0;
        s1 += x;
        s2 += x * x;
        s3 += x * x * x;
        s4 += x * x * x * x;
        y0 += y;
        y1 += x * y;
        y2 += x * x * y;
    }
    let a = [s0, s1, s2, s1, s2, s3, s2, s3, s4];
    match lm::cholesky_solve(&a, &[y0, y1, y2], 3) {
        Some(_) if p.released_from_hold => Initial { phi_rad: p.phi_rad[0], omega_rad_s: 0.0 },
        Some(c) => Initial { phi_rad: c[0], omega_rad_s: c[1] },
        None => Initial { phi_rad: p.phi_rad[0], omega_rad_s: 0.0 },
    }
}

/// Start values from the record's swings: (mean period s, drag factor k 1/rad from the 1/A law,
/// the centre, the half-swings).
pub fn swing_estimates(p: &Prepared) -> (f64, f64, f64, Vec<HalfSwing>) {
    let centre = median(&p.phi_rad);
    let band = (3.0 * p.noise_rad).max(1e-4);
    let sw = half_swings(&p.t_s, &p.phi_rad, centre, band);
    let period = mean_period_s(&sw);
    // 1/A grows by (8/3)k per full cycle, (4/3)k per half-swing.
    let pts: Vec<(f64, f64)> = sw.iter().enumerate().filter(|(_, s)| s.peak_rad.abs() > 3.0 * band).map(|(i, s)| (i as f64, 1.0 / s.peak_rad.abs())).collect();
    let k = if pts.len() >= 3 {
        let n = pts.len() as f64;
        let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
        let sxx = pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        let sxy = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>();
        (0.75 * sxy / sxx).max(0.0)
    } else {
        0.0
    };
    (period, k, centre, sw)
}

/// A finished fit.
#[derive(Clone, Debug, Serialize)]
pub struct Fit {
    /// The unknowns, in order.
    pub free: Vec<Free>,
    /// Their fitted values (SI).
    pub values: Vec<f64>,
    /// Their standard uncertainties (SI), from σ²(JᵀJ)⁻¹.
    pub sigma: Vec<f64>,
    /// The fitted setup.
    pub setup: Setup,
    /// The model's angle at the data times, rad.
    pub model_phi_rad: Vec<f64>,
    /// The model's counterpart of the fitted data at the data times ([`Prepared::observed`]):
    /// the angle, rad, or for an angular-velocity record the rate, rad/s.
    #[serde(skip)]
    pub model_observed: Vec<f64>,
    /// Data − model, rad (rad/s for an angular-velocity record).
    pub residual_rad: Vec<f64>,
    /// RMS of the residual, rad (rad/s for an angular-velocity record).
    pub rms_rad: f64,
    /// Residual sum of squares, rad².
    pub rss: f64,
    /// Number of data points.
    pub n: usize,
    /// Model extrema (data clock).
    #[serde(skip)]
    pub extrema: Vec<Extremum>,
    /// True when the optimiser converged.
    pub converged: bool,
    /// The Jacobian of the residuals at the solution, in the optimiser's scaled units
    /// (n × unknowns, row-major), for fits that extend this one.
    #[serde(skip)]
    pub jacobian: Vec<f64>,
}

impl Fit {
    /// Bayesian information criterion n·ln(RSS/n) + p·ln n (Gaussian errors of unknown variance).
    pub fn bic(&self) -> f64 {
        let n = self.n as f64;
        n * (self.rss / n).max(1e-300).ln() + self.free.len() as f64 * n.ln()
    }

    /// Value and uncertainty of `f`, if it was fitted.
    pub fn value(&self, f: Free) -> Option<(f64, f64)> {
        self.free.iter().position(|&g| g == f).map(|i| (self.values[i], self.sigma[i]))
    }

    /// This fit as numbers, for another worker running the same diagnosis
    /// ([`crate::diagnose::Diagnoser`]): a header of lengths and scalars, then the unknowns (as
    /// codes), values, uncertainties, model, residual, extrema and Jacobian. The setup is not in
    /// it: [`Fit::from_f64s`] rebuilds it.
    pub fn to_f64s(&self) -> Vec<f64> {
        let lens = [
            self.values.len(),
            self.sigma.len(),
            self.model_phi_rad.len(),
            self.model_observed.len(),
            self.residual_rad.len(),
            self.extrema.len(),
            self.jacobian.len(),
        ];
        let mut v: Vec<f64> = lens.iter().map(|&l| l as f64).collect();
        v.extend([self.n as f64, f64::from(u8::from(self.converged)), self.rms_rad, self.rss]);
        v.extend(self.free.iter().map(|f| f.code()));
        for part in [&self.values, &self.sigma, &self.model_phi_rad, &self.model_observed, &self.residual_rad] {
            v.extend_from_slice(part);
        }
        for e in &self.extrema {
            v.extend([e.t_s, e.phi_rad]);
        }
        v.extend_from_slice(&self.jacobian);
        v
    }

    /// The fit that [`Fit::to_f64s`] wrote, which must be of the unknowns `free`, its setup
    /// rebuilt as `start` with each unknown set to its fitted value (the setups of a diagnosis'
    /// fits differ from its baseline's only in their unknowns).
    pub fn from_f64s(free: Vec<Free>, start: &Setup, v: &[f64]) -> Result<Fit, FitError> {
        let bad = || FitError("a fit passed between workers is malformed or not of this job".into());
        let lens: Vec<usize> = v.get(..7).ok_or_else(bad)?.iter().map(|&l| l as usize).collect();
        let (p, ne) = (free.len(), lens[5]);
        let total = 11 + p + lens[..5].iter().sum::<usize>() + 2 * ne + lens[6];
        if lens[0] != p || lens[1] != p || v.len() != total || free.iter().zip(&v[11..]).any(|(f, &c)| f.code() != c) {
            return Err(bad());
        }
        let mut at = 11 + p;
        let mut take = |k: usize| {
            at += k;
            v[at - k..at].to_vec()
        };
        let (values, sigma, model_phi_rad, model_observed, residual_rad) = (take(lens[0]), take(lens[1]), take(lens[2]), take(lens[3]), take(lens[4]));
        let extrema = take(2 * ne).chunks(2).map(|e| Extremum { t_s: e[0], phi_rad: e[1] }).collect();
        let jacobian = take(lens[6]);
        let mut setup = start.clone();
        for (&f, &x) in free.iter().zip(&values) {
            setup.set(f, x);
        }
        Ok(Fit {
            free,
            values,
            sigma,
            setup,
            model_phi_rad,
            model_observed,
            residual_rad,
            rms_rad: v[9],
            rss: v[10],
            n: v[7] as usize,
            extrema,
            converged: v[8] != 0.0,
            jacobian,
        })
    }

    /// This fit as the seed of a fit to the first `k` samples of its record (a prefix, same
    /// unknowns): the first rows of its Jacobian are that fit's first Jacobian.
    pub fn prefix_seed(&self, k: usize) -> Option<Fit> {
        let q = self.free.len();
        (self.jacobian.len() == self.n * q && k <= self.n).then(|| Fit { n: k, jacobian: self.jacobian[..k * q].to_vec(), ..self.clone() })
    }
}

/// The coordinates the optimiser works in, in units of each unknown's scale.
///
/// Mostly the unknowns themselves. One pair is changed: in lumped mode a hinge stiffness k_h
/// and the natural frequency ω_n both set the small-angle period, ω² = ω_n² + k_h/J, and differ
/// only in how the period grows with amplitude. Fitted as they are, the optimiser crawls along
/// that valley (25 iterations and still 1 % a step on the 375 s Tracker record). So it works in
/// ω = ω_n·√(1 + ρ), the small-angle frequency, and ρ = k_h/(m·g·L/2), the hinge's share of the
/// restoring torque: ω is what the period measures, ρ what the amplitude dependence measures.
/// The values and uncertainties reported are k_h and ω_n (the covariance carried over by the
/// Jacobian of the change of coordinates).
enum Coords {
    Plain,
    /// Indices of ω_n and k_h in the unknowns, and ρ per unit of k_h's scaled coordinate.
    HingeShare {
        iw: usize,
        ih: usize,
        rho_per_unit: f64,
    },
}

impl Coords {
    fn of(setup: &Setup, free: &[Free], scales: &[(f64, f64, f64)]) -> Coords {
        let iw = free.iter().position(|&f| f == Free::NaturalFreq);
        let ih = free.iter().position(|&f| f == Free::Effect(Effect::HingeStiffness));
        match (iw, ih) {
            (Some(iw), Some(ih)) if setup.lumped.is_some() && setup.gravity_stiffness() > 0.0 => {
                Coords::HingeShare { iw, ih, rho_per_unit: scales[ih].0 / setup.gravity_stiffness() }
            }
            _ => Coords::Plain,
        }
    }

    /// The optimiser's coordinates of `s`.
    fn to_x(&self, s: &Setup, free: &[Free], scales: &[(f64, f64, f64)]) -> Vec<f64> {
        let mut x: Vec<f64> = free.iter().zip(scales).map(|(&f, sc)| s.get(f) / sc.0).collect();
        if let Coords::HingeShare { iw, ih, rho_per_unit } = *self {
            let rho = s.get(free[ih]) / s.gravity_stiffness();
            x[iw] = s.get(free[iw]) * (1.0 + rho).max(1e-6).sqrt() / scales[iw].0;
            x[ih] = rho / rho_per_unit;
        }
        x
    }

    /// The setup at the optimiser's coordinates `x`.
    fn build(&self, start: &Setup, free: &[Free], scales: &[(f64, f64, f64)], x: &[f64]) -> Setup {
        let mut s = start.clone();
        for (k, &f) in free.iter().enumerate() {
            if !matches!(*self, Coords::HingeShare { ih, .. } if ih == k) {
                s.set(f, x[k] * scales[k].0);
            }
        }
        if let Coords::HingeShare { iw, ih, rho_per_unit } = *self {
            // Bounds keep ρ ≥ −0.5 (the hinge's lower bound), so 1 + ρ > 0.
            let rho = x[ih] * rho_per_unit;
            s.set(free[iw], x[iw] * scales[iw].0 / (1.0 + rho).max(1e-6).sqrt());
            let g = s.gravity_stiffness();
            s.set(free[ih], rho * g);
        }
        s
    }

    /// Standard deviations of the unknowns in their own units, from the optimiser's covariance
    /// `s2·inv` at `x` (carried over by the Jacobian of the change of coordinates).
    fn sigma(&self, start: &Setup, free: &[Free], scales: &[(f64, f64, f64)], x: &[f64], inv: &[f64], s2: f64) -> Vec<f64> {
        let p = free.len();
        match self {
            Coords::Plain => (0..p).map(|k| (s2 * inv[k * p + k]).max(0.0).sqrt() * scales[k].0).collect(),
            Coords::HingeShare { .. } => {
                // T[a][b] = ∂(unknown a)/∂x_b by central differences of the mapping (no simulation).
                let value = |x: &[f64]| -> Vec<f64> {
                    let s = self.build(start, free, scales, x);
                    free.iter().map(|&f| s.get(f)).collect()
                };
                let mut t = vec![0.0; p * p];
                for b in 0..p {
                    let h = 1e-6 * (1.0 + x[b].abs());
                    let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
                    xp[b] += h;
                    xm[b] -= h;
                    let (vp, vm) = (value(&xp), value(&xm));
                    for a in 0..p {
                        t[a * p + b] = (vp[a] - vm[a]) / (2.0 * h);
                    }
                }
                (0..p)
                    .map(|a| {
                        let mut v = 0.0;
                        for b in 0..p {
                            for c in 0..p {
                                v += t[a * p + b] * inv[b * p + c] * t[a * p + c];
                            }
                        }
                        (s2 * v).max(0.0).sqrt()
                    })
                    .collect()
            }
        }
    }
}

/// Fit the unknowns `free` of `setup` to the prepared record.
pub fn fit(data: &Prepared, setup: &Setup, free: &[Free]) -> Result<Fit, FitError> {
    fit_with(data, setup, free, &lm::LmOptions::default())
}

/// [`fit`] with explicit optimiser settings.
pub fn fit_with(data: &Prepared, setup: &Setup, free: &[Free], opts: &lm::LmOptions) -> Result<Fit, FitError> {
    fit_seeded(data, setup, free, opts, None)
}

/// [`fit_with`] extending a converged fit `from` of the same data: `setup` must be `from`'s
/// solution with the new unknowns at their neutral values, so that `from`'s Jacobian columns
/// hold at the start and only the new unknowns' columns are differenced.
pub fn fit_seeded(data: &Prepared, setup: &Setup, free: &[Free], opts: &lm::LmOptions, from: Option<&Fit>) -> Result<Fit, FitError> {
    let scales: Vec<(f64, f64, f64)> = free.iter().map(|&f| setup.scale_and_bounds(f)).collect();
    let coords = Coords::of(setup, free, &scales);
    let x0 = coords.to_x(setup, free, &scales);
    let lo: Vec<f64> = scales.iter().map(|s| s.1 / s.0).collect();
    let hi: Vec<f64> = scales.iter().map(|s| s.2 / s.0).collect();
    let build = |x: &[f64]| coords.build(setup, free, &scales, x);
    let rtol = setup.rtol_for(data.rtol, free);
    let f = |x: &[f64]| -> Option<Vec<f64>> {
        let s = build(x);
        let m = data.predict(&s, rtol).ok()?;
        Some(data.observed().iter().zip(&m).map(|(d, m)| d - m).collect())
    };
    // Known columns of the first Jacobian: `from`'s (same data, same unknown, same scale); and
    // of every Jacobian, the sensor's own terms, which move the residuals by a known slope
    // (`sensor_term_slope`) and the motion not at all, so they cost no simulation (residual =
    // data − model, in scaled units: −scale · slope).
    let from = from.filter(|g| g.n == data.t_s.len() && g.jacobian.len() == g.n * g.free.len());
    let mut affine = vec![false; free.len()];
    let seed: Vec<Option<Vec<f64>>> = free
        .iter()
        .zip(&scales)
        .enumerate()
        .map(|(k, (fr, sc))| {
            if let Free::Effect(e) = *fr
                && sensor_term_slope(e, data.observable, 0.0).is_some()
            {
                affine[k] = true;
                return Some(data.t_s.iter().map(|&t| -sc.0 * sensor_term_slope(e, data.observable, t - setup.t0_s).unwrap_or(0.0)).collect());
            }
            let g = from?;
            let q = g.free.len();
            let k = g.free.iter().position(|h| h == fr)?;
            let (gs, _, _) = g.setup.scale_and_bounds(*fr);
            (gs == sc.0).then(|| (0..g.n).map(|i| g.jacobian[i * q + k]).collect())
        })
        .collect();
    let given = lm::Columns { first: Some(&seed), affine: &affine };
    let res = lm::minimize_seeded(&f, &x0, &lo, &hi, opts, &given).map_err(|e| FitError(format!("fit failed: {e}")))?;
    let best = build(&res.x);
    let predicted = data.simulate(&best, &data.t_s, rtol)?;
    let (model_phi, extrema) = (predicted.phi_rad.clone(), predicted.extrema.clone());
    let model_observed = data.model_observed(predicted);
    let n = data.t_s.len();
    let p = free.len();
    let rss = 2.0 * res.cost;
    let s2 = rss / (n.saturating_sub(p)).max(1) as f64;
    let sigma = match &res.jtj_inv {
        Some(inv) => coords.sigma(setup, free, &scales, &res.x, inv, s2),
        None => vec![f64::INFINITY; p],
    };
    Ok(Fit {
        free: free.to_vec(),
        values: free.iter().map(|&f| best.get(f)).collect(),
        sigma,
        setup: best,
        residual_rad: res.r.clone(),
        rms_rad: (rss / n as f64).sqrt(),
        rss,
        model_phi_rad: model_phi,
        model_observed,
        n,
        extrema,
        converged: res.converged,
        jacobian: res.jacobian,
    })
}

/// How to compare.
#[derive(Clone, Debug, Default, serde::Deserialize, Serialize)]
#[serde(default)]
pub struct CompareOptions {
    /// Manual alignment: the data time at which the model starts, s; `None`: automatic
    /// (release detected in the data, state at the first sample after it fitted).
    pub t_start_s: Option<f64>,
}

/// One model curve against the data.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Curve {
    /// "C = 0.25", "C = 0.5", "best fit C = 0.41".
    pub label: String,
    /// The interaction coefficient of this curve.
    pub interaction_c: f64,
    /// Data times used, s.
    pub t_s: Vec<f64>,
    /// The model at those times, rad.
    pub model_phi_rad: Vec<f64>,
    /// Data − model, rad.
    pub residual_rad: Vec<f64>,
    /// RMS of the residual, degrees.
    pub rms_deg: f64,
    /// (model period − data period) / data period, percent.
    pub period_error_pct: f64,
    /// Per half-swing: model amplitude − data amplitude, degrees.
    pub amplitude_error_deg: Vec<f64>,
}

/// The result of [`compare`].
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Comparison {
    /// Data time at which the model starts, s.
    pub t_start_s: f64,
    /// Fitted state at that time.
    pub phi0_rad: f64,
    /// Fitted angular velocity at that time, rad/s.
    pub omega0_rad_s: f64,
    /// Best-fit C and its standard uncertainty.
    pub best_c: f64,
    /// Standard uncertainty of `best_c`.
    pub best_c_sigma: f64,
    /// Mean period of the data, s.
    pub data_period_s: f64,
    /// C = 0.25, C = 0.5 and the best fit, in that order.
    pub curves: Vec<Curve>,
    /// Remarks, e.g. "release detected at t = 1.32 s".
    pub notes: Vec<String>,
}

/// Why a fit failed.
#[derive(Clone, Debug, PartialEq)]
pub struct FitError(pub String);

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FitError {}

/// Amplitude errors per half-swing, model − data, degrees (matched in order).
pub fn amplitude_errors_deg(data: &Prepared, model_phi: &[f64]) -> Vec<f64> {
    let centre = median(&data.phi_rad);
    let band = (3.0 * data.noise_rad).max(1e-4);
    let d = half_swings(&data.t_s, &data.phi_rad, centre, band);
    let m = half_swings(&data.t_s, model_phi, centre, band);
    d.iter().zip(&m).map(|(a, b)| (b.peak_rad.abs() - a.peak_rad.abs()).to_degrees()).collect()
}

fn curve(label: String, c: f64, data: &Prepared, f: &Fit, data_period: f64) -> Curve {
    let centre = median(&data.phi_rad);
    let band = (3.0 * data.noise_rad).max(1e-4);
    let mp = mean_period_s(&half_swings(&data.t_s, &f.model_phi_rad, centre, band));
    Curve {
        label,
        interaction_c: c,
        t_s: data.t_s.clone(),
        model_phi_rad: f.model_phi_rad.clone(),
        residual_rad: f.residual_rad.clone(),
        rms_deg: f.rms_rad.to_degrees(),
        period_error_pct: (mp / data_period - 1.0) * 100.0,
        amplitude_error_deg: amplitude_errors_deg(data, &f.model_phi_rad),
    }
}

/// Compare the model (geometry and fluid from `params`; still air) with C = 0.25, C = 0.5 and a
/// best-fit C against the measured φ(t). At the paper's two values the state at the first sample
/// is fitted; the best fit of C is the diagnosis' plate-mode baseline ([`robust::best_locked`]
/// from [`robust::plate_starts`]). Its notes start with [`robust::plate_period_note`] where the
/// record's period is far from the plate's.
pub fn compare(m: &Measurement, params: &Params, opts: &CompareOptions) -> Result<Comparison, FitError> {
    if m.phi_rad.is_empty() && !m.omega_rad_s.is_empty() {
        return Err(FitError(format!(
            "this record holds angular velocity only ('{}'): the comparison of angles needs an angle record; diagnose it instead (`pendulum diagnose`), which fits the model's φ̇ to the rate",
            m.report.omega_column.as_deref().unwrap_or("angular velocity")
        )));
    }
    let data = prepare(m, opts.t_start_s)?;
    let init = initial_state(&data);
    let (period, k_est, _, _) = swing_estimates(&data);
    if !period.is_finite() {
        return Err(FitError("the record shows no complete swing: no period can be measured".into()));
    }
    let mut fits = vec![];
    for c in [0.25, 0.5] {
        let mut s = Setup::plate(params, init, data.t_start_s);
        s.params.interaction_c = c;
        fits.push(fit(&data, &s, &[Free::Phi0, Free::Omega0])?);
    }
    // The best fit of C as the diagnosis' plate-mode baseline has it (robust::best_locked): from
    // the swings' decay and from 0.5, through windows that grow while the phase holds; a fit of
    // the whole record at once loses the phase of a long one.
    let Some(start) = robust::swing_start(&data) else {
        return Err(FitError("the record shows no complete swing above the noise: no period can be measured".into()));
    };
    let starts = robust::plate_starts(params, init, data.t_start_s, k_est);
    let locked = robust::best_locked(&data, &starts, &[Free::Phi0, Free::Omega0, Free::InteractionC], start.first_period_s, &robust::FIT_OPTIONS)?;
    let free_c = locked.fit;
    let (best_c, best_c_sigma) = free_c.value(Free::InteractionC).unwrap_or((f64::NAN, f64::NAN));
    let mut notes: Vec<String> = data.release.iter().chain(&data.notes).cloned().collect();
    if let Some(n) = robust::plate_period_note(params, start.omega_n_rad_s) {
        notes.insert(0, n);
    }
    if !locked.check.passed {
        notes.push(format!("best fit of C: {}", locked.check.summary));
    }
    if !free_c.converged {
        notes.push("the best-fit C search stopped at its iteration limit".into());
    }
    let curves = vec![
        curve("C = 0.25".into(), 0.25, &data, &fits[0], period),
        curve("C = 0.5".into(), 0.5, &data, &fits[1], period),
        curve(format!("best fit C = {best_c:.3}"), best_c, &data, &free_c, period),
    ];
    Ok(Comparison {
        t_start_s: data.t_start_s,
        phi0_rad: free_c.setup.init.phi_rad,
        omega0_rad_s: free_c.setup.init.omega_rad_s,
        best_c,
        best_c_sigma,
        data_period_s: period,
        curves,
        notes,
    })
}
