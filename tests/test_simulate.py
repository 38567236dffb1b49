"""The C runtime through `wlgen simulate`: position accuracy, watchdog, stop, faults, timing abuse."""

import io
import json
import math
import subprocess
import sys

import pytest

from conftest import ROOT, VEHICLES, backend, vehicle
from wlgen.backends.motion import MotionError
from wlgen.frontend.model import FULLY
from wlgen.tools import simulate
from wlgen.tools.physics import angle_diff

POSITION = [
    {"cmd": "arc", "length": 1.0, "heading": 0.4},
    {"cmd": "arc", "length": -0.8, "heading": 0.0},
    {"cmd": "turn", "heading": 1.2},
    {"cmd": "move", "x": 1.5, "y": -0.6},
    {"cmd": "move", "x": -1.0, "y": 0.3},
    {"cmd": "arc", "length": 6.0, "heading": 0.5},  # radii a car can drive
    {"cmd": "arc", "length": -5.0, "heading": -0.4},
    {"cmd": "move", "x": 6.0, "y": 1.5},
    {"cmd": "two_arc", "x": 1.5, "y": 0.8, "heading": 0.6},
    {"cmd": "two_arc", "x": 0.0, "y": 1.0, "heading": 0.0},  # parallel parking
    {"cmd": "move", "x": 6.0, "y": -2.0, "heading": -0.4},
]
POSITION_FULLY = [{"cmd": "crab", "x": 0.5, "y": 0.7}, {"cmd": "move", "x": 1.0, "y": 1.0, "heading": 0.5}]


def sim(name, events, rate=100.0, trace=None):
    out = io.StringIO()
    lines = io.StringIO("".join(json.dumps(e) + "\n" for e in events))
    simulate.run(vehicle(name), lines, out, rate=rate, trace_path=trace)
    return [json.loads(x) for x in out.getvalue().splitlines()]


def feasible(name, cmd):
    try:
        args = {k: v for k, v in cmd.items() if k != "cmd"}
        from wlgen.frontend import commands

        return commands.run(backend(name, "python"), cmd["cmd"], args)
    except MotionError:
        return None


def close(a, b, pos=0.01, ang=0.01):
    return math.hypot(a[0] - b[0], a[1] - b[1]) <= pos and angle_diff(a[2], b[2]) <= ang


@pytest.mark.parametrize("name", VEHICLES)
def test_position_commands_reach_the_pose(name):
    v = vehicle(name)
    cmds = POSITION + (POSITION_FULLY if v.kind == FULLY else [])
    ran = 0
    for cmd in cmds:
        want = feasible(name, cmd)
        if want is None:
            continue
        ev = sim(name, [{"t": 0.0, **cmd}])
        end = ev[-1]
        assert end["event"] == "end" and end["state"] == "IDLE", ev
        assert any(e["event"] == "done" for e in ev), ev
        assert close(end["pose"], want["pose"]), (cmd, end, want["pose"])
        assert close(end["crude_pose"], end["pose"]), (cmd, end)
        assert close(end["odometry"], end["pose"]), (cmd, end)
        assert not any(e.get("error") == "nonfinite_command" for e in ev)
        states = [e["state"] for e in ev if e["event"] == "state"]
        if v.has_steering:
            assert "POSITION_STEERING" in states
        assert "POSITION_DRIVING" in states
        ran += 1
    assert ran >= 3


@pytest.mark.parametrize("name", ["diff2", "rocky8"])
def test_watchdog(name):
    v = vehicle(name)
    T = v.control.command_timeout
    dt = 0.01
    ev = sim(name, [{"t": 0.0, "cmd": "velocity", "v": 0.05, "w": 0.0}])
    to = [e for e in ev if e["event"] == "timeout"]
    assert len(to) == 1 and T - 1e-9 <= to[0]["t"] <= T + dt + 1e-9, ev
    # Refreshed every second (well within the timeout): keeps moving; then stops one timeout after the last.
    period = min(1.0, T / 2)
    n = 5
    events = [{"t": k * period, "cmd": "velocity", "v": 0.05, "w": 0.0} for k in range(n)]
    ev = sim(name, events)
    to = [e for e in ev if e["event"] == "timeout"]
    last = (n - 1) * period
    assert len(to) == 1 and last + T - 1e-9 <= to[0]["t"] <= last + T + dt + 1e-9, ev
    assert ev[-1]["state"] == "IDLE"


