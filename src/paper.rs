//! Reproducing the paper: its figures (2, 5–6, 8–9) from the same drawing code the page uses, and
//! a table of our numbers beside the paper's.
//!
//! The paper prints no plate dimensions, spring or generator constants. The plate is the inferred
//! set of `docs/physics.md` (L = 0.4185 m, B = 0.10 m, m = 0.0498 kg, φ₀ = 29.7°): it reproduces
//! both printed starting periods. For Figs. 8–9 we chose c = 0.5 N·m/rad and b = 0.05 N·m·s/rad
//! (without a spring the plate leans near 65° at 10 m/s; with this one it swings between 0° and
//! 70°). Every such value is labelled *inferred* or *chosen* in the output.

use std::fmt::Write;

use crate::model::{Flow, FluidTorque, Initial, Params};
use crate::sim::{SimError, SimOptions, Trajectory, simulate};
use crate::trig;

/// Spring used for Figs. 8–9, N·m/rad (chosen; not printed in the paper).
pub const FIG8_SPRING_NM_PER_RAD: f64 = 0.5;
/// Generator used for Figs. 8–9, N·m·s/rad (chosen; not printed in the paper).
pub const FIG8_DAMPER_NMS_PER_RAD: f64 = 0.05;

/// The paper's printed numbers.
pub mod printed {
    /// Starting period from the numerical calculation with C = 0.5, s.
    pub const T_S_C050: f64 = 1.0774;
    /// Starting period with C = 0.25, s.
    pub const T_S_C025: f64 = 1.0764;
    /// Starting period of the experiment, s.
    pub const T_SE: f64 = 1.02;
}

/// The Figs. 8–9 model: V0 = 10(1 + sin 1.12t) with the chosen spring and generator.
pub fn fig8_params(form: FluidTorque) -> Params {
    Params {
        flow: Flow::paper_fig8(),
        spring_nm_per_rad: FIG8_SPRING_NM_PER_RAD,
        damper_nms_per_rad: FIG8_DAMPER_NMS_PER_RAD,
        fluid_torque: form,
        ..Params::default()
    }
}

/// The still-air model with interaction coefficient `c`.
pub fn still_air(c: f64) -> Params {
    Params { interaction_c: c, ..Params::default() }
}

fn run(p: &Params, t_end: f64, dt: f64, rtol: f64) -> Result<Trajectory, SimError> {
    simulate(p, &Initial::default(), &SimOptions { t_end_s: t_end, dt_out_s: dt, rtol, ..SimOptions::default() })
}

/// Numbers that the figures show, computed once.
pub struct PaperRuns {
    /// Still air, C = 0.5 and C = 0.25, 10 s.
    pub decay: [Trajectory; 2],
    /// Figs. 8–9, exact fluid integral, 30 s.
    pub fig8_exact: Trajectory,
    /// Figs. 8–9, the paper's tip-sign form, 30 s.
    pub fig8_tip: Trajectory,
}

/// Run every model the figures need.
pub fn runs() -> Result<PaperRuns, SimError> {
    Ok(PaperRuns {
        decay: [run(&still_air(0.5), 10.0, 0.002, 1e-11)?, run(&still_air(0.25), 10.0, 0.002, 1e-11)?],
        fig8_exact: run(&fig8_params(FluidTorque::Exact), 30.0, 0.005, 1e-10)?,
        fig8_tip: run(&fig8_params(FluidTorque::PaperTipSign), 30.0, 0.005, 1e-10)?,
    })
}

/// Linear interpolation of (t, y) at `t0` (held at the ends).
#[cfg(not(target_arch = "wasm32"))]
fn interpolate(t: &[f64], y: &[f64], t0: f64) -> f64 {
    let i = t.partition_point(|&x| x < t0);
    if i == 0 {
        return y[0];
    }
    if i >= t.len() {
        return y[t.len() - 1];
    }
    let f = (t0 - t[i - 1]) / (t[i] - t[i - 1]);
    y[i - 1] + f * (y[i] - y[i - 1])
}

