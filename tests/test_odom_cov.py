"""The odometry covariance (the vehicle file's ``odometry: {wheel_noise: S, steer_noise: A}``), checked by Monte
Carlo against the runtime and the forward kinematics that report it.

The noise model (docs/runtime.md, "Odometry covariance"): at each odometry step wheel i's measured rolling
increment is d_i + S |d_i| n_i and a steered wheel's measured steer angle a_i + A m_i, every n_i and m_i an
independent standard normal.  Here the true wheel motions of a known body motion (an arc, then a straight at
another speed, of car4 with the section added) are computed from the rigid-body geometry alone, the noise of that
model is drawn with numpy and added to the readings the C runtime's HAL read returns (a small C driver compiled
with the generated vehicle: the HAL a firmware gives), and over 2,000 runs the empirical covariance of the
runtime's final odometry pose is compared with the one <name>_rt_pose_cov reports: within 15 % on every
diagonal term.  The forward kinematics' twist covariance (<name>_wheels_to_twist_cov, the Python backend's
forward) likewise against the spread of the twists each backend fits to noisy wheel readings.  Also: no section
or zero noise gives a zero covariance and the same odometry bits; ``exec`` forward, ``simulate``'s end event and
the Python API carry the covariances; bad values under ``odometry:`` are one-line errors with their path.
"""

from __future__ import annotations

import ctypes
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from wlgen import abi
from wlgen.backends import cbackend
from wlgen.backends.motion import PythonBackend
from wlgen.codegen import emit_c
from wlgen.frontend.model import SKID, VehicleError, parse_vehicle

CAR4 = (ROOT / "vehicles" / "car4.yaml").read_text()
NOISY = CAR4 + "odometry:\n  wheel_noise: 0.02\n  steer_noise: 0.01\n"
RUNS = 2000
DT = 0.01

#: The HAL of the Monte Carlo: wheel i's reading at step k is row k of the arrays (k = 0: rt_init's read).
DRIVER = r"""
#include "{p}_runtime.h"

typedef struct {{
    const double *steer, *pos;
    int n, k;
}} feed_t;

static void no_steer(void *u, int i, wl_real_t a) {{ (void)u; (void)i; (void)a; }}
static void no_drive_to(void *u, int i, wl_real_t p, wl_real_t s, wl_real_t a) {{ (void)u; (void)i; (void)p; (void)s; (void)a; }}
static void no_drive_at(void *u, int i, wl_real_t v, wl_real_t a) {{ (void)u; (void)i; (void)v; (void)a; }}
static void no_home(void *u, int i) {{ (void)u; (void)i; }}
static void no_stop(void *u, wl_real_t a) {{ (void)u; (void)a; }}
static void rd(void *u, int i, wl_wheel_state_t *st)
{{
    const feed_t *f = (const feed_t *)u;
    st->steer = (wl_real_t)f->steer[f->k * f->n + i];
    st->position = (wl_real_t)f->pos[f->k * f->n + i];
    st->velocity = 0;
    st->fault = 0;
}}

/* rt_pose_cov's refusals: a NULL runtime leaves cov as it is, a NULL cov is ignored.  1 if so. */
int mc_null_args(void)
{{
    wl_real_t c[9];
    int k, ok = 1;
    for (k = 0; k < 9; k++) {{
        c[k] = (wl_real_t)k;
    }}
    {null_calls}
    for (k = 0; k < 9; k++) {{
        ok = ok && c[k] == (wl_real_t)k;
    }}
    return ok;
}}

/* ticks steps after rt_init; heading: NULL, or the gyro's heading before each row (rt_gyro). */
int mc_run(const double *steer, const double *pos, const double *heading, int ticks, double pose[3], double cov[9])
{{
    {p}_runtime_t rt;
    feed_t f;
    wl_hal_t hal = {{ 0, no_steer, no_drive_to, no_drive_at, rd, no_home, no_stop }};
    wl_real_t o[3], c[9];
    int k;
    f.steer = steer;
    f.pos = pos;
    f.n = {U}_N_WHEELS;
    f.k = 0;
    hal.user = &f;
    if ({p}_rt_init(&rt, &hal, 0u) != WL_OK) {{
        return 1;
    }}
    for (k = 1; k <= ticks; k++) {{
        f.k = k;
        if (heading != NULL) {{
            {p}_rt_gyro(&rt, (wl_real_t)heading[k - 1]);
        }}
        (void){p}_rt_step(&rt, (wl_time_t)(k * 10000));
    }}
    {p}_rt_pose(&rt, NULL, o, NULL);
    {cov_call}
    for (k = 0; k < 3; k++) {{
        pose[k] = (double)o[k];
    }}
    for (k = 0; k < 9; k++) {{
        cov[k] = {cov_value};
    }}
    return 0;
}}
"""


