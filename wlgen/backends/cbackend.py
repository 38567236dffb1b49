"""The C backend: the emitted C, compiled on the fly with the system compiler and called through ctypes.

Python only marshals arguments and results here; every number and every
decision (argument checks, steer choice, modes, scaling) comes from the
compiled generated code.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import shutil
import stat
import subprocess
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from wlgen import abi
from wlgen.abi import Mode, MotionError
from wlgen.backends import motion
from wlgen.codegen import emit_c, library
from wlgen.codegen.cbuild import BuildError
from wlgen.frontend.model import FULLY, Vehicle


def find_compiler() -> str:
    for cc in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cc and shutil.which(cc):
            return cc
    raise BuildError("no C compiler found (set CC or install gcc or clang)")


def cache_dir() -> Path:
    base = os.environ.get("WLGEN_CACHE") or os.path.join(tempfile.gettempdir(), f"wlgen-cache-{os.getuid()}")
    return Path(base)


def build_shared(
    files: dict, *, double: bool = False, extra_sources: dict | None = None, flags: tuple = ("-O2",)
) -> Path:
    """Compile {name: text} C sources into a shared library, cached by content."""
    sources = dict(files)
    sources.update(extra_sources or {})
    cc = find_compiler()
    cflags = ["-std=c99", "-fPIC", "-shared", *flags] + (["-DWL_DOUBLE"] if double else [])
    key = hashlib.sha256(repr((sorted(sources.items()), cc, cflags)).encode()).hexdigest()[:20]
    cache = _private(cache_dir())
    out = cache / key
    lib = out / "libwl.so"
    if lib.is_file() and _verified(lib):
        return lib
    if out.exists():  # a damaged or unverifiable entry: built again
        shutil.rmtree(out, ignore_errors=True)
    tmp = Path(tempfile.mkdtemp(prefix="build-", dir=cache))
    for name, text in sources.items():
        (tmp / name).write_text(text)
    cfiles = sorted(str(tmp / n) for n in sources if n.endswith(".c"))
    proc = subprocess.run([cc, *cflags, "-o", str(tmp / "libwl.so"), *cfiles, "-lm"], capture_output=True, text=True)
    if proc.returncode != 0:
        raise BuildError(f"compiling the generated C failed:\n{proc.stderr}")
    (tmp / "libwl.so.sha256").write_text(hashlib.sha256((tmp / "libwl.so").read_bytes()).hexdigest() + "\n")
    try:
        os.replace(tmp, out)
    except OSError:  # another process won the race: use theirs
        shutil.rmtree(tmp, ignore_errors=True)
    return lib


def _private(p: Path) -> Path:
    """The cache folder, created with mode 0700; refused unless it is a real folder of this user that no one else
    can write or read (a shared temporary folder must not let another user plant the library we load)."""
    try:
        p.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = os.lstat(p)
    except OSError as exc:
        raise BuildError(f"cannot create the compiled-code cache {p}: {exc.strerror}") from None
    uid = os.getuid() if hasattr(os, "getuid") else None
    ok = stat.S_ISDIR(st.st_mode) and (uid is None or st.st_uid == uid) and not st.st_mode & 0o022
    if ok and st.st_mode & 0o077:  # ours and never writable by others (an older wlgen made it 0755): made private
        os.chmod(p, 0o700)
    if not ok:
        raise BuildError(
            f"the compiled-code cache {p} is not private (a folder owned by this user, mode 0700): "
            "remove it, or set WLGEN_CACHE to a private folder"
        )
    return p


def _verified(lib: Path) -> bool:
    """The cached library's content matches the digest written when it was built."""
    try:
        want = (lib.parent / "libwl.so.sha256").read_text().strip()
        return hashlib.sha256(lib.read_bytes()).hexdigest() == want
    except OSError:
        return False


def _names_the_wheel(method):
    """A refusal from C names no wheel or argument (a status is one number): the Python backend, which makes the
    same decisions (the cross-check keeps them equal), is asked why, and its message is used when it refuses the
    same way."""

    @functools.wraps(method)
    def wrapper(self, *args, **kw):
        try:
            return method(self, *args, **kw)
        except MotionError as exc:
            raise MotionError(exc.code, self._explain(exc, method.__name__, args, kw)) from None

    return wrapper


