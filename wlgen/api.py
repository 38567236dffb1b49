# SPDX-License-Identifier: MIT
"""The Python API: what ``wlgen info``, ``exec`` and ``generate`` do, as calls.

    >>> import wlgen
    >>> car = wlgen.load("vehicles/car4.yaml")
    >>> cmd = car.velocity(0.2, 0.1)            # the wheel set-points for v = 0.2 m/s, w = 0.1 rad/s
    >>> plan = car.two_arc(2.0, 1.0, 0.3)       # the optimal 2-arc manoeuvre to (2 m, 1 m, 0.3 rad)
    >>> plan.pose                               # where it ends, relative to the start
    (2.0000000000000013, 0.9999999999999996, 0.3)
    >>> files = wlgen.generate(car)             # {relative path: C text}, what `wlgen generate` writes

Each call runs through the same code as the ``wlgen exec`` command of the same name (the JSON checks of
wlgen.frontend.commands, then a backend), and returns a frozen dataclass with exactly the fields of exec's
result object.  ``backend="c"`` runs the compiled C through ctypes, as ``exec --backend c`` does: double
(``WL_DOUBLE``) by default, as exec's, or ``precision="float"``, the firmware's build.  Every refusal raises :class:`WlgenError`, whose message is the one the CLI prints.
"""

from __future__ import annotations

import io
import json
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any

from wlgen.abi import MotionError, moves_of, tightest_radius
from wlgen.backends.cbackend import CBackend
from wlgen.backends.motion import PythonBackend
from wlgen.codegen.admissible import admissible_set
from wlgen.codegen.cbuild import BuildError
from wlgen.codegen.emit_c import check_names, outputs
from wlgen.frontend import commands
from wlgen.frontend.model import VehicleError, file_label, load_vehicle
from wlgen.tools import simulate as sim

__all__ = [
    "Forward",
    "Info",
    "Plan",
    "Segment",
    "Simulation",
    "Vehicle",
    "WheelCommand",
    "WheelInfo",
    "WlgenError",
    "generate",
    "load",
]

Vec = tuple[float, ...]


class WlgenError(Exception):
    """Any refusal of the API. ``kind``: exec's error kind (``invalid_command``, ``unsupported``,
    ``steer_limit``, ``no_solution``), or ``vehicle`` for a vehicle file wlgen cannot use, or ``build`` when
    the C backend cannot be compiled. ``str(exc)`` is the message the CLI prints for the same input."""

    def __init__(self, kind: str, message: str):
        self.kind, self.message = kind, message
        super().__init__(message)


@dataclass(frozen=True)
class WheelCommand:
    """A velocity command's set-points (exec's ``velocity`` result): per wheel the steer angle (rad) and rim
    speed (m/s); the scale applied to stay within the wheel-speed limit; the twist (vx, vy, wz) of the
    reference point R actually driven; and whether the steer limits changed the command."""

    steer: Vec
    speed: Vec
    scale: float
    twist: Vec
    limited: bool


@dataclass(frozen=True)
class Segment:
    """One segment of a position move: its mode (``STEERING_IN_PLACE``, ``DRIVING_ARC``, ...), per-wheel steer
    angles and drive distances, the body twist over the segment, arc length and heading change, and the
    instantaneous centre of rotation (x, y) in the start frame (None for a straight drive or a steer)."""

    mode: str
    steer: Vec
    drive: Vec
    twist: Vec
    length: float
    heading: float
    icr: Vec | None


@dataclass(frozen=True)
class Plan:
    """A position move (exec's ``arc``, ``turn``, ``crab``, ``move``, ``two_arc`` result): its segments in order,
    the pose (x, y, heading) it ends at relative to the start, and its cost (total drive length of R)."""

    segments: tuple[Segment, ...]
    pose: Vec
    cost: float | None = None


