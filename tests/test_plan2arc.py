"""The 2-arc planner by contract: every implementation against independent references.

The implementations (tests/plan2arc_impls.py): the Python planner wlgen.backends.plan2arc, and the C
library's wl_plan2arc (csrc/wl_plan2arc.c) built in float and in double.  Each plans on ANY
admissible set S; the configurations (CONFIGS) give S by a reference point, steered wheel
positions and steer limits: arbitrary ones (ARBITRARY) and those of the example vehicle files.

Checked for every implementation, each with its own tolerances (plan2arc_impls.Tol):

* every returned pair (check_solution): the arcs, composed independently in SE(2)
  (ref.origin_pose_after), reach the goal; both ICRs lie in S and every steered wheel can
  follow them within its steer limits (ref.wheels_ok, wheel by wheel); |theta| <= pi; the
  cost is |L1| + |L2| + ||L1| - |L2||; "no solution" leaves the outputs zero;
* optimality and feasibility on shared goal sets (random, far, small headings, on the
  reference line, edge cases; float32-rounded so that all three see identical inputs): the
  Python planner's cost against the dense brute-force search (plan2arc_reference.py) within
  REL = 1e-4 relative; the C builds' against the Python planner on the same goals, float
  within 1e-4, double within 1e-9 relative (where the float C plans |H| <= its HEADING_SNAP
  as H = 0, the Python planner plans that goal of R at H = 0 too).  A disagreement is
  excused only on a feasibility boundary: for the Python planner when the reference's
  verdict flips with the steer limits moved by 1e-6 rad, or when the planner is cheaper and
  the widened reference finds its cost (an optimum at an isolated admissible point, which
  sampling misses); for the float C when the Python planner's verdict flips with the
  endpoints of S moved by twice the float C's endpoint slack (the C accepts rho within
  rho_tol_abs + rho_tol_rel |e| of an endpoint e); at most max(2, n / 2000) per set; the
  double C gets no excuse.  Reference costs (and the Python plans the C builds are compared
  with) are computed once per configuration and goal set;
* H == 0 goals against the reference's dedicated search; closed forms (the empty motion, the
  straight line, point turns, a single arc split in two, the S-curve lateral shift); the
  same answer for headings pi and -pi; no solution for a pure heading change about an axle
  without point turns; arbitrary interval lists (up to MAX_INTERVALS bounded intervals)
  against a brute force; determinism; the worst-case work within the stated bound.

C only: non-finite and out-of-range arguments give WL_EINVAL with zero outputs; the work
bound the C build states is abi.p2a_max_eval / abi.p2a_max_stat; strict gcc / clang builds
in float and double; the float build computes nothing in double; an ASan + UBSan run
(tests/c/test_plan2arc.c).  The Python-only checks of the admissible set S close the file.

Run with -s to see the agreement statistics (one line per implementation, configuration
and goal set, and the worst case per implementation at the end).
"""

import functools
import math
import re
import shutil
import subprocess
import time
import zlib
from dataclasses import dataclass

import numpy as np
import pytest

import plan2arc_reference as ref
from conftest import ROOT, VEHICLES
from conftest import vehicle as vehicle_file
from plan2arc_impls import C_IMPLS, EINVAL, IMPLS, NO_SOLUTION, OK
from wlgen import abi
from wlgen.backends import plan2arc as p2
from wlgen.backends.plan2arc import plan_2arc, rho_admissible
from wlgen.codegen import cbuild
from wlgen.codegen.admissible import admissible_intervals, admissible_set

PI = math.pi
INF = math.inf
REL = 1e-4  # cost agreement with the dense reference, relative ...
ABS = 1e-9  # ... or absolute
RECHECK = 1e-6  # relative cost difference above which a goal is re-searched densely
STEER_WIDEN = 1e-6  # rad: a feasibility disagreement with the reference flips within this (boundary)
CSRC = ROOT / "csrc"

SIX = [(0.5, 0.35), (0.5, -0.35), (0.0, 0.4), (0.0, -0.4), (-0.5, 0.35), (-0.5, -0.35)]

# Arbitrary admissible sets, name: (x_ref, steered wheels (x, y) in the body frame, lo, hi).
ARBITRARY = {
    # All six wheels steered, limits [-pi/2, pi/2]: every line reachable, S = R.  The
    # middle wheels sit on the reference line (dx = 0) and are skipped anyway.
    "six_full": (0.0, SIX, -PI / 2, PI / 2),
    "car": (0.0, [(2.6, 0.75), (2.6, -0.75)], -0.6, 0.6),
    "asym": (-0.3, [(0.4, 0.3), (0.4, -0.25)], -0.35, 0.5),
    "skid": (0.0, [], -0.5, 0.5),
    # Six steered wheels with narrower, asymmetric limits: S has three pieces, one of them a
    # small interval around 0 (point turns admissible).
    "six_limited": (0.0, SIX, -1.0, 1.2),
    # Reference point off the middle axle: all six wheels constrain, S has three pieces
    # and 0 is not admissible.
    "six_offset": (0.1, SIX, -1.0, 1.2),
}
# The example vehicle files add the admissible sets the generator gives real vehicles (asym3 has
# exactly asym's; corner6, diff2, rocky8 and skid6 have S = R about x_ref = 0 like six_full and
# skid; a six-wheeler with the steered axles and limits of six_limited / six_offset has their S).
CONFIGS = list(ARBITRARY) + list(VEHICLES)

# Goals per shared set: (arbitrary configuration, vehicle file); the arbitrary ones carry the volume
# (skid poses six_full's problem again: S = R about x_ref = 0).
SET_SIZES = {"random": (10_000, 1000), "far": (1000, 250), "small-H": (300, 50), "refline": (60, 60)}
SIZE_OVERRIDES = {("six_offset", "random"): 3000, ("skid", "random"): 3000}
GOAL_SETS = list(SET_SIZES) + ["edge"]

IMPL_LIST = list(IMPLS.values())
by_impl = pytest.mark.parametrize("impl", IMPL_LIST, ids=lambda i: i.name)
by_c_impl = pytest.mark.parametrize("impl", C_IMPLS, ids=lambda i: i.name)


@dataclass(frozen=True)
class Config:
    name: str
    x_ref: float
    veh: ref.Vehicle  # for the reference and the wheel check
    S: tuple  # for the planners


