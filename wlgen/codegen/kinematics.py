"""The vehicle's kinematic maps as CasADi SX expressions: the single source of truth.

Every position move and every velocity command reduces to a constant body
twist (vx, vy, w) at the origin, applied for unit time (position) or per
second (velocity).  The wheel map turns a twist into each wheel's contact-point
velocity, steer line and rolling magnitude; the command maps turn commands into
twists; ``exp`` turns a twist into the pose it produces.  No radius appears
anywhere, so straight lines, point turns and ICRs on a wheel need no special
case in the maps themselves.

Two groups: ``vehicle_maps`` depend on the vehicle's geometry and are emitted
into its own C with the constants folded (the wheel map, the velocity map);
``library_maps`` take the vehicle's numbers (x_ref) as inputs and are emitted
once into the C library (``csrc/wl_maps.h``): the 1-arc and single-arc solves,
SE(2) exp and composition, segment geometry and the 2-arc planner's point maps.

Every backend uses exactly these expressions: the Python backend evaluates the
``casadi.Function`` objects in double precision, the Python 2-arc planner a
Python rendering of the same SX graphs (``cgen.python_function``, checked
against ``casadi.Function``), the C the code ``cgen`` emits from them.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import casadi as cs

from wlgen import exact
from wlgen.frontend.model import FULLY, PARTIALLY, SKID, Vehicle

#: Below this |theta| the series forms of sin(t)/t and (1-cos t)/t are used:
#: their truncation error (t^4/120, t^5/720) is below float and double rounding there.
SERIES_EPS = 1e-3


def _sinc(t):
    """sin(t)/t without ever dividing by zero (both branches are evaluated)."""
    small = cs.fabs(t) < SERIES_EPS
    safe = cs.if_else(small, 1.0, t)
    return cs.if_else(small, 1.0 - t * t / 6.0, cs.sin(safe) / safe)


def _cosc(t):
    """(1 - cos t)/t, finite at 0."""
    small = cs.fabs(t) < SERIES_EPS
    safe = cs.if_else(small, 1.0, t)
    return cs.if_else(small, t / 2.0 - t * t * t / 24.0, (1.0 - cs.cos(safe)) / safe)


def _wrap(h):
    """Heading into [-pi, pi] (atan2 gives (-pi, pi]; -pi only from rounding)."""
    return cs.atan2(cs.sin(h), cs.cos(h))


@dataclass(frozen=True)
class Expr:
    """One map: a CasADi Function with named scalar/vector inputs and outputs."""

    name: str
    fn: cs.Function
    doc: str
    #: Outputs that are per-wheel vectors (lists even for a one-wheel vehicle).
    vectors: tuple = ()

    @property
    def in_names(self) -> list[str]:
        return [self.fn.name_in(i) for i in range(self.fn.n_in())]

    @property
    def out_names(self) -> list[str]:
        return [self.fn.name_out(i) for i in range(self.fn.n_out())]


def _fn(name, ins, outs, doc, vectors=()):
    fi = [v for _, v in ins]
    fo = [v for _, v in outs]
    fn = cs.Function(name, fi, fo, [k for k, _ in ins], [k for k, _ in outs], {"cse": True})
    return Expr(name, fn, doc, tuple(vectors))


def vehicle_maps(vehicle: Vehicle) -> dict:
    """The maps that depend on the vehicle's geometry, emitted into its own C (constants folded).

    ``wheels`` is the hot path of the velocity IK and of every segment; ``velocity_twist``
    folds the vehicle class.  Everything else is a library map (``library_maps``).
    """
    xr = vehicle.x_ref
    exprs = {}

    # -- wheel map: twist at the origin -> per-wheel velocity, steer line, rolling magnitude
    tw = cs.SX.sym("twist", 3)
    vx, vy, w = tw[0], tw[1], tw[2]
    ang, mag = [], []
    for wh in vehicle.wheels:
        u_x = vx - w * wh.y
        u_y = vy + w * wh.x
        if wh.steered:
            ang.append(cs.atan2(u_y, u_x))
            mag.append(cs.sqrt(u_x * u_x + u_y * u_y))
        else:
            # A fixed wheel rolls along body x; lateral motion (skid) is slip, ignored.
            ang.append(cs.SX(0.0))
            mag.append(u_x)
    outs = [("ang", cs.vertcat(*ang)), ("mag", cs.vertcat(*mag))]
    doc = (
        "twist (vx, vy, w) at the origin -> per wheel: line-of-travel angle and rolling magnitude "
        "(the signed x velocity for fixed wheels)"
    )
    if vehicle.has_offsets:
        # Steering-axis offsets: the contact point P = S + D (-sin a, cos a) lies on the axle, so the yaw term of
        # its velocity, w x (P - S) = -w D (cos a, sin a), is along the heading whatever the angle a: the steer
        # angle is S's line of travel and the rim speed gains -w D, the same for either representation.
        outs.append(("roll", cs.vertcat(*[-w * float(wh.offset) for wh in vehicle.wheels])))
        doc += "; roll: the steering-axis offsets' term -w D added to every drive"
    exprs["wheels"] = _fn("wheels", [("twist", tw)], outs, doc, vectors=tuple(k for k, _ in outs))

    # -- velocity command -> twist
    v, crab, wz = cs.SX.sym("v"), cs.SX.sym("crab"), cs.SX.sym("w")
    if vehicle.kind == FULLY:
        vt = cs.vertcat(v * cs.cos(crab), v * cs.sin(crab), wz)
    elif vehicle.kind == PARTIALLY:
        # R = (xr, 0) must not move sideways: vy + w*xr = 0.
        vt = cs.vertcat(v, -wz * xr, wz)
    else:
        vt = cs.vertcat(v, cs.SX(0.0) * v, wz)
    exprs["velocity_twist"] = _fn(
        "velocity_twist",
        [("v", v), ("crab", crab), ("w", wz)],
        [("twist", vt)],
        "velocity command -> body twist at the origin",
    )
    return exprs


#: w / sin w at w = 0 is the quotient at this w instead (exactly 1 in float and double: sin of it is
#: itself); any other w, however small, gives its own quotient, within 2 ulp in double (sin w is
#: correctly rounded there) and within WL_XCSC_ERR in float (the C's WL_XCSC kernel).
T_OVER_SIN_AT_ZERO = 1e-30

#: Layout of the branch-constant vector ``br`` of p2a_eval (wl_plan2arc.c fills it).
BRANCH_FIELDS = ("r", "sigma", "shr", "hr", "psi", "tlo", "thi", "h")


def _t_over_sin(w):
    """w / sin w, 1 at w = 0: one compare and one add guard the quotient (which the C emits as WL_XCSC)."""
    safe = w + cs.if_else(w == 0, T_OVER_SIN_AT_ZERO, 0.0)
    return safe / cs.sin(safe)


@functools.cache
def library_maps() -> dict:
    """The maps every vehicle shares, with the vehicle's numbers (x_ref) as inputs.

    Emitted once into the C library (csrc/wl_maps.h, ``wl_map_<name>``) and evaluated by the
    Python backend and the Python 2-arc planner: one source for each formula.
    """
    exprs = {}
    xr = cs.SX.sym("x_ref")

    # -- 1-arc (length at R, heading change) -> twist at the origin
    L, H = cs.SX.sym("length"), cs.SX.sym("heading")
    exprs["arc_twist"] = _fn(
        "arc_twist",
        [("length", L), ("heading", H), ("x_ref", xr)],
        [("twist", cs.vertcat(L, -H * xr, H))],
        "1-arc about an ICR on the reference line x = x_ref -> twist at the origin",
    )

    # -- move(x, y) about an ICR on the reference line, the short way.
    # exp(twist) puts the origin at s(H) Rot(H/2) (L, -H xr), s = sinc(H/2); its
    # second component gives tan(H/2) = y / (x - 2 xr), the first gives L.
    x, y = cs.SX.sym("x"), cs.SX.sym("y")
    d = x - 2.0 * xr
    sg = cs.if_else(d < 0, -1.0, 1.0)
    half = cs.atan2(y * sg, cs.fabs(d))  # in [-pi/2, pi/2], so |H| <= pi; fabs: -0.0 must not mean pi
    Lm = (cs.cos(half) * x + cs.sin(half) * y) / _sinc(half)
    exprs["move_arc"] = _fn(
        "move_arc",
        [("x", x), ("y", y), ("x_ref", xr)],
        [("length", Lm), ("heading", 2.0 * half)],
        "goal position of the origin -> (length at R, heading change) of the single arc",
    )

    # -- fully steered single arc (ICR anywhere) reaching a pose: twist = Rot(-H/2) p / sinc(H/2)
    Hg = cs.SX.sym("heading")
    hn = _wrap(Hg)
    c, s = cs.cos(hn / 2.0), cs.sin(hn / 2.0)
    k = 1.0 / _sinc(hn / 2.0)
    exprs["pose_twist"] = _fn(
        "pose_twist",
        [("x", x), ("y", y), ("heading", Hg)],
        [("twist", cs.vertcat(k * (c * x + s * y), k * (-s * x + c * y), hn))],
        "goal pose of the origin -> twist of the single arc (ICR anywhere), |heading| <= pi",
    )

    # -- SE(2) exponential: twist applied for unit time -> pose change
    tw = cs.SX.sym("twist", 3)
    vx, vy, w = tw[0], tw[1], tw[2]
    st, ct = _sinc(w), _cosc(w)
    exprs["exp"] = _fn(
        "exp",
        [("twist", tw)],
        [("pose", cs.vertcat(st * vx - ct * vy, ct * vx + st * vy, w))],
        "twist -> pose change (x, y, heading not wrapped)",
    )

    # -- pose composition a * b: the one SE(2) composition of the library
    pa, pb = cs.SX.sym("a", 3), cs.SX.sym("b", 3)
    ca, sa = cs.cos(pa[2]), cs.sin(pa[2])
    exprs["compose"] = _fn(
        "compose",
        [("a", pa), ("b", pb)],
        [("pose", cs.vertcat(pa[0] + ca * pb[0] - sa * pb[1], pa[1] + sa * pb[0] + ca * pb[1], _wrap(pa[2] + pb[2])))],
        "pose a then pose b (b in a's frame); heading wrapped",
    )

    # -- segment geometry: path length of R (signed by its x motion) and ICR
    vrx, vry = vx, vy + w * xr
    speed_r = cs.sqrt(vrx * vrx + vry * vry)
    length = cs.if_else(vrx < 0, -speed_r, speed_r)
    ws = cs.if_else(w == 0, 1.0, w)
    exprs["geometry"] = _fn(
        "geometry",
        [("twist", tw), ("x_ref", xr)],
        [("length", length), ("icr", cs.vertcat(-vy / ws, vx / ws))],
        "twist -> signed path length of R, ICR (x, y) in the start frame (valid when w != 0)",
    )

    # ---- the 2-arc planner's point maps (the search itself: wl_plan2arc.c and wlgen/backends/plan2arc.py)

    # -- goal of the origin (x, y, H wrapped to (-pi, pi]) -> goal of R in R's start frame:
    # T_R^-1 G T_R with T_R = (x_ref, 0, 0): (x + x_ref (cos H - 1), y + x_ref sin H).
    hm = cs.SX.sym("heading")
    sh2 = cs.sin(0.5 * hm)
    xg = x - 2.0 * xr * sh2 * sh2
    yg = y + xr * cs.sin(hm)
    exprs["p2a_goal"] = _fn(
        "p2a_goal",
        [("x", x), ("y", y), ("heading", hm), ("x_ref", xr)],
        [("xg", xg), ("yg", yg), ("r", cs.sqrt(xg * xg + yg * yg)), ("phi", cs.atan2(yg, xg))],
        "2-arc planner: goal pose of the origin (heading wrapped) -> goal (xg, yg) of R in R's start "
        "frame, its distance r and direction phi",
    )

    # -- one point of a branch Theta = 2h at the parameter beta (see wlgen/backends/plan2arc.py):
    # a = sigma r sin(beta) / sin(hr), b = r sin(hr - beta) / sin(hr), t = beta + psi clamped
    # into [tlo, thi], u = h - t clamped into [-pi/2, pi/2], L1 = a t / sin t, L2 = b u / sin u.
    beta = cs.SX.sym("beta")
    br = cs.SX.sym("br", len(BRANCH_FIELDS))
    r, sigma, shr, hr, psi, tlo, thi, h = (br[i] for i in range(len(BRANCH_FIELDS)))
    a = sigma * r * cs.sin(beta) / shr
    b = r * cs.sin(hr - beta) / shr
    t = cs.fmin(cs.fmax(beta + psi, tlo), thi)
    u = cs.fmin(cs.fmax(h - t, -0.5 * math.pi), 0.5 * math.pi)
    exprs["p2a_eval"] = _fn(
        "p2a_eval",
        [("beta", beta), ("br", br)],
        [("t", t), ("u", u), ("a", a), ("b", b), ("L1", a * _t_over_sin(t)), ("L2", b * _t_over_sin(u))],
        "2-arc planner: parameter beta and branch constants (r, sigma, sin hr, hr, psi, tlo, thi, h) -> "
        "half angles t, u, chords a, b, lengths at R L1 = a t / sin t, L2 = b u / sin u",
    )

    # -- stationary points of L1, L2: roots of G(w) = sin w sin(w + c) - w sin c, with
    # sin(w + c) = sin w cos c + cos w sin c so that one sincos of w serves (one range reduction)
    wv, sc, cc = cs.SX.sym("w"), cs.SX.sym("sc"), cs.SX.sym("cc")
    sw, cw = cs.sin(wv), cs.cos(wv)
    g = sw * (sw * cc + cw * sc) - wv * sc
    exprs["p2a_stat"] = _fn(
        "p2a_stat",
        [("w", wv), ("sc", sc), ("cc", cc)],
        [("g", g), ("dg", cs.jacobian(g, wv))],
        "2-arc planner: G(w) = sin w sin(w + c) - w sc = sin w (sin w cc + cos w sc) - w sc (sc, cc = sin c, cos c), "
        "the numerator of d/dw [w sin(w + c) / sin w], and G'(w) (Newton steps)",
    )

    # -- acceptance: arc 1 then arc 2 (each (theta, L at R)) composed in SE(2), minus the goal of R
    arcs = cs.SX.sym("arcs", 4)
    goal = cs.SX.sym("goal", 2)
    th1, l1, th2, l2 = arcs[0], arcs[1], arcs[2], arcs[3]

    def disp(th, length_r):
        # V(theta) (L, 0): chord L sin(th/2)/(th/2) along the direction th/2
        hh = 0.5 * th
        chord = length_r * (1.0 / _t_over_sin(hh))
        return chord * cs.cos(hh), chord * cs.sin(hh)

    x1, y1 = disp(th1, l1)
    x2, y2 = disp(th2, l2)
    c1, s1 = cs.cos(th1), cs.sin(th1)
    ex = x1 + c1 * x2 - s1 * y2 - goal[0]
    ey = y1 + s1 * x2 + c1 * y2 - goal[1]
    exprs["p2a_reach"] = _fn(
        "p2a_reach",
        [("arcs", arcs), ("goal", goal)],
        [("res", cs.sqrt(ex * ex + ey * ey))],
        "2-arc planner: arcs (theta1, L1, theta2, L2) at R composed in SE(2) -> distance of R's end from "
        "its goal (xg, yg)",
    )
    return exprs


def evaluate(expr: Expr, *args: Any) -> Any:
    """Evaluate in double precision; returns a list of floats or lists."""
    res = expr.fn(*args)
    if not isinstance(res, (list, tuple)):
        res = [res]
    out = []
    for i, r in enumerate(res):
        vals = [float(v) for v in r.full().ravel()]
        out.append(vals[0] if r.numel() == 1 and expr.fn.name_out(i) not in expr.vectors else vals)
    return out


def odometry_pinv_exact(vehicle: Vehicle) -> list:
    """Forward kinematics: the pseudo-inverse of the rigid-body map twist -> wheel rolling vectors (3 x 2n),
    exactly (Fractions, from the file's decimals: ``exact.pinv``).

    Skid-steered wheels constrain only their longitudinal motion (lateral slip
    is not modelled), so their vy columns are zero and vy is fixed at 0.
    """
    n = vehicle.n
    if vehicle.kind == SKID:
        Px = exact.pinv([[1, -exact.q(w.y)] for w in vehicle.wheels])  # 2 x n
        zero = [Fraction(0)] * (2 * n)
        P = [zero[:], zero[:], zero[:]]
        for i in range(n):
            P[0][2 * i] = Px[0][i]
            P[2][2 * i] = Px[1][i]
        return P
    rows: list[list[Fraction | int]] = []
    for w in vehicle.wheels:
        rows.append([1, 0, -exact.q(w.y)])
        rows.append([0, 1, exact.q(w.x)])
    return exact.pinv(rows)


def odometry_pinv(vehicle: Vehicle) -> list:
    """``odometry_pinv_exact`` rounded to doubles once: the matrix both backends use."""
    return [[exact.rnd(v) for v in row] for row in odometry_pinv_exact(vehicle)]
