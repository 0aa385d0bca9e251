use pendulum::diagnose::blind;
use pendulum::diagnose::{DiagnoseOptions, diagnose};
use pendulum::model::{Effects, Initial, Params};
use pendulum::sim::{SimOptions, simulate};

fn run(name: &str, truth: &Params, plate: &Params, init: Initial, t_end: f64, lumped: bool) {
    let tr = simulate(truth, &init, &SimOptions { t_end_s: t_end, dt_out_s: 0.02, rtol: 1e-11, ..SimOptions::default() }).unwrap();
    let mut phi = tr.phi_rad.clone();
    blind::add_noise(&mut phi, 0.1f64.to_radians(), 7);
    let m = pendulum::data::Measurement { t_s: tr.t_s.clone(), phi_rad: phi, ..Default::default() };
    match diagnose(&m, plate, &DiagnoseOptions { no_forecast: true, no_limits: true, lumped, ..DiagnoseOptions::default() }) {
        Ok(d) => {
            let t = d.to_text();
            let v = t.lines().find(|l| l.starts_with("Verdict")).unwrap_or("");
            let sensor = t.lines().find(|l| l.starts_with("Sensor")).unwrap_or("(no sensor line)");
            eprintln!(
                "CASE {name}: {}\n    {}\n    end {:?}",
                &v[..v.len().min(200)],
                &sensor[..sensor.len().min(160)],
                d.free_decay_end.as_ref().map(|e| (e.t_s, e.why.chars().take(60).collect::<String>()))
            );
        }
        Err(e) => eprintln!("CASE {name}: ERROR {e}"),
    }
}

#[test]
fn probe() {
    let heavy = Params { interaction_c: 0.5, mass_kg: 20.0 * Params::default().mass_kg, ..Params::default() };
    let at = |phi: f64| Initial { phi_rad: phi, omega_rad_s: 0.0 };
    let sensor = Params {
        effects: Effects { angle_offset_rad: 1f64.to_radians(), zero_drift_rad_s: (0.3f64 / 60.0).to_radians(), ..Effects::default() },
        ..heavy.clone()
    };
    run("offset 1° + drift 0.3°/min, lumped", &sensor, &heavy, at(1.4), 300.0, true);
    let pair = Params { effects: Effects { viscous_damping_nms: 5e-4, coulomb_friction_nm: 3e-4, ..Effects::default() }, ..heavy.clone() };
    run("viscous 5e-4 + friction 3e-4, lumped", &pair, &heavy, at(1.4), 300.0, true);
    let off_rest = Params { effects: Effects { coulomb_friction_nm: 1e-3, angle_offset_rad: 1f64.to_radians(), ..Effects::default() }, ..heavy.clone() };
    run("friction 1e-3 + offset 1°, lumped", &off_rest, &heavy, at(1.4), 300.0, true);
    run("mid-swing start, none, lumped", &heavy, &heavy, Initial { phi_rad: 0.0, omega_rad_s: 4.0 }, 200.0, true);
    let fr = Params { effects: Effects { coulomb_friction_nm: 5e-4, ..Effects::default() }, ..heavy.clone() };
    run("mid-swing start, friction 5e-4, plate", &fr, &heavy, Initial { phi_rad: 0.0, omega_rad_s: 4.0 }, 200.0, false);
}
