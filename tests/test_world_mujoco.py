"""The physics world (``wlgen simulate --world mujoco``): the emitted C runtime driving a MuJoCo model of the vehicle.

Every check is against MuJoCo's rigid-body contact physics (the chassis body's pose, the wheels' contact-point
velocities), never against the kinematics' own formulas.  Needs ``mujoco`` (``pip install mujoco``):
skipped without it, except in CI (CI set), where it must be installed.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from wlgen.frontend.model import SKID, load_vehicle, parse_vehicle

ROOT = Path(__file__).resolve().parent.parent
if not os.environ.get("CI"):
    pytest.importorskip("mujoco")
from test_steer_offset import D, pose_err, run_sim  # the runtime driver of the offset tests
from wlgen.tools import world_mujoco as W

STEERED = ["asym3", "car4", "corner6", "rocky8"]


def vehicle(name):
    return load_vehicle(str(ROOT / "vehicles" / f"{name}.yaml"), f"vehicles/{name}.yaml")


def err(a, b):
    """(position error m, heading error rad) between two poses."""
    dh = math.atan2(math.sin(a[2] - b[2]), math.cos(a[2] - b[2]))
    return math.hypot(a[0] - b[0], a[1] - b[1]), abs(dh)


def end(v, cmd, **kw):
    ev = W.run_events(v, [{"t": 0, **cmd}], **kw)
    assert ev[-1]["event"] == "end" and ev[-1]["state"] == "IDLE", ev
    assert not [e for e in ev if e["event"] == "error"], ev
    return ev[-1]


@pytest.fixture(scope="module")
def skid6_k():
    """skid6's track factor, measured by the calibration (the expensive part: once per module)."""
    k, _ = W.calibrate(vehicle("skid6"))
    return k


@pytest.mark.parametrize("name", STEERED)
def test_every_example_move_ends_where_commanded_by_mujoco_s_true_pose(name):
    """On flat high-friction ground every example position command the kinematics accept ends within 2 cm and
    0.02 rad of the commanded pose by MuJoCo's chassis body, and the odometry agrees with that truth as closely."""
    v = vehicle(name)
    ran = 0
    for cmd in W.TABLE_COMMANDS[str(v.kind)]:
        want = W.commanded_pose(v, cmd)
        if want is None:  # refused by the kinematics (steer limits): nothing to drive
            continue
        e = end(v, cmd)
        d, h = err(e["pose"], want)
        assert d < 0.02 and h < 0.02, (name, cmd, want, e)
        d, h = err(e["odometry"], e["pose"])
        assert d < 0.02 and h < 0.02, (name, cmd, e)
        ran += 1
    assert ran >= 3, name


def test_skid_straight_exact_and_uncalibrated_turn_under_rotates():
    """Skid steering scrubs: straight ends within 2 cm; a point turn without a skid model turns far less than
    commanded, the odometry (wheels) believes the command, and the end event shows the difference."""
    v = vehicle("skid6")
    e = end(v, {"cmd": "arc", "length": 1.0, "heading": 0.0})
    assert err(e["pose"], [1.0, 0.0, 0.0])[0] < 0.02 and err(e["pose"], [1.0, 0.0, 0.0])[1] < 0.02, e
    e = end(v, {"cmd": "turn", "heading": 0.5})
    assert e["pose"][2] < 0.35, e  # under-rotates visibly
    assert abs(e["odometry"][2] - 0.5) < 0.01 and abs(e["odometry"][2] - e["pose"][2]) > 0.15, e
    assert min(s[1] for s in e["wheel_slip"]) >= 0.0 and max(s[1] for s in e["wheel_slip"]) > 0.02, e  # lateral scrub