@dataclass(frozen=True)
class Forward:
    """Forward kinematics (exec's ``forward`` result): the least-squares twist of the wheel motions, each wheel's
    residual (m), and the pose the twist integrates to."""

    twist: Vec
    residual: Vec
    pose: Vec
    #: The twist's covariance (3 x 3 rows: vx, vy, w) under the file's encoder noise model (``odometry:``; all 0
    #: without one): docs/runtime.md, "Odometry covariance".
    twist_cov: tuple[Vec, ...] = ()


@dataclass(frozen=True)
class Simulation:
    """What ``wlgen simulate`` prints (the kinematic world, the float build of the runtime): the events before the
    end (each as printed: a dict), then the end event's fields: time, state, the true pose, the runtime's crude
    and odometry estimates, the slip indicator and the odometry pose's covariance (3 x 3 rows: x, y, heading;
    all 0 without the file's ``odometry:`` noise model; docs/runtime.md, "Odometry covariance")."""

    events: tuple
    t: float
    state: str
    pose: Vec
    crude_pose: Vec
    odometry: Vec
    slip: float
    pose_cov: tuple[Vec, ...]


@dataclass(frozen=True)
class WheelInfo:
    index: int
    name: str
    x: float
    y: float
    #: Steered by the kinematics; a steerable wheel of a vehicle classified skid steered is held at 0.
    steered: bool
    steerable: bool
    #: rad: the wheel's steer range in force (its own ``steer:``, else limits.steer); (0, 0) for a wheel not steered.
    steer_range: tuple[float, float]
    #: m: the wheel's diameter (its own ``diameter:``, else wheel_diameter).
    diameter: float
    #: Steering-axis offset (m): the contact point lies this far from (x, y) along the wheel's axle (0: none).
    steer_offset: float = 0.0


@dataclass(frozen=True)
class Info:
    """What ``wlgen info`` prints, as values."""

    name: str
    source: str
    kind: str  # "fully steered", "partially steered" or "skid steered"
    reference_x: float  # R = (reference_x, 0)
    wheel_diameter: float
    wheels: tuple[WheelInfo, ...]
    #: m: the tightest turning radius measured at R (0: point turns; inf: straight lines only).
    tightest_radius: float
    #: The ICR offsets from R the steer limits admit (m, on the reference line), as closed intervals.
    icr_intervals: tuple[tuple[float, float], ...]
    #: The exec commands (and Vehicle methods) this vehicle carries out.
    moves: tuple[str, ...]
    warnings: tuple[str, ...]


def _vec(x: Any) -> Vec:
    return tuple(float(v) for v in x)


def _result(cls, res: dict):
    """The dataclass of an exec result object (its fields, no more, no fewer: a mismatch is a defect)."""
    names = [f.name for f in fields(cls)]
    extra = set(res) - set(names)
    assert not extra, f"{cls.__name__}: exec gave fields {sorted(extra)} the API does not know"
    kw = {}
    for name in names:
        if name not in res:
            continue
        val = res[name]
        if name == "segments":
            val = tuple(_result(Segment, s) for s in val)
        elif name.endswith("_cov"):
            val = tuple(_vec(row) for row in val)
        elif isinstance(val, list):
            val = _vec(val)
        kw[name] = val
    return cls(**kw)