#: The NULL arguments and the failed init of the covariance's wrappers: nothing written, nothing read.
NULL_CALLS = """{p}_rt_pose_cov(NULL, c);
    {{
        {p}_runtime_t rt;
        wl_real_t pose[3] = {{ 1, 2, 3 }};
        wl_hal_t hal = {{ 0, no_steer, no_drive_to, no_drive_at, rd, no_home, NULL }};
        {p}_rt_pose_cov(&rt, NULL);
        ok = {p}_rt_init(&rt, &hal, 0u) == WL_EINVAL && {p}_rt_step(NULL, 0u) == 0u;
        {p}_rt_set_pose(NULL, pose);
        {p}_rt_set_pose(&rt, NULL);
    }}"""


def vehicle_of(text: str):
    return parse_vehicle(text.encode(), "car4o.yaml")


def driver(text: str, double: bool = False):
    """The generated vehicle and library with the Monte Carlo driver, loaded: mc_run(steer, pos, heading, ticks,
    pose, cov) -> 0."""
    v = vehicle_of(text)
    cov = v.odometry is not None
    src = DRIVER.format(
        p=v.name,
        U=v.name.upper(),
        cov_call=f"{v.name}_rt_pose_cov(&rt, c);" if cov else "(void)c;",
        cov_value="(double)c[k]" if cov else "0.0",
        null_calls=NULL_CALLS.format(p=v.name) if cov else "(void)c;",
    )
    lib = ctypes.CDLL(
        str(cbackend.build_shared(emit_c.standalone(v), double=double, extra_sources={"mc_driver.c": src}))
    )
    D = ctypes.POINTER(ctypes.c_double)
    lib.mc_run.argtypes = [D, D, D, ctypes.c_int, D, D]
    lib.mc_run.restype = ctypes.c_int
    lib.mc_null_args.restype = ctypes.c_int

    def run(steer, pos, heading=None):
        steer, pos = np.ascontiguousarray(steer, float), np.ascontiguousarray(pos, float)
        ticks = steer.shape[0] - 1
        pose, c = (ctypes.c_double * 3)(), (ctypes.c_double * 9)()
        h = None if heading is None else np.ascontiguousarray(heading, float).ctypes.data_as(D)
        assert lib.mc_run(steer.ctypes.data_as(D), pos.ctypes.data_as(D), h, ticks, pose, c) == 0
        return np.array(pose), np.array(c).reshape(3, 3)

    run.lib = lib  # type: ignore[attr-defined]
    return v, run


