"""The physics world of ``wlgen simulate --world mujoco``: a MuJoCo model generated from the vehicle file.

The runtime driver (``wlgen.tools.simulate.Simulator``: the compiled C runtime, its HAL, the events) is the
kinematic world's; only the world differs.  The model: a chassis box with a free joint; per wheel (at the
file's x and y, its centre one radius above the ground) a steer hinge about the vertical through the
contact point for steered wheels (through the steering axis, the wheel its steer_offset from it along the
axle, for a wheel with one), and a drive hinge about the wheel's axle; the wheel a tyre of the file's
diameter and ``physics.wheel_width`` with a rounded crown (an ellipsoid: it touches the ground at one point
in the middle of its tread, the patch's scrub torque a torsional friction about it; a flat cylinder's two
rim contacts would shift the load between them and shake the chassis whenever a wheel pivots).  Only
wheels touch the ground (explicit contact pairs, so a wheel's friction can differ: ``patch:``).

Motors follow the HAL as the kinematic world's ideal motors do: each joint's set-point is that motor's
profile (``simulate.Wheel``: steer within ``steer_rate``, drive to a distance or at a velocity within
``wheel_speed`` and ``wheel_accel``), tracked by a stiff position/velocity servo with a torque limit.  A
steer motor moves by its profile once per runtime tick, its set-point interpolated across the tick's physics
steps (a servo's cyclic set-point interpolation: a target reached early in the tick does not make the
wheel turn in bursts).
Encoders read the joints (quantised by the driver).  The true pose is MuJoCo's chassis body relative to
where it settled at t = 0; per-wheel slip is the contact point's velocity along and across the wheel's
rolling direction, integrated (m).

``mujoco`` is optional (``pip install mujoco``, the ``physics`` extra) and imported only here, only when used.
``python3 -m wlgen.tools.world_mujoco --table`` prints the README's table; ``--bench`` the speed benchmark.
"""

from __future__ import annotations

import argparse
import glob
import io
import json
import math
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from wlgen import SOURCE_TREE
from wlgen.backends.cbackend import CBackend
from wlgen.backends.motion import MotionError
from wlgen.frontend.model import SKID, Vehicle, load_vehicle
from wlgen.tools import simulate
from wlgen.tools.simulate import SetpointWorld
from wlgen.tools.simulate import Wheel as MotorProfile

G = 9.81
INSTALL_HINT = "the physics world needs MuJoCo: python3 -m pip install 'mujoco>=4'"
SETTLE_TIME = 0.3  # s of physics before t = 0: the vehicle settles on its contacts, motors holding


class PhysicsUnavailable(Exception):
    """MuJoCo is not installed: ``str()`` is the one-line message."""


class TerrainError(ValueError):
    """A bad --terrain value: ``str()`` is the one-line message."""


def load_mujoco() -> Any:
    try:
        import mujoco
    except ImportError:
        raise PhysicsUnavailable(INSTALL_HINT) from None
    return mujoco


@dataclass
class Terrain:
    """The ground: a plane, tilted by ``slope`` (rad, rising along the vehicle's initial +x), with the wheels in
    ``patches`` (index -> friction) on ground of their own friction for the whole run."""

    slope: float = 0.0
    patches: dict = field(default_factory=dict)

    def describe(self) -> str:
        parts = [f"slope {math.degrees(self.slope):g} deg"] if self.slope else ["flat"]
        parts += [f"patch under wheel {i} (friction {mu:g})" for i, mu in sorted(self.patches.items())]
        return ", ".join(parts)


TERRAIN_HELP = (
    "the physics world's ground (repeatable): flat (default); slope:DEG (rising DEG degrees along the "
    "vehicle's initial +x, -45..45); patch:WHEEL:MU (the ground under wheel WHEEL, a name or an index, "
    "has friction MU for the whole run)"
)


