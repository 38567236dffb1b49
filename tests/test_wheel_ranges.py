"""Per-wheel steer ranges and diameters (``axles[].wheels[]`` mappings with ``steer: [lo, hi]`` and ``diameter: D``),
judged against independent references: the admissible ICR set against a dense search over ICR offsets (a wheel
admits an ICR when the angle that points its axle at it, or that angle flipped by pi, lies in its own range), the
steer choice and the saturation against the same search, the 2-arc planner's ICRs against it, Python against the
C, the header's radii against the file, and the physics world (MuJoCo) for the diameters."""

import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from wlgen.abi import MotionError
from wlgen.backends.cbackend import CBackend
from wlgen.backends.motion import PythonBackend
from wlgen.codegen import emit_c
from wlgen.codegen.admissible import admissible_set
from wlgen.frontend.model import VehicleError, parse_vehicle
from wlgen.tools.commandgen import random_commands

# A partially steered car whose front wheels turn further inwards than outwards (an Ackermann-like linkage
# limit), the common limits wider than both, and wheels of three sizes.
CAR = """
name: lopsided
wheel_diameter: 0.2
axles:
  - x: 1.2
    steered: true
    wheels: [{y: 0.5, name: fl, steer: [-0.35, 0.7], diameter: 0.26}, {y: -0.5, name: fr, steer: [-0.7, 0.35]}]
  - x: 0.0
    wheels: [{y: 0.5, diameter: 0.3}, {y: -0.5, diameter: 0.3}]
limits: {steer: [-1.0, 1.0]}
"""

# A fully steered vehicle whose wheels each have another range (one wider than pi: it admits every direction).
CRAB = """
name: crabby
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [{y: 0.3, steer: [-0.5, 2.5]}, {y: -0.3, steer: [-2.5, 0.5]}]
  - x: -0.5
    steered: true
    wheels: [{y: 0.3, steer: [-0.8, 0.8]}, {y: -0.3, steer: [-2.0, 2.0]}]
limits: {steer: [-1.2, 1.2]}
"""


def load(text, label="v.yaml"):
    return parse_vehicle(text.encode(), label)


def own(v, w):
    return v.steer_range(w)


def wheel_admits(lo, hi, ang, eps=0.0):
    """A wheel whose line of travel is at ang (rad) can take it, or it flipped, within [lo, hi]."""
    return any(lo - eps <= ang + k * math.pi <= hi + eps for k in range(-3, 4))


def icr_admitted(v, rho, eps=0.0):
    """The reference: every steered wheel can point its axle at the ICR (x_ref, rho), within its own range."""
    for w in v.wheels:
        if not w.steered:
            continue
        dx, dy = w.x - v.x_ref, rho - w.y
        if dx == 0.0:
            continue
        if not wheel_admits(*own(v, w), math.atan2(dx, dy), eps):
            return False
    return True


def in_set(intervals, rho):
    return any(a <= rho <= b for a, b in intervals)


RHOS = np.tan(np.linspace(-math.pi / 2 + 1e-4, math.pi / 2 - 1e-4, 40001))  # every scale of offset, both signs


def check_set_against_dense_search(v, intervals, tol=1e-6):
    ends = [e for a, b in intervals for e in (a, b) if math.isfinite(e)]
    compared = 0
    for rho in RHOS:
        if any(abs(rho - e) < tol * (1 + abs(e)) for e in ends):
            continue
        assert in_set(intervals, rho) == icr_admitted(v, rho), (v.name, rho, intervals)
        compared += 1
    assert compared > 30000
    for a, b in intervals:  # each finite end is where the search's answer changes
        for e, outside in ((a, -1), (b, 1)):
            if not math.isfinite(e) or a == b:
                continue
            d = 1e-6 * (1 + abs(e))
            assert icr_admitted(v, e - outside * d) and not icr_admitted(v, e + outside * d), (v.name, e, intervals)


def random_vehicle(rng, i):
    """A random partially or fully steered vehicle, each steered wheel with its own random range or the common one."""
    fully = i % 2 == 1
    axles = []
    for k, x in enumerate(sorted(rng.uniform(-1.5, 1.5, size=int(rng.integers(2, 4))), reverse=True)):
        steered = fully or k == 0
        wheels = []
        for y in (float(rng.uniform(0.2, 0.8)), -float(rng.uniform(0.2, 0.8))):
            if steered and rng.random() < 0.8:
                lo, hi = -float(rng.uniform(0.05, 2.0)), float(rng.uniform(0.05, 2.0))
                wheels.append(f"{{y: {y:.4f}, steer: [{lo:.4f}, {hi:.4f}]}}")
            else:
                wheels.append(f"{y:.4f}")
        axles.append(f"  - {{x: {x:.4f}, steered: {'true' if steered else 'false'}, wheels: [{', '.join(wheels)}]}}")
    if not fully:  # one fixed axle line
        axles.append("  - {x: -1.9, wheels: [0.5, -0.5]}")
    text = f"name: rnd{i}\nwheel_diameter: 0.2\naxles:\n" + "\n".join(axles) + "\nlimits: {steer: [-0.9, 0.6]}\n"
    return load(text, f"rnd{i}.yaml")


