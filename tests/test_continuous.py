"""control.velocity_transition: continuous, through `wlgen simulate` (the compiled runtime against the kinematic
and the physics world): a scripted joystick of 100 direction changes driven continuously slips no more per metre,
rests a tenth as long and reaches each command no later than `stop`; every tick of a transition is the
rigid-body motion of one twist (an independent least-squares fit) within the steer rate and wheel acceleration;
a reversal and an ICR passing a contact point fall back (rest, steer in place, `steer_stop`) and end at the new
command; the file key, its default and its refusal."""

from __future__ import annotations

import io
import json
import math
import random
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from wlgen.backends.motion import PythonBackend
from wlgen.codegen import emit_c
from wlgen.frontend.model import VehicleError, parse_vehicle
from wlgen.tools import simulate

RATE = 100.0
HOLD = {"car4": 4.5, "rocky8": 3.0, "quad4": 3.0}  # s each joystick command is held: longer than `stop` takes
# A vehicle not in the repository: four steered wheels at uneven places, limits of its own.
QUAD4 = """name: quad4
wheel_diameter: 0.25
axles:
  - x: 0.52
    steered: true
    wheels: [{y: 0.31, name: lf}, {y: -0.27, name: rf}]
  - x: -0.38
    steered: true
    wheels: [{y: 0.34, name: lr}, {y: -0.36, name: rr}]
limits:
  steer: [-1.5708, 1.5708]
  steer_rate: 0.8
  wheel_speed: 0.6
  wheel_accel: 0.8
control:
  steer_threshold: 0.04
  command_timeout: 20.0
"""


def text(name: str, transition: str | None = None) -> str:
    t = QUAD4 if name == "quad4" else (ROOT / "vehicles" / f"{name}.yaml").read_text()
    if transition is None:
        return t
    key = f"  velocity_transition: {transition}\n"
    return t.replace("control:\n", "control:\n" + key) if "control:\n" in t else t + "control:\n" + key


def veh(name: str, transition: str | None = None):
    return parse_vehicle(text(name, transition), f"{name}.yaml")


def joystick(name: str, seed: int, n: int = 100) -> list:
    """n + 1 commands (n direction changes), each held HOLD s, then end: random (seeded) forward driving, every
    change turning some wheel's steer set-point by 0.15 rad or more (beyond steer_threshold), no wheel's line of
    travel within 0.37 rad of sideways."""
    rng = random.Random(seed)
    be = PythonBackend(veh(name))
    events, prev, t = [], None, 0.0
    while len(events) < n + 1:
        if name == "car4":
            sp = rng.uniform(0.8, 1.5)
            cmd = {"cmd": "velocity", "v": round(sp, 3), "w": round(sp * rng.uniform(-0.5, 0.5), 3)}
        else:
            cmd = {
                "cmd": "twist",
                "vx": round(rng.uniform(0.1, 0.3), 3),
                "vy": round(rng.uniform(-0.15, 0.15), 3),
                "wz": round(rng.uniform(-0.3, 0.3), 3),
            }
        ik = ik_of(be, cmd, prev)
        if max(abs(a) for a in ik["steer"]) > 1.2:
            continue
        if prev is not None and max(abs(a - b) for a, b in zip(ik["steer"], prev)) < 0.15:
            continue
        prev = ik["steer"]
        events.append({"t": round(t, 3), **cmd})
        t += HOLD[name]
    events.append({"t": round(t, 3), "cmd": "end"})
    return events


def ik_of(be, cmd, prev=None) -> dict:
    if cmd["cmd"] == "velocity":
        return be.velocity(cmd["v"], cmd["w"], cmd.get("crab", 0.0), prev)
    return be.twist(cmd["vx"], cmd["vy"], cmd["wz"], prev)


def run(v, events, tmp_path, tag, world=None) -> tuple:
    trace = tmp_path / f"{tag}.jsonl"
    out = io.StringIO()
    lines = io.StringIO("".join(json.dumps(e) + "\n" for e in events))
    simulate.run(v, lines, out, rate=RATE, trace_path=str(trace), world=world)
    return [json.loads(x) for x in out.getvalue().splitlines()], [json.loads(x) for x in trace.read_text().splitlines()]


