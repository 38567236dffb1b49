"""Velocity commands the steer limits do not admit: saturated by the stated rule (default) or refused with the
vehicle stopped (control.velocity_limit: refuse), on every kind of vehicle, through Python, the C and the
C runtime (`wlgen simulate`)."""

import io
import json
import math

import numpy as np
import pytest

from conftest import ROOT, backend, vehicle
from wlgen.abi import MotionError
from wlgen.backends.cbackend import CBackend
from wlgen.backends.motion import PythonBackend
from wlgen.frontend.model import parse_vehicle
from wlgen.tools import physics, simulate

FULLY_NARROW = """
name: narrow4
wheel_diameter: 0.3
axles:
  - {x: 0.6, steered: true, wheels: [0.4, -0.4]}
  - {x: -0.6, steered: true, wheels: [0.4, -0.4]}
limits: {steer: [-0.5, 0.5], wheel_speed: 2.0}
"""


def backends(v):
    return {"python": PythonBackend(v), "c": CBackend(v), "c-double": CBackend(v, double=True)}


TOL = {"python": 1e-8, "c": 2e-4, "c-double": 1e-8}


def at_limit(v, steer, tol=1e-5):
    lo, hi = v.limits.steer
    return any(w.steered and (abs(s - lo) < tol or abs(s - hi) < tol) for w, s in zip(v.wheels, steer))


@pytest.mark.parametrize("kind", ["python", "c", "c-double"])
def test_partially_steered_keeps_the_speed_of_R_and_clamps_the_curvature(kind):
    v = vehicle("car4")
    b = backends(v)[kind]
    res = b.velocity(0.05, 3.0)  # the turn asked for is far tighter than the car can steer
    assert res["limited"] is True
    assert not physics.check(v, {"cmd": "velocity", "v": 0.05, "w": 3.0}, res, TOL[kind])
    rho = 0.05 / res["twist"][2]
    rmin = 4.580409462403066  # the car's tightest radius (wlgen info), independently: wheelbase / tan(0.6) + track / 2
    assert abs(rmin - (2.6 / math.tan(0.6) + 0.78)) < 1e-9
    assert abs(rho - rmin) < 1e-6 * rmin
    assert at_limit(v, res["steer"])  # the inner front wheel at its steer limit
    # the same command the other way round, and an admissible one untouched
    left = b.velocity(0.05, -3.0)
    assert left["limited"] and abs(0.05 / left["twist"][2] + rmin) < 1e-6 * rmin
    ok = b.velocity(0.2, 0.01)
    assert ok["limited"] is False and abs(ok["twist"][2] - 0.01) < 1e-7
    # a point turn the car cannot do: standing still
    still = b.velocity(0.0, 0.5)
    assert still["limited"] and all(abs(x) < 1e-12 for x in still["twist"] + still["speed"])


@pytest.mark.parametrize("kind", ["python", "c", "c-double"])
def test_fully_steered_keeps_the_velocity_and_reduces_the_yaw_to_the_largest_admitted(kind):
    v = parse_vehicle(FULLY_NARROW.encode(), "narrow4.yaml")
    b = backends(v)[kind]
    cmd = {"cmd": "velocity", "v": 0.5, "w": 2.0, "crab": 0.2}
    res = b.velocity(0.5, 2.0, 0.2)
    assert res["limited"] is True and 0 < res["twist"][2] < 2.0
    assert not physics.check(v, cmd, res, TOL[kind])
    assert abs(math.atan2(res["twist"][1], res["twist"][0]) - 0.2) < 1e-6  # the direction kept
    assert at_limit(v, res["steer"], tol=1e-4)
    # the largest: a yaw rate 1e-3 larger is not admitted (refusal through the Python backend's own check)
    py = PythonBackend(v)
    t = list(res["twist"])
    t[2] *= 1.001
    assert py._admits(t, [0.0] * v.n) is None
    # a crab the limits cannot steer (80 degrees): turned to the nearest direction they allow, no yaw
    side = b.velocity(0.5, 0.0, 1.4)
    assert side["limited"] and abs(side["twist"][2]) < 1e-12
    assert abs(math.atan2(side["twist"][1], side["twist"][0]) - 0.5) < 1e-6
    assert abs(math.hypot(side["twist"][0], side["twist"][1]) - 0.5) < 1e-6