def parse_terrain(specs: Sequence[str] | None, vehicle: Vehicle) -> Terrain:
    t = Terrain()
    for spec in specs or ():
        kind, _, rest = spec.partition(":")
        if kind == "flat" and not rest:
            continue
        if kind == "slope" and rest:
            deg = _float(spec, rest, "DEG")
            if not -45.0 <= deg <= 45.0:
                raise TerrainError(f"--terrain {spec}: expected a slope between -45 and 45 degrees")
            t.slope = math.radians(deg)
            continue
        if kind == "patch" and rest.count(":") == 1:
            name, mu_s = rest.split(":")
            names = {w.name: w.index for w in vehicle.wheels}
            if name in names:
                i = names[name]
            elif name.isdigit() and int(name) < vehicle.n:
                i = int(name)
            else:
                raise TerrainError(
                    f"--terrain {spec}: no wheel {name!r}; the wheels are "
                    + ", ".join(f"{w.index} ({w.name})" for w in vehicle.wheels)
                )
            mu = _float(spec, mu_s, "MU")
            if not 1e-3 <= mu <= 10.0:
                raise TerrainError(f"--terrain {spec}: expected a friction MU between 0.001 and 10")
            t.patches[i] = mu
            continue
        raise TerrainError(f"--terrain {spec}: expected flat, slope:DEG or patch:WHEEL:MU")
    return t


def _float(spec, text, what):
    try:
        x = float(text)
    except ValueError:
        raise TerrainError(f"--terrain {spec}: {what} must be a number, found {text!r}") from None
    if not math.isfinite(x):
        raise TerrainError(f"--terrain {spec}: {what} must be finite")
    return x


# ------------------------------------------------------------------ the model


def _servo(inertia, omega):
    """Critically damped servo gains (kp, kv) for a joint of this inertia at this bandwidth."""
    return inertia * omega * omega, 2.0 * inertia * omega


