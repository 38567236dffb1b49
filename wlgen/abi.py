"""The contract that Python, the C library and ctypes share: one place for every enum and number.

Everything here is data (no CasADi, no Jinja, no numpy): the status codes with
the error kinds and messages ``wlgen exec`` prints, the segment modes, runtime
states and event bits, the vehicle kinds, the numeric constants of the
argument checks and the steer choice, the 2-arc planner's tolerances and its
worst-case work bound, and the ctypes layouts of the public structs.

``csrc/wl_abi.h`` is rendered from this module (``wlgen.codegen.library``), never
typed by hand; the C backend and the simulator marshal through the layouts
below; the Python backend raises the same error kinds.  A test compares the
committed ``csrc/wl_abi.h`` with a fresh rendering.
"""

from __future__ import annotations

import ctypes
import enum
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import mpmath

from wlgen import exact

#: Bumped whenever the layout of generated structs or the meaning of the C API changes.
ABI_VERSION = 5


class Status(enum.IntEnum):
    """wl_status_t: the result of every C function (WL_<name>)."""

    OK = 0
    EINVAL = 1
    EUNSUPPORTED = 2
    ESTEER_LIMIT = 3
    ENO_SOLUTION = 4
    ENUMERIC = 5
    EFAULT = 6
    ESTEER_TIMEOUT = 7
    EDRIVE_TIMEOUT = 8


#: Status -> (error kind in exec/simulate output, message, C comment).
STATUS_INFO = {
    Status.OK: (None, "", "success: the outputs are valid"),
    Status.EINVAL: (
        "invalid_command",
        "an argument is not finite or out of range",
        "an argument is NaN, infinite, out of range or NULL",
    ),
    Status.EUNSUPPORTED: (
        "unsupported",
        "this vehicle class cannot do that motion",
        "the vehicle class cannot do this (crab on a partially steered vehicle, ...)",
    ),
    Status.ESTEER_LIMIT: (
        "steer_limit",
        "a wheel's line of travel has no steer angle inside the limits",
        "a wheel would need a steer angle outside the limits",
    ),
    Status.ENO_SOLUTION: (
        "no_solution",
        "no motion of this kind reaches the goal",
        "no motion of this kind reaches the goal",
    ),
    Status.ENUMERIC: (
        "invalid_command",
        "the result was not finite",
        "a result was not finite (never sent on; should not happen)",
    ),
    Status.EFAULT: ("fault", "a motor fault is latched", "runtime: a motor fault is latched; clear it first"),
    Status.ESTEER_TIMEOUT: (
        "steer_timeout",
        "a steer motor did not reach its angle in time",
        "runtime: a steer motor did not reach its angle in time",
    ),
    Status.EDRIVE_TIMEOUT: (
        "drive_timeout",
        "a drive motor did not reach its distance in time",
        "runtime: a drive motor did not reach its distance in time",
    ),
}

#: The error kinds a kinematics call (exec) can give.
ERRORS = ("invalid_command", "unsupported", "steer_limit", "no_solution")


class MotionError(Exception):
    """A command a backend refuses: ``code`` is one of ERRORS (what exec prints), ``message`` says why."""

    def __init__(self, code: str, message: str):
        assert code in ERRORS
        self.code, self.message = code, message
        super().__init__(f"{code}: {message}")


def error_kind(status: int) -> str:
    """The exec/simulate error kind of a C status (unknown values count as invalid_command)."""
    try:
        return STATUS_INFO[Status(status)][0] or "invalid_command"
    except ValueError:
        return "invalid_command"


def error_message(status: int) -> str:
    try:
        return STATUS_INFO[Status(status)][1]
    except ValueError:
        return f"status {status}"


class Mode(enum.IntEnum):
    """wl_mode_t: segment modes of a motion sequence (the names of the wheel-locomotor design)."""

    STEERING_IN_PLACE = 0
    DRIVING_STRAIGHT_LINE = 1
    DRIVING_CRAB_LINE = 2
    DRIVING_ARC = 3
    TURNING_IN_PLACE = 4


class State(enum.IntEnum):
    """wl_state_t: runtime states (the names the simulator prints)."""

    IDLE = 0
    POSITION_STEERING = 1
    POSITION_DRIVING = 2
    VELOCITY_STEERING = 3
    VELOCITY_DRIVING = 4
    STOPPING = 5
    FAULT = 6


