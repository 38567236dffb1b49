"""Byte-identical output whatever numpy, BLAS, Python version, locale and hash seed (issue 20, point 1).

tests/repro/generate_all.py writes what generate emits for every example vehicle and for 24 seeded random
valid vehicles.  It runs here under the test's own environment, in a venv with the oldest numpy
pyproject allows and in one with the newest, each with another locale and hash seed, and under the oldest
and newest CPython this machine has (pyenv's, when present: the test is skipped for an interpreter that is
not installed).  Every run's folder must equal every other's byte for byte, and the examples must equal
generated/.
"""

from __future__ import annotations

import filecmp
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT, need

SCRIPT = ROOT / "tests" / "repro" / "generate_all.py"
PYENV = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv")) / "versions"


def _deps():
    """pyproject's [project] dependencies (a small reader: tomllib is 3.11+)."""
    text = (ROOT / "pyproject.toml").read_text()
    block = text[text.index("\ndependencies = [") :]
    block = block[: block.index("\n]")]
    return re.findall(r'^\s*"([^"]+)",', block, re.M)


def _numpy_floor() -> str:
    spec = next(d for d in _deps() if d.startswith("numpy"))
    m = re.search(r">=\s*([0-9.]+)", spec)
    assert m, f"pyproject's numpy requirement {spec!r} states no lower bound"
    return m.group(1)


def _run(python, out: Path, env_extra: dict) -> str:
    env = dict(os.environ)
    env.update(env_extra)
    env.pop("PYTHONPATH", None)
    r = subprocess.run(
        [str(python), str(SCRIPT), str(out)], capture_output=True, text=True, env=env, timeout=600, cwd=str(out.parent)
    )
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout.strip()


def _venv(where: Path, python, system_site: bool, pip_args: list) -> Path:
    args = [str(python), "-m", "venv"] + (["--system-site-packages"] if system_site else []) + [str(where)]
    subprocess.run(args, check=True, capture_output=True, timeout=300)
    py = where / "bin" / "python"
    r = subprocess.run(
        [str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check"] + pip_args,
        capture_output=True,
        text=True,
        timeout=900,
    )
    if r.returncode != 0:
        need(r.stderr.strip().splitlines()[-1:] or "pip failed", f"installing {pip_args} into a venv")
    return py


def _same(a: Path, b: Path) -> list:
    """Relative paths that differ between two trees (missing on either side counts)."""
    diffs = []

    def walk(c: filecmp.dircmp, rel=""):
        diffs.extend(f"{rel}{n}" for n in c.left_only + c.right_only + c.funny_files)
        _, mismatch, errors = filecmp.cmpfiles(c.left, c.right, c.common_files, shallow=False)
        diffs.extend(f"{rel}{n}" for n in mismatch + errors)
        for name, sub in c.subdirs.items():
            walk(sub, f"{rel}{name}/")

    walk(filecmp.dircmp(a, b))
    return diffs


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("here") / "out"
    info = _run(sys.executable, out, {"LC_ALL": "C.UTF-8", "PYTHONHASHSEED": "0"})
    return out, info


def test_examples_equal_generated(reference):
    out, _ = reference
    gen = ROOT / "generated"
    diffs = [d for d in _same(out / "examples", gen) if d != ".wlgen-manifest"]
    assert not diffs, f"generated/ differs from a fresh generate: {diffs}"


def test_random_vehicles_cover_every_class(reference):
    out, _ = reference
    kinds = set()
    for p in (out / "random" / "out").glob("*/*.h"):
        if not p.name.endswith("_runtime.h"):
            m = re.search(r"_KIND WL_(\w+)_STEERED", p.read_text())
            kinds.add(m.group(1) if m else None)
    assert {"FULLY", "PARTIALLY", "SKID"} <= kinds, kinds


@pytest.mark.parametrize("which", ["oldest", "newest"])
def test_same_bytes_under_oldest_and_newest_numpy(reference, tmp_path, which):
    ref, ref_info = reference
    pin = f"numpy=={_numpy_floor()}" if which == "oldest" else "numpy"
    py = _venv(tmp_path / "venv", sys.executable, True, ["--upgrade", pin] if which == "newest" else [pin])
    # another locale and hash seed than the reference run's, too
    info = _run(py, tmp_path / "out", {"LC_ALL": "POSIX", "LANG": "de_DE.UTF-8", "PYTHONHASHSEED": "12345"})
    if which == "oldest":
        assert f"numpy {_numpy_floor()} " in info, info
    diffs = _same(ref, tmp_path / "out")
    assert not diffs, f"{info}\nagainst {ref_info}\ndiffer: {diffs[:20]}"


def _pythons():
    found = sorted(PYENV.glob("3.*/bin/python3"), key=lambda p: tuple(int(x) for x in p.parts[-3].split(".")[:2]))
    want = re.search(r'requires-python = ">=\s*3\.(\d+)"', (ROOT / "pyproject.toml").read_text())
    floor = int(want.group(1)) if want else 9
    found = [p for p in found if int(p.parts[-3].split(".")[1]) >= floor]
    return [found[0], found[-1]] if len(found) >= 2 else found


@pytest.mark.parametrize("end", ["oldest", "newest"])
def test_same_bytes_under_oldest_and_newest_python(reference, tmp_path, end):
    pys = _pythons()
    if not pys:
        pytest.skip(f"no CPython interpreters under {PYENV}")
    python = pys[0] if end == "oldest" else pys[-1]
    ref, ref_info = reference
    py = _venv(tmp_path / "venv", python, False, _deps())
    info = _run(py, tmp_path / "out", {"LC_ALL": "C", "PYTHONHASHSEED": "777"})
    diffs = _same(ref, tmp_path / "out")
    assert not diffs, f"{info}\nagainst {ref_info}\ndiffer: {diffs[:20]}"
