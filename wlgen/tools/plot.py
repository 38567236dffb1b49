"""``wlgen plot``: pictures of a vehicle, of a planned move and of a ``wlgen simulate --trace`` run.

Three pictures, each drawn from the code the rest of wlgen runs (nothing here recomputes kinematics):

- the vehicle from above: body frame, axles, wheels at their size, steer limits as wedges, the reference
  (fixed-axle) line with the admissible ICR set of ``admissible.admissible_set`` on it, the reference point;
- a command (``--cmd``): the result of ``commands.execute`` on the Python backend, exactly what ``wlgen exec``
  prints, with the poses along each segment from the library's SE(2) ``exp`` and ``compose`` maps;
- a trace (``--trace``): the true pose against the runtime's two estimates, and per wheel the commanded and
  simulated steer angle and speed over time with the state changes marked.

matplotlib is imported only here and only when a picture is drawn (the ``plot`` extra: ``pip install
matplotlib``).  Every drawn element carries a ``gid`` (an ``id`` in the SVG) so tests and users can find it;
the gids are listed in docs/plot.md.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import re
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from typing import Any

from wlgen.abi import MotionError, icr_endpoints, tightest_radius
from wlgen.backends.motion import PythonBackend
from wlgen.codegen import kinematics
from wlgen.codegen.admissible import admissible_set
from wlgen.frontend import commands
from wlgen.frontend.model import FULLY, Vehicle, load_vehicle
from wlgen.tools import simulate
from wlgen.tools.trace import Trace, TraceError, read_trace

#: Exit statuses: a picture of a refused command is still written, and the status says it was refused.
EXIT_REFUSED = 1
EXIT_BAD_INPUT = 2
#: Samples along each segment of a move.
SEGMENT_SAMPLES = 64
FORMATS = ("png", "svg")

COLOR_BODY = "#4a6f8a"
COLOR_WHEEL = "#222222"
COLOR_STEER = "#f0a030"
COLOR_ICR = "#2a9d3a"
COLOR_EXCLUDED = "#d04040"
COLOR_PATH = "#1f5fbf"


class PlotError(Exception):
    """A picture that cannot be drawn: ``str()`` is the one-line message, ``status`` the exit status."""

    def __init__(self, message: str, status: int = EXIT_BAD_INPUT):
        super().__init__(message)
        self.status = status


# ---------------------------------------------------------------------------------------------------- matplotlib


def _matplotlib(show=None):
    """matplotlib with the parts of it drawn with (``.figure``, ``.gridspec``, ``.lines``, ``.patches``; with a
    window ``.pyplot``): the one place it is imported.  show False: on the Agg backend; True: a window backend
    (a PlotError if there is no display or no GUI toolkit); None: the backend as chosen already.  A PlotError
    saying what to install if matplotlib is absent."""
    try:
        import matplotlib
    except ImportError:
        raise PlotError(
            "matplotlib is not installed: python3 -m pip install matplotlib (or apt-get install python3-matplotlib)"
        ) from None
    if show:
        if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise PlotError(
                "--show needs a display (DISPLAY or WAYLAND_DISPLAY is not set): write a file with "
                "-o FILE.png or -o FILE.svg instead"
            )
        import matplotlib.pyplot as plt

        if plt.get_backend().lower() in ("agg", "svg", "pdf", "ps", "cairo", "template"):
            raise PlotError(
                f"--show: matplotlib has no window backend here (it chose {plt.get_backend()!r}): "
                "install a GUI toolkit (apt-get install python3-tk) or write a file with -o"
            )
    elif show is not None:
        matplotlib.use("Agg")
    import matplotlib.figure
    import matplotlib.gridspec
    import matplotlib.lines
    import matplotlib.patches

    return matplotlib


def new_figure(size: tuple[float, float], show: bool = False) -> Any:
    """A figure: a plain Figure (no global pyplot state) unless it is to be shown in a window."""
    mpl = _matplotlib(show)
    if show:
        return mpl.pyplot.figure(figsize=size)
    return mpl.figure.Figure(figsize=size)


def output_format(path: str) -> str:
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if ext not in FORMATS:
        raise PlotError(
            f"{path}: the picture's format comes from the extension: expected .png or .svg, "
            f"found {('.' + ext) if ext else 'none'}"
        )
    return ext


#: How pictures are written: fixed SVG ids (the hash salt) and text as text.
SAVE_RC = {"svg.hashsalt": "wlgen", "svg.fonttype": "none"}
#: No date and no matplotlib version in the file.
SVG_METADATA = {"Date": None, "Creator": None}


def save(fig: Any, path: str) -> None:
    """Write PNG or SVG by the extension; SVG reproducibly (fixed ids, no date, no version, text as text)."""
    mpl = _matplotlib()
    fmt = output_format(path)
    meta = dict(SVG_METADATA) if fmt == "svg" else {"Software": None}
    # No path simplification: matplotlib drops a vertex closer than 1/9 px to the line through its neighbours,
    # a choice the last digits of a simulation could flip (the traces thin themselves, by index and by exact
    # repeats). rcParams["path.simplify"] is read when a line is made, so each line is told here.
    for line in fig.findobj(mpl.lines.Line2D):
        line.get_path().should_simplify = False
    with mpl.rc_context(SAVE_RC):
        fig.savefig(path, format=fmt, metadata=meta, dpi=110, bbox_inches="tight")


# ---------------------------------------------------------------------------------------------------- geometry


def _transform(pose, pts):
    """Body-frame points -> world by pose (x, y, heading)."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return [(pose[0] + c * x - s * y, pose[1] + s * x + c * y) for x, y in pts]


def _rect(cx, cy, length, width, angle):
    """Corners of a rectangle centred at (cx, cy), long side along angle."""
    c, s = math.cos(angle), math.sin(angle)
    hl, hw = length / 2.0, width / 2.0
    return [(cx + c * a - s * b, cy + s * a + c * b) for a, b in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))]