def build(vehicle: Vehicle, terrain: Terrain | None = None) -> Any:
    """-> (MJCF text, per-wheel servo parameters). Everything from the vehicle file's geometry, limits and physics."""
    terrain = terrain or Terrain()
    ph = vehicle.physics
    assert ph is not None  # parse_vehicle fills in every default
    radii = [vehicle.diameter_of(w) / 2.0 for w in vehicle.wheels]  # each wheel its own (``diameter:``)
    r = max(radii)  # the chassis frame at the largest wheel's centre height; each wheel's centre at its radius
    n = vehicle.n
    lx, ly, lz = ph.chassis_size
    xs = [w.x for w in vehicle.wheels]
    cx = 0.5 * (max(xs) + min(xs))
    mw, ww = ph.wheel_mass, ph.wheel_width
    total = ph.chassis_mass + n * mw
    load = total * G / n  # N per wheel on flat ground
    share = total / n
    omega = 0.25 / ph.timestep  # servo bandwidth (rad/s): stiff, and stable at the physics step
    accel = vehicle.limits.wheel_accel
    mus = [terrain.patches.get(i, ph.friction) for i in range(n)]

    def gains(ri):
        """The servos of a wheel of radius ri: drive (its armature, kp, kv, torque limit) and steer (its
        inertia, armature, kp, kv).  kv / kp is 2 / omega for both, whatever the radius."""
        # drive: the wheel's share of the vehicle reflected at the axle, and as much again in the gearbox (armature)
        i_drive = share * ri * ri
        kp_d, kv_d = _servo(2.0 * i_drive, omega)
        tau_d = 4.0 * max(mus) * load * ri + 4.0 * share * accel * ri
        # steer: the wheel about its diameter, a servo stiff enough to hold 1 mrad against the scrub torque
        i_wheel = mw * (3 * ri * ri + ww * ww) / 12.0
        scrub = ph.friction * load * ww / 2.0
        kp_s = max(scrub / 1e-3, i_wheel * omega * omega)
        arm_s = max(kp_s / (omega * omega) - i_wheel, 0.0)
        kv_s = 2.0 * (arm_s + i_wheel) * omega
        return (i_drive, kp_d, kv_d, tau_d), (i_wheel, arm_s, kp_s, kv_s)

    servo = [gains(ri) for ri in radii]
    (_, kp_d, kv_d, _), (_, _, kp_s, kv_s) = servo[0]
    gx, gz = -G * math.sin(terrain.slope), -G * math.cos(terrain.slope)
    sol = f'solref="{ph.contact_softness:.6g} 1"'
    out = [
        f'<mujoco model="{vehicle.name}">',
        f'  <option timestep="{ph.timestep:.6g}" integrator="implicitfast" gravity="{gx:.6g} 0 {gz:.6g}" cone="elliptic"/>',
        "  <worldbody>",
        '    <geom name="ground" type="plane" size="0 0 1" contype="0" conaffinity="0"/>',
        f'    <body name="chassis" pos="0 0 {r:.6g}">',
        '      <freejoint name="root"/>',
        f'      <geom name="chassis" type="box" size="{lx / 2:.6g} {ly / 2:.6g} {lz / 2:.6g}" pos="{cx:.6g} 0 0" '
        f'mass="{ph.chassis_mass:.6g}" contype="0" conaffinity="0"/>',
    ]
    if max(xs) - min(xs) < 0.25 * lx or len({round(vehicle.body_y(w), 9) for w in vehicle.wheels}) < 2:
        # wheels on one line (a differential drive): two frictionless casters under the chassis ends carry it
        rc = 0.25 * r
        for sx in (-1, 1):
            out.append(
                f'      <body name="caster{sx + 1}" pos="{cx + sx * 0.45 * lx:.6g} 0 {rc - r:.6g}">'
                f'<geom name="caster{sx + 1}" type="sphere" size="{rc:.6g}" mass="{0.01 * mw:.6g}" '
                'contype="0" conaffinity="0"/></body>'
            )
        casters = True
    else:
        casters = False
    for w in vehicle.wheels:
        y = vehicle.body_y(w)
        ri, z = radii[w.index], radii[w.index] - r  # the wheel's centre at its own radius above the ground
        (i_drive, _, _, _), (i_wheel, arm_s, _, _) = servo[w.index]
        tyre = (
            f'<geom name="wheel{w.index}" type="ellipsoid" size="{ri:.6g} {ri:.6g} {ww / 2:.6g}" zaxis="0 1 0" '
            f'mass="{mw:.6g}" contype="0" conaffinity="0"/>'
        )
        drive = f'<joint name="drive{w.index}" type="hinge" axis="0 1 0" armature="{i_drive:.6g}"/>'
        if w.steered:
            out += [
                f'      <body name="steer{w.index}" pos="{w.x:.6g} {y:.6g} {z:.6g}">',
                f'        <joint name="steer{w.index}" type="hinge" axis="0 0 1" armature="{arm_s:.6g}"/>',
                f'        <inertial pos="0 0 0" mass="{0.01 * mw:.6g}" diaginertia="{1e-4 * i_wheel + 1e-9:.6g} '
                f'{1e-4 * i_wheel + 1e-9:.6g} {1e-4 * i_wheel + 1e-9:.6g}"/>',
                # a steering-axis offset: the wheel D along its axle from the hinge (the steer frame's y)
                f'        <body name="wheel{w.index}"' + (f' pos="0 {float(w.offset):.6g} 0">' if w.offset else ">"),
                f"          {drive}",
                f"          {tyre}",
                "        </body>",
                "      </body>",
            ]
        else:
            out += [
                f'      <body name="wheel{w.index}" pos="{w.x:.6g} {y:.6g} {z:.6g}">',
                f"        {drive}",
                f"        {tyre}",
                "      </body>",
            ]
    out += ["    </body>", "  </worldbody>", "  <contact>"]
    for i, mu in enumerate(mus):
        out.append(
            f'    <pair geom1="ground" geom2="wheel{i}" condim="4" friction="{mu:.6g} {mu:.6g} 0.005 0.0001 0.0001" {sol}/>'
        )
    if casters:
        out += [f'    <pair geom1="ground" geom2="caster{c}" condim="1" {sol}/>' for c in (0, 2)]
    out += ["  </contact>", "  <actuator>"]
    for w in vehicle.wheels:
        (_, kp_d, kv_d, tau_d), (_, _, kp_s, kv_s) = servo[w.index]
        if w.steered:
            out.append(
                f'    <general name="steer{w.index}" joint="steer{w.index}" gainprm="{kp_s:.6g}" '
                f'biastype="affine" biasprm="0 {-kp_s:.6g} {-kv_s:.6g}"/>'
            )
        out.append(
            f'    <general name="drive{w.index}" joint="drive{w.index}" gainprm="{kp_d:.6g}" biastype="affine" '
            f'biasprm="0 {-kp_d:.6g} {-kv_d:.6g}" forcelimited="true" forcerange="{-tau_d:.6g} {tau_d:.6g}"/>'
        )
    out += ["  </actuator>", "</mujoco>"]
    # the steer loop's integral gain (1/s): well below the bandwidth
    return "\n".join(out) + "\n", {"kv_kp_drive": kv_d / kp_d, "kv_kp_steer": kv_s / kp_s, "ki_steer": 0.08 * omega}