class Vehicle:
    """A loaded, validated vehicle and a backend to run its kinematics (see :func:`load`)."""

    def __init__(self, model: Any, backend: str = "python", precision: str = "double"):
        if backend not in ("python", "c"):
            raise WlgenError("invalid_command", f"backend must be 'python' or 'c', not {backend!r}")
        if precision not in ("float", "double"):
            raise WlgenError("invalid_command", f"precision must be 'float' or 'double', not {precision!r}")
        if backend == "python" and precision != "double":
            raise WlgenError("invalid_command", "precision='float' needs backend='c' (the Python backend is double)")
        self.model = model
        self.backend_name, self.precision = backend, precision
        self._backend: Any = None

    def __repr__(self) -> str:
        return f"<wlgen.Vehicle {self.model.name!r} from {self.model.source} ({self.model.kind}, {self.backend_name})>"

    @property
    def name(self) -> str:
        return self.model.name

    @property
    def n_wheels(self) -> int:
        return self.model.n

    def _impl(self):
        if self._backend is None:
            if self.backend_name == "c":
                try:
                    self._backend = CBackend(self.model, double=self.precision == "double")
                except BuildError as exc:
                    raise WlgenError("build", str(exc)) from None
            else:
                self._backend = PythonBackend(self.model)
        return self._backend

    def _run(self, cmd: str, cls, **given):
        """One exec command: the same JSON checks (wlgen.frontend.commands.parse) and dispatch as the CLI."""
        obj = {"cmd": cmd, **{k: (list(v) if isinstance(v, (list, tuple)) else v) for k, v in given.items()}}
        try:
            name, args = commands.check(obj)  # exec's checks of a decoded line (numbers, finite, fields)
            res = commands.run(self._impl(), name, args)
        except MotionError as exc:
            raise WlgenError(exc.code, exc.message) from None
        return _result(cls, res)

    # ---------------------------------------------------------------- queries
    def info(self) -> Info:
        """What ``wlgen info`` prints: class, reference point, wheels, tightest turn, admissible ICR set."""
        v = self.model
        admissible = admissible_set(v)
        intervals = admissible if v.has_steering else ()
        wheels = tuple(
            WheelInfo(
                w.index,
                w.name,
                float(w.x),
                float(v.body_y(w)),
                w.steered,
                w.steerable,
                (float(v.steer_range(w)[0]), float(v.steer_range(w)[1])) if w.steered else (0.0, 0.0),
                float(v.diameter_of(w)),
                float(w.offset),
            )
            for w in v.wheels
        )
        return Info(
            name=v.name,
            source=v.source,
            kind=str(v.kind),
            reference_x=float(v.x_ref),
            wheel_diameter=float(v.wheel_diameter),
            wheels=wheels,
            tightest_radius=float(tightest_radius(admissible)),
            icr_intervals=tuple((float(a), float(b)) for a, b in intervals),
            moves=moves_of(v.kind),
            warnings=tuple(v.warnings),
        )

    # ---------------------------------------------------------------- velocity
    def velocity(
        self, v: float, w: float, crab: float = 0.0, prev_steer: Sequence[float] | None = None
    ) -> WheelCommand:
        """Wheel set-points for speed v (m/s) of R, yaw rate w (rad/s) and crab angle (rad); exec's ``velocity``.
        prev_steer: the wheels' current angles (file order), for the choice between an angle and its flip."""
        return self._run("velocity", WheelCommand, v=v, w=w, crab=crab, **_prev(prev_steer))

    def twist(self, vx: float, vy: float, wz: float, prev_steer: Sequence[float] | None = None) -> WheelCommand:
        """Wheel set-points for a twist of the body frame at the vehicle file's origin: vx forward and vy left
        (m/s), wz counter-clockwise (rad/s), as a ROS Twist of the base frame (REP 103); exec's ``twist``.
        A twist the vehicle cannot follow is saturated or refused as velocity commands are (control.velocity_limit);
        the result's twist is the one driven."""
        return self._run("twist", WheelCommand, vx=vx, vy=vy, wz=wz, **_prev(prev_steer))

    def forward(self, steer: Sequence[float], drive: Sequence[float]) -> Forward:
        """The body motion that best explains the wheels' steer angles and drive distances; exec's ``forward``."""
        return self._run("forward", Forward, steer=steer, drive=drive)

    # ---------------------------------------------------------------- position moves
    def arc(self, length: float, heading: float, prev_steer: Sequence[float] | None = None) -> Plan:
        """Drive R `length` m along an arc turning by `heading` rad (0: straight); exec's ``arc``."""
        return self._run("arc", Plan, length=length, heading=heading, **_prev(prev_steer))

    def turn(self, heading: float, prev_steer: Sequence[float] | None = None) -> Plan:
        """Turn on the spot about R by `heading` rad; exec's ``turn``."""
        return self._run("turn", Plan, heading=heading, **_prev(prev_steer))

    def crab(self, x: float, y: float, prev_steer: Sequence[float] | None = None) -> Plan:
        """Drive straight to (x, y) without turning (fully steered vehicles); exec's ``crab``."""
        return self._run("crab", Plan, x=x, y=y, **_prev(prev_steer))

    def move(self, x: float, y: float, heading: float | None = None, prev_steer: Sequence[float] | None = None) -> Plan:
        """Go to (x, y) (and the heading, if given) by the design's moves; exec's ``move``."""
        opt = {} if heading is None else {"heading": heading}
        return self._run("move", Plan, x=x, y=y, **opt, **_prev(prev_steer))

    def two_arc(self, x: float, y: float, heading: float, prev_steer: Sequence[float] | None = None) -> Plan:
        """The optimal 2-arc manoeuvre to the pose (x, y, heading); exec's ``two_arc``."""
        return self._run("two_arc", Plan, x=x, y=y, heading=heading, **_prev(prev_steer))

    # ---------------------------------------------------------------- the runtime
    def simulate(self, events: Sequence[dict], rate: float = 100.0, gyro: bool = False) -> Simulation:
        """Run the compiled runtime against simulated motors (the kinematic world): ``wlgen simulate`` with these
        events (each a dict as a line of its input: ``{"t": 0, "cmd": "arc", "length": 2, "heading": 0.5}``),
        ``--rate`` and ``--gyro``.  An event simulate refuses is an ``error`` event of the result, as it prints."""
        lines = [json.dumps(e, allow_nan=False).encode() + b"\n" for e in events]
        out = io.StringIO()
        try:
            status = sim.run(self.model, lines, out, rate=rate, gyro=gyro)
        except BuildError as exc:
            raise WlgenError("build", str(exc)) from None
        printed = [json.loads(x) for x in out.getvalue().splitlines()]
        if status != 0 or not printed or printed[-1].get("event") != "end":
            raise WlgenError("invalid_command", "the simulation did not end (too many ticks: lower the rate)")
        end = printed[-1]
        return Simulation(
            events=tuple(printed[:-1]),
            t=float(end["t"]),
            state=end["state"],
            pose=_vec(end["pose"]),
            crude_pose=_vec(end["crude_pose"]),
            odometry=_vec(end["odometry"]),
            slip=float(end["slip"]),
            pose_cov=tuple(_vec(row) for row in end["pose_cov"]),
        )


