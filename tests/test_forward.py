"""Forward kinematics and odometry (`<name>_wheels_to_twist`, `<name>_odometry_step`, exec's "forward"):
exact rigid-body wheel motions give back their twist with zero residual, a slipping wheel is the one named,
the pose is exp(twist) composed exactly, a gyro's yaw replaces the wheels' and the C agrees with Python."""

import ctypes
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, VEHICLES, backend, vehicle
from wlgen.abi import MotionError
from wlgen.frontend.model import PARTIALLY, SKID
from wlgen.tools.physics import expm_twist, pose_of

KINDS = ["python", "c", "c-double"]
TOL = {"python": 1e-9, "c": 2e-5, "c-double": 1e-9}


def random_twist(v, rng):
    vx, vy, w = rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)
    if v.kind == PARTIALLY:
        vy = -w * v.x_ref  # R does not move sideways
    elif v.kind == SKID:
        vy = 0.0
    return [vx, vy, w]


def wheel_motions(v, tw):
    """Each wheel's steer angle and distance rolled under the twist (independent of wlgen's IK)."""
    steer, drive = [], []
    for wh in v.wheels:
        ux, uy = tw[0] - tw[2] * wh.y, tw[1] + tw[2] * wh.x
        if wh.steered:
            steer.append(math.atan2(uy, ux))
            drive.append(math.hypot(ux, uy))
        else:
            steer.append(0.0)
            drive.append(ux)
    return steer, drive


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", VEHICLES)
def test_exact_motions_give_their_twist_and_zero_residual(name, kind):
    v, b = vehicle(name), backend(name, kind)
    rng = np.random.default_rng(sum(map(ord, name)))
    for _ in range(50):
        tw = random_twist(v, rng)
        steer, drive = wheel_motions(v, tw)
        res = b.forward(steer, drive)
        scale = 1.0 + max(abs(x) for x in tw) * (1 + max(math.hypot(w.x, w.y) for w in v.wheels))
        assert np.allclose(res["twist"], tw, atol=TOL[kind] * scale), (tw, res["twist"])
        assert max(res["residual"]) <= TOL[kind] * scale, res["residual"]
        # exp(twist), composed exactly (the independent matrix exponential)
        want = pose_of(expm_twist(res["twist"]))
        assert np.allclose(res["pose"][:2], want[:2], atol=TOL[kind] * scale)
        assert abs(math.remainder(res["pose"][2] - want[2], 2 * math.pi)) <= TOL[kind] * scale


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", VEHICLES)
def test_a_slipping_wheel_is_named(name, kind):
    v, b = vehicle(name), backend(name, kind)
    equations, unknowns = (v.n, 2) if v.kind == SKID else (2 * v.n, 3)
    if equations <= unknowns:
        pytest.skip(
            f"{name}: {equations} wheel equations for {unknowns} unknowns: any motion fits, no wheel can disagree"
        )
    rng = np.random.default_rng(7 + sum(map(ord, name)))
    for k in range(v.n):
        steer, drive = wheel_motions(v, random_twist(v, rng))
        drive[k] += 0.2  # wheel k spins 20 cm more than the body moved it
        res = b.forward(steer, drive)["residual"]
        assert int(np.argmax(res)) == k and res[k] > 0.05, (k, res)


@pytest.mark.parametrize("kind", KINDS)
def test_bad_wheel_motions_are_refused(kind):
    b = backend("car4", kind)
    for bad in (math.nan, math.inf, 2e6):
        with pytest.raises(MotionError) as ei:
            b.forward([0.0, bad, 0.0, 0.0], [1.0] * 4)
        assert ei.value.code == "invalid_command"


