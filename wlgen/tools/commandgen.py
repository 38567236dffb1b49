"""The commands ``wlgen verify`` and the test suite send every vehicle: random commands of every kind it
supports (``random_commands``), the singular cases (``SINGULAR``, ``SINGULAR_FULLY``, the arcs about a
wheel's contact point of ``icr_on_wheel_commands``: together ``singular_commands``) and the arguments every
backend must refuse (``BAD_NUMBERS``).  Each command is a dict: an ``exec`` line, with ``"prev"`` (the previous
steer angles) on some.
"""

from __future__ import annotations

import math
from typing import Any

from wlgen.frontend.model import FULLY, Vehicle


def random_commands(v: Vehicle, rng: Any, count: int, bound: float = 10.0, prev_every: int = 0) -> list:
    """Random commands a user could send this vehicle, |inputs| <= bound, every kind it supports in turn.

    prev_every > 0: every prev_every-th command also carries "prev" (previous steer angles, random
    inside each steered wheel's own range).
    """
    kinds = ["arc", "arc_straight", "turn", "move", "velocity", "velocity_straight", "move_pose", "two_arc"]
    if v.kind == FULLY:
        kinds += ["crab", "velocity_crab"]
    cmds = []
    for i in range(count):
        k = kinds[i % len(kinds)]

        def u():
            return float(rng.uniform(-bound, bound))

        if k == "arc":
            c = {"cmd": "arc", "length": u(), "heading": u()}
        elif k == "arc_straight":
            c = {"cmd": "arc", "length": u(), "heading": 0.0}
        elif k == "turn":
            c = {"cmd": "turn", "heading": u()}
        elif k == "move":
            c = {"cmd": "move", "x": u(), "y": u()}
        elif k == "crab":
            c = {"cmd": "crab", "x": u(), "y": u()}
        elif k == "move_pose":
            c = {"cmd": "move", "x": u(), "y": u(), "heading": u()}
        elif k == "two_arc":
            c = {"cmd": "two_arc", "x": u(), "y": u(), "heading": u()}
        elif k == "velocity":
            c = {"cmd": "velocity", "v": u(), "w": u()}
        elif k == "velocity_straight":
            c = {"cmd": "velocity", "v": u(), "w": 0.0}
        else:
            c = {"cmd": "velocity", "v": u(), "w": u(), "crab": u()}
        if prev_every and i % prev_every == prev_every - 1:
            c["prev"] = [float(rng.uniform(*v.steer_range(w))) if w.steered else 0.0 for w in v.wheels]
        cmds.append(c)
    return cmds


#: The singular cases every vehicle is checked on (the kinds it does not support are refused identically).
SINGULAR = [
    {"cmd": "arc", "length": 2.0, "heading": 0.0},  # straight line: infinite radius
    {"cmd": "arc", "length": -2.0, "heading": 0.0},  # reversing
    {"cmd": "arc", "length": 0.0, "heading": 1.0},  # point turn
    {"cmd": "turn", "heading": -math.pi},
    {"cmd": "turn", "heading": 2 * math.pi},  # full circle: pose back at start
    {"cmd": "arc", "length": 1e-9, "heading": 1e-9},  # tiny
    {"cmd": "arc", "length": 1e5, "heading": 1e-3},  # huge radius
    {"cmd": "arc", "length": 1e5, "heading": 3.0},
    {"cmd": "move", "x": 1e-7, "y": 1e-7},
    {"cmd": "move", "x": 0.0, "y": 3.0},  # heading change exactly pi (the wrap)
    {"cmd": "move", "x": 0.0, "y": -3.0},
    {"cmd": "move", "x": -2.0, "y": 0.0},  # straight behind
    {"cmd": "move", "x": 5.0, "y": 1e-12},
    {"cmd": "move", "x": 1e4, "y": -1e4},
    {"cmd": "velocity", "v": 0.0, "w": 1.0},
    {"cmd": "velocity", "v": 1e-9, "w": 0.0},
    {"cmd": "velocity", "v": 0.0, "w": 0.0},
    # the 2-arc
    {"cmd": "two_arc", "x": 0.0, "y": 0.0, "heading": 1.0},  # pure heading change
    {"cmd": "two_arc", "x": 0.0, "y": 1.0, "heading": 0.0},  # parallel parking
    {"cmd": "two_arc", "x": 3.0, "y": 0.0, "heading": 0.0},  # straight ahead
    {"cmd": "two_arc", "x": -3.0, "y": 0.0, "heading": 0.0},  # straight behind
    {"cmd": "two_arc", "x": 0.0, "y": 2.0, "heading": 0.5},
    {"cmd": "two_arc", "x": 2.0, "y": 1.0, "heading": math.pi},  # heading +-pi
    {"cmd": "two_arc", "x": 2.0, "y": 1.0, "heading": -math.pi},
    {"cmd": "two_arc", "x": 1e-6, "y": 1e-6, "heading": 1e-6},
    {"cmd": "two_arc", "x": 1e3, "y": -1e3, "heading": 2.0},
    {"cmd": "velocity", "v": 100.0, "w": -50.0},
]
#: ... and the fully steered vehicles on these too (90 degree steering, the single arc at +-pi).
SINGULAR_FULLY = [
    {"cmd": "crab", "x": 0.0, "y": 1.0},
    {"cmd": "crab", "x": 0.0, "y": -1.0},
    {"cmd": "crab", "x": -1.0, "y": 1e-9},
    {"cmd": "move", "x": 1.0, "y": 1.0, "heading": math.pi},
    {"cmd": "move", "x": 1.0, "y": 1.0, "heading": -math.pi},
    {"cmd": "move", "x": 1.0, "y": -1.0, "heading": 3 * math.pi},
    {"cmd": "move", "x": 0.0, "y": 0.0, "heading": 1.0},
    {"cmd": "move", "x": 1.0, "y": 0.0, "heading": 1e-12},
    {"cmd": "velocity", "v": 1.0, "w": 0.0, "crab": math.pi / 2},
    {"cmd": "velocity", "v": 1.0, "w": 0.0, "crab": -math.pi},
]
#: Arguments every backend must refuse (invalid_command): NaN, infinities, beyond INPUT_MAX.
BAD_NUMBERS = (math.nan, math.inf, -math.inf, 1e300, 2e6)


def icr_on_wheel_commands(v: Vehicle) -> list:
    """Arcs and velocities whose ICR sits exactly on a wheel's contact point."""
    out = []
    for wh in v.wheels:
        if abs(wh.x - v.x_ref) < 1e-12:  # the wheel is on the reference line
            out.append({"cmd": "arc", "length": wh.y * 0.8, "heading": 0.8})
            out.append(
                {
                    "cmd": "velocity",
                    "v": wh.y * 0.5 if v.kind != FULLY else abs(wh.y) * 0.5,
                    "w": 0.5,
                    **({"crab": 0.0 if wh.y > 0 else math.pi} if v.kind == FULLY else {}),
                }
            )
    return out


def singular_commands(v: Vehicle) -> list:
    return SINGULAR + (SINGULAR_FULLY if v.kind == FULLY else []) + icr_on_wheel_commands(v)
