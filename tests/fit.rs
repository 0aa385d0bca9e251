//! Fitting on records with a known truth.

use pendulum::data::{ImportReport, Measurement};
use pendulum::fit::{CompareOptions, Free, Setup, compare, fit, prepare};
use pendulum::model::{Initial, Params};
use pendulum::sim::{SimOptions, simulate};

/// A synthetic record: the model with `params`, sampled at `rate_hz`, starting `skip_s` after the
/// release, with deterministic pseudo-random noise of standard deviation `noise_deg`.
fn record(params: &Params, rate_hz: f64, t_end: f64, skip_s: f64, noise_deg: f64) -> Measurement {
    let tr = simulate(params, &Initial::default(), &SimOptions { t_end_s: t_end, dt_out_s: 1.0 / rate_hz, rtol: 1e-11, ..SimOptions::default() }).unwrap();
    let mut s = 0x9e3779b97f4a7c15u64;
    let mut gauss = || {
        // Sum of 12 uniforms − 6: close enough to a unit normal for a test.
        let mut acc = 0.0;
        for _ in 0..12 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            acc += (s >> 11) as f64 / (1u64 << 53) as f64;
        }
        acc - 6.0
    };
    let (mut t, mut phi) = (vec![], vec![]);
    for i in 0..tr.len() {
        if tr.t_s[i] >= skip_s {
            t.push(tr.t_s[i]);
            phi.push(tr.phi_rad[i] + noise_deg.to_radians() * gauss());
        }
    }
    Measurement { t_s: t, phi_rad: phi, omega_rad_s: Vec::new(), report: ImportReport::default() }
}

#[test]
fn compare_recovers_the_interaction_coefficient_of_a_synthetic_record() {
    let truth = Params { interaction_c: 0.4, ..Params::default() };
    let m = record(&truth, 60.0, 10.8, 0.13, 0.2);
    let t0 = std::time::Instant::now();
    let cmp = compare(&m, &Params::default(), &CompareOptions::default()).unwrap();
    let elapsed = t0.elapsed();
    eprintln!("curves rms: {:?}", cmp.curves.iter().map(|c| c.rms_deg).collect::<Vec<_>>());
    assert!((cmp.best_c - 0.4).abs() < 3.0 * cmp.best_c_sigma.max(0.005), "C = {} ± {}", cmp.best_c, cmp.best_c_sigma);
    assert!(cmp.best_c_sigma > 0.0 && cmp.best_c_sigma < 0.05);
    assert_eq!(cmp.curves.len(), 3);
    // The best fit is at the noise level (0.2°); the paper's values are worse.
    let best = &cmp.curves[2];
    assert!((best.rms_deg - 0.2).abs() < 0.03, "rms {}", best.rms_deg);
    assert!(cmp.curves[0].rms_deg > best.rms_deg && cmp.curves[1].rms_deg > best.rms_deg);
    assert!(best.period_error_pct.abs() < 0.2, "{}", best.period_error_pct);
    assert!(best.amplitude_error_deg.len() >= 15);
    // The period shrinks from 1.0774 s towards the small-angle 1.0596 s as the amplitude decays.
    assert!(cmp.data_period_s > 1.0596 && cmp.data_period_s < 1.0774, "{}", cmp.data_period_s);
    eprintln!("compare took {elapsed:?}");
}

#[test]
fn release_from_a_hold_is_detected() {
    // Prepend 1 s of holding still at the release angle.
    let truth = Params { interaction_c: 0.5, ..Params::default() };
    let m = record(&truth, 100.0, 6.0, 0.0, 0.05);
    let mut t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
    let mut phi = vec![m.phi_rad[0]; 100];
    t.extend(m.t_s.iter().map(|x| x + 1.0));
    phi.extend(&m.phi_rad);
    let held = Measurement { t_s: t, phi_rad: phi, omega_rad_s: Vec::new(), report: ImportReport::default() };
    let p = prepare(&held, None).unwrap();
    assert!(p.released_from_hold);
    assert!((p.t_start_s - 1.0).abs() < 0.03, "{}", p.t_start_s);
    let cmp = compare(&held, &Params::default(), &CompareOptions::default()).unwrap();
    assert!((cmp.best_c - 0.5).abs() < 0.02, "{}", cmp.best_c);
}

