"""Steering-axis offsets (a wheel's ``steer_offset: D``): its contact point lies D from its steering axis along its
axle, P(a) = S + D (-sin a, cos a).  Checked by physics, not by the formulas under test: a rigid-body
least-squares fit of the contact points' velocities, forward kinematics from independently computed wheel
motions, the kinematic world's scrub (the contact points' sliding) over the runtime's moves with and without the
steer segments' drives, the runtime's odometry against the world's true pose, MuJoCo's chassis and slip, and
one-line errors for bad offsets."""

from __future__ import annotations

import dataclasses
import io
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from wlgen.backends.cbackend import CBackend
from wlgen.backends.motion import PythonBackend
from wlgen.frontend.model import FULLY, PARTIALLY, VehicleError, parse_vehicle
from wlgen.tools import simulate as S

D = 0.05  # m

#: A fully steered rover with its wheels 5 cm outboard of their steering axes.
OFF4 = """name: off4
wheel_diameter: 0.3
axles:
  - x: 0.5
    steered: true
    wheels: [{y: 0.4, name: lf, steer_offset: 0.05}, {y: -0.4, name: rf, steer_offset: -0.05}]
  - x: -0.5
    steered: true
    wheels: [{y: 0.4, name: lr, steer_offset: 0.05}, {y: -0.4, name: rr, steer_offset: -0.05}]
limits:
  steer: [-3.1, 3.1]
  steer_rate: 1.0
  wheel_speed: 0.5
"""


def corner6(offset: float):
    """vehicles/corner6.yaml (partially steered) with its four steered wheels `offset` outboard of their axes."""
    text = (ROOT / "vehicles" / "corner6.yaml").read_text()
    if offset:
        for name in ("lf", "lr"):
            text = text.replace(f"name: {name}}}", f"name: {name}, steer_offset: {offset}}}")
        for name in ("rf", "rr"):
            text = text.replace(f"name: {name}}}", f"name: {name}, steer_offset: {-offset}}}")
        text = text.replace("name: corner6", "name: corner6o")
    return parse_vehicle(text, "corner6o.yaml" if offset else "vehicles/corner6.yaml")


@pytest.fixture(scope="module")
def off4():
    return parse_vehicle(OFF4, "off4.yaml")


@pytest.fixture(scope="module")
def c6o():
    return corner6(D)


@pytest.fixture(scope="module")
def off4r():
    """off4 with one wheel's own steer range: per-wheel ranges and offsets together (the descriptor's
    WL_OWN_RANGES_OFFSETS)."""
    text = OFF4.replace("name: lf, steer_offset: 0.05}", "name: lf, steer_offset: 0.05, steer: [-2.6, 2.9]}")
    v = parse_vehicle(text.replace("name: off4", "name: off4r"), "off4r.yaml")
    assert v.own_ranges and v.has_offsets
    return v


@pytest.fixture(params=["float", "double"])
def precision(request, monkeypatch):
    """simulate's runtime built as the firmware's float, or with WL_DOUBLE (each precision takes its own branches)."""
    if request.param == "double":
        monkeypatch.setattr(S, "CBackend", lambda v: CBackend(v, double=True))
    return request.param


def zero_offsets(v):
    """The same vehicle with every offset 0 (another name: its own C build)."""
    ws = tuple(dataclasses.replace(w, offset=0.0) for w in v.wheels)
    return dataclasses.replace(v, wheels=ws, name=v.name + "z")


def contact(wh, a):
    """The contact point of wheel wh at steer angle a: the steering axis moved D along the axle (a + pi/2)."""
    d = float(wh.offset)
    return np.array([float(wh.x) + d * math.cos(a + math.pi / 2), float(wh.y) + d * math.sin(a + math.pi / 2)])


def body_velocity(tw, p):
    """Velocity of the body point p under the twist tw at the origin."""
    return np.array([tw[0] - tw[2] * p[1], tw[1] + tw[2] * p[0]])


def rigid_fit(points, vels):
    """Least-squares twist of velocities measured at points, and the largest residual (numpy's lstsq)."""
    rows, rhs = [], []
    for p, u in zip(points, vels):
        rows += [[1.0, 0.0, -p[1]], [0.0, 1.0, p[0]]]
        rhs += [u[0], u[1]]
    A, b = np.array(rows), np.array(rhs)
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    return sol, float(np.max(np.abs(A @ sol - b)))


