"""Vehicle file (schema version 1) -> validated, frozen model.

Everything here runs before any CasADi or Jinja work, and everything that can
reach the emitted C passes through it: names are C identifiers, numbers are
finite and bounded, structure is exactly the documented schema.  Every error is
a :class:`VehicleError` naming the file, the line and the path inside the
document (``axles[1].wheels[0]``).
"""

from __future__ import annotations

import math
import os
import re
import sys
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Any

import yaml

from wlgen import exact
from wlgen.abi import DEFAULT_WHEEL_SPEED, Kind, vehicle_extent
from wlgen.frontend import spec

#: Bounds that keep a hostile file from costing memory or time, and keep the
#: generated C within fixed sizes (the key bounds are in spec.py, with the keys).
MAX_FILE_BYTES = 64 * 1024
MAX_NESTING = 8
MAX_AXLES = spec.MAX_AXLES
MAX_WHEELS = spec.MAX_WHEELS
MAX_LENGTH = spec.MAX_LENGTH
NAME_RE = re.compile(spec.NAME_PATTERN)
_RESERVED, _HEADER_NAMES, _SYMBOL_WORDS = spec.RESERVED, spec.HEADER_NAMES, spec.SYMBOL_WORDS

# The vehicle classes: an enum (abi.Kind) whose value is the display name.
FULLY, PARTIALLY, SKID = Kind.FULLY, Kind.PARTIALLY, Kind.SKID


class VehicleError(Exception):
    """A vehicle file that cannot be used. ``str()`` is the user-facing message."""

    def __init__(self, file: str, line: int | None, path: str, message: str):
        self.file, self.line, self.path, self.message = file, line, path, message
        where = file if line is None else f"{file}:{line}"
        super().__init__(f"{where}: {path or '<document>'}: {message}" if path else f"{where}: {message}")


def file_label(path: str) -> str:
    """How a vehicle file is named in messages and generated files: never an absolute path."""
    return os.path.basename(path) if os.path.isabs(path) else os.path.normpath(path)


@dataclass(frozen=True)
class Wheel:
    index: int
    name: str
    axle: int
    x: float
    y: float
    #: Steered in the file (the hardware can steer).
    steerable: bool
    #: Steered by the kinematics (False for a steerable wheel of a vehicle
    #: that had to be classified skid steered).
    steered: bool
    #: The wheel's own steer range (lo, hi) rad (``steer:`` in its mapping), None: the vehicle's limits.steer.
    steer: tuple | None = None
    #: The wheel's own diameter (m) (``diameter:`` in its mapping), None: the vehicle's wheel_diameter.
    diameter: float | None = None
    #: Steering-axis offset D (m): the contact point lies D from the steering axis (x, y) along the axle,
    #: at steer a at (x, y) + D (-sin a, cos a); 0 for most wheels (and every fixed one).
    offset: float = 0.0


@dataclass(frozen=True)
class Axle:
    x: float
    steered: bool
    wheels: tuple  # wheel indices


@dataclass(frozen=True)
class Limits:
    steer: tuple  # (lo, hi), rad
    steer_rate: float  # rad/s
    wheel_speed: float | None  # m/s at the rim as the file sets it, None: not set (the default is in force)
    wheel_accel: float  # m/s^2
    #: The names of the values the file does not set (their defaults are in force).
    defaults: frozenset = frozenset()

    @property
    def speed_max(self) -> float:
        """The wheel speed in force (m/s): the file's, else the default. Velocity commands are scaled to it and
        position moves drive at it, in Python, C and the runtime alike."""
        return DEFAULT_WHEEL_SPEED if self.wheel_speed is None else self.wheel_speed


@dataclass(frozen=True)
class Control:
    steer_threshold: float  # rad
    command_timeout: float  # s
    #: A velocity command whose ICR the steer limits do not admit: "saturate" (projected onto the
    #: admissible set, reported as limited) or "refuse" (WL_ESTEER_LIMIT; the runtime then stops).
    velocity_limit: str = "saturate"
    #: A velocity command changing a steer angle by more than steer_threshold while driving: "stop" (stop,
    #: steer in place, drive again) or "continuous" (the runtime's continuous transition, docs/runtime.md).
    velocity_transition: str = "stop"
    #: The names of the values the file does not set (their defaults are in force).
    defaults: frozenset = frozenset()


@dataclass(frozen=True)
class Vehicle:
    name: str
    source: str  # file name as shown in messages and preambles (never absolute)
    wheel_diameter: float
    axles: tuple
    wheels: tuple
    limits: Limits
    control: Control
    kind: Kind  # FULLY, PARTIALLY or SKID
    x_ref: float  # reference point R = (x_ref, 0)
    warnings: tuple
    #: Every optional section of spec.SECTIONS (limits, control, ...): ((name, SectionValues), ...).
    sections: tuple = ()
    #: The physics world's parameters (``physics:``, defaults filled in); unused by generate.
    physics: Physics | None = None
    #: Skid model (``skid: {track_factor: k}``): the kinematics, runtime and odometry use every wheel's
    #: y times k (``wheels[i].y``); the wheel really sits at y / k (:meth:`body_y`).
    track_factor: float = 1.0
    #: The class the file states (``steering:``), or None.
    steering: str | None = None
    #: The encoder noise model (``odometry: {wheel_noise: S, steer_noise: A}``): (S, A) when the file has the
    #: section (the odometry covariance is then generated), None otherwise.
    odometry: tuple | None = None

    @property
    def odometry_noise(self) -> tuple:
        """(wheel_noise, steer_noise) in force: the file's, or (0, 0) without an ``odometry:`` section."""
        return self.odometry if self.odometry is not None else (0.0, 0.0)

    def section(self, name: str) -> SectionValues:
        """The values in force of an optional section of the table (spec.SECTIONS), e.g. "control"."""
        return dict(self.sections)[name]

    @property
    def n(self) -> int:
        return len(self.wheels)

    @property
    def has_steering(self) -> bool:
        return any(w.steered for w in self.wheels)

    def steer_range(self, wheel: Wheel) -> tuple:
        """The steer range (lo, hi) rad of one wheel: its own (``steer:`` in its mapping), else limits.steer."""
        return self.limits.steer if wheel.steer is None else wheel.steer

    def diameter_of(self, wheel: Wheel) -> float:
        """The diameter (m) of one wheel: its own (``diameter:`` in its mapping), else wheel_diameter."""
        return self.wheel_diameter if wheel.diameter is None else wheel.diameter

    @property
    def own_ranges(self) -> bool:
        """Some steered wheel has a steer range other than limits.steer (its own ``steer:``)."""
        return any(self.steer_range(w) != self.limits.steer for w in self.wheels if w.steered)

    @property
    def own_diameters(self) -> bool:
        """Some wheel has a diameter other than wheel_diameter (its own ``diameter:``)."""
        return any(self.diameter_of(w) != self.wheel_diameter for w in self.wheels)

    @property
    def has_offsets(self) -> bool:
        """Some wheel has a steering-axis offset (steer_offset != 0)."""
        return any(w.offset != 0 for w in self.wheels)

    def body_y(self, wheel: Wheel) -> float:
        """Where the wheel really is (the file's y); ``wheel.y`` is the kinematic one (times the track factor)."""
        return exact.dec(exact.q(wheel.y) / exact.q(self.track_factor))