class Event(enum.IntFlag):
    """WL_EV_* bits returned by <name>_rt_step."""

    STATE = 1
    DONE = 2
    TIMEOUT = 4
    FAILED = 8
    FAULT = 16
    STEER_STOP = 32


EVENT_DOC = {
    Event.STATE: "the state changed",
    Event.DONE: "a position sequence completed",
    Event.TIMEOUT: "the velocity watchdog stopped the vehicle",
    Event.FAILED: "a position or velocity motion failed (see <vehicle>_rt_error)",
    Event.FAULT: "a motor fault was detected and latched",
    Event.STEER_STOP: "a continuous velocity transition slows to rest to steer in place",
}


class Kind(str, enum.Enum):
    """The vehicle classes (wl_kind_t); the value is the display name."""

    FULLY = "fully steered"
    PARTIALLY = "partially steered"
    SKID = "skid steered"

    def __str__(self) -> str:
        return self.value

    @property
    def c_name(self) -> str:
        return {"FULLY": "WL_FULLY_STEERED", "PARTIALLY": "WL_PARTIALLY_STEERED", "SKID": "WL_SKID_STEERED"}[self.name]

    @property
    def c_value(self) -> int:
        return list(Kind).index(self)


def moves_of(kind: Kind) -> tuple:
    """The exec commands (and Python API calls) a vehicle of this kind carries out: crab, and velocity's crab,
    need every wheel steered; the others work on every vehicle (a skid-steered one reaches a 2-arc goal by
    turning on the spot between straight drives)."""
    base = ("velocity", "twist", "forward", "arc", "turn", "move", "two_arc")
    return (*base, "crab") if kind == Kind.FULLY else base


# ---------------------------------------------------------------------------
# Numbers shared by the argument checks and the steer choice (Python and C)
# ---------------------------------------------------------------------------

#: The wheel-module configuration macros of wl_common.h, each with the Vehicle property that needs its code: a
#: firmware whose vehicles all lack the property may define the macro; the header of a vehicle that has it
#: refuses it ("#ifdef <macro>" then "#error", templates/vehicle.h.jinja).
WHEEL_MODULE_MACROS = (("WL_NO_OWN_RANGES", "own_ranges"), ("WL_NO_STEER_OFFSETS", "has_offsets"))

#: |any command argument|: beyond it, rejected (bounds every intermediate).
INPUT_MAX = 1.0e6
#: A steered wheel rolling slower than this fraction of the speed bound keeps its angle (ICR on the wheel).
ZERO_REL = 1.0e-6
#: rad: rounding slack at the steer limits.
LIMIT_EPS = 1.0e-6
#: rad: the vehicle file refuses a steer limit nearer 0 than this (|lo| and hi at least STEER_LIMIT_MIN): 1000
#: LIMIT_EPS, so the steer check's rounding slack is at most 0.1% of each side of the range.  A narrower range is
#: a fixed axle within what the float build resolves, and would make the tightest ICR radius |rho| ~ d / limit
#: (d a wheel's distance from R) so large that the float planner places almost no 2-arc within its reach bound.
STEER_LIMIT_MIN = 1.0e-3
#: rad: nearer-by-less-than-this counts as a tie, broken towards forward drive.
TIE_EPS = 1.0e-6
#: rad: |prev_steer| above this is refused (WL_EINVAL).
PREV_MAX = 100.0
#: Fast path of the steer choice from a zero previous angle: the angle a itself wins when it
#: fits and |a| <= FAST_BOUND < (pi - TIE_EPS - 2 LIMIT_EPS) / 2 (every other representation is farther).
FAST_BOUND = 1.5707
#: ... and from a given previous angle p: a wins when it fits and |a - p| <= FAST_NEAR (others are >= pi - FAST_NEAR away).
FAST_NEAR = 1.5
#: rad: the steer choice's first test, |a - mid| <= inner, takes a range this much narrower on each side than
#: the one it stands for ([lo, hi] within the fast bound), so that the test passing implies a inside that
#: range whatever the rounding of a - mid and of the constants: a is then chosen as is, with no clamp.
INNER_MARGIN = 1.0e-6