def true_motion(v, segments):
    """The wheels' steer angles and rolling increments per step (rows 1..; row 0 the start) of a body moving at
    the twists (vx, vy, w) of segments [(twist, steps), ...], from the rigid-body geometry alone: wheel i at (x_i,
    y_i) moves at (vx - w y_i, vy + w x_i); the steer angle of a steered wheel is that direction's (within +-pi/2,
    the rolling signed), a fixed wheel's 0 (its speed the component along x).  And the true poses."""
    steer, inc, pose, poses = [[0.0] * v.n], [[0.0] * v.n], np.zeros(3), []
    for (vx, vy, w), steps in segments:
        for _ in range(steps):
            srow, irow = [], []
            for wh in v.wheels:
                ux, uy = vx - w * wh.y, vy + w * wh.x
                if wh.steered:
                    a = math.atan2(uy, ux)
                    if a > math.pi / 2:
                        a -= math.pi
                    elif a < -math.pi / 2:
                        a += math.pi
                    srow.append(a)
                    irow.append((ux * math.cos(a) + uy * math.sin(a)) * DT)
                else:
                    assert abs(uy) < 1e-12 or v.kind == SKID  # skid steered: the lateral scrub is not measured
                    srow.append(0.0)
                    irow.append(ux * DT)
            steer.append(srow)
            inc.append(irow)
            # exact SE(2) step of the body
            t = np.array([vx, vy, w]) * DT
            th = t[2]
            a, b = (1.0, th / 2) if abs(th) < 1e-9 else (math.sin(th) / th, (1 - math.cos(th)) / th)
            dx, dy = a * t[0] - b * t[1], b * t[0] + a * t[1]
            c, s = math.cos(pose[2]), math.sin(pose[2])
            pose = pose + np.array([c * dx - s * dy, s * dx + c * dy, th])
            poses.append(pose.copy())
    return np.array(steer), np.array(inc), np.array(poses)


#: An arc (1 m/s turning at 0.3 rad/s, 2 s) then a straight at 1.5 m/s (1 s): R on the rear axle (car4's x_ref 0).
MOTION = [((1.0, 0.0, 0.3), 200), ((1.5, 0.0, 0.0), 100)]


def noisy(v, steer, inc, rng, S, A, runs):
    """Per run the readings of the noise model: positions the running sums of d + S |d| n, steer angles a + A m
    on steered wheels (independent per wheel and step)."""
    steered = np.array([w.steered for w in v.wheels], float)
    n = rng.standard_normal((runs, *inc.shape))
    m = rng.standard_normal((runs, *steer.shape))
    meas_inc = inc + S * np.abs(inc) * n
    meas_inc[:, 0, :] = 0.0
    pos = np.cumsum(meas_inc, axis=1)
    st = steer + A * m * steered
    st[:, 0, :] = steer[0]
    return st, pos


def test_runtime_pose_covariance_matches_monte_carlo():
    v, run = driver(NOISY)
    S, A = v.odometry
    steer, inc, poses = true_motion(v, MOTION)
    # without noise the runtime's odometry follows the true motion (the wheel motions are right)
    pose0, cov0 = run(steer, np.cumsum(inc, axis=0))
    assert np.allclose(pose0, poses[-1], atol=2e-4), (pose0, poses[-1])
    st, pos = noisy(v, steer, inc, np.random.default_rng(7), S, A, RUNS)
    finals = np.array([run(st[r], pos[r])[0] for r in range(RUNS)])
    emp = np.cov(finals.T)
    # the covariance reported for one noisy run depends on its readings only to second order: take run 0's
    _, reported = run(st[0], pos[0])
    assert np.allclose(reported, reported.T, rtol=1e-5, atol=1e-12)
    for i in range(3):
        assert reported[i, i] > 0
        assert abs(emp[i, i] / reported[i, i] - 1) < 0.15, (i, emp, reported)
    # the zero-noise run reports the covariance of its own (true) wheel motions, about the same
    assert np.allclose(np.diag(cov0), np.diag(reported), rtol=0.05)


def test_runtime_pose_covariance_with_a_gyro_and_a_large_step():
    """A gyro: the heading taken as exact (no heading variance from the wheels), x and y still spread as reported;
    one step turning by 1 rad (the exponential's coefficients from sin and cos): within 15 % of the Monte Carlo."""
    v, run = driver(NOISY)
    S, A = v.odometry
    steer, inc, poses = true_motion(v, MOTION)
    heading = poses[:, 2]
    st, pos = noisy(v, steer, inc, np.random.default_rng(11), S, A, RUNS)
    finals = np.array([run(st[r], pos[r], heading)[0] for r in range(RUNS)])
    emp = np.cov(finals.T)
    _, reported = run(st[0], pos[0], heading)
    assert reported[2, 2] == 0.0 and np.std(finals[:, 2]) < 1e-5
    for i in range(2):
        assert abs(emp[i, i] / reported[i, i] - 1) < 0.15, (i, emp, reported)
    # one step of 1 rad (a pivot about the rear axle's centre at 1 m/s for 1 s: 100 ticks in one step)
    steer1, inc1, poses1 = true_motion(v, [((1.0, 0.0, 1.0), 100)])
    one_s = np.array([steer1[0], steer1[-1]])
    one_i = np.array([np.zeros(v.n), inc1.sum(axis=0)])
    st, pos = noisy(v, one_s, one_i, np.random.default_rng(5), S, A, RUNS)
    finals = np.array([run(st[r], pos[r])[0] for r in range(RUNS)])
    emp = np.cov(finals.T)
    _, reported = run(st[0], pos[0])
    for i in range(3):
        assert abs(emp[i, i] / reported[i, i] - 1) < 0.15, (i, emp, reported)


