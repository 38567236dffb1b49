"""Valgrind (memcheck) over the C tests without sanitizers: tests/c/test_api.c for every example vehicle (its
kinematics, runtime and rt_position checks; float, and double for one) and tests/c/test_plan2arc.c on the
admissible sets of the example vehicles.  Every run: 0 errors, no leak (the library never allocates).
cppcheck over generated/ (the library and every vehicle), once per precision: 0 findings."""

import re
import subprocess

import pytest

from conftest import ROOT, VEHICLES, need_tools, vehicle
from wlgen.codegen import cbuild

VALGRIND = ["valgrind", "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=all"]


def _memcheck(cmd):
    r = subprocess.run([*VALGRIND, *cmd], capture_output=True, text=True, timeout=600)
    errors = re.search(r"ERROR SUMMARY: (\d+) errors", r.stderr)
    assert errors is not None, r.stderr[-2000:]
    return r, int(errors.group(1))


def _tools(*names):
    need_tools(names, "memcheck and static analysis of the C")


@pytest.mark.parametrize("name,precision", [(n, "float") for n in VEHICLES] + [("rocky8", "double")])
def test_api_checks_under_valgrind(name, precision, tmp_path):
    _tools("valgrind", "gcc")
    src = ROOT / "generated" / name
    exe = tmp_path / "t"
    r = subprocess.run(
        [
            "gcc",
            "-std=c99",
            "-g",
            "-O1",
            f"-DVEH={name}",
            f"-DVEH_U={name.upper()}",
            *(["-DWL_DOUBLE"] if precision == "double" else []),
            *cbuild.includes(src),
            f"-I{ROOT / 'targets'}",
            *map(str, cbuild.sources(src)),
            str(ROOT / "tests" / "c" / "test_api.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    r, errors = _memcheck([str(exe)])
    assert errors == 0 and r.returncode == 0 and r.stdout.strip() == "ok", r.stdout + r.stderr[-3000:]


def test_planner_checks_under_valgrind(tmp_path):
    from wlgen.codegen.admissible import admissible_set

    _tools("valgrind", "gcc")

    exe = tmp_path / "p"
    csrc = ROOT / "csrc"
    r = subprocess.run(
        [
            "gcc",
            "-std=c99",
            "-g",
            "-O1",
            f"-I{csrc}",
            str(ROOT / "tests" / "c" / "test_plan2arc.c"),
            *map(str, sorted(csrc.glob("*.c"))),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    for name in ("car4", "asym3", "corner6"):
        v = vehicle(name)
        args = [repr(float(v.x_ref)), "2000"] + [repr(float(e)) for iv in admissible_set(v) for e in iv]
        r, errors = _memcheck([str(exe), *args])
        assert errors == 0 and r.returncode == 0 and r.stdout.startswith("ok"), (name, r.stdout + r.stderr[-3000:])


@pytest.mark.parametrize("precision", ["-UWL_DOUBLE", "-DWL_DOUBLE"])
def test_cppcheck_finds_nothing_in_the_generated_c(precision):
    """One precision at a time: left to try every configuration, cppcheck's cross-file check mixes the float
    build's 12-byte twist[3] with the double build's offsets and reports 3 ctuArrayIndex false positives."""
    _tools("cppcheck")
    gen = ROOT / "generated"
    incs = [f"-I{p}" for p in sorted(gen.iterdir()) if p.is_dir()]
    r = subprocess.run(
        [
            "cppcheck",
            "--enable=warning,portability,performance",
            "--std=c99",
            "--quiet",
            "--error-exitcode=1",
            precision,
            *incs,
            str(gen),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0 and r.stderr.strip() == "", r.stderr[-3000:]
