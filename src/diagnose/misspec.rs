//! The misspecified series: blind records made by physics and sensors the diagnoser does not
//! contain, to prove that its verdicts and their probabilities stay honest off its own generator.
//!
//! The library's lumped model (what the diagnoser fits to a real record) is
//!
//! ```text
//! φ̈ = −ω_n² sin φ − k φ̇|φ̇|  [ − γ φ̇ ]  [ − f sgn φ̇ ]  [ − κ φ ]
//! ```
//!
//! with the bracketed terms its candidate effects (viscous damping, Coulomb friction, a hinge's
//! stiffness) and a sensor zero (offset, linear drift). Every case here breaks that model in at
//! least one way ([`Mechanism`]): friction with a Stribeck peak or Dahl pre-sliding instead of
//! Coulomb's law, drag ∝ |φ̇|^1.5–1.9, a bob on a string that stretches, a conical (elliptic)
//! start seen from the side, lens distortion and a rolling shutter on a tracked video, dropped
//! frames whose file times stay nominal and doubled frames, a coarse encoder, a hand that pushes
//! at the release after holding with a tremor, a zero that wanders instead of drifting linearly.
//!
//! The motion is integrated here, independently of [`crate::sim`] (fixed-step classical RK4 with
//! cubic Hermite dense output: none of the library's integrator, event location or effect code
//! is shared), so that the library's own discretisation cannot hide a mismatch.
//!
//! **What counts as right.** The base effect (none, viscous damping, Coulomb friction or a hinge,
//! at a strength log-uniform over 3–100 % of a real-rig magnitude, as in the calibration series)
//! is the truth; Stribeck and Dahl friction are Coulomb friction to the diagnoser's vocabulary.
//! Two mechanisms have a library effect that is their nearest description, which the verdict may
//! name besides the truth ([`Mechanism::allowed`]): a drag law between linear and quadratic is
//! part viscous, and a stretching string changes the restoring torque with amplitude as a hinge
//! does. A verdict is right when some hypothesis of its class contains the truth and names
//! nothing else but allowed effects (for a `none` truth: allowed effects only, `none` among
//! them). This is stricter than the other series,
//! where a pair that contains the truth counts as right.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::Hypothesis;
use super::blind::{BlindReport, Case, CaseResult, Truth};
use super::realism::{lead_in, normal, reading_deg};
use crate::model::{Effect, Params};
use crate::trig;

/// Standard gravity for the string's tension, m/s².
const G_M_S2: f64 = 9.81;

/// A way a case departs from the diagnoser's model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mechanism {
    /// Dry friction with a static peak decaying to Coulomb's level with speed:
    /// f(v) = [f_c + (f_s − f_c)·exp(−(v/v_s)²)]·tanh(v/v_ε), f_s = 1.2–2 f_c.
    Stribeck,
    /// Dry friction with pre-sliding (Dahl 1968): Ḟ = σ·φ̇·(1 − (F/f_c)·sgn φ̇), σ = f_c/φ_d with a
    /// pre-sliding angle φ_d of 0.01–0.15°.
    Dahl,
    /// Drag ∝ |φ̇|^n, n = 1.5–1.9, instead of the quadratic law (equal to it at half the release
    /// speed).
    PowerLawDrag,
    /// A bob on a string stretched by its tension (quasi-static, 0.2–2 % at rest): r = L₀·(1 +
    /// ε·(cos φ + L₀φ̇²/g)), and d(r²φ̇)/dt = −g·r·sin φ.
    StretchingString,
    /// A conical start: the bob released with a sideways speed (minor/major axis 0.5–4 %), a
    /// spherical pendulum whose ellipse precesses, tracked in the plane of the swing.
    Conical,
    /// Lens distortion on the tracked angle: φ_m = φ·(1 + κφ²), 0.2–2 % at the release.
    LensDistortion,
    /// A rolling shutter: each frame's bob is seen 10–30 ms × its height in the frame later.
    RollingShutter,
    /// Frames dropped (0.2–2 %) while the file's times stay nominal (variable frame rate read as
    /// constant): every later frame carries the wrong time.
    DroppedFrames,
    /// Frames doubled (0.5–3 %): a frame repeats the previous one's image at its own time.
    DoubledFrames,
    /// A coarse encoder: 0.18–0.9° steps.
    CoarseEncoder,
    /// A hand that holds with a tremor (8–12 Hz, 0.1–0.5°) and pushes at the release (a speed of
    /// 5–30 % of the swing's peak).
    HandPush,
    /// A sensor zero that wanders (three slow sinusoids, 0.3–1.5° in all) instead of drifting
    /// linearly.
    WanderingZero,
}

impl Mechanism {
    /// The library effects a verdict may name besides the truth: those that are this
    /// mechanism's nearest description in the diagnoser's vocabulary.
    pub fn allowed(self) -> &'static [Effect] {
        match self {
            Mechanism::PowerLawDrag => &[Effect::ViscousDamping],
            Mechanism::StretchingString => &[Effect::HingeStiffness],
            // The library's own name for it: a verdict that names it names what is there.
            Mechanism::Conical => &[Effect::ConicalSwing],
            _ => &[],
        }
    }
}

