"""Optimal 2-arc planner (pure Python, written to be ported line by line to C).

Problem
=======
Vehicle frame: x forward, y left, heading counter-clockwise (rad).  A reference
point R = (x_ref, 0) lies on the body x-axis; the reference line is x = x_ref.
An *arc* is a constant body motion whose ICR lies on the reference line at
signed offset rho from R (ICR at (0, rho) in the R frame).  The heading changes
by theta in [-pi, pi] and R travels the signed length L = rho * theta
(theta = 0: straight, rho = inf; L = 0, theta != 0: point turn, rho = 0).  As a
twist at R applied for unit time the arc is (vx, vy, w) = (L, 0, theta).

Given the goal pose (x, y, H) of the vehicle origin in the start frame, find
arc 1 then arc 2 (each in the then-current body frame) reaching it, with both
rho in the admissible set S, minimising

    cost = |L1| + |L2| + ||L1| - |L2||  =  2 max(|L1|, |L2|).

Parametrisation (R frame)
=========================
The goal of R in the R start frame is (same heading H)

    p = (x - 2 x_ref sin^2(H/2), y + x_ref sin H) = r (cos phi, sin phi).

Write t = theta1/2, u = theta2/2, Theta = theta1 + theta2 = 2h.  An arc of half
angle t moves R along its chord 2 rho sin t (cos t, sin t), so

    p = a e(t) + b e(t + h),   a = 2 rho1 sin t,  b = 2 rho2 sin u,  u = h - t.

For fixed Theta with sin h != 0 this is linear in (a, b).  With the parameter
beta = t + h - phi' (direction of chord 2 relative to the goal direction,
phi' = phi + n pi, r' = (-1)^n r, i.e. the goal direction used modulo pi):

    a = r' sin(beta) / sin h,          b = r' sin(h - beta) / sin h,
    L1 = a t / sin t,                  L2 = b u / sin u,
    rho1 = a / (2 sin t) = (x sin(t+h) - y cos(t+h)) / (2 sin t sin h),
    rho2 = b / (2 sin u) = (y cos t - x sin t)      / (2 sin u sin h).

(x, y here: the goal of R.)  With H wrapped to (-pi, pi], Theta is H, H + 2 pi
or H - 2 pi; |t|, |u| <= pi/2 leave at most two of them with a non-empty
domain, a *branch* each:

    t in [max(-pi/2, h - pi/2), min(pi/2, h + pi/2)]   (length pi - |h|).

Numerics near the singular H -> 0.  Both branches have h = hr (mod pi) with
hr = H/2, so sin h = +-sin hr and sin(h - beta) / sin h = sin(hr - beta) / sin hr
are computed from hr.  The cost is moderate only where both chords are short,
beta in [0, hr] (mod pi), a region of width |H|/2; to keep it at small beta
(full relative precision) each branch is split into two halves of its t
domain, and each half chooses n so that the cheap region nearest to it sits
at beta ~ 0 (a near-singular branch has one cheap region just inside one end
and one just outside the other end).  |H| <= HEADING_SNAP (mod 2 pi) is planned
as H = 0 (heading error <= HEADING_SNAP, origin error <= |x_ref| HEADING_SNAP).

H == 0 (mod 2 pi).  Then p = (a + b) e(t): t is fixed by the goal direction
(t = atan(y/x); t and -t when x = 0), only the split of s = a + b is free.
With rho1 = v1, rho2 = v2: v1 - v2 = D = s / (2 sin t) and cost
= 4 |t| max(|v1|, |v2|) = 4 |t| (|D|/2 + |v1 - D/2|), so the optimum is the
point of S n (S + D) nearest to D/2: a closed form over the pairs of intervals.
t = 0 is the straight line (L1 = L2 = x/2, cost |x|); p = 0 is the empty
motion (cost 0).  The branches Theta = +-2 pi (two half turns) exist only for
x = 0 and have the same constraint (rho1 - rho2 = y/2) and cost
(2 pi max |rho|) as the t = +-pi/2 S-curve, so they are not enumerated.

The admissible set S
====================
A steered wheel at (dx, yw) from R (dx != 0) must roll along the line of angle
atan2(dx, rho - yw) = atan(dx / (rho - yw)) (mod pi).  rho -> line angle is a
bijection of the circle R u {inf} onto the lines with inf -> 0, and the
reachable lines [lo, hi] (mod pi) are an arc containing 0, so the wheel
excludes exactly the bounded open interval between yw + dx cot(lo) and
yw + dx cot(hi) (nothing if hi - lo >= pi).  S is the complement of the union
of these open intervals: sorted closed intervals, the first from -inf, the
last to +inf (rho = +-inf, the straight line, is always admissible), possibly
a single point where two excluded intervals touch.  A steered wheel with
dx == 0 sits on the reference line and always rolls along x: it is skipped.
Membership: rho within RHO_TOL_ABS + RHO_TOL_REL * |e| of every finite
endpoint e counts as inside (+-inf is always inside).

Why the enumeration finds the global optimum
============================================
On one half branch everything is a smooth function of beta on a closed
interval (L1, L2 are smooth for |t|, |u| <= pi/2).  The breakpoints are

  1. the two ends of the half domain;
  2. t = 0 and u = 0, where rho1 resp. rho2 pass through infinity: only when S
     has no neighbourhood of infinity (membership may change there) or
     cos psi = 0 (then t = 0 is a stationary point of L1 and u = 0 of L2, see
     4).  Otherwise neither is needed: membership does not change across them,
     and L1 (L2) is smooth and monotone across t = 0 (u = 0), where
     dL1/dt has the sign of cos psi;
  3. L1 = 0 (beta = 0 mod pi) and L2 = 0 (beta = hr mod pi);
  4. the stationary points of L1 and L2.  For t != 0, dL1/dt = 0 iff
     G(t) = sin t sin(t + c) - t sin c = 0 with c = -psi, psi = phi' - h (for
     L2: G(u) with c = +psi).  G(0) = 0 and G'(w) = 2 cos(w + c) sin w, so G is
     monotone between 0 and w* = pi/2 - c (mod pi); the two monotone pieces
     touching 0 hold no other root, so there is at most ONE non-trivial root,
     on the remaining piece.  It is a function of c alone, given by _stationary
     in closed form up to a fitted polynomial (abi.P2A_STAT_POLY) and a fixed
     number of Newton steps (none in float, two in double).  A stationary
     point at t = 0 (cos c = 0) is breakpoint 2 already;
  5. rho1 = e and rho2 = e for every finite endpoint e of S.  rho1 = e is
     A sin(beta) - B cos(beta) = 0 with A = r' - 2 e sin h cos psi and
     B = 2 e sin h sin psi: one line angle beta_e (mod pi); rho2 = e is
     beta = hr + beta_e (mod pi).  d rho1 / d beta = r' sin psi /
     (2 sin h sin^2 t) has a fixed sign, so these crossings are transversal.

Each "mod pi" family has at most one member in a half domain (length < pi).
Between consecutive breakpoints (a) membership of rho1 and rho2 in S cannot
change (it changes only where rho_k meets a finite endpoint of S, or passes
through infinity), so the midpoint decides the whole open piece; (b) |L1|
and |L2| are each monotone.  On a feasible piece f = max(|L1|, |L2|) is
therefore minimal at an end or at the crossing |L1| = |L2|: if both are
non-decreasing (non-increasing) at the left (right) end; if one increases
and the other decreases, |L1| - |L2| is strictly monotone, so there is at
most one crossing (found by _root), and the minimum is there or, with
no crossing, at an end.  The feasible set is compact (S closed), so the
optimum exists; it is either a breakpoint (every breakpoint is evaluated on
its own, which also catches isolated admissible points such as a single-point
interval [e, e]) or it lies inside a feasible piece, whose end or crossing
candidate is at least as good.  The minimum over all candidates of both
branches (or the H == 0 closed form) is thus the global optimum up to the
root-finder resolution at a crossing (first order in the bracket width), and to
second order in the stationary points' error (L1 and L2 are flat there).  The branch Theta = H -+ 2 pi is searched only if
its lower bound (_branch_bound: 2 max(|L1|, |L2|) >= max(r, |Theta| rho_min))
does not exceed the cheapest cost of Theta = H by more than TIE_REL: otherwise
none of its candidates could be chosen, so skipping it changes nothing.  In the
same way a piece is skipped (midpoint test, nudges, crossing) when _piece_bound,
from |L1| and |L2| at its ends (both monotone on it), exceeds the cheapest cost by
more than TIE_REL.

Ties: the optimum is often not unique (the longer arc, pinned on an endpoint of S, can
come first or second, on the two branches, at the same cost), so a candidate within
TIE_REL of the cheapest found so far replaces the current one only if its total
|L1| + |L2| is smaller (by more than TIE_REL): the choice no longer follows the rounding,
and the result is within TIE_REL of the optimum.

Every candidate is checked before it is kept: both rho in S (slack above), no
arc longer than LENGTH_MAX (abi.P2A_LENGTH_MAX: rt_position takes every plan),
and the composed arcs must reach the goal of R: abi.p2a_reach_ok, the computed
residual plus its rounding (reach_err_rel per m of |L1| + |L2|) within the reach
bound abi.p2a_reach_bound = reach_tol_abs + reach_tol_rel r (r the goal's
distance from R; the heading is exact by construction, theta2 = Theta - theta1).
The length of the arcs enlarges the charge, never the bound: a plan too long for
the precision to place within the bound (narrow steer limits, a goal near the
start) is refused.  So a returned pair reaches the goal within the bound in
every precision, and None means that no candidate passed (the goal is
infeasible).  An end of a feasible piece is
admissible in exact arithmetic, but rounding can put its rho a few slacks
outside S (seen for a small endpoint of S and a goal 1 km away); such an end is
retried at the fractions NUDGES of the piece width inside the piece.

Worst-case work (fixed, data independent)
=========================================
E = number of finite endpoints of S: <= 2 MAX_STEERED_WHEELS = 64 from
admissible.admissible_intervals, <= MAX_ENDPOINTS = 2 MAX_INTERVALS = 34 for any accepted
interval list.  Per half branch (4 of them) there are NB <= 8 + 2 E breakpoints
(<= MAX_BREAKPOINTS = 76): 2 ends + 2 infinities + 1 + 1 zeros + 2 stationary
+ 1 + 1 per endpoint.
Work per half: insertion sort of NB values; NB candidate evaluations (which
also give |L1| - |L2| at the piece ends); for each of the NB - 1 pieces one
midpoint membership test, at most 2 x len(NUDGES) nudges and, only if feasible
with a sign change of |L1| - |L2|, ROOT_STEPS = N_BISECT + 1 root-finder steps
plus one candidate.  Per branch 2 stationary points of stat_newton evaluations
of G each (abi.p2a_max_stat: 8 in double, 0 in float).  Bound on point evaluations (abi.p2a_max_eval):
4 (NB + (NB - 1) (N_BISECT + 1 + 2 + 2 len(NUDGES))), i.e. 2,076 (E = 0) to
4,444 (E = 4) in double, 1,180 to 2,524 in float; the measured maximum over
the test goals is about 60 (about 300 for an S of 17 intervals).  A candidate costs a few
sin/cos and a membership scan of |S| intervals.  H == 0: at most 2 |S|^2
interval intersections and 2 candidates.  No recursion, no allocation (all
buffers have the fixed sizes above), no data-dependent loop bounds other than
the number of wheels / intervals (bounded by the constants).

The two implementations
=======================
This module and csrc/wl_plan2arc.c are the same search, function by function
(_branch_setup / wl_p2a_setup, _solve_branch / wl_p2a_solve_branch, ...), and
evaluate the same point maps (p2a_goal, p2a_eval, p2a_stat, p2a_reach: CasADi
graphs in wlgen/codegen/kinematics.py, here through their Python rendering, in C as
wl_maps.h).  Their constants are one table per precision in wlgen/abi.py
(PLANNER): this module uses the double set, the C its build's precision; the
work bound above is abi.p2a_max_eval, rendered into wl_abi.h.  The test suite
runs both (float and double C) against the dense reference.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from wlgen import abi
from wlgen.codegen import cgen, kinematics

__all__ = [
    "TwoArc",
    "rho_admissible",
    "plan_2arc",
    "MAX_STEERED_WHEELS",
    "MAX_INTERVALS",
    "MAX_BREAKPOINTS",
    "N_BISECT",
    "RHO_TOL_ABS",
    "RHO_TOL_REL",
    "HEADING_SNAP",
    "LENGTH_MAX",
]

PI = math.pi
TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi
INF = math.inf

# One set of constants for the Python planner and the C (wl_abi.h renders the same numbers).
MAX_STEERED_WHEELS = abi.MAX_STEERED_WHEELS  # = model.MAX_WHEELS: every vehicle file accepted
MAX_INTERVALS = abi.MAX_INTERVALS  # complement of <= W open intervals
MAX_ENDPOINTS = abi.MAX_ENDPOINTS  # (admissible_intervals gives at most 2 * MAX_STEERED_WHEELS)
MAX_BREAKPOINTS = abi.p2a_max_breakpoints(MAX_ENDPOINTS)  # per half branch, see the module docstring
_TOL = abi.PLANNER["double"]
N_BISECT = _TOL.n_bisect  # double: 2^-64 * pi is below one ulp of any beta in play
RHO_TOL_ABS = _TOL.rho_tol_abs  # m: slack at a finite endpoint of S ...
RHO_TOL_REL = _TOL.rho_tol_rel  # ... plus this fraction of |endpoint|
HEADING_SNAP = _TOL.heading_snap  # rad: |H| (mod 2 pi) at or below this is planned as H = 0
REACH_TOL_ABS = _TOL.reach_tol_abs  # m: the reach bound abi.p2a_reach_bound (the acceptance rule: _accept)
LENGTH_MAX = abi.P2A_LENGTH_MAX  # m: no arc longer than this is returned
# Costs within this fraction of the cheapest found so far tie; a tie goes to the smaller total
# |L1| + |L2|.  The optimum is often not unique (the longer arc, pinned on an endpoint of S,
# can come first or second, on the two branches, at exactly the same cost); without a rule the
# choice would follow the rounding, so the float C and this planner would pick different pairs.
TIE_REL = _TOL.tie_rel


_MAPS = None


def _maps():
    """The planner's point maps: Python renderings of the CasADi graphs the C evaluates (wl_maps.h)."""
    global _MAPS
    if _MAPS is None:
        lib = kinematics.library_maps()
        _MAPS = {name: cgen.python_function(lib[name].fn) for name in ("p2a_goal", "p2a_eval", "p2a_stat", "p2a_reach")}
    return _MAPS


