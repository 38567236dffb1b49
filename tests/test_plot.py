"""``wlgen plot``: every picture on every example vehicle, checked by what it draws.

Each drawn element has a gid (an ``id`` in the SVG); the counts are checked against the vehicle file and
the exec result, and the drawn coordinates against geometry the test works out itself (the goal the command
asked for, circles about each ICR, the car's tightest radius from its steer limit, the trace file's own
numbers).  Bad commands and traces give one-line errors with the documented exit status.
"""

from __future__ import annotations

import glob
import importlib.util
import io
import json
import math
import os
import re
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest
import yaml

if importlib.util.find_spec("matplotlib") is None:  # a developer's machine without it skips; CI (the test extra) fails
    if os.environ.get("CI"):
        raise ImportError("matplotlib is not installed: CI must run tests/test_plot.py (pip install -e '.[test]')")
    pytest.skip("matplotlib not installed (python3 -m pip install -e '.[plot]')", allow_module_level=True)

from wlgen.frontend.model import load_vehicle
from wlgen.tools import plot, simulate
from wlgen.tools import trace as trace_file

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VEHICLES = sorted(os.path.basename(p)[:-5] for p in glob.glob(os.path.join(ROOT, "vehicles", "*.yaml")))
#: From the files themselves: (wheels, steered wheels, axles, class).
EXPECTED = {
    "asym3": (5, 2, 2, "partially steered"),
    "car4": (4, 2, 2, "partially steered"),
    "corner6": (6, 4, 3, "partially steered"),
    "diff2": (2, 0, 1, "skid steered"),
    "rocky8": (6, 6, 3, "fully steered"),
    "skid6": (6, 0, 3, "skid steered"),
}
MOVE = {"cmd": "move", "x": 3.0, "y": 1.0, "heading": 0.4}  # every example vehicle reaches it


def vehicle(name):
    return load_vehicle(os.path.join(ROOT, "vehicles", f"{name}.yaml"), f"vehicles/{name}.yaml")


def svg_ids(path):
    """Ids of the SVG's elements (matplotlib writes an artist's gid as the id of its group)."""
    data = open(path, "rb").read()
    assert 5_000 < len(data) < 2_000_000, len(data)
    root = ET.fromstring(data)
    assert root.tag.endswith("svg")
    w, h = (float(re.match(r"[\d.]+", root.get(k)).group()) for k in ("width", "height"))
    assert 300 < w < 2500 and 200 < h < 2500, (w, h)
    return [el.get("id") for el in root.iter() if el.get("id")], data.decode()


def count(ids, pattern):
    return sum(1 for i in ids if re.fullmatch(pattern, i))


def by_gid(fig, gid):
    found = [a for a in fig.findobj() if a.get_gid() == gid]
    assert len(found) == 1, (gid, len(found))
    return found[0]


def xy(line):
    return list(zip(line.get_xdata(), line.get_ydata()))


def on_pose(pose, x, y):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return pose[0] + c * x - s * y, pose[1] + s * x + c * y


def run_cli(*args, **kw):
    return subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "plot", *args], cwd=ROOT, capture_output=True, text=True, timeout=120, **kw
    )


def assert_one_line_error(r, status, *words):
    assert r.returncode == status, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wlgen: error: "), r.stderr
    assert "Traceback" not in r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])


# ------------------------------------------------------------------------------------------------ the vehicle


@pytest.mark.parametrize("name", VEHICLES)
def test_vehicle_picture(name, tmp_path):
    n, steered, axles, kind = EXPECTED[name]
    v = vehicle(name)
    fig = plot.plot_vehicle(v)
    out = tmp_path / f"{name}.svg"
    plot.save(fig, str(out))
    ids, text = svg_ids(out)
    assert count(ids, r"wheel_\d+") == n
    assert count(ids, r"label_\d+") == n
    assert count(ids, r"steerlim_\d+") == steered and count(ids, r"steerlim_\d+_rev") == steered
    assert count(ids, r"axle_\d+") == axles
    for gid in ("body", "refline", "refpoint", "axis_x", "axis_y", "origin"):
        assert gid in ids, gid
    assert count(ids, r"icr_set_\d+") >= 1
    assert kind in text and name in text  # the class in the title
    src = open(os.path.join(ROOT, "vehicles", f"{name}.yaml")).read()
    for wname in re.findall(r"name: (\w+)\}", src):
        assert wname in text
    # The reference point sits on the reference line, which is the fixed axle's x where there is one.
    (rx,), (ry,) = by_gid(fig, "refpoint").get_xdata(), by_gid(fig, "refpoint").get_ydata()
    assert ry == 0.0 and set(by_gid(fig, "refline").get_xdata()) == {rx}
    doc = yaml.safe_load(src)
    fixed = {a["x"] for a in doc["axles"] if not a.get("steered")}
    if kind == "partially steered":
        assert fixed == {rx}


