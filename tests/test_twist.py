# SPDX-License-Identifier: MIT
"""Twist commands (vx, vy at the vehicle file's origin, wz; REP 103): <name>_twist, <name>_rt_twist, exec's
"twist", the Python API's Vehicle.twist. Checked by rigid-body physics: every wheel's set-point is the velocity
of the driven twist at its contact point (the rolling direction for a skid-steered vehicle, whose wheels slip
sideways), the driven twist is the one asked for whenever the vehicle can follow it, and one it cannot follow
is saturated (control.velocity_limit: saturate) to a twist the wheels then drive exactly."""

import json
import math
import random
import subprocess
import sys

import pytest

from conftest import ROOT, VEHICLES, backend, vehicle

BACKENDS = ["python", "c-double", "c-float"]
#: Agreement of a wheel's set-point with the twist's contact-point velocity: m/s per m/s of the twist.
TOL = {"python": 1e-9, "c-double": 1e-9, "c-float": 2e-5}


def run(name, kind, vx, vy, wz, prev=None):
    b = backend(name, "c" if kind == "c-float" else kind)
    return b.twist(vx, vy, wz, prev=prev)


def contact_velocity(w, twist):
    """The velocity of the body point (w.x, w.y) for a twist (vx, vy, wz) at the origin."""
    vx, vy, wz = twist
    return vx - wz * w.y, vy + wz * w.x


def check_rigid(v, res, kind):
    tw = res["twist"]
    scale = max(1.0, math.hypot(tw[0], tw[1]) + abs(tw[2]) * max(math.hypot(w.x, w.y) for w in v.wheels))
    for i, w in enumerate(v.wheels):
        ux, uy = contact_velocity(w, tw)
        s, a = res["speed"][i], res["steer"][i]
        if v.kind == "skid steered" or not v.has_steering:
            assert abs(s - ux) <= TOL[kind] * scale, (v.name, i, s, ux)  # rolling speed; sideways slip
        else:
            assert abs(s * math.cos(a) - ux) <= TOL[kind] * scale, (v.name, i, res, tw)
            assert abs(s * math.sin(a) - uy) <= TOL[kind] * scale, (v.name, i, res, tw)


@pytest.mark.parametrize("kind", BACKENDS)
@pytest.mark.parametrize("name", VEHICLES)
def test_every_wheel_drives_the_twist_at_its_contact_point(name, kind):
    v = vehicle(name)
    rng = random.Random(f"twist-{name}")
    seen_limited = seen_free = 0
    for _ in range(60):
        vx, vy, wz = rng.uniform(-1, 1), rng.uniform(-1, 1) * rng.choice([0, 1]), rng.uniform(-1, 1)
        prev = [rng.uniform(-0.3, 0.3) if w.steered else 0.0 for w in v.wheels]
        try:
            res = run(name, kind, vx, vy, wz, prev)
        except Exception as exc:  # refused (control.velocity_limit: refuse): allowed only then
            assert v.control.velocity_limit == "refuse" and getattr(exc, "code", "") == "steer_limit", exc
            continue
        check_rigid(v, res, kind)
        if res["limited"]:
            seen_limited += 1
        elif res["scale"] == 1.0:
            seen_free += 1
            tol = TOL[kind] * (1 + abs(vx) + abs(vy) + abs(wz))
            assert all(abs(a - b) <= tol for a, b in zip(res["twist"], (vx, vy, wz))), (res["twist"], vx, vy, wz)
    assert seen_free or seen_limited


def admissible_twists(v, rng):
    """Twists the vehicle follows as given, from its geometry: turns about an ICR the steer limits admit
    (on the reference line, beyond the tightest radius; any direction of travel for a fully steered one
    within its steer range), slow enough for the wheel-speed limit."""
    from wlgen.abi import tightest_radius
    from wlgen.codegen.admissible import admissible_set

    r_min = tightest_radius(admissible_set(v))
    out = []
    for _ in range(20):
        vx = rng.uniform(0.05, 0.3) * rng.choice([-1, 1])
        r = (r_min if math.isfinite(r_min) else 1e6) * rng.uniform(1.5, 4.0) + 0.5
        wz = vx / r * rng.choice([-1, 1]) if math.isfinite(r_min) else 0.0
        out.append((vx, -wz * v.x_ref, wz))
    if v.kind == "fully steered":
        lo, hi = v.limits.steer
        for _ in range(10):
            a = rng.uniform(max(lo, -1.4), min(hi, 1.4)) * 0.9
            sp = rng.uniform(0.05, 0.3)
            out.append((sp * math.cos(a), sp * math.sin(a), 0.0))
    # Slow enough that no wheel's contact point exceeds half the wheel-speed limit.
    fast = [max(math.hypot(*contact_velocity(w, tw)) for w in v.wheels) for tw in out]
    return [tuple(x * min(1.0, 0.5 * v.limits.speed_max / f) for x in tw) for tw, f in zip(out, fast)]


