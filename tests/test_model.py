"""Bad vehicle files: a clear error naming file, line and path; exit 2; nothing written."""

import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from wlgen.frontend.model import FULLY, PARTIALLY, SKID, VehicleError, parse_vehicle

GOOD = """\
name: rover
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [0.3, -0.3]
  - x: -0.5
    wheels: [0.3, -0.3]
"""


def err(text):
    with pytest.raises(VehicleError) as ei:
        parse_vehicle(text, "v.yaml")
    return ei.value


@pytest.mark.parametrize(
    "text, line, path, words",
    [
        ("name: [unclosed", 1, "", "not valid YAML"),
        ("- 1\n- 2\n", 1, "", "expected a mapping"),
        ("", None, "", "empty"),
        (
            GOOD.replace("name: rover", "nom: rover"),
            1,
            "nom",
            "known keys here: name, wheel_diameter, axles, steering, limits, control",
        ),
        (GOOD.replace("name: rover\n", ""), 1, "", "missing required key 'name'"),
        (GOOD.replace("wheel_diameter: 0.2", "wheel_diameter: big"), 2, "wheel_diameter", "expected a number"),
        (GOOD.replace("wheel_diameter: 0.2", "wheel_diameter: .nan"), 2, "wheel_diameter", "finite"),
        (GOOD.replace("wheel_diameter: 0.2", "wheel_diameter: .inf"), 2, "wheel_diameter", "finite"),
        (GOOD.replace("wheel_diameter: 0.2", "wheel_diameter: -0.2"), 2, "wheel_diameter", "> 0"),
        (GOOD.replace("wheel_diameter: 0.2", "wheel_diameter: 0"), 2, "wheel_diameter", "> 0"),
        (GOOD.replace("[0.3, -0.3]\n  - x: -0.5", "[]\n  - x: -0.5"), 6, "axles[0].wheels", "at least one wheel"),
        (GOOD.replace("[0.3, -0.3]\n  - x: -0.5", "[0.3, 0.3]\n  - x: -0.5"), 6, "axles[0].wheels[1]", "same place"),
        (
            GOOD.replace("wheels: [0.3, -0.3]\n", "wheels: [0.3, true]\n", 1),
            6,
            "axles[0].wheels[1]",
            "found the boolean",
        ),
        (GOOD.replace("x: -0.5\n    wheels: [0.3, -0.3]", "x: 0.5\n    wheels: [0.6, -0.6]"), 7, "axles[1]", "same x"),
        (GOOD.replace("name: rover", "name: Rover"), 1, "name", "C identifier"),
        (GOOD.replace("name: rover", 'name: "x; system(1)"'), 1, "name", "C identifier"),
        (GOOD.replace("name: rover", "name: int"), 1, "name", "C identifier"),
        (GOOD.replace("name: rover", "name: 12"), 1, "name", "expected a name"),
        (GOOD + "limits:\n  steer: [0.0, 1.0]\n", 10, "limits.steer[0]", "lo < 0"),
        (GOOD + "limits:\n  steer: [-1.0, -0.1]\n", 10, "limits.steer[1]", "hi > 0"),
        (GOOD + "limits:\n  steer: [-1.0]\n", 10, "limits.steer", "two numbers"),
        (GOOD + "limits:\n  wheel_speed: 0\n", 10, "limits.wheel_speed", "> 0"),
        (GOOD + "limits:\n  wheel_sped: 1\n", 10, "limits.wheel_sped", "known keys here: steer, steer_rate"),
        (GOOD + "control:\n  command_timeout: -1\n", 10, "control.command_timeout", "> 0"),
        (GOOD + "control:\n  steer_threshold: yes\n", 10, "control.steer_threshold", "expected a number"),
        (GOOD.replace("    steered: true", "    steered: 1"), 5, "axles[0].steered", "true or false"),
        (GOOD.replace("axles:\n", "axles: 3\n").split("  - x: 0.5")[0], 3, "axles", "expected a list"),
        (
            GOOD.replace("[0.3, -0.3]\n  - x: -0.5", "[{y: 0.3, nam: a}]\n  - x: -0.5"),
            6,
            "axles[0].wheels[0].nam",
            "known keys here: y, name",
        ),
        (
            GOOD.replace("[0.3, -0.3]\n  - x: -0.5", "[{y: 0.3, name: a}, {y: -0.3, name: a}]\n  - x: -0.5"),
            6,
            "axles[0].wheels[1]",
            "already used",
        ),
        (GOOD.replace("x: -0.5", "x: 1e9"), 7, "axles[1].x", "expected a number of metres in [-1000, 1000], found 1e9"),
        (GOOD.replace("name: rover", "name: rover\nname: again"), 2, "name", "given twice"),
        (GOOD.replace("name: rover", "name: wl_common"), 1, "name", "the prefix of wlgen's own library"),
        (GOOD.replace("name: rover", "name: rover_rt"), 1, "name", "collide"),
        (GOOD.replace("name: rover", "name: rover_two"), 1, "name", "collide"),
        (
            GOOD + "limits:\n  wheel_speed: 1e-50\n",
            10,
            "limits.wheel_speed",
            "expected at least 0.001 m/s, found 1e-50",
        ),
        (
            GOOD + "control:\n  steer_threshold: 1e-30\n",
            10,
            "control.steer_threshold",
            "expected at least 0.0001 rad, found 1e-30",
        ),
    ],
)
def test_bad_files(text, line, path, words):
    e = err(text)
    assert e.file == "v.yaml"
    assert e.line == line, str(e)
    assert e.path == path, str(e)
    assert words in str(e), str(e)
    assert str(e).startswith("v.yaml")


