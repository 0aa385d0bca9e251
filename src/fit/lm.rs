//! Levenberg–Marquardt least squares with box bounds and a forward-difference Jacobian (but for
//! the columns the caller knows, [`Columns`]: a sensor's offset, drift or bias moves the
//! residuals by a known slope at every x, and a fit spends no simulation on it).
//!
//! Written here rather than taken from the `levenberg-marquardt` crate: that crate brings nalgebra
//! (compile time and wasm size against the page's 300 KB budget) for problems that here never
//! have more than ten unknowns, and it cannot treat a failed simulation as a rejected step. The
//! Jacobian is clean because one fit integrates every residual evaluation at one tolerance (set by
//! the record, [`crate::fit::fit_rtol`], and the same for every difference, so the solver's error
//! moves smoothly with the parameters), which is what the diagnosis needs for honest
//! uncertainties.

/// Settings of a fit.
#[derive(Clone, Copy, Debug)]
pub struct LmOptions {
    /// Iteration limit.
    pub max_iter: usize,
    /// Stop when the relative decrease of the cost is below this.
    pub ftol: f64,
    /// Stop when the scaled step is below this.
    pub xtol: f64,
    /// Forward-difference step in scaled units.
    pub fd_step: f64,
    /// Difference the Jacobian again at the solution for (JᵀJ)⁻¹ when the last accepted step
    /// moved x (p simulations). Off where only the cost and residuals are used: the returned
    /// Jacobian and (JᵀJ)⁻¹ are then those of the last Jacobian differenced, one step short of
    /// the solution.
    pub covariance: bool,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions { max_iter: 40, ftol: 1e-9, xtol: 1e-8, fd_step: 1e-6, covariance: true }
    }
}

/// The result of a fit.
#[derive(Clone, Debug)]
pub struct LmResult {
    /// The solution (scaled units).
    pub x: Vec<f64>,
    /// Residuals at the solution.
    pub r: Vec<f64>,
    /// ½·Σr².
    pub cost: f64,
    /// (JᵀJ)⁻¹ at the solution (scaled units), row-major; `None` when singular.
    pub jtj_inv: Option<Vec<f64>>,
    /// The Jacobian at the solution (scaled units), n × p row-major.
    pub jacobian: Vec<f64>,
    /// Iterations taken.
    pub iterations: usize,
    /// Residual evaluations.
    pub evals: usize,
    /// True when a tolerance (not the iteration limit) ended the search.
    pub converged: bool,
}

fn cost(r: &[f64]) -> f64 {
    0.5 * r.iter().map(|x| x * x).sum::<f64>()
}

/// JᵀJ (p × p, row-major) and Jᵀr of a Jacobian `jac` (n × p, row-major) and a vector `r`
/// (length n).
///
/// Written with slices zipped rather than indices: the page's wasm is built for size, where the
/// indexed loops kept a bounds check and a range iterator's call per term (4 % of the string
/// record's diagnosis in the page, `node --cpu-prof tests/e2e/perf-node.mjs`). The sums run in
/// the same order either way.
pub fn normal_equations(jac: &[f64], p: usize, r: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut jtj = vec![0.0; p * p];
    let mut g = vec![0.0; p];
    if p == 0 {
        return (jtj, g);
    }
    for (row, ri) in jac.chunks_exact(p).zip(r) {
        for (a, ((ga, &ra), jtj_a)) in g.iter_mut().zip(row).zip(jtj.chunks_exact_mut(p)).enumerate() {
            *ga += ra * ri;
            // The lower triangle, b ≤ a; the upper is mirrored below.
            for (j, &rb) in jtj_a[..=a].iter_mut().zip(row) {
                *j += ra * rb;
            }
        }
    }
    for a in 0..p {
        for b in 0..a {
            jtj[b * p + a] = jtj[a * p + b];
        }
    }
    (jtj, g)
}

/// Cholesky solve of the symmetric positive-definite p×p system `a·x = b`; `None` if not SPD.
pub fn cholesky_solve(a: &[f64], b: &[f64], p: usize) -> Option<Vec<f64>> {
    let mut l = vec![0.0; p * p];
    for i in 0..p {
        for j in 0..=i {
            let mut s = a[i * p + j];
            for k in 0..j {
                s -= l[i * p + k] * l[j * p + k];
            }
            if i == j {
                if !(s > 0.0) || !s.is_finite() {
                    return None;
                }
                l[i * p + i] = s.sqrt();
            } else {
                l[i * p + j] = s / l[j * p + j];
            }
        }
    }
    let mut y = b.to_vec();
    for i in 0..p {
        for k in 0..i {
            y[i] -= l[i * p + k] * y[k];
        }
        y[i] /= l[i * p + i];
    }
    for i in (0..p).rev() {
        for k in i + 1..p {
            y[i] -= l[k * p + i] * y[k];
        }
        y[i] /= l[i * p + i];
    }
    Some(y)
}