def test_calibrated_skid_model_turns_and_arcs_as_commanded(skid6_k):
    """After `calibrate`, turns and arcs at the default speeds end within 0.05 rad and 5 cm of the commanded pose,
    and the odometry (the same skid model, in the emitted C) agrees with MuJoCo's truth to the same tolerance."""
    assert 1.5 < skid6_k < 10.0, skid6_k
    v = W.with_track_factor(vehicle("skid6"), skid6_k)
    for cmd in (
        {"cmd": "turn", "heading": 0.5},
        {"cmd": "turn", "heading": -0.8},
        {"cmd": "arc", "length": 1.0, "heading": 0.5},
        {"cmd": "arc", "length": 1.0, "heading": 0.0},
    ):
        want = W.commanded_pose(v, cmd)
        e = end(v, cmd)
        d, h = err(e["pose"], want)
        assert d < 0.05 and h < 0.05, (cmd, want, e)
        d, h = err(e["odometry"], e["pose"])
        assert d < 0.05 and h < 0.05, (cmd, e)
    # velocity driving (the runtime's velocity wheel motions under the same model): 4 s, then a stop
    plain = vehicle("skid6")
    for vel, w in ((0.0, 0.5), (0.8, 0.2)):
        ev = [{"t": 0, "cmd": "velocity", "v": vel, "w": w}, {"t": 4.0, "cmd": "stop"}, {"t": 6.0, "cmd": "end"}]
        e = W.run_events(v, ev)[-1]
        assert abs(e["pose"][2] - e["odometry"][2]) < 0.05 + 0.03 * abs(e["odometry"][2]), (vel, w, e)
        e1 = W.run_events(plain, ev)[-1]  # without the model the same command turns far less
        assert e1["pose"][2] < 0.5 * e1["odometry"][2], (vel, w, e1)


