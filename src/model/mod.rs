//! The paper's models: the equation of motion of a thin plate pendulum in (transient) fluid flow.
//!
//! Every model of the seed is one equation (seed eq. 5 in consistent form; `docs/physics.md`):
//!
//! ```text
//! J·φ̈ = −m·g·(L/2)·sin φ  +  T_fluid(t, φ, φ̇)  −  c·φ  −  b·φ̇   (+ unmodelled effects)
//! T_fluid = (1 + C)·B·ρ · ∫₀ᴸ V_n|V_n| ξ dξ,   V_n = V0(t)·cos φ − ξ·φ̇,   J = m·L²/3
//! ```
//!
//! - **Still air** (V0 = 0, c = b = 0) is the seed's eq. (2), derived from its eq. (1):
//!   φ̈ = −(3g/2L)·sin φ − (1 + C)·B·ρ·(3L²/4m)·φ̇|φ̇|. The seed prints the gravity term as
//!   "−3·g·1/2·sin φ": the 1/L was lost in print.
//! - **Flow** is the seed's eq. (4) with its two slips fixed (the missing 1/J and the sign that
//!   turns drag into anti-drag); the fluid integral is taken either exactly or with the paper's
//!   tip-sign approximation ([`fluid`], [`FluidTorque`]).
//! - **Mechatronic** is the seed's eq. (5): spring c and generator b are *torques* (N·m/rad,
//!   N·m·s/rad; the seed does not say, and torques keep the units physical). Power P = b·φ̇² [W].
//!
//! This module also holds the hybrid-system logic the integrator needs: the mode (signs, stuck,
//! sliding), the switching functions and what happens at a switch ([`Model`] implements
//! [`crate::integrate::OdeSystem`]).

pub mod conical;
pub mod control;
pub mod effect;
pub mod effects;
pub mod flow;
pub mod fluid;
pub mod spec;

use serde::{Deserialize, Serialize};

pub use control::{Control, Signal};
pub use effects::{EFFECT_NAMES, Effect, EffectInfo, Effects, Kind, Observable, Scale, UnknownEffect, theoretical_added_inertia};
pub use flow::{Flow, Piece, PulseShape};
pub use spec::{ParamError, check_range};

use crate::integrate::{MAX_SWITCHES, OdeSystem};
use crate::trig;

/// Standard gravity, m/s².
pub const G_M_S2: f64 = 9.81;

/// How the fluid integral is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FluidTorque {
    /// The integral split where V_n changes sign along the plate (exact for the model's force law).
    #[default]
    Exact,
    /// The seed's eq. (4): the sign of V_n at the tip applied to the whole plate.
    PaperTipSign,
}

/// All parameters of a model, in SI units. `Default` is the inferred parameter set of
/// `docs/physics.md` (labelled *inferred*: the paper prints no plate dimensions) with C = 0.5.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Params {
    /// Plate length L from the pivot (top edge) to the free edge, m. Inferred: 0.4185.
    pub length_m: f64,
    /// Plate width B, m. Inferred: 0.10.
    pub width_m: f64,
    /// Plate mass m, kg. Inferred: 0.0498 (1 mm plexiglass).
    pub mass_kg: f64,
    /// Fluid density ρ, kg/m³ (air 1.2, water 1000).
    pub density_kg_m3: f64,
    /// The paper's interaction coefficient C (dimensionless; drag coefficient 2(1 + C)).
    pub interaction_c: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity_m_s2: f64,
    /// Spring c, N·m/rad.
    pub spring_nm_per_rad: f64,
    /// Generator coefficient b, N·m·s/rad (power P = b·φ̇²).
    pub damper_nms_per_rad: f64,
    /// Fluid-torque form.
    pub fluid_torque: FluidTorque,
    /// Flow profile V0(t).
    pub flow: Flow,
    /// Generator / area control law.
    pub control: Control,
    /// Unmodelled effects.
    pub effects: Effects,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            length_m: 0.4185,
            width_m: 0.10,
            mass_kg: 0.0498,
            density_kg_m3: 1.2,
            interaction_c: 0.5,
            gravity_m_s2: G_M_S2,
            spring_nm_per_rad: 0.0,
            damper_nms_per_rad: 0.0,
            fluid_torque: FluidTorque::Exact,
            flow: Flow::Still,
            control: Control::default(),
            effects: Effects::default(),
        }
    }
}

