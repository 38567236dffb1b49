"""The vehicle's kinematic maps as CasADi SX expressions: the single source of truth.

Every position move and every velocity command reduces to a constant body
twist (vx, vy, w) at the origin, applied for unit time (position) or per
second (velocity).  The wheel map turns a twist into each wheel's contact-point
velocity, steer line and rolling magnitude; the command maps turn commands into
twists; ``exp`` turns a twist into the pose it produces.  No radius appears
anywhere, so straight lines, point turns and ICRs on a wheel need no special
case in the maps themselves.

Both backends use exactly these expressions: the Python backend evaluates the
``casadi.Function`` objects in double precision, the C backend runs the C that
``cgen`` emits from the same SX graphs.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as cs

from .model import FULLY, PARTIALLY, Vehicle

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
    def in_names(self):
        return [self.fn.name_in(i) for i in range(self.fn.n_in())]

    @property
    def out_names(self):
        return [self.fn.name_out(i) for i in range(self.fn.n_out())]


def _fn(name, ins, outs, doc, vectors=()):
    fi = [v for _, v in ins]
    fo = [v for _, v in outs]
    fn = cs.Function(name, fi, fo, [k for k, _ in ins], [k for k, _ in outs], {"cse": True})
    return Expr(name, fn, doc, tuple(vectors))


def build(vehicle: Vehicle) -> dict:
    """All maps of one vehicle, keyed by name, in emission order."""
    xr = vehicle.x_ref
    exprs = {}

    # -- wheel map: twist at the origin -> per-wheel velocity, steer line, rolling magnitude
    tw = cs.SX.sym("twist", 3)
    vx, vy, w = tw[0], tw[1], tw[2]
    ux, uy, ang, mag = [], [], [], []
    for wh in vehicle.wheels:
        u_x = vx - w * wh.y
        u_y = vy + w * wh.x
        ux.append(u_x)
        uy.append(u_y)
        if wh.steered:
            ang.append(cs.atan2(u_y, u_x))
            mag.append(cs.sqrt(u_x * u_x + u_y * u_y))
        else:
            # A fixed wheel rolls along body x; lateral motion (skid) is slip, ignored.
            ang.append(cs.SX(0.0))
            mag.append(u_x)
    exprs["wheels"] = _fn(
        "wheels", [("twist", tw)],
        [("ang", cs.vertcat(*ang)), ("mag", cs.vertcat(*mag))],
        "twist (vx, vy, w) at the origin -> per wheel: line-of-travel angle and rolling magnitude "
        "(the signed x velocity for fixed wheels)", vectors=("ang", "mag"))

    # -- velocity command -> twist
    v, crab, wz = cs.SX.sym("v"), cs.SX.sym("crab"), cs.SX.sym("w")
    if vehicle.kind == FULLY:
        vt = cs.vertcat(v * cs.cos(crab), v * cs.sin(crab), wz)
    elif vehicle.kind == PARTIALLY:
        # R = (xr, 0) must not move sideways: vy + w*xr = 0.
        vt = cs.vertcat(v, -wz * xr, wz)
    else:
        vt = cs.vertcat(v, cs.SX(0.0) * v, wz)
    exprs["velocity_twist"] = _fn("velocity_twist", [("v", v), ("crab", crab), ("w", wz)], [("twist", vt)],
                                  "velocity command -> body twist at the origin")

    # -- 1-arc (length at R, heading change) -> twist at the origin
    L, H = cs.SX.sym("length"), cs.SX.sym("heading")
    exprs["arc_twist"] = _fn("arc_twist", [("length", L), ("heading", H)], [("twist", cs.vertcat(L, -H * xr, H))],
                             "1-arc about an ICR on the reference line -> twist at the origin")

    # -- move(x, y) about an ICR on the reference line, the short way.
    # exp(twist) puts the origin at s(H) Rot(H/2) (L, -H xr), s = sinc(H/2); its
    # second component gives tan(H/2) = y / (x - 2 xr), the first gives L.
    x, y = cs.SX.sym("x"), cs.SX.sym("y")
    d = x - 2.0 * xr
    sg = cs.if_else(d < 0, -1.0, 1.0)
    half = cs.atan2(y * sg, cs.fabs(d))  # in [-pi/2, pi/2], so |H| <= pi; fabs: -0.0 must not mean pi
    Lm = (cs.cos(half) * x + cs.sin(half) * y) / _sinc(half)
    if vehicle.kind != FULLY:
        exprs["move_arc"] = _fn("move_arc", [("x", x), ("y", y)], [("length", Lm), ("heading", 2.0 * half)],
                                "goal position of the origin -> (length at R, heading change) of the single arc")

    # -- fully steered single arc (ICR anywhere) reaching a pose: twist = Rot(-H/2) p / sinc(H/2)
    Hg = cs.SX.sym("heading")
    hn = _wrap(Hg)
    c, s = cs.cos(hn / 2.0), cs.sin(hn / 2.0)
    k = 1.0 / _sinc(hn / 2.0)
    if vehicle.kind == FULLY:
        exprs["pose_twist"] = _fn("pose_twist", [("x", x), ("y", y), ("heading", Hg)],
                                  [("twist", cs.vertcat(k * (c * x + s * y), k * (-s * x + c * y), hn))],
                                  "goal pose of the origin -> twist of the single arc (ICR anywhere), |heading| <= pi")

    # -- SE(2) exponential: twist applied for unit time -> pose change
    st, ct = _sinc(w), _cosc(w)
    exprs["exp"] = _fn("exp", [("twist", tw)],
                       [("pose", cs.vertcat(st * vx - ct * vy, ct * vx + st * vy, w))],
                       "twist -> pose change (x, y, heading not wrapped)")

    # -- pose composition a * b
    pa, pb = cs.SX.sym("a", 3), cs.SX.sym("b", 3)
    ca, sa = cs.cos(pa[2]), cs.sin(pa[2])
    exprs["compose"] = _fn("compose", [("a", pa), ("b", pb)],
                           [("pose", cs.vertcat(pa[0] + ca * pb[0] - sa * pb[1], pa[1] + sa * pb[0] + ca * pb[1],
                                                _wrap(pa[2] + pb[2])))],
                           "pose a then pose b (b in a's frame); heading wrapped")

    # -- segment geometry: path length of R (signed by its x motion) and ICR
    vrx, vry = vx, vy + w * xr
    speed_r = cs.sqrt(vrx * vrx + vry * vry)
    length = cs.if_else(vrx < 0, -speed_r, speed_r)
    ws = cs.if_else(w == 0, 1.0, w)
    exprs["geometry"] = _fn("geometry", [("twist", tw)],
                            [("length", length), ("icr", cs.vertcat(-vy / ws, vx / ws))],
                            "twist -> signed path length of R, ICR (x, y) in the start frame (valid when w != 0)")
    return exprs


def evaluate(expr: Expr, *args):
    """Evaluate in double precision; returns a list of floats or lists."""
    res = expr.fn(*args)
    if not isinstance(res, (list, tuple)):
        res = [res]
    out = []
    for i, r in enumerate(res):
        vals = [float(v) for v in r.full().ravel()]
        out.append(vals[0] if r.numel() == 1 and expr.fn.name_out(i) not in expr.vectors else vals)
    return out