# --------------------------------------------------------------------------
# YAML with positions


class _Ctx:
    def __init__(self, file: str):
        self.file = file

    def err(self, node: Any, path: str, message: str) -> VehicleError:
        line = node.start_mark.line + 1 if node is not None and getattr(node, "start_mark", None) else None
        return VehicleError(self.file, line, path, message)


def _describe(node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    why = getattr(node, "wl_why", None)
    if why:
        return why
    tag = node.tag.rsplit(":", 1)[-1]
    text = _show(node.value)
    return {
        "null": "nothing (null)",
        "bool": f"the boolean {text}",
        "str": f"the string {text!r}",
        "int": f"the integer {text}",
        "float": f"the number {text}",
    }.get(tag, f"{tag} {text!r}")


def _show(text: str) -> str:
    """A scalar as a message quotes it: at most 40 characters (a long one cut, its length said)."""
    return text if len(text) <= 40 else f"{text[:30]}... ({len(text)} characters)"


# --------------------------------------------------------------------------
# Scalars as the YAML 1.2 core schema reads them (what editors using `wlgen schema` assume), not as
# PyYAML's YAML 1.1 resolver does.  A plain scalar is a null, a boolean, an integer, a float or a string
# by the 1.2 core patterns; a form whose meaning differs between YAML 1.1 and 1.2 (010, 1:30, 0b1,
# 1_000, yes/no/on/off) is refused wherever it stands, with what each version makes of it; an explicit
# tag (!!int, !!float, !!bool, !!null, !!str) must fit its content.

_T = "tag:yaml.org,2002:"
_INT12 = re.compile(r"[-+]?[0-9]+")
_OCT12 = re.compile(r"0o[0-7]+")
_HEX12 = re.compile(r"0x[0-9a-fA-F]+")
_FLOAT12 = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")
_INF12 = re.compile(r"[-+]?\.(inf|Inf|INF)")
_NAN12 = re.compile(r"\.(nan|NaN|NAN)")
_BOOL12 = {"true": True, "True": True, "TRUE": True, "false": False, "False": False, "FALSE": False}
_NULL12 = {"", "~", "null", "Null", "NULL"}
_BOOL11 = re.compile(r"yes|Yes|YES|no|No|NO|on|On|ON|off|Off|OFF")  # y and n: PyYAML reads them as strings too
_SEXAGESIMAL11 = re.compile(r"[-+]?[0-9][0-9_]*(:[0-5]?[0-9])+(\.[0-9_]*)?")
_BINARY11 = re.compile(r"[-+]?0b[0-1_]+")
_OCTAL11 = re.compile(r"[-+]?0[0-7_]*[0-7][0-7_]*")
_UNDERSCORE11 = re.compile(r"[-+]?(0x[0-9a-fA-F_]+|[0-9_]*(\.[0-9_]*)?([eE][-+]?[0-9]+)?)")
MAX_NUMBER_CHARS = spec.MAX_NUMBER_CHARS
MIN_MAGNITUDE = spec.MIN_MAGNITUDE
_DOUBLE_MAX = Fraction(sys.float_info.max)


def _number12(text: str):
    """The value of a YAML 1.2 core int or float text (a Fraction, or float inf / nan), None if it is neither."""
    if len(text) > MAX_NUMBER_CHARS:
        return None
    if _INT12.fullmatch(text):
        return Fraction(text)
    if _FLOAT12.fullmatch(text):
        mant, _, exp = text.lower().partition("e")
        e = int(exp) if exp else 0
        if Fraction(mant) == 0:
            return Fraction(0)
        if e > 400 or (e >= 300 and abs(Fraction(text)) > _DOUBLE_MAX):
            return -math.inf if text.startswith("-") else math.inf  # a float beyond double's range, as it reads
        if e < -400:
            return Fraction(1 if not text.startswith("-") else -1, 10**400)  # below every bound, still nonzero
        return Fraction(text)
    if _OCT12.fullmatch(text):
        return Fraction(int(text[2:], 8))
    if _HEX12.fullmatch(text):
        return Fraction(int(text[2:], 16))
    if _INF12.fullmatch(text):
        return -math.inf if text.startswith("-") else math.inf
    if _NAN12.fullmatch(text):
        return math.nan
    return None


def _yaml11_only(text: str):
    """Why a plain scalar means something else in YAML 1.1 than in 1.2, or None."""
    shown = _show(text)
    if _BOOL11.fullmatch(text):
        return (
            f"{shown}, which YAML 1.1 reads as a boolean and YAML 1.2 as a string: write true or false, "
            f"or quote it for a string"
        )
    if _OCTAL11.fullmatch(text) and text.lstrip("+-") != "0":
        return (
            f"{shown}, which YAML 1.1 reads as the octal {int(text.replace('_', ''), 8)} and YAML 1.2 as "
            f"{int(text.replace('_', ''), 10)}: write it without the leading 0 (or 0o... for octal)"
        )
    if _SEXAGESIMAL11.fullmatch(text):
        return f"{shown}, which YAML 1.1 reads as a base-60 number and YAML 1.2 as a string: write the number"
    if _BINARY11.fullmatch(text):
        return f"{shown}, which YAML 1.1 reads as a binary number and YAML 1.2 as a string: write it in decimal"
    if "_" in text and _UNDERSCORE11.fullmatch(text) and any(c.isdigit() for c in text):
        return f"{shown}, which YAML 1.1 reads as a number without its '_' and YAML 1.2 as a string: remove the '_'"
    return None


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader with no implicit resolution: every untagged scalar stays a string node, and
    _resolve12 gives it its YAML 1.2 meaning."""


_Loader.yaml_implicit_resolvers = {}


def _resolve12(node, tagged=frozenset()) -> None:
    """Tag every scalar of the tree as YAML 1.2's core schema reads it (in place); mark the ones it cannot take."""
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, yaml.MappingNode):
            for k, v in n.value:
                stack += [k, v]
            continue
        if isinstance(n, yaml.SequenceNode):
            stack += n.value
            continue
        text, tag = n.value, n.tag
        n.wl_why = None
        if tag == _T + "str" and n.style is None and n.start_mark.index not in tagged:  # plain: YAML 1.2's core
            if text in _NULL12:
                n.tag = _T + "null"
            elif text in _BOOL12:
                n.tag, n.wl_bool = _T + "bool", _BOOL12[text]
            elif len(text) > MAX_NUMBER_CHARS and (_INT12.fullmatch(text) or _FLOAT12.fullmatch(text)):
                n.tag, n.wl_why = (
                    "tag:wlgen:long",
                    f"a number written with {len(text)} characters (at most {MAX_NUMBER_CHARS} are read)",
                )
            elif why := _yaml11_only(text):  # 010, 1:30, 0b1, 1_000, yes/no/on/off
                n.tag, n.wl_why = "tag:wlgen:yaml11", why
            elif _INT12.fullmatch(text) or _OCT12.fullmatch(text) or _HEX12.fullmatch(text):
                n.tag, n.wl_number = _T + "int", _number12(text)
            elif _FLOAT12.fullmatch(text) or _INF12.fullmatch(text) or _NAN12.fullmatch(text):
                n.tag, n.wl_number = _T + "float", _number12(text)
        elif tag == _T + "int":
            if _INT12.fullmatch(text) or _OCT12.fullmatch(text) or _HEX12.fullmatch(text):
                n.wl_number = _number12(text)
            if getattr(n, "wl_number", None) is None:
                n.tag, n.wl_why = "tag:wlgen:bad", f"!!int {_show(text)!r}, which is not an integer in YAML 1.2"
        elif tag == _T + "float":
            if _FLOAT12.fullmatch(text) or _INF12.fullmatch(text) or _NAN12.fullmatch(text):
                n.wl_number = _number12(text)
            if getattr(n, "wl_number", None) is None:
                n.tag, n.wl_why = "tag:wlgen:bad", f"!!float {_show(text)!r}, which is not a number in YAML 1.2"
        elif tag == _T + "bool":
            if text in _BOOL12:
                n.wl_bool = _BOOL12[text]
            else:
                n.tag, n.wl_why = "tag:wlgen:bad", f"!!bool {_show(text)!r}, which is not true or false in YAML 1.2"
        elif tag == _T + "null" and text not in _NULL12:
            n.tag, n.wl_why = "tag:wlgen:bad", f"!!null {_show(text)!r}, which is not null in YAML 1.2"


