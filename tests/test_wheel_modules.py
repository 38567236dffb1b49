"""Wheel modules with every per-wheel key at once: steering-axis offsets, per-wheel steer ranges and per-wheel
diameters on one vehicle (the descriptor's WL_OWN_RANGES_OFFSETS: the offsets and the limits both after the
odometry rows).  Checked as each key alone is checked (tests/test_steer_offset.py, tests/test_wheel_ranges.py):
the contact points' velocities fit the commanded rigid body with zero residual, every steer angle lies in its
wheel's own range, forward kinematics recovers the twist from independently computed wheel motions, and the
C (float and double) agrees with Python."""

from __future__ import annotations

import math

import numpy as np
import pytest

import test_steer_offset as so
from wlgen.abi import LIMIT_EPS
from wlgen.backends.motion import MotionError
from wlgen.frontend.model import parse_vehicle

MIX4 = """name: mix4
wheel_diameter: 0.3
axles:
  - x: 0.5
    steered: true
    wheels: [{y: 0.4, name: lf, steer_offset: 0.05, steer: [-1.0, 2.0]}, {y: -0.4, name: rf, steer_offset: -0.05, diameter: 0.25}]
  - x: -0.5
    steered: true
    wheels: [{y: 0.4, name: lr, steer_offset: 0.04}, {y: -0.4, name: rr, steer_offset: -0.05, steer: [-2.5, 0.8]}]
limits:
  steer: [-3.1, 3.1]
  steer_rate: 1.0
  wheel_speed: 0.5
"""


@pytest.fixture(scope="module")
def mix4():
    return parse_vehicle(MIX4, "mix4.yaml")


@pytest.fixture(scope="module")
def mix4_backends(mix4):
    return so.backends(mix4)


def test_the_descriptor_says_both(mix4):
    from wlgen.codegen.emit_c import generate

    text = next(t for p, t in generate(mix4).items() if p.endswith("mix4.c"))
    assert "WL_OWN_RANGES_OFFSETS" in text
    assert mix4.own_ranges and mix4.own_diameters and mix4.has_offsets


def test_commands_roll_the_contact_points_within_each_wheels_own_range(mix4, mix4_backends):
    rng = np.random.default_rng(5)
    seen = 0
    for kind, b in mix4_backends.items():
        tol = so.TOL[kind]
        for _ in range(60):
            tw = so.random_twist(mix4, rng)
            try:
                r = b.twist(*tw)
            except MotionError:
                continue
            seen += 1
            for wh, a in zip(mix4.wheels, r["steer"]):
                lo, hi = mix4.steer_range(wh)
                assert lo - LIMIT_EPS <= a <= hi + LIMIT_EPS, (kind, wh.name, a, (lo, hi))
            pts = [so.contact(wh, a) for wh, a in zip(mix4.wheels, r["steer"])]
            vels = [s * np.array([math.cos(a), math.sin(a)]) for s, a in zip(r["speed"], r["steer"])]
            got, res = so.rigid_fit(pts, vels)
            assert res <= tol * 10, (kind, tw, res)
            assert np.allclose(got, r["twist"], atol=tol * 10), (kind, tw, got, r["twist"])
    assert seen >= 60


def test_the_backends_agree(mix4, mix4_backends):
    rng = np.random.default_rng(9)
    py = mix4_backends["python"]
    for _ in range(40):
        tw = so.random_twist(mix4, rng)
        try:
            ref = py.twist(*tw)
        except MotionError as e:
            for kind in ("c", "c-double"):
                with pytest.raises(MotionError) as got:
                    mix4_backends[kind].twist(*tw)
                assert got.value.code == e.code
            continue
        for kind in ("c", "c-double"):
            r = mix4_backends[kind].twist(*tw)
            assert np.allclose(r["steer"], ref["steer"], atol=1e-4), (kind, tw)
            assert np.allclose(r["speed"], ref["speed"], atol=1e-4), (kind, tw)


