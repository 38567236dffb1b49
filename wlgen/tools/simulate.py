"""``wlgen simulate``: the emitted C runtime, ticked against simulated motors.

The state machine, the kinematics and both pose estimates are the compiled
generated C (float build, as on the target).  Python provides only the world:
motors that follow their set-points within the vehicle's rate, speed and
acceleration limits, encoders that quantise what they measure, and the true
pose, integrated from the simulated wheels by an independent least-squares
rigid-body fit.
"""

from __future__ import annotations

import ctypes
import json
import math
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from wlgen import abi
from wlgen.backends.cbackend import CBackend
from wlgen.backends.motion import MotionError
from wlgen.frontend import commands
from wlgen.frontend.model import SKID, Vehicle
from wlgen.tools.trace import write_tick

STATES = tuple(s.name for s in abi.State)  # indexed by wl_state_t
EV_STATE, EV_DONE, EV_TIMEOUT, EV_FAILED, EV_FAULT, EV_STEER_STOP = (int(e) for e in abi.Event)
STEER_QUANT = 1e-4  # rad: steer encoder resolution
DRIVE_QUANT = 1e-5  # m: drive encoder resolution at the rim
MAX_SIM_TIME = 3600.0  # s past the last event, a bound for runs without "end"
MAX_EVENT_TIME = 86400.0  # s: a day of simulated time at most
MAX_TICKS = 20_000_000  # runtime steps a run may take (a day and the time-out horizon at 100 Hz fit)


class Wheel:
    """One wheel's steer and drive motors, ideal within their limits."""

    def __init__(self, steer_rate):
        self.steer = 0.0
        self.steer_target = 0.0
        self.steer_rate = steer_rate
        self.odo = 0.0  # absolute drive position (m)
        self.home = 0.0
        self.vel = 0.0
        self.mode = "vel"
        self.target = 0.0  # position (relative to home) or velocity
        self.vmax = 0.0
        self.amax = 1.0
        self.fault = False

    def speed_cmd(self) -> Any:
        """The commanded speed (m/s, signed): drive_at's velocity, or drive_to's speed limit toward a target not
        yet reached (0 once there)."""
        if self.mode == "vel":
            return self.target
        e = self.target - (self.odo - self.home)
        return 0.0 if abs(e) < 1e-9 else math.copysign(self.vmax, e)

    def steer_step(self, dt: float) -> float:
        """The steer angle dt on: toward the target within steer_rate (the motor's state is not changed)."""
        ds = self.steer_target - self.steer
        return self.steer + max(-self.steer_rate * dt, min(self.steer_rate * dt, ds))

    def advance(self, dt: float, steer: bool = True) -> None:
        """dt on: the steer toward its target (unless ``steer`` is false: the caller moves it), the drive on its
        profile."""
        if steer:
            self.steer = self.steer_step(dt)
        if self.fault:
            v_des = 0.0
            amax = self.amax
        elif self.mode == "pos":
            e = self.target - (self.odo - self.home)
            # Brake so as to stop at the target: the trapezoid's descending side.
            v_des = math.copysign(min(self.vmax, math.sqrt(2.0 * self.amax * abs(e))), e)
            amax = self.amax
        else:
            v_des, amax = self.target, self.amax
        dv = max(-amax * dt, min(amax * dt, v_des - self.vel))
        v_new = self.vel + dv
        self.odo += 0.5 * (self.vel + v_new) * dt
        self.vel = v_new
        if self.mode == "pos" and not self.fault:
            e = self.target - (self.odo - self.home)
            if abs(e) < 1e-7 + self.amax * dt * dt or (e * self.vel < 0 and abs(e) < self.vmax * dt):
                self.odo = self.home + self.target
                self.vel = 0.0


class SetpointWorld:
    """The set-point bookkeeping every world shares: the HAL's motor commands recorded on one motor profile
    (:class:`Wheel`) per wheel.

    A world sets ``self.motors`` (a :class:`Wheel` per wheel) and ``self.steered`` (per wheel, whether it steers:
    ``steer_to`` holds an unsteered wheel at 0) and moves the motors on in its own ``advance``.
    """

    motors: list
    steered: list

    def steer_to(self, i: int, angle: float) -> None:
        self.motors[i].steer_target = angle if self.steered[i] else 0.0

    def drive_to(self, i: int, pos: float, speed: float, accel: float) -> None:
        mo = self.motors[i]
        mo.mode, mo.target, mo.vmax, mo.amax = "pos", pos, speed, accel

    def drive_at(self, i: int, vel: float, accel: float) -> None:
        mo = self.motors[i]
        mo.mode, mo.target, mo.amax = "vel", vel, accel

    def stop_all(self, accel: float) -> None:
        for mo in self.motors:
            mo.mode, mo.target, mo.amax = "vel", 0.0, max(accel, 1e-6)
            mo.steer_target = mo.steer

    def set_fault(self, i: int, on: bool) -> None:
        self.motors[i].fault = on

    def speed_cmd(self) -> Any:
        """Per wheel the commanded speed (m/s, signed): see Wheel.speed_cmd."""
        return [mo.speed_cmd() for mo in self.motors]