def test_skid_model_from_the_file_reaches_python_and_c_alike(tmp_path, skid6_k):
    """`skid: {track_factor: k}` in the file: `exec` on the Python and the C backend command the same wheel
    distances for a turn, k times those of the file without it; `info` shows the model."""
    src = (ROOT / "vehicles" / "skid6.yaml").read_text()
    f = tmp_path / "skid6.yaml"
    f.write_text(src + f"skid:\n  track_factor: {skid6_k:.4f}\n")
    line = '{"cmd":"turn","heading":0.5}\n'
    drives = {}
    for label, path in (("plain", ROOT / "vehicles" / "skid6.yaml"), ("skid", f)):
        for backend in ("python", "c"):
            r = subprocess.run(
                [sys.executable, "-m", "wlgen.cli", "exec", str(path), "--backend", backend],
                input=line,
                capture_output=True,
                text=True,
                cwd=ROOT,
            )
            assert r.returncode == 0, r.stderr
            drives[label, backend] = json.loads(r.stdout)["segments"][0]["drive"]
    for a, b in zip(drives["skid", "python"], drives["skid", "c"]):
        assert abs(a - b) < 1e-9
    for a, b in zip(drives["skid", "c"], drives["plain", "c"]):
        assert abs(a - round(skid6_k, 4) * b) < 1e-9
    r = subprocess.run([sys.executable, "-m", "wlgen.cli", "info", str(f)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0 and f"track_factor {round(skid6_k, 4):g}" in r.stdout and "0.3200" in r.stdout, r.stdout


def test_a_wrong_steer_set_point_shows_in_true_pose_and_slip_indicator():
    """Teeth: one wheel's steer set-point off by 0.1 rad in the sequence the runtime drives makes the wheels fight:
    the true pose misses by more and the slip indicator rises far above the correct vehicle's."""
    v = vehicle("rocky8")
    cmd = {"cmd": "arc", "length": 1.0, "heading": 0.3}
    want = W.commanded_pose(v, cmd)
    good = end(v, cmd)
    bad = end(v, cmd, perturb_steer=(0, 0.1))
    eg, eb = err(good["pose"], want), err(bad["pose"], want)
    assert eb[0] + eb[1] > 2.0 * (eg[0] + eg[1]) and eb[0] + eb[1] > 0.004, (good, bad)
    assert bad["slip"] > 10.0 * good["slip"] and bad["slip"] > 0.01, (good["slip"], bad["slip"])


def test_wheel_positions_wrong_by_5_cm_show_in_true_pose_and_slip_indicator():
    """Teeth: a vehicle file with one wheel 5 cm off the real vehicle's position (the MuJoCo model built from the
    real geometry) makes the true-pose error and the slip indicator of a turn rise above the correct file's."""
    v = vehicle("rocky8")
    wheels = list(v.wheels)
    wheels[0] = replace(wheels[0], x=wheels[0].x + 0.05)
    real = replace(v, wheels=tuple(wheels))
    cmd = {"cmd": "turn", "heading": 0.5}
    good = end(v, cmd)
    bad = end(v, cmd, body=real)
    assert err(bad["pose"], [0, 0, 0.5])[1] > 1.5 * err(good["pose"], [0, 0, 0.5])[1], (good, bad)
    assert bad["slip"] > 2.0 * good["slip"], (good["slip"], bad["slip"])


def test_low_friction_patch_under_one_wheel():
    """A wheel on low-friction ground slips where the others grip: diff2 accelerating at its wheel_accel (which
    needs friction 0.05) with friction 0.01 under its left wheel: that wheel's measured slip rises far above the
    other's and above its own on uniform ground; the vehicle yaws towards it, which the wheel odometry cannot see."""
    v = vehicle("diff2")
    ev = [{"t": 0, "cmd": "velocity", "v": 0.22, "w": 0.0}, {"t": 1.0, "cmd": "end"}]
    plain = W.run_events(v, ev)[-1]
    patch = W.run_events(v, ev, W.parse_terrain(["patch:left:0.01"], v))[-1]
    sl = [s[0] + s[1] for s in patch["wheel_slip"]]
    s0 = [s[0] + s[1] for s in plain["wheel_slip"]]
    assert sl[0] > 3.0 * sl[1] and sl[0] > 3.0 * s0[0] and sl[0] > 0.005, (plain, patch)
    assert patch["pose"][2] > 0.02 and abs(plain["pose"][2]) < 0.005, (plain, patch)  # left wheel lags: yaw left
    assert abs(patch["odometry"][2]) < 0.005, patch
    # with the simulated gyro (rt_gyro) the odometry takes the true yaw and the slip indicator sees the slip
    gp = W.run_events(v, ev, W.parse_terrain(["patch:left:0.01"], v), gyro=True)[-1]
    g0 = W.run_events(v, ev, gyro=True)[-1]
    assert abs(gp["odometry"][2] - gp["pose"][2]) < 0.005 and gp["slip"] > 0.005 and g0["slip"] < 1e-4, (g0, gp)


def test_gyro_lets_the_slip_indicator_see_the_scrub():
    """`--gyro`: skid6's uncalibrated point turn scrubs; fed the simulated gyro, the odometry's heading is the true
    one and the slip indicator rises far above its value without the gyro (which the wheels alone cannot see)."""
    v = vehicle("skid6")
    cmd = [{"t": 0, "cmd": "turn", "heading": 0.5}]
    blind = W.run_events(v, cmd)[-1]
    seen = W.run_events(v, cmd, gyro=True)[-1]
    assert abs(seen["odometry"][2] - seen["pose"][2]) < 0.01 and abs(blind["odometry"][2] - blind["pose"][2]) > 0.15
    assert seen["slip"] > 20 * blind["slip"] and seen["slip"] > 0.02, (blind, seen)
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "simulate", "vehicles/skid6.yaml", "--world", "mujoco", "--gyro"],
        input=json.dumps(cmd[0]) + "\n",
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 0 and abs(json.loads(r.stdout.splitlines()[-1])["slip"] - seen["slip"]) < 1e-6, r.stderr


def test_velocity_at_the_wheel_speed_limit_follows_the_commanded_curvature():
    """10 s of velocity driving at the wheel-speed limit: the true path's curvature (heading change over path length
    of the reference point, from the trace) is within 3 % of the commanded w / v once the wheels are up to speed."""
    for name, v_cmd, w_cmd in (("rocky8", 0.5, 0.2), ("car4", 5.0, 0.3)):
        v = vehicle(name)
        import io

        from wlgen.tools import simulate

        world = W.MujocoWorld(v)
        trace = []

        class T:
            def write(self, s):
                trace.append(json.loads(s))  # noqa: B023 (T is used within this iteration)

        sim = simulate.Simulator(v, world=world)
        out = simulate.Output(io.StringIO())
        sim.command("velocity", {"v": v_cmd, "w": w_cmd}, out)
        while sim.now < 10.0:
            if sim.ticks % 100 == 0:
                sim.command("velocity", {"v": v_cmd, "w": w_cmd}, out)  # within the watchdog's time-out
            sim.step(out, T())
        speeds = [max(abs(s) for s in row["wheel_speed"]) for row in trace[-300:]]
        assert max(speeds) <= v.limits.speed_max * 1.01, max(speeds)
        rows = [r for r in trace if r["t"] >= 4.0]
        path = sum(math.hypot(b["pose"][0] - a["pose"][0], b["pose"][1] - a["pose"][1]) for a, b in zip(rows, rows[1:]))
        turn = sum(
            math.atan2(math.sin(b["pose"][2] - a["pose"][2]), math.cos(b["pose"][2] - a["pose"][2]))
            for a, b in zip(rows, rows[1:])
        )
        assert path > 1.0, (name, path)
        # the reference point R of a partially steered vehicle moves at v; the origin of a fully steered one
        assert abs(turn / path - w_cmd / v_cmd) < 0.03 * (w_cmd / v_cmd), (name, turn / path, w_cmd / v_cmd)


def test_cli_world_mujoco_contract_and_trace(tmp_path):
    """The same JSON Lines contract: events, the end event (with the true pose and per-wheel slip), --trace."""
    trace = tmp_path / "t.jsonl"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "wlgen.cli",
            "simulate",
            "vehicles/rocky8.yaml",
            "--world",
            "mujoco",
            "--trace",
            str(trace),
        ],
        input='{"t":0,"cmd":"turn","heading":0.3}\n{"t":0.2,"cmd":"bogus"}\n',
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr
    ev = [json.loads(x) for x in r.stdout.splitlines()]
    assert [e["event"] for e in ev if e["event"] != "state"] == ["error", "done", "end"], ev
    e = ev[-1]
    assert {"pose", "crude_pose", "odometry", "slip", "wheel_slip"} <= set(e) and len(e["wheel_slip"]) == 6
    assert abs(e["pose"][2] - 0.3) < 0.02
    rows = [json.loads(x) for x in trace.read_text().splitlines()]
    assert {
        "t",
        "state",
        "steer_cmd",
        "drive_cmd",
        "steer",
        "wheel_speed",
        "pose",
        "wheel_slip",
        "speed_cmd",
        "crude_pose",
        "odometry",
        "slip",
    } <= set(rows[0])  # the kinematic world's fields: `wlgen plot` draws it
    assert abs(rows[-1]["pose"][2] - e["pose"][2]) < 0.01


