"""``wlgen verify``: the cross-check of generated C against Python, as a command for the users' own CI.

Per vehicle file, four kinds of check, each a case of the report:

* **fresh** (with ``--generated DIR``): DIR holds exactly what ``wlgen generate``
  writes for these files and this wlgen (every missing, stale or left-over file named):
  the check ``wlgen generate --check`` makes with the same files, so the two agree on every
  folder (the folders of vehicles not named are not looked at);
* **build**: the generated C (DIR's, or a fresh generation) compiles with the strict
  warning set under every compiler found (gcc, clang), float and double, and for every
  cross target whose toolchain works;
* **agree**: random commands of every kind the vehicle supports (with ``prev_steer``
  where it applies) and the singular cases through the compiled C (float and double)
  and the Python backend: the same statuses, outputs within abi.VERIFY's agreement tolerance (sqrt of the
  precision's epsilon, against the scales of the vehicle and of the result: ``normwise_error``); with
  ``--target cortex-m4f`` also the emulated Cortex-M4F against the host;
* **physics**: every result of every backend passes the independent physical checks of
  ``wlgen.tools.physics`` (rigid-body wheel motions, composed poses, ICRs on the reference line,
  velocity twists, steer set-points inside the limits), within abi.VERIFY's physics tolerance scaled by the
  motion and its conditioning (``physics_tolerance``).  docs/ci.md states every tolerance.

The repository's own test suite runs the same functions (``flatten``, ``shape``, the commands
of ``wlgen.tools.commandgen``, ``wlgen.tools.physics.check``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from wlgen.abi import PLANNER, VERIFY, MotionError, p2a_reach_ok, vehicle_extent
from wlgen.backends.cbackend import CBackend
from wlgen.backends.motion import PythonBackend
from wlgen.codegen import cbuild, emit_c, outdir
from wlgen.frontend import commands
from wlgen.frontend.model import FULLY, Vehicle
from wlgen.tools import physics, size, toolchains
from wlgen.tools.commandgen import BAD_NUMBERS, random_commands, singular_commands

try:
    from wlgen.targets import m4image
except ImportError:  # an installation without the image sources (the Cortex-M4F agreement is then skipped)
    m4image = None

#: The tolerances of every check, per precision (abi.VERIFY: derived from the precision's epsilon, applied
#: against the scales of the vehicle and of the motion; docs/ci.md states them).
TOL = {"double": VERIFY["double"], "float": VERIFY["float"]}
#: The physical checks' precision per backend.
BACKEND_PRECISION = {"python": "double", "c-float": "float", "c-double": "double"}
#: The emulated Cortex-M4F gets the random and singular commands with every |argument| below this (its table
#: stays small; the host runs the same C on every input).
M4_INPUT_MAX = 100.0


# ---------------------------------------------------------------------------
# Commands
# ---------------------------------------------------------------------------


def run_command(backend: Any, cmd: dict) -> dict:
    """One command dict (an exec line, optionally with "prev") through a backend: a result or an error."""
    args = {k: x for k, x in cmd.items() if k not in ("cmd", "prev")}
    try:
        return {"ok": True, **commands.run(backend, cmd["cmd"], args, prev=cmd.get("prev"))}
    except MotionError as exc:
        return {"ok": False, "error": exc.code, "message": exc.message}


# ---------------------------------------------------------------------------
# Agreement
# ---------------------------------------------------------------------------


def flatten(res: dict, icr_limit: float = math.inf) -> Any:
    """Every number of a result, in a fixed order (ICRs beyond icr_limit left out)."""
    out = []
    for key in ("steer", "speed", "pose", "twist", "residual"):
        out += res.get(key, [])
    for row in res.get("twist_cov", []):
        out += row
    if "limited" in res:
        out.append(float(res["limited"]))
    if "scale" in res:
        out.append(res["scale"])
    if "cost" in res:
        out.append(res["cost"])
    for seg in res.get("segments", []):
        out += seg["steer"] + seg["drive"] + seg["twist"] + [seg["length"], seg["heading"]]
        out += seg["icr"] if seg["icr"] is not None and math.hypot(*seg["icr"]) < icr_limit else []
    return out


def shape(res: dict) -> Any:
    """Everything that must agree exactly: success, error code, modes, array lengths."""
    if not res["ok"]:
        return ("error", res["error"])
    return (
        "ok",
        tuple(s["mode"] for s in res.get("segments", [])),
        len(flatten(res)),
        tuple(s["icr"] is None for s in res.get("segments", [])),
    )


def f32_command(cmd: dict) -> dict:
    """The command as a float build receives it: every number rounded to single precision."""

    def r(x):
        return float(np.float32(x)) if isinstance(x, float) and math.isfinite(x) and abs(x) < 3e38 else x

    return {k: ([r(a) for a in x] if isinstance(x, list) else r(x)) for k, x in cmd.items()}


def float_problem(v: Vehicle, cmd: dict) -> dict:
    """The command the float build solves: its inputs in single precision and, for the 2-arc, a heading
    within the float planner's snap (abi.PLANNER["float"].heading_snap, mod 2 pi) planned as 0."""
    c = f32_command(cmd)
    two_arc = c["cmd"] == "two_arc" or (c["cmd"] == "move" and "heading" in c and v.kind != FULLY)
    if two_arc and abs(math.remainder(c["heading"], 2 * math.pi)) <= PLANNER["float"].heading_snap:
        c["heading"] = 0.0
    return c