@dataclass(frozen=True)
class TwoArc:
    """Arc 1 then arc 2; rho = inf for a straight arc (theta == 0)."""

    theta1: float
    L1: float
    rho1: float
    theta2: float
    L2: float
    rho2: float
    cost: float


# ---------------------------------------------------------------------------
# Admissible set S
# ---------------------------------------------------------------------------


def _sort(keys, n):
    for i in range(1, n):
        k = keys[i]
        j = i - 1
        while j >= 0 and keys[j] > k:
            keys[j + 1] = keys[j]
            j -= 1
        keys[j + 1] = k


def _slack(e):
    return RHO_TOL_ABS + RHO_TOL_REL * abs(e)


def rho_admissible(rho: float, intervals: Iterable[tuple[float, float]]) -> bool:
    """rho in S (with the documented endpoint slack); +-inf (straight) is always admissible."""
    rho = float(rho)
    if math.isnan(rho):
        return False
    if math.isinf(rho):
        return True
    return any(a - _slack(a) <= rho <= b + _slack(b) for a, b in intervals)


# ---------------------------------------------------------------------------
# Small math helpers (one C function each)
# ---------------------------------------------------------------------------


# TWO_PI - 2 pi: the rounding of 2 pi in double (the low part of a split 2 pi; wl_plan2arc.c's WL_P2A_TWO_PI_ERR).
TWO_PI_ERR = -2.4492935982947064e-16


