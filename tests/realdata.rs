//! The measured records in data/realdata: what the diagnosis must find on each.

use pendulum::data::{ImportOptions, import_csv};
use pendulum::fit::robust::{fit_locked, swing_start};
use pendulum::fit::{Free, Setup, initial_state, lm::LmOptions, prepare, swing_estimates};

fn load(name: &str) -> pendulum::data::Measurement {
    let path = format!("{}/data/realdata/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    import_csv(&bytes, &ImportOptions::default()).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn proto_locked_baseline() {
    for name in [
        "opencv_simple_L065.csv",
        "rotary_arm_encoder_1kHz_63deg.csv",
        "rotary_arm_encoder_1kHz_90deg.csv",
        "tracker_heavy_bob_80deg_375s.csv",
        "tracker_string_86deg_371s.csv",
    ] {
        let t0 = std::time::Instant::now();
        let m = load(name);
        let p = prepare(&m, None).unwrap();
        let ss = swing_start(&p).unwrap();
        let (_, k, _, _) = swing_estimates(&p);
        let s = Setup::lumped(ss.omega_n_rad_s, k, initial_state(&p), p.t_start_s);
        let free = [Free::Phi0, Free::Omega0, Free::NaturalFreq, Free::DragFactor];
        let lf = fit_locked(&p, &s, &free, ss.first_period_s, &LmOptions { ftol: 1e-7, ..LmOptions::default() }).unwrap();
        eprintln!(
            "{name}: n {} start {:.3} wn0 {:.4} → {:?} rms {:.3}° noise {:.3}° evals {} windows {:?} {} [{:?}] notes {:?}",
            p.t_s.len(),
            p.t_start_s,
            ss.omega_n_rad_s,
            lf.fit.values,
            lf.fit.rms_rad.to_degrees(),
            p.noise_rad.to_degrees(),
            lf.evals,
            lf.windows_s,
            lf.check.summary,
            t0.elapsed(),
            p.notes
        );
    }
}

#[test]
#[ignore]
fn proto_predict_cost() {
    let m = load("tracker_string_86deg_371s.csv");
    let p = prepare(&m, None).unwrap();
    let ss = swing_start(&p).unwrap();
    let s = Setup::lumped(ss.omega_n_rad_s, 0.0028, initial_state(&p), p.t_start_s);
    for _ in 0..2 {
        let t0 = std::time::Instant::now();
        for _ in 0..20 {
            s.predict(&p.t_s).unwrap();
        }
        eprintln!("predict {} pts: {:?} per sim", p.t_s.len(), t0.elapsed() / 20);
    }
    let few: Vec<f64> = p.t_s.iter().step_by(20).copied().collect();
    let t0 = std::time::Instant::now();
    for _ in 0..20 {
        s.predict(&few).unwrap();
    }
    eprintln!("predict {} pts: {:?} per sim", few.len(), t0.elapsed() / 20);
    let mut sf = s.clone();
    sf.params.effects.coulomb_friction_nm = 2.5e-4;
    let t0 = std::time::Instant::now();
    for _ in 0..20 {
        sf.predict(&p.t_s).unwrap();
    }
    eprintln!("with friction: {:?} per sim", t0.elapsed() / 20);
}