def _se2_rel(p0, p):
    """p expressed in the frame of p0 (x, y, heading)."""
    c, s = math.cos(p0[2]), math.sin(p0[2])
    dx, dy = p[0] - p0[0], p[1] - p0[1]
    h = math.atan2(math.sin(p[2] - p0[2]), math.cos(p[2] - p0[2]))
    return [c * dx + s * dy, -s * dx + c * dy, h]


class MujocoWorld(SetpointWorld):
    """A world for ``simulate.Simulator`` (the interface of ``simulate.KinematicWorld``), made of MuJoCo."""

    name = "mujoco"

    def __init__(self, vehicle: Vehicle, terrain: Terrain | None = None, body: Vehicle | None = None):
        """body: the vehicle the physical model is built from (default: ``vehicle``); a test hook for a file
        whose geometry is wrong against the real vehicle (the runtime uses ``vehicle``)."""
        mj = self.mj = load_mujoco()
        self.v = vehicle
        self.body = body or vehicle
        self.terrain = terrain or Terrain()
        self.xml, gains = build(self.body, self.terrain)
        self.model = mj.MjModel.from_xml_string(self.xml)
        self.data = mj.MjData(self.model)
        m = self.model
        #: Each wheel's radius (m, the file's ``diameter:`` or wheel_diameter): rim metres <-> drive radians.
        self.radii = [vehicle.diameter_of(w) / 2.0 for w in vehicle.wheels]
        self.sub_dt = m.opt.timestep
        n = vehicle.n
        jid = lambda name: mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, name)  # noqa: E731
        aid = lambda name: mj.mj_name2id(m, mj.mjtObj.mjOBJ_ACTUATOR, name)  # noqa: E731
        bid = lambda name: mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, name)  # noqa: E731
        self.steered = [w.steered for w in self.body.wheels]
        self.q_drive = np.array([m.jnt_qposadr[jid(f"drive{i}")] for i in range(n)])
        self.v_drive = np.array([m.jnt_dofadr[jid(f"drive{i}")] for i in range(n)])
        self.q_steer = [m.jnt_qposadr[jid(f"steer{i}")] if s else -1 for i, s in enumerate(self.steered)]
        self.v_steer = [m.jnt_dofadr[jid(f"steer{i}")] if s else -1 for i, s in enumerate(self.steered)]
        self.a_drive = np.array([aid(f"drive{i}") for i in range(n)])
        self.a_steer = [aid(f"steer{i}") if s else -1 for i, s in enumerate(self.steered)]
        self.b_wheel = [bid(f"wheel{i}") for i in range(n)]
        # the body whose x axis is the wheel's rolling direction: its steer body, or the chassis
        self.b_frame = [bid(f"steer{i}") if s else bid("chassis") for i, s in enumerate(self.steered)]
        self.b_chassis = bid("chassis")
        self.kd, self.ks = gains["kv_kp_drive"], gains["kv_kp_steer"]
        self.motors = [MotorProfile(vehicle.limits.steer_rate) for _ in range(n)]
        for mo in self.motors:
            mo.mode, mo.target, mo.amax = "vel", 0.0, vehicle.limits.wheel_accel
        self.home = np.zeros(n)
        self.steer_vel = [0.0] * n
        self.steer_int = [0.0] * n
        self.ki = gains["ki_steer"]
        self.slip = np.zeros((n, 2))  # integrated |along|, |across| (m)
        self._vel6 = np.zeros(6)
        self._apply()
        for _ in range(int(round(SETTLE_TIME / self.sub_dt))):
            mj.mj_step(m, self.data)
        self.pose0 = self._raw_pose()
        for i, mo in enumerate(self.motors):
            mo.odo = self.home[i] = self._drive_pos(i)
        self.pose = np.zeros(3)
        self.time = 0.0
        #: The simulated time at which MuJoCo's integration became unstable (the world then stands still).
        self.diverged: float | None = None

    # ------------------------------------------------------------ measurements
    def _drive_pos(self, i):
        return float(self.data.qpos[self.q_drive[i]]) * self.radii[i]

    def _steer(self, i):
        return float(self.data.qpos[self.q_steer[i]]) if self.steered[i] else 0.0

    def _raw_pose(self):
        d = self.data
        p = d.xpos[self.b_chassis]
        R = d.xmat[self.b_chassis]
        return [float(p[0]), float(p[1]), math.atan2(float(R[3]), float(R[0]))]

    # ------------------------------------------------------------ the HAL
    def read(self, i: int) -> Any:
        vel = float(self.data.qvel[self.v_drive[i]]) * self.radii[i]
        return self._steer(i), self._drive_pos(i) - self.home[i], vel, self.motors[i].fault

    def set_home(self, i: int) -> None:
        self.home[i] = self.motors[i].odo = self._drive_pos(i)
        self.motors[i].home = self.home[i]

    # ------------------------------------------------------------ physics
    def _apply(self, h=0.0):
        """Each servo's set-point: its motor profile, its rate as feed-forward, and for steer an integral term
        (the steer motor holds its angle against the wheel's aligning torque, as a geared PI position loop)."""
        ctrl, q = self.data.ctrl, self.data.qpos
        for i, mo in enumerate(self.motors):
            ctrl[self.a_drive[i]] = (mo.odo + self.kd * mo.vel) / self.radii[i]
            if self.steered[i]:
                e = mo.steer - float(q[self.q_steer[i]])
                self.steer_int[i] += e * h * self.ki
                ctrl[self.a_steer[i]] = mo.steer + self.ks * self.steer_vel[i] + self.steer_int[i]
        return ctrl

    def advance(self, dt: float) -> None:
        mj, m, d = self.mj, self.model, self.data
        # whole physics steps per runtime tick, none longer than physics.timestep: no drift against the runtime's clock
        steps = max(1, math.ceil(dt / self.sub_dt - 1e-9))
        h = dt / steps
        if m.opt.timestep != h:
            m.opt.timestep = h
        # each steer motor's profile over the tick, its set-point interpolated linearly across the physics steps
        s0 = [mo.steer for mo in self.motors]
        s1 = [mo.steer_step(dt) for mo in self.motors]
        for i in range(len(self.motors)):
            self.steer_vel[i] = (s1[i] - s0[i]) / dt
        for k in range(steps):
            if self.diverged is not None:
                break
            for i, mo in enumerate(self.motors):
                mo.advance(h, steer=False)
                mo.steer = s0[i] + (s1[i] - s0[i]) * (k + 1) / steps
            self._apply(h)
            qpos = d.qpos.copy()
            mj.mj_step(m, d)
            if d.warning[mj.mjtWarning.mjWARN_BADQACC].number or not (
                np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
            ):
                # unstable (MuJoCo would reset the model): the last good state is kept, and the end says so
                d.qpos[:], d.qvel[:] = qpos, 0.0
                mj.mj_forward(m, d)
                self.diverged = self.time
                break
            self._integrate_slip(h)
        self.time += dt
        self.pose = np.array(_se2_rel(self.pose0, self._raw_pose()))

    def _integrate_slip(self, h):
        mj, m, d = self.mj, self.model, self.data
        v6 = self._vel6
        for i in range(self.v.n):
            r = self.radii[i]
            b = self.b_wheel[i]
            z = d.xpos[b][2]  # the centre's height over the ground (the plane z = 0)
            if z > r * 1.05:
                continue  # not on the ground
            mj.mj_objectVelocity(m, d, mj.mjtObj.mjOBJ_BODY, b, v6, 0)
            w, lin = v6[:3], v6[3:]
            # the wheel's point on the ground, z below the centre: v + w x (0, 0, -z)
            vx, vy = lin[0] - w[1] * z, lin[1] + w[0] * z
            F = d.xmat[self.b_frame[i]]
            fx, fy = F[0], F[3]
            norm = math.hypot(fx, fy) or 1.0
            fx, fy = fx / norm, fy / norm
            self.slip[i, 0] += abs(vx * fx + vy * fy) * h
            self.slip[i, 1] += abs(-vx * fy + vy * fx) * h

    # ------------------------------------------------------------ reports
    def trace_row(self) -> dict:
        return {
            "steer": [self._steer(i) for i in range(self.v.n)],
            "wheel_speed": [float(self.data.qvel[self.v_drive[i]]) * self.radii[i] for i in range(self.v.n)],
            "pose": [float(x) for x in self.pose],
            "wheel_slip": [[float(a), float(b)] for a, b in self.slip],
        }

    def end_fields(self) -> dict:
        out = {
            "pose": [float(x) for x in self.pose],
            "world": "mujoco",
            "wheel_slip": [[round(float(a), 6), round(float(b), 6)] for a, b in self.slip],
        }
        if self.diverged is not None:
            out["physics_error"] = (
                f"MuJoCo's integration became unstable at t={self.diverged:.3f} s: the world "
                "stood still from there (lower physics.timestep or soften the contact)"
            )
        return out