def _wrap_pi(a):
    """a - 2 pi k in (-pi, pi], k an integer, as wl_p2a_wrap: fmod by TWO_PI is exact (a = k TWO_PI + w) and
    a - 2 pi k = w + k TWO_PI_ERR takes the rounding of TWO_PI out (fmod alone is k TWO_PI_ERR off).  An exact
    multiple of TWO_PI (w = 0) is k whole turns while k TWO_PI_ERR is within HEADING_SNAP (planned as 0 anyway)."""
    w = math.fmod(a, TWO_PI)
    k = math.floor((a - w) / TWO_PI + 0.5)
    d = k * TWO_PI_ERR
    if w != 0.0 or abs(d) > HEADING_SNAP:
        w += d
    if w > PI:  # one turn more: TWO_PI (its rounding once, not k times; -pi and pi stay one heading)
        w -= TWO_PI
    elif w <= -PI:
        w += TWO_PI
    return w


def _radius(length, half):
    """rho = L / theta of an arc of length `length` (at R) and half angle `half` (inf when straight):
    the chord's a / (2 sin half) without a sine, L being a half / sin half already."""
    if half == 0.0:
        return INF
    return length / (2.0 * half)


def _line_angle(A, B):
    """x in [-pi/2, pi/2] with A sin x - B cos x = 0 (one root mod pi); None if A = B = 0."""
    if A == 0.0 and B == 0.0:
        return None
    if A < 0.0:
        A = -A
        B = -B
    return math.atan2(B, A)


def _stationary_G(w, sc, cc):
    """(G(w), G'(w)), G(w) = sin w sin(w + c) - w sc (sc, cc = sin c, cos c): the map p2a_stat."""
    g, dg = _maps()["p2a_stat"](w, sc, cc)
    return g, dg


