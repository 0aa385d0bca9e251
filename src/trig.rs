//! sin and cos for the whole program: Cody–Waite reduction by π/2 and fitted polynomials on
//! [−π/4, π/4], within 2 ulps of the correctly rounded value (and 2.3e-16 absolute) where
//! |x| < 2²⁰·π/2.
//!
//! Written here rather than taken from `f64::sin` (libm), for speed and for the page's size:
//! - natively, glibc's `sin` saves and restores the floating-point environment on every call;
//!   that alone was 13 % of the string record's diagnosis (`perf record`, 2026-12-25), and `sin`
//!   in all 21 %: gravity's torque is evaluated at every stage of every step;
//! - on wasm32, `f64::sin` is libm's, whose reduction for arguments beyond 2²⁰·π/2 (Payne–Hanek,
//!   with its table of 2/π) is 4 KB of the page's wasm (raw) that no angle, phase or time here
//!   reaches.
//!
//! # Accuracy
//! x = n·π/2 + r with n the nearest integer to x·2/π, and r = ((x − n·P₁) − n·P₂) − n·P₃, where
//! P₁ and P₂ hold 33 bits of π/2 each (so n·P₁ and n·P₂ are exact for |n| < 2²⁰) and P₃ the
//! next 53: r is off by about |n|·2⁻¹²² (P₃'s rounding), beside the subtractions' rounding. On
//! |r| ≤ π/4 the polynomials of degree 13 and 14 ([`S`], [`C`]) are within 1.2e-17·|r| and
//! 4.6e-19 of the functions, so what is left is rounding: r's, up to an ulp of r, which is two
//! of sin r where |sin r| < ½ ≤ |r| (libm carries r's tail to avoid that; a physics integrated
//! to 1e-7 has no use for it), and the polynomials' (`tests::agrees_with_libm_to_two_ulps`).
//! Beyond 2²⁰·π/2 ≈ 1.6e6 rad the products n·P₁ round, and the absolute error grows as
//! |x|·1e-16 (a wrong digit at 1e13 rad); from 1e15 rad, where an ulp of x is an eighth of a
//! radian, and for an infinite or NaN argument, the result is NaN.

/// 2/π.
const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
/// π/2 to 33 significant bits.
const PIO2_1: f64 = 1.570_796_326_734_125_6;
/// The next 33 bits of π/2 (π/2 − P₁ to 33 bits).
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
/// π/2 − P₁ − P₂, to 53 bits.
const PIO2_3: f64 = 2.022_266_248_795_950_6e-21;

/// sin r ≈ r + r³·S(r²) on [−π/4, π/4]: the coefficients of S, a polynomial of degree 5 in
/// z = r² fitted to (sin √z/√z − 1)/z (`scripts/trig-coefficients.py`: least squares on 200
/// Chebyshev nodes of [0, (π/4)²], weighted by z, in 50-digit arithmetic); with them rounded to
/// doubles, |r³·(S − that)| ≤ 1.2e-17·|r|.
const S: [f64; 6] = [
    -0.166_666_666_666_666_3,
    0.008_333_333_333_322_219,
    -0.000_198_412_698_296_822_16,
    2.755_731_365_532_928_5e-6,
    -2.505_075_316_100_445_7e-8,
    1.589_654_220_778_672_2e-10,
];
/// cos r ≈ 1 − r²/2 + r⁴·C(r²) on [−π/4, π/4]: C fitted to (cos √z − 1 + z/2)/z² as [`S`] is
/// (weighted by z²); |r⁴·(C − that)| ≤ 4.6e-19.
const C: [f64; 6] = [
    0.041_666_666_666_666_595,
    -0.001_388_888_888_887_362,
    2.480_158_728_920_656_7e-5,
    -2.755_731_428_116_714_3e-7,
    2.087_571_449_318_443_4e-9,
    -1.135_923_037_716_418e-11,
];

/// c₀ + c₁z + … + c₅z⁵ by Estrin's scheme: three pairs at once, then z² and z⁴, so that the
/// chain of dependent operations is 4 long instead of Horner's 10 (the kernels are bound by
/// latency, not by the count of operations).
#[inline(always)]
fn poly5(c: &[f64; 6], z: f64) -> f64 {
    let z2 = z * z;
    (c[0] + c[1] * z) + z2 * ((c[2] + c[3] * z) + z2 * (c[4] + c[5] * z))
}

/// sin r on [−π/4, π/4].
#[inline(always)]
fn sin_kernel(r: f64) -> f64 {
    // A zero keeps its sign (−0 + +0 is +0).
    if r == 0.0 {
        return r;
    }
    let z = r * r;
    r + (r * z) * poly5(&S, z)
}

/// cos r on [−π/4, π/4]. 1 − r²/2 rounds by up to half an ulp of 1; that rounding,
/// (1 − w) − r²/2 with w the rounded value (exact), is added back with the small terms, which
/// keeps the result within an ulp.
#[inline(always)]
fn cos_kernel(r: f64) -> f64 {
    let z = r * r;
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * z) * poly5(&C, z))
}

