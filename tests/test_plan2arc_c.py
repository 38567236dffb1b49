"""The emitted C 2-arc planner (templates/plan2arc.c.jinja) against the Python planner.

The C's static {name}_plan2arc is reached through a tiny extra translation unit
that #includes the generated vehicle source.  Float build: same feasibility
verdict as wlgen.plan2arc (up to goals on a feasibility boundary, see
_borderline), the C arcs composed independently in SE(2) (double) reach the
goal, both ICRs are steerable, and the cost is within 1e-4 relative of the
Python planner's (which equals the dense reference, tests/test_plan2arc.py).
Double build: cost within 1e-9 of the Python planner.

Run with -s to see the agreement statistics.
"""

import ctypes
import math
import subprocess
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

import plan2arc_reference as ref
from conftest import VEHICLES, vehicle
from wlgen import emit_c
from wlgen.cbackend import build_shared
from wlgen.model import parse_vehicle
from wlgen.plan2arc import admissible_intervals, plan_2arc

PI = math.pi
N_RANDOM = 10_000
POS_TOL = 1e-4  # m (plus float rounding of far goals, see _reach_tol)
ANG_TOL = 1e-4  # rad
REL = 1e-4  # float cost vs Python, relative ...
ABS = 1e-7  # ... or absolute (m)
DOUBLE_REL = 1e-9
# The float C's slack at a finite endpoint of S (RHO_TOL_ABS + RHO_TOL_REL |e| in the template).
F_RHO_ABS, F_RHO_REL = 1e-7, 1e-6
STEER_TOL = 1e-6  # rad: slack on the steer limits when checking a returned rho (the vehicle C's LIMIT_EPS)

# Helper configurations beyond vehicles/: narrow asymmetric limits on a six-wheeler (S has a
# small piece around 0 and three pieces in all) and a reference point off the steered axles.
EXTRA = {
    "six_limited": """
name: six_limited
wheel_diameter: 0.2
axles:
  - {x: 0.5, steered: true, wheels: [0.35, -0.35]}
  - {x: 0.0, wheels: [0.4, -0.4]}
  - {x: -0.5, steered: true, wheels: [0.35, -0.35]}
limits: {steer: [-1.0, 1.2]}
""",
    "six_offset": """
name: six_offset
wheel_diameter: 0.2
axles:
  - {x: 0.5, steered: true, wheels: [0.35, -0.35]}
  - {x: 0.1, wheels: [0.4, -0.4]}
  - {x: -0.5, steered: true, wheels: [0.35, -0.35]}
limits: {steer: [-1.0, 1.2]}
""",
}

WRAPPER = r"""
static long p2a_n_eval, p2a_n_stat; /* work counters (test only) */
#define {U}_P2A_COUNT_EVAL() (p2a_n_eval++)
#define {U}_P2A_COUNT_STAT() (p2a_n_stat++)
#include "{name}_vehicle.inc"
void p2a_test_work(int n, const double *in, long *count, long *bound);
void p2a_test_work(int n, const double *in, long *count, long *bound)
{{
    int i;
    bound[0] = {U}_P2A_MAX_EVAL;
    bound[1] = {U}_P2A_MAX_STAT;
    for (i = 0; i < n; i++) {{
        wl_real_t arcs[4], cost;
        p2a_n_eval = p2a_n_stat = 0;
        (void){name}_plan2arc((wl_real_t)in[3 * i], (wl_real_t)in[3 * i + 1], (wl_real_t)in[3 * i + 2], arcs, &cost);
        count[2 * i] = p2a_n_eval;
        count[2 * i + 1] = p2a_n_stat;
    }}
}}
int p2a_test_batch(int n, const double *in, double *out, int *status);
int p2a_test_batch(int n, const double *in, double *out, int *status)
{{
    int i, k;
    for (i = 0; i < n; i++) {{
        wl_real_t arcs[4], cost;
        status[i] = (int){name}_plan2arc((wl_real_t)in[3 * i], (wl_real_t)in[3 * i + 1], (wl_real_t)in[3 * i + 2],
            arcs, &cost);
        for (k = 0; k < 4; k++) {{
            out[5 * i + k] = (double)arcs[k];
        }}
        out[5 * i + 4] = (double)cost;
    }}
    return n;
}}
"""

