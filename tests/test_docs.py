"""The documentation cannot rot: every ```sh block of README.md and docs/*.md runs, on a fresh copy of the
checkout, with `wlgen` resolving to this checkout; docs/c-api.md names every public function and type of the C
headers; the README's links lead somewhere.

A block directly under a `<!-- no-test -->` line is not run (it needs hardware or a cross toolchain, installs
from PyPI, or takes longer than about 20 s). The set-up command's `python3 -m pip install -e '.[test]' &&` is
left out: installing would change the environment that runs the tests, and the copy runs from source with
PYTHONPATH instead (`.ci/run` does the install itself, then runs the test command).
"""

import os
import re
import shutil
import subprocess

import pytest

from conftest import ROOT, checkout_env

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
NO_TEST = "<!-- no-test -->"
INSTALL = "python3 -m pip install -e '.[test]' && "
#: Documents other parts of the work write (linked from the README before they exist on every branch).
PENDING = {"docs/reliability.md", "docs/physics.md", "docs/performance.md"}


def sh_blocks(path):
    """(line, text) of every ```sh block not marked no-test."""
    lines = path.read_text(encoding="utf-8").split("\n")
    out, i = [], 0
    while i < len(lines):
        if lines[i].strip() == "```sh":
            j = i + 1
            while j < len(lines) and lines[j].strip() != "```":
                j += 1
            assert j < len(lines), f"{path.name}:{i + 1}: unclosed ```sh block"
            if not (i > 0 and lines[i - 1].strip() == NO_TEST):
                out.append((i + 1, "\n".join(lines[i + 1 : j])))
            i = j
        i += 1
    return out


BLOCKS = [(p, line, text) for p in DOCS for line, text in sh_blocks(p)]


@pytest.fixture(scope="module")
def checkout(tmp_path_factory):
    """A copy of the checkout's files (tracked, and new ones not ignored) and a bin folder with `wlgen` and
    `python3` running this interpreter on the copy."""
    base = tmp_path_factory.mktemp("docs")
    copy = base / "checkout"
    listed = (
        subprocess.run(
            ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT, capture_output=True
        )
        if shutil.which("git")
        else None
    )
    if listed is not None and listed.returncode == 0:
        for rel in filter(None, listed.stdout.decode().split("\0")):
            src = ROOT / rel
            if src.is_file():
                (copy / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, copy / rel)
    else:  # not a git checkout (an unpacked archive): the tree without caches and outputs
        shutil.copytree(ROOT, copy, ignore=shutil.ignore_patterns(".git", "__pycache__", "*.egg-info", "out"))
    return copy, checkout_env(copy, base / "bin")


def test_the_blocks_are_found():
    assert len(BLOCKS) >= 6 and any(p.name == "README.md" for p, _, _ in BLOCKS)
    assert (ROOT / "README.md").read_text().count(INSTALL) == 1, "the set-up command changed: update this test"