# ------------------------------------------------------------------ runs, calibration, the README table


def run_events(
    vehicle: Vehicle,
    events: Any,
    terrain: Terrain | None = None,
    *,
    world: str = "mujoco",
    body: Any = None,
    perturb_steer: Any = None,
    rate: float = 100.0,
    gyro: bool = False,
) -> Any:
    """Run a list of simulate events (dicts) through the runtime in a world; -> the output events (dicts)."""
    w = MujocoWorld(vehicle, terrain, body=body) if world == "mujoco" else None
    out = io.StringIO()
    text = "".join(json.dumps(e) + "\n" for e in events)
    simulate.run(vehicle, io.StringIO(text), out, rate=rate, world=w, perturb_steer=perturb_steer, gyro=gyro)
    return [json.loads(x) for x in out.getvalue().splitlines()]


CAL_HEADING = 0.8  # rad: the standard manoeuvre, a point turn and an arc turning by as much


def cal_arc_length(vehicle: Vehicle) -> float:
    """The calibration arc's length (m): a radius of 2 m, or three tracks for a wider vehicle."""
    ys = [vehicle.body_y(w) for w in vehicle.wheels]
    return CAL_HEADING * max(2.0, 3.0 * (max(ys) - min(ys)))


def calibrate(vehicle: Vehicle, terrain: Terrain | None = None, rounds: int = 3) -> Any:
    """Fit the skid model's track factor k in the physics world: a point turn by CAL_HEADING, whose wheels roll
    CAL_HEADING * k * y; the expanded-track model then turns CAL_HEADING * k_used / k_true.  Repeated with
    the refined k (secant steps: the scrub is not exactly linear), then an arc.
    -> (k, [(k used, true heading[, "arc"]) per run])."""
    if vehicle.kind != SKID:
        raise ValueError(f"{vehicle.name} is {vehicle.kind}: calibration fits the skid model of skid-steered vehicles")
    k = vehicle.track_factor
    history: list[tuple] = []
    for _ in range(rounds):
        v = with_track_factor(vehicle, k)
        end = run_events(v, [{"t": 0, "cmd": "turn", "heading": CAL_HEADING}], terrain)[-1]
        turned = end["pose"][2]
        history.append((k, turned))
        if not abs(turned) > 1e-3 * CAL_HEADING:
            raise ValueError("the calibration turn did not turn the vehicle at all: check the physics parameters")
        if abs(turned - CAL_HEADING) < 2e-3:
            break
        if len(history) >= 2 and abs(history[-1][1] - history[-2][1]) > 1e-4:  # secant on the last two
            (k0, t0), (k1, t1) = history[-2:]
            k_new = k1 + (CAL_HEADING - t1) * (k1 - k0) / (t1 - t0)
        else:  # the expanded-track model: turned = CAL_HEADING * k_used / k_true
            k_new = k * CAL_HEADING / turned
        k = min(max(k_new, 0.5), 50.0)
    # the same factor on an arc (the rolling turn the model must also serve): its own k by the same model, and
    # the factor used the geometric mean of the two (each manoeuvre's heading then misses by about half the spread)
    v = with_track_factor(vehicle, k)
    end = run_events(v, [{"t": 0, "cmd": "arc", "length": cal_arc_length(vehicle), "heading": CAL_HEADING}], terrain)[
        -1
    ]
    turned = end["pose"][2]
    history.append((k, turned, "arc"))
    if abs(turned) > 1e-3 * CAL_HEADING:
        k = math.sqrt(k * k * CAL_HEADING / turned)
    return k, history