@pytest.mark.parametrize("turn", [0.8, -0.8])
@pytest.mark.parametrize("gyro", [False, True])
def test_skid_steered_pose_covariance_matches_monte_carlo(gyro, turn):
    """diff2 (skid steered: the fit's longitudinal components only), turning on an arc through the heading's wrap
    at +pi or -pi (3.6 rad), with and without a gyro."""
    text = (ROOT / "vehicles" / "diff2.yaml").read_text() + "odometry: {wheel_noise: 0.03, steer_noise: 0.02}\n"
    v, run = driver(text)
    S, A = v.odometry
    steer, inc, poses = true_motion(v, [((0.2, 0.0, turn), 450)])
    heading = poses[:, 2] if gyro else None
    st, pos = noisy(v, steer, inc, np.random.default_rng(17), S, A, RUNS)
    finals = np.array([run(st[r], pos[r], heading)[0] for r in range(RUNS)])
    emp = np.cov(finals.T)
    _, reported = run(st[0], pos[0], heading)
    for i in range(2 if gyro else 3):
        assert abs(emp[i, i] / reported[i, i] - 1) < 0.15, (i, emp, reported)
    assert (reported[2, 2] == 0.0) == gyro


def test_refused_steps_and_null_arguments():
    """A reading that jumps beyond WL_INPUT_MAX in one step: the odometry refuses the twist and the covariance stays
    as it was (finite); rt_pose_cov with a NULL runtime or cov does nothing; wheels_to_twist_cov refuses NULL and
    non-finite arguments (WL_EINVAL, cov zeroed)."""
    v, run = driver(NOISY)
    steer = np.zeros((2, v.n))
    pos = np.array([np.zeros(v.n), [2e6, 2e6, 2e6, 2e6]])
    pose, cov = run(steer, pos)
    assert not pose.any() and not cov.any()
    assert run.lib.mc_null_args() == 1
    b = cbackend.CBackend(v)
    R = b.real * v.n
    good, c = R(0.1, 0.1, 0.0, 0.0), (b.real * 9)(*([1.0] * 9))
    assert b._twist_cov(good, R(1, 1, 1, 1), c) == 0 and c[0] > 0
    for st, dr in ((None, R(1, 1, 1, 1)), (good, None), (good, R(1, math.inf, 1, 1)), (R(math.nan, 0, 0, 0), R())):
        c = (b.real * 9)(*([1.0] * 9))
        assert b._twist_cov(st, dr, c) != 0
        assert list(c) == [1.0] * 9 if (st is None or dr is None) else not any(c)
    assert b._twist_cov(good, R(), None) != 0


@pytest.mark.parametrize("double", [False, True])
def test_zero_noise_gives_zero_covariance_and_the_same_odometry(double):
    """Without the section, and with the section at 0: the same odometry bits as before, and a zero covariance."""
    _, run_plain = driver(CAR4, double)
    _, run_zero = driver(CAR4 + "odometry: {wheel_noise: 0, steer_noise: 0}\n", double)
    _, run_noisy = driver(NOISY, double)
    v = vehicle_of(CAR4)
    steer, inc, _ = true_motion(v, MOTION)
    st, pos = noisy(v, steer, inc, np.random.default_rng(3), 0.02, 0.01, 1)
    p_plain, c_plain = run_plain(st[0], pos[0])
    p_zero, c_zero = run_zero(st[0], pos[0])
    p_noisy, c_noisy = run_noisy(st[0], pos[0])
    assert p_plain.tobytes() == p_zero.tobytes() == p_noisy.tobytes()  # the covariance never touches the pose
    assert not c_plain.any() and not c_zero.any() and c_noisy[0, 0] > 0


