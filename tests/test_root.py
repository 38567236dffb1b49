"""The 2-arc planner's root finder (wlgen.backends.plan2arc._root, the ITP method; csrc/wl_plan2arc.c's
wl_p2a_root_* take the same steps, cross-checked through the planner by tests/test_plan2arc.py),
and its stationary points (plan2arc._stationary and the C's, which need no search).

The root finder's stated contract, checked here on functions chosen to defeat interpolation (flat at
the root, a near step, a kink, slopes 12 orders apart, a cubic with a plateau): it evaluates only
strictly inside the bracket, at most ROOT_STEPS = N_BISECT + 1 times, and returns a point within
ROOT_TOL times the first width of a sign change (half the final bracket), as N_BISECT bisection
steps would.  The reference root is a bisection to the last bit, not the method under test.  The
stationary points of every implementation are checked against roots of G computed in 60-digit
arithmetic (mpmath), not against the fit they come from."""

import math
import random

import mpmath as mp
import numpy as np
import pytest

from plan2arc_impls import IMPLS
from wlgen import abi
from wlgen.backends import plan2arc as p2


def bisect_root(f, lo, hi):
    flo = f(lo)
    for _ in range(2000):
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:
            break
        fm = f(mid)
        if fm == 0.0:
            return mid, mid
        if (fm > 0.0) == (flo > 0.0):
            lo, flo = mid, fm
        else:
            hi = mid
    return lo, hi


FAMILIES = {
    "cubic, flat at the root": lambda r: lambda x: (x - r) ** 3,
    "near step": lambda r: lambda x: math.atan(1e9 * (x - r)),
    "kink": lambda r: lambda x: (x - r) if x > r else 1e-3 * (x - r),
    "slopes 1e-12 and 1": lambda r: lambda x: (x - r) if x > r else 1e-12 * (x - r),
    "plateau then a wall": lambda r: lambda x: math.tanh(50 * (x - r)) ** 3 + 1e-9 * (x - r),
    "convex": lambda r: lambda x: math.exp(8 * x) - math.exp(8 * r),
    "odd power 9": lambda r: lambda x: (x - r) ** 9 + 1e-15 * (x - r),
}


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_worst_case_and_precision(family):
    rng = random.Random(family)
    for _ in range(300):
        lo = rng.uniform(-3.0, 1.0)
        hi = lo + rng.choice([1e-6, 1e-3, 0.5, 2.0, 6.0])
        r = rng.uniform(lo, hi)
        f = FAMILIES[family](r)
        flo, fhi = f(lo), f(hi)
        if flo == 0.0 or fhi == 0.0 or (flo > 0.0) == (fhi > 0.0):
            continue
        calls = []

        def counted(x, calls=calls, f=f):
            calls.append(x)
            return f(x)

        x = p2._root(counted, lo, hi, flo, fhi)
        assert len(calls) <= p2.ROOT_STEPS == p2.N_BISECT + abi.P2A_ROOT_N0, (family, len(calls))
        assert all(lo < c < hi for c in calls), family
        a, b = bisect_root(f, lo, hi)  # the sign change, to the last bit
        tol = p2.ROOT_TOL * (hi - lo)
        ulp = 4 * math.ulp(max(abs(lo), abs(hi)))
        assert a - tol - ulp <= x <= b + tol + ulp, (family, x, a, b, tol)


# ---------------------------------------------------------------------------
# The stationary points of L1 / L2 (plan2arc._stationary, wl_p2a_stationary in C): no search, a
# fitted polynomial and stat_newton Newton steps; checked against 60-digit roots of G
# ---------------------------------------------------------------------------


HALF = 0.5 * math.pi