def wheel_vectors(steer, speed) -> np.ndarray:
    return np.array([[s * math.cos(a), s * math.sin(a)] for a, s in zip(steer, speed)])


def reach_times(v, events, rows) -> list:
    """Per command, the time (s) until every wheel's simulated velocity (the world's steer angle and wheel speed)
    is within 2 % of the fastest wheel's speed (+2 mm/s) of the command's (the Python backend's velocity IK)."""
    be = PythonBackend(v)
    cmds = [e for e in events if e["cmd"] != "end"]
    out = []
    for e in cmds:
        tgt = wheel_vectors(*(lambda ik: (ik["steer"], ik["speed"]))(ik_of(be, e)))
        tol = 0.02 * float(np.max(np.linalg.norm(tgt, axis=1))) + 2e-3
        i0 = int(round(e["t"] * RATE))
        for r in rows[i0:]:
            if np.max(np.linalg.norm(wheel_vectors(r["steer"], r["wheel_speed"]) - tgt, axis=1)) <= tol:
                out.append(r["t"] - e["t"])
                break
        else:
            out.append(math.inf)
    return out


def summary(v, events, ev, rows) -> dict:
    rest = sum(1 for r in rows if max(abs(s) for s in r["wheel_speed"]) < 1e-3)
    dist = sum(math.hypot(b["pose"][0] - a["pose"][0], b["pose"][1] - a["pose"][1]) for a, b in zip(rows, rows[1:]))
    return {
        "rest": rest,
        "dist": dist,
        "slip_per_m": ev[-1]["slip"] / dist,
        "reach": reach_times(v, events, rows),
        "steer_stops": [e["t"] for e in ev if e["event"] == "steer_stop"],
        "errors": [e for e in ev if e["event"] == "error"],
    }


def fit_residual(v, steer, speed) -> float:
    """The largest deviation (m/s) of a wheel's velocity from the least-squares rigid-body twist of them all."""
    rows, rhs = [], []
    for wh, a, s in zip(v.wheels, steer, speed):
        rows += [[1.0, 0.0, -wh.y], [0.0, 1.0, wh.x]]
        rhs += [s * math.cos(a), s * math.sin(a)]
    A, b = np.array(rows), np.array(rhs)
    tw, *_ = np.linalg.lstsq(A, b, rcond=None)
    r = (A @ tw - b).reshape(-1, 2)
    return float(np.max(np.linalg.norm(r, axis=1)))


def transition_ticks(ev, rows, events, reach) -> list:
    """Index pairs (previous tick, tick) of consecutive VELOCITY_DRIVING ticks, leaving out the start from rest and
    those from a fallback (steer_stop) to the reach of its command (steering in place and the ramp up of stop)."""
    cmds = [e for e in events if e["cmd"] != "end"]
    skip = set(range(int(round((cmds[0]["t"] + reach[0]) * RATE)) + 2))  # the first command: from rest, as stop
    for t in (e["t"] for e in ev if e["event"] == "steer_stop"):
        k = max(i for i, c in enumerate(cmds) if c["t"] <= t + 1e-9)
        end_t = cmds[k]["t"] + (reach[k] if math.isfinite(reach[k]) else HOLD["car4"])
        skip.update(range(int(round(t * RATE)) - 1, int(round(end_t * RATE)) + 2))
    return [
        (i - 1, i)
        for i in range(1, len(rows))
        if rows[i]["state"] == rows[i - 1]["state"] == "VELOCITY_DRIVING" and i not in skip
    ]


def check_ticks(v, pairs, rows, rigid_tol) -> dict:
    lim, dt = v.limits, 1.0 / RATE
    lo, hi = lim.steer
    worst = {"rigid": 0.0, "steer_rate": 0.0, "accel": 0.0}
    for i0, i1 in pairs:
        a, b = rows[i0], rows[i1]
        assert all(math.isfinite(x) for x in b["steer_cmd"] + b["drive_cmd"])
        assert all(lo - 1e-6 <= s <= hi + 1e-6 for s in b["steer_cmd"])
        assert all(abs(d) <= lim.speed_max * (1 + 1e-6) for d in b["drive_cmd"])
        worst["rigid"] = max(worst["rigid"], fit_residual(v, b["steer_cmd"], b["drive_cmd"]))
        worst["steer_rate"] = max(
            worst["steer_rate"], max(abs(x - y) for x, y in zip(b["steer_cmd"], a["steer_cmd"])) / dt
        )
        worst["accel"] = max(worst["accel"], max(abs(x - y) for x, y in zip(b["drive_cmd"], a["drive_cmd"])) / dt)
    assert worst["rigid"] <= rigid_tol, worst
    assert worst["steer_rate"] <= lim.steer_rate * (1 + 1e-5) + 1e-4, worst
    assert worst["accel"] <= lim.wheel_accel * (1 + 1e-5) + 1e-4, worst
    return worst


