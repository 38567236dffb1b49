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

from . import ABI_VERSION, __version__, cgen, kinematics, motion
from .model import FULLY, PARTIALLY, Vehicle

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


def _num(x: float) -> str:
    """A C literal body for WL_C(): exact decimal of the double, never an integer form."""
    if not math.isfinite(x):
        raise ValueError("non-finite constant")
    t = repr(float(x))
    return t if ("." in t or "e" in t) else t + ".0"


def generate(vehicle: Vehicle) -> dict:
    """All files of one vehicle's folder, keyed by path relative to that folder."""
    exprs = kinematics.build(vehicle)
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
    }
    ctx = {
        "g": g, "c": c, "v": vehicle, "p": vehicle.name, "U": vehicle.name.upper(),
        "kind_enum": _KIND_ENUM.get(vehicle.kind, "WL_SKID_STEERED"),
        "expr_code": expr_code, "ops": ops,
    }
    env = _env()
    files = {
        "wl_common.h": env.get_template("wl_common.h.jinja").render(**ctx),
        f"{vehicle.name}.h": env.get_template("vehicle.h.jinja").render(**ctx),
        f"{vehicle.name}.c": env.get_template("vehicle.c.jinja").render(**ctx),
    }
    return files