def _mapping(ctx: _Ctx, node, path: str, section: spec.Section) -> dict:
    required = section.required
    if not isinstance(node, yaml.MappingNode):
        raise ctx.err(node, path, f"expected a mapping, found {_describe(node)}")
    known = tuple(k.name for k in section.keys)
    out: dict = {}
    for knode, vnode in node.value:
        if not isinstance(knode, yaml.ScalarNode) or knode.tag != "tag:yaml.org,2002:str":
            raise ctx.err(knode, path, f"expected a key name, found {_describe(knode)}")
        key = knode.value
        sub = f"{path}.{key}" if path else key
        if key not in known:
            raise ctx.err(knode, sub, f"unknown key {key!r}; known keys here: {', '.join(known)}")
        if key in out:
            raise ctx.err(knode, sub, f"key {key!r} given twice")
        out[key] = vnode
    for key in required:
        if key not in out:
            raise ctx.err(node, path, f"missing required key {key!r}; known keys here: {', '.join(known)}")
    return out


def _is_number(node) -> bool:
    return isinstance(node, yaml.ScalarNode) and node.tag in (_T + "int", _T + "float")


def _number(ctx: _Ctx, node, path: str, key: spec.Key) -> float:
    """A finite number within the key's bounds (spec.py), the unit in every message and a hint for the
    likely slip (millimetres for metres, degrees for radians) when the value read in that unit would fit."""
    word = spec.unit_word(key.unit)
    unit = f" {key.unit}" if key.unit else ""
    if not _is_number(node):
        raise ctx.err(node, path, f"expected a number{f' ({word})' if word else ''}, found {_describe(node)}")
    num = node.wl_number
    shown = _show(node.value)
    if not isinstance(num, Fraction):
        raise ctx.err(node, path, f"expected a finite number{f' ({word})' if word else ''}, found {shown}")
    if abs(num) >= _DOUBLE_MAX:  # beyond every bound: no float conversion overflows
        value = math.inf if num > 0 else -math.inf
    else:
        value = exact.Dec(num)  # the file's decimal, exactly, rounded once
    if num != 0 and abs(num) < Fraction(MIN_MAGNITUDE) and not key.minimum:
        raise ctx.err(
            node,
            path,
            f"expected 0 or a number of magnitude at least {MIN_MAGNITUDE:g}{unit} (a smaller "
            f"one underflows in the float build), found {shown}",
        )
    hint = spec.slip_hint(key, value)
    if key.positive and value <= 0:
        raise ctx.err(node, path, f"expected a number{f' of {word}' if word else ''} > 0, found {shown}{hint}")
    if key.minimum is None and abs(value) > key.upper:
        raise ctx.err(
            node,
            path,
            f"expected a number{f' of {word}' if word else ''} in [-{key.upper:.6g}, {key.upper:.6g}], "
            f"found {shown}{hint}",
        )
    if key.minimum is not None and value > key.upper:
        raise ctx.err(node, path, f"expected at most {key.upper:.6g}{unit}, found {shown}{hint}")
    if key.minimum is not None and value < key.minimum:
        # a float build must represent it, and time-outs derived from it must stay finite
        raise ctx.err(node, path, f"expected at least {key.minimum:g}{unit}, found {shown}{hint}")
    return value


