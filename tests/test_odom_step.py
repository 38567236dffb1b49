"""The runtime's per-step odometry pose update (wl_odom_advance, csrc/wl_runtime.c: the series of
sin(w)/w and (1 - cos w)/w, one sincos of the heading, the heading wrapped by one 2 pi) against a
double SE(2) exponential written with libm (tests/c/odom_check.c), densely over the turns of one step
(|w| <= 3 rad: the series and the fallback beyond it) and every heading in [-pi, pi], float and
WL_DOUBLE: within a few ulps of the reference, never less accurate than the general path it replaces
(wl_advance_pose), and the heading always inside [-pi, pi]."""

import shutil
import subprocess

import pytest

from conftest import ROOT

CSRC = ROOT / "csrc"


@pytest.mark.parametrize("precision,bound", [("float", 1e-6), ("double", 1e-14)])
def test_odometry_step_matches_the_exponential(tmp_path, precision, bound):
    cc = shutil.which("gcc") or shutil.which("cc")
    exe = tmp_path / "odom_check"
    flags = ["-DWL_DOUBLE"] if precision == "double" else []
    srcs = [str(ROOT / "tests" / "c" / "odom_check.c")] + [
        str(CSRC / f) for f in ("wl_kinematics.c", "wl_math.c", "wl_plan2arc.c")
    ]
    subprocess.run(
        [cc, "-std=c99", "-O2", "-ffp-contract=off", "-Wall", *flags, f"-I{CSRC}", *srcs, "-lm", "-o", str(exe)],
        check=True,
    )
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True, timeout=300).stdout
    got = {ln.split()[0]: [float(x) for x in ln.split()[1:]] for ln in out.splitlines()}
    # positions of magnitude <= 2 m and steps of <= 1 m: float ulp(2) = 2.4e-7, double 4.4e-16
    assert got["POS"][0] <= bound and got["HEAD"][0] <= bound, out
    assert got["RANGE"][0] == 0, out
    assert got["POS"][0] <= got["GENERAL"][0] + bound / 10 and got["HEAD"][0] <= got["GENERAL"][1] + bound / 10, out
