#!/usr/bin/env python3
"""SciPy reference implementation of the benchmark workloads (scripts/bench-report.sh runs it).

The same physics as the Rust core, written plainly with scipy.integrate.solve_ivp and
scipy.optimize.least_squares, to check our answers and to time a well-known library on the same
work on the same machine in the same run:

1. still air, seed eq. (2): phi'' = -(3g/2L) sin phi - (1+C) B rho (3L^2/4m) phi'|phi'|, the project's
   default plate (L = 0.4185 m, B = 0.10 m, m = 0.0498 kg, rho = 1.2, C = 0.5), phi0 = 29.7 deg from
   rest, 10 s, rtol 1e-8, output every 1 ms (dense output at 10 001 times), extrema located as
   events; the first period is the release to the second turning point after it;
2. flow + generator, eq. (5) with the exact split fluid integral of src/model/fluid.rs:
   V0 = 10(1 + sin 1.12t), c = 0.5 N m/rad, b = 0.05 N m s/rad, 60 s, rtol 1e-8, output every 10 ms,
   the harvested energy integrated alongside;
3. the comparison of a record (written by `cargo bench --bench fit` with PENDULUM_BENCH_OUT):
   least_squares over (phi0, omega0) at C = 0.25 and C = 0.5, then over (phi0, omega0, C) from the
   better of the two, as `pendulum::fit::compare` does; each residual evaluation one solve_ivp at
   rtol 1e-9 (the Rust fit's tolerance).

Usage: scipy_reference.py --record record.csv [--rust rust_reference.json] [--budget 3] [--out out.json]
Prints JSON (timings as medians in ms, answers, and their differences from the Rust answers).
"""

import argparse
import json
import math
import platform
import statistics
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

G = 9.81
L, B, M, RHO = 0.4185, 0.10, 0.0498, 1.2
PHI0 = math.radians(29.7)
METHOD = "DOP853"


def still_air_rhs(c):
    k_grav = 3.0 * G / (2.0 * L)
    k_drag = (1.0 + c) * B * RHO * 3.0 * L * L / (4.0 * M)

    def f(t, y):
        w = y[1]
        return (w, -k_grav * math.sin(y[0]) - k_drag * w * abs(w))

    return f


def turning_point(t, y):
    return y[1]


def still_air():
    """Workload 1: returns (first period s, phi at 10 s, rhs evaluations)."""
    t_eval = np.linspace(0.0, 10.0, 10001)
    sol = solve_ivp(still_air_rhs(0.5), (0.0, 10.0), (PHI0, 0.0), method=METHOD, rtol=1e-8, atol=1e-10, t_eval=t_eval, events=turning_point)
    ev = [t for t in sol.t_events[0] if t > 1e-9]
    return ev[1], float(sol.y[0][-1]), int(sol.nfev)


def antiderivative(a, w, x):
    x2 = x * x
    return x2 * (0.5 * a * a - (2.0 / 3.0) * a * w * x + 0.25 * w * w * x2)


def exact_integral(a, w, lo, hi):
    """Integral of (a - w xi)|a - w xi| xi over [lo, hi], split where the sign changes."""
    f_lo = antiderivative(a, w, lo)
    f_hi = antiderivative(a, w, hi)
    if w != 0.0:
        xs = a / w
        if lo < xs < hi:
            f_s = antiderivative(a, w, xs)
            s_lo = math.copysign(1.0, a - w * lo)
            return s_lo * (f_s - f_lo) - s_lo * (f_hi - f_s)
    mid = 0.5 * (lo + hi)
    return math.copysign(1.0, a - w * mid) * (f_hi - f_lo)


def flow_generator():
    """Workload 2: returns (phi at 60 s, omega at 60 s, harvested energy J, rhs evaluations)."""
    c_int, spring, gen = 0.5, 0.5, 0.05
    j = M * L * L / 3.0
    grav = M * G * 0.5 * L
    kf = (1.0 + c_int) * B * RHO

    def f(t, y):
        phi, w = y[0], y[1]
        v0 = 10.0 * (1.0 + math.sin(1.12 * t))
        fluid = kf * exact_integral(v0 * math.cos(phi), w, 0.0, L)
        return (w, (-grav * math.sin(phi) + fluid - spring * phi - gen * w) / j, gen * w * w)

    t_eval = np.linspace(0.0, 60.0, 6001)
    sol = solve_ivp(f, (0.0, 60.0), (PHI0, 0.0, 0.0), method=METHOD, rtol=1e-8, atol=1e-10, t_eval=t_eval)
    return float(sol.y[0][-1]), float(sol.y[1][-1]), float(sol.y[2][-1]), int(sol.nfev)


def model_at(t, phi0, omega0, c):
    sol = solve_ivp(still_air_rhs(c), (t[0], t[-1]), (phi0, omega0), method=METHOD, rtol=1e-9, atol=1e-11, t_eval=t)
    if sol.status != 0 or sol.y.shape[1] != len(t):
        return np.full(len(t), 1e3)
    return sol.y[0]


def initial_state(t, phi):
    """phi and phi' at the first sample from a least-squares quadratic over the first 9 samples."""
    k = min(9, len(t))
    x = t[:k] - t[0]
    c2, c1, c0 = np.polyfit(x, phi[:k], 2)
    return float(c0), float(c1)


