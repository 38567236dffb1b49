"""Property tests: every result must be a physically consistent rigid-body motion.

Run on every example vehicle, through the Python backend, the C backend (float,
the shipped precision) and the C backend in double precision.
"""
import math

import numpy as np
import pytest

from conftest import VEHICLES, backend, random_commands, vehicle
from physics import angle_diff, expm_twist, fit_twist, pose_of
from wlgen import commands
from wlgen.model import FULLY, PARTIALLY, SKID
from wlgen.motion import MotionError

BACKENDS = ["python", "c", "c-double"]
TOL = {"python": 1e-8, "c": 2e-4, "c-double": 1e-8}


def expected_pose(v, cmd):
    """The pose the command asks for, where it names one."""
    c = cmd["cmd"]
    if c == "crab" or (c == "move" and "heading" not in cmd and v.kind == FULLY):
        return np.array([cmd["x"], cmd["y"], 0.0])
    if (c == "move" and "heading" in cmd) or c == "two_arc":
        return np.array([cmd["x"], cmd["y"], cmd["heading"]])
    if c == "move":
        return np.array([cmd["x"], cmd["y"], None], dtype=object)
    return None


def check_position(v, cmd, res, tol):
    segs = res["segments"]
    lo, hi = v.limits.steer
    size = 1.0 + max(abs(x) for k, x in cmd.items() if k != "cmd")
    E = np.eye(3)
    drives = [s for s in segs if s["mode"] != "STEERING_IN_PLACE"]
    if v.has_steering:
        assert len(segs) == 2 * len(drives)
        for pre, seg in zip(segs[::2], segs[1::2]):
            assert pre["mode"] == "STEERING_IN_PLACE" and seg["mode"] != "STEERING_IN_PLACE"
            assert pre["steer"] == seg["steer"] and all(d == 0.0 for d in pre["drive"])
    else:
        assert len(segs) == len(drives)
    for seg in drives:
        for wh, s in zip(v.wheels, seg["steer"]):
            assert lo - 1e-6 <= s <= hi + 1e-6 if wh.steered else s == 0.0
        tw, rms = fit_twist(v, seg["steer"], seg["drive"])
        assert rms <= tol * size, (cmd, seg, rms)
        # The wheels' motion is the segment's stated geometry.
        assert np.allclose(tw, seg["twist"], atol=tol * size), (tw, seg["twist"])
        assert abs(tw[2] - seg["heading"]) <= tol * size
        if seg["icr"] is not None and math.hypot(*seg["icr"]) < 1e4:  # farther: the fit cannot resolve it
            # The stated ICR is the point the fitted body motion leaves at rest.
            cx, cy = seg["icr"]
            assert math.hypot(tw[0] - tw[2] * cy, tw[1] + tw[2] * cx) <= 10 * tol * size, (tw, seg["icr"])
        if v.kind in (PARTIALLY, SKID) or cmd["cmd"] in ("arc", "turn", "two_arc"):
            # ICR on the reference line: R does not move sideways.
            assert abs(tw[1] + tw[2] * v.x_ref) <= tol * size * (1 + abs(v.x_ref)), (cmd, tw)
        mode = seg["mode"]
        if mode == "DRIVING_STRAIGHT_LINE":
            assert abs(tw[2]) <= tol and abs(tw[1]) <= tol * size
        elif mode == "DRIVING_CRAB_LINE":
            assert abs(tw[2]) <= tol and v.kind == FULLY
        elif mode == "TURNING_IN_PLACE":
            assert math.hypot(tw[0], tw[1] + tw[2] * v.x_ref) <= tol * size
        E = E @ expm_twist(tw)
    pose = pose_of(E)
    assert np.allclose(pose[:2], res["pose"][:2], atol=tol * size * 10), (pose, res["pose"])
    assert angle_diff(pose[2], res["pose"][2]) <= tol * size * 10
    assert -math.pi < res["pose"][2] <= math.pi
    c = cmd["cmd"]
    if c in ("arc", "turn"):
        L = cmd.get("length", 0.0)
        H = cmd["heading"]
        assert abs(sum(s["heading"] for s in drives) - H) <= tol * size
        assert abs(sum(s["length"] for s in drives) - L) <= tol * size
    if "cost" in res or cmd["cmd"] == "two_arc" or (cmd["cmd"] == "move" and "heading" in cmd and v.kind != FULLY):
        # The 2-arc: at most two arcs, the cost is the design's |L1|+|L2|+||L1|-|L2|| of their R lengths.
        assert len(drives) <= 2
        Ls = [abs(s["length"]) for s in drives] + [0.0, 0.0]
        assert abs(res.get("cost", 0.0) - (Ls[0] + Ls[1] + abs(Ls[0] - Ls[1]))) <= tol * size * 10
        assert all(abs(s["heading"]) <= math.pi + 1e-6 for s in drives)
    want = expected_pose(v, cmd)
    if want is not None:
        assert abs(pose[0] - want[0]) <= tol * size * 10 and abs(pose[1] - want[1]) <= tol * size * 10, (cmd, pose)
        if want[2] is not None:
            assert angle_diff(pose[2], want[2]) <= tol * size * 10
        else:
            assert sum(abs(s["heading"]) for s in drives) <= math.pi + tol  # the short way


