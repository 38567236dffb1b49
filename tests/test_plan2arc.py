"""Tests of wlgen.plan2arc against the brute-force reference in plan2arc_reference.py.

Run with -s to see the agreement statistics of the random-goal tests.
"""

import math
import time

import numpy as np
import pytest

import plan2arc_reference as ref
from wlgen import plan2arc as p2
from wlgen.plan2arc import TwoArc, admissible_intervals, plan_2arc, rho_admissible

PI = math.pi
REL = 1e-4  # cost agreement, relative ...
ABS = 1e-9  # ... or absolute
POS_TOL = 1e-6  # m, goal reached
ANG_TOL = 1e-6  # rad
RECHECK = 1e-6  # relative cost difference above which a goal is re-searched densely
STEER_TOL = 1e-8  # rad: slack on the steer limits when checking a returned rho
N_RANDOM = 10_000

SIX = [(0.5, 0.35), (0.5, -0.35), (0.0, 0.4), (0.0, -0.4), (-0.5, 0.35), (-0.5, -0.35)]

# name: (x_ref, steered wheels (x, y) in the body frame, lo, hi)
CONFIGS = {
    # All six wheels steered, limits [-pi/2, pi/2]: every line reachable, S = R.  The
    # middle wheels sit on the reference line (dx = 0) and are skipped anyway.
    "six_full": (0.0, SIX, -PI / 2, PI / 2),
    "car": (0.0, [(2.6, 0.75), (2.6, -0.75)], -0.6, 0.6),
    "asym": (-0.3, [(0.4, 0.3), (0.4, -0.25)], -0.35, 0.5),
    "skid": (0.0, [], -0.5, 0.5),
    # Extra: six steered wheels with narrower, asymmetric limits: S has three pieces, one
    # of them a small interval around 0 (point turns admissible).
    "six_limited": (0.0, SIX, -1.0, 1.2),
}
EXTRA_CONFIGS = {
    # Reference point off the middle axle: all six wheels constrain, S has three pieces
    # and 0 is not admissible.
    "six_offset": (0.1, SIX, -1.0, 1.2),
}
ALL_CONFIGS = {**CONFIGS, **EXTRA_CONFIGS}


def vehicle(name):
    x_ref, wheels, lo, hi = ALL_CONFIGS[name]
    veh = ref.Vehicle(x_ref, wheels, lo, hi)
    return veh, admissible_intervals(veh.wheels, lo, hi)


def angle_diff(a, b):
    return abs(math.remainder(a - b, 2 * PI))


def check_solution(sol, goal, veh, S):
    """Independent checks of a returned pair; returns a list of problems (empty: fine)."""
    x, y, H = goal
    bad = []
    for th, L, rho in ((sol.theta1, sol.L1, sol.rho1), (sol.theta2, sol.L2, sol.rho2)):
        if not abs(th) <= PI:
            bad.append(f"theta {th} outside [-pi, pi]")
        if th == 0.0:
            if not math.isinf(rho):
                bad.append(f"straight arc with rho {rho}")
        elif math.isfinite(rho):
            if abs(rho * th - L) > 1e-9 * (1.0 + abs(L)):
                bad.append(f"L {L} != rho * theta {rho * th}")
        if not rho_admissible(rho, S):
            bad.append(f"rho {rho} not in S")
        if math.isfinite(rho) and not ref.wheels_ok(np.array([rho]), veh, tol=STEER_TOL)[0]:
            bad.append(f"rho {rho}: a wheel is beyond its steer limits")
    px, py, ph = ref.origin_pose_after([(sol.theta1, sol.L1), (sol.theta2, sol.L2)], veh.x_ref)
    if math.hypot(px - x, py - y) > POS_TOL or angle_diff(ph, H) > ANG_TOL:
        bad.append(f"reaches ({px}, {py}, {ph}) not the goal")
    c = abs(sol.L1) + abs(sol.L2) + abs(abs(sol.L1) - abs(sol.L2))
    if abs(c - sol.cost) > 1e-12 * (1.0 + c):
        bad.append(f"cost {sol.cost} != {c}")
    return bad