def command_size(cmd: dict) -> float:
    return max((abs(x) for k, x in cmd.items() if k not in ("cmd", "prev")), default=0.0)


def extent(v: Vehicle) -> float:
    """The vehicle's extent (m, abi.vehicle_extent): the lever arm over which wheel motions tell a turn."""
    return vehicle_extent(v)


#: The kinds of a result's numbers: "m" a length or speed, "rad" an angle or turn rate, "1" a pure number,
#: "icr" an ICR coordinate.
def classified(res: dict) -> list:
    """Every number of a result with its kind and, for an ICR coordinate, the ICR's distance from the origin:
    [(value, kind, |ICR|)], in flatten's order (ICRs included)."""
    out: list = []

    def add(xs, kinds):
        out.extend((x, k, 0.0) for x, k in zip(xs, kinds))

    n = len(res.get("steer", []))
    add(res.get("steer", []), ["rad"] * n)
    add(res.get("speed", []), ["m"] * len(res.get("speed", [])))
    add(res.get("pose", []), ["m", "m", "rad"])
    add(res.get("twist", []), ["m", "m", "rad"])
    add(res.get("residual", []), ["m"] * len(res.get("residual", [])))
    cov = [x for row in res.get("twist_cov", []) for x in row]
    # a covariance entry against the largest of its matrix (carried in the third slot): m^2, m rad, rad^2 alike
    out.extend((x, "cov", max((abs(y) for y in cov), default=0.0)) for x in cov)
    if "limited" in res:
        add([float(res["limited"])], ["1"])
    if "scale" in res:
        add([res["scale"]], ["1"])
    if "cost" in res:
        add([res["cost"]], ["m"])
    for seg in res.get("segments", []):
        add(seg["steer"], ["rad"] * len(seg["steer"]))
        add(seg["drive"], ["m"] * len(seg["drive"]))
        add(seg["twist"] + [seg["length"], seg["heading"]], ["m", "m", "rad", "m", "rad"])
        if seg["icr"] is not None:
            d = math.hypot(*seg["icr"])
            out.extend((c, "icr", d) for c in seg["icr"])
    return out


def length_scale(v: Vehicle, res: dict) -> float:
    """The result's length scale (m): its largest length (ICRs aside), at least the vehicle's extent."""
    return max([extent(v)] + [abs(x) for x, k, _ in classified(res) if k == "m"])


def normwise_error(v: Vehicle, reference: dict, other: dict) -> float:
    """The largest |C - Python| of two results of the same shape, each number against its scale: a length
    against |value| + length_scale, an angle or pure number against |value| + 1, an ICR coordinate against
    (|value| + length_scale) (1 + |ICR| / extent) (a far ICR is the ratio of a length and a small turn), a
    covariance entry (forward's twist_cov) against the largest entry of its matrix."""
    a, b = classified(reference), classified(other)
    if len(a) != len(b):
        return math.inf
    scale, e = length_scale(v, reference), extent(v)
    worst = 0.0
    for (p, kind, dist), (c, _, _) in zip(a, b):
        if kind == "m":
            bound = abs(p) + scale
        elif kind == "icr":
            bound = (abs(p) + scale) * (1.0 + dist / e)
        elif kind == "cov":
            bound = max(dist, 1e-300)  # relative to the matrix's largest entry (0: both must be 0)
        else:
            bound = abs(p) + 1.0
        d = abs(c - p) / bound if math.isfinite(c) else math.inf
        worst = max(worst, d)
    return worst