class CBackend:
    name = "c"

    def __init__(self, vehicle: Vehicle, *, double: bool = False, files: dict | None = None):
        """files: {name: text} of the C to compile (a generated folder and its library; default: generated now)."""
        self.vehicle = vehicle
        self.real = ctypes.c_double if double else ctypes.c_float
        self.lib = ctypes.CDLL(
            str(build_shared(files if files is not None else emit_c.standalone(vehicle), double=double))
        )
        n = vehicle.n
        self.Segment, self.Sequence, self.WheelCmd = abi.kinematics_types(n, self.real)
        p = vehicle.name
        R, PR = self.real, ctypes.POINTER(self.real)
        PS = ctypes.POINTER(self.Sequence)

        def fn(name, args):
            f = getattr(self.lib, f"{p}_{name}")
            f.argtypes = args
            f.restype = ctypes.c_int
            return f

        self._velocity = fn("velocity", [R, R, R, PR, ctypes.POINTER(self.WheelCmd)])
        self._twist = fn("twist", [R, R, R, PR, ctypes.POINTER(self.WheelCmd)])
        self._arc = fn("arc", [R, R, PR, PS])
        self._turn = fn("turn", [R, PR, PS])
        self._crab = fn("crab", [R, R, PR, PS])
        self._move = fn("move", [R, R, PR, PS])
        self._move_pose = fn("move_pose", [R, R, R, PR, PS])
        self._two_arc = fn("two_arc", [R, R, R, PR, PS])
        self._wheels_to_twist = fn("wheels_to_twist", [PR, PR, PR, PR])
        self._odometry_step = fn("odometry_step", [PR, PR, PR, PR, PR, PR])
        # the twist's covariance: generated for a file with an odometry: section (without one it is 0)
        self._twist_cov = fn("wheels_to_twist_cov", [PR, PR, PR]) if vehicle.odometry is not None else None

    def _explain(self, exc: MotionError, name: str, args, kw) -> str:
        try:
            if getattr(self, "_python", None) is None:
                self._python = motion.PythonBackend(self.vehicle)
            getattr(self._python, name)(*args, **kw)
        except MotionError as py:
            if py.code == exc.code:
                return py.message
        return exc.message  # the C status's own message (e.g. the float build refused where double did not)

    @staticmethod
    def _check(status: int):
        if status != 0:
            raise MotionError(abi.error_kind(status), abi.error_message(status))

    def _prev(self, prev):
        if prev is None:
            return None
        return (self.real * self.vehicle.n)(*prev)

    #: position command -> (the ctypes function attribute, its argument fields in order)
    _CALLS = {
        "arc": ("_arc", ("length", "heading")),
        "turn": ("_turn", ("heading",)),
        "crab": ("_crab", ("x", "y")),
        "move": ("_move", ("x", "y")),
        "move_pose": ("_move_pose", ("x", "y", "heading")),
        "two_arc": ("_two_arc", ("x", "y", "heading")),
    }

    def raw_sequence(self, cmd: str, args: dict, prev_ptr: Any = None) -> Any:
        """The C sequence struct for a position command (prev_ptr: a C pointer to steer angles)."""
        if cmd == "move" and "heading" in args:
            cmd = "move_pose"
        attr, fields = self._CALLS[cmd]
        seq = self.Sequence()
        self._check(getattr(self, attr)(*(args[f] for f in fields), prev_ptr, ctypes.byref(seq)))
        return seq

    def _result(self, cmd: str, args: dict, prev, cost=False) -> dict:
        seq = self.raw_sequence(cmd, args, self._prev(prev))
        segs = []
        for s in seq.segment[: seq.count]:
            segs.append(
                {
                    "mode": Mode(s.mode).name,
                    "steer": list(s.steer),
                    "drive": list(s.drive),
                    "twist": list(s.twist),
                    "length": s.length,
                    "heading": s.heading,
                    "icr": list(s.icr) if s.icr_valid else None,
                }
            )
        out = {"segments": segs, "pose": list(seq.pose)}
        if cost:
            out["cost"] = seq.cost
        return out

    @_names_the_wheel
    def velocity(self, v: float, w: float, crab: float = 0.0, prev: Sequence[float] | None = None) -> dict:
        cmd = self.WheelCmd()
        self._check(self._velocity(v, w, crab, self._prev(prev), ctypes.byref(cmd)))
        return self._wheel_command(cmd)

    @_names_the_wheel
    def twist(self, vx: float, vy: float, wz: float, prev: Sequence[float] | None = None) -> dict:
        cmd = self.WheelCmd()
        self._check(self._twist(vx, vy, wz, self._prev(prev), ctypes.byref(cmd)))
        return self._wheel_command(cmd)

    @staticmethod
    def _wheel_command(cmd) -> dict:
        return {
            "steer": list(cmd.steer),
            "speed": list(cmd.speed),
            "scale": cmd.scale,
            "twist": list(cmd.twist),
            "limited": bool(cmd.limited),
        }

    def forward(self, steer: Sequence[float], drive: Sequence[float]) -> dict:
        n = self.vehicle.n
        tw, res, pose = (self.real * 3)(), (self.real * n)(), (self.real * 3)()
        st, dr = (self.real * n)(*steer), (self.real * n)(*drive)
        self._check(self._odometry_step(pose, st, dr, None, tw, res))
        cov = (self.real * 9)()
        if self._twist_cov is not None:
            self._check(self._twist_cov(st, dr, cov))
        rows = [list(cov[3 * r : 3 * r + 3]) for r in range(3)]
        return {"twist": list(tw), "residual": list(res), "pose": list(pose), "twist_cov": rows}

    @_names_the_wheel
    def arc(self, length: float, heading: float, prev: Sequence[float] | None = None) -> dict:
        return self._result("arc", {"length": length, "heading": heading}, prev)

    @_names_the_wheel
    def turn(self, heading: float, prev: Sequence[float] | None = None) -> dict:
        return self._result("turn", {"heading": heading}, prev)

    @_names_the_wheel
    def crab(self, x: float, y: float, prev: Sequence[float] | None = None) -> dict:
        return self._result("crab", {"x": x, "y": y}, prev)

    @_names_the_wheel
    def move(self, x: float, y: float, heading: float | None = None, prev: Sequence[float] | None = None) -> dict:
        if heading is None:
            return self._result("move", {"x": x, "y": y}, prev)
        return self._result("move", {"x": x, "y": y, "heading": heading}, prev, cost=self.vehicle.kind != FULLY)

    @_names_the_wheel
    def two_arc(self, x: float, y: float, heading: float, prev: Sequence[float] | None = None) -> dict:
        return self._result("two_arc", {"x": x, "y": y, "heading": heading}, prev, cost=True)