def test_car_icr_set_starts_at_its_tightest_radius():
    """car4: the inner front wheel (2.6, 0.78) at its 0.6 rad limit rolls about y = 0.78 + 2.6 / tan(0.6)."""
    fig = plot.plot_vehicle(vehicle("car4"))
    rho = 0.78 + 2.6 / math.tan(0.6)
    ends = sorted(abs(y) for k in range(2) for y in by_gid(fig, f"icr_set_{k}").get_ydata())
    assert min(ends) == pytest.approx(rho, rel=1e-9)
    gap = by_gid(fig, "icr_gap_0").get_ydata()
    assert sorted(gap) == pytest.approx([-rho, rho], rel=1e-9)
    for w in (0, 1):  # the wedges span exactly the steer limits, forward and reversed
        wedge = by_gid(fig, f"steerlim_{w}")
        assert (wedge.theta1, wedge.theta2) == pytest.approx((math.degrees(-0.6), math.degrees(0.6)))


# ------------------------------------------------------------------------------------------------ a move


@pytest.mark.parametrize("name", VEHICLES)
def test_move_picture(name, tmp_path):
    v = vehicle(name)
    line = json.dumps(MOVE)
    fig, res, status = plot.plot_command(v, line)
    assert status == 0 and res["ok"]
    exec_res = json.loads(
        subprocess.run(
            [sys.executable, "-m", "wlgen.cli", "exec", f"vehicles/{name}.yaml"],
            cwd=ROOT,
            input=line + "\n",
            capture_output=True,
            text=True,
            timeout=120,
        ).stdout
    )
    drive = [s for s in exec_res["segments"] if s["mode"] != "STEERING_IN_PLACE"]
    out = tmp_path / "m.svg"
    plot.save(fig, str(out))
    ids, text = svg_ids(out)
    assert count(ids, r"path_wheel_\d+") == v.n and "path_origin" in ids
    assert count(ids, r"outline_\d+") == len(drive) + 1  # start, each boundary, goal
    assert count(ids, r"outline_\d+_wheel_\d+") == (len(drive) + 1) * v.n
    arcs = [s for s in drive if s["icr"] is not None]
    assert count(ids, r"icr_\d+") == len(arcs)
    for seg in drive:  # the legend: every segment's length and steer angles
        assert f"length {seg['length']:.3f} m" in text
        assert "[" + ", ".join(f"{x:.3f}" for x in seg["steer"]) + "]" in text
    if "cost" in exec_res:
        assert f"cost {exec_res['cost']:.3f} m" in text
    # Geometry: the origin ends at the goal asked, each wheel at the goal pose's wheel, each arc a circle.
    goal = (MOVE["x"], MOVE["y"], MOVE["heading"])
    origin = xy(by_gid(fig, "path_origin"))
    assert origin[0] == (0.0, 0.0) and origin[-1] == pytest.approx(goal[:2], abs=1e-9)
    S = plot.SEGMENT_SAMPLES
    for i, w in enumerate(v.wheels):
        pts = xy(by_gid(fig, f"path_wheel_{i}"))
        assert len(pts) == 1 + S * len(drive)
        assert pts[0] == pytest.approx((w.x, w.y)) and pts[-1] == pytest.approx(on_pose(goal, w.x, w.y), abs=1e-9)
        for k, seg in enumerate(drive):
            if seg["icr"] is None:
                continue
            c = by_gid(fig, f"icr_{k}")
            cx, cy = c.get_xdata()[0], c.get_ydata()[0]
            r = [math.hypot(px - cx, py - cy) for px, py in pts[k * S : (k + 1) * S + 1]]
            assert max(r) - min(r) <= 1e-9 * max(1.0, max(r)), (i, k)