def unique_range(lo: Any, hi: Any, *, pi: Any = math.pi, num: Any = float) -> tuple[Any, Any]:
    """Limits [lo, hi] inside (-pi, pi) ("narrow": a line of travel has two candidate angles, a and its flip
    a -/+ pi): the angles in [lo, hi] whose flip is outside [lo - LIMIT_EPS, hi + LIMIT_EPS].  Such an angle
    is the only candidate, so the steer choice takes it whatever prev_steer is.  The whole of [lo, hi] when
    hi - lo < pi - LIMIT_EPS; with wider limits, all but the ends where both fit.

    ``pi`` and ``num`` (how a constant of this module enters) let ``emit_c`` evaluate it exactly."""
    eps = num(LIMIT_EPS)
    return max(lo, hi + eps - pi), min(hi, lo - eps + pi)


def inner_range(lo: Any, hi: Any, *, num: Any = float) -> tuple[Any, Any]:
    """(mid, inner) of the steer choice's first test for the range [lo, hi] (see INNER_MARGIN); inner < 0
    (the test never passes) for a range narrower than twice the margin."""
    half = num(0.5)
    return half * (lo + hi), half * (hi - lo) - num(INNER_MARGIN)


def _first_tests(lo, hi, narrow, pi, num):
    if narrow:
        both = inner_range(*unique_range(lo, hi, pi=pi, num=num), num=num)
        return both, both
    fb = num(FAST_BOUND)
    return inner_range(max(lo, -fb), min(hi, fb), num=num), inner_range(lo, hi, num=num)


def steer_first_tests(lo: float, hi: float) -> Any:
    """((mid, inner) from prev_steer NULL, (mid, inner) from given angles) of the steer choice's first test
    for the steer limits [lo, hi] (wl_steer_wheel, wl_steer_wheel_prev).  Narrow limits (inside (-pi, pi)):
    both the angles whose flip is outside the limits (unique_range); wider ones: from NULL the limits within
    FAST_BOUND, from given angles the limits (the caller then also asks for FAST_NEAR of prev_steer).

    Computed exactly from the limits' decimals (exact.PREC bits) and rounded once: the doubles emit_c
    renders."""
    with mpmath.workprec(exact.PREC):
        E = exact.to_mpf
        # narrow or not as the C and emit_c decide it, in doubles (math.pi is the C's WL_PI)
        tests = _first_tests(E(lo), E(hi), -math.pi < lo and hi < math.pi, exact.pi(), E)
    return tuple(tuple(exact.rnd(x) for x in t) for t in tests)


#: rad: a segment whose heading change |w| is at most this is driven straight (w = 0, and vy = 0 unless the
#: vehicle is fully steered: every other twist is an arc about R, vy = -w x_ref).  Its ICR radius |v| / |w|
#: would exceed 1e18 m (and overflow to inf for subnormal headings); the pose moves by at most
#: |length| * STRAIGHT_HEADING / 2 <= 1e-6 m within INPUT_MAX.
STRAIGHT_HEADING = 1.0e-12
#: The runtime's drive speed when the vehicle file sets no limits.wheel_speed (m/s).
DEFAULT_WHEEL_SPEED = 0.5
#: Longest motion sequence: steer, drive, steer, drive (the 2-arc).
MAX_SEGMENTS = 4
#: Bisection steps of the velocity saturation of a fully steered vehicle (its yaw-rate fraction to 2^-24).
SAT_STEPS = 24

#: rt_position refuses a segment with a wheel distance or twist component above rt_drive_max(vehicle):
#: RT_DRIVE_FACTOR * INPUT_MAX * (1 + r), r = |x_ref| + the farthest wheel's distance from R (m).  The
#: kinematics stay below it: a segment's motion at R is at most (pi / sqrt 2) INPUT_MAX long and turns by
#: at most INPUT_MAX rad, so a wheel rolls at most (pi / sqrt 2 + r) INPUT_MAX (2-arcs: tested).
RT_DRIVE_FACTOR = 4.0


def rt_drive_radius_exact(vehicle: Any) -> Any:
    """The r of rt_drive_max: |x_ref| + the farthest wheel's distance from R (m), exactly (exact.PREC bits)."""
    xr = exact.q(vehicle.x_ref)
    return exact.fsum([abs(xr), max(exact.hypot(exact.q(w.x) - xr, w.y) for w in vehicle.wheels)])


def rt_drive_radius(vehicle: Any) -> float:
    """rt_drive_radius_exact rounded once."""
    return exact.rnd(rt_drive_radius_exact(vehicle))


