"""The C is formatted as .clang-format says: csrc/, every C file of generated/ and of a fresh generate.

The generator does not run clang-format (its bytes must not depend on a clang-format version): the
templates' output is formatted already, and this test checks it.  The check is pinned to clang-format 14
(Debian 12's, which CI installs): another major version may format differently, so it skips there (fails
under CI, as a missing clang-format does).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, need, need_tools

sys.path.insert(0, str(ROOT / "tests" / "repro"))
from generate_all import random_vehicles  # noqa: E402

MAJOR = 14
STYLE = f"--style=file:{ROOT / '.clang-format'}"


@pytest.fixture(scope="module")
def clang_format():
    need_tools(["clang-format"], "clang-format")
    out = subprocess.run(["clang-format", "--version"], capture_output=True, text=True).stdout
    m = re.search(r"version (\d+)\.", out)
    major = int(m.group(1)) if m else None
    need(
        None if major == MAJOR else f"clang-format {major} found, the check is pinned to {MAJOR} ({out.strip()!r})",
        f"clang-format {MAJOR}",
    )
    return shutil.which("clang-format")


def _unformatted(exe, files: dict) -> list:
    """The names of files (name -> C text) clang-format would change, with its first complaint."""
    bad = []
    for name, text in sorted(files.items()):
        r = subprocess.run(
            [exe, STYLE, "--dry-run", "-Werror", f"--assume-filename={name}"],
            input=text,
            capture_output=True,
            text=True,
        )
        if r.returncode != 0 or r.stderr:
            bad.append(f"{name}: {r.stderr.strip().splitlines()[:3]}")
    return bad


def _on_disk(folder):
    return {str(p.relative_to(ROOT)): p.read_text() for p in sorted(folder.rglob("*")) if p.suffix in (".c", ".h")}


def test_csrc_is_formatted(clang_format):
    files = _on_disk(ROOT / "csrc")
    assert len(files) >= 10
    assert _unformatted(clang_format, files) == []


def test_generated_is_formatted(clang_format):
    files = _on_disk(ROOT / "generated")
    assert any(n.endswith("_runtime.c") for n in files)
    assert _unformatted(clang_format, files) == []


def test_fresh_generate_of_random_vehicles_is_formatted(clang_format):
    from wlgen.codegen import emit_c
    from wlgen.frontend.model import parse_vehicle

    vs = [parse_vehicle(t, f"{k}.yaml") for k, t in random_vehicles(2, 2026).items()]
    files = {n: t for n, t in emit_c.outputs(vs).items() if n.endswith((".c", ".h"))}
    assert {n.split("/")[0] for n in files} == {"wl", *(v.name for v in vs)}
    assert _unformatted(clang_format, files) == []
