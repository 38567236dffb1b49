"""Validated model -> {relative path: C source text}.  Pure: no disk, no clock.

Per vehicle only what depends on the vehicle: its CasADi maps (constants folded),
its unrolled steer choice, its const descriptor (tables, limits, admissible ICR
set, odometry pseudo-inverse, layouts) and thin prefixed wrappers around the
fixed C library (``csrc/``, copied once into ``OUTPUT/wl/`` by ``outputs``).
The templates only substitute and loop over the typed render model built here.
Its callers write the result: ``wlgen generate`` (and ``python3 -m wlgen.tools.refresh`` for generated/)
through ``outdir``; verify, size and the C backend into their temporary or cache folders.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import casadi as cs
import mpmath

from wlgen import __version__, abi, exact
from wlgen.codegen import cgen, kinematics, library, outdir, render
from wlgen.codegen.admissible import admissible_set
from wlgen.frontend.model import FULLY, SKID, Vehicle, VehicleError, effective_values


def _real(x) -> str:
    """The C literal of an exact value (a Dec, a Fraction, a code constant, an mpmath number at exact.PREC),
    rounded to a double once."""
    return cgen.literal(exact.rnd(x))


def _comment_safe(text: str) -> str:
    """A file label fit for a C comment and a C string: printable ASCII, no comment terminator, no quote."""
    out = "".join(ch if 32 <= ord(ch) < 127 and ch not in '"\\' else "?" for ch in text)
    return out.replace("*/", "*?").replace("/*", "?*")


@dataclass(frozen=True)
class WheelRow:
    index: int
    x: str  # C literals
    y: str
    steered: int
    doc: str  # the header's table line
    lim: str = ""  # the wl_steer_limits_t of its steer range (a steered wheel)
    lo: str = "WL_C(0.0)"  # its steer limits (C literals; a fixed wheel's 0)
    hi: str = "WL_C(0.0)"
    radius: str = ""  # its radius (C literal)


@dataclass(frozen=True)
class SteerTable:
    """One wl_steer_limits_t: the steer choice's constants of one steer range (abi.steer_first_tests)."""

    name: str
    lo: str  # C literals
    hi: str
    fast_lo: str
    fast_hi: str
    mid: str
    inner: str
    prev_mid: str
    prev_inner: str
    clamp: int
    narrow: int


def _steer_table(name: str, lo, hi) -> SteerTable:
    """The steer choice's constants of the range [lo, hi], each exactly from the file's decimals, rounded once."""
    with mpmath.workprec(exact.PREC):
        E = exact.to_mpf
        qlo, qhi = E(lo), E(hi)
        eps, fb = E(abi.LIMIT_EPS), E(abi.FAST_BOUND)
        fast_lo, fast_hi = max(qlo - eps, -fb), min(qhi + eps, fb)
        (fast_mid, fast_inner), (prev_mid, prev_inner) = abi.steer_first_tests(lo, hi)
        return SteerTable(
            name,
            _real(lo),
            _real(hi),
            _real(fast_lo),
            _real(fast_hi),
            _real(fast_mid),
            _real(fast_inner),
            _real(prev_mid),
            _real(prev_inner),
            int(fast_lo < qlo or fast_hi > qhi),
            # Limits inside (-pi, pi): a line of travel has just two candidate angles.
            int(-math.pi < lo and hi < math.pi),
        )


@dataclass(frozen=True)
class IcrSet:
    n: int
    lo: tuple
    hi: tuple
    lo_fin: tuple
    hi_fin: tuple
    ends: tuple


#: The stack bounds (bytes: float, WL_DOUBLE) the headers of a vehicle with an odometry: section state for the
#: functions the covariance adds or changes (python3 -m wlgen.tools.stack measures them; tests/test_stack.py).
ODO_STACK = {
    "rt_init": (208, 224),
    "rt_step": (880, 960),
    "rt_set_pose": (48, 48),
    "wheels_to_twist_cov": (272, 336),
}


@dataclass(frozen=True)
class OdometryModel:
    """The encoder noise model as the templates show it: C literals, the header's text, the stack bounds of the
    functions it adds (python3 -m wlgen.tools.stack)."""

    wheel: str
    steer: str
    wheel_text: str
    steer_text: str
    #: {function (no prefix): (float, double)}: ODO_STACK
    stack: dict = field(default_factory=lambda: dict(ODO_STACK))


