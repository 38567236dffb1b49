"""The generated C: strict-flag builds on gcc and clang, sanitizer runs, several vehicles in one program."""
import shutil
import subprocess

import pytest

from conftest import ROOT, VEHICLES

STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-Wdouble-promotion", "-Wshadow",
          "-Wstrict-prototypes", "-Wmissing-prototypes", "-Wcast-qual", "-Wundef", "-Wvla"]
COMPILERS = [cc for cc in ("gcc", "clang") if shutil.which(cc)]


def test_both_compilers_present():
    assert COMPILERS == ["gcc", "clang"], "CI installs gcc and clang; both must run"


@pytest.mark.parametrize("precision", ["float", "double"])
@pytest.mark.parametrize("cc", COMPILERS)
@pytest.mark.parametrize("name", VEHICLES)
def test_strict_build_and_sanitized_run(name, cc, precision, tmp_path):
    src = ROOT / "generated" / name
    flags = STRICT + (["-DWL_DOUBLE"] if precision == "double" else [])
    # The library alone, as firmware would build it: no warnings, no main, only <math.h>.
    for c_file in sorted(src.glob("*.c")):
        r = subprocess.run([cc, *flags, "-O2", "-c", str(c_file), "-o", str(tmp_path / (c_file.stem + ".o"))],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    # The API checks, with AddressSanitizer and UndefinedBehaviorSanitizer.
    exe = tmp_path / "t"
    defs = [f"-DVEH={name}", f'-DVEH_H="{name}.h"', f'-DVEH_RT_H="{name}_runtime.h"', f"-DVEH_U={name.upper()}",
            f"-DVEH_N={name.upper()}_N_WHEELS"]
    san = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g", "-O1"]
    r = subprocess.run([cc, *[f for f in flags if f not in ("-Wmissing-prototypes",)], *san, *defs, f"-I{src}",
                        *sorted(str(c) for c in src.glob("*.c")), str(ROOT / "tests" / "c" / "test_api.c"), "-o", str(exe), "-lm"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stdout + r.stderr


@pytest.mark.parametrize("cc", COMPILERS)
def test_all_vehicles_link_into_one_firmware(cc, tmp_path):
    """Prefixed symbols and identical wl_common.h: every vehicle in one program."""
    includes = "".join(f'#include "{n}/{n}.h"\n' for n in VEHICLES)
    calls = "".join(f"    {{ {n}_sequence_t s; bad |= {n}_turn(WL_C(0.5), 0, &s) > WL_ESTEER_LIMIT; }}\n" for n in VEHICLES)
    main = tmp_path / "main.c"
    main.write_text(f"{includes}\nint main(void)\n{{\n    int bad = 0;\n{calls}    return bad;\n}}\n")
    srcs = [str(c) for n in VEHICLES for c in sorted((ROOT / "generated" / n).glob("*.c"))]
    exe = tmp_path / "fw"
    r = subprocess.run([cc, *STRICT, "-Wno-missing-prototypes", f"-I{ROOT / 'generated'}",
                        *[f"-I{ROOT / 'generated' / n}" for n in VEHICLES], str(main), *srcs, "-o", str(exe), "-lm"],
                       capture_output=True, text=True)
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
        r = subprocess.run(["gcc", "-std=c99", "-O2", "-c", str(c_file), "-o", str(obj)],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        nm = subprocess.run(["nm", str(obj)], capture_output=True, text=True).stdout.splitlines()
        kinds = {line.split()[-2] for line in nm if len(line.split()) >= 2}
        assert not kinds & {"D", "d", "B", "b", "C"}, (name, kinds)
        # The runtime calls its own vehicle's kinematics (prefixed), nothing else.
        undefined = {line.split()[-1] for line in nm if line.split()[-2] == "U"}
        undefined = {u for u in undefined if not u.startswith(c_file.parent.name + "_")}
        libm_float = {"atan2f", "sqrtf", "sinf", "cosf", "sincosf", "fabsf", "fminf", "fmaxf", "fmodf", "floorf", "ceilf"}  # sincosf: gcc fuses sinf+cosf
        assert undefined <= libm_float, (name, undefined - libm_float)


def test_runtime_struct_size_in_header_is_true(tmp_path):
    """The header states sizeof(<name>_runtime_t); the host (LP64) double build must agree."""
    import re
    for name in VEHICLES:
        hdr = (ROOT / "generated" / name / f"{name}_runtime.h").read_text()
        want = int(re.search(r"(\d+)\s*\*?\s*bytes with WL_DOUBLE on 64-bit hosts", hdr).group(1))
        src = tmp_path / "s.c"
        src.write_text(f'#include <stdio.h>\n#include "{name}_runtime.h"\n'
                       f'int main(void) {{ printf("%u\\n", (unsigned)sizeof({name}_runtime_t)); return 0; }}\n')
        exe = tmp_path / "s"
        r = subprocess.run(["gcc", "-std=c99", "-DWL_DOUBLE", f"-I{ROOT / 'generated' / name}", str(src), "-o", str(exe)],
                           capture_output=True, text=True)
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
        src.write_text(f'#include "{name}_runtime.h"\n'
                       f"typedef char size_ok[sizeof({name}_runtime_t) == {want} ? 1 : -1];\n")
        r = subprocess.run(["arm-none-eabi-gcc", "-std=c99", "-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard",
                            "-mfpu=fpv4-sp-d16", f"-I{ROOT / 'generated' / name}", "-c", str(src), "-o", str(tmp_path / "s.o")],
                           capture_output=True, text=True)
        assert r.returncode == 0, (name, r.stderr)
