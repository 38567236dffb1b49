"""`wlgen verify`: passes on the example vehicles and on every vehicle the file format accepts (the smallest to
the largest), fails with the file named on a stale folder, fails with the command named when the C is wrong (a
constant altered by 1e-5 relative, a wheel moved by 1e-5 of the vehicle), at its tolerance and not 100 times
above it, and writes JUnit and JSON reports that CI systems read."""

import dataclasses
import json
import math
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import ROOT, VEHICLE_FILES
from wlgen import abi
from wlgen.codegen import emit_c
from wlgen.frontend import spec
from wlgen.frontend.model import VehicleError, load_vehicle, parse_vehicle
from wlgen.tools import verify as V


def verify(*args, cwd=ROOT, timeout=900):
    return subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "verify", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
    )


def test_every_example_vehicle_passes(tmp_path):
    junit = tmp_path / "verify.xml"
    r = verify(*[f"vehicles/{p.name}" for p in VEHICLE_FILES], "--generated", "generated", "--junit", junit)
    print("\n" + r.stdout)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
    assert r.stdout.rstrip().splitlines()[-1].startswith("all checks passed")
    # JUnit: valid XML, one test case per check per vehicle, every check present
    root = ET.parse(junit).getroot()
    suites = root.findall("testsuite")
    assert {s.get("name") for s in suites} == {p.stem for p in VEHICLE_FILES}
    for s in suites:
        names = [c.get("name") for c in s.findall("testcase")]
        assert len(names) == len(set(names)) == int(s.get("tests"))
        assert {
            "fresh",
            "build gcc float",
            "build clang double",
            "agree float",
            "agree double",
            "physics python",
            "physics c-float",
            "physics c-double",
        } <= set(names), names
        assert not s.findall("testcase/failure")
    assert int(root.get("failures")) == 0


def _altered_copy(tmp_path, rel=1e-5):
    """generated/ with one constant of car4's emitted wheel map changed by rel relative: the front axle's x, 2.6 m
    (so both front wheels' x)."""
    out = tmp_path / "gen"
    shutil.copytree(ROOT / "generated", out)
    _alter(out / "car4" / "car4.c", rel)
    return out


def _alter(src, rel):
    text = src.read_text()
    body = text[text.index("static void car4_x_wheels(") :]
    line = next(ln for ln in body.splitlines() if "WL_C(2.6)" in ln)
    altered = f"WL_C({2.6 * (1 + rel)!r})"
    assert altered != "WL_C(2.6)"
    src.write_text(text.replace(line, line.replace("WL_C(2.6)", altered, 1), 1))


def test_altered_constant_fails_freshness_and_names_the_file(tmp_path):
    out = _altered_copy(tmp_path)
    r = verify("vehicles/car4.yaml", "--generated", out, "--commands", "200")
    assert r.returncode == 1, r.stdout
    fresh = r.stdout[r.stdout.index("FAIL fresh") :].split("\n  ok ", 1)[0]
    assert re.search(r"stale: car4/car4\.c", fresh), r.stdout


def test_altered_constant_fails_agreement_without_freshness(tmp_path):
    """With --skip-fresh the C itself is caught: the C-Python comparison or a physics check names the command."""
    out = _altered_copy(tmp_path)
    r = verify("vehicles/car4.yaml", "--generated", out, "--skip-fresh", "--commands", "200", "--json")
    assert r.returncode == 1, r.stdout
    rep = json.loads(r.stdout)
    failed = [c for c in rep["cases"] if not c["ok"] and not c["skipped"]]
    assert failed and all(c["check"].startswith(("agree", "physics")) for c in failed), failed
    assert any(c["check"] in ("agree float", "agree double") for c in failed)
    assert re.search(r'\{"cmd": "\w+"', failed[0]["message"]), failed[0]["message"]
    assert any(c["check"] == "fresh" and c["skipped"] for c in rep["cases"])


def test_json_report_has_the_summary_figures_and_is_deterministic(tmp_path):
    a = verify("vehicles/diff2.yaml", "--commands", "150", "--seed", "7", "--json")
    b = verify("vehicles/diff2.yaml", "--commands", "150", "--seed", "7", "--json")
    assert a.returncode == 0 and b.returncode == 0, a.stdout + a.stderr
    ra, rb = json.loads(a.stdout), json.loads(b.stdout)
    assert ra["ok"] is True
    figures = {c["check"]: c["figures"] for c in ra["cases"]}
    assert figures == {c["check"]: c["figures"] for c in rb["cases"]}  # same seed, same commands, same figures
    assert figures["agree float"]["commands"] == 150 + len(
        __import__("wlgen.tools.commandgen", fromlist=["x"]).singular_commands(__import__("conftest").vehicle("diff2"))
    )
    assert "largest normwise |C - Python|" in figures["agree double"]
    assert figures["agree double"]["tolerance"] == abi.VERIFY["double"].agree
    assert "largest rigid-body residual" in figures["physics c-float"]
    human = verify("vehicles/diff2.yaml", "--commands", "150", "--seed", "7")
    for name in figures:
        assert f"ok   {name}" in human.stdout, name