def with_track_factor(vehicle: Vehicle, k: float) -> Vehicle:
    """The same vehicle with skid model k (the wheels' kinematic y rescaled from the physical y)."""
    wheels = tuple(replace(w, y=vehicle.body_y(w) * k) for w in vehicle.wheels)
    return replace(vehicle, wheels=wheels, track_factor=k)


#: The README table's commands per class (bounded sizes: a few seconds of simulated time each).
TABLE_COMMANDS = {
    "fully steered": [
        {"cmd": "crab", "x": 0.5, "y": 0.3},
        {"cmd": "arc", "length": 1.0, "heading": 0.3},
        {"cmd": "turn", "heading": 0.5},
        {"cmd": "move", "x": 1.0, "y": 0.4},
        {"cmd": "two_arc", "x": 1.0, "y": 0.3, "heading": 0.2},
    ],
    "partially steered": [
        {"cmd": "arc", "length": 1.0, "heading": 0.15},
        {"cmd": "turn", "heading": 0.5},
        {"cmd": "move", "x": 2.0, "y": 0.2},
        {"cmd": "two_arc", "x": 2.0, "y": 0.3, "heading": 0.1},
    ],
    "skid steered": [
        {"cmd": "arc", "length": 1.0, "heading": 0.0},
        {"cmd": "turn", "heading": 0.5},
        {"cmd": "arc", "length": 1.0, "heading": 0.5},
    ],
}