class Shape:
    """A vehicle's drawing dimensions (m)."""

    def __init__(self, v):
        self.d = max(v.diameter_of(w) for w in v.wheels)  # the largest wheel's
        xs = [w.x for w in v.wheels]
        ys = [v.body_y(w) for w in v.wheels]
        self.track = max(ys) - min(ys)
        self.span = max(max(xs) - min(xs), self.track, self.d)
        self.width = min(0.4 * self.d, 0.25 * self.span)  # wheel width (the file has none)
        ext = max(0.6 * self.d, 0.15 * self.span)
        inset = self.width / 2.0 + 0.05 * self.track
        self.body = [
            (min(xs) - ext, min(ys) + inset),
            (max(xs) + ext, min(ys) + inset),
            (max(xs) + ext, max(ys) - inset),
            (min(xs) - ext, max(ys) - inset),
        ]
        if max(ys) - inset <= min(ys) + inset:  # one wheel line: a body of some width
            h = 0.1 * self.span
            self.body = [(min(xs) - ext, -h), (max(xs) + ext, -h), (max(xs) + ext, h), (min(xs) - ext, h)]
        self.xmin, self.xmax = min(xs) - ext - self.d, max(xs) + ext + self.d
        self.ymin, self.ymax = min(ys) - self.d, max(ys) + self.d
        self.size = max(self.xmax - self.xmin, self.ymax - self.ymin)


def _contact(v, w, a):
    """Where wheel w touches the ground at steer angle a (body frame): its position, or D from its steering axis
    along its axle for a steer_offset D."""
    return w.x - float(w.offset) * math.sin(a), v.body_y(w) + float(w.offset) * math.cos(a)


def _outline(ax, v, shape, pose, steer, gid, *, color=COLOR_BODY, alpha=0.35, lw=1.0, label=None):
    """The vehicle at a pose: body polygon (gid) and wheels at their steer angles (gid_wheel_i)."""
    Polygon = _matplotlib().patches.Polygon
    ax.add_patch(
        Polygon(_transform(pose, shape.body), closed=True, fc=color, ec=color, alpha=alpha, lw=lw, gid=gid, label=label)
    )
    for i, w in enumerate(v.wheels):
        a = steer[i] if steer else 0.0
        cx, cy = _contact(v, w, a)
        corners = _transform(pose, _rect(cx, cy, v.diameter_of(w), shape.width, a))
        ax.add_patch(
            Polygon(
                corners,
                closed=True,
                fc=COLOR_WHEEL,
                ec=COLOR_WHEEL,
                alpha=min(1.0, alpha + 0.4),
                lw=0.5,
                gid=f"{gid}_wheel_{i}",
            )
        )


def _fmt_list(xs, digits=3):
    return "[" + ", ".join(f"{x + 0.0:.{digits}f}" for x in xs) + "]"  # + 0.0: no "-0.000"


# ---------------------------------------------------------------------------------------------------- the vehicle


def _view(shape, v, intervals):
    """(xlo, xhi, ylo, yhi) of the vehicle picture: the vehicle, and the ICR set's ends when near enough."""
    xlo, xhi, ylo, yhi = shape.xmin, shape.xmax, shape.ymin, shape.ymax
    reach = 4.0 * shape.size
    for e in icr_endpoints(intervals):
        if abs(e) <= reach:
            ylo, yhi = min(ylo, e - 0.15 * shape.size), max(yhi, e + 0.15 * shape.size)
    m = 0.08 * max(xhi - xlo, yhi - ylo)
    xlo, xhi, ylo, yhi = xlo - m, xhi + m, ylo - m, yhi + m
    # Widen the narrower side so the picture is between 0.8:1 and 1.6:1 (no thin strip).
    dx, dy = xhi - xlo, yhi - ylo
    if dx < 0.8 * dy:
        xlo, xhi = xlo - (0.8 * dy - dx) / 2, xhi + (0.8 * dy - dx) / 2
    elif dx > 1.6 * dy:
        ylo, yhi = ylo - (dx / 1.6 - dy) / 2, yhi + (dx / 1.6 - dy) / 2
    return xlo, xhi, ylo, yhi