@pytest.mark.parametrize("kind", BACKENDS)
@pytest.mark.parametrize("name", VEHICLES)
def test_an_admissible_twist_is_driven_unchanged(name, kind):
    v = vehicle(name)
    rng = random.Random(f"admissible-{name}")
    for tw in admissible_twists(v, rng):
        res = run(name, kind, *tw)
        assert not res["limited"] and res["scale"] == 1.0, (tw, res)
        tol = TOL[kind] * (1 + sum(abs(x) for x in tw))
        assert all(abs(a - b) <= tol for a, b in zip(res["twist"], tw)), (tw, res["twist"])
        check_rigid(v, res, kind)


def test_a_sideways_twist_on_a_vehicle_that_cannot_crab_is_saturated_to_its_forward_part():
    """car4 (front steering, rear axle on the reference line x = 0): vy needs an ICR off the reference line;
    the twist keeps vx and a curvature the limits admit, and drives with no sideways velocity at R."""
    v = vehicle("car4")
    for kind in BACKENDS:
        res = run("car4", kind, 0.3, 0.2, 0.0)
        assert res["limited"], res
        vx, vy, wz = res["twist"]
        assert abs(vx - 0.3) <= 1e-6 and abs(vy + wz * v.x_ref) <= 1e-6, res["twist"]
        check_rigid(v, res, kind)


def test_exec_twist_and_its_errors():
    lines = [
        {"cmd": "twist", "vx": 0.2, "vy": 0.1, "wz": 0.05},
        {"cmd": "twist", "vx": 0.2, "vy": 0.1, "wz": 0.05, "prev_steer": [0.1] * 6},
        {"cmd": "twist", "vx": 0.2, "vy": 0.1},
        {"cmd": "twist", "vx": 0.2, "vy": 0.1, "wz": 0.05, "prev_steer": [0.1]},
        {"cmd": "twist", "v": 0.2, "vy": 0.1, "wz": 0.0},
    ]
    for b in ("python", "c"):
        r = subprocess.run(
            [sys.executable, "-m", "wlgen.cli", "exec", "vehicles/rocky8.yaml", "--backend", b],
            input="".join(json.dumps(x) + "\n" for x in lines) + '{"cmd":"twist","vx":NaN,"vy":0,"wz":0}\n',
            capture_output=True,
            text=True,
            cwd=ROOT,
        )
        out = [json.loads(x) for x in r.stdout.splitlines()]
        assert r.returncode == 0 and len(out) == 6, r.stderr
        assert out[0]["ok"] and set(out[0]) == {"ok", "steer", "speed", "scale", "twist", "limited"}
        assert out[1]["ok"]
        assert [o.get("error") for o in out[2:]] == ["invalid_command"] * 4, out
        assert "missing field(s) wz" in out[2]["message"]
        assert "prev_steer needs 6 entries" in out[3]["message"]


def test_rt_twist_drives_what_the_equivalent_velocity_command_drives():
    """simulate (the C runtime, <name>_rt_twist): rocky8 given the twist of a crab velocity command, and
    car4 the twist of an arc, end where the velocity command ends."""

    def end_pose(name, cmd):
        stream = json.dumps({"t": 0, **cmd}) + "\n" + json.dumps({"t": 2.0, "cmd": "end"}) + "\n"
        r = subprocess.run(
            [sys.executable, "-m", "wlgen.cli", "simulate", f"vehicles/{name}.yaml"],
            input=stream,
            capture_output=True,
            text=True,
            cwd=ROOT,
        )
        assert r.returncode == 0, r.stderr
        last = json.loads(r.stdout.splitlines()[-1])
        assert last["state"] == "VELOCITY_DRIVING", r.stdout
        return last["crude_pose"]

    v, crab, w = 0.3, 0.4, 0.1
    a = end_pose("rocky8", {"cmd": "velocity", "v": v, "w": w, "crab": crab})
    b = end_pose("rocky8", {"cmd": "twist", "vx": v * math.cos(crab), "vy": v * math.sin(crab), "wz": w})
    assert all(abs(x - y) <= 1e-5 for x, y in zip(a, b)), (a, b)
    x_ref = vehicle("car4").x_ref
    a = end_pose("car4", {"cmd": "velocity", "v": 0.3, "w": 0.02})
    b = end_pose("car4", {"cmd": "twist", "vx": 0.3, "vy": -0.02 * x_ref, "wz": 0.02})
    assert all(abs(x - y) <= 1e-5 for x, y in zip(a, b)), (a, b)