def bound(v, events, k) -> float:
    """docs/runtime.md's bound on the time to reach command k from command k - 1: 3 ((fastest wheel before +
    fastest wheel after) / wheel_accel + steer span / steer_rate) + 0.2 s."""
    be = PythonBackend(v)
    tops = [max(abs(s) for s in ik_of(be, events[j])["speed"]) for j in (k - 1, k)]
    lo, hi = v.limits.steer
    return 3.0 * (sum(tops) / v.limits.wheel_accel + (hi - lo) / v.limits.steer_rate) + 0.2


def compare(name, world_of, tmp_path, seed=7, n=100) -> None:
    events = joystick(name, seed, n)
    res = {}
    for tr in ("stop", "continuous"):
        v = veh(name, tr)
        ev, rows = run(v, events, tmp_path, tr, world=world_of(v))
        res[tr] = (v, ev, rows, summary(v, events, ev, rows))
    s, c = res["stop"][3], res["continuous"][3]
    v = res["continuous"][0]
    print(
        f"\n{name} ({len(events) - 2} direction changes): slip per metre stop {s['slip_per_m']:.3g}, continuous "
        f"{c['slip_per_m']:.3g}; ticks at rest {s['rest']} / {c['rest']}; metres {s['dist']:.1f} / {c['dist']:.1f}; "
        f"fallbacks {len(c['steer_stops'])}; largest reach time {max(s['reach']):.2f} / {max(c['reach']):.2f} s"
    )
    assert not s["errors"] and not c["errors"]
    assert all(math.isfinite(t) for t in s["reach"] + c["reach"])
    assert c["slip_per_m"] <= s["slip_per_m"]
    assert c["rest"] <= s["rest"] / 10
    # the commands are reached no later than with stop on the whole, and each within 0.3 s of it (a command that
    # fell back, rest and steer in place, plus the braking stop overlaps with its steering; such commands are few)
    cmds = [e for e in events if e["cmd"] != "end"]
    fell = {max(i for i, e in enumerate(cmds) if e["t"] <= t + 1e-9) for t in c["steer_stops"]}
    assert len(fell) <= len(cmds) // 20
    brake = v.limits.speed_max / v.limits.wheel_accel
    late = [(k, round(tc - ts, 3)) for k, (ts, tc) in enumerate(zip(s["reach"], c["reach"])) if tc > ts + 1.5 / RATE]
    print(f"  later than stop: {late}; fell back: {sorted(fell)}")
    # Not every one: where stop only slows (its steer change done before the wheels rest) each wheel steers on
    # its own, which a rigid-body motion cannot match when the wheel that binds changes on the way, on the straight
    # way and on every pair way (docs/runtime.md: which commands stay late, and by how much)
    assert sum(c["reach"]) <= sum(s["reach"])
    assert len(late) <= len(cmds) // 10
    for k, (ts, tc) in enumerate(zip(s["reach"], c["reach"])):
        assert tc <= ts + 0.3 + (brake if k in fell else 0.0), (k, cmds[k], ts, tc)
        if k > 0:
            assert tc <= bound(v, cmds, k), (k, tc)
    ev, rows = res["continuous"][1], res["continuous"][2]
    pairs = transition_ticks(ev, rows, events, c["reach"])
    assert len(pairs) > len(rows) // 2
    w = check_ticks(v, pairs, rows, 1e-4)
    print(f"  {len(pairs)} ticks checked: {w}")