def draw_vehicle(ax: Any, v: Vehicle, *, title: bool = True) -> int:
    """The vehicle from above; returns the number of drawn wheels (for the caller's checks)."""
    patches = _matplotlib().patches
    shape = Shape(v)
    intervals = admissible_set(v)
    xlo, xhi, ylo, yhi = _view(shape, v, intervals)
    ax.set_xlim(xlo, xhi)
    ax.set_ylim(ylo, yhi)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_xlabel("x (m, forward)")
    ax.set_ylabel("y (m, left)")

    ax.add_patch(patches.Polygon(shape.body, closed=True, fc=COLOR_BODY, ec=COLOR_BODY, alpha=0.18, gid="body"))
    # Body frame at the origin.
    a = 0.25 * shape.span
    _arrow(ax, 0.0, 0.0, a, 0.0, "k", "axis_x", width=1.2)
    _arrow(ax, 0.0, 0.0, 0.0, a, "k", "axis_y", width=1.2)
    ax.text(a, -0.04 * shape.span, "x", ha="center", va="top", fontsize=8)
    ax.text(-0.04 * shape.span, a, "y", ha="right", va="center", fontsize=8)
    ax.plot([0], [0], marker="o", ms=3, color="k", gid="origin")
    # Reference (fixed-axle) line and point R.
    fixed_x = {a.x for a in v.axles if not a.steered}
    line_name = "fixed-axle line" if v.kind != FULLY and fixed_x == {v.x_ref} else "reference line"
    ax.plot(
        [v.x_ref, v.x_ref],
        [ylo, yhi],
        ls="--",
        lw=0.8,
        color="0.35",
        gid="refline",
        label=f"{line_name} x = {v.x_ref:g} m",
    )
    # The admissible ICR set on it (rho: offset from R along y).
    drawn = False
    for k, (lo, hi) in enumerate(intervals):
        y0, y1 = max(lo, ylo), min(hi, yhi)
        if y0 > y1:
            continue
        lab = None if drawn else "admissible ICRs (steer limits)"
        if y0 == y1:
            ax.plot([v.x_ref], [y0], marker="o", ms=6, color=COLOR_ICR, gid=f"icr_set_{k}", label=lab)
        else:
            ax.plot(
                [v.x_ref, v.x_ref],
                [y0, y1],
                lw=5,
                color=COLOR_ICR,
                alpha=0.55,
                solid_capstyle="butt",
                gid=f"icr_set_{k}",
                label=lab,
            )
        drawn = True
    gaps = [(b, c) for (_, b), (c, _) in zip(intervals, intervals[1:])]
    for k, (b, c) in enumerate(gaps):
        y0, y1 = max(b, ylo), min(c, yhi)
        if y0 < y1:
            ax.plot(
                [v.x_ref, v.x_ref],
                [y0, y1],
                lw=1.5,
                color=COLOR_EXCLUDED,
                alpha=0.8,
                gid=f"icr_gap_{k}",
                label="ICRs the steer limits exclude" if k == 0 else None,
            )
    for e in icr_endpoints(intervals):
        if ylo <= e <= yhi:
            ax.annotate(
                f"{e:+.3f} m",
                xy=(v.x_ref, e),
                xytext=(6, 0),
                textcoords="offset points",
                fontsize=7,
                va="center",
                color=COLOR_ICR,
            )
    ax.plot(
        [v.x_ref],
        [0.0],
        marker="D",
        ms=6,
        color="#c03090",
        ls="none",
        gid="refpoint",
        label=f"reference point R ({v.x_ref:g}, 0)",
    )
    # Axles.
    for k, ax_ in enumerate(v.axles):
        ys = [v.body_y(v.wheels[i]) for i in ax_.wheels]
        ax.plot(
            [ax_.x, ax_.x],
            [min(ys), max(ys)],
            lw=2 if not ax_.steered else 1.2,
            ls="-" if not ax_.steered else ":",
            color="0.25",
            gid=f"axle_{k}",
        )
    # Wheels, steer limits, labels.
    spacing = [math.hypot(a.x - b.x, v.body_y(a) - v.body_y(b)) for a in v.wheels for b in v.wheels if a is not b]
    r = max(0.8 * shape.d, 0.08 * shape.span)
    if spacing:
        r = min(r, 0.45 * min(spacing))
    for w in v.wheels:
        if w.steered:
            lo, hi = v.steer_range(w)  # each wheel its own range
            for gid, off in ((f"steerlim_{w.index}", 0.0), (f"steerlim_{w.index}_rev", 180.0)):
                ax.add_patch(
                    patches.Wedge(
                        (w.x, v.body_y(w)),
                        r,
                        math.degrees(lo) + off,
                        math.degrees(hi) + off,
                        fc=COLOR_STEER,
                        ec=COLOR_STEER,
                        alpha=0.3 if off == 0.0 else 0.15,
                        lw=0.5,
                        gid=gid,
                        label="steer limits" if (w.index == _first_steered(v) and off == 0.0) else None,
                    )
                )
        ax.add_patch(
            patches.Polygon(
                _rect(w.x, v.body_y(w), v.diameter_of(w), shape.width, 0.0),
                closed=True,
                fc=COLOR_WHEEL,
                ec=COLOR_WHEEL,
                alpha=0.9 if w.steered or not w.steerable else 0.5,
                gid=f"wheel_{w.index}",
            )
        )
        side = 1.0 if v.body_y(w) >= 0 else -1.0
        note = "" if w.steered else (" (held at 0)" if w.steerable else "")
        ax.text(
            w.x,
            v.body_y(w) + side * (shape.width / 2 + 0.06 * shape.span),
            f"{w.index} {w.name}{note}",
            ha="center",
            va="bottom" if side > 0 else "top",
            fontsize=8,
            gid=f"label_{w.index}",
        )
    if title:
        ax.set_title(vehicle_title(v), fontsize=10)
    if v.warnings:  # what `wlgen info` warns about, under the picture
        ax.text(
            0.0,
            -0.14,
            _wrap_text("warning: " + "; ".join(v.warnings), 110),
            transform=ax.transAxes,
            fontsize=7,
            va="top",
            color="#b05000",
            gid="warnings",
        )
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.9)
    return len(v.wheels)


def _first_steered(v):
    return next((w.index for w in v.wheels if w.steered), None)


def vehicle_title(v: Vehicle) -> str:
    r = tightest_radius(admissible_set(v))
    turn = (
        "point turn about R"
        if r == 0.0
        else (f"tightest radius {r:.3f} m" if math.isfinite(r) else "straight lines only")
    )
    lo, hi = v.limits.steer
    steer = f"steer [{lo:g}, {hi:g}] rad" if v.has_steering else "no steering"
    if v.own_ranges:
        steer = "steer ranges per wheel"
    diam = "diameters per wheel" if v.own_diameters else f"{v.wheel_diameter:g} m"
    return f"{v.name}: {v.kind} ({v.source})\n{v.n} wheels of {diam}, {steer}, {turn}"


def plot_vehicle(v: Vehicle, show: bool = False) -> Any:
    fig = new_figure((9.0, 6.5), show)
    ax = fig.add_subplot(1, 1, 1)
    draw_vehicle(ax, v)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------------------- a command


def _se2(backend):
    """exp and compose: the library maps every backend uses."""

    def exp(tw):
        (p,) = kinematics.evaluate(backend.lib["exp"], list(tw))
        return p

    def compose(a, b):
        (p,) = kinematics.evaluate(backend.lib["compose"], list(a), list(b))
        return p

    return exp, compose


def run_command(v: Vehicle, line: str) -> Any:
    """(backend, result, cmd, args, text) of one exec command on the Python backend: the result as ``wlgen exec``
    computes it, the command's name and arguments (None and {} when it does not parse) and the line as text."""
    backend = PythonBackend(v)
    res = commands.execute(backend, line)  # text, or bytes as read from standard input
    text = line if isinstance(line, str) else line.decode("utf-8", "replace")
    try:
        cmd, args = commands.parse(commands.decode_line(line))
    except MotionError:
        cmd, args = None, {}
    return backend, res, cmd, args, text


def _summary(cmd, args, line):
    if cmd is None:
        text = line.strip()
        return text if len(text) <= 60 else text[:57] + "..."
    parts = [
        f"{k}={_fmt_list(args[k]) if isinstance(args[k], list) else format(args[k], 'g')}"
        for k in args
        if k != "prev_steer"
    ]
    return f"{cmd} " + ", ".join(parts)


def _wrap_text(text, width=90):
    words, lines, cur = text.split(), [], ""
    for w in words:
        if cur and len(cur) + 1 + len(w) > width:
            lines.append(cur)
            cur = w
        else:
            cur = f"{cur} {w}" if cur else w
    if cur:
        lines.append(cur)
    return "\n".join(lines)