def test_missing_and_left_over_files_are_named(tmp_path):
    out = tmp_path / "gen"
    shutil.copytree(ROOT / "generated", out)
    (out / "car4" / "car4_runtime.h").unlink()
    (out / "car4" / "old_part.c").write_text("/* a file generate no longer writes */\n")
    r = verify("vehicles/car4.yaml", "--generated", out, "--commands", "50")
    assert r.returncode == 1
    assert "missing: car4/car4_runtime.h" in r.stdout and "left over: car4/old_part.c" in r.stdout, r.stdout


def test_bad_vehicle_file_is_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\naxles: []\n")
    r = verify(bad)
    assert r.returncode == 2 and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_cortex_m4f_target():
    """--target cortex-m4f: the same C on the emulated Cortex-M4F agrees with the host build."""
    import os

    sys.path.insert(0, str(ROOT / "targets"))
    import m4image

    missing = m4image.missing_tools()
    if missing:
        if os.environ.get("CI"):
            raise AssertionError(f"CI must run this test: missing {missing}")
        import pytest

        pytest.skip(f"not installed: {missing}")
    r = verify("vehicles/rocky8.yaml", "--target", "cortex-m4f", "--commands", "100", "--json")
    assert r.returncode == 0, r.stdout[-3000:]
    case = next(c for c in json.loads(r.stdout)["cases"] if c["check"] == "agree cortex-m4f")
    assert case["ok"] and not case["skipped"] and case["figures"]["commands"] > 50, case


# ---------------------------------------------------------------------------
# Every vehicle generate accepts (issue 22, point 7): tolerances scale with the vehicle and the precision
# ---------------------------------------------------------------------------

#: The reported vehicles: a steered wheel exactly at R (a fully steered vehicle's R is the origin: its rigid-body
#: residual was 2.8e-7 m against 1e-8 m, a wheel within ZERO_REL of the motion keeping its angle by design), and a
#: 1000 m vehicle (its float 2-arcs run thousands of metres, 3e-4 m off at the pose against 1e-4 m).
REPORTED = {
    "at_r": "name: at_r\nwheel_diameter: 0.3\naxles:\n"
    "  - {x: 1, steered: true, wheels: [0]}\n  - {x: 0, steered: true, wheels: [0]}\n",
    "km": "name: km\nwheel_diameter: 50\naxles:\n  - {x: 1000, steered: true, wheels: [1000, -1000]}\n"
    "  - {x: -1000, wheels: [1000, -1000]}\nlimits: {wheel_speed: 1000}\n",
}
#: ... and a 2 um vehicle, whose turns a float build cannot tell from its wheel distances: the file format
#: refuses it (spec.MIN_EXTENT).
TINY = (
    "name: tiny\nwheel_diameter: 0.001\naxles:\n  - {x: 0.000001, steered: true, wheels: [0.000001, -0.000001]}\n"
    "  - {x: -0.000001, wheels: [0.000001, -0.000001]}\n"
)


def _folder(tmp_path, v):
    """A fresh generation of v in tmp_path: its folder."""
    for rel, text in emit_c.outputs([v]).items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    return tmp_path / v.name


def _checks(tmp_path, v, n=1000, folder=None):
    cases = V.agree_and_physics(v, folder or _folder(tmp_path, v), n, 0)
    return {c.check: c for c in cases}


def _failed(cases):
    return {name: c.message[:600] for name, c in cases.items() if not c.ok}


@pytest.mark.parametrize("name", sorted(REPORTED))
def test_the_reported_vehicles_pass_agreement_and_physics(tmp_path, name):
    v = parse_vehicle(REPORTED[name], f"{name}.yaml")
    cases = _checks(tmp_path, v)
    assert not _failed(cases), _failed(cases)
    assert set(cases) == {"agree float", "agree double", "physics python", "physics c-float", "physics c-double"}


