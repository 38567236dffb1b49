"""The admissible ICR set S of a vehicle: the ICR offsets rho (from R, on the reference line) that every
steered wheel can follow within its own steer limits, as sorted merged closed intervals.

``admissible_intervals`` is the float arithmetic the C mirrors (the 2-arc planner and the velocity
saturation use S); ``admissible_set`` gives a vehicle's S with each end computed exactly and rounded
once, the constants ``generate`` emits and both backends use.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from wlgen import abi, exact

PI = math.pi
INF = math.inf
MAX_STEERED_WHEELS = abi.MAX_STEERED_WHEELS  # = model.MAX_WHEELS: every vehicle file accepted


def _float_end(i, dx, yw, lim):
    return yw + dx * (math.cos(lim) / math.sin(lim))


def admissible_intervals(
    wheels: Sequence[tuple[float, ...]], lo: float, hi: float, _end: Any = _float_end
) -> tuple[tuple[float, float], ...]:
    """S as sorted, merged closed intervals (a, b) of rho; a = -inf first, b = +inf last.

    wheels: steered wheels (dx, y) relative to R (dx = x_wheel - x_ref), or (dx, y, lo_i, hi_i) with the
    wheel's own steer limits; lo < 0 < hi are the common steer limits (of the wheels without their own).
    Wheels with dx == 0, or a range of pi or more, constrain nothing and are skipped.
    """
    rows = [(w[0], w[1], float(lo), float(hi)) if len(w) == 2 else (w[0], w[1], w[2], w[3]) for w in wheels]
    for _, _, wlo, whi in rows + [(0.0, 0.0, lo, hi)]:
        if not (math.isfinite(wlo) and math.isfinite(whi)):
            raise ValueError("steer limits must be finite")
        if not (wlo < 0.0 < whi):
            raise ValueError("steer limits must satisfy lo < 0 < hi")
    if len(rows) > MAX_STEERED_WHEELS:
        raise ValueError(f"at most {MAX_STEERED_WHEELS} steered wheels")
    ex_a = [0.0] * MAX_STEERED_WHEELS
    ex_b = [0.0] * MAX_STEERED_WHEELS
    n = 0
    for i, w in enumerate(rows):
        dx = float(w[0])
        yw = float(w[1])
        wlo, whi = float(w[2]), float(w[3])
        if not (math.isfinite(dx) and math.isfinite(yw)):
            raise ValueError("wheel positions must be finite")
        if whi - wlo >= PI or dx == 0.0:
            continue
        r_lo = _end(i, dx, yw, wlo)
        r_hi = _end(i, dx, yw, whi)
        ex_a[n] = min(r_lo, r_hi)
        ex_b[n] = max(r_lo, r_hi)
        n += 1
    _sort_pairs(ex_a, ex_b, n)
    out = []
    start = -INF
    i = 0
    while i < n:  # at most n outer + inner steps in total
        a = ex_a[i]
        b = ex_b[i]
        j = i + 1
        while j < n and ex_a[j] < b:  # open intervals: touching ones leave the point [b, b]
            if ex_b[j] > b:
                b = ex_b[j]
            j += 1
        out.append((start, a))
        start = b
        i = j
    out.append((start, INF))
    return tuple(out)


def _sort_pairs(keys, vals, n):
    """Insertion sort of keys[0:n] carrying vals along (n <= a fixed maximum)."""
    for i in range(1, n):
        k = keys[i]
        v = vals[i]
        j = i - 1
        while j >= 0 and keys[j] > k:
            keys[j + 1] = keys[j]
            vals[j + 1] = vals[j]
            j -= 1
        keys[j + 1] = k
        vals[j + 1] = v


def admissible_set(vehicle: Any) -> tuple[tuple[float, float], ...]:
    """The ICR offsets rho (from R, on the reference line) every steered wheel of a vehicle can follow.

    The same intervals as ``admissible_intervals`` (whose float arithmetic the C mirrors), but each
    wheel's ends y + dx cot(limit) computed exactly (``exact.cot_offset``) and rounded once: these are
    the constants ``generate`` emits, the same bytes on every machine."""

    lo, hi = vehicle.limits.steer
    steered = [w for w in vehicle.wheels if w.steered]
    wheels = [(w.x - vehicle.x_ref, w.y, *vehicle.steer_range(w)) for w in steered]  # each wheel its own range
    xr = exact.q(vehicle.x_ref)

    def ends(i, dx, yw, lim):  # dx, yw: the doubles, for the float version's signature; wheel i's exact values
        return exact.rnd(exact.cot_offset(steered[i].y, exact.q(steered[i].x) - xr, lim))

    return admissible_intervals(wheels, lo, hi, _end=ends)
