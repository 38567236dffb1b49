"""The trace file of ``wlgen simulate --trace``: its writer (``write_tick``, one JSON object a line, one line a
tick) and its reader (``read_trace``, which ``wlgen plot --trace`` draws from), so the format is said once.

A tick holds ``t`` (s), ``state``, per wheel ``steer_cmd``, ``drive_cmd``, the world's own fields (the
kinematic world: ``steer``, ``wheel_speed``, ``pose``, the true pose; the physics world adds its own),
``speed_cmd``, the runtime's two estimates ``crude_pose`` and ``odometry``, and ``slip`` (and, for a vehicle
with an ``odometry:`` noise model, ``pose_cov``: the odometry's covariance, 3 x 3 rows).  The reader checks
the fields it knows (docs/plot.md says which), ignores the others, and thins a long trace.
"""

from __future__ import annotations

import json
import math
from typing import Any

from wlgen.frontend.commands import reject_constant

#: At most this many samples of a trace are drawn (longer traces are thinned evenly, state changes kept).
TRACE_POINTS = 1000
#: A trace's numbers are rounded to this many decimals (1 um, 1 urad, 1 us) before they are drawn, so a
#: simulation's last-digit noise (another CPU, compiler or libm) does not reach the picture.
TRACE_DECIMALS = 6


class TraceError(Exception):
    """A trace that cannot be read: ``str()`` is the one-line message (``PATH:LINE: what is wrong``)."""


# ---------------------------------------------------------------------------------------------------- writing


def write_tick(
    stream: Any,
    *,
    t: float,
    state: Any,
    steer_cmd: Any,
    drive_cmd: Any,
    world: Any,
    speed_cmd: Any,
    crude_pose: Any,
    odometry: Any,
    slip: Any,
    pose_cov: Any = None,
) -> None:
    """One tick as one line of the trace: the fields in this order, the world's (``world``, a dict) in the
    middle; ``pose_cov`` (the odometry's covariance, 3 x 3 rows) last, for a vehicle with an ``odometry:``
    section only."""
    stream.write(
        json.dumps(
            {
                "t": t,
                "state": state,
                "steer_cmd": steer_cmd,
                "drive_cmd": drive_cmd,
                **world,
                "speed_cmd": speed_cmd,
                "crude_pose": crude_pose,
                "odometry": odometry,
                "slip": slip,
                **({} if pose_cov is None else {"pose_cov": pose_cov}),
            }
        )
        + "\n"
    )


# ---------------------------------------------------------------------------------------------------- reading


class Trace:
    """A ``wlgen simulate --trace`` file, thinned to fewer than 2 * TRACE_POINTS ticks (the first, the last and
    every state change kept).

    Known fields are checked (time: a finite number, not decreasing; poses: 3 finite numbers; per-wheel
    fields: one finite number per wheel); other fields are ignored, except that any further field whose name
    ends in ``pose`` and holds 3 numbers is drawn as one more path (e.g. a physics engine's true pose).
    """

    WHEEL_FIELDS = ("steer_cmd", "steer", "speed_cmd", "wheel_speed", "drive_cmd")
    POSE_FIELDS = ("pose", "crude_pose", "odometry")

    def __init__(self) -> None:
        self.rows: list[dict] = []  # dicts of the fields we draw
        self.states: list[tuple] = []  # (t, state, pose) at each change
        self.count = 0
        self.stride = 1
        self.extra_poses: list[str] = []
        self.t_end = 0.0
        self.last: dict | None = None  # the last tick read


def _trace_error(path, lineno, msg):
    return TraceError(f"{path}:{lineno}: {msg}")


def _finite_list(val, n):
    return (
        isinstance(val, list)
        and len(val) == n
        and all(not isinstance(x, bool) and isinstance(x, (int, float)) and math.isfinite(x) for x in val)
    )


def _rounded(xs):
    return [round(float(x), TRACE_DECIMALS) + 0.0 for x in xs]  # + 0.0: no -0.0


