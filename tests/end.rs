//! Where the free decay ends (issue 14 §1): a hand that stops the swing, a knock, a second lift,
//! rest, a lost track. Each is put into a simulated record of the paper's plate at a known time;
//! the end must be found there (within a period before it, never after it), said why, and the
//! rest cut. Records that run free to their end — blind cases of every series, the measured
//! records — must keep all of their free decay.

use pendulum::data::{ImportOptions, Measurement, import_csv};
use pendulum::diagnose::{DiagnoseOptions, blind, diagnose, misspec};
use pendulum::fit::prepare;
use pendulum::model::{Effect, Initial, Params};
use pendulum::sim::{SimOptions, simulate};

const DT: f64 = 0.01;

/// The plate released from `phi0_deg` at rest, sampled every 10 ms for `t_end_s`: (t, φ rad).
fn free(p: &Params, init: Initial, t_end_s: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let tr = simulate(p, &init, &SimOptions { t_end_s, dt_out_s: DT, ..SimOptions::default() }).unwrap();
    (tr.t_s, tr.phi_rad, tr.omega_rad_s)
}

fn period(p: &Params) -> f64 {
    p.small_angle_period_s()
}

fn noisy(t: Vec<f64>, mut phi: Vec<f64>, seed: u64) -> Measurement {
    blind::add_noise(&mut phi, 0.05f64.to_radians(), seed);
    Measurement { t_s: t, phi_rad: phi, omega_rad_s: vec![], report: Default::default() }
}

/// The end found in `m`, checked to lie within one period before `at_s` (and not after it).
fn ends_near(m: &Measurement, at_s: f64, p: &Params, words: &str) {
    let d = prepare(m, None).unwrap();
    let e = d.end.as_ref().unwrap_or_else(|| panic!("no end found (expected near t = {at_s} s)"));
    assert!(e.t_s <= at_s + 2.0 * DT && e.t_s >= at_s - 1.1 * period(p), "end at {} s, event at {at_s} s (period {:.2} s): {}", e.t_s, period(p), e.why);
    assert!(e.why.contains(words), "{}", e.why);
    assert!(d.t_s.last().unwrap() < &(e.t_s + 1e-9), "the rest is cut");
    assert!(d.notes.iter().any(|n| n.contains("the free decay ends")), "{:?}", d.notes);
}

#[test]
fn a_hand_that_stops_the_swing() {
    let p = Params::default();
    let (t, mut phi, _) = free(&p, Initial { phi_rad: 0.5, omega_rad_s: 0.0 }, 30.0);
    // From t = 12 s the hand brings the plate to 0.1 rad within 0.3 s and holds it there.
    let (t_stop, hold) = (12.0, 0.1);
    let i0 = t.partition_point(|&x| x < t_stop);
    let from = phi[i0];
    for i in i0..t.len() {
        let f = ((t[i] - t_stop) / 0.3).min(1.0);
        phi[i] = from + (hold - from) * (0.5 - 0.5 * (std::f64::consts::PI * f).cos());
    }
    ends_near(&noisy(t, phi, 1), t_stop, &p, "stopped by a hand");
}

#[test]
fn a_knock_that_adds_energy() {
    let p = Params::default();
    let (mut t, mut phi, w) = free(&p, Initial { phi_rad: 0.4, omega_rad_s: 0.0 }, 15.0);
    let k = t.len() - 1;
    let (t2, phi2, _) = free(&p, Initial { phi_rad: phi[k], omega_rad_s: w[k] + 1.0f64.copysign(w[k]) }, 15.0);
    let knock = t[k];
    t.extend(t2[1..].iter().map(|x| x + knock));
    phi.extend(&phi2[1..]);
    ends_near(&noisy(t, phi, 2), knock, &p, "gains amplitude");
}