@pytest.mark.parametrize("name", ["rocky8", "car4", "skid6"])
def test_stop_in_every_state_and_replacement(name):
    # Stop while steering, while driving, while idle, while stopping.
    for t_stop in (0.05, 2.0, 60.0):
        ev = sim(
            name,
            [
                {"t": 0.0, "cmd": "move", "x": 1.0, "y": 0.3},
                {"t": t_stop, "cmd": "stop"},
                {"t": t_stop + 0.01, "cmd": "stop"},
            ],
        )
        assert ev[-1]["state"] == "IDLE" and not any(e.get("error") == "nonfinite_command" for e in ev)
        assert close(ev[-1]["crude_pose"], ev[-1]["pose"], 0.02, 0.02), ev[-1]
    # A new move while moving replaces the old one.
    ev = sim(
        name,
        [
            {"t": 0.0, "cmd": "arc", "length": 3.0, "heading": 0.0},
            {"t": 1.5, "cmd": "arc", "length": 2.0, "heading": 0.3},
        ],
    )
    assert ev[-1]["state"] == "IDLE" and sum(1 for e in ev if e["event"] == "done") == 1
    assert abs(ev[-1]["pose"][2] - 0.3) < 0.01 and close(ev[-1]["crude_pose"], ev[-1]["pose"]), ev[-1]
    # A new velocity command while steering replaces the steer target at once.
    ev = sim(
        name,
        [
            {"t": 0.0, "cmd": "velocity", "v": 0.5, "w": 0.05},
            {"t": 0.05, "cmd": "velocity", "v": 0.5, "w": -0.05},
            {"t": 3.0, "cmd": "stop"},
        ],
    )
    assert ev[-1]["state"] == "IDLE"
    assert ev[-1]["pose"][2] < 0.0  # the second command's turn, not the first's


@pytest.mark.parametrize("name", ["rocky8", "corner6", "diff2"])
def test_faults_latch_in_every_state(name):
    for t_fault in (0.0, 0.05, 2.0):
        ev = sim(
            name,
            [
                {"t": 0.0, "cmd": "move", "x": 1.0, "y": 0.2},
                {"t": t_fault, "cmd": "fault", "wheel": 1},
                {"t": t_fault + 1.0, "cmd": "turn", "heading": 1.0},
                {"t": t_fault + 2.0, "cmd": "end"},
            ],
        )
        assert ev[-1]["state"] == "FAULT", ev
        assert {"t": round(t_fault + 1.0, 6), "event": "error", "error": "fault"} in ev
    # while stopping, and while steering for a velocity command
    ev = sim(
        name,
        [
            {"t": 0.0, "cmd": "arc", "length": 2.0, "heading": 0.0},
            {"t": 3.0, "cmd": "stop"},
            {"t": 3.02, "cmd": "fault", "wheel": 0},
            {"t": 6.0, "cmd": "end"},
        ],
    )
    states = [e["state"] for e in ev if e["event"] == "state"]
    assert states[-2:] == ["STOPPING", "FAULT"] and ev[-1]["state"] == "FAULT", ev
    if vehicle(name).has_steering:
        ev = sim(
            name,
            [
                {"t": 0.0, "cmd": "velocity", "v": 0.05, "w": 0.05, "crab": 0.0}
                if vehicle(name).kind == "fully steered"
                else {"t": 0.0, "cmd": "velocity", "v": 0.05, "w": 0.02},
                {"t": 0.02, "cmd": "fault", "wheel": 0},
                {"t": 1.0, "cmd": "end"},
            ],
        )
        states = [e["state"] for e in ev if e["event"] == "state"]
        assert states == ["VELOCITY_STEERING", "FAULT"], ev
    ev = sim(
        name,
        [
            {"t": 0.0, "cmd": "velocity", "v": 0.05, "w": 0.0},
            {"t": 0.5, "cmd": "fault", "wheel": 0},
            {"t": 1.0, "cmd": "clear_fault"},
            {"t": 1.5, "cmd": "turn", "heading": 0.3},
        ],
    )
    states = [e["state"] for e in ev if e["event"] == "state"]
    assert "FAULT" in states and ev[-1]["state"] == "IDLE" and any(e["event"] == "done" for e in ev), ev