/// A misspecified case: the record (as [`Case`], diagnosed in lumped mode) and how it departs.
#[derive(Clone, Debug, Serialize)]
pub struct MisCase {
    pub case: Case,
    /// The mechanisms at work, at least one.
    pub mechanisms: Vec<Mechanism>,
    /// The free swing without noise, as the sensor would read it: the file's frame times from the
    /// release, s (nominal, whatever the frame's true instant), and the angle with the base effect and without it, rad (the truth's
    /// visibility is judged on these: [`visibility`]).
    #[serde(skip)]
    pub clean: Clean,
    /// Noise variance of the record's angle (noise and quantisation), rad².
    pub noise_var_rad2: f64,
}

/// A case's noise-free free swing, with and without its base effect.
#[derive(Clone, Debug, Default)]
pub struct Clean {
    pub t_s: Vec<f64>,
    /// Each sample's true instant on the file's clock, s (from the release, as `t_s`): where
    /// frames were dropped it runs ahead of `t_s` (the frame-slip detector's truth).
    pub t_true_s: Vec<f64>,
    pub with_rad: Vec<f64>,
    pub without_rad: Vec<f64>,
    /// True ω_n (rad/s) and k (1/rad) of the case, the visibility fit's start.
    pub omega_n_rad_s: f64,
    pub drag_per_rad: f64,
}

impl MisCase {
    /// Effects a right verdict may name besides the truth.
    pub fn allowed(&self) -> Vec<Effect> {
        let mut v = Vec::new();
        for m in &self.mechanisms {
            for e in m.allowed() {
                if !v.contains(e) {
                    v.push(*e);
                }
            }
        }
        v
    }

    /// Whether the hypothesis `h` is right for this case (see the module's rule); with
    /// `visible` false the base effect is below what the record shows ([`visibility`]), and a
    /// verdict without it (`none`) is right too.
    pub fn right(&self, h: Hypothesis, visible: bool) -> bool {
        let allowed = self.allowed();
        let named: Vec<Effect> = match h {
            Hypothesis::None => vec![],
            Hypothesis::One(a) => vec![a],
            Hypothesis::Pair(a, b) => vec![a, b],
        };
        match self.case.truth.effect {
            Hypothesis::One(t) => (named.contains(&t) || !visible) && named.iter().all(|e| *e == t || allowed.contains(e)),
            _ => named.iter().all(|e| allowed.contains(e)),
        }
    }
}

/// The base truths, cycling with the case index.
const BASES: [Option<Effect>; 4] = [None, Some(Effect::ViscousDamping), Some(Effect::CoulombFriction), Some(Effect::HingeStiffness)];

fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    (lo.ln() + rng.gen_range(0.0..1.0) * (hi / lo).ln()).exp()
}

/// The dry-friction law of a case.
#[derive(Clone, Copy, Debug)]
enum Friction {
    None,
    /// Coulomb's law, f rad/s², regularised over v_ε rad/s.
    Coulomb {
        f: f64,
        v_eps: f64,
    },
    Stribeck {
        f_c: f64,
        f_s: f64,
        v_s: f64,
        v_eps: f64,
    },
    /// Dahl's law: level f_c rad/s², pre-sliding angle φ_d rad.
    Dahl {
        f_c: f64,
        phi_d: f64,
    },
}

/// The true motion's physics, as angular accelerations (rad/s²) of the lumped pendulum.
#[derive(Clone, Copy, Debug)]
struct Physics {
    /// ω_n², 1/s².
    w2: f64,
    /// Drag: k·|φ̇|^n (k in the unit that makes it rad/s²).
    k: f64,
    n: f64,
    /// Viscous γ, 1/s.
    gamma: f64,
    /// Hinge κ, 1/s².
    kappa: f64,
    friction: Friction,
    /// String strain at rest ε (0: rigid).
    stretch: f64,
}

impl Physics {
    /// Friction's torque (rad/s²) opposing φ̇, and the rate of Dahl's state.
    fn friction(&self, omega: f64, state: f64) -> (f64, f64) {
        match self.friction {
            Friction::None => (0.0, 0.0),
            Friction::Coulomb { f, v_eps } => (f * (omega / v_eps).tanh(), 0.0),
            Friction::Stribeck { f_c, f_s, v_s, v_eps } => ((f_c + (f_s - f_c) * (-(omega / v_s).powi(2)).exp()) * (omega / v_eps).tanh(), 0.0),
            Friction::Dahl { f_c, phi_d } => (state, f_c / phi_d * omega * (1.0 - state / f_c * omega.signum())),
        }
    }

    /// d/dt of the planar state [φ, φ̇, F_dahl].
    fn planar(&self, y: [f64; 3]) -> [f64; 3] {
        let [phi, w, z] = y;
        let (fr, dz) = self.friction(w, z);
        let other = -self.k * w.abs().powf(self.n) * w.signum() - self.gamma * w - self.kappa * phi - fr;
        let acc = if self.stretch > 0.0 {
            // r = L₀(1 + ε(cos φ + L₀φ̇²/g)), ṙ = a + b·φ̈, φ̈·r = −g sin φ − 2ṙφ̇ (+ the other
            // torques, per unit inertia, taken at the rest length).
            let l0 = G_M_S2 / self.w2;
            let e = self.stretch;
            let r = l0 * (1.0 + e * (trig::cos(phi) + l0 * w * w / G_M_S2));
            let a = -l0 * e * trig::sin(phi) * w;
            let b = 2.0 * e * l0 * l0 * w / G_M_S2;
            (-G_M_S2 * trig::sin(phi) - 2.0 * a * w + other * l0) / (r + 2.0 * b * w)
        } else {
            -self.w2 * trig::sin(phi) + other
        };
        [w, acc, dz]
    }