/// Inverse of an SPD matrix through Cholesky, or `None`.
pub fn spd_inverse(a: &[f64], p: usize) -> Option<Vec<f64>> {
    let mut inv = vec![0.0; p * p];
    for j in 0..p {
        let mut e = vec![0.0; p];
        e[j] = 1.0;
        let col = cholesky_solve(a, &e, p)?;
        for i in 0..p {
            inv[i * p + j] = col[i];
        }
    }
    Some(inv)
}

/// The residual function of a fit: `None` where the model cannot be evaluated.
pub type Residuals<'a> = dyn Fn(&[f64]) -> Option<Vec<f64>> + Sync + 'a;

/// Forward-difference evaluations for the unknowns `ks` (backward at an upper bound): the step
/// and the residuals, per unknown, spread over threads ([`crate::par::par_map`]: each is a whole
/// simulation).
fn difference_columns(f: &Residuals<'_>, x: &[f64], hi: &[f64], ks: &[usize], fd_step: f64) -> Vec<Option<(f64, Vec<f64>)>> {
    let one = |k: usize| {
        let mut xk = x.to_vec();
        let h = if x[k] + fd_step <= hi[k] { fd_step } else { -fd_step };
        xk[k] += h;
        f(&xk).map(|r| (h, r))
    };
    // On wasm32 `par_map` would run them in turn too, but as one more instantiation of it in
    // the page's wasm (0.4 KB gzipped against its budget).
    #[cfg(not(target_arch = "wasm32"))]
    return crate::par::par_map(ks, |&k| one(k));
    #[cfg(target_arch = "wasm32")]
    ks.iter().map(|&k| one(k)).collect()
}

/// The Levenberg–Marquardt trial point from `x`: (JᵀJ + λ·diag JᵀJ)·δ = −Jᵀr, `x + δ` put back
/// inside the bounds by `clamp`, and how far it moved; `None` where the damped matrix is not
/// positive definite (raise λ). The step of [`iterate`].
fn damped_step(jtj: &[f64], g: &[f64], lambda: f64, x: &[f64], clamp: &dyn Fn(&mut [f64])) -> Option<(Vec<f64>, f64)> {
    let p = x.len();
    let mut a = jtj.to_vec();
    for d in 0..p {
        a[d * p + d] += lambda * jtj[d * p + d].max(1e-12);
    }
    let neg_g: Vec<f64> = g.iter().map(|v| -v).collect();
    let step = cholesky_solve(&a, &neg_g, p)?;
    let mut xn: Vec<f64> = x.iter().zip(&step).map(|(a, b)| a + b).collect();
    clamp(&mut xn);
    let moved = xn.iter().zip(x).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    Some((xn, moved))
}

/// How a Levenberg–Marquardt search ([`iterate`]) ended.
#[derive(Clone, Copy, Debug)]
pub struct Search {
    /// Iterations (normal equations formed).
    pub iterations: usize,
    /// A tolerance ended it: a relative decrease of the cost below `ftol`, or a step below
    /// `xtol`·(1 + |x|), or a step below `xtol` that does not lower the cost.
    pub converged: bool,
    /// Twelve trials in a row, λ raised each time, did not lower the cost.
    pub stalled: bool,
    /// The last iteration moved x (so its normal equations are one step old).
    pub moved_last: bool,
}