def _choice(ctx: _Ctx, node, path: str, choices: tuple) -> str:
    if not (isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:str" and node.value in choices):
        raise ctx.err(node, path, f"expected one of {', '.join(choices)}, found {_describe(node)}")
    return node.value


def _bool(ctx: _Ctx, node, path: str) -> bool:
    if not (isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:bool"):
        raise ctx.err(node, path, f"expected true or false, found {_describe(node)}")
    return node.wl_bool  # type: ignore[attr-defined]  # set by _resolve12


def _name(ctx: _Ctx, node, path: str, *, prefix=False) -> str:
    if not (isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:str"):
        raise ctx.err(node, path, f"expected a name, found {_describe(node)}")
    value = node.value
    if not NAME_RE.fullmatch(value) or value in _RESERVED:
        raise ctx.err(
            node, path, f"expected a C identifier matching {NAME_RE.pattern} (not a C keyword), found {value!r}"
        )
    if prefix:
        last = value.rsplit("_", 1)[-1] if "_" in value else None
        problem = spec.library_prefix_problem(value)
        if problem:
            raise ctx.err(node, path, problem)
        if value in _HEADER_NAMES:
            raise ctx.err(
                node,
                path,
                f"{value!r} would generate {value}.h, the name of a system header it would "
                "shadow: choose another vehicle name",
            )
        if last in _SYMBOL_WORDS:
            # vehicle `a_rt` would define a_rt_velocity, which vehicle `a` defines too (its runtime)
            raise ctx.err(
                node,
                path,
                f"a vehicle name may not end in '_{last}': its symbols would collide with "
                f"those of a vehicle named {value.rsplit('_', 1)[0]!r} in one firmware",
            )
    return value


def _list(ctx: _Ctx, node, path: str, *, max_len: int) -> list:
    if not isinstance(node, yaml.SequenceNode):
        raise ctx.err(node, path, f"expected a list, found {_describe(node)}")
    if len(node.value) > max_len:
        raise ctx.err(node, path, f"expected at most {max_len} entries, found {len(node.value)}")
    return list(node.value)


def _yaml_problem(exc) -> tuple:
    """(line, what is wrong) of a PyYAML error, in one line and in a user's words where the slip is a common one."""
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    ctx_mark = getattr(exc, "context_mark", None)
    line = mark.line + 1 if mark else None
    if isinstance(exc, yaml.reader.ReaderError):
        return line, f"unacceptable character #x{exc.character:04x} at character {exc.position}"
    problem = " ".join(str(getattr(exc, "problem", None) or exc).split())  # one line, whatever PyYAML says
    context = str(getattr(exc, "context", None) or "")
    opened = ctx_mark.line + 1 if ctx_mark else line
    if problem.startswith("found character '\\t'"):
        return line, "a tab character: YAML indents with spaces only"
    if problem == "mapping values are not allowed here":
        return line, (
            "unexpected ':' (is this line indented deeper than the key above it, or does a value hold "
            "': '? then quote it)"
        )
    if problem.startswith("expected <block end>"):
        return line, "this line's indentation does not match the lines above it (indent keys of one mapping alike)"
    if problem == "could not find expected ':'":
        return opened, "expected 'key: value': this line has no ':' after its key"
    if "quoted scalar" in context and "end of stream" in problem:
        return opened, "a quoted string opened on this line is never closed"
    problem = problem.replace("'<stream end>'", "the end of the file")
    if problem.startswith("expected ',' or ']'"):
        return opened, f"the list '[' opened on this line is not closed with ']' (found {problem.split('got ')[-1]})"
    if problem.startswith("expected ',' or '}'"):
        return (
            opened,
            f"the mapping '{{' opened on this line is not closed with '}}' (found {problem.split('got ')[-1]})",
        )
    return line, problem


def _mark(ev) -> Any:
    """Where a parser event starts (PyYAML gives every event its mark)."""
    assert ev.start_mark is not None
    return ev.start_mark


def _compose(text: str, file: str):
    """Parse to a node tree, refusing aliases, deep nesting and multiple documents."""
    ctx = _Ctx(file)
    try:
        depth = 0
        tagged = set()  # where a scalar with an explicit tag (!!str 0.2 is a string) starts
        for ev in yaml.parse(text, Loader=_Loader):
            if isinstance(ev, yaml.ScalarEvent) and ev.tag not in (None, "!"):
                tagged.add(_mark(ev).index)
            anchor = getattr(ev, "anchor", None)
            if isinstance(ev, yaml.AliasEvent) or anchor is not None:
                raise VehicleError(
                    file, _mark(ev).line + 1, "", "YAML anchors and aliases are not allowed in a vehicle file"
                )
            if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_NESTING:
                    raise VehicleError(file, _mark(ev).line + 1, "", f"nesting deeper than {MAX_NESTING} levels")
            elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
        node = yaml.compose(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        line, problem = _yaml_problem(exc)
        raise VehicleError(file, line, "", f"not valid YAML: {problem}") from None
    if node is not None:
        _resolve12(node, tagged)
    if node is None:
        raise VehicleError(file, None, "", "the file is empty: expected a mapping with name, wheel_diameter and axles")
    if not isinstance(node, yaml.MappingNode):
        raise ctx.err(node, "", f"expected a mapping at the top of the file, found {_describe(node)}")
    return node


# --------------------------------------------------------------------------
# schema


def parse_vehicle(text: str | bytes, file: str) -> Vehicle:
    """Parse and validate a vehicle file's contents. ``file`` labels messages."""
    if isinstance(text, bytes):
        if len(text) > MAX_FILE_BYTES:
            raise VehicleError(file, None, "", f"file too large: {len(text)} bytes, at most {MAX_FILE_BYTES} allowed")
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise VehicleError(file, None, "", f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    if len(text.encode("utf-8")) > MAX_FILE_BYTES:
        raise VehicleError(file, None, "", f"file too large: at most {MAX_FILE_BYTES} bytes allowed")
    ctx = _Ctx(file)
    root = _compose(text, file)
    top = _mapping(ctx, root, "", spec.top())
    if "version" in top:
        _version(ctx, top["version"])
    name = _name(ctx, top["name"], "name", prefix=True)
    diameter = _number(ctx, top["wheel_diameter"], "wheel_diameter", spec.top().key("wheel_diameter"))

    axle_nodes = _list(ctx, top["axles"], "axles", max_len=MAX_AXLES)
    if not axle_nodes:
        raise ctx.err(top["axles"], "axles", "expected at least one axle")
    axles: list[Axle] = []
    wheels: list[Wheel] = []
    names: dict[str, tuple[int, str]] = {}
    offset_nodes: dict[int, tuple[Any, str]] = {}  # wheel index -> (node, path) of its steer_offset
    for ai, anode in enumerate(axle_nodes):
        ap = f"axles[{ai}]"
        a = _mapping(ctx, anode, ap, spec.AXLE)
        ax = _number(ctx, a["x"], f"{ap}.x", spec.AXLE.key("x"))
        steered = _bool(ctx, a["steered"], f"{ap}.steered") if "steered" in a else False
        wnodes = _list(ctx, a["wheels"], f"{ap}.wheels", max_len=MAX_WHEELS)
        if not wnodes:
            raise ctx.err(a["wheels"], f"{ap}.wheels", "expected at least one wheel on the axle")
        idx = []
        for wi, wnode in enumerate(wnodes):
            wp = f"{ap}.wheels[{wi}]"
            if isinstance(wnode, yaml.MappingNode):
                w = _mapping(ctx, wnode, wp, spec.WHEEL)
                wy = _number(ctx, w["y"], f"{wp}.y", spec.WHEEL.key("y"))
                wname = _name(ctx, w["name"], f"{wp}.name") if "name" in w else None
                if "steer" in w and not steered:
                    raise ctx.err(
                        w["steer"],
                        f"{wp}.steer",
                        f"a steer range on a wheel of a fixed axle ({ap}.steered is false): "
                        "expected it on a wheel of a steered axle, or no steer key",
                    )
                wsteer = _range(ctx, w["steer"], f"{wp}.steer", spec.WHEEL.key("steer")) if "steer" in w else None
                wdiam = (
                    _number(ctx, w["diameter"], f"{wp}.diameter", spec.WHEEL.key("diameter"))
                    if "diameter" in w
                    else None
                )
                woff = 0.0
                if "steer_offset" in w:
                    woff = _number(ctx, w["steer_offset"], f"{wp}.steer_offset", spec.WHEEL.key("steer_offset"))
                    offset_nodes[len(wheels)] = (w["steer_offset"], f"{wp}.steer_offset")
            else:
                if not _is_number(wnode):
                    raise ctx.err(
                        wnode,
                        wp,
                        f"expected a number (y offset) or a mapping {{y: ..., name: ...}}, found {_describe(wnode)}",
                    )
                wy = _number(ctx, wnode, wp, spec.WHEEL.key("y"))
                wname, wsteer, wdiam, woff = None, None, None, 0.0
            index = len(wheels)
            if index >= MAX_WHEELS:
                raise ctx.err(wnode, wp, f"too many wheels: at most {MAX_WHEELS} in a vehicle")
            wname = wname or f"w{index}"
            if wname in names:
                first, where = names[wname]
                raise ctx.err(wnode, wp, f"wheel name {wname!r} already used by wheel {first} ({where})")
            names[wname] = (index, wp)
            for other in wheels:
                if abs(other.x - ax) < 1e-9 and abs(other.y - wy) < 1e-9:
                    raise ctx.err(
                        wnode,
                        wp,
                        f"two wheels at the same place: wheel {other.name!r} ({other.index}) is also at x={ax:g} m, y={wy:g} m",
                    )
            wheels.append(Wheel(index, wname, ai, ax, wy, steered, steered, steer=wsteer, diameter=wdiam, offset=woff))
            idx.append(index)
        for bi, b in enumerate(axles):
            if abs(b.x - ax) < 1e-9 and b.steered != steered:
                raise ctx.err(
                    anode,
                    ap,
                    f"axles[{bi}] is at the same x={ax:g} m but {'steered' if b.steered else 'not steered'}: "
                    "axles at one x must agree on steering",
                )
        axles.append(Axle(ax, steered, tuple(idx)))

    by_name = {name_: _section(ctx, top.get(name_), sec) for name_, sec in spec.SECTIONS.items()}
    limits = _limits(by_name["limits"])
    control = _control(by_name["control"])
    sections = tuple(by_name.items())

    kind, x_ref, warnings = _classify(axles)
    steering = None
    if "steering" in top:
        steering = _choice(ctx, top["steering"], "steering", spec.top().key("steering").choices)
        if STEERING_KIND[steering] != kind:
            raise ctx.err(top["steering"], "steering", f"the file says {steering}, but {_class_reason(axles, kind)}")
    if kind == SKID and any(a.steered for a in axles):
        wheels = [replace(w, steered=False) for w in wheels]
    _check_offsets(ctx, wheels, offset_nodes)
    if kind == SKID and len(wheels) > 1 and len({round(w.y, 9) for w in wheels}) == 1:
        raise ctx.err(
            top["axles"],
            "axles",
            f"every wheel of this skid-steered vehicle is at y={wheels[0].y:g} m: "
            "it could not turn; expected wheels at two different y (a track)",
        )
    if kind == SKID and len({round(a.x, 9) for a in axles}) > 1:
        warnings.append("axles at different x: skid steering turns by lateral slip, which the kinematics ignore")
    if len(wheels) < 2:
        warnings.append(
            "a single wheel cannot fix the body's heading: odometry and the simulated pose assume none changes it"
        )
    largest = max(diameter if w.diameter is None else w.diameter for w in wheels)  # the physics defaults' scale
    physics = _physics(ctx, top.get("physics"), dict(sections)["physics"], largest, wheels)
    k = _skid(ctx, top.get("skid"), dict(sections)["skid"], kind, wheels)
    if k != 1.0:
        wheels = [replace(w, y=exact.dec(exact.q(w.y) * exact.q(k))) for w in wheels]
    warnings = [
        w
        + (
            f" (the skid model, track_factor {k:g}, compensates it)"
            if k != 1.0
            else " (`wlgen calibrate` measures a skid model that compensates it)"
        )
        if w.startswith("axles at different x: skid")
        else w
        for w in warnings
    ]
    vehicle = Vehicle(
        name,
        file,
        diameter,
        tuple(axles),
        tuple(wheels),
        limits,
        control,
        kind,
        x_ref,
        tuple(warnings),
        sections,
        physics,
        k,
        steering,
        _odometry(top.get("odometry"), dict(sections)["odometry"]),
    )
    span = vehicle_extent(vehicle)
    if span < spec.MIN_EXTENT:
        raise ctx.err(
            top["axles"],
            "axles",
            f"the vehicle spans {span:g} m (its wheels and R): expected at least {spec.MIN_EXTENT:g} m, "
            "or a float build cannot tell its turns from its wheel distances",
        )
    return vehicle


def _check_offsets(ctx: _Ctx, wheels: list, nodes: dict) -> None:
    """A steer_offset only on a wheel the kinematics steer (a fixed wheel's contact point is its position: it
    has no steering axis to be offset from), and |D| below half the distance from its steering axis to every
    other wheel's (so that no two contact points meet whatever the steer angles, and forward kinematics always
    has two distinct contact points to fit)."""
    for i, (node, path) in nodes.items():
        w = wheels[i]
        if w.offset == 0:
            continue
        if len(wheels) < 2:
            raise ctx.err(node, path, "a steer_offset needs a vehicle of two wheels at least (one fixes no heading)")
        if not w.steered:
            why = "held at 0 by the skid-steered kinematics" if w.steerable else "on an axle that does not steer"
            raise ctx.err(
                node,
                path,
                f"a steer_offset needs a steered wheel; wheel {w.name!r} is {why} (a fixed wheel's contact point "
                "is its position: give its y instead)",
            )
        for o in wheels:
            if o.index == w.index:
                continue
            gap = math.hypot(float(o.x) - float(w.x), float(o.y) - float(w.y))
            if abs(float(w.offset)) >= 0.5 * gap:
                raise ctx.err(
                    node,
                    path,
                    f"expected |steer_offset| below {0.5 * gap:.6g} m, half the distance to wheel {o.name!r} "
                    f"({o.index}), found {float(w.offset):g} m",
                )


@dataclass(frozen=True)
class SectionValues:
    """The values of one optional section (spec.SECTIONS) in force: the file's, else the defaults."""

    values: tuple  # ((key, value), ...) in table order
    defaults: frozenset  # the keys the file does not set

    def __getitem__(self, key):
        return dict(self.values)[key]


def _section(ctx: _Ctx, node, sec: spec.Section) -> SectionValues:
    """Any optional section of the table: each key checked by its kind and bounds, defaults filled in."""
    m = {} if node is None else _mapping(ctx, node, sec.name, sec)
    values = []
    for key in sec.keys:
        path = f"{sec.name}.{key.name}"
        if key.name not in m:
            values.append((key.name, key.default))
            continue
        vnode = m[key.name]
        value: Any
        if key.kind == "number":
            value = _number(ctx, vnode, path, key)
        elif key.kind == "choice":
            value = _choice(ctx, vnode, path, key.choices)
        elif key.kind == "bool":
            value = _bool(ctx, vnode, path)
        elif key.kind == "range":
            value = _range(ctx, vnode, path, key)
        else:
            raise AssertionError(f"spec: kind {key.kind!r} in a section")
        values.append((key.name, value))
    return SectionValues(tuple(values), frozenset(k.name for k in sec.keys if k.name not in m))


def _range(ctx: _Ctx, node, path: str, key: spec.Key) -> tuple:
    items = _list(ctx, node, path, max_len=2)
    if len(items) != 2:
        raise ctx.err(node, path, f"expected a list [lo, hi] of two numbers, found {len(items)} entries")
    lo = _number(ctx, items[0], f"{path}[0]", key)
    hi = _number(ctx, items[1], f"{path}[1]", key)
    if not lo < 0:
        raise ctx.err(
            items[0], f"{path}[0]", f"expected lo < 0 (zero steer must be reachable), found {lo:g} {key.unit}"
        )
    if not hi > 0:
        raise ctx.err(
            items[1], f"{path}[1]", f"expected hi > 0 (zero steer must be reachable), found {hi:g} {key.unit}"
        )
    for i, end in enumerate((lo, hi)):
        if abs(end) < spec.STEER_LIMIT_MIN:
            raise ctx.err(items[i], f"{path}[{i}]", spec.narrow_steer_message(i, end))
    return (lo, hi)


def _limits(s: SectionValues) -> Limits:
    # wheel_speed: None when the file does not set it (the default is in force: Limits.speed_max)
    ws = None if "wheel_speed" in s.defaults else s["wheel_speed"]
    return Limits(tuple(s["steer"]), s["steer_rate"], ws, s["wheel_accel"], s.defaults)


def _control(s: SectionValues) -> Control:
    return Control(
        s["steer_threshold"], s["command_timeout"], s["velocity_limit"], s["velocity_transition"], s.defaults
    )


def _version(ctx: _Ctx, node) -> None:
    # an integer; 1.0 too, which JSON (and so the schema) reads as the integer 1
    num = node.wl_number if _is_number(node) else None
    if not (isinstance(num, Fraction) and num.denominator == 1):
        raise ctx.err(node, "version", f"expected the schema version {spec.SCHEMA_VERSION}, found {_describe(node)}")
    value = int(num)
    if value > spec.SCHEMA_VERSION:
        raise ctx.err(
            node,
            "version",
            f"this file is written for schema version {node.value}; this wlgen reads "
            f"version {spec.SCHEMA_VERSION}: upgrade wlgen or write the file for version "
            f"{spec.SCHEMA_VERSION}",
        )
    if value != spec.SCHEMA_VERSION:
        raise ctx.err(node, "version", f"expected the schema version {spec.SCHEMA_VERSION}, found {node.value}")


@dataclass(frozen=True)
class Physics:
    """The physics world's parameters (``wlgen simulate --world mujoco``); generate never uses them."""

    chassis_mass: float  # kg
    chassis_size: tuple  # (length, width, height) m, a box centred on the wheels' footprint at wheel-centre height
    wheel_mass: float  # kg, each
    wheel_width: float  # m
    friction: float  # Coulomb coefficient wheel-ground, along and across the wheel
    contact_softness: float  # s: time constant of the contact spring-damper (MuJoCo solref)
    timestep: float  # s: physics step
    defaults: frozenset = frozenset()


def _physics(ctx: _Ctx, node, sv: SectionValues, diameter: float, wheels) -> Physics:
    """The ``physics:`` section (its keys checked by the table, spec.PHYSICS), the defaults the table leaves to
    the geometry filled in: a box over the wheels' footprint (at least 0.75 of its width long, 0.4 diameters
    high), 200 kg per m^2 of it (at least 0.5 kg), wheels 5 % of that each, 0.3 diameters wide (diameter: the
    largest wheel's)."""
    xs, ys = [w.x for w in wheels], [w.y for w in wheels]
    width = max(max(ys) - min(ys), 0.5 * diameter)
    derived = {
        "chassis_length": max(max(xs) - min(xs) + diameter, 0.75 * width),
        "chassis_width": width,
        "chassis_height": 0.4 * diameter,
        "wheel_width": 0.3 * diameter,
    }
    val = {k: (derived[k] if k in derived and k in sv.defaults else sv[k]) for k, _ in sv.values}
    if "chassis_mass" in sv.defaults:
        val["chassis_mass"] = max(0.5, 200.0 * val["chassis_length"] * val["chassis_width"])
    if "wheel_mass" in sv.defaults:
        val["wheel_mass"] = 0.05 * val["chassis_mass"]
    if val["contact_softness"] < 2 * val["timestep"]:
        m = _mapping(ctx, node, "physics", spec.SECTIONS["physics"])
        key = "contact_softness" if "contact_softness" in m else "timestep"
        raise ctx.err(
            m[key],
            f"physics.{key}",
            f"expected physics.contact_softness at least twice physics.timestep "
            f"for a stable contact ({2 * val['timestep']:g} s), found {val['contact_softness']:g} s",
        )
    size = (val.pop("chassis_length"), val.pop("chassis_width"), val.pop("chassis_height"))
    return Physics(chassis_size=size, **val, defaults=sv.defaults)


def _skid(ctx: _Ctx, node, sv: SectionValues, kind, wheels) -> float:
    """``skid: {track_factor: k}``: the effective track of a skid-steered vehicle over its geometric one
    (``wlgen calibrate`` measures it); 1 when absent."""
    if node is None or "track_factor" in sv.defaults:
        return 1.0
    if kind != SKID:
        raise ctx.err(node, "skid", f"a skid model applies to skid-steered vehicles only; this one is {kind}")
    k = sv["track_factor"]
    worst = max(abs(w.y) for w in wheels) * k
    if worst > MAX_LENGTH:
        m = _mapping(ctx, node, "skid", spec.SECTIONS["skid"])
        raise ctx.err(
            m["track_factor"], "skid.track_factor", f"the effective wheel offset {worst:g} m exceeds {MAX_LENGTH:g} m"
        )
    return k


def _odometry(node, sv: SectionValues) -> tuple | None:
    """``odometry: {wheel_noise: S, steer_noise: A}`` (checked by the table, spec.ODOMETRY): (S, A) as floats when
    the file has the section, None otherwise."""
    if node is None:
        return None
    return (float(sv["wheel_noise"]), float(sv["steer_noise"]))


#: ``steering:`` -> the class it states.
STEERING_KIND = {"fully": FULLY, "partially": PARTIALLY, "skid": SKID}


def _axle_list(axles, pick) -> str:
    return ", ".join(f"axles[{i}] (x={a.x:g})" for i, a in enumerate(axles) if pick(a))


def _class_reason(axles, kind) -> str:
    """Why the axles give this class, naming them (for a ``steering:`` that states another)."""
    if kind == FULLY:
        return f"every axle is steered ({_axle_list(axles, lambda a: True)}): the axles give a fully steered vehicle"
    if kind == PARTIALLY:
        return (
            f"the steered axles {_axle_list(axles, lambda a: a.steered)} and the fixed ones "
            f"{_axle_list(axles, lambda a: not a.steered)} give a partially steered vehicle"
        )
    if any(a.steered for a in axles):
        return (
            f"the fixed axles {_axle_list(axles, lambda a: not a.steered)} sit at different x: the axles give a "
            "skid-steered vehicle, its steerable wheels held at 0"
        )
    return "no axle is steered: the axles give a skid-steered vehicle"


def classification_note(v: Vehicle) -> str | None:
    """The line generate and verify print on stderr when the kinematics hold a file's steerable wheels at 0
    (steered axles, but fixed ones at different x: classified skid steered), unless ``steering: skid`` says so."""
    if v.kind != SKID or not any(a.steered for a in v.axles) or v.steering == "skid":
        return None
    return (
        f"{v.source}: classified skid steered: the fixed axles {_axle_list(v.axles, lambda a: not a.steered)} sit "
        f"at different x, so the steerable wheels of {_axle_list(v.axles, lambda a: a.steered)} are held at 0 "
        "(add `steering: skid` to the file to say this is intended)"
    )


def _classify(axles) -> tuple:
    steered = [a for a in axles if a.steered]
    fixed = [a for a in axles if not a.steered]
    if not steered:
        return SKID, 0.0, []
    if not fixed:
        return FULLY, 0.0, []
    xs = sorted({a.x for a in fixed})
    if xs[-1] - xs[0] <= 1e-9:
        return PARTIALLY, xs[0], []
    return (
        SKID,
        0.0,
        [
            "the fixed axles sit at different x (" + ", ".join(f"{x:g}" for x in xs) + "): no single fixed-axle line, "
            "so the vehicle is classified skid steered and its steered wheels are held at zero"
        ],
    )


def load_vehicle(path: str, label: str | None = None) -> Vehicle:
    """Read and validate a vehicle file. ``label`` defaults to ``path`` (never made absolute)."""
    label = label or path
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise VehicleError(label, None, "", f"cannot read the file: {exc.strerror}") from None
    return parse_vehicle(data, label)


def effective_values(v: Vehicle) -> list:
    """Every limit and control value in force, defaults marked (the values the generated C uses)."""
    lim, ctl = v.limits, v.control

    def mark(group, key):
        return " (default)" if key in group.defaults else ""

    lo, hi = lim.steer
    ws = lim.wheel_speed
    return [
        "limits in force:",
        f"  steer: [{lo:.4f}, {hi:.4f}] rad ([{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg)"
        + mark(lim, "steer")
        + ("" if v.has_steering else ", unused: no steered wheels")
        + ("; the wheels with their own steer range use theirs (wheels:)" if v.own_ranges else ""),
        f"  steer_rate: {lim.steer_rate:g} rad/s" + mark(lim, "steer_rate"),
        (
            f"  wheel_speed: {ws:g} m/s (velocity commands scaled to it; position drives at it)"
            if ws is not None
            else f"  wheel_speed: {DEFAULT_WHEEL_SPEED:g} m/s (default; velocity commands scaled to it; position drives at it)"
        ),
        f"  wheel_accel: {lim.wheel_accel:g} m/s^2" + mark(lim, "wheel_accel"),
        "control in force:",
        f"  steer_threshold: {ctl.steer_threshold:g} rad" + mark(ctl, "steer_threshold"),
        f"  command_timeout: {ctl.command_timeout:g} s" + mark(ctl, "command_timeout"),
        f"  velocity_limit: {ctl.velocity_limit}"
        + mark(ctl, "velocity_limit")
        + (
            " (a velocity command the steer limits do not admit is driven at the nearest admissible one)"
            if ctl.velocity_limit == "saturate"
            else " (a velocity command the steer limits do not admit is refused)"
        ),
        # stop, said or not: as before the key existed (the generated C of such a file unchanged)
        *(
            [
                "  velocity_transition: continuous (a larger steer change moves the driven twist to the new one, "
                "a rigid-body motion every tick)"
            ]
            if ctl.velocity_transition == "continuous"
            else []
        ),
    ] + (
        [
            f"skid model: track_factor {v.track_factor:g} (kinematics and odometry use each wheel's y times "
            f"{v.track_factor:g})"
        ]
        if v.track_factor != 1.0
        else []
    )


def physics_values(v: Vehicle) -> list:
    """The skid model and the physics world's parameters in force (``wlgen info``)."""
    out = []
    if v.kind == SKID and v.track_factor == 1.0:  # a factor in force is one of effective_values
        out.append("skid model: none (track_factor 1; `wlgen calibrate` measures one)")
    ph = v.physics
    if ph is None:
        return out

    def mark(key):
        return " (default)" if key in ph.defaults else ""

    lx, ly, lz = ph.chassis_size
    return out + [
        "physics world (simulate --world mujoco):",
        f"  chassis_mass: {ph.chassis_mass:.4g} kg" + mark("chassis_mass"),
        f"  chassis_length: {lx:.4g} m" + mark("chassis_length"),
        f"  chassis_width: {ly:.4g} m" + mark("chassis_width"),
        f"  chassis_height: {lz:.4g} m" + mark("chassis_height"),
        f"  wheel_mass: {ph.wheel_mass:.4g} kg" + mark("wheel_mass"),
        f"  wheel_width: {ph.wheel_width:.4g} m" + mark("wheel_width"),
        f"  friction: {ph.friction:g}" + mark("friction"),
        f"  contact_softness: {ph.contact_softness:g} s" + mark("contact_softness"),
        f"  timestep: {ph.timestep:g} s" + mark("timestep"),
    ]