@functools.cache
def config(name):
    if name in ARBITRARY:
        x_ref, wheels, lo, hi = ARBITRARY[name]
        veh = ref.Vehicle(x_ref, wheels, lo, hi)
        return Config(name, x_ref, veh, admissible_intervals(veh.wheels, lo, hi))
    v = vehicle_file(name)
    veh = ref.Vehicle(v.x_ref, [(w.x, w.y) for w in v.wheels if w.steered], *v.limits.steer)
    return Config(name, v.x_ref, veh, admissible_set(v))


def angle_diff(a, b):
    return abs(math.remainder(a - b, 2 * PI))


def f32(a):
    """Rounded to float32 (what the float C sees), as doubles."""
    return np.asarray(a, dtype=float).astype(np.float32).astype(float)


def random_goals(seed, n, span=5.0):
    rng = np.random.default_rng(seed)
    return f32(
        np.column_stack(
            [
                rng.uniform(-span, span, n),
                rng.uniform(-span, span, n),
                rng.uniform(-2 * PI, 2 * PI, n),  # any heading (wrapping exercised)
            ]
        )
    )


def in_S(rho, S, slack):
    """rho within slack = (abs, rel) of S (abs + rel |e| beyond a finite endpoint e); +-inf is always in S."""
    if math.isnan(rho):
        return False
    if math.isinf(rho):
        return True
    sa, sr = slack
    return any(a - (sa + sr * abs(a)) <= rho <= b + (sa + sr * abs(b)) for a, b in S)


def check_solution(res, goal, cfg, impl, errors=None):
    """Independent checks of one returned pair (status OK); returns a list of problems (empty: fine).

    errors: a dict whose "pos" and "ang" entries are raised to the reach errors seen.
    """
    x, y, H = goal
    tol = impl.tol
    th1, L1, th2, L2 = res.arcs
    bad = []
    for k, (th, L) in enumerate(((th1, L1), (th2, L2))):
        if not abs(th) <= PI + tol.theta_slack:
            bad.append(f"theta {th} outside [-pi, pi]")
        rho = INF if th == 0.0 else L / th
        if res.rho is not None:  # the implementation's own rho must be the arc's
            rho = res.rho[k]
            if th == 0.0:
                if not math.isinf(rho):
                    bad.append(f"straight arc with rho {rho}")
            elif math.isfinite(rho) and abs(rho * th - L) > 1e-9 * (1.0 + abs(L)):
                bad.append(f"L {L} != rho * theta {rho * th}")
        if not in_S(rho, cfg.S, tol.rho_slack):
            bad.append(f"rho {rho} not in S")
        if math.isfinite(rho) and not ref.wheels_ok(np.array([rho]), cfg.veh, tol=tol.steer)[0]:
            bad.append(f"rho {rho}: a wheel is beyond its steer limits")
    px, py, ph = ref.origin_pose_after([(th1, L1), (th2, L2)], cfg.x_ref)
    pos, ang = math.hypot(px - x, py - y), angle_diff(ph, H)
    if errors is not None:
        errors["pos"] = max(errors["pos"], pos)
        errors["ang"] = max(errors["ang"], ang)
    if pos > tol.reach_abs + tol.reach_rel * (abs(x) + abs(y) + abs(L1) + abs(L2)) or ang > tol.ang:
        bad.append(f"reaches ({px}, {py}, {ph}) not the goal")
    # the contract's own bound (abi.p2a_reach_bound), at R: R's end against R's goal, r its distance from R
    xr = cfg.x_ref
    gx, gy = x + xr * math.cos(H), y + xr * math.sin(H)
    miss_r = math.hypot(px + xr * math.cos(ph) - gx, py + xr * math.sin(ph) - gy)
    bound = abi.p2a_reach_bound(math.hypot(gx - xr, gy) + abs(xr), impl.precision)
    if not miss_r <= bound:
        bad.append(f"R ends {miss_r:.3g} m from its goal, beyond the bound {bound:.3g} m")
    c = abs(L1) + abs(L2) + abs(abs(L1) - abs(L2))
    if abs(c - res.cost) > tol.cost_sum * (1.0 + c):
        bad.append(f"cost {res.cost} != {c}")
    return bad


def check_failure(res):
    """A result without a solution: a list of problems (empty: fine)."""
    if res.status != NO_SOLUTION:
        return [f"status {res.status}"]
    if any(v != 0.0 for v in res.arcs) or res.cost != 0.0:
        return ["outputs not zeroed on failure"]
    return []


def costs(results):
    return np.array([r.cost if r.status == OK else INF for r in results])


# ---------------------------------------------------------------------------
# Shared goal sets, plans and reference costs (each computed once)
# ---------------------------------------------------------------------------


def edge_goals(xr):
    return [
        (0.0, 0.0, 0.3),
        (0.0, 0.0, -1.0),
        (0.0, 0.0, 2.0),
        (0.0, 0.0, PI),
        (0.0, 0.0, -PI),  # heading only
        (0.0, 0.0, -2.9),
        (0.0, 0.0, 1e-3),
        (0.0, 1.0, 0.0),
        (0.0, -2.5, 0.0),
        (1e-3, 1.0, 0.0),  # lateral shift (parallel parking)
        (xr, 0.0, 0.0),
        (xr - xr * math.cos(2.0), 1.5 - xr * math.sin(2.0), 2.0),  # R on its start reference line
        (2.0, 1.0, PI),
        (2.0, 1.0, -PI),
        (-1.0, 3.0, 3 * PI),  # heading +- pi
        (1e-6, 0.0, 0.3),
        (0.0, 1e-6, -0.3),
        (1e-6, -1e-6, 2.0),
        (-1e-6, 1e-6, PI),
        (1e-6, 1e-6, 1e-6),  # 1e-6 m away
        (1e3, 300.0, 1.0),
        (-800.0, 600.0, -2.5),
        (1e3, 1e3, PI),
        (-1e3, 1.0, 0.1),
        (3.0, -1e3, -1.5),  # far
        (0.0, 1e3, 0.0),
        (3.0, 1.0, 1e-7),
        (3.0, 1.0, -1e-4),
        (0.0, 2.0, 1e-3),  # tiny headings
    ]