/// Initial state of the plate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Initial {
    /// φ(t0), rad from the downward vertical.
    pub phi_rad: f64,
    /// φ̇(t0), rad/s.
    pub omega_rad_s: f64,
}

impl Default for Initial {
    /// The paper's release: 29.7° (inferred from its periods), from rest.
    fn default() -> Self {
        Initial { phi_rad: 29.7f64.to_radians(), omega_rad_s: 0.0 }
    }
}

impl Params {
    /// Check every parameter; the message names the parameter and its valid range.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("--length (plate length L)", self.length_m, 0.0, false, 100.0, true, "m")?;
        check_range("--width (plate width B)", self.width_m, 0.0, false, 100.0, true, "m")?;
        check_range("--mass (plate mass m)", self.mass_kg, 0.0, false, 1e6, true, "kg")?;
        check_range("--density (fluid density ρ)", self.density_kg_m3, 0.0, true, 2e4, true, "kg/m³")?;
        check_range("--interaction (C)", self.interaction_c, -1.0, true, 100.0, true, "")?;
        check_range("--gravity (g)", self.gravity_m_s2, 0.0, true, 1e3, true, "m/s²")?;
        check_range("--spring (c)", self.spring_nm_per_rad, 0.0, true, 1e6, true, "N·m/rad")?;
        check_range("--damper (b)", self.damper_nms_per_rad, 0.0, true, 1e6, true, "N·m·s/rad")?;
        self.flow.validate()?;
        let c = &self.control;
        for (n, v) in [("--control: area_on", c.area_on), ("--control: area_off", c.area_off)] {
            check_range(n, v, 0.0, true, 1.0, true, "(fraction of B)")?;
        }
        for (n, v) in [("--control: b_on", c.b_on), ("--control: b_off", c.b_off)] {
            if let Some(v) = v {
                check_range(n, v, 0.0, true, 1e6, true, "N·m·s/rad")?;
            }
        }
        let e = &self.effects;
        // Re-check the effects through their own setter, which knows the ranges.
        let mut probe = Effects::default();
        for effect in Effect::ALL {
            probe.set(effect, e.get(effect))?;
        }
        if e.pivot_offset_m >= 0.5 * self.length_m {
            return Err(ParamError::new(
                "--effect pivot_offset",
                e.pivot_offset_m,
                format!("less than L/2 = {} m (the centre of mass must hang below the pivot)", 0.5 * self.length_m),
            ));
        }
        let j = self.inertia_kgm2();
        if !(j > 0.0) {
            return Err(ParamError::new(
                "--effect added_inertia",
                e.added_inertia_kgm2,
                format!("more than −J = {} kg·m² (total inertia must stay positive)", -self.plate_inertia_kgm2()),
            ));
        }
        Ok(())
    }

    /// The plate's own moment of inertia about the pivot, kg·m²: m·L²/3 for a pivot at the top
    /// edge; with the pivot a distance d below it, m·(L²/3 − L·d + d²).
    pub fn plate_inertia_kgm2(&self) -> f64 {
        let (l, d) = (self.length_m, self.effects.pivot_offset_m);
        self.mass_kg * (l * l / 3.0 - l * d + d * d)
    }

    /// Total moment of inertia J (plate plus `added_inertia`), kg·m².
    pub fn inertia_kgm2(&self) -> f64 {
        self.plate_inertia_kgm2() + self.effects.added_inertia_kgm2
    }

    /// Small-angle period of the undamped pendulum (gravity, spring c and hinge stiffness), s.
    pub fn small_angle_period_s(&self) -> f64 {
        let k = self.mass_kg * self.gravity_m_s2 * (0.5 * self.length_m - self.effects.pivot_offset_m)
            + self.spring_nm_per_rad
            + self.effects.hinge_stiffness_nm_per_rad;
        2.0 * std::f64::consts::PI * (self.inertia_kgm2() / k).sqrt()
    }
}

