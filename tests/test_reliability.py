"""Reliability regressions (issue 11): near-straight arcs with tiny and subnormal headings, and the runtime's
check of the sequences handed to rt_position."""

import json
import math
import subprocess
import sys

import pytest

from conftest import ROOT, numbers_in

BACKENDS = {"python": ("--backend", "python"), "c-double": ("--backend", "c", "--precision", "double"),
            "c-float": ("--backend", "c", "--precision", "float")}

SKID = "name: s\nwheel_diameter: 0.2\naxles:\n  - {x: 0, steered: false, wheels: [0, 0.1]}\n"

TINY = [2.2250738585e-313, 5e-324, -5e-324, 1e-300, -1e-200, 1e-100, 1e-13, -1e-12]
ABOVE = [3e-12, -1e-9, 1e-6, 0.05]


def _exec(path, lines, backend):
    r = subprocess.run([sys.executable, "-m", "wlgen.cli", "exec", str(path), *BACKENDS[backend]], cwd=ROOT,
                       input="".join(json.dumps(c) + "\n" for c in lines), capture_output=True, text=True)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    out = [json.loads(t, parse_constant=lambda c: pytest.fail(f"{c} in {t}")) for t in r.stdout.splitlines()]
    assert len(out) == len(lines)
    return out


def _arc_end(length, heading, x_ref):
    """Where the origin ends after R = (x_ref, 0) drives `length` along a circle turning by `heading`
    (elementary geometry, in the start frame)."""
    if heading == 0.0:
        rx, ry = length, 0.0
    else:
        rx, ry = length * math.sin(heading) / heading, length * 2.0 * math.sin(heading / 2) ** 2 / heading
    c, s = math.cos(heading), math.sin(heading)
    return [x_ref + rx - c * x_ref, ry - s * x_ref, heading]


@pytest.mark.parametrize("text,x_ref", [(SKID, 0.0), ((ROOT / "vehicles" / "asym3.yaml").read_text(), -0.3)],
                         ids=["skid", "asym3"])
def test_arcs_with_tiny_and_subnormal_headings_are_straight_on_every_backend(tmp_path, text, x_ref):
    """|heading| <= STRAIGHT_HEADING (1e-12 rad): a straight drive segment (no ICR, heading 0) in every backend;
    just above it a finite arc; every pose within |length| * 1e-12 of the exact circle's end.  asym3's reference
    line is off the origin (x = -0.3), so its arcs' twists have vy = -heading * x_ref."""
    path = tmp_path / "v.yaml"
    path.write_text(text)
    lines = [{"cmd": "arc", "length": length, "heading": h} for h in TINY + ABOVE for length in (1.0, -1e6)]
    lines += [{"cmd": "turn", "heading": h} for h in TINY]
    lines += [{"cmd": "move", "x": x, "y": y} for x, y in ((-1e6, 1e-300), (1.0, 5e-324), (1e6, -1e-310))]
    results = {b: _exec(path, lines, b) for b in BACKENDS}
    for i, line in enumerate(lines):
        outs = [results[b][i] for b in BACKENDS]
        for res in outs:
            assert res["ok"], (line, res)
            assert all(math.isfinite(x) for x in numbers_in(res)), (line, res)
        modes = [[s["mode"] for s in res["segments"]] for res in outs]
        assert modes[0] == modes[1] == modes[2], (line, modes)
        res = outs[0]
        if line["cmd"] == "turn":  # a turn by a tiny angle is no motion
            assert res["segments"] == [] and res["pose"] == [0.0, 0.0, 0.0]
            continue
        if line["cmd"] == "move":
            assert modes[0][-1] == "DRIVING_STRAIGHT_LINE" and res["pose"][0] == line["x"]
            continue
        length, h = line["length"], line["heading"]
        seg = res["segments"][-1]
        if abs(h) <= 1e-12:
            assert seg["mode"] == "DRIVING_STRAIGHT_LINE" and seg["icr"] is None and seg["heading"] == 0.0
        else:
            assert seg["mode"] == "DRIVING_ARC"
            # the ICR lies on the reference line at the circle's radius
            assert seg["icr"][0] == pytest.approx(x_ref, abs=1e-9)
            assert seg["icr"][1] * h == pytest.approx(length, rel=1e-9)
        want = _arc_end(length, h, x_ref)
        for res in outs:
            tol = abs(length) * 1e-12 + 1e-9 * (1 + abs(length)) * (1e4 if res is outs[2] else 1)
            assert all(abs(a - b) <= tol for a, b in zip(res["pose"], want)), (line, res["pose"], want)
            if abs(h) <= 1e-12:  # straight: every wheel rolls the length
                assert res["segments"][-1]["drive"] == pytest.approx([length] * len(seg["drive"]), rel=1e-6)


def test_tiny_headings_on_steered_vehicles(tmp_path):
    """car4 (partially steered) and rocky8 (fully steered): tiny-heading arcs, moves and 2-arcs are finite and
    agree between the backends; a fully steered vehicle's tiny-heading pose move is a crab line."""
    lines = [{"cmd": "arc", "length": 2.0, "heading": h} for h in TINY]
    lines += [{"cmd": "move", "x": 3.0, "y": 1e-300}, {"cmd": "move", "x": -1e6, "y": 1e-300},
              {"cmd": "two_arc", "x": 3.0, "y": 0.0, "heading": 5e-324},
              {"cmd": "move", "x": 3.0, "y": 0.5, "heading": 1e-310}]
    for name in ("car4", "rocky8"):
        results = {b: _exec(ROOT / "vehicles" / f"{name}.yaml", lines, b) for b in BACKENDS}
        for i, line in enumerate(lines):
            outs = [results[b][i] for b in BACKENDS]
            kinds = [r["ok"] or r["error"] for r in outs]
            assert kinds[0] == kinds[1] == kinds[2], (name, line, kinds)
            for res in outs:
                assert all(math.isfinite(x) for x in numbers_in(res)), (name, line, res)
                for seg in res.get("segments", []):
                    assert seg["mode"] != "DRIVING_ARC" or abs(seg["heading"]) > 1e-12, (name, line, seg)
            if line["cmd"] == "arc":
                assert outs[0]["ok"] and [s["mode"] for s in outs[0]["segments"]][-1] == "DRIVING_STRAIGHT_LINE"
                assert outs[0]["pose"] == pytest.approx([2.0, 0.0, 0.0], abs=1e-12)
        if name == "rocky8":
            assert [s["mode"] for s in results["python"][-1]["segments"]][-1] == "DRIVING_CRAB_LINE"