def plot_command(v: Vehicle, line: str, show: bool = False) -> Any:
    """-> (figure, result, status): the picture, the exec result, and 0 drawn, EXIT_REFUSED the vehicle refused
    the command, EXIT_BAD_INPUT not a command."""
    backend, res, cmd, args, text = run_command(v, line)
    what = _summary(cmd, args, text)
    if not res["ok"]:
        fig = new_figure((9.0, 6.5), show)
        ax = fig.add_subplot(1, 1, 1)
        draw_vehicle(ax, v, title=False)
        ax.set_title(
            _wrap_text(f"{v.name}: {what}: {res['error']}: {res['message']}"),
            fontsize=9,
            color="#b00000",
            gid="error_title",
        )
        fig.tight_layout()
        return fig, res, (EXIT_BAD_INPUT if res["error"] == "invalid_command" else EXIT_REFUSED)
    if "segments" in res:
        fig = _plot_segments(v, backend, res, cmd, args, what, show)
    elif cmd == "forward":
        fig = _plot_forward(v, backend, res, args, what, show)
    else:
        fig = _plot_velocity(v, backend, res, args, what, show)
    return fig, res, 0


def _motion_axes(fig):
    ax = fig.add_subplot(1, 1, 1)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_xlabel("x (m, start frame)")
    ax.set_ylabel("y (m, start frame)")
    return ax


def _pose_cov_ellipses(ax, rows, count=6):
    """The odometry's 2-sigma position ellipse (from the trace's ``pose_cov``: a vehicle with an ``odometry:``
    noise model) at ``count`` ticks spread over the run and at its end, around the odometry pose."""
    had = [r for r in rows if "pose_cov" in r and "odometry" in r]
    if not had:
        return
    Ellipse = _matplotlib().patches.Ellipse
    picks = [had[round(k * (len(had) - 1) / count)] for k in range(1, count)] + [had[-1]]
    for k, r in enumerate(picks):
        (a, b, _), (_, d, _), _ = r["pose_cov"]
        c = r["pose_cov"][0][1]
        # the 2 x 2 position block's eigenvalues and the major axis's angle
        mean, half = (a + d) / 2, math.hypot((a - d) / 2, c)
        big, small = max(mean + half, 0.0), max(mean - half, 0.0)
        angle = math.degrees(0.5 * math.atan2(2 * c, a - d))
        end = k == len(picks) - 1
        ax.add_patch(
            Ellipse(
                (r["odometry"][0], r["odometry"][1]),
                4 * math.sqrt(big),
                4 * math.sqrt(small),
                angle=angle,
                fill=False,
                lw=1.0,
                ls="-",
                color="#1f5fbf",
                alpha=0.9 if end else 0.5,
                gid="odometry_cov_end" if end else f"odometry_cov_{k}",
                label="odometry 2-sigma (pose_cov)" if end else None,
            )
        )


def _fit_view(ax, pts, shape):
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    m = 0.6 * shape.size
    xlo, xhi, ylo, yhi = min(xs) - m, max(xs) + m, min(ys) - m, max(ys) + m
    ax.set_xlim(xlo, xhi)
    ax.set_ylim(ylo, yhi)


def _near(pts, extra, shape):
    """The points of extra (ICRs) close enough to pts to be drawn inside the view without shrinking it too far."""
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    reach = max(max(xs) - min(xs), max(ys) - min(ys), shape.size)
    return [
        c for c in extra if min(xs) - reach <= c[0] <= max(xs) + reach and min(ys) - reach <= c[1] <= max(ys) + reach
    ]


def _wheel_colors(n):
    cmap = _matplotlib().colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


def _plot_segments(v, backend, res, cmd, args, what, show):
    """A position move: paths, outlines at start, boundaries and goal, each arc's ICR, a legend of segments."""
    Line2D = _matplotlib().lines.Line2D
    exp, compose = _se2(backend)
    shape = Shape(v)
    fig = new_figure((8.5, 7.0), show)
    ax = _motion_axes(fig)
    drive = [s for s in res["segments"] if s["mode"] != "STEERING_IN_PLACE"]
    pose = [0.0, 0.0, 0.0]
    poses = [pose]
    origin, wheels = [(0.0, 0.0)], [[_contact(v, w, 0.0)] for w in v.wheels]
    icrs = []
    for seg in drive:
        tw = seg["twist"]
        at = [_contact(v, w, a) for w, a in zip(v.wheels, seg["steer"])]  # where each wheel touches in this segment
        for k in range(0 if v.has_offsets else 1, SEGMENT_SAMPLES + 1):
            p = compose(pose, exp([t * k / SEGMENT_SAMPLES for t in tw]))
            if k:
                origin.append((p[0], p[1]))
            for i, pt in enumerate(_transform(p, at)):
                wheels[i].append(pt)
        icrs.append(None if seg["icr"] is None else _transform(pose, [tuple(seg["icr"])])[0])
        pose = compose(pose, exp(tw))
        poses.append(pose)
    colors = _wheel_colors(v.n)
    handles = []
    for i, pts in enumerate(wheels):
        ax.plot([p[0] for p in pts], [p[1] for p in pts], lw=0.9, color=colors[i], alpha=0.8, gid=f"path_wheel_{i}")
    handles.append(Line2D([], [], lw=0.9, color="0.4", label="wheel contact points (one colour each)"))
    (h,) = ax.plot(
        [p[0] for p in origin], [p[1] for p in origin], lw=2.0, color=COLOR_PATH, gid="path_origin", label="origin"
    )
    handles.append(h)
    for k, p in enumerate(poses):
        steer = drive[min(k, len(drive) - 1)]["steer"] if drive else None
        last = k == len(poses) - 1
        _outline(
            ax,
            v,
            shape,
            p,
            steer,
            f"outline_{k}",
            alpha=0.15 if 0 < k < len(poses) - 1 else 0.3,
            color="#2f7f2f" if last and k > 0 else COLOR_BODY,
        )
    for k, c in enumerate(icrs):
        if c is None:
            continue
        (h,) = ax.plot(
            [c[0]],
            [c[1]],
            marker="x",
            ms=8,
            mew=2,
            color=COLOR_ICR,
            ls="none",
            gid=f"icr_{k}",
            label="ICR of each arc" if k == next(j for j, x in enumerate(icrs) if x is not None) else None,
        )
        if h.get_label() and not h.get_label().startswith("_"):
            handles.append(h)
        for p in (poses[k], poses[k + 1]):
            ax.plot([c[0], p[0]], [c[1], p[1]], ls=":", lw=0.7, color=COLOR_ICR, gid=f"icr_{k}_radius")
        ax.annotate(
            f"ICR {k + 1}",
            xy=c,
            xytext=(5, 5),
            textcoords="offset points",
            fontsize=7,
            color=COLOR_ICR,
            annotation_clip=True,
        )
    # The goal the command asked for (independent of the plan), where it names one.
    if cmd in ("move", "two_arc", "crab") and "x" in args:
        (h,) = ax.plot(
            [args["x"]], [args["y"]], marker="*", ms=12, color="#e03030", ls="none", gid="goal", label="goal asked"
        )
        handles.append(h)
        if "heading" in args:
            g = 0.25 * shape.span
            _arrow(
                ax,
                args["x"],
                args["y"],
                g * math.cos(args["heading"]),
                g * math.sin(args["heading"]),
                "#e03030",
                "goal_heading",
                width=1.2,
            )
    for k, seg in enumerate(drive):
        c = icrs[k]
        at = "" if c is None else f", ICR ({c[0]:.3f}, {c[1]:.3f}) m"
        handles.append(
            Line2D(
                [],
                [],
                ls="none",
                label=(
                    f"{k + 1}: {seg['mode']}, length {seg['length']:.3f} m, heading {seg['heading']:+.3f} rad{at}\n"
                    f"    steer {_fmt_list(seg['steer'])} rad"
                ),
            )
        )
    tail = f"pose ({res['pose'][0]:.3f} m, {res['pose'][1]:.3f} m, {res['pose'][2]:+.3f} rad)"
    if "cost" in res:
        tail += f", cost {res['cost']:.3f} m"
    handles.append(Line2D([], [], ls="none", label=tail))
    allpts = origin + [p for ws in wheels for p in ws]
    if "x" in args and cmd in ("move", "two_arc", "crab"):
        allpts.append((args["x"], args["y"]))
    allpts += _near(allpts, [c for c in icrs if c is not None], shape)
    _fit_view(ax, allpts, shape)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.9)
    n = len(drive)
    ax.set_title(
        f"{v.name} ({v.kind}): {what}\n{n} segment{'s' if n != 1 else ''}" + ("" if n else ": no motion"), fontsize=9
    )
    fig.tight_layout()
    return fig