def test_cli_calibrate_prints_yaml_to_paste(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "calibrate", "vehicles/diff2.yaml"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr
    f = tmp_path / "diff2.yaml"
    f.write_text((ROOT / "vehicles" / "diff2.yaml").read_text() + r.stdout)
    k = load_vehicle(str(f)).track_factor
    assert 0.9 < k < 1.3, r.stdout  # two wheels on one axle hardly scrub
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "calibrate", "vehicles/rocky8.yaml"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 2 and "skid" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--terrain", "slope:90"], "between -45 and 45"),
        (["--terrain", "patch:nowheel:0.1"], "no wheel 'nowheel'"),
        (["--terrain", "ice"], "expected flat, slope:DEG or patch:WHEEL:MU"),
        (["--terrain", "patch:lf:abc"], "MU must be a number"),
    ],
)
def test_cli_bad_terrain_one_line_exit_2(args, needle):
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "simulate", "vehicles/rocky8.yaml", "--world", "mujoco", *args],
        input="",
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 2 and needle in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_slope_holds_and_climbs():
    """On a 10 degree slope the vehicle holds still while settled and a move uphill ends where commanded."""
    v = vehicle("rocky8")
    e = end(v, {"cmd": "arc", "length": 1.0, "heading": 0.0}, terrain=W.parse_terrain(["slope:10"], v))
    d, h = err(e["pose"], [1.0, 0.0, 0.0])
    assert d < 0.02 and h < 0.02, e


def test_without_mujoco_one_line_saying_what_to_install(tmp_path):
    (tmp_path / "mujoco.py").write_text("raise ImportError('no mujoco here')\n")
    env = dict(os.environ, PYTHONPATH=f"{tmp_path}{os.pathsep}{ROOT}")
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "simulate", "vehicles/rocky8.yaml", "--world", "mujoco"],
        input='{"t":0,"cmd":"turn","heading":0.3}\n',
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
    )
    assert r.returncode == 2 and r.stderr.strip() == "wlgen: error: " + W.INSTALL_HINT, r.stderr
    # the kinematic world and generate never import it
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "simulate", "vehicles/rocky8.yaml"],
        input='{"t":0,"cmd":"turn","heading":0.3}\n',
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
    )
    assert r.returncode == 0, r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "generate", "vehicles/rocky8.yaml", "-o", str(tmp_path / "g")],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
    )
    assert r.returncode == 0, r.stderr
    assert not any("mujoco" in p.read_text().lower() for p in (tmp_path / "g").rglob("*") if p.is_file())