def rt_drive_max(vehicle: Any) -> float:
    """The largest wheel distance or twist component of a segment rt_position accepts (m): the exact
    RT_DRIVE_FACTOR * INPUT_MAX * (1 + r) rounded once."""
    with mpmath.workprec(exact.PREC):
        r = exact.fsum([1, rt_drive_radius_exact(vehicle)])
        return exact.rnd(r * exact.to_mpf(exact.q(RT_DRIVE_FACTOR) * exact.q(INPUT_MAX)))


# Runtime: a drive counts as arrived within RT_POS_TOL (m) plus RT_POS_REL of its distance, at rest
# below RT_VEL_TOL (m/s); time-outs are twice the nominal duration plus RT_MARGIN (s).
RT_POS_TOL = 0.0005
RT_POS_REL = 0.0001
RT_VEL_TOL = 0.002
RT_MARGIN = 2.0


# ---------------------------------------------------------------------------
# The 2-arc planner: tolerances per precision and the worst-case work
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class PlannerTolerances:
    """One precision's planner constants (see wlgen/backends/plan2arc.py for what each one does)."""

    n_bisect: int  # root finding to the bracket of N bisection steps (2^-N pi below one ulp of the parameter)
    rho_tol_abs: float  # m: slack at a finite endpoint of S ...
    rho_tol_rel: float  # ... plus this fraction of |endpoint|
    heading_snap: float  # rad: |H| (mod 2 pi) at or below this is planned as H = 0
    reach_tol_abs: float  # m: the reach bound (p2a_reach_bound): an OK plan's R ends this near its goal ...
    reach_tol_rel: float  # ... plus this fraction of r, the goal's distance from R (the goal's own rounding)
    reach_err_rel: float  # the computed residual's rounding per m of |L1| + |L2|, charged against the bound
    tie_rel: float  # costs within this fraction tie; ties go to the smaller |L1| + |L2|
    nudges: tuple  # fractions of a piece's width: an end rounding put outside S is retried this far inside
    stat_newton: int  # Newton steps on G after P2A_STAT_POLY's first point (plan2arc._stationary)

    @property
    def root_tol(self) -> float:
        """The root finder's final bracket as a fraction of its first width: N_BISECT bisections' (WL_P2A_ROOT_TOL)."""
        return 2.0**-self.n_bisect


PLANNER = {
    "double": PlannerTolerances(64, 1e-12, 1e-9, 1e-10, 1e-9, 1e-12, 2.0**-50, 1e-9, (2.0**-40, 2.0**-30, 2.0**-20), 2),
    # tie_rel above the float rounding of a cost, so exact ties are broken as in the double planner
    "float": PlannerTolerances(32, 1e-7, 1e-6, 1e-5, 1e-4, 2e-6, 2.0**-21, 1e-5, (2.0**-20, 2.0**-16, 2.0**-12), 0),
}

#: m: the longest arc (|L1|, |L2| at R) the planner returns; a longer candidate is refused (no plan beyond it is
#: OK).  Below RT_DRIVE_FACTOR * INPUT_MAX, so rt_position takes every 2-arc: a wheel rolls at most |L| + pi r
#: (|theta| <= pi, r its distance from R) and a twist component is at most |L| + pi |x_ref|, both within
#: rt_drive_max; above the (pi / sqrt 2) INPUT_MAX of any goal within INPUT_MAX on a vehicle that turns on the spot.
P2A_LENGTH_MAX = 3.0 * INPUT_MAX


def p2a_reach_bound(r: float, precision: str) -> float:
    """m: how near its goal an OK 2-arc takes R, r the goal's scale: its distance from R plus |x_ref| (R's
    offset from the origin, whose turn by the goal heading enters the goal of R) (every backend, tested):
    reach_tol_abs + reach_tol_rel * r of the precision's PLANNER set.  The arcs' own length does not enter: a
    plan too long for the precision to place it this well is refused (the goal is then infeasible)."""
    t = PLANNER[precision]
    return t.reach_tol_abs + t.reach_tol_rel * r


def p2a_reach_ok(res: float, r: float, total: float, precision: str) -> bool:
    """The planner's acceptance rule for a candidate whose arcs, composed in the precision, end res from the goal
    of R (at distance r); total = |L1| + |L2|: res plus its rounding (reach_err_rel * total) within
    p2a_reach_bound(r), so the exact end is within the bound too.  wl_p2a_accept (csrc/wl_plan2arc.c) is the same
    test.  NaN fails."""
    return res + PLANNER[precision].reach_err_rel * total <= p2a_reach_bound(r, precision)


