"""Issue 22 points 4, 6 and 12b: an OK 2-arc reaches its goal within the stated bound, in every implementation.

The bound is abi.p2a_reach_bound (reach_tol_abs + reach_tol_rel r, r the goal's distance from R, per precision);
the arcs' length does not loosen it (it used to: reach_tol_rel (r + |L1| + |L2|)), so a plan too long for the
precision to place within it is refused and the goal is infeasible.  No arc is longer than abi.P2A_LENGTH_MAX
(rt_position takes every plan).  Every end pose here is the plan's arcs composed in closed form with 60-digit
arithmetic (mpmath), not the planner's own residual.  Narrow steer limits (the vehicle file refuses them below
abi.STEER_LIMIT_MIN; the planner takes any S) give S = {|rho| >= d / tan(limit)}: tight-looking goals need arcs
of up to d / limit metres.  The heading is reduced exactly (a split 2 pi): skid6's goals at 628318.8 and 1e6 rad.
"""

import json
import math
import subprocess
import sys

import mpmath
import numpy as np
import pytest

from conftest import ROOT
from conftest import vehicle as vehicle_file
from plan2arc_impls import IMPLS, NO_SOLUTION, OK
from wlgen import abi
from wlgen.codegen.admissible import admissible_intervals, admissible_set

mpmath.mp.dps = 60
IMPL_LIST = list(IMPLS.values())
by_impl = pytest.mark.parametrize("impl", IMPL_LIST, ids=lambda i: i.name)

# Steered wheels (x, y) and x_ref: "four", both axles steered about the middle (the issue's vehicle);
# "front", the front axle steered, the rear one fixed (R on it, 1 m behind the front wheels).
LAYOUTS = {
    "four": (0.0, [(0.5, 0.3), (0.5, -0.3), (-0.5, 0.3), (-0.5, -0.3)]),
    "front": (-0.5, [(0.5, 0.3), (0.5, -0.3)]),
}
# STEER_LIMIT_MIN: the narrowest limits a vehicle file may give; the others only reach the planner directly.
LIMITS = (abi.STEER_LIMIT_MIN, 1e-4, 1e-6, 1e-8, 1e-12, 1e-16, 1e-37)


def narrow_set(layout, lim):
    x_ref, wheels = LAYOUTS[layout]
    return x_ref, admissible_intervals([(x - x_ref, y) for x, y in wheels], -lim, lim)


def end_of(arcs, goal, x_ref):
    """(distance of R's end from R's goal, r = the goal's distance from R, heading error) of the arcs
    (theta1, L1, theta2, L2) at R, composed in closed form in 60 digits."""
    th1, L1, th2, L2 = (mpmath.mpf(float(v)) for v in arcs)
    x, y, H = (mpmath.mpf(float(v)) for v in goal)
    xr = mpmath.mpf(float(x_ref))
    gx, gy = x + xr * (mpmath.cos(H) - 1), y + xr * mpmath.sin(H)  # R's goal, R's start frame
    px = py = h = mpmath.mpf(0)
    for th, L in ((th1, L1), (th2, L2)):
        if th == 0:
            dx, dy = L, mpmath.mpf(0)
        else:  # about the ICR (0, L / th): the chord of the arc
            dx, dy = L / th * mpmath.sin(th), L / th * (1 - mpmath.cos(th))
        px, py, h = px + dx * mpmath.cos(h) - dy * mpmath.sin(h), py + dx * mpmath.sin(h) + dy * mpmath.cos(h), h + th
    dh = (h - H + mpmath.pi) % (2 * mpmath.pi) - mpmath.pi
    return float(mpmath.hypot(px - gx, py - gy)), float(mpmath.hypot(gx, gy)), abs(float(dh))


def check_ok_plan(impl, res, goal, x_ref):
    """Problems of an OK plan: R's end beyond the bound, an arc beyond LENGTH_MAX, the heading missed."""
    miss, r, dh = end_of(res.arcs, goal, x_ref)
    r += abs(x_ref)  # the bound's r: the goal's distance from R plus |x_ref| (abi.p2a_reach_bound)
    bad = []
    if not miss <= abi.p2a_reach_bound(r, impl.precision):
        bad.append(f"R ends {miss:.3g} m from its goal (bound {abi.p2a_reach_bound(r, impl.precision):.3g} m)")
    if not max(abs(res.arcs[1]), abs(res.arcs[3])) <= abi.P2A_LENGTH_MAX:
        bad.append(f"arcs {res.arcs[1]:.3g}, {res.arcs[3]:.3g} m longer than P2A_LENGTH_MAX")
    # heading: exact by construction (float: pi rounded, and |H| <= HEADING_SNAP planned as 0)
    if not dh <= impl.tol.ang + impl.tol.snap:
        bad.append(f"heading {dh:.3g} rad off")
    return bad