class KinematicWorld(SetpointWorld):
    """The default world: ideal motors within their limits, the true pose integrated from the simulated wheels.

    Every world offers the same small interface to the runtime driver (:class:`Simulator`): the HAL
    actions (``steer_to``, ``drive_to``, ``drive_at``, ``read``, ``set_home``, ``stop_all``), ``set_fault``,
    ``advance(dt)``, ``pose`` (the true pose), ``speed_cmd()``, ``trace_row()`` and ``end_fields()``.
    """

    name = "kinematic"

    def __init__(self, vehicle: Vehicle):
        self.v = vehicle
        self.motors = [Wheel(vehicle.limits.steer_rate) for _ in vehicle.wheels]
        self.steered = [w.steered for w in vehicle.wheels]
        self.pose = np.zeros(3)
        #: Scrub (m): the contact points' sliding, the sum over the ticks of every wheel's residual of the fit
        #: (the part of its contact point's motion no rigid body motion gives).
        self.scrub = 0.0

    @property
    def wheels(self) -> Any:
        """The motors (``Simulator.wheels``: tests reach into them)."""
        return self.motors

    def read(self, i: int) -> Any:
        """(steer angle, drive position from home, drive velocity, fault): unquantised."""
        w = self.motors[i]
        return w.steer, w.odo - w.home, w.vel, w.fault

    def set_home(self, i: int) -> None:
        self.motors[i].home = self.motors[i].odo

    def advance(self, dt: float) -> None:
        before = [(w.odo, w.steer) for w in self.motors]
        for w in self.motors:
            w.advance(dt)
        rows, rhs = [], []
        for wh, w, (odo0, s0) in zip(self.v.wheels, self.motors, before):
            d = w.odo - odo0
            s = 0.5 * (s0 + w.steer)
            # The contact point: the steering axis (x, y), or D from it along the axle.  The hub moves over the
            # ground by d along the heading (rolling); it is D (-sin s, cos s) from the axis in the body, so the
            # body point under it moves by (d + D ds) along the heading.
            D = float(wh.offset)
            px, py = wh.x - D * math.sin(s), wh.y + D * math.cos(s)
            roll = d + D * (w.steer - s0)
            rows.append([1.0, 0.0, -py])
            rhs.append(roll * math.cos(s))
            if self.v.kind != SKID:
                rows.append([0.0, 1.0, px])
                rhs.append(roll * math.sin(s))
        if self.v.kind == SKID:
            rows.append([0.0, 1.0, 0.0])
            rhs.append(0.0)
        A, b = np.array(rows), np.array(rhs)
        tw, *_ = np.linalg.lstsq(A, b, rcond=None)
        if self.v.kind != SKID:
            e = (A @ tw - b).reshape(-1, 2)
            self.scrub += float(np.sum(np.hypot(e[:, 0], e[:, 1])))
        self.pose = compose(self.pose, se2_exp(tw))

    def trace_row(self) -> dict:
        return {
            "steer": [w.steer for w in self.motors],
            "wheel_speed": [w.vel for w in self.motors],
            "pose": [float(x) for x in self.pose],
        }

    def end_fields(self) -> dict:
        return {"pose": [float(x) for x in self.pose]}