#: Breakpoints per half branch that do not come from S: 2 ends + 2 infinities + 2 zeros + 2 stationary points.
P2A_FIXED_BREAKPOINTS = 8
#: Point evaluations per piece beyond the root finder: midpoint test, the crossing candidate (the end differences
#: are those of the breakpoint evaluations).
P2A_EVALS_PER_PIECE = 2
#: Half branches per solve (two branches, each split in two).
P2A_HALVES = 4
#: The root finder (ITP, see plan2arc._root): steps beyond N_BISECT that its worst case may take (n0) ...
P2A_ROOT_N0 = 1
#: ... and its truncation kappa1 times the first bracket width (kappa2 = 2).
P2A_ITP_K1 = 0.05
#: The stationary points of L1 and L2 (plan2arc._stationary): the root of G is ws P(|ws|), with P this
#: polynomial (lowest degree first) in |ws| on (0, pi/2 - atan(2/pi)], minimax in relative error, 1.1e-8 in
#: exact arithmetic (bench/fit_kernels.py fits it; tests/test_root.py checks every implementation against
#: 60-digit roots), followed by PlannerTolerances.stat_newton Newton steps on G.
P2A_STAT_POLY = (
    1.4999999832724258,
    3.106494895814549e-06,
    0.049904995481645086,
    0.0011211574291353818,
    0.00370141955855441,
    0.02234378229948936,
    -0.04188218490301746,
    0.05250755227806327,
    -0.03356897811648195,
    0.00993582010305259,
)
#: Stationary-point searches per solve: two per branch (L1 and L2), two branches.
P2A_STAT_SEARCHES = 4
#: Most wheels a vehicle may have (model.py refuses more), and so the steered wheels the planner accepts
#: and the intervals of S that follow.
MAX_WHEELS = 32
MAX_STEERED_WHEELS = MAX_WHEELS
MAX_INTERVALS = MAX_STEERED_WHEELS + 1
MAX_ENDPOINTS = 2 * MAX_INTERVALS


def tightest_radius(intervals: Iterable[tuple[float, float]]) -> float:
    """Smallest |rho| in the admissible ICR set (closed intervals; 0 means a point turn about R)."""
    best = math.inf
    for a, b in intervals:
        if a <= 0.0 <= b:
            return 0.0
        best = min(best, abs(a) if a > 0 else abs(b))
    return best


def icr_endpoints(intervals: Iterable[tuple[float, float]]) -> list:
    """The finite endpoints of S (a single-point interval [e, e] counts once), in order."""
    out = []
    for a, b in intervals:
        if abs(a) != float("inf"):
            out.append(float(a))
        if abs(b) != float("inf") and b != a:
            out.append(float(b))
    return out


def p2a_max_breakpoints(n_end: int) -> int:
    return P2A_FIXED_BREAKPOINTS + 2 * n_end


def p2a_max_eval(n_end: int, precision: str) -> int:
    """Bound on point evaluations of one solve for an S with n_end finite endpoints (tested)."""
    tol = PLANNER[precision]
    nb = p2a_max_breakpoints(n_end)
    return P2A_HALVES * (nb + (nb - 1) * (tol.n_bisect + P2A_ROOT_N0 + P2A_EVALS_PER_PIECE + 2 * len(tol.nudges)))


def p2a_max_stat(precision: str) -> int:
    """Bound on stationary-function evaluations of one solve: one per Newton step of each search (the first
    point is P2A_STAT_POLY's, G at the bracket's ends closed-form)."""
    return P2A_STAT_SEARCHES * PLANNER[precision].stat_newton


# ---------------------------------------------------------------------------
# wlgen verify: the tolerances of the C-Python agreement and of the physical checks (docs/ci.md)
# ---------------------------------------------------------------------------

#: Machine epsilon of each build's wl_real_t (IEEE binary32, binary64).
EPS = {"float": 2.0**-23, "double": 2.0**-52}
#: The physical checks' slack in units of the precision's epsilon (plus ZERO_REL: a steered wheel slower than
#: ZERO_REL of the motion keeps its angle and drives the projection, a designed departure from rigid motion).
VERIFY_PHYSICS_ULPS = 256.0


