"""The docs' commands leave the checkout clean: after the README's set-up and every command of README.md and
docs/*.md that writes into the repository, `git status --porcelain` shows nothing.

In a copy of the checkout (its files that git tracks, and new ones not ignored; made a git repository of its
own, so the checkout the test runs from is only read), this runs every ```sh block tests/test_docs.py runs,
and the `<!-- no-test -->` blocks that write into the repository and run here: the committed pictures'
regeneration with the other committed outputs (`python3 -m wlgen.tools.refresh`) and the README's physics
picture (MuJoCo, a few seconds). Then:

- no new file (a command's scratch output belongs in .gitignore, or in a temporary folder);
- no changed file, except a committed picture that shows the same as before: `plot.svg_differences`, its
  coordinates to plot.SVG_TOLERANCE (0.01 px), since the bytes vary with the matplotlib version.

Not run, with the reason: the test suite itself (`pytest -q`: caches, all ignored), PyPI installs, cross
toolchains and hardware, `cppcheck` (reads only), the fuzz campaign and `bench/perf.py` (hours, minutes;
they write under the temporary folder), `wlgen calibrate` and the MuJoCo table and benchmark (print only).
"""

import importlib.util
import shutil
import subprocess

import pytest

from conftest import ROOT, checkout_env
from test_docs import DOCS, INSTALL, sh_blocks

pytestmark = pytest.mark.skipif(
    shutil.which("git") is None or shutil.which("bash") is None, reason="needs git and bash"
)

#: `<!-- no-test -->` blocks that write into the repository and run here (a piece of each block's text).
WRITERS = ("python3 -m wlgen.tools.refresh", "--world mujoco --trace")
NEEDS_MUJOCO = ("--world mujoco",)


def no_test_blocks(path):
    """(line, text) of every ```sh block marked no-test."""
    every = sh_blocks_all(path)
    tested = {line for line, _ in sh_blocks(path)}
    return [(line, text) for line, text in every if line not in tested]


def sh_blocks_all(path):
    lines = path.read_text(encoding="utf-8").split("\n")
    out = []
    for i, line in enumerate(lines):
        if line.strip() == "```sh":
            j = i + 1
            while j < len(lines) and lines[j].strip() != "```":
                j += 1
            out.append((i + 1, "\n".join(lines[i + 1 : j])))
    return out


def blocks_to_run():
    """(name, script) in document order, each distinct script once."""
    seen, out = set(), []
    for path in DOCS:
        rel = path.relative_to(ROOT).as_posix()
        chosen = [(ln, t) for ln, t in sh_blocks(path)]
        chosen += [(ln, t) for ln, t in no_test_blocks(path) if any(w in t for w in WRITERS)]
        for line, text in sorted(chosen):
            script = text.replace(INSTALL, "")
            if script not in seen:
                seen.add(script)
                out.append((f"{rel}:{line}", script))
    return out


def git(copy, *args, **kw):
    return subprocess.run(
        [
            "git",
            "-c",
            "user.name=t",
            "-c",
            "user.email=t@t",
            "-c",
            "commit.gpgsign=false",
            "-c",
            "core.autocrlf=false",
            *args,
        ],
        cwd=copy,
        capture_output=True,
        check=True,
        timeout=120,
        **kw,
    )


@pytest.fixture(scope="module")
def repo(tmp_path_factory):
    """A git repository holding a copy of the checkout's files, and the environment to run the docs in it."""
    base = tmp_path_factory.mktemp("clean")
    copy = base / "checkout"
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        check=True,
        timeout=60,
    )
    for rel in filter(None, listed.stdout.decode().split("\0")):
        src = ROOT / rel
        if src.is_file() and not src.is_symlink():
            (copy / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, copy / rel)
    git(copy, "init", "-q")
    git(copy, "add", "-A")  # in the copy, which is its own repository
    git(copy, "commit", "-q", "-m", "the checkout")
    return copy, checkout_env(copy, base / "bin")


def test_the_writers_are_found():
    names = [n for n, _ in blocks_to_run()]
    scripts = "\n".join(s for _, s in blocks_to_run())
    assert any(n.startswith("README.md:") for n in names)
    for w in WRITERS:
        assert w in scripts, f"no docs block runs {w!r} any more: update WRITERS"
    assert "-o out" in scripts, "the README's set-up is not among the blocks"


def test_docs_commands_leave_git_status_clean(repo):
    copy, env = repo
    has_mujoco = importlib.util.find_spec("mujoco") is not None
    ran = []
    for name, script in blocks_to_run():
        if not has_mujoco and any(m in script for m in NEEDS_MUJOCO):
            continue
        r = subprocess.run(
            ["bash", "-e", "-o", "pipefail", "-c", script],
            cwd=copy,
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert r.returncode == 0, f"{name}: exit {r.returncode}\n{r.stderr[-2000:]}"
        ran.append(name)
    assert len(ran) >= 6
    status = git(copy, "status", "--porcelain", "--untracked-files=all").stdout.decode().splitlines()
    new = [s[3:] for s in status if s.startswith("??")]
    assert not new, (
        "the docs' commands left files in the repository (ignore them in .gitignore or write them "
        "to a temporary folder):\n" + "\n".join(new)
    )
    from wlgen.tools import plot

    changed = []
    for s in status:
        rel = s[3:]
        if rel.startswith("docs/images/") and rel.endswith(".svg") and s[:2].strip() == "M":
            before = git(copy, "show", f"HEAD:{rel}").stdout
            diff = plot.svg_differences(before, (copy / rel).read_bytes())
            if not diff:
                continue  # the same picture, written by another matplotlib or with other last digits
            changed.append(f"{rel}: " + "; ".join(diff[:3]))
        else:
            changed.append(s)
    assert not changed, "the docs' commands changed committed files (commit what they write):\n" + "\n".join(changed)
