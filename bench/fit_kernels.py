#!/usr/bin/env python3
"""The coefficients of csrc/wl_math.h: minimax fits by Lawson's iteration (weighted least squares on
Chebyshev nodes, the weights multiplied by the error until it equioscillates), and the three-part
Cody-Waite split of pi/2.  Prints each polynomial's coefficients (9 digits, as the header writes
them) and its maximum error in exact arithmetic; the errors of the float kernels themselves are
tests/test_math.py's.

    python3 bench/fit_kernels.py
"""
import math

import numpy as np


def lawson(f, degree, a, b, weight, n=4000, iters=200):
    """Coefficients c[k] of sum c[k] z^k minimising max |weight(z) (p(z) - f(z))| on [a, b]."""
    z = np.cos(np.linspace(0.0, np.pi, n)) * (b - a) / 2 + (b + a) / 2
    A = np.stack([z ** k for k in range(degree + 1)], 1)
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


def main():
    q = (math.pi / 4) ** 2
    # sin r = r + r^3 S(r^2): the error of sin relative to sin r
    c, e = lawson(lambda z: (np.sin(np.sqrt(z)) - np.sqrt(z)) / np.sqrt(z) ** 3, 2, 1e-8, q,
                  lambda z: np.sqrt(z) ** 3 / np.sin(np.sqrt(z)))
    print("sin S:", [f"{x:.9g}" for x in c], f"max relative error {e:.2g}")
    # cos r = 1 - r^2/2 + r^4 C(r^2): the absolute error
    c, e = lawson(lambda z: (np.cos(np.sqrt(z)) - 1 + z / 2) / z ** 2, 2, 1e-8, q, lambda z: z ** 2)
    print("cos C:", [f"{x:.9g}" for x in c], f"max absolute error {e:.2g}")
    # atan t = t + t^3 A(t^2) on [0, 1]: the absolute error
    c, e = lawson(lambda z: (np.arctan(np.sqrt(z)) - np.sqrt(z)) / np.sqrt(z) ** 3, 7, 1e-10, 1.0,
                  lambda z: np.sqrt(z) ** 3)
    print("atan A:", [f"{x:.9g}" for x in c], f"max absolute error {e:.2g}")
    # pi/2 = P1 + P2 + P3, P1 and P2 of 11 significant bits: k P1, k P2 exact in float for |k| < 2^13
    h = math.pi / 2
    p1 = split(h, 11)
    p2 = split(h - p1, 11)
    p3 = float(np.float32(h - p1 - p2))
    print(f"pi/2: P1 {p1!r} P2 {p2!r} P3 {p3!r}")


if __name__ == "__main__":
    main()