def test_forward_kinematics_at_the_contact_points(mix4, mix4_backends):
    rng = np.random.default_rng(3)
    for kind, b in mix4_backends.items():
        tol = so.TOL[kind]
        for _ in range(30):
            tw = so.random_twist(mix4, rng)
            steer, drive = so.motions(mix4, tw)
            r = b.forward(steer, drive)
            assert np.allclose(r["twist"], tw, atol=tol * 10), (kind, tw, r)


ALL4 = MIX4.replace("name: mix4", "name: all4") + (
    "control:\n  velocity_transition: continuous\nodometry: {wheel_noise: 0.02, steer_noise: 0.01}\n"
)


@pytest.mark.parametrize("double", [False, True])
def test_runtime_layout_with_the_covariance_and_the_continuous_transition(tmp_path, double):
    """A vehicle with every new key: <name>_runtime_t holds the covariance (odo) then the transition's state
    (blend, goal, trial); the ctypes layout simulate allocates against the C compiler's sizeof and offsetof."""
    import ctypes
    import subprocess

    from wlgen import abi
    from wlgen.backends import cbackend
    from wlgen.codegen import emit_c

    v = parse_vehicle(ALL4, "all4.yaml")
    for name, text in emit_c.standalone(v).items():
        (tmp_path / name.split("/")[-1]).write_text(text)
    members = ("odo", "blend", "goal", "trial")
    (tmp_path / "lay.c").write_text(
        '#include <stdio.h>\n#include <stddef.h>\n#include "all4_runtime.h"\nint main(void) { printf("%u'
        + " %u" * len(members)
        + '\\n", (unsigned)sizeof(all4_runtime_t)'
        + "".join(f", (unsigned)offsetof(all4_runtime_t, {m})" for m in members)
        + "); return 0; }\n"
    )
    exe = tmp_path / "lay"
    flags = ["-DWL_DOUBLE"] if double else []
    cc = cbackend.find_compiler()
    subprocess.run([cc, "-std=c99", *flags, f"-I{tmp_path}", str(tmp_path / "lay.c"), "-o", str(exe)], check=True)
    got = [int(x) for x in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()]
    rt = abi.runtime_type(v.n, ctypes.c_double if double else ctypes.c_float, odometry=True, continuous=True)
    assert got == [ctypes.sizeof(rt)] + [getattr(rt, m).offset for m in members]


def test_simulate_drives_a_vehicle_with_every_new_key(tmp_path):
    """simulate (kinematic world) on the vehicle with offsets, own ranges and diameters, the continuous
    transition and the odometry's noise model: joystick commands that change direction, then rest; the odometry
    ends at the true pose (the world rolls the contact points) with a positive, symmetric covariance."""
    import json
    import subprocess
    import sys

    f = tmp_path / "all4.yaml"
    f.write_text(ALL4)
    cmds = [
        {"t": 0, "cmd": "twist", "vx": 0.3, "vy": 0.0, "wz": 0.0},
        {"t": 2, "cmd": "twist", "vx": 0.0, "vy": 0.3, "wz": 0.2},
        {"t": 4, "cmd": "twist", "vx": -0.2, "vy": 0.1, "wz": -0.3},
        {"t": 6, "cmd": "stop"},
        {"t": 8},
    ]
    r = subprocess.run(
        [sys.executable, "-m", "wlgen", "simulate", str(f)],
        input="".join(json.dumps(c) + "\n" for c in cmds),
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    end = json.loads(r.stdout.splitlines()[-1])
    assert end["event"] == "end" and end["state"] == "IDLE"
    assert np.allclose(end["odometry"][:2], end["pose"][:2], atol=0.01), end
    assert abs(end["odometry"][2] - end["pose"][2]) < 0.01, end
    cov = np.array(end["pose_cov"])
    assert np.allclose(cov, cov.T, atol=1e-9) and np.all(np.linalg.eigvalsh(cov) > 0), cov
    assert math.hypot(*end["pose"][:2]) > 0.3  # it drove (0.46 m measured)