def agree_results(v: Vehicle, reference: dict, other: dict, precision: str) -> Any:
    """(problem or None, normwise error) of a C result against the Python one (normwise_error against
    TOL[precision].agree)."""
    if shape(reference) != shape(other):
        return (f"Python gives {_summary(reference)}, the C ({precision}) {_summary(other)}", math.inf)
    if not reference["ok"]:
        return None, 0.0
    d = normwise_error(v, reference, other)
    tol = TOL[precision].agree
    if not d <= tol:
        return f"C ({precision}) differs from Python by {d:.3g} (normwise; tolerance {tol:.3g})", d
    return None, d


def refusal_the_reach_rule_explains(v: Vehicle, cmd: dict, reference: dict, other: dict, precision: str) -> bool:
    """The C's no_solution for a 2-arc goal that Python reaches with arcs too long for the precision to place
    within the reach bound: abi.p2a_reach_ok fails for the plan's |L1| + |L2| (the cheapest plan's; every other is
    longer) with the residual that composing such arcs in the precision can itself carry (reach_err_rel per m,
    the rounding the rule charges), so the planner may refuse it by its stated rule (docs/planner.md, "How near
    the goal"): not a disagreement."""
    if other.get("ok") or other.get("error") != "no_solution" or not reference.get("ok"):
        return False
    if cmd.get("cmd") not in ("two_arc", "move") or "heading" not in cmd or "segments" not in reference:
        return False
    h, xr = cmd["heading"], v.x_ref  # the goal of R: (x + x_ref (cos H - 1), y + x_ref sin H)
    r = math.hypot(cmd["x"] + xr * (math.cos(h) - 1.0), cmd["y"] + xr * math.sin(h)) + abs(xr)
    total = sum(abs(s["length"]) for s in reference["segments"] if s["mode"] != "STEERING_IN_PLACE")
    return not p2a_reach_ok(PLANNER[precision].reach_err_rel * total, r, total, precision)


def equivalent(v: Vehicle, reference: dict, other: dict, tol: float) -> bool:
    """A different answer that is as good: at a tie (heading exactly +-pi, equal-cost 2-arcs) the choice follows
    the rounding, and a float 2-arc plans |heading| <= its snap as 0.  Both reach the same pose (within tol of
    the length scale), and the other costs no more (2-arc cost, else the total |length| and |heading change|
    of the drive segments)."""
    if not (reference["ok"] and other["ok"] and "segments" in reference and "segments" in other):
        return False
    p, q = reference["pose"], other["pose"]
    scale = max(length_scale(v, reference), length_scale(v, other))
    if not (
        abs(p[0] - q[0]) <= tol * (abs(p[0]) + scale)
        and abs(p[1] - q[1]) <= tol * (abs(p[1]) + scale)
        and physics.angle_diff(p[2], q[2]) <= tol
    ):
        return False
    if "cost" in reference or "cost" in other:
        return other.get("cost", 0.0) <= reference.get("cost", 0.0) + tol * scale

    def total(res, key):
        return sum(abs(s[key]) for s in res["segments"] if s["mode"] != "STEERING_IN_PLACE")

    return abs(total(reference, "length") - total(other, "length")) <= tol * (
        total(reference, "length") + scale
    ) and abs(total(reference, "heading") - total(other, "heading")) <= tol * (1 + total(reference, "heading"))


def physics_tolerance(v: Vehicle, cmd: dict, reference: dict, precision: str) -> float:
    """The tol argument of physics.check for a result of this precision.  physics.check bounds lengths and
    angles alike by tol (1 + the largest |argument|); this makes that bound TOL[precision].physics times the
    conditioning max(1, M / extent) times the larger of M, the motion's length scale (the largest |argument|,
    the reference result's length_scale), and 1 rad + its largest angle."""
    m = max(command_size(cmd), length_scale(v, reference) if reference["ok"] else 0.0, extent(v))
    angles = [abs(x) for x, k, _ in classified(reference) if k == "rad"] if reference["ok"] else []
    a = 1.0 + max(angles + [abs(cmd.get(k, 0.0)) for k in ("heading", "w", "crab")])
    return TOL[precision].physics * max(1.0, m / extent(v)) * max(m, a) / (1.0 + command_size(cmd))