@dataclass(frozen=True)
class VehicleModel:
    """Everything the per-vehicle templates show, computed once."""

    name: str
    n: int
    kind_label: str
    kind_enum: str
    is_fully: bool
    is_skid: bool
    has_steering: bool
    has_steering_int: int
    has_offsets: bool
    #: bytes (float, double) the wheel map's offsets term adds to the stack bounds of its callers (0, 0 without)
    roll_stack: tuple
    crab_ok: int
    wheels: tuple
    x_ref: str
    x_ref_text: str
    wheel_radius: str
    steer_lo: str
    steer_hi: str
    steer_rate: str
    has_speed_limit: int
    speed_max: str
    wheel_accel: str
    steer_threshold: str
    command_timeout: str
    rmax: str
    fast_lo: str
    fast_hi: str
    saturates: bool
    steer_tables: tuple  # the wl_steer_limits_t of each steer range the steered wheels use (SteerTable)
    own_ranges: bool  # some steered wheel has its own steer range: the descriptor says so (WL_OWN_RANGES)
    own_diameters: bool  # some wheel has its own diameter: the header gives each wheel's radius
    descriptor_steering: str  # the descriptor's has_steering: 0, 1, WL_OWN_RANGES, WL_STEER_OFFSETS or both
    #: bytes added to the headers' stack bounds of the functions that choose steer angles: a wheel's own steer
    #: range brings its own constants and a fully steered vehicle wl_velocity_saturate_own (at most 72 bytes
    #: more measured, python3 -m wlgen.tools.stack --all, on tests/test_wheel_ranges.py's vehicles); 0 otherwise.
    stack_extra: int
    saturate_arg: str  # the descriptor to saturate with, or NULL (refuse)
    refuse: int  # control.velocity_limit: refuse
    wheels_storage: str  # inlined into the velocity IK where it is a few multiply-adds (no steered wheel)
    fast_clamp: int
    fast_mid: str  # the first test |a - mid| <= inner of the steer choice (abi.inner_range): from prev_steer NULL ...
    fast_inner: str
    prev_mid: str  # ... and from given angles
    prev_inner: str
    narrow: int
    maps: tuple
    ops_wheels: int
    ops_exp: int
    odo_p: tuple  # rows of C literals
    icr: IcrSet
    n_ends: int
    p2a_max_eval_float: int
    p2a_max_eval_double: int
    rt_size: dict
    continuous: bool  # control.velocity_transition: continuous
    rt_drive_r: str  # abi.rt_drive_radius, for the header's text
    rt_drive_max: str
    effective: tuple  # the limit and control values in force, defaults marked (model.effective_values)
    #: The odometry covariance (the file's odometry: section), or None.
    odometry: OdometryModel | None = None


def _icr_set(vehicle: Vehicle) -> IcrSet:
    ivs = admissible_set(vehicle)
    return IcrSet(
        n=len(ivs),
        lo=tuple(_real(a) if math.isfinite(a) else "WL_C(0.0)" for a, _ in ivs),
        hi=tuple(_real(b) if math.isfinite(b) else "WL_C(0.0)" for _, b in ivs),
        lo_fin=tuple(int(math.isfinite(a)) for a, _ in ivs),
        hi_fin=tuple(int(math.isfinite(b)) for _, b in ivs),
        ends=tuple(_real(e) for e in abi.icr_endpoints(ivs)),
    )


def leave_out_macros(vehicles: Sequence[Vehicle]) -> tuple:
    """The wheel-module macros (wl_common.h) a firmware linking exactly these vehicles can define to leave out
    code none of them runs, e.g. ``("WL_NO_OWN_RANGES", "WL_NO_STEER_OFFSETS")`` for vehicles without per-wheel
    steer limits and steering-axis offsets."""
    return tuple(m for m, prop in abi.WHEEL_MODULE_MACROS if not any(getattr(v, prop) for v in vehicles))