def read_trace(path: str, n_wheels: int) -> Trace:
    """The trace at path of a vehicle of n_wheels wheels, checked, rounded and thinned; TraceError if not."""
    tr = Trace()
    try:
        fh = open(path, "rb")
    except OSError as exc:
        raise TraceError(f"{path}: cannot read the trace: {exc.strerror}") from None
    last_t = -math.inf
    last_state = None
    with fh:
        for lineno, raw in enumerate(fh, 1):
            if not raw.strip():
                continue
            try:
                obj = json.loads(raw.decode("utf-8"), parse_constant=reject_constant)
            except UnicodeDecodeError:
                raise _trace_error(path, lineno, "not UTF-8 text") from None
            except (ValueError, RecursionError) as exc:
                raise _trace_error(
                    path,
                    lineno,
                    f"not JSON ({str(exc).splitlines()[0][:80]}): "
                    "expected one JSON object a line, as `wlgen simulate --trace` writes",
                ) from None
            if not isinstance(obj, dict):
                raise _trace_error(path, lineno, "expected a JSON object (a tick of `wlgen simulate --trace`)")
            if "event" in obj and "pose" not in obj:
                raise _trace_error(
                    path,
                    lineno,
                    "an event line: this is `wlgen simulate`'s output, not its --trace "
                    "file (simulate ... --trace FILE)",
                )
            t = obj.get("t")
            if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t):
                raise _trace_error(path, lineno, "field 't' must be a finite number of seconds")
            if t < last_t:
                raise _trace_error(path, lineno, f"time t={t:g} s goes back (the line before had {last_t:g} s)")
            last_t = t
            row: dict[str, Any] = {"t": round(float(t), TRACE_DECIMALS)}
            for key in Trace.POSE_FIELDS:
                if key in obj:
                    if not _finite_list(obj[key], 3):
                        raise _trace_error(path, lineno, f"field {key!r} must be [x, y, heading]: 3 finite numbers")
                    row[key] = _rounded(obj[key])
            if "pose" not in row:
                raise _trace_error(path, lineno, "missing field 'pose' (the true pose [x, y, heading])")
            for key in Trace.WHEEL_FIELDS:
                if key in obj:
                    if not isinstance(obj[key], list) or len(obj[key]) != n_wheels:
                        found = len(obj[key]) if isinstance(obj[key], list) else "no list"
                        raise _trace_error(
                            path,
                            lineno,
                            f"field {key!r} must have one number per wheel ({n_wheels}), "
                            f"found {found}: is this a trace of another vehicle?",
                        )
                    if not _finite_list(obj[key], n_wheels):
                        raise _trace_error(path, lineno, f"field {key!r} must hold finite numbers")
                    row[key] = _rounded(obj[key])
            if "pose_cov" in obj:
                cov = obj["pose_cov"]
                if not (isinstance(cov, list) and len(cov) == 3 and all(_finite_list(r, 3) for r in cov)):
                    raise _trace_error(path, lineno, "field 'pose_cov' must be 3 rows of 3 finite numbers")
                row["pose_cov"] = [[float(f"{x:.6g}") + 0.0 for x in r] for r in cov]  # variances: 6 digits
            for key, val in obj.items():
                if key.endswith("pose") and key not in Trace.POSE_FIELDS and _finite_list(val, 3):
                    row[key] = _rounded(val)
                    if key not in tr.extra_poses:
                        tr.extra_poses.append(key)
            state = obj.get("state")
            if state is not None and not isinstance(state, str):
                raise _trace_error(path, lineno, "field 'state' must be a state name")
            changed = state is not None and state != last_state
            if changed:
                tr.states.append((row["t"], state, row["pose"]))
                last_state = state
            if tr.count % tr.stride == 0 or changed:
                tr.rows.append(row)
                if len(tr.rows) >= 2 * TRACE_POINTS:
                    tr.rows = tr.rows[::2]  # thin evenly; the stride doubles
                    tr.stride *= 2
            tr.count += 1
            tr.t_end = row["t"]
            tr.last = row
    if not tr.count:
        raise TraceError(f"{path}: the trace has no ticks (write one with `wlgen simulate VEHICLE --trace {path}`)")
    if tr.last is not None and tr.rows[-1] is not tr.last:
        tr.rows.append(tr.last)
    return tr