#[cfg(not(target_arch = "wasm32"))]
fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Regenerate the figures into `out_dir` (PNG and SVG) and return the side-by-side table as
/// Markdown.
#[cfg(not(target_arch = "wasm32"))]
pub fn reproduce(out_dir: &std::path::Path) -> Result<String, String> {
    use crate::plot::{LineChart, Series, SeriesStyle, draw_line_chart, draw_stack, save_png, save_svg};

    std::fs::create_dir_all(out_dir).map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let r = runs().map_err(|e| e.to_string())?;
    let save = |name: &str, w: u32, h: u32, charts: &[LineChart]| -> Result<(), String> {
        let png = out_dir.join(format!("{name}.png"));
        let svg = out_dir.join(format!("{name}.svg"));
        if charts.len() == 1 {
            save_png(&png, w, h, |a| draw_line_chart(a, &charts[0])).map_err(|e| e.to_string())?;
            save_svg(&svg, w, h, |a| draw_line_chart(a, &charts[0])).map_err(|e| e.to_string())?;
        } else {
            save_png(&png, w, h, |a| draw_stack(a, charts)).map_err(|e| e.to_string())?;
            save_svg(&svg, w, h, |a| draw_stack(a, charts)).map_err(|e| e.to_string())?;
        }
        Ok(())
    };

    // Fig. 2: decay for C = 0.5 and C = 0.25.
    let [d05, d025] = &r.decay;
    let (phi05, phi025) = (deg(&d05.phi_rad), deg(&d025.phi_rad));
    let fig2 = LineChart {
        title: "Fig. 2: free decay in still air, C = 0.5 vs C = 0.25 (inferred plate)".into(),
        x_label: "t [s]".into(),
        y_label: "φ [deg]".into(),
        series: vec![
            Series { label: "C = 0.5".into(), x: &d05.t_s, y: &phi05, style: SeriesStyle::line(0) },
            Series { label: "C = 0.25".into(), x: &d025.t_s, y: &phi025, style: SeriesStyle::line(1) },
        ],
        ..LineChart::default()
    };
    save("fig2_decay", 1000, 500, &[fig2])?;

    // Figs. 5–6: the starting period. The paper's measured curve is not available; beside the
    // model we draw the model with its clock stretched to the measured starting period (1.02 s),
    // which is what the measurement looks like if only its period differs.
    for (name, tr, phi, c, t_s) in [("fig5_start_c050", d05, &phi05, 0.5, printed::T_S_C050), ("fig6_start_c025", d025, &phi025, 0.25, printed::T_S_C025)] {
        let n = tr.t_s.iter().take_while(|&&t| t <= 5.5).count();
        let ours = tr.first_period_s().unwrap_or(f64::NAN);
        let stretch = ours / printed::T_SE;
        let reference: Vec<f64> = tr.t_s[..n].iter().map(|&t| interpolate(&tr.t_s, phi, t * stretch)).collect();
        let chart = LineChart {
            title: format!("Fig. {}: starting period, C = {c}: model {ours:.4} s (paper {t_s} s) vs measured 1.02 s", if c == 0.5 { 5 } else { 6 }),
            x_label: "t [s]".into(),
            y_label: "φ [deg]".into(),
            series: vec![
                Series { label: format!("model, C = {c}"), x: &tr.t_s[..n], y: &phi[..n], style: SeriesStyle::line(0) },
                Series {
                    label: "model stretched to the measured period 1.02 s".into(),
                    x: &tr.t_s[..n],
                    y: &reference,
                    style: SeriesStyle::Line { color: (120, 120, 120), width: 2, dashed: true },
                },
            ],
            cursor_x: Some(ours),
            ..LineChart::default()
        };
        save(name, 1000, 500, &[chart])?;
    }

    // Figs. 8–9: harmonic flow with spring and generator.
    let f8 = &r.fig8_exact;
    let phi8 = deg(&f8.phi_rad);
    let stack = [
        LineChart {
            title: "Fig. 8: V0 = 10(1 + sin 1.12t) m/s, spring c = 0.5 N·m/rad, generator b = 0.05 N·m·s/rad (chosen)".into(),
            x_label: "t [s]".into(),
            y_label: "φ [deg]".into(),
            series: vec![Series { label: "φ".into(), x: &f8.t_s, y: &phi8, style: SeriesStyle::line(0) }],
            ..LineChart::default()
        },
        LineChart {
            title: String::new(),
            x_label: "t [s]".into(),
            y_label: "φ̇ [rad/s]".into(),
            series: vec![Series { label: "φ̇".into(), x: &f8.t_s, y: &f8.omega_rad_s, style: SeriesStyle::line(1) }],
            ..LineChart::default()
        },
        LineChart {
            title: String::new(),
            x_label: "t [s]".into(),
            y_label: "V0 [m/s]".into(),
            series: vec![Series { label: "V0".into(), x: &f8.t_s, y: &f8.v0_m_s, style: SeriesStyle::line(2) }],
            ..LineChart::default()
        },
    ];
    save("fig8_flow", 1000, 900, &stack)?;
    let power_mw: Vec<f64> = f8.power_w.iter().map(|p| p * 1e3).collect();
    let fig9 = [
        LineChart {
            title: "Fig. 9: generator power P = b·φ̇² and harvested energy".into(),
            x_label: "t [s]".into(),
            y_label: "P [mW]".into(),
            series: vec![Series { label: "P".into(), x: &f8.t_s, y: &power_mw, style: SeriesStyle::line(3) }],
            ..LineChart::default()
        },
        LineChart {
            title: String::new(),
            x_label: "t [s]".into(),
            y_label: "E [J]".into(),
            series: vec![Series { label: "harvested energy".into(), x: &f8.t_s, y: &f8.energy_j, style: SeriesStyle::line(4) }],
            ..LineChart::default()
        },
    ];
    save("fig9_power", 1000, 650, &fig9)?;

    Ok(numbers_markdown(&r))
}

