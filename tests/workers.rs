//! A diagnosis shared between two workers, as the page runs it ([`Diagnoser`]): each holds the
//! same record, runs some of every round's jobs and is told what the other's found. The result
//! must be the diagnosis run in one place, to the bit (the JSON is compared whole), its
//! simulation count included once each worker is told of the other's simulations.

use pendulum::data::{ImportOptions, Measurement, import_csv};
use pendulum::diagnose::{DiagnoseOptions, Diagnoser, blind, diagnose};
use pendulum::model::Params;

/// Which worker runs a job: `true` for worker 0, given the round and the job.
type Share = dyn Fn(usize, usize) -> bool;

/// `m` diagnosed by two [`Diagnoser`]s: in each round worker 0 runs the jobs `i` with
/// `mine(round, i)` and worker 1 the others, and both advance on all the results. Returns both
/// workers' diagnoses as JSON, and how many jobs each ran.
fn shared(m: &Measurement, params: &Params, opts: &DiagnoseOptions, mine: &Share) -> ([String; 2], [usize; 2]) {
    let mut w = [Diagnoser::new(m, params, opts).unwrap(), Diagnoser::new(m, params, opts).unwrap()];
    let (mut round, mut ran) = (0, [0, 0]);
    while w[0].jobs() > 0 {
        assert_eq!(w[0].jobs(), w[1].jobs(), "the workers disagree on round {round}");
        let n = w[0].jobs();
        // Each job in its worker, with the simulations it ran there.
        let mut found = Vec::with_capacity(n);
        let mut sims = [0, 0];
        for i in 0..n {
            let k = usize::from(!mine(round, i));
            let before = w[k].simulations();
            found.push(w[k].run(i).expect("a job of the round"));
            sims[k] += w[k].simulations() - before;
            ran[k] += 1;
        }
        assert!(w[0].run(n).is_none(), "a job past the round's last");
        for (k, d) in w.iter_mut().enumerate() {
            d.add_simulations(sims[1 - k]);
            d.advance(&found).unwrap();
        }
        round += 1;
    }
    assert!(round >= 2, "only {round} rounds");
    (w.map(|d| serde_json::to_string(&d.finish().unwrap().0).unwrap()), ran)
}

/// Whichever way the jobs are shared, the diagnosis of one place.
fn assert_same(name: &str, m: &Measurement, params: &Params, opts: &DiagnoseOptions) {
    let one = serde_json::to_string(&diagnose(m, params, &DiagnoseOptions { no_limits: true, ..opts.clone() }).unwrap()).unwrap();
    let alternating = |_: usize, i: usize| i.is_multiple_of(2);
    let swapped = |r: usize, i: usize| (i + r) % 2 == 1;
    let ways: [(&str, &Share); 2] = [("alternating", &alternating), ("the other way round", &swapped)];
    for (how, mine) in ways {
        let ([a, b], ran) = shared(m, params, opts, mine);
        assert!(ran[0] > 0 && ran[1] > 0, "{name}: one worker ran nothing ({ran:?})");
        assert!(a == one, "{name} ({how}): worker 0's diagnosis differs from the one run in one place");
        assert!(b == one, "{name} ({how}): worker 1's diagnosis differs from the one run in one place");
    }
}

/// Two measured records in lumped mode (a dry-friction arm and a Tracker video), forecasts on.
#[test]
fn two_workers_give_the_diagnosis_of_one_on_measured_records() {
    for name in ["rotary_arm_encoder_1kHz_63deg.csv", "opencv_simple_L065.csv"] {
        let path = format!("{}/data/realdata/{name}", env!("CARGO_MANIFEST_DIR"));
        let m = import_csv(&std::fs::read(&path).unwrap(), &ImportOptions::default()).unwrap();
        assert_same(name, &m, &Params::default(), &DiagnoseOptions { lumped: true, no_geometry: true, ..DiagnoseOptions::default() });
    }
}

/// Plate mode, every effect a candidate (the conical swing and the clock among them), on blind
/// cases with a hidden hinge spring and dry friction.
#[test]
fn two_workers_give_the_diagnosis_of_one_in_plate_mode() {
    for index in [3, 5] {
        let case = blind::generate(20261213, index);
        let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
        assert_same(&format!("blind case {index}"), &m, &case.geometry, &DiagnoseOptions::default());
    }
}

/// Results that are not the round's are refused with a message, and the diagnosis then stops.
#[test]
fn results_that_are_not_the_rounds_are_refused() {
    let case = blind::generate(20261213, 1);
    let m = import_csv(case.csv.as_bytes(), &ImportOptions::default()).unwrap();
    let opts = DiagnoseOptions { no_forecast: true, ..DiagnoseOptions::default() };
    let d = Diagnoser::new(&m, &case.geometry, &opts).unwrap();
    let found: Vec<Vec<f64>> = (0..d.jobs()).map(|i| d.run(i).unwrap()).collect();
    assert!(found.iter().any(|f| f.len() > 100), "no fit among the first round's results");
    let cut = |k: usize| -> Vec<Vec<f64>> { found.iter().map(|f| f[..f.len().min(k)].to_vec()).collect() };
    let shuffled: Vec<Vec<f64>> = found.iter().rev().cloned().collect();
    for (what, bad, says) in [
        ("one result short", found[1..].to_vec(), "not those of the diagnosis' current round"),
        ("every result cut short", cut(40), "malformed"),
        ("in the wrong order", shuffled, "not of this job"),
    ] {
        let mut d = Diagnoser::new(&m, &case.geometry, &opts).unwrap();
        let e = d.advance(&bad).expect_err(what);
        assert!(e.to_string().contains(says), "{what}: {e}");
        assert_eq!(d.jobs(), 0, "{what}: the diagnosis goes on");
        assert!(d.finish().is_err(), "{what}: a report from a failed round");
    }
    let mut d = Diagnoser::new(&m, &case.geometry, &opts).unwrap();
    d.advance(&found).unwrap();
    assert!(d.jobs() > 0, "no pair round after the singles");
}
