//! A conical swing seen from the side: the `conical_swing` effect.
//!
//! A bob on a string released with a little sideways speed does not swing in a plane: it traces
//! a thin ellipse (semi-axes a along the swing, b = r·a across it, angles), and the ellipse
//! turns about the vertical at the classical small-amplitude rate of a spherical pendulum,
//!
//! ```text
//! Ψ̇ = (3/8)·ω_n·a·b = (3/8)·ω_n·r·A²          (the plane's turn, rad/s)
//! ```
//!
//! (the apsides advance in the sense of the bob's motion; e.g. Olsson, "The precessing spherical
//! pendulum", Am. J. Phys. 1981). A camera looking across the swing's first plane tracks the
//! projection of the bob, so the angle it records is
//!
//! ```text
//! φ_seen = atan2(sin φ·cos Ψ + r·(φ̇/ω_n)·sin Ψ,  cos φ)
//! ```
//!
//! with φ, φ̇ the swing along the ellipse's long axis (the planar motion the model integrates)
//! and r·φ̇/ω_n its short axis (for a = A cos ω_n t it is b sin ω_n t). The recorded swing
//! therefore shrinks as cos Ψ, faster and faster, while its phase slides by up to a quarter
//! period as the short axis comes into view: a decay that no damping law makes.
//!
//! A is the swing's amplitude from its energy, sin²(A/2) = sin²(φ/2) + φ̇²/(4ω_n²), constant
//! over an undamped swing, so that Ψ̇ does not wobble within a swing. The small-amplitude rate is
//! kept at large amplitude (where the true rate is a few per cent higher); the fitted r absorbs
//! that. The effect's value is σ = r² (unit 1), not r: the recorded angle is even in r (a
//! clockwise ellipse turns the other way and looks the same), so its derivative in r vanishes
//! at r = 0, where every fit starts and every score test is taken; in r² it does not.
//!
//! Checked against an independent integration of a spherical pendulum in three dimensions
//! (`diagnose::misspec`'s, which shares none of this code): see the tests there.
//!
//! Why written here: no crate models a spherical pendulum's projection; it is ten lines.

use crate::trig;

/// The projection of a conical swing of squared axis ratio σ = (b/a)².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConicalView {
    /// The axis ratio r = b/a = √σ.
    ratio: f64,
    /// The pendulum's small-angle natural frequency, rad/s.
    omega_n_rad_s: f64,
}

impl ConicalView {
    /// The view of a swing of squared axis ratio `sigma` (the effect's value) and small-angle
    /// natural frequency `omega_n_rad_s`; `None` for a planar swing (σ ≤ 0) or a frequency that
    /// is not positive and finite.
    pub fn new(sigma: f64, omega_n_rad_s: f64) -> Option<ConicalView> {
        (sigma > 0.0 && sigma.is_finite() && omega_n_rad_s > 0.0 && omega_n_rad_s.is_finite()).then(|| ConicalView { ratio: sigma.sqrt(), omega_n_rad_s })
    }

    /// The plane's turning rate Ψ̇ = (3/8)·ω_n·r·A² at the swing's state (φ rad, φ̇ rad/s), rad/s.
    ///
    /// Inlined, and min(·, 1) as a comparison (the same for every number, NaN included): on the
    /// page, built for size, the call and libm's `fmin` were 3 % of the string record's diagnosis.
    #[inline(always)]
    pub fn turn_rate(&self, phi_rad: f64, omega_rad_s: f64) -> f64 {
        let w = self.omega_n_rad_s;
        let s = (trig::sin(0.5 * phi_rad).powi(2) + (omega_rad_s / (2.0 * w)).powi(2)).sqrt();
        let s = if s < 1.0 { s } else { 1.0 };
        let amp = 2.0 * s.asin();
        0.375 * w * self.ratio * amp * amp
    }

    /// The angle a camera across the first plane records, rad, with the plane turned by `psi_rad`.
    pub fn seen(&self, psi_rad: f64, phi_rad: f64, omega_rad_s: f64) -> f64 {
        let across = self.ratio * omega_rad_s / self.omega_n_rad_s;
        (trig::sin(phi_rad) * trig::cos(psi_rad) + across * trig::sin(psi_rad)).atan2(trig::cos(phi_rad))
    }
}