/// A short hold (0.4 s at 30 fps, 12 samples) whose largest excursion is its last sample (as a
/// tracked video's hold can be: the tracker's sub-pixel wobble picks it): the hold is measured
/// from its start, not from that sample, and is cut. Before, only the run after the largest
/// excursion counted, and this record was fitted from its first, held, sample.
#[test]
fn a_short_hold_whose_peak_is_its_last_sample_is_cut() {
    let truth = Params { interaction_c: 0.5, ..Params::default() };
    let m = record(&truth, 30.0, 6.0, 0.0, 0.0);
    let phi0 = m.phi_rad[0];
    let mut t: Vec<f64> = (0..12).map(|i| i as f64 / 30.0).collect();
    let mut phi: Vec<f64> = (0..12).map(|i| phi0 - 1e-4 * (12 - i) as f64 * phi0.signum()).collect();
    phi[11] = phi0 + 1e-4 * phi0.signum();
    t.extend(m.t_s.iter().map(|x| x + 0.4));
    phi.extend(&m.phi_rad);
    let held = Measurement { t_s: t, phi_rad: phi, omega_rad_s: Vec::new(), report: ImportReport::default() };
    let p = prepare(&held, None).unwrap();
    assert!(p.released_from_hold, "the hold is cut");
    assert!((p.t_start_s - 0.4).abs() < 0.05, "{}", p.t_start_s);
}

/// A hold with a hand's tremor (0.3° at 10 Hz, above the hold band of 0.2°) before the release:
/// the hold ends at the last tremor peak before the pendulum leaves the band for good (within a
/// tremor period of the let-go), not at the tremor's first dip. Before, the first dip ended the
/// hold and the model started inside it (0.3 s early on the misspecified series' hand pushes).
#[test]
fn a_trembling_hold_ends_at_the_release() {
    let truth = Params { interaction_c: 0.5, ..Params::default() };
    let m = record(&truth, 100.0, 6.0, 0.0, 0.02);
    let phi0 = m.phi_rad[0];
    let mut t: Vec<f64> = (0..80).map(|i| i as f64 * 0.01).collect();
    let mut phi: Vec<f64> = t.iter().map(|&x| phi0 + 0.3f64.to_radians() * (std::f64::consts::TAU * 10.0 * x).sin() * phi0.signum()).collect();
    t.extend(m.t_s.iter().map(|x| x + 0.8));
    phi.extend(&m.phi_rad);
    let held = Measurement { t_s: t, phi_rad: phi, omega_rad_s: Vec::new(), report: ImportReport::default() };
    let p = prepare(&held, None).unwrap();
    assert!(p.released_from_hold, "the hold is cut");
    assert!((p.t_start_s - 0.8).abs() <= 0.1, "the model starts at {} s; let go at 0.8 s", p.t_start_s);
    assert!(p.t_start_s > 0.1, "the model starts at {} s, in the hold", p.t_start_s);
}