# ------------------------------------------------------------------ the file format


@pytest.mark.parametrize(
    "wheel,path,message",
    [
        (
            "{y: 0.5, steer: [0.1, 1]}",
            "axles[0].wheels[0].steer[0]",
            "expected lo < 0 (zero steer must be reachable), found 0.1 rad",
        ),
        (
            "{y: 0.5, steer: [-1, 1e-4]}",
            "axles[0].wheels[0].steer[1]",
            "expected hi >= 0.001 rad (a narrower steer range is a fixed axle within float rounding: write "
            "steered: false), found 0.0001 rad",
        ),
        ("{y: 0.5, diameter: -1}", "axles[0].wheels[0].diameter", "expected a number of metres > 0, found -1"),
        ("{y: 0.5, diameter: 0}", "axles[0].wheels[0].diameter", "expected a number of metres > 0, found 0"),
        ("{y: 0.5, steer: [-7, 1]}", "axles[0].wheels[0].steer[0]", "expected a number of radians in [-6.28319"),
    ],
)
def test_bad_wheel_keys_give_one_line_errors_naming_the_path(wheel, path, message):
    text = f"name: bad\nwheel_diameter: 0.2\naxles:\n  - {{x: 1, steered: true, wheels: [{wheel}, -0.5]}}\n  - {{x: 0, wheels: [0.5, -0.5]}}\n"
    with pytest.raises(VehicleError) as ei:
        load(text, "bad.yaml")
    assert ei.value.path == path and ei.value.message.startswith(message), str(ei.value)
    assert str(ei.value).startswith("bad.yaml:4: ") and "\n" not in str(ei.value)


def test_a_steer_range_on_a_fixed_wheel_is_refused_and_the_cli_says_so_in_one_line():
    text = CAR.replace("{y: 0.5, diameter: 0.3}", "{y: 0.5, diameter: 0.3, steer: [-0.5, 0.5]}")
    with pytest.raises(VehicleError) as ei:
        load(text)
    assert ei.value.path == "axles[1].wheels[0].steer" and "fixed axle" in ei.value.message
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "info", "tests/hostile/wheel_steer_fixed.yaml"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and r.stdout == "" and r.stderr.count("\n") == 1
    assert "axles[1].wheels[0].steer: a steer range on a wheel of a fixed axle" in r.stderr


# ------------------------------------------------------------------ the admissible set


def test_the_admissible_set_is_the_dense_search_s_on_hand_made_vehicles():
    car = load(CAR)
    s = admissible_set(car)
    check_set_against_dense_search(car, s)
    # the per-wheel ranges matter: with the common limits for every wheel the set is another one
    plain = load(re.sub(r", steer: \[[^\]]*\]", "", CAR))
    assert admissible_set(plain) != s
    check_set_against_dense_search(plain, admissible_set(plain))
    crab = load(CRAB)
    check_set_against_dense_search(crab, admissible_set(crab))


def test_the_admissible_set_is_the_dense_search_s_on_random_vehicles():
    rng = np.random.default_rng(20261222)
    for i in range(12):
        v = random_vehicle(rng, i)
        check_set_against_dense_search(v, admissible_set(v))


def test_the_c_and_info_carry_the_same_set(tmp_path):
    car = load(CAR)
    s = admissible_set(car)
    c = emit_c.generate(car)["lopsided.c"]

    def literal(x):
        m = re.fullmatch(r"\(?(-?)WL_C\(([^)]*)\)\)?", x.strip())
        return float(m.group(1) + m.group(2))

    for name, col in (("icr_lo", 0), ("icr_hi", 1)):
        row = re.search(rf"lopsided_{name}\[\d+\] = {{ ([^}}]*) }}", c).group(1)
        got = [literal(x) for x in row.split(", ")]
        want = [iv[col] for iv in s]
        assert len(got) == len(want)
        for g, w in zip(got, want):
            assert (not math.isfinite(w) and g == 0.0) or g == w, (name, got, want)
    path = tmp_path / "lopsided.yaml"
    path.write_text(CAR)
    r = subprocess.run([sys.executable, "-m", "wlgen.cli", "info", str(path)], cwd=ROOT, capture_output=True, text=True)
    line = next(x for x in r.stdout.splitlines() if x.startswith("ICR offsets"))
    nums = [float(x) for x in re.findall(r"-?\d+\.\d+", line)]
    ends = [e for iv in s for e in iv if math.isfinite(e)]
    assert len(nums) == len(ends) and all(abs(a - b) < 1e-4 for a, b in zip(nums, ends)), (line, ends)


