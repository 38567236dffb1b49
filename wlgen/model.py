"""Vehicle file (schema version 1) -> validated, frozen model.

Everything here runs before any CasADi or Jinja work, and everything that can
reach the emitted C passes through it: names are C identifiers, numbers are
finite and bounded, structure is exactly the documented schema.  Every error is
a :class:`VehicleError` naming the file, the line and the path inside the
document (``axles[1].wheels[0]``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Optional

import yaml

from . import spec
from .abi import DEFAULT_WHEEL_SPEED, Kind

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

    def __init__(self, file: str, line: Optional[int], path: str, message: str):
        self.file, self.line, self.path, self.message = file, line, path, message
        where = file if line is None else f"{file}:{line}"
        super().__init__(f"{where}: {path or '<document>'}: {message}" if path else f"{where}: {message}")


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


@dataclass(frozen=True)
class Axle:
    x: float
    steered: bool
    wheels: tuple  # wheel indices


@dataclass(frozen=True)
class Limits:
    steer: tuple  # (lo, hi), rad
    steer_rate: float  # rad/s
    wheel_speed: Optional[float]  # m/s at the rim as the file sets it, None: not set (the default is in force)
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
    physics: Optional["Physics"] = None
    #: Skid model (``skid: {track_factor: k}``): the kinematics, runtime and odometry use every wheel's
    #: y times k (``wheels[i].y``); the wheel really sits at y / k (:meth:`body_y`).
    track_factor: float = 1.0

    def section(self, name: str) -> "SectionValues":
        """The values in force of an optional section of the table (spec.SECTIONS), e.g. "control"."""
        return dict(self.sections)[name]

    @property
    def n(self) -> int:
        return len(self.wheels)

    @property
    def has_steering(self) -> bool:
        return any(w.steered for w in self.wheels)

    def body_y(self, wheel) -> float:
        """Where the wheel really is (the file's y); ``wheel.y`` is the kinematic one (times the track factor)."""
        return wheel.y / self.track_factor


# --------------------------------------------------------------------------
# YAML with positions


class _Ctx:
    def __init__(self, file: str):
        self.file = file

    def err(self, node, path: str, message: str) -> VehicleError:
        line = node.start_mark.line + 1 if node is not None and getattr(node, "start_mark", None) else None
        return VehicleError(self.file, line, path, message)


def _describe(node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    tag = node.tag.rsplit(":", 1)[-1]
    text = node.value if len(node.value) <= 40 else node.value[:37] + "..."
    return {"null": "nothing (null)", "bool": f"the boolean {text}", "str": f"the string {text!r}",
            "int": f"the integer {text}", "float": f"the number {text}"}.get(tag, f"{tag} {text!r}")


_constructor = yaml.constructor.SafeConstructor()


def _scalar(node):
    return _constructor.construct_object(node, deep=True)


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


# YAML 1.1 (PyYAML) reads 1e9 as a string; YAML 1.2 and every user read it as a number.
_PLAIN_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)$")


def _is_number(node) -> bool:
    if not isinstance(node, yaml.ScalarNode):
        return False
    if node.tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float"):
        return True
    return node.tag == "tag:yaml.org,2002:str" and node.style is None and bool(_PLAIN_FLOAT.match(node.value))


def _number(ctx: _Ctx, node, path: str, key: spec.Key) -> float:
    """A finite number within the key's bounds (spec.py), the unit in every message and a hint for the
    likely slip (millimetres for metres, degrees for radians) when the value read in that unit would fit."""
    word = spec.unit_word(key.unit)
    unit = f" {key.unit}" if key.unit else ""
    if not _is_number(node):
        raise ctx.err(node, path, f"expected a number{f' ({word})' if word else ''}, found {_describe(node)}")
    value = float(node.value) if node.tag == "tag:yaml.org,2002:str" else float(_scalar(node))
    if not math.isfinite(value):
        raise ctx.err(node, path, f"expected a finite number{f' ({word})' if word else ''}, found {node.value}")
    hint = spec.slip_hint(key, value)
    if key.positive and value <= 0:
        raise ctx.err(node, path, f"expected a number{f' of {word}' if word else ''} > 0, found {node.value}{hint}")
    if key.minimum is None and abs(value) > key.maximum:
        raise ctx.err(node, path, f"expected a number{f' of {word}' if word else ''} in [-{key.maximum:.6g}, {key.maximum:.6g}], "
                                  f"found {node.value}{hint}")
    if key.minimum is not None and value > key.maximum:
        raise ctx.err(node, path, f"expected at most {key.maximum:.6g}{unit}, found {node.value}{hint}")
    if key.minimum is not None and value < key.minimum:
        # a float build must represent it, and time-outs derived from it must stay finite
        raise ctx.err(node, path, f"expected at least {key.minimum:g}{unit}, found {node.value}{hint}")
    return value


def _choice(ctx: _Ctx, node, path: str, choices: tuple) -> str:
    if not (isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:str" and node.value in choices):
        raise ctx.err(node, path, f"expected one of {', '.join(choices)}, found {_describe(node)}")
    return node.value


def _bool(ctx: _Ctx, node, path: str) -> bool:
    if not (isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:bool"):
        raise ctx.err(node, path, f"expected true or false, found {_describe(node)}")
    return bool(_scalar(node))


def _name(ctx: _Ctx, node, path: str, *, prefix=False) -> str:
    if not (isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:str"):
        raise ctx.err(node, path, f"expected a name, found {_describe(node)}")
    value = node.value
    if not NAME_RE.fullmatch(value) or value in _RESERVED:
        raise ctx.err(node, path, f"expected a C identifier matching {NAME_RE.pattern} (not a C keyword), found {value!r}")
    if prefix:
        last = value.rsplit("_", 1)[-1] if "_" in value else None
        if value.startswith("wl_") or value == "wl":
            raise ctx.err(node, path, f"names starting with 'wl_' are reserved for the shared generated code, found {value!r}")
        if value in _HEADER_NAMES:
            raise ctx.err(node, path, f"{value!r} would generate {value}.h, the name of a system header it would "
                                      "shadow: choose another vehicle name")
        if last in _SYMBOL_WORDS:
            # vehicle `a_rt` would define a_rt_velocity, which vehicle `a` defines too (its runtime)
            raise ctx.err(node, path, f"a vehicle name may not end in '_{last}': its symbols would collide with "
                                      f"those of a vehicle named {value.rsplit('_', 1)[0]!r} in one firmware")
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
        return line, ("unexpected ':' (is this line indented deeper than the key above it, or does a value hold "
                      "': '? then quote it)")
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
        return opened, f"the mapping '{{' opened on this line is not closed with '}}' (found {problem.split('got ')[-1]})"
    return line, problem


def _compose(text: str, file: str):
    """Parse to a node tree, refusing aliases, deep nesting and multiple documents."""
    ctx = _Ctx(file)
    try:
        depth = 0
        for ev in yaml.parse(text, Loader=yaml.SafeLoader):
            anchor = getattr(ev, "anchor", None)
            if isinstance(ev, yaml.AliasEvent) or anchor is not None:
                raise VehicleError(file, ev.start_mark.line + 1, "",
                                   "YAML anchors and aliases are not allowed in a vehicle file")
            if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_NESTING:
                    raise VehicleError(file, ev.start_mark.line + 1, "", f"nesting deeper than {MAX_NESTING} levels")
            elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        line, problem = _yaml_problem(exc)
        raise VehicleError(file, line, "", f"not valid YAML: {problem}") from None
    if node is None:
        raise VehicleError(file, None, "", "the file is empty: expected a mapping with name, wheel_diameter and axles")
    if not isinstance(node, yaml.MappingNode):
        raise ctx.err(node, "", f"expected a mapping at the top of the file, found {_describe(node)}")
    return node


# --------------------------------------------------------------------------
# schema


def parse_vehicle(text, file: str) -> Vehicle:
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
    axles, wheels, names = [], [], {}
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
            else:
                if not _is_number(wnode):
                    raise ctx.err(wnode, wp, f"expected a number (y offset) or a mapping {{y: ..., name: ...}}, found {_describe(wnode)}")
                wy = _number(ctx, wnode, wp, spec.WHEEL.key("y"))
                wname = None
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
                    raise ctx.err(wnode, wp, f"two wheels at the same place: wheel {other.name!r} ({other.index}) is also at x={ax:g} m, y={wy:g} m")
            wheels.append(Wheel(index, wname, ai, ax, wy, steered, steered))
            idx.append(index)
        for bi, b in enumerate(axles):
            if abs(b.x - ax) < 1e-9 and b.steered != steered:
                raise ctx.err(anode, ap, f"axles[{bi}] is at the same x={ax:g} m but {'steered' if b.steered else 'not steered'}: "
                                         "axles at one x must agree on steering")
        axles.append(Axle(ax, steered, tuple(idx)))

    sections = {name_: _section(ctx, top.get(name_), sec) for name_, sec in spec.SECTIONS.items()}
    limits = _limits(sections["limits"])
    control = _control(sections["control"])
    sections = tuple(sections.items())

    kind, x_ref, warnings = _classify(axles)
    if kind == SKID and any(a.steered for a in axles):
        wheels = [Wheel(w.index, w.name, w.axle, w.x, w.y, w.steerable, False) for w in wheels]
    if kind == SKID and len(wheels) > 1 and len({round(w.y, 9) for w in wheels}) == 1:
        raise ctx.err(top["axles"], "axles", f"every wheel of this skid-steered vehicle is at y={wheels[0].y:g} m: "
                                             "it could not turn; expected wheels at two different y (a track)")
    if kind == SKID and len({round(a.x, 9) for a in axles}) > 1:
        warnings.append("axles at different x: skid steering turns by lateral slip, which the kinematics ignore")
    if len(wheels) < 2:
        warnings.append("a single wheel cannot fix the body's heading: odometry and the simulated pose assume none changes it")
    physics = _physics(ctx, top.get("physics"), dict(sections)["physics"], diameter, wheels)
    k = _skid(ctx, top.get("skid"), dict(sections)["skid"], kind, wheels)
    if k != 1.0:
        wheels = [Wheel(w.index, w.name, w.axle, w.x, w.y * k, w.steerable, w.steered) for w in wheels]
    warnings = [w + (f" (the skid model, track_factor {k:g}, compensates it)" if k != 1.0 else
                     " (`wlgen calibrate` measures a skid model that compensates it)")
                if w.startswith("axles at different x: skid") else w for w in warnings]
    return Vehicle(name, file, diameter, tuple(axles), tuple(wheels), limits, control, kind, x_ref, tuple(warnings),
                   sections, physics, k)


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
        raise ctx.err(items[0], f"{path}[0]", f"expected lo < 0 (zero steer must be reachable), found {lo:g} {key.unit}")
    if not hi > 0:
        raise ctx.err(items[1], f"{path}[1]", f"expected hi > 0 (zero steer must be reachable), found {hi:g} {key.unit}")
    return (lo, hi)


def _limits(s: SectionValues) -> Limits:
    # wheel_speed: None when the file does not set it (the default is in force: Limits.speed_max)
    ws = None if "wheel_speed" in s.defaults else s["wheel_speed"]
    return Limits(tuple(s["steer"]), s["steer_rate"], ws, s["wheel_accel"], s.defaults)


def _control(s: SectionValues) -> Control:
    return Control(s["steer_threshold"], s["command_timeout"], s["velocity_limit"], s.defaults)


def _version(ctx: _Ctx, node) -> None:
    # an integer; 1.0 too, which JSON (and so the schema) reads as the integer 1
    if not (isinstance(node, yaml.ScalarNode) and node.tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")
            and float(_scalar(node)).is_integer()):
        raise ctx.err(node, "version", f"expected the schema version {spec.SCHEMA_VERSION}, found {_describe(node)}")
    value = _scalar(node)
    if value > spec.SCHEMA_VERSION:
        raise ctx.err(node, "version", f"this file is written for schema version {node.value}; this wlgen reads "
                                       f"version {spec.SCHEMA_VERSION}: upgrade wlgen or write the file for version "
                                       f"{spec.SCHEMA_VERSION}")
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


def _physics(ctx: _Ctx, node, sv: "SectionValues", diameter: float, wheels) -> Physics:
    """The ``physics:`` section (its keys checked by the table, spec.PHYSICS), the defaults the table leaves to
    the geometry filled in: a box over the wheels' footprint (at least 0.75 of its width long, 0.4 diameters
    high), 200 kg per m^2 of it (at least 0.5 kg), wheels 5 % of that each, 0.3 diameters wide."""
    xs, ys = [w.x for w in wheels], [w.y for w in wheels]
    width = max(max(ys) - min(ys), 0.5 * diameter)
    derived = {"chassis_length": max(max(xs) - min(xs) + diameter, 0.75 * width), "chassis_width": width,
               "chassis_height": 0.4 * diameter, "wheel_width": 0.3 * diameter}
    val = {k: (derived[k] if k in derived and k in sv.defaults else sv[k]) for k, _ in sv.values}
    if "chassis_mass" in sv.defaults:
        val["chassis_mass"] = max(0.5, 200.0 * val["chassis_length"] * val["chassis_width"])
    if "wheel_mass" in sv.defaults:
        val["wheel_mass"] = 0.05 * val["chassis_mass"]
    if val["contact_softness"] < 2 * val["timestep"]:
        m = _mapping(ctx, node, "physics", spec.SECTIONS["physics"])
        key = "contact_softness" if "contact_softness" in m else "timestep"
        raise ctx.err(m[key], f"physics.{key}", f"expected physics.contact_softness at least twice physics.timestep "
                      f"for a stable contact ({2 * val['timestep']:g} s), found {val['contact_softness']:g} s")
    size = (val.pop("chassis_length"), val.pop("chassis_width"), val.pop("chassis_height"))
    return Physics(chassis_size=size, **val, defaults=sv.defaults)


def _skid(ctx: _Ctx, node, sv: "SectionValues", kind, wheels) -> float:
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
        raise ctx.err(m["track_factor"], "skid.track_factor",
                      f"the effective wheel offset {worst:g} m exceeds {MAX_LENGTH:g} m")
    return k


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
    return SKID, 0.0, [
        "the fixed axles sit at different x (" + ", ".join(f"{x:g}" for x in xs) + "): no single fixed-axle line, "
        "so the vehicle is classified skid steered and its steered wheels are held at zero"
    ]


def load_vehicle(path: str, label: Optional[str] = None) -> Vehicle:
    """Read and validate a vehicle file. ``label`` defaults to ``path`` (never made absolute)."""
    label = label or path
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise VehicleError(label, None, "", f"cannot read the file: {exc.strerror}") from None
    return parse_vehicle(data, label)


def effective_values(v) -> list:
    """Every limit and control value in force, defaults marked (the values the generated C uses)."""
    lim, ctl = v.limits, v.control

    def mark(group, key):
        return " (default)" if key in group.defaults else ""

    lo, hi = lim.steer
    ws = lim.wheel_speed
    return [
        "limits in force:",
        f"  steer: [{lo:.4f}, {hi:.4f}] rad ([{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg)"
        + mark(lim, "steer") + ("" if v.has_steering else ", unused: no steered wheels"),
        f"  steer_rate: {lim.steer_rate:g} rad/s" + mark(lim, "steer_rate"),
        (f"  wheel_speed: {ws:g} m/s (velocity commands scaled to it; position drives at it)" if ws is not None else
         f"  wheel_speed: {DEFAULT_WHEEL_SPEED:g} m/s (default; velocity commands scaled to it; position drives at it)"),
        f"  wheel_accel: {lim.wheel_accel:g} m/s^2" + mark(lim, "wheel_accel"),
        "control in force:",
        f"  steer_threshold: {ctl.steer_threshold:g} rad" + mark(ctl, "steer_threshold"),
        f"  command_timeout: {ctl.command_timeout:g} s" + mark(ctl, "command_timeout"),
        f"  velocity_limit: {ctl.velocity_limit}" + mark(ctl, "velocity_limit")
        + (" (a velocity command the steer limits do not admit is driven at the nearest admissible one)"
           if ctl.velocity_limit == "saturate" else " (a velocity command the steer limits do not admit is refused)"),
    ] + ([f"skid model: track_factor {v.track_factor:g} (kinematics and odometry use each wheel's y times "
          f"{v.track_factor:g})"] if v.track_factor != 1.0 else [])


def physics_values(v) -> list:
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