def twist_mc(fwd, v, steer, drive, S, A, rng, runs=RUNS):
    steered = np.array([w.steered for w in v.wheels], float)
    tws = []
    for _ in range(runs):
        d = drive + S * np.abs(drive) * rng.standard_normal(v.n)
        s = steer + A * steered * rng.standard_normal(v.n)
        tws.append(fwd(list(map(float, s)), list(map(float, d)))["twist"])
    return np.cov(np.array(tws).T)


@pytest.mark.parametrize("backend", ["python", "c"])
def test_forward_twist_covariance_matches_monte_carlo(backend):
    v = vehicle_of(NOISY.replace("steer_noise: 0.01", "steer_noise: 0.05"))
    S, A = v.odometry
    b = PythonBackend(v) if backend == "python" else cbackend.CBackend(v, double=True)
    # wheel motions of an arc (turning 0.4 rad/s at 1 m/s, over 0.5 s), slightly inconsistent (slip)
    steer, inc, _ = true_motion(v, [((1.0, 0.0, 0.4), 50)])
    drive = inc[1:].sum(axis=0) * np.array([1.0, 1.01, 0.99, 1.0])
    out = b.forward(list(map(float, steer[-1])), list(map(float, drive)))
    reported = np.array(out["twist_cov"])
    assert reported.shape == (3, 3)
    emp = twist_mc(b.forward, v, steer[-1], drive, S, A, np.random.default_rng(13))
    for i in range(3):
        assert abs(emp[i, i] / reported[i, i] - 1) < 0.15, (i, emp, reported)
    # without the section: zero
    plain = (PythonBackend if backend == "python" else cbackend.CBackend)(vehicle_of(CAR4))
    assert not np.array(plain.forward(list(map(float, steer[-1])), list(map(float, drive)))["twist_cov"]).any()


def _wlgen(*args, stdin=None, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "wlgen", *args], input=stdin, capture_output=True, text=True, cwd=cwd, timeout=600
    )


def test_exec_forward_prints_the_covariance(tmp_path):
    f = tmp_path / "car4o.yaml"
    f.write_text(NOISY)
    cmd = json.dumps({"cmd": "forward", "steer": [0.1, 0.1, 0.0, 0.0], "drive": [0.5, 0.52, 0.48, 0.5]})
    for backend in ("python", "c"):
        r = _wlgen("exec", str(f), "--backend", backend, stdin=cmd + "\n")
        assert r.returncode == 0, r.stderr
        out = json.loads(r.stdout.splitlines()[0])
        cov = np.array(out["twist_cov"])
        assert cov.shape == (3, 3) and cov[0, 0] > 0 and np.allclose(cov, cov.T)


def test_simulate_end_event_and_api_have_the_covariances(tmp_path):
    from wlgen import api

    f = tmp_path / "car4o.yaml"
    f.write_text(NOISY)
    arc = {"t": 0, "cmd": "arc", "length": 4.0, "heading": 0.5}
    r = _wlgen("simulate", str(f), stdin=json.dumps(arc) + "\n")
    assert r.returncode == 0, r.stderr
    end = [json.loads(ln) for ln in r.stdout.splitlines() if ln.startswith("{")][-1]
    cov = np.array(end["pose_cov"])
    assert cov.shape == (3, 3) and cov[0, 0] > 0 and cov[2, 2] > 0
    veh = api.load(str(f))
    fw = veh.forward([0.1, 0.1, 0.0, 0.0], [0.5, 0.52, 0.48, 0.5])
    assert np.array(fw.twist_cov).shape == (3, 3) and fw.twist_cov[0][0] > 0
    sim = veh.simulate([arc])
    assert np.array(sim.pose_cov).shape == (3, 3) and sim.pose_cov[0][0] > 0
    plain = api.load(str(ROOT / "vehicles" / "car4.yaml"))
    assert not np.array(plain.simulate([arc]).pose_cov).any()