STRICT = ("-std=c99 -Wall -Wextra -Werror -pedantic -Wconversion -Wdouble-promotion -Wshadow "
          "-Wstrict-prototypes -Wmissing-prototypes -Wcast-qual -Wundef -Wvla").split()

_CACHE = {}


def get_vehicle(name):
    if name in EXTRA:
        return parse_vehicle(EXTRA[name].encode(), f"{name}.yaml")
    return vehicle(name)


def intervals_of(v):
    wheels = [(w.x - v.x_ref, w.y) for w in v.wheels if w.steered]
    return admissible_intervals(wheels, *v.limits.steer)


def ref_vehicle(v):
    return ref.Vehicle(v.x_ref, [(w.x, w.y) for w in v.wheels if w.steered], *v.limits.steer)


class Planner:
    """The emitted C planner of one vehicle, float or double."""

    def __init__(self, name, double):
        v = get_vehicle(name)
        files = emit_c.generate(v)
        src = files.pop(f"{v.name}.c")
        assert f"static wl_status_t {v.name}_plan2arc(" in src
        files = {k: t for k, t in files.items() if not k.endswith(".c")}
        files[f"{v.name}_vehicle.inc"] = src
        lib = ctypes.CDLL(str(build_shared(files, double=double,
                                           extra_sources={"p2a_test.c": WRAPPER.format(name=v.name, U=v.name.upper())})))
        self.fn = lib.p2a_test_batch
        self.fn.restype = ctypes.c_int
        self.fn.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_double),
                            ctypes.POINTER(ctypes.c_int)]
        self.work = lib.p2a_test_work
        self.work.restype = None
        self.work.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_long),
                              ctypes.POINTER(ctypes.c_long)]
        self.files = files
        self.src = src
        self.vehicle = v

    def __call__(self, goals):
        g = np.ascontiguousarray(np.asarray(goals, dtype=float).reshape(-1, 3))
        n = g.shape[0]
        out = np.zeros((n, 5))
        st = np.zeros(n, dtype=np.intc)
        self.fn(n, g.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), st.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        return st, out


def planner(name, double=False):
    key = (name, double)
    if key not in _CACHE:
        _CACHE[key] = Planner(name, double)
    return _CACHE[key]


def random_goals(seed, n, span=5.0):
    rng = np.random.default_rng(seed)
    g = np.column_stack([rng.uniform(-span, span, n), rng.uniform(-span, span, n), rng.uniform(-2 * PI, 2 * PI, n)])
    return g.astype(np.float32).astype(float)  # what the float C sees: compare on the same goals


def python_plans(goals, v, S):
    return [plan_2arc(g[0], g[1], g[2], v.x_ref, S) for g in goals]


def _moved(S, sign):
    """S with every finite endpoint moved outward (sign=+1) or inward (-1) by twice the float slack."""
    out = []
    for a, b in S:
        da = 2 * (F_RHO_ABS + F_RHO_REL * abs(a)) if math.isfinite(a) else 0.0
        db = 2 * (F_RHO_ABS + F_RHO_REL * abs(b)) if math.isfinite(b) else 0.0
        a2, b2 = a - sign * da, b + sign * db
        if a2 <= b2:
            out.append((a2, b2))
    return tuple(out)


def _borderline(g, v, S):
    """The verdict flips when S's endpoints move by twice the float C's slack: an optimum on a
    feasibility boundary (the C accepts rho within its slack of an endpoint)."""
    wide = plan_2arc(g[0], g[1], g[2], v.x_ref, _moved(S, +1))
    narrow = plan_2arc(g[0], g[1], g[2], v.x_ref, _moved(S, -1))
    return (wide is None) != (narrow is None)


def _reach_tol(g, cost):
    # float: the goal itself is only known to an ulp; arcs of length L carry ~eps L
    return POS_TOL + 4e-7 * (abs(g[0]) + abs(g[1]) + cost)


