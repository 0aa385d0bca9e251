#!/usr/bin/env python3
"""The coefficients of src/trig.rs (S and C), and the bound on each polynomial's error.

    pip install mpmath   # 1.3
    python3 scripts/trig-coefficients.py

sin r = r + r^3 S(z) and cos r = 1 - z/2 + z^2 C(z), z = r^2, on |r| <= pi/4, with S and C of
degree 5 in z: fitted by least squares on 200 Chebyshev nodes of [0, (pi/4)^2], weighted by z
(sin) and z^2 (cos) so that the error fitted is the error of the function itself, in 50-digit
arithmetic. The fit is near the minimax one, not it; the bound printed is measured with the
coefficients rounded to doubles, on 2001 points. Not part of the tests: the Rust tests check
the functions themselves against libm.
"""
import mpmath as mp

mp.mp.dps = 50
Z = (mp.pi / 4) ** 2
NODES = 200
DEGREE = 5


def sin_rest(z):
    r = mp.sqrt(z)
    return (mp.sin(r) / r - 1) / z if z != 0 else mp.mpf(-1) / 6


def cos_rest(z):
    r = mp.sqrt(z)
    return (mp.cos(r) - 1 + z / 2) / z**2 if z != 0 else mp.mpf(1) / 24


def fit(f, weight):
    nodes = [Z * (1 - mp.cos(mp.pi * (k + 0.5) / NODES)) / 2 for k in range(NODES)]
    a = mp.matrix(NODES, DEGREE + 1)
    b = mp.matrix(NODES, 1)
    for i, z in enumerate(nodes):
        for j in range(DEGREE + 1):
            a[i, j] = weight(z) * z**j
        b[i] = weight(z) * f(z)
    c = mp.lu_solve(a.T * a, a.T * b)
    return [float(c[j]) for j in range(DEGREE + 1)]


def worst(f, weight, c):
    return max(
        abs(weight(z) * (sum(mp.mpf(cj) * z**j for j, cj in enumerate(c)) - f(z)))
        for z in (Z * k / 2000 for k in range(2001))
    )


for name, f, weight, what in [
    ("S", sin_rest, lambda z: z, "|r^3 (S - exact)| / |r|"),
    ("C", cos_rest, lambda z: z * z, "|r^4 (C - exact)|"),
]:
    c = fit(f, weight)
    print(f"const {name}: [f64; 6] = [{', '.join(repr(x) for x in c)}];")
    print(f"  {what} <= {mp.nstr(worst(f, weight, c), 3)}")
