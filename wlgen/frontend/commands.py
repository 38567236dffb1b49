"""JSON Lines commands of ``wlgen exec``: parse, dispatch to a backend, format.

Both backends expose the same methods (``arc``, ``turn``, ``crab``, ``move``,
``two_arc``, ``velocity``, ``twist``, ``forward``); this module only checks the JSON shape, so every
numeric decision (finite, in range, supported) is the backend's own.
"""

from __future__ import annotations

import json
import math
from typing import Any, NoReturn

from wlgen.abi import MotionError

#: cmd -> (required fields, optional fields)
SCHEMA = {
    "arc": (("length", "heading"), ("prev_steer",)),
    "turn": (("heading",), ("prev_steer",)),
    "crab": (("x", "y"), ("prev_steer",)),
    "move": (("x", "y"), ("heading", "prev_steer")),
    "two_arc": (("x", "y", "heading"), ("prev_steer",)),
    "velocity": (("v", "w"), ("crab", "prev_steer")),
    "twist": (("vx", "vy", "wz"), ("prev_steer",)),
    "forward": (("steer", "drive"), ()),
}
#: Fields that hold one number per wheel (file order).
WHEEL_FIELDS = ("prev_steer", "steer", "drive")


def parse(line: str) -> tuple:
    """-> (cmd, {field: float}); raises MotionError('invalid_command')."""
    return check(load_json(line))


def check(obj: Any) -> tuple:
    """A decoded command object (from a JSON line, or built by the Python API) -> (cmd, {field: float})."""
    if not isinstance(obj, dict):
        raise MotionError("invalid_command", 'expected a JSON object with a "cmd" field')
    cmd = obj.get("cmd")
    if not isinstance(cmd, str) or cmd not in SCHEMA:
        raise MotionError("invalid_command", f"unknown cmd {cmd!r}; known: {', '.join(SCHEMA)}")
    required, optional = SCHEMA[cmd]
    args: dict[str, Any] = {}
    for key, val in obj.items():
        if key == "cmd":
            continue
        if key not in required and key not in optional:
            raise MotionError(
                "invalid_command", f"{cmd}: unknown field {key!r}; fields: {', '.join(required + optional)}"
            )
        if key in WHEEL_FIELDS:
            if not isinstance(val, list):
                raise MotionError("invalid_command", f"{cmd}: field {key!r} must be a list of numbers, one per wheel")
            args[key] = [_number(cmd, f"{key}[{i}]", x) for i, x in enumerate(val)]
            continue
        args[key] = _number(cmd, key, val)
    missing = [k for k in required if k not in args]
    if missing:
        raise MotionError("invalid_command", f"{cmd}: missing field(s) {', '.join(missing)}")
    return cmd, args


def _number(cmd, key, val) -> float:
    if isinstance(val, bool) or not isinstance(val, (int, float)):
        raise MotionError("invalid_command", f"{cmd}: field {key!r} must be a number")
    try:
        f = float(val)
    except OverflowError:
        raise MotionError("invalid_command", f"{cmd}: field {key!r} is out of range") from None
    if not math.isfinite(f):
        raise MotionError("invalid_command", f"{cmd}: field {key!r} must be finite")
    return f


def reject_constant(name: str) -> NoReturn:
    """json.loads's parse_constant: NaN, Infinity and -Infinity are not JSON numbers (the trace reader uses it too)."""
    raise ValueError(f"{name} is not a number")


def _no_duplicates(pairs):
    obj = {}
    for k, v in pairs:
        if k in obj:
            raise ValueError(f"field {k!r} given twice")
        obj[k] = v
    return obj


def load_json(line: str) -> Any:
    """One JSON value; NaN/Infinity literals, duplicate keys and absurd nesting are refused."""
    try:
        return json.loads(line, parse_constant=reject_constant, object_pairs_hook=_no_duplicates)
    except RecursionError:
        raise MotionError("invalid_command", "not JSON: nested too deeply") from None
    except ValueError as exc:
        raise MotionError("invalid_command", f"not JSON: {exc}") from None


def run(backend: Any, cmd: str, args: dict, prev: Any = None) -> dict:
    """One parsed command through a backend; prev (or args["prev_steer"]): the previous steer angles."""
    n = backend.vehicle.n
    for key in WHEEL_FIELDS:
        if key in args and len(args[key]) != n:
            names = ", ".join(w.name for w in backend.vehicle.wheels)
            raise MotionError(
                "invalid_command",
                f"{cmd}: {key} needs {n} entries (one per wheel in file order: {names}), found {len(args[key])}",
            )
    if "prev_steer" in args:
        prev = args["prev_steer"]
    if cmd == "forward":
        return backend.forward(args["steer"], args["drive"])
    if cmd == "velocity":
        return backend.velocity(args["v"], args["w"], args.get("crab", 0.0), prev=prev)
    if cmd == "twist":
        return backend.twist(args["vx"], args["vy"], args["wz"], prev=prev)
    if cmd == "arc":
        return backend.arc(args["length"], args["heading"], prev=prev)
    if cmd == "turn":
        return backend.turn(args["heading"], prev=prev)
    if cmd == "crab":
        return backend.crab(args["x"], args["y"], prev=prev)
    if cmd == "move":
        return backend.move(args["x"], args["y"], args.get("heading"), prev=prev)
    return backend.two_arc(args["x"], args["y"], args["heading"], prev=prev)


def decode_line(raw: str | bytes) -> str:
    """A line of standard input, read as bytes whatever the locale, as text; MotionError if not UTF-8."""
    if isinstance(raw, str):
        return raw
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MotionError("invalid_command", f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None


def execute(backend: Any, line: str | bytes) -> dict:
    """One input line (text, or bytes decoded as UTF-8) -> one result object (never raises for bad input)."""
    try:
        cmd, args = parse(decode_line(line))
        res = run(backend, cmd, args)
    except MotionError as exc:
        return {"ok": False, "error": exc.code, "message": exc.message}
    return {"ok": True, **res}


def dumps(result: dict) -> str:
    """One JSON line; never fails: a non-finite number (which no backend should produce) is reported as an error
    result rather than written as NaN, which is not JSON, or raised."""
    try:
        return json.dumps(result, separators=(",", ":"), allow_nan=False)
    except (ValueError, TypeError):
        return json.dumps(
            {
                "ok": False,
                "error": "no_solution",
                "message": "the result was not a finite number (a defect in wlgen: please report it)",
            },
            separators=(",", ":"),
        )