def test_aliases_refused():
    text = "name: &n rover\nwheel_diameter: 0.2\naxles:\n  - {x: 0, wheels: [0.1, -0.1]}\nlimits: *n\n"
    assert "aliases" in str(err(text))
    bomb = "a: &a [1,1,1,1,1,1,1,1,1]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\nc: [*b,*b,*b,*b,*b,*b,*b,*b,*b]\n"
    e = err(bomb)
    assert "aliases" in str(e) and e.line == 1


def test_oversized_and_deep_files():
    big = GOOD + "#" + "x" * 70000 + "\n"
    assert "too large" in str(err(big))
    deep = GOOD + "limits:\n  steer: " + "[" * 40 + "]" * 40 + "\n"
    assert "nesting" in str(err(deep))


def test_not_utf8():
    with pytest.raises(VehicleError, match="UTF-8"):
        parse_vehicle(b"name: \xff\xfe", "v.yaml")


def test_classification():
    assert parse_vehicle(GOOD, "v").kind == PARTIALLY
    assert parse_vehicle(GOOD, "v").x_ref == -0.5
    fully = GOOD.replace("  - x: -0.5\n", "  - x: -0.5\n    steered: true\n")
    assert parse_vehicle(fully, "v").kind == FULLY
    skid = GOOD.replace("    steered: true\n", "")
    assert parse_vehicle(skid, "v").kind == SKID
    two_fixed = GOOD + "  - x: 0.0\n    wheels: [0.3, -0.3]\n"
    v = parse_vehicle(two_fixed, "v")
    assert v.kind == SKID and not v.has_steering
    assert any("different x" in w for w in v.warnings)
    assert v.wheels[0].steerable and not v.wheels[0].steered


def run_cli(*args, stdin=""):
    return subprocess.run(
        [sys.executable, "-m", "wlgen.cli", *args], input=stdin, capture_output=True, text=True, cwd=ROOT
    )


