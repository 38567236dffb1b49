#!/usr/bin/env python3
"""The coefficients of csrc/wl_math.h and of abi.P2A_STAT_POLY: minimax fits by Lawson's iteration (weighted least squares on
Chebyshev nodes, the weights multiplied by the error until it equioscillates), and the three-part
Cody-Waite split of pi/2.  Prints each polynomial's coefficients (9 digits, as the header writes
them) and its maximum error in exact arithmetic; the errors of the float kernels themselves are
tests/test_math.py's, and those of the planner's stationary points tests/test_root.py's.  The
stationary fit takes its targets from mpmath (60 digits).

    python3 bench/fit_kernels.py
"""

import functools
import math

import numpy as np


def lawson(f, degree, a, b, weight, n=4000, iters=200):
    """Coefficients c[k] of sum c[k] z^k minimising max |weight(z) (p(z) - f(z))| on [a, b]."""
    z = np.cos(np.linspace(0.0, np.pi, n)) * (b - a) / 2 + (b + a) / 2
    A = np.stack([z**k for k in range(degree + 1)], 1)
    y, wt = f(z), weight(z)
    w = np.full(n, 1.0 / n)
    for _ in range(iters):
        sw = np.sqrt(w)
        c, *_ = np.linalg.lstsq(A * (sw * wt)[:, None], y * sw * wt, rcond=None)
        e = np.abs((A @ c - y) * wt)
        w = w * e
        w /= w.sum()
    return c, float(e.max())


def split(x, bits):
    """x truncated to `bits` significant bits."""
    e = math.frexp(x)[1]
    s = 2.0 ** (bits - e)
    return math.floor(x * s) / s


@functools.cache
def stationary_root_over_eps(eps):
    """P(eps) = w* / eps, w* the root in (eps, pi/2] of G(w) = sin w sin(w + c) - w sin c at c = pi/2 - eps
    (wlgen/backends/plan2arc.py _stationary), by 120 bisections in 60-digit arithmetic (G cancels to eps^3)."""
    import mpmath as mp

    with mp.workdps(60):
        e = mp.mpf(float(eps))
        c = mp.pi / 2 - e
        g = lambda w: mp.sin(w) * mp.sin(w + c) - w * mp.sin(c)  # noqa: E731
        lo, hi = e, mp.pi / 2
        glo = g(lo + e * mp.mpf(10) ** -40)
        for _ in range(120):
            m = (lo + hi) / 2
            if (g(m) > 0) == (glo > 0):
                lo = m
            else:
                hi = m
        return float((lo + hi) / 2 / e)


def main():
    q = (math.pi / 4) ** 2
    # sin r = r + r^3 S(r^2): the error of sin relative to sin r
    c, e = lawson(
        lambda z: (np.sin(np.sqrt(z)) - np.sqrt(z)) / np.sqrt(z) ** 3,
        2,
        1e-8,
        q,
        lambda z: np.sqrt(z) ** 3 / np.sin(np.sqrt(z)),
    )
    print("sin S:", [f"{x:.9g}" for x in c], f"max relative error {e:.2g}")
    # cos r = 1 - r^2/2 + r^4 C(r^2): the absolute error
    c, e = lawson(lambda z: (np.cos(np.sqrt(z)) - 1 + z / 2) / z**2, 2, 1e-8, q, lambda z: z**2)
    print("cos C:", [f"{x:.9g}" for x in c], f"max absolute error {e:.2g}")
    # atan t = t + t^3 A(t^2) on [0, 1]: the absolute error
    c, e = lawson(
        lambda z: (np.arctan(np.sqrt(z)) - np.sqrt(z)) / np.sqrt(z) ** 3, 7, 1e-10, 1.0, lambda z: np.sqrt(z) ** 3
    )
    print("atan A:", [f"{x:.9g}" for x in c], f"max absolute error {e:.2g}")
    # pi/2 = P1 + P2 + P3, P1 and P2 of 11 significant bits: k P1, k P2 exact in float for |k| < 2^13
    h = math.pi / 2
    p1 = split(h, 11)
    p2 = split(h - p1, 11)
    p3 = float(np.float32(h - p1 - p2))
    print(f"pi/2: P1 {p1!r} P2 {p2!r} P3 {p3!r}")
    # the 2-arc planner's stationary points: w* = ws P(|ws|), |ws| in (0, E], E = pi/2 - atan(2/pi)
    # (beyond E, G keeps its sign on the bracket); P minimax in relative error
    top = math.pi / 2 - math.atan(2 / math.pi)
    p = lambda z: np.array([stationary_root_over_eps(float(max(x, 1e-12))) for x in z])  # noqa: E731 (cached)
    c, e = lawson(p, 9, 0.0, top, lambda z: 1.0 / p(z), n=400, iters=300)
    print("stationary P (abi.P2A_STAT_POLY):", [float(x) for x in c], f"max relative error {e:.2g}")


if __name__ == "__main__":
    main()