    /// The stiffest rate the integrator must follow, 1/s.
    fn stiffness(&self, peak_omega: f64) -> f64 {
        match self.friction {
            Friction::None => 0.0,
            Friction::Coulomb { f, v_eps } => f / v_eps,
            Friction::Stribeck { f_s, v_eps, .. } => f_s / v_eps,
            Friction::Dahl { phi_d, .. } => peak_omega / phi_d,
        }
    }
}

fn rk4<const N: usize>(y: [f64; N], h: f64, f: &impl Fn([f64; N]) -> [f64; N]) -> [f64; N] {
    let add = |a: [f64; N], b: [f64; N], s: f64| std::array::from_fn(|i| a[i] + s * b[i]);
    let k1 = f(y);
    let k2 = f(add(y, k1, h / 2.0));
    let k3 = f(add(y, k2, h / 2.0));
    let k4 = f(add(y, k3, h));
    std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// A motion sampled on a grid with its rates: φ(t) by cubic Hermite interpolation. For a conical
/// run the grid holds the bob's x and z (and their rates) and φ = atan2(x, −z).
struct Dense {
    dt: f64,
    /// Per grid point: (u, u̇) and, for a conical run, (w, ẇ).
    u: Vec<[f64; 2]>,
    w: Vec<[f64; 2]>,
}

impl Dense {
    fn hermite(p: [f64; 2], q: [f64; 2], s: f64, dt: f64) -> f64 {
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * p[0] + (s3 - 2.0 * s2 + s) * dt * p[1] + (-2.0 * s3 + 3.0 * s2) * q[0] + (s3 - s2) * dt * q[1]
    }

    /// φ at time `t` from the release, rad.
    fn phi(&self, t: f64) -> f64 {
        let x = (t / self.dt).max(0.0);
        let i = (x.floor() as usize).min(self.u.len().saturating_sub(2));
        let s = (x - i as f64).clamp(0.0, 1.0);
        let u = Self::hermite(self.u[i], self.u[i + 1], s, self.dt);
        if self.w.is_empty() { u } else { u.atan2(-Self::hermite(self.w[i], self.w[i + 1], s, self.dt)) }
    }
}

/// Integrate the planar motion from (φ₀, φ̇₀) for `t_end_s`, stored every `dt_store` s.
fn integrate_planar(p: &Physics, phi0: f64, omega0: f64, t_end_s: f64, period_s: f64) -> Dense {
    let peak = p.w2.sqrt() * phi0.abs() + omega0.abs();
    let h_max = period_s / 1000.0;
    let stiff = p.stiffness(peak);
    let h_want = if stiff > 0.0 { h_max.min(1.5 / stiff) } else { h_max };
    let store = (period_s / 400.0 / h_want).ceil().max(1.0) as usize;
    let dt = period_s / 400.0;
    let h = dt / store as f64;
    let n = (t_end_s / dt).ceil() as usize + 2;
    let mut y = [phi0, omega0, 0.0];
    let f = |y| p.planar(y);
    let mut u = Vec::with_capacity(n);
    for _ in 0..n {
        u.push([y[0], y[1]]);
        for _ in 0..store {
            y = rk4(y, h, &f);
        }
    }
    Dense { dt, u, w: vec![] }
}

/// Integrate a spherical pendulum of length L (ω_n² = g/L) released at φ₀ in the x–z plane with
/// the sideways speed that makes an ellipse of axis ratio `ratio`, with quadratic drag and
/// viscous damping along the velocity: r̈ = g + λr + a_drag, λ keeping |r| = L.
fn integrate_conical(p: &Physics, phi0: f64, ratio: f64, t_end_s: f64, period_s: f64) -> Dense {
    let l = G_M_S2 / p.w2;
    let w_n = p.w2.sqrt();
    let f = |s: [f64; 6]| {
        let (r, v) = ([s[0], s[1], s[2]], [s[3], s[4], s[5]]);
        let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        // Angular drag k·|ω|^n along the velocity, as a linear acceleration (L·φ̈ in the plane).
        let ang = speed / l;
        let drag = if ang > 0.0 { p.k * ang.powf(p.n) * l / speed + p.gamma } else { p.gamma };
        let a = [-drag * v[0], -drag * v[1], -G_M_S2 - drag * v[2]];
        let lambda = -(speed * speed + r[0] * a[0] + r[1] * a[1] + r[2] * a[2]) / (l * l);
        [v[0], v[1], v[2], a[0] + lambda * r[0], a[1] + lambda * r[1], a[2] + lambda * r[2]]
    };
    let dt = period_s / 400.0;
    let store = 4;
    let h = dt / store as f64;
    let n = (t_end_s / dt).ceil() as usize + 2;
    let mut s = [l * trig::sin(phi0), 0.0, -l * trig::cos(phi0), 0.0, ratio * w_n * l * trig::sin(phi0).abs(), 0.0];
    let (mut u, mut w) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        u.push([s[0], s[3]]);
        w.push([s[2], s[5]]);
        for _ in 0..store {
            s = rk4(s, h, &f);
            // Back onto the sphere, the velocity tangent to it (the constraint's drift).
            let rn = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
            for c in &mut s[..3] {
                *c *= l / rn;
            }
            let radial = (s[0] * s[3] + s[1] * s[4] + s[2] * s[5]) / (l * l);
            for i in 0..3 {
                s[3 + i] -= radial * s[i];
            }
        }
    }
    Dense { dt, u, w }
}