ROOT_STEPS = N_BISECT + abi.P2A_ROOT_N0  # _root: ITP's worst case for a final bracket of N_BISECT bisections
ROOT_TOL = _TOL.root_tol  # _root stops at a bracket this fraction of its first width (N_BISECT bisections')


def _root(f, lo, hi, flo, fhi):
    """Narrow a sign change of f bracketed by [lo, hi] (flo = f(lo), fhi = f(hi) of opposite signs) and
    return the midpoint of the final bracket (wl_p2a_root_* in C, the same steps).

    The ITP method (Oliveira and Takahashi, ACM TOMS 47(1), 2020): each trial point is the regula
    falsi point, moved towards the midpoint by kappa w^2 (kappa = abi.P2A_ITP_K1 / first width), then
    projected into the ball about the midpoint that keeps the worst case: after j steps the bracket is
    no wider than 2^-j of the first width times 2^n0.  So ROOT_STEPS = N_BISECT + n0 steps
    (n0 = abi.P2A_ROOT_N0) always leave a bracket no wider than N_BISECT bisection steps would, and on
    a smooth f the steps converge superlinearly.  It stops at that width, at two adjacent
    floating-point numbers (no trial point strictly inside) or when f is exactly 0 at a trial point."""
    w0 = hi - lo
    tol = ROOT_TOL * w0
    rad0 = w0 * 2.0 ** (abi.P2A_ROOT_N0 - 1)  # eps 2^(n_max - j) with eps = tol / 2, n_max = ROOT_STEPS, j = 0
    kappa = abi.P2A_ITP_K1 / w0
    for _ in range(ROOT_STEPS):
        w = hi - lo
        if not w > tol:
            break
        mid = 0.5 * (lo + hi)
        xf = (fhi * lo - flo * hi) / (fhi - flo)  # regula falsi; NaN from infinite values
        if not lo <= xf <= hi:
            xf = mid
        d = kappa * w * w
        sigma = 1.0 if mid >= xf else -1.0
        xt = xf + sigma * d if d <= abs(mid - xf) else mid
        rad = rad0 - 0.5 * w
        x = xt if abs(xt - mid) <= rad else mid - sigma * rad
        if not lo < x < hi:
            x = mid
            if not lo < x < hi:
                break  # the bracket is two adjacent numbers
        fx = f(x)
        rad0 *= 0.5
        if fx == 0.0:
            return x
        if (fx > 0.0) == (flo > 0.0):
            lo, flo = x, fx
        else:
            hi, fhi = x, fx
    return 0.5 * (lo + hi)


def _stationary(c):
    """The non-trivial root of G(w) = sin w sin(w + c) - w sin c in [-pi/2, pi/2], or None.

    G is the numerator of d/dw [sin(w + c) w / sin w]; see the module docstring.  The root lies
    between ws = pi/2 - c (mod pi), the end where G' = 2 cos(w + c) sin w vanishes, and pi/2 or
    -pi/2 on ws's side, and exists when G changes sign there.  G at the ends is closed-form:
    sin(ws + c) = (-1)^m and sin ws = (-1)^m cos c (ws = pi/2 - c - m pi), so G(ws) = cos c - ws sin c,
    and G(+-pi/2) = cos c -+ (pi/2) sin c.

    G(w; c + pi) = -G(w; c) and G(-w; -c) = G(w; c), so the root is ws P(|ws|) for one function P
    of |ws| in (0, pi/2 - atan(2/pi)] (beyond it G keeps its sign on the bracket).
    abi.P2A_STAT_POLY approximates P to 1.1e-8 relative.  The tolerances' stat_newton Newton steps
    on G finish it: none in float, where that first point is already as close as G's rounding can
    tell; two in double, the relative error squaring per step.  A step that would leave the
    bracket, or a zero G', ends them.  So the work is fixed (at most stat_newton evaluations of G)
    and there is no search (tests/test_root.py checks the result against 60-digit roots).
    """
    sc, cc = math.sin(c), math.cos(c)
    ws = math.remainder(HALF_PI - c, PI)
    if ws > 0.0:
        lo, hi = ws, HALF_PI
    elif ws < 0.0:
        lo, hi = -HALF_PI, ws
    else:
        return None
    glo = cc - lo * sc
    ghi = cc - hi * sc
    if glo == 0.0:
        return lo
    if ghi == 0.0:
        return hi
    if (glo > 0.0) == (ghi > 0.0):
        return None
    z = abs(ws)
    p = 0.0
    for coef in reversed(abi.P2A_STAT_POLY):
        p = p * z + coef
    w = min(max(ws * p, lo), hi)
    for _ in range(_TOL.stat_newton):
        g, dg = _stationary_G(w, sc, cc)
        if g == 0.0 or dg == 0.0:
            break
        x = w - g / dg
        if not lo <= x <= hi:
            break
        w = x
    return w


def _add_mod_pi(buf, n, base, lo, hi):
    """Append the member of base + k pi lying in [lo, hi], if any.

    [lo, hi] is half a branch domain, shorter than pi, so at most one member fits.
    (A member lost to rounding at an end is within rounding of that end, which is a
    breakpoint itself.)
    """
    k = math.ceil((lo - base) / PI)
    v = base if k == 0 else base + k * PI
    if lo <= v <= hi:
        buf[n] = v
        n += 1
    return n


def _add_point(buf, n, v, lo, hi):
    if v is not None and lo <= v <= hi:
        buf[n] = v
        n += 1
    return n


# ---------------------------------------------------------------------------
# One branch Theta = 2h
# ---------------------------------------------------------------------------


class _Branch:
    """Constants of one branch (a C struct)."""

    __slots__ = ("r", "h", "hr", "shr", "sigma", "sh", "psi", "theta", "tlo", "thi", "blo", "bhi", "cpsi", "spsi", "k")