REFLINE_HEADINGS = (1e-9, -1e-7, 1e-5, -1e-3, 0.02, -0.3, 0.5, -1.0, 1.4, 2.0, 2.5, 2.9, PI, -PI, PI - 1e-9)


@functools.cache
def goal_set(cfg, kind):
    """The goals of one shared set (float32 values, read-only)."""
    seed = zlib.crc32(f"{kind}/{cfg}".encode())
    if kind in SET_SIZES:
        n = SIZE_OVERRIDES.get((cfg, kind), SET_SIZES[kind][0 if cfg in ARBITRARY else 1])
    if kind == "random":
        g = random_goals(seed, n)
    elif kind == "far":  # |x|, |y| <= 1 km
        g = random_goals(seed, n, span=1e3)
    elif kind == "small-H":  # headings near the singular H = 0: |H| log-uniform in [1e-10, 1e-1] (+ 2 pi)
        rng = np.random.default_rng(seed + 1)
        g = random_goals(seed, n)
        g[:, 2] = rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-10, -1, n) + rng.choice([0, 2 * PI], n)
    elif kind == "refline":  # the goal of R on (1e-9, -1e-6 off) the start reference line, various headings
        rng = np.random.default_rng(seed)
        xr = config(cfg).x_ref
        g = []
        for i in range(n):
            H = REFLINE_HEADINGS[i % len(REFLINE_HEADINGS)]
            dx = (0.0, 1e-9, -1e-6)[(i // len(REFLINE_HEADINGS)) % 3]
            g.append((xr - xr * math.cos(H) + dx, float(rng.uniform(-5, 5)) - xr * math.sin(H), H))
    else:
        g = edge_goals(config(cfg).x_ref)
    g = f32(g)
    g.flags.writeable = False
    return g


@functools.cache
def plans(impl_name, cfg, kind):
    """One implementation's results on a shared goal set, and the seconds they took."""
    impl, c = IMPLS[impl_name], config(cfg)
    goals = goal_set(cfg, kind)
    t0 = time.perf_counter()
    res = [impl.plan(impl.round_goal(g), c.x_ref, c.S) for g in goals]
    return res, time.perf_counter() - t0


def _agrees(a, b, rel):
    with np.errstate(invalid="ignore"):
        close = np.abs(a - b) <= np.maximum(ABS, rel * np.maximum(np.abs(a), np.abs(b)))
    return (np.isinf(a) & np.isinf(b)) | (np.isfinite(a) & np.isfinite(b) & close)


@functools.cache
def reference(cfg, kind):
    """Reference costs of a shared goal set: (costs, dense re-searches, seconds).

    Goals where the coarse reference differs from the Python planner by more than RECHECK
    (much tighter than REL, so that a reported error is the planner's, not the coarse grid's)
    are re-searched densely (200k samples per branch).
    """
    goals, veh = goal_set(cfg, kind), config(cfg).veh
    t0 = time.perf_counter()
    rc, _, _ = ref.reference_costs(goals, veh)
    ids = np.nonzero(~_agrees(costs(plans("python", cfg, kind)[0]), rc, RECHECK))[0]
    if ids.size:
        dc, _, _ = ref.reference_costs(goals[ids], veh, n=200_001, k=8, z=12, batch=4, n_valley=40_001)
        rc[ids] = np.minimum(rc[ids], dc)
    rc.flags.writeable = False
    return rc, int(ids.size), time.perf_counter() - t0


@functools.cache
def widened_reference(cfg, goal):
    """Dense reference costs of one goal with the steer limits moved inward and outward by STEER_WIDEN."""
    veh, g = config(cfg).veh, np.array([goal])
    lo_c, _, _ = ref.reference_costs(g, veh.widened(-STEER_WIDEN), n=200_001, k=8, batch=1, n_valley=40_001)
    hi_c, _, _ = ref.reference_costs(g, veh.widened(+STEER_WIDEN), n=200_001, k=8, batch=1, n_valley=40_001)
    return float(lo_c[0]), float(hi_c[0])


def _moved(S, sign):
    """S with every finite endpoint moved outward (sign=+1) or inward (-1) by twice the float C's slack."""
    t = abi.PLANNER["float"]
    out = []
    for a, b in S:
        da = 2 * (t.rho_tol_abs + t.rho_tol_rel * abs(a)) if math.isfinite(a) else 0.0
        db = 2 * (t.rho_tol_abs + t.rho_tol_rel * abs(b)) if math.isfinite(b) else 0.0
        if a - sign * da <= b + sign * db:
            out.append((a - sign * da, b + sign * db))
    return tuple(out)


def oracle_goal(impl, x_ref, goal):
    """The goal the Python planner plans as this implementation's oracle: the goal of R with H = 0
    where the implementation plans H = 0 (Tol.snap), else the goal itself."""
    x, y, H = goal
    if abs(math.remainder(H, 2 * PI)) <= impl.tol.snap:
        px, py = ref.goal_of_R(x, y, H, x_ref)
        return (float(px), float(py), 0.0)
    return tuple(goal)


@functools.cache
def python_costs(impl_name, cfg, kind):
    """The Python planner's costs as the oracle of one implementation on a shared goal set."""
    impl, c = IMPLS[impl_name], config(cfg)
    out = costs(plans("python", cfg, kind)[0])
    for i, g in enumerate(goal_set(cfg, kind)):  # (float32 values: what every implementation sees)
        og = oracle_goal(impl, c.x_ref, g)
        if og != tuple(g):
            s = plan_2arc(*og, c.x_ref, c.S)
            out[i] = s.cost if s is not None else INF
    out.flags.writeable = False
    return out


def excused(impl, cfg, goal, cost, oracle_cost):
    """A disagreement with the oracle explained by an optimum on a feasibility boundary (Tol.borderline).

    "steer" (the dense reference): the reference's verdict flips with the steer limits moved by STEER_WIDEN,
    or, when the implementation is cheaper, the widened reference finds its cost (an optimum at an isolated
    admissible point, which sampling cannot hit); "slack" (the float C): the Python planner's verdict flips
    when S's endpoints move by twice the float C's slack.
    """
    c = config(cfg)
    feasibility = math.isinf(cost) != math.isinf(oracle_cost)
    if impl.tol.borderline == "steer":
        lo_c, hi_c = widened_reference(cfg, tuple(goal))
        if feasibility:
            return math.isfinite(hi_c) and not math.isfinite(lo_c)
        return cost < oracle_cost and hi_c <= cost * (1 + REL) + ABS
    if impl.tol.borderline == "slack" and feasibility:
        g = oracle_goal(impl, c.x_ref, goal)
        wide = plan_2arc(*g, c.x_ref, _moved(c.S, +1))
        narrow = plan_2arc(*g, c.x_ref, _moved(c.S, -1))
        return (wide is None) != (narrow is None)
    return False


# ---------------------------------------------------------------------------
# Agreement on the shared goal sets
# ---------------------------------------------------------------------------

SUMMARY = {}  # implementation -> worst case over the agreement tests run


def _fmt(d):
    return " ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}" for k, v in d.items())


@pytest.fixture(scope="module", autouse=True)
def print_summary():
    yield
    if SUMMARY:
        print("\n2-arc agreement, worst case per implementation:")
        for name, s in SUMMARY.items():
            print(f"  {name}: {_fmt(s)}")


def agree(impl, cfg, kind):
    """Check every plan of a shared goal set and compare its cost and verdict with the implementation's
    oracle (Tol.oracle); returns statistics and the first few problems.  Disagreements that an optimum
    on a feasibility boundary explains (excused) are counted, not failed, and left out of the cost errors."""
    c = config(cfg)
    goals = goal_set(cfg, kind)
    res, t_plan = plans(impl.name, cfg, kind)
    pc = costs(res)
    if impl.tol.oracle == "reference":
        oc, n_dense, t_ref = reference(cfg, kind)
    else:
        oc, n_dense, t_ref = python_costs(impl.name, cfg, kind), 0, 0.0
    problems = []
    errors = {"pos": 0.0, "ang": 0.0}
    for g, r in zip(goals, res):
        g = impl.round_goal(g)
        bad = check_solution(r, g, c, impl, errors) if r.status == OK else check_failure(r)
        problems += [(g, b) for b in bad]
    both = np.nonzero(np.isfinite(pc) & np.isfinite(oc))[0]
    signed = (pc[both] - oc[both]) / np.maximum(np.maximum(pc[both], oc[both]), impl.tol.cost_abs / impl.tol.cost_rel)
    cost_bad, feas_bad, border = [], [], []
    for i in both[np.abs(signed) > impl.tol.cost_rel]:
        (border if excused(impl, cfg, goals[i], pc[i], oc[i]) else cost_bad).append(i)
    for i in np.nonzero(np.isfinite(pc) != np.isfinite(oc))[0]:
        (border if excused(impl, cfg, goals[i], pc[i], oc[i]) else feas_bad).append(i)
    excused_ids = set(border)
    kept = np.array([i not in excused_ids for i in both], dtype=bool)
    signed = signed[kept]
    stats = dict(
        label=f"{impl.name}/{cfg}/{kind}",
        goals=len(goals),
        feasible=int(np.isfinite(pc).sum()),
        feasible_oracle=int(np.isfinite(oc).sum()),
        oracle=impl.tol.oracle,
        max_rel_cost_err=float(np.abs(signed).max()) if signed.size else 0.0,
        max_worse=float(signed.max()) if signed.size else 0.0,
        max_better=float(-signed.min()) if signed.size else 0.0,
        dense_rechecks=n_dense,
        cost_disagreements=len(cost_bad),
        feasibility_disagreements=len(feas_bad),
        borderline_excused=len(border),
        solution_problems=len(problems),
        max_pos_err=errors["pos"],
        max_ang_err=errors["ang"],
        t_plan_us_per_goal=1e6 * t_plan / max(len(goals), 1),
        t_reference_s=t_ref,
    )
    print("\n" + _fmt(stats))
    s = SUMMARY.setdefault(
        impl.name,
        dict(
            goals=0,
            max_rel_cost_err=0.0,
            max_worse=0.0,
            max_better=0.0,
            borderline_excused=0,
            max_pos_err=0.0,
            max_ang_err=0.0,
        ),
    )
    s["goals"] += len(goals)
    s["borderline_excused"] += len(border)
    for k in ("max_rel_cost_err", "max_worse", "max_better", "max_pos_err", "max_ang_err"):
        s[k] = max(s[k], stats[k])
    details = dict(
        problems=problems[:5],
        cost_bad=[(tuple(goals[i]), pc[i], oc[i]) for i in cost_bad[:5]],
        feas_bad=[(tuple(goals[i]), pc[i], oc[i]) for i in feas_bad[:5]],
    )
    return stats, details


@by_impl
@pytest.mark.parametrize("cfg", CONFIGS)
@pytest.mark.parametrize("kind", GOAL_SETS)
def test_agreement(kind, cfg, impl):
    """Valid solutions, the oracle's feasibility verdict and cost on a shared goal set.

    random: |x|, |y| <= 5 m, any heading; far: <= 1 km (the goal still reached within the
    implementation's reach tolerance); small-H: headings near the singular H = 0; refline: the
    goal of R on or next to the start reference line; edge: heading-only goals, lateral
    shifts, headings +-pi, goals 1e-6 m and 1 km away, tiny headings.
    """
    stats, details = agree(impl, cfg, kind)
    assert stats["solution_problems"] == 0, details["problems"]
    assert stats["cost_disagreements"] == 0, details["cost_bad"]
    assert stats["feasibility_disagreements"] == 0, details["feas_bad"]
    assert stats["borderline_excused"] <= max(2, stats["goals"] // 2000), stats
    assert stats["max_rel_cost_err"] <= impl.tol.cost_rel


# ---------------------------------------------------------------------------
# H == 0 (singular) goals against the dedicated reference search
# ---------------------------------------------------------------------------


@functools.cache
def zero_heading_case(cfg):
    """Goals with H == 0 (mod 2 pi) and their reference costs (float32 positions)."""
    rng = np.random.default_rng(11)
    xy = f32(np.column_stack([rng.uniform(-5, 5, 24), rng.uniform(-5, 5, 24)]))
    goals = [(a, b, float(h)) for (a, b), h in zip(xy, rng.choice([0.0, 2 * PI, -2 * PI, 4 * PI, 1e-12], 24))]
    goals += [
        (3.0, 0.0, 0.0),
        (-3.0, 0.0, 0.0),
        (0.0, 1.0, 0.0),
        (0.0, -2.5, 0.0),
        (1e-6, 0.0, 0.0),
        (0.0, 1e-6, 0.0),
        (1e-6, 1e-6, 0.0),
        (1e3, 0.0, 0.0),
        (0.0, 1e3, 0.0),
        (700.0, -700.0, 0.0),
        (0.0, 0.0, 0.0),
        (1e-9, 3.0, 0.0),
        (4.0, 1e-9, 0.0),
    ]
    goals = [(float(np.float32(x)), float(np.float32(y)), h) for x, y, h in goals]
    c = config(cfg)
    rc = [ref.reference_cost_h0(*ref.goal_of_R(*g, c.x_ref), c.veh, n=60001)[0] for g in goals]
    return goals, rc


@by_impl
@pytest.mark.parametrize("cfg", CONFIGS)
def test_zero_heading_goals(impl, cfg):
    """(The float C sees the headings 2 pi k rounded to float32, which its float wrap takes to 0 exactly.)"""
    c = config(cfg)
    for g, rc in zip(*zero_heading_case(cfg)):
        g = impl.round_goal(g)
        r = impl.plan(g, c.x_ref, c.S)
        if r.status != OK:
            assert check_failure(r) == [] and math.isinf(rc), (g, r, rc)
            continue
        assert check_solution(r, g, c, impl) == [], (g, r)
        assert abs(r.cost - rc) <= max(ABS, impl.tol.cost_abs, REL * max(r.cost, rc)), (g, r.cost, rc)


# ---------------------------------------------------------------------------
# Explicit edge cases and closed forms
# ---------------------------------------------------------------------------


@by_impl
@pytest.mark.parametrize("cfg", CONFIGS)
def test_goal_at_start_is_empty(impl, cfg):
    c = config(cfg)
    for H in (0.0, 2 * PI, -2 * PI):
        r = impl.plan(impl.round_goal((0.0, 0.0, H)), c.x_ref, c.S)
        assert r.status == OK and r.arcs == (0.0, 0.0, 0.0, 0.0) and r.cost == 0.0, (H, r)
        assert r.rho in (None, (INF, INF)), r


@by_impl
@pytest.mark.parametrize("cfg", CONFIGS)
@pytest.mark.parametrize("d", [3.0, -3.0, 1e-6, -1e-6, 1e3, -1e3])
def test_straight_ahead_and_behind(d, cfg, impl):
    c = config(cfg)
    g = impl.round_goal((d, 0.0, 0.0))
    r = impl.plan(g, c.x_ref, c.S)
    f = impl.tol.floor
    assert r.status == OK and r.arcs[0] == 0.0 and r.arcs[2] == 0.0, r
    assert r.arcs[1] == r.arcs[3] == pytest.approx(g[0] / 2, rel=f, abs=0.0), r
    assert r.rho in (None, (INF, INF)), r
    assert r.cost == pytest.approx(abs(g[0]), rel=max(1e-15, f))
    assert check_solution(r, g, c, impl) == []


POINT_TURN_CONFIGS = [n for n in CONFIGS if config(n).x_ref == 0.0 and rho_admissible(0.0, config(n).S)]
NO_POINT_TURN_CONFIGS = [n for n in CONFIGS if config(n).x_ref == 0.0 and not rho_admissible(0.0, config(n).S)]


@by_impl
@pytest.mark.parametrize("cfg", POINT_TURN_CONFIGS)
def test_pure_heading_change_point_turns(impl, cfg):
    """0 in S about R = origin: a pure heading change costs nothing."""
    c = config(cfg)
    for H in (0.3, -1.0, 2.0, PI, -PI, 3 * PI, 1e-9):
        g = impl.round_goal((0.0, 0.0, H))
        r = impl.plan(g, c.x_ref, c.S)
        assert r.status == OK and r.cost == 0.0 and r.arcs[1] == 0.0 and r.arcs[3] == 0.0, (H, r)
        assert check_solution(r, g, c, impl) == [], (H, r)


TURNS = (0.3, -1.0, 2.0, PI)


@functools.cache
def turn_reference(cfg):
    return ref.reference_costs(np.array([[0.0, 0.0, H] for H in TURNS]), config(cfg).veh, n=200_001, batch=1)[0]


@by_impl
@pytest.mark.parametrize("cfg", NO_POINT_TURN_CONFIGS)
def test_pure_heading_change_without_point_turns(impl, cfg):
    """A car about its rear axle: a pure heading change is impossible with two arcs (for the reference too).
    (With R off the origin, the origin's pure rotation moves R: those goals are in the "edge" set.)"""
    c = config(cfg)
    for H, rc in zip(TURNS, turn_reference(cfg)):
        r = impl.plan(impl.round_goal((0.0, 0.0, H)), c.x_ref, c.S)
        assert check_failure(r) == [] and math.isinf(rc), (H, r, rc)


def pi_positions():
    rng = np.random.default_rng(5)
    return [(0.0, 0.0), (2.0, 1.0), (-1.0, 3.0), (4.0, -4.5)] + [tuple(p) for p in f32(rng.uniform(-5, 5, (40, 2)))]


@by_impl
@pytest.mark.parametrize("cfg", CONFIGS)
def test_heading_plus_minus_pi_same_pose(impl, cfg):
    c = config(cfg)
    # (float32(3 pi) is not 3 float32(pi) but another heading: the float C gets pi and -pi only; the double 3 pi,
    # reduced exactly, is pi - 4.4e-16: the same plan up to that rounding)
    headings = (PI, -PI) if impl.tol.round32 else (PI, -PI, 3 * PI)
    for x, y in pi_positions():
        goals = [impl.round_goal((x, y, H)) for H in headings]
        results = [impl.plan(g, c.x_ref, c.S) for g in goals]
        a = results[0]
        assert results[1] == a, (x, y, results)
        for r in results[2:]:
            assert r.status == a.status and r.cost == pytest.approx(a.cost, rel=1e-12, abs=1e-12), (x, y, results)
            assert r.arcs == pytest.approx(a.arcs, rel=1e-12, abs=1e-12), (x, y, results)
        if a.status == OK:
            for g in goals:
                assert check_solution(a, g, c, impl) == [], (g, a)


@by_impl
def test_single_arc_goals_are_split_evenly(impl):
    """A goal on a circle through the start: the optimum splits that arc in two equal halves."""
    c = config("car")
    for rho, th in ((5.0, 1.0), (-6.0, 2.5), (4.6, -PI), (20.0, 0.01)):
        tol = max(1e-9, impl.tol.floor / abs(th))  # (rounding is amplified ~1 / |H| towards the singular H = 0)
        g = impl.round_goal((rho * math.sin(th), rho * (1 - math.cos(th)), th))
        r = impl.plan(g, c.x_ref, c.S)
        assert r.status == OK, (rho, th, r)
        th1, L1, th2, L2 = r.arcs
        rho1, rho2 = r.rho or (L1 / th1, L2 / th2)
        assert rho1 == pytest.approx(rho, rel=tol) and rho2 == pytest.approx(rho, rel=tol), (rho, th, r)
        # (a half turn can be run either way round: theta = +-pi give the same displacement)
        assert abs(th1) == pytest.approx(abs(th) / 2, abs=tol)
        assert th1 == pytest.approx(th2, abs=tol)
        assert r.cost == pytest.approx(abs(rho * th), rel=tol)


@by_impl
@pytest.mark.parametrize("cfg", NO_POINT_TURN_CONFIGS)
def test_s_curve_lateral_shift(impl, cfg):
    """A car's lateral shift by 1 m: two half turns, radii rmin + 0.5 and rmin (the point of
    S n (S + D) nearest to D/2); unconstrained: radii +-1/4."""
    c = config(cfg)
    f = impl.tol.floor
    rmin = -c.S[0][1]
    assert c.S[1][0] == pytest.approx(rmin, rel=1e-15)  # symmetric
    g = impl.round_goal((0.0, 1.0, 0.0))
    r = impl.plan(g, c.x_ref, c.S)
    th1, L1, th2, L2 = r.arcs
    assert r.status == OK and abs(abs(th1) - PI) <= f and th2 == -th1, r
    radii = sorted(abs(v) for v in (r.rho or (L1 / th1, L2 / th2)))
    assert radii == pytest.approx([rmin, rmin + 0.5], rel=max(1e-12, f))
    assert r.cost == pytest.approx(2 * PI * (rmin + 0.5), rel=max(1e-12, f))
    r = impl.plan(g, 0.0, ((-INF, INF),))
    assert r.status == OK and r.cost == pytest.approx(PI / 2, rel=max(1e-12, f))


def test_non_finite_input_raises():
    """The Python planner raises (the C returns WL_EINVAL: test_c_invalid_arguments)."""
    S = ((-INF, INF),)
    for args in ((math.nan, 0, 0, 0), (0, INF, 0, 0), (0, 0, -INF, 0), (0, 0, 0, math.nan)):
        with pytest.raises(ValueError):
            plan_2arc(*args, S)
    with pytest.raises(ValueError):
        plan_2arc(1, 0, 0, 0, ((0.0, math.nan),))
    with pytest.raises(ValueError):
        admissible_intervals([(1.0, INF)], -0.5, 0.5)
    with pytest.raises(ValueError):
        admissible_intervals([(1.0, 0.0)], 0.1, 0.5)


INTERVAL_LISTS = {
    # the maximum number of intervals, all bounded (E = MAX_ENDPOINTS)
    "many": tuple((-8.0 + i, -8.0 + i + 0.3 + 0.02 * i) for i in range(p2.MAX_INTERVALS)),
    "bounded": ((-3.0, -2.0), (0.5, 0.5), (1.0, 2.0)),
}
NO_WHEELS = ref.Vehicle(0.0, [], -0.5, 0.5)  # S is checked by in_S (check_solution) and the brute force


@functools.cache
def brute_force(kind):
    """Random goals and the cheapest admissible pair a dense brute force finds (inf: none)."""
    S = INTERVAL_LISTS[kind]
    lo_ = np.array([a for a, _ in S])
    hi_ = np.array([b for _, b in S])

    def member(rho):
        rho = np.asarray(rho)
        fin = np.isfinite(rho)
        r = np.where(fin, rho, 0.0)
        return ~fin | np.any((r[..., None] >= lo_ - 1e-9) & (r[..., None] <= hi_ + 1e-9), axis=-1)

    goals, best = random_goals(21, 30), []
    for g in goals:
        b = INF
        for T, lo, hi in ref._branches(np.array([float(ref.wrap_pi(g[2]))])):
            th1 = np.linspace(lo[0], hi[0], 100_001)
            th1 = np.concatenate([th1, [0.0, T[0]]])  # straight arc 1 / arc 2
            th1 = th1[(th1 >= lo[0]) & (th1 <= hi[0])]
            c, L1, L2 = ref.family_cost(th1, T[0], *ref.goal_of_R(g[0], g[1], g[2], 0.0), NO_WHEELS)
            th2 = T[0] - th1
            with np.errstate(divide="ignore", invalid="ignore"):
                r1 = np.where(th1 == 0.0, np.inf, L1 / th1)
                r2 = np.where(th2 == 0.0, np.inf, L2 / th2)
            c = np.where(member(r1) & member(r2), c, np.inf)
            b = min(b, float(c.min()))
        best.append(b)
    return goals, best


@by_impl
@pytest.mark.parametrize("kind", list(INTERVAL_LISTS))
def test_arbitrary_interval_lists(impl, kind):
    """Any closed S works, also one without a neighbourhood of infinity (straight arcs
    stay admissible): valid solutions, never worse than a dense brute force."""
    S = INTERVAL_LISTS[kind]
    assert len(abi.icr_endpoints(S)) <= p2.MAX_ENDPOINTS
    cfg = Config(kind, 0.0, NO_WHEELS, S)
    n_feasible = 0
    for g, best in zip(*brute_force(kind)):
        g = impl.round_goal(g)
        r = impl.plan(g, 0.0, S)
        if r.status != OK:
            assert check_failure(r) == [] and math.isinf(best), (g, r, best)
            continue
        n_feasible += 1
        assert check_solution(r, g, cfg, impl) == [], (g, r)
        assert r.cost <= best * (1 + REL) + max(ABS, impl.tol.cost_abs), (g, r.cost, best)
    assert n_feasible > 0


@by_impl
def test_deterministic(impl):
    c = config("six_limited")
    for g in random_goals(3, 50):
        assert impl.plan(g, c.x_ref, c.S) == impl.plan(g, c.x_ref, c.S)


# ---------------------------------------------------------------------------
# Fixed worst-case work
# ---------------------------------------------------------------------------


@by_impl
def test_work_is_bounded(impl):
    """Point evaluations and stationary-function evaluations per call never exceed the stated bound,
    which is the documented count (and for the C build, the macro's value is abi's figure)."""
    n = 3000 if impl.is_c else 300
    goals = np.vstack([random_goals(8, n), random_goals(9, n // 10, span=1e3)])
    sets = {name: (config(name).x_ref, config(name).S) for name in CONFIGS}
    sets.update({name: (0.0, S) for name, S in INTERVAL_LISTS.items()})
    worst = {}
    for name, (x_ref, S) in sets.items():
        n_end = len(abi.icr_endpoints(S))
        # 2 branches x 2 halves; per half: nb breakpoints (2 ends, 2 infinities, 2 zeros, 2 stationary
        # points, 2 per endpoint of S), nb - 1 pieces (midpoint, N_BISECT + 1 root-finder steps, one
        # crossing, nudges of both ends); 2 stationary points per branch, one evaluation per Newton step
        nb = 8 + 2 * n_end
        assert nb <= p2.MAX_BREAKPOINTS
        bound = (
            4 * (nb + (nb - 1) * (impl.n_bisect + 1 + 2 + 2 * impl.n_nudges)),
            2 * 2 * abi.PLANNER[impl.precision].stat_newton,
        )
        assert (
            impl.bounds(n_end) == bound == (abi.p2a_max_eval(n_end, impl.precision), abi.p2a_max_stat(impl.precision))
        ), name
        counts = np.array([impl.work(impl.round_goal(g), x_ref, S) for g in goals])
        assert counts[:, 0].max() <= bound[0] and counts[:, 1].max() <= bound[1], (name, counts.max(axis=0), bound)
        assert counts[:, 0].max() > 0
        worst[name] = (
            int(counts[:, 0].max()),
            int(np.median(counts[:, 0])),
            bound[0],
            int(counts[:, 1].max()),
            bound[1],
        )
    print(f"\n{impl.name} (max evals, median evals, bound, max stationary evals, bound): {worst}")


# ---------------------------------------------------------------------------
# The C library only
# ---------------------------------------------------------------------------


@by_c_impl
def test_c_invalid_arguments(impl):
    """Non-finite or out-of-range (|value| > INPUT_MAX) arguments and a too large S give WL_EINVAL, zero outputs."""
    bad = [
        (math.nan, 0, 0),
        (0, math.nan, 0),
        (0, 0, math.nan),
        (INF, 0, 0),
        (0, -INF, 0),
        (0, 0, INF),
        (2e6, 0, 0),
        (0, 0, -2e6),
    ]
    for cfg in CONFIGS:
        c = config(cfg)
        for g in bad:
            assert impl.plan(g, c.x_ref, c.S) == (EINVAL, (0.0, 0.0, 0.0, 0.0), 0.0, None), (cfg, g)
        for x_ref in (math.nan, -INF, 2e6):
            assert impl.plan((1.0, 0.0, 0.0), x_ref, c.S) == (EINVAL, (0.0, 0.0, 0.0, 0.0), 0.0, None), (cfg, x_ref)
    too_many = tuple((float(i), i + 0.5) for i in range(abi.MAX_INTERVALS + 1))
    assert impl.plan((1.0, 0.0, 0.0), 0.0, too_many).status == EINVAL


def _precision_flags(precision):
    return ["-DWL_DOUBLE"] if precision == "double" else []


@pytest.mark.parametrize("precision", ["float", "double"])
@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_strict_build(cc, precision, tmp_path):
    """csrc/wl_plan2arc.c compiles warning-free with the strict firmware flags (also with the work counting)."""
    if not shutil.which(cc):
        pytest.skip(f"no {cc}")
    for extra in ([], ["-DWL_P2A_STATS"]):
        proc = subprocess.run(
            [
                cc,
                *cbuild.STRICT,
                *_precision_flags(precision),
                *extra,
                "-O2",
                f"-I{CSRC}",
                "-c",
                str(CSRC / "wl_plan2arc.c"),
                "-o",
                str(tmp_path / "p2a.o"),
            ],
            capture_output=True,
            text=True,
        )
        assert proc.returncode == 0, (extra, proc.stderr[:3000])


# a floating literal: 1.5, 1., .5, 1e-3 (with an optional suffix)
FLOAT_LITERAL = r"(?<![\w.])(?:(?:\d+\.\d*|\.\d+)(?:[eE][-+]?\d+)?|\d+[eE][-+]?\d+)[fFlL]?(?![\w.])"
DOUBLE_LIBM = {
    "sin",
    "cos",
    "tan",
    "atan2",
    "atan",
    "asin",
    "acos",
    "sqrt",
    "fabs",
    "floor",
    "ceil",
    "fmod",
    "fmin",
    "fmax",
    "hypot",
    "exp",
    "log",
    "pow",
    "copysign",
    "remainder",
}


def test_float_build_computes_nothing_in_double(tmp_path):
    """No double type, direct libm call or bare floating literal in the planner's C (only the WL_*
    macros and WL_C()); the float object calls no double libm function at all."""
    src = (CSRC / "wl_plan2arc.c").read_text()
    code = re.sub(r"//[^\n]*", "", re.sub(r"/\*.*?\*/", "", src, flags=re.S))
    assert "double" not in code
    calls = re.findall(r"\b(" + "|".join(sorted(DOUBLE_LIBM)) + r")f?\s*\(", code)
    assert calls == [], calls[:5]
    lits = re.findall(FLOAT_LITERAL, re.sub(r"WL_C\([^)]*\)", "", code))
    assert lits == [], lits[:5]
    assert re.findall(FLOAT_LITERAL, "x = 1.5 + .5f * 2e3 - WL_C(0.5) + a1.b") != []  # the pattern sees literals
    cc = shutil.which("gcc") or shutil.which("cc")
    nm = shutil.which("nm")
    if not (cc and nm):
        pytest.skip("no compiler or nm")
    obj = str(tmp_path / "p2a.o")
    subprocess.run([cc, "-std=c99", "-O2", f"-I{CSRC}", "-c", str(CSRC / "wl_plan2arc.c"), "-o", obj], check=True)
    undef = subprocess.run([nm, "-u", obj], capture_output=True, text=True, check=True).stdout.split()
    assert any(s.endswith("f") and s[:-1] in DOUBLE_LIBM for s in undef), undef  # it does call float libm
    assert not DOUBLE_LIBM & set(undef), sorted(DOUBLE_LIBM & set(undef))


SANITIZED_SETS = ("asym3", "car4", "six_limited", "many")


@pytest.mark.parametrize("precision", ["float", "double"])
def test_sanitized_run(precision, tmp_path):
    """ASan + UBSan: tests/c/test_plan2arc.c with the library, 20,000 goals per admissible set
    (zero headings, goals at the start, on the x-axis and far goals included)."""
    cc = shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        pytest.skip("no compiler")
    exe = tmp_path / "test_plan2arc"
    flags = [
        *cbuild.STRICT,
        "-fsanitize=address,undefined",
        "-fno-sanitize-recover=all",
        "-g",
        "-O1",
        *_precision_flags(precision),
    ]
    r = subprocess.run(
        [
            cc,
            *flags,
            f"-I{CSRC}",
            str(ROOT / "tests" / "c" / "test_plan2arc.c"),
            *map(str, sorted(CSRC.glob("*.c"))),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr[:3000]
    for name in SANITIZED_SETS:
        x_ref, S = (0.0, INTERVAL_LISTS[name]) if name in INTERVAL_LISTS else (config(name).x_ref, config(name).S)
        args = [repr(float(x_ref)), "20000"] + [repr(float(e)) for iv in S for e in iv]
        r = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0 and r.stdout.startswith("ok"), (name, r.stdout + r.stderr[:3000])
        assert int(r.stdout.split()[1]) > 0, (name, r.stdout)


# ---------------------------------------------------------------------------
# The admissible set (Python)
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("cfg", CONFIGS)
def test_admissible_intervals_match_wheel_check(cfg):
    c = config(cfg)
    S = c.S
    # sorted, merged, closed, unbounded at both ends
    assert S[0][0] == -INF and S[-1][1] == INF
    for (a0, b0), (a1, b1) in zip(S, S[1:]):
        assert a0 <= b0 < a1 <= b1
    rng = np.random.default_rng(0)
    rho = np.concatenate([rng.uniform(-3, 3, 20000), rng.standard_cauchy(5000) * 10, [0.0, INF, -INF]])
    ends = np.array([e for iv in S for e in iv if math.isfinite(e)])
    if ends.size:
        far = np.min(np.abs(rho[:, None] - ends[None, :]), axis=1) > 1e-9
        rho = rho[far]
    expect = ref.wheels_ok(rho, c.veh, tol=0.0)
    got = np.array([rho_admissible(r, S) for r in rho])
    assert np.array_equal(expect, got)


def test_admissible_intervals_values():
    full = ((-INF, INF),)
    assert admissible_intervals([], -0.5, 0.5) == full
    assert admissible_intervals([(1.0, 0.2)], -PI / 2, PI / 2) == full  # hi - lo >= pi
    assert admissible_intervals([(1.0, 0.2)], -1.0, 2.2) == full
    assert admissible_intervals([(0.0, 0.4), (0.0, -0.4)], -0.1, 0.1) == full  # dx == 0 skipped
    # car: minimum turning radius of the rear axle centre
    S = admissible_intervals([(2.6, 0.75), (2.6, -0.75)], -0.6, 0.6)
    rmin = 0.75 + 2.6 / math.tan(0.6)
    assert len(S) == 2 and S[0][0] == -INF and S[1][1] == INF
    assert [S[0][1], S[1][0]] == pytest.approx([-rmin, rmin], rel=1e-15)
    # touching excluded intervals leave the single point between them admissible
    cot = 1.0 / math.tan(0.5)
    S = admissible_intervals([(1.0, 0.0), (1.0, 2 * cot)], -0.5, 0.5)
    assert len(S) == 3 and S[0][0] == -INF and S[2][1] == INF
    assert [S[0][1], S[1][0], S[1][1], S[2][0]] == pytest.approx([-cot, cot, cot, 3 * cot], rel=1e-15)
    assert rho_admissible(cot, S) and not rho_admissible(cot + 1e-6, S)
    # lines beyond +-pi/2 (lo < -pi/2): representatives wrap
    S = admissible_intervals([(1.0, 0.0)], -2.0, 0.3)
    veh = ref.Vehicle(0.0, [(1.0, 0.0)], -2.0, 0.3)
    rho = np.linspace(-10, 10, 20001)
    ends = np.array([e for iv in S for e in iv if math.isfinite(e)])
    rho = rho[np.min(np.abs(rho[:, None] - ends[None, :]), axis=1) > 1e-9]
    assert np.array_equal(ref.wheels_ok(rho, veh, tol=0.0), [rho_admissible(r, S) for r in rho])
    # reference point off the middle axle: three pieces, 0 not admissible
    S = config("six_offset").S
    assert len(S) == 3 and not rho_admissible(0.0, S)
    # the point-turn tests see the configurations they are meant for
    assert {"six_full", "skid", "six_limited"} <= set(POINT_TURN_CONFIGS)
    assert {"car", "car4"} <= set(NO_POINT_TURN_CONFIGS)


def test_rho_admissible_tolerance():
    S = ((-INF, -2.0), (1.0, 1.5), (4.0, INF))
    assert rho_admissible(INF, S) and rho_admissible(-INF, S)
    assert rho_admissible(INF, ()) and not rho_admissible(0.0, ())
    assert not rho_admissible(math.nan, S)
    assert rho_admissible(1.5 + 1e-10, S) and not rho_admissible(1.5 + 1e-8, S)
    assert rho_admissible(-2.0 + 1e-9, S) and not rho_admissible(-2.0 + 1e-7, S)
    assert not rho_admissible(0.0, S) and rho_admissible(1.2, S)