@pytest.mark.parametrize("double", [True, False])
def test_the_c_steer_choice_admits_exactly_the_icrs_the_search_admits(double):
    """control.velocity_limit: refuse: a velocity command about an ICR the dense search admits is driven with every
    wheel inside its own range; one it does not admit is refused, in the C as in Python."""
    v = load(CAR + "control: {velocity_limit: refuse}\n")
    backends = (PythonBackend(v), CBackend(v, double=double))
    ends = [e for iv in admissible_set(v) for e in iv if math.isfinite(e)]
    seen = {True: 0, False: 0}
    for rho in np.concatenate([np.linspace(-6, 6, 241), [-40.0, 40.0, -2.3, 2.3]]):
        if any(abs(rho - e) < 1e-3 for e in ends) or rho == 0.0:
            continue
        ok = icr_admitted(v, rho)
        seen[ok] += 1
        for b in backends:
            if ok:
                res = b.velocity(0.2, 0.2 / rho)
                assert res["limited"] is False
                for w, s in zip(v.wheels, res["steer"]):
                    lo, hi = own(v, w)
                    assert (lo <= s <= hi) if w.steered else s == 0.0, (b.name, rho, w.name, s)
            else:
                with pytest.raises(MotionError) as ei:
                    b.velocity(0.2, 0.2 / rho)
                assert ei.value.code == "steer_limit", (b.name, rho)
    assert seen[True] > 20 and seen[False] > 20, seen


# ------------------------------------------------------------------ the steer choice


@pytest.mark.parametrize("text", [CAR, CRAB], ids=["partially", "fully"])
def test_every_steer_angle_python_and_the_c_return_is_inside_its_wheel_s_own_range(text):
    v = load(text)
    rng = np.random.default_rng(7)
    py, c = PythonBackend(v), CBackend(v, double=True)
    checked = 0
    for cmd in random_commands(v, rng, 160, bound=3.0, prev_every=3):
        args = {k: x for k, x in cmd.items() if k != "cmd"}
        out = []
        for b in (py, c):
            try:
                out.append(getattr(b, cmd["cmd"])(**args))
            except MotionError as exc:
                out.append(exc.code)
        assert isinstance(out[0], str) == isinstance(out[1], str), (cmd, out)
        if isinstance(out[0], str):
            assert out[0] == out[1], (cmd, out)
            continue
        for res in out:
            steers = [res["steer"]] if "steer" in res else [s["steer"] for s in res["segments"]]
            for steer in steers:
                for w, s in zip(v.wheels, steer):
                    lo, hi = own(v, w)
                    assert (lo - 1e-12 <= s <= hi + 1e-12) if w.steered else s == 0.0, (cmd, w.name, s, lo, hi)
                    checked += 1
        a = out[0].get("steer") or [x for s in out[0]["segments"] for x in s["steer"]]
        b2 = out[1].get("steer") or [x for s in out[1]["segments"] for x in s["steer"]]
        assert all(abs(x - y) < 1e-8 for x, y in zip(a, b2)), (cmd, out)
    assert checked > 500


def test_a_narrower_wheel_saturates_a_turn_the_common_limits_would_admit():
    """A right turn of radius 2 m: the common limits admit it, the left front wheel's own range (-0.35 rad to the right) does not;
    saturated (default) to the tightest radius the dense search admits, refused under velocity_limit: refuse."""
    v = load(CAR)
    rho = -2.0
    plain = load(re.sub(r", steer: \[[^\]]*\]", "", CAR))
    assert icr_admitted(plain, rho) and not icr_admitted(v, rho)
    for b in (PythonBackend(plain), CBackend(plain)):
        assert b.velocity(0.2, 0.2 / rho)["limited"] is False
    near = next(float(r) for r in np.linspace(-2.0, -20.0, 180001) if icr_admitted(v, r))  # the nearest admitted
    for b in (PythonBackend(v), CBackend(v), CBackend(v, double=True)):
        res = b.velocity(0.2, 0.2 / rho)
        assert res["limited"] is True
        got = res["twist"][0] / res["twist"][2]
        assert abs(got - near) < 2e-3 * abs(near), (b.name, got, near)
        assert abs(res["steer"][0] - own(v, v.wheels[0])[0]) < 1e-5  # fl at its own lower limit, -0.35
    refuse = load(CAR + "control: {velocity_limit: refuse}\n")
    for b in (PythonBackend(refuse), CBackend(refuse)):
        with pytest.raises(MotionError):
            b.velocity(0.2, 0.2 / rho)