/// The Levenberg–Marquardt iteration, shared by [`minimize_seeded`] and the multiple-shooting fit
/// ([`crate::fit::shooting`]), which differ in how they form the normal equations and evaluate
/// a trial point. From `x` (cost `c`, `s` what the cost was computed from: residuals, segments),
/// at most `opts.max_iter` times: `normal` forms JᵀJ and Jᵀr at x, then λ is raised from its
/// last value (×10 where the damped matrix is not positive definite, ×4 after a step that does
/// not lower the cost) for at most twelve trials; `trial` gives the cost and state at a trial
/// point (`None` where it cannot be evaluated, taken as uphill). A step that lowers the cost is
/// taken and λ divided by 3. `x`, `c` and `s` end at the best point found.
pub fn iterate<S, E>(
    x: &mut Vec<f64>,
    c: &mut f64,
    s: &mut S,
    opts: &LmOptions,
    clamp: &dyn Fn(&mut [f64]),
    mut normal: impl FnMut(&[f64], &S) -> Result<(Vec<f64>, Vec<f64>), E>,
    mut trial: impl FnMut(&[f64]) -> Option<(f64, S)>,
) -> Result<Search, E> {
    let mut lambda = 1e-3;
    let mut out = Search { iterations: 0, converged: false, stalled: false, moved_last: false };
    while out.iterations < opts.max_iter {
        out.iterations += 1;
        let (jtj, g) = normal(x, s)?;
        out.moved_last = false;
        let mut small = false;
        for _ in 0..12 {
            let Some((xn, step_norm)) = damped_step(&jtj, &g, lambda, x, clamp) else {
                lambda *= 10.0;
                continue;
            };
            if let Some((cn, sn)) = trial(&xn)
                && cn < *c
            {
                let rel = (*c - cn) / c.max(1e-300);
                small = rel < opts.ftol || step_norm < opts.xtol * (1.0 + xn.iter().map(|v| v * v).sum::<f64>().sqrt());
                (*x, *s, *c) = (xn, sn, cn);
                lambda = (lambda / 3.0).max(1e-12);
                out.moved_last = true;
                break;
            }
            if step_norm < opts.xtol {
                // The step is negligible and still does not help: at a minimum.
                small = true;
                break;
            }
            lambda *= 4.0;
        }
        if small {
            out.converged = true;
            break;
        }
        if !out.moved_last {
            out.stalled = true;
            break;
        }
    }
    Ok(out)
}

/// Minimise ½‖f(x)‖² within [lo, hi] from `x0`. `f` returns `None` where the model cannot be
/// evaluated (a failed simulation): such a trial step is rejected like an uphill one.
pub fn minimize(f: &Residuals<'_>, x0: &[f64], lo: &[f64], hi: &[f64], opts: &LmOptions) -> Result<LmResult, String> {
    minimize_seeded(f, x0, lo, hi, opts, &Columns::default())
}

/// Jacobian columns a caller knows without differencing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Columns<'a> {
    /// Columns of the first Jacobian (scaled units, one `Some(column)` of n values per known
    /// unknown, `None` for the others): a fit that extends a converged one by a new unknown
    /// knows the old columns at its start point and need only difference the new one.
    pub first: Option<&'a [Option<Vec<f64>>]>,
    /// Unknowns whose column in `first` holds at every x: the residuals are affine in them (a
    /// sensor's offset, say), so no evaluation is spent on them, in any later Jacobian or for
    /// the covariance.
    pub affine: &'a [bool],
}