def test_velocity_and_forward_pictures_on_every_vehicle(tmp_path):
    for name in VEHICLES:
        v = vehicle(name)
        fig, res, status = plot.plot_command(v, '{"cmd":"velocity","v":0.2,"w":0.1}')
        assert status == 0
        out = tmp_path / f"v_{name}.svg"
        plot.save(fig, str(out))
        ids, text = svg_ids(out)
        assert count(ids, r"wheelvec_\d+") == v.n and count(ids, r"path_wheel_\d+") == v.n
        assert ("icr_0" in ids) == (res["twist"][2] != 0.0)
        # Rigid body: each wheel's velocity arrow is perpendicular to the line from the ICR to the wheel.
        icr = by_gid(fig, "icr_0")
        cx, cy = icr.get_xdata()[0], icr.get_ydata()[0]
        for i, w in enumerate(v.wheels):
            a = by_gid(fig, f"wheelvec_{i}")
            (x0, y0), (x1, y1) = a.ends
            assert (x0, y0) == pytest.approx((w.x, w.y))
            if v.kind == "skid steered":  # the wheels roll along x: their speed grows with the distance cy - y
                assert y1 == pytest.approx(y0) and (x1 - x0) / (cy - w.y) == pytest.approx(
                    (by_gid(fig, "wheelvec_0").ends[1][0] - v.wheels[0].x) / (cy - v.wheels[0].y)
                )
                continue
            dot = (x1 - x0) * (w.x - cx) + (y1 - y0) * (w.y - cy)
            assert abs(dot) <= 1e-6 * math.hypot(x1 - x0, y1 - y0) * math.hypot(w.x - cx, w.y - cy) + 1e-12
        # Forward: every wheel rolled 0.5 m straight ahead: the fitted motion is 0.5 m straight ahead.
        cmd = {"cmd": "forward", "steer": [0.0] * v.n, "drive": [0.5] * v.n}
        fig, res, status = plot.plot_command(v, json.dumps(cmd))
        assert status == 0
        out = tmp_path / f"f_{name}.svg"
        plot.save(fig, str(out))
        ids, _ = svg_ids(out)
        assert count(ids, r"wheelvec_\d+") == v.n and count(ids, r"fitvec_\d+") == v.n
        assert xy(by_gid(fig, "path_origin"))[-1] == pytest.approx((0.5, 0.0), abs=1e-9)


def test_refused_and_bad_commands_draw_the_vehicle_with_the_error(tmp_path):
    v = vehicle("car4")
    fig, res, status = plot.plot_command(v, '{"cmd":"crab","x":1,"y":1}')
    assert status == plot.EXIT_REFUSED and res["error"] == "unsupported"
    out = tmp_path / "e.svg"
    plot.save(fig, str(out))
    ids, text = svg_ids(out)
    assert count(ids, r"wheel_\d+") == 4 and "unsupported" in text and "fully steered" in text
    assert "error_title" in ids
    # The CLI: the picture is written, one line says why, exit 1 (refused) or 2 (not a command).
    r = run_cli(
        "vehicles/car4.yaml", "--cmd", '{"cmd":"two_arc","x":1,"y":0,"heading":1}', "-o", str(tmp_path / "n.svg")
    )
    assert_one_line_error(r, 1, "no_solution")
    assert "no_solution" in svg_ids(tmp_path / "n.svg")[1]
    r = run_cli("vehicles/car4.yaml", "--cmd", '{"cmd":"arc","length":1', "-o", str(tmp_path / "b.svg"))
    assert_one_line_error(r, 2, "invalid_command", "not JSON")
    assert "invalid_command" in svg_ids(tmp_path / "b.svg")[1]
    r = run_cli(
        "vehicles/rocky8.yaml", "--cmd", '{"cmd":"arc","length":1,"heading":0.5}', "-o", str(tmp_path / "ok.png")
    )
    assert r.returncode == 0 and r.stdout.strip() == str(tmp_path / "ok.png"), r.stderr
    data = (tmp_path / "ok.png").read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    w, h = struct.unpack(">II", data[16:24])
    assert 400 < w < 3000 and 300 < h < 3000 and len(data) > 20_000


def test_cmd_from_standard_input(tmp_path):
    r = run_cli(
        "vehicles/rocky8.yaml",
        "--cmd",
        "-",
        "-o",
        str(tmp_path / "s.svg"),
        input='\n{"cmd":"turn","heading":1}\n{"cmd":"nonsense"}\n',
    )
    assert r.returncode == 0, r.stderr
    ids, text = svg_ids(tmp_path / "s.svg")
    assert "turn heading=1" in text and "TURNING_IN_PLACE" in text and count(ids, r"outline_\d+") == 2
    r = run_cli("vehicles/rocky8.yaml", "--cmd", "-", "-o", str(tmp_path / "e.svg"), input="")
    assert_one_line_error(r, 2, "invalid_command")


