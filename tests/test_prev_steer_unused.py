"""prev_steer on vehicles without steered wheels (diff2, skid6): not read by either backend (any value,
NaN included, gives the answer of prev_steer NULL); on vehicles with steered wheels a NaN or out-of-bound
prev_steer is still refused (invalid_command) by both."""

import math

import pytest

from conftest import backend
from wlgen.backends.motion import MotionError

BAD = [math.nan, math.inf, 101.0]


@pytest.mark.parametrize("name", ["skid6", "diff2"])
@pytest.mark.parametrize("kind", ["python", "c"])
def test_unsteered_vehicles_ignore_prev_steer(name, kind):
    b = backend(name, kind)
    n = b.vehicle.n
    for bad in BAD:
        prev = [bad] * n
        assert b.velocity(0.4, 0.3, prev=prev) == b.velocity(0.4, 0.3)
        assert b.arc(1.0, 0.5, prev=prev)["pose"] == b.arc(1.0, 0.5)["pose"]


@pytest.mark.parametrize("name", ["car4", "corner6"])
@pytest.mark.parametrize("kind", ["python", "c"])
def test_steered_vehicles_refuse_a_bad_prev_steer(name, kind):
    b = backend(name, kind)
    n = b.vehicle.n
    for bad in BAD:
        for i in range(n):
            prev = [0.1] * n
            prev[i] = bad
            with pytest.raises(MotionError) as exc:
                b.velocity(0.4, 0.3, prev=prev)
            assert exc.value.code == "invalid_command"
            with pytest.raises(MotionError):
                b.arc(1.0, 0.5, prev=prev)