def close(a, b):
    return abs(a - b) <= max(ABS, REL * max(abs(a), abs(b)))


def agree(goals, veh, S, label):
    """Plan every goal, check it, compare with the reference; returns statistics.

    Goals where the coarse reference disagrees are re-searched densely (200k samples
    per branch); a remaining feasibility disagreement is excused only when the verdict
    flips with the steer limits moved by 1e-6 rad (optimum on a feasibility boundary).
    """
    goals = np.asarray(goals, dtype=float)
    t0 = time.perf_counter()
    sols = [plan_2arc(g[0], g[1], g[2], veh.x_ref, S) for g in goals]
    t_plan = time.perf_counter() - t0
    problems = []
    for g, s in zip(goals, sols):
        if s is not None:
            for b in check_solution(s, tuple(g), veh, S):
                problems.append((tuple(g), b))
    pc = np.array([s.cost if s is not None else np.inf for s in sols])
    t0 = time.perf_counter()
    rc, _, _ = ref.reference_costs(goals, veh)
    n_dense = 0
    # re-search densely wherever the coarse reference is off by more than RECHECK (much
    # tighter than REL, so that the reported error is the planner's, not the coarse grid's)
    suspect = np.array([not _agrees(a, b, RECHECK) for a, b in zip(pc, rc)], dtype=bool)
    if suspect.any():
        ids = np.nonzero(suspect)[0]
        n_dense = ids.size
        dc, _, _ = ref.reference_costs(goals[ids], veh, n=200_001, k=8, z=12, batch=4, n_valley=40_001)
        rc[ids] = np.minimum(rc[ids], dc)
    t_ref = time.perf_counter() - t0
    both = np.isfinite(pc) & np.isfinite(rc)
    rel = np.abs(pc[both] - rc[both]) / np.maximum(np.maximum(pc[both], rc[both]), ABS / REL)
    signed = (pc[both] - rc[both]) / np.maximum(np.maximum(pc[both], rc[both]), ABS / REL)
    cost_bad = [i for i in np.nonzero(both)[0] if not close(pc[i], rc[i])]
    feas_bad, borderline = [], []
    for i in np.nonzero(np.isfinite(pc) != np.isfinite(rc))[0]:
        g = goals[i]
        lo_c, _, _ = ref.reference_costs(g[None, :], veh.widened(-1e-6), n=200_001, k=8, batch=1, n_valley=40_001)
        hi_c, _, _ = ref.reference_costs(g[None, :], veh.widened(+1e-6), n=200_001, k=8, batch=1, n_valley=40_001)
        if np.isfinite(hi_c[0]) and not np.isfinite(lo_c[0]):
            borderline.append(i)
        else:
            feas_bad.append(i)
    stats = dict(
        label=label,
        goals=len(goals),
        feasible_planner=int(np.isfinite(pc).sum()),
        feasible_reference=int(np.isfinite(rc).sum()),
        max_rel_cost_err=float(rel.max()) if rel.size else 0.0,
        max_planner_worse=float(signed.max()) if signed.size else 0.0,
        max_planner_better=float(-signed.min()) if signed.size else 0.0,
        dense_rechecks=int(n_dense),
        cost_disagreements=len(cost_bad),
        feasibility_disagreements=len(feas_bad),
        borderline_excused=len(borderline),
        solution_problems=len(problems),
        t_planner_ms_per_goal=1e3 * t_plan / max(len(goals), 1),
        t_reference_s=t_ref,
    )
    print("\n" + " ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}" for k, v in stats.items()))
    details = dict(
        problems=problems[:5],
        cost_bad=[(tuple(goals[i]), pc[i], rc[i]) for i in cost_bad[:5]],
        feas_bad=[(tuple(goals[i]), pc[i], rc[i]) for i in feas_bad[:5]],
    )
    return stats, details