def check_c_solution(arcs, g, v, rveh, tol_pos=None):
    """Independent checks of one C result (theta1, L1, theta2, L2): a list of problems."""
    th1, L1, th2, L2 = arcs
    bad = []
    for th, L in ((th1, L1), (th2, L2)):
        if not abs(th) <= PI + 1e-6:
            bad.append(f"theta {th} outside [-pi, pi]")
        if th != 0.0:
            rho = L / th
            if not ref.wheels_ok(np.array([rho]), rveh, tol=STEER_TOL)[0]:
                bad.append(f"rho {rho}: a wheel is beyond its steer limits")
    px, py, ph = ref.origin_pose_after([(th1, L1), (th2, L2)], v.x_ref)
    tp = tol_pos if tol_pos is not None else _reach_tol(g, abs(L1) + abs(L2))
    if math.hypot(px - g[0], py - g[1]) > tp or abs(math.remainder(ph - g[2], 2 * PI)) > ANG_TOL:
        bad.append(f"reaches ({px}, {py}, {ph}) not the goal")
    return bad


def compare(name, goals, label, double=False):
    """C vs Python on every goal; returns statistics and the first few problems."""
    v = get_vehicle(name)
    S = intervals_of(v)
    rveh = ref_vehicle(v)
    goals = np.asarray(goals, dtype=float)
    plan = planner(name, double)
    t0 = time.perf_counter()
    st, out = plan(goals)
    t_c = time.perf_counter() - t0
    sols = python_plans(goals, v, S)
    stats = dict(label=label, goals=len(goals), feasible_c=int((st == 0).sum()),
                 feasible_py=sum(s is not None for s in sols), max_rel_cost=0.0, max_c_better=0.0,
                 max_pos_err=0.0, max_ang_err=0.0, borderline=0, c_us_per_goal=1e6 * t_c / max(len(goals), 1))
    problems = []
    for i, (g, s) in enumerate(zip(goals, sols)):
        if st[i] not in (0, 4):
            problems.append((tuple(g), f"status {st[i]}"))
            continue
        if (st[i] == 0) != (s is not None):
            if double or not _borderline(g, v, S):
                problems.append((tuple(g), f"feasibility: C status {st[i]}, Python {s}"))
            else:
                stats["borderline"] += 1
            continue
        if st[i] != 0:
            if np.any(out[i] != 0.0):
                problems.append((tuple(g), "outputs not zeroed on failure"))
            continue
        arcs = out[i, :4]
        c = out[i, 4]
        for b in check_c_solution(arcs, g, v, rveh):
            problems.append((tuple(g), b))
        px, py, ph = ref.origin_pose_after([(arcs[0], arcs[1]), (arcs[2], arcs[3])], v.x_ref)
        stats["max_pos_err"] = max(stats["max_pos_err"], math.hypot(px - g[0], py - g[1]))
        stats["max_ang_err"] = max(stats["max_ang_err"], abs(math.remainder(ph - g[2], 2 * PI)))
        cc = abs(arcs[1]) + abs(arcs[3]) + abs(abs(arcs[1]) - abs(arcs[3]))
        if abs(cc - c) > 1e-6 * (1 + c):
            problems.append((tuple(g), f"cost {c} != {cc}"))
        rel = abs(c - s.cost) / max(c, s.cost, ABS / REL)
        stats["max_rel_cost"] = max(stats["max_rel_cost"], rel)
        stats["max_c_better"] = max(stats["max_c_better"], (s.cost - c) / max(c, s.cost, ABS / REL))
        if rel > (DOUBLE_REL if double else REL):
            problems.append((tuple(g), f"cost C {c} vs Python {s.cost}"))
    print("\n" + " ".join(f"{k}={val:.3g}" if isinstance(val, float) else f"{k}={val}" for k, val in stats.items()))
    return stats, problems


ALL = list(VEHICLES) + list(EXTRA)


@pytest.mark.parametrize("name", ALL)
def test_random_goals_float(name):
    n = N_RANDOM if name in VEHICLES else 3000
    stats, problems = compare(name, random_goals(2024 + len(name), n), name)
    assert problems == [], problems[:5]
    assert stats["borderline"] <= max(2, n // 2000), stats


@pytest.mark.parametrize("name", ALL)
def test_random_goals_double(name):
    stats, problems = compare(name, random_goals(77 + len(name), 1500), name + "/double", double=True)
    assert problems == [], problems[:5]
    assert stats["max_rel_cost"] <= DOUBLE_REL


@pytest.mark.parametrize("name", ALL)
def test_small_headings_and_reference_line(name):
    """Headings near the singular H = 0 and goals of R on the reference line (float)."""
    v = get_vehicle(name)
    rng = np.random.default_rng(5)
    n = 200
    goals = random_goals(9, n)
    # |H| log-uniform in [1e-7, 1e-1]: the float C plans |H| <= 1e-5 as H = 0 (heading error <= 1e-5,
    # within ANG_TOL), the Python planner does not (its snap is 1e-10): the costs must still agree
    goals[:, 2] = rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-7, -1, n)
    xr = v.x_ref
    line = []
    for i in range(60):
        H = [0.5, -1.0, 2.0, PI, -PI, 2.9, 0.02, -0.3, 1.4][i % 9]
        yy = float(rng.uniform(-5, 5))
        line.append((xr - xr * math.cos(H), yy - xr * math.sin(H), H))
    goals = np.vstack([goals, np.array(line)]).astype(np.float32).astype(float)
    stats, problems = compare(name, goals, name + "/small-H+line")
    assert problems == [], problems[:5]