/// Case `index` of the misspecified series `seed`.
pub fn generate(seed: u64, index: usize) -> MisCase {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x005E_ED0F_B1A5_u64 ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let base = BASES[index % BASES.len()];
    let strength = 10f64.powf(-1.5 * rng.r#gen::<f64>());
    let period_s = rng.gen_range(0.8..2.5);
    let w_n = std::f64::consts::TAU / period_s;
    let sign = if rng.r#gen::<bool>() { 1.0 } else { -1.0 };
    let phi0 = rng.gen_range(15f64..80.0).to_radians() * sign;
    let mut cycles = log_uniform(&mut rng, 8.0, 60.0);
    let video = rng.gen_range(0.0..1.0) < 0.65;
    let mut p = Physics { w2: w_n * w_n, k: log_uniform(&mut rng, 0.005, 0.04), n: 2.0, gamma: 0.0, kappa: 0.0, friction: Friction::None, stretch: 0.0 };
    let mut mechanisms = Vec::new();
    let peak = w_n * phi0.abs();
    match base {
        Some(Effect::ViscousDamping) => p.gamma = log_uniform(&mut rng, 0.003, 0.03) * strength * w_n / std::f64::consts::PI,
        Some(Effect::CoulombFriction) => {
            // Loss per half-swing Δ = 2f/ω_n²; the record keeps well over half its amplitude.
            let delta = log_uniform(&mut rng, 0.05, 0.6).to_radians() * strength;
            let f = delta * p.w2 / 2.0;
            cycles = cycles.min((0.45 * phi0.abs() / delta / 2.0).max(4.0));
            let v_eps = 2e-4 * peak;
            p.friction = match rng.gen_range(0..3) {
                0 => Friction::Coulomb { f, v_eps },
                1 => {
                    mechanisms.push(Mechanism::Stribeck);
                    Friction::Stribeck { f_c: f, f_s: f * rng.gen_range(1.2..2.0), v_s: rng.gen_range(0.02..0.15) * peak, v_eps }
                }
                _ => {
                    mechanisms.push(Mechanism::Dahl);
                    Friction::Dahl { f_c: f, phi_d: rng.gen_range(0.01f64..0.15).to_radians() }
                }
            };
        }
        Some(_) => p.kappa = log_uniform(&mut rng, 0.01, 0.08) * strength * p.w2 * if rng.r#gen::<bool>() { 1.0 } else { -1.0 },
        None => {}
    }
    // The extra departures: one or two when the friction law is not one already.
    let mut pool = vec![Mechanism::PowerLawDrag, Mechanism::HandPush, Mechanism::WanderingZero];
    if base.is_none_or(|b| b == Effect::ViscousDamping) {
        pool.push(Mechanism::Conical);
    }
    if p.friction_is_plain() {
        pool.push(Mechanism::StretchingString);
    }
    if video {
        pool.extend([Mechanism::LensDistortion, Mechanism::RollingShutter, Mechanism::DroppedFrames, Mechanism::DoubledFrames]);
    } else {
        pool.push(Mechanism::CoarseEncoder);
    }
    let extra = if mechanisms.is_empty() { rng.gen_range(1..=2) } else { rng.gen_range(0..=1) };
    for _ in 0..extra {
        let m = pool.swap_remove(rng.gen_range(0..pool.len()));
        if m == Mechanism::StretchingString && pool.contains(&Mechanism::Conical) {
            pool.retain(|x| *x != Mechanism::Conical);
        }
        if m == Mechanism::Conical {
            // The conical start is its own release (a sideways speed), not a hand's push.
            pool.retain(|x| *x != Mechanism::StretchingString && *x != Mechanism::HandPush);
        }
        if m == Mechanism::HandPush {
            pool.retain(|x| *x != Mechanism::Conical);
        }
        mechanisms.push(m);
    }
    let has = |m: Mechanism| mechanisms.contains(&m);
    if has(Mechanism::PowerLawDrag) {
        p.n = rng.gen_range(1.5..1.9);
        p.k *= (peak / 2.0).powf(2.0 - p.n);
    }
    if has(Mechanism::StretchingString) {
        p.stretch = rng.gen_range(0.002..0.02);
    }
    let record_s = cycles * period_s;
    let push_omega = if has(Mechanism::HandPush) { rng.gen_range(0.05..0.3) * peak * if rng.r#gen::<bool>() { 1.0 } else { -1.0 } } else { 0.0 };
    let ratio = if has(Mechanism::Conical) { rng.gen_range(0.005..0.04) } else { 0.0 };
    let run = |p: &Physics| {
        if ratio > 0.0 { integrate_conical(p, phi0, ratio, record_s + 0.1, period_s) } else { integrate_planar(p, phi0, push_omega, record_s + 0.1, period_s) }
    };
    let motion = run(&p);
    // The same swing without the base effect, for the truth's visibility.
    let motion0 = run(&Physics { gamma: 0.0, kappa: 0.0, friction: Friction::None, ..p });

    // The sensor.
    let (rate_hz, noise_deg, quant_deg, jitter_s) = if video {
        let rate = [24.0, 25.0, 30.0, 30.0, 50.0, 60.0, 60.0, 120.0][rng.gen_range(0..8usize)];
        (rate, rng.gen_range(0.15..0.6), 0.0, if rng.r#gen::<bool>() { rng.gen_range(0.0..0.003) } else { 0.0 })
    } else {
        let q = if has(Mechanism::CoarseEncoder) { [0.18, 0.36, 0.45, 0.9][rng.gen_range(0..4usize)] } else { 0.09 };
        ([200.0, 500.0, 1000.0][rng.gen_range(0..3usize)], rng.gen_range(0.0..0.02), q, 0.0)
    };
    let offset_deg = 0.7 * normal(&mut rng);
    let kappa_lens =
        if has(Mechanism::LensDistortion) { rng.gen_range(0.002..0.02) / (phi0 * phi0) * if rng.r#gen::<bool>() { 1.0 } else { -1.0 } } else { 0.0 };
    let shutter_s = if has(Mechanism::RollingShutter) { rng.gen_range(0.010..0.030) } else { 0.0 };
    let wander: Vec<(f64, f64, f64)> = if has(Mechanism::WanderingZero) {
        let total = rng.gen_range(0.3f64..1.5);
        (0..3).map(|_| (total / 3.0 * rng.gen_range(0.5..1.5), rng.gen_range(20.0..200.0), rng.gen_range(0.0..std::f64::consts::TAU))).collect()
    } else {
        vec![]
    };
    let drop = if has(Mechanism::DroppedFrames) { rng.gen_range(0.002..0.02) } else { 0.0 };
    let double = if has(Mechanism::DoubledFrames) { rng.gen_range(0.005..0.03) } else { 0.0 };
    let lead = if has(Mechanism::HandPush) || rng.gen_range(0.0..1.0) < 0.3 {
        Some((rng.gen_range(0.3..1.5), rng.gen_range(0.8..2.0), rng.gen_range(0.2..0.8)))
    } else {
        None
    };
    let tremor = if has(Mechanism::HandPush) { Some((rng.gen_range(0.1f64..0.5).to_radians(), rng.gen_range(8.0..12.0))) } else { None };
    let skip_s = if lead.is_some() { 0.0 } else { rng.gen_range(0.0..0.5) };
    let t_origin = if rng.r#gen::<bool>() { 0.0 } else { rng.gen_range(1.0..40.0) };

    let seen = |t: f64, phi: f64| -> f64 {
        let mut v = phi * (1.0 + kappa_lens * phi * phi);
        v += offset_deg.to_radians();
        for (a, per, ph) in &wander {
            v += (a * trig::sin(std::f64::consts::TAU * (t + skip_s) / per + ph)).to_radians();
        }
        v.to_degrees()
    };
    let mut csv = String::from("t_s,phi_deg\n");
    let mut write = |t_file: f64, phi_deg: f64, rng: &mut ChaCha8Rng| {
        csv.push_str(&format!("{:.6},{:.5}\n", t_file + t_origin, reading_deg(rng, phi_deg, noise_deg, quant_deg)));
    };
    let lead_s = lead.map_or(0.0, |(a, b, c)| a + b + c);
    if let Some((rest, lift, hold)) = lead {
        for (t, x) in lead_in(phi0, rest, lift, hold, rate_hz) {
            let held = t >= rest + lift;
            let shake = tremor.filter(|_| held).map_or(0.0, |(a, f)| a * trig::sin(std::f64::consts::TAU * f * t));
            write(t, seen(t - lead_s, x + shake), &mut rng);
        }
    }
    // Frames from the release on: file time nominal; true time jittered, skipped on drops,
    // repeated on doubles, late by the rolling shutter's row time.
    let count = ((record_s - skip_s) * rate_hz).floor() as usize;
    let mut taken = 0usize;
    let (mut last, mut last0) = (f64::NAN, f64::NAN);
    let mut clean = Clean { omega_n_rad_s: w_n, drag_per_rad: p.k.min(1.0), ..Clean::default() };
    for i in 0..count {
        while drop > 0.0 && rng.gen_range(0.0..1.0) < drop {
            taken += 1;
        }
        let t_true = skip_s + taken as f64 / rate_hz + jitter_s * normal(&mut rng);
        taken += 1;
        let at = |d: &Dense| {
            let phi = d.phi(t_true.max(0.0));
            if shutter_s > 0.0 { d.phi((t_true + shutter_s * (0.1 + 0.75 * trig::cos(phi))).max(0.0)) } else { phi }
        };
        let (mut phi, mut phi_0) = (at(&motion), at(&motion0));
        if double > 0.0 && last.is_finite() && rng.gen_range(0.0..1.0) < double {
            (phi, phi_0) = (last, last0);
        }
        (last, last0) = (phi, phi_0);
        let t_file = skip_s + i as f64 / rate_hz;
        // At the file's times: what the record can show is judged on the record as it is.
        clean.t_s.push(t_file);
        clean.t_true_s.push(t_true);
        clean.with_rad.push(seen(t_true, phi).to_radians());
        clean.without_rad.push(seen(t_true, phi_0).to_radians());
        write(t_file + lead_s - skip_s, seen(t_true, phi), &mut rng);
    }
    let case = Case {
        index,
        truth_params: Params::default(),
        geometry: Params::default(),
        lumped: true,
        truth: Truth { effect: base.map_or(Hypothesis::None, Hypothesis::One), value: f64::NAN },
        interaction_c: 0.0,
        phi0_deg: phi0.to_degrees(),
        rate_hz,
        noise_deg,
        quant_deg,
        skip_s,
        csv,
    };
    let noise_var_rad2 = noise_deg.to_radians().powi(2) + quant_deg.to_radians().powi(2) / 12.0;
    MisCase { case, mechanisms, clean, noise_var_rad2 }
}

impl Physics {
    fn friction_is_plain(&self) -> bool {
        !matches!(self.friction, Friction::Stribeck { .. } | Friction::Dahl { .. })
    }
}

/// How far the base effect shows in the record, in the unit of the diagnoser's twin rule: the
/// paper's lumped model (φ₀, φ̇₀, ω_n, k free) is fitted by least squares to the noise-free
/// free swing with the base effect and to the same swing without it, and the visibility is
/// n·(mean R²_with − mean R²_without)/σ² — the ΔBIC the effect could at best earn over the
/// baseline. Below [`super::TIE_DELTA_BIC`] the record cannot tell the truth from `none`
/// (its twin, by the same rule the diagnoser uses for its own hypotheses). `None` without a
/// base effect, or when a fit fails.
pub fn visibility(m: &MisCase) -> Option<f64> {
    if m.case.truth.effect == Hypothesis::None || m.clean.t_s.len() < 20 {
        return None;
    }
    let c = &m.clean;
    let mean_r2 = |phi: &[f64]| -> Option<(f64, usize)> {
        let rec = crate::data::Measurement { t_s: c.t_s.clone(), phi_rad: phi.to_vec(), omega_rad_s: vec![], report: Default::default() };
        let data = crate::fit::prepare_with(&rec, Some(c.t_s[0]), false).ok()?;
        let init = crate::fit::initial_state(&data);
        let setup = crate::fit::Setup::lumped(c.omega_n_rad_s, c.drag_per_rad, init, data.t_start_s);
        use crate::fit::Free;
        let f = crate::fit::fit(&data, &setup, &[Free::Phi0, Free::Omega0, Free::NaturalFreq, Free::DragFactor]).ok()?;
        Some((f.rss / f.residual_rad.len().max(1) as f64, f.residual_rad.len()))
    };
    let (with, n) = mean_r2(&c.with_rad)?;
    let (without, _) = mean_r2(&c.without_rad)?;
    Some(n as f64 * (with - without).max(0.0) / m.noise_var_rad2.max(1e-300))
}

/// Diagnose one misspecified case (lumped, no forecasts or limits) and score it by the module's
/// rule: right when a hypothesis of the verdict's class holds the truth and nothing but allowed
/// effects besides.
pub fn score(m: &MisCase, now_ms: &dyn Fn() -> f64) -> CaseResult {
    let t0 = now_ms();
    let outcome = super::blind::diagnosed(&m.case, false);
    let millis = now_ms() - t0;
    let case = m.case.clone();
    match outcome {
        Err(e) => CaseResult::failed(case, millis, e),
        Ok(d) => {
            let visible = visibility(m).is_none_or(|v| v >= super::TIE_DELTA_BIC);
            let v = &d.verdict;
            let correct = if v.class.is_empty() { m.right(v.effect, visible) } else { v.class.iter().any(|h| m.right(*h, visible)) };
            CaseResult::scored(case, &d, correct, None, millis)
        }
    }
}

/// Run `count` cases of the misspecified series `seed`, two at a time on two cores
/// ([`super::par_map`], which keeps case order).
pub fn run(seed: u64, count: usize, now_ms: &(dyn Fn() -> f64 + Sync), mut progress: impl FnMut(usize, usize)) -> (BlindReport, Vec<MisCase>) {
    let t0 = now_ms();
    let cases: Vec<MisCase> = (0..count).map(|i| generate(seed, i)).collect();
    let mut results: Vec<CaseResult> = Vec::with_capacity(count);
    for batch in cases.chunks(4) {
        results.extend(super::par_map(batch, |m| score(m, now_ms)));
        progress(results.len(), count);
    }
    (BlindReport::of(seed, results, now_ms() - t0), cases)
}

/// How the verdicts fared per mechanism, as text: cases, right, mean stated probability, and
/// verdicts stated at 0.9 or more that were wrong.
pub fn by_mechanism(report: &BlindReport, cases: &[MisCase]) -> String {
    use std::fmt::Write;
    let mut rows: Vec<(Mechanism, usize, usize, f64, usize, usize)> = Vec::new();
    for (r, m) in report.results.iter().zip(cases) {
        for &k in &m.mechanisms {
            let i = match rows.iter().position(|x| x.0 == k) {
                Some(i) => i,
                None => {
                    rows.push((k, 0, 0, 0.0, 0, 0));
                    rows.len() - 1
                }
            };
            let row = &mut rows[i];
            row.1 += 1;
            row.2 += usize::from(r.correct);
            row.3 += if r.probability.is_finite() { r.probability } else { 0.0 };
            row.4 += usize::from(r.probability >= 0.9);
            row.5 += usize::from(r.probability >= 0.9 && !r.correct);
        }
    }
    let mut s = String::from("mechanism            cases  right  stated  at ≥0.9  wrong at ≥0.9\n");
    for (k, n, ok, p, hi, bad) in rows {
        let name = serde_json::to_value(k).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default();
        let _ = writeln!(s, "{name:<20} {n:>5}  {:>4.0} %  {:>6.3}  {hi:>7}  {bad:>13}", ok as f64 / n as f64 * 100.0, p / n as f64);
    }
    let _ = writeln!(s, "\nwrong verdicts (case: truth → verdict at its probability, the truth's visibility; mechanisms):");
    for (r, m) in report.results.iter().zip(cases).filter(|(r, _)| !r.correct) {
        let vis = visibility(m).map(|v| format!(", visibility {v:.0}")).unwrap_or_default();
        let pair = r.combined_with.map(|c| format!(" + {c}")).unwrap_or_default();
        let _ = writeln!(s, "  {:>4}: {} → {}{pair} at {:.3}{vis}; {:?}", r.case.index, r.case.truth.effect, r.verdict, r.probability, m.mechanisms);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The generator's own integrator agrees with the library's on the physics both share (the
    /// lumped pendulum with quadratic drag and viscous damping): an independent reference.
    #[test]
    fn planar_integrator_matches_the_library_where_the_physics_is_shared() {
        let (w_n, k, gamma) = (5.0, 0.02, 0.05);
        let p = Physics { w2: w_n * w_n, k, n: 2.0, gamma, kappa: 0.0, friction: Friction::None, stretch: 0.0 };
        let period = std::f64::consts::TAU / w_n;
        let dense = integrate_planar(&p, 0.6, 0.0, 20.0, period);
        let mut setup = crate::fit::Setup::lumped(w_n, k, crate::model::Initial { phi_rad: 0.6, omega_rad_s: 0.0 }, 0.0);
        let j = setup.params.inertia_kgm2();
        *setup.params.effects.field_mut(Effect::ViscousDamping) = gamma * j;
        let model = crate::model::Model::new(setup.params.clone()).unwrap();
        let times: Vec<f64> = (0..2000).map(|i| i as f64 * 0.01).collect();
        let lib = crate::sim::sample_at(&model, &setup.init, 0.0, &times, 1e-11, 5_000_000).unwrap();
        let worst = times.iter().zip(&lib.phi_rad).map(|(t, x)| (dense.phi(*t) - x).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-6, "largest difference {worst:e} rad");
    }

    /// Without damping, a conical run conserves energy, and its projection starts as the
    /// planar swing does.
    #[test]
    fn conical_run_conserves_energy_and_starts_planar() {
        let w_n = 4.0;
        let p = Physics { w2: w_n * w_n, k: 0.0, n: 2.0, gamma: 0.0, kappa: 0.0, friction: Friction::None, stretch: 0.0 };
        let period = std::f64::consts::TAU / w_n;
        let cone = integrate_conical(&p, 0.5, 0.0, 10.0, period);
        let flat = integrate_planar(&p, 0.5, 0.0, 10.0, period);
        let worst = (0..1000).map(|i| (cone.phi(i as f64 * 0.01) - flat.phi(i as f64 * 0.01)).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-5, "ratio 0: cone and plane differ by {worst:e}");
        // With a sideways start the swing plane turns: its projected amplitude falls although no
        // energy is lost (Airy's precession).
        let cone = integrate_conical(&p, 0.5, 0.1, 60.0, period);
        let amp = |d: &Dense, t0: f64| (0..200).map(|i| d.phi(t0 + i as f64 * period / 200.0).abs()).fold(0.0, f64::max);
        assert!(amp(&cone, 55.0) < 0.99 * amp(&cone, 0.0), "{} vs {}", amp(&cone, 55.0), amp(&cone, 0.0));
        // No energy is lost: the bob never rises above its release height.
        let l = G_M_S2 / p.w2;
        let z0 = cone.w[0][0];
        assert!((z0 + l * 0.5f64.cos()).abs() < 1e-12);
        let highest = cone.w.iter().map(|w| w[0]).fold(f64::NEG_INFINITY, f64::max);
        assert!(highest <= z0 + 1e-6 * l, "the bob rose above its release: {highest} > {z0}");
    }

    /// The library's `conical_swing` (the precession rate and projection of model::conical)
    /// follows this module's spherical pendulum, integrated in three dimensions with none of its
    /// code: over 38 periods of ellipses 2–4 % wide, released at 17–57°, with and without drag,
    /// the library at its best axis ratio stays within 1.5 % of the release angle of the swing,
    /// and that ratio is within 25 % of the generator's (whose sideways speed is set at the
    /// release, so at a large release its ellipse is narrower than its nominal ratio: b/a ≈
    /// ratio·sin²φ₀/φ₀²); without the effect the projection is lost by far more.
    #[test]
    fn the_librarys_conical_swing_follows_a_spherical_pendulum() {
        for (phi0, ratio, k) in [(0.5, 0.03, 0.01), (1.0, 0.02, 0.0), (1.0, 0.02, 0.03), (0.3, 0.04, 0.02)] {
            let w_n = 4.0;
            let p = Physics { w2: w_n * w_n, k, n: 2.0, gamma: 0.0, kappa: 0.0, friction: Friction::None, stretch: 0.0 };
            let period = std::f64::consts::TAU / w_n;
            let cone = integrate_conical(&p, phi0, ratio, 61.0, period);
            let times: Vec<f64> = (0..6000).map(|i| i as f64 * 0.01).collect();
            let rms = |sigma: f64| {
                let mut setup = crate::fit::Setup::lumped(w_n, k, crate::model::Initial { phi_rad: phi0, omega_rad_s: 0.0 }, 0.0);
                *setup.params.effects.field_mut(Effect::ConicalSwing) = sigma;
                let model = crate::model::Model::new(setup.params.clone()).unwrap();
                let lib = crate::sim::sample_at(&model, &setup.init, 0.0, &times, 1e-10, 5_000_000).unwrap();
                (times.iter().zip(&lib.phi_rad).map(|(t, x)| (cone.phi(*t) - x).powi(2)).sum::<f64>() / times.len() as f64).sqrt()
            };
            let (best_f, with) =
                (0..=40).map(|i| 0.6 + 0.02 * i as f64).map(|f| (f, rms((f * ratio).powi(2)))).fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            let without = rms(0.0);
            eprintln!("φ0 {phi0} rad, b/a {ratio}, k {k}: RMS {:.4}° at {best_f:.2} × the ratio, {:.4}° without", with.to_degrees(), without.to_degrees());
            assert!(with < 0.015 * phi0 && with < 0.2 * without, "φ0 {phi0}, b/a {ratio}: {with:e} rad with, {without:e} without");
            assert!((0.75..=1.25).contains(&best_f), "φ0 {phi0}, b/a {ratio}: best at {best_f} × the ratio");
        }
    }

    /// Dahl's friction saturates at its level while sliding and Stribeck's starts above it.
    #[test]
    fn friction_laws_reach_their_levels() {
        let p = Physics { w2: 1.0, k: 0.0, n: 2.0, gamma: 0.0, kappa: 0.0, friction: Friction::Dahl { f_c: 0.3, phi_d: 1e-3 }, stretch: 0.0 };
        let mut z = 0.0;
        for _ in 0..20_000 {
            z += 1e-5 * p.friction(2.0, z).1;
        }
        assert!((z - 0.3).abs() < 1e-6, "{z}");
        let s = Physics { friction: Friction::Stribeck { f_c: 0.3, f_s: 0.5, v_s: 0.1, v_eps: 1e-4 }, ..p };
        assert!((s.friction(0.01, 0.0).0 - 0.498).abs() < 0.002 && (s.friction(1.0, 0.0).0 - 0.3).abs() < 1e-9);
    }

    /// Every case departs from the model, every mechanism occurs, bases cycle, seeds repeat.
    #[test]
    fn cases_are_misspecified_seeded_and_cover_every_mechanism() {
        let mut seen = Vec::new();
        for i in 0..80 {
            let m = generate(3, i);
            assert!(!m.mechanisms.is_empty(), "case {i}");
            assert_eq!(m.case.truth.effect, BASES[i % 4].map_or(Hypothesis::None, Hypothesis::One));
            seen.extend(m.mechanisms.iter().copied());
            if i < 4 {
                assert_eq!(m.case.csv, generate(3, i).case.csv);
                assert!(m.case.csv.lines().count() > 200, "case {i}: {} lines", m.case.csv.lines().count());
            }
        }
        for m in [
            Mechanism::Stribeck,
            Mechanism::Dahl,
            Mechanism::PowerLawDrag,
            Mechanism::StretchingString,
            Mechanism::Conical,
            Mechanism::LensDistortion,
            Mechanism::RollingShutter,
            Mechanism::DroppedFrames,
            Mechanism::DoubledFrames,
            Mechanism::CoarseEncoder,
            Mechanism::HandPush,
            Mechanism::WanderingZero,
        ] {
            assert!(seen.contains(&m), "{m:?} never drawn in 80 cases");
        }
    }

    /// The scoring rule: the truth must be named, and nothing else but allowed effects.
    #[test]
    fn right_means_the_truth_and_nothing_unallowed() {
        let mut m = generate(3, 2);
        m.case.truth.effect = Hypothesis::One(Effect::CoulombFriction);
        m.mechanisms = vec![Mechanism::PowerLawDrag];
        assert!(m.right(Hypothesis::One(Effect::CoulombFriction), true));
        assert!(m.right(Hypothesis::Pair(Effect::ViscousDamping, Effect::CoulombFriction), true));
        assert!(!m.right(Hypothesis::Pair(Effect::HingeStiffness, Effect::CoulombFriction), true));
        assert!(!m.right(Hypothesis::None, true) && !m.right(Hypothesis::One(Effect::ViscousDamping), true));
        // An effect the record cannot show: `none` (or an allowed effect alone) is right too.
        assert!(m.right(Hypothesis::None, false) && m.right(Hypothesis::One(Effect::ViscousDamping), false));
        assert!(!m.right(Hypothesis::One(Effect::HingeStiffness), false));
        m.case.truth.effect = Hypothesis::None;
        assert!(m.right(Hypothesis::None, true) && m.right(Hypothesis::One(Effect::ViscousDamping), true));
        m.mechanisms = vec![Mechanism::Conical];
        assert!(!m.right(Hypothesis::One(Effect::ViscousDamping), true));
    }
}