class Simulator:
    """The runtime driver: the compiled runtime, ticked at ``rate`` against a world (default kinematic)."""

    def __init__(
        self,
        vehicle: Vehicle,
        rate: float = 100.0,
        clock_start: float = 0.0,
        world=None,
        perturb_steer=None,
        gyro: bool = False,
        double: bool = False,
    ):
        self.v = vehicle
        self.dt = 1.0 / rate
        self.rate = rate
        #: The runtime's microsecond clock at t = 0 (a controller that has been up for a while).
        self.clock_start = int(round(clock_start * 1e6)) % 2**32
        self.world = world if world is not None else KinematicWorld(vehicle)
        #: A test hook: (wheel, rad) added to that wheel's steer set-points of every position sequence
        #: before the runtime drives it (a wrong kinematics the physics must expose).
        self.perturb_steer = perturb_steer
        #: Feed the runtime a gyro: the world's true heading before every step (rt_gyro).
        self.gyro = gyro
        # the float build (the firmware's precision) unless double
        self.c = CBackend(vehicle, double=True) if double else CBackend(vehicle)
        lib, p = self.c.lib, vehicle.name
        real = self.c.real
        R = real

        Hal, protos = abi.hal_type(real)
        self._cb = [proto(getattr(self, f"_{name}")) for (name, _), proto in zip(abi.HAL_CALLBACKS, protos)]
        self.hal = Hal(None, *self._cb)
        odo = vehicle.odometry is not None  # <name>_runtime_t ends with the covariance's wl_rt_odo_t ...
        continuous = vehicle.control.velocity_transition == "continuous"  # ... and the continuous transition's state
        self.rt = ctypes.create_string_buffer(
            ctypes.sizeof(abi.runtime_type(vehicle.n, real, odometry=odo, continuous=continuous))
        )
        self.lib = lib

        def fn(name, args, res=ctypes.c_int):
            f = getattr(lib, f"{p}_{name}")
            f.argtypes, f.restype = args, res
            return f

        P = ctypes.c_void_p
        T = ctypes.c_uint32  # wl_time_t: microseconds, wrapping
        self.rt_init = fn("rt_init", [P, ctypes.POINTER(Hal), T])
        self.rt_position = fn("rt_position", [P, ctypes.POINTER(self.c.Sequence), T])
        self.rt_velocity = fn("rt_velocity", [P, R, R, R, T])
        self.rt_twist = fn("rt_twist", [P, R, R, R, T])
        self.rt_stop = fn("rt_stop", [P, T])
        self.rt_clear = fn("rt_clear_fault", [P, T])
        self.rt_step = fn("rt_step", [P, T], ctypes.c_uint)
        self.rt_state = fn("rt_state", [P])
        self.rt_error = fn("rt_error", [P])
        self.rt_steer = fn("rt_steer", [P], ctypes.POINTER(real))
        self.rt_pose = fn("rt_pose", [P, ctypes.POINTER(real), ctypes.POINTER(real), ctypes.POINTER(real)], None)
        self.rt_gyro = fn("rt_gyro", [P, R], None)
        #: The odometry pose's covariance (generated for a file with an odometry: section; else 0).
        self.rt_pose_cov = fn("rt_pose_cov", [P, ctypes.POINTER(real)], None) if odo else None
        self.now = 0.0
        self.ticks = 0
        self.stepped = False  # at least one step since the last command
        self.last_step = 0.0
        self.commands = [[0.0, 0.0] for _ in vehicle.wheels]  # last (steer, drive) set-point per wheel
        self.nonfinite = 0
        if self.rt_init(self.rt, ctypes.byref(self.hal), self.clock()) != 0:
            raise RuntimeError("rt_init refused a complete HAL")  # a wlgen bug, not bad input
        self.state = self.rt_state(self.rt)

    @property
    def wheels(self) -> Any:
        """The kinematic world's motors (tests reach into them)."""
        return self.world.wheels

    @property
    def pose(self) -> Any:
        return self.world.pose

    def clock(self) -> int:
        """The runtime's clock (wl_time_t, us, wrapping) at the current tick: exact, no drift."""
        return (self.clock_start + round(self.ticks * 1_000_000 / self.rate)) % 2**32

    # ------------------------------------------------------------ the HAL
    def _finite(self, *xs):
        if all(math.isfinite(x) for x in xs):
            return True
        self.nonfinite += 1
        return False

    def _steer_to(self, user, i, angle):
        if self._finite(angle):
            self.world.steer_to(i, angle)
            self.commands[i][0] = angle

    def _drive_to(self, user, i, pos, speed, accel):
        if self._finite(pos, speed, accel) and speed > 0 and accel > 0:
            self.world.drive_to(i, pos, speed, accel)
            self.commands[i][1] = pos

    def _drive_at(self, user, i, vel, accel):
        if self._finite(vel, accel) and accel > 0:
            self.world.drive_at(i, vel, accel)
            self.commands[i][1] = vel

    def _read(self, user, i, out):
        steer, pos, vel, fault = self.world.read(i)
        out[0].steer = round(steer / STEER_QUANT) * STEER_QUANT
        out[0].position = round(pos / DRIVE_QUANT) * DRIVE_QUANT
        out[0].velocity = vel
        out[0].fault = 1 if fault else 0

    def _set_home(self, user, i):
        self.world.set_home(i)

    def _stop_all(self, user, accel):
        if self._finite(accel):
            self.world.stop_all(accel)

    # ------------------------------------------------------------ the world
    def _advance(self):
        self.world.advance(self.dt)
        self.ticks += 1
        self.now = self.ticks * self.dt  # no drift over long runs

    def estimates(self) -> Any:
        R = self.c.real
        crude, odom, slip = (R * 3)(), (R * 3)(), R()
        self.rt_pose(self.rt, crude, odom, ctypes.byref(slip))
        return list(crude), list(odom), slip.value

    def pose_cov(self) -> list:
        """The runtime's odometry pose covariance (<name>_rt_pose_cov), 3 x 3 rows; 0 without a noise model."""
        cov = (self.c.real * 9)()
        if self.rt_pose_cov is not None:
            self.rt_pose_cov(self.rt, cov)
        return [list(cov[3 * r : 3 * r + 3]) for r in range(3)]

    # ------------------------------------------------------------ commands
    def command(self, cmd: str, args: dict, out: Output) -> Any:
        t = self.now
        now = self.clock()
        self.stepped = False
        if cmd == "stop":
            self.rt_stop(self.rt, now)
        elif cmd == "fault":
            self.world.set_fault(args["wheel"], True)
        elif cmd == "clear_fault":
            for i in range(self.v.n):
                self.world.set_fault(i, False)
            st = self.rt_clear(self.rt, now)
            if st != 0:
                out.error(t, abi.error_kind(st))
        elif cmd in ("velocity", "twist"):
            if cmd == "velocity":
                st = self.rt_velocity(self.rt, args["v"], args["w"], args.get("crab", 0.0), now)
            else:
                st = self.rt_twist(self.rt, args["vx"], args["vy"], args["wz"], now)
            if st != 0:
                out.error(t, abi.error_kind(st))
        else:
            try:
                seq = self.c.raw_sequence(cmd, args, self.rt_steer(self.rt))
            except MotionError as e:
                out.error(t, e.code)
                return
            if self.perturb_steer is not None:
                wi, d = self.perturb_steer
                for k in range(seq.count):
                    seq.segment[k].steer[wi] += d
            st = self.rt_position(self.rt, ctypes.byref(seq), now)
            if st != 0:
                out.error(t, abi.error_kind(st))
        self._note_state(out)

    def _note_state(self, out):
        s = self.rt_state(self.rt)
        if s != self.state:
            self.state = s
            out.emit({"t": r6(self.now), "event": "state", "state": STATES[s]})

    def step(self, out: Output, trace: Any) -> Any:
        if self.gyro:
            self.rt_gyro(self.rt, float(self.world.pose[2]))
        ev = self.rt_step(self.rt, self.clock())
        self.stepped = True
        self.last_step = self.now
        if ev & EV_TIMEOUT:
            out.emit({"t": r6(self.now), "event": "timeout"})
        if ev & EV_FAILED:
            out.error(self.now, abi.error_kind(self.rt_error(self.rt)))
        if ev & EV_STEER_STOP:
            out.emit({"t": r6(self.now), "event": "steer_stop"})
        self._note_state(out)
        if ev & EV_DONE:
            out.emit({"t": r6(self.now), "event": "done"})
        if trace is not None:
            crude, odom, slip = self.estimates()
            write_tick(
                trace,
                t=r6(self.now),
                state=STATES[self.state],
                steer_cmd=[c[0] for c in self.commands],
                drive_cmd=[c[1] for c in self.commands],
                world=self.world.trace_row(),
                speed_cmd=self.world.speed_cmd(),
                crude_pose=crude,
                odometry=odom,
                slip=slip,
                pose_cov=self.pose_cov() if self.rt_pose_cov is not None else None,
            )
        self._advance()