def _agrees(a, b, rel=REL):
    if math.isinf(a) or math.isinf(b):
        return math.isinf(a) and math.isinf(b)
    return abs(a - b) <= max(ABS, rel * max(abs(a), abs(b)))


def assert_agree(stats, details):
    assert stats["solution_problems"] == 0, details["problems"]
    assert stats["cost_disagreements"] == 0, details["cost_bad"]
    assert stats["feasibility_disagreements"] == 0, details["feas_bad"]


def random_goals(seed, n, span=5.0):
    rng = np.random.default_rng(seed)
    return np.column_stack([
        rng.uniform(-span, span, n),
        rng.uniform(-span, span, n),
        rng.uniform(-2 * PI, 2 * PI, n),  # any heading (wrapping exercised)
    ])


# ---------------------------------------------------------------------------
# Random goals: the main agreement test
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(CONFIGS))
def test_random_goals_match_reference(name):
    veh, S = vehicle(name)
    stats, details = agree(random_goals(1234 + len(name), N_RANDOM), veh, S, name)
    assert_agree(stats, details)
    assert stats["max_rel_cost_err"] <= REL


def test_random_goals_offset_reference_point():
    veh, S = vehicle("six_offset")
    assert len(S) == 3 and not rho_admissible(0.0, S)
    stats, details = agree(random_goals(99, 2000), veh, S, "six_offset")
    assert_agree(stats, details)


@pytest.mark.parametrize("name", list(ALL_CONFIGS))
def test_random_far_goals(name):
    """|x|, |y| <= 1 km: the goal must still be reached within 1e-6 m."""
    veh, S = vehicle(name)
    stats, details = agree(random_goals(31, 1000, span=1e3), veh, S, name + "/far")
    assert_agree(stats, details)


@pytest.mark.parametrize("name", list(ALL_CONFIGS))
def test_random_small_headings(name):
    """Headings near the singular H = 0 (|H| log-uniform in [1e-10, 1e-1]), random positions."""
    veh, S = vehicle(name)
    rng = np.random.default_rng(41)
    n = 300
    goals = random_goals(41, n)
    goals[:, 2] = rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-10, -1, n) + rng.choice([0, 2 * PI], n)
    stats, details = agree(goals, veh, S, name + "/small-H")
    assert_agree(stats, details)


@pytest.mark.parametrize("name", list(ALL_CONFIGS))
def test_random_goals_near_reference_line_and_small_headings(name):
    """Goals of R on / near the reference line and headings near the singular H = 0."""
    veh, S = vehicle(name)
    rng = np.random.default_rng(7)
    n = 60
    y = rng.uniform(-5, 5, n)
    xr = veh.x_ref
    goals = []
    for i in range(n):
        H = [1e-9, -1e-7, 1e-5, -1e-3, 0.02, PI, -PI, PI - 1e-9, 2.5][i % 9]
        # origin goal such that R's goal lies on the start reference line (+ tiny offset)
        dx = [0.0, 1e-9, -1e-6][i % 3]
        goals.append((xr - xr * math.cos(H) + dx, y[i] - xr * math.sin(H), H))
    stats, details = agree(goals, veh, S, name + "/refline")
    assert_agree(stats, details)


