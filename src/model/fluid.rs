//! The fluid torque on the plate: the integral of the seed's eqs. (1), (3) and (4).
//!
//! Relative normal velocity at distance ξ from the pivot (seed eq. 3):
//!
//! ```text
//! V_n(ξ) = V0(t)·cos φ − ξ·φ̇
//! ```
//!
//! Force per unit area (1 + C)·ρ·V_n|V_n| ("concept of zones": pressure plus suction zone), so the
//! torque about the pivot of a plate of width B spanning ξ ∈ [lo, hi] is
//!
//! ```text
//! T_fluid = (1 + C)·B·ρ · ∫_lo^hi V_n(ξ)·|V_n(ξ)|·ξ dξ                       (exact form)
//! ```
//!
//! With a = V0 cos φ and w = φ̇, the antiderivative of (a − wξ)²·ξ is
//! F(x) = a²x²/2 − 2aw·x³/3 + w²x⁴/4. The integrand changes sign at ξ* = a/w; [`exact_integral`]
//! splits [lo, hi] there and sums sign·ΔF on each piece.
//!
//! The seed's eq. (4) instead takes the sign at the tip for the whole plate:
//!
//! ```text
//! T_fluid ≈ (1 + C)·B·ρ · [L⁴φ̇²/4 − 2L³V0φ̇cos φ/3 + L²V0²cos²φ/2] · sign(V0 cos φ − L φ̇)   (paper form)
//! ```
//!
//! which is [`tip_sign_integral`]. Two print slips in eq. (4) are fixed here (see
//! `docs/physics.md`): the printed equation lacks the factor 1/J that eq. (2) has, and carries a minus
//! sign in front of the fluid term that turns drag into anti-drag at V0 = 0. With the sign and 1/J
//! restored and V0 = 0, both forms reduce to eq. (2).

/// ∫ (a − wξ)²·ξ dξ from 0 to x (the antiderivative F(x) above).
#[inline]
pub fn antiderivative(a: f64, w: f64, x: f64) -> f64 {
    let x2 = x * x;
    x2 * (0.5 * a * a - (2.0 / 3.0) * a * w * x + 0.25 * w * w * x2)
}

/// ∫_lo^hi (a − wξ)·|a − wξ|·ξ dξ, exactly, split where the relative velocity changes sign.
/// Units: with a in m/s and w in rad/s and ξ in m, the result is in m⁴/s².
#[inline]
pub fn exact_integral(a: f64, w: f64, lo: f64, hi: f64) -> f64 {
    let f_lo = antiderivative(a, w, lo);
    let f_hi = antiderivative(a, w, hi);
    if w != 0.0 {
        let xs = a / w;
        if xs > lo && xs < hi {
            let f_s = antiderivative(a, w, xs);
            // On [lo, ξ*] the sign is that of a − w·lo, on [ξ*, hi] the opposite.
            let s_lo = (a - w * lo).signum();
            return s_lo * (f_s - f_lo) - s_lo * (f_hi - f_s);
        }
    }
    // One sign over the whole plate: that of the midpoint.
    let mid = 0.5 * (lo + hi);
    (a - w * mid).signum() * (f_hi - f_lo)
}

/// The paper's eq. (4) bracket with the sign of V_n taken at the tip: `sign · ∫_lo^hi (a − wξ)²ξ dξ`.
/// `tip_sign` is ±1 (the integrator keeps it as part of the mode; see [`super::Mode`]).
#[inline]
pub fn tip_sign_integral(a: f64, w: f64, lo: f64, hi: f64, tip_sign: f64) -> f64 {
    tip_sign * (antiderivative(a, w, hi) - antiderivative(a, w, lo))
}

/// Magnitude of the tip-sign bracket, ∫_lo^hi (a − wξ)²ξ dξ ≥ 0 for lo ≥ 0.
#[inline]
pub fn bracket(a: f64, w: f64, lo: f64, hi: f64) -> f64 {
    antiderivative(a, w, hi) - antiderivative(a, w, lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Midpoint-rule quadrature of the integrand, as an independent reference.
    fn quadrature(a: f64, w: f64, lo: f64, hi: f64) -> f64 {
        let n = 200_000;
        let dx = (hi - lo) / n as f64;
        (0..n)
            .map(|i| {
                let x = lo + (i as f64 + 0.5) * dx;
                let v = a - w * x;
                v * v.abs() * x * dx
            })
            .sum()
    }

    #[test]
    fn exact_form_matches_quadrature_with_and_without_a_sign_change() {
        for &(a, w) in &[(0.0, 2.0), (0.0, -3.0), (5.0, 0.0), (-4.0, 0.0), (1.0, 4.0), (1.0, -4.0), (-0.3, 2.0), (10.0, 30.0), (2.0, 1.0)] {
            for &(lo, hi) in &[(0.0, 0.4185), (-0.05, 0.3685)] {
                let e = exact_integral(a, w, lo, hi);
                let q = quadrature(a, w, lo, hi);
                assert!((e - q).abs() <= 1e-8 * (1.0 + q.abs()), "a={a} w={w} [{lo},{hi}]: {e} vs {q}");
            }
        }
    }

    #[test]
    fn still_air_reduces_to_eq2_bracket() {
        // ∫₀ᴸ (−wξ)|wξ|ξ dξ = −w|w| L⁴/4.
        let (w, l) = (1.7, 0.4185);
        assert!((exact_integral(0.0, w, 0.0, l) + w * w * l.powi(4) / 4.0).abs() < 1e-15);
        assert!((tip_sign_integral(0.0, w, 0.0, l, -1.0) + w * w * l.powi(4) / 4.0).abs() < 1e-15);
    }

    #[test]
    fn the_two_forms_agree_when_the_sign_does_not_change_along_the_plate() {
        let (a, w, l): (f64, f64, f64) = (10.0, 2.0, 0.4); // ξ* = 5 m, beyond the tip
        let s = (a - w * l).signum();
        assert!((exact_integral(a, w, 0.0, l) - tip_sign_integral(a, w, 0.0, l, s)).abs() < 1e-14);
        // …and differ when it does: ξ* = 0.2 m inside the plate.
        let (a, w): (f64, f64) = (1.0, 5.0);
        let d = exact_integral(a, w, 0.0, l) - tip_sign_integral(a, w, 0.0, l, (a - w * l).signum());
        assert!(d.abs() > 1e-3, "difference {d}");
    }
}
