"""The 2-arc planner's point maps as CasADi SX expressions (emitted into the C by cgen).

The search itself (branches, breakpoints, sorting, bisection, acceptance) lives
in templates/plan2arc.c.jinja and follows wlgen/plan2arc.py line by line; the
pieces that are pure functions of a few scalars are formulated here, from the
same vehicle model (x_ref) as the rest of the kinematics, so the C evaluates
exactly these graphs:

* ``p2a_goal``: goal pose of the origin -> goal of R in R's start frame
  (x, y), its distance r and direction phi;
* ``p2a_eval``: one point of a branch: beta and the branch constants ->
  half angles (t, u), chords (a, b) and lengths at R (L1, L2);
* ``p2a_stat``: G(w) = sin w sin(w + c) - w sin c, whose non-trivial root is
  the stationary point of L1 (or L2) on a branch;
* ``p2a_reach``: residual of the composed arcs (SE(2), arc 1 then arc 2) from
  the goal of R: the acceptance test of every candidate.

Names, inputs and outputs are the C contract of the template (each becomes
``static void <name>_x_<map>(inputs..., outputs...)``, every argument a pointer).
"""

from __future__ import annotations

import math

import casadi as cs

from .kinematics import _fn
from .model import Vehicle

#: Below this |w|: w / sin w = 1 + w^2/6 + 7 w^4/360 (truncation 31 w^6/15120 < 2e-21,
#: below double rounding); above it the quotient is computed directly (relative error
#: a few ulps in float and double alike).
SMALL = 1e-3

#: Layout of the branch-constant vector ``br`` of p2a_eval (the template fills it).
BRANCH_FIELDS = ("r", "sigma", "shr", "hr", "psi", "tlo", "thi", "h")


def _t_over_sin(w):
    small = cs.fabs(w) < SMALL
    safe = cs.if_else(small, 1.0, w)
    w2 = w * w
    return cs.if_else(small, 1.0 + w2 * (1.0 / 6.0 + w2 * (7.0 / 360.0)), safe / cs.sin(safe))


def _sin_over_t(w):
    return 1.0 / _t_over_sin(w)


def build(vehicle: Vehicle) -> dict:
    """The planner's maps of one vehicle, keyed by name, in emission order."""
    xr = float(vehicle.x_ref)
    exprs = {}

    # -- goal of the origin (x, y, H wrapped to (-pi, pi]) -> goal of R in R's start frame:
    # T_R^-1 G T_R with T_R = (x_ref, 0, 0): (x + x_ref (cos H - 1), y + x_ref sin H).
    x, y, hm = cs.SX.sym("x"), cs.SX.sym("y"), cs.SX.sym("heading")
    sh2 = cs.sin(0.5 * hm)
    xg = x - 2.0 * xr * sh2 * sh2
    yg = y + xr * cs.sin(hm)
    exprs["p2a_goal"] = _fn(
        "p2a_goal", [("x", x), ("y", y), ("heading", hm)],
        [("xg", xg), ("yg", yg), ("r", cs.sqrt(xg * xg + yg * yg)), ("phi", cs.atan2(yg, xg))],
        "2-arc planner: goal pose of the origin (heading wrapped) -> goal (xg, yg) of R in R's start "
        "frame, its distance r and direction phi")

    # -- one point of a branch Theta = 2h at the parameter beta (see wlgen/plan2arc.py):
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
        "p2a_eval", [("beta", beta), ("br", br)],
        [("t", t), ("u", u), ("a", a), ("b", b), ("L1", a * _t_over_sin(t)), ("L2", b * _t_over_sin(u))],
        "2-arc planner: parameter beta and branch constants (r, sigma, sin hr, hr, psi, tlo, thi, h) -> "
        "half angles t, u, chords a, b, lengths at R L1 = a t / sin t, L2 = b u / sin u")

    # -- stationary points of L1, L2: roots of G(w) = sin w sin(w + c) - w sin c
    w, c, sc = cs.SX.sym("w"), cs.SX.sym("c"), cs.SX.sym("sc")
    exprs["p2a_stat"] = _fn(
        "p2a_stat", [("w", w), ("c", c), ("sc", sc)], [("g", cs.sin(w) * cs.sin(w + c) - w * sc)],
        "2-arc planner: G(w) = sin w sin(w + c) - w sc (sc = sin c), the numerator of d/dw [w sin(w + c) / sin w]")

    # -- acceptance: arc 1 then arc 2 (each (theta, L at R)) composed in SE(2), minus the goal of R
    arcs = cs.SX.sym("arcs", 4)
    goal = cs.SX.sym("goal", 2)
    th1, l1, th2, l2 = arcs[0], arcs[1], arcs[2], arcs[3]

    def disp(th, length):
        # V(theta) (L, 0): chord L sin(th/2)/(th/2) along the direction th/2
        half = 0.5 * th
        chord = length * _sin_over_t(half)
        return chord * cs.cos(half), chord * cs.sin(half)

    x1, y1 = disp(th1, l1)
    x2, y2 = disp(th2, l2)
    c1, s1 = cs.cos(th1), cs.sin(th1)
    ex = x1 + c1 * x2 - s1 * y2 - goal[0]
    ey = y1 + s1 * x2 + c1 * y2 - goal[1]
    exprs["p2a_reach"] = _fn(
        "p2a_reach", [("arcs", arcs), ("goal", goal)], [("res", cs.sqrt(ex * ex + ey * ey))],
        "2-arc planner: arcs (theta1, L1, theta2, L2) at R composed in SE(2) -> distance of R's end from "
        "its goal (xg, yg)")
    return exprs
