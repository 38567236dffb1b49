"""The steer choice's first test (wl_steer_wheel / wl_steer_wheel_prev in csrc/wl_kinematics.h): one
compare |angle - mid| <= inner with (mid, inner) from abi.steer_first_tests (which emit_c renders).
Passing it must imply what lets the C take the angle as is: inside the limits (no clamp), and for
narrow limits its flip outside the limits with their slack (abi.unique_range: then it is the only
candidate, from any prev_steer); for wider limits, inside the fast range of the prev_steer NULL path
(|angle| <= FAST_BOUND: then it is nearer 0 than every other representation).  Checked in float and in double arithmetic,
the constants rounded as WL_C rounds them, on every representable angle within 4,000 ulps of each end
of the test's range and on random angles; the generated C is checked to pass exactly these constants."""

import math
import re
from pathlib import Path

import numpy as np
import pytest

from wlgen import abi
from wlgen.frontend.model import load_vehicle

ROOT = Path(__file__).resolve().parents[1]
LIMITS = [
    (-0.35, 0.5),
    (-0.6, 0.6),
    (-1.5708, 1.5708),
    (-1.5707963267948966, 1.5707963267948966),
    (-0.1, 3.0),
    (-3.1, 0.2),
    (-1.0, 2.2),
    (-2.5, 2.5),
    (0.1, 0.3),
    (-3.2, 3.2),
    (-math.pi, 1.0),
    (-4.0, 4.0),
]


def ranges(lo, hi):
    """[(mid, inner, path)] of the two first tests (abi.steer_first_tests, which emit_c renders), narrow."""
    (m0, i0), (m1, i1) = abi.steer_first_tests(lo, hi)
    return [(m0, i0, "null"), (m1, i1, "prev")], -math.pi < lo and hi < math.pi


def candidates(mid, inner, dtype, rng):
    """Angles near both ends of [mid - inner, mid + inner] (every float within 4,000 ulps) and random ones."""
    out = [rng.uniform(-math.pi, math.pi, 20000).astype(dtype)]
    for end in (mid - inner, mid + inner):
        e = dtype(end)
        steps = np.arange(-4000, 4001)
        if dtype == np.float32:
            out.append(
                (e.view(np.int32) + steps.astype(np.int32)).view(np.float32)
                if e > 0
                else (-((-e).view(np.int32) + steps.astype(np.int32)).view(np.float32))
            )
        else:
            out.append(
                (e.view(np.int64) + steps).view(np.float64)
                if e > 0
                else (-((-e).view(np.int64) + steps).view(np.float64))
            )
    return np.concatenate(out)


@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["float", "double"])
@pytest.mark.parametrize("lo,hi", LIMITS)
def test_first_test_implies_the_angle_is_the_choice(lo, hi, dtype):
    rng = np.random.default_rng(7)
    f = dtype
    lo_c, hi_c, pi_c, eps_c = f(lo), f(hi), f(math.pi), f(abi.LIMIT_EPS)
    fast_lo = f(max(lo - abi.LIMIT_EPS, -abi.FAST_BOUND))
    fast_hi = f(min(hi + abi.LIMIT_EPS, abi.FAST_BOUND))
    rs, narrow = ranges(lo, hi)
    for mid, inner, path in rs:
        if inner < 0:
            continue
        a = candidates(mid, inner, f, rng)
        with np.errstate(over="ignore", invalid="ignore"):
            passed = np.abs(a - f(mid)) <= f(inner)  # in the precision, as the C computes it
        assert passed.any(), (lo, hi, path)
        x = a[passed]
        assert np.all((x >= lo_c) & (x <= hi_c)), (lo, hi, path, x[(x < lo_c) | (x > hi_c)][:3])
        if path == "null" and not narrow:
            assert np.all((x >= fast_lo) & (x <= fast_hi)), (lo, hi)
        if narrow:
            flip = np.where(x > 0, x - pi_c, x + pi_c)
            inside = (flip >= lo_c - eps_c) & (flip <= hi_c + eps_c)
            assert not inside.any(), (lo, hi, x[inside][:3])
        # and nearly the whole range passes: the margin is tiny
        span = (
            abi.unique_range(lo, hi)
            if narrow
            else ((max(lo, -abi.FAST_BOUND), min(hi, abi.FAST_BOUND)) if path == "null" else (lo, hi))
        )
        assert 2 * inner >= (span[1] - span[0]) - 2.5 * abi.INNER_MARGIN


def test_unique_range_is_all_of_narrow_limits_below_pi():
    assert abi.unique_range(-0.6, 0.6) == (-0.6, 0.6)
    lo, hi = abi.unique_range(-1.5708, 1.5708)
    assert -1.5708 < lo < -1.57079 and 1.57079 < hi < 1.5708


@pytest.mark.parametrize("name", ["asym3", "car4", "corner6", "rocky8"])
def test_generated_c_passes_these_constants(name):
    """The vehicle's steer table (<name>_steer, which every steer call of the generated C is passed) carries, as
    its mid and inner (prev_steer NULL) and prev_mid and prev_inner (given angles), the numbers of
    abi.steer_first_tests for the vehicle's limits (read back from the C text)."""
    v = load_vehicle(str(ROOT / "vehicles" / f"{name}.yaml"), f"vehicles/{name}.yaml")
    (m0, i0), (m1, i1) = abi.steer_first_tests(*v.limits.steer)
    text = (ROOT / "generated" / name / f"{name}.c").read_text()

    def real(arg):
        return float(eval(arg.strip().replace("WL_C", "")))  # (-WL_C(0.35)) -> -0.35

    table = re.search(r"static const wl_steer_limits_t %s_steer = \{(.*?)\};" % name, text, flags=re.S).group(1)
    field = {k.strip(): val for k, val in re.findall(r"\.(\w+) = ([^,]+?)(?:,|$)", table.strip(), flags=re.M)}
    null = re.findall(r"wl_steer_wheel\(([^;]*)\) != WL_OK", text)
    prev = re.findall(r"wl_steer_wheel_prev\(([^;]*)\) != WL_OK", text)
    assert null and len(null) == len(prev) == sum(w.steered for w in v.wheels)
    assert all(call.startswith(f"&{name}_steer, ") for call in null + prev), (null, prev)
    assert (real(field["mid"]), real(field["inner"])) == (m0, i0), table
    assert (real(field["prev_mid"]), real(field["prev_inner"])) == (m1, i1), table
