"""The package as a user installs it: `python3 -m build` makes an sdist and a wheel of the checkout that pass
`twine check --strict`, under the distribution name wlgen-rover (`wlgen` on PyPI is an unrelated project); the
wheel holds the C library, the templates, the CMake and Make kit and the firmware-target files, and its metadata
the licence (License-Expression). Installed into a clean virtual environment (not editable, no checkout on the
path) and run from a folder outside the checkout, it generates the same C as the checkout, a CMake project builds
a vehicle through `wlgen --cmake-dir` (include, and find_package from an environment without the venv on PATH),
and `wlgen verify --target host` passes.

The install downloads wlgen's dependencies (casadi, numpy, jinja2, pyyaml) from PyPI, or takes them from pip's
cache. Missing CMake, Ninja or a C compiler skip the build part on a developer machine and fail it under CI=true."""

import filecmp
import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile

import pytest

from conftest import ROOT, ROVER_MAIN, need_tools
from wlgen import licence

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None

NAME = "wlgen-rover"
#: Files of the checkout a wheel must carry, as (folder in the checkout, suffixes, folder in the wheel).
SHIPPED = [
    ("csrc", (".c", ".h"), "wlgen/csrc"),
    ("templates", (".jinja",), "wlgen/templates"),
    ("cmake", (".cmake", ".mk"), "wlgen/cmake"),
    ("targets", (".c", ".h", ".ld", ".py"), "wlgen/targets"),
]

#: As docs/integration.md shows it: the kit found through the installed command, no path into a checkout.
CMAKELISTS = """cmake_minimum_required(VERSION 3.16)
project(installed_kit C)
execute_process(COMMAND wlgen --cmake-dir OUTPUT_VARIABLE WLGEN_CMAKE_DIR OUTPUT_STRIP_TRAILING_WHITESPACE
                COMMAND_ERROR_IS_FATAL ANY)
include(${WLGEN_CMAKE_DIR}/wlgen.cmake)
wlgen_generate(TARGET rover_kinematics VEHICLES rover.yaml)
add_executable(app main.c)
target_link_libraries(app PRIVATE rover_kinematics)
"""


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, **kw)