# ---------------------------------------------------------------------------
# H == 0 (singular) goals against the dedicated reference search
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(ALL_CONFIGS))
def test_zero_heading_goals(name):
    veh, S = vehicle(name)
    rng = np.random.default_rng(11)
    goals = [(float(a), float(b), float(h)) for a, b, h in
             zip(rng.uniform(-5, 5, 24), rng.uniform(-5, 5, 24), rng.choice([0.0, 2 * PI, -2 * PI, 4 * PI, 1e-12], 24))]
    xr = veh.x_ref
    goals += [(3.0, 0.0, 0.0), (-3.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, -2.5, 0.0), (1e-6, 0.0, 0.0),
              (0.0, 1e-6, 0.0), (1e-6, 1e-6, 0.0), (1e3, 0.0, 0.0), (0.0, 1e3, 0.0), (700.0, -700.0, 0.0),
              (0.0, 0.0, 0.0), (1e-9, 3.0, 0.0), (4.0, 1e-9, 0.0)]
    for g in goals:
        sol = plan_2arc(*g, xr, S)
        px, py = ref.goal_of_R(g[0], g[1], g[2], xr)
        rc, _ = ref.reference_cost_h0(px, py, veh, n=60001)
        if sol is None:
            assert math.isinf(rc), (g, rc)
            continue
        assert check_solution(sol, g, veh, S) == [], (g, sol)
        assert close(sol.cost, rc), (g, sol.cost, rc)


# ---------------------------------------------------------------------------
# Explicit edge cases
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(ALL_CONFIGS))
def test_goal_at_start_is_empty(name):
    veh, S = vehicle(name)
    for H in (0.0, 2 * PI, -2 * PI):
        sol = plan_2arc(0.0, 0.0, H, veh.x_ref, S)
        assert sol == TwoArc(0.0, 0.0, math.inf, 0.0, 0.0, math.inf, 0.0)


@pytest.mark.parametrize("name", list(ALL_CONFIGS))
@pytest.mark.parametrize("d", [3.0, -3.0, 1e-6, -1e-6, 1e3, -1e3])
def test_straight_ahead_and_behind(name, d):
    veh, S = vehicle(name)
    sol = plan_2arc(d, 0.0, 0.0, veh.x_ref, S)
    assert sol.theta1 == 0.0 and sol.theta2 == 0.0
    assert sol.L1 == sol.L2 == d / 2 and math.isinf(sol.rho1) and math.isinf(sol.rho2)
    assert sol.cost == pytest.approx(abs(d), rel=1e-15)
    assert check_solution(sol, (d, 0.0, 0.0), veh, S) == []


def test_pure_heading_change_point_turns():
    for name in ("skid", "six_full", "six_limited"):  # 0 in S, x_ref = 0
        veh, S = vehicle(name)
        assert rho_admissible(0.0, S)
        for H in (0.3, -1.0, 2.0, PI, -PI, 3 * PI, 1e-9):
            sol = plan_2arc(0.0, 0.0, H, veh.x_ref, S)
            assert sol is not None and sol.cost == 0.0 and sol.L1 == 0.0 and sol.L2 == 0.0
            assert check_solution(sol, (0.0, 0.0, H), veh, S) == []


def test_pure_heading_change_without_point_turns():
    # car about its rear axle: impossible with two arcs (and for the reference)
    veh, S = vehicle("car")
    for H in (0.3, -1.0, 2.0, PI):
        assert plan_2arc(0.0, 0.0, H, 0.0, S) is None
        rc, _, _ = ref.reference_costs(np.array([[0.0, 0.0, H]]), veh, n=200_001, batch=1)
        assert math.isinf(rc[0])
    # asym / six_offset: R is off the origin, so the origin's pure rotation moves R
    for name in ("asym", "six_offset"):
        veh, S = vehicle(name)
        goals = [(0.0, 0.0, H) for H in (0.3, -1.0, 2.0, PI, -PI, -2.9, 1e-3)]
        stats, details = agree(goals, veh, S, name + "/turn")
        assert_agree(stats, details)


@pytest.mark.parametrize("name", list(ALL_CONFIGS))
def test_heading_plus_minus_pi_same_pose(name):
    veh, S = vehicle(name)
    rng = np.random.default_rng(5)
    for x, y in rng.uniform(-5, 5, (40, 2)):
        a = plan_2arc(x, y, PI, veh.x_ref, S)
        b = plan_2arc(x, y, -PI, veh.x_ref, S)
        c = plan_2arc(x, y, 3 * PI, veh.x_ref, S)
        assert a == b == c
        if a is not None:
            assert check_solution(a, (x, y, PI), veh, S) == []
            assert check_solution(a, (x, y, -PI), veh, S) == []