def _summary(res):
    if not res["ok"]:
        return f"error {res['error']}"
    return "ok with modes " + ",".join(s["mode"] for s in res.get("segments", [])) if "segments" in res else "ok"


# ---------------------------------------------------------------------------
# The report
# ---------------------------------------------------------------------------


@dataclass
class Case:
    vehicle: str
    check: str
    ok: bool
    message: str = ""
    seconds: float = 0.0
    figures: dict = field(default_factory=dict)
    skipped: bool = False


@dataclass
class Report:
    cases: list = field(default_factory=list)
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return all(c.ok or c.skipped for c in self.cases)

    def to_json(self) -> dict:
        return {
            "ok": self.ok,
            "seconds": round(self.seconds, 3),
            "cases": [
                {
                    "vehicle": c.vehicle,
                    "check": c.check,
                    "ok": c.ok,
                    "skipped": c.skipped,
                    "message": c.message,
                    "seconds": round(c.seconds, 3),
                    "figures": c.figures,
                }
                for c in self.cases
            ],
        }

    def to_junit(self) -> str:
        out = ['<?xml version="1.0" encoding="UTF-8"?>']
        fails = sum(1 for c in self.cases if not c.ok and not c.skipped)
        skips = sum(1 for c in self.cases if c.skipped)
        out.append(
            f'<testsuites name="wlgen verify" tests="{len(self.cases)}" failures="{fails}" '
            f'skipped="{skips}" time="{self.seconds:.3f}">'
        )
        for veh in dict.fromkeys(c.vehicle for c in self.cases):
            cs = [c for c in self.cases if c.vehicle == veh]
            out.append(
                f'  <testsuite name={quoteattr(veh)} tests="{len(cs)}" '
                f'failures="{sum(1 for c in cs if not c.ok and not c.skipped)}" '
                f'skipped="{sum(1 for c in cs if c.skipped)}" time="{sum(c.seconds for c in cs):.3f}">'
            )
            for c in cs:
                head = (
                    f"    <testcase classname={quoteattr('wlgen.tools.verify.' + veh)} name={quoteattr(c.check)} "
                    f'time="{c.seconds:.3f}"'
                )
                if c.skipped:
                    out.append(head + f"><skipped message={quoteattr(c.message)}/></testcase>")
                elif not c.ok:
                    out.append(
                        head + f"><failure message={quoteattr(c.message.splitlines()[0] if c.message else '')}>"
                        f"{_xml_text(c.message)}</failure></testcase>"
                    )
                else:
                    out.append(head + "/>")
            out.append("  </testsuite>")
        out.append("</testsuites>")
        return "\n".join(out) + "\n"

    def summary(self) -> str:
        lines = []
        for veh in dict.fromkeys(c.vehicle for c in self.cases):
            cs = [c for c in self.cases if c.vehicle == veh]
            bad = [c for c in cs if not c.ok and not c.skipped]
            lines.append(f"{veh}: {'FAILED' if bad else 'ok'} ({sum(c.seconds for c in cs):.1f} s)")
            for c in cs:
                mark = "skip" if c.skipped else ("ok  " if c.ok else "FAIL")
                figs = ", ".join(f"{k} {_fmt(x)}" for k, x in c.figures.items())
                lines.append(
                    f"  {mark} {c.check}"
                    + (f": {figs}" if figs else "")
                    + (f"\n       {c.message}" if c.message and (not c.ok or c.skipped) else "")
                )
        lines.append(f"{'all checks passed' if self.ok else 'verification FAILED'} in {self.seconds:.1f} s")
        return "\n".join(lines) + "\n"