def render_model(vehicle: Vehicle) -> VehicleModel:
    lim = vehicle.limits
    lo, hi = lim.steer
    maps = []
    ops = {}
    for name, e in kinematics.vehicle_maps(vehicle).items():
        code = cgen.emit_function(e.fn, f"{vehicle.name}_x_{name}", e.doc)
        maps.append(code)
        ops[name] = code.count("const wl_real_t t")
    ops_exp = cgen.emit_function(kinematics.library_maps()["exp"].fn, "x", "").count("const wl_real_t t")
    # One wl_steer_limits_t per steer range the steered wheels use: <name>_steer for limits.steer (the only one
    # when no wheel has its own range), <name>_steer1, ... for the wheels' own, in wheel order.
    tables: dict = {}
    own = 0
    for w in vehicle.wheels:
        r = tuple(vehicle.steer_range(w))
        if w.steered and r not in tables:
            own += r != tuple(lim.steer)
            tables[r] = f"{vehicle.name}_steer" if r == tuple(lim.steer) else f"{vehicle.name}_steer{own}"
    wheels = tuple(
        WheelRow(
            w.index,
            _real(w.x),
            _real(w.y),
            int(w.steered),
            f"[{w.index}] {w.name:<6} x={w.x:+.4f} y={w.y:+.4f} {'steered' if w.steered else 'fixed'}"
            + (f" steer [{w.steer[0]:.4f}, {w.steer[1]:.4f}]" if w.steer is not None and w.steered else "")
            + (f" d={w.diameter:g} m" if w.diameter is not None else ""),
            tables.get(tuple(vehicle.steer_range(w)), "") if w.steered else "",
            _real(vehicle.steer_range(w)[0]) if w.steered else "WL_C(0.0)",
            _real(vehicle.steer_range(w)[1]) if w.steered else "WL_C(0.0)",
            _real(exact.q(vehicle.diameter_of(w)) / 2),
        )
        for w in vehicle.wheels
    )
    icr = _icr_set(vehicle)
    n_ends = len(icr.ends)
    # Every derived constant exactly, from the file's decimals (exact.py), rounded once by _real.
    with mpmath.workprec(exact.PREC):
        E = exact.to_mpf
        qlo, qhi = E(lo), E(hi)
        eps, fb = E(abi.LIMIT_EPS), E(abi.FAST_BOUND)
        fast_lo, fast_hi = max(qlo - eps, -fb), min(qhi + eps, fb)
        (fast_mid, fast_inner), (prev_mid, prev_inner) = abi.steer_first_tests(lo, hi)
        rmax = max(exact.hypot(w.x, w.y) + abs(E(w.offset)) for w in vehicle.wheels)
        radius = exact.q(vehicle.wheel_diameter) / 2
        drive_r = abi.rt_drive_radius_exact(vehicle)
        drive_max = abi.rt_drive_max(vehicle)
    return VehicleModel(
        name=vehicle.name,
        n=vehicle.n,
        kind_label=str(vehicle.kind),
        kind_enum=vehicle.kind.c_name,
        is_fully=vehicle.kind == FULLY,
        is_skid=vehicle.kind == SKID,
        has_steering=vehicle.has_steering,
        has_steering_int=int(vehicle.has_steering),
        has_offsets=vehicle.has_offsets,
        # the roll[] array of n reals and wl_roll_drives' locals, in <name>_wheels' frame
        roll_stack=(8 * vehicle.n + 48, 12 * vehicle.n + 48) if vehicle.has_offsets else (0, 0),
        crab_ok=int(vehicle.kind == FULLY),
        wheels=wheels,
        x_ref=_real(vehicle.x_ref),
        x_ref_text=f"{vehicle.x_ref:.6g}",
        wheel_radius=_real(radius),
        steer_lo=_real(lo),
        steer_hi=_real(hi),
        steer_rate=_real(lim.steer_rate),
        has_speed_limit=int(lim.wheel_speed is not None),
        speed_max=_real(lim.speed_max),
        wheel_accel=_real(lim.wheel_accel),
        steer_threshold=_real(vehicle.control.steer_threshold),
        command_timeout=_real(vehicle.control.command_timeout),
        rmax=_real(rmax),
        fast_lo=_real(fast_lo),
        fast_hi=_real(fast_hi),
        fast_clamp=int(fast_lo < qlo or fast_hi > qhi),
        fast_mid=_real(fast_mid),
        fast_inner=_real(fast_inner),
        prev_mid=_real(prev_mid),
        prev_inner=_real(prev_inner),
        wheels_storage="static" if vehicle.has_steering else "WL_INLINE",
        saturates=vehicle.control.velocity_limit == "saturate" and vehicle.has_steering,
        steer_tables=tuple(_steer_table(name, a, b) for (a, b), name in tables.items()),
        own_ranges=vehicle.own_ranges,
        own_diameters=vehicle.own_diameters,
        descriptor_steering=(
            ("WL_OWN_RANGES_OFFSETS" if vehicle.has_offsets else "WL_OWN_RANGES")
            if vehicle.own_ranges
            else ("WL_STEER_OFFSETS" if vehicle.has_offsets else str(int(vehicle.has_steering)))
        ),
        stack_extra=128 if vehicle.own_ranges else 0,
        refuse=int(vehicle.control.velocity_limit == "refuse"),
        saturate_arg=f"&{vehicle.name}_vehicle"
        if vehicle.control.velocity_limit == "saturate" and vehicle.has_steering
        else "NULL",
        # Limits inside (-pi, pi): a line of travel has just two candidate angles.
        narrow=int(-math.pi < lo and hi < math.pi),
        maps=tuple(maps),
        ops_wheels=ops["wheels"],
        ops_exp=ops_exp,
        odo_p=tuple(tuple(_real(x) for x in row) for row in kinematics.odometry_pinv(vehicle))
        + ((tuple(_real(w.offset) for w in vehicle.wheels),) if vehicle.has_offsets else ()),
        icr=icr,
        n_ends=n_ends,
        p2a_max_eval_float=abi.p2a_max_eval(n_ends, "float"),
        p2a_max_eval_double=abi.p2a_max_eval(n_ends, "double"),
        rt_size=abi.runtime_size(
            vehicle.n, vehicle.odometry is not None, vehicle.control.velocity_transition == "continuous"
        ),
        continuous=vehicle.control.velocity_transition == "continuous",
        rt_drive_r=f"{exact.rnd(drive_r):.6g}",
        rt_drive_max=_real(drive_max),
        effective=tuple(_comment_safe(x) for x in effective_values(vehicle)),
        odometry=None
        if vehicle.odometry is None
        else OdometryModel(
            _real(vehicle.odometry[0]),
            _real(vehicle.odometry[1]),
            f"{vehicle.odometry[0]:g}",
            f"{vehicle.odometry[1]:g}",
        ),
    )


