"""Reliability regressions (issue 11): near-straight arcs with tiny and subnormal headings, and the runtime's
check of the sequences handed to rt_position."""

import json
import math
import subprocess
import sys

import pytest

from conftest import ROOT, numbers_in

BACKENDS = {
    "python": ("--backend", "python"),
    "c-double": ("--backend", "c", "--precision", "double"),
    "c-float": ("--backend", "c", "--precision", "float"),
}

SKID = "name: s\nwheel_diameter: 0.2\naxles:\n  - {x: 0, steered: false, wheels: [0, 0.1]}\n"

TINY = [2.2250738585e-313, 5e-324, -5e-324, 1e-300, -1e-200, 1e-100, 1e-13, -1e-12]
ABOVE = [3e-12, -1e-9, 1e-6, 0.05]


def _exec(path, lines, backend):
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "exec", str(path), *BACKENDS[backend]],
        cwd=ROOT,
        input="".join(json.dumps(c) + "\n" for c in lines),
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0 and r.stderr == "", r.stderr
    out = [json.loads(t, parse_constant=lambda c, t=t: pytest.fail(f"{c} in {t}")) for t in r.stdout.splitlines()]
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


@pytest.mark.parametrize(
    "text,x_ref", [(SKID, 0.0), ((ROOT / "vehicles" / "asym3.yaml").read_text(), -0.3)], ids=["skid", "asym3"]
)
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
    lines += [
        {"cmd": "move", "x": 3.0, "y": 1e-300},
        {"cmd": "move", "x": -1e6, "y": 1e-300},
        {"cmd": "two_arc", "x": 3.0, "y": 0.0, "heading": 5e-324},
        {"cmd": "move", "x": 3.0, "y": 0.5, "heading": 1e-310},
    ]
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


# ---------------------------------------------------------------------------------------------------------------
# rt_position checks the whole sequence (through ctypes, the float build the simulator loads)
# ---------------------------------------------------------------------------------------------------------------


def _counting_simulator(name):
    from wlgen.tools import simulate

    class Counting(simulate.Simulator):
        """The simulator's world, counting every motor command the runtime sends."""

        calls = 0

        def _count(self, fn, *args):
            type(self).calls += 1
            return fn(*args)

        def _steer_to(self, *a):
            return self._count(super()._steer_to, *a)

        def _drive_to(self, *a):
            return self._count(super()._drive_to, *a)

        def _drive_at(self, *a):
            return self._count(super()._drive_at, *a)

        def _set_home(self, *a):
            return self._count(super()._set_home, *a)

        def _stop_all(self, *a):
            return self._count(super()._stop_all, *a)

    from conftest import vehicle

    return Counting(vehicle(name))


def _tamperings(v, seq, drive_max):
    """(what, change) pairs: each makes a sequence the kinematics cannot produce."""
    n = v.n
    k = seq.count - 1  # the drive segment
    steered = [i for i, w in enumerate(v.wheels) if w.steered]
    fixed = [i for i, w in enumerate(v.wheels) if not w.steered]
    lo, hi = v.limits.steer
    steer_segs = [j for j in range(seq.count) if seq.segment[j].mode == 0]

    def setter(obj, field, value, index=None):
        def f(s):
            o = obj(s)
            if index is None:
                setattr(o, field, value)
            else:
                getattr(o, field)[index] = value

        return f

    seg = lambda j: lambda s: s.segment[j]  # noqa: E731
    out = [
        ("count 5", setter(lambda s: s, "count", 5)),
        ("count 2^32-1", setter(lambda s: s, "count", 2**32 - 1)),
        ("mode 5", setter(seg(k), "mode", 5)),
        ("mode -1", setter(seg(k), "mode", -1)),
        ("drive NaN", setter(seg(k), "drive", math.nan, n - 1)),
        ("drive -inf", setter(seg(k), "drive", -math.inf, 0)),
        ("drive above the bound", setter(seg(k), "drive", drive_max * 1.01, 0)),
        ("twist above the bound", setter(seg(k), "twist", -drive_max * 1.01, 1)),
        ("twist NaN", setter(seg(k), "twist", math.nan, 2)),
        ("length NaN", setter(seg(k), "length", math.nan)),
        ("heading inf", setter(seg(k), "heading", math.inf)),
        ("icr NaN", setter(seg(k), "icr", math.nan, 0)),
        ("steer NaN", setter(seg(k), "steer", math.nan, 0)),
    ]
    for i in steered[:1]:
        out += [
            ("steer above the limit", setter(seg(k), "steer", hi + 0.01, i)),
            ("steer below the limit", setter(seg(k), "steer", lo - 0.01, i)),
            ("steer 50 rad", setter(seg(k), "steer", 50.0, i)),
        ]
    for i in fixed[:1]:
        out.append(("a fixed wheel steered", setter(seg(k), "steer", 0.05, i)))
    for j in steer_segs[:1]:
        out += [
            ("a steer segment that drives", setter(seg(j), "drive", 0.5, 0)),
            ("a steer segment past the limit", setter(seg(j), "steer", hi + 1.0, steered[0])),
        ]
    return out