def _xml_text(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _fmt(x):
    if isinstance(x, float):
        return f"{x:.3g}"
    if isinstance(x, list):
        return " ".join(map(str, x))
    return str(x)


class _Progress:
    """A progress line on a terminal (stderr), nothing otherwise."""

    def __init__(self, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()

    def __call__(self, text: str):
        if self.tty:
            self.stream.write("\r\033[K" + text[:110])
            self.stream.flush()

    def done(self) -> None:
        if self.tty:
            self.stream.write("\r\033[K")
            self.stream.flush()


# ---------------------------------------------------------------------------
# The checks
# ---------------------------------------------------------------------------


def freshness(vehicles: Sequence[Vehicle], folder: Path) -> list:
    """What differs between folder and what ``generate`` writes for these vehicles: one line per file
    (``missing: REL``, ``stale: REL (...)``, ``left over: REL (...)``; the check of ``generate --check``)."""
    return [line for _, line in _fresh_items(vehicles, folder)]


def _fresh_items(vehicles, folder: Path) -> list:
    # The very check `generate --check` makes (no --prune), under the same shared lock: never mid-generate.
    with outdir.locked(str(folder), shared=True):
        return outdir.plan(emit_c.outputs(vehicles), str(folder)).problem_items()


def freshness_by_vehicle(vehicles: Sequence[Vehicle], folder: Path) -> dict:
    """{vehicle name: the lines of freshness that concern it}: its own folder's, and the shared ones (wl/,
    the manifest, the top folder's temporaries) for every vehicle. Together exactly freshness's lines, so
    every fresh case passes exactly when ``generate --check`` with these vehicles passes."""
    items = _fresh_items(vehicles, folder)
    names = {v.name for v in vehicles}
    return {
        v.name: [line for rel, line in items if outdir.top(rel) == v.name or outdir.top(rel) not in names]
        for v in vehicles
    }


def compilers() -> list:
    return [cc for cc in ("gcc", "clang") if shutil.which(cc)]


def build_problems(folder: Path, cc: str, precision: str, workdir: Path) -> list:
    flags = list(cbuild.STRICT) + (["-DWL_DOUBLE"] if precision == "double" else [])
    out = []
    for src in cbuild.sources(folder):
        r = subprocess.run(
            [cc, *flags, "-O2", *cbuild.includes(folder), "-c", str(src), "-o", str(workdir / f"{src.stem}.o")],
            capture_output=True,
            text=True,
        )
        if r.returncode != 0:
            out.append(f"{src.name}: {r.stderr.strip()[:2000]}")
    return out


def folder_sources(folder: Path) -> dict:
    """{file name: text} of a vehicle folder and its wl/ library (what the C backend compiles)."""
    files = {}
    for d in (cbuild.library_of(folder), Path(folder)):
        for p in sorted(d.glob("*.[ch]")):
            files[p.name] = p.read_text(encoding="utf-8", errors="replace")
    return files


def verify(
    vehicles: Sequence[Vehicle],
    *,
    generated: str | Path | None = None,
    skip_fresh: bool = False,
    target: str = "host",
    n_commands: int = 1000,
    seed: int = 0,
    progress: Any = None,
) -> Report:
    """Run every check on the vehicles (validated models); generated: the folder generate wrote, or None."""
    progress = progress or (lambda text: None)
    report = Report()
    t_all = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="wlgen-verify-") as tmp_name:
        tmp = Path(tmp_name)
        if generated is None:
            root = tmp / "generated"
            for rel, text in emit_c.outputs(vehicles).items():
                (root / rel).parent.mkdir(parents=True, exist_ok=True)
                (root / rel).write_text(text, encoding="utf-8")
        else:
            root = Path(generated)
        stale = {}
        if generated is not None and not skip_fresh:
            stale = freshness_by_vehicle(vehicles, root)
        for v in vehicles:
            folder = root / v.name
            # -- fresh
            if generated is not None:
                mine = stale.get(v.name, [])
                if skip_fresh:
                    report.cases.append(Case(v.name, "fresh", True, "--skip-fresh", skipped=True))
                else:
                    report.cases.append(Case(v.name, "fresh", not mine, "\n".join(mine)))
            if not (folder / f"{v.name}.h").is_file():
                report.cases.append(Case(v.name, "build", False, f"{folder}: no {v.name}.h (not a generated folder)"))
                continue
            # -- builds
            for cc in compilers():
                for precision in ("float", "double"):
                    progress(f"{v.name}: building with {cc} ({precision})")
                    t0 = time.perf_counter()
                    work = tmp / "obj" / v.name / f"{cc}-{precision}"
                    work.mkdir(parents=True, exist_ok=True)
                    bad = build_problems(folder, cc, precision, work)
                    report.cases.append(
                        Case(v.name, f"build {cc} {precision}", not bad, "\n".join(bad), time.perf_counter() - t0)
                    )
            report.cases += _cross_builds(v, folder, tmp, progress)
            # -- agreement and physics
            report.cases += agree_and_physics(v, folder, n_commands, seed, progress)
            if target in ("cortex-m4f", "all"):
                report.cases.append(_cortex_m4f(v, folder, tmp, seed, progress))
    report.seconds = time.perf_counter() - t_all
    return report


def _cross_builds(v, folder, tmp, progress) -> list:
    out = []
    for t in toolchains.TARGETS.values():
        problem = toolchains.probe(t)
        if problem:
            out.append(Case(v.name, f"build {t.name}", False, f"toolchain not usable: {problem}", skipped=True))
            continue
        progress(f"{v.name}: building for {t.title}")
        t0 = time.perf_counter()
        try:
            objs = size.compile_folder(folder, t, "-Os", tmp / "cross" / v.name / t.name, callgraph=False)
            problems = size.check_objects(objs, t)
        except size.BuildError as exc:
            problems = [str(exc)[:2000]]
        out.append(Case(v.name, f"build {t.name}", not problems, "\n".join(problems), time.perf_counter() - t0))
    return out


def agree_and_physics(v: Vehicle, folder: Path, n_commands: int = 1000, seed: int = 0, progress: Any = None) -> list:
    """The agree and physics cases of the vehicle's generated C in folder (the checks ``verify`` runs)."""
    progress = progress or (lambda text: None)
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed + sum(map(ord, v.name)))
    cmds = random_commands(v, rng, n_commands, prev_every=4) + singular_commands(v)
    files = folder_sources(folder)
    try:
        backends = {
            "python": PythonBackend(v),
            "c-float": CBackend(v, files=files),
            "c-double": CBackend(v, double=True, files=files),
        }
    except cbuild.BuildError as exc:
        why = f"the C does not compile, nothing to compare: {str(exc)[:1500]}"
        return [
            Case(v.name, name, False, why)
            for name in ("agree float", "agree double", "physics python", "physics c-float", "physics c-double")
        ]
    results = {}
    for kind, b in backends.items():
        progress(f"{v.name}: {len(cmds)} commands through {kind}")
        results[kind] = [run_command(b, c) for c in cmds]
    # The float C's reference: Python on the problem the float build solves (its inputs rounded: a heading of
    # pi rounds past pi; a 2-arc heading within the float snap planned as 0).
    progress(f"{v.name}: {len(cmds)} float-rounded commands through python")
    results["python-f32"] = [run_command(backends["python"], float_problem(v, c)) for c in cmds]
    cases = []
    for precision in ("float", "double"):
        worst, problems, ties, too_long = 0.0, [], 0, 0
        ref_kind = "python-f32" if precision == "float" else "python"
        for cmd, ref, got in zip(cmds, results[ref_kind], results[f"c-{precision}"]):
            why, d = agree_results(v, ref, got, precision)
            if why and equivalent(v, ref, got, TOL[precision].agree):
                ties += 1
            elif why and refusal_the_reach_rule_explains(v, cmd, ref, got, precision):
                too_long += 1
            elif why:
                problems.append(f"{json.dumps(cmd)}: {why}")
            else:
                worst = max(worst, d)
        bad_numbers = _bad_number_problems(v, backends, precision)
        problems += bad_numbers
        cases.append(
            Case(
                v.name,
                f"agree {precision}",
                not problems,
                _first(problems),
                figures={
                    "commands": len(cmds),
                    "ok": sum(r["ok"] for r in results["python"]),
                    "largest normwise |C - Python|": worst,
                    "tolerance": TOL[precision].agree,
                    "equally good alternatives": ties,
                    "2-arcs too long for the precision's reach bound (refused)": too_long,
                },
            )
        )
    for kind in backends:
        res = results[kind]
        refs = results["python-f32" if kind == "c-float" else "python"]
        problems, residual = [], 0.0
        for cmd, r, ref in zip(cmds, res, refs):
            if not r["ok"]:
                continue
            tol = physics_tolerance(v, cmd, ref, BACKEND_PRECISION[kind])
            stats: dict[str, Any] = {}
            for why in physics.check(v, cmd, r, tol, stats):
                problems.append(f"{json.dumps(cmd)}: {why}")
            residual = max(residual, stats.get("residual", 0.0))
        cases.append(
            Case(
                v.name,
                f"physics {kind}",
                not problems,
                _first(problems),
                figures={"results": sum(r["ok"] for r in res), "largest rigid-body residual": residual},
            )
        )
    dt = time.perf_counter() - t0
    for c in cases:
        c.seconds = dt / len(cases)
    return cases