def generate(vehicle: Vehicle) -> dict:
    """The files of one vehicle's folder, keyed by path relative to that folder."""
    v = render_model(vehicle)
    g = {
        "version": __version__,
        "casadi_version": cs.__version__,
        "abi_version": abi.ABI_VERSION,
        "source_c": _comment_safe(vehicle.source),
    }
    ctx = {"g": g, "v": v, "p": vehicle.name, "U": vehicle.name.upper()}
    return {
        f"{vehicle.name}.h": render.render("vehicle.h.jinja", **ctx),
        f"{vehicle.name}.c": render.render("vehicle.c.jinja", **ctx),
        f"{vehicle.name}_runtime.h": render.render("runtime.h.jinja", **ctx),
        f"{vehicle.name}_runtime.c": render.render("runtime.c.jinja", **ctx),
    }


def check_names(vehicles: Sequence[Vehicle]) -> None:
    """Vehicles generated together need their own folders and symbols: VehicleError (naming the file) for a
    name used twice, or one that starts with another's name and ``_`` (``rover`` and ``rover_arm``: their
    symbols could collide in one firmware)."""
    seen: dict[str, str] = {}
    for v in vehicles:
        if v.name in seen:
            raise VehicleError(
                v.source,
                None,
                "name",
                f"name {v.name!r} is also used by {seen[v.name]}: each vehicle needs its own folder",
            )
        seen[v.name] = v.source
    for v in vehicles:
        for other in vehicles:
            if other.name != v.name and v.name.startswith(other.name + "_"):
                raise VehicleError(
                    v.source,
                    None,
                    "name",
                    f"name {v.name!r} starts with {other.name + '_'!r} "
                    f"(vehicle {other.name!r}): their symbols could collide in one firmware",
                )


def outputs(vehicles: Sequence[Vehicle]) -> dict:
    """Everything ``wlgen generate`` writes for these vehicles: {path relative to OUTPUT: text}.

    The library once (``wl/``), then one folder per vehicle, and ``library.json`` (PlatformIO's manifest).
    """
    out = {f"{library.FOLDER}/{name}": text for name, text in library.files().items()}
    for v in vehicles:
        out.update({f"{v.name}/{rel}": text for rel, text in generate(v).items()})
    # The folder as one PlatformIO library (lib_extra_dirs, a path dependency, `pio pkg pack`).
    out[outdir.PIO_MANIFEST] = outdir.library_json((v.name for v in vehicles), leave_out_macros(vehicles))
    return out


def standalone(vehicle: Vehicle) -> dict:
    """One vehicle and the library as a flat {file name: text} (for building in one folder)."""
    files = dict(library.files())
    files.update(generate(vehicle))
    return files