@pytest.mark.parametrize(
    "name, seed", [("car4", 7), ("rocky8", 7), ("quad4", 7), ("car4", 11), ("rocky8", 11), ("quad4", 11)]
)
def test_joystick_kinematic_world(name, seed, tmp_path):
    compare(name, lambda v: None, tmp_path, seed)


@pytest.mark.parametrize("name, seed", [("car4", 7), ("rocky8", 7), ("quad4", 7), ("rocky8", 11)])
def test_joystick_physics_world(name, seed, tmp_path):
    """The same in MuJoCo (`simulate --world mujoco`): the slip indicator and the rest from the contact physics."""
    pytest.importorskip("mujoco")
    from wlgen.tools import world_mujoco

    compare(name, world_mujoco.MujocoWorld, tmp_path, seed)


@pytest.mark.parametrize("name", ["car4", "rocky8"])
def test_every_transition_tick_is_one_twist_in_double(name, tmp_path, monkeypatch):
    """The double build (simulate's runtime built with WL_DOUBLE): the set-points fit one twist within 1e-6 m/s."""
    from wlgen.backends.cbackend import CBackend

    monkeypatch.setattr(simulate, "CBackend", lambda v: CBackend(v, double=True))
    events = joystick(name, 11, 20)
    v = veh(name, "continuous")
    ev, rows = run(v, events, tmp_path, "double")
    assert not [e for e in ev if e["event"] == "error"]
    pairs = transition_ticks(ev, rows, events, reach_times(v, events, rows))
    assert len(pairs) > len(rows) // 2
    w = check_ticks(v, pairs, rows, 1e-6)
    print(f"\n{name} double: {len(pairs)} ticks, {w}")


def test_a_swerve_the_straight_way_is_slow_on_takes_a_pair_way(tmp_path, precision):
    """rocky8 from a right turn about an ICR ahead (0.86, -0.87) to a crab-like right turn (about (-0.89, -1.12)):
    the straight way in twist space swings the wheels through a spin (slower than the fallback); the pair way (two
    wheels steering linearly) goes continuously, no steer_stop, every tick one twist within the rates, and reaches
    the command sooner than stop."""
    a = {"cmd": "twist", "vx": 0.109, "vy": 0.108, "wz": -0.126}
    b = {"cmd": "twist", "vx": 0.129, "vy": -0.115, "wz": -0.115}
    events = [{"t": 0.0, **a}, {"t": 3.0, **b}, {"t": 6.0, "cmd": "end"}]
    reach = {}
    for tr in ("stop", "continuous"):
        v = veh("rocky8", tr)
        ev, rows = run(v, events, tmp_path, tr)
        assert not [e for e in ev if e["event"] in ("error", "steer_stop")], ev
        reach[tr] = reach_times(v, events, rows)
    assert reach["continuous"][1] <= reach["stop"][1] + 1.0 / RATE, reach
    pairs = [(k - 1, k) for k in range(301, int(round((3.0 + reach["continuous"][1]) * RATE)))]
    assert all(rows[k]["state"] == "VELOCITY_DRIVING" for p in pairs for k in p)
    check_ticks(v, pairs, rows, 1e-4)
    print(f"\nreached {reach['continuous'][1]:.2f} s after the command (stop: {reach['stop'][1]:.2f} s)")


def icr_twist(px, py, w) -> dict:
    """The twist (at the origin) of a rotation w about the ICR (px, py)."""
    return {"cmd": "twist", "vx": round(w * py, 6), "vy": round(-w * px, 6), "wz": w}


def crab(deg, speed=0.5) -> dict:
    a = math.radians(deg)
    return {"cmd": "twist", "vx": round(speed * math.cos(a), 6), "vy": round(speed * math.sin(a), 6), "wz": 0.0}


FALLBACKS = {
    # a reversal: forward turning left to backward (car4: through vx = 0, a spin no steer angle of it gives)
    "car4-reversal": ("car4", {"cmd": "velocity", "v": 1.0, "w": 0.2}, {"cmd": "velocity", "v": -1.0, "w": 0.2}),
    "rocky8-reversal": ("rocky8", {"cmd": "velocity", "v": 0.3, "w": 0.5}, {"cmd": "velocity", "v": -0.3, "w": 0.2}),
    # the ICR passing 2 mm beside the left front wheel's contact point (0.45, 0.35): that wheel's line of travel
    # turns by pi at once
    "rocky8-icr": ("rocky8", icr_twist(0.45, 0.85, 0.3), icr_twist(0.452, -0.15, 0.3)),
    # a crab at full speed from 80 to 100 degrees: the way, judged worth it, meets the steer limit (pi/2) on the
    # way, every wheel's line of travel wrapping to -pi/2: the vehicle slows to rest there
    "rocky8-crab-midway": ("rocky8", crab(80.0), crab(100.0)),
}


