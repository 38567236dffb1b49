"""`python3 -m wlgen.tools.refresh`: every committed output is fresh (`--check` on the checkout: what CI runs,
as part of pytest), and on a copy of the checkout a stale output of each kind (a generated file, a rendered
csrc/ file, docs/vehicle-file.md, a picture) is named by `--check` (exit 1) and mended by the refresh.
"""

import os
import re
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT
from wlgen.tools import refresh

COMMAND = [sys.executable, "-m", "wlgen.tools.refresh"]


def run(args, cwd, pythonpath):
    env = {**os.environ, "PYTHONPATH": str(pythonpath)}
    return subprocess.run(COMMAND + args, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


def test_every_committed_output_is_fresh():
    r = run(["--check"], ROOT, ROOT)
    assert r.returncode == 0, f"run `python3 -m wlgen.tools.refresh`:\n{r.stdout}{r.stderr}"
    assert "fresh: library, generated, docs, pictures" in r.stdout, r.stdout


@pytest.fixture
def copy(tmp_path):
    """The checkout's tracked files in a folder of their own (the refresh there writes only there)."""
    if shutil.which("git") is None:
        pytest.skip("needs git to list the checkout's files")
    listed = subprocess.run(["git", "ls-files", "-z", "--cached"], cwd=ROOT, capture_output=True, check=True)
    dst = tmp_path / "checkout"
    for rel in filter(None, listed.stdout.decode().split("\0")):
        src = ROOT / rel
        if src.is_file() and not src.is_symlink():
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst / rel)
    return dst


def _moved_picture(svg: str) -> str:
    """The picture with its first path's first coordinate 1 px off."""
    m = re.search(r'\sd="M (-?\d+(?:\.\d+)?)', svg)
    return svg[: m.start(1)] + f"{float(m.group(1)) + 1:.6f}" + svg[m.end(1) :]


def test_each_kind_of_stale_output_is_named_and_refreshed(copy):
    from wlgen.tools import plot

    picture = f"docs/images/move_{os.path.basename(plot.DOCS[0][0])[:-5]}.svg"
    edits = {
        "generated/car4/car4.c": lambda t: t.replace("#include", "/* edited */\n#include", 1),
        "csrc/wl_abi.h": lambda t: t.replace(
            "#define WL_ABI_VERSION", "#define WL_ABI_VERSION_OLD 0\n#define WL_ABI_VERSION", 1
        ),
        "docs/vehicle-file.md": lambda t: t + "\nAn edit by hand.\n",
        picture: _moved_picture,
    }
    for rel, edit in edits.items():
        before = (copy / rel).read_text()
        after = edit(before)
        assert after != before, rel
        (copy / rel).write_text(after)
    (copy / "generated" / "wl" / "wl_maps.h").unlink()  # a missing file

    r = run(["--check"], copy, copy)
    assert r.returncode == 1, r.stdout + r.stderr
    named = {
        line.split(": ", 1)[1].split(" ", 1)[0]
        for line in r.stdout.splitlines()
        if line.startswith(("stale: ", "missing: "))
    }
    assert named == set(edits) | {"generated/wl/wl_maps.h"}, r.stdout
    assert "missing: generated/wl/wl_maps.h" in r.stdout
    assert "run python3 -m wlgen.tools.refresh" in r.stderr
    assert (copy / "docs/vehicle-file.md").read_text().endswith("An edit by hand.\n")  # --check changed nothing

    r = run([], copy, copy)
    assert r.returncode == 0, r.stdout + r.stderr
    for rel in edits:
        assert f": {rel}" in r.stdout, (rel, r.stdout)
    r = run(["--check"], copy, copy)
    assert r.returncode == 0, r.stdout + r.stderr
    for rel in [*edits, "generated/wl/wl_maps.h", "generated/.wlgen-manifest"]:
        if rel.endswith(".svg"):
            assert plot.svg_differences((ROOT / rel).read_bytes(), (copy / rel).read_bytes()) == [], rel
        else:
            assert (copy / rel).read_bytes() == (ROOT / rel).read_bytes(), rel


def test_check_without_pictures_and_the_old_entry_points(copy):
    """--skip-pictures checks the rest in about a second; the single-output commands still work."""
    (copy / "generated" / "diff2" / "diff2.h").write_text("stale\n")
    r = run(["--check", "--skip-pictures"], copy, copy)
    assert r.returncode == 1 and r.stdout.startswith("stale: generated/diff2/diff2.h"), r.stdout
    assert "docs/images" not in r.stdout
    for args in (["-m", "wlgen.codegen.library", "--update"], ["-m", "wlgen.frontend.spec", "--update"]):
        p = subprocess.run(
            [sys.executable, *args],
            cwd=copy,
            env={**os.environ, "PYTHONPATH": str(copy)},
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert p.returncode == 0, p.stderr
    r = run(["--check", "--only", "library", "--only", "docs"], copy, copy)
    assert r.returncode == 0 and r.stdout.strip() == "fresh: library, docs", r.stdout


def test_the_physics_page_shows_the_physics_picture_refresh_draws():
    """refresh.PHYSICS is the physics page's commands: the same vehicle, event and picture."""
    readme = (ROOT / "docs" / "physics.md").read_text()
    for vehicle, event, picture in refresh.PHYSICS:
        stem = os.path.splitext(os.path.basename(picture))[0]
        assert f"printf '%s\\n' '{event}' | wlgen simulate {vehicle} --world mujoco --trace {stem}.jsonl" in readme
        assert f"wlgen plot {vehicle} --trace {stem}.jsonl -o {picture}" in readme
        assert f"]({os.path.relpath(picture, 'docs')})" in readme