def _arrow(ax, x, y, dx, dy, color, gid, label=None, width=1.5):
    """An arrow from (x, y) by (dx, dy) in data units; ``ends`` on the patch holds the two points."""
    arrow = _matplotlib().patches.FancyArrowPatch(
        (x, y),
        (x + dx, y + dy),
        arrowstyle="-|>",
        mutation_scale=10,
        color=color,
        lw=width,
        shrinkA=0,
        shrinkB=0,
        gid=gid,
    )
    arrow.ends = ((x, y), (x + dx, y + dy))
    ax.add_patch(arrow)
    if label:
        ax.plot([], [], color=color, lw=width, label=label)


def _twist_path(ax, v, backend, shape, twist, horizon, gid_prefix):
    """The poses exp(t twist) for t in [0, horizon] (a velocity held): origin and wheel paths."""
    exp, compose = _se2(backend)
    ps = [exp([c * horizon * k / SEGMENT_SAMPLES for c in twist]) for k in range(SEGMENT_SAMPLES + 1)]
    ax.plot(
        [p[0] for p in ps],
        [p[1] for p in ps],
        lw=2.0,
        color=COLOR_PATH,
        gid=f"{gid_prefix}_origin",
        label=f"origin over {horizon:.3g} s",
    )
    colors = _wheel_colors(v.n)
    pts = [(p[0], p[1]) for p in ps]
    for i, w in enumerate(v.wheels):
        wp = [_transform(p, [(w.x, v.body_y(w))])[0] for p in ps]
        ax.plot(
            [q[0] for q in wp], [q[1] for q in wp], lw=0.8, color=colors[i], alpha=0.7, gid=f"{gid_prefix}_wheel_{i}"
        )
        pts += wp
    return ps[-1], pts


def _icr_of(twist):
    vx, vy, w = twist
    return None if w == 0.0 else (-vy / w, vx / w)


def _horizon(twist, shape):
    """A time to hold a twist for the picture: about two vehicle sizes of travel or a quarter turn."""
    speed = math.hypot(twist[0], twist[1])
    t = math.inf
    if speed > 0:
        t = 2.0 * shape.size / speed
    if twist[2] != 0:
        t = min(t, (math.pi / 2) / abs(twist[2]))
    return 1.0 if not math.isfinite(t) else t


def _plot_velocity(v, backend, res, args, what, show):
    """A velocity command: the wheels at their angles, each wheel's speed as an arrow, the twist's ICR and path."""
    shape = Shape(v)
    fig = new_figure((8.5, 7.0), show)
    ax = _motion_axes(fig)
    twist = res["twist"]
    _outline(ax, v, shape, [0.0, 0.0, 0.0], res["steer"], "outline_0", alpha=0.3)
    top = max(abs(s) for s in res["speed"]) or 1.0
    k = 0.5 * shape.size / top  # s: arrow length per m/s
    for i, w in enumerate(v.wheels):
        s = res["steer"][i]
        _arrow(
            ax,
            w.x,
            v.body_y(w),
            k * res["speed"][i] * math.cos(s),
            k * res["speed"][i] * math.sin(s),
            "#c05000",
            f"wheelvec_{i}",
            label="wheel velocity (steer, speed)" if i == 0 else None,
        )
        ax.annotate(
            f"{i} {w.name}: {res['speed'][i]:+.3f} m/s",
            xy=(w.x, v.body_y(w)),
            xytext=(4, -10),
            textcoords="offset points",
            fontsize=7,
        )
    end, pts = (None, [(0.0, 0.0)])
    if any(twist):
        end, pts = _twist_path(ax, v, backend, shape, twist, _horizon(twist, shape), "path")
        _outline(ax, v, shape, end, res["steer"], "outline_1", alpha=0.12)
    c = _icr_of(twist)
    if c is not None and abs(c[0]) + abs(c[1]) < 50 * shape.size:
        ax.plot([c[0]], [c[1]], marker="x", ms=9, mew=2, color=COLOR_ICR, ls="none", gid="icr_0", label="ICR")
        pts.append(c)
    pts += [(w.x, v.body_y(w)) for w in v.wheels]
    _fit_view(ax, pts, shape)
    ax.plot(
        [],
        [],
        ls="none",
        label=f"twist ({twist[0] + 0.0:.4g} m/s, {twist[1] + 0.0:.4g} m/s, {twist[2] + 0.0:.4g} rad/s)",
    )
    ax.plot([], [], ls="none", label=f"steer {_fmt_list(res['steer'])} rad")
    ax.plot(
        [],
        [],
        ls="none",
        label=f"speed scale {res['scale']:.4g}" + (", limited by the steer limits" if res["limited"] else ""),
    )
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.9)
    ax.set_title(
        f"{v.name} ({v.kind}): {what}"
        + ("\nlimited: the nearest velocity the steer limits admit" if res["limited"] else ""),
        fontsize=9,
    )
    fig.tight_layout()
    return fig