@pytest.mark.parametrize("case", sorted(FALLBACKS))
def test_reversal_and_icr_crossing_fall_back_and_end_at_the_command(case, tmp_path, precision):
    name, a, b = FALLBACKS[case]
    events = [{"t": 0.0, **a}, {"t": 5.0, **b}, {"t": 14.0, "cmd": "end"}]
    v = veh(name, "continuous")
    ev, rows = run(v, events, tmp_path, case)
    stops = [e["t"] for e in ev if e["event"] == "steer_stop"]
    assert not [e for e in ev if e["event"] == "error"]
    assert len(stops) == 1 and 5.0 <= stops[0] <= 5.0 + bound(v, [a, b], 1), ev
    assert (stops[0] > 5.05) == case.endswith("midway"), stops  # at the command, or where the way fails
    # at rest once, between the event and the steering in place, then at the new command
    i = int(round(stops[0] * RATE))
    assert any(max(abs(s) for s in r["wheel_speed"]) < 1e-3 for r in rows[i:])
    reach = reach_times(v, events, rows)
    assert reach[1] <= bound(v, [a, b], 1), reach
    be = PythonBackend(v)
    tgt = wheel_vectors(*(lambda ik: (ik["steer"], ik["speed"]))(ik_of(be, b)))
    last = rows[-1]
    assert last["state"] == "VELOCITY_DRIVING"
    assert np.max(np.linalg.norm(wheel_vectors(last["steer_cmd"], last["drive_cmd"]) - tgt, axis=1)) < 1e-4
    # braking was the rigid-body motion of one twist with the angles held: no set-point steered while rolling
    pairs = []
    for k in range(i + 1, len(rows)):
        if rows[k]["state"] != "VELOCITY_DRIVING":
            break
        pairs.append((k - 1, k))
    assert len(pairs) > 10
    check_ticks(v, pairs, rows, 1e-4)
    print(f"\n{case}: steer_stop at {stops[0]:.2f} s, the command reached {reach[1]:.2f} s after it")


def test_cli_reports_the_fallback(tmp_path):
    path = tmp_path / "car4.yaml"
    path.write_text(text("car4", "continuous"))
    script = "".join(
        json.dumps(e) + "\n"
        for e in (
            {"t": 0, "cmd": "velocity", "v": 1.0, "w": 0.2},
            {"t": 5, "cmd": "velocity", "v": -1.0, "w": 0.2},
            {"t": 12, "cmd": "end"},
        )
    )
    p = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "simulate", str(path)], input=script, capture_output=True, text=True
    )
    assert p.returncode == 0, p.stderr
    ev = [json.loads(x) for x in p.stdout.splitlines()]
    assert [e["event"] for e in ev].count("steer_stop") == 1
    assert ev[-1]["state"] == "VELOCITY_DRIVING"


def test_file_key_default_and_refusal(tmp_path):
    assert veh("car4").control.velocity_transition == "stop"
    assert veh("car4", "stop").control.velocity_transition == "stop"
    assert veh("rocky8", "continuous").control.velocity_transition == "continuous"
    with pytest.raises(VehicleError) as e:
        veh("rocky8", "smooth")
    msg = str(e.value)
    assert "\n" not in msg and "control.velocity_transition" in msg and "continuous" in msg, msg
    path = tmp_path / "bad.yaml"
    path.write_text(text("car4", "smooth"))
    p = subprocess.run([sys.executable, "-m", "wlgen.cli", "info", str(path)], capture_output=True, text=True)
    assert p.returncode != 0 and len(p.stderr.strip().splitlines()) == 1
    assert "control.velocity_transition" in p.stderr and "Traceback" not in p.stderr