/// How the plate moves at present (the continuous part of the mode).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// Free motion.
    Free,
    /// Held by static pivot friction: φ̇ = 0 (Filippov sliding on φ̇ = 0).
    Stuck,
    /// Paper tip-sign form only: the tip moves with the flow, V_n(tip) = 0, the fluid torque taking
    /// whatever value in [−T, T] keeps it there (Filippov sliding on the switching surface).
    TipLocked,
}

/// The discrete state of the hybrid system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// Free, stuck or tip-locked.
    pub motion: Motion,
    /// Sign of φ̇ (±1) used by the still-air drag and Coulomb friction.
    pub omega_sign: f64,
    /// Sign of V_n at the tip (±1), used by the paper's tip-sign form.
    pub tip_sign: f64,
    /// Control state: true while the switching signal is positive.
    pub ctrl_on: bool,
    /// The smooth piece of a piecewise flow profile in force (fixed between breakpoints).
    pub piece: Piece,
}

/// Torques acting on the plate, N·m, and the powers they deliver, W.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Torques {
    /// Gravity, −m·g·r_g·sin φ.
    pub gravity: f64,
    /// Fluid.
    pub fluid: f64,
    /// Spring and hinge stiffness, −(c + k_h)·φ.
    pub spring: f64,
    /// Generator, −b·φ̇.
    pub generator: f64,
    /// Viscous damping and Coulomb friction.
    pub friction: f64,
}

/// Right-hand side evaluated once: what the integrator and the energy bookkeeping need.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Eval {
    /// φ̇ as the motion has it (equals the state's φ̇ except when stuck or tip-locked), rad/s.
    pub omega: f64,
    /// φ̈, rad/s².
    pub alpha: f64,
    /// The torques.
    pub torques: Torques,
    /// V0(t) including a background draft, m/s.
    pub v0: f64,
}

/// A model ready to integrate: [`Params`] turned into the coefficients of the equation of motion.
#[derive(Clone, Debug)]
pub struct Model {
    /// The parameters it was built from.
    pub params: Params,
    j: f64,
    grav: f64,
    lo: f64,
    hi: f64,
    kf: f64,
    stiffness: f64,
    b_on: f64,
    b_off: f64,
    area_on: f64,
    area_off: f64,
    viscous: f64,
    friction: f64,
    still: bool,
}

impl Model {
    /// Validate `params` and build the model.
    pub fn new(params: Params) -> Result<Model, ParamError> {
        params.validate()?;
        let p = &params;
        let d = p.effects.pivot_offset_m;
        let (b_on, b_off) = p.control.generator(p.damper_nms_per_rad);
        let (area_on, area_off) = p.control.area();
        Ok(Model {
            j: p.inertia_kgm2(),
            grav: p.mass_kg * p.gravity_m_s2 * (0.5 * p.length_m - d),
            lo: -d,
            hi: p.length_m - d,
            kf: (1.0 + p.interaction_c) * p.width_m * p.density_kg_m3,
            stiffness: p.spring_nm_per_rad + p.effects.hinge_stiffness_nm_per_rad,
            b_on,
            b_off,
            area_on,
            area_off,
            viscous: p.effects.viscous_damping_nms,
            friction: p.effects.coulomb_friction_nm,
            still: p.flow.is_still() && p.effects.background_draft_m_s == 0.0,
            params,
        })
    }

    /// Total moment of inertia, kg·m².
    pub fn inertia(&self) -> f64 {
        self.j
    }

    /// Mechanical energy ½Jφ̇² + m·g·r_g·(1 − cos φ) + ½(c + k_h)φ², J.
    pub fn mechanical_energy(&self, phi: f64, omega: f64) -> f64 {
        0.5 * self.j * omega * omega + self.grav * (1.0 - trig::cos(phi)) + 0.5 * self.stiffness * phi * phi
    }

    /// V0(t) + draft and its derivative on the mode's flow piece, m/s and m/s².
    #[inline]
    fn flow(&self, t: f64, mode: &Mode) -> (f64, f64) {
        // Still air with no draft: nothing to evaluate (the same zeros, without the flow's match
        // on every right-hand side).
        if self.still {
            return (0.0, 0.0);
        }
        let (v, dv) = self.params.flow.eval_piece(t, mode.piece);
        (v + self.params.effects.background_draft_m_s, dv)
    }