def check_velocity(v, cmd, res, tol):
    lo, hi = v.limits.steer
    size = 1.0 + max(abs(x) for k, x in cmd.items() if k != "cmd")
    scale = res["scale"]
    assert 0.0 < scale <= 1.0
    lim = v.limits.wheel_speed
    if lim is not None:
        assert max(abs(s) for s in res["speed"]) <= lim * (1 + tol) + tol
    for wh, s in zip(v.wheels, res["steer"]):
        assert lo - 1e-6 <= s <= hi + 1e-6 if wh.steered else s == 0.0
    tw, rms = fit_twist(v, res["steer"], res["speed"])
    assert rms <= tol * size
    crab = cmd.get("crab", 0.0)
    vv, w = cmd["v"] * scale, cmd["w"] * scale
    if v.kind == FULLY:
        want = [vv * math.cos(crab), vv * math.sin(crab), w]
    else:
        want = [vv, -w * v.x_ref, w]
    assert np.allclose(tw, want, atol=tol * size), (cmd, tw, want)


def check(v, cmd, res, tol):
    if cmd["cmd"] == "velocity":
        check_velocity(v, cmd, res, tol)
    else:
        check_position(v, cmd, res, tol)


@pytest.mark.parametrize("kind", BACKENDS)
@pytest.mark.parametrize("name", VEHICLES)
def test_random_commands_are_rigid_body_motions(name, kind):
    v, b = vehicle(name), backend(name, kind)
    rng = np.random.default_rng(sum(map(ord, name)))
    ok = refused = 0
    for cmd in random_commands(v, rng, 600):
        try:
            res = commands.run(b, cmd["cmd"], {k: x for k, x in cmd.items() if k != "cmd"})
        except MotionError as e:
            # Only the steer limits may refuse a well-formed command of a supported kind.
            assert e.code in ("steer_limit", "no_solution"), (cmd, e)
            assert v.limits.steer[1] - v.limits.steer[0] < math.pi
            refused += 1
            continue
        check(v, cmd, res, TOL[kind])
        ok += 1
    assert ok > 200