def _plot_forward(v, backend, res, args, what, show):
    """Forward kinematics: each wheel's measured motion, the fitted rigid motion at it, the fitted twist's path."""
    shape = Shape(v)
    fig = new_figure((8.5, 7.0), show)
    ax = _motion_axes(fig)
    steer, drive = args["steer"], args["drive"]
    tw = res["twist"]
    _outline(ax, v, shape, [0.0, 0.0, 0.0], steer, "outline_0", alpha=0.3)
    top = max([abs(d) for d in drive] + [1e-12])
    k = 0.5 * shape.size / top
    for i, w in enumerate(v.wheels):
        _arrow(
            ax,
            w.x,
            v.body_y(w),
            k * drive[i] * math.cos(steer[i]),
            k * drive[i] * math.sin(steer[i]),
            "#c05000",
            f"wheelvec_{i}",
            label="measured wheel motion" if i == 0 else None,
        )
        fx, fy = tw[0] - tw[2] * w.y, tw[1] + tw[2] * w.x
        _arrow(
            ax,
            w.x,
            v.body_y(w),
            k * fx,
            k * fy,
            "#2050c0",
            f"fitvec_{i}",
            label="fitted rigid motion" if i == 0 else None,
            width=1.0,
        )
        ax.annotate(
            f"{i} {w.name}: residual {res['residual'][i]:.3g} m",
            xy=(w.x, v.body_y(w)),
            xytext=(4, -10),
            textcoords="offset points",
            fontsize=7,
        )
    pts = [(0.0, 0.0)] + [(w.x, v.body_y(w)) for w in v.wheels]
    if any(tw):
        end, more = _twist_path(ax, v, backend, shape, tw, 1.0, "path")
        pts += more
        _outline(ax, v, shape, res["pose"], steer, "outline_1", alpha=0.15, color="#2f7f2f")
    c = _icr_of(tw)
    if c is not None and abs(c[0]) + abs(c[1]) < 50 * shape.size:
        ax.plot([c[0]], [c[1]], marker="x", ms=9, mew=2, color=COLOR_ICR, ls="none", gid="icr_0", label="ICR")
        pts.append(c)
    _fit_view(ax, pts, shape)
    ax.plot([], [], ls="none", label=f"twist ({tw[0] + 0.0:.4g} m, {tw[1] + 0.0:.4g} m, {tw[2] + 0.0:.4g} rad)")
    ax.plot([], [], ls="none", label=f"pose ({res['pose'][0]:.4g} m, {res['pose'][1]:.4g} m, {res['pose'][2]:.4g} rad)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.9)
    ax.set_title(f"{v.name} ({v.kind}): forward kinematics\n{what}", fontsize=9)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------------------- a trace


def _without_repeats(points, same=lambda a, b: a == b):
    """The points less the inner ones of each run of equal points (a run's first and last kept): a held value
    draws as one segment, whatever the number of ticks it was held for."""
    n = len(points)
    return [
        p
        for j, p in enumerate(points)
        if j == 0 or j == n - 1 or not (same(points[j - 1], p) and same(p, points[j + 1]))
    ]


def plot_trace(v: Vehicle, path: str, show: bool = False) -> Any:
    GridSpec = _matplotlib().gridspec.GridSpec
    try:
        tr = read_trace(path, v.n)
    except TraceError as exc:
        raise PlotError(str(exc)) from None
    shape = Shape(v)
    n = v.n
    height = min(3.0 + 1.25 * n, 30.0)
    fig = new_figure((13.0, height), show)
    gs = GridSpec(n, 3, figure=fig, width_ratios=(1.6, 1.0, 1.0))
    ax = fig.add_subplot(gs[:, 0])
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_xlabel("x (m, start frame)")
    ax.set_ylabel("y (m, start frame)")
    rows = tr.rows
    ts = [r["t"] for r in rows]
    pts = []
    styles = {
        "pose": ("true pose (simulated world)", "-", 2.2, "k"),
        "crude_pose": ("crude estimate (segment geometry, booked at each segment's end)", ":", 0.8, "#d07000"),
        "odometry": ("wheel odometry (least squares)", ":", 1.6, "#1f5fbf"),
    }
    for key in list(Trace.POSE_FIELDS) + tr.extra_poses:
        series = [r[key] for r in rows if key in r]
        if not series:
            continue
        label, ls, lw, color = styles.get(key, (key, "-.", 1.2, None))
        gid = {"pose": "trace_true", "crude_pose": "trace_crude", "odometry": "trace_odometry"}.get(key, f"trace_{key}")
        if key == "crude_pose":  # booked per segment: a point where it changes, not a path
            series = [p for j, p in enumerate(series) if j == 0 or p != series[j - 1]]
        else:
            series = _without_repeats(series, lambda a, b: a[:2] == b[:2])
        ax.plot(
            [p[0] for p in series],
            [p[1] for p in series],
            ls=ls,
            lw=lw,
            color=color,
            label=label,
            gid=gid,
            marker="s" if key == "crude_pose" else None,
            ms=4,
        )
        pts += [(p[0], p[1]) for p in series]
    first, last = rows[0], rows[-1]
    _pose_cov_ellipses(ax, rows)
    _outline(ax, v, shape, first["pose"], first.get("steer"), "outline_start", alpha=0.25)
    _outline(ax, v, shape, last["pose"], last.get("steer"), "outline_end", alpha=0.25, color="#2f7f2f")
    for k, (_t, state, p) in enumerate(tr.states):
        ax.plot(
            [p[0]],
            [p[1]],
            marker="o",
            ms=4,
            color="#a0208f",
            ls="none",
            gid=f"state_{k}_xy",
            label="state changes" if k == 0 else None,
        )
        ax.annotate(
            state, xy=(p[0], p[1]), xytext=(4, 4 + 8 * (k % 3)), textcoords="offset points", fontsize=6, color="#a0208f"
        )
    _fit_view(ax, pts + [(q[0], q[1]) for q in _transform(last["pose"], shape.body)], shape)
    ax.legend(loc="best", fontsize=7, framealpha=0.85)
    end = last["pose"]
    err = []
    for key, name in (("crude_pose", "crude"), ("odometry", "odometry")):
        if key in last:
            # In mm to the trace's resolution (trace.TRACE_DECIMALS), not to 3 digits of a difference of near numbers.
            err.append(f"{name} {1000.0 * math.hypot(last[key][0] - end[0], last[key][1] - end[1]):.3f} mm")
    sigma = ""
    if "pose_cov" in last:  # the odometry's own uncertainty (its noise model), beside how far it is off
        sx, sy, sh = (math.sqrt(max(last["pose_cov"][i][i], 0.0)) for i in range(3))
        sigma = (
            f"\nodometry 1-sigma (pose_cov): x {1000 * sx:.3f} mm, y {1000 * sy:.3f} mm, heading {1000 * sh:.3f} mrad"
        )
    ax.set_title(
        f"{v.name}: {os.path.basename(path)}, {tr.count} ticks, {tr.t_end:g} s\n"
        f"true end pose ({end[0]:.3f} m, {end[1]:.3f} m, {end[2]:+.3f} rad)"
        + (("\nestimates off by " + ", ".join(err)) if err else "")
        + sigma,
        fontsize=9,
    )
    colors = _wheel_colors(n)
    sharex: Any = None
    for i, w in enumerate(v.wheels):
        for col, (cmd_key, sim_key, unit, what) in enumerate(
            (("steer_cmd", "steer", "rad", "steer"), ("speed_cmd", "wheel_speed", "m/s", "speed"))
        ):
            a = fig.add_subplot(gs[i, col + 1], sharex=sharex)
            sharex = sharex or a
            a.grid(True, lw=0.3, alpha=0.5)
            a.tick_params(labelsize=6)
            a.locator_params(axis="y", nbins=3)
            a.locator_params(axis="x", nbins=6)
            cmd_label = "commanded" if what == "steer" else "commanded (position drive: its speed limit)"
            for key, ls, lw, lab, g in (
                (cmd_key, "--", 1.0, cmd_label, f"{cmd_key}_{i}"),
                (sim_key, "-", 1.2, "simulated", f"{sim_key}_{i}"),
            ):
                tv = _without_repeats([(r["t"], r[key][i]) for r in rows if key in r], lambda p, q: p[1] == q[1])
                if tv:
                    a.plot(
                        [p[0] for p in tv],
                        [p[1] for p in tv],
                        ls=ls,
                        lw=lw,
                        color=colors[i] if ls == "-" else "0.3",
                        label=lab,
                        gid=g,
                    )
            for k, (t, _state, _) in enumerate(tr.states):
                a.axvline(t, color="#a0208f", lw=0.6, alpha=0.6, gid=f"state_{k}_{what}_{i}")
            a.set_ylabel(f"{i} {w.name}\n{what} ({unit})", fontsize=7)
            if i == 0:
                a.legend(loc="best", fontsize=6)
                a.set_title(f"{what}: commanded and simulated", fontsize=8)
            if i == n - 1:
                a.set_xlabel("t (s)", fontsize=7)
            else:
                a.tick_params(labelbottom=False)
    if tr.states:
        fig.text(
            0.99,
            0.005,
            "states: "
            + ", ".join(f"{t:g} s {s}" for t, s, _ in tr.states[:12])
            + (" ..." if len(tr.states) > 12 else ""),
            ha="right",
            va="bottom",
            fontsize=6,
            color="#a0208f",
        )
    if ts:
        sharex.set_xlim(ts[0], max(ts[-1], ts[0] + 1e-3))
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    return fig


# ---------------------------------------------------------------------------------------------------- the command


def main_args(args: argparse.Namespace, load: Callable[[str], Vehicle]) -> int:
    """``wlgen plot``: draw, then write (-o) and/or show (--show); one-line errors with an exit status."""
    try:
        if not args.output and not args.show:
            raise PlotError("plot: give -o FILE.png or -o FILE.svg (or --show for a window)")
        if args.output:
            output_format(args.output)
        v = load(args.vehicle)
        status, res = 0, None
        if args.cmd is not None:
            line = args.cmd
            if line == "-":  # the first non-blank line of standard input (as `wlgen exec` reads them)
                line = next((x for x in sys.stdin.buffer if x.strip()), b"")
            fig, res, status = plot_command(v, line, args.show)
        elif args.trace is not None:
            fig = plot_trace(v, args.trace, args.show)
        else:
            fig = plot_vehicle(v, args.show)
        if args.output:
            try:
                save(fig, args.output)
            except OSError as exc:
                raise PlotError(f"{args.output}: cannot write the picture: {exc.strerror}", 1) from None
            print(args.output)
        if res is not None and not res["ok"]:
            print(
                f"wlgen: error: {res['error']}: {res['message']} (the picture shows the vehicle and the error)",
                file=sys.stderr,
            )
        if args.show:
            _matplotlib().pyplot.show()
        return status
    except PlotError as exc:
        print(f"wlgen: error: {exc}", file=sys.stderr)
        return exc.status


# ---------------------------------------------------------------------------------------------------- docs images

#: The pictures in docs/images: (vehicle file, command for move_ and trace_).
DOCS = (
    ("vehicles/car4.yaml", '{"cmd":"two_arc","x":8,"y":3,"heading":0.6}'),
    ("vehicles/rocky8.yaml", '{"cmd":"move","x":2,"y":1,"heading":0.5}'),
    ("vehicles/asym3.yaml", '{"cmd":"two_arc","x":3,"y":-1,"heading":-0.4}'),
)


def docs_images(outdir: str, root: str = ".") -> list:
    """Write vehicle_, move_ and trace_<name>.svg for the DOCS vehicles; returns the paths written."""
    os.makedirs(outdir, exist_ok=True)
    written = []
    for rel, cmd in DOCS:
        v = load_vehicle(os.path.join(root, rel), rel)
        out = os.path.join(outdir, f"vehicle_{v.name}.svg")
        save(plot_vehicle(v), out)
        written.append(out)
        fig, res, status = plot_command(v, cmd)
        if status:
            raise PlotError(f"{rel}: {cmd}: {res['error']}: {res['message']}", 1)
        out = os.path.join(outdir, f"move_{v.name}.svg")
        save(fig, out)
        written.append(out)
        event = json.loads(cmd)
        event["t"] = 0
        with tempfile.TemporaryDirectory() as tmp:
            trace = os.path.join(tmp, f"{v.name}.jsonl")
            simulate.run(v, io.BytesIO((json.dumps(event) + "\n").encode()), io.StringIO(), trace_path=trace)
            fig = plot_trace(v, trace)
            fig.axes[0].set_title(
                fig.axes[0].get_title().replace(os.path.basename(trace), f"simulate of {event['cmd']}"), fontsize=9
            )
            out = os.path.join(outdir, f"trace_{v.name}.svg")
            save(fig, out)
            written.append(out)
    return written


# ---------------------------------------------------------------------------------------------------- comparing pictures

#: Two SVG pictures are the same picture when their coordinates agree to this many px (1/100 of a pixel at
#: matplotlib's 72 px an inch): the committed pictures' freshness test and tests/test_repo_clean.py use it.
SVG_TOLERANCE = 0.01
#: Ids matplotlib makes up (artist counters, hashes of clip paths and markers): not compared, unlike our gids.
_AUTO_ID = re.compile(
    r"(?:[a-z][0-9a-f]{10}|(?:figure|axes|patch|line2d|text|legend|matplotlib\.axis|xtick|ytick"
    r"|image|[A-Za-z]*Collection)_\d+)\Z"
)
#: Of the style, what the picture shows (matplotlib versions vary the rest, e.g. the font-family fallbacks).
_STYLE_KEYS = ("fill", "stroke", "opacity", "fill-opacity", "stroke-opacity", "stroke-width", "font-size")
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _svg_elements(data):
    """(tag, {attribute: value}, text) of every element in document order, less what does not show."""
    out = []

    def walk(el):
        tag = el.tag.rsplit("}", 1)[-1]
        if tag == "metadata":
            return
        attrs = {}
        for key, val in el.attrib.items():
            key = key.rsplit("}", 1)[-1]
            if key == "id":
                if not _AUTO_ID.match(val):
                    attrs[key] = val
            elif key in ("clip-path", "href"):  # a reference to a made-up id: that there is one
                attrs[key] = "#"
            elif key == "style":
                props = dict(p.split(":", 1) for p in val.split(";") if ":" in p)
                props = {k.strip(): v.strip() for k, v in props.items()}
                attrs[key] = "; ".join(f"{k}: {props[k]}" for k in _STYLE_KEYS if k in props)
            else:
                attrs[key] = val
        out.append((tag, attrs, (el.text or "").strip()))
        for child in el:
            walk(child)

    walk(ET.fromstring(data))
    return out


def _last_digit(number: str) -> float:
    """One unit in the last written digit of a number written to 3 or more significant digits ("0.106" 0.001,
    "5.67e-05" 1e-07, "642" 1): a rounding that fell the other way. 0 for shorter numbers ("0.4", "12")."""
    mant, _, exp = number.lower().lstrip("+-").partition("e")
    if len(mant.replace(".", "").lstrip("0")) < 3:
        return 0.0
    decimals = len(mant.split(".", 1)[1]) if "." in mant else 0
    return 10.0 ** (int(exp or 0) - decimals)


def _numbers_differ(a: str, b: str, tol, text=False):
    """None if a and b are the same once their numbers are compared (to tol; in text to one unit of the last
    digit of numbers of 3 or more significant digits, so a rounding that fell the other way passes), else what
    differs."""
    ta, tb = _NUMBER.sub("#", a), _NUMBER.sub("#", b)
    if ta != tb:
        return f"{a[:80]!r} != {b[:80]!r}"
    for x, y in zip(_NUMBER.findall(a), _NUMBER.findall(b)):
        allowed = max(_last_digit(x), _last_digit(y)) * 1.000001 if text else tol
        if abs(float(x) - float(y)) > allowed:
            return f"{x} != {y} (tolerance {allowed:g}) in {a[:80]!r}"
    return None


def svg_differences(a: bytes, b: bytes, tol: float = SVG_TOLERANCE, limit: int = 10) -> list:
    """How two SVG pictures (bytes or text) differ in what they show, at most ``limit`` lines; [] if they do not.

    Compared: the elements in order (tag, our gids, every attribute), every number in an attribute to ``tol``
    px (coordinates, sizes, transforms), the text of every text element (a number of 3 or more significant
    digits may be one unit off in its last digit, shorter ones must match), and the style's colours,
    opacities, line widths and font sizes.  Not compared: the metadata, the ids matplotlib makes up (and the
    references to them) and the rest of the style, which matplotlib versions vary."""
    ea, eb = _svg_elements(a), _svg_elements(b)
    out = []
    if len(ea) != len(eb):
        out.append(f"{len(ea)} elements != {len(eb)}")
    for k, ((tag_a, attr_a, text_a), (tag_b, attr_b, text_b)) in enumerate(zip(ea, eb)):
        where = f"element {k} <{tag_a}{' id=' + attr_a['id'] if 'id' in attr_a else ''}>"
        if tag_a != tag_b or sorted(attr_a) != sorted(attr_b):
            out.append(f"{where}: <{tag_b} {' '.join(sorted(attr_b))}> instead of <{tag_a} {' '.join(sorted(attr_a))}>")
        else:
            for key in sorted(attr_a):
                why = _numbers_differ(attr_a[key], attr_b[key], tol)
                if why:
                    out.append(f"{where} {key}: {why}")
                    break
            else:
                why = _numbers_differ(text_a, text_b, tol, text=True)
                if why:
                    out.append(f"{where} text: {why}")
        if len(out) >= limit:
            break
    return out


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python3 -m wlgen.tools.plot",
        description="Regenerate the pictures in docs/images (vehicle_, move_, trace_<name>.svg).",
    )
    ap.add_argument("--docs", metavar="DIR", required=True, help="folder to write into (docs/images)")
    args = ap.parse_args(argv)
    try:
        for p in docs_images(args.docs):
            print(p)
    except PlotError as exc:
        print(f"wlgen: error: {exc}", file=sys.stderr)
        return exc.status
    return 0


if __name__ == "__main__":
    sys.exit(main())
