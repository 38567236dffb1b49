"""`wlgen verify`: passes on the example vehicles, fails with the file named on a stale folder, fails with the
command named when the C is wrong, and writes JUnit and JSON reports that CI systems read."""

import json
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

from conftest import ROOT, VEHICLE_FILES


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


def _altered_copy(tmp_path):
    """generated/ with one constant of car4's emitted wheel map changed: a wheel's x moved by 1 cm."""
    out = tmp_path / "gen"
    shutil.copytree(ROOT / "generated", out)
    src = out / "car4" / "car4.c"
    text = src.read_text()
    body = text[text.index("static void car4_x_wheels(") :]
    line = next(ln for ln in body.splitlines() if "WL_C(2.6)" in ln)
    src.write_text(text.replace(line, line.replace("WL_C(2.6)", "WL_C(2.61)", 1), 1))
    return out


def test_altered_constant_fails_freshness_and_names_the_file(tmp_path):
    out = _altered_copy(tmp_path)
    r = verify("vehicles/car4.yaml", "--generated", out, "--commands", "200")
    assert r.returncode == 1, r.stdout
    assert re.search(r"FAIL fresh\n\s+stale: car4/car4\.c", r.stdout), r.stdout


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
    assert "largest |C - Python| / (1 + |Python|)" in figures["agree double"]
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