def _branch_setup(hm, shr, k, half, r, phi):
    """Half `half` (0: lower, 1: upper t) of branch k (0: Theta = H; 1: Theta = H -+ 2 pi); shr = sin(hm / 2),
    the same for every half (computed once per solve).

    hm is the wrapped heading, hm != 0.  h = Theta / 2 = hr + (0 or -+pi) with
    hr = H / 2, so sin h = sigma sin hr (sigma = +-1): everything that can be small
    near the singular H -> 0 is computed from hr.  The goal direction is used modulo
    pi (phi' = phi + n pi, r' = (-1)^n r), n chosen so that the cheap region
    beta in [0, hr] (both chords short) nearest to this half of the domain is at
    beta ~ 0: wherever the cost is moderate, beta is then a small number with full
    relative precision.  (One choice per half, because a near-singular branch has
    cheap regions just inside one end and just outside the other end of its domain.)
    """
    hh = 0.5 * hm
    br = _Branch()
    br.hr = hh
    br.shr = shr
    if k == 0:
        br.theta = hm
        br.sigma = 1.0
        if hh >= 0.0:
            tlo, thi = hh - HALF_PI, HALF_PI
        else:
            tlo, thi = -HALF_PI, hh + HALF_PI
    else:
        br.sigma = -1.0
        if hm > 0.0:
            br.theta = hm - TWO_PI
            tlo, thi = -HALF_PI, hh - HALF_PI
        else:
            br.theta = hm + TWO_PI
            tlo, thi = hh + HALF_PI, HALF_PI
    tmid = 0.5 * (tlo + thi)
    if half == 0:
        br.tlo, br.thi = tlo, tmid
    else:
        br.tlo, br.thi = tmid, thi
    br.h = 0.5 * br.theta
    br.sh = br.sigma * br.shr
    # cheap-region centre (in t) phi - h + hr/2, moved by n pi next to this half's centre
    n = round((0.5 * (br.tlo + br.thi) - (phi - br.h + 0.5 * hh)) / PI)
    br.r = r if n % 2 == 0 else -r
    br.psi = (phi + n * PI) - br.h
    br.cpsi = math.cos(br.psi)
    br.spsi = math.sin(br.psi)
    br.blo = br.tlo - br.psi
    br.bhi = br.thi - br.psi
    br.k = (br.r, br.sigma, br.shr, br.hr, br.psi, br.tlo, br.thi, br.h)  # kinematics.BRANCH_FIELDS
    return br


def _eval(br, beta):
    """(t, u, a, b, L1, L2) at beta: a = r sin(beta) / sin h, b = r sin(h - beta) / sin h (the map p2a_eval;
    sin(h - beta) / sin h == sin(hr - beta) / sin hr, t and u clamped into their ranges)."""
    return _maps()["p2a_eval"](beta, br.k)


def _absdiff(br, beta):
    _, _, _, _, L1, L2 = _eval(br, beta)
    return abs(L1) - abs(L2)


def _feasible_at(br, beta, intervals):
    """(both ICRs at beta in S, |L1| - |L2| there: the root search's first trial is often beta)."""
    t, u, _, _, L1, L2 = _eval(br, beta)
    ok = rho_admissible(_radius(L1, t), intervals) and rho_admissible(_radius(L2, u), intervals)
    return ok, abs(L1) - abs(L2)


class _Best:
    __slots__ = ("cost", "arc", "total", "min_cost")

    def __init__(self):
        self.cost = INF
        self.arc = None
        self.total = INF
        self.min_cost = INF


def _within_tie(cost, best):
    """cost could still be chosen (cheaper, or tied with the cheapest found so far)."""
    return best.arc is None or cost <= best.min_cost * (1.0 + TIE_REL)


def _better(cost, total, best):
    if best.arc is None:
        return cost < INF
    if cost < best.cost * (1.0 - TIE_REL):
        return True
    return cost <= best.min_cost * (1.0 + TIE_REL) and total < best.total * (1.0 - TIE_REL)


NOT_CHEAPER, ACCEPTED, REJECTED = 0, 1, 2
NUDGES = _TOL.nudges  # fractions of a piece's width, see _solve_branch


def _accept(best, th1, L1, rho1, th2, L2, rho2, goal, intervals):
    """Record the candidate if it is cheaper, admissible and reaches the goal."""
    cost = 2.0 * max(abs(L1), abs(L2))
    if not _better(cost, abs(L1) + abs(L2), best):
        return NOT_CHEAPER
    if not (rho_admissible(rho1, intervals) and rho_admissible(rho2, intervals)):
        return REJECTED
    if not cost <= 2.0 * LENGTH_MAX:
        return REJECTED  # an arc longer than LENGTH_MAX
    xg, yg, r = goal
    total = abs(L1) + abs(L2)
    if _reach_too_long(abi.p2a_reach_bound(r, "double"), total):
        return REJECTED  # the rounding charge alone exceeds the reach bound: abi.p2a_reach_ok fails whatever res >= 0
    (res,) = _maps()["p2a_reach"]((th1, L1, th2, L2), (xg, yg))
    if not abi.p2a_reach_ok(res, r, total, "double"):
        return REJECTED
    best.cost = cost
    best.total = abs(L1) + abs(L2)
    best.min_cost = min(best.min_cost, cost)
    best.arc = (th1, L1, rho1, th2, L2, rho2)
    return ACCEPTED


def _consider(br, beta, intervals, goal, best, e=None):
    """The candidate at beta; e: _eval(br, beta) when the caller has it already."""
    t, u, _, _, L1, L2 = _eval(br, beta) if e is None else e
    if not _within_tie(2.0 * max(abs(L1), abs(L2)), best):
        return NOT_CHEAPER
    th1 = 2.0 * t
    th2 = br.theta - th1
    if th2 > PI:
        th2 = PI
    elif th2 < -PI:
        th2 = -PI
    return _accept(best, th1, L1, _radius(L1, t), th2, L2, _radius(L2, u), goal, intervals)


def _consider_inward(br, end, other, intervals, goal, best):
    """A piece end that rounding put just outside S: try points slightly inside the piece."""
    for f in NUDGES:
        if _consider(br, end + f * (other - end), intervals, goal, best) != REJECTED:
            return