    /// V0(t) + draft, m/s ([`Model::flow`] without the derivative): on every stage and step, so
    /// still air skips the call (`flow` is not inlined in the page's wasm, built for size).
    #[inline(always)]
    fn v0(&self, t: f64, mode: &Mode) -> f64 {
        if self.still { 0.0 } else { self.flow(t, mode).0 }
    }

    /// Generator coefficient and area factor in the given control state.
    #[inline]
    fn setting(&self, ctrl_on: bool) -> (f64, f64) {
        if ctrl_on { (self.b_on, self.area_on) } else { (self.b_off, self.area_off) }
    }

    /// The fluid torque at (t, φ, φ̇) in free motion, N·m (the equation in [`fluid`]).
    #[inline(always)]
    fn fluid_torque(&self, v0: f64, phi: f64, omega: f64, mode: &Mode, area: f64) -> f64 {
        let k = self.kf * area;
        if k == 0.0 {
            return 0.0;
        }
        if self.still {
            // Eq. (2): −(1+C)Bρ φ̇|φ̇| (hi⁴ − lo⁴)/4, with the sign kept by the mode so the
            // right-hand side stays smooth inside a mode.
            return -k * mode.omega_sign * omega * omega * 0.25 * (self.hi.powi(4) - self.lo.powi(4));
        }
        let a = v0 * trig::cos(phi);
        match self.params.fluid_torque {
            FluidTorque::Exact => k * fluid::exact_integral(a, omega, self.lo, self.hi),
            FluidTorque::PaperTipSign => k * fluid::tip_sign_integral(a, omega, self.lo, self.hi, mode.tip_sign),
        }
    }

    /// All torques except pivot friction, at (t, φ, ω), N·m.
    #[inline]
    fn torques_without_friction(&self, v0: f64, phi: f64, omega: f64, mode: &Mode) -> Torques {
        self.torques_inlined(v0, phi, omega, mode)
    }

    /// [`Model::torques_without_friction`], always inlined: the copy in the right-hand side of free
    /// motion ([`Model::eval_free`]). The page's wasm is built for size, and there the call, not
    /// inlined, cost a tenth of a diagnosis; its other callers keep the call.
    #[inline(always)]
    fn torques_inlined(&self, v0: f64, phi: f64, omega: f64, mode: &Mode) -> Torques {
        let (b, area) = self.setting(mode.ctrl_on);
        Torques {
            gravity: -self.grav * trig::sin(phi),
            fluid: self.fluid_torque(v0, phi, omega, mode, area),
            spring: -self.stiffness * phi,
            generator: -b * omega,
            friction: -self.viscous * omega,
        }
    }

    /// The locked tip speed φ̇ = V0 cos φ / hi and, on the sliding surface, the fluid torque
    /// fraction σ ∈ [−1, 1] that keeps V_n(tip) = 0 and the resulting φ̈.
    fn tip_lock(&self, t: f64, phi: f64, mode: &Mode) -> (f64, f64, f64, Torques) {
        let (v, dv) = self.flow(t, mode);
        let (s, c) = trig::sin_cos(phi);
        let w = v * c / self.hi;
        let alpha_req = (dv * c - v * s * w) / self.hi;
        let mut tq = self.torques_without_friction(v, phi, w, mode);
        tq.friction -= self.friction * w.signum();
        let (_, area) = self.setting(mode.ctrl_on);
        let mag = self.kf * area * fluid::bracket(v * c, w, self.lo, self.hi);
        let rest = tq.gravity + tq.spring + tq.generator + tq.friction;
        let need = self.j * alpha_req - rest;
        // With no fluid torque available (a = w = 0) the lock cannot hold: the plate leaves on
        // the side the other torques push it to.
        let sigma = if mag > 0.0 { need / mag } else { sgn(need) * f64::INFINITY };
        tq.fluid = sigma.clamp(-1.0, 1.0) * mag;
        (w, alpha_req, sigma, tq)
    }

