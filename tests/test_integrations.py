"""Build integrations as firmware ecosystems expect them (issue 21 point 6), each built here:

* the CMake kit as a package: `find_package(wlgen CONFIG REQUIRED)` with `wlgen --cmake-dir` on CMAKE_PREFIX_PATH,
  from a checkout; with a PATH that holds no wlgen and no Python that can run it, one configure message naming
  WLGEN_EXECUTABLE, and WLGEN_EXECUTABLE set, a build (the installed wheel: tests/test_package.py);
* the repository through FetchContent (its top-level CMakeLists.txt), from a local git clone;
* a PlatformIO library: the library.json generate writes beside the C, packed by `pio pkg pack`;
* the pre-commit hook `wlgen-check` (.pre-commit-hooks.yaml), run by pre-commit in a repository of its own:
  it passes on a fresh generated folder and fails, naming the stale file, after the vehicle file changed.

A missing tool skips its test on a developer machine and fails it under CI=true."""

import json
import os
import re
import shutil
import subprocess
import sys
import tarfile

import pytest

from conftest import ROOT, ROVER_MAIN, need_tools

PROJECT = """cmake_minimum_required(VERSION 3.16)
project(integration C)
{find}
wlgen_generate(TARGET rover_kinematics VEHICLES rover.yaml)
add_executable(app main.c)
target_link_libraries(app PRIVATE rover_kinematics)
"""


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=900, **kw)


def rover(path, diameter="0.3"):
    text = (ROOT / "vehicles" / "car4.yaml").read_text()
    text = re.sub(r"^name: .*$", "name: rover", text, flags=re.M)
    text = re.sub(r"^wheel_diameter: .*$", f"wheel_diameter: {diameter}", text, flags=re.M)
    path.write_text(text)


def project(folder, find):
    folder.mkdir(parents=True, exist_ok=True)
    rover(folder / "rover.yaml")
    (folder / "main.c").write_text(ROVER_MAIN)
    (folder / "CMakeLists.txt").write_text(PROJECT.format(find=find))


def _runs_wlgen(python):
    """Can this interpreter run wlgen (its dependencies importable) without this checkout on its path?"""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    try:
        r = subprocess.run([python, "-c", "import casadi, jinja2"], capture_output=True, env=env, timeout=60)
    except OSError:
        return False
    return r.returncode == 0


def stripped_env(tools_dir):
    """The environment of a shell or IDE without the venv: no PYTHONPATH, VIRTUAL_ENV or pyenv selection, and a
    PATH on which no wlgen and no Python that could run one is found. A PATH folder holding either (a venv's
    bin/, /usr/bin when wlgen's dependencies are installed system-wide) is replaced by links, in tools_dir
    (created), to its other programs, so the compilers and build tools stay."""
    keep, links = [], []
    for d in os.environ.get("PATH", "").split(os.pathsep):
        if not d or not os.path.isdir(d):
            continue
        risky = os.path.exists(os.path.join(d, "wlgen")) or any(
            os.path.exists(os.path.join(d, py)) and _runs_wlgen(os.path.join(d, py)) for py in ("python3", "python")
        )
        if os.path.realpath(d) == os.path.realpath(os.path.dirname(sys.executable)):
            risky = True
        if not risky:
            keep.append(d)
            continue
        links.append(d)
    os.makedirs(tools_dir, exist_ok=True)
    for d in links:
        for name in sorted(os.listdir(d)):
            src, dst = os.path.join(d, name), os.path.join(tools_dir, name)
            if name.startswith(("python", "wlgen", "pip")) or os.path.lexists(dst):
                continue
            if os.path.isfile(src) and os.access(src, os.X_OK):
                os.symlink(src, dst)
    env = {
        k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYENV_VERSION", "CONDA_PREFIX")
    }
    env["PATH"] = os.pathsep.join([str(tools_dir), *keep])
    return env


def wlgen_shim(folder):
    """A `wlgen` program running this checkout with this interpreter (what a user's venv/bin/wlgen is)."""
    folder.mkdir(parents=True, exist_ok=True)
    shim = folder / "wlgen"
    shim.write_text(f'#!/bin/sh\nPYTHONPATH="{ROOT}" exec "{sys.executable}" -m wlgen.cli "$@"\n')
    shim.chmod(0o755)
    return shim