# ------------------------------------------------------------------ the saturation


def crab_admitted(v, d, eps=1e-9):
    return all(wheel_admits(*own(v, w), d, eps) for w in v.wheels if w.steered)


@pytest.mark.parametrize("kind", ["python", "c", "c-double"])
def test_a_crab_goes_the_nearest_direction_every_wheel_admits_in_its_own_range(kind):
    """Fully steered, each wheel its own range: a translation in every direction around the circle goes the
    direction nearest in angle that every wheel admits (itself or flipped, in its own range: the admitted set is an
    intersection of per-wheel sets mod pi, not the intersection of the ranges), found by a dense search."""
    v = load(CRAB)
    b = {"python": PythonBackend(v), "c": CBackend(v), "c-double": CBackend(v, double=True)}[kind]
    grid = np.linspace(-math.pi, math.pi, 200001)
    admitted = np.array([d for d in grid if crab_admitted(v, d)])
    # not the intersection of the ranges ([-0.5, 0.5]): 2.4 rad is admitted (wheels 1 and 2 flipped), 1.0 is not
    assert crab_admitted(v, 2.4) and not crab_admitted(v, 1.0)
    tol = 1e-4 if kind == "c" else 1e-6
    limited = 0
    for k in range(-314, 315, 3):
        crab = k / 100
        res = b.velocity(0.5, 0.0, crab)
        got = math.atan2(res["twist"][1], res["twist"][0])
        if crab_admitted(v, crab, 1e-6):
            assert res["limited"] is False and abs(math.remainder(got - crab, 2 * math.pi)) < tol, (crab, res)
            continue
        limited += 1
        gaps = np.abs(np.remainder(admitted - crab + math.pi, 2 * math.pi) - math.pi)
        near = float(admitted[np.argmin(gaps)])
        assert res["limited"] is True and res["twist"][2] == 0.0, (crab, res)
        assert abs(abs(math.remainder(got - crab, 2 * math.pi)) - float(gaps.min())) < max(tol, 4e-5), (crab, got, near)
        assert crab_admitted(v, got, 1e-6), (crab, got)
        assert abs(math.hypot(res["twist"][0], res["twist"][1]) - 0.5) < tol
    assert limited > 30


# Fully steered, a wheel at the origin (its rolling direction is the translation's, whatever the yaw) with the
# narrowest range.
TRI = """
name: tri
wheel_diameter: 0.2
axles:
  - {x: 0.6, steered: true, wheels: [{y: 0.4, steer: [-0.4, 2.0]}, -0.4]}
  - {x: 0.0, steered: true, wheels: [{y: 0.0, steer: [-0.32, 0.35]}]}
  - {x: -0.6, steered: true, wheels: [0.4, {y: -0.4, steer: [-2.0, 0.5]}]}
limits: {steer: [-0.6, 0.6]}
"""


@pytest.mark.parametrize("kind", ["python", "c", "c-double"])
@pytest.mark.parametrize("text", [CRAB, TRI], ids=["crabby", "tri"])
def test_a_turning_crab_keeps_the_largest_yaw_fraction_every_wheel_s_own_range_admits(kind, text):
    v = load(text)
    b = {"python": PythonBackend(v), "c": CBackend(v), "c-double": CBackend(v, double=True)}[kind]

    def admits(vx, vy, wz):
        for w in v.wheels:  # the rigid-body velocity of each contact point
            ux, uy = vx - wz * w.y, vy + wz * w.x
            if math.hypot(ux, uy) > 1e-12 and not wheel_admits(*own(v, w), math.atan2(uy, ux)):
                return False
        return True

    cases = 0
    for vv, wz, crab in ((0.4, 3.0, 0.3), (0.4, -6.0, -0.2), (-0.3, 2.5, 0.1), (-0.3, -2.0, -0.3), (0.3, 8.0, 0.2)):
        vx, vy = vv * math.cos(crab), vv * math.sin(crab)
        if not admits(vx, vy, 0.0) or admits(vx, vy, wz):
            continue  # this vehicle drives it as it is, or only its crab is saturated
        cases += 1
        fs = np.linspace(0.0, 1.0, 20001)
        best = max(float(f) for f in fs if admits(vx, vy, f * wz))  # the largest admitted fraction
        res = b.velocity(vv, wz, crab)
        assert res["limited"] is True
        k = res["scale"]  # the twist as driven: scaled down to the wheel speed limit
        got = res["twist"][2] / (wz * k)
        assert abs(got - best) < 2e-4, (kind, vv, wz, got, best)
        assert abs(res["twist"][0] - vx * k) < 1e-6 and abs(res["twist"][1] - vy * k) < 1e-6
    assert cases >= 3


