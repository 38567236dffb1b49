# SPDX-License-Identifier: MIT
"""The README is a user's guide: at most 150 lines, no issue numbers, commits or the project's own machines
on any page; its walkthrough's firmware (the CMakeLists.txt and main.c blocks marked
`<!-- harness: readme-firmware -->`, with the vehicle file its first shell block writes) builds as pasted with
the CMake kit and, fed a twist at 1 kHz against a stub board (tests/readme/board.c), drives every wheel at the
twist's velocity at its contact point; every ```python block of README.md and docs/ runs as pasted."""

import math
import re
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, checkout_env, need_tools
from test_docs import DOCS

README = ROOT / "README.md"
HARNESS = "<!-- harness: readme-firmware -->"


def fenced(path, lang):
    """(line, text) of every ```lang block of a document, with the line before it."""
    lines = path.read_text(encoding="utf-8").split("\n")
    out = []
    for i, line in enumerate(lines):
        if line.strip() == f"```{lang}":
            j = lines.index("```", i + 1)
            out.append((lines[i - 1].strip() if i else "", "\n".join(lines[i + 1 : j])))
    return out


def test_the_readme_is_a_short_guide():
    text = README.read_text()
    assert len(text.splitlines()) <= 150
    for heading in ("## Install", "## From your rover to your firmware", "## Documentation"):
        assert heading in text


@pytest.mark.parametrize("path", DOCS, ids=lambda p: p.name)
def test_no_page_names_issues_commits_or_the_projects_machines(path):
    text = path.read_text(encoding="utf-8")
    bad = re.findall(
        r"\bissues? \d+\b|\bcommit [0-9a-f]{7,}\b|\(?[0-9a-f]{7}\)? (?:\(before\))|project's (?:2-core )?"
        r"(?:CI )?machine|this project's machine",
        text,
    )
    assert not bad, bad


def walkthrough_files():
    """The walkthrough's rover.yaml (from the first shell block's heredoc), CMakeLists.txt and main.c."""
    text = README.read_text()
    yaml = re.search(r"cat > rover.yaml <<'EOF'\n(.*?)\nEOF\n", text, re.S).group(1) + "\n"
    blocks = {lang: [t for before, t in fenced(README, lang) if before == HARNESS] for lang in ("cmake", "c")}
    assert len(blocks["cmake"]) == 1 and len(blocks["c"]) == 1, blocks
    return {"rover.yaml": yaml, "CMakeLists.txt": blocks["cmake"][0] + "\n", "main.c": blocks["c"][0] + "\n"}


def test_the_walkthrough_firmware_builds_as_pasted_and_drives_the_twist(tmp_path):
    need_tools(["cmake", "cc"], "the README's firmware")
    folder = tmp_path / "myrover"
    folder.mkdir()
    for name, text in walkthrough_files().items():
        (folder / name).write_text(text)
    for name in ("board.h", "board.c"):
        shutil.copy(ROOT / "tests" / "readme" / name, folder / name)
    vx, vy, wz = 0.5, 0.2, 0.3  # the twist the README sends with exec
    env = checkout_env(ROOT, tmp_path / "bin")  # `wlgen` on PATH runs this checkout, as after the install
    env["CFLAGS"] = f"-DTWIST_VX={vx}f -DTWIST_VY={vy}f -DTWIST_WZ={wz}f -Wall -Wextra -Werror"
    gen = ["-G", "Ninja"] if shutil.which("ninja") else []
    build = tmp_path / "build"
    kit = subprocess.run(["wlgen", "--cmake-dir"], capture_output=True, text=True, env=env, check=True).stdout.strip()
    configure = ["cmake", "-S", str(folder), "-B", str(build), *gen, f"-DCMAKE_PREFIX_PATH={kit}"]
    for cmd in (configure, ["cmake", "--build", str(build)]):
        r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
        assert r.returncode == 0, r.stdout + r.stderr
    r = subprocess.run([str(build / "firmware")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = [line.split() for line in r.stdout.splitlines()]
    sys.path.insert(0, str(ROOT))
    from wlgen.frontend.model import load_vehicle

    v = load_vehicle(str(folder / "rover.yaml"), "rover.yaml")
    assert len(rows) == v.n
    for (i, steer, speed), w in zip(rows, v.wheels):
        s, u = float(steer), float(speed)
        ux, uy = vx - wz * w.y, vy + wz * w.x  # the twist's velocity at the wheel's contact point
        assert abs(u * math.cos(s) - ux) < 1e-4 and abs(u * math.sin(s) - uy) < 1e-4, (i, s, u, ux, uy)


@pytest.mark.parametrize(
    "path,block",
    [(p, t) for p in DOCS for _, t in fenced(p, "python")],
    ids=lambda x: x.name if hasattr(x, "name") else "",
)
def test_every_python_block_runs_as_pasted(path, block, monkeypatch):
    monkeypatch.chdir(ROOT)
    r = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
