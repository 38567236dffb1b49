# SPDX-License-Identifier: MIT
"""The Python API (wlgen.load, wlgen.generate; wlgen/api.py) against the CLI it mirrors: on every example
vehicle, each call's result has exactly the fields and values `wlgen exec` prints for the same command (Python
and compiled-C backends), each refusal raises WlgenError with exec's error kind and message, a bad vehicle file
the message `wlgen info` prints, and generate() the files `wlgen generate` writes."""

import dataclasses
import json
import random
import subprocess
import sys

import pytest

import wlgen
from conftest import ROOT, VEHICLES, random_commands, vehicle

#: exec command -> the Vehicle method and how its fields map to arguments.
METHODS = {
    "velocity": ("v", "w", "crab", "prev_steer"),
    "forward": ("steer", "drive"),
    "arc": ("length", "heading", "prev_steer"),
    "turn": ("heading", "prev_steer"),
    "crab": ("x", "y", "prev_steer"),
    "move": ("x", "y", "heading", "prev_steer"),
    "two_arc": ("x", "y", "heading", "prev_steer"),
}


def exec_lines(path, lines, *opts):
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "exec", path, *opts],
        input="".join(json.dumps(x) + "\n" for x in lines),
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    return [json.loads(x) for x in r.stdout.splitlines()]


def commands_for(name):
    """Random commands of every kind (the generator `wlgen verify` uses), forward kinematics of random wheel
    motions, and commands the vehicle refuses (crab on a vehicle without full steering, out of range)."""
    rng = random.Random(f"api-{name}")
    v = vehicle(name)
    cmds = random_commands(v, rng, 40)
    for _ in range(5):
        steer = [rng.uniform(-0.3, 0.3) if w.steered else 0.0 for w in v.wheels]
        cmds.append({"cmd": "forward", "steer": steer, "drive": [rng.uniform(0.5, 1.5) for _ in v.wheels]})
    cmds += [
        {"cmd": "turn", "heading": 0.7},
        {"cmd": "turn", "heading": -2.0, "prev_steer": [0.05] * v.n},
        {"cmd": "crab", "x": 1.0, "y": 1.0},
        {"cmd": "velocity", "v": 0.3, "w": 0.1, "crab": 0.2},
        {"cmd": "two_arc", "x": 3.0, "y": 1.0, "heading": 0.2, "prev_steer": [0.1] * v.n},
        {"cmd": "move", "x": 2.0, "y": -1.0},
        {"cmd": "velocity", "v": 1e300, "w": 0.0},
        {"cmd": "arc", "length": 1.0, "heading": 0.3, "prev_steer": [0.0] * (v.n + 1)},
    ]
    return cmds


def call(car, cmd):
    method = getattr(car, cmd["cmd"])
    kwargs = {k: cmd[k] for k in METHODS[cmd["cmd"]] if k in cmd}
    try:
        return {"ok": True, **plain(dataclasses.asdict(method(**kwargs)))}
    except wlgen.WlgenError as exc:
        return {"ok": False, "error": exc.kind, "message": str(exc)}


def plain(x):
    """A dataclass's asdict, with tuples as JSON lists and absent optional fields left out (as exec does)."""
    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items() if not (k == "cost" and v is None)}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    return x


@pytest.mark.parametrize("backend", ["python", "c"])
@pytest.mark.parametrize("name", VEHICLES)
def test_every_call_is_what_exec_prints(name, backend):
    path = f"vehicles/{name}.yaml"
    cmds = commands_for(name)
    expected = exec_lines(path, cmds, "--backend", backend)
    car = wlgen.load(str(ROOT / path), backend=backend)
    kinds = set()
    for cmd, want in zip(cmds, expected):
        got = call(car, cmd)
        assert got == want, (cmd, got, want)
        kinds.add((cmd["cmd"], want["ok"]))
    # The comparison covered every kind of call, accepted and refused.
    assert {c for c, _ in kinds} == set(METHODS)
    assert {c for c, ok in kinds if ok} >= {"velocity", "forward", "arc", "move", "two_arc"}
    assert any(not ok for _, ok in kinds)


def test_float_c_backend_matches_exec():
    cmds = commands_for("rocky8")[:15]
    expected = exec_lines("vehicles/rocky8.yaml", cmds, "--backend", "c", "--precision", "float")
    car = wlgen.load(str(ROOT / "vehicles" / "rocky8.yaml"), backend="c", precision="float")
    assert [call(car, c) for c in cmds] == expected