class CPlanner:
    """The C library's 2-arc planner (wl_plan2arc) on any admissible set, float or double.

    ``plan(x, y, heading, x_ref, intervals)`` -> (status, (theta1, L1, theta2, L2), cost, n_eval, n_stat),
    the arguments rounded to the build's precision by ctypes.  ``bounds(n_end)`` -> the work bounds
    the build states (WL_P2A_MAX_EVAL(n_end), WL_P2A_MAX_STAT).  ``stationary(c)`` -> the planner's
    stationary point for c (wl_p2a_stationary_point) or None.
    """

    def __init__(self, *, double: bool = False):
        self.real = ctypes.c_double if double else ctypes.c_float
        shim = (
            '#include "wl_plan2arc.h"\n'
            "long wl_test_p2a_max_eval(int n_end);\nlong wl_test_p2a_max_eval(int n_end) "
            "{ return (long)WL_P2A_MAX_EVAL(n_end); }\n"
            "long wl_test_p2a_max_stat(void);\nlong wl_test_p2a_max_stat(void) { return (long)WL_P2A_MAX_STAT; }\n"
        )
        self.lib = ctypes.CDLL(
            str(
                build_shared(
                    library.files(),
                    double=double,
                    extra_sources={"wl_test_p2a.c": shim},
                    flags=("-O2", "-DWL_P2A_STATS"),
                )
            )
        )
        self.IcrSet = abi.icr_set_type(self.real)
        R = self.real
        self._fn = self.lib.wl_plan2arc
        self._fn.restype = ctypes.c_int
        self._fn.argtypes = [
            ctypes.POINTER(self.IcrSet),
            R,
            ctypes.POINTER(R),
            ctypes.POINTER(R),
            ctypes.POINTER(R),
            ctypes.POINTER(abi.P2AStats),
        ]
        for name in ("wl_test_p2a_max_eval", "wl_test_p2a_max_stat"):
            getattr(self.lib, name).restype = ctypes.c_long
        self.lib.wl_p2a_stationary_point.restype = ctypes.c_int
        self.lib.wl_p2a_stationary_point.argtypes = [R, ctypes.POINTER(R)]
        self.lib.wl_test_p2a_max_eval.argtypes = [ctypes.c_int]
        self._sets: dict[Any, Any] = {}

    def icr_set(self, intervals: Iterable[tuple[float, float]]) -> Any:
        """The wl_icr_set_t of a tuple of closed intervals (kept alive with its arrays)."""
        key = tuple((float(a), float(b)) for a, b in intervals)
        if key not in self._sets:
            R, B = self.real, ctypes.c_ubyte
            n = len(key)
            fin = [(abs(a) != float("inf"), abs(b) != float("inf")) for a, b in key]
            lo = (R * n)(*[a if f[0] else 0.0 for (a, _), f in zip(key, fin)])
            hi = (R * n)(*[b if f[1] else 0.0 for (_, b), f in zip(key, fin)])
            lof = (B * n)(*[int(f[0]) for f in fin])
            hif = (B * n)(*[int(f[1]) for f in fin])
            e = abi.icr_endpoints(key)
            ends = (R * max(len(e), 1))(*e)
            s = self.IcrSet(n, lo, hi, lof, hif, len(e), ends)
            self._sets[key] = (s, lo, hi, lof, hif, ends)
        return self._sets[key][0]

    def plan(self, x: float, y: float, heading: float, x_ref: float, intervals: Iterable[tuple[float, float]]) -> Any:
        arcs = (self.real * 4)()
        cost = self.real()
        stats = abi.P2AStats()
        goal = (self.real * 3)(x, y, heading)  # the goal pose, rounded to the build's precision
        st = self._fn(ctypes.byref(self.icr_set(intervals)), x_ref, goal, arcs, ctypes.byref(cost), ctypes.byref(stats))
        return st, tuple(arcs), cost.value, stats.n_eval, stats.n_stat

    def bounds(self, n_end: int) -> Any:
        return self.lib.wl_test_p2a_max_eval(n_end), self.lib.wl_test_p2a_max_stat()

    def stationary(self, c: Any) -> Any:
        """The planner's stationary point for c (wl_p2a_stationary_point), None when there is none."""
        w = self.real()
        return w.value if self.lib.wl_p2a_stationary_point(c, ctypes.byref(w)) else None
