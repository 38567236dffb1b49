"""Independent physical checks of wheel commands: used by the test suite and by ``wlgen verify``.

Nothing here uses wlgen's formulas: a least-squares rigid-body fit of the
wheel motions recovers the body twist, and a scaled-and-squared Taylor matrix
exponential turns it into a pose.  ``check(vehicle, cmd, result, tol)`` returns
the list of problems of one command's result (empty: physically consistent).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from wlgen.frontend.model import FULLY, PARTIALLY, SKID, Vehicle


def fit_twist(v: Vehicle, steer: Sequence[float], drive: Sequence[float]) -> Any:
    """Least-squares body twist (vx, vy, w) at the origin from the wheels' rolling vectors.

    Steered and fixed wheels of steered vehicles give both velocity components
    (a fixed wheel cannot move sideways); skid-steered wheels only their
    longitudinal one (lateral slip is not modelled), and vy = 0 is added.
    Returns (twist, rms residual).
    """
    rows, rhs = [], []
    for wh, s, d in zip(v.wheels, steer, drive):
        ux, uy = d * math.cos(s), d * math.sin(s)
        px, py = hub(wh, s)  # the contact point (a steering-axis offset moves it with the angle)
        rows.append([1.0, 0.0, -py])
        rhs.append(ux)
        if v.kind != SKID:
            rows.append([0.0, 1.0, px])
            rhs.append(uy)
    if v.kind == SKID:
        rows.append([0.0, 1.0, 0.0])
        rhs.append(0.0)
    A, b = np.array(rows), np.array(rhs)
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    res = A @ sol - b
    return sol, float(np.sqrt(np.mean(res**2)))


def hub(wh: Any, a: float) -> tuple:
    """Where wheel wh touches the ground at steer angle a, in the body frame: its steering axis (x, y), moved by its
    steering-axis offset D along its axle, the direction a + pi/2."""
    D = float(wh.offset)
    return float(wh.x) + D * math.cos(a + 0.5 * math.pi), float(wh.y) + D * math.sin(a + 0.5 * math.pi)


def steer_roll(wh: Any, a0: float, a1: float) -> float:
    """The distance a wheel must roll (at the rim, along its heading) for its contact point to stay on the ground
    while it steers from a0 to a1 with the body at rest: the integral over the angle of its hub's velocity in the
    body frame (central differences of ``hub``) along its heading (16-point Gauss-Legendre)."""
    if a0 == a1:
        return 0.0
    nodes, weights = np.polynomial.legendre.leggauss(16)
    h, total = 1e-5, 0.0
    for t, wt in zip(nodes, weights):
        a = 0.5 * (a0 + a1) + 0.5 * (a1 - a0) * t
        (x0, y0), (x1, y1) = hub(wh, a - h), hub(wh, a + h)
        total += wt * ((x1 - x0) * math.cos(a) + (y1 - y0) * math.sin(a)) / (2 * h)
    return total * 0.5 * (a1 - a0)


def expm_twist(t: Sequence[float]) -> Any:
    """exp of the se(2) matrix of twist t, by scaling and squaring a Taylor series."""
    M = np.array([[0.0, -t[2], t[0]], [t[2], 0.0, t[1]], [0.0, 0.0, 0.0]])
    norm = max(1.0, np.abs(M).max())
    k = int(math.ceil(math.log2(norm))) + 4
    A = M / 2.0**k
    E, term = np.eye(3), np.eye(3)
    for i in range(1, 20):
        term = term @ A / i
        E = E + term
    for _ in range(k):
        E = E @ E
    return E


def pose_of(E: Any) -> Any:
    return np.array([E[0, 2], E[1, 2], math.atan2(E[1, 0], E[0, 0])])


def wrap(h: float) -> float:
    return (h + math.pi) % (2 * math.pi) - math.pi


def angle_diff(a: float, b: float) -> float:
    return abs(wrap(a - b))


def expected_pose(v: Vehicle, cmd: dict) -> Any:
    """The pose the command asks for, where it names one."""
    c = cmd["cmd"]
    if c == "crab" or (c == "move" and "heading" not in cmd and v.kind == FULLY):
        return np.array([cmd["x"], cmd["y"], 0.0])
    if (c == "move" and "heading" in cmd) or c == "two_arc":
        return np.array([cmd["x"], cmd["y"], cmd["heading"]])
    if c == "move":
        return np.array([cmd["x"], cmd["y"], None], dtype=object)
    return None


def _size(cmd):
    return 1.0 + max((abs(x) for k, x in cmd.items() if k not in ("cmd", "prev")), default=0.0)


def _steer_problems(v, steer):
    out = []
    for wh, s in zip(v.wheels, steer):
        lo, hi = v.steer_range(wh)  # each wheel its own range
        if not (lo - 1e-6 <= s <= hi + 1e-6 if wh.steered else s == 0.0):
            out.append(f"wheel {wh.name!r} ({wh.index}): steer {s!r} rad outside [{lo:g}, {hi:g}] rad")
    return out


def check_position(v: Vehicle, cmd: dict, res: dict, tol: float, stats: dict | None = None) -> list:
    """Problems of a motion sequence: every drive segment a rigid-body motion with its stated geometry,
    the composed segments reaching the stated (and the commanded) pose, ICRs on the reference line."""
    bad = []
    segs = res["segments"]
    size = _size(cmd)
    E = np.eye(3)
    drives = [s for s in segs if s["mode"] != "STEERING_IN_PLACE"]
    if v.has_steering:
        if len(segs) != 2 * len(drives):
            bad.append("segments do not alternate steer and drive")
        prev = list(cmd.get("prev") or [0.0] * v.n)
        for pre, seg in zip(segs[::2], segs[1::2]):
            if not (pre["mode"] == "STEERING_IN_PLACE" and seg["mode"] != "STEERING_IN_PLACE"):
                bad.append("a drive segment is not preceded by its steer segment")
            # A steer segment rolls each wheel as far as its contact point moves (0 without a steering-axis offset).
            want = [steer_roll(wh, p, s) for wh, p, s in zip(v.wheels, prev, pre["steer"])]
            if not (pre["steer"] == seg["steer"] and all(abs(d - r) <= tol * size for d, r in zip(pre["drive"], want))):
                bad.append(
                    "a steer segment rolls its wheels other than their contact points move, or steers elsewhere than its drive segment"
                )
            prev = pre["steer"]
    elif len(segs) != len(drives):
        bad.append("steer segments on a vehicle without steering")
    for seg in drives:
        bad += _steer_problems(v, seg["steer"])
        tw, rms = fit_twist(v, seg["steer"], seg["drive"])
        _note(stats, rms)
        if not rms <= tol * size:
            bad.append(f"wheel motions are no rigid-body motion: residual {rms:.3g} m")
        # The wheels' motion is the segment's stated geometry.
        if not np.allclose(tw, seg["twist"], atol=tol * size):
            bad.append(f"fitted twist {list(tw)} is not the stated {seg['twist']}")
        if not abs(tw[2] - seg["heading"]) <= tol * size:
            bad.append(f"fitted heading change {tw[2]:.9g} is not the stated {seg['heading']:.9g}")
        if seg["icr"] is not None and math.hypot(*seg["icr"]) < 1e4:  # farther: the fit cannot resolve it
            # The stated ICR is the point the fitted body motion leaves at rest.
            cx, cy = seg["icr"]
            if not math.hypot(tw[0] - tw[2] * cy, tw[1] + tw[2] * cx) <= 10 * tol * size:
                bad.append(f"the stated ICR {seg['icr']} moves under the fitted motion")
        if v.kind in (PARTIALLY, SKID) or cmd["cmd"] in ("arc", "turn", "two_arc"):
            # ICR on the reference line: R does not move sideways.
            if not abs(tw[1] + tw[2] * v.x_ref) <= tol * size * (1 + abs(v.x_ref)):
                bad.append(f"the ICR is off the reference line x = {v.x_ref:g} (R moves sideways)")
        mode = seg["mode"]
        if mode == "DRIVING_STRAIGHT_LINE" and not (abs(tw[2]) <= tol and abs(tw[1]) <= tol * size):
            bad.append("a straight line that turns or crabs")
        elif mode == "DRIVING_CRAB_LINE" and not (abs(tw[2]) <= tol and v.kind == FULLY):
            bad.append("a crab line that turns, or on a vehicle that cannot crab")
        elif mode == "TURNING_IN_PLACE" and not math.hypot(tw[0], tw[1] + tw[2] * v.x_ref) <= tol * size:
            bad.append("a point turn that moves R")
        E = E @ expm_twist(tw)
    pose = pose_of(E)
    if not np.allclose(pose[:2], res["pose"][:2], atol=tol * size * 10):
        bad.append(f"the composed segments reach {list(pose[:2])}, not the stated pose {res['pose'][:2]}")
    if not angle_diff(pose[2], res["pose"][2]) <= tol * size * 10:
        bad.append(f"the composed heading {pose[2]:.9g} is not the stated {res['pose'][2]:.9g}")
    if not -math.pi < res["pose"][2] <= math.pi:
        bad.append(f"stated heading {res['pose'][2]!r} outside (-pi, pi]")
    c = cmd["cmd"]
    if c in ("arc", "turn"):
        if not abs(sum(s["heading"] for s in drives) - cmd["heading"]) <= tol * size:
            bad.append("the heading changes do not add up to the commanded heading")
        if not abs(sum(s["length"] for s in drives) - cmd.get("length", 0.0)) <= tol * size:
            bad.append("the lengths at R do not add up to the commanded length")
    if "cost" in res or c == "two_arc" or (c == "move" and "heading" in cmd and v.kind != FULLY):
        # The 2-arc: at most two arcs, the cost is the design's |L1|+|L2|+||L1|-|L2|| of their R lengths.
        if len(drives) > 2:
            bad.append("a 2-arc of more than two arcs")
        Ls = [abs(s["length"]) for s in drives] + [0.0, 0.0]
        if not abs(res.get("cost", 0.0) - (Ls[0] + Ls[1] + abs(Ls[0] - Ls[1]))) <= tol * size * 10:
            bad.append(f"stated cost {res.get('cost')} is not |L1|+|L2|+||L1|-|L2|| of the arcs")
        if not all(abs(s["heading"]) <= math.pi + 1e-6 for s in drives):
            bad.append("an arc turns by more than pi")
    want = expected_pose(v, cmd)
    if want is not None:
        if not (abs(pose[0] - want[0]) <= tol * size * 10 and abs(pose[1] - want[1]) <= tol * size * 10):
            bad.append(f"reaches {list(pose[:2])}, not the commanded ({want[0]}, {want[1]})")
        if want[2] is not None:
            if not angle_diff(pose[2], want[2]) <= tol * size * 10:
                bad.append(f"ends at heading {pose[2]:.9g}, not the commanded {want[2]}")
        elif not sum(abs(s["heading"]) for s in drives) <= math.pi + tol:
            bad.append("move(x, y) did not take the short way (|heading change| > pi)")
    return bad


def check_velocity(v: Vehicle, cmd: dict, res: dict, tol: float, stats: dict | None = None) -> list:
    """Problems of a velocity command's set-points: in the limits, a rigid-body motion, the commanded
    (scaled) twist."""
    bad = []
    size = _size(cmd)
    scale = res["scale"]
    if not 0.0 < scale <= 1.0:
        bad.append(f"scale {scale!r} outside (0, 1]")
    lim = v.limits.speed_max
    if not max(abs(s) for s in res["speed"]) <= lim * (1 + tol) + tol:
        bad.append(f"a wheel speed exceeds the limit {lim:g} m/s")
    bad += _steer_problems(v, res["steer"])
    tw, rms = fit_twist(v, res["steer"], res["speed"])
    _note(stats, rms)
    if not rms <= tol * size:
        bad.append(f"wheel speeds are no rigid-body motion: residual {rms:.3g} m/s")
    crab = cmd.get("crab", 0.0)
    vv, w = cmd["v"] * scale, cmd["w"] * scale
    want = [vv * math.cos(crab), vv * math.sin(crab), w] if v.kind == FULLY else [vv, -w * v.x_ref, w]
    if res.get("limited"):
        # Saturated: the wheels drive the reported twist, which keeps the speed of R (partially steered)
        # or the speed of the origin (fully steered) and turns no faster than asked, the same way round.
        got = res["twist"]
        if not np.allclose(tw, got, atol=tol * size):
            bad.append(f"the wheels drive the twist {list(tw)}, not the reported saturation {got}")
        if v.kind == FULLY:
            if not abs(math.hypot(got[0], got[1]) - abs(vv)) <= tol * size:
                bad.append("the saturation changed the speed of the origin")
        elif not abs(got[0] - vv) <= tol * size or abs(got[1] + got[2] * v.x_ref) > tol * size:
            bad.append("the saturation changed the speed of R or moved the ICR off the reference line")
        if not (abs(got[2]) <= abs(w) + tol * size or (v.kind != FULLY and got[2] * w >= 0)):
            bad.append("the saturated yaw rate exceeds the commanded one")
    elif not np.allclose(tw, want, atol=tol * size):
        bad.append(f"the wheels drive the twist {list(tw)}, not the commanded (scaled) {want}")
    if "twist" in res and not np.allclose(tw, res["twist"], atol=tol * size):
        bad.append(f"the reported twist {res['twist']} is not what the wheels drive {list(tw)}")
    return bad


def _note(stats, rms):
    if stats is not None:
        stats["residual"] = max(stats.get("residual", 0.0), rms)


def check(v: Vehicle, cmd: dict, res: dict, tol: float, stats: dict | None = None) -> list:
    """The problems of one successful result of cmd (an exec command dict) on vehicle v.

    stats: a dict that receives the largest rigid-body residual seen ("residual")."""
    if cmd["cmd"] == "velocity":
        return check_velocity(v, cmd, res, tol, stats)
    return check_position(v, cmd, res, tol, stats)