def _branch_stationary(br):
    """t of the stationary point of L1 and of L2 (None: none).  Invariant under psi -> psi + n pi."""
    ts = _stationary(-br.psi)  # L1 in t: sin(t - psi) t / sin t
    us = _stationary(br.psi)  # L2 in u: sin(u + psi) u / sin u
    return ts, (None if us is None else br.h - us)


def _piece_bound(l1a, l1b, l2a, l2b):
    """A lower bound on 2 max(|L1|, |L2|) inside a piece whose ends have |L1| = l1a, l1b and |L2| = l2a, l2b.

    |L1| and |L2| are monotone on a piece (see the module docstring), so each is at least its smaller
    end value everywhere in it; shrunk by PRUNE_REL.  NaN gives NaN (no pruning); comparisons as in C."""
    m1 = l1a if l1a < l1b else l1b
    m2 = l2a if l2a < l2b else l2b
    m = m1 if m1 > m2 else m2
    return 2.0 * (1.0 - PRUNE_REL) * m


# The sines' absolute error in one evaluation of a chord (_half_skip) or, times x / sin x < 2, of |L|
# (_piece_too_long), per unit of |r / sin hr|: libm's error and the rounding of hr - beta (|hr - beta| < 8), with room
# to spare (the float C: 1e-6, its kernels' WL_SINCOS_ERR and more); a bound compares two evaluations: twice this.
SIN_SLOP = 4e-15


def _reach_too_long(bound, total):
    """The reach rule (abi.p2a_reach_ok) fails whatever the residual res >= 0: the rounding charge of total alone
    exceeds the bound (NaN too)."""
    return not _TOL.reach_err_rel * total <= bound


def _chord_min(ca, cb, slop):
    """The smaller |chord| at the ends ca, cb of a half, less slop, if the chord keeps one sign over it (else 0)."""
    if (ca > 0.0 and cb > 0.0) or (ca < 0.0 and cb < 0.0):
        a, b = abs(ca), abs(cb)
        return (a if a < b else b) - slop
    return 0.0


def _half_skip(br, elo, ehi, goal, best):
    """No candidate of a half branch could be chosen, from the evaluations elo, ehi at its ends (lo, hi: the first
    and last breakpoints).

    An arc is no shorter than its chord: |L1| = |a| t / sin t >= |a| = |r sin(beta) / sin hr| and |L2| >= |b| =
    |r sin(hr - beta) / sin hr|.  A half is shorter than pi, so a chord that has one sign at both ends has no zero
    on the half, and |sin| is concave between its zeros: the chord is at least its smaller end value everywhere on
    it, less the sines' error (SIN_SLOP r / |sin hr| per evaluation, two of them).  So every candidate of the half
    (breakpoints, nudges, crossings: all in [lo, hi]) costs at least 2 max of the two bounds, and its |L1| + |L2| is
    at least their sum (both shrunk by PRUNE_REL).  The half is skipped when the cost bound exceeds the cheapest
    cost found so far by more than TIE_REL (the candidates could not be chosen: _consider finds them not cheaper,
    now and later, since min_cost only falls) or when the reach rule fails on the length bound alone (_accept
    rejects them all): nothing of the half would be accepted, so the result is the same.  NaN skips nothing."""
    slop = 2.0 * SIN_SLOP * abs(br.r / br.shr)
    ma = _chord_min(elo[2], ehi[2], slop)
    mb = _chord_min(elo[3], ehi[3], slop)
    cost_lb = 2.0 * (1.0 - PRUNE_REL) * (ma if ma > mb else mb)
    if best.arc is not None and cost_lb > best.min_cost * (1.0 + TIE_REL):
        return True
    return _reach_too_long(abi.p2a_reach_bound(goal[2], "double"), (1.0 - PRUNE_REL) * (ma + mb))


def _piece_too_long(br, L1, L2, i, goal):
    """The reach rule fails on every point of the piece [bp[i], bp[i + 1]]: |L1| and |L2| are monotone on it, so
    |L1| + |L2| is at least the sum of their smaller end values, less their sines' error (the |L|'s: x / sin x < 2),
    shrunk by PRUNE_REL (the nudges and the crossing of the piece would all be rejected)."""
    slop = 4.0 * SIN_SLOP * abs(br.r / br.shr)
    a1, b1, a2, b2 = abs(L1[i]), abs(L1[i + 1]), abs(L2[i]), abs(L2[i + 1])
    m1 = a1 if a1 < b1 else b1
    m2 = a2 if a2 < b2 else b2
    return _reach_too_long(abi.p2a_reach_bound(goal[2], "double"), (1.0 - PRUNE_REL) * (m1 + m2 - slop))


def _gap(intervals, rho, m):
    """The gap of S widened by its endpoint slack (the number of its intervals below) that rho lies in, more than m
    from every interval; -1: rho is within m of an interval, or NaN (C: wl_p2a_gap)."""
    below = 0
    for a, b in intervals:
        if rho > (b + _slack(b)) + m:
            below += 1
        elif not rho < (a - _slack(a)) - m:
            return -1  # near or inside this interval, or NaN
    return below


OUT_TMIN = 0.015625  # |t| (or |u|) at both ends of a piece at least this for _arc_out: sin t stays away from 0


def _arc_out(br, intervals, ta, tb, la, lb):
    """One ICR (half angle t, length L at the ends a, b of a piece) is outside S on the whole piece, its midpoint
    included as _feasible_at computes it.

    With t of one sign at both ends and |t| >= OUT_TMIN, rho = L / (2 t) = r sin(.) / (2 sin hr sin t) has no pole on
    the piece and is monotone there (d rho1 / d beta = r' sin psi / (2 sin h sin^2 t); rho2 likewise), so it stays
    between its end values: both ends in one gap of S (widened by the slack) by more than the margin m put the whole
    piece there, and rho computed anywhere on it is within the sines' and the divisions' error of the exact one
    (float C: relative 1e-5 + 1e-7 r / (|sin hr| |t|)), far less than m.  So the midpoint test would find the piece
    infeasible: skipping it changes nothing."""
    aa, ab = abs(ta), abs(tb)
    tmin = aa if aa < ab else ab
    if not tmin >= OUT_TMIN or ((ta > 0.0) != (tb > 0.0)):
        return False
    ra = la / (2.0 * ta)
    rb = lb / (2.0 * tb)
    m = PRUNE_REL * (abs(ra) + abs(rb)) + 64.0 * SIN_SLOP * abs(br.r / br.shr) / tmin
    g = _gap(intervals, ra, m)
    return g >= 0 and g == _gap(intervals, rb, m)