def g_root_60_digits(c):
    """The non-trivial root of G(w) = sin w sin(w + c) - w sin c on the bracket between ws = pi/2 - c
    (mod pi) and +-pi/2 (the planner's argument: the other monotone pieces hold no root), by 130
    bisections in 60-digit arithmetic, or None when G keeps its sign there."""
    with mp.workdps(60):
        c = mp.mpf(c)
        ws = mp.pi / 2 - c
        ws -= mp.pi * mp.nint(ws / mp.pi)
        if ws == 0:
            return None
        g = lambda w: mp.sin(w) * mp.sin(w + c) - w * mp.sin(c)  # noqa: E731
        tiny = abs(ws) * mp.mpf(10) ** -45  # G(ws) ~ |ws|^3 / 3: just inside, its sign is G's near ws
        a, b = (ws + tiny, mp.pi / 2) if ws > 0 else (-mp.pi / 2, ws - tiny)
        ga, gb = g(a), g(b)
        if ga * gb > 0:
            return None
        for _ in range(130):
            m = (a + b) / 2
            gm = g(m)
            if (gm > 0) == (ga > 0):
                a, ga = m, gm
            else:
                b = m
        return float((a + b) / 2)


def stationary_sweep():
    """c over (-pi, pi): a uniform sweep, the ends of the domain of P (|ws| -> 0 at c = +-pi/2, and
    c = +-atan(2/pi), where the root reaches +-pi/2) approached geometrically, on both sides."""
    cs = [-math.pi + 2 * math.pi * k / 1200 for k in range(1, 1200)]
    c0 = math.atan(2 / math.pi)
    for k in range(40):
        e = 10.0 ** (-1 - 7 * k / 39)
        cs += [HALF + e, HALF - e, -HALF + e, -HALF - e, c0 + e, c0 - e, -c0 - e, math.pi - c0 + e]
    return cs


#: per precision: |w - w*| <= abs + rel |w*| + noise / |ws|.  abs, rel: the argument's rounding (w* moves
#: 1.5 times as fast as c) and P's fit; noise: G cancels to |ws|^3 / 3 near c = pi/2, so its rounding
#: (unit roundoff times |ws|) decides the root only to about u / |ws|.  `resolved`: |ws| above which G's
#: closed-form end values (|G(ws)| ~ |ws|^3 / 3) are far above their rounding, so the existence verdict must
#: be the reference's.
STATIONARY_TOL = {
    "double": {"abs": 1e-15, "rel": 1e-12, "noise": 4e-16, "resolved": 1e-4},
    "float": {"abs": 4e-7, "rel": 2e-7, "noise": 0.0, "resolved": 3e-2},
}


@pytest.fixture(scope="module")
def stationary_references():
    cs = stationary_sweep()
    f32 = [float(np.float32(c)) for c in cs]
    return {"double": [(c, g_root_60_digits(c)) for c in cs], "float": [(c, g_root_60_digits(c)) for c in f32]}


@pytest.mark.parametrize("impl", list(IMPLS.values()), ids=list(IMPLS))
def test_stationary_points_against_60_digit_roots(impl, stationary_references):
    """Every implementation's stationary point for c (the one its planner uses), at c as the build rounds
    it, against the 60-digit root of G: the same existence verdict wherever G's sign at the bracket's ends
    is resolvable, and the root within the precision's stated error."""
    tol = STATIONARY_TOL[impl.precision]
    n = worst = 0
    for c, ref in stationary_references[impl.precision]:
        w = impl.stationary(c)
        ws = abs(math.remainder(HALF - c, math.pi))
        if (w is None) != (ref is None):
            assert ws < tol["resolved"], (c, w, ref)
            continue
        if w is None:
            continue
        bound = tol["abs"] + tol["rel"] * abs(ref) + tol["noise"] / ws
        assert abs(w - ref) <= bound, (impl.name, c, w, ref, abs(w - ref), bound)
        assert (w > 0) == (ref > 0)
        n += 1
        worst = max(worst, abs(w - ref) / bound)
    assert n > 800  # of 1,519 values of c: the root exists for about two thirds of them
    print(f"\n{impl.name}: {n} roots, worst error {worst:.2f} of the bound")


def test_stationary_points_take_stat_newton_evaluations():
    """The Python planner's stationary point costs at most stat_newton evaluations of G (the C's count
    is checked through the planner by test_plan2arc.py::test_work_is_bounded)."""
    n = [0]
    orig = p2._stationary_G

    def counted(*a):
        n[0] += 1
        return orig(*a)

    p2._stationary_G = counted
    try:
        for c in stationary_sweep():
            n[0] = 0
            p2._stationary(c)
            assert n[0] <= abi.PLANNER["double"].stat_newton
    finally:
        p2._stationary_G = orig