EDGE = [
    {"cmd": "arc", "length": 2.0, "heading": 0.0},  # straight line: infinite radius
    {"cmd": "arc", "length": -2.0, "heading": 0.0},  # reversing
    {"cmd": "arc", "length": 0.0, "heading": 1.0},  # point turn
    {"cmd": "turn", "heading": -math.pi},
    {"cmd": "turn", "heading": 2 * math.pi},  # full circle: pose back at start
    {"cmd": "arc", "length": 1e-9, "heading": 1e-9},  # tiny
    {"cmd": "arc", "length": 1e5, "heading": 1e-3},  # huge radius
    {"cmd": "arc", "length": 1e5, "heading": 3.0},
    {"cmd": "move", "x": 1e-7, "y": 1e-7},
    {"cmd": "move", "x": 0.0, "y": 3.0},  # heading change exactly pi (the wrap)
    {"cmd": "move", "x": 0.0, "y": -3.0},
    {"cmd": "move", "x": -2.0, "y": 0.0},  # straight behind
    {"cmd": "move", "x": 5.0, "y": 1e-12},
    {"cmd": "move", "x": 1e4, "y": -1e4},
    {"cmd": "velocity", "v": 0.0, "w": 1.0},
    {"cmd": "velocity", "v": 1e-9, "w": 0.0},
    # the 2-arc
    {"cmd": "two_arc", "x": 0.0, "y": 0.0, "heading": 1.0},  # pure heading change
    {"cmd": "two_arc", "x": 0.0, "y": 1.0, "heading": 0.0},  # parallel parking
    {"cmd": "two_arc", "x": 3.0, "y": 0.0, "heading": 0.0},  # straight ahead
    {"cmd": "two_arc", "x": -3.0, "y": 0.0, "heading": 0.0},  # straight behind
    {"cmd": "two_arc", "x": 0.0, "y": 2.0, "heading": 0.5},  # on the reference line (x_ref = 0)
    {"cmd": "two_arc", "x": 2.0, "y": 1.0, "heading": math.pi},
    {"cmd": "two_arc", "x": 2.0, "y": 1.0, "heading": -math.pi},
    {"cmd": "two_arc", "x": 1e-6, "y": 1e-6, "heading": 1e-6},
    {"cmd": "two_arc", "x": 1e3, "y": -1e3, "heading": 2.0},
    {"cmd": "velocity", "v": 100.0, "w": -50.0},
]
EDGE_FULLY = [
    {"cmd": "crab", "x": 0.0, "y": 1.0},  # 90 degree steering
    {"cmd": "crab", "x": 0.0, "y": -1.0},
    {"cmd": "crab", "x": -1.0, "y": 1e-9},
    {"cmd": "move", "x": 1.0, "y": 1.0, "heading": math.pi},
    {"cmd": "move", "x": 1.0, "y": 1.0, "heading": -math.pi},
    {"cmd": "move", "x": 1.0, "y": -1.0, "heading": 3 * math.pi},
    {"cmd": "move", "x": 0.0, "y": 0.0, "heading": 1.0},  # turn in place via move
    {"cmd": "move", "x": 1.0, "y": 0.0, "heading": 1e-12},
    {"cmd": "velocity", "v": 1.0, "w": 0.0, "crab": math.pi / 2},
    {"cmd": "velocity", "v": 1.0, "w": 0.0, "crab": -math.pi},
]


def icr_on_wheel_commands(v):
    """Arcs and velocities whose ICR sits exactly on a wheel's contact point."""
    out = []
    for wh in v.wheels:
        if abs(wh.x - v.x_ref) < 1e-12:  # the wheel is on the reference line
            out.append({"cmd": "arc", "length": wh.y * 0.8, "heading": 0.8})
            out.append({"cmd": "velocity", "v": wh.y * 0.5 if v.kind != FULLY else abs(wh.y) * 0.5, "w": 0.5,
                        **({"crab": 0.0 if wh.y > 0 else math.pi} if v.kind == FULLY else {})})
    return out


@pytest.mark.parametrize("kind", BACKENDS)
@pytest.mark.parametrize("name", VEHICLES)
def test_edge_cases(name, kind):
    v, b = vehicle(name), backend(name, kind)
    cases = EDGE + (EDGE_FULLY if v.kind == FULLY else []) + icr_on_wheel_commands(v)
    checked = 0
    wide = v.limits.steer[1] - v.limits.steer[0] >= math.pi - 1e-3
    for cmd in cases:
        try:
            res = commands.run(b, cmd["cmd"], {k: x for k, x in cmd.items() if k != "cmd"})
        except MotionError as e:
            assert e.code in ("steer_limit", "no_solution") and not wide, (cmd, e)
            continue
        tol = TOL[kind]
        check(v, cmd, res, tol * (1e3 if kind == "c" and max(abs(x) for k, x in cmd.items() if k != "cmd") > 100 else 1))
        checked += 1
    assert checked >= 5