@pytest.mark.parametrize("name", list(ALL_CONFIGS))
def test_tiny_and_far_goals(name):
    veh, S = vehicle(name)
    goals = [(1e-6, 0.0, 0.3), (0.0, 1e-6, -0.3), (1e-6, -1e-6, 2.0), (-1e-6, 1e-6, PI), (1e-6, 1e-6, 1e-6),
             (1e3, 300.0, 1.0), (-800.0, 600.0, -2.5), (1e3, 1e3, PI), (-1e3, 1.0, 0.1), (3.0, -1e3, -1.5)]
    stats, details = agree(goals, veh, S, name + "/tiny-far")
    assert_agree(stats, details)


def test_single_arc_goals_are_split_evenly():
    # goal on a circle through the start: the optimum splits that arc in two equal halves
    S = admissible_intervals([(2.6, 0.75), (2.6, -0.75)], -0.6, 0.6)
    for rho, th in ((5.0, 1.0), (-6.0, 2.5), (4.6, -PI), (20.0, 0.01)):
        x, y = rho * math.sin(th), rho * (1 - math.cos(th))
        sol = plan_2arc(x, y, th, 0.0, S)
        assert sol.rho1 == pytest.approx(rho, rel=1e-9) and sol.rho2 == pytest.approx(rho, rel=1e-9)
        # (a half turn can be run either way round: theta = +-pi give the same displacement)
        assert abs(sol.theta1) == pytest.approx(abs(th) / 2, abs=1e-9)
        assert sol.theta1 == pytest.approx(sol.theta2, abs=1e-9)
        assert sol.cost == pytest.approx(abs(rho * th), rel=1e-9)


def test_s_curve_lateral_shift():
    # car lateral shift by 1 m: two half turns, radii 5.05 and 4.55 (nearest point of S n (S + D) to D/2)
    S = admissible_intervals([(2.6, 0.75), (2.6, -0.75)], -0.6, 0.6)
    rmin = S[0][1]
    sol = plan_2arc(0.0, 1.0, 0.0, 0.0, S)
    assert abs(sol.theta1) == PI and sol.theta2 == -sol.theta1
    assert sorted([abs(sol.rho1), abs(sol.rho2)]) == pytest.approx([-rmin, -rmin + 0.5], rel=1e-12)
    assert sol.cost == pytest.approx(2 * PI * (-rmin + 0.5), rel=1e-12)
    # unconstrained: radii +-1/4
    sol = plan_2arc(0.0, 1.0, 0.0, 0.0, ((-math.inf, math.inf),))
    assert sol.cost == pytest.approx(PI / 2, rel=1e-12)


def test_non_finite_input_raises():
    S = ((-math.inf, math.inf),)
    for args in ((math.nan, 0, 0, 0), (0, math.inf, 0, 0), (0, 0, -math.inf, 0), (0, 0, 0, math.nan)):
        with pytest.raises(ValueError):
            plan_2arc(*args, S)
    with pytest.raises(ValueError):
        plan_2arc(1, 0, 0, 0, ((0.0, math.nan),))
    with pytest.raises(ValueError):
        admissible_intervals([(1.0, math.inf)], -0.5, 0.5)
    with pytest.raises(ValueError):
        admissible_intervals([(1.0, 0.0)], 0.1, 0.5)