def backends(v):
    return {"python": PythonBackend(v), "c": CBackend(v), "c-double": CBackend(v, double=True)}


TOL = {"python": 1e-9, "c": 3e-5, "c-double": 1e-9}


def random_twist(v, rng):
    vx, vy, w = rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.8, 0.8)
    if v.kind == PARTIALLY:
        vy = -w * v.x_ref
    return [vx, vy, w]


@pytest.mark.parametrize("which", ["off4", "c6o"])
def test_wheel_commands_roll_every_contact_point_with_the_body(which, request):
    """For random twists, the (steer, speed) of both backends make each contact point P(a) move as the body does
    there: the contact points' velocities (speed along the heading) fit a rigid body with zero residual, that body
    is the commanded (scaled) twist, and the body's velocity at P(a) has no component along the axle."""
    v = request.getfixturevalue(which)
    rng = np.random.default_rng(7)
    twists = [random_twist(v, rng) for _ in range(40)]
    for kind, b in backends(v).items():
        tol = TOL[kind]
        for tw in twists:
            r = b.twist(*tw)
            pts = [contact(wh, a) for wh, a in zip(v.wheels, r["steer"])]
            vels = [s * np.array([math.cos(a), math.sin(a)]) for s, a in zip(r["speed"], r["steer"])]
            got, res = rigid_fit(pts, vels)
            assert res <= tol, (kind, tw, res)
            assert np.allclose(got, r["twist"], atol=tol), (kind, tw, got, r["twist"])
            assert np.allclose(np.array(r["twist"]) / r["scale"], tw, atol=tol * 10), (kind, tw, r)
            for p, a in zip(pts, r["steer"]):
                axle = np.array([-math.sin(a), math.cos(a)])
                assert abs(body_velocity(r["twist"], p) @ axle) <= tol, (kind, tw)
        # a position move's drive segments likewise (distances for unit time)
        for tw in twists[:10]:
            seq = b.move(tw[0], tw[1], tw[2]) if v.kind == FULLY else b.arc(tw[0], tw[2])
            for seg in seq["segments"]:
                if seg["mode"] == "STEERING_IN_PLACE":
                    continue
                pts = [contact(wh, a) for wh, a in zip(v.wheels, seg["steer"])]
                vels = [d * np.array([math.cos(a), math.sin(a)]) for d, a in zip(seg["drive"], seg["steer"])]
                got, res = rigid_fit(pts, vels)
                assert res <= tol * 10 and np.allclose(got, seg["twist"], atol=tol * 10), (kind, tw, res, got, seg)


def motions(v, tw):
    """Each wheel's steer angle and the distance it rolls under the twist, from the rigid body alone: the angle
    whose axle line passes through the ICR (the steering axis S moves along it), the rim distance the body's
    velocity at the contact point along the heading."""
    steer, drive = [], []
    for wh in v.wheels:
        vs = body_velocity(tw, (float(wh.x), float(wh.y)))
        a = math.atan2(vs[1], vs[0]) if wh.steered else 0.0
        steer.append(a)
        drive.append(float(body_velocity(tw, contact(wh, a)) @ np.array([math.cos(a), math.sin(a)])))
    return steer, drive


@pytest.mark.parametrize("which", ["off4", "c6o"])
def test_forward_kinematics_recovers_the_twist_from_offset_wheel_motions(which, request):
    v = request.getfixturevalue(which)
    rng = np.random.default_rng(11)
    for kind, b in backends(v).items():
        tol = TOL[kind]
        for _ in range(30):
            tw = random_twist(v, rng)
            steer, drive = motions(v, tw)
            r = b.forward(steer, drive)
            assert np.allclose(r["twist"], tw, atol=tol * 10), (kind, tw, r)
            assert max(r["residual"]) <= tol * 10, (kind, tw, r)
        # a wheel that slips shows in its own residual
        steer, drive = motions(v, [0.3, 0.0 if v.kind == FULLY else 0.0, 0.0])
        drive[0] += 0.05
        r = b.forward(steer, drive)
        assert max(range(v.n), key=lambda i: r["residual"][i]) == 0, (kind, r)