@pytest.mark.parametrize(
    "section,path,message",
    [
        ("{wheel_noise: -0.1}", "odometry.wheel_noise", "expected at least 0, found -0.1"),
        ("{steer_noise: .inf}", "odometry.steer_noise", "expected a finite number (radians), found .inf"),
        ("{wheel_noise: .nan}", "odometry.wheel_noise", "expected a finite number, found .nan"),
        ("{gain: 1}", "odometry.gain", "unknown key 'gain'; known keys here: wheel_noise, steer_noise"),
        ("0.02", "odometry", "expected a mapping"),
    ],
)
def test_bad_odometry_sections_are_one_line_errors(tmp_path, section, path, message):
    with pytest.raises(VehicleError) as e:
        vehicle_of(CAR4 + f"odometry: {section}\n")
    assert path in str(e.value) and message in str(e.value), str(e.value)
    f = tmp_path / "bad.yaml"
    f.write_text(CAR4 + f"odometry: {section}\n")
    r = _wlgen("info", str(f))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and path in r.stderr, r.stderr


@pytest.mark.parametrize("double", [False, True])
def test_runtime_layout_with_the_covariance(tmp_path, double):
    """<name>_runtime_t of a vehicle with the section ends with wl_rt_odo_t: the ctypes layout the simulator
    allocates (abi.runtime_type(..., odometry=True)) against the C compiler's sizeof and offsetof."""
    v = vehicle_of(NOISY)
    files = emit_c.standalone(v)
    for name, text in files.items():
        (tmp_path / name.split("/")[-1]).write_text(text)
    (tmp_path / "lay.c").write_text(
        '#include <stdio.h>\n#include <stddef.h>\n#include "car4_runtime.h"\nint main(void) { printf("%u %u %u %u\\n", '
        "(unsigned)sizeof(car4_runtime_t), (unsigned)offsetof(car4_runtime_t, odo), "
        "(unsigned)offsetof(car4_runtime_t, odo.cov), (unsigned)sizeof(wl_rt_odo_t)); return 0; }\n"
    )
    cc = cbackend.find_compiler()
    exe = tmp_path / "lay"
    flags = ["-DWL_DOUBLE"] if double else []
    subprocess.run([cc, "-std=c99", *flags, f"-I{tmp_path}", str(tmp_path / "lay.c"), "-o", str(exe)], check=True)
    got = [int(x) for x in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()]
    real = ctypes.c_double if double else ctypes.c_float
    rt = abi.runtime_type(v.n, real, odometry=True)
    odo = dict(rt._fields_)["odo"]
    assert got == [ctypes.sizeof(rt), rt.odo.offset, rt.odo.offset + odo.cov.offset, ctypes.sizeof(odo)]


def test_plot_draws_the_covariance_of_a_trace(tmp_path):
    """simulate --trace of a vehicle with the section writes pose_cov per tick; plot --trace draws the odometry's
    2-sigma ellipse at the end (its axes from the covariance's eigenvalues) and names the 1-sigma in its title;
    a malformed pose_cov is a one-line error with its line."""
    pytest.importorskip("matplotlib")
    import xml.etree.ElementTree as ET

    f, tr, svg = tmp_path / "car4o.yaml", tmp_path / "t.jsonl", tmp_path / "t.svg"
    f.write_text(NOISY)
    arc = {"t": 0, "cmd": "arc", "length": 4.0, "heading": 0.5}
    r = _wlgen("simulate", str(f), "--trace", str(tr), stdin=json.dumps(arc) + "\n")
    assert r.returncode == 0, r.stderr
    ticks = [json.loads(x) for x in tr.read_text().splitlines()]
    assert all(np.array(t["pose_cov"]).shape == (3, 3) for t in ticks) and ticks[-1]["pose_cov"][0][0] > 0
    end_cov = json.loads(r.stdout.splitlines()[-1])["pose_cov"]
    assert np.allclose(ticks[-1]["pose_cov"], end_cov)
    r = _wlgen("plot", str(f), "--trace", str(tr), "-o", str(svg))
    assert r.returncode == 0, r.stderr
    text = svg.read_text()
    assert 'id="odometry_cov_end"' in text and "odometry 1-sigma (pose_cov)" in text.replace("&#45;", "-")
    root = ET.fromstring(text)
    assert any(el.get("id") == "odometry_cov_end" for el in root.iter())
    bad = tmp_path / "bad.jsonl"
    bad.write_text(json.dumps({**ticks[0], "pose_cov": [[1, 0], [0, 1]]}) + "\n")
    r = _wlgen("plot", str(f), "--trace", str(bad), "-o", str(svg))
    assert r.returncode == 2 and "bad.jsonl:1: field 'pose_cov' must be 3 rows of 3 finite numbers" in r.stderr