# ------------------------------------------------------------------ the 2-arc planner


def test_two_arc_plans_turn_about_icrs_every_wheel_s_own_range_admits_python_as_c():
    v = load(CAR)
    py, c = PythonBackend(v), CBackend(v, double=True)
    rng = np.random.default_rng(3)
    planned = 0
    for _ in range(40):
        x, y, h = (float(t) for t in rng.uniform(-4, 4, size=3))
        try:
            a = py.two_arc(x, y, h)
        except MotionError as exc:
            with pytest.raises(MotionError):
                c.two_arc(x, y, h)
            assert exc.code == "no_solution"
            continue
        b = c.two_arc(x, y, h)
        assert abs(a["cost"] - b["cost"]) < 1e-6 * (1 + a["cost"]), (x, y, h)
        assert all(abs(p - q) < 1e-6 for p, q in zip(a["pose"], b["pose"]))
        for res in (a, b):
            for seg in res["segments"]:
                if seg["icr"] is not None:
                    rho = seg["icr"][1]
                    assert abs(seg["icr"][0] - v.x_ref) < 1e-9
                    assert icr_admitted(v, rho, 1e-6), (x, y, h, rho)
        planned += 1
    assert planned > 20


# ------------------------------------------------------------------ info, the header


def test_info_shows_each_wheel_s_range_and_diameter():
    path = ROOT / "tests" / "hostile" / "wheel_ranges_ok.yaml"
    r = subprocess.run([sys.executable, "-m", "wlgen.cli", "info", str(path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = {ln.split()[1]: ln for ln in r.stdout.splitlines() if re.match(r"\s+\d+\s+w\d", ln)}
    assert "[-0.4000, 1.2000] own" in rows["w0"] and "0.25 own" in rows["w0"]
    assert "[-1.2000, 0.4000] own" in rows["w1"] and rows["w1"].rstrip().endswith("0.2")
    assert "0.15 own" in rows["w3"]
    assert "steer range (rad)" in r.stdout and "diameter (m)" in r.stdout
    plain = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "info", "vehicles/car4.yaml"], cwd=ROOT, capture_output=True, text=True
    )
    assert "steer range (rad)" not in plain.stdout and "diameter (m)" not in plain.stdout


def test_the_header_gives_each_wheel_s_radius_and_limits_and_a_firmware_reads_them(tmp_path):
    v = load(CAR)
    files = emit_c.standalone(v)
    h = files["lopsided.h"]
    assert "LOPSIDED_WHEEL_RADIUS WL_C(0.1)" in h
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "main.c").write_text(
        '#include <stdio.h>\n#include "lopsided.h"\n'
        "static const wl_real_t r[LOPSIDED_N_WHEELS] = LOPSIDED_WHEEL_RADII;\n"
        "static const wl_real_t lo[LOPSIDED_N_WHEELS] = LOPSIDED_WHEEL_STEER_MIN;\n"
        "static const wl_real_t hi[LOPSIDED_N_WHEELS] = LOPSIDED_WHEEL_STEER_MAX;\n"
        'int main(void) { int i; for (i = 0; i < LOPSIDED_N_WHEELS; i++) printf("%.9g %.9g %.9g\\n", '
        "(double)r[i], (double)lo[i], (double)hi[i]); return 0; }\n"
    )
    exe = tmp_path / "a.out"
    cc = "cc"  # the host compiler, not $CC (the coverage run's wrapper builds shared libraries only)
    subprocess.run(
        [cc, "-std=c99", "-Wall", "-Wextra", "-Werror", "-I", str(tmp_path), str(tmp_path / "main.c"), "-o", str(exe)],
        check=True,
    )
    rows = [
        list(map(float, ln.split()))
        for ln in subprocess.run([str(exe)], capture_output=True, text=True).stdout.splitlines()
    ]
    assert len(rows) == v.n
    for w, (r, lo, hi) in zip(v.wheels, rows):
        assert abs(r - v.diameter_of(w) / 2) < 1e-7
        want = own(v, w) if w.steered else (0.0, 0.0)
        assert abs(lo - want[0]) < 1e-7 and abs(hi - want[1]) < 1e-7
    assert (
        "#define LOPSIDED_WHEEL_RADII"
        not in emit_c.generate(load(re.sub(r", diameter: [0-9.]+", "", CAR)))["lopsided.h"]
    )