@pytest.mark.parametrize("double", [False, True], ids=["float", "double"])
def test_wheels_to_twist_with_and_without_offsets(off4, double):
    """`<name>_wheels_to_twist` (the C forward kinematics without the odometry step), with and without offsets:
    independently computed wheel motions give their twist, with or without a residual array; a non-finite or
    missing argument is WL_EINVAL with the twist cleared."""
    from wlgen.abi import Status

    rng = np.random.default_rng(5)
    for v in (off4, zero_offsets(off4)):
        b = CBackend(v, double=double)
        n, R = v.n, b.real
        for with_res in (True, False):
            for _ in range(10):
                tw = random_twist(v, rng)
                steer, drive = motions(v, tw)
                out, res = (R * 3)(), (R * n)()
                st = b._wheels_to_twist((R * n)(*steer), (R * n)(*drive), out, res if with_res else None)
                assert st == 0 and np.allclose(list(out), tw, atol=3e-4 if not double else 1e-9), (
                    v.name,
                    tw,
                    list(out),
                )
                assert not with_res or max(res) <= (3e-4 if not double else 1e-9)
        bad = list(motions(v, [0.3, 0.0, 0.1])[1])
        bad[1] = math.nan
        for with_res in (True, False):
            out = (R * 3)(9.0, 9.0, 9.0)
            st = b._wheels_to_twist((R * n)(*[0.0] * n), (R * n)(*bad), out, (R * n)() if with_res else None)
            assert st == Status.EINVAL and list(out) == [0.0, 0.0, 0.0], (v.name, st, list(out))
        assert b._wheels_to_twist(None, (R * n)(), (R * 3)(), None) == Status.EINVAL


def test_steer_segments_roll_the_contact_points(off4, c6o, off4r):
    """A position move's steer-in-place segments roll each offset wheel by the distance its contact point moves as
    it steers (the integral of the contact point's velocity along the heading, summed over small angle steps),
    0 for the wheels without an offset; the C agrees, also on a vehicle whose wheels have their own ranges too."""
    for v in (off4, c6o, off4r):
        for kind, b in backends(v).items():
            prev = [0.1 if wh.steered else 0.0 for wh in v.wheels]
            seq = b.move(1.0, 0.4, 0.6, prev=prev) if v.kind == FULLY else b.two_arc(2.0, 0.3, 0.1, prev=prev)
            last = prev
            steers = 0
            for seg in seq["segments"]:
                if seg["mode"] == "STEERING_IN_PLACE":
                    steers += 1
                    for wh, a0, a1, d in zip(v.wheels, last, seg["steer"], seg["drive"]):
                        k = 2000
                        angles = np.linspace(a0, a1, k + 1)
                        pts = np.array([contact(wh, a) for a in angles])
                        mids = 0.5 * (angles[1:] + angles[:-1])
                        rolled = float(np.sum(np.sum(np.diff(pts, axis=0) * np.c_[np.cos(mids), np.sin(mids)], axis=1)))
                        assert abs(d - rolled) <= 1e-6 + TOL[kind], (v.name, kind, wh.name, d, rolled)
                        if wh.offset and abs(a1 - a0) > 0.01:
                            assert abs(d) > 0.0005, (v.name, kind, wh.name, d)
                last = seg["steer"]
            assert steers >= 1


def run_sim(v, cmd, args, *, zero_steer_drives=False, world=None, limit=60000, double=False):
    """A position command through the runtime (float C, or double) in a world; -> (simulator, scrub in steer
    segments)."""
    sim = S.Simulator(v, world=world, double=double)
    if zero_steer_drives:  # the compensation left out: the steer segments' drives zeroed in a copy of the sequence
        orig = sim.c.raw_sequence

        def raw(c, a, p=None):
            seq = orig(c, a, p)
            for k in range(seq.count):
                if seq.segment[k].mode == 0:  # STEERING_IN_PLACE
                    for i in range(v.n):
                        seq.segment[k].drive[i] = 0.0
            return seq

        sim.c.raw_sequence = raw
    out = S.Output(io.StringIO())
    sim.command(cmd, args, out)
    w = sim.world
    measure = (lambda: w.scrub) if hasattr(w, "scrub") else (lambda: float(w.slip.sum()))
    scrub = 0.0
    for t in range(limit):
        st = S.STATES[sim.state]
        before = measure()
        sim.step(out, None)
        if st == "POSITION_STEERING":
            scrub += measure() - before
        if S.STATES[sim.state] == "IDLE" and t > 2:
            break
    text = out.stream.getvalue()
    assert '"error"' not in text and '"done"' in text, text
    return sim, scrub


