"""Property tests: every result must be a physically consistent rigid-body motion.

Run on every example vehicle, through the Python backend, the C backend (float,
the shipped precision) and the C backend in double precision.
"""

import math

import numpy as np
import pytest

from conftest import VEHICLES, backend, random_commands, vehicle
from wlgen.backends.motion import MotionError
from wlgen.frontend import commands
from wlgen.frontend.model import FULLY
from wlgen.tools import commandgen, physics

BACKENDS = ["python", "c", "c-double"]
TOL = {"python": 1e-8, "c": 2e-4, "c-double": 1e-8}


def check(v, cmd, res, tol):
    """Every physical check of wlgen.tools.physics (the same code `wlgen verify` runs) must hold."""
    problems = physics.check(v, cmd, res, tol)
    assert not problems, (cmd, problems)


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


@pytest.mark.parametrize("kind", BACKENDS)
@pytest.mark.parametrize("name", VEHICLES)
def test_edge_cases(name, kind):
    v, b = vehicle(name), backend(name, kind)
    cases = commandgen.singular_commands(v)
    checked = 0
    wide = v.limits.steer[1] - v.limits.steer[0] >= math.pi - 1e-3
    for cmd in cases:
        try:
            res = commands.run(b, cmd["cmd"], {k: x for k, x in cmd.items() if k != "cmd"})
        except MotionError as e:
            assert e.code in ("steer_limit", "no_solution") and not wide, (cmd, e)
            continue
        tol = TOL[kind]
        check(
            v, cmd, res, tol * (1e3 if kind == "c" and max(abs(x) for k, x in cmd.items() if k != "cmd") > 100 else 1)
        )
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
        for call, args in (
            (b.arc, (bad, 0.1)),
            (b.arc, (1.0, bad)),
            (b.turn, (bad,)),
            (b.move, (bad, 1.0)),
            (b.two_arc, (1.0, bad, 0.0)),
            (b.two_arc, (1.0, 1.0, bad)),
            (b.velocity, (bad, 0.0)),
            (b.velocity, (0.0, bad)),
        ):
            with pytest.raises(MotionError) as ei:
                call(*args)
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