def test_stop_is_todays_c_and_continuous_adds_only_its_own():
    """stop, said or not, generates the C of the file without the key; continuous the same vehicle code and a
    runtime with the transition's members and entry points."""

    def c(v):
        out = emit_c.outputs([v])
        return {k: t for k, t in out.items() if not k.startswith("wl/")}

    def body(t):  # the preamble names the source file's digest
        return "\n".join(line for line in t.splitlines() if "sha256" not in line.lower())

    for name in ("car4", "rocky8"):
        base, said, cont = c(veh(name)), c(veh(name, "stop")), c(veh(name, "continuous"))
        assert {k: body(t) for k, t in base.items()} == {k: body(t) for k, t in said.items()}
        rt_c = next(k for k in cont if k.endswith("_runtime.c"))
        rt_h = next(k for k in cont if k.endswith("_runtime.h"))
        assert "wl_rt_step_blend" in cont[rt_c] and "wl_rt_step_blend" not in base[rt_c]
        assert "wl_rt_blend_t blend;" in cont[rt_h] and "blend" not in base[rt_h]
        assert body(cont[f"{name}/{name}.c"]) == body(base[f"{name}/{name}.c"])


@pytest.fixture(params=["float", "double"])
def precision(request, monkeypatch):
    """simulate's runtime built as the firmware's float, or with WL_DOUBLE (both precisions take each branch)."""
    if request.param == "double":
        from wlgen.backends.cbackend import CBackend

        monkeypatch.setattr(simulate, "CBackend", lambda v: CBackend(v, double=True))
    return request.param


def _sim(name):
    sim = simulate.Simulator(veh(name, "continuous"), rate=RATE)
    return sim, simulate.Output(io.StringIO())


def _steps(sim, out, seconds):
    for _ in range(int(round(seconds * RATE))):
        sim.step(out, None)


def test_stop_and_a_new_command_during_a_transition(precision):
    """A stop during a transition brakes the driven twist with its angles (one twist, its speeds scaled); a command
    during one starts from the driven twist; a time behind does nothing."""
    sim, out = _sim("car4")
    sim.command("velocity", {"v": 1.0, "w": 0.0}, out)
    _steps(sim, out, 4.0)
    sim.command("velocity", {"v": 1.0, "w": 0.3}, out)
    _steps(sim, out, 0.2)
    before = [c[0] for c in sim.commands]
    assert sim.rt_step(sim.rt, sim.clock() - 10_000) == 0  # the time of the last step again: nothing is sent
    assert sim.rt_step(sim.rt, sim.clock() - 50_000) == 0  # 50 ms behind: no time passes, nothing is sent
    assert [c[0] for c in sim.commands] == before
    sim.command("velocity", {"v": 1.2, "w": -0.2}, out)  # the other way, from where the first transition is
    _steps(sim, out, 0.2)
    held = [c[0] for c in sim.commands]
    # steer_rate 0.5 rad/s over the 0.2 s and the step after the time behind (the new reference, as the runtime's
    # clock takes it: that step counts the 60 ms since, at most 50 ms): no jump
    assert all(abs(a - b) <= 0.5 * (0.2 + 0.05) + 1e-6 for a, b in zip(held, before))
    sim.command("stop", {}, out)
    speeds = []
    while sim.state != 0 and sim.now < 20.0:
        sim.step(out, None)
        speeds.append([c[1] for c in sim.commands])
        assert [c[0] for c in sim.commands] == held  # the angles held to rest
    assert sim.state == 0 and sim.nonfinite == 0


def test_a_wheel_that_never_rests_in_the_fallback_ends_in_stopping(precision):
    """The fallback waits for rest no longer than STOPPING would: a wheel whose speed stays up hands over to
    STOPPING (and its time-out latches FAULT)."""
    sim, out = _sim("car4")
    sim.command("velocity", {"v": 1.0, "w": 0.2}, out)
    _steps(sim, out, 4.0)
    sim.command("velocity", {"v": -1.0, "w": 0.2}, out)
    states = set()
    for _ in range(4000):
        sim.wheels[0].vel = 0.4  # the speed reading never drops
        sim.step(out, None)
        states.add(sim.rt_state(sim.rt))
        if sim.rt_state(sim.rt) == 6:
            break
    assert 5 in states and sim.rt_state(sim.rt) == 6 and sim.rt_error(sim.rt) == 8  # STOPPING, FAULT, drive_timeout