@dataclass(frozen=True)
class VerifyTolerances:
    """One precision's tolerances of ``wlgen verify`` (wlgen/tools/verify.py; docs/ci.md states each).

    Every difference is measured against a scale of the problem, never against 1 m: a length against
    |value| + the largest length of the result (at least the vehicle's extent), an angle against |value| + 1 rad,
    an ICR also times its conditioning 1 + |ICR| / extent; a physical check against the motion's scale M
    times its conditioning max(1, M / extent) (a body turn is read from wheel motions extent apart)."""

    agree: float  # |C - Python| / scale: sqrt(eps), the accuracy of the planner's double roots (tangencies)
    physics: float  # the physical checks: VERIFY_PHYSICS_ULPS eps + ZERO_REL


VERIFY = {p: VerifyTolerances(math.sqrt(e), VERIFY_PHYSICS_ULPS * e + ZERO_REL) for p, e in EPS.items()}


def vehicle_extent(vehicle: Any) -> float:
    """The vehicle's extent (m): the largest distance between two of its wheels' contact points and R
    (x_ref, 0); a single wheel at R: its diameter.  The lever arm over which wheel motions tell a body turn:
    verify's scales use it, and the file format refuses a vehicle smaller than spec.MIN_EXTENT."""
    pts = [(w.x, w.y) for w in vehicle.wheels] + [(vehicle.x_ref, 0.0)]
    e = max(math.hypot(a[0] - b[0], a[1] - b[1]) for a in pts for b in pts)
    return e if e > 0.0 else float(vehicle.wheel_diameter)


# ---------------------------------------------------------------------------
# ctypes layouts of the public structs (the C headers declare the same members in the same order:
# tests/test_rt_layout.py compares every field's offset and size with the C compiler's)
# ---------------------------------------------------------------------------


def kinematics_types(n: int, real: Any, enum_t: Any = ctypes.c_int) -> Any:
    """(<name>_segment_t, <name>_sequence_t, <name>_wheel_cmd_t) for n wheels."""

    class Segment(ctypes.Structure):
        _fields_ = [
            ("mode", enum_t),
            ("steer", real * n),
            ("drive", real * n),
            ("twist", real * 3),
            ("length", real),
            ("heading", real),
            ("icr", real * 2),
            ("icr_valid", ctypes.c_int),
        ]

    class Sequence(ctypes.Structure):
        _fields_ = [("count", ctypes.c_uint), ("segment", Segment * MAX_SEGMENTS), ("pose", real * 3), ("cost", real)]

    class WheelCmd(ctypes.Structure):
        _fields_ = [
            ("steer", real * n),
            ("speed", real * n),
            ("scale", real),
            ("twist", real * 3),
            ("limited", ctypes.c_int),
        ]

    return Segment, Sequence, WheelCmd


def icr_set_type(real: Any) -> Any:
    """wl_icr_set_t (wl_kinematics.h): the admissible ICR set as the C planner reads it."""
    P = ctypes.POINTER

    class IcrSet(ctypes.Structure):
        _fields_ = [
            ("n", ctypes.c_int),
            ("lo", P(real)),
            ("hi", P(real)),
            ("lo_fin", P(ctypes.c_ubyte)),
            ("hi_fin", P(ctypes.c_ubyte)),
            ("n_end", ctypes.c_int),
            ("ends", P(real)),
        ]

    return IcrSet


class P2AStats(ctypes.Structure):
    """wl_p2a_stats_t (wl_plan2arc.h)."""

    _fields_ = [("n_eval", ctypes.c_long), ("n_stat", ctypes.c_long)]


def wheel_state_type(real: Any) -> Any:
    class WheelState(ctypes.Structure):
        _fields_ = [("steer", real), ("position", real), ("velocity", real), ("fault", ctypes.c_int)]

    return WheelState


#: wl_hal_t: the motor callbacks after `user`, in order, with their argument types (besides user).
HAL_CALLBACKS = (
    ("steer_to", ("int", "real")),
    ("drive_to", ("int", "real", "real", "real")),
    ("drive_at", ("int", "real", "real")),
    ("read", ("int", "state*")),
    ("set_home", ("int",)),
    ("stop_all", ("real",)),
)


