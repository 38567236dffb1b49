"""Exact numbers: every constant wlgen emits is computed here and rounded to a double once.

A vehicle file's numbers are decimals; ``model`` keeps each one as a :class:`Dec`, a float that also
carries the decimal's exact value (``.q``, a ``Fraction``).  A constant derived from them (the
odometry pseudo-inverse, a turning radius, a limit minus a margin) is computed from those exact
values, by rational arithmetic where it is rational and by mpmath at :data:`PREC` bits where it is
not (square roots, cotangents, pi), and rounded to the nearest double once (:func:`rnd`).  Nothing
here depends on numpy, BLAS, the CPU, the platform's libm or the Python version: rational
arithmetic is exact, mpmath computes in integers, and ``float(Fraction)`` is correctly rounded.
``cgen.number`` is the one formatter that prints a double into C (``repr``: the shortest decimal
that reads back as the same double, the same on every CPython since 3.1).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from fractions import Fraction
from typing import Any, Union

import mpmath

#: Working precision (bits) of the irrational constants: far beyond double's 53, so rounding the
#: result once gives the correctly rounded double except within 2^-200 of a tie between two doubles.
PREC = 256

Exact = Union[Fraction, int]


class Dec(float):
    """A float read from a decimal, with the decimal's exact value ``q`` (float(q) == self)."""

    q: Fraction

    def __new__(cls, value: Exact):
        q = Fraction(value)
        self = super().__new__(cls, float(q))  # correctly rounded
        self.q = q
        return self

    def __reduce__(self):
        return (Dec, (self.q,))

    def __repr__(self) -> str:
        return float.__repr__(self)


def q(x: Any) -> Fraction:
    """The exact value of a number: a Dec's decimal, an int's integer; a code constant's as written
    (the shortest decimal of the double, which is what its source text says)."""
    if isinstance(x, Dec):
        return x.q
    if isinstance(x, (int, Fraction)):
        return Fraction(x)
    return Fraction(repr(float(x)))


def to_mpf(x: Any) -> mpmath.mpf:
    """An exact value as an mpmath number at the working precision in force (use inside workprec(PREC))."""
    v = q(x) if not isinstance(x, mpmath.mpf) else x
    if isinstance(v, mpmath.mpf):
        return v
    return mpmath.mpf(v.numerator) / v.denominator


def rnd(x: Any) -> float:
    """Round an exact value (Fraction, int, Dec, or an mpmath number at PREC bits) to the nearest double."""
    if isinstance(x, mpmath.mpf):
        if not mpmath.isfinite(x):
            raise ValueError(f"non-finite constant {x}")
        sign, man, exp, _ = x._mpf_  # x = (-1)^sign man 2^exp, exactly
        f = Fraction(int(man)) * (Fraction(2) ** int(exp))
        return float(-f if sign else f)
    return float(q(x))


def dec(x: Any) -> Dec:
    """A Dec of an exact rational value (rounded once)."""
    return Dec(q(x))


# ---------------------------------------------------------------------------
# irrational constants, at PREC bits


def pi() -> mpmath.mpf:
    with mpmath.workprec(PREC):
        return +mpmath.pi


def hypot(a: Any, b: Any) -> mpmath.mpf:
    """sqrt(a^2 + b^2) of exact a, b."""
    s = q(a) ** 2 + q(b) ** 2
    with mpmath.workprec(PREC):
        return mpmath.sqrt(to_mpf(s))


def cot_offset(y: Any, dx: Any, angle: Any) -> mpmath.mpf:
    """y + dx cos(angle) / sin(angle): the ICR offset on the reference line of a wheel (dx, y) at steer angle."""
    with mpmath.workprec(PREC + 32):
        a = to_mpf(angle)
        r = to_mpf(y) + to_mpf(dx) * mpmath.cos(a) / mpmath.sin(a)
    with mpmath.workprec(PREC):
        return +r


def fsum(values: Iterable[Any]) -> mpmath.mpf:
    """The exact sum of Fractions and mpmath numbers, at PREC bits."""
    with mpmath.workprec(PREC):
        return mpmath.fsum(to_mpf(v) if not isinstance(v, mpmath.mpf) else v for v in values)


# ---------------------------------------------------------------------------
# rational linear algebra


def _rref(M: list, ncols: int) -> tuple:
    """(M reduced to row echelon form by Gauss-Jordan over its first ncols columns, the pivot columns), exactly."""
    R = [row[:] for row in M]
    m = len(R)
    pivots: list[int] = []
    for c in range(ncols):
        r = len(pivots)
        if r == m:
            break
        p = next((i for i in range(r, m) if R[i][c] != 0), None)
        if p is None:
            continue
        R[r], R[p] = R[p], R[r]
        scale = 1 / R[r][c]
        R[r] = [v * scale for v in R[r]]
        for i in range(m):
            if i != r and R[i][c] != 0:
                f = R[i][c]
                R[i] = [a - f * b for a, b in zip(R[i], R[r])]
        pivots.append(c)
    return R, pivots


def pinv(rows: Sequence[Sequence[Exact]]) -> list:
    """The Moore-Penrose pseudo-inverse of a rational matrix, exactly (any rank).

    By a full-rank factorisation A = C F (F: the nonzero rows of A's reduced row echelon form, C: A's
    pivot columns), A+ = F^T (F F^T)^-1 (C^T C)^-1 C^T.
    """
    A = [[Fraction(v) for v in row] for row in rows]
    m = len(A)
    R, pivots = _rref(A, len(A[0]) if m else 0)
    if not pivots:
        return [[Fraction(0)] * m for _ in range(len(A[0]) if m else 0)]
    r = len(pivots)
    F = R[:r]
    C = [[A[i][c] for c in pivots] for i in range(m)]

    def mul(X, Y):
        return [
            [sum((X[i][k] * Y[k][j] for k in range(len(Y))), Fraction(0)) for j in range(len(Y[0]))]
            for i in range(len(X))
        ]

    def tr(X):
        return [list(col) for col in zip(*X)]

    def inv(X):
        """The inverse of a positive definite X: the right half of [X | I] reduced."""
        k = len(X)
        M, _ = _rref([row[:] + [Fraction(int(i == j)) for j in range(k)] for i, row in enumerate(X)], k)
        return [row[k:] for row in M]

    Ft, Ct = tr(F), tr(C)
    return mul(mul(mul(Ft, inv(mul(F, Ft))), inv(mul(Ct, C))), Ct)