@pytest.mark.parametrize("kind", BACKENDS)
@pytest.mark.parametrize("name", VEHICLES)
def test_icr_on_wheel_keeps_angle_and_does_not_drive(name, kind):
    v, b = vehicle(name), backend(name, kind)
    for wh in v.wheels:
        if abs(wh.x - v.x_ref) < 1e-12 and v.kind != FULLY:
            try:
                res = b.arc(wh.y * 0.8, 0.8)
            except MotionError as e:
                assert e.code == "steer_limit"
                continue
            seg = res["segments"][-1]
            assert abs(seg["drive"][wh.index]) < 1e-6
            assert seg["steer"][wh.index] == 0.0
    if v.kind == FULLY:
        # ICR on the front-left wheel: that wheel keeps its previous angle.
        wh = v.wheels[0]
        prev = [0.3] * v.n
        seq = b.move(*_arc_about(wh.x, wh.y, 0.5), prev=prev)
        seg = seq["segments"][-1]
        assert abs(seg["drive"][0]) < 1e-5
        assert abs(seg["steer"][0] - 0.3) < 1e-6


def _arc_about(cx, cy, h):
    """Pose reached by turning the origin by h about (cx, cy)."""
    c, s = math.cos(h), math.sin(h)
    x = cx - (c * cx - s * cy)
    y = cy - (s * cx + c * cy)
    return x, y, h


@pytest.mark.parametrize("kind", BACKENDS)
@pytest.mark.parametrize("name", VEHICLES)
def test_zero_moves_are_empty_and_bad_numbers_refused(name, kind):
    v, b = vehicle(name), backend(name, kind)
    zero = [b.arc(0.0, 0.0), b.turn(0.0), b.move(0.0, 0.0)]
    if v.kind == FULLY:
        zero += [b.crab(0.0, 0.0), b.move(0.0, 0.0, 0.0), b.move(0.0, -0.0, -0.0)]
    zero.append(b.two_arc(0.0, 0.0, 0.0))
    for res in zero:
        assert res["segments"] == [] and res["pose"] == [0.0, 0.0, 0.0]
    for bad in (math.nan, math.inf, -math.inf, 1e300, 2e6):
        for call in (lambda: b.arc(bad, 0.1), lambda: b.arc(1.0, bad), lambda: b.turn(bad), lambda: b.move(bad, 1.0),
                     lambda: b.two_arc(1.0, bad, 0.0), lambda: b.two_arc(1.0, 1.0, bad),
                     lambda: b.velocity(bad, 0.0), lambda: b.velocity(0.0, bad)):
            with pytest.raises(MotionError) as ei:
                call()
            assert ei.value.code == "invalid_command"


@pytest.mark.parametrize("kind", BACKENDS)
@pytest.mark.parametrize("name", VEHICLES)
def test_steer_choice_nearest_previous_and_flip(name, kind):
    v, b = vehicle(name), backend(name, kind)
    if not v.has_steering:
        return
    lo, hi = v.limits.steer
    # Reversing straight: the wheels stay at 0 and drive backwards (no half-turn).
    res = b.arc(-1.0, 0.0)
    seg = res["segments"][-1]
    assert all(s == 0.0 for s in seg["steer"]) and all(d < 0 for d in seg["drive"])
    if v.kind == FULLY and hi - lo >= math.pi - 1e-3:
        # Crab at 90 degrees from a previous angle near -pi/2 keeps the wheels there.
        r1 = b.crab(0.0, 1.0, prev=[-1.4] * v.n)["segments"][-1]
        r2 = b.crab(0.0, 1.0, prev=[1.4] * v.n)["segments"][-1]
        assert all(abs(s + math.pi / 2) < 1e-5 for s in r1["steer"]) and all(d < 0 for d in r1["drive"])
        assert all(abs(s - math.pi / 2) < 1e-5 for s in r2["steer"]) and all(d > 0 for d in r2["drive"])


@pytest.mark.parametrize("name", VEHICLES)
def test_wheel_speed_limit_scales_command(name):
    v, b = vehicle(name), backend(name, "python")
    lim = v.limits.wheel_speed
    res = b.velocity(10 * lim, 0.5 * lim)
    assert res["scale"] < 1.0
    assert abs(max(abs(s) for s in res["speed"]) - lim) < 1e-12
    slow = b.velocity(0.01 * lim, 0.0)
    assert slow["scale"] == 1.0