def test_physics_section_validated_and_shown(tmp_path):
    base = (ROOT / "vehicles" / "rocky8.yaml").read_text()
    cases = [
        ("physics:\n  chassis_mass: -3\n", "v.yaml:23: physics.chassis_mass: expected a number of kilograms > 0"),
        ("physics:\n  chassis_height: [1, 2]\n", "physics.chassis_height: expected a number (metres), found a list"),
        ("physics:\n  frictoin: 1\n", "physics.frictoin: unknown key"),
        ("physics:\n  friction: 0\n", "physics.friction: expected a number > 0, found 0"),
        ("physics:\n  timestep: 0.02\n", "physics.timestep: expected at most 0.01 s"),
        (
            "physics:\n  contact_softness: 0.001\n",
            "physics.contact_softness: expected physics.contact_softness at least twice",
        ),
        ("skid:\n  track_factor: 2\n", "skid: a skid model applies to skid-steered vehicles only"),
    ]
    for extra, needle in cases:
        f = tmp_path / "v.yaml"
        f.write_text(base + extra)
        r = subprocess.run(
            [sys.executable, "-m", "wlgen.cli", "info", str(f)], capture_output=True, text=True, cwd=ROOT
        )
        assert r.returncode == 2 and needle in r.stderr and len(r.stderr.strip().splitlines()) == 1, (extra, r.stderr)
    f.write_text(base + "physics:\n  chassis_mass: 80\n  friction: 0.6\n")
    r = subprocess.run([sys.executable, "-m", "wlgen.cli", "info", str(f)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0 and "chassis_mass: 80 kg\n" in r.stdout and "friction: 0.6\n" in r.stdout
    assert "timestep: 0.002 s (default)" in r.stdout
    v = load_vehicle(str(f))
    assert v.physics.chassis_mass == 80 and v.physics.friction == 0.6 and v.kind != SKID


def test_an_unstable_integration_is_reported_never_a_non_finite_number():
    """If MuJoCo's integration blows up the world keeps its last good state, stands still, and the end event says
    so: JSON with finite numbers, never NaN (which would also reach the encoders and the runtime)."""
    import io
    import math as m

    from wlgen.tools import simulate

    v = vehicle("rocky8")
    world = W.MujocoWorld(v)
    out = io.StringIO()
    ticks = {"n": 0}
    real = world.mj

    class Mj:  # MuJoCo, but its 50th step produces NaN
        def __getattr__(self, name):
            return getattr(real, name)

        @staticmethod
        def mj_step(model, data):
            real.mj_step(model, data)
            ticks["n"] += 1
            if ticks["n"] == 50:
                data.qvel[0] = float("nan")

    world.mj = Mj()
    simulate.run(
        v, io.StringIO('{"t":0,"cmd":"arc","length":1.0,"heading":0.3}\n{"t":3,"cmd":"end"}\n'), out, world=world
    )
    end = json.loads(out.getvalue().splitlines()[-1])
    assert "unstable" in end["physics_error"] and all(m.isfinite(x) for x in end["pose"] + end["odometry"]), end


def test_generate_ignores_the_physics_section_and_terrain_needs_the_physics_world(tmp_path):
    """`physics:` changes nothing `generate` writes (byte for byte); --terrain without --world mujoco is refused."""
    src = (ROOT / "vehicles" / "rocky8.yaml").read_text()
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "a" / "rocky8.yaml").write_text(src)
    (tmp_path / "b" / "rocky8.yaml").write_text(
        src + "physics:\n  chassis_mass: 80\n  friction: 0.4\n  timestep: 0.001\n"
    )
    for d in ("a", "b"):
        r = subprocess.run(
            [
                sys.executable,
                "-m",
                "wlgen.cli",
                "generate",
                str(tmp_path / d / "rocky8.yaml"),
                "-o",
                str(tmp_path / d / "out"),
            ],
            capture_output=True,
            text=True,
            cwd=ROOT,
        )
        assert r.returncode == 0, r.stderr
    files = sorted(p.relative_to(tmp_path / "a" / "out") for p in (tmp_path / "a" / "out").rglob("*") if p.is_file())
    assert files and all(
        (tmp_path / "a" / "out" / f).read_bytes() == (tmp_path / "b" / "out" / f).read_bytes() for f in files
    )
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "simulate", "vehicles/rocky8.yaml", "--terrain", "slope:5"],
        input="",
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 2 and "need --world mujoco" in r.stderr, r.stderr