/// 1.5·2⁵²: added to y with |y| < 2⁵¹, it leaves the nearest integer to y (ties to even) in the
/// sum's last bits, and taking it away again leaves that integer as a float.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// x = n·π/2 + r: (n mod 4, r), |r| ≤ π/4 (a rounding more where x·2/π rounds to the other
/// side of a half); r is NaN for |x| ≥ 1e15 (an ulp of x is then an eighth of a radian or more,
/// and x·2/π no longer fits the rounding), an infinity or NaN.
///
/// n by [`ROUNDER`] rather than `round_ties_even` and `as`: on x86-64 without SSE4.1 those are a
/// call of libm's `rint` and a saturating conversion, 5 % of a native diagnosis.
#[inline(always)]
fn reduce(x: f64) -> (u64, f64) {
    if !(x.abs() < 1e15) {
        return (0, f64::NAN);
    }
    let shifted = x * FRAC_2_PI + ROUNDER;
    let n = shifted - ROUNDER;
    // x itself where no reduction is needed (which keeps the sign of a zero).
    let r = if n == 0.0 { x } else { ((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3 };
    // The quadrant is the low two bits of n, which are those of `shifted` (two's complement).
    (shifted.to_bits() & 3, r)
}

/// sin x, x in rad.
#[inline]
pub fn sin(x: f64) -> f64 {
    let (q, r) = reduce(x);
    match q {
        0 => sin_kernel(r),
        1 => cos_kernel(r),
        2 => -sin_kernel(r),
        _ => -cos_kernel(r),
    }
}

/// cos x, x in rad.
#[inline]
pub fn cos(x: f64) -> f64 {
    let (q, r) = reduce(x);
    match q {
        0 => cos_kernel(r),
        1 => -sin_kernel(r),
        2 => -cos_kernel(r),
        _ => sin_kernel(r),
    }
}

/// (sin x, cos x), x in rad.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let (q, r) = reduce(x);
    let (s, c) = (sin_kernel(r), cos_kernel(r));
    match q {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Distance in units of the last place of `want` (at least the ulp of 2⁻¹⁰²² so that a
    /// zero compares).
    fn ulps(got: f64, want: f64) -> f64 {
        let ulp = (f64::from_bits(want.abs().to_bits() + 1) - want.abs()).max(f64::MIN_POSITIVE);
        (got - want).abs() / ulp
    }

    #[test]
    fn the_split_of_half_pi_adds_up() {
        // P₁ + P₂ + P₃ against π/2 in double-double: the first two are exact parts, and the
        // third is what is left of the double π/2 plus its known tail 6.123e-17.
        assert_eq!(PIO2_1.to_bits() & ((1 << 20) - 1), 0, "P₁ has 33 significant bits");
        assert_eq!(PIO2_2.to_bits() & ((1 << 20) - 1), 0, "P₂ has 33 significant bits");
        let tail = std::f64::consts::FRAC_PI_2 - PIO2_1; // exact (Sterbenz)
        assert!(((tail - PIO2_2) - (PIO2_3 - 6.123_233_995_736_766e-17)).abs() < 1e-31, "{tail:e}");
    }

    #[test]
    fn agrees_with_libm_to_two_ulps() {
        // libm's sin and cos are correctly rounded nearly everywhere: an independent reference.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(25);
        let mut worst: f64 = 0.0;
        for scale in [1e-8, 0.5, 1.0, 3.2, 10.0, 1e3, 1e5, 1.6e6] {
            for _ in 0..20_000 {
                let x: f64 = rng.gen_range(-scale..scale);
                let (s, c) = sin_cos(x);
                assert_eq!((s, c), (sin(x), cos(x)));
                worst = worst.max(ulps(s, x.sin())).max(ulps(c, x.cos()));
                // Absolute error, for arguments near a zero of the function.
                assert!((s - x.sin()).abs() < 2.3e-16 && (c - x.cos()).abs() < 2.3e-16, "x = {x:e}");
            }
        }
        assert!(worst <= 2.0, "{worst} ulps");
    }

    #[test]
    fn keeps_the_identities_and_the_edges() {
        for k in -8..=8 {
            // Near multiples of π/2 the result is the tiny remainder, not rounding noise.
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            assert!((sin(x) - x.sin()).abs() < 1e-31 + 1e-16 * x.sin().abs(), "k = {k}");
            assert!((cos(x) - x.cos()).abs() < 1e-31 + 1e-16 * x.cos().abs(), "k = {k}");
        }
        assert_eq!(sin(0.0), 0.0);
        assert!(sin(-0.0).is_sign_negative());
        assert_eq!(cos(0.0), 1.0);
        assert!(sin(f64::NAN).is_nan() && cos(f64::INFINITY).is_nan() && sin(f64::NEG_INFINITY).is_nan());
        assert!(sin(1e15).is_nan() && cos(-2e300).is_nan());
        // Past 2²⁰·π/2 the error grows with |x| but stays an error, not garbage.
        for x in [1e7, -3.3e9, 1e12, 9.9e14] {
            assert!((sin(x) - x.sin()).abs() < 1e-15 * x.abs(), "{x:e}");
            assert!(sin(x).abs() <= 1.0 && cos(x).abs() <= 1.0);
        }
    }
}