FULLY_OFFSET = FULLY_NARROW.replace("name: narrow4", "name: offset4").replace(
    "steer: [-0.5, 0.5]", "steer: [-0.3, 1.0]"
)


@pytest.mark.parametrize("kind", ["python", "c", "c-double"])
def test_a_crab_turned_to_the_nearest_admitted_direction_all_round(kind):
    """Limits not symmetric about 0 ([-0.3, 1.0]: the admitted directions of travel are [-0.3, 1.0] and
    [-0.3 - pi, 1.0 - pi] mod 2 pi), a translation in every direction around the circle (crab every 0.01 rad,
    forward and backward): the vehicle goes the admitted direction nearest in angle to the command's, found here
    by a dense search over the admitted arcs (1.6e-5 rad), at the command's speed, and never turns."""
    v = parse_vehicle(FULLY_OFFSET.encode(), "offset4.yaml")
    b = backends(v)[kind]
    lo, hi = v.limits.steer
    arc = np.linspace(lo, hi, 80001)
    admitted = np.concatenate([arc, arc - math.pi])

    def gap(x, y):
        return abs(math.remainder(x - y, 2 * math.pi))

    tol = 1e-6 if kind != "c" else 1e-4
    for k in range(-314, 315):
        for speed in (0.5, -0.5):
            crab = k / 100
            res = b.velocity(speed, 0.0, crab)
            d = (
                math.atan2(math.sin(crab), math.cos(crab))
                if speed > 0
                else math.atan2(-math.sin(crab), -math.cos(crab))
            )
            near = float(admitted[np.argmin(np.abs(np.remainder(admitted - d + math.pi, 2 * math.pi) - math.pi))])
            got = math.atan2(res["twist"][1], res["twist"][0])
            if any(lo - 1e-6 <= x <= hi + 1e-6 for x in (d, d - math.pi, d + math.pi)):  # admitted: unchanged
                assert res["limited"] is False and gap(got, d) < tol, (crab, speed, res)
                continue
            assert res["limited"] is True, (crab, speed, res)
            assert gap(got, near) < tol or abs(gap(got, d) - gap(near, d)) < tol, (crab, speed, got, near)
            assert abs(math.hypot(res["twist"][0], res["twist"][1]) - 0.5) < tol and res["twist"][2] == 0.0


def test_the_c_saturates_like_python():
    v = parse_vehicle(FULLY_NARROW.encode(), "narrow4.yaml")
    bs = backends(v)
    for name, veh in (("narrow4", v), ("car4", vehicle("car4")), ("asym3", vehicle("asym3"))):
        bb = bs if name == "narrow4" else backends(veh)
        for vv, w, crab in ((0.3, 1.5, 0.0), (-0.4, 2.0, 0.0), (0.1, -5.0, 0.0), (0.0, 1.0, 0.0), (0.5, 1.0, 0.4)):
            if crab and veh.kind != "fully steered":
                continue
            ref = bb["python"].velocity(vv, w, crab)
            for kind in ("c", "c-double"):
                got = bb[kind].velocity(vv, w, crab)
                assert got["limited"] == ref["limited"], (name, vv, w)
                tol = 1e-9 if kind == "c-double" else 2e-4
                assert all(
                    abs(a - b) <= tol * (1 + abs(a))
                    for a, b in zip(ref["twist"] + ref["speed"], got["twist"] + got["speed"])
                ), (name, vv, w, kind)


def test_skid_steered_never_saturates():
    b = backend("skid6", "c")
    for vv, w in ((0.1, 5.0), (0.0, 3.0), (-1.0, -2.0)):
        assert b.velocity(vv, w)["limited"] is False


def _sim(v, events):
    out = io.StringIO()
    simulate.run(v, io.StringIO("".join(json.dumps(e) + "\n" for e in events)), out)
    return [json.loads(x) for x in out.getvalue().splitlines()]