#[test]
fn a_second_lift_after_rest() {
    // Dry friction stops the plate; it rests, then a hand lifts it and lets go again.
    let mut p = Params::default();
    *p.effects.field_mut(Effect::CoulombFriction) = 2e-4;
    let (t, mut phi, _) = free(&p, Initial { phi_rad: 0.3, omega_rad_s: 0.0 }, 40.0);
    let stop = t.iter().zip(phi.windows(2)).rev().find(|(_, w)| (w[1] - w[0]).abs() > 1e-7).map(|(t, _)| *t).unwrap();
    assert!(stop < 30.0, "the friction stops the plate at {stop} s");
    let lift = stop + 5.0;
    let (t2, phi2, _) = free(&p, Initial { phi_rad: 0.4, omega_rad_s: 0.0 }, 15.0);
    let i0 = t.partition_point(|&x| x < lift);
    let rest = phi[i0];
    let mut tt = t[..i0].to_vec();
    let mut pp = phi[..i0].to_vec();
    // Lifted over 1 s from rest to 0.4 rad, then released.
    for i in 1..=100 {
        let f = i as f64 / 100.0;
        tt.push(lift + f);
        pp.push(rest + (0.4 - rest) * (0.5 - 0.5 * (std::f64::consts::PI * f).cos()));
    }
    tt.extend(t2[1..].iter().map(|x| x + lift + 1.0));
    pp.extend(&phi2[1..]);
    phi = pp;
    let m = noisy(tt, phi, 3);
    // The rest is found first: one period of it kept, the lift after it cut.
    let d = prepare(&m, None).unwrap();
    let e = d.end.as_ref().expect("an end");
    assert!(e.t_s < lift && e.why.contains("at rest"), "end at {} s (lift at {lift} s): {}", e.t_s, e.why);
    assert!(e.t_s > stop - period(&p), "the free decay up to the stop is kept: end {} s, stop {stop} s", e.t_s);
}

#[test]
fn a_lost_track() {
    let p = Params::default();
    let (t, mut phi, _) = free(&p, Initial { phi_rad: 0.5, omega_rad_s: 0.0 }, 20.0);
    // From t = 9 s the tracker follows something else: a jump of 40° and noise.
    let lost = 9.0;
    let i0 = t.partition_point(|&x| x < lost);
    for (j, x) in phi[i0..].iter_mut().enumerate() {
        *x = 0.7 + 0.05 * ((j as f64) * 1.7).sin();
    }
    ends_near(&noisy(t, phi, 4), lost, &p, "the track is lost");
}

/// Records that run free to their end keep it: 40 realistic blind cases (hands before the
/// release, long records, dropped frames), 40 misspecified ones (pushes, conical swings, coarse
/// encoders) and the measured records. Where dry friction stops the pendulum before the record
/// ends, the rest after a period of it is cut, and only there.
#[test]
fn free_records_keep_their_whole_decay() {
    let mut ended = vec![];
    let mut rests = 0;
    let friction = pendulum::diagnose::Hypothesis::One(Effect::CoulombFriction);
    let mut check = |what: String, m: &Measurement, truth| {
        if let Some(e) = prepare(m, None).unwrap().end {
            if truth == friction && e.why.contains("at rest") {
                rests += 1;
            } else {
                ended.push(format!("{what}: {}", e.why));
            }
        }
    };
    for i in 0..40 {
        let c = blind::generate_realistic(1, i);
        check(format!("realistic {i}"), &import_csv(c.csv.as_bytes(), &ImportOptions::default()).unwrap(), c.truth.effect);
        let c = misspec::generate(1, i);
        check(format!("misspecified {i} {:?}", c.mechanisms), &import_csv(c.case.csv.as_bytes(), &ImportOptions::default()).unwrap(), c.case.truth.effect);
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/realdata");
    for f in std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|x| x == "csv")) {
        let m = import_csv(&std::fs::read(&f).unwrap()[..], &ImportOptions::default()).unwrap();
        check(f.display().to_string(), &m, pendulum::diagnose::Hypothesis::None);
    }
    assert!(ended.is_empty(), "free decays cut short:\n{}", ended.join("\n"));
    assert!(rests >= 1, "a friction case of these comes to rest (realistic 32): its rest is cut");
}