# ---------------------------------------------------------------------------
# The issue's cases
# ---------------------------------------------------------------------------

ISSUE_CASES = [
    # (layout, limit, goal): ok with cost 4e4 and pose (0.0989, 0.0138) in float C
    ("four", 1e-6, (0.1, 0.001, 0.0)),
    # WL_OK with drives of 6.4e11 m (rt_position refused them) in every implementation
    ("four", 1e-12, (3.0, 1.0, 0.0)),
    ("four", 1e-6, (3.0, 1.0, 0.0)),
    ("four", 1e-16, (3.0, 1.0, 0.0)),
    ("four", 1e-37, (3.0, 1.0, 0.0)),
]


@by_impl
@pytest.mark.parametrize("layout, lim, goal", ISSUE_CASES)
def test_issue_cases_reach_their_goal_or_are_infeasible(impl, layout, lim, goal):
    x_ref, S = narrow_set(layout, lim)
    goal = impl.round_goal(goal)
    res = impl.plan(goal, x_ref, S)
    assert res.status in (OK, NO_SOLUTION), res
    if res.status == OK:
        assert check_ok_plan(impl, res, goal, x_ref) == [], res


def _sweep_goals(x_ref, S, lim, n, seed):
    """Goals of two kinds, float32-rounded: random in a 10 m box (any heading), and the ends of random arc pairs
    about admissible ICRs (feasible in exact arithmetic: the tight cases), arcs up to INPUT_MAX long."""
    rng = np.random.default_rng(seed)
    rho_min = abi.tightest_radius(S)
    goals = [(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-7, 7)) for _ in range(n // 2)]
    while len(goals) < n:
        th = [rng.choice((-1, 1)) * math.pi * 10.0 ** rng.uniform(-12, 0) for _ in range(2)]
        rho = [rng.choice((-1, 1)) * max(rho_min, 1.0) * 10.0 ** rng.uniform(0, 0.5) for _ in range(2)]
        L = [min(abs(r * t), abi.INPUT_MAX) * math.copysign(1.0, r * t) for r, t in zip(rho, th)]
        px = py = h = 0.0
        for t, length in zip(th, L):
            rr = length / t
            dx, dy = rr * math.sin(t), rr * (1 - math.cos(t))
            px, py, h = px + dx * math.cos(h) - dy * math.sin(h), py + dx * math.sin(h) + dy * math.cos(h), h + t
        x, y = px - x_ref * (math.cos(h) - 1), py - x_ref * math.sin(h)  # the origin's goal
        if max(abs(x), abs(y)) < abi.INPUT_MAX:
            goals.append((x, y, h))
    return [tuple(float(np.float32(v)) for v in g) for g in goals]


@by_impl
@pytest.mark.parametrize("layout", list(LAYOUTS))
@pytest.mark.parametrize("lim", LIMITS)
def test_narrow_limits_every_ok_plan_reaches_its_goal(impl, layout, lim):
    """Over random goals on narrow-range vehicles every OK plan ends within abi.p2a_reach_bound of its goal
    (measured independently, in 60 digits) with no arc beyond P2A_LENGTH_MAX (before: misses of 2.3 mm at
    +-1e-4, 0.23 m at +-1e-6, 10.7 m at +-1e-8 in float; drives of 6.4e11 m at +-1e-12)."""
    x_ref, S = narrow_set(layout, lim)
    goals = _sweep_goals(x_ref, S, lim, 2000, seed=int(-math.log10(lim)) * 7 + len(layout))
    bad, n_ok = [], 0
    for goal in goals:
        res = impl.plan(goal, x_ref, S)
        assert res.status in (OK, NO_SOLUTION), (goal, res)
        if res.status == OK:
            n_ok += 1
            problems = check_ok_plan(impl, res, goal, x_ref)
            if problems:
                bad.append((goal, res.arcs, problems))
    assert not bad, f"{len(bad)} of {n_ok} OK plans: {bad[:3]}"
    print(f"{impl.name} {layout} +-{lim:g}: {n_ok} of {len(goals)} OK")


# ---------------------------------------------------------------------------
# The acceptance rule itself, at twice and half its bound
# ---------------------------------------------------------------------------


@by_impl
@pytest.mark.parametrize("r", [0.0, 1.0, 5.0, 1e3, 1e6])
def test_acceptance_rule_at_twice_and_half_its_bound(impl, r):
    """A candidate ending twice the bound from its goal is refused, one at half the bound accepted (each
    implementation's own rule, directly); arc length is charged against the bound (reach_err_rel per m), never
    added to it: at half the bound, arcs whose charge is the other half and more are refused."""
    t = abi.PLANNER[impl.precision]
    bound = abi.p2a_reach_bound(r, impl.precision)
    total = 1.0  # m of arcs: a charge far below the bound
    assert t.reach_err_rel * total < 0.1 * bound
    assert impl.reach_accepts(0.5 * bound, r, total)
    assert not impl.reach_accepts(2.0 * bound, r, total)
    assert not impl.reach_accepts(2.0 * bound, r, 0.0)
    long_total = 0.6 * bound / t.reach_err_rel  # charge 0.6 of the bound: 0.5 + 0.6 > 1
    assert not impl.reach_accepts(0.5 * bound, r, long_total)
    if long_total <= 2.0 * abi.P2A_LENGTH_MAX:  # (the Python candidate is two arcs of total / 2)
        assert impl.reach_accepts(0.5 * bound, r, 0.4 * bound / t.reach_err_rel)
    assert not impl.reach_accepts(float("nan"), r, total)


def test_rule_matches_abi():
    """abi.p2a_reach_ok, which the Python planner calls, is the bound itself at the edge: at twice it refused."""
    for prec in ("double", "float"):
        b = abi.p2a_reach_bound(2.0, prec)
        assert abi.p2a_reach_ok(0.5 * b, 2.0, 0.0, prec) and not abi.p2a_reach_ok(2.0 * b, 2.0, 0.0, prec)


# ---------------------------------------------------------------------------
# Heading reduction (point 6)
# ---------------------------------------------------------------------------

HEADINGS = [628318.8, 1e6, -1e6, 314159.25, 2.5e5 * math.pi]


def _heading_error(theta, H):
    """|theta - H| mod 2 pi in 60 digits."""
    d = (mpmath.mpf(float(theta)) - mpmath.mpf(float(H)) + mpmath.pi) % (2 * mpmath.pi) - mpmath.pi
    return abs(float(d))


@by_impl
@pytest.mark.parametrize("H", HEADINGS)
def test_large_headings_are_reduced_exactly(impl, H):
    """skid6: a 2-arc to (3, 0.5, H) turns by H mod 2 pi (the goal as the implementation sees it) within 1e-6 rad
    (float C used to be 0.017 rad off at 628318.8 and 0.028 at 1e6: fmodf by the float 2 pi)."""
    v = vehicle_file("skid6")
    goal = impl.round_goal((3.0, 0.5, H))
    res = impl.plan(goal, v.x_ref, admissible_set(v))
    assert res.status == OK
    assert _heading_error(res.arcs[0] + res.arcs[2], goal[2]) <= 1e-6, res.arcs
    assert check_ok_plan(impl, res, goal, v.x_ref) == []


def test_large_headings_on_skid6_float_exec():
    """The same through `wlgen exec --backend c --precision float`: the sequence's end pose has the heading."""
    lines = "".join(json.dumps({"cmd": "two_arc", "x": 3, "y": 0.5, "heading": h}) + "\n" for h in HEADINGS[:2])
    out = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "exec", str(ROOT / "vehicles" / "skid6.yaml"), "--backend", "c"]
        + ["--precision", "float"],
        input=lines,
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    ).stdout.splitlines()
    for h, line in zip(HEADINGS[:2], out):
        res = json.loads(line)
        assert res["ok"], res
        assert _heading_error(res["pose"][2], float(np.float32(h))) <= 1e-4, (h, res["pose"])
        assert math.hypot(res["pose"][0] - 3, res["pose"][1] - 0.5) <= 1e-4, (h, res["pose"])