def test_runtime_saturates_and_keeps_driving():
    ev = _sim(
        vehicle("car4"),
        [
            {"t": 0.0, "cmd": "velocity", "v": 0.2, "w": 0.0},
            {"t": 0.2, "cmd": "velocity", "v": 0.2, "w": 3.0},
            {"t": 3.0, "cmd": "end"},
        ],
    )
    assert not [e for e in ev if e["event"] == "error"], ev
    end = ev[-1]
    assert end["state"] in ("VELOCITY_DRIVING", "VELOCITY_STEERING")
    assert end["pose"][2] > 0.05  # it turned (left), at the curvature the car can do


def test_refuse_mode_stops_the_vehicle():
    text = (ROOT / "vehicles" / "car4.yaml").read_text()
    assert "control:" not in text
    v = parse_vehicle((text + "\ncontrol:\n  velocity_limit: refuse\n").encode(), "car4_refuse.yaml")
    assert v.control.velocity_limit == "refuse"
    with pytest.raises(MotionError) as ei:
        PythonBackend(v).velocity(0.05, 3.0)
    assert ei.value.code == "steer_limit"
    with pytest.raises(MotionError):
        CBackend(v).velocity(0.05, 3.0)
    ev = _sim(
        v,
        [
            {"t": 0.0, "cmd": "velocity", "v": 0.2, "w": 0.0},
            {"t": 0.5, "cmd": "velocity", "v": 0.05, "w": 3.0},
            {"t": 5.0, "cmd": "end"},
        ],
    )
    errors = [e for e in ev if e["event"] == "error"]
    assert errors and errors[0]["error"] == "steer_limit" and abs(errors[0]["t"] - 0.5) < 1e-9, ev
    states = [(e["t"], e["state"]) for e in ev if e["event"] == "state"]
    assert any(s == "STOPPING" and t >= 0.5 for t, s in states), states
    assert ev[-1]["state"] == "IDLE", ev[-1]  # the older command did not keep running


@pytest.mark.parametrize("kind", ["python", "c", "c-double"])
def test_prev_steer_outside_the_limits_never_reaches_a_set_point(kind):
    """A wheel on the ICR keeps its previous angle, clamped into the limits; a bad prev_steer is refused
    up front, even for a motion with no segment."""
    b = backend("car4", kind)
    v = vehicle("car4")
    lo, hi = v.limits.steer
    res = b.velocity(0.0, 0.0, prev=[3.0, -3.0, 0.0, 0.0])
    assert all(lo - 1e-6 <= s <= hi + 1e-6 for s in res["steer"]), res["steer"]  # (the float build: 0.6f)
    for bad in ([math.nan, 0, 0, 0], [200.0, 0, 0, 0]):
        with pytest.raises(MotionError) as ei:
            b.arc(0.0, 0.0, prev=bad)
        assert ei.value.code == "invalid_command"


UNBOUNDED = """
name: nolimit4
wheel_diameter: 0.3
axles:
  - {x: 0.5, steered: true, wheels: [0.4, -0.4]}
  - {x: -0.5, steered: false, wheels: [0.4, -0.4]}
"""


@pytest.mark.parametrize("kind", ["python", "c", "c-double"])
def test_a_vehicle_without_a_speed_limit_still_bounds_velocity_commands(kind):
    """No limits.wheel_speed in the file: velocity commands are scaled to the default 0.5 m/s, never driven at
    whatever speed the command asks for (a 10 m/s typo would otherwise reach the motors)."""
    v = parse_vehicle(UNBOUNDED, "nolimit4.yaml")
    assert v.limits.wheel_speed is None
    res = backends(v)[kind].velocity(10.0, 0.0)
    assert max(abs(s) for s in res["speed"]) == pytest.approx(0.5, rel=TOL[kind] + 1e-7)
    assert res["scale"] == pytest.approx(0.05, rel=1e-4)
    assert not physics.check(v, {"cmd": "velocity", "v": 10.0, "w": 0.0}, res, TOL[kind])
    slow = backends(v)[kind].velocity(0.1, 0.0)  # an admissible command is untouched
    assert slow["scale"] == 1.0 and max(abs(s) for s in slow["speed"]) == pytest.approx(0.1, rel=1e-6)