/// The diagnosis says where it cut, in the JSON and the report.
#[test]
fn the_diagnosis_reports_the_cut() {
    let p = Params::default();
    let (t, mut phi, _) = free(&p, Initial { phi_rad: 0.5, omega_rad_s: 0.0 }, 20.0);
    let i0 = t.partition_point(|&x| x < 9.0);
    for (j, x) in phi[i0..].iter_mut().enumerate() {
        *x = 0.7 + 0.05 * ((j as f64) * 1.7).sin();
    }
    let m = noisy(t, phi, 5);
    let d = diagnose(&m, &p, &DiagnoseOptions { no_forecast: true, no_limits: true, ..DiagnoseOptions::default() }).unwrap();
    let json = serde_json::to_value(&d).unwrap();
    let end = &json["free_decay_end"];
    assert!(end["t_s"].as_f64().is_some_and(|t| t <= 9.0 + 2.0 * DT) && end["why"].as_str().is_some_and(|w| w.contains("lost")), "{end}");
    assert!(d.to_text().contains("the free decay ends at t ="), "{}", d.to_text());
    assert_eq!(d.verdict.effect.to_string(), "none", "{}", d.verdict.summary);
}

/// An end so early that too little free swing comes before it is not cut (the record is not
/// refused for it): a note says what was seen. At 12.5 Hz, a swing at 30 % of its amplitude for
/// its first period and then at full amplitude (a push at t ≈ 1 s) would be cut at 0.5 s,
/// leaving 7 samples.
#[test]
fn an_end_too_early_to_cut_is_only_noted() {
    let p = Params::default();
    let (t, phi, _) = free(&p, Initial { phi_rad: 0.5, omega_rad_s: 0.0 }, 20.0);
    let (t12, mut phi12): (Vec<f64>, Vec<f64>) = t.iter().zip(&phi).enumerate().filter(|(i, _)| i % 8 == 0).map(|(_, (a, b))| (*a, *b)).unzip();
    let push = t12.partition_point(|&x| x < period(&p));
    for x in phi12[..push].iter_mut() {
        *x *= 0.3;
    }
    let d = prepare(&noisy(t12, phi12, 6), None).expect("not refused");
    assert!(d.end.is_none(), "{:?}", d.end);
    assert!(d.notes.iter().any(|n| n.contains("too little free swing")), "{:?}", d.notes);
}

/// A conical start seen from the side: its projected amplitude falls ever faster as the swing's
/// plane turns, then grows back, with no energy gained. Never cut as a push: every conical case
/// of the misspecified series' first 400 at seeds 1 and 2 (4–80° releases, ellipses up to 4 %).
#[test]
fn a_conical_swing_is_not_a_push() {
    let mut cut = vec![];
    let mut seen = 0;
    for seed in [1, 2] {
        for i in 0..400 {
            let c = misspec::generate(seed, i);
            if !c.mechanisms.contains(&misspec::Mechanism::Conical) {
                continue;
            }
            seen += 1;
            let m = import_csv(c.case.csv.as_bytes(), &ImportOptions::default()).unwrap();
            if let Some(e) = prepare(&m, None).unwrap().end.filter(|e| !e.why.contains("at rest")) {
                cut.push(format!("seed {seed} case {i} (release {:.0}°): {}", c.case.phi0_deg, e.why));
            }
        }
    }
    assert!(seen >= 40, "{seen} conical cases");
    assert!(cut.is_empty(), "conical swings cut:\n{}", cut.join("\n"));
}

/// One bad sample (a tracker's mis-hit) is not a lost track: the record is kept whole.
#[test]
fn one_bad_sample_is_not_a_lost_track() {
    let p = Params::default();
    let (t, mut phi, _) = free(&p, Initial { phi_rad: 0.5, omega_rad_s: 0.0 }, 30.0);
    let i = t.partition_point(|&x| x < 12.0);
    phi[i] += 0.1;
    let d = prepare(&noisy(t, phi, 7), None).unwrap();
    assert!(d.end.is_none(), "{:?}", d.end);
}
