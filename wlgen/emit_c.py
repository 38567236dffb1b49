"""Validated model -> {relative path: C source text}.  Pure: no disk, no clock.

Only the CLI writes the result to disk.  The output depends on nothing but the
model (and the wlgen and CasADi versions it names), so ``generated/`` can be
compared byte for byte.
"""

from __future__ import annotations

import importlib.resources
import math
from pathlib import Path

import casadi as cs
import jinja2
import numpy as np

from . import ABI_VERSION, __version__, cgen, kinematics, motion, plan2arc_sx
from .model import FULLY, PARTIALLY, SKID, Vehicle

_KIND_ENUM = {FULLY: "WL_FULLY_STEERED", PARTIALLY: "WL_PARTIALLY_STEERED"}


_SOURCE_TEMPLATES = Path(__file__).resolve().parent.parent / "templates"


def _env() -> jinja2.Environment:
    def load(name):
        # A source checkout (or editable install) reads templates/ directly;
        # an installed wheel carries them as the package wlgen.templates.
        local = _SOURCE_TEMPLATES / name
        if local.is_file():
            return local.read_text(encoding="utf-8")
        try:
            return importlib.resources.files("wlgen.templates").joinpath(name).read_text(encoding="utf-8")
        except (FileNotFoundError, OSError, ModuleNotFoundError):
            return None

    return jinja2.Environment(
        loader=jinja2.FunctionLoader(load),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )


_num = cgen.number


def generate(vehicle: Vehicle) -> dict:
    """All files of one vehicle's folder, keyed by path relative to that folder."""
    exprs = kinematics.build(vehicle)
    exprs.update(plan2arc_sx.build(vehicle))
    expr_code, ops = [], {}
    for name, e in exprs.items():
        code = cgen.emit_function(e.fn, f"{vehicle.name}_x_{name}", e.doc)
        expr_code.append(code)
        ops[name] = code.count("const wl_real_t t")
    lim = vehicle.limits
    g = {
        "version": __version__,
        "casadi_version": cs.__version__,
        "abi_version": ABI_VERSION,
        "source": vehicle.source,
        "input_max": _num(motion.INPUT_MAX),
        "zero_rel": _num(motion.ZERO_REL),
        "limit_eps": _num(motion.LIMIT_EPS),
        "tie_eps": _num(motion.TIE_EPS),
    }
    c = {
        "x_ref": _num(vehicle.x_ref),
        "wheel_radius": _num(vehicle.wheel_diameter / 2),
        "steer_min": _num(lim.steer[0]),
        "steer_max": _num(lim.steer[1]),
        "steer_rate": _num(lim.steer_rate),
        "wheel_speed": _num(lim.wheel_speed if lim.wheel_speed is not None else 0.0),
        "wheel_accel": _num(lim.wheel_accel),
        "steer_threshold": _num(vehicle.control.steer_threshold),
        "command_timeout": _num(vehicle.control.command_timeout),
        "wheel_x": [_num(w.x) for w in vehicle.wheels],
        "wheel_y": [_num(w.y) for w in vehicle.wheels],
        "rmax": _num(max(math.hypot(w.x, w.y) for w in vehicle.wheels)),
        # Fast path of the steer choice from a zero previous angle: the angle a itself
        # wins when it fits and |a| <= FAST_BOUND < (pi - TIE_EPS - 2 LIMIT_EPS) / 2,
        # since every other representation is then farther from 0.
        "fast_bound": _num(FAST_BOUND),
        "fast_lo": _num(max(lim.steer[0] - motion.LIMIT_EPS, -FAST_BOUND)),
        "fast_hi": _num(min(lim.steer[1] + motion.LIMIT_EPS, FAST_BOUND)),
        # Limits inside (-pi, pi): a line of travel has just two candidate angles.
        "narrow_limits": -math.pi < lim.steer[0] and lim.steer[1] < math.pi,
    }
    ctx = {
        "g": g, "c": c, "v": vehicle, "p": vehicle.name, "U": vehicle.name.upper(),
        "kind_enum": _KIND_ENUM.get(vehicle.kind, "WL_SKID_STEERED"),
        "expr_code": expr_code, "ops": ops,
    }
    c["odo_p"] = [[_num(x) for x in row] for row in odometry_pinv(vehicle)]
    c["rt_wheel_speed"] = _num(lim.wheel_speed if lim.wheel_speed is not None else DEFAULT_WHEEL_SPEED)
    ctx["rt_size"] = runtime_size(vehicle.n)
    ctx["p2a"] = {"intervals": [(None if math.isinf(a) else _num(a), None if math.isinf(b) else _num(b))
                                for a, b in admissible_set(vehicle)]}
    ctx["p2a"]["n"] = len(ctx["p2a"]["intervals"])
    n_end = sum((a is not None) + (b is not None) for a, b in ctx["p2a"]["intervals"])
    nb = 8 + 2 * n_end
    ctx["p2a"]["max_eval"] = {"float": 4 * (nb + (nb - 1) * (32 + 10)), "double": 4 * (nb + (nb - 1) * (64 + 10))}
    env = _env()
    files = {
        "wl_common.h": env.get_template("wl_common.h.jinja").render(**ctx),
        f"{vehicle.name}.h": env.get_template("vehicle.h.jinja").render(**ctx),
        f"{vehicle.name}.c": env.get_template("vehicle.c.jinja").render(**ctx),
        f"{vehicle.name}_runtime.h": env.get_template("runtime.h.jinja").render(**ctx),
        f"{vehicle.name}_runtime.c": env.get_template("runtime.c.jinja").render(**ctx),
    }
    return files