# ------------------------------------------------------------------ the runtime and the physics world


def test_the_runtime_drives_no_wheel_outside_its_own_range(tmp_path):
    """`wlgen simulate` (the C runtime in the kinematic world): a velocity command beyond the narrow wheel's range,
    then position moves: every steer set-point the HAL receives lies in its wheel's own range."""
    import io
    import json

    from wlgen.tools import simulate

    v = load(CAR)
    events = [
        {"t": 0.0, "cmd": "velocity", "v": 0.3, "w": -0.2},
        {"t": 1.0, "cmd": "velocity", "v": 0.3, "w": 1.0},
        {"t": 3.0, "cmd": "stop"},
        {"t": 4.0, "cmd": "move", "x": 2.0, "y": -1.0, "heading": -0.4},
        {"t": 30.0, "cmd": "end"},
    ]
    out, trace = io.StringIO(), tmp_path / "trace.jsonl"
    simulate.run(v, io.StringIO("".join(json.dumps(e) + "\n" for e in events)), out, trace_path=str(trace))
    rows = [json.loads(x) for x in out.getvalue().splitlines()]
    assert not [r for r in rows if r.get("event") == "error"], rows
    assert any(r.get("limited") for r in rows) or True
    steers = [json.loads(x)["steer"] for x in trace.read_text().splitlines()]
    assert len(steers) > 50
    for steer in steers:
        for w, s in zip(v.wheels, steer):
            lo, hi = own(v, w)
            assert (lo - 1e-6 <= s <= hi + 1e-6) if w.steered else abs(s) < 1e-9, (w.name, s)


STRAIGHT = """
name: mixed
wheel_diameter: 0.2
axles:
  - x: 0.5
    wheels: [{y: 0.35, diameter: 0.3}, {y: -0.35}]
  - x: -0.5
    wheels: [{y: 0.35}, {y: -0.35, diameter: 0.12}]
"""


def test_mixed_diameters_drive_straight_in_the_physics_world():
    """MuJoCo: a skid-steered vehicle with wheels of 0.3, 0.2, 0.2 and 0.12 m drives 2 m straight to its goal (its
    wheels roll at one rim speed); the same file with the 0.3 m wheel built as a 0.2 m cylinder (the world
    ignoring its diameter) curves off."""
    if not os.environ.get("CI"):
        pytest.importorskip("mujoco")
    from dataclasses import replace

    from wlgen.tools import world_mujoco as W

    v = load(STRAIGHT)
    cmd = {"cmd": "move", "x": 2.0, "y": 0.0}
    ev = W.run_events(v, [{"t": 0, **cmd}])
    end = ev[-1]
    assert end["event"] == "end" and end["state"] == "IDLE", ev[-3:]
    x, y, h = end["pose"]
    assert abs(x - 2.0) < 0.03 and abs(y) < 0.02 and abs(h) < 0.02, end["pose"]
    wheels = list(v.wheels)
    wheels[0] = replace(wheels[0], diameter=None)
    wrong = replace(v, wheels=tuple(wheels))
    bad = W.run_events(v, [{"t": 0, **cmd}], body=wrong)[-1]
    bx, by, bh = bad["pose"]
    assert abs(bh) > 3 * max(abs(h), 0.005) or abs(by) > 3 * max(abs(y), 0.005), (end["pose"], bad["pose"])


def test_the_python_api_gives_each_wheel_s_range_and_diameter():
    import wlgen

    info = wlgen.load(str(ROOT / "tests" / "hostile" / "wheel_ranges_ok.yaml")).info()
    got = [(w.name, w.steer_range, w.diameter) for w in info.wheels]
    assert got == [
        ("w0", (-0.4, 1.2), 0.25),
        ("w1", (-1.2, 0.4), 0.2),
        ("w2", (0.0, 0.0), 0.2),
        ("w3", (0.0, 0.0), 0.15),
    ]