def hal_type(real: Any) -> Any:
    """(wl_hal_t, [callback ctypes types]) for one precision."""
    state_p = ctypes.POINTER(wheel_state_type(real))
    conv = {"int": ctypes.c_int, "real": real, "state*": state_p}
    protos = [ctypes.CFUNCTYPE(None, ctypes.c_void_p, *(conv[a] for a in args)) for _, args in HAL_CALLBACKS]

    class Hal(ctypes.Structure):
        _fields_ = [("user", ctypes.c_void_p)] + [(name, p) for (name, _), p in zip(HAL_CALLBACKS, protos)]

    return Hal, protos


def odo_type(real: Any) -> Any:
    """wl_rt_odo_t: the odometry pose's covariance (row-major 3 x 3) and that pose."""

    class Odo(ctypes.Structure):
        _fields_ = [("cov", real * 9), ("pose", real * 3)]

    return Odo


def runtime_type(
    n: int, real: Any, ptr: Any = None, enum_t: Any = ctypes.c_int, odometry: bool = False, continuous: bool = False
) -> Any:
    """<name>_runtime_t: the library's fixed part (wl_rt_t) then the vehicle's sized arrays; odometry (the file
    has an odometry: section): then the covariance's wl_rt_odo_t, odo.

    ptr: the pointer type of the target (c_uint32 for ILP32, c_uint64 for LP64, None: the host's).
    continuous: control.velocity_transition: continuous (the transition's wl_rt_blend_t, goal and scratch).
    """
    Segment, Sequence, WheelCmd = kinematics_types(n, real, enum_t)
    WheelState = wheel_state_type(real)
    p = ptr or ctypes.c_void_p

    class Core(ctypes.Structure):
        _fields_ = [
            ("hal", p * (1 + len(HAL_CALLBACKS))),
            ("state", enum_t),
            ("error", enum_t),
            ("segment", ctypes.c_uint),
            ("partial_active", ctypes.c_int),
            ("pending", ctypes.c_int),
            ("now", ctypes.c_uint32),
            ("carry_us", ctypes.c_uint32),
            ("clock_ms", ctypes.c_uint32),
            ("phase_start_ms", ctypes.c_uint32),
            ("phase_limit_ms", ctypes.c_uint32),
            ("command_start_ms", ctypes.c_uint32),
            ("command_limit_ms", ctypes.c_uint32),
            ("crude", real * 3),
            ("odom", real * 3),
            ("slip", real),
            ("fault_wheel", ctypes.c_int),
            ("crude_base", real * 3),
            ("vel_us", ctypes.c_uint32),
            ("converging", ctypes.c_int),
            ("pending_ev", ctypes.c_uint),
            ("gyro_on", ctypes.c_int),
            ("gyro", real),
            ("gyro_last", real),
        ]

    class Runtime(ctypes.Structure):
        _fields_ = [
            ("core", Core),
            ("seq", Sequence),
            ("partial", Segment),
            ("vel", WheelCmd),
            ("last_pos", real * n),
            ("odo_u", real * (2 * n)),
            ("meas", WheelState * n),
            ("steer", real * n),
            ("odo_cs", real * (2 * n)),
        ] + ([("odo", odo_type(real))] if odometry else [])

    if not continuous:
        return Runtime

    class Blend(ctypes.Structure):
        _fields_ = [
            ("budget", real),
            ("start_ms", ctypes.c_uint32),
            ("last", ctypes.c_uint32),
            ("phase", ctypes.c_int),
            ("pair", ctypes.c_int * 2),
        ]

    class BlendRuntime(ctypes.Structure):
        _fields_ = Runtime._fields_ + [("blend", Blend), ("goal", WheelCmd), ("trial", WheelCmd * 2)]

    return BlendRuntime


def runtime_size(n: int, odometry: bool = False, continuous: bool = False) -> dict:
    """sizeof(<name>_runtime_t) for ILP32 float, ILP32 float with one-byte enums (AAPCS), LP64 double."""
    kw = {"odometry": odometry, "continuous": continuous}
    return {
        "float32": ctypes.sizeof(runtime_type(n, ctypes.c_float, ctypes.c_uint32, **kw)),
        # arm-none-eabi (AAPCS) gives enums the smallest type that holds them: one byte here
        "float32_short_enums": ctypes.sizeof(runtime_type(n, ctypes.c_float, ctypes.c_uint32, ctypes.c_uint8, **kw)),
        "double64": ctypes.sizeof(runtime_type(n, ctypes.c_double, ctypes.c_uint64, **kw)),
    }