def commanded_pose(vehicle: Vehicle, cmd: dict) -> Any:
    """The pose the kinematics say the command ends at (the C backend's result, double)."""
    args = {k: v for k, v in cmd.items() if k != "cmd"}
    try:
        return CBackend(vehicle, double=True)._result(cmd["cmd"], args, None)["pose"]
    except MotionError:
        return None


def table_rows(vehicles: Sequence[Vehicle], calibrated: Any = None) -> list:
    """Rows (vehicle, label, command, commanded, true, crude, odometry, slip indicator, the slip indicator with the
    gyro) for every example."""
    rows = []
    for v in vehicles:
        variants = [("", v)]
        if v.kind == SKID:
            k = (calibrated or {}).get(v.name)
            if k is None:
                k, _ = calibrate(v)
            variants = [("no skid model", v), (f"track_factor {k:.3g}", with_track_factor(v, k))]
        for label, vv in variants:
            for cmd in TABLE_COMMANDS[str(v.kind)]:
                want = commanded_pose(vv, cmd)
                if want is None:
                    continue
                end = run_events(vv, [{"t": 0, **cmd}])[-1]
                gyro = run_events(vv, [{"t": 0, **cmd}], gyro=True)[-1]
                rows.append(
                    (
                        v.name,
                        label,
                        cmd,
                        want,
                        end["pose"],
                        end["crude_pose"],
                        end["odometry"],
                        end["slip"],
                        gyro["slip"],
                    )
                )
    return rows