/// Ψ carried along a solution that is reported piece by piece (the integrator's dense output):
/// [`PlaneTurn::advance`] integrates Ψ̇ to a later time by 3-point Gauss–Legendre quadrature
/// over the state there, so Ψ does not depend on how the record is sampled.
#[derive(Clone, Copy, Debug)]
pub struct PlaneTurn {
    pub view: ConicalView,
    /// The plane's turn so far, rad.
    pub psi_rad: f64,
    /// The time it is reached, s (the model's own clock).
    pub t_s: f64,
}

impl PlaneTurn {
    /// Start unturned at `t0_s`.
    pub fn new(view: ConicalView, t0_s: f64) -> PlaneTurn {
        PlaneTurn { view, psi_rad: 0.0, t_s: t0_s }
    }

    /// Integrate Ψ̇ from the last time to `t_s` with the state `(φ, φ̇)` at any time between
    /// (one accepted step of the integrator: smooth, a tenth of a period at most).
    pub fn advance(&mut self, t_s: f64, state: impl Fn(f64) -> (f64, f64)) {
        let h = t_s - self.t_s;
        if h <= 0.0 {
            return;
        }
        // 3-point Gauss–Legendre on [t, t + h]: nodes ½ ± ½√(3/5), ½; weights 5/18, 4/9, 5/18.
        const X: f64 = 0.387_298_334_620_741_7;
        let mid = self.t_s + 0.5 * h;
        let rate = |t: f64| {
            let (p, w) = state(t);
            self.view.turn_rate(p, w)
        };
        self.psi_rad += h * (5.0 / 18.0 * (rate(mid - X * h) + rate(mid + X * h)) + 4.0 / 9.0 * rate(mid));
        self.t_s = t_s;
    }

    /// The recorded angle at the last time reached, for the state (φ, φ̇) there, rad.
    pub fn seen(&self, phi_rad: f64, omega_rad_s: f64) -> f64 {
        self.view.seen(self.psi_rad, phi_rad, omega_rad_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_planar_swing_is_seen_as_it_is() {
        assert!(ConicalView::new(0.0, 5.0).is_none());
        assert!(ConicalView::new(-1e-4, 5.0).is_none());
        let v = ConicalView::new(1e-4, 5.0).unwrap();
        // Unturned, the camera sees the swing itself.
        assert!((v.seen(0.0, 0.7, 1.3) - 0.7).abs() < 1e-15);
        // Turned a quarter, it sees the short axis only: r·φ̇/ω_n at the centre.
        assert!((v.seen(std::f64::consts::FRAC_PI_2, 0.0, 2.0) - (0.01 * 2.0 / 5.0f64).atan()).abs() < 1e-12);
    }

    #[test]
    fn the_turn_rate_is_constant_over_an_undamped_small_swing_and_integrates_exactly() {
        let (w, a, r) = (4.0, 0.05, 0.02);
        let v = ConicalView::new(r * r, w).unwrap();
        let state = |t: f64| (a * (w * t).cos(), -a * w * (w * t).sin());
        let expect = 0.375 * w * r * a * a;
        for t in [0.0, 0.1, 0.37, 1.0] {
            let (p, o) = state(t);
            assert!((v.turn_rate(p, o) / expect - 1.0).abs() < 1e-3, "at t = {t}");
        }
        // Over many steps of a tenth of a period the quadrature adds up to Ψ̇·t.
        let mut turn = PlaneTurn::new(v, 0.0);
        let period = std::f64::consts::TAU / w;
        for k in 1..=300 {
            turn.advance(k as f64 * 0.1 * period, state);
        }
        assert!((turn.psi_rad / (expect * 30.0 * period) - 1.0).abs() < 1e-3, "{}", turn.psi_rad);
        // Going back is no step.
        let before = turn.psi_rad;
        turn.advance(0.0, state);
        assert_eq!(turn.psi_rad, before);
    }
}
