"""bench/footprint.py (issue 23 points 3 and 5) on a 6-wheel vehicle that is not in the repository, on the
Cortex-M4F: the linked images of every configuration link no forbidden libm function (sinf, cosf, ..., fmodf,
__ieee754_*, sqrtf), the velocity and runtime-velocity images stay within their budgets (4 and 8 KiB above the
empty image; strict expected failures, with the figure measured, for a budget not met yet), the command prints
its table, and the Cortex-M0 instruction counts (QEMU microbit) are measured."""

import subprocess
import sys

import pytest

from conftest import ROOT, need, need_target

sys.path.insert(0, str(ROOT / "bench"))
import footprint  # noqa: E402

ROVER = """\
name: fprover
wheel_diameter: 0.22
axles:
  - x: 0.55
    steered: true
    wheels: [{y: 0.41}, {y: -0.39}]
  - x: 0.0
    steered: false
    wheels: [{y: 0.44}, {y: -0.44}]
  - x: -0.52
    steered: true
    wheels: [{y: 0.4}, {y: -0.4}]
limits:
  steer: [-1.3, 1.25]
  steer_rate: 0.9
  wheel_speed: 0.7
  wheel_accel: 1.2
"""


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    t = need_target("cortex-m4f")
    tmp = tmp_path_factory.mktemp("fp")
    (tmp / "fprover.yaml").write_text(ROVER)
    vehicles = footprint.generate([tmp / "fprover.yaml"], tmp / "generated", second=False)
    macros = ("-DWL_NO_OWN_RANGES", "-DWL_NO_STEER_OFFSETS")  # it has neither per-wheel ranges nor offsets
    assert vehicles == [("fprover", None, 6, macros)]
    return {
        r.config: r for r in footprint.measure_vehicle(tmp / "generated", "fprover", None, 6, t, tmp / "fp", macros)
    }


def test_every_configuration_is_measured(rows):
    assert list(rows) == list(footprint.CONFIGS)
    s = {k: rows[k].bytes for k in footprint.CONFIGS}
    assert 0 < s["ik_fk"] <= s["velocity"] <= s["position"] <= s["everything"], s  # each configuration adds
    assert 0 < s["rt_velocity"] <= s["position"], s
    for r in rows.values():  # what wlgen links: the image less the firmware's own calls
        assert 0 < r.wlgen < r.bytes and r.wlgen == r.bytes - r.parts["firmware"], r
    for r in rows.values():
        assert r.parts["wl library"] > 0 and r.parts["vehicle"] > 0, r


def test_no_forbidden_libm_symbol(rows):
    """Issue 23 point 1 on linked images: no sinf, cosf, tanf, atan2f, atanf, asinf, acosf, fmodf, expf, logf,
    powf, hypotf, __ieee754_* and (an FPU with vsqrt) no sqrtf, in any configuration."""
    bad = {k: r.bad for k, r in rows.items() if r.bad}
    assert not bad, bad


def _budget(rows, key):
    r = rows[key]
    assert r.wlgen <= r.budget, f"{r.title}: {r.wlgen} bytes of wlgen in the image > {r.budget}"


# Measured at the commit that added this test, before the configuration macros (WL_NO_POSITION) land.
@pytest.mark.xfail(
    strict=True,
    reason="velocity: about 6.0 KiB above the empty image on the steered 6-wheelers > 4 KiB (docs/footprint.md)",
)
def test_velocity_budget(rows):
    _budget(rows, "ik_fk")


@pytest.mark.xfail(
    strict=True,
    reason="runtime, velocity: about 9.4 KiB above the empty image with WL_NO_POSITION > 8 KiB (docs/footprint.md)",
)
def test_runtime_velocity_budget(rows):
    _budget(rows, "rt_velocity")


def test_forbidden_is_not_vacuous():
    m4 = footprint.toolchains.TARGETS["cortex-m4f"]
    m0 = footprint.toolchains.TARGETS["cortex-m0plus"]
    assert footprint.forbidden("sinf", m4) and footprint.forbidden("__ieee754_rem_pio2f", m0)
    assert footprint.forbidden("sqrtf", m4) and not footprint.forbidden("sqrtf", m0)
    assert not footprint.forbidden("memset", m4)


def test_command_prints_the_table(tmp_path):
    need_target("cortex-m4f")
    (tmp_path / "fprover.yaml").write_text(ROVER)
    r = subprocess.run(
        [
            sys.executable,
            str(ROOT / "bench" / "footprint.py"),
            str(tmp_path / "fprover.yaml"),
            "--target",
            "cortex-m4f",
            "--quick",
            "--no-speed",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "### Cortex-M4F" in r.stdout and "| velocity IK + forward kinematics | fprover | 6 |" in r.stdout, r.stdout
    assert "| Cortex-M4F |" in r.stdout, r.stdout  # the budgets table


def test_m0_instruction_counts(tmp_path):
    missing = footprint.m0_missing()
    need(", ".join(missing) or None, "Cortex-M0+ toolchain and QEMU")
    (tmp_path / "fprover.yaml").write_text(ROVER)
    footprint.generate([tmp_path / "fprover.yaml"], tmp_path / "generated", second=False)
    res = footprint.speed_vehicle(tmp_path / "fprover.yaml", tmp_path / "generated", "fprover", tmp_path, True)
    assert 55 < res["per_tick"] < 70, res["per_tick"]  # 16 MHz SysTick: 62.5 instructions a tick
    assert all(1000 < x < 200000 for x in res["vel"].values()), res["vel"]
    assert res["arc_solved"] > 0 and max(res["arc"]) >= min(res["arc"]) > 1000, res["arc"]
    assert 1000 < res["rt"] < 200000, res["rt"]
    split = res["split"]["fprover_velocity"]
    assert split["#calls"] > 0 and split["soft-float"] > 0 and split["libm"] == 0, split
    text = footprint.speed_report([res], True)
    assert "| fprover | fprover_two_arc |" in text, text