def _tu(br, beta):
    """t = beta + psi and u = h - t at beta: the map p2a_eval's values but for its clamps into [tlo, thi] and
    [-pi/2, pi/2], which only take out rounding (beta is in [blo, bhi]); _arc_out's margin covers that."""
    t = beta + br.psi
    return t, br.h - t


def _piece_out(br, intervals, bl, bh, la1, lb1, la2, lb2):
    """No point of the piece [bl, bh] is feasible, known from its ends' L1 and L2 without evaluating its midpoint:
    rho1 or rho2 outside S all along it (_arc_out)."""
    ta, ua = _tu(br, bl)
    tb, ub = _tu(br, bh)
    return _arc_out(br, intervals, ta, tb, la1, lb1) or _arc_out(br, intervals, ua, ub, la2, lb2)


def _whole_line(intervals):
    """S is the whole line (C: wl_p2a_set_t.all)."""
    return len(intervals) == 1 and intervals[0][0] == -math.inf and intervals[0][1] == math.inf


def _inf_inside(intervals):
    """S holds a neighbourhood of rho = infinity (an interval unbounded below and one unbounded above)."""
    return any(a == -math.inf for a, _ in intervals) and any(b == math.inf for _, b in intervals)


def _solve_branch(br, ts, tu, intervals, endpoints, n_end, goal, best, inf_inside=False):
    """All candidates of one (half) branch; ts, tu: t of the stationary points of L1, L2; inf_inside:
    _inf_inside(intervals)."""
    lo, hi = br.blo, br.bhi
    status = [NOT_CHEAPER] * MAX_BREAKPOINTS
    L1 = [0.0] * MAX_BREAKPOINTS  # L1 and L2 at each breakpoint, for the pieces
    L2 = [0.0] * MAX_BREAKPOINTS
    elo, ehi = _eval(br, lo), _eval(br, hi)  # the first and the last breakpoint's evaluations
    if _half_skip(br, elo, ehi, goal, best):
        return  # no candidate of the half could be chosen
    # lo is bp[0] (the sort below is stable): considered first
    L1[0], L2[0] = elo[4], elo[5]
    status[0] = _consider(br, lo, intervals, goal, best, elo)
    bp = [0.0] * MAX_BREAKPOINTS
    n = 0
    n = _add_point(bp, n, lo, lo, hi)
    n = _add_point(bp, n, hi, lo, hi)
    if not inf_inside or br.cpsi == 0.0:  # see breakpoint 2 of the module docstring
        n = _add_point(bp, n, -br.psi, lo, hi)  # t = 0
        n = _add_point(bp, n, br.h - br.psi, lo, hi)  # u = 0
    n = _add_mod_pi(bp, n, 0.0, lo, hi)  # L1 = 0
    n = _add_mod_pi(bp, n, br.hr, lo, hi)  # L2 = 0 (beta = h = hr mod pi)
    if ts is not None:
        n = _add_point(bp, n, ts - br.psi, lo, hi)  # L1 stationary
    if tu is not None:
        n = _add_point(bp, n, tu - br.psi, lo, hi)  # L2 stationary
    two_sh = 2.0 * br.sh
    for i in range(n_end):
        e = endpoints[i]
        be = _line_angle(br.r - e * two_sh * br.cpsi, e * two_sh * br.spsi)
        if be is not None:
            n = _add_mod_pi(bp, n, be, lo, hi)  # rho1 = e
            n = _add_mod_pi(bp, n, br.hr + be, lo, hi)  # rho2 = e
    _sort(bp, n)

    for i in range(1, n):
        # bp[n - 1] is hi when it is not 0 (every breakpoint is in [lo, hi]; a nonzero value equal to hi is hi)
        e = ehi if i == n - 1 and bp[i] != 0.0 else _eval(br, bp[i])
        L1[i], L2[i] = e[4], e[5]
        status[i] = _consider(br, bp[i], intervals, goal, best, e)
    for i in range(n - 1):
        bl = bp[i]
        bh = bp[i + 1]
        dl = abs(L1[i]) - abs(L2[i])
        dh = abs(L1[i + 1]) - abs(L2[i + 1])
        crossing = (dl > 0.0 and dh < 0.0) or (dl < 0.0 and dh > 0.0)
        if not bh > bl:
            continue
        if not crossing and status[i] != REJECTED and status[i + 1] != REJECTED:
            continue  # nothing inside the piece to look at: its ends were candidates already
        if best.arc is not None and _piece_bound(
            abs(L1[i]), abs(L1[i + 1]), abs(L2[i]), abs(L2[i + 1])
        ) > best.min_cost * (1.0 + TIE_REL):
            continue  # no point of the piece could be chosen: skip its midpoint, nudges and crossing
        if _piece_too_long(br, L1, L2, i, goal):
            continue  # no point of the piece is short enough to be accepted
        mid = 0.5 * (bl + bh)
        dmid = None
        if not _whole_line(intervals):
            # an accepted end has both ICRs in S: _piece_out cannot hold, so it is not computed
            if (
                status[i] != ACCEPTED
                and status[i + 1] != ACCEPTED
                and _piece_out(br, intervals, bl, bh, L1[i], L1[i + 1], L2[i], L2[i + 1])
            ):
                continue  # an ICR outside S all along the piece: the midpoint's is too
            ok, dmid = _feasible_at(br, mid, intervals)
            if not ok:
                continue
        # else: every ICR is admissible, the midpoint's too (every value is finite, so no ICR is NaN)
        # The ends of a feasible piece are admissible (S is closed) but rounding can put
        # the computed rho a few slacks outside (e.g. a small endpoint of S, far goal).
        if status[i] == REJECTED:
            _consider_inward(br, bl, bh, intervals, goal, best)
        if status[i + 1] == REJECTED:
            _consider_inward(br, bh, bl, intervals, goal, best)
        if crossing:
            f = lambda m, mid=mid, dmid=dmid: dmid if dmid is not None and m == mid else _absdiff(br, m)  # noqa: E731
            _consider(br, _root(f, bl, bh, dl, dh), intervals, goal, best)