def test_null_arguments_are_refused(precision):
    import ctypes

    sim, _ = _sim("rocky8")
    lib = sim.c.lib
    lib.wl_rt_step_blend.restype = ctypes.c_uint
    lib.wl_rt_step_blend.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint32]
    lib.wl_rt_velocity_blend.argtypes = [ctypes.c_void_p] * 2 + [ctypes.c_int, ctypes.c_void_p, ctypes.c_uint32]
    lib.wl_rt_blend_init.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    dummy = ctypes.create_string_buffer(64)  # never read: each call refuses before it looks at the descriptor
    cmd = ctypes.create_string_buffer(4096)
    assert lib.wl_rt_step_blend(None, None, 0) == 0
    assert lib.wl_rt_step_blend(dummy, None, 0) == 0
    assert lib.wl_rt_velocity_blend(None, None, 0, None, 0) == 1  # WL_EINVAL
    assert lib.wl_rt_velocity_blend(dummy, None, 0, cmd, 0) == 1
    assert lib.wl_rt_velocity_blend(dummy, sim.rt, 0, None, 0) == 1
    lib.wl_rt_blend_init(None, None)
    lib.wl_rt_blend_init(dummy, None)
    assert sim.rt_twist(None, 0.1, 0.0, 0.0, 0) == 1
    assert sim.rt_step(None, 0) == 0
    assert sim.rt_init(None, ctypes.byref(sim.hal), 0) == 1


def test_late_steps_move_50_ms_worth_and_the_budget_falls_back_on_the_way(precision):
    """Steps 0.5 s apart (a stalled control loop): each moves the set-points no more than 50 ms of the rates allow,
    and once the transition outlasts its budget it falls back where it is (WL_EV_STEER_STOP on the way)."""
    sim, out = _sim("car4")
    sim.command("velocity", {"v": 1.0, "w": -0.3}, out)
    _steps(sim, out, 4.0)
    sim.command("velocity", {"v": 1.0, "w": 0.3}, out)
    t, evs, prev = sim.clock(), [], [c[0] for c in sim.commands]
    for _ in range(12):
        t += 500_000
        evs.append(sim.rt_step(sim.rt, t))
        now = [c[0] for c in sim.commands]
        assert all(abs(a - b) <= 0.5 * 0.05 + 1e-6 for a, b in zip(now, prev))
        prev = now
    k = next(i for i, e in enumerate(evs) if e & simulate.EV_STEER_STOP)
    assert k >= 2, evs  # not at once: the way itself was fine