@pytest.mark.parametrize("name", ALL)
def test_random_far_goals(name):
    """|x|, |y| <= 1 km (float: the goal is reached to a few ulps of its distance, see _reach_tol)."""
    stats, problems = compare(name, random_goals(31, 500, span=1e3), name + "/far")
    assert problems == [], problems[:5]


def _one(name, g, double=False):
    st, out = planner(name, double)(np.array([g], dtype=float))
    return int(st[0]), out[0, :4], float(out[0, 4])


@pytest.mark.parametrize("name", ALL)
def test_edge_cases(name):
    v = get_vehicle(name)
    S = intervals_of(v)
    rveh = ref_vehicle(v)
    xr = v.x_ref
    for double in (False, True):
        # goal at the start: the empty motion
        for H in (0.0, 2 * PI, -2 * PI):
            st, arcs, c = _one(name, (0.0, 0.0, H), double)
            assert st == 0 and c == 0.0 and np.all(arcs == 0.0), (H, st, arcs, c)
        # straight ahead / behind, 1e-6 and 1e3 m away
        for d in (3.0, -3.0, 1e-6, -1e-6, 1e3, -1e3):
            st, arcs, c = _one(name, (d, 0.0, 0.0), double)
            dd = float(np.float32(d)) if not double else d
            assert st == 0 and arcs[0] == 0.0 and arcs[2] == 0.0, (d, arcs)
            assert arcs[1] == arcs[3] == pytest.approx(dd / 2, rel=1e-6), (d, arcs)
            assert c == pytest.approx(abs(dd), rel=1e-6)
        cases = [
            (0.0, 0.0, 0.3), (0.0, 0.0, -1.0), (0.0, 0.0, 2.0), (0.0, 0.0, PI), (0.0, 0.0, -PI),  # heading only
            (0.0, 1.0, 0.0), (0.0, -2.5, 0.0), (1e-3, 1.0, 0.0),  # lateral shift (parallel parking)
            (xr, 0.0, 0.0), (xr - xr * math.cos(2.0), 1.5 - xr * math.sin(2.0), 2.0),  # R on its reference line
            (2.0, 1.0, PI), (2.0, 1.0, -PI), (-1.0, 3.0, 3 * PI),  # heading +- pi
            (1e-6, 0.0, 0.3), (0.0, 1e-6, -0.3), (1e-6, -1e-6, 2.0), (-1e-6, 1e-6, PI),  # 1e-6 m away
            (1e3, 300.0, 1.0), (-800.0, 600.0, -2.5), (1e3, 1e3, PI), (3.0, -1e3, -1.5), (0.0, 1e3, 0.0),  # far
            (3.0, 1.0, 1e-7), (3.0, 1.0, -1e-4), (0.0, 2.0, 1e-3),  # tiny headings
        ]
        for g in cases:
            g = g if double else tuple(float(np.float32(a)) for a in g)
            st, arcs, c = _one(name, g, double)
            s = plan_2arc(*g, xr, S)
            far = max(abs(g[0]), abs(g[1])) > 10
            if st == 4:
                assert s is None or _borderline(np.array(g), v, S), (g, s)
                continue
            assert st == 0, (g, st)
            if s is None:  # C found a pair within its endpoint slack
                assert not double and _borderline(np.array(g), v, S), (g, arcs)
            tol = None if not double else 1e-8 * (1 + abs(g[0]) + abs(g[1]) + c)
            bad = check_c_solution(arcs, g, v, rveh, tol_pos=tol)
            assert bad == [], (g, bad, arcs)
            if s is not None:
                rel = (DOUBLE_REL if double else REL) * (10 if far and not double else 1)
                assert abs(c - s.cost) <= max(ABS, rel * max(c, s.cost)), (g, c, s.cost)
        # heading +pi and -pi: the same pose, the same answer
        for x, y in ((2.0, 1.0), (-1.0, 3.0), (0.0, 0.0), (4.0, -4.5)):
            a = _one(name, (x, y, PI), double)
            b = _one(name, (x, y, -PI), double)
            assert a[0] == b[0] and np.array_equal(a[1], b[1]) and a[2] == b[2], (x, y, a, b)
        # pure heading change with point turns available: cost 0
        if v.x_ref == 0.0 and any(a <= 0.0 <= b for a, b in S):
            for H in (0.3, -1.0, 2.0, PI, -PI):
                st, arcs, c = _one(name, (0.0, 0.0, H), double)
                assert st == 0 and c == 0.0 and arcs[1] == 0.0 and arcs[3] == 0.0, (H, arcs)


