"""Every compile-time option of the C, listed in the commented block at the top of csrc/wl_common.h, built
with the strict flags and tested: the library and a vehicle with tests/c/test_api.c, and the planner's own
C test (tests/c/test_plan2arc.c, which checks the work bounds in a WL_P2A_STATS build)."""

import re
import shutil
import subprocess

import pytest

from conftest import ROOT, VEHICLES
from wlgen.codegen import cbuild

CSRC = ROOT / "csrc"
GENERATED = ROOT / "generated"
CC = "gcc" if shutil.which("gcc") else "clang"


def _endpoints(name):
    hdr = (GENERATED / name / f"{name}.h").read_text()
    return int(re.search(rf"#define {name.upper()}_P2A_N_ENDPOINTS (\d+)", hdr).group(1))


CAP = max(_endpoints(n) for n in VEHICLES)
#: option -> the defines of its build (each option alone, beside the default build).
CONFIGS = {
    "default": [],
    "WL_DOUBLE": ["-DWL_DOUBLE"],
    "WL_P2A_ENDPOINT_CAP": [f"-DWL_P2A_ENDPOINT_CAP={CAP}"],
    "WL_P2A_STATS": ["-DWL_P2A_STATS"],
}


def _block_options():
    text = (CSRC / "wl_common.h").read_text()
    block = text[: text.index("#ifndef WL_COMMON_H")]
    return set(re.findall(r"^ \*   (WL_\w+)\s", block, flags=re.M))


def test_every_option_is_in_the_block_and_built_here():
    """The block names every macro the C tests with #ifdef/#ifndef/defined() that the C does not define itself
    (include guards and the compiler's own aside), and this file builds each."""
    tested, defined = set(), set()
    for p in [*CSRC.glob("*.[ch]"), *(ROOT / "templates").glob("*.jinja")]:
        text = p.read_text()
        tested |= set(re.findall(r"#\s*if(?:n?def)?\s+(?:!?\s*defined\s*\(?\s*)?(WL_\w+)", text))
        tested |= set(re.findall(r"defined\s*\(\s*(WL_\w+)\s*\)", text))
        defined |= set(re.findall(r"#\s*define\s+(WL_\w+)", text))
    options = {m for m in tested if not m.endswith("_H")} - (defined - {"WL_P2A_ENDPOINT_CAP"})
    assert options == _block_options() == set(CONFIGS) - {"default"}, (options, _block_options())


@pytest.mark.parametrize("option", sorted(CONFIGS))
def test_option_builds_strictly_and_passes(option, tmp_path):
    flags = [*cbuild.STRICT, *CONFIGS[option]]
    src = GENERATED / "rocky8"
    for c_file in cbuild.sources(src):  # the library and the vehicle as firmware builds them
        r = subprocess.run(
            [CC, *flags, "-O2", *cbuild.includes(src), "-c", str(c_file), "-o", str(tmp_path / (c_file.stem + ".o"))],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, (c_file.name, r.stderr)
    exe = tmp_path / "api"
    r = subprocess.run(
        [
            CC,
            *[f for f in flags if f != "-Wmissing-prototypes"],
            "-O1",
            "-DVEH=rocky8",
            "-DVEH_U=ROCKY8",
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
    r = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stdout + r.stderr
    exe = tmp_path / "p2a"
    r = subprocess.run(
        [
            CC,
            "-std=c99",
            "-O1",
            *CONFIGS[option],
            f"-I{CSRC}",
            str(ROOT / "tests" / "c" / "test_plan2arc.c"),
            *map(str, sorted(CSRC.glob("*.c"))),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    r = subprocess.run(
        [str(exe), "0.0", "2000", "-inf", "-2.0", "2.0", "inf"], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0 and r.stdout.startswith("ok"), r.stdout + r.stderr


def test_a_vehicle_over_the_endpoint_cap_does_not_build(tmp_path):
    """WL_P2A_ENDPOINT_CAP below a vehicle's endpoint count stops its build (#error in the vehicle header)."""
    name = max(VEHICLES, key=_endpoints)
    src = GENERATED / name
    r = subprocess.run(
        [
            CC,
            *cbuild.STRICT,
            f"-DWL_P2A_ENDPOINT_CAP={_endpoints(name) - 1}",
            *cbuild.includes(src),
            "-c",
            str(src / f"{name}.c"),
            "-o",
            str(tmp_path / "x.o"),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode != 0 and "#error" in r.stderr, r.stderr