@pytest.mark.parametrize("double", [False, True])
def test_runtime_layout_of_a_continuous_vehicle(tmp_path, double):
    """abi.runtime_type(continuous=True), what simulate allocates, has the C struct's size and members' offsets."""
    import ctypes
    import shutil

    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler")
    for name in ("car4", "rocky8"):
        v = veh(name, "continuous")
        for rel, t in emit_c.outputs([v]).items():
            (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
            (tmp_path / rel).write_text(t)
        prog = tmp_path / f"{name}_layout.c"
        prog.write_text(
            f'#include <stddef.h>\n#include <stdio.h>\n#include "{name}_runtime.h"\nint main(void) {{\n'
            f'    printf("%zu %zu %zu %zu\\n", sizeof({name}_runtime_t), offsetof({name}_runtime_t, blend), '
            f"offsetof({name}_runtime_t, goal), offsetof({name}_runtime_t, trial));\n    return 0;\n}}\n"
        )
        exe = tmp_path / f"{name}_layout"
        flags = ["-DWL_DOUBLE"] if double else []
        subprocess.run(
            [cc, "-std=c99", *flags, f"-I{tmp_path / name}", f"-I{tmp_path / 'wl'}", str(prog), "-o", str(exe)],
            check=True,
        )
        got = [int(x) for x in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()]
        from wlgen import abi

        rt = abi.runtime_type(v.n, ctypes.c_double if double else ctypes.c_float, continuous=True)
        assert got == [ctypes.sizeof(rt), rt.blend.offset, rt.goal.offset, rt.trial.offset], (name, got)


def test_small_changes_refusals_and_converging_wheels_take_the_path_of_stop(precision):
    """What continuous leaves to stop: a command within steer_threshold of the measured angles (steer while
    driving), a command while the wheels still converge onto the last one, a refused command (the vehicle stops)."""
    sim, out = _sim("car4")
    sim.command("velocity", {"v": 1.0, "w": 0.3}, out)  # from rest: steer in place, then drive
    from wlgen import abi

    core = abi.runtime_type(sim.v.n, sim.c.real, continuous=True).from_buffer(sim.rt).core
    while sim.state != 4:
        sim.step(out, None)
    assert core.converging == 1
    sim.command("velocity", {"v": 1.0, "w": -0.3}, out)  # the wheels still converging: stop, steer, drive
    assert sim.state == 3  # VELOCITY_STEERING
    while sim.state != 4:
        sim.step(out, None)
    _steps(sim, out, 2.0)
    sim.command("velocity", {"v": 1.0, "w": -0.31}, out)  # within steer_threshold: steer while driving
    sim.step(out, None)
    assert sim.state == 4
    buf = io.StringIO()
    sim.command("velocity", {"v": 1.0, "w": 0.0, "crab": 0.2}, simulate.Output(buf))  # refused: no crab on a car
    assert "unsupported" in buf.getvalue() and sim.state == 5  # STOPPING


def test_a_transition_reaches_its_command(precision):
    """A change of turn while driving (car4) goes the whole way continuously: no fallback, the command's set-points."""
    sim, out = _sim("car4")
    sim.command("velocity", {"v": 1.0, "w": -0.3}, out)
    _steps(sim, out, 4.0)
    buf = io.StringIO()
    sim.command("velocity", {"v": 1.0, "w": 0.3}, simulate.Output(buf))
    _steps(sim, out, 4.0)
    tgt = wheel_vectors(*(lambda ik: (ik["steer"], ik["speed"]))(PythonBackend(sim.v).velocity(1.0, 0.3)))
    got = wheel_vectors([c[0] for c in sim.commands], [c[1] for c in sim.commands])
    assert sim.state == 4 and "steer_stop" not in buf.getvalue()
    assert np.max(np.linalg.norm(got - tgt, axis=1)) < 1e-4


NARROW4 = QUAD4.replace("steer: [-1.5708, 1.5708]", "steer: [-0.45, 0.45]").replace("name: quad4", "name: narrow4")


def test_random_twists_near_narrow_limits_stay_rigid_and_inside(precision, tmp_path):
    """A fully steered vehicle with narrow limits (+-0.45 rad) and random twists whose wheels sit near them: the
    transitions' ways pass close to the limits between the points they are judged on.  Every set-point sent is
    finite and within the limits, every tick of a transition one twist (the rigid-body fit), and the run never
    errors; each command is reached."""
    v = parse_vehicle(NARROW4 + "  velocity_transition: continuous\n", "narrow4.yaml")
    be = PythonBackend(v)
    rng = random.Random(5)
    events, t = [], 0.0
    while len(events) < 40:
        cmd = {"cmd": "twist", "vx": round(rng.uniform(-0.3, 0.3), 3), "vy": round(rng.uniform(-0.12, 0.12), 3)}
        cmd["wz"] = round(rng.uniform(-0.5, 0.5), 3)
        try:
            ik = ik_of(be, cmd)
        except Exception:
            continue
        if ik.get("limited") or max(abs(a) for a in ik["steer"]) < 0.3:
            continue  # want commands the limits admit, with some wheel near them
        events.append({**cmd, "t": round(t, 2)})
        t += 2.5
    events.append({"t": round(t, 2), "cmd": "end"})
    ev, rows = run(v, events, tmp_path, precision)
    assert not [e for e in ev if e["event"] == "error"], ev
    lo, hi = v.limits.steer
    for r in rows:
        assert all(math.isfinite(x) for x in r["steer"] + r["wheel_speed"])
        assert all(lo - 1e-6 <= a <= hi + 1e-6 for a in r["steer"]), r
        assert all(abs(s) <= v.limits.speed_max * (1 + 1e-6) for s in r["wheel_speed"]), r
    assert all(math.isfinite(x) for x in reach_times(v, events, rows))