    /// Evaluate the equation of motion in `mode`.
    #[inline]
    pub fn eval(&self, t: f64, phi: f64, omega: f64, mode: &Mode) -> Eval {
        match mode.motion {
            Motion::Free => self.eval_free(t, phi, omega, mode),
            Motion::Stuck => {
                let (v0, _) = self.flow(t, mode);
                let mut tq = self.torques_without_friction(v0, phi, 0.0, mode);
                // Static friction balances everything else.
                tq.friction = -(tq.gravity + tq.fluid + tq.spring);
                Eval { omega: 0.0, alpha: 0.0, torques: tq, v0 }
            }
            Motion::TipLocked => {
                let (w, alpha, _, tq) = self.tip_lock(t, phi, mode);
                Eval { omega: w, alpha, torques: tq, v0: self.flow(t, mode).0 }
            }
        }
    }

    /// [`Model::eval`] in free motion (`mode.motion` is [`Motion::Free`]), always inlined: the
    /// right-hand side of nearly every step of every simulation.
    #[inline(always)]
    fn eval_free(&self, t: f64, phi: f64, omega: f64, mode: &Mode) -> Eval {
        let v0 = self.v0(t, mode);
        let mut tq = self.torques_inlined(v0, phi, omega, mode);
        tq.friction -= self.friction * mode.omega_sign;
        let sum = tq.gravity + tq.fluid + tq.spring + tq.generator + tq.friction;
        Eval { omega, alpha: sum / self.j, torques: tq, v0 }
    }

    /// The control switching signal at (t, φ, φ̇).
    #[inline]
    fn control_signal(&self, v0: f64, phi: f64, omega: f64) -> f64 {
        match self.params.control.signal {
            Signal::Constant => 1.0,
            Signal::Omega => omega,
            Signal::PhiOmega => phi * omega,
            Signal::OmegaVn => omega * (v0 * trig::cos(phi) - omega * self.hi),
        }
    }

    /// Net torque without friction on a plate at rest at φ, N·m.
    fn rest_torque(&self, t: f64, phi: f64, mode: &Mode) -> f64 {
        let (v0, _) = self.flow(t, mode);
        let tq = self.torques_without_friction(v0, phi, 0.0, mode);
        tq.gravity + tq.fluid + tq.spring
    }

    /// Decide the motion at rest (φ̇ = 0) under pivot friction: stuck, or moving off in a direction.
    fn at_rest(&self, t: f64, y: &mut [f64], mode: &mut Mode) {
        let tq = self.rest_torque(t, y[0], mode);
        if self.friction > 0.0 && tq.abs() <= self.friction {
            mode.motion = Motion::Stuck;
            y[1] = 0.0;
        } else {
            mode.motion = Motion::Free;
            mode.omega_sign = if tq != 0.0 { tq.signum() } else { 1.0 };
            if self.friction > 0.0 {
                y[1] = 0.0;
            }
        }
    }

    fn uses_tip_sign(&self) -> bool {
        self.params.fluid_torque == FluidTorque::PaperTipSign && !self.still && self.kf > 0.0
    }
}

fn sgn(x: f64) -> f64 {
    if x < 0.0 { -1.0 } else { 1.0 }
}

/// The plate as a hybrid system. State: `[φ, φ̇]` (N = 2), or `[φ, φ̇, W_fluid, E_harvested,
/// E_dissipated]` (N = 5: energies in J integrated alongside, for the energy balance
/// ΔE_mech = W_fluid − E_harvested − E_dissipated).
///
/// Switching functions: 0 — φ̇ (free; also marks every extremum), or the unstick margin
/// τ_f − |T| (stuck), or the lock margin 1 − |σ| (tip-locked); 1 — V_n at the tip (paper form);
/// 2 — the control signal.
impl Model {
    /// The right-hand side with the energy flows: [φ̇, φ̈, T_fluid·φ̇, −T_gen·φ̇, −T_friction·φ̇]
    /// (the first N of them).
    #[inline(never)]
    fn rhs_with_energy<const N: usize>(&self, t: f64, y: &[f64; N], mode: &Mode, dy: &mut [f64; N]) {
        let e = self.eval(t, y[0], y[1], mode);
        dy[0] = e.omega;
        dy[1] = e.alpha;
        if N >= 5 {
            let tq = &e.torques;
            dy[2] = tq.fluid * e.omega;
            dy[3] = -tq.generator * e.omega;
            dy[4] = -tq.friction * e.omega;
        }
    }
}