MOVES = {
    "off4": [
        ("move", {"x": 1.0, "y": 0.5, "heading": 0.7}),
        ("turn", {"heading": 1.0}),
        ("crab", {"x": 0.3, "y": 0.4}),
    ],
    "c6o": [
        ("arc", {"length": 1.0, "heading": 0.15}),
        ("turn", {"heading": 0.5}),
        ("two_arc", {"x": 2.0, "y": 0.3, "heading": 0.1}),
    ],
}


def goal(v, cmd, args):
    b = PythonBackend(v)
    return np.array(getattr(b, cmd)(**args)["pose"])


def pose_err(a, b):
    return math.hypot(a[0] - b[0], a[1] - b[1]), abs(math.atan2(math.sin(a[2] - b[2]), math.cos(a[2] - b[2])))


@pytest.mark.parametrize("which", ["off4", "c6o"])
def test_kinematic_world_steer_segments_do_not_scrub_and_odometry_is_true(which, request, precision):
    """The runtime rolls the offset wheels as they steer: the kinematic world's scrub in the steer segments is at
    most a tenth of the scrub with the steer segments' drives zeroed, the move ends at its goal, and the runtime's
    odometry ends at the world's true pose."""
    v = request.getfixturevalue(which)
    for cmd, args in MOVES[which]:
        want = goal(v, cmd, args)
        sim, scrub = run_sim(v, cmd, args)
        _, bare = run_sim(v, cmd, args, zero_steer_drives=True)
        assert bare > 0.005, (cmd, bare)
        assert scrub <= 0.1 * bare, (cmd, scrub, bare)
        d, h = pose_err(sim.world.pose, want)
        assert d < 2e-3 and h < 2e-3, (cmd, sim.world.pose, want)
        _, odom, _ = sim.estimates()
        d, h = pose_err(odom, sim.world.pose)
        assert d < 2e-3 and h < 2e-3, (cmd, odom, sim.world.pose)


@pytest.mark.parametrize("double", [False, True], ids=["float", "double"])
@pytest.mark.parametrize("wheel_speed", [0.5, 0.02])
def test_steer_segments_roll_in_both_precisions_and_at_a_slow_wheel_speed(off4, wheel_speed, double):
    """The runtime in float and in double, and with a wheel_speed below the roll's share of the steer rate
    (|D| 0.9 steer_rate = 0.045 m/s: the wheels then roll at wheel_speed and the steer follows them): every steer
    segment's scrub in the kinematic world is at most a tenth of the scrub with its drives zeroed, the move ends at
    its goal, no drive is sent beyond wheel_speed and no steer set-point moves faster than steer_rate."""
    v = dataclasses.replace(off4, limits=dataclasses.replace(off4.limits, wheel_speed=wheel_speed))
    if wheel_speed != off4.limits.wheel_speed:
        v = dataclasses.replace(v, name="off4slow")
    for cmd, args in MOVES["off4"]:
        want = goal(v, cmd, args)
        w, speeds, sent, tick = S.KinematicWorld(v), [], {}, [0]
        orig_drive, orig_steer, orig_advance = w.drive_to, w.steer_to, w.advance

        def drive_to(i, pos, speed, accel, orig_drive=orig_drive, speeds=speeds):
            speeds.append(speed)
            orig_drive(i, pos, speed, accel)

        def steer_to(i, a, orig_steer=orig_steer, sent=sent, tick=tick):
            sent.setdefault(i, {})[tick[0]] = a  # per wheel: the tick's last set-point
            orig_steer(i, a)

        def advance(dt, orig_advance=orig_advance, tick=tick):
            tick[0] += 1
            orig_advance(dt)

        w.drive_to, w.steer_to, w.advance = drive_to, steer_to, advance
        sim, scrub = run_sim(v, cmd, args, double=double, world=w)
        _, bare = run_sim(v, cmd, args, double=double, zero_steer_drives=True)
        assert bare > 0.005 and scrub <= 0.1 * bare, (cmd, scrub, bare)
        rates = [
            abs(a1 - a0) / ((t1 - t0) * sim.dt)
            for by_tick in sent.values()
            for (t0, a0), (t1, a1) in zip(sorted(by_tick.items()), sorted(by_tick.items())[1:])
        ]
        assert max(speeds) <= wheel_speed + 1e-6 and max(rates) <= v.limits.steer_rate * 1.01, (cmd, max(rates))
        d, h = pose_err(w.pose, want)
        assert d < 2e-3 and h < 2e-3, (cmd, w.pose, want)