def test_cli_bad_file_exit_2_nothing_written(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(GOOD.replace("x: -0.5", "x: .nan"))
    good = ROOT / "vehicles" / "rocky8.yaml"
    out = tmp_path / "out"
    for args in (["info", str(bad)], ["generate", str(good), str(bad), "-o", str(out)], ["exec", str(bad)]):
        r = run_cli(*args, stdin='{"cmd":"turn","heading":1}\n')
        assert r.returncode == 2, r
        assert "bad.yaml:7: axles[1].x: expected a finite number" in r.stderr
        assert "Traceback" not in r.stderr and r.stdout == ""
    assert not out.exists()
    r = run_cli("info", str(tmp_path / "missing.yaml"))
    assert r.returncode == 2 and "cannot read" in r.stderr and "Traceback" not in r.stderr


def test_cli_info_mentions_classification_and_reason(tmp_path):
    f = tmp_path / "mixed.yaml"
    f.write_text(GOOD + "  - x: 0.0\n    wheels: [0.3, -0.3]\n")
    r = run_cli("info", str(f))
    assert r.returncode == 0
    assert "class: skid steered" in r.stdout and "different x" in r.stdout and "held at 0" in r.stdout
    r = run_cli("info", "vehicles/car4.yaml")
    assert "class: partially steered" in r.stdout
    assert "tightest turning radius: 4.5" in r.stdout
    r = run_cli("info", "vehicles/rocky8.yaml")
    assert "class: fully steered" in r.stdout and "0 m (point turn" in r.stdout


def test_cli_generate_prints_paths(tmp_path):
    r = run_cli("generate", "vehicles/rocky8.yaml", "vehicles/diff2.yaml", "-o", str(tmp_path))
    assert r.returncode == 0, r.stderr
    paths = r.stdout.split()
    assert sorted(paths) == sorted(str(p) for p in tmp_path.rglob("*") if p.is_file())
    assert any(p.endswith("rocky8/rocky8.c") for p in paths) and any(p.endswith("diff2/diff2.h") for p in paths)


def test_odd_vehicles_run_through_both_backends(tmp_path):
    """One wheel, limits wider than pi, limits near 2 pi, fixed axles at different x."""
    odd = {
        "w32": "name: w32\nwheel_diameter: 0.1\naxles:\n  - {x: 0.5, steered: true, wheels: ["
        + ", ".join(str(0.1 * i - 1.6) for i in range(32))
        + "]}\n",
        "one": "name: one\nwheel_diameter: 0.1\naxles:\n  - {x: 0.0, steered: true, wheels: [0.0]}\n",
        "wide": "name: wide\nwheel_diameter: 0.3\naxles:\n  - {x: 0.5, steered: true, wheels: [0.3, -0.3]}\n"
        "  - {x: -0.5, steered: true, wheels: [0.3, -0.3]}\nlimits: {steer: [-3.0, 3.0]}\n",
        "huge": "name: huge\nwheel_diameter: 0.3\naxles:\n  - {x: 0.5, steered: true, wheels: [0.3, -0.3]}\n"
        "  - {x: -0.5, wheels: [0.3, -0.3]}\nlimits: {steer: [-6.2, 6.28]}\n",
        "mixed": GOOD + "  - x: 0.0\n    wheels: [0.31, -0.31]\n",
    }
    cmds = "".join(
        json.dumps(c) + "\n"
        for c in [
            {"cmd": "velocity", "v": 0.3, "w": 0.5},
            {"cmd": "arc", "length": 1, "heading": 1},
            {"cmd": "two_arc", "x": 1, "y": 2, "heading": 0.5},
            {"cmd": "move", "x": 1, "y": -1, "heading": 2},
            {"cmd": "turn", "heading": 3},
            {"cmd": "move", "x": -1, "y": 0.5},
        ]
    )
    for name, text in odd.items():
        f = tmp_path / f"{name}.yaml"
        f.write_text(text)
        outs = []
        for b in ("python", "c"):
            r = run_cli("exec", str(f), "--backend", b, stdin=cmds)
            assert r.returncode == 0 and "Traceback" not in r.stderr, (name, r.stderr)
            outs.append([json.loads(x) for x in r.stdout.splitlines()])
        assert len(outs[0]) == 6
        for a, c in zip(*outs):
            assert a["ok"] == c["ok"] and a.get("error") == c.get("error"), (name, a, c)
            if a["ok"] and "pose" in a:
                assert max(abs(p - q) for p, q in zip(a["pose"], c["pose"])) < 1e-6, (name, a, c)


def test_info_tightest_radius_is_what_the_wheels_can_steer():
    """info's radius (closed-form ICR intervals) checked by the steer choice itself, wheel by wheel."""
    import re

    from conftest import backend
    from wlgen.backends.motion import MotionError, select_steer, speed_scale

    def admissible(b, rho):
        (twist,) = b._ev("arc_twist", rho, 1.0)
        ang, mag = b._ev("wheels", twist)
        try:
            select_steer(ang, mag, speed_scale(twist, b.rmax), [0.0] * b.vehicle.n, b.steered, b.lo, b.hi)
        except MotionError:
            return False
        return True

    for name in ("car4", "asym3", "corner6", "rocky8"):
        out = run_cli("info", f"vehicles/{name}.yaml").stdout
        r = float(re.search(r"tightest turning radius: ([0-9.]+) m", out).group(1))
        b = backend(name, "python")
        if r == 0.0:
            assert admissible(b, 0.0), name
            continue
        assert admissible(b, r + 1e-3) or admissible(b, -r - 1e-3), name
        for rho in np.linspace(-r + 1e-3, r - 1e-3, 201):
            assert not admissible(b, rho), (name, rho)


def test_info_prints_every_value_in_force_with_defaults_marked(tmp_path):
    f = tmp_path / "bare.yaml"
    f.write_text(GOOD)
    out = run_cli("info", str(f)).stdout
    for key, value in (
        ("steer_rate", "1 rad/s (default)"),
        ("wheel_accel", "1 m/s^2 (default)"),
        ("steer_threshold", "0.05 rad (default)"),
        ("command_timeout", "20 s (default)"),
    ):
        assert f"  {key}: {value}" in out, (key, out)
    assert "  wheel_speed: 0.5 m/s (default; velocity commands scaled to it; position drives at it)" in out
    out = run_cli("info", "vehicles/car4.yaml").stdout
    assert (
        "  steer_rate: 0.5 rad/s\n" in out
        and "  wheel_speed: 5 m/s" in out
        and "  steer_threshold: 0.05 rad (default)" in out
    )
    hdr = (ROOT / "generated" / "car4" / "car4.h").read_text()
    assert " *   steer_threshold: 0.05 rad (default)" in hdr and " *   steer_rate: 0.5 rad/s\n" in hdr


def test_velocity_limit_choice(tmp_path):
    v = parse_vehicle((GOOD + "control:\n  velocity_limit: refuse\n").encode(), "x.yaml")
    assert v.control.velocity_limit == "refuse"
    assert parse_vehicle(GOOD.encode(), "x.yaml").control.velocity_limit == "saturate"
    with pytest.raises(VehicleError) as ei:
        parse_vehicle((GOOD + "control:\n  velocity_limit: clamp\n").encode(), "x.yaml")
    msg = str(ei.value)
    assert "control.velocity_limit" in msg and "saturate, refuse" in msg and "x.yaml:" in msg