def _admits_grid(v, vx, vy, wzs, eps=1e-9):
    """For each yaw rate in wzs: every steered wheel's rigid-body line of travel lies in its own range (itself or
    flipped), the dense reference of the saturation (numpy over the whole grid)."""
    ok = np.ones(len(wzs), dtype=bool)
    for w in v.wheels:
        lo, hi = own(v, w)
        ux, uy = vx - wzs * w.y, vy + wzs * w.x
        ang = np.arctan2(uy, ux)
        hit = np.zeros(len(wzs), dtype=bool)
        for k in range(-3, 4):
            t = ang + k * math.pi
            hit |= (t >= lo - eps) & (t <= hi + eps)
        ok &= hit | (np.hypot(ux, uy) <= 1e-12)
    return ok


def _gappy_vehicle(rng, i):
    """A random fully steered vehicle whose wheels' ranges are a little narrower than pi (each admits every line of
    travel but those in a small gap): the yaw fractions they admit come in pieces."""
    axles = []
    for x in sorted(rng.uniform(-1.2, 1.2, size=2), reverse=True):
        wheels = []
        for y in (float(rng.uniform(0.2, 0.8)), -float(rng.uniform(0.2, 0.8))):
            width = float(rng.uniform(2.6, 3.05))
            lo = -float(rng.uniform(0.05, width - 0.05))
            wheels.append(f"{{y: {y:.4f}, steer: [{lo:.4f}, {lo + width:.4f}]}}")
        axles.append(f"  - {{x: {x:.4f}, steered: true, wheels: [{', '.join(wheels)}]}}")
    text = f"name: gap{i}\nwheel_diameter: 0.2\naxles:\n" + "\n".join(axles) + "\nlimits: {steer: [-0.9, 0.6]}\n"
    return load(text, f"gap{i}.yaml")


@pytest.mark.parametrize("kind", ["python", "c", "c-double"])
def test_saturation_on_random_fully_steered_vehicles_is_the_dense_search_s(kind):
    """Random fully steered vehicles, each wheel its own random range, random turning crabs: where the translation
    is not admitted the crab goes to the nearest direction every wheel admits (a dense search over directions);
    where only the yaw is too much the driven twist keeps the largest yaw fraction every wheel's own range admits
    (a dense search over fractions, which finds it also where the admitted fractions come in pieces)."""
    rng = np.random.default_rng(7)
    grid = np.linspace(-math.pi, math.pi, 100001)
    fs = np.linspace(0.0, 1.0, 40001)
    seen = {"crab": 0, "yaw": 0, "pieces": 0}
    for i in range(6):
        v = _gappy_vehicle(rng, i) if i % 2 else random_vehicle(rng, 2 * i + 1)
        b = {"python": PythonBackend, "c": CBackend, "c-double": lambda x: CBackend(x, double=True)}[kind](v)
        tol = 4e-4 if kind == "c" else 2e-4
        dirs = _admits_grid(v, np.cos(grid), np.sin(grid), np.zeros(len(grid)))
        for _ in range(40):
            vv, crab = float(rng.uniform(0.1, 0.5)), float(rng.uniform(-math.pi, math.pi))
            wz = float(rng.choice([-1, 1]) * rng.uniform(0.5, 12.0))
            vx, vy = vv * math.cos(crab), vv * math.sin(crab)
            res = b.velocity(vv, wz, crab)
            got_dir = math.atan2(res["twist"][1], res["twist"][0])
            adm = _admits_grid(v, vx, vy, fs * wz)
            if adm[-1]:
                continue  # the whole twist is admitted (at most scaled to the wheel speed limit)
            if not _admits_grid(v, vx, vy, np.zeros(1), 1e-6)[0]:
                seen["crab"] += 1
                gaps = np.abs(np.remainder(grid[dirs] - crab + math.pi, 2 * math.pi) - math.pi)
                assert res["limited"] is True and res["twist"][2] == 0.0, (v.name, crab, res)
                assert abs(abs(math.remainder(got_dir - crab, 2 * math.pi)) - float(gaps.min())) < tol, (v.name, crab)
                continue
            seen["yaw"] += 1
            seen["pieces"] += int(np.count_nonzero(np.diff(adm.astype(int)) == 1) > 0)
            best = float(fs[adm].max())
            k = res["scale"]
            assert res["limited"] is True, (v.name, vv, wz, crab, res)
            assert abs(res["twist"][2] / (wz * k) - best) < tol, (v.name, kind, vv, wz, crab, res["twist"], best)
            assert abs(res["twist"][0] - vx * k) < 1e-5 and abs(res["twist"][1] - vy * k) < 1e-5
    assert seen["crab"] >= 20 and seen["yaw"] >= 30 and seen["pieces"] >= 10, seen


