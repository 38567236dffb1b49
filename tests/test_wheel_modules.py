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