@pytest.mark.skipif(shutil.which("bash") is None, reason="no bash")
@pytest.mark.parametrize("path,line,text", BLOCKS, ids=[f"{p.name}:{ln}" for p, ln, _ in BLOCKS])
def test_every_shell_block_runs(path, line, text, checkout):
    copy, env = checkout
    script = text.replace(INSTALL, "")
    r = subprocess.run(
        ["bash", "-e", "-o", "pipefail", "-c", script], cwd=copy, env=env, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, f"{path.name}:{line}: exit {r.returncode}\n{r.stderr[-2000:]}"
    assert "Traceback" not in r.stderr, r.stderr


def test_the_setup_command_generates_the_example(checkout):
    copy, env = checkout
    ((line, text),) = [(ln, t) for ln, t in sh_blocks(ROOT / "README.md") if INSTALL in t]
    shutil.rmtree(copy / "out", ignore_errors=True)
    subprocess.run(
        ["bash", "-e", "-c", text.replace(INSTALL, "")], cwd=copy, env=env, check=True, capture_output=True, timeout=60
    )
    assert (copy / "out" / "rocky8" / "rocky8.h").is_file() and (copy / "out" / "wl" / "wl_runtime.c").is_file()


def test_the_test_command_is_what_ci_runs():
    readme = (ROOT / "README.md").read_text()
    assert "```sh\npython3 -m pytest -q\n```" in readme
    assert "python3 -m pytest -q" in (ROOT / ".ci" / "run").read_text()


def _declared(header_text):
    """Function names and typedef names a header declares (comments removed)."""
    code = re.sub(r"/\*.*?\*/", "", header_text, flags=re.S)
    code = re.sub(r"//[^\n]*", "", code)
    funcs = set(re.findall(r"^[A-Za-z_][\w \t\*]*?\b([a-z]\w*)\s*\([^;{]*\)\s*[;{]", code, re.M | re.S))
    funcs -= {"void", "if", "while", "for", "return", "sizeof", "switch", "defined"}
    types = (
        set(re.findall(r"}\s*(\w+_t)\s*;", code))
        | set(re.findall(r"typedef\s[^;{}()]*?\b(\w+_t)\s*;", code))
        | set(re.findall(r"typedef\s[^;]*?\(\s*\*\s*(\w+_t)\s*\)", code))
    )
    return funcs, types


def test_c_api_names_every_public_function_and_type():
    doc = (ROOT / "docs" / "c-api.md").read_text()
    headers = sorted((ROOT / "csrc").glob("*.h"))
    vehicles = [p for p in sorted((ROOT / "generated").iterdir()) if p.is_dir() and p.name != "wl"]
    missing, seen = [], 0
    for h in headers:
        funcs, types = _declared(h.read_text())
        for name in sorted(funcs | types):
            seen += 1
            if f"`{name}" not in doc and f" {name}" not in doc:
                missing.append(f"{h.name}: {name}")
    for v in vehicles:
        for h in sorted(v.glob("*.h")):
            funcs, types = _declared(h.read_text())
            for name in sorted(funcs | types):
                seen += 1
                generic = "<name>_" + name[len(v.name) + 1 :] if name.startswith(v.name + "_") else name
                if f"`{generic}" not in doc:
                    missing.append(f"{v.name}/{h.name}: {name} (as {generic})")
    assert seen >= 80, seen
    assert not missing, missing


def test_c_api_names_every_macro():
    """Every macro of wl_abi.h and wl_common.h, and every per-vehicle macro of a generated header (as <NAME>_...)."""
    doc = (ROOT / "docs" / "c-api.md").read_text()
    missing = []
    for h in (ROOT / "csrc" / "wl_abi.h", ROOT / "csrc" / "wl_common.h"):
        for name in set(re.findall(r"^#define (WL_\w+)", h.read_text(), re.M)) - {"WL_ABI_H", "WL_COMMON_H"}:
            if f"`{name}" not in doc:
                missing.append(name)
    for v in (p for p in (ROOT / "generated").iterdir() if p.is_dir() and p.name != "wl"):
        up = v.name.upper() + "_"
        for h in v.glob("*.h"):
            for name in set(re.findall(rf"^#define ({up}\w+)", h.read_text(), re.M)):
                generic = "<NAME>_" + name[len(up) :]
                if not name.endswith("_H") and f"`{generic}" not in doc:
                    missing.append(f"{name} (as {generic})")
    assert not missing, sorted(set(missing))


def test_every_status_code_and_state_is_documented():
    from wlgen import abi

    doc = (ROOT / "docs" / "c-api.md").read_text()
    for st in abi.Status:
        assert f"`WL_{st.name}`" in doc, st
    for s in abi.State:
        assert f"`WL_{s.name}`" in doc, s
    for e in abi.Event:
        assert f"`WL_EV_{e.name}`" in doc, e


def test_links_between_documents_resolve():
    bad = []
    for path in DOCS:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", path.read_text()):
            if "://" in target:
                continue
            resolved = (path.parent / target).resolve()
            rel = os.path.relpath(resolved, ROOT)
            if not resolved.exists() and rel not in PENDING:
                bad.append(f"{path.name}: {target}")
    assert not bad, bad


def _close(a, b):
    """A documented JSON value against the printed one: equal keys and strings, numbers as written (rounded)."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(map(_close, a, b))
    if isinstance(a, (int, float)) and not isinstance(a, bool):
        return isinstance(b, (int, float)) and abs(a - b) <= max(1e-12, 0.05 * abs(a))
    return a == b


OUTPUTS = [
    (p, ln, text.split("\n")[i], text.split("\n")[i + 1][2:])
    for p, ln, text in BLOCKS
    for i in range(len(text.split("\n")) - 1)
    if text.split("\n")[i + 1].startswith("# {") and not text.split("\n")[i].startswith("#")
]


@pytest.mark.skipif(shutil.which("bash") is None, reason="no bash")
@pytest.mark.parametrize("path,line,command,shown", OUTPUTS, ids=[f"{p.name}:{ln}" for p, ln, _, _ in OUTPUTS])
def test_documented_outputs_are_what_the_command_prints(path, line, command, shown, checkout):
    """A `# {...}` line under a command in a block is its output: the command prints that (numbers as rounded)."""
    import json

    copy, env = checkout
    r = subprocess.run(
        ["bash", "-e", "-o", "pipefail", "-c", command], cwd=copy, env=env, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stderr
    printed, documented = json.loads(r.stdout.splitlines()[0]), json.loads(shown)
    assert _close(documented, printed), (path.name, line, printed)


def test_documented_outputs_are_found():
    assert len(OUTPUTS) >= 2, OUTPUTS