def test_exec_forward_and_prev_steer_through_both_backends():
    lines = [
        json.dumps({"cmd": "forward", "steer": [0.1, 0.1, 0.0, 0.0], "drive": [1.0, 1.0, 1.0, 1.0]}),
        json.dumps({"cmd": "forward", "steer": [0.0] * 3, "drive": [1.0] * 3}),  # wrong length
        json.dumps({"cmd": "forward", "steer": [0.0] * 4, "drive": [1.0, 1.0, 1.0, None]}),
        json.dumps({"cmd": "arc", "length": 2.0, "heading": 0.1, "prev_steer": [0.5, -0.5, 0.0, 0.0]}),
        json.dumps({"cmd": "velocity", "v": -1.0, "w": 0.0, "prev_steer": [0.3, 0.3, 0.0, 0.0]}),
        json.dumps({"cmd": "velocity", "v": 1.0, "w": 0.0, "prev_steer": [math.inf, 0, 0, 0]}).replace(
            "Infinity", "1e999"
        ),
    ]
    out = {}
    for kind in ("python", "c"):
        r = subprocess.run(
            [sys.executable, "-m", "wlgen.cli", "exec", "vehicles/car4.yaml", "--backend", kind],
            input="\n".join(lines) + "\n",
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=300,
        )
        assert r.returncode == 0, r.stderr
        out[kind] = [json.loads(x) for x in r.stdout.splitlines()]
    for a, c in zip(out["python"], out["c"]):
        assert a["ok"] == c["ok"] and a.get("error") == c.get("error"), (a, c)
        if a["ok"] and "twist" in a and "residual" in a:
            assert np.allclose(
                a["twist"] + a["residual"] + a["pose"], c["twist"] + c["residual"] + c["pose"], atol=1e-9
            )
    py = out["python"]
    assert py[0]["ok"] and len(py[0]["residual"]) == 4
    assert [r["ok"] for r in py[1:3]] == [False, False] and py[1]["error"] == "invalid_command"
    # prev_steer: reversing from steer 0.3 keeps the wheels near 0 (the flip is nearer 0.3 than 0 + pi)
    assert py[4]["ok"] and all(abs(s) < 1e-9 for s in py[4]["steer"]) and py[4]["speed"][0] < 0
    assert py[5]["ok"] is False and py[5]["error"] == "invalid_command"


@pytest.mark.parametrize("precision", ["float", "double"])
def test_odometry_step_integrates_exactly_and_takes_a_gyro(precision):
    """<name>_odometry_step through the C: the pose composed with exp(twist); a given yaw replaces w."""
    cb = backend("corner6", "c" if precision == "float" else "c-double")
    v = cb.vehicle
    R = cb.real
    n = v.n
    rng = np.random.default_rng(3)
    pose = np.zeros(3)
    cpose = (R * 3)(0.0, 0.0, 0.0)
    tol = 1e-9 if precision == "double" else 2e-5
    for _ in range(40):
        tw = random_twist(v, rng) * 1
        tw = [x * 0.05 for x in tw]  # one control tick
        steer, drive = wheel_motions(v, tw)
        out = (R * 3)()
        assert cb._odometry_step(cpose, (R * n)(*steer), (R * n)(*drive), None, out, None) == 0
        pose = pose_of(
            np.array(
                [
                    [math.cos(pose[2]), -math.sin(pose[2]), pose[0]],
                    [math.sin(pose[2]), math.cos(pose[2]), pose[1]],
                    [0, 0, 1],
                ]
            )
            @ expm_twist(tw)
        )
    assert np.allclose(list(cpose)[:2], pose[:2], atol=50 * tol) and abs(cpose[2] - pose[2]) < 50 * tol
    # a gyro yaw replaces the wheels' w; vx, vy refitted for it
    steer, drive = wheel_motions(v, [0.1, 0.05, 0.2])
    yaw = R(0.25)
    out = (R * 3)()
    p = (R * 3)(0.0, 0.0, 0.0)
    assert cb._odometry_step(p, (R * n)(*steer), (R * n)(*drive), ctypes.byref(yaw), out, None) == 0
    assert abs(out[2] - 0.25) < tol
    # the least squares for w = 0.25: vx = mean(ux + w y), vy = mean(uy - w x)
    ux = [d * math.cos(s) for s, d in zip(steer, drive)]
    uy = [d * math.sin(s) for s, d in zip(steer, drive)]
    assert abs(out[0] - np.mean([a + 0.25 * w.y for a, w in zip(ux, v.wheels)])) < tol
    assert abs(out[1] - np.mean([a - 0.25 * w.x for a, w in zip(uy, v.wheels)])) < tol