def test_steer_motor_that_never_arrives_fails_the_move():
    s = simulate.Simulator(vehicle("rocky8"))
    s.wheels[2].steer_rate = 0.0  # jammed
    out = io.StringIO()
    o = simulate.Output(out)
    s.command("crab", {"x": 0.5, "y": 0.5}, o)
    while s.now < 30.0 and s.state != 0:
        s.step(o, None)
    ev = [json.loads(x) for x in out.getvalue().splitlines()]
    assert {"event": "error", "error": "steer_timeout"}.items() <= next(e for e in ev if e["event"] == "error").items()
    assert s.state == 0 and all(w.vel == 0.0 for w in s.wheels) and s.nonfinite == 0


def test_late_and_backwards_steps():
    s = simulate.Simulator(vehicle("car4"))
    out = simulate.Output(io.StringIO())
    s.command("velocity", {"v": 0.5, "w": 0.0}, out)
    # the runtime's clock is microseconds (wl_time_t), wrapping
    s.rt_step(s.rt, 5_000_000)
    s.rt_step(s.rt, 1_000_000)  # backwards: no time passes
    s.rt_step(s.rt, 5_000_000 + 2**31)  # 2^31 us ahead is as good as behind: no time passes (it is the new reference)
    assert s.rt_state(s.rt) in (3, 4)
    s.rt_step(s.rt, (5_000_000 + 2**31 + 2_000_000_000) % 2**32)  # very late (2000 s on): the watchdog fires at once
    assert s.rt_state(s.rt) == 5 and s.nonfinite == 0


def test_cli_simulate_and_trace(tmp_path):
    trace = tmp_path / "t.jsonl"
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "simulate", "vehicles/car4.yaml", "--rate", "50", "--trace", str(trace)],
        input='{"t":0,"cmd":"move","x":3,"y":1}\n{"t":0.5,"cmd":"bogus"}\n',
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr
    ev = [json.loads(x) for x in r.stdout.splitlines()]
    assert ev[-1]["event"] == "end" and ev[-1]["state"] == "IDLE"
    assert any(e["event"] == "error" and e["error"] == "invalid_command" for e in ev)
    rows = [json.loads(x) for x in trace.read_text().splitlines()]
    assert len(rows) > 10 and {"t", "state", "steer_cmd", "drive_cmd", "pose"} <= set(rows[0])
    assert abs(rows[1]["t"] - rows[0]["t"] - 0.02) < 1e-9


def test_hostile_event_streams():
    # An out-of-order stop still stops; other out-of-order events are refused; deep nesting and
    # duplicate keys are refused; absurd times are refused.
    ev = sim("rocky8", [{"t": 1.0, "cmd": "arc", "length": 3.0, "heading": 0.0}, {"t": 0.5, "cmd": "stop"}])
    assert not any(e["event"] == "done" for e in ev) and ev[-1]["state"] == "IDLE" and ev[-1]["pose"][0] < 0.5
    out = io.StringIO()
    lines = io.StringIO(
        "[" * 100000
        + "]" * 100000
        + "\n"
        + '{"t":0,"cmd":"turn","heading":1,"heading":2}\n'
        + '{"t":1e12,"cmd":"end"}\n'
        + '{"t":0.5,"cmd":"turn","heading":0.5}\n'
    )
    simulate.run(vehicle("rocky8"), lines, out)
    ev = [json.loads(x) for x in out.getvalue().splitlines()]
    assert [e["error"] for e in ev if e["event"] == "error"] == ["invalid_command"] * 3
    assert ev[-1]["event"] == "end" and ev[-1]["state"] == "IDLE" and abs(ev[-1]["pose"][2] - 0.5) < 0.01
    assert set(ev[-1]) == {"t", "event", "state", "pose", "crude_pose", "odometry", "slip", "pose_cov"}