def test_velocity_driving_rolls_the_wheels_as_they_steer(off4, precision):
    """Velocity commands from rest: while the offset wheels steer onto their angles the runtime drives each at the
    speed that rolls its contact point (-D da/dt); the kinematic world's scrub then is at most a tenth of the scrub
    with those drives left out (the wheels held at rest while they steer, as without offsets), and no wheel is sent
    a speed beyond wheel_speed."""

    def run(compensate):
        sim = S.Simulator(off4)
        w = sim.world
        sent = []
        orig = w.drive_at

        def drive_at(i, vel, acc):
            sent.append(vel)
            if not compensate and S.STATES[sim.rt_state(sim.rt)] == "VELOCITY_STEERING":
                vel = 0.0
            orig(i, vel, acc)

        w.drive_at = drive_at
        out = S.Output(io.StringIO())
        events = [(0.0, (0.3, 0.8)), (3.0, None), (5.0, (0.2, -0.8)), (8.0, None), (10.0, (0.0, 0.5))]
        k, scrub = 0, 0.0
        while sim.now < 12.0:
            while k < len(events) and events[k][0] <= sim.now + 1e-9:
                e = events[k][1]
                sim.command("stop", {}, out) if e is None else sim.command("velocity", {"v": e[0], "w": e[1]}, out)
                k += 1
            st, before = S.STATES[sim.state], w.scrub
            sim.step(out, None)
            if st == "VELOCITY_STEERING":
                scrub += w.scrub - before
        assert max(abs(s) for s in sent) <= off4.limits.speed_max + 1e-6
        return scrub

    comp, bare = run(True), run(False)
    assert bare > 0.05 and comp <= 0.1 * bare, (comp, bare)


def test_verify_physics_accepts_offset_results(off4, c6o):
    """wlgen verify's physics checks (the rigid-body fit at the contact points, the steer segments' rolls) pass on
    the Python backend's results for the random commands verify sends."""
    from conftest import random_commands
    from wlgen.frontend import commands
    from wlgen.tools import physics

    for v in (off4, c6o):
        b = PythonBackend(v)
        rng = np.random.default_rng(3)
        checked = 0
        for cmd in random_commands(v, rng, 150):
            args = {k: x for k, x in cmd.items() if k not in ("cmd", "prev")}
            try:
                res = commands.run(b, cmd["cmd"], args, prev=cmd.get("prev"))
            except Exception:  # refused commands are verify's other checks
                continue
            assert physics.check(v, cmd, res, 1e-9) == [], (v.name, cmd)
            checked += 1
        assert checked > 50


