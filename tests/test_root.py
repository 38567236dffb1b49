"""The 2-arc planner's root finder (wlgen.plan2arc._root, the ITP method; csrc/wl_plan2arc.c's
wl_p2a_root_* take the same steps, cross-checked through the planner by tests/test_plan2arc.py).

Its stated contract, checked here on functions chosen to defeat interpolation (flat at the root, a
near step, a kink, slopes 12 orders apart, a cubic with a plateau) and on the stationary function
of the planner itself: it evaluates only strictly inside the bracket, at most ROOT_STEPS =
N_BISECT + 1 times, and returns a point within ROOT_TOL times the first width of a sign change
(half the final bracket), as N_BISECT bisection steps would. The reference root is a bisection to
the last bit, not the method under test."""
import math
import random

import pytest

from wlgen import abi
from wlgen import plan2arc as p2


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
    "cubic, flat at the root": lambda r: (lambda x: (x - r) ** 3),
    "near step": lambda r: (lambda x: math.atan(1e9 * (x - r))),
    "kink": lambda r: (lambda x: (x - r) if x > r else 1e-3 * (x - r)),
    "slopes 1e-12 and 1": lambda r: (lambda x: (x - r) if x > r else 1e-12 * (x - r)),
    "plateau then a wall": lambda r: (lambda x: math.tanh(50 * (x - r)) ** 3 + 1e-9 * (x - r)),
    "convex": lambda r: (lambda x: math.exp(8 * x) - math.exp(8 * r)),
    "odd power 9": lambda r: (lambda x: (x - r) ** 9 + 1e-15 * (x - r)),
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

        def counted(x):
            calls.append(x)
            return f(x)

        x = p2._root(counted, lo, hi, flo, fhi)
        assert len(calls) <= p2.ROOT_STEPS == p2.N_BISECT + abi.P2A_ROOT_N0, (family, len(calls))
        assert all(lo < c < hi for c in calls), family
        a, b = bisect_root(f, lo, hi)  # the sign change, to the last bit
        tol = p2.ROOT_TOL * (hi - lo)
        ulp = 4 * math.ulp(max(abs(lo), abs(hi)))
        assert a - tol - ulp <= x <= b + tol + ulp, (family, x, a, b, tol)


def test_first_trial_point_is_used_and_keeps_the_bound():
    """A given first point (the stationary search's quadratic guess) is the first evaluation; a bad one
    (at an end of the bracket, or far off) costs at most the same worst case."""
    f = FAMILIES["cubic, flat at the root"](0.3)
    for first in (0.3000001, -0.9999, 0.9999, 0.0, None):
        calls = []

        def counted(x):
            calls.append(x)
            return f(x)

        x = p2._root(counted, -1.0, 1.0, f(-1.0), f(1.0), first)
        if first is not None:
            assert calls[0] == first
        assert len(calls) <= p2.ROOT_STEPS
        assert abs(x - 0.3) <= p2.ROOT_TOL * 2.0 + 4 * math.ulp(1.0)


def test_stationary_points_are_roots_of_G_and_cheap():
    """The stationary points of L1 / L2 (_stationary) over a dense sweep of c: a sign change of G within the
    stated precision, with fewer evaluations than bisection would take (the point of ITP and the guess)."""
    evals = []
    for k in range(1, 4000):
        c = -math.pi + 2 * math.pi * k / 4000
        n = [0]
        orig = p2._stationary_G

        def counted(*a):
            n[0] += 1
            return orig(*a)

        p2._stationary_G = counted
        try:
            w = p2._stationary(c)
        finally:
            p2._stationary_G = orig
        if w is None:
            continue
        sc = math.sin(c)
        g = lambda x: math.sin(x) * math.sin(x + c) - x * sc  # noqa: E731  (G in its defining form)
        h = 1e-12 * max(1.0, abs(w))
        assert g(w - h) * g(w + h) <= 0.0 or abs(g(w)) <= 1e-15, (c, w)
        assert n[0] <= p2.ROOT_STEPS
        evals.append(n[0])
    assert evals and sum(evals) / len(evals) < 0.25 * p2.N_BISECT, sum(evals) / len(evals)
