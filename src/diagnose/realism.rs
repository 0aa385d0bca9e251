//! What real recordings do to a clean trajectory, for the blind generator: a hand that lifts and
//! holds the pendulum before letting go, frame times that jitter, frames that are dropped,
//! quantisation and noise. Each takes the samples as (true time, φ) and is seeded by the caller's
//! generator, so the same seed gives the same record everywhere.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::trig;

/// A lead-in before the release: hanging at rest for `rest_s`, lifted smoothly (half a cosine)
/// to the release angle over `lift_s`, held there for `hold_s`. Returns (t, φ) samples at
/// `rate_hz` ending just before the release, with times from 0; the free swing follows at
/// `rest_s + lift_s + hold_s`.
pub fn lead_in(phi_release_rad: f64, rest_s: f64, lift_s: f64, hold_s: f64, rate_hz: f64) -> Vec<(f64, f64)> {
    let total = rest_s + lift_s + hold_s;
    let n = (total * rate_hz).floor() as usize;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate_hz;
            let f = if t < rest_s {
                0.0
            } else if t < rest_s + lift_s {
                0.5 * (1.0 - trig::cos(std::f64::consts::PI * (t - rest_s) / lift_s))
            } else {
                1.0
            };
            (t, f * phi_release_rad)
        })
        .collect()
}

/// Camera frame times: the true instants are `nominal + N(0, jitter_s)` while the file reports
/// the nominal times. Returns the true sample times for a record of `count` frames at `rate_hz`
/// starting at `t0_s`, and the nominal ones.
pub fn jittered_times(rng: &mut ChaCha8Rng, t0_s: f64, count: usize, rate_hz: f64, jitter_s: f64) -> (Vec<f64>, Vec<f64>) {
    let nominal: Vec<f64> = (0..count).map(|i| t0_s + i as f64 / rate_hz).collect();
    let actual = nominal.iter().map(|&t| t + jitter_s * normal(rng)).collect();
    (actual, nominal)
}

/// Keep each frame with probability 1 − `fraction` (dropped frames leave gaps in the times).
pub fn drop_frames(rng: &mut ChaCha8Rng, keep: &mut [bool], fraction: f64) {
    for k in keep.iter_mut() {
        if rng.gen_range(0.0..1.0) < fraction {
            *k = false;
        }
    }
}

/// What a sensor reads of the angle `phi_deg`: with Gaussian noise of `noise_deg` added, then
/// quantised to steps of `quant_deg` (none at 0), degrees.
pub fn reading_deg(rng: &mut ChaCha8Rng, phi_deg: f64, noise_deg: f64, quant_deg: f64) -> f64 {
    let v = phi_deg + noise_deg * normal(rng);
    if quant_deg > 0.0 { (v / quant_deg).round() * quant_deg } else { v }
}

/// A unit normal deviate (Box–Muller on two uniforms in (0, 1]).
pub fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.r#gen::<f64>();
    let u2: f64 = rng.r#gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * trig::cos(std::f64::consts::TAU * u2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn lead_in_rests_lifts_and_holds() {
        let s = lead_in(0.5, 1.0, 2.0, 0.5, 100.0);
        assert_eq!(s.len(), 350);
        assert_eq!(s[50].1, 0.0);
        assert!((s[200].1 - 0.25).abs() < 1e-12, "{}", s[200].1);
        assert_eq!(s[349].1, 0.5);
    }

    #[test]
    fn jitter_and_drops_are_seeded() {
        let mut a = ChaCha8Rng::seed_from_u64(1);
        let mut b = ChaCha8Rng::seed_from_u64(1);
        let (ta, na) = jittered_times(&mut a, 0.0, 100, 30.0, 0.002);
        let (tb, _) = jittered_times(&mut b, 0.0, 100, 30.0, 0.002);
        assert_eq!(ta, tb);
        let sd = (ta.iter().zip(&na).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / 100.0).sqrt();
        assert!((sd - 0.002).abs() < 0.0007, "{sd}");
        let mut keep = vec![true; 10_000];
        drop_frames(&mut a, &mut keep, 0.05);
        let dropped = keep.iter().filter(|k| !**k).count();
        assert!((400..600).contains(&dropped), "{dropped}");
    }
}
