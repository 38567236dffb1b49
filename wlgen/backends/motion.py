"""The Python backend: commands -> motion sequences and wheel commands.

The maps come from ``kinematics`` (CasADi, double precision); this module holds
the decisions around them (which mode, which of the steer representations,
speed scaling, argument checks).  The C library holds the same decisions under
the same names (``steer_pick`` / ``wl_steer_pick``, ``segment_mode`` /
``wl_segment_mode``, ``velocity`` / ``wl_velocity_inline`` in
``csrc/wl_kinematics.[ch]``); the cross-check tests keep the two in step.  The
numbers both use come from ``abi``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from wlgen.abi import (
    INPUT_MAX,
    LIMIT_EPS,
    PREV_MAX,
    SAT_STEPS,
    STRAIGHT_HEADING,
    TIE_EPS,
    ZERO_REL,
    Mode,
    MotionError,
    icr_endpoints,
)
from wlgen.backends.plan2arc import plan_2arc
from wlgen.codegen import kinematics
from wlgen.codegen.admissible import admissible_set
from wlgen.frontend.model import FULLY, SKID, Vehicle

__all__ = [
    "MotionError",
    "PythonBackend",
    "crab_candidates",
    "select_steer",
    "steer_pick",
    "segment_mode",
    "speed_scale",
]


def wrap_pi(h: float) -> float:
    """Heading into (-pi, pi]."""
    h = math.atan2(math.sin(h), math.cos(h))
    return h + 2 * math.pi if h <= -math.pi else h


def max_wheel_radius(vehicle: Vehicle) -> float:
    """Distance of the farthest wheel from the origin (m), its contact point's farthest with a steering-axis offset."""
    return max(math.hypot(w.x, w.y) + abs(float(w.offset)) for w in vehicle.wheels)


def speed_scale(twist: Sequence[float], rmax: float) -> float:
    """An upper bound of every wheel's speed for this twist: |v| + |w| * (farthest wheel)."""
    return abs(twist[0]) + abs(twist[1]) + abs(twist[2]) * rmax


def wheel_label(names: Sequence[str] | None, i: int) -> str:
    """A wheel as messages name it: by its name from the file, with its index (file order)."""
    return f"wheel {names[i]!r} ({i})" if names is not None and i < len(names) else f"wheel {i}"


def contact_points(vehicle: Vehicle, steer: Sequence[float]) -> list:
    """Each wheel's contact point (x, y) at its steer angle: its position, moved by a steering-axis offset D to
    (x, y) + D (-sin a, cos a)."""
    return [
        (w.x - float(w.offset) * math.sin(a), w.y + float(w.offset) * math.cos(a)) if w.offset else (w.x, w.y)
        for w, a in zip(vehicle.wheels, steer)
    ]


def fit_points(pts: Sequence[tuple], u: Sequence[float]) -> list:
    """The least-squares rigid-body twist (vx, vy, w) at the origin of velocities u (ux0, uy0, ux1, ...) measured
    at the points pts (at least two distinct): w from the motions about the points' centroid, then the mean
    velocity carried to the origin.  C: wl_fit_offsets."""
    n = len(pts)
    cx = sum(p[0] for p in pts) / n
    cy = sum(p[1] for p in pts) / n
    mx = sum(u[0::2]) / n
    my = sum(u[1::2]) / n
    num = den = 0.0
    for i, (px, py) in enumerate(pts):
        dx, dy = px - cx, py - cy
        num += dx * (u[2 * i + 1] - my) - dy * (u[2 * i] - mx)
        den += dx * dx + dy * dy
    w = num / den
    return [mx + w * cy, my - w * cx, w]


def check_prev(prev: Sequence[float], names: Sequence[str] | None = None) -> None:
    for i, p in enumerate(prev):
        if not (math.isfinite(p) and abs(p) <= PREV_MAX):
            raise MotionError(
                "invalid_command",
                f"prev_steer of {wheel_label(names, i)}: expected a finite angle "
                f"of at most {PREV_MAX:g} rad in magnitude, found {p!r}",
            )