@pytest.mark.parametrize(
    "old, new, needle",
    [
        (
            "steer_offset: 0.05}, {y: -0.4",
            "steer_offset: .nan}, {y: -0.4",
            "off4.yaml:6: axles[0].wheels[0].steer_offset: expected a finite number",
        ),
        (
            "steer_offset: 0.05}, {y: -0.4",
            "steer_offset: 0.5}, {y: -0.4",
            "axles[0].wheels[0].steer_offset: expected |steer_offset| below 0.4 m, half the distance to wheel 'rf'",
        ),
        (
            "steer_offset: 0.05}, {y: -0.4",
            "steer_offset: 3}, {y: -0.4",
            "axles[0].wheels[0].steer_offset: expected a number of metres in [-1, 1]",
        ),
        (
            "steer_offset: 0.05}, {y: -0.4",
            "steer_offset: x}, {y: -0.4",
            "axles[0].wheels[0].steer_offset: expected a number (metres)",
        ),
        (
            "  - x: -0.5\n    steered: true\n",
            "  - x: -0.5\n",
            "axles[1].wheels[0].steer_offset: a steer_offset needs a steered wheel; wheel 'lr' is on an axle that does not steer",
        ),
    ],
)
def test_bad_offsets_one_line_errors(tmp_path, old, new, needle):
    text = OFF4.replace(old, new, 1)
    assert text != OFF4
    with pytest.raises(VehicleError) as exc:
        parse_vehicle(text, "off4.yaml")
    assert needle in str(exc.value), str(exc.value)
    f = tmp_path / "off4.yaml"
    f.write_text(text)
    r = subprocess.run(
        [sys.executable, "-m", "wlgen", "info", str(f)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert needle.split(": ", 1)[1][:40] in r.stderr


def test_single_wheel_offset_refused():
    text = "name: uni\nwheel_diameter: 0.3\naxles:\n  - x: 0.0\n    steered: true\n    wheels: [{y: 0.0, name: a, steer_offset: 0.05}]\n"
    with pytest.raises(
        VehicleError, match=r"axles\[0\].wheels\[0\].steer_offset: a steer_offset needs a vehicle of two wheels"
    ):
        parse_vehicle(text, "uni.yaml")


def test_generated_c_carries_the_offsets_only_when_given(tmp_path, off4):
    """The offsets reach the generated C (the wheel map's roll term, the descriptor's WL_STEER_OFFSETS); a vehicle
    whose offsets are all 0 generates the C of the file without the key."""
    from wlgen.codegen import emit_c

    c = emit_c.generate(off4)["off4.c"]
    assert "wl_roll_drives" in c and "roll_out[0]" in c and "    WL_STEER_OFFSETS,\n" in c
    plain = parse_vehicle(
        OFF4.replace("steer_offset: -0.05", "steer_offset: 0").replace("steer_offset: 0.05", "steer_offset: 0"),
        "off4.yaml",
    )
    bare = parse_vehicle(OFF4.replace(", steer_offset: -0.05", "").replace(", steer_offset: 0.05", ""), "off4.yaml")
    assert emit_c.generate(plain) == emit_c.generate(bare)


def test_odometry_with_a_gyro_and_offsets_ends_at_the_true_pose(off4, precision):
    """The runtime's odometry with a gyro's yaw (vx, vy refitted at the contact points) follows the world's truth."""
    sim = S.Simulator(off4, gyro=True)
    out = S.Output(io.StringIO())
    sim.command("move", {"x": 0.8, "y": -0.4, "heading": -0.9}, out)
    for _ in range(5000):
        sim.step(out, None)
        if S.STATES[sim.state] == "IDLE":
            break
    _, odom, _ = sim.estimates()
    d, h = pose_err(odom, sim.world.pose)
    assert d < 2e-3 and h < 2e-3, (odom, sim.world.pose)


def test_velocity_steering_at_full_speed_never_exceeds_the_wheel_speed(off4, precision):
    """Small turns of the command at the wheel speed limit: the wheels converge onto their angles while driving, the
    steering-axis term is added to speeds already at the limit, and every speed sent stays within wheel_speed."""
    sim = S.Simulator(off4)
    sent = []
    orig = sim.world.drive_at
    sim.world.drive_at = lambda i, vel, acc: (sent.append(vel), orig(i, vel, acc))
    out = S.Output(io.StringIO())
    for v in (0.6, -0.6):  # forwards and backwards: the cap on both sides
        for w in [0.0, 0.04, -0.04, 0.04, 0.0, 1.5, -1.5]:
            sim.command("velocity", {"v": v, "w": w}, out)
            for _ in range(100):
                sim.step(out, None)
    lim = off4.limits.speed_max
    assert sent and max(abs(s) for s in sent) <= lim * (1 + 1e-6), max(abs(s) for s in sent)
    assert max(sent) >= 0.99 * lim and min(sent) <= -0.99 * lim


def test_a_fast_steering_offset_wheel_rolls_within_the_wheel_speed(precision):
    """A steer rate so high that the roll that keeps up with it (|D| steer_rate) is above wheel_speed: the steer
    segments' drives go at wheel_speed at most (the steer then follows the slower roll), the move still ends at its
    goal and the kinematic world's scrub stays at most a tenth of the scrub without the rolls."""
    v = parse_vehicle(
        OFF4.replace("steer_rate: 1.0", "steer_rate: 20.0").replace("name: off4", "name: off4f"), "f.yaml"
    )
    assert D * 0.9 * v.limits.steer_rate > v.limits.speed_max
    sent = []
    sim = S.Simulator(v)
    orig = sim.world.drive_to
    sim.world.drive_to = lambda i, pos, vel, acc: (sent.append(vel), orig(i, pos, vel, acc))
    sim, scrub = run_sim(v, "turn", {"heading": 1.0}, world=sim.world)
    _, bare = run_sim(v, "turn", {"heading": 1.0}, zero_steer_drives=True)
    assert sent and max(abs(x) for x in sent) <= v.limits.speed_max * (1 + 1e-6), max(sent)
    assert scrub <= 0.1 * bare, (scrub, bare)
    d, h = pose_err(sim.world.pose, goal(v, "turn", {"heading": 1.0}))
    assert d < 2e-3 and h < 2e-3


def test_rt_position_bounds_a_steer_segments_drive_by_the_offset(off4, precision):
    """rt_position accepts a steer segment rolling a wheel by at most |D| times the largest steer change (from a
    prev_steer of at most PREV_MAX to an angle inside the limits), and refuses more (a sequence that is not the
    kinematics'), as it refuses any drive in a steer segment without offsets."""
    import ctypes

    from wlgen.abi import PREV_MAX

    reach = abs(D) * (PREV_MAX + max(off4.limits.steer[1], -off4.limits.steer[0]))
    for v, allowed in ((off4, reach), (corner6(0.0), 0.0)):
        sim = S.Simulator(v)
        for extra, ok in ((0.0, True), (1e-3, False)):
            seq = sim.c.raw_sequence("turn", {"heading": 0.5}, None)
            seq.segment[0].drive[0] = allowed + extra
            assert (sim.rt_position(sim.rt, ctypes.byref(seq), sim.clock()) == 0) == ok, (v.name, extra)


def test_cli_and_api_carry_the_offsets_end_to_end(tmp_path):
    """`wlgen exec --backend c` gives the steer segment's rolls (the distance each contact point moves as its wheel
    steers from 0), `wlgen info` and the Python API show the offsets, `wlgen simulate` ends at the goal."""
    import json

    from wlgen import api

    f = tmp_path / "off4.yaml"
    f.write_text(OFF4)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = '{"cmd":"move","x":1,"y":0.5,"heading":0.7}\n'
    r = subprocess.run(
        [sys.executable, "-m", "wlgen", "exec", str(f), "--backend", "c"],
        input=cmd,
        capture_output=True,
        text=True,
        env=env,
    )
    assert r.returncode == 0, r.stderr
    seg = json.loads(r.stdout.splitlines()[0])["segments"][0]
    v = parse_vehicle(OFF4, "off4.yaml")
    for wh, a, d in zip(v.wheels, seg["steer"], seg["drive"]):
        moved = contact(wh, a) - contact(wh, 0.0)  # a chord: the roll is the arc, D a, signed along the heading
        assert abs(abs(d) - abs(float(wh.offset)) * abs(a)) < 3e-5 and np.linalg.norm(moved) <= abs(d) + 1e-9
    r = subprocess.run([sys.executable, "-m", "wlgen", "info", str(f)], capture_output=True, text=True, env=env)
    assert "steer_offset" in r.stdout and "+0.0500 m" in r.stdout and "-0.0500 m" in r.stdout, r.stdout
    assert [w.steer_offset for w in api.load(str(f)).info().wheels] == [0.05, -0.05, 0.05, -0.05]
    r = subprocess.run(
        [sys.executable, "-m", "wlgen", "simulate", str(f)],
        input='{"t":0,' + cmd[1:],
        capture_output=True,
        text=True,
        env=env,
    )
    end = json.loads(r.stdout.splitlines()[-1])
    assert end["state"] == "IDLE" and pose_err(end["pose"], [1.0, 0.5, 0.7])[0] < 2e-3, end