def test_verify_compares_the_twist_covariance():
    """verify's agreement of the C and the Python backend takes in forward's twist_cov: the float build's agrees
    with Python's, and the same result with one covariance entry 1 % off is a disagreement."""
    from wlgen.tools import verify

    v = vehicle_of(NOISY)
    cmd = {"cmd": "forward", "steer": [0.1, 0.12, 0.0, 0.0], "drive": [0.5, 0.52, 0.48, 0.5]}
    py = verify.run_command(PythonBackend(v), cmd)
    c = verify.run_command(cbackend.CBackend(v), cmd)
    problem, err = verify.agree_results(v, py, c, "float")
    assert problem is None and 0 < err < 1e-4, (problem, err)
    off = json.loads(json.dumps(c))
    off["twist_cov"][0][0] *= 1.01
    problem, _ = verify.agree_results(v, py, off, "float")
    assert problem is not None and "differs from Python" in problem


def test_float_and_double_builds_book_the_same_covariance():
    """The WL_DOUBLE build of the runtime reports the float build's covariance (within float rounding) on every
    scenario above: car4's arc and straight, with a gyro, one step of 1 rad, diff2 through the heading's wrap
    both ways with a gyro, a refused step, and the NULL arguments; the double forward kinematics refuses what
    the float one refuses."""
    diff2 = (ROOT / "vehicles" / "diff2.yaml").read_text() + "odometry: {wheel_noise: 0.03, steer_noise: 0.02}\n"
    for text, segments, gyro in (
        (NOISY, MOTION, False),
        (NOISY, MOTION, True),
        (NOISY, [((1.0, 0.0, 1.0), 1)], False),
        (diff2, [((0.2, 0.0, 0.8), 450)], True),
        (diff2, [((0.2, 0.0, -0.8), 450)], True),
    ):
        v, run_f = driver(text)
        _, run_d = driver(text, double=True)
        steer, inc, poses = true_motion(v, segments)
        if segments[0][1] == 1:  # one step of 1 rad: the whole turn in one reading
            steer, inc = np.array([steer[0], steer[-1]]), np.array([np.zeros(v.n), inc.sum(axis=0) * 100])
        st, pos = noisy(v, steer, inc, np.random.default_rng(23), *v.odometry, 1)
        heading = poses[:, 2] if gyro else None
        (pf, cf), (pd, cd) = run_f(st[0], pos[0], heading), run_d(st[0], pos[0], heading)
        assert np.allclose(pf, pd, atol=1e-4) and cf[0, 0] > 0
        assert np.allclose(cf, cd, rtol=1e-3, atol=1e-3 * np.abs(cd).max()), (text[:20], cf, cd)
    _, run_d = driver(NOISY, double=True)
    pose, cov = run_d(np.zeros((2, 4)), np.array([np.zeros(4), [2e6] * 4]))
    assert not pose.any() and not cov.any() and run_d.lib.mc_null_args() == 1
    b = cbackend.CBackend(vehicle_of(NOISY), double=True)
    R = b.real * 4
    good = R(0.1, 0.1, 0.0, 0.0)
    for st, dr, c in ((None, R(), (b.real * 9)()), (good, None, (b.real * 9)()), (good, R(), None)):
        assert b._twist_cov(st, dr, c) != 0
    assert b._twist_cov(good, R(1, math.nan, 1, 1), (b.real * 9)()) != 0