/// [`minimize`] with some Jacobian columns given ([`Columns`]).
pub fn minimize_seeded(f: &Residuals<'_>, x0: &[f64], lo: &[f64], hi: &[f64], opts: &LmOptions, given: &Columns<'_>) -> Result<LmResult, String> {
    let p = x0.len();
    let clamp = |x: &mut [f64]| {
        for i in 0..x.len() {
            x[i] = x[i].clamp(lo[i], hi[i]);
        }
    };
    let mut x = x0.to_vec();
    clamp(&mut x);
    let mut evals = 1;
    let mut r = f(&x).ok_or("the model cannot be evaluated at the start values")?;
    let n = r.len();
    if n < p {
        return Err(format!("{n} data points cannot determine {p} unknowns"));
    }
    let mut c = cost(&r);
    let mut jac = vec![0.0; n * p];
    // Columns of the first Jacobian that the caller already knows (scaled units); `constant`
    // those of them that hold everywhere (never differenced).
    let mut known: Vec<bool> = vec![false; p];
    if let Some(cols) = given.first {
        for (k, col) in cols.iter().enumerate().take(p) {
            if let Some(col) = col.as_ref().filter(|c| c.len() == n) {
                for i in 0..n {
                    jac[i * p + k] = col[i];
                }
                known[k] = true;
            }
        }
    }
    let constant: Vec<bool> = (0..p).map(|k| known[k] && given.affine.get(k) == Some(&true)).collect();
    // Whether the last Jacobian used seeded columns (which hold only where they were given).
    let mut seeded = false;
    let normal = |x: &[f64], r: &Vec<f64>| -> Result<(Vec<f64>, Vec<f64>), String> {
        // Jacobian of the residuals by forward differences (backward at an upper bound).
        let ks: Vec<usize> = (0..p).filter(|&k| !known[k] && !constant[k]).collect();
        evals += ks.len();
        for (k, col) in ks.iter().zip(difference_columns(f, x, hi, &ks, opts.fd_step)) {
            let (h, rk) = col.ok_or_else(|| format!("the model cannot be evaluated near the current values (unknown {k})"))?;
            for i in 0..n {
                jac[i * p + k] = (rk[i] - r[i]) / h;
            }
        }
        // Seeded columns hold only for the first Jacobian (the constant ones at every x).
        seeded = known.iter().zip(&constant).any(|(&k, &c)| k && !c);
        known.iter_mut().zip(&constant).for_each(|(k, &c)| *k &= c);
        Ok(normal_equations(&jac, p, r))
    };
    let trials = std::cell::Cell::new(0);
    let trial = |x: &[f64]| {
        trials.set(trials.get() + 1);
        f(x).map(|r| (cost(&r), r))
    };
    let search = iterate(&mut x, &mut c, &mut r, opts, &clamp, normal, trial)?;
    evals += trials.get();
    let (iterations, converged) = (search.iterations, search.converged || search.stalled);
    let fresh_jac = !search.moved_last && !seeded;
    // Covariance at the solution: recompute the Jacobian if the last accepted step moved x.
    if !fresh_jac && opts.covariance {
        let ks: Vec<usize> = (0..p).filter(|&k| !constant[k]).collect();
        evals += ks.len();
        for (k, col) in ks.iter().zip(difference_columns(f, &x, hi, &ks, opts.fd_step)) {
            if let Some((h, rk)) = col {
                for i in 0..n {
                    jac[i * p + k] = (rk[i] - r[i]) / h;
                }
            }
        }
    }
    let (jtj, _) = normal_equations(&jac, p, &r);
    Ok(LmResult { x, r, cost: c, jtj_inv: spd_inverse(&jtj, p), jacobian: jac, iterations, evals, converged })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_an_exponential_with_known_answer_and_uncertainty_scale() {
        // y = 2·e^(−0.7 t) exactly: the fit must return the truth.
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 * (-0.7 * t).exp()).collect();
        let f = |x: &[f64]| Some(t.iter().zip(&y).map(|(t, y)| y - x[0] * (-x[1] * t).exp()).collect());
        let r = minimize(&f, &[1.0, 0.2], &[0.0, 0.0], &[10.0, 10.0], &LmOptions::default()).unwrap();
        assert!((r.x[0] - 2.0).abs() < 1e-6 && (r.x[1] - 0.7).abs() < 1e-6, "{:?}", r.x);
        assert!(r.converged && r.jtj_inv.is_some());
    }

    /// A column given as holding at every x is never differenced, and the fit is the same.
    #[test]
    fn a_column_known_everywhere_costs_no_evaluations_and_changes_nothing() {
        // y = 0.3 + 0.05·t + 2·e^(−0.7 t): affine in the offset and the slope (columns −1, −t).
        let t: Vec<f64> = (0..60).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 0.3 + 0.05 * t + 2.0 * (-0.7 * t).exp()).collect();
        let calls = std::sync::atomic::AtomicUsize::new(0);
        let f = |x: &[f64]| {
            calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            Some(t.iter().zip(&y).map(|(t, y)| y - x[0] * (-x[1] * t).exp() - x[2] - x[3] * t).collect())
        };
        let (x0, lo, hi) = ([1.0, 0.2, 0.0, 0.0], [0.0, 0.0, -5.0, -5.0], [10.0, 10.0, 5.0, 5.0]);
        let plain = minimize(&f, &x0, &lo, &hi, &LmOptions::default()).unwrap();
        let plain_calls = calls.swap(0, std::sync::atomic::Ordering::Relaxed);
        let always = [None, None, Some(vec![-1.0; t.len()]), Some(t.iter().map(|t| -t).collect())];
        let given = Columns { first: Some(&always), affine: &[false, false, true, true] };
        let known = minimize_seeded(&f, &x0, &lo, &hi, &LmOptions::default(), &given).unwrap();
        let known_calls = calls.load(std::sync::atomic::Ordering::Relaxed);
        for (x, truth) in known.x.iter().zip([2.0, 0.7, 0.3, 0.05]) {
            assert!((x - truth).abs() < 1e-6, "{:?}", known.x);
        }
        assert_eq!((known.evals, plain.evals), (known_calls, plain_calls), "evals counts every call");
        // Two of four columns per Jacobian spared (the covariance's included).
        let jacobians = (plain.evals - plain.iterations) as f64 / 4.0;
        assert!(known.evals as f64 <= plain.evals as f64 - 1.5 * jacobians, "{} against {}", known.evals, plain.evals);
        let (a, b) = (known.jtj_inv.unwrap(), plain.jtj_inv.unwrap());
        for (a, b) in a.iter().zip(&b) {
            assert!((a - b).abs() <= 1e-5 * b.abs().max(1e-3), "{a} against {b}");
        }
    }

    /// How [`iterate`] ends: on a tolerance at a minimum, stalled where no trial helps, and at
    /// the iteration limit otherwise.
    #[test]
    fn the_search_says_how_it_ended() {
        let opts = LmOptions { max_iter: 50, ..LmOptions::default() };
        let no_clamp = |_: &mut [f64]| {};
        // ½(x − 3)²: converges, with x at 3.
        let (mut x, mut c, mut s) = (vec![0.0], 4.5, ());
        let normal = |x: &[f64], _: &()| Ok::<_, ()>((vec![1.0], vec![x[0] - 3.0]));
        let trial = |x: &[f64]| Some((0.5 * (x[0] - 3.0).powi(2), ()));
        let out = iterate(&mut x, &mut c, &mut s, &opts, &no_clamp, normal, trial).unwrap();
        assert!(out.converged && !out.stalled && (x[0] - 3.0).abs() < 1e-6, "{out:?} {x:?}");
        // A gradient that points the wrong way: no trial lowers the cost, x stays put.
        let (mut x, mut c) = (vec![0.0], 4.5);
        let wrong = |x: &[f64], _: &()| Ok::<_, ()>((vec![1.0], vec![3.0 - x[0]]));
        let out = iterate(&mut x, &mut c, &mut s, &opts, &no_clamp, wrong, trial).unwrap();
        assert!(out.stalled && !out.converged && !out.moved_last && out.iterations == 1 && x[0] == 0.0, "{out:?}");
        // One iteration allowed, far from the minimum of a steep valley: neither.
        let (mut x, mut c) = (vec![0.0], 0.5 * 9e6);
        let steep = |x: &[f64]| Some((0.5 * 1e6 * (x[0] - 3.0).powi(2), ()));
        let half = |x: &[f64], _: &()| Ok::<_, ()>((vec![1e6], vec![0.5e6 * (x[0] - 3.0)]));
        let out = iterate(&mut x, &mut c, &mut s, &LmOptions { max_iter: 1, ..opts }, &no_clamp, half, steep).unwrap();
        assert!(!out.converged && !out.stalled && out.moved_last && out.iterations == 1, "{out:?}");
        // An error forming the normal equations ends the search with it.
        let failing = |_: &[f64], _: &()| Err::<(Vec<f64>, Vec<f64>), _>("no Jacobian");
        assert_eq!(iterate(&mut x, &mut c, &mut s, &opts, &no_clamp, failing, trial).unwrap_err(), "no Jacobian");
    }

    #[test]
    fn respects_bounds_and_failed_evaluations() {
        // Minimum at x = −1 but the bound is 0; evaluations fail for x > 5.
        let f = |x: &[f64]| if x[0] > 5.0 { None } else { Some(vec![x[0] + 1.0, 0.5 * (x[0] + 1.0)]) };
        let r = minimize(&f, &[3.0], &[0.0], &[10.0], &LmOptions::default()).unwrap();
        assert!(r.x[0].abs() < 1e-9, "{:?}", r.x);
        assert!(minimize(&f, &[7.0], &[6.0], &[10.0], &LmOptions::default()).is_err());
    }

    #[test]
    fn cholesky_solves_and_rejects_indefinite() {
        let a = [4.0, 2.0, 2.0, 3.0];
        let x = cholesky_solve(&a, &[2.0, 1.0], 2).unwrap();
        assert!((4.0 * x[0] + 2.0 * x[1] - 2.0).abs() < 1e-14 && (2.0 * x[0] + 3.0 * x[1] - 1.0).abs() < 1e-14);
        assert!(cholesky_solve(&[1.0, 2.0, 2.0, 1.0], &[1.0, 1.0], 2).is_none());
    }
}
