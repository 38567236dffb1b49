"""The float math kernels of csrc/wl_math.h (wl_sinf, wl_cosf, wl_atan2f, wl_xcscf, wl_floorf, wl_ceilf, wl_fminf,
wl_fmaxf, wl_fmodf, wl_sqrtf): the maximum error against the double reference, measured densely over the whole
domain, every float up to FLT_MAX for sin and cos (tests/c/math_check.c), within the bounds the header states;
fmod and sqrt bit for bit libm's; zeros, infinities and NaN answered as libm answers them; and a float build of
the library calls no libm function at all, on every firmware target, even built -ffreestanding (issue 23)."""

import re
import shutil
import subprocess

import pytest

from conftest import ROOT

CSRC = ROOT / "csrc"


def stated(name):
    m = re.search(rf"#define {name} ([0-9.e+-]+)f", (CSRC / "wl_math.h").read_text())
    return float(m.group(1))


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    cc = shutil.which("gcc") or shutil.which("cc")
    exe = tmp_path_factory.mktemp("math") / "math_check"
    # -ffp-contract=off: the arithmetic of the Cortex-M4F build (ISO C99 mode contracts nothing).
    subprocess.run(
        [
            cc,
            "-std=c99",
            "-O2",
            "-ffp-contract=off",
            "-Wall",
            "-Wextra",
            "-Werror",
            f"-I{CSRC}",
            str(ROOT / "tests" / "c" / "math_check.c"),
            "-lm",
            "-o",
            str(exe),
        ],
        check=True,
    )
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True, timeout=300).stdout
    print(out)
    return {ln.split()[0]: [float(x) for x in ln.split()[1:]] for ln in out.splitlines() if ln[:1].isupper()}, out


def test_sincos_error_within_the_stated_bound(measured):
    got, _ = measured
    bound = stated("WL_SINCOS_ERR")
    assert got["SIN"][0] <= bound and got["COS"][0] <= bound, got
    # beyond WL_TRIG_MAX (the Payne-Hanek reduction, up to FLT_MAX): the same bound
    assert got["SIN_BIG"][0] <= bound and got["COS_BIG"][0] <= bound, got
    assert bound <= 2e-7  # within about two float ulps of 1: as good as libm's sinf for the motors' purposes


def test_atan2_error_within_the_stated_bound(measured):
    got, _ = measured
    bound = stated("WL_ATAN2_ERR")
    assert got["ATAN"][0] <= bound and got["ATAN2"][0] <= bound, got
    assert bound <= 4e-7


def test_xcsc_error_within_the_stated_bound(measured):
    """x / sin x (WL_XCSC in float builds, the 2-arc planner's L = a t / sin t): its polynomial's relative error."""
    got, _ = measured
    bound = stated("WL_XCSC_ERR")
    assert got["XCSC"][0] <= bound, got
    assert bound <= 2e-7


def test_special_values_as_libm(measured):
    got, out = measured
    assert got["SPECIAL"][0] == 0, out


def test_fmod_and_sqrt_bit_for_bit_libm(measured):
    """wl_fmodf (exact remainder) and wl_sqrtf (correctly rounded; its integer path for soft-float targets
    tested on the host too) give libm's bits on every input tried."""
    got, out = measured
    assert got["FMOD"][0] == 0 and got["SQRT"][0] == 0, out


def test_strict_flags_and_no_libm_calls_in_hot_paths(tmp_path):
    """The library built in float imports none of the libm functions the kernels replace (they stay only
    as the out-of-domain fallback inside the kernels: sinf/cosf past 8192 rad, atan2f of zeros/inf/NaN)."""
    cc = shutil.which("gcc") or shutil.which("cc")
    from wlgen.codegen.cbuild import STRICT

    for src in ("wl_kinematics.c", "wl_plan2arc.c", "wl_runtime.c"):
        asm = tmp_path / f"{src}.s"
        subprocess.run([cc, *STRICT, "-O2", f"-I{CSRC}", "-S", str(CSRC / src), "-o", str(asm)], check=True)
        calls = set(re.findall(r"\bcall\s+(\w+)", asm.read_text()))
        assert not calls & {"fminf", "fmaxf", "floorf", "ceilf", "fpclassify", "__fpclassifyf"}, (src, calls)


def _libm_names():
    """What a float build must not call: every libm function (single and double); newlib's internals by prefix."""
    from wlgen.tools.size import LIBM_DOUBLE, LIBM_FLOAT

    return LIBM_FLOAT | LIBM_DOUBLE


@pytest.mark.parametrize("target", ["cortex-m4f", "cortex-m0plus", "rv32imac"])
@pytest.mark.parametrize("opt", ["-Os", "-O2"])
@pytest.mark.parametrize("extra", [(), ("-ffreestanding",), ("-fno-builtin", "-fmath-errno")])
def test_float_library_calls_no_libm(tmp_path, target, opt, extra):
    """Issue 23 point 1: every object of the float library (and a generated vehicle's files), cross-compiled with
    the strict flags, leaves no libm symbol undefined (nm -u): no sinf/cosf/fmodf fallback, no sqrtf errno call,
    no __ieee754_*; fabs and copysign are built-ins even where -ffreestanding or -fno-builtin turns the plain names
    into calls.  (The linked Cortex-M4F image is checked with nm by tests/test_footprint.py.)"""
    from wlgen.codegen.cbuild import STRICT
    from wlgen.tools import toolchains

    t = toolchains.TARGETS[target]
    if not t.available():
        pytest.skip(toolchains.probe(t))
    gen = ROOT / "generated"
    srcs = [*sorted(CSRC.glob("*.c")), gen / "rocky8" / "rocky8.c", gen / "rocky8" / "rocky8_runtime.c"]
    bad = {}
    for src in srcs:
        obj = tmp_path / (src.stem + ".o")
        subprocess.run(
            [t.cc, *t.flags(), *STRICT, opt, *extra, f"-I{CSRC}", f"-I{src.parent}", "-c", str(src), "-o", str(obj)],
            check=True,
        )
        und = subprocess.run([t.tool("nm"), "-u", str(obj)], capture_output=True, text=True, check=True).stdout.split()
        hit = {n for n in und if n in _libm_names() or n.startswith("__ieee754") or n.startswith("__kernel_")}
        if hit:
            bad[src.name] = sorted(hit)
    assert not bad, bad