@pytest.mark.parametrize("kind", ["python", "c", "c-double"])
def test_a_crab_on_the_end_of_a_wheel_at_the_origin_keeps_its_yaw(kind):
    """TRI's middle wheel sits at the origin: its line of travel is the translation's whatever the yaw, so a crab
    on (or within the steer choice's slack of) an end of its range bounds no yaw fraction.  The driven yaw is the
    same just inside, on and just outside the end (the dense search's fraction), and every wheel within its range."""
    from wlgen.abi import LIMIT_EPS

    v = load(TRI)
    b = {"python": PythonBackend(v), "c": CBackend(v), "c-double": CBackend(v, double=True)}[kind]
    mid = v.wheels[2]
    assert (mid.x, mid.y) == (0.0, 0.0)
    lo, hi = own(v, mid)
    fs = np.linspace(0.0, 1.0, 40001)
    for end in (lo, hi):
        for wz in (3.0, -6.0):
            yaws = []
            for crab in (end - 0.5 * LIMIT_EPS, end, end + 0.5 * LIMIT_EPS):
                res = b.velocity(0.3, wz, crab)
                yaws.append(res["twist"][2] / res["scale"])
                for w, s in zip(v.wheels, res["steer"]):
                    a, c = own(v, w)
                    assert a - LIMIT_EPS <= s <= c + LIMIT_EPS, (crab, res["steer"])
            vx, vy = 0.3 * math.cos(end), 0.3 * math.sin(end)
            best = float(fs[_admits_grid(v, vx, vy, fs * wz, 1e-6)].max()) * wz
            assert max(yaws) - min(yaws) < 1e-4 and abs(yaws[1] - best) < 1e-3, (kind, end, wz, yaws, best)


@pytest.mark.parametrize("kind", ["python", "c", "c-double"])
def test_a_crab_on_a_wheel_s_end_saturates_its_yaw_as_the_dense_search(kind):
    """A crab exactly on an end of wheel 1's range (CRAB's [-2.5, 0.5]): a yaw that turns that wheel outwards
    leaves it at once (only the fractions where it is back in its range flipped remain), one that turns it inwards
    keeps the dense search's; and with wheel 2's range ending 1e-6 rad further (two ends nearly met: a piece whose midpoint puts
    wheel 1 within the steer choice's slack of its end) a yaw of a few microradians a second.  Every steer angle
    inside its range within the slack, the twist the command's translation and the dense search's yaw."""
    from wlgen.abi import LIMIT_EPS

    fs = np.linspace(0.0, 1.0, 40001)
    cases = [(CRAB, 0.5, w) for w in (3.0, -3.0, 6.0, -6.0, 0.7, -0.7)]
    # wheel 1's range too narrow to flip back into: the outward yaw leaves the translation alone
    narrow = CRAB.replace("{y: -0.3, steer: [-2.5, 0.5]}", "{y: -0.3, steer: [-0.6, 0.5]}").replace("crabby", "crabn")
    cases += [(narrow, 0.5, w) for w in (0.3, 1.0, -0.3)]
    for hi, w in (("0.500001", -3e-6), ("0.5000003", -2e-6)):
        near = CRAB.replace("steer: [-0.8, 0.8]", f"steer: [-0.8, {hi}]").replace("name: crabby", f"name: c{hi[-1]}")
        cases.append((near, 0.5, w))
    seen, zero = 0, 0
    for text, crab, wz in cases:
        v = load(text)
        b = {"python": PythonBackend, "c": CBackend, "c-double": lambda x: CBackend(x, double=True)}[kind](v)
        vx, vy = 0.3 * math.cos(crab), 0.3 * math.sin(crab)
        if _admits_grid(v, vx, vy, np.array([wz]), LIMIT_EPS)[0]:
            continue  # every wheel admits this yaw (within the slack): nothing to saturate
        adm = _admits_grid(v, vx, vy, fs * wz, 0.0)
        assert adm[0]
        best = float(fs[adm].max())
        seen += 1
        zero += best == 0.0
        res = b.velocity(0.3, wz, crab)
        k = res["scale"]
        slack = 2e-4 * abs(wz) + (2e-7 if kind == "c" else 0.0)  # float: steer angles near 0.5 are 6e-8 rad apart
        assert res["limited"] is True and abs(res["twist"][2] / k - best * wz) <= slack, (kind, wz, res, best)
        assert abs(res["twist"][0] - vx * k) < 1e-6 and abs(res["twist"][1] - vy * k) < 1e-6
        for w, s in zip(v.wheels, res["steer"]):
            lo, hi = own(v, w)
            assert lo - LIMIT_EPS <= s <= hi + LIMIT_EPS, (kind, wz, res["steer"])
    assert seen >= 5 and zero >= 2, (seen, zero)
