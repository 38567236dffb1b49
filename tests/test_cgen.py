"""The C emitter's rewrites (wlgen/codegen/cgen.py): a sine and a cosine of the same value become one WL_SINCOS,
and x / sin x whose sine is read nowhere else becomes WL_XCSC(x); everything else stays as the graph
says.  Checked on the text of a function built for it, and by compiling that function (float and
double, the strict warning set) and comparing its outputs with casadi.Function's own numeric
evaluation of the same graph (not the emitter) on a grid that reaches x = 0's neighbourhood and
beyond pi/2, where the float kernel hands over to the quotient."""

import math
import shutil
import subprocess
from pathlib import Path

import casadi as cs
import numpy as np
import pytest

from wlgen.codegen import cgen
from wlgen.codegen.cbuild import STRICT

ROOT = Path(__file__).resolve().parents[1]
CSRC = ROOT / "csrc"


def probe():
    x, y = cs.SX.sym("x"), cs.SX.sym("y")
    outs = [
        x / cs.sin(x),  # WL_XCSC: the sine read nowhere else
        cs.sin(y) + 2.0 * cs.cos(y),  # WL_SINCOS(y): the two outputs told apart
        cs.sin(x + y) / (x + y) * 0.5 + cs.sin(x + y),  # a sine read twice, not a quotient of its own argument: plain
        cs.cos(2.0 * x),  # a cosine alone: WL_COS
    ]
    return cs.Function("probe", [x, y], [cs.vertcat(*outs)], ["x", "y"], ["o"], {"cse": True})


def test_rewrites_in_the_text():
    code = cgen.emit_function(probe(), "t_probe", "test")
    assert code.count("WL_XCSC(") == 1, code
    assert code.count("WL_SINCOS(") == 1, code
    assert code.count("WL_SIN(") == 1 and code.count("WL_COS(") == 1, code
    assert "/ WL_SIN" not in code


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
@pytest.mark.parametrize("double", [False, True], ids=["float", "double"])
def test_emitted_function_equals_casadi(tmp_path, double):
    fn = probe()
    code = cgen.emit_function(fn, "t_probe", "test")
    xs = np.concatenate(
        [
            np.linspace(-3.0, 3.0, 301),
            [1e-30, -1e-20, 1e-7, -1e-4, 1e-3, 0.5 * math.pi, 0.5 * math.pi * (1 + 2e-4), -1.6, 1.5709],
        ]
    )
    xs = xs[xs != 0.0]
    ys = np.linspace(-2.0, 2.0, len(xs))
    real = np.float64 if double else np.float32
    xs, ys = xs.astype(real).astype(float), ys.astype(real).astype(float)  # the points as the build holds them
    rows = ",\n".join(f"{{ {float(x)!r}, {float(y)!r} }}" for x, y in zip(xs, ys))
    src = tmp_path / "probe.c"
    src.write_text(
        '#include <stdio.h>\n#include "wl_common.h"\n'
        + code
        + f"""
static const double pts[][2] = {{ {rows} }};
int main(void)
{{
    unsigned i;
    for (i = 0; i < sizeof pts / sizeof pts[0]; i++) {{
        const wl_real_t x[1] = {{ (wl_real_t)pts[i][0] }}, y[1] = {{ (wl_real_t)pts[i][1] }};
        wl_real_t o[4];
        int k;
        t_probe(x, y, o);
        for (k = 0; k < 4; k++) {{
            printf("%.17g%c", (double)o[k], k == 3 ? '\\n' : ' ');
        }}
    }}
    return 0;
}}
"""
    )
    exe = tmp_path / "probe"
    flags = ["-DWL_DOUBLE"] if double else []
    subprocess.run(
        [
            "gcc",
            *STRICT,
            "-O2",
            "-Wno-missing-prototypes",
            *flags,
            f"-I{CSRC}",
            str(src),
            str(CSRC / "wl_math.c"),
            "-lm",
            "-o",
            str(exe),
        ],
        check=True,
    )
    got = np.loadtxt(subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.splitlines())
    want = np.array([np.array(fn(x, y)).ravel() for x, y in zip(xs, ys)])
    rel = 1e-14 if double else 1e-6  # float: the kernels' stated errors (1.5e-7 relative, 1.2e-7 absolute) and rounding
    err = np.abs(got - want) / np.maximum(1.0, np.abs(want))
    assert err.max() <= rel, (err.max(), np.unravel_index(err.argmax(), err.shape))