@pytest.mark.parametrize("double", [False, True])
def test_non_finite_and_out_of_range_inputs(double):
    bad = [(math.nan, 0, 0), (0, math.nan, 0), (0, 0, math.nan), (math.inf, 0, 0), (0, -math.inf, 0),
           (0, 0, math.inf), (2e6, 0, 0), (0, 0, -2e6)]
    for name in ALL:
        st, out = planner(name, double)(np.array(bad, dtype=float))
        assert np.all(st == 1), (name, st)
        assert np.all(out == 0.0)


def test_car_pure_heading_change_has_no_solution():
    S = intervals_of(get_vehicle("car4"))
    for H in (0.3, -1.0, 2.0, PI):
        st, _, _ = _one("car4", (0.0, 0.0, H))
        assert st == 4 and plan_2arc(0.0, 0.0, H, 0.0, S) is None


def test_car_lateral_shift_closed_form():
    # two half turns about radii rmin + 0.5 and rmin (nearest point of S n (S + D) to D/2)
    S = intervals_of(get_vehicle("car4"))
    rmin = S[1][0]
    for double in (False, True):
        st, arcs, c = _one("car4", (0.0, 1.0, 0.0), double)
        assert st == 0 and abs(abs(arcs[0]) - PI) < 1e-6 and arcs[2] == -arcs[0]
        assert c == pytest.approx(2 * PI * (rmin + 0.5), rel=1e-6)


def test_strict_builds_gcc_clang_float_double():
    """The emitted planner compiles warning-free with the strict firmware flags."""
    compilers = [cc for cc in ("gcc", "clang") if shutil.which(cc)]
    if not compilers:
        pytest.skip("no compiler")
    for name in ("asym3", "skid6", "six_limited"):
        v = get_vehicle(name)
        files = emit_c.generate(v)
        with tempfile.TemporaryDirectory() as d:
            for k, t in files.items():
                Path(d, k).write_text(t)
            for cc in compilers:
                for extra in ([], ["-DWL_DOUBLE"]):
                    proc = subprocess.run([cc, *STRICT, *extra, "-O2", "-c", str(Path(d, f"{v.name}.c")),
                                           "-o", str(Path(d, "x.o"))], capture_output=True, text=True)
                    assert proc.returncode == 0, (name, cc, extra, proc.stderr[:3000])


def test_float_build_computes_nothing_in_double():
    """No double literal, double type or double libm call in the planner's C; the float object
    calls no double libm function at all."""
    import re
    src = planner("six_offset").src
    start = src.index("static wl_real_t six_offset_p2a_wrap")
    body = src[start:src.index("wl_status_t six_offset_two_arc")]
    code = re.sub(r"/\*.*?\*/", "", body, flags=re.S)
    assert "double" not in code
    assert not re.search(r"\b(sin|cos|atan2|sqrt|fabs|floor|ceil|fmod|fmin|fmax|remainder)f?\s*\(", code)
    # every floating literal goes through WL_C()
    lits = re.findall(r"(?<![\w.])(\d+\.\d*(?:e[-+]?\d+)?)(?![\w])", re.sub(r"WL_C\([^)]*\)", "", code))
    assert lits == [], lits[:5]
    cc = shutil.which("gcc") or shutil.which("cc")
    nm = shutil.which("nm")
    if not (cc and nm):
        return
    files = emit_c.generate(get_vehicle("six_offset"))
    with tempfile.TemporaryDirectory() as d:
        for k, t in files.items():
            Path(d, k).write_text(t)
        obj = str(Path(d, "x.o"))
        subprocess.run([cc, "-std=c99", "-O2", "-c", str(Path(d, "six_offset.c")), "-o", obj], check=True)
        undef = subprocess.run([nm, "-u", obj], capture_output=True, text=True, check=True).stdout.split()
    dbl = {"sin", "cos", "tan", "atan2", "atan", "asin", "acos", "sqrt", "fabs", "floor", "ceil", "fmod", "fmin",
           "fmax", "hypot", "exp", "log", "pow", "copysign"}
    assert not dbl & set(undef), sorted(dbl & set(undef))