@pytest.mark.parametrize("name", ["car4", "corner6"])
def test_clock_wrap_and_long_uptime_give_the_same_run(name):
    """The runtime's microsecond clock started just before it wraps, and after 30 days of uptime: the same
    events at the same times and the same poses as a run started at 0 (float rounding of geometry only)."""
    events = [
        {"t": 0.0, "cmd": "move", "x": 2.0, "y": 0.5},
        {"t": 40.0, "cmd": "velocity", "v": 0.2, "w": 0.02},
        {"t": 41.0, "cmd": "velocity", "v": 0.2, "w": 0.02},
        {"t": 70.0, "cmd": "end"},
    ]

    def run(start):
        out = io.StringIO()
        simulate.run(vehicle(name), io.StringIO("".join(json.dumps(e) + "\n" for e in events)), out, clock_start=start)
        return [json.loads(x) for x in out.getvalue().splitlines()]

    base = run(0.0)
    for start in (4294.9, 30 * 86400.0):  # the wrap at 2^32 us = 4294.967296 s falls inside the move
        other = run(start)
        assert [(e["t"], e["event"], e.get("state")) for e in other] == [
            (e["t"], e["event"], e.get("state")) for e in base
        ]
        for key in ("pose", "crude_pose", "odometry"):
            assert other[-1][key] == pytest.approx(base[-1][key], abs=1e-6), (start, key)
        assert any(e["event"] == "timeout" for e in base)  # the watchdog fired 20 s after the last command


def _trace_run(name, events, tmp_path):
    trace = tmp_path / f"{name}.jsonl"
    ev = sim(name, events, trace=str(trace))
    return ev, [json.loads(x) for x in trace.read_text().splitlines()]


@pytest.mark.parametrize("name", ["car4", "corner6", "rocky8", "skid6"])
def test_velocity_ramps_and_stops_keep_the_wheels_a_rigid_body_motion(name, tmp_path):
    """Coordinated ramps: through a start, a change of command with the same ICR and a stop, every tick's
    wheel speeds (what the motors do, following their set-points) fit one rigid-body motion."""
    from wlgen.tools.physics import fit_twist

    v = vehicle(name)
    w = 0.0 if name == "car4" else 0.05
    events = [
        {"t": 0.0, "cmd": "velocity", "v": 0.2, "w": w},
        {"t": 2.0, "cmd": "velocity", "v": 0.4, "w": 2 * w},
        {"t": 3.0, "cmd": "stop"},
        {"t": 4.5, "cmd": "end"},
    ]
    ev, rows = _trace_run(name, events, tmp_path)
    assert not [e for e in ev if e["event"] == "error"], ev
    worst, ticks = 0.0, 0
    for row in rows:
        # ticks where the wheels still steer onto their angles are not a fixed-ICR ramp (the speeds are then
        # scaled by the cosine of each wheel's steer error)
        settled = all(abs(a - b) < 1e-6 for a, b in zip(row["steer"], row["steer_cmd"]))
        if row["state"] in ("VELOCITY_DRIVING", "STOPPING") and settled and row["t"] >= 1.0:  # past the first steer
            _, rms = fit_twist(v, row["steer"], row["wheel_speed"])
            worst = max(worst, rms)
            ticks += 1
    print(f"\n{name}: {ticks} ticks of ramps and stop, largest rigid-body residual of the wheel speeds {worst:.3g} m/s")
    assert ticks > 100 and worst < 1e-6


@pytest.mark.parametrize("name", ["car4", "corner6", "rocky8"])
def test_velocity_slip_no_larger_than_a_position_move(name):
    """The slip indicator after a short velocity drive is no larger than after a position move of that length."""
    vel = sim(
        name, [{"t": 0.0, "cmd": "velocity", "v": 0.2, "w": 0.0}, {"t": 0.5, "cmd": "stop"}, {"t": 3.0, "cmd": "end"}]
    )[-1]
    moved = vel["pose"][0]
    assert moved > 0.05
    pos = sim(name, [{"t": 0.0, "cmd": "arc", "length": moved, "heading": 0.0}, {"t": 10.0, "cmd": "end"}])[-1]
    print(
        f"\n{name}: slip after {moved:.3f} m of velocity driving {vel['slip']:.3g}, of a position move {pos['slip']:.3g}"
    )
    assert vel["slip"] <= 1.5 * pos["slip"] + 1e-8