def fit(t, phi, x0, c_fixed=None):
    if c_fixed is None:
        fun = lambda x: phi - model_at(t, x[0], x[1], x[2])
        bounds = ([-3.0, -50.0, -1.0], [3.0, 50.0, 50.0])
        scale = [0.1, 1.0, 0.1]
    else:
        fun = lambda x: phi - model_at(t, x[0], x[1], c_fixed)
        bounds = ([-3.0, -50.0], [3.0, 50.0])
        scale = [0.1, 1.0]
    # diff_step 1e-5 (relative): with smaller steps the solver's own noise (rtol 1e-9) in the
    # finite-difference Jacobian makes the trust region collapse before the minimum (seen at 1e-7:
    # C off by 0.025, RMS 0.234 deg instead of 0.1995 deg).
    r = least_squares(fun, x0, bounds=bounds, x_scale=scale, method="trf", diff_step=1e-5, xtol=1e-10, ftol=1e-10)
    rss = float(np.sum(r.fun ** 2))
    return r, rss


def compare(t, phi):
    """Workload 3, as pendulum::fit::compare: C = 0.25 and 0.5 with the state fitted, then C free."""
    phi0, omega0 = initial_state(t, phi)
    fits = {c: fit(t, phi, [phi0, omega0], c_fixed=c) for c in (0.25, 0.5)}
    c_start = 0.25 if fits[0.25][1] <= fits[0.5][1] else 0.5
    x0 = list(fits[c_start][0].x) + [c_start]
    r, rss = fit(t, phi, x0)
    n, p = len(t), 3
    jtj = r.jac.T @ r.jac
    s2 = rss / (n - p)
    try:
        sigma_c = float(math.sqrt(s2 * np.linalg.inv(jtj)[2, 2]))
    except np.linalg.LinAlgError:
        sigma_c = float("nan")
    nfev = sum(f[0].nfev for f in fits.values()) + r.nfev
    return {
        "best_c": float(r.x[2]),
        "best_c_sigma": sigma_c,
        "phi0_rad": float(r.x[0]),
        "omega0_rad_s": float(r.x[1]),
        "rms_deg": [math.degrees(math.sqrt(fits[0.25][1] / n)), math.degrees(math.sqrt(fits[0.5][1] / n)), math.degrees(math.sqrt(rss / n))],
        "residual_evaluations": int(nfev),
    }


def fit_free_only(t, phi):
    """The single 3-parameter fit (phi0, omega0, C) from the data's initial state and C = 0.5."""
    phi0, omega0 = initial_state(t, phi)
    r, _ = fit(t, phi, [phi0, omega0, 0.5])
    return float(r.x[2]), int(r.nfev)


def timed(f, budget_s, min_runs=3, max_runs=200):
    samples, result = [], None
    t_start = time.perf_counter()
    while len(samples) < min_runs or (time.perf_counter() - t_start < budget_s and len(samples) < max_runs):
        a = time.perf_counter()
        result = f()
        samples.append((time.perf_counter() - a) * 1e3)
    return {"median_ms": statistics.median(samples), "n": len(samples), "min_ms": min(samples), "max_ms": max(samples)}, result


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--record", required=True, help="record.csv (t_s,phi_rad) written by the fit bench")
    ap.add_argument("--rust", help="rust_reference.json: answers of the Rust build, to compare with")
    ap.add_argument("--budget", type=float, default=3.0, help="seconds of timing per workload (after one warm-up run)")
    ap.add_argument("--out", help="also write the JSON here")
    a = ap.parse_args()

    data = np.loadtxt(a.record, delimiter=",", skiprows=1)
    t, phi = data[:, 0], data[:, 1]

    still_air()  # warm-up (imports, first calls)
    t_still, (period, phi_end, nfev_still) = timed(still_air, a.budget, min_runs=5)
    t_flow, (f_phi, f_omega, f_energy, nfev_flow) = timed(flow_generator, a.budget, min_runs=3)
    t_cmp, cmp = timed(lambda: compare(t, phi), a.budget, min_runs=3, max_runs=20)
    t_free, (c_free, nfev_free) = timed(lambda: fit_free_only(t, phi), a.budget, min_runs=3, max_runs=20)

    out = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "method": METHOD,
        "still_air": {"time": t_still, "first_period_s": period, "phi_end_rad": phi_end, "rhs_evals": nfev_still},
        "flow_generator": {"time": t_flow, "phi_end_rad": f_phi, "omega_end_rad_s": f_omega, "energy_end_j": f_energy, "rhs_evals": nfev_flow},
        "compare": {"time": t_cmp, **cmp},
        "fit_free_only": {"time": t_free, "best_c": c_free, "residual_evaluations": nfev_free},
    }
    if a.rust:
        with open(a.rust) as fh:
            rust = json.load(fh)
        out["agreement"] = {
            "first_period_s": {"rust": rust["still_air"]["first_period_s"], "scipy": period, "diff": period - rust["still_air"]["first_period_s"]},
            "still_air_phi_end_rad": {"rust": rust["still_air"]["phi_end_rad"], "scipy": phi_end, "diff": phi_end - rust["still_air"]["phi_end_rad"]},
            "flow_phi_end_rad": {"rust": rust["flow_generator"]["phi_end_rad"], "scipy": f_phi, "diff": f_phi - rust["flow_generator"]["phi_end_rad"]},
            "flow_energy_end_j": {"rust": rust["flow_generator"]["energy_end_j"], "scipy": f_energy, "diff": f_energy - rust["flow_generator"]["energy_end_j"]},
            "best_c": {"rust": rust["compare"]["best_c"], "scipy": cmp["best_c"], "diff": cmp["best_c"] - rust["compare"]["best_c"], "rust_sigma": rust["compare"]["best_c_sigma"]},
        }
    text = json.dumps(out, indent=2)
    if a.out:
        with open(a.out, "w") as fh:
            fh.write(text + "\n")
    print(text)


if __name__ == "__main__":
    sys.exit(main())