def select_steer(
    ang: Sequence[float],
    mag: Sequence[float],
    scale: float,
    prev: Any,
    steered: Sequence[bool],
    lo: float,
    hi: float,
    names: Sequence[str] | None = None,
    ranges: Sequence[tuple] | None = None,
    roll: Sequence[float] | None = None,
) -> tuple[list, list]:
    """Per wheel (steer, drive): the representation inside [lo, hi] (ranges given: wheel i's own
    ranges[i]) nearest prev.

    scale bounds the wheel speeds (speed_scale).  Raises MotionError('steer_limit')
    when a wheel's line of travel has no representation inside the limits.  roll (the wheel map's output on a
    vehicle with steering-axis offsets): the term -w D added to every drive, whichever representation.
    """
    steer, drive = _select_steer(ang, mag, scale, prev, steered, lo, hi, names, ranges)
    if roll is not None:
        drive = [d + r for d, r in zip(drive, roll)]
    return steer, drive


def _select_steer(ang, mag, scale, prev, steered, lo, hi, names, ranges):
    if any(steered):  # a vehicle without steered wheels never reads prev_steer (C: the same)
        check_prev(prev, names)
    steer, drive = [], []
    common = (lo, hi)
    for i, s in enumerate(steered):
        if not s:
            steer.append(0.0)
            drive.append(mag[i])
            continue
        lo, hi = common if ranges is None else ranges[i]
        if abs(mag[i]) <= ZERO_REL * scale:
            # ICR on (or at rounding distance from) the contact point: any angle rolls
            # nowhere, so keep the previous one (clamped into the limits) and drive the
            # (tiny) projection.  C: wl_steer_other.
            p = min(max(prev[i], lo), hi)
            steer.append(p)
            drive.append(mag[i] * math.cos(ang[i] - p))
            continue
        picked = steer_pick(ang[i], mag[i], prev[i], lo, hi)
        if picked is None:
            raise MotionError(
                "steer_limit",
                f"{wheel_label(names, i)}: its line of travel at {ang[i]:.4f} rad "
                f"has no steer angle inside [{lo:.4f}, {hi:.4f}] rad",
            )
        steer.append(picked[0])
        drive.append(picked[1])
    return steer, drive


def steer_pick(a: float, mag: float, p: float, lo: float, hi: float) -> Any:
    """(steer, drive) of one rolling steered wheel, or None: of the representations a + k pi
    (drive negated for odd k) inside [lo, hi] (LIMIT_EPS slack, clamped), the nearest to p,
    ties within TIE_EPS to forward drive.  C: wl_steer_pick."""
    best = None
    for k in range(-3, 4):
        c = a + k * math.pi
        if c < lo - LIMIT_EPS or c > hi + LIMIT_EPS:
            continue
        c = min(max(c, lo), hi)
        dist = abs(c - p)
        even = k % 2 == 0
        if best is None or dist < best[0] - TIE_EPS or (dist <= best[0] + TIE_EPS and even and not best[2]):
            best = (dist, c, even)
    if best is None:
        return None
    return best[1], (mag if best[2] else -mag)


def crab_candidates(ranges: Sequence[tuple]) -> list:
    """The directions a crab saturation turns a translation to (the nearest of them, by angle): the ends of the
    set of directions every steered wheel admits (itself or its flip within the wheel's range, LIMIT_EPS slack).
    That set is the intersection of each wheel's range and its flip; its ends are among the ends of the ranges
    narrower than pi (a wider one admits every direction), each -/+ pi.  One range (every wheel the
    same): its six, in the order the C takes them.  C: wl_velocity_saturate."""
    distinct = list(dict.fromkeys(tuple(r) for r in ranges))
    if len(distinct) == 1:
        lo, hi = distinct[0]
        return [lo, hi, lo + math.pi, hi + math.pi, lo - math.pi, hi - math.pi]

    def admitted(c):
        return all(
            any(lo - LIMIT_EPS <= c + k * math.pi <= hi + LIMIT_EPS for k in (-2, -1, 0, 1, 2)) for lo, hi in distinct
        )

    out = []
    for lo, hi in distinct:
        if hi - lo >= math.pi:
            continue
        out += [c for c in (lo, hi, lo + math.pi, hi + math.pi, lo - math.pi, hi - math.pi) if admitted(c)]
    return out or [0.0]  # straight ahead: every range holds 0


