"""Every numeric constant generate emits is its exact value rounded once (issue 20, point 1).

The reference is independent of wlgen's arithmetic: the vehicle file read by yaml.BaseLoader (every scalar
a string: the decimals as written), each quantity the C holds computed from those decimals by mpmath at
80 digits (the odometry pseudo-inverse by an SVD, not by the exact factorisation wlgen uses; the ICR ends
y + dx cot(limit); the wheel radii; the steer choice's first-test ranges).  Every WL_C literal in a
vehicle's four files must be printed canonically (the shortest decimal that reads back as the same
double) and lie within half an ulp of the nearest reference value: it is then that value correctly
rounded.  A literal near no reference value is an unexplained constant and fails too.

Run on the example vehicles and on the seeded random ones of tests/repro/generate_all.py.
"""

from __future__ import annotations

import math
import re
import sys

import mpmath
import pytest
import yaml

from conftest import ROOT, VEHICLES

sys.path.insert(0, str(ROOT / "tests" / "repro"))
from generate_all import random_vehicles  # noqa: E402

from wlgen import abi
from wlgen.codegen import emit_c
from wlgen.frontend import spec
from wlgen.frontend.model import parse_vehicle

DPS = 80
LITERAL = re.compile(r"WL_C\(([^()]*)\)")


def M(text) -> mpmath.mpf:
    with mpmath.workdps(DPS):
        return mpmath.mpf(str(text))


def _pinv(rows):
    """Moore-Penrose pseudo-inverse by an SVD at DPS digits."""
    with mpmath.workdps(DPS):
        A = mpmath.matrix(rows)
        U, S, V = mpmath.svd_r(A, full_matrices=False)
        tol = mpmath.mpf(10) ** (-DPS // 2)
        k = len(S)
        P = mpmath.zeros(A.cols, A.rows)
        for i in range(k):
            if S[i] > tol:
                for r in range(A.cols):
                    for c in range(A.rows):
                        P[r, c] += V[i, r] * U[c, i] / S[i]
        return [[P[r, c] for c in range(A.rows)] for r in range(A.cols)]


def reference_values(text: str) -> list:
    """Every exact value a vehicle's generated C may hold, from its file's decimals (strings)."""
    doc = yaml.load(text, Loader=yaml.BaseLoader)
    vals = [M(0), M(1), M(2), M("0.5")]
    with mpmath.workdps(DPS):

        def add(*xs):
            for x in xs:
                vals.extend([x, -x])

        # the numbers of the file and the defaults of its sections
        sections = {}
        for name, sec in spec.SECTIONS.items():
            given = doc.get(name) or {}
            sections[name] = {}
            for key in sec.keys:
                raw = given.get(key.name, key.default)
                if isinstance(raw, (list, tuple)):
                    sections[name][key.name] = [M(v) for v in raw]
                    add(*sections[name][key.name])
                elif raw is not None and key.kind == "number":
                    sections[name][key.name] = M(raw)
                    add(sections[name][key.name])
        d = M(doc["wheel_diameter"])
        add(d, d / 2)
        k = M(doc["skid"]["track_factor"]) if "skid" in doc else M(1)
        wheels = []
        for axle in doc["axles"]:
            steered = str(axle.get("steered", "false")).lower() == "true"
            for w in axle["wheels"]:
                y = M(w["y"] if isinstance(w, dict) else w)
                wheels.append((M(axle["x"]), y * k, steered))
        fixed = sorted({x for x, _, s in wheels if not s})
        steered_any = any(s for *_, s in wheels)
        if not steered_any or (fixed and fixed[-1] - fixed[0] > 1e-9):
            kind = "skid"
        else:
            kind = "fully" if not fixed else "partially"
        xr = fixed[0] if kind == "partially" else M(0)
        for x, y, _ in wheels:
            add(x, y, x - xr)
        add(xr)
        # odometry
        if kind == "skid":
            Px = _pinv([[1, -y] for _, y, _ in wheels])
            odo = sum(Px, [])
        else:
            rows = []
            for x, y, _ in wheels:
                rows += [[1, 0, -y], [0, 1, x]]
            odo = sum(_pinv(rows), [])
        add(*odo)
        # the farthest wheel, the drive bound of rt_position
        rmax = max(mpmath.sqrt(x * x + y * y) for x, y, _ in wheels)
        dr = abs(xr) + max(mpmath.sqrt((x - xr) ** 2 + y * y) for x, y, _ in wheels)
        add(rmax, M(repr(abi.RT_DRIVE_FACTOR)) * M(repr(abi.INPUT_MAX)) * (1 + dr))
        # the steer limits, the ICR set's ends, the steer choice's first tests
        lo, hi = sections["limits"]["steer"]
        eps, fb, margin = M(repr(abi.LIMIT_EPS)), M(repr(abi.FAST_BOUND)), M(repr(abi.INNER_MARGIN))
        pi = +mpmath.pi
        if kind != "skid":
            for x, y, s in wheels:
                if s and x != xr:
                    add(y + (x - xr) * mpmath.cot(lo), y + (x - xr) * mpmath.cot(hi))
        add(max(lo - eps, -fb), min(hi + eps, fb))
        ranges = [(max(lo, hi + eps - pi), min(hi, lo - eps + pi)), (max(lo, -fb), min(hi, fb)), (lo, hi)]
        for a, b in ranges:
            add((a + b) / 2, (b - a) / 2 - margin)
    return vals


def _literals(files: dict):
    for rel, text in files.items():
        code = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)  # the examples in the comments are not constants
        code = re.sub(r"//[^\n]*", " ", code)
        for m in LITERAL.finditer(code):
            yield rel, m.group(1)


