"""The vehicle file's keys in one declarative table: the validator (model.py), ``wlgen schema`` (a JSON Schema,
draft 2020-12) and the reference ``docs/vehicle-file.md`` all read it.

Each :class:`Key` gives a key's name, type, unit, default, bounds and description; a :class:`Section` is a
mapping of keys.  An optional section of scalar keys (numbers, choices, booleans, angle ranges) needs nothing
but its entry in :data:`SECTIONS`: the validator then accepts it with its bounds and defaults
(``Vehicle.sections[name]``), the schema describes it and the reference documents it.

Pure data and string work: no CasADi, Jinja or numpy (``wlgen info`` and vehicle errors run without them).
``python3 -m wlgen.tools.refresh`` rewrites ``docs/vehicle-file.md`` with the other committed outputs
(``python3 -m wlgen.frontend.spec --update`` it alone); a test fails when it is stale.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from wlgen import SOURCE_TREE
from wlgen.abi import DEFAULT_WHEEL_SPEED, STEER_LIMIT_MIN
from wlgen.abi import MAX_WHEELS as abi_MAX_WHEELS

#: The schema version of the vehicle file this wlgen reads (the file's optional ``version:`` key).
SCHEMA_VERSION = 1

MAX_AXLES = 16
MAX_WHEELS = abi_MAX_WHEELS
MAX_LENGTH = 1000.0  # metres: no rover is bigger; bounds every coordinate
#: metres: the largest steering-axis offset (a wheel's contact point this far from its steering axis)
STEER_OFFSET_MAX = 1.0
#: metres: the smallest extent of a vehicle (abi.vehicle_extent: the largest distance between two wheels or a wheel
#: and R), the smallest wheel diameter.  A float build's wheel distances of a 1 m move tell a turn of a vehicle
#: E across to 2^-23 m / E rad (1.2e-4 rad at 1 mm, 0.06 rad at 2 um): below it, its turns are guesses.
MIN_EXTENT = 0.001
#: rad: one turn (2 pi = 6.2831853...) and half a turn (pi), rounded up to the six digits every message and
#: the reference print a bound with: the bound a user reads is the bound compared against (a steer limit of
#: -6.28319 is inside it), never a few microradians short of the number shown.
FULL_TURN = 6.28319
HALF_TURN = 3.1416
#: A number of radians (or rad/s) beyond a key's bound by at most this factor is a near miss in radians (-6.2832 for
#: a bound of a turn, 3.15 for half a turn), so its message never asks whether it was meant in degrees.
NEAR_MISS = 1.1
#: The vehicle's name may not be the shared library's prefix, nor start with it and "_": the library is the
#: folder wl/ of every output and defines the wl_* and WL_* symbols.
LIBRARY_PREFIX = "wl"
NAME_PATTERN = r"^[a-z][a-z0-9_]{0,31}$"  # matched whole (fullmatch: no trailing newline)
# The C keywords: no name may be one.
RESERVED = {
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
}

#: First words of the generated symbols and macros after the prefix (<name>_rt_step,
#: <name>_two_arc, <NAME>_X_REF, ...): a vehicle name ending in one could collide
#: with another vehicle's symbols.
# The C and POSIX headers a vehicle's `<name>.h` would shadow on an include path that holds its folder.
HEADER_NAMES = {
    "assert",
    "complex",
    "ctype",
    "errno",
    "fenv",
    "float",
    "inttypes",
    "iso646",
    "limits",
    "locale",
    "math",
    "setjmp",
    "signal",
    "stdalign",
    "stdarg",
    "stdatomic",
    "stdbool",
    "stddef",
    "stdint",
    "stdio",
    "stdlib",
    "stdnoreturn",
    "string",
    "strings",
    "tgmath",
    "threads",
    "time",
    "uchar",
    "wchar",
    "wctype",
    "unistd",
    "fcntl",
    "pthread",
    "sched",
    "malloc",
    "alloca",
    "memory",
    "main",
    "config",
    "arm_math",
    "cmsis_gcc",
}
SYMBOL_WORDS = {
    "rt",
    "runtime",
    "two",
    "twist",
    "move",
    "wheel",
    "wheels",
    "x",
    "n",
    "kind",
    "steer",
    "has",
    "command",
    "max",
    "zero",
    "limit",
    "tie",
    "p2a",
    "segment",
    "sequence",
    "h",
}


#: unit -> (word in messages, the slip a user makes with it: (unit name, factor to this unit)).
UNITS = {
    "m": ("metres", ("millimetres", "mm", 1e-3)),
    "rad": ("radians", ("degrees", "deg", math.pi / 180)),
    "rad/s": ("radians per second", ("degrees per second", "deg/s", math.pi / 180)),
    "m/s": ("metres per second", ("millimetres per second", "mm/s", 1e-3)),
    "m/s^2": ("metres per second squared", ("millimetres per second squared", "mm/s^2", 1e-3)),
    "s": ("seconds", ("milliseconds", "ms", 1e-3)),
    "kg": ("kilograms", ("grams", "g", 1e-3)),
}


@dataclass(frozen=True)
class Key:
    """One key of the vehicle file.

    kind: ``number`` (a finite number; ``minimum``/``maximum`` inclusive, ``positive``: > 0), ``range``
    (``[lo, hi]`` of two numbers with lo < 0 < hi, each within +-``maximum``), ``choice`` (one of ``choices``),
    ``bool``, ``name`` (a C identifier), ``version`` (the integer :data:`SCHEMA_VERSION`), ``axles``, ``wheels``
    (the structural lists, validated by model.py), ``section`` (a mapping: ``section`` names it in SECTIONS).
    """

    name: str
    kind: str
    description: str
    unit: str = ""
    default: Any = None
    required: bool = False
    minimum: float | None = None
    maximum: float | None = None
    positive: bool = False
    choices: tuple = ()
    max_items: int | None = None
    #: What the default means when it is not a plain value (shown in docs and the schema's description).
    default_note: str = ""

    @property
    def upper(self) -> float:
        """``maximum`` of a number or range key (every one has it; mypy cannot see that from the table)."""
        if self.maximum is None:
            raise AssertionError(f"spec: key {self.name!r} ({self.kind}) has no maximum")
        return self.maximum

    def bounds_text(self) -> str:
        """The bounds as a user reads them: ``0.001 <= x <= 100`` (units appended)."""
        u = f" {self.unit}" if self.unit else ""
        if self.kind == "number":
            if self.minimum is not None:
                return f"{self.minimum:g} to {self.maximum:g}{u}"
            return f"-{self.maximum:g} to {self.maximum:g}{u}"
        if self.kind == "range":
            m, n = f"{self.maximum:g}{u}", f"{STEER_LIMIT_MIN:g}{u}"
            return f"-{m} <= lo <= -{n}, {n} <= hi <= {m}"
        if self.kind == "choice":
            return " or ".join(self.choices)
        if self.kind in ("axles", "wheels"):
            return f"1 to {self.max_items} entries"
        if self.kind == "name":
            return f"matches {NAME_PATTERN}, not a C keyword"
        if self.kind == "version":
            return f"{SCHEMA_VERSION}"
        return ""


@dataclass(frozen=True)
class Section:
    name: str  # "" for the top of the file
    description: str
    keys: tuple

    def key(self, name: str) -> Key:
        for k in self.keys:
            if k.name == name:
                return k
        raise KeyError(name)

    @property
    def required(self) -> tuple:
        return tuple(k.name for k in self.keys if k.required)

    @property
    def optional(self) -> tuple:
        return tuple(k.name for k in self.keys if not k.required)


_TOP = Section(
    "",
    "A wheeled vehicle for wlgen: where its axles and wheels are, which steer, its limits.",
    (
        Key(
            "name",
            "name",
            "The vehicle's name: the prefix of every generated C symbol and the name of its folder.",
            required=True,
        ),
        Key(
            "wheel_diameter",
            "number",
            "Diameter of every wheel (a wheel's own diameter: in its mapping).",
            unit="m",
            required=True,
            minimum=1e-3,
            maximum=100.0,
            positive=True,
        ),
        Key(
            "axles",
            "axles",
            "The axles, front to back or in any order; wheel order is file order.",
            required=True,
            max_items=MAX_AXLES,
        ),
        Key(
            "steering",
            "choice",
            "The class the axles are meant to give: fully (every axle steered), partially (steered axles and "
            "fixed ones on one line) or skid (the kinematics steer no wheel: no steered axle, or fixed axles at "
            "different x, whose steerable wheels are then held at 0). A file whose axles give another class is "
            "refused; skid also silences the line generate and verify print when steerable wheels are held.",
            choices=("fully", "partially", "skid"),
            default_note="none: the class the axles give",
        ),
        Key(
            "version",
            "version",
            f"Schema version of this file (this wlgen reads version {SCHEMA_VERSION}).",
            default=SCHEMA_VERSION,
        ),
    ),
)

AXLE = Section(
    "axles[]",
    "One axle: its position along the vehicle's x-axis, whether it steers, its wheels.",
    (
        Key(
            "x",
            "number",
            "Where the axle crosses the vehicle x-axis (forward positive).",
            unit="m",
            required=True,
            maximum=MAX_LENGTH,
        ),
        Key(
            "wheels",
            "wheels",
            "The axle's wheels: each a y offset (left positive) or a mapping {y, name, steer, diameter}.",
            required=True,
            max_items=MAX_WHEELS,
        ),
        Key("steered", "bool", "The axle's wheels are steered (each by its own motor).", default=False),
    ),
)

WHEEL = Section(
    "axles[].wheels[]",
    "One wheel: a number (its y) or a mapping (its y, and optionally its name, its own steer range and diameter).",
    (
        Key(
            "y",
            "number",
            "Lateral offset of the wheel's contact point (left positive); with a steer_offset, of its steering axis.",
            unit="m",
            required=True,
            maximum=MAX_LENGTH,
        ),
        Key(
            "name",
            "name",
            "The wheel's name in messages and in the generated header.",
            default_note="w<index> (w0, w1, ... in file order)",
        ),
        Key(
            "steer",
            "range",
            "This wheel's own steer angle range [lo, hi], in place of limits.steer (the same rules: lo < 0 < hi, "
            f"each side at least {STEER_LIMIT_MIN:g} rad).  Only on a wheel of a steered axle.  The admissible ICR "
            "set, the steer choice, the velocity saturation and the 2-arc planner use each wheel's own range.",
            unit="rad",
            maximum=FULL_TURN,
            default_note="limits.steer",
        ),
        Key(
            "diameter",
            "number",
            "This wheel's own diameter, in place of wheel_diameter (the header's radii, the physics world).",
            unit="m",
            minimum=1e-3,
            maximum=100.0,
            positive=True,
            default_note="wheel_diameter",
        ),
        Key(
            "steer_offset",
            "number",
            "Steered wheels only: the distance D of the contact point from the steering axis along the wheel's "
            "axle, positive to the left at steer 0 (at steer a the contact point is (x, y) + D (-sin a, cos a)); "
            "its magnitude below half the distance to every other wheel (see the rules across keys).",
            unit="m",
            default=0.0,
            maximum=STEER_OFFSET_MAX,
        ),
    ),
)

LIMITS = Section(
    "limits",
    "Steer and drive limits of the motors (optional; each key has a default).",
    (
        Key(
            "steer",
            "range",
            "Steer angle range [lo, hi] of every steered wheel (0 is straight ahead; a wheel's own: steer in its "
            "mapping).  Each side at least "
            f"{STEER_LIMIT_MIN:g} rad (abi.STEER_LIMIT_MIN): a narrower one is a fixed axle within float rounding "
            "and would make the tightest turn too wide for the float 2-arc planner (docs/planner.md).",
            unit="rad",
            default=(-math.pi / 2, math.pi / 2),
            maximum=FULL_TURN,
            default_note="[-pi/2, pi/2]",
        ),
        Key(
            "steer_rate",
            "number",
            "Steer motor speed.",
            unit="rad/s",
            default=1.0,
            minimum=1e-3,
            maximum=1000.0,
            positive=True,
        ),
        Key(
            "wheel_speed",
            "number",
            "Largest wheel speed at the rim: velocity commands are scaled down to it and position moves drive at it.",
            unit="m/s",
            default=DEFAULT_WHEEL_SPEED,
            minimum=1e-3,
            maximum=1000.0,
            positive=True,
        ),
        Key(
            "wheel_accel",
            "number",
            "Drive motor acceleration.",
            unit="m/s^2",
            default=1.0,
            minimum=1e-3,
            maximum=1000.0,
            positive=True,
        ),
    ),
)

CONTROL = Section(
    "control",
    "How commands are carried out (optional; each key has a default).",
    (
        Key(
            "steer_threshold",
            "number",
            "A position move drives once every wheel is within this of its angle; a "
            "velocity command changing a steer angle by more stops, steers and drives again.",
            unit="rad",
            default=0.05,
            minimum=1e-4,
            maximum=HALF_TURN,
            positive=True,
        ),
        Key(
            "command_timeout",
            "number",
            "Watchdog: velocity driving stops this long after the last command.",
            unit="s",
            default=20.0,
            minimum=1e-3,
            maximum=3600.0,
            positive=True,
        ),
        Key(
            "velocity_limit",
            "choice",
            "A velocity command whose ICR the steer limits do not admit: saturate (drive "
            "the nearest admissible one, reported as limited) or refuse (steer_limit; the runtime stops).",
            default="saturate",
            choices=("saturate", "refuse"),
        ),
        Key(
            "velocity_transition",
            "choice",
            "A velocity command changing a steer angle by more than steer_threshold while the vehicle "
            "drives: stop (stop, steer in place, drive again) or continuous (the driven twist moves to the "
            "new one within the steer rate and wheel acceleration, a rigid-body motion every tick; "
            "docs/runtime.md).",
            default="stop",
            choices=("stop", "continuous"),
        ),
    ),
)

_GEOMETRY = "derived from the wheels' geometry (docs/physics.md)"

PHYSICS = Section(
    "physics",
    "The physics world of `wlgen simulate --world mujoco` (optional; never used by generate; docs/physics.md).",
    (
        Key(
            "chassis_mass",
            "number",
            "Mass of the chassis.",
            unit="kg",
            minimum=1e-3,
            maximum=1e5,
            positive=True,
            default_note="200 kg per square metre of the chassis footprint, at least 0.5 kg",
        ),
        Key(
            "chassis_length",
            "number",
            "Length of the chassis box (along x, centred over the wheels).",
            unit="m",
            minimum=1e-3,
            maximum=MAX_LENGTH,
            positive=True,
            default_note="the wheels' x span plus one diameter, at least 0.75 of the width",
        ),
        Key(
            "chassis_width",
            "number",
            "Width of the chassis box.",
            unit="m",
            minimum=1e-3,
            maximum=MAX_LENGTH,
            positive=True,
            default_note="the wheels' y span, at least half a diameter",
        ),
        Key(
            "chassis_height",
            "number",
            "Height of the chassis box (centred at wheel-centre height).",
            unit="m",
            minimum=1e-3,
            maximum=MAX_LENGTH,
            positive=True,
            default_note="0.4 wheel diameters",
        ),
        Key(
            "wheel_mass",
            "number",
            "Mass of each wheel.",
            unit="kg",
            minimum=1e-3,
            maximum=1e5,
            positive=True,
            default_note="5 % of the chassis mass",
        ),
        Key(
            "wheel_width",
            "number",
            "Width of each wheel (a tyre of its diameter, its crown rounded).",
            unit="m",
            minimum=1e-3,
            maximum=100.0,
            positive=True,
            default_note="0.3 wheel diameters",
        ),
        Key(
            "friction",
            "number",
            "Coulomb friction coefficient wheel-ground, along and across the wheel (a ratio).",
            default=1.0,
            minimum=1e-3,
            maximum=10.0,
            positive=True,
        ),
        Key(
            "contact_softness",
            "number",
            "Time constant of the contact's spring-damper (MuJoCo's solref); at least twice the timestep.",
            unit="s",
            default=0.02,
            minimum=1e-4,
            maximum=1.0,
            positive=True,
        ),
        Key(
            "timestep",
            "number",
            "Physics step (whole steps per runtime tick, none longer).",
            unit="s",
            default=0.002,
            minimum=1e-5,
            maximum=0.01,
            positive=True,
        ),
    ),
)

SKID = Section(
    "skid",
    "Skid model of a skid-steered vehicle (optional; `wlgen calibrate` measures it).",
    (
        Key(
            "track_factor",
            "number",
            "Effective track over the geometric one: the kinematics, the runtime and the "
            "odometry use every wheel's y times this (skid-steered vehicles only).",
            default=1.0,
            minimum=0.5,
            maximum=50.0,
            positive=True,
        ),
    ),
)

ODOMETRY = Section(
    "odometry",
    'Encoder noise model of the odometry\'s covariance (optional; docs/runtime.md, "Odometry covariance"): at '
    "each odometry step a wheel's rolling increment d reads d + wheel_noise abs(d) n and a steered wheel's angle a "
    "reads a + steer_noise m, every n and m an independent standard normal (a scale error common to every step, "
    "as a wrong wheel diameter gives, is not modelled). With the section the runtime keeps its odometry pose's "
    "covariance (<name>_rt_pose_cov) and the forward kinematics give the twist's (<name>_wheels_to_twist_cov); "
    "without it both are 0.",
    (
        Key(
            "wheel_noise",
            "number",
            "Standard deviation of a wheel's rolling error per metre rolled (a ratio: metres per metre).",
            default=0.0,
            minimum=0.0,
            maximum=1.0,
        ),
        Key(
            "steer_noise",
            "number",
            "Standard deviation of a steered wheel's steer angle reading, at every odometry step (fixed wheels "
            "have none).",
            unit="rad",
            default=0.0,
            minimum=0.0,
            maximum=1.0,
        ),
    ),
)

#: The optional sections of scalar keys at the top of the file, parsed generically by model.py.
SECTIONS = {s.name: s for s in (LIMITS, CONTROL, PHYSICS, SKID, ODOMETRY)}


def top() -> Section:
    """The top of the file: its own keys, then one key per optional section of SECTIONS, then version."""
    own = [k for k in _TOP.keys if k.kind != "version"]
    sections = [
        Key(s.name, "section", s.description, default_note="every key at its default") for s in SECTIONS.values()
    ]
    return Section("", _TOP.description, (*own, *sections, *(k for k in _TOP.keys if k.kind == "version")))


def tables() -> tuple:
    """Every table, in the order the reference documents them."""
    return (top(), AXLE, WHEEL, *SECTIONS.values())


# --------------------------------------------------------------------------
# messages


def unit_word(unit: str) -> str:
    return UNITS[unit][0] if unit in UNITS else ""


#: A number's text longer than this is refused (no length limit of Python's int() is ever met).
MAX_NUMBER_CHARS = 100
#: A nonzero number of smaller magnitude is refused (a key with its own lower bound states that one): the float
#: build would flush it, or products of it, to zero.
MIN_MAGNITUDE = 1e-30


def slip_hint(key: Key, value: float) -> str:
    """': did you give millimetres? (200 mm = 0.2 m)' when the value, read in the unit a user likely slipped
    into, fits the key's bounds; '' otherwise.  Degrees only for a number well outside the key's range in
    radians (beyond NEAR_MISS times its bound): -6.2832 just past a bound of a turn is a near miss, not degrees."""
    if key.unit not in UNITS or not math.isfinite(value):
        return ""
    slip_name, slip_sym, factor = UNITS[key.unit][1]
    if slip_sym.startswith("deg") and abs(value) <= NEAR_MISS * key.upper:
        return ""
    converted = value * factor
    if not fits(key, converted):
        return ""
    return f": did you give {slip_name}? ({value:g} {slip_sym} = {converted:.4g} {key.unit})"


def library_prefix_problem(name: str) -> str:
    """Why a vehicle may not be named ``name`` (the library's prefix, or a name starting with it and "_"),
    or '' when it may."""
    lib = LIBRARY_PREFIX
    if name == lib:
        return (
            f"{lib!r} is the prefix of wlgen's own library (its folder {lib}/ beside the vehicle's and its "
            f"{lib}_* and {lib.upper()}_* symbols): choose another vehicle name"
        )
    if name.startswith(lib + "_"):
        return (
            f"{name!r} starts with {lib + '_'!r}, the prefix of wlgen's own library (its {lib}_* and "
            f"{lib.upper()}_* symbols): choose another vehicle name"
        )
    return ""


def fits(key: Key, value: float) -> bool:
    if key.positive and value <= 0:
        return False
    if key.minimum is not None and value < key.minimum:
        return False
    return abs(value) <= key.upper


# --------------------------------------------------------------------------
# JSON Schema (draft 2020-12)


def _number_schema(key: Key, limit: float | None = None) -> dict:
    out: dict = {"type": "number"}
    if key.minimum is not None:
        out["minimum"] = key.minimum
    elif key.positive:
        out["exclusiveMinimum"] = 0
    else:
        out["minimum"] = -key.upper
    out["maximum"] = key.upper if limit is None else limit
    if not key.minimum:  # no lower bound of its own, or 0: a nonzero magnitude below MIN_MAGNITUDE is refused
        out["not"] = _TINY
    return out


#: A nonzero magnitude below MIN_MAGNITUDE (the validator's rule for keys without a lower bound of their own).
_TINY = {"exclusiveMinimum": -MIN_MAGNITUDE, "exclusiveMaximum": MIN_MAGNITUDE, "not": {"const": 0}}


def _describe(key: Key) -> str:
    text = key.description
    if key.unit:
        text += f" Unit: {key.unit} ({unit_word(key.unit)})."
    b = key.bounds_text()
    if b and key.kind not in ("name",):
        text += f" Bounds: {b}."
    if key.default_note:
        text += f" Default: {key.default_note}."
    elif key.default is not None:
        text += f" Default: {_default_text(key)}."
    return text


def _default_text(key: Key) -> str:
    d = key.default
    if isinstance(d, bool):
        return "true" if d else "false"
    if isinstance(d, tuple):
        return "[" + ", ".join(f"{x:.6g}" for x in d) + "]"
    return f"{d:g}" if isinstance(d, float) else str(d)


def _name_schema(prefix: bool) -> dict:
    bad = sorted(RESERVED | (HEADER_NAMES if prefix else set()))
    # "\n" refused on its own: Python's re (which some validators use) lets $ match before a final newline
    out: dict = {"type": "string", "pattern": NAME_PATTERN, "not": {"enum": bad}, "allOf": [{"not": {"pattern": "\n"}}]}
    if prefix:
        words = "|".join(sorted(SYMBOL_WORDS))
        out["allOf"] += [{"not": {"pattern": r"^wl(_|$)"}}, {"not": {"pattern": rf"_({words})$"}}]
    return out


def _key_schema(key: Key, prefix_name: bool = False) -> dict:
    if key.kind == "number":
        s = _number_schema(key)
    elif key.kind == "range":
        s = {
            "type": "array",
            "minItems": 2,
            "maxItems": 2,
            "prefixItems": [
                {"type": "number", "minimum": -key.upper, "maximum": -STEER_LIMIT_MIN, "not": _TINY},
                {"type": "number", "minimum": STEER_LIMIT_MIN, "maximum": key.upper, "not": _TINY},
            ],
        }
    elif key.kind == "choice":
        s = {"type": "string", "enum": list(key.choices)}
    elif key.kind == "bool":
        s = {"type": "boolean"}
    elif key.kind == "name":
        s = _name_schema(prefix_name)
    elif key.kind == "version":
        s = {"type": "integer", "const": SCHEMA_VERSION}
    elif key.kind == "axles":
        s = {"type": "array", "minItems": 1, "maxItems": key.max_items, "items": {"$ref": "#/$defs/axle"}}
    elif key.kind == "wheels":
        s = {"type": "array", "minItems": 1, "maxItems": key.max_items, "items": {"$ref": "#/$defs/wheel"}}
    elif key.kind == "section":
        s = {"$ref": f"#/$defs/{key.name}"}
    else:
        raise ValueError(key.kind)
    if key.kind == "section":
        return {"description": _describe(key), **s}
    s = {"description": _describe(key), **s}
    if key.default is not None and key.kind != "version":
        s["default"] = list(key.default) if isinstance(key.default, tuple) else key.default
    if key.unit:
        s["x-unit"] = key.unit
    return s


def _object(section: Section, prefix_name: bool = False) -> dict:
    return {
        "type": "object",
        "description": section.description,
        "additionalProperties": False,
        "properties": {k.name: _key_schema(k, prefix_name and k.name == "name") for k in section.keys},
        **({"required": list(section.required)} if section.required else {}),
    }


def schema() -> dict:
    """The JSON Schema (draft 2020-12) of a vehicle file, from the tables above."""
    top_ = _object(top(), prefix_name=True)
    wheel_map = _object(WHEEL)
    defs = {
        "axle": _object(AXLE),
        "wheel": {
            "description": WHEEL.description,
            "oneOf": [{**_key_schema(WHEEL.key("y")), "description": "The wheel's y (m), named w<index>."}, wheel_map],
        },
    }
    for s in SECTIONS.values():
        defs[s.name] = _object(s)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": f"wlgen vehicle file (schema version {SCHEMA_VERSION})",
        **top_,
        "$defs": defs,
    }


def schema_text() -> str:
    return json.dumps(schema(), indent=2) + "\n"


# --------------------------------------------------------------------------
# the reference, docs/vehicle-file.md

DOC_PATH = "docs/vehicle-file.md"

_KIND_TEXT = {
    "number": "number",
    "range": "[lo, hi]",
    "choice": "string",
    "bool": "true/false",
    "name": "name",
    "version": "integer",
    "axles": "list of axles",
    "wheels": "list of wheels",
    "section": "mapping",
}


def narrow_steer_message(end: int, value: float) -> str:
    """The error for a steer limit nearer 0 than STEER_LIMIT_MIN (end 0: lo, 1: hi)."""
    want = f"lo <= -{STEER_LIMIT_MIN:g}" if end == 0 else f"hi >= {STEER_LIMIT_MIN:g}"
    return (
        f"expected {want} rad (a narrower steer range is a fixed axle within float rounding: "
        f"write steered: false), found {value:g} rad"
    )


def error_examples(sec: Section, key: Key) -> list:
    """(value as written in YAML, the message the validator gives for it) per kind of mistake with this key.
    The reference lists them; tests/test_spec.py writes each value into a vehicle file and checks the message."""
    u = f" {key.unit}" if key.unit else ""
    w = unit_word(key.unit)
    pw, ow = (f" ({w})", f" of {w}") if w else ("", "")  # a ratio (no unit): "expected a number > 0"
    if key.kind == "number":
        out = [
            ("abc", f"expected a number{pw}, found the string 'abc'"),
            (".nan", f"expected a finite number{pw}, found .nan"),
        ]
        if key.positive:
            out.append(("0", f"expected a number{ow} > 0, found 0"))
        if key.minimum is not None:
            small = key.minimum / 10 if key.minimum > 0 else -0.1
            out.append((f"{small:g}", f"expected at least {key.minimum:g}{u}, found {small:g}"))
            big = key.upper * 2
            out.append((f"{big:g}", f"expected at most {key.upper:.6g}{u}, found {big:g}{slip_hint(key, big)}"))
        else:
            big = key.upper * 1.5
            out.append(
                (
                    f"{big:g}",
                    f"expected a number{ow} in [-{key.upper:.6g}, {key.upper:.6g}], found {big:g}{slip_hint(key, big)}",
                )
            )
        return out
    if key.kind == "range":
        m = f"{key.upper:.6g}"
        return [
            ("[0.5]", "expected a list [lo, hi] of two numbers, found 1 entries"),
            ("[-1, 0, 1]", "expected at most 2 entries, found 3"),
            ("[-52, 52]", f"expected a number of {w} in [-{m}, {m}], found -52{slip_hint(key, -52)}"),
            ("[0.1, 1]", f"expected lo < 0 (zero steer must be reachable), found 0.1{u}"),
            ("[-1e-6, 1e-6]", narrow_steer_message(0, -1e-6)),
        ]
    if key.kind == "choice":
        return [("clip", f"expected one of {', '.join(key.choices)}, found the string 'clip'")]
    if key.kind == "bool":
        return [("maybe", "expected true or false, found the string 'maybe'")]
    if key.kind == "name":
        out = [("Rover-1", f"expected a C identifier matching {NAME_PATTERN} (not a C keyword), found 'Rover-1'")]
        if sec.name == "":  # the vehicle's name: the prefix of its symbols
            out.append((LIBRARY_PREFIX, library_prefix_problem(LIBRARY_PREFIX)))
        return out
    if key.kind == "version":
        return [
            (
                "2",
                f"this file is written for schema version 2; this wlgen reads version {SCHEMA_VERSION}: "
                f"upgrade wlgen or write the file for version {SCHEMA_VERSION}",
            ),
            ("one", f"expected the schema version {SCHEMA_VERSION}, found the string 'one'"),
        ]
    if key.kind == "axles":
        return [("{}", "expected a list, found a mapping"), ("[]", "expected at least one axle")]
    if key.kind == "wheels":
        return [("{}", "expected a list, found a mapping"), ("[]", "expected at least one wheel on the axle")]
    if key.kind == "section":
        known = ", ".join(k.name for k in SECTIONS[key.name].keys)
        return [
            ("3", "expected a mapping, found the integer 3"),
            ("{gain: 1}", f"unknown key 'gain'; known keys here: {known}"),
        ]
    return []


def markdown() -> str:
    out = [
        "# The vehicle file (schema version 1)",
        "",
        "<!-- Generated from wlgen/frontend/spec.py by `python3 -m wlgen.tools.refresh`; tests/test_spec.py fails when "
        "it is stale. -->",
        "",
        "A vehicle file is YAML. Every key, its type, unit, default, bounds and the errors it gives are below; "
        "the same table drives the validator and `wlgen schema` (a JSON Schema, draft 2020-12, for editor "
        "completion: see the end of this page). Frames and conventions: [conventions.md](conventions.md).",
        "",
        "```yaml",
        "version: 1                  # optional: the schema version",
        "name: rocky8                # the C prefix",
        "wheel_diameter: 0.2         # m",
        "axles:",
        "  - x: 0.45                 # m along the vehicle x-axis",
        "    steered: true           # default false",
        "    wheels: [0.35, -0.35]   # y of each wheel (m, left positive), or {y: 0.35, name: lf}",
        "limits:                     # optional",
        "  steer: [-1.5708, 1.5708]  # rad",
        "control:                    # optional",
        "  velocity_limit: saturate",
        "```",
        "",
    ]
    for sec in tables():
        title = {
            "": "Top level",
            "axles[]": "Each axle (`axles[i]`)",
            "axles[].wheels[]": "Each wheel (`axles[i].wheels[j]`)",
        }.get(sec.name, f"`{sec.name}`")
        out += [
            f"## {title}",
            "",
            sec.description,
            "",
            "| key | type | unit | default | bounds | description |",
            "|---|---|---|---|---|---|",
        ]
        for k in sec.keys:
            default = "required" if k.required else (k.default_note or _default_text(k))
            out.append(
                f"| `{k.name}` | {_KIND_TEXT[k.kind]} | {k.unit or '-'} | {default} | "
                f"{k.bounds_text() or '-'} | {k.description} |"
            )
        out += [
            "",
            "Errors, for the value shown (each printed as `wlgen: error: FILE:LINE: PATH: message`, exit status 2):",
            "",
            "| key | value | message |",
            "|---|---|---|",
        ]
        for k in sec.keys:
            for value, message in error_examples(sec, k):
                out.append(f"| `{k.name}` | `{value}` | `{message}` |")
        out.append("")
    out += [
        "## Rules across keys (checked by the validator, not expressible in the schema)",
        "",
        "Each message as a file of `tests/hostile/` gets it (`tests/hostile/outcomes.tsv`):",
        "",
        "- at most 32 wheels in a vehicle (over all axles): `too many wheels: at most 32 in a vehicle`",
        "- wheel names unique: `wheel name 'a' already used by wheel 0 (axles[0].wheels[0])`",
        "- no two wheels at the same place: `two wheels at the same place: wheel 'w0' (0) is also at x=0.5 m, y=0.3 m`",
        "- axles at one x agree on steering: `axles[0] is at the same x=0.5 m but steered: axles at one x must "
        "agree on steering`",
        "- a skid-steered vehicle has wheels at two different y: `every wheel of this skid-steered vehicle is "
        "at y=0 m: it could not turn; expected wheels at two different y (a track)`",
        f"- the vehicle at least {MIN_EXTENT:g} m across (its wheels and R; the smallest wheel diameter): "
        "`the vehicle spans 2.82843e-06 m (its wheels and R): expected at least 0.001 m, or a float build "
        "cannot tell its turns from its wheel distances`",
        "- the class steering states (when given) is the one the axles give: `the file says fully, but the steered axles "
        "axles[0] (x=1) and the fixed ones axles[1] (x=0) give a partially steered vehicle`",
        "- a wheel's own steer range only on a steered axle: `a steer range on a wheel of a fixed axle "
        "(axles[1].steered is false): expected it on a wheel of a steered axle, or no steer key`",
        "- a steer_offset only on a steered wheel (a fixed wheel's contact point is its position): `a steer_offset "
        "needs a steered wheel; wheel 'w2' is on an axle that does not steer (a fixed wheel's contact point is its "
        "position: give its y instead)`",
        "- a steer_offset's magnitude below half the distance from the wheel to every other wheel (no two contact "
        "points meet at any steer angles): `expected |steer_offset| below 0.3 m, half the distance to wheel 'w1' (1), "
        "found 0.3 m`",
        "- a steer_offset on a vehicle of two wheels at least (forward kinematics fits the contact points): `a "
        "steer_offset needs a vehicle of two wheels at least (one fixes no heading)`",
        "",
        "And of the file as YAML: UTF-8, at most 64 KiB, nesting at most 8 deep, no anchors or aliases, "
        "no duplicate keys, one document; a syntax error is reported as `FILE:LINE: not valid YAML: what is "
        "wrong`.",
        "",
        "Numbers, booleans and null are read as the YAML 1.2 core schema reads them (as editors using "
        "`wlgen schema` do): `0.5`, `+.5`, `1e3`, `0o17` (octal), `0x10` (hex), `true`/`false`. A form whose "
        "meaning differs between YAML 1.1 and 1.2 is refused with what each makes of it: `010` (octal 8 in "
        "1.1, 10 in 1.2), `1:30` (base 60), `0b1`, `1_000`, `yes`/`no`/`on`/`off`. An explicit tag must fit "
        "its content (`!!int 1.5` and `!!float 0x10` are refused; `!!str 0.2` is a string). A number is "
        f"written with at most {MAX_NUMBER_CHARS} characters, and a nonzero number has a magnitude of at least "
        f"{MIN_MAGNITUDE:g} (a smaller one, which the float build would flush to zero, is refused, not "
        "rounded), besides its key's own bounds.",
        "",
        "## Classification",
        "",
        "No steered axle: skid steered; every axle steered: fully steered; otherwise partially steered, with "
        "the reference point R where the fixed-axle line crosses the x-axis (fixed axles at different x: "
        "classified skid steered, steered wheels held at 0, and `wlgen info` says why). "
        "See [conventions.md](conventions.md).",
        "",
        "## JSON Schema for editors",
        "",
        "`wlgen schema` prints the schema. With the YAML language server (VS Code's YAML extension, Neovim, "
        "Helix), write it to a file and name it on the first line of a vehicle file:",
        "",
        "```sh",
        "wlgen schema > vehicle.schema.json",
        "```",
        "",
        "```yaml",
        "# yaml-language-server: $schema=vehicle.schema.json",
        "name: rover",
        "```",
        "",
        "The schema checks every key, type, bound and default above; the rules across keys and of the file as "
        "YAML are the validator's alone (`wlgen info FILE`). `tests/test_spec.py` runs the schema and the "
        "validator on every example vehicle and every file of `tests/hostile/` and checks they agree.",
        "",
    ]
    return "\n".join(out)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m wlgen.frontend.spec", description="Render docs/vehicle-file.md.")
    ap.add_argument("--update", action="store_true", help="rewrite docs/vehicle-file.md (else: print it)")
    args = ap.parse_args(argv)
    text = markdown()
    if args.update:
        path = SOURCE_TREE / DOC_PATH
        path.parent.mkdir(exist_ok=True)
        path.write_text(text, encoding="utf-8")
        print(path)
    else:
        print(text, end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