impl<const N: usize> OdeSystem<N> for Model {
    type Mode = Mode;

    fn initial_mode(&self, t: f64, y: &mut [f64; N]) -> Mode {
        let piece = self.params.flow.piece_at(t);
        let mut mode = Mode { motion: Motion::Free, omega_sign: sgn(y[1]), tip_sign: 1.0, ctrl_on: true, piece };
        let (v0, _) = self.flow(t, &mode);
        mode.tip_sign = sgn(v0 * trig::cos(y[0]) - y[1] * self.hi);
        mode.ctrl_on = self.control_signal(v0, y[0], y[1]) >= 0.0;
        if y[1] == 0.0 {
            self.at_rest(t, &mut y[..], &mut mode);
        }
        if self.uses_tip_sign() && mode.motion == Motion::Free {
            let (w, _, sigma, _) = self.tip_lock(t, y[0], &mode);
            if (y[1] - w).abs() <= 1e-12 * w.abs().max(1.0) && sigma.abs() < 1.0 {
                mode.motion = Motion::TipLocked;
                y[1] = w;
            }
        }
        mode
    }

    /// [φ̇, φ̈] (N = 2, the fits' simulations: inlined into the integrator's stages, free motion
    /// first), and the energy flows for N ≥ 5 (the page's and the CLI's trajectories:
    /// [`Model::rhs_with_energy`], a call).
    #[inline(always)]
    fn rhs(&self, t: f64, y: &[f64; N], mode: &Mode, dy: &mut [f64; N]) {
        if N == 2 {
            let e = if mode.motion == Motion::Free { self.eval_free(t, y[0], y[1], mode) } else { self.eval(t, y[0], y[1], mode) };
            dy[0] = e.omega;
            dy[1] = e.alpha;
        } else {
            self.rhs_with_energy(t, y, mode, dy);
        }
    }

    #[inline]
    fn switches(&self, t: f64, y: &[f64; N], mode: &Mode, g: &mut [f64; MAX_SWITCHES]) -> usize {
        let v0 = self.v0(t, mode);
        match mode.motion {
            Motion::Free => {
                g[0] = y[1];
                g[1] = if self.uses_tip_sign() { v0 * trig::cos(y[0]) - y[1] * self.hi } else { 1.0 };
            }
            Motion::Stuck => {
                g[0] = self.friction - self.rest_torque(t, y[0], mode).abs();
                g[1] = 1.0;
            }
            Motion::TipLocked => {
                let (_, _, sigma, _) = self.tip_lock(t, y[0], mode);
                g[0] = 1.0 - sigma.abs();
                g[1] = 1.0;
            }
        }
        let omega = if mode.motion == Motion::Free { y[1] } else { self.eval(t, y[0], y[1], mode).omega };
        g[2] = if self.params.control.is_constant() { 1.0 } else { self.control_signal(v0, y[0], omega) };
        3
    }