def test_physics_time_keeps_to_the_runtime_clock_at_any_rate():
    """At a control rate that is no multiple of the physics step (33 Hz against 2 ms) MuJoCo's clock stays with
    the runtime's (no drift) and the move still ends where commanded."""
    import io

    from wlgen.tools import simulate

    v = vehicle("rocky8")
    world = W.MujocoWorld(v)
    t0 = world.data.time
    out = io.StringIO()
    simulate.run(v, io.StringIO('{"t":0,"cmd":"arc","length":1.0,"heading":0.3}\n'), out, rate=33.0, world=world)
    end = json.loads(out.getvalue().splitlines()[-1])
    assert abs((world.data.time - t0) - world.time) < 1e-9 and world.model.opt.timestep <= v.physics.timestep
    d, h = err(end["pose"], W.commanded_pose(v, {"cmd": "arc", "length": 1.0, "heading": 0.3}))
    assert d < 0.02 and h < 0.02, end


# ------------------------------------------------------------------ steering-axis offsets (tests/test_steer_offset.py)


def with_outboard_offsets(name, offset):
    """An example vehicle with every steered wheel `offset` outboard of its steering axis (0: the file as it is)."""
    text = (ROOT / "vehicles" / f"{name}.yaml").read_text()
    v = parse_vehicle(text, f"vehicles/{name}.yaml")
    if not offset:
        return v
    ws = tuple(replace(w, offset=math.copysign(offset, float(w.y)) if w.steered else 0.0) for w in v.wheels)
    return replace(v, wheels=ws, name=f"{name}o")


@pytest.mark.parametrize("name", ["corner6", "car4"])
def test_offset_vehicle_reaches_every_example_goal_rolling_as_it_steers(name):
    """In MuJoCo (the steer hinge on the steering axis, the wheel 5 cm outboard along its axle), every example move
    ends as close to its goal as the same vehicle without offsets (within 3 mm and 3 mrad more), the odometry at
    MuJoCo's pose, and the contact points' slip in the steer-in-place segments at most a tenth of the slip with the
    steer segments' drives zeroed (0.9 to 6.5 %)."""
    plain, off = with_outboard_offsets(name, 0.0), with_outboard_offsets(name, D)
    ran = 0
    for cmd in W.TABLE_COMMANDS[str(plain.kind)]:
        want = W.commanded_pose(plain, cmd)
        if want is None:
            continue
        c, args = cmd["cmd"], {k: x for k, x in cmd.items() if k != "cmd"}
        s0, _ = run_sim(plain, c, args, world=W.MujocoWorld(plain), limit=5000)
        s1, scrub = run_sim(off, c, args, world=W.MujocoWorld(off), limit=5000)
        _, bare = run_sim(off, c, args, zero_steer_drives=True, world=W.MujocoWorld(off), limit=5000)
        d0, h0 = pose_err(s0.world.pose, want)
        d1, h1 = pose_err(s1.world.pose, want)
        assert d1 <= d0 + 3e-3 and h1 <= h0 + 3e-3, (name, cmd, s0.world.pose, s1.world.pose, want)
        d, h = pose_err(s1.estimates()[1], s1.world.pose)
        assert d < 0.01 and h < 0.01, (name, cmd)
        assert bare > 0.005 and scrub <= 0.1 * bare, (name, cmd, scrub, bare)
        ran += 1
    assert ran >= 3


@pytest.mark.parametrize("name", ["corner6", "car4"])
def test_wheels_pivoting_in_place_hold_their_contact_points(name):
    """Every steered wheel of a vehicle without offsets turns 0.8 rad on the spot (its hinge through its contact
    point), drives held: the contact points slide less than 1 % of what the tread's edges sweep (width / 2 times
    the angle, per wheel) and the chassis stays within 1 mm and 1 mrad (a flat cylinder's two rim contacts shifted
    the load between the rims and shook the chassis: the slip was 4 % (car4) and 18 % (corner6) of the sweep)."""
    v = vehicle(name)
    w = W.MujocoWorld(v)
    for i in range(v.n):
        w.steer_to(i, 0.8)
    s0 = w.slip.sum()
    for _ in range(int(round(0.8 / v.limits.steer_rate / 0.01)) + 50):
        w.advance(0.01)
    assert all(abs(w.read(i)[0] - 0.8) < 2e-3 for i in range(v.n) if v.wheels[i].steered)
    sweep = sum(w.steered) * v.physics.wheel_width / 2.0 * 0.8
    assert w.slip.sum() - s0 < 0.01 * sweep, (w.slip.sum() - s0, sweep)
    assert math.hypot(w.pose[0], w.pose[1]) < 1e-3 and abs(w.pose[2]) < 1e-3, w.pose