/// Dropped and doubled frames in a video track whose file times are nominal (a phone's variable
/// frame rate written as constant): `prepare` repairs the clock before anything is fitted (each
/// sample back at its true time), leaves the doubled samples out, and says so.
#[test]
fn dropped_and_doubled_frames_are_repaired_before_the_fit() {
    let truth = Params { interaction_c: 0.5, ..Params::default() };
    let fps = 30.0;
    let m = record(&truth, fps, 8.0, 0.0, 0.0);
    // Frames 50, 130, 131 and 200 dropped; frame 90 a copy of frame 89; times nominal.
    let kept: Vec<usize> = (0..m.t_s.len()).filter(|f| ![50, 130, 131, 200].contains(f)).collect();
    let mut phi: Vec<f64> = kept.iter().map(|&f| m.phi_rad[f]).collect();
    let d = kept.iter().position(|&f| f == 90).unwrap();
    phi[d] = phi[d - 1];
    let mut seed = 3u64;
    for p in &mut phi {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        *p += 0.03f64.to_radians() * (((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5) * 12f64.sqrt();
    }
    let t: Vec<f64> = (0..kept.len()).map(|i| i as f64 / fps).collect();
    let rec = Measurement { t_s: t, phi_rad: phi, omega_rad_s: Vec::new(), report: ImportReport::default() };
    let p = prepare(&rec, None).unwrap();
    let note = p.notes.iter().find(|n| n.starts_with("frame clock repaired")).unwrap_or_else(|| panic!("{:?}", p.notes));
    eprintln!("{note}");
    assert!(note.contains("4 dropped frame(s)") && note.contains("1 doubled frame(s)"), "{note}");
    // Every fitted sample at its true time (the doubled one left out).
    let true_t: Vec<f64> = kept.iter().map(|&f| m.t_s[f]).collect();
    assert_eq!(p.t_s.len(), kept.len() - 1);
    for &tf in &p.t_s {
        assert!(true_t.iter().any(|&x| (x - tf).abs() < 1e-9), "fitted sample at {tf} s is at no frame's true time");
    }
    assert!(!p.t_s.contains(&true_t[d]) || true_t[d] == true_t[d - 1], "the doubled sample is left out");
}

#[test]
fn lumped_mode_fits_natural_frequency_and_drag() {
    let truth = Params { interaction_c: 0.5, ..Params::default() };
    let m = record(&truth, 50.0, 8.0, 0.0, 0.1);
    let p = prepare(&m, None).unwrap();
    let init = pendulum::fit::initial_state(&p);
    let (period, k, _, _) = pendulum::fit::swing_estimates(&p);
    let s = Setup::lumped(std::f64::consts::TAU / period, k, init, p.t_start_s);
    let f = fit(&p, &s, &[Free::Phi0, Free::Omega0, Free::NaturalFreq, Free::DragFactor]).unwrap();
    let wn_true = (3.0 * truth.gravity_m_s2 / (2.0 * truth.length_m)).sqrt();
    let k_true = (1.0 + truth.interaction_c) * truth.width_m * truth.density_kg_m3 * 3.0 * truth.length_m.powi(2) / (4.0 * truth.mass_kg);
    let (wn, _) = f.value(Free::NaturalFreq).unwrap();
    let (kf, ks) = f.value(Free::DragFactor).unwrap();
    assert!((wn / wn_true - 1.0).abs() < 1e-3, "{wn} vs {wn_true}");
    assert!((kf - k_true).abs() < 3.0 * ks + 0.01 * k_true, "{kf} ± {ks} vs {k_true}");
}

#[test]
fn too_short_records_are_errors_not_panics() {
    let m = Measurement { t_s: vec![0.0, 0.1, 0.2], phi_rad: vec![0.1, 0.0, -0.1], omega_rad_s: Vec::new(), report: ImportReport::default() };
    let e = compare(&m, &Params::default(), &CompareOptions::default()).unwrap_err();
    assert!(e.to_string().contains("at least 20"), "{e}");
    let flat =
        Measurement { t_s: (0..100).map(|i| i as f64 * 0.01).collect(), phi_rad: vec![0.0; 100], omega_rad_s: Vec::new(), report: ImportReport::default() };
    assert!(compare(&flat, &Params::default(), &CompareOptions::default()).is_err());
}

/// A lab recording as it is often made: hanging at rest until 1.3 s, lifted by hand to the
/// release angle until 3.4 s, held, and let go at 3.57 s. The model must start at the release,
/// never during the lift or the hold, and say what it found.
#[test]
fn release_after_rest_lift_and_hold_is_found() {
    let truth = Params { interaction_c: 0.5, ..Params::default() };
    let m = record(&truth, 100.0, 8.0, 0.0, 0.05);
    let phi_rel = m.phi_rad[0];
    let (mut t, mut phi) = (vec![], vec![]);
    for i in 0..357 {
        let ti = i as f64 * 0.01;
        // Rest, then a smooth lift (half a cosine) from 1.3 s to 3.4 s, then a hold.
        let f = if ti < 1.3 {
            0.0
        } else if ti < 3.4 {
            0.5 * (1.0 - (std::f64::consts::PI * (ti - 1.3) / 2.1).cos())
        } else {
            1.0
        };
        t.push(ti);
        phi.push(f * phi_rel + 0.0005 * ((i * 7919 % 13) as f64 - 6.0) / 6.0);
    }
    t.extend(m.t_s.iter().map(|x| x + 3.57));
    phi.extend(&m.phi_rad);
    let rec = Measurement { t_s: t, phi_rad: phi, omega_rad_s: Vec::new(), report: ImportReport::default() };
    let p = prepare(&rec, None).unwrap();
    assert!((p.t_start_s - 3.57).abs() < 0.03, "model starts at {}: {:?}", p.t_start_s, p.notes);
    let why = p.release.clone().unwrap_or_default();
    assert!(why.contains("released at t = 3.5") && why.contains("at rest") && why.contains("by hand") && why.contains("held"), "{why}");
    let cmp = compare(&rec, &Params::default(), &CompareOptions::default()).unwrap();
    assert!((cmp.best_c - 0.5).abs() < 0.02, "{}", cmp.best_c);
}

/// A record that starts mid-swing (the camera started late) keeps its first samples: a free
/// approach to the first turning point is not a lift.
#[test]
fn a_record_that_starts_mid_swing_keeps_its_start() {
    let truth = Params { interaction_c: 0.5, ..Params::default() };
    for skip in [0.1, 0.3, 0.45, 0.7] {
        let m = record(&truth, 60.0, 8.0, skip, 0.05);
        let p = prepare(&m, None).unwrap();
        assert_eq!(p.t_start_s, m.t_s[0], "skip {skip}: {:?}", p.notes);
    }
}

/// The frame-slip detector (`fit::slips`) on the misspecified series' records, whose truth knows
/// each sample's true instant: where it repairs a clock the clock error at the end of the record
/// shrinks (or stays) and no record without dropped or doubled frames is touched but by chance.
#[test]
fn frame_slips_on_the_misspecified_series_move_clocks_the_right_way() {
    use pendulum::diagnose::misspec::{Mechanism, generate};
    let (mut touched, mut better, mut worse, mut false_hits, mut found, mut repaired) = (0, 0, 0, 0, 0, 0);
    for i in 0..200 {
        let c = generate(2, i);
        let slipped = c.mechanisms.iter().any(|m| matches!(m, Mechanism::DroppedFrames | Mechanism::DoubledFrames));
        let m = pendulum::data::import_csv(c.case.csv.as_bytes(), &Default::default()).expect("imports");
        let sigma = pendulum::fit::noise_rad(&m.phi_rad);
        let start = pendulum::fit::find_release(&m.t_s, &m.phi_rad, sigma).map_or(0, |r| r.index);
        let Some(s) = pendulum::fit::slips::find_frame_slips(&m.t_s[start..], &m.phi_rad[start..], sigma) else { continue };
        touched += 1;
        if !slipped {
            false_hits += 1;
            continue;
        }
        found += s.dropped_frames();
        repaired += usize::from(s.clock_repaired && !s.dropped.is_empty());
        let (n, k) = (s.t_s.len(), c.clean.t_s.len());
        let before = c.clean.t_true_s[k - 1] - c.clean.t_s[k - 1];
        let after = before - (s.t_s[n - 1] - m.t_s[m.t_s.len() - 1]);
        if after.abs() <= before.abs() + 0.5 * s.frame_s {
            better += 1;
        } else {
            worse += 1;
            eprintln!("case {i}: clock error at the end {:.1} → {:.1} frames: {}", before / s.frame_s, after / s.frame_s, s.describe(&m.t_s[start..]));
        }
    }
    eprintln!(
        "{touched} records with slips found ({repaired} with drops whose clock was repaired): the clock closer or as close in {better}, farther in {worse}; {found} dropped frames found; {false_hits} records without slips touched"
    );
    assert!(touched >= 15, "{touched} records repaired");
    assert!(worse <= 1, "{worse} clocks made worse");
    assert!(false_hits <= 1, "{false_hits} records without slips touched");
}

/// The comparison's best fit of C is the diagnosis' plate-mode baseline (one definition, through
/// `fit::robust::best_locked`): on a long record (60 s, 55 cycles, C = 0.4) both give the same C
/// to the bit, with the phase held, and the right one.
#[test]
fn the_comparisons_best_c_is_the_diagnosis_baseline() {
    use pendulum::diagnose::{DiagnoseOptions, diagnose};
    let truth = Params { interaction_c: 0.4, ..Params::default() };
    let m = record(&truth, 30.0, 60.0, 0.0, 0.2);
    let cmp = compare(&m, &Params::default(), &CompareOptions::default()).unwrap();
    let d = diagnose(&m, &Params::default(), &DiagnoseOptions { no_forecast: true, ..DiagnoseOptions::default() }).unwrap();
    assert_eq!(cmp.best_c.to_bits(), d.baseline.c.to_bits(), "compare {} vs diagnosis {}", cmp.best_c, d.baseline.c);
    assert!((cmp.best_c - 0.4).abs() < 3.0 * cmp.best_c_sigma.max(0.005), "C = {} ± {}", cmp.best_c, cmp.best_c_sigma);
    assert!(!cmp.notes.iter().any(|n| n.contains("phase") || n.contains("period")), "{:?}", cmp.notes);
}

/// The plate given against the record's period (`fit::robust::plate_period_note`): silent within
/// [0.8, 1.25] × the plate's small-angle period, a note outside it; the comparison and the
/// diagnosis carry it. On a plate 2.5 × as long as the one entered (period √2.5 = 1.58 × the
/// plate's), both say so, first in the comparison's notes; on the paper's plate neither does.
#[test]
fn a_record_far_from_the_plates_period_gets_a_note_and_is_still_compared() {
    use pendulum::diagnose::{DiagnoseOptions, diagnose};
    use pendulum::fit::robust::plate_period_note;
    let p = Params::default();
    let w = std::f64::consts::TAU / p.small_angle_period_s();
    for (ratio, noted) in [(0.79, true), (0.81, false), (1.0, false), (1.24, false), (1.26, true)] {
        let note = plate_period_note(&p, w / ratio);
        assert_eq!(note.is_some(), noted, "ratio {ratio}: {note:?}");
        if let Some(n) = note {
            assert!(n.contains(&format!("{ratio:.2} ×")) && n.contains("lumped mode"), "{n}");
        }
    }
    assert!(plate_period_note(&p, f64::NAN).is_none());
    let long = Params { length_m: 2.5 * p.length_m, ..p.clone() };
    let m = record(&long, 30.0, 40.0, 0.0, 0.2);
    let cmp = compare(&m, &p, &CompareOptions::default()).unwrap();
    let said = |n: &String| n.contains("× the plate's 1.060 s") && n.contains("not the rig's");
    assert!(said(&cmp.notes[0]), "{:?}", cmp.notes);
    let d = diagnose(&m, &p, &DiagnoseOptions { no_forecast: true, ..DiagnoseOptions::default() }).unwrap();
    assert!(d.notes.iter().any(said), "{:?}", d.notes);
    let lumped = diagnose(&m, &p, &DiagnoseOptions { lumped: true, no_forecast: true, ..DiagnoseOptions::default() }).unwrap();
    assert!(!lumped.notes.iter().any(|n| n.contains("small-angle period")), "lumped mode fits ω_n: {:?}", lumped.notes);
    let own = compare(&record(&p, 30.0, 20.0, 0.0, 0.2), &p, &CompareOptions::default()).unwrap();
    assert!(!own.notes.iter().any(|n| n.contains("small-angle period")), "{:?}", own.notes);
}
