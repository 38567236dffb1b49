"""The 2-arc planner implementations tests/test_plan2arc.py checks, behind one interface.

* ``python``:   wlgen.backends.plan2arc.plan_2arc (double);
* ``c-float``:  the C library's wl_plan2arc (csrc/wl_plan2arc.c) built in float, through
  wlgen.backends.cbackend.CPlanner (ctypes rounds every argument to float);
* ``c-double``: the same built with -DWL_DOUBLE.

Every implementation plans on ANY admissible set S (a tuple of closed intervals of rho) for
any reference point x_ref:

    impl.plan(goal, x_ref, S)  -> Result(status, arcs, cost, rho)
    impl.work(goal, x_ref, S)  -> (point evaluations, stationary-function evaluations)
    impl.bounds(n_end)         -> the worst-case work the implementation states for n_end endpoints
    impl.stationary(c)         -> the stationary point of L1 / L2 it uses for c (or None)
    impl.reach_accepts(res, r, total) -> its acceptance rule: a candidate whose arcs (|L1| + |L2| = total) end
                                  res from the goal of R, at distance r, is accepted (abi.p2a_reach_ok)

``impl.tol`` (Tol) says what the suite accepts from it: which oracle its costs and feasibility
verdicts are compared with and how closely, how closely the composed arcs must reach the goal,
the slack on S and on the steer limits, how goal coordinates are rounded.
"""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from wlgen import abi
from wlgen.backends import plan2arc as p2

OK = int(abi.Status.OK)
NO_SOLUTION = int(abi.Status.ENO_SOLUTION)
EINVAL = int(abi.Status.EINVAL)


class Result(NamedTuple):
    status: int  # abi.Status: OK, ENO_SOLUTION (EINVAL: the C only; the Python planner raises)
    arcs: tuple  # (theta1, L1, theta2, L2), L at R; all zero unless OK
    cost: float  # |L1| + |L2| + ||L1| - |L2||; zero unless OK
    rho: tuple | None = None  # (rho1, rho2) when the implementation reports them (the Python planner)


@dataclass(frozen=True)
class Tol:
    """What the suite accepts from one implementation."""

    oracle: str  # its costs and feasibility verdicts are compared with: "reference" (dense search) or "python"
    cost_rel: float  # cost agreement with the oracle, relative ...
    cost_abs: float  # ... or absolute (m)
    reach_abs: float  # m: the arcs, composed independently in SE(2), reach the goal within reach_abs ...
    reach_rel: float  # ... + reach_rel (|x| + |y| + |L1| + |L2|)
    ang: float  # rad: the heading reached
    steer: float  # rad: slack on the steer limits in the wheel check
    rho_slack: tuple  # (abs, rel): rho counts as in S within abs + rel |e| of a finite endpoint e
    theta_slack: float  # |theta| <= pi + theta_slack
    cost_sum: float  # the reported cost equals |L1| + |L2| + ||L1| - |L2|| within cost_sum (1 + cost)
    floor: float  # closed-form checks use max(their tolerance, floor)
    borderline: str | None  # which disagreements with the oracle an optimum on a feasibility boundary excuses:
    # "steer" (oracle: the reference): the reference's verdict flips with the steer limits moved by +-1e-6 rad, or
    # the implementation is cheaper and the reference with widened limits finds its cost (an isolated admissible
    # point); "slack" (the float C): the Python planner's verdict flips with the endpoints of S moved by twice the
    # float C's endpoint slack (the C accepts rho within it); None: nothing is excused
    round32: bool  # goal coordinates reach it rounded to float32
    snap: float  # it plans |H| <= snap (mod 2 pi) as H = 0, beyond the Python planner's own HEADING_SNAP (abi.PLANNER):
    # for such a goal its oracle plans the goal of R with H = 0 too (the optimum can jump there: near the start,
    # a tiny heading change costs far less than the S-curve of H = 0)


def _slack(precision, factor=1.0):
    t = abi.PLANNER[precision]
    return (factor * t.rho_tol_abs, factor * t.rho_tol_rel)