def test_the_2um_vehicle_is_refused_by_the_file_format(tmp_path):
    with pytest.raises(VehicleError) as info:
        parse_vehicle(TINY, "tiny.yaml")
    assert info.value.path == "axles" and "expected at least 0.001 m" in info.value.message
    (tmp_path / "tiny.yaml").write_text(TINY)
    r = verify("tiny.yaml", cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert r.stderr.strip().splitlines() == [
        "wlgen: error: tiny.yaml:4: axles: the vehicle spans 2.82843e-06 m (its wheels and R): "
        "expected at least 0.001 m, or a float build cannot tell its turns from its wheel distances"
    ], r.stderr


def _random_vehicle(rng, i, scale):
    """A valid vehicle file about `scale` metres across (coordinates within the format's +-1000 m)."""
    kind = ["fully", "partially", "skid"][i % 3]
    n_axles = int(rng.integers(1 if kind == "skid" else 2, 5))
    half = min(scale / 2, spec.MAX_LENGTH)
    xs = sorted({round(float(rng.uniform(-half, half)), 9) for _ in range(n_axles)}, reverse=True)
    if len(xs) < 2 and kind != "skid":
        xs = [half, -half]
    axles = []
    fixed_x = xs[-1]
    for j, x in enumerate(xs):
        steered = kind == "fully" or (kind == "partially" and x != fixed_x)
        ys = sorted({round(float(rng.uniform(-half, half)), 9) for _ in range(int(rng.integers(1, 4)))})
        if kind == "skid" and j == 0 and len(ys) < 2:
            ys = [half, -half]
        axles.append(f"  - {{x: {x!r}, steered: {str(steered).lower()}, wheels: {ys!r}}}\n")
    lo, hi = [(-1.5708, 1.5708), (-0.6, 0.6), (-3.1416, 3.1416), (-2.5, 1.0)][i % 4]
    speed = float(10 ** rng.uniform(-2, 3))
    diameter = min(max(scale / 5, 0.001), 100.0)
    return (
        f"name: r{i}\nwheel_diameter: {diameter!r}\naxles:\n"
        + "".join(axles)
        + f"limits: {{steer: [{lo}, {hi}], wheel_speed: {speed:.6g}}}\n"
    )


def _scaled_vehicles():
    """Valid vehicles across the scales the format accepts: at its smallest extent (spec.MIN_EXTENT), at its
    largest (every coordinate at +-1000 m), and log-uniform between."""
    rng = np.random.default_rng(22)
    scales = [spec.MIN_EXTENT, 2 * spec.MAX_LENGTH] + [float(10 ** rng.uniform(-3, 3.3)) for _ in range(4)]
    out = []
    for i, scale in enumerate(scales):
        while True:
            text = _random_vehicle(rng, i, scale)
            try:
                v = parse_vehicle(text, f"r{i}.yaml")
            except VehicleError:  # below the smallest extent: the same scale again
                continue
            out.append((text, v))
            break
    # the extremes exactly: a vehicle whose extent is spec.MIN_EXTENT, one at the format's corners
    out.append(
        (
            t
            := "name: least\nwheel_diameter: 0.001\naxles:\n  - {x: 0.0005, steered: true, wheels: [0.0003, -0.0003]}\n"
            "  - {x: -0.0003, wheels: [0.0003, -0.0003]}\n",
            parse_vehicle(t, "least.yaml"),
        )
    )
    out.append(
        (
            t := "name: most\nwheel_diameter: 100\naxles:\n  - {x: 1000, steered: true, wheels: [1000, -1000]}\n"
            "  - {x: -1000, steered: true, wheels: [1000, -1000]}\nlimits: {wheel_speed: 1000}\n",
            parse_vehicle(t, "most.yaml"),
        )
    )
    return out


def test_scaled_vehicles_span_the_accepted_range():
    ext = [abi.vehicle_extent(v) for _, v in _scaled_vehicles()]
    assert min(ext) == pytest.approx(spec.MIN_EXTENT) and max(ext) >= 2 * spec.MAX_LENGTH, ext
    assert {v.kind.name for _, v in _scaled_vehicles()} == {"FULLY", "PARTIALLY", "SKID"}


#: Known failures that are no tolerance's: r1 (partially steered, 2 km across, steer limits +-0.6), the two_arc to
#: (1e-6, 1e-6, 1e-6): the float C plans arcs of 4538 m, twice the cost of the best 2-arc (2271 m, which Python
#: finds on the same rounded inputs): the float planner's to fix (verify rightly fails it).
@pytest.mark.parametrize("index", range(8))
def test_vehicles_across_scales_pass_agreement_and_physics(tmp_path, index):
    """Vehicle 1 (2 km across, R 660 m behind the origin) needs arcs of kilometres: the float planner refuses
    the goals whose plans it cannot place within its reach bound (verify.refusal_the_reach_rule_explains)."""
    text, v = _scaled_vehicles()[index]
    cases = _checks(tmp_path, v, n=300)
    assert not _failed(cases), (text, _failed(cases))


# ---------------------------------------------------------------------------
# Teeth (issue 22, point 12c): a C copy altered by 1e-5 fails the double agreement, at its tolerance
# ---------------------------------------------------------------------------


def _car4_copy(tmp_path, rel):
    v = load_vehicle(str(ROOT / "vehicles" / "car4.yaml"), "vehicles/car4.yaml")
    folder = _folder(tmp_path, v)
    _alter(folder / "car4.c", rel)
    return v, folder


def _moved_wheel_copy(tmp_path, rel):
    """C generated for car4 with its front-left wheel moved sideways by rel of the vehicle's extent."""
    v = load_vehicle(str(ROOT / "vehicles" / "car4.yaml"), "vehicles/car4.yaml")
    text = (ROOT / "vehicles" / "car4.yaml").read_text()
    moved = 0.78 + rel * abi.vehicle_extent(v)
    assert text.count("{y: 0.78, name: fl}") == 1
    w = parse_vehicle(text.replace("{y: 0.78, name: fl}", f"{{y: {moved!r}, name: fl}}"), "moved.yaml")
    return v, _folder(tmp_path, w)


@pytest.mark.parametrize("copy", [_car4_copy, _moved_wheel_copy], ids=["constant", "wheel"])
def test_a_copy_off_by_1e_5_fails_the_double_agreement(tmp_path, copy):
    v, folder = copy(tmp_path, 1e-5)
    cases = _checks(tmp_path, v, n=200, folder=folder)
    assert not cases["agree double"].ok
    assert re.search(r'^\{"cmd": "\w+"', cases["agree double"].message), cases["agree double"].message


def _worst(v, folder, n=200):
    """The largest normwise difference of the double C in folder from Python over verify's commands."""
    from wlgen.backends.cbackend import CBackend
    from wlgen.backends.motion import PythonBackend
    from wlgen.tools.commandgen import random_commands, singular_commands

    rng = np.random.default_rng(sum(map(ord, v.name)))
    cmds = random_commands(v, rng, n, prev_every=4) + singular_commands(v)
    c, p = CBackend(v, double=True, files=V.folder_sources(folder)), PythonBackend(v)
    return max(V.normwise_error(v, V.run_command(p, x), V.run_command(c, x)) for x in cmds)


#: An alteration ten times the double agreement's derived tolerance, sqrt(eps): fixed here, not read from verify.
DELTA = 10 * math.sqrt(2.0**-52)


@pytest.mark.parametrize("copy", [_car4_copy, _moved_wheel_copy], ids=["constant", "wheel"])
def test_the_double_agreement_is_sensitive_at_its_tolerance(tmp_path, copy, monkeypatch):
    """A copy altered by DELTA (relative, or of the extent) differs from Python by more than the tolerance and
    by less than 100 times it: verify fails it, and with tolerances 100 times looser passes it (so a verify
    100 times looser fails this test).  The unaltered C is far inside."""
    tol = V.TOL["double"].agree
    assert tol == abi.VERIFY["double"].agree == math.sqrt(abi.EPS["double"])
    v, folder = copy(tmp_path / "a", DELTA)
    worst = _worst(v, folder)
    assert DELTA / 10 < worst < 10 * DELTA, worst
    assert _worst(v, _folder(tmp_path / "b", v)) < DELTA / 1e5
    assert not _checks(tmp_path, v, n=200, folder=folder)["agree double"].ok
    looser = {p: dataclasses.replace(t, agree=100 * t.agree) for p, t in V.TOL.items()}
    monkeypatch.setattr(V, "TOL", looser)
    assert _checks(tmp_path, v, n=200, folder=folder)["agree double"].ok


def test_docs_ci_states_the_tolerances_verify_uses():
    """docs/ci.md's tolerances are abi.VERIFY's values (to the digits shown), and verify uses abi.VERIFY itself."""
    doc = (ROOT / "docs" / "ci.md").read_text()
    t = abi.VERIFY
    assert V.TOL == {"double": t["double"], "float": t["float"]}
    agree = re.search(r"`sqrt\(eps\)`: ([0-9.e-]+) double, ([0-9.e-]+) float", doc)
    phys = re.search(r"`(\d+) eps \+ ZERO_REL`: ([0-9.e-]+) float, ([0-9.e-]+) double", doc)
    assert agree and phys, "docs/ci.md: the tolerance rows"
    assert float(agree[1]) == pytest.approx(t["double"].agree, rel=5e-3)
    assert float(agree[2]) == pytest.approx(t["float"].agree, rel=5e-3)
    assert float(phys[1]) == abi.VERIFY_PHYSICS_ULPS
    assert float(phys[2]) == pytest.approx(t["float"].physics, rel=2e-2)
    assert float(phys[3]) == pytest.approx(t["double"].physics, rel=2e-2)
    assert abi.EPS == {"float": 2.0**-23, "double": 2.0**-52} and "2^-23 float, 2^-52 double" in doc