def test_results_are_typed_dataclasses():
    car = wlgen.load(str(ROOT / "vehicles" / "rocky8.yaml"))
    cmd = car.velocity(0.3, 0.1)
    assert isinstance(cmd, wlgen.WheelCommand) and len(cmd.steer) == car.n_wheels
    plan = car.two_arc(2.0, 1.0, 0.3)
    assert isinstance(plan, wlgen.Plan) and all(isinstance(s, wlgen.Segment) for s in plan.segments)
    with pytest.raises(dataclasses.FrozenInstanceError):
        plan.pose = (0.0, 0.0, 0.0)  # type: ignore[misc]


@pytest.mark.parametrize("name", VEHICLES)
def test_info_is_what_info_prints(name):
    path = f"vehicles/{name}.yaml"
    info = wlgen.load(str(ROOT / path)).info()
    text = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "info", path], capture_output=True, text=True, cwd=ROOT, check=True
    ).stdout
    assert f"class: {info.kind}" in text
    assert f"moves: {', '.join(info.moves)}" in text  # info lists exactly the moves (probed below)
    assert f"reference point R: ({info.reference_x:g}, 0)" in text
    for w in info.wheels:
        st = "yes" if w.steered else ("held at 0" if w.steerable else "no")
        assert f"  {w.index:>5}  {w.name:<8} {w.x:>9.4f} {w.y:>9.4f}  {st}" in text
    r = info.tightest_radius
    assert (f"{r:.4f} m" in text) if 0 < r < float("inf") else True
    # Each move the info lists is carried out (or refused for the goal, never as unsupported), and the
    # ones it does not list are refused as unsupported.
    car = wlgen.load(str(ROOT / path))
    probes = {
        "velocity": lambda: car.velocity(0.2, 0.05),
        "forward": lambda: car.forward([0.0] * car.n_wheels, [1.0] * car.n_wheels),
        "arc": lambda: car.arc(1.0, 0.0),
        "turn": lambda: car.turn(0.3),
        "move": lambda: car.move(1.0, 0.0),
        "two_arc": lambda: car.two_arc(3.0, 0.5, 0.1),
        "crab": lambda: car.crab(1.0, 0.5),
    }
    for move, probe in probes.items():
        try:
            probe()
            carried = True
        except wlgen.WlgenError as exc:
            carried = exc.kind != "unsupported"
        assert carried == (move in info.moves), (name, move, info.moves)


def test_errors_carry_the_cli_message(tmp_path):
    bad = ROOT / "tests" / "hostile" / "axle_scalar.yaml"
    r = subprocess.run([sys.executable, "-m", "wlgen.cli", "info", str(bad)], capture_output=True, text=True)
    with pytest.raises(wlgen.WlgenError) as err:
        wlgen.load(str(bad))
    assert err.value.kind == "vehicle"
    assert r.stderr.strip() == f"wlgen: error: {err.value}"
    with pytest.raises(wlgen.WlgenError) as err:
        wlgen.load(str(tmp_path / "missing.yaml"))
    assert "missing.yaml" in str(err.value)
    car = wlgen.load(str(ROOT / "vehicles" / "car4.yaml"))
    for bad_call, kind in (
        (lambda: car.velocity(float("nan"), 0.0), "invalid_command"),
        (lambda: car.velocity("fast", 0.0), "invalid_command"),  # type: ignore[arg-type]
        (lambda: car.crab(1.0, 1.0), "unsupported"),
        (lambda: car.arc(1.0, 0.0, prev_steer=[0.0]), "invalid_command"),
    ):
        with pytest.raises(wlgen.WlgenError) as err:
            bad_call()
        assert err.value.kind == kind
    with pytest.raises(wlgen.WlgenError):
        wlgen.load(str(ROOT / "vehicles" / "car4.yaml"), backend="rust")


def test_generate_is_what_the_cli_writes(tmp_path):
    paths = [ROOT / "vehicles" / "car4.yaml", ROOT / "vehicles" / "skid6.yaml"]
    files = wlgen.generate([wlgen.load(str(p)) for p in paths])
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "generate", *map(str, paths), "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    on_disk = {
        p.relative_to(tmp_path / "out").as_posix(): p.read_text()
        for p in (tmp_path / "out").rglob("*")
        if p.is_file() and p.name != ".wlgen-manifest"
    }
    # The same files and bytes, except the preamble's source line (the CLI names files as given).
    assert set(files) == set(on_disk)
    for rel, text in files.items():
        norm = [ln for ln in text.splitlines() if str(ROOT) not in ln and "vehicles/" not in ln]
        assert norm == [ln for ln in on_disk[rel].splitlines() if str(ROOT) not in ln and "vehicles/" not in ln]
    car = wlgen.load(str(paths[0]))
    with pytest.raises(wlgen.WlgenError, match="also used by"):
        wlgen.generate([car, car])