@pytest.mark.parametrize("kind", ["many", "bounded"])
def test_arbitrary_interval_lists(kind):
    """Any closed S works, also one without a neighbourhood of infinity (straight arcs
    stay admissible): valid solutions, never worse than a dense brute force."""
    if kind == "many":  # the maximum number of intervals, all bounded (E = MAX_ENDPOINTS)
        S = tuple((-8.0 + i, -8.0 + i + 0.3 + 0.02 * i) for i in range(p2.MAX_INTERVALS))
    else:
        S = ((-3.0, -2.0), (0.5, 0.5), (1.0, 2.0))
    assert len({e for iv in S for e in iv if math.isfinite(e)}) <= p2.MAX_ENDPOINTS
    skid = ref.Vehicle(0.0, [], -0.5, 0.5)  # no wheels: S is applied by in_S below
    lo_ = np.array([a for a, _ in S])
    hi_ = np.array([b for _, b in S])

    def in_S(rho):
        rho = np.asarray(rho)
        fin = np.isfinite(rho)
        r = np.where(fin, rho, 0.0)
        return ~fin | np.any((r[..., None] >= lo_ - 1e-9) & (r[..., None] <= hi_ + 1e-9), axis=-1)

    n_feasible = 0
    for g in random_goals(21, 30):
        sol = plan_2arc(*g, 0.0, S)
        Hm = float(ref.wrap_pi(g[2]))
        best = math.inf
        for T, lo, hi in ref._branches(np.array([Hm])):
            th1 = np.linspace(lo[0], hi[0], 100_001)
            th1 = np.concatenate([th1, [0.0, T[0]]])  # straight arc 1 / arc 2
            th1 = th1[(th1 >= lo[0]) & (th1 <= hi[0])]
            c, L1, L2 = ref.family_cost(th1, T[0], *ref.goal_of_R(g[0], g[1], g[2], 0.0), skid)
            th2 = T[0] - th1
            with np.errstate(divide="ignore", invalid="ignore"):
                r1 = np.where(th1 == 0.0, np.inf, L1 / th1)
                r2 = np.where(th2 == 0.0, np.inf, L2 / th2)
            c = np.where(in_S(r1) & in_S(r2), c, np.inf)
            best = min(best, float(c.min()))
        if sol is None:
            assert math.isinf(best), (g, best)
            continue
        n_feasible += 1
        assert check_solution(sol, tuple(g), skid, S) == [], (g, sol)
        assert sol.cost <= best * (1 + REL) + ABS, (g, sol.cost, best)
    assert n_feasible > 0


def test_deterministic():
    veh, S = vehicle("six_limited")
    for g in random_goals(3, 50):
        assert plan_2arc(*g, veh.x_ref, S) == plan_2arc(*g, veh.x_ref, S)


# ---------------------------------------------------------------------------
# Fixed worst-case work
# ---------------------------------------------------------------------------


def test_work_is_bounded(monkeypatch):
    """Count point evaluations and stationary-point steps; they never exceed the documented bound."""
    counts = {"eval": 0, "g": 0}
    orig_eval, orig_g = p2._eval, p2._stationary_G

    def count_eval(br, beta):
        counts["eval"] += 1
        return orig_eval(br, beta)

    def count_g(w, c, sc):
        counts["g"] += 1
        return orig_g(w, c, sc)

    monkeypatch.setattr(p2, "_eval", count_eval)
    monkeypatch.setattr(p2, "_stationary_G", count_g)
    worst = 0
    for name in ALL_CONFIGS:
        veh, S = vehicle(name)
        n_end = sum(math.isfinite(a) for a, _ in S) + sum(math.isfinite(b) for _, b in S)
        nb = 8 + 2 * n_end
        # 2 branches x 2 halves; per half: nb breakpoints, nb - 1 pieces (midpoint, two ends,
        # N_BISECT bisection steps, one crossing, nudges of both ends); 2 stationary
        # bisections per branch
        bound_eval = 4 * (nb + (nb - 1) * (p2.N_BISECT + 4 + 2 * len(p2.NUDGES)))
        bound_g = 2 * 2 * (p2.N_BISECT + 2)
        assert nb <= p2.MAX_BREAKPOINTS
        for g in random_goals(17, 300):
            counts["eval"] = counts["g"] = 0
            plan_2arc(*g, veh.x_ref, S)
            assert counts["eval"] <= bound_eval and counts["g"] <= bound_g
            worst = max(worst, counts["eval"])
    print(f"\nmax point evaluations per call: {worst}")


