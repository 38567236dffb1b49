"""The C under value-changing float flags (issue 22, point 3; docs/runtime.md, "Compiler flags").

Accepted flag sets (the library and the vehicle built with them): -ffast-math -fno-finite-math-only,
-funsafe-math-optimizations, clang's -fno-honor-nans alone, at -O2 (and -Os); also clang's -fno-honor-infinities
alone, which no macro reveals (so it cannot be refused) and the docs call unsupported.  Under each, with gcc and
clang:

* tests/c/hal_limits.c: every set-point the runtime sends is finite and inside the vehicle's limits, also for
  a 1e-40 m arc, 1e-40 m/s commands and a command decaying through the subnormals (before the fix: speed and
  accel +inf, from |d|/top turned into |d| * (1/top)), and NaN arguments are refused (before: accepted under
  clang -fno-honor-nans, whose float compares let NaN through);
* the C tests tests/c/test_api.c and tests/c/test_plan2arc.c pass;
* the three libFuzzer harnesses (tests/fuzz/build.py --cflags) run clean over their committed corpus and a
  fixed number of fresh executions (before: the runtime harness aborted within a few hundred);
* on the emulated Cortex-M4F (QEMU mps2-an386), hal_limits.c at -O2 and -Os.

Refused (#error in wl_common.h): every set that defines __FINITE_MATH_ONLY__ (-ffast-math, -Ofast,
-ffinite-math-only, clang's -fno-honor-nans with -fno-honor-infinities).

The checking code (the C test mains, the fuzz harnesses' invariants) is built without the flags, so its own
tests are plain IEEE 754.  A missing toolchain skips its tests on a developer machine and fails them under CI.
"""

import functools
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, need, need_tools
from wlgen.codegen import cbuild

sys.path.insert(0, str(ROOT / "targets"))
sys.path.insert(0, str(ROOT / "tests" / "fuzz"))
import build as fuzz_build  # noqa: E402

import m4image  # noqa: E402

GENERATED = ROOT / "generated"
HARNESS = ROOT / "targets"
TESTS_C = ROOT / "tests" / "c"

#: (compiler, flags) the library accepts; each must keep every guard.
ACCEPTED = [
    ("gcc", "-O2 -ffast-math -fno-finite-math-only"),
    ("gcc", "-Os -ffast-math -fno-finite-math-only"),
    ("gcc", "-O2 -funsafe-math-optimizations"),
    ("clang", "-O2 -ffast-math -fno-finite-math-only"),
    ("clang", "-O2 -funsafe-math-optimizations"),
    ("clang", "-O2 -fno-honor-nans"),
    ("clang", "-O2 -fno-honor-infinities"),  # not refusable (no macro), not supported: tested all the same
]
#: (compiler, flags) the library refuses to build under (__FINITE_MATH_ONLY__).
REFUSED = [
    ("gcc", "-O2 -ffast-math"),
    ("gcc", "-Ofast"),
    ("gcc", "-O2 -ffinite-math-only"),
    ("clang", "-O2 -ffast-math"),
    ("clang", "-O2 -ffinite-math-only"),
    ("clang", "-O2 -fno-honor-nans -fno-honor-infinities"),
]
#: the fuzz harnesses' flag sets (clang: libFuzzer)
FUZZ_FLAGS = ["-O2 -ffast-math -fno-finite-math-only", "-O2 -funsafe-math-optimizations", "-O2 -fno-honor-nans"]
FRESH_RUNS = 3000  # fresh executions per harness beyond its corpus
VEHICLES_CHECKED = ("car4", "rocky8")
IDS = [f"{cc} {flags}" for cc, flags in ACCEPTED]


@functools.cache
def _workdir():
    import tempfile

    return tempfile.mkdtemp(prefix="wl_fastmath_")