def test_zero_move_reports_done():
    ev = sim("rocky8", [{"t": 0.0, "cmd": "turn", "heading": 0.0}])
    assert [e["event"] for e in ev] == ["done", "end"] and ev[-1]["state"] == "IDLE", ev


def test_one_future_timestamp_does_not_disable_the_watchdog():
    """rt_velocity stamped 1000 s in the future, then sane steps: the watchdog still fires after its time-out."""
    s = simulate.Simulator(vehicle("car4"))
    out = simulate.Output(io.StringIO())
    assert s.rt_velocity(s.rt, 0.5, 0.0, 0.0, 1_000_000_000) == 0  # 1000 s ahead of the clock
    fired = None
    for k in range(1, 3000):
        ev = s.rt_step(s.rt, k * 10_000)  # 100 Hz from 0
        if ev & simulate.EV_TIMEOUT:
            fired = k * 0.01
            break
    timeout = vehicle("car4").control.command_timeout
    assert fired is not None and abs(fired - timeout) <= 0.02, fired
    del out


def test_a_wheel_that_never_rests_ends_stopping_in_fault():
    """STOPPING has a time-out: a wheel whose speed reading stays up latches FAULT with drive_timeout."""
    s = simulate.Simulator(vehicle("car4"))
    out = simulate.Output(io.StringIO())
    s.command("velocity", {"v": 0.5, "w": 0.0}, out)
    for _ in range(200):
        s.step(out, None)
    s.command("stop", {}, out)
    stuck = s.wheels[0]
    for _ in range(3000):
        stuck.vel = 0.4  # the speed reading never drops (a runaway motor or a broken encoder)
        s.step(out, None)
        if s.rt_state(s.rt) == 6:
            break
    assert s.rt_state(s.rt) == 6 and simulate.STATES[6] == "FAULT"
    assert s.rt_error(s.rt) == 8  # WL_EDRIVE_TIMEOUT


def test_a_run_is_bounded_in_ticks_with_a_clear_message(monkeypatch, capsys):
    """Events far in the future at a high rate are refused up front (nothing simulated); a run that reaches the
    bound mid-way stops there, says so and still reports its end."""
    monkeypatch.setattr(simulate, "MAX_TICKS", 5000)
    out = io.StringIO()
    rc = simulate.run(vehicle("rocky8"), io.StringIO('{"t": 60, "cmd": "end"}\n'), out, rate=100.0)
    err = capsys.readouterr().err
    assert rc == 2 and out.getvalue() == ""
    assert err == (
        "wlgen: error: the events reach t=60 s, 6000 ticks at 100 Hz: at most 5000 ticks a run "
        "(lower --rate or split the run)\n"
    )
    out = io.StringIO()
    rc = simulate.run(
        vehicle("rocky8"), io.StringIO('{"t": 0, "cmd": "arc", "length": 100.0, "heading": 0.0}\n'), out, rate=100.0
    )
    assert rc == 2 and capsys.readouterr().err == "wlgen: error: stopped after 5000 ticks, the bound a run may take\n"
    end = json.loads(out.getvalue().splitlines()[-1])
    assert end["event"] == "end" and abs(end["t"] - 50.0) < 0.02


@pytest.mark.parametrize("name", ["rocky8", "skid6"])
def test_gyro_in_the_kinematic_world_changes_nothing(name):
    """rt_gyro fed the kinematic world's true heading: the wheels agree with it, so the odometry is the one without
    the gyro (rounding level), the heading the true one, and the slip indicator grows by at most the encoders'
    quantisation per step (the fitted yaw no longer absorbs it)."""
    ev = [{"t": 0.0, "cmd": "arc", "length": 1.0, "heading": 0.5}]
    runs = []
    for gyro in (False, True):
        out = io.StringIO()
        simulate.run(vehicle(name), io.StringIO(json.dumps(ev[0]) + "\n"), out, gyro=gyro)
        runs.append(json.loads(out.getvalue().splitlines()[-1]))
    plain, gyro = runs
    assert close(gyro["odometry"], plain["odometry"], 1e-4, 1e-4) and close(gyro["odometry"], gyro["pose"], 1e-3, 1e-4)
    assert abs(gyro["slip"] - plain["slip"]) <= gyro["t"] * 100 * simulate.DRIVE_QUANT, (plain, gyro)