def r6(t: float) -> float:
    return round(t, 6)


def se2_exp(tw: Sequence[float]) -> Any:
    vx, vy, w = tw
    if abs(w) < 1e-9:
        a, b = 1.0 - w * w / 6.0, w / 2.0
    else:
        a, b = math.sin(w) / w, (1.0 - math.cos(w)) / w
    return np.array([a * vx - b * vy, b * vx + a * vy, w])


def compose(p: Any, d: Any) -> Any:
    c, s = math.cos(p[2]), math.sin(p[2])
    h = math.atan2(math.sin(p[2] + d[2]), math.cos(p[2] + d[2]))
    return np.array([p[0] + c * d[0] - s * d[1], p[1] + s * d[0] + c * d[1], h])


class Output:
    def __init__(self, stream):
        self.stream = stream

    def emit(self, obj: Any) -> None:
        self.stream.write(json.dumps(obj, allow_nan=False) + "\n")

    def error(self, t: float, code: str) -> None:
        self.emit({"t": r6(t), "event": "error", "error": code})


SIM_COMMANDS = {"stop": (), "fault": ("wheel",), "clear_fault": (), "end": ()}


def parse_event(line: str, n_wheels: int) -> Any:
    """-> (t, cmd, args); raises MotionError('invalid_command')."""
    obj = commands.load_json(line)
    if not isinstance(obj, dict):
        raise MotionError("invalid_command", "expected a JSON object")
    t = obj.pop("t", None)
    if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0 <= t <= MAX_EVENT_TIME:  # NaN fails too
        raise MotionError("invalid_command", f'every event needs a time "t" in [0, {MAX_EVENT_TIME:g}] s')
    cmd = obj.get("cmd")
    if cmd in SIM_COMMANDS:
        fields = set(obj) - {"cmd"}
        if fields != set(SIM_COMMANDS[cmd]):
            raise MotionError("invalid_command", f"{cmd}: expected fields {SIM_COMMANDS[cmd]}")
        args = {}
        if cmd == "fault":
            wv = obj["wheel"]
            if isinstance(wv, bool) or not isinstance(wv, int) or not 0 <= wv < n_wheels:
                raise MotionError("invalid_command", f"fault: wheel must be an integer in [0, {n_wheels})")
            args["wheel"] = wv
        return float(t), cmd, args
    cmd, args = commands.parse(json.dumps(obj))
    return float(t), cmd, args


