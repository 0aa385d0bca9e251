//! Harvester design: the spring c and generator b that maximise the mean harvested power.
//!
//! A grid over (b, c), each point a full simulation averaged after a settling time, then (on
//! request) a Nelder–Mead search in (log b, log c) from the best grid point. The simplex search is
//! written here (40 lines) rather than taken from `argmin`, whose wasm32 build pulls wasm-bindgen
//! into the core; the objective is a noisy-free but non-smooth simulation, where a derivative-free
//! method is the right tool anyway.

use crate::model::{Initial, Model, Params};
use crate::sim::{SimError, SimOptions, simulate_model};

/// The result of a sweep.
#[derive(Clone, Debug)]
pub struct SweepResult {
    /// Generator coefficients tried, N·m·s/rad (columns).
    pub b: Vec<f64>,
    /// Spring constants tried, N·m/rad (rows).
    pub c: Vec<f64>,
    /// Mean power, W, row-major (c rows × b columns); NaN where a run failed.
    pub power_w: Vec<f64>,
    /// Best (b, c, mean power W), refined when asked.
    pub best: (f64, f64, f64),
    /// Simulations run.
    pub runs: usize,
    /// Simulations that failed (integration error).
    pub failed: usize,
}

impl SweepResult {
    /// The grid as CSV: `b_nms_per_rad,c_nm_per_rad,mean_power_w`.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("b_nms_per_rad,c_nm_per_rad,mean_power_w\n");
        for (i, c) in self.c.iter().enumerate() {
            for (j, b) in self.b.iter().enumerate() {
                s.push_str(&format!("{b},{c},{}\n", self.power_w[i * self.b.len() + j]));
            }
        }
        s
    }
}

/// Mean generator power over [settle, t_end] for one (b, c), W.
pub fn mean_power(params: &Params, init: &Initial, opts: &SimOptions, b: f64, c: f64, settle_s: f64) -> Result<f64, SimError> {
    let mut p = params.clone();
    p.damper_nms_per_rad = b;
    p.spring_nm_per_rad = c;
    let model = Model::new(p)?;
    let tr = simulate_model(&model, init, opts)?;
    Ok(tr.mean_power_w(settle_s, opts.t_end_s).unwrap_or(0.0))
}

/// Sweep the grid `b` × `c`; with `refine`, polish the best point by Nelder–Mead.
pub fn sweep(params: &Params, init: &Initial, opts: &SimOptions, b: &[f64], c: &[f64], settle_s: f64, refine: bool) -> Result<SweepResult, SimError> {
    // Check the model once so that a bad parameter is reported as such, not as 144 failures.
    Model::new(params.clone())?;
    let mut power = Vec::with_capacity(b.len() * c.len());
    let (mut runs, mut failed) = (0, 0);
    let mut best = (f64::NAN, f64::NAN, f64::NEG_INFINITY);
    for &ci in c {
        for &bj in b {
            runs += 1;
            let p = match mean_power(params, init, opts, bj, ci, settle_s) {
                Ok(p) => p,
                Err(SimError::Integrate(_)) => {
                    failed += 1;
                    f64::NAN
                }
                Err(e) => return Err(e),
            };
            if p > best.2 {
                best = (bj, ci, p);
            }
            power.push(p);
        }
    }
    if refine && best.2.is_finite() && best.0 > 0.0 && best.1 > 0.0 {
        let f = |x: [f64; 2]| -> f64 {
            match mean_power(params, init, opts, x[0].exp(), x[1].exp(), settle_s) {
                Ok(p) => -p,
                Err(_) => f64::INFINITY, // a failed run is a bad point, not a failed search
            }
        };
        let (x, fx, n) = nelder_mead(f, [best.0.ln(), best.1.ln()], 0.15, 60);
        runs += n;
        if -fx > best.2 {
            best = (x[0].exp(), x[1].exp(), -fx);
        }
    }
    Ok(SweepResult { b: b.to_vec(), c: c.to_vec(), power_w: power, best, runs, failed })
}