def test_cli_usage_errors(tmp_path):
    assert_one_line_error(run_cli("vehicles/car4.yaml"), 2, "-o FILE")
    assert_one_line_error(run_cli("vehicles/car4.yaml", "-o", str(tmp_path / "x.jpg")), 2, ".png or .svg", ".jpg")
    assert_one_line_error(run_cli("vehicles/nope.yaml", "-o", str(tmp_path / "x.svg")), 2, "nope.yaml")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    assert_one_line_error(run_cli("vehicles/car4.yaml", "--show", env=env), 2, "display")
    # a folder that does not exist: named, with what to do, before any drawing (exit 2, as every bad path)
    assert_one_line_error(run_cli("vehicles/car4.yaml", "-o", str(tmp_path / "no" / "x.svg")), 2, "mkdir -p")


def test_missing_matplotlib_says_what_to_install(tmp_path):
    code = (
        "import sys; sys.modules['matplotlib'] = None; from wlgen.cli import main; "
        f"sys.exit(main(['plot', 'vehicles/car4.yaml', '-o', {str(tmp_path / 'x.svg')!r}]))"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert_one_line_error(r, 2, "matplotlib is not installed", "pip install matplotlib")
    assert not (tmp_path / "x.svg").exists()


# ------------------------------------------------------------------------------------------------ a trace


def simulate_trace(v, events, path):
    lines = io.BytesIO("".join(json.dumps(e) + "\n" for e in events).encode())
    simulate.run(v, lines, io.StringIO(), trace_path=str(path))
    return [json.loads(x) for x in open(path)]


@pytest.mark.parametrize("name", VEHICLES)
def test_trace_picture(name, tmp_path):
    v = vehicle(name)
    events = [
        {"t": 0, **MOVE, "x": 1.0, "y": 0.3, "heading": 0.2},
        {"t": 40, "cmd": "velocity", "v": 0.1, "w": 0.05},
        {"t": 42, "cmd": "stop"},
        {"t": 45, "cmd": "end"},
    ]
    trace = tmp_path / "t.jsonl"
    rows = simulate_trace(v, events, trace)
    fig = plot.plot_trace(v, str(trace))
    out = tmp_path / "t.svg"
    plot.save(fig, str(out))
    ids, text = svg_ids(out)
    for key in ("steer_cmd", "steer", "speed_cmd", "wheel_speed"):
        assert count(ids, rf"{key}_\d+") == v.n, key
    for gid in ("trace_true", "trace_crude", "trace_odometry", "outline_start", "outline_end"):
        assert gid in ids
    changes = [r for j, r in enumerate(rows) if j == 0 or r["state"] != rows[j - 1]["state"]]
    assert count(ids, r"state_\d+_xy") == len(changes) and len(changes) >= 4
    assert count(ids, r"state_\d+_steer_\d+") == len(changes) * v.n
    for r in changes:
        assert r["state"] in text

    def rounded(x):
        return round(x, trace_file.TRACE_DECIMALS)

    true = xy(by_gid(fig, "trace_true"))
    assert true[0] == tuple(map(rounded, rows[0]["pose"][:2])) and true[-1] == tuple(map(rounded, rows[-1]["pose"][:2]))
    # What is drawn is the trace's own numbers to TRACE_DECIMALS, thinned to at most 2 * TRACE_POINTS ticks, the
    # last one kept, a run of equal values drawn as its first and last tick.
    drawn = list(zip(by_gid(fig, f"steer_{v.n - 1}").get_xdata(), by_gid(fig, f"steer_{v.n - 1}").get_ydata()))
    assert len(drawn) <= 2 * trace_file.TRACE_POINTS and drawn[-1] == (
        rows[-1]["t"],
        rounded(rows[-1]["steer"][v.n - 1]),
    )
    table = {r["t"]: rounded(r["steer"][v.n - 1]) for r in rows}
    assert all(table[t] == y for t, y in drawn)
    ticks = [r["t"] for r in trace_file.read_trace(str(trace), v.n).rows]  # the ticks drawn, after thinning
    at = {t: j for j, t in enumerate(ticks)}
    held = [
        t
        for t, y in drawn[1:-1]
        if 0 < at[t] < len(ticks) - 1 and table[ticks[at[t] - 1]] == y == table[ticks[at[t] + 1]]
    ]
    assert not held, f"ticks drawn inside a run of equal values: {held[:5]}"


def test_long_trace_thinned_and_extra_fields_drawn(tmp_path):
    """A physics engine's extra fields are accepted; a `*pose` field is drawn as one more path; 20k ticks drawn
    as at most 2 * TRACE_POINTS samples, the first and last kept."""
    v = vehicle("diff2")
    path = tmp_path / "long.jsonl"
    with open(path, "w") as fh:
        for k in range(20_000):
            t = k * 0.01
            row = {
                "t": t,
                "state": "VELOCITY_DRIVING" if k else "IDLE",
                "pose": [0.1 * t, 0.0, 0.0],
                "steer": [0.0, 0.0],
                "wheel_speed": [0.1, 0.1],
                "mujoco_pose": [0.1 * t, 0.001 * t, 0.0],
                "wheel_slip": [0.01, 0.02],
                "contact": {"force": [1, 2]},
            }
            fh.write(json.dumps(row) + "\n")
    fig = plot.plot_trace(v, str(path))
    true = xy(by_gid(fig, "trace_true"))
    assert len(true) <= 2 * trace_file.TRACE_POINTS and true[0] == (0.0, 0.0)
    assert true[-1] == pytest.approx((0.1 * 199.99, 0.0))
    assert xy(by_gid(fig, "trace_mujoco_pose"))[-1] == pytest.approx((19.999, 0.19999))


def test_trace_with_only_the_older_fields(tmp_path):
    """A trace without speed_cmd and the estimates (an older simulate, another simulator) still draws what it has."""
    v = vehicle("car4")
    path = tmp_path / "old.jsonl"
    path.write_text(
        "".join(
            json.dumps(
                {
                    "t": k * 0.1,
                    "state": "IDLE",
                    "steer_cmd": [0.1] * 4,
                    "drive_cmd": [0.0] * 4,
                    "steer": [0.1] * 4,
                    "wheel_speed": [0.0] * 4,
                    "pose": [0.0, 0.0, 0.0],
                }
            )
            + "\n"
            for k in range(5)
        )
    )
    out = tmp_path / "old.svg"
    plot.save(plot.plot_trace(v, str(path)), str(out))
    ids, _ = svg_ids(out)
    assert "trace_true" in ids and "trace_crude" not in ids and "trace_odometry" not in ids
    assert (
        count(ids, r"steer_cmd_\d+") == 4 and count(ids, r"speed_cmd_\d+") == 0 and count(ids, r"wheel_speed_\d+") == 4
    )


@pytest.mark.parametrize(
    "content, where, words",
    [
        ('{"t":0,"pose":[0,0,0]}\n{"t":0.01,"pose":[0,0,0]}\nnot json\n', 3, ["not JSON"]),
        ('{"t":0,"pose":[0,0]}\n', 1, ["'pose'", "3 finite numbers"]),
        ('{"t":0,"pose":[0,0,NaN]}\n', 1, ["not JSON"]),
        ('{"t":0,"pose":[0,0,0],"steer":[0,0,0]}\n', 1, ["'steer'", "one number per wheel (4)", "another vehicle"]),
        ('{"t":1,"pose":[0,0,0]}\n{"t":0.5,"pose":[0,0,0]}\n', 2, ["goes back"]),
        ('{"t":0,"state":"IDLE"}\n', 1, ["missing field 'pose'"]),
        ('{"t":0,"event":"state","state":"IDLE"}\n', 1, ["simulate"]),
        ("[1,2]\n", 1, ["JSON object"]),
        ('{"t":"x","pose":[0,0,0]}\n', 1, ["'t'"]),
        ("\n\n", None, ["no ticks"]),
    ],
)
def test_malformed_trace_one_line_error(tmp_path, content, where, words):
    path = tmp_path / "bad.jsonl"
    path.write_text(content)
    r = run_cli("vehicles/car4.yaml", "--trace", str(path), "-o", str(tmp_path / "x.svg"))
    head = f"{path}:{where}:" if where else f"{path}:"
    assert_one_line_error(r, 2, head, *words)
    assert not (tmp_path / "x.svg").exists()


def test_trace_missing_file(tmp_path):
    r = run_cli("vehicles/car4.yaml", "--trace", str(tmp_path / "none.jsonl"), "-o", str(tmp_path / "x.svg"))
    assert_one_line_error(r, 2, "none.jsonl", "cannot read")


# ------------------------------------------------------------------------------------------------ docs pictures


def test_svg_reproducible(tmp_path):
    """Fixed ids, no date, no matplotlib version: the same picture twice is the same bytes (so committed images
    do not churn)."""
    v = vehicle("rocky8")
    for k in range(2):
        plot.save(plot.plot_command(v, json.dumps(MOVE))[0], str(tmp_path / f"{k}.svg"))
    a, b = (tmp_path / "0.svg").read_bytes(), (tmp_path / "1.svg").read_bytes()
    assert a == b and b"<dc:date>" not in a
    assert b"atplotlib v" not in a and b"<dc:creator>" not in a, "the matplotlib version is in the file"


def _noisy(value, k):
    """value with a last-digit change (a few ulps, the sign alternating), nested lists and dicts too."""
    if isinstance(value, float) and value != 0.0:
        return value * (1.0 + (-1) ** k * 3e-15)
    if isinstance(value, list):
        return [_noisy(x, k + j) for j, x in enumerate(value)]
    if isinstance(value, dict):
        return {key: (x if key == "t" else _noisy(x, k + j)) for j, (key, x) in enumerate(value.items())}
    return value


@pytest.mark.parametrize("name", ["car4", "rocky8"])
def test_trace_picture_ignores_last_digit_noise(tmp_path, name):
    """A trace whose every number is off by a few ulps (another CPU, compiler or libm; exact arithmetic in the
    compiler) draws the same bytes: the reader rounds to TRACE_DECIMALS, the lines are not simplified by
    matplotlib (whose vertex choice such noise could flip) and the title's errors are in mm to that resolution."""
    v = vehicle(name)
    for k in "ab":
        (tmp_path / k).mkdir()
    rows = simulate_trace(v, [{"t": 0, **MOVE}], tmp_path / "a" / "t.jsonl")  # the same name: it is in the title
    noisy = [_noisy(r, k) for k, r in enumerate(rows)]
    assert noisy != rows
    (tmp_path / "b" / "t.jsonl").write_text("".join(json.dumps(r) + "\n" for r in noisy))
    pictures = []
    for k in "ab":
        plot.save(plot.plot_trace(v, str(tmp_path / k / "t.jsonl")), str(tmp_path / k / "t.svg"))
        pictures.append((tmp_path / k / "t.svg").read_bytes())
    assert pictures[0] == pictures[1]


def test_svg_differences_compares_what_shows(tmp_path):
    """The comparison of the freshness tests: coordinates to SVG_TOLERANCE px, gids and text exactly (text's
    numbers to their last digit), matplotlib's made-up ids, metadata and font fallbacks not at all."""
    v = vehicle("car4")
    plot.save(plot.plot_command(v, json.dumps(MOVE))[0], str(tmp_path / "a.svg"))
    a = (tmp_path / "a.svg").read_text()
    assert plot.SVG_TOLERANCE == 0.01
    assert plot.svg_differences(a, a) == []
    m = re.search(r'<g id="path_origin">\s*<path d="M ([\d.]+) ', a)
    x = float(m.group(1))

    def moved(dx):
        return a[: m.start(1)] + f"{x + dx:f}" + a[m.end(1) :]

    assert plot.svg_differences(a, moved(0.004)) == []
    assert plot.svg_differences(a, moved(0.03)) and "tolerance 0.01" in plot.svg_differences(a, moved(0.03))[0]
    assert plot.svg_differences(a, a.replace('id="goal"', 'id="goal2"'))
    assert plot.svg_differences(a, a.replace("heading=0.4</text>", "heading=0.5</text>"))
    assert plot.svg_differences(a, a.replace('d="M ', 'd="M 1 1 L ', 1))  # one more vertex
    clip = re.search(r'id="(p[0-9a-f]{10})"', a).group(1)
    renamed = a.replace(clip, "p0123456789").replace('id="patch_1"', 'id="patch_99"')
    renamed = renamed.replace("'DejaVu Sans', ", "").replace("<dc:format>", "<dc:title>v9</dc:title><dc:format>")
    assert renamed != a and plot.svg_differences(a, renamed) == []
    assert plot.svg_differences(a, a.replace("fill: #4a6f8a", "fill: #4a6f8b", 1))  # a colour shows
    text = re.search(r">([^<>]*\d\.\d{3}[^<>]*)</text>", a)
    num = re.search(r"\d\.(\d{3})", text.group(1))
    last = int(num.group(1)[-1])
    one_off = text.group(1)[: num.end() - 1] + str((last + 1) % 10 if last < 9 else 8) + text.group(1)[num.end() :]
    assert plot.svg_differences(a, a[: text.start(1)] + one_off + a[text.end(1) :]) == []  # a rounding the other way
    assert plot.svg_differences(a, a.replace("heading=0.4</text>", "heading=0.5</text>"))  # short numbers exactly


@pytest.mark.parametrize("entry", plot.DOCS, ids=[os.path.basename(rel)[:-5] for rel, _ in plot.DOCS])
def test_committed_docs_images_are_fresh(tmp_path, monkeypatch, entry):
    """The committed pictures show what a fresh `python3 -m wlgen.tools.plot --docs docs/images` draws: the same
    elements and gids, coordinates within plot.SVG_TOLERANCE (0.01 px), the same text (its numbers to their
    last digit). Not bytes: another matplotlib may format numbers or styles differently."""
    monkeypatch.setattr(plot, "DOCS", (entry,))
    written = plot.docs_images(str(tmp_path), ROOT)
    assert len(written) == 3
    for path in written:
        committed = os.path.join(ROOT, "docs", "images", os.path.basename(path))
        assert os.path.exists(committed), f"{committed} missing: run python3 -m wlgen.tools.plot --docs docs/images"
        diff = plot.svg_differences(open(committed, "rb").read(), open(path, "rb").read())
        assert not diff, f"{committed} is stale (run python3 -m wlgen.tools.plot --docs docs/images):\n" + "\n".join(
            diff
        )


def test_trace_records_commanded_speeds_and_both_estimates(tmp_path):
    """simulate --trace: speed_cmd is the velocity set-point (the wheels reach it), 0 after a stop; both estimates."""
    v = vehicle("diff2")
    exec_res = json.loads(
        subprocess.run(
            [sys.executable, "-m", "wlgen.cli", "exec", "vehicles/diff2.yaml"],
            cwd=ROOT,
            input='{"cmd":"velocity","v":0.1,"w":0.5}\n',
            capture_output=True,
            text=True,
            timeout=120,
        ).stdout
    )
    rows = simulate_trace(
        v,
        [
            {"t": 0, "cmd": "velocity", "v": 0.1, "w": 0.5},
            {"t": 0.9, "cmd": "stop"},  # before its 1 s watchdog
            {"t": 2.5, "cmd": "end"},
        ],
        tmp_path / "v.jsonl",
    )
    at = {round(r["t"], 6): r for r in rows}
    mid, end = at[0.8], rows[-1]
    assert mid["speed_cmd"] == pytest.approx(exec_res["speed"], rel=1e-6)  # float C against Python
    assert mid["wheel_speed"] == pytest.approx(mid["speed_cmd"], rel=1e-6)
    assert end["speed_cmd"] == [0.0, 0.0] and max(abs(s) for s in end["wheel_speed"]) < 1e-9
    for r in (mid, end):
        assert len(r["crude_pose"]) == 3 and len(r["odometry"]) == 3
    assert end["odometry"] == pytest.approx(end["pose"], abs=2e-3)


def test_hostile_exec_lines_draw_with_their_status(tmp_path):
    """tests/hostile/exec_lines.tsv (outcome<TAB>line) on rocky8: every line that plans draws, and errors draw the
    vehicle with the error code in the title; exit status 0 for ok, 2 for invalid_command, 1 for a refusal."""
    lines = [
        tuple(x.split("\t", 1))
        for x in open(os.path.join(ROOT, "tests", "hostile", "exec_lines.tsv")).read().splitlines()
    ]
    v = vehicle("rocky8")
    seen = {}
    for want, line in lines:
        seen[want] = seen.get(want, 0) + 1
        if want != "ok" and seen[want] > 4:  # every ok line; of each error a few (they draw the same vehicle)
            continue
        fig, res, status = plot.plot_command(v, line)
        out = tmp_path / "h.svg"
        plot.save(fig, str(out))
        ids, text = svg_ids(out)
        outcome = "ok" if res["ok"] else res["error"]
        assert outcome == want, line
        assert status == {"ok": 0, "invalid_command": 2}.get(outcome, 1), line
        if not res["ok"]:
            assert "error_title" in ids and res["error"] in text