def segment_mode(twist: Sequence[float], x_ref: float) -> str:
    """The mode of a constant twist's segment.  C: wl_segment_mode."""
    vx, vy, w = twist
    if w == 0.0:
        return Mode.DRIVING_STRAIGHT_LINE.name if vy == 0.0 else Mode.DRIVING_CRAB_LINE.name
    if vx == 0.0 and vy + w * x_ref == 0.0:
        return Mode.TURNING_IN_PLACE.name
    return Mode.DRIVING_ARC.name


def straight_twist(twist: Sequence[float], fully: bool) -> list:
    """A twist turning by |w| <= STRAIGHT_HEADING is driven straight (its ICR would be beyond 1e18 m or
    overflow): w = 0, and vy = 0 unless the vehicle is fully steered.  C: wl_straight_twist."""
    vx, vy, w = twist
    if abs(w) <= STRAIGHT_HEADING:
        return [vx, vy if fully else 0.0, 0.0]
    return list(twist)


def check_args(**args: Any) -> None:
    for k, v in args.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise MotionError("invalid_command", f"{k} must be a finite number")
        if abs(v) > INPUT_MAX:
            raise MotionError("invalid_command", f"|{k}| must be <= {INPUT_MAX:g}")


class PythonBackend:
    name = "python"

    def __init__(self, vehicle: Vehicle):
        self.vehicle = vehicle
        self.ex = kinematics.vehicle_maps(vehicle)
        self.lib = kinematics.library_maps()
        self.steered = [w.steered for w in vehicle.wheels]
        self.names = [w.name for w in vehicle.wheels]  # messages name wheels as the file does
        self.lo, self.hi = vehicle.limits.steer
        #: Each wheel's steer range: its own (``steer:`` in its mapping), else limits.steer.
        self.ranges = [tuple(vehicle.steer_range(w)) for w in vehicle.wheels]
        self._intervals: Any = None  # the admissible ICR set, on first use
        self._pinv: Any = None  # the odometry pseudo-inverse, on first use
        self.rmax = max_wheel_radius(vehicle)

    def _ev(self, name, *args):
        """A vehicle map (folded constants), or a library map with the vehicle's x_ref appended where it takes one."""
        if name in self.ex:
            return kinematics.evaluate(self.ex[name], *args)
        e = self.lib[name]
        if "x_ref" in e.in_names:
            args = args + (self.vehicle.x_ref,)
        return kinematics.evaluate(e, *args)

    # ---------------------------------------------------------------- forward kinematics
    def forward(self, steer: Sequence[float], drive: Sequence[float]) -> dict:
        """Least-squares body twist of wheel motions, per-wheel residual, exp(twist).  C: wl_wheels_to_twist."""
        for i, (s, d) in enumerate(zip(steer, drive)):
            check_args(**{f"steer[{i}]": s, f"drive[{i}]": d})
        if self._pinv is None:
            self._pinv = kinematics.odometry_pinv(self.vehicle)
        u = []
        for s, d in zip(steer, drive):
            u += [d * math.cos(s), d * math.sin(s)]
        if self.vehicle.has_offsets:
            pts = contact_points(self.vehicle, steer)
            tw = fit_points(pts, u)
        else:
            pts = [(wh.x, wh.y) for wh in self.vehicle.wheels]
            tw = [sum(p * x for p, x in zip(row, u)) for row in self._pinv]
        skid = self.vehicle.kind == SKID
        residual = []
        for i, (px, py) in enumerate(pts):
            ex = u[2 * i] - (tw[0] - tw[2] * py)
            ey = 0.0 if skid else u[2 * i + 1] - (tw[1] + tw[2] * px)
            residual.append(math.sqrt(ex * ex + ey * ey))
        (step,) = self._ev("exp", tw)
        (pose,) = self._ev("compose", [0.0, 0.0, 0.0], step)
        return {"twist": tw, "residual": residual, "pose": pose, "twist_cov": self.twist_cov(u)}

    def twist_cov(self, u: Sequence[float]) -> list:
        """The covariance (3 x 3, rows) of the least-squares twist of the rolling vectors u (2 n: u_i = d_i (cos
        a_i, sin a_i)) under the file's encoder noise model (docs/runtime.md, "Odometry covariance"), linearised:
        wheel i's rolling error wheel_noise |d_i| n_i moves u_i along itself, a steered wheel's steer error
        steer_noise m_i by d_i steer_noise m_i across it; each direction through the fit's columns of the wheel,
        outer-multiplied and summed.  C: wl_wheels_to_twist_cov."""
        S, A = self.vehicle.odometry_noise
        cov = [[0.0] * 3 for _ in range(3)]
        if self._pinv is None:
            self._pinv = kinematics.odometry_pinv(self.vehicle)
        for i, wh in enumerate(self.vehicle.wheels):
            ux, uy = u[2 * i], u[2 * i + 1]
            cx = [row[2 * i] for row in self._pinv]
            cy = [row[2 * i + 1] for row in self._pinv]
            along = [S * (cx[r] * ux + cy[r] * uy) for r in range(3)]
            across = [(A if wh.steered else 0.0) * (cy[r] * ux - cx[r] * uy) for r in range(3)]
            for d in (along, across):
                for r in range(3):
                    for c in range(3):
                        cov[r][c] += d[r] * d[c]
        return cov

    # ---------------------------------------------------------------- velocity
    def velocity(self, v: float, w: float, crab: float = 0.0, prev: Sequence[float] | None = None) -> dict:
        check_args(v=v, w=w, crab=crab)
        if crab != 0.0 and self.vehicle.kind != FULLY:
            raise MotionError("unsupported", f"crab needs a fully steered vehicle; this one is {self.vehicle.kind}")
        (twist,) = self._ev("velocity_twist", v, crab, w)
        return self._wheel_command(list(twist), prev)

    def twist(self, vx: float, vy: float, wz: float, prev: Sequence[float] | None = None) -> dict:
        """A twist of the body frame at the vehicle file's origin (REP 103): the wheel set-points, as velocity's.
        C: <name>_twist (wl_twist_inline)."""
        check_args(vx=vx, vy=vy, wz=wz)
        projected = False
        if self.vehicle.kind != FULLY:
            # The ICR on the reference line: R moving along the body's x axis (within LIMIT_EPS rad: snapped;
            # farther off, the sideways part at R dropped, as a velocity command's curvature is saturated, or
            # the twist refused).
            at_r = wz * self.vehicle.x_ref
            if abs(vy + at_r) > LIMIT_EPS * (abs(vx) + abs(vy) + abs(at_r)):
                if self.vehicle.control.velocity_limit != "saturate":
                    raise MotionError(
                        "steer_limit",
                        f"the twist moves R = ({self.vehicle.x_ref:g}, 0) sideways at {vy + at_r:.6g} m/s; a "
                        f"{self.vehicle.kind} vehicle turns only about ICRs on its reference line x = "
                        f"{self.vehicle.x_ref:g} (vy = -wz * {self.vehicle.x_ref:g})",
                    )
                projected = True
            vy = -at_r
        return self._wheel_command([vx, vy, wz], prev, projected)

    def _wheel_command(self, twist: list, prev: Sequence[float] | None, projected: bool = False) -> dict:
        """The velocity IK once the twist at the origin is known (projected: it was saturated already): wheels,
        saturation, one scale for the wheel speed limit.  C: wl_wheel_cmd_inline."""
        prev = prev or [0.0] * self.vehicle.n
        if self.vehicle.has_steering:
            check_prev(prev, self.names)
        limited = projected
        try:
            steer, speed = self._steer(twist, prev)
        except MotionError as exc:
            if exc.code != "steer_limit" or self.vehicle.control.velocity_limit != "saturate":
                raise
            twist, (steer, speed) = self._saturate(list(twist), prev)
            limited = True
        scale = 1.0
        lim = self.vehicle.limits.speed_max
        top = max(abs(s) for s in speed)
        if top > lim:
            scale = lim / top
            speed = [s * scale for s in speed]
        return {"steer": steer, "speed": speed, "scale": scale, "twist": [t * scale for t in twist], "limited": limited}

    def _wheels(self, twist):
        """The wheel map: (ang, mag, roll), roll None on a vehicle without steering-axis offsets."""
        out = self._ev("wheels", twist)
        return out[0], out[1], (out[2] if len(out) > 2 else None)

    def _steer(self, twist, prev):
        ang, mag, roll = self._wheels(twist)
        return select_steer(
            ang, mag, speed_scale(twist, self.rmax), prev, self.steered, self.lo, self.hi, self.names, self.ranges, roll
        )

    def _admits(self, twist, prev):
        """The wheels of a twist the limits admit with every angle strictly inside them (None: not admitted).  A
        wheel at the origin is left out: its line of travel is the translation's at every yaw fraction.  C:
        wl_inside_own."""
        try:
            steer, drive = self._steer(twist, prev)
        except MotionError:
            return None
        on_limit = (s in r and (wh.x, wh.y) != (0.0, 0.0) for s, r, wh in zip(steer, self.ranges, self.vehicle.wheels))
        return None if any(on_limit) else (steer, drive)

    def _saturate(self, twist, prev):
        """The twist projected onto what the steer limits admit, and its wheels.  C: wl_velocity_saturate."""
        v = self.vehicle
        if v.kind != FULLY:
            k = 0.0
            if twist[0] != 0.0:
                want = twist[2] / twist[0]
                best = abs(want)  # k = 0: straight, always admissible
                for e in icr_endpoints(admissible_set(v)):
                    if e != 0.0 and abs(1.0 / e - want) < best:
                        best, k = abs(1.0 / e - want), 1.0 / e
            twist = [twist[0], -(k * twist[0]) * v.x_ref, k * twist[0]]
            return twist, self._steer(twist, prev)
        w = twist[2]
        twist = [twist[0], twist[1], 0.0]
        try:
            self._steer(twist, prev)
            translation_ok = True
        except MotionError:
            translation_ok = False
        if not translation_ok:
            a, sp = math.atan2(twist[1], twist[0]), math.hypot(twist[0], twist[1])
            cands = crab_candidates([r for r, st in zip(self.ranges, self.steered) if st])
            best, bestd = cands[0], 10.0
            for c in cands:
                d = math.fmod(abs(c - a), 2.0 * math.pi)
                d = 2.0 * math.pi - d if d > math.pi else d
                if d < bestd:
                    best, bestd = c, d
            twist = [sp * math.cos(best), sp * math.sin(best), 0.0]
            return twist, self._steer(twist, prev)
        lo, hi = self._yaw_bracket(twist, w, prev) if v.own_ranges else (0.0, 1.0)
        for _ in range(SAT_STEPS):
            mid = 0.5 * (lo + hi)
            if self._admits([twist[0], twist[1], mid * w], prev) is not None:
                lo = mid
            else:
                hi = mid
        twist = [twist[0], twist[1], lo * w]
        return twist, self._steer(twist, prev)

    def _yaw_bracket(self, twist, w, prev):
        """Each wheel its own limits (a range that lets some wheel flip can admit yaw fractions in pieces): the
        bracket [a, b] the bisection then narrows, a admitted, b the largest admitted fraction's upper end.  The
        fractions where some wheel's line of travel meets an end of its range, sin(e) ux - cos(e) uy = 0 with
        (ux, uy) = (vx - f w y, vy + f w x), split [0, 1] into pieces the limits admit whole or not at all; from
        the top, the first piece whose midpoint is admitted.  C: wl_yaw_bracket."""
        vx, vy = twist[0], twist[1]
        top = 1.0
        for _ in range(2 * self.vehicle.n + 1):
            nxt = 0.0
            for wh, r in zip(self.vehicle.wheels, self.ranges):
                if not wh.steered or r[1] - r[0] >= math.pi:
                    continue
                for e in r:
                    s, c = math.sin(e), math.cos(e)
                    den = w * (s * wh.y + c * wh.x)
                    if den != 0.0:
                        f = (s * vx - c * vy) / den
                        nxt = f if nxt < f < top else nxt
            mid = 0.5 * (nxt + top)
            if nxt == 0.0 or self._admits([vx, vy, mid * w], prev) is not None:
                return (mid if nxt != 0.0 else 0.0), top
            top = nxt
        return 0.0, top

    # ---------------------------------------------------------------- position
    def _sequence(self, twists, prev=None) -> dict:
        prev = list(prev or [0.0] * self.vehicle.n)
        segs = []
        pose = [0.0, 0.0, 0.0]
        for twist in twists:
            twist = straight_twist(twist, self.vehicle.kind == FULLY)
            if twist[0] == 0.0 and twist[1] == 0.0 and twist[2] == 0.0:
                continue
            ang, mag, roll = self._wheels(twist)
            steer, drive = select_steer(
                ang,
                mag,
                speed_scale(twist, self.rmax),
                prev,
                self.steered,
                self.lo,
                self.hi,
                self.names,
                self.ranges,
                roll,
            )
            length, icr = self._ev("geometry", twist)
            mode = segment_mode(twist, self.vehicle.x_ref)
            if self.vehicle.has_steering:
                segs.append(
                    {
                        "mode": Mode.STEERING_IN_PLACE.name,
                        "steer": list(steer),
                        "drive": self._steer_drive(prev, steer),
                        "twist": [0.0, 0.0, 0.0],
                        "length": 0.0,
                        "heading": 0.0,
                        "icr": None,
                    }
                )
            segs.append(
                {
                    "mode": mode,
                    "steer": steer,
                    "drive": drive,
                    "twist": list(twist),
                    "length": length,
                    "heading": twist[2],
                    "icr": icr if twist[2] != 0.0 else None,
                }
            )
            (step,) = self._ev("exp", twist)
            (pose,) = self._ev("compose", pose, step)
            prev = steer
        pose[2] = wrap_pi(pose[2])
        return {"segments": segs, "pose": pose}

    def _steer_drive(self, prev: Sequence[float], steer: Sequence[float]) -> list:
        """The drives of a steer-in-place segment from prev to steer: a wheel with a steering-axis offset D has its
        contact point move by -D (steer - prev) along its heading, and rolls it (0 for every other wheel)."""
        if not self.vehicle.has_offsets:
            return [0.0] * self.vehicle.n
        return [float(w.offset) * (p - s) for w, p, s in zip(self.vehicle.wheels, prev, steer)]

    def arc(self, length: float, heading: float, prev: Sequence[float] | None = None) -> dict:
        check_args(length=length, heading=heading)
        if self.vehicle.has_steering:
            check_prev(prev or [], self.names)
        (twist,) = self._ev("arc_twist", length, heading)
        return self._sequence([twist], prev)

    def turn(self, heading: float, prev: Sequence[float] | None = None) -> dict:
        check_args(heading=heading)
        return self.arc(0.0, heading, prev)

    def crab(self, x: float, y: float, prev: Sequence[float] | None = None) -> dict:
        check_args(x=x, y=y)
        if self.vehicle.has_steering:
            check_prev(prev or [], self.names)
        if self.vehicle.kind != FULLY:
            raise MotionError("unsupported", f"crab needs a fully steered vehicle; this one is {self.vehicle.kind}")
        return self._sequence([[x, y, 0.0]], prev)

    def move(self, x: float, y: float, heading: float | None = None, prev: Sequence[float] | None = None) -> dict:
        if heading is None:
            check_args(x=x, y=y)
            if self.vehicle.has_steering:
                check_prev(prev or [], self.names)
            if self.vehicle.kind == FULLY:
                return self._sequence([[x, y, 0.0]], prev)
            length, h = self._ev("move_arc", x, y)
            (twist,) = self._ev("arc_twist", length, h)
            return self._sequence([twist], prev)
        check_args(x=x, y=y, heading=heading)
        if self.vehicle.has_steering:
            check_prev(prev or [], self.names)
        if self.vehicle.kind == FULLY:
            (twist,) = self._ev("pose_twist", x, y, heading)
            return self._sequence([twist], prev)
        return self.two_arc(x, y, heading, prev)

    def two_arc(self, x: float, y: float, heading: float, prev: Sequence[float] | None = None) -> dict:
        check_args(x=x, y=y, heading=heading)
        if self.vehicle.has_steering:
            check_prev(prev or [], self.names)
        if self._intervals is None:
            self._intervals = admissible_set(self.vehicle)
        arc = plan_2arc(x, y, heading, self.vehicle.x_ref, self._intervals)
        if arc is None:
            raise MotionError(
                "no_solution",
                "no pair of arcs about ICRs on the reference line reaches the pose within the steer limits",
            )
        twists = []
        for theta, length in ((arc.theta1, arc.L1), (arc.theta2, arc.L2)):
            (tw,) = self._ev("arc_twist", length, theta)
            twists.append(tw)
        res = self._sequence(twists, prev)
        res["cost"] = arc.cost
        return res