PYTHON_TOL = Tol(
    oracle="reference",
    cost_rel=1e-4,
    cost_abs=1e-9,
    reach_abs=1e-6,
    reach_rel=0.0,
    ang=1e-6,
    steer=1e-8,
    rho_slack=_slack("double"),
    theta_slack=0.0,
    cost_sum=1e-12,
    floor=0.0,
    borderline="steer",
    round32=False,
    snap=0.0,
)
C_DOUBLE_TOL = Tol(
    oracle="python",
    cost_rel=1e-9,
    cost_abs=1e-12,
    reach_abs=1e-8,
    reach_rel=1e-8,
    ang=1e-6,
    steer=1e-8,
    rho_slack=_slack("double"),
    theta_slack=0.0,
    cost_sum=1e-12,
    floor=0.0,
    borderline=None,
    round32=False,
    snap=0.0,
)
# float: the goal is only known to an ulp and arcs of length L carry ~eps L (reach_rel); the C accepts rho within
# its endpoint slack of S and rho = L / theta recomputed from float arcs adds a few ulps (twice the slack);
# float(pi) > pi; the steer slack is the vehicle C's LIMIT_EPS.
C_FLOAT_TOL = Tol(
    oracle="python",
    cost_rel=1e-4,
    cost_abs=1e-7,
    reach_abs=1e-4,
    reach_rel=4e-7,
    ang=1e-4,
    steer=abi.LIMIT_EPS,
    rho_slack=_slack("float", 2.0),
    theta_slack=1e-6,
    cost_sum=1e-6,
    floor=1e-6,
    borderline="slack",
    round32=True,
    snap=abi.PLANNER["float"].heading_snap,
)


class Impl:
    name: str
    precision: str  # "double" or "float"
    tol: Tol
    is_c: bool
    n_bisect: int  # the bisection steps and nudges it states (for the work bound)
    n_nudges: int

    def round_goal(self, goal):
        if self.tol.round32:
            return tuple(float(np.float32(v)) for v in goal)
        return tuple(float(v) for v in goal)

    def __repr__(self):
        return self.name


class PythonImpl(Impl):
    name, precision, tol, is_c = "python", "double", PYTHON_TOL, False
    n_bisect, n_nudges = p2.N_BISECT, len(p2.NUDGES)

    def plan(self, goal, x_ref, S):
        s = p2.plan_2arc(*goal, x_ref, S)
        if s is None:
            return Result(NO_SOLUTION, (0.0, 0.0, 0.0, 0.0), 0.0)
        return Result(OK, (s.theta1, s.L1, s.theta2, s.L2), s.cost, (s.rho1, s.rho2))

    def work(self, goal, x_ref, S):
        """Counts the calls of the point map (_eval) and of the stationary function (_stationary_G)."""
        counts = [0, 0]
        orig_eval, orig_g = p2._eval, p2._stationary_G

        def count_eval(br, beta):
            counts[0] += 1
            return orig_eval(br, beta)

        def count_g(*args):
            counts[1] += 1
            return orig_g(*args)

        p2._eval, p2._stationary_G = count_eval, count_g
        try:
            p2.plan_2arc(*goal, x_ref, S)
        finally:
            p2._eval, p2._stationary_G = orig_eval, orig_g
        return tuple(counts)

    def bounds(self, n_end):
        return abi.p2a_max_eval(n_end, "double"), abi.p2a_max_stat("double")

    def stationary(self, c):
        return p2._stationary(c)

    def reach_accepts(self, res, r, total):
        """The rule as _accept applies it: a straight candidate (L1 = L2 = total / 2) whose goal of R is res off
        its end, sideways; r, the goal's distance from R, as given."""
        half = 0.5 * total
        goal = (total, res, r)  # R's end (total, 0); the goal res to its left
        return p2._accept(p2._Best(), 0.0, half, math.inf, 0.0, half, math.inf, goal, ((-math.inf, math.inf),)) == (
            p2.ACCEPTED
        )


class CImpl(Impl):
    is_c = True

    def __init__(self, double):
        self.double = double
        self.precision = "double" if double else "float"
        self.name = "c-" + self.precision
        self.tol = C_DOUBLE_TOL if double else C_FLOAT_TOL
        self.n_bisect = abi.PLANNER[self.precision].n_bisect
        self.n_nudges = len(abi.PLANNER[self.precision].nudges)
        self._planner = None

    @property
    def planner(self):
        if self._planner is None:  # built on first use (cached by content in the wlgen build cache)
            from wlgen.backends.cbackend import CPlanner

            self._planner = CPlanner(double=self.double)
        return self._planner

    def plan(self, goal, x_ref, S):
        st, arcs, cost, _, _ = self.planner.plan(*goal, x_ref, S)
        return Result(st, tuple(arcs), cost)

    def work(self, goal, x_ref, S):
        return self.planner.plan(*goal, x_ref, S)[3:]

    def bounds(self, n_end):
        return self.planner.bounds(n_end)

    def stationary(self, c):
        return self.planner.stationary(c)

    def reach_accepts(self, res, r, total):
        fn = self.planner.lib.wl_p2a_reach_accepts  # a -DWL_P2A_STATS build's test access
        R = self.planner.real
        fn.restype, fn.argtypes = ctypes.c_int, [R, R, R]
        return fn(res, r, total) == 1


IMPLS = {i.name: i for i in (PythonImpl(), CImpl(double=False), CImpl(double=True))}
C_IMPLS = [i for i in IMPLS.values() if i.is_c]