def _bad_number_problems(v, backends, precision) -> list:
    """NaN, inf and out-of-range arguments: refused (invalid_command) by Python and by the C."""
    out = []
    for bad in BAD_NUMBERS:
        calls = {
            "arc": (bad, 0.1),
            "turn": (bad,),
            "move": (bad, 1.0),
            "two_arc": (1.0, bad, 0.0),
            "velocity": (bad, 0.0),
        }
        for name, args in calls.items():
            for kind in ("python", f"c-{precision}"):
                try:
                    getattr(backends[kind], name)(*args)
                    out.append(f"{name}{args} through {kind}: accepted, expected invalid_command")
                except MotionError as exc:
                    if exc.code != "invalid_command":
                        out.append(f"{name}{args} through {kind}: {exc.code}, expected invalid_command")
    return out


def _first(problems, n=5):
    if not problems:
        return ""
    more = f"\n(+{len(problems) - n} more)" if len(problems) > n else ""
    return "\n".join(problems[:n]) + more


def _cortex_m4f(v, folder, tmp, seed, progress) -> Case:
    if m4image is None:  # an installation without the image sources
        return Case(
            v.name, "agree cortex-m4f", False, "the Cortex-M4F image sources (wlgen.targets) are missing", skipped=True
        )
    missing = m4image.missing_tools()
    if missing:
        return Case(v.name, "agree cortex-m4f", False, "not installed: " + ", ".join(missing), skipped=True)
    progress(f"{v.name}: the emulated Cortex-M4F")
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed + 5000 + sum(map(ord, v.name)))
    cmds = [
        m4image.rounded(c)
        for c in random_commands(v, rng, 40, bound=5.0, prev_every=4) + singular_commands(v)
        if command_size(c) < M4_INPUT_MAX
    ]
    try:
        elf = m4image.build_image(
            folder,
            m4image.HERE / "crosscheck_main.c",
            tmp / "m4" / v.name,
            headers={"commands.h": m4image.command_table(cmds, v.n)},
            defines=m4image.vehicle_defines(v.name),
        )
        target, _ = m4image.parse_crosscheck(m4image.run_qemu(elf, timeout=300), v.n)
    except (RuntimeError, OSError) as exc:
        return Case(v.name, "agree cortex-m4f", False, str(exc)[:2000], time.perf_counter() - t0)
    host = CBackend(v, files=folder_sources(folder))
    problems, worst = [], 0.0
    for c, t in zip(cmds, target):
        ref = m4image.host_result(host, c)
        if ref["ok"] and t["ok"]:  # the image prints the set-points and poses, not the derived twist/flag
            ref = {k: x for k, x in ref.items() if k in t}
        why, d = agree_results(v, ref, t if t["ok"] else {"ok": False, "error": t["error"]}, "float")
        if why and t["ok"] is False and not t.get("zeroed", True):
            why = "refused without zeroing its outputs"
        if why:
            problems.append(
                f"{json.dumps(c)}: {why.replace('the C (float)', 'the Cortex-M4F').replace('C (float)', 'the Cortex-M4F')}"
            )
        elif d < math.inf:
            worst = max(worst, d)
    return Case(
        v.name,
        "agree cortex-m4f",
        not problems,
        _first(problems),
        time.perf_counter() - t0,
        figures={"commands": len(cmds), "largest |M4 - host C| / (1 + |host|)": worst},
    )


def main_args(args: argparse.Namespace, load: Callable[[str], Vehicle]) -> int:
    """The CLI's verify command (args from argparse; load: path -> Vehicle, raising VehicleError)."""
    vehicles = [load(p) for p in args.vehicles]
    if args.generated is not None and not Path(args.generated).is_dir():
        print(f"wlgen verify: --generated {args.generated}: not a folder", file=sys.stderr)
        return 2
    if not compilers():
        print("wlgen verify: no C compiler found (install gcc or clang)", file=sys.stderr)
        return 2
    prog = _Progress()
    report = verify(
        vehicles,
        generated=args.generated,
        skip_fresh=args.skip_fresh,
        target=args.target,
        n_commands=args.commands,
        seed=args.seed,
        progress=prog,
    )
    prog.done()
    if args.junit:
        tmp = args.junit + ".tmp"
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(report.to_junit())
        os.replace(tmp, args.junit)
    if args.json:
        sys.stdout.write(json.dumps(report.to_json(), indent=1, allow_nan=False, default=_json_default) + "\n")
    else:
        sys.stdout.write(report.summary())
    return 0 if report.ok else 1


def _json_default(x):
    return None