    fn on_switch(&self, k: usize, t: f64, y: &mut [f64; N], mut mode: Mode) -> Mode {
        match (k, mode.motion) {
            (0, Motion::Free) => {
                // φ̇ passed through zero: an extremum; with pivot friction the plate may stick.
                if self.friction > 0.0 || y[1] == 0.0 {
                    self.at_rest(t, &mut y[..], &mut mode);
                } else {
                    mode.omega_sign = sgn(y[1]);
                }
            }
            (0, Motion::Stuck) => {
                mode.motion = Motion::Free;
                mode.omega_sign = sgn(self.rest_torque(t, y[0], &mode));
            }
            (0, Motion::TipLocked) => {
                let (w, _, sigma, _) = self.tip_lock(t, y[0], &mode);
                mode.motion = Motion::Free;
                mode.tip_sign = sgn(sigma);
                y[1] = w;
                mode.omega_sign = sgn(w);
            }
            (1, Motion::Free) => {
                // The tip's relative velocity changed sign: cross, or lock onto the flow.
                let (w, _, sigma, _) = self.tip_lock(t, y[0], &mode);
                if sigma.abs() < 1.0 {
                    mode.motion = Motion::TipLocked;
                    y[1] = w;
                } else {
                    mode.tip_sign = sgn(sigma);
                }
            }
            (2, _) => {
                let (v0, _) = self.flow(t, &mode);
                let omega = self.eval(t, y[0], y[1], &mode).omega;
                mode.ctrl_on = self.control_signal(v0, y[0], omega) > 0.0;
            }
            _ => {}
        }
        mode
    }

    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.params.flow.next_breakpoint(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn still_air_right_hand_side_is_eq2() {
        let p = Params::default();
        let m = Model::new(p.clone()).unwrap();
        let (phi, w) = (0.3, -1.4);
        let mode = Mode { motion: Motion::Free, omega_sign: -1.0, tip_sign: 1.0, ctrl_on: true, piece: Piece::default() };
        let e = m.eval(0.0, phi, w, &mode);
        let (l, b, rho, mass, c) = (p.length_m, p.width_m, p.density_kg_m3, p.mass_kg, p.interaction_c);
        let eq2 = -3.0 * G_M_S2 / (2.0 * l) * phi.sin() - (1.0 + c) * b * rho * (3.0 * l * l / (4.0 * mass)) * w * w.abs();
        assert!((e.alpha - eq2).abs() < 1e-12 * eq2.abs(), "{} vs {}", e.alpha, eq2);
    }

    #[test]
    fn flow_forms_agree_with_eq4_when_no_sign_change() {
        let mut p = Params { flow: Flow::Constant { v_m_s: 10.0 }, fluid_torque: FluidTorque::PaperTipSign, ..Params::default() };
        let (phi, w) = (0.4, 1.0);
        let mode = Mode { motion: Motion::Free, omega_sign: 1.0, tip_sign: 1.0, ctrl_on: true, piece: Piece::default() };
        let tip = Model::new(p.clone()).unwrap().eval(0.0, phi, w, &mode).alpha;
        p.fluid_torque = FluidTorque::Exact;
        let exact = Model::new(p.clone()).unwrap().eval(0.0, phi, w, &mode).alpha;
        // Eq. (4) with its slips fixed, written out.
        let (l, v0) = (p.length_m, 10.0);
        let br = l.powi(4) * w * w / 4.0 - 2.0 * l.powi(3) * v0 * w * phi.cos() / 3.0 + l * l * v0 * v0 * phi.cos().powi(2) / 2.0;
        let j = p.mass_kg * l * l / 3.0;
        let eq4 = -3.0 * G_M_S2 / (2.0 * l) * phi.sin() + (1.0 + p.interaction_c) * p.width_m * p.density_kg_m3 * br * (v0 * phi.cos() - l * w).signum() / j;
        assert!((tip - eq4).abs() < 1e-12 * eq4.abs() && (exact - eq4).abs() < 1e-12 * eq4.abs());
    }

    #[test]
    fn validation_names_the_parameter() {
        let bad = |f: fn(&mut Params)| {
            let mut p = Params::default();
            f(&mut p);
            Model::new(p).unwrap_err().to_string()
        };
        assert!(bad(|p| p.mass_kg = -1.0).contains("--mass"));
        assert!(bad(|p| p.length_m = 0.0).contains("--length"));
        assert!(bad(|p| p.density_kg_m3 = f64::NAN).contains("--density"));
        assert!(bad(|p| p.interaction_c = -2.0).contains("--interaction"));
        assert!(bad(|p| p.effects.pivot_offset_m = 0.3).contains("pivot_offset"));
        assert!(bad(|p| p.effects.added_inertia_kgm2 = -1.0).contains("added_inertia"));
    }

    #[test]
    fn pivot_offset_inertia_is_the_parallel_axis_theorem() {
        let mut p = Params::default();
        p.effects.pivot_offset_m = 0.05;
        let (m, l, d) = (p.mass_kg, p.length_m, 0.05);
        let parallel = m * l * l / 12.0 + m * (l / 2.0 - d).powi(2);
        assert!((p.plate_inertia_kgm2() - parallel).abs() < 1e-15);
    }
}