FAST_BOUND = 1.5707

#: The runtime's drive speed when the vehicle file sets no limits.wheel_speed (m/s).
DEFAULT_WHEEL_SPEED = 0.5


def odometry_pinv(vehicle: Vehicle):
    """Pseudo-inverse of the rigid-body map twist -> wheel rolling vectors (3 x 2n).

    Skid-steered wheels constrain only their longitudinal motion (lateral slip
    is not modelled), so their vy columns are zero and vy is fixed at 0.
    """
    rows = []
    for w in vehicle.wheels:
        rows.append([1.0, 0.0, -w.y])
        rows.append([0.0, 1.0, w.x])
    A = np.array(rows)
    if vehicle.kind == SKID:
        A[1::2, :] = 0.0
        P = np.zeros((3, 2 * vehicle.n))
        Ax = A[0::2][:, [0, 2]]
        Px = np.linalg.pinv(Ax)
        P[0, 0::2] = Px[0]
        P[2, 0::2] = Px[1]
        return P.tolist()
    return np.linalg.pinv(A).tolist()


def runtime_size(n: int) -> dict:
    """sizeof(<name>_runtime_t) for ILP32 float and LP64 double (layout mirrors runtime.h.jinja)."""
    import ctypes

    from .cbackend import ctypes_types  # the same struct layouts the C backend marshals

    def layout(real, ptr, enum=ctypes.c_int):
        Seg, Seq, Cmd = ctypes_types(n, real, enum)

        class Meas(ctypes.Structure):
            _fields_ = [("steer", real), ("position", real), ("velocity", real), ("fault", ctypes.c_int)]

        class Rt(ctypes.Structure):
            _fields_ = [("hal", ptr * 7), ("state", enum), ("error", enum), ("seq", Seq),
                        ("segment", ctypes.c_uint), ("partial", Seg), ("partial_active", ctypes.c_int),
                        ("pending", ctypes.c_int), ("times", real * 4), ("vel", Cmd),
                        ("last_pos", real * n), ("meas", Meas * n), ("steer", real * n), ("crude", real * 3),
                        ("odom", real * 3), ("slip", real), ("fault_wheel", ctypes.c_int)]

        return ctypes.sizeof(Rt)

    return {"float32": layout(ctypes.c_float, ctypes.c_uint32),
            # arm-none-eabi (AAPCS) gives enums the smallest type that holds them: one byte here
            "float32_short_enums": layout(ctypes.c_float, ctypes.c_uint32, ctypes.c_uint8),
            "double64": layout(ctypes.c_double, ctypes.c_uint64)}


def admissible_set(vehicle: Vehicle):
    """The ICR offsets rho (from R, on the reference line) every steered wheel can follow."""
    from .plan2arc import admissible_intervals

    wheels = [(w.x - vehicle.x_ref, w.y) for w in vehicle.wheels if w.steered]
    return admissible_intervals(wheels, *vehicle.limits.steer)