SAN_MAIN = r"""
#include <stdio.h>
#include "{name}_vehicle.inc"
int main(void)
{{
    unsigned long s = 12345u;
    long i, bad = 0, ok = 0;
    for (i = 0; i < 20000; i++) {{
        wl_real_t g[3], arcs[4], cost;
        wl_status_t st;
        int k;
        for (k = 0; k < 3; k++) {{
            s = s * 6364136223846793005u + 1442695040888963407u;
            g[k] = (wl_real_t)((double)(s >> 11) / 9007199254740992.0 * 20.0 - 10.0);
        }}
        if (i % 7 == 0) g[2] = WL_C(0.0);
        if (i % 11 == 0) g[0] = g[1] = WL_C(0.0);
        if (i % 13 == 0) g[1] = WL_C(0.0);
        st = {name}_plan2arc(g[0], g[1], g[2], arcs, &cost);
        if (st != WL_OK && st != WL_ENO_SOLUTION) bad++;
        for (k = 0; k < 4; k++) if (!isfinite(arcs[k])) bad++;
        if (!isfinite(cost) || cost < WL_C(0.0)) bad++;
        ok += st == WL_OK;
    }}
    printf("%s %ld\n", bad ? "bad" : "ok", ok);
    return bad != 0;
}}
"""


@pytest.mark.parametrize("double", [False, True])
def test_work_is_bounded(double):
    """Point evaluations and stationary-point steps per call never exceed the bound in the C's header."""
    worst = {}
    for name in ALL:
        p = planner(name, double)
        g = np.ascontiguousarray(np.vstack([random_goals(8, 3000), random_goals(9, 300, span=1e3)]))
        counts = np.zeros((g.shape[0], 2), dtype=np.int_)
        bound = np.zeros(2, dtype=np.int_)
        p.work(g.shape[0], g.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
               counts.ctypes.data_as(ctypes.POINTER(ctypes.c_long)), bound.ctypes.data_as(ctypes.POINTER(ctypes.c_long)))
        assert counts[:, 0].max() <= bound[0] and counts[:, 1].max() <= bound[1], (name, counts.max(axis=0), bound)
        assert counts[:, 0].max() > 0
        worst[name] = (int(counts[:, 0].max()), int(np.median(counts[:, 0])), int(bound[0]),
                       int(counts[:, 1].max()), int(bound[1]))
    print("\n(max evals, median evals, bound, max stat steps, bound):", worst)


@pytest.mark.parametrize("precision", ["float", "double"])
def test_sanitized_run(precision, tmp_path):
    """ASan + UBSan over 20,000 goals (zero headings, goals at the start, on the x-axis included)."""
    cc = shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        pytest.skip("no compiler")
    for name in ("asym3", "car4", "six_limited"):
        v = get_vehicle(name)
        files = emit_c.generate(v)
        src = files.pop(f"{v.name}.c")
        for k, t in files.items():
            (tmp_path / k).write_text(t)
        (tmp_path / f"{v.name}_vehicle.inc").write_text(src)
        (tmp_path / "main.c").write_text(SAN_MAIN.format(name=v.name))
        exe = tmp_path / f"san_{name}"
        flags = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                 "-g", "-O1"] + (["-DWL_DOUBLE"] if precision == "double" else [])
        r = subprocess.run([cc, *flags, f"-I{tmp_path}", str(tmp_path / "main.c"), "-o", str(exe), "-lm"],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr[:3000]
        r = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0 and r.stdout.startswith("ok"), (name, r.stdout + r.stderr[:3000])