def check(text: str, label: str):
    v = parse_vehicle(text, label)
    refs = reference_values(text)
    files = emit_c.generate(v)
    bad = []
    for rel, lit in _literals(files):
        if lit == "x" or lit.startswith("-"):
            continue  # the macro's own definition; negatives are written (-WL_C(x))
        x = float(lit)
        canonical = repr(x) if ("e" in repr(x) or "." in repr(x)) else repr(x) + ".0"
        if lit != canonical:
            bad.append(f"{rel}: WL_C({lit}) is not the canonical form WL_C({canonical})")
            continue
        with mpmath.workdps(DPS):
            near = min(refs, key=lambda r: abs(r - x))
            err = abs(mpmath.mpf(x) - near)
            half_ulp = mpmath.mpf(math.ulp(x)) / 2 if x != 0 else mpmath.mpf(0)
            if near != 0 and err > abs(near) * 1e-9:
                bad.append(f"{rel}: WL_C({lit}) is near no value this vehicle's C should hold (nearest {near})")
            elif err > half_ulp * (1 + mpmath.mpf(10) ** -30):
                bad.append(
                    f"{rel}: WL_C({lit}) is {float(err / mpmath.mpf(math.ulp(x))):.3g} ulp from its exact "
                    f"value {mpmath.nstr(near, 25)}; correctly rounded: {repr(float(near))}"
                )
    assert not bad, "\n".join(bad[:20])


@pytest.mark.parametrize("name", VEHICLES)
def test_example_vehicle_constants_are_exact_values_rounded_once(name):
    path = ROOT / "vehicles" / f"{name}.yaml"
    check(path.read_text(), f"vehicles/{name}.yaml")


@pytest.mark.parametrize("i", range(24))
def test_random_vehicle_constants_are_exact_values_rounded_once(i):
    files = random_vehicles(24, 2026)
    name = sorted(files)[i] if i < len(files) else pytest.skip("fewer random vehicles")
    check(files[name], f"{name}.yaml")


def test_the_reference_detects_a_last_digit_off():
    """The check itself: car4's odometry entry 15/136 printed one ulp off (as numpy's pinv gave it) fails."""
    text = (ROOT / "vehicles" / "car4.yaml").read_text()
    refs = reference_values(text)
    with mpmath.workdps(DPS):
        exact = M(15) / 136
        assert min(abs(r - exact) for r in refs) < mpmath.mpf(10) ** -60
    good = repr(float(exact))
    assert good == "0.11029411764705882"
    off = math.nextafter(float(exact), 0.0)
    with mpmath.workdps(DPS):
        assert abs(mpmath.mpf(off) - exact) > mpmath.mpf(math.ulp(off)) / 2