/// The side-by-side table.
pub fn numbers_markdown(r: &PaperRuns) -> String {
    let p = Params::default();
    let [d05, d025] = &r.decay;
    let t05 = d05.first_period_s().unwrap_or(f64::NAN);
    let t025 = d025.first_period_s().unwrap_or(f64::NAN);
    let t0 = p.small_angle_period_s();
    let amp_after = |tr: &Trajectory, n: usize| tr.extrema.get(2 * n).map(|e| e.phi_rad.to_degrees()).unwrap_or(f64::NAN);
    let f8 = &r.fig8_exact;
    let diff = max_abs_diff(&f8.phi_rad, &r.fig8_tip.phi_rad).to_degrees();
    let min_tip = (0..f8.len()).map(|i| f8.v0_m_s[i] * trig::cos(f8.phi_rad[i]) - p.length_m * f8.omega_rad_s[i]).fold(f64::INFINITY, f64::min);
    let (phi_min, phi_max) = f8.phi_rad.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x.to_degrees()), b.max(x.to_degrees())));
    let mut s = String::new();
    let _ = writeln!(s, "<!-- generated by `pendulum paper --numbers docs/paper-numbers.md`; do not edit by hand -->");
    let _ = writeln!(s, "# Our numbers beside the paper's\n");
    let _ = writeln!(
        s,
        "Plate (**inferred**, the paper prints none): L = {} m, B = {} m, m = {} kg, ρ = {} kg/m³, φ₀ = 29.7°, released from rest; g = {} m/s². Integrated with DOPRI5 at rtol 1e-11.\n",
        p.length_m, p.width_m, p.mass_kg, p.density_kg_m3, p.gravity_m_s2
    );
    let _ = writeln!(s, "| quantity | paper | ours | note |");
    let _ = writeln!(s, "|---|---|---|---|");
    let _ = writeln!(s, "| starting period T_s, C = 0.5 | {} s | {:.4} s | first full period from release |", printed::T_S_C050, t05);
    let _ = writeln!(s, "| starting period T_s, C = 0.25 | {} s | {:.4} s | |", printed::T_S_C025, t025);
    let _ = writeln!(
        s,
        "| measured starting period T_se | {} s | — | {:.1} % shorter than our C = 0.5 model |",
        printed::T_SE,
        (1.0 - printed::T_SE / t05) * 100.0
    );
    let _ = writeln!(
        s,
        "| small-angle period 2π√(2L/3g) | — | {t0:.4} s | T_se is {:.1} % shorter than even this limit: no dissipative effect can explain it |",
        (1.0 - printed::T_SE / t0) * 100.0
    );
    let _ = writeln!(s, "| amplitude after 5 full swings, C = 0.5 | (Fig. 2, not printed) | {:.2}° | |", amp_after(d05, 5));
    let _ = writeln!(s, "| amplitude after 5 full swings, C = 0.25 | (Fig. 2, not printed) | {:.2}° | smaller C, slower decay |", amp_after(d025, 5));
    let _ = writeln!(
        s,
        "| Figs. 8–9: spring c, generator b | not printed | {} N·m/rad, {} N·m·s/rad | **chosen** |",
        FIG8_SPRING_NM_PER_RAD, FIG8_DAMPER_NMS_PER_RAD
    );
    let _ = writeln!(s, "| Figs. 8–9: range of φ over 30 s | (Fig. 8) | {phi_min:.1}° to {phi_max:.1}° | |");
    let _ = writeln!(
        s,
        "| Figs. 8–9: mean power over 10–30 s | (Fig. 9) | {:.2} mW | harvested {:.3} J in 30 s |",
        f8.mean_power_w(10.0, 30.0).unwrap_or(f64::NAN) * 1e3,
        f8.energy_j.last().copied().unwrap_or(f64::NAN)
    );
    let why = if min_tip >= 0.0 {
        format!("V_n at the tip stays ≥ {min_tip:.3} m/s: V_n never changes sign along the plate, so the forms coincide")
    } else {
        format!("V_n at the tip dips only to {min_tip:.3} m/s, briefly, near the flow minimum: the forms differ only there")
    };
    let _ = writeln!(s, "| Figs. 8–9: exact integral vs the paper's tip-sign form | — | largest difference in φ: {diff:.2e}° | {why} |");
    let _ = writeln!(
        s,
        "\nThe period barely depends on C (the paper's own conclusion): {:.4} s vs {:.4} s. The amplitudes do, which is how the paper fits C.",
        t05, t025
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fig8_model_uses_the_chosen_constants() {
        let p = fig8_params(FluidTorque::Exact);
        assert_eq!((p.spring_nm_per_rad, p.damper_nms_per_rad), (0.5, 0.05));
        assert_eq!(p.flow, Flow::paper_fig8());
    }
}