def run(
    vehicle: Vehicle,
    stream_in: Any,
    stream_out: Any,
    rate: float = 100.0,
    trace_path: str | None = None,
    clock_start: float = 0.0,
    world: Any = None,
    perturb_steer: Any = None,
    gyro: bool = False,
) -> int:
    """world: a world object (default: the kinematic world of the vehicle); perturb_steer: a test hook (Simulator);
    gyro: feed the runtime the world's true heading as a gyro."""
    sim = Simulator(vehicle, rate, clock_start, world=world, perturb_steer=perturb_steer, gyro=gyro)
    out = Output(stream_out)
    events = []
    last_t = 0.0
    for line in stream_in:
        if not line.strip():
            continue
        try:
            t, cmd, args = parse_event(commands.decode_line(line), vehicle.n)
            if t < last_t:
                if cmd != "stop":
                    raise MotionError("invalid_command", "events must come in time order")
                t = last_t  # a stop is never dropped: it acts as soon as it can
        except MotionError as e:
            events.append((last_t, "_error", {"code": e.code}))
            continue
        last_t = t
        events.append((t, cmd, args))
    if last_t * rate > MAX_TICKS:
        print(
            f"wlgen: error: the events reach t={last_t:g} s, {last_t * rate:.0f} ticks at {rate:g} Hz: at most "
            f"{MAX_TICKS} ticks a run (lower --rate or split the run)",
            file=sys.stderr,
        )
        return 2
    trace = open(trace_path, "w") if trace_path else None
    end_t = None
    ticks, cut = 0, False
    i = 0
    horizon = last_t + MAX_SIM_TIME
    try:
        while True:
            while i < len(events) and events[i][0] <= sim.now + 1e-9:
                t, cmd, args = events[i]
                i += 1
                if cmd == "_error":
                    out.error(sim.now, args["code"])
                elif cmd == "end":
                    end_t = t
                else:
                    sim.command(cmd, args, out)
            if end_t is not None and sim.now >= end_t - 1e-9:
                break
            if end_t is None and i >= len(events) and sim.state in (0, 6) and sim.stepped:
                sim.now = sim.last_step  # the vehicle came to rest at that tick
                break
            if sim.now > horizon:
                break
            if ticks >= MAX_TICKS:
                print(f"wlgen: error: stopped after {MAX_TICKS} ticks, the bound a run may take", file=sys.stderr)
                cut = True
                break
            ticks += 1
            sim.step(out, trace)
    finally:
        if trace:
            trace.close()
    crude, odom, slip = sim.estimates()
    if sim.nonfinite:
        out.error(sim.now, "nonfinite_command")  # never expected: the runtime sent a NaN or inf to a motor
    end = {"t": r6(sim.now), "event": "end", "state": STATES[sim.state]}
    end.update(sim.world.end_fields())  # "pose" (the true pose), and what else the world measures
    end.update({"crude_pose": crude, "odometry": odom, "slip": slip, "pose_cov": sim.pose_cov()})
    out.emit(end)
    return 2 if cut else 0
