"""The generated C: strict-flag builds on gcc and clang, sanitizer runs, several vehicles in one program."""

import shutil
import subprocess

import pytest

from conftest import ROOT, VEHICLES
from wlgen.codegen import cbuild

STRICT = list(cbuild.STRICT)
HARNESS = ROOT / "targets"  # wl_veh.h
COMPILERS = [cc for cc in ("gcc", "clang") if shutil.which(cc)]


def test_both_compilers_present():
    assert COMPILERS == ["gcc", "clang"], "CI installs gcc and clang; both must run"


@pytest.mark.parametrize("precision", ["float", "double"])
@pytest.mark.parametrize("cc", COMPILERS)
@pytest.mark.parametrize("name", VEHICLES)
def test_strict_build_and_sanitized_run(name, cc, precision, tmp_path):
    src = ROOT / "generated" / name
    flags = STRICT + (["-DWL_DOUBLE"] if precision == "double" else [])
    # The vehicle and the wl library alone, as firmware would build them: no warnings, no main, only <math.h>.
    for c_file in cbuild.sources(src):
        r = subprocess.run(
            [cc, *flags, "-O2", *cbuild.includes(src), "-c", str(c_file), "-o", str(tmp_path / (c_file.stem + ".o"))],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, r.stderr
    # The API checks, with AddressSanitizer and UndefinedBehaviorSanitizer.
    exe = tmp_path / "t"
    defs = [f"-DVEH={name}", f"-DVEH_U={name.upper()}"]
    san = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g", "-O1"]
    r = subprocess.run(
        [
            cc,
            *[f for f in flags if f not in ("-Wmissing-prototypes",)],
            *san,
            *defs,
            *cbuild.includes(src),
            f"-I{HARNESS}",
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


@pytest.mark.parametrize("cc", COMPILERS)
def test_all_vehicles_link_into_one_firmware(cc, tmp_path):
    """Prefixed symbols and one shared wl library: every vehicle in one program."""
    includes = "".join(f'#include "{n}/{n}.h"\n' for n in VEHICLES)
    calls = "".join(
        f"    {{ {n}_sequence_t s; bad |= {n}_turn(WL_C(0.5), 0, &s) > WL_ESTEER_LIMIT; }}\n" for n in VEHICLES
    )
    main = tmp_path / "main.c"
    main.write_text(f"{includes}\nint main(void)\n{{\n    int bad = 0;\n{calls}    return bad;\n}}\n")
    srcs = [str(c) for n in VEHICLES for c in cbuild.vehicle_sources(ROOT / "generated" / n)]
    srcs += [str(c) for c in sorted((ROOT / "generated" / cbuild.LIBRARY_FOLDER).glob("*.c"))]
    exe = tmp_path / "fw"
    r = subprocess.run(
        [
            cc,
            *STRICT,
            "-Wno-missing-prototypes",
            f"-I{ROOT / 'generated'}",
            f"-I{ROOT / 'generated' / cbuild.LIBRARY_FOLDER}",
            *[f"-I{ROOT / 'generated' / n}" for n in VEHICLES],
            str(main),
            *srcs,
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert subprocess.run([str(exe)]).returncode == 0


def test_no_writable_globals_no_allocation(tmp_path):
    """Only const tables at file scope; nothing but libm imported."""
    for c_file in sorted((ROOT / "generated").glob("*/*.c")):
        name = c_file.stem
        text = c_file.read_text()
        for word in ("malloc", "free(", "printf", "stdio.h", "stdlib.h", "__DATE__", "__TIME__"):
            assert word not in text, (name, word)
        obj = tmp_path / f"{name}.o"
        # -fno-pie as on firmware: Debian's default PIE puts const tables holding pointers (the vehicle
        # descriptors) into .data.rel.ro, writable until the loader has relocated it.
        r = subprocess.run(
            ["gcc", "-std=c99", "-O2", "-fno-pie", *cbuild.includes(c_file.parent), "-c", str(c_file), "-o", str(obj)],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, r.stderr
        nm = subprocess.run(["nm", str(obj)], capture_output=True, text=True).stdout.splitlines()
        kinds = {line.split()[-2] for line in nm if len(line.split()) >= 2}
        assert not kinds & {"D", "d", "B", "b", "C"}, (name, kinds)
        # The runtime calls its own vehicle's kinematics (prefixed) and the wl library (wl_), nothing else.
        undefined = {line.split()[-1] for line in nm if line.split()[-2] == "U"}
        undefined = {u for u in undefined if not u.startswith((c_file.parent.name + "_", "wl_"))}
        libm_float = {
            "atan2f",
            "sqrtf",
            "sinf",
            "cosf",
            "sincosf",
            "fabsf",
            "fminf",
            "fmaxf",
            "fmodf",
            "floorf",
            "ceilf",
        }  # sincosf: gcc fuses sinf+cosf
        # memset/memcpy: the library's loops over a vehicle's wheel count, which gcc may turn into calls (the C
        # standard requires both even of a freestanding implementation; size.MEM_BUILTINS reports them).
        assert undefined <= libm_float | {"memset", "memcpy"}, (name, undefined - libm_float)


def test_runtime_struct_size_in_header_is_true(tmp_path):
    """The header states sizeof(<name>_runtime_t); the host (LP64) double build must agree."""
    import re

    for name in VEHICLES:
        hdr = (ROOT / "generated" / name / f"{name}_runtime.h").read_text()
        want = int(re.search(r"(\d+)\s*\*?\s*bytes with WL_DOUBLE on 64-bit hosts", hdr).group(1))
        src = tmp_path / "s.c"
        src.write_text(
            f'#include <stdio.h>\n#include "{name}_runtime.h"\n'
            f'int main(void) {{ printf("%u\\n", (unsigned)sizeof({name}_runtime_t)); return 0; }}\n'
        )
        exe = tmp_path / "s"
        r = subprocess.run(
            ["gcc", "-std=c99", "-DWL_DOUBLE", *cbuild.includes(ROOT / "generated" / name), str(src), "-o", str(exe)],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, r.stderr
        assert int(subprocess.run([str(exe)], capture_output=True, text=True).stdout) == want, name


def test_runtime_struct_size_on_32_bit_float_target(tmp_path):
    """The ILP32 float size the header states, checked by the Cortex-M4 compiler (compile-time assertion)."""
    import re

    if not shutil.which("arm-none-eabi-gcc"):
        pytest.skip("arm-none-eabi-gcc not installed (CI installs it)")
    for name in VEHICLES:
        hdr = (ROOT / "generated" / name / f"{name}_runtime.h").read_text()
        want = int(re.search(r"(\d+) bytes with arm-none-eabi's one-byte enums", hdr).group(1))
        src = tmp_path / "s.c"
        src.write_text(
            f'#include "{name}_runtime.h"\ntypedef char size_ok[sizeof({name}_runtime_t) == {want} ? 1 : -1];\n'
        )
        r = subprocess.run(
            [
                "arm-none-eabi-gcc",
                "-std=c99",
                "-mcpu=cortex-m4",
                "-mthumb",
                "-mfloat-abi=hard",
                "-mfpu=fpv4-sp-d16",
                *cbuild.includes(ROOT / "generated" / name),
                "-c",
                str(src),
                "-o",
                str(tmp_path / "s.o"),
            ],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, (name, r.stderr)


@pytest.mark.parametrize("cc", COMPILERS)
def test_fast_math_refused_and_safe_without_finite_math(cc, tmp_path):
    """-ffast-math would delete the NaN checks: the build stops with a message; with -fno-finite-math-only
    added, the C API checks (NaN and infinite arguments refused) still pass."""
    src = ROOT / "generated" / "rocky8"
    r = subprocess.run(
        [
            cc,
            "-std=c99",
            "-O2",
            "-ffast-math",
            *cbuild.includes(src),
            "-c",
            str(ROOT / "generated" / "wl" / "wl_kinematics.c"),
            "-o",
            str(tmp_path / "x.o"),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode != 0 and "must not be built with -ffast-math" in r.stderr, r.stderr
    exe = tmp_path / "t"
    r = subprocess.run(
        [
            cc,
            "-std=c99",
            "-O2",
            "-ffast-math",
            "-fno-finite-math-only",
            "-DVEH=rocky8",
            "-DVEH_U=ROCKY8",
            *cbuild.includes(src),
            f"-I{HARNESS}",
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
    r = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stdout