@functools.cache
def _objects(cc: str, flags: str, name: str) -> tuple:
    """The vehicle's and the library's objects built with the flags (strict warnings), cached per module."""
    from pathlib import Path

    need_tools([cc], f"{cc} builds")
    src = GENERATED / name
    out = Path(_workdir()) / f"{cc}{flags.replace(' ', '')}_{name}"
    out.mkdir(parents=True, exist_ok=True)
    objs = []
    for c_file in cbuild.sources(src):
        obj = out / (c_file.stem + ".o")
        r = subprocess.run(
            [cc, *cbuild.STRICT, *flags.split(), *cbuild.includes(src), "-c", str(c_file), "-o", str(obj)],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, f"{cc} {flags}: {c_file.name}\n{r.stderr}"
        objs.append(str(obj))
    return tuple(objs)


def _link_and_run(cc, flags, name, main_c, tmp_path, args=(), defines=()):
    """main_c built plainly (-O1, IEEE 754) against the library built with the flags; its stdout."""
    src = GENERATED / name
    exe = tmp_path / main_c.stem
    r = subprocess.run(
        [
            cc,
            "-std=c99",
            "-O1",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-DWL_HOST",
            f"-DVEH={name}",
            f"-DVEH_U={name.upper()}",
            *defines,
            *cbuild.includes(src),
            f"-I{HARNESS}",
            f"-I{TESTS_C}",
            str(main_c),
            *_objects(cc, flags, name),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=300)
    return r


@pytest.mark.parametrize("cc,flags", REFUSED, ids=[f"{cc} {f}" for cc, f in REFUSED])
def test_finite_math_only_is_refused(cc, flags, tmp_path):
    need_tools([cc], f"{cc} builds")
    for c_file in ("wl_runtime.c", "wl_kinematics.c"):
        r = subprocess.run(
            [cc, "-std=c99", *flags.split(), f"-I{GENERATED / 'wl'}", "-c", str(GENERATED / "wl" / c_file)],
            capture_output=True,
            text=True,
            cwd=tmp_path,
        )
        assert r.returncode != 0 and "must not be built with -ffast-math" in r.stderr, (c_file, r.stderr[-2000:])


@pytest.mark.parametrize("name", VEHICLES_CHECKED)
@pytest.mark.parametrize("cc,flags", ACCEPTED, ids=IDS)
def test_hal_set_points_finite_and_within_limits(cc, flags, name, tmp_path):
    """The issue's cases (arc(1e-40) driven, rt_velocity(1e-40), a decaying command, NaN arguments)."""
    r = _link_and_run(cc, flags, name, TESTS_C / "hal_limits.c", tmp_path)
    assert r.returncode == 0 and r.stdout.strip().endswith("ok"), r.stdout[-3000:] + r.stderr[-2000:]


@pytest.mark.parametrize("name", VEHICLES_CHECKED)
@pytest.mark.parametrize("cc,flags", ACCEPTED, ids=IDS)
def test_api_checks_pass(cc, flags, name, tmp_path):
    r = _link_and_run(cc, flags, name, TESTS_C / "test_api.c", tmp_path)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stdout[-3000:] + r.stderr[-2000:]


@pytest.mark.parametrize("cc,flags", ACCEPTED, ids=IDS)
def test_plan2arc_checks_pass(cc, flags, tmp_path):
    r = _link_and_run(cc, flags, "rocky8", TESTS_C / "test_plan2arc.c", tmp_path, ("0.0", "2000", "-2.0", "2.0"))
    assert r.returncode == 0 and r.stdout.startswith("ok"), r.stdout[-3000:] + r.stderr[-2000:]
    r = _link_and_run(
        cc, flags, "rocky8", TESTS_C / "test_plan2arc.c", tmp_path, ("0.0", "2000", "-inf", "-2.0", "2.0", "inf")
    )
    assert r.returncode == 0 and r.stdout.startswith("ok"), r.stdout[-3000:] + r.stderr[-2000:]


# ---------------------------------------------------------------- the libFuzzer harnesses
@functools.cache
def _fuzzer(harness: str, flags: str):
    from pathlib import Path

    need_tools(["clang"], "the libFuzzer harnesses")
    try:
        return fuzz_build.build(Path(_workdir()) / "fuzz", harness, cflags=flags.split())
    except fuzz_build.BuildFailed as e:
        need(
            "clang's libFuzzer runtime is not installed" if "cannot find" in str(e) and "fuzzer" in str(e) else None,
            "the libFuzzer harnesses",
        )
        raise


@pytest.mark.parametrize("flags", FUZZ_FLAGS)
@pytest.mark.parametrize("harness", fuzz_build.HARNESSES)
def test_fuzz_harness_clean_under_flags(harness, flags, tmp_path):
    exe = _fuzzer(harness, flags)
    corpus = tmp_path / "corpus"
    shutil.copytree(ROOT / "tests" / "fuzz" / "corpus" / harness, corpus)
    seeds = len(list(corpus.iterdir()))
    r = subprocess.run(
        [
            str(exe),
            f"-runs={seeds + FRESH_RUNS}",
            "-seed=1",
            "-rss_limit_mb=2048",
            "-print_final_stats=1",
            f"-artifact_prefix={tmp_path}/",
            str(corpus),
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    violated = [ln for ln in r.stderr.splitlines() if "INVARIANT VIOLATED" in ln]
    assert r.returncode == 0 and not violated, "\n".join(violated) or r.stderr[-4000:]
    execs = int(r.stderr.split("stat::number_of_executed_units:")[1].split()[0])
    assert execs >= seeds + FRESH_RUNS - 1, execs


# ---------------------------------------------------------------- the emulated Cortex-M4F
M4_FLAGS = ["-ffast-math -fno-finite-math-only", "-funsafe-math-optimizations"]


@pytest.mark.parametrize("flags", M4_FLAGS)
@pytest.mark.parametrize("opt", ["-O2", "-Os"])
def test_cortex_m4f_hal_set_points_under_flags(opt, flags, tmp_path):
    """hal_limits.c on QEMU: the library built for the M4F with the flags (as `wlgen size` builds it)."""
    need(", ".join(m4image.missing_tools()) or None, "Cortex-M4F image (arm-none-eabi-gcc, newlib, qemu-system-arm)")
    from wlgen.tools.size import compile_folder

    name = "car4"
    folder = GENERATED / name
    m4 = m4image.M4
    lib = compile_folder(
        folder, m4, opt, tmp_path / "lib", extra=[*flags.split(), "-ffunction-sections"], callgraph=False
    )
    common = [
        *m4.flags(),
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-O2",
        "-ffunction-sections",
        f"-I{HARNESS}",
        *cbuild.includes(folder),
        f"-DVEH={name}",
        f"-DVEH_U={name.upper()}",
    ]
    objs = [str(o.obj) for o in lib]
    for src in (HARNESS / "startup_m4.c", HARNESS / "semihost.c", TESTS_C / "hal_limits.c"):
        obj = tmp_path / (src.stem + ".o")
        r = subprocess.run([m4.cc, *common, "-c", str(src), "-o", str(obj)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        objs.append(str(obj))
    elf = tmp_path / "image.elf"
    r = subprocess.run(
        [
            m4.cc,
            *m4.flags(),
            "-nostartfiles",
            f"-T{HARNESS / 'mps2_an386.ld'}",
            "-Wl,--gc-sections",
            *objs,
            "-lm",
            "-lc",
            "-lgcc",
            "-o",
            str(elf),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    out = m4image.run_qemu(elf, timeout=120)
    assert out.strip().endswith("ok"), out[-3000:]