def _fmt(p):
    return "(" + ", ".join(f"{x:+.3f}" for x in p) + ")"


def table_markdown(rows: Sequence[Any]) -> str:
    out = [
        "| vehicle | command | commanded | true (MuJoCo) | crude | odometry | slip indicator (m) | with --gyro (m) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, label, cmd, want, true, crude, odom, slip, gslip in rows:
        args = " ".join(f"{k}={v:g}" for k, v in cmd.items() if k != "cmd")
        who = name + (f" ({label})" if label else "")
        out.append(
            f"| {who} | {cmd['cmd']} {args} | {_fmt(want)} | {_fmt(true)} | {_fmt(crude)} | {_fmt(odom)} "
            f"| {slip:.2e} | {gslip:.2e} |"
        )
    return "\n".join(out)


def bench(vehicle: Vehicle, seconds: float = 10.0) -> Any:
    """Wall time of `seconds` of simulated velocity driving in the kinematic and the physics world."""
    ev = [{"t": 0, "cmd": "velocity", "v": vehicle.limits.speed_max * 0.5, "w": 0.1}, {"t": seconds, "cmd": "end"}]
    load_mujoco()  # imports are not part of the run
    run_events(vehicle, ev[:1] + [{"t": 0.01, "cmd": "end"}], world="kinematic")  # nor is compiling the C
    out = {}
    for world in ("kinematic", "mujoco"):
        t0 = time.perf_counter()
        run_events(vehicle, ev, world=world)
        out[world] = time.perf_counter() - t0
    return out


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python3 -m wlgen.tools.world_mujoco", description="the physics world's table and benchmark"
    )
    ap.add_argument("--table", action="store_true", help="the README table: every example vehicle's moves")
    ap.add_argument("--bench", metavar="VEHICLE", help="10 s of simulated driving, kinematic and physics world")
    ap.add_argument("vehicles", nargs="*")
    a = ap.parse_args(argv)
    if a.bench:
        t = bench(load_vehicle(a.bench))
        print(
            f"{a.bench}: 10 s simulated: kinematic world {t['kinematic']:.2f} s wall, MuJoCo world {t['mujoco']:.2f} s wall"
        )
    if a.table:
        root = str(SOURCE_TREE / "vehicles")
        files = a.vehicles or sorted(glob.glob(os.path.join(root, "*.yaml")))
        vs = [load_vehicle(f, os.path.relpath(f)) for f in files]
        print(table_markdown(table_rows(vs)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