@pytest.fixture(scope="module")
def repo(tmp_path_factory):
    """A git repository of the working tree (its tracked files and new ones not ignored), committed and tagged
    v0.1.0: what a user clones (FetchContent, pre-commit)."""
    need_tools(["git"], "a git clone of wlgen")
    path = tmp_path_factory.mktemp("repo") / "wlgen"
    listed = run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT)
    assert listed.returncode == 0, listed.stderr
    for rel in filter(None, listed.stdout.split("\0")):
        if (ROOT / rel).is_file():
            (path / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, path / rel)
    for args in (
        ["init", "-q"],
        ["add", "-A"],
        ["-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "wlgen"],
        ["tag", "v0.1.0"],
    ):
        r = run(["git", *args], cwd=path)
        assert r.returncode == 0, r.stderr
    return path, run(["git", "rev-parse", "HEAD"], cwd=path).stdout.strip()


def test_find_package_from_a_checkout(tmp_path):
    """CMAKE_PREFIX_PATH = `wlgen --cmake-dir`: find_package(wlgen CONFIG REQUIRED) gives wlgen_generate and the
    version; a version newer than this one is refused."""
    need_tools(["cmake", "ninja", "cc"], "the CMake package")
    kit = run([sys.executable, "-m", "wlgen.cli", "--cmake-dir"], env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert kit.returncode == 0 and kit.stdout.strip() == str(ROOT / "cmake"), kit.stdout + kit.stderr
    src, build = tmp_path / "proj", tmp_path / "build"
    project(src, 'find_package(wlgen 0.1 CONFIG REQUIRED)\nmessage(STATUS "found wlgen ${wlgen_VERSION}")')
    args = ["-G", "Ninja", f"-DCMAKE_PREFIX_PATH={kit.stdout.strip()}", f"-DWLGEN_PYTHON={sys.executable}"]
    r = run(["cmake", "-S", str(src), "-B", str(build), *args])
    assert r.returncode == 0, r.stdout + r.stderr
    from wlgen import __version__

    assert f"found wlgen {__version__}" in r.stdout, r.stdout
    r = run(["cmake", "--build", str(build)])
    assert r.returncode == 0, r.stdout + r.stderr
    out = run([str(build / "app")]).stdout
    assert out.startswith("real=4 status=0 "), out
    (src / "CMakeLists.txt").write_text(PROJECT.format(find="find_package(wlgen 99.0 CONFIG REQUIRED)"))
    r = run(["cmake", "-S", str(src), "-B", str(tmp_path / "b99"), *args])
    assert r.returncode != 0 and "99.0" in r.stderr and __version__ in r.stderr, r.stderr


def test_find_package_without_the_venv_names_wlgen_executable(tmp_path):
    """From an IDE (no venv on PATH, no Python with wlgen's dependencies): configuring stops with one message
    that names WLGEN_EXECUTABLE; with it set, the project builds."""
    need_tools(["cmake", "ninja", "cc"], "the CMake package")
    env = stripped_env(tmp_path / "tools")
    cmake, ninja, cc = (shutil.which(t) for t in ("cmake", "ninja", "cc"))
    src = tmp_path / "proj"
    project(src, "find_package(wlgen CONFIG REQUIRED)")
    base = [cmake, "-S", str(src), "-G", "Ninja", f"-DCMAKE_MAKE_PROGRAM={ninja}", f"-DCMAKE_C_COMPILER={cc}"]
    base.append(f"-DCMAKE_PREFIX_PATH={ROOT / 'cmake'}")
    r = run([*base, "-B", str(tmp_path / "b1")], env=env, cwd=tmp_path)
    text = " ".join((r.stdout + r.stderr).split())
    assert r.returncode != 0, text
    assert text.count("CMake Error") == 1 and "set WLGEN_EXECUTABLE to the wlgen program" in text, text
    assert "include could not find" not in text and "Traceback" not in text, text
    # WLGEN_EXECUTABLE naming something that is not wlgen: the same one message, naming what was tried.
    r = run([*base, "-B", str(tmp_path / "b0"), f"-DWLGEN_EXECUTABLE={tmp_path / 'nowhere' / 'wlgen'}"], env=env)
    text = " ".join((r.stdout + r.stderr).split())
    assert r.returncode != 0 and text.count("CMake Error") == 1 and "set WLGEN_EXECUTABLE" in text, text
    assert str(tmp_path / "nowhere" / "wlgen") in text, text
    shim = wlgen_shim(tmp_path / "venv" / "bin")
    r = run([*base, "-B", str(tmp_path / "b2"), f"-DWLGEN_EXECUTABLE={shim}"], env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    r = run([cmake, "--build", str(tmp_path / "b2")], env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert run([str(tmp_path / "b2" / "app")]).stdout.startswith("real=4 status=0 ")


def test_fetchcontent_from_a_git_clone(tmp_path, repo):
    """FetchContent_Declare(wlgen GIT_REPOSITORY ... GIT_TAG ...) + FetchContent_MakeAvailable(wlgen): the
    repository's top-level CMakeLists.txt gives wlgen_generate and builds nothing itself."""
    need_tools(["cmake", "ninja", "cc", "git"], "FetchContent")
    path, _ = repo
    src, build = tmp_path / "proj", tmp_path / "build"
    project(
        src,
        "include(FetchContent)\n"
        f"FetchContent_Declare(wlgen GIT_REPOSITORY file://{path} GIT_TAG v0.1.0)\n"
        "FetchContent_MakeAvailable(wlgen)",
    )
    r = run(["cmake", "-S", str(src), "-B", str(build), "-G", "Ninja", f"-DWLGEN_PYTHON={sys.executable}"])
    assert r.returncode == 0, r.stdout + r.stderr
    fetched = build / "_deps" / "wlgen-src"
    assert (fetched / "cmake" / "wlgen.cmake").is_file()
    r = run(["cmake", "--build", str(build)])
    assert r.returncode == 0, r.stdout + r.stderr
    assert run([str(build / "app")]).stdout.startswith("real=4 status=0 ")
    # The wlgen that ran is the fetched one.
    assert f"PYTHONPATH={fetched} " in (build / "build.ninja").read_text()
    # Nothing of its own is built: the project's targets only.
    targets = run(["cmake", "--build", str(build), "--target", "help"]).stdout
    assert "rover_kinematics" in targets and not re.search(r"^wlgen\b", targets, re.M), targets


def _pio_pack(folder, dest):
    """`pio pkg pack folder` in dest. PlatformIO validates the licence against the SPDX list it downloads from
    GitHub; offline, the same command runs with that list given (MIT only), so the rest is still checked."""
    r = run(["pio", "pkg", "pack", str(folder)], cwd=dest)
    if r.returncode != 0 and "Could not load SPDX licenses" in r.stdout + r.stderr:
        code = (
            "import sys\nimport platformio.package.manifest.schema as s\n"
            "s.ManifestSchema.load_spdx_licenses = staticmethod(lambda: {'licenses': [{'licenseId': 'MIT'}]})\n"
            "from platformio.__main__ import main\nsys.argv = ['pio', 'pkg', 'pack', sys.argv[1]]\nsys.exit(main())\n"
        )
        pio = shutil.which("pio")
        python = sys.executable
        with open(pio, "rb") as fh:
            first = fh.readline().decode(errors="replace")
        if first.startswith("#!") and "python" in first:
            python = first[2:].strip().split()[0]
        r = run([python, "-c", code, str(folder)], cwd=dest)
    return r


def test_the_generated_folder_is_a_platformio_library(tmp_path):
    need_tools(["pio"], "PlatformIO")
    out = tmp_path / "gen"
    vehicles = [str(ROOT / "vehicles" / f"{n}.yaml") for n in ("rocky8", "car4")]
    r = run(
        [sys.executable, "-m", "wlgen.cli", "generate", *vehicles, "-o", str(out)],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert r.returncode == 0, r.stderr
    text = (out / "library.json").read_text()
    manifest = json.loads(text)
    assert text == json.dumps(manifest, indent=2, sort_keys=True) + "\n"  # sorted keys, a fixed indent
    assert manifest["name"] and manifest["license"] == "MIT" and manifest["version"]
    assert manifest["frameworks"] == "*" and manifest["platforms"] == "*"
    plain = ["-DWL_NO_OWN_RANGES", "-DWL_NO_STEER_OFFSETS"]  # neither vehicle has its own ranges or offsets
    assert manifest["build"] == {"srcDir": ".", "includeDir": "wl", "flags": ["-Iwl", "-Icar4", "-Irocky8", *plain]}
    listed = run(
        [sys.executable, "-m", "wlgen.cli", "generate", "--list-outputs", *vehicles, "-o", str(out)],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    ).stdout.split()
    assert str(out / "library.json") in listed
    dest = tmp_path / "packed"
    dest.mkdir()
    r = _pio_pack(out, dest)
    assert r.returncode == 0, r.stdout + r.stderr
    (tarball,) = dest.glob("*.tar.gz")
    with tarfile.open(tarball) as t:
        names = set(t.getnames())
    expected = {str(p.relative_to(out)) for p in out.rglob("*") if p.is_file() and p.suffix in (".c", ".h")}
    assert len(expected) > 10 and expected | {"library.json"} <= names, sorted(names)


def test_the_pre_commit_hook_fails_on_a_stale_folder(tmp_path, repo):
    need_tools(["pre-commit", "git"], "pre-commit")
    path, _ = repo
    fw = tmp_path / "firmware"
    (fw / "vehicles").mkdir(parents=True)
    rover(fw / "vehicles" / "rover.yaml")
    r = run(
        [sys.executable, "-m", "wlgen.cli", "generate", "vehicles/rover.yaml", "-o", "generated"],
        cwd=fw,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert r.returncode == 0, r.stderr
    # docs/integration.md's configuration as pasted, its repository this checkout's clone (tagged v0.1.0).
    doc = (ROOT / "docs" / "integration.md").read_text()
    (config,) = [b for b in re.findall(r"```yaml\n(.*?)```", doc, re.S) if "id: wlgen-check" in b]
    assert "https://URL/wlgen" in config and "rev: v0.1.0" in config, config
    (fw / ".pre-commit-config.yaml").write_text(config.replace("https://URL/wlgen", str(path)))
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t"]
    for args in (["init", "-q"], ["add", "-A"], ["commit", "-qm", "firmware", "--no-verify"]):
        assert run([*git, *args], cwd=fw).returncode == 0
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "CI", "VIRTUAL_ENV")}
    env["PRE_COMMIT_HOME"] = str(tmp_path / "pre-commit-home")
    r = run(["pre-commit", "run", "--all-files"], cwd=fw, env=env)
    assert r.returncode == 0 and "wlgen generate --check" in r.stdout and "Passed" in r.stdout, r.stdout + r.stderr
    rover(fw / "vehicles" / "rover.yaml", diameter="0.4")
    assert run([*git, "add", "-A"], cwd=fw).returncode == 0
    r = run(["pre-commit", "run"], cwd=fw, env=env)  # the staged files, as a commit runs it
    assert r.returncode != 0 and "Failed" in r.stdout, r.stdout + r.stderr
    assert "generated: stale: rover/rover.h" in r.stdout, r.stdout
    # Installed as the repository's hook, it refuses the commit; the regenerated folder passes.
    assert run(["pre-commit", "install"], cwd=fw, env=env).returncode == 0
    r = run([*git, "commit", "-qm", "wider wheels"], cwd=fw, env=env)
    assert r.returncode != 0 and "generated: stale: rover/rover.h" in r.stdout + r.stderr, r.stdout + r.stderr
    r = run(
        [sys.executable, "-m", "wlgen.cli", "generate", "vehicles/rover.yaml", "-o", "generated"],
        cwd=fw,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert r.returncode == 0, r.stderr
    assert run([*git, "add", "-A"], cwd=fw).returncode == 0
    r = run([*git, "commit", "-qm", "wider wheels"], cwd=fw, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
