"""Property test (Hypothesis): random valid vehicles (1-6 axles, 1-4 wheels an axle, every steering mix) and
random commands through the Python and the C (double) backends.  Each result either passes the physical checks
(a rigid-body fit of the wheel motions, the limits) or is a documented error, the same error kind from both
backends; never an exception, never a non-finite number."""

import json
import math

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, assume, given, settings  # noqa: E402
from hypothesis import strategies as st

from wlgen.abi import ERRORS
from wlgen.backends.cbackend import CBackend
from wlgen.backends.motion import PythonBackend
from wlgen.frontend import commands
from wlgen.frontend.model import VehicleError, parse_vehicle
from wlgen.tools import physics

TOL = 1e-6


@st.composite
def vehicles(draw):
    xs = draw(st.lists(st.integers(-20, 20), min_size=1, max_size=6, unique=True))
    lines = ["name: prop", f"wheel_diameter: {draw(st.sampled_from([0.1, 0.2, 0.35]))}", "axles:"]
    for x in sorted(xs, reverse=True):
        ys = draw(st.lists(st.integers(-10, 10), min_size=1, max_size=4, unique=True))
        steered = "true" if draw(st.booleans()) else "false"
        lines.append(f"  - {{x: {x / 10:g}, steered: {steered}, wheels: [{', '.join(f'{y / 10:g}' for y in ys)}]}}")
    lo = draw(st.sampled_from([-0.5, -1.0, -1.5707963267948966, -2.5]))
    hi = draw(st.sampled_from([0.5, 1.0, 1.5707963267948966, 2.5]))
    lines.append(f"limits: {{steer: [{lo!r}, {hi!r}], wheel_speed: 1.0}}")
    return "\n".join(lines) + "\n"


finite = st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False)
heading = st.floats(-math.pi, math.pi, allow_nan=False)
command = st.one_of(
    st.builds(lambda v, w: {"cmd": "velocity", "v": v, "w": w}, finite, finite),
    st.builds(lambda v, w, c: {"cmd": "velocity", "v": v, "w": w, "crab": c}, finite, finite, heading),
    st.builds(lambda a, h: {"cmd": "arc", "length": a, "heading": h}, finite, heading),
    st.builds(lambda h: {"cmd": "turn", "heading": h}, heading),
    st.builds(lambda x, y: {"cmd": "crab", "x": x, "y": y}, finite, finite),
    st.builds(lambda x, y, h: {"cmd": "two_arc", "x": x, "y": y, "heading": h}, finite, finite, heading),
)


def _finite(x):
    if isinstance(x, dict):
        return all(_finite(y) for y in x.values())
    if isinstance(x, list):
        return all(_finite(y) for y in x)
    return not isinstance(x, float) or math.isfinite(x)


@settings(max_examples=50, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(vehicles(), st.lists(command, min_size=4, max_size=8))
def test_random_vehicles_and_commands_are_physical_or_a_documented_error_on_both_backends(text, cmds):
    try:
        v = parse_vehicle(text, "prop.yaml")
    except VehicleError as exc:
        assume("could not turn" not in str(exc))  # the one rule a random layout may break (no track)
        raise
    # a lone wheel cannot fix the heading (the file gets a warning saying so): a yaw is not observable in its motion
    assume(v.n >= 2)
    backends = [PythonBackend(v), CBackend(v, double=True)]
    for cmd in cmds:
        line = json.dumps(cmd)
        results = [commands.execute(b, line) for b in backends]
        for res in results:
            assert _finite(res), (text, line, res)
            json.loads(commands.dumps(res))
            if res["ok"]:
                problems = physics.check(v, cmd, res, TOL)
                assert not problems, (text, line, problems)
            else:
                assert res["error"] in ERRORS, res
        kinds = {("ok" if r["ok"] else r["error"]) for r in results}
        assert len(kinds) == 1, (text, line, results)