def tracked(folder, suffixes):
    """The checkout's files of folder with these suffixes (as git lists them, or as they are on disk)."""
    r = run(["git", "ls-files", folder], cwd=ROOT) if shutil.which("git") else None
    names = (
        r.stdout.split()
        if r is not None and r.returncode == 0 and r.stdout
        else [f"{folder}/{p.name}" for p in (ROOT / folder).iterdir()]
    )
    return sorted(os.path.basename(n) for n in names if n.endswith(suffixes))


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    """(sdist, wheel) that `python3 -m build` makes of a copy of the checkout (its tracked files and new ones not
    ignored; a copy, so no build/ or *.egg-info lands in the checkout). No build isolation: the setuptools of this
    environment (the test extra's, >=77) builds, so the test needs no download of it."""
    base = tmp_path_factory.mktemp("package")
    src = base / "src"
    listed = (
        run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT)
        if shutil.which("git")
        else None
    )
    if listed is not None and listed.returncode == 0:
        for rel in filter(None, listed.stdout.split("\0")):
            if (ROOT / rel).is_file():
                (src / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(ROOT / rel, src / rel)
    else:
        shutil.copytree(
            ROOT,
            src,
            ignore=shutil.ignore_patterns(".git", "build", "*.egg-info", "__pycache__", ".pytest_cache", "dist"),
        )
    r = run([sys.executable, "-m", "build", "--no-isolation", "--outdir", str(base / "dist"), str(src)])
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    sdists, wheels = sorted((base / "dist").glob("*.tar.gz")), sorted((base / "dist").glob("*.whl"))
    assert len(sdists) == 1 and len(wheels) == 1, (sdists, wheels)
    return sdists[0], wheels[0]


def test_the_distribution_name_is_free_of_the_unrelated_wlgen():
    """`wlgen` on PyPI is a wordlist generator: the distribution is wlgen-rover, the package and command wlgen."""
    text = (ROOT / "pyproject.toml").read_text()
    assert re.search(r'^name = "wlgen-rover"$', text, re.M), "pyproject's name"
    assert "wordlist generator" in text  # the reason, in a comment
    if tomllib is not None:
        project = tomllib.loads(text)["project"]
        assert project["name"] == NAME and project["scripts"] == {"wlgen": "wlgen.cli:main"}


def test_sdist_and_wheel_pass_twine_check(dist):
    sdist, wheel = dist
    assert sdist.name == "wlgen_rover-0.1.0.tar.gz" and wheel.name == "wlgen_rover-0.1.0-py3-none-any.whl"
    r = run([sys.executable, "-m", "twine", "check", "--strict", str(sdist), str(wheel)])
    assert r.returncode == 0 and r.stdout.count("PASSED") == 2, r.stdout + r.stderr


def test_the_wheel_holds_the_library_the_templates_the_kit_and_the_licence(dist):
    sdist, wheel = dist
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        meta = z.read("wlgen_rover-0.1.0.dist-info/METADATA").decode()
        entry_points = z.read("wlgen_rover-0.1.0.dist-info/entry_points.txt").decode()
        shipped_licence = z.read("wlgen_rover-0.1.0.dist-info/licenses/LICENSE").decode()
    for folder, suffixes, inside in SHIPPED:
        files = tracked(folder, suffixes)
        assert files, folder
        missing = [f for f in files if f"{inside}/{f}" not in names]
        assert not missing, (folder, missing)
    assert {
        "wlgen/cmake/wlgen.cmake",
        "wlgen/cmake/arm-none-eabi.cmake",
        "wlgen/cmake/wlgen.mk",
        "wlgen/cmake/wlgenConfig.cmake",
        "wlgen/cmake/wlgenConfigVersion.cmake",
        "wlgen/csrc/wl_abi.h",
        "wlgen/csrc/wl_maps.h",
        "wlgen/templates/macros.jinja",
        "wlgen/targets/mps2_an386.ld",
        "wlgen/cli.py",
        "wlgen/licence.py",
    } <= names
    assert not any(n.startswith(("tests/", "vehicles/", "generated/", "docs/")) for n in names)
    headers = dict(line.split(": ", 1) for line in meta.split("\n\n", 1)[0].splitlines() if ": " in line)
    assert headers["Name"] == NAME and headers["License-Expression"] == licence.SPDX, headers
    assert headers["License-File"] == "LICENSE" and "License" not in headers  # PEP 639: the expression only
    assert shipped_licence == (ROOT / "LICENSE").read_text()
    assert re.search(r"^wlgen = wlgen\.cli:main$", entry_points, re.M), entry_points
    with tarfile.open(sdist) as t:
        members = set(t.getnames())
        pkg_info = t.extractfile("wlgen_rover-0.1.0/PKG-INFO").read().decode()
    assert {
        "wlgen_rover-0.1.0/LICENSE",
        "wlgen_rover-0.1.0/README.md",
        "wlgen_rover-0.1.0/pyproject.toml",
        "wlgen_rover-0.1.0/csrc/wl_runtime.c",
        "wlgen_rover-0.1.0/templates/vehicle.c.jinja",
        "wlgen_rover-0.1.0/cmake/wlgen.cmake",
    } <= members
    assert f"\nLicense-Expression: {licence.SPDX}\n" in pkg_info


@pytest.fixture(scope="module")
def venv(dist, tmp_path_factory):
    """A virtual environment with the wheel installed as a user does (pip, not editable, its dependencies from
    the index), and the environment an activated venv gives a shell: its bin/ first, VIRTUAL_ENV, no PYTHONPATH."""
    root = tmp_path_factory.mktemp("venv") / "env"
    r = run([sys.executable, "-m", "venv", str(root)])
    assert r.returncode == 0, r.stderr
    py = root / "bin" / "python"
    r = run([str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check", str(dist[1])])
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP")}
    env.update(PATH=f"{root / 'bin'}{os.pathsep}{os.environ.get('PATH', '')}", VIRTUAL_ENV=str(root))
    return root, env


def test_the_installed_wheel_generates_builds_through_the_kit_and_verifies(venv, tmp_path):
    root, env = venv
    work = tmp_path / "work"
    (work / "vehicles").mkdir(parents=True)
    shutil.copy(ROOT / "vehicles" / "diff2.yaml", work / "vehicles")
    # The wlgen that runs is the venv's copy, with no checkout on its path.
    r = run(
        ["python", "-c", "import json, sys, wlgen; print(json.dumps([wlgen.__file__, sys.path]))"], cwd=work, env=env
    )
    assert r.returncode == 0, r.stderr
    where, path = __import__("json").loads(r.stdout)
    assert where.startswith(str(root)) and not any(p and os.path.realpath(p) == str(ROOT) for p in path), r.stdout
    assert shutil.which("wlgen", path=env["PATH"]) == str(root / "bin" / "wlgen")
    r = run(["wlgen", "--version"], cwd=work, env=env)
    assert (r.returncode, r.stdout) == (0, "wlgen 0.1.0\n"), r.stderr

    # generate: what the checkout generates from the same file, byte for byte.
    r = run(["wlgen", "generate", "vehicles/diff2.yaml", "-o", "out"], cwd=work, env=env)
    assert r.returncode == 0, r.stderr
    ref = tmp_path / "ref"
    shutil.copytree(work / "vehicles", ref / "vehicles")
    r = run(
        [sys.executable, "-m", "wlgen.cli", "generate", "vehicles/diff2.yaml", "-o", "out"],
        cwd=ref,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert r.returncode == 0, r.stderr
    produced = sorted(str(p.relative_to(work / "out")) for p in (work / "out").rglob("*") if p.is_file())
    assert produced == sorted(str(p.relative_to(ref / "out")) for p in (ref / "out").rglob("*") if p.is_file())
    assert "wl/wl_runtime.c" in produced and "diff2/diff2.c" in produced
    assert all(filecmp.cmp(work / "out" / rel, ref / "out" / rel, shallow=False) for rel in produced)

    # verify --target host, on the folder it generated.
    r = run(
        ["wlgen", "verify", "vehicles/diff2.yaml", "--generated", "out", "--target", "host", "--commands", "200"],
        cwd=work,
        env=env,
    )
    assert r.returncode == 0 and "all checks passed" in r.stdout, r.stdout + r.stderr
    assert re.search(r"^  ok   fresh$", r.stdout, re.M) and re.search(r"^  ok   agree double:", r.stdout, re.M)

    # The CMake kit of the installed package, found through `wlgen --cmake-dir`.
    r = run(["wlgen", "--cmake-dir"], cwd=work, env=env)
    assert r.returncode == 0 and r.stdout.strip().startswith(str(root)), r.stdout + r.stderr
    need_tools(["cmake", "ninja", "cc"], "the CMake kit")
    proj, build = work / "proj", work / "build"
    proj.mkdir()
    text = (ROOT / "vehicles" / "diff2.yaml").read_text()
    (proj / "rover.yaml").write_text(re.sub(r"^name: .*$", "name: rover", text, flags=re.M))
    (proj / "main.c").write_text(ROVER_MAIN)
    (proj / "CMakeLists.txt").write_text(CMAKELISTS)
    r = run(["cmake", "-S", str(proj), "-B", str(build), "-G", "Ninja"], cwd=work, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    # The kit runs the wlgen of the environment it is installed in (found from its own path).
    ninja = (build / "build.ninja").read_text()
    assert f"{root / 'bin' / 'wlgen'} generate --prune" in ninja, [ln for ln in ninja.splitlines() if "generate" in ln]
    r = run(["cmake", "--build", str(build)], cwd=work, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (build / "rover_kinematics" / "wl" / "wl_runtime.c").read_text().startswith(licence.SPDX_LINE)
    r = run([str(build / "app")])
    assert r.returncode == 0 and r.stdout.startswith("real=4 status=0 "), r.stdout
    assert 0.0 < float(r.stdout.split("speed0=")[1]) <= 0.5  # forward, at most the commanded 0.5 m/s


#: As docs/integration.md shows it: the kit as a CMake package, CMAKE_PREFIX_PATH naming `wlgen --cmake-dir`.
FIND_PACKAGE = """cmake_minimum_required(VERSION 3.16)
project(installed_package C)
find_package(wlgen 0.1 CONFIG REQUIRED)
wlgen_generate(TARGET rover_kinematics VEHICLES rover.yaml)
add_executable(app main.c)
target_link_libraries(app PRIVATE rover_kinematics)
"""


def test_find_package_of_the_installed_wheel_needs_no_active_venv(venv, tmp_path):
    """find_package(wlgen CONFIG REQUIRED) with CMAKE_PREFIX_PATH = the installed `wlgen --cmake-dir`, configured
    and built from an environment without the venv (an IDE: PATH without it and without any Python that could run
    wlgen): the kit runs the venv's wlgen, located from its own path."""
    from test_integrations import stripped_env

    root, env = venv
    need_tools(["cmake", "ninja", "cc"], "the CMake package")
    r = run(["wlgen", "--cmake-dir"], cwd=tmp_path, env=env)
    kit = r.stdout.strip()
    assert r.returncode == 0 and kit.startswith(str(root)) and os.path.isfile(os.path.join(kit, "wlgenConfig.cmake"))
    proj, build = tmp_path / "proj", tmp_path / "build"
    proj.mkdir()
    text = (ROOT / "vehicles" / "diff2.yaml").read_text()
    (proj / "rover.yaml").write_text(re.sub(r"^name: .*$", "name: rover", text, flags=re.M))
    (proj / "main.c").write_text(ROVER_MAIN)
    (proj / "CMakeLists.txt").write_text(FIND_PACKAGE)
    bare = stripped_env(tmp_path / "tools")
    assert shutil.which("wlgen", path=bare["PATH"]) is None
    tools = [f"-DCMAKE_MAKE_PROGRAM={shutil.which('ninja')}", f"-DCMAKE_C_COMPILER={shutil.which('cc')}"]
    cmake = shutil.which("cmake")
    r = run([cmake, "-S", str(proj), "-B", str(build), "-G", "Ninja", f"-DCMAKE_PREFIX_PATH={kit}", *tools], env=bare)
    assert r.returncode == 0, r.stdout + r.stderr
    r = run([cmake, "--build", str(build)], env=bare)
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"{root / 'bin' / 'wlgen'} generate --prune" in (build / "build.ninja").read_text()
    r = run([str(build / "app")])
    assert r.returncode == 0 and r.stdout.startswith("real=4 status=0 "), r.stdout


@pytest.mark.parametrize("form", ["path", "git URL"])
def test_the_other_documented_install_forms_work(dist, tmp_path, form):
    """docs/ci.md's other ways in: `pip install path/to/wlgen` (a checkout) and `pip install 'git+URL@TAG'` (its
    repository), each into a fresh venv (the dependencies from this environment, so no second download of CasADi):
    the installed command runs from outside the checkout and generates what the checkout generates."""
    src = dist[0].parent.parent / "src"  # the copy of the checkout the dist fixture built from
    target = str(src)
    if form == "git URL":
        need_tools(["git"], "installing from a git URL")
        repo = tmp_path / "repo"
        shutil.copytree(src, repo, ignore=shutil.ignore_patterns("build", "*.egg-info", "dist", "__pycache__"))
        for args in (
            ["init", "-q"],
            ["add", "-A"],
            ["-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c"],
            ["tag", "v0.1.0"],
        ):
            assert run(["git", *args], cwd=repo).returncode == 0
        target = f"git+file://{repo}@v0.1.0"
    root = tmp_path / "env"
    assert run([sys.executable, "-m", "venv", "--system-site-packages", str(root)]).returncode == 0
    r = run([str(root / "bin" / "python"), "-m", "pip", "install", "-q", "--disable-pip-version-check", target])
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    work = tmp_path / "work"
    (work / "vehicles").mkdir(parents=True)
    shutil.copy(ROOT / "vehicles" / "car4.yaml", work / "vehicles")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    r = run([str(root / "bin" / "wlgen"), "generate", "vehicles/car4.yaml", "-o", "out"], cwd=work, env=env)
    assert r.returncode == 0, r.stderr
    r = run([str(root / "bin" / "python"), "-c", "import wlgen; print(wlgen.__file__)"], cwd=work, env=env)
    assert str(root) in r.stdout, r.stdout  # the installed copy, not the checkout
    assert (work / "out" / "car4" / "car4.c").read_text() == (ROOT / "generated" / "car4" / "car4.c").read_text()