@pytest.mark.parametrize("name", ["car4", "rocky8", "skid6", "asym3"])
def test_rt_position_refuses_every_sequence_the_kinematics_cannot_produce(name):
    """Through ctypes: each tampering of a valid sequence is refused with WL_EINVAL (1), no motor command sent,
    the motion under way untouched; the valid one, its limits, and the longest motions of the kinematics are
    accepted."""
    import ctypes

    from conftest import vehicle
    from wlgen import abi

    v = vehicle(name)
    sim = _counting_simulator(name)
    drive_max = abi.rt_drive_max(v)
    # the bound holds every sequence the kinematics make, however long
    big = abi.INPUT_MAX
    for cmd, args in [
        ("arc", {"length": big, "heading": big}),
        ("arc", {"length": -big, "heading": -3.0}),
        ("move", {"x": -big, "y": big}),
        ("move", {"x": big, "y": -big, "heading": 3.0}),
        ("two_arc", {"x": -big, "y": big, "heading": 2.0}),
        ("turn", {"heading": -big}),
    ]:
        try:
            seq = sim.c.raw_sequence(cmd, args)
        except abi.MotionError:
            continue
        assert sim.rt_position(sim.rt, ctypes.byref(seq), sim.clock()) == 0, (cmd, args)
    sim.rt_stop(sim.rt, sim.clock())
    for _ in range(50):
        sim.rt_step(sim.rt, sim.clock())
        sim._advance()
    good = sim.c.raw_sequence("arc", {"length": 2.0, "heading": 0.2})
    assert sim.rt_position(sim.rt, ctypes.byref(good), sim.clock()) == 0
    for _ in range(3):
        sim.rt_step(sim.rt, sim.clock())
        sim._advance()
    state = sim.rt_state(sim.rt)
    assert state in (abi.State.POSITION_STEERING, abi.State.POSITION_DRIVING)
    cases = _tamperings(v, good, drive_max)
    assert len(cases) >= 13
    for what, change in cases:
        bad = type(good).from_buffer_copy(good)
        change(bad)
        before = type(sim).calls
        assert sim.rt_position(sim.rt, ctypes.byref(bad), sim.clock()) == abi.Status.EINVAL, what
        assert type(sim).calls == before and sim.rt_state(sim.rt) == state, what
    # the edges are accepted: a steered wheel at its limit, a drive just inside the bound
    edge = type(good).from_buffer_copy(good)
    k = good.count - 1
    for i, w in enumerate(v.wheels):
        if w.steered:
            edge.segment[k].steer[i] = ctypes.c_float(v.limits.steer[1]).value
            break
    edge.segment[k].drive[0] = drive_max * 0.99
    assert sim.rt_position(sim.rt, ctypes.byref(edge), sim.clock()) == 0
    assert sim.nonfinite == 0


@pytest.mark.parametrize("name", ["skid6", "car4"])
def test_moves_to_far_goals_agree_on_every_backend(name):
    """A move's arc is up to pi / sqrt 2 times its goal's distance, so beyond INPUT_MAX for far goals: every backend
    drives it (the C backends used to refuse it with invalid_command), and ends at the goal."""
    big = 1e6
    lines = [
        {"cmd": "move", "x": x, "y": y} for x, y in ((0.0, big), (-1.0, big), (big, big), (-big, -big), (1e-12, -big))
    ]
    results = {b: _exec(ROOT / "vehicles" / f"{name}.yaml", lines, b) for b in BACKENDS}
    for i, line in enumerate(lines):
        outs = [results[b][i] for b in BACKENDS]
        assert [r["ok"] for r in outs] == [True] * 3, (line, outs)
        for res in outs:
            assert abs(res["segments"][-1]["length"]) > big  # longer than any argument
            tol = 1e-9 * big if res is not outs[2] else 1e-6 * big  # float: a few roundings of 1e6 m (0.06 m each)
            assert res["pose"][:2] == pytest.approx([line["x"], line["y"]], abs=tol), (line, res["pose"])


def test_a_refused_velocity_command_drops_the_sequence_waiting_for_rest():
    """rt_position while the wheels roll brakes first (STOPPING) and starts the sequence at rest; a velocity
    command refused meanwhile stops the vehicle, so the waiting sequence must not start afterwards."""
    import io

    from wlgen import abi
    from wlgen.tools import simulate

    sim = _counting_simulator("rocky8")
    out = simulate.Output(io.StringIO())
    sim.command("velocity", {"v": 0.3, "w": 0.0}, out)
    for _ in range(100):
        sim.step(out, None)
    sim.command("arc", {"length": 1.0, "heading": 0.3}, out)
    assert sim.rt_state(sim.rt) == abi.State.STOPPING  # braking, the arc waiting
    sim.command("velocity", {"v": math.nan, "w": 0.0}, out)  # refused: invalid_command
    assert '"invalid_command"' in out.stream.getvalue()
    for _ in range(500):
        sim.step(out, None)
    assert sim.rt_state(sim.rt) == abi.State.IDLE
    assert all(abs(w.vel) < 1e-9 for w in sim.wheels)
    assert [c[1] for c in sim.commands] == [0.0] * len(sim.commands)  # the last drive set-points: the stop's 0