def _prev(prev_steer: Sequence[float] | None) -> dict:
    return {} if prev_steer is None else {"prev_steer": list(prev_steer)}


def load(path: str, backend: str = "python", precision: str = "double") -> Vehicle:
    """Read and validate a vehicle file (what ``wlgen info`` checks). backend: ``"python"`` (the reference) or
    ``"c"`` (the generated C, compiled on first use: double, or ``precision="float"``). Raises WlgenError with
    the CLI's FILE:LINE: PATH: message for a file wlgen cannot use."""
    try:
        model = load_vehicle(str(path), file_label(str(path)))
    except VehicleError as exc:
        raise WlgenError("vehicle", str(exc)) from None
    except OSError as exc:
        raise WlgenError("vehicle", f"{path}: cannot read the vehicle file: {exc.strerror or exc}") from None
    return Vehicle(model, backend, precision)


def generate(vehicles: Vehicle | Sequence[Vehicle]) -> dict[str, str]:
    """What ``wlgen generate`` writes for these vehicles: {path relative to the output folder: text}, the library
    (``wl/``) once and one folder per vehicle. Pure: nothing is written."""
    models = [v.model for v in ([vehicles] if isinstance(vehicles, Vehicle) else vehicles)]
    try:
        check_names(models)
    except VehicleError as exc:
        raise WlgenError("vehicle", str(exc)) from None
    return dict(outputs(models))