# ---------------------------------------------------------------------------
# H == 0: S-curves and the straight line
# ---------------------------------------------------------------------------


def _nearest_in_pair_intersection(target, D, intervals):
    """Point of S intersected with (S + D) nearest to target, or None."""
    best_v = None
    best_d = INF
    for a1, b1 in intervals:
        for a2, b2 in intervals:
            lo = max(a1, a2 + D)
            hi = min(b1, b2 + D)
            if lo > hi:
                continue
            v = min(max(target, lo), hi)
            d = abs(v - target)
            if d < best_d:
                best_d = d
                best_v = v
    return best_v


def _solve_scurve(xg, yg, r, intervals, goal, best):
    if r == 0.0:
        best.cost = best.total = best.min_cost = 0.0
        best.arc = (0.0, 0.0, INF, 0.0, 0.0, INF)
        return
    if xg > 0.0:
        cands = (math.atan2(yg, xg),)
    elif xg < 0.0:
        cands = (math.atan2(-yg, -xg),)
    else:
        cands = (HALF_PI, -HALF_PI)
    for t in cands:
        s = xg * math.cos(t) + yg * math.sin(t)
        if t == 0.0:
            _accept(best, 0.0, 0.5 * s, INF, 0.0, 0.5 * s, INF, goal, intervals)
            continue
        D = s / (2.0 * math.sin(t))
        v1 = _nearest_in_pair_intersection(0.5 * D, D, intervals)
        if v1 is None:
            continue
        v2 = v1 - D
        _accept(best, 2.0 * t, 2.0 * t * v1, v1, -2.0 * t, -2.0 * t * v2, v2, goal, intervals)


# ---------------------------------------------------------------------------
# Entry point
# ---------------------------------------------------------------------------


def _check_intervals(intervals):
    iv = tuple((float(a), float(b)) for a, b in intervals)
    if len(iv) > MAX_INTERVALS:
        raise ValueError(f"at most {MAX_INTERVALS} intervals")
    for a, b in iv:
        if math.isnan(a) or math.isnan(b) or a > b:
            raise ValueError("intervals must be (a, b) with a <= b, not NaN")
    return iv


PRUNE_REL = 1e-3  # the lower bound of _branch_bound is used shrunk by this fraction (rounding, clamps)


def _branch_bound(theta_abs, r, rho_lb):
    """A lower bound on 2 max(|L1|, |L2|) of any candidate a branch with |Theta| = theta_abs can accept.

    2 max(|L1|, |L2|) >= |L1| + |L2|, and |L1| + |L2| >= r: the chords of the two arcs take R to
    its goal, at distance r, and an arc is no shorter than its chord (up to the reach tolerance).  An arc
    about an ICR at distance |rho| from R turns by |theta| = |L| / |rho|, and every accepted rho has
    |rho| >= rho_lb (the tightest |rho| in S less the endpoint slack), so |L1| + |L2| >= (|theta1| +
    |theta2|) rho_lb >= |Theta| rho_lb.  Shrunk by PRUNE_REL and the absolute reach tolerance."""
    return (1.0 - PRUNE_REL) * max(r, theta_abs * rho_lb) - REACH_TOL_ABS


def plan_2arc(
    x: float, y: float, heading: float, x_ref: float, intervals: Sequence[tuple[float, float]]
) -> TwoArc | None:
    """Cheapest admissible arc pair bringing the origin to (x, y, heading); None if none exists."""
    x = float(x)
    y = float(y)
    heading = float(heading)
    x_ref = float(x_ref)
    if not all(math.isfinite(v) for v in (x, y, heading, x_ref)):
        raise ValueError("plan_2arc: non-finite input")
    intervals = _check_intervals(intervals)

    hm = _wrap_pi(heading)
    xg, yg, r, phi = _maps()["p2a_goal"](x, y, hm, x_ref)  # R goal: (x + x_ref (cos H - 1), y + x_ref sin H)
    goal = (xg, yg, r + abs(x_ref))  # the r of the reach bound: R's goal carries x_ref's rounding too (C: reach_r)
    best = _Best()

    if abs(hm) <= HEADING_SNAP:
        _solve_scurve(xg, yg, r, intervals, goal, best)
    else:
        endpoints = abi.icr_endpoints(intervals)
        n_end = len(endpoints)
        rho_min = abi.tightest_radius(intervals)
        rho_lb = max(0.0, rho_min - _slack(rho_min))
        inf_inside = _inf_inside(intervals)
        shr = math.sin(0.5 * hm)
        for k in (0, 1):
            # the branch Theta = H -+ 2 pi (|Theta| = 2 pi - |H|) is skipped when no candidate of it
            # could come within TIE_REL of the cheapest found on Theta = H
            if (
                k == 1
                and best.arc is not None
                and _branch_bound(TWO_PI - abs(hm), r, rho_lb) > best.min_cost * (1.0 + TIE_REL)
            ):
                break
            br = _branch_setup(hm, shr, k, 0, r, phi)
            ts, tu = _branch_stationary(br)  # invariant under psi -> psi + n pi: the same for both halves
            for half in (0, 1):
                if half:
                    br = _branch_setup(hm, shr, k, 1, r, phi)
                _solve_branch(br, ts, tu, intervals, endpoints, n_end, goal, best, inf_inside)

    if best.arc is None:
        return None
    th1, L1, rho1, th2, L2, rho2 = best.arc
    cost = abs(L1) + abs(L2) + abs(abs(L1) - abs(L2))
    return TwoArc(th1, L1, rho1, th2, L2, rho2, cost)