/// Minimise `f` over R² from `x0` with initial simplex size `step`; returns (x, f(x), evaluations).
pub fn nelder_mead(mut f: impl FnMut([f64; 2]) -> f64, x0: [f64; 2], step: f64, max_evals: usize) -> ([f64; 2], f64, usize) {
    let mut pts = [x0, [x0[0] + step, x0[1]], [x0[0], x0[1] + step]];
    let mut vals = [f(pts[0]), f(pts[1]), f(pts[2])];
    let mut evals = 3;
    let lerp = |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    while evals < max_evals {
        // Order: best, middle, worst.
        let idx = crate::order::order_by(&vals);
        pts = [pts[idx[0]], pts[idx[1]], pts[idx[2]]];
        vals = [vals[idx[0]], vals[idx[1]], vals[idx[2]]];
        if (vals[2] - vals[0]).abs() <= 1e-9 * vals[0].abs().max(1e-12) {
            break;
        }
        let centroid = lerp(pts[0], pts[1], 0.5);
        let xr = lerp(centroid, pts[2], -1.0);
        let fr = f(xr);
        evals += 1;
        if fr < vals[0] {
            let xe = lerp(centroid, pts[2], -2.0);
            let fe = f(xe);
            evals += 1;
            if fe < fr { (pts[2], vals[2]) = (xe, fe) } else { (pts[2], vals[2]) = (xr, fr) }
        } else if fr < vals[1] {
            (pts[2], vals[2]) = (xr, fr);
        } else {
            let xc = lerp(centroid, pts[2], 0.5);
            let fc = f(xc);
            evals += 1;
            if fc < vals[2] {
                (pts[2], vals[2]) = (xc, fc);
            } else {
                for k in 1..3 {
                    pts[k] = lerp(pts[0], pts[k], 0.5);
                    vals[k] = f(pts[k]);
                    evals += 1;
                }
            }
        }
    }
    let k = (0..3).min_by(|&i, &j| vals[i].total_cmp(&vals[j])).unwrap_or(0);
    (pts[k], vals[k], evals)
}

/// Draw the sweep as a heat map (PNG or SVG by the file's extension), marking the best point.
#[cfg(not(target_arch = "wasm32"))]
pub fn save_heat_map(res: &SweepResult, path: &std::path::Path) -> Result<(), String> {
    use crate::plot::{HeatMap, draw_heat_map, save_png, save_svg};
    let map = HeatMap {
        title: "Mean harvested power".into(),
        x_label: "generator b [N·m·s/rad]".into(),
        y_label: "spring c [N·m/rad]".into(),
        z_label: "mean power [W]".into(),
        x: &res.b,
        y: &res.c,
        z: &res.power_w,
        mark: Some((res.best.0, res.best.1)),
    };
    let is_svg = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    let r = if is_svg { save_svg(path, 900, 700, |a| draw_heat_map(a, &map)) } else { save_png(path, 900, 700, |a| draw_heat_map(a, &map)) };
    r.map_err(|e| format!("cannot draw the heat map {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mean power must vanish for b → 0 (no generator) and for b → ∞ (the plate is held still):
    /// the sweep's best b lies inside the range, and refining never makes it worse.
    #[test]
    fn the_optimum_generator_is_interior_and_refinement_only_improves() {
        let p = Params { flow: crate::model::Flow::paper_fig8(), ..Params::default() };
        let opts = SimOptions { t_end_s: 20.0, dt_out_s: 0.01, rtol: 1e-7, ..SimOptions::default() };
        let b = [1e-4, 0.01, 0.1, 1.0, 5.0, 200.0];
        let grid = sweep(&p, &Initial::default(), &opts, &b, &[3.0], 5.0, false).unwrap();
        let (first, last) = (grid.power_w[0], grid.power_w[b.len() - 1]);
        let best = grid.best.2;
        assert!(best > 20.0 * first && best > 5.0 * last, "{:?}", grid.power_w);
        assert!(grid.best.0 > b[0] && grid.best.0 < b[b.len() - 1]);
        let refined = sweep(&p, &Initial::default(), &opts, &b, &[3.0], 5.0, true).unwrap();
        assert!(refined.best.2 >= best);
    }

    #[test]
    fn nelder_mead_finds_the_minimum_of_a_quadratic() {
        let (x, fx, n) = nelder_mead(|x| (x[0] - 1.0).powi(2) + 3.0 * (x[1] + 2.0).powi(2), [0.0, 0.0], 0.5, 400);
        assert!((x[0] - 1.0).abs() < 1e-3 && (x[1] + 2.0).abs() < 1e-3 && fx < 1e-6, "{x:?} {fx} after {n}");
    }
}