# ---------------------------------------------------------------------------
# The admissible set
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(ALL_CONFIGS))
def test_admissible_intervals_match_wheel_check(name):
    veh, S = vehicle(name)
    # sorted, merged, closed, unbounded at both ends
    assert S[0][0] == -math.inf and S[-1][1] == math.inf
    for (a0, b0), (a1, b1) in zip(S, S[1:]):
        assert a0 <= b0 < a1 <= b1
    rng = np.random.default_rng(0)
    rho = np.concatenate([rng.uniform(-3, 3, 20000), rng.standard_cauchy(5000) * 10, [0.0, math.inf, -math.inf]])
    ends = np.array([e for iv in S for e in iv if math.isfinite(e)])
    if ends.size:
        far = np.min(np.abs(rho[:, None] - ends[None, :]), axis=1) > 1e-9
        rho = rho[far]
    expect = ref.wheels_ok(rho, veh, tol=0.0)
    got = np.array([rho_admissible(r, S) for r in rho])
    assert np.array_equal(expect, got)


def test_admissible_intervals_values():
    full = ((-math.inf, math.inf),)
    assert admissible_intervals([], -0.5, 0.5) == full
    assert admissible_intervals([(1.0, 0.2)], -PI / 2, PI / 2) == full  # hi - lo >= pi
    assert admissible_intervals([(1.0, 0.2)], -1.0, 2.2) == full
    assert admissible_intervals([(0.0, 0.4), (0.0, -0.4)], -0.1, 0.1) == full  # dx == 0 skipped
    # car: minimum turning radius of the rear axle centre
    S = admissible_intervals([(2.6, 0.75), (2.6, -0.75)], -0.6, 0.6)
    rmin = 0.75 + 2.6 / math.tan(0.6)
    assert len(S) == 2 and S[0][0] == -math.inf and S[1][1] == math.inf
    assert [S[0][1], S[1][0]] == pytest.approx([-rmin, rmin], rel=1e-15)
    # touching excluded intervals leave the single point between them admissible
    cot = 1.0 / math.tan(0.5)
    S = admissible_intervals([(1.0, 0.0), (1.0, 2 * cot)], -0.5, 0.5)
    assert len(S) == 3 and S[0][0] == -math.inf and S[2][1] == math.inf
    assert [S[0][1], S[1][0], S[1][1], S[2][0]] == pytest.approx([-cot, cot, cot, 3 * cot], rel=1e-15)
    assert rho_admissible(cot, S) and not rho_admissible(cot + 1e-6, S)
    # lines beyond +-pi/2 (lo < -pi/2): representatives wrap
    S = admissible_intervals([(1.0, 0.0)], -2.0, 0.3)
    veh = ref.Vehicle(0.0, [(1.0, 0.0)], -2.0, 0.3)
    rho = np.linspace(-10, 10, 20001)
    ends = np.array([e for iv in S for e in iv if math.isfinite(e)])
    rho = rho[np.min(np.abs(rho[:, None] - ends[None, :]), axis=1) > 1e-9]
    assert np.array_equal(ref.wheels_ok(rho, veh, tol=0.0), [rho_admissible(r, S) for r in rho])


def test_rho_admissible_tolerance():
    S = ((-math.inf, -2.0), (1.0, 1.5), (4.0, math.inf))
    assert rho_admissible(math.inf, S) and rho_admissible(-math.inf, S)
    assert rho_admissible(math.inf, ()) and not rho_admissible(0.0, ())
    assert not rho_admissible(math.nan, S)
    assert rho_admissible(1.5 + 1e-10, S) and not rho_admissible(1.5 + 1e-8, S)
    assert rho_admissible(-2.0 + 1e-9, S) and not rho_admissible(-2.0 + 1e-7, S)
    assert not rho_admissible(0.0, S) and rho_admissible(1.2, S)
