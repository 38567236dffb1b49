"""The worst-case stack of every public function, from gcc's frame sizes and the call graph.

Every C file a vehicle builds from (its kinematics and runtime, the wl/ library) is compiled with
``-fstack-usage -fcallgraph-info=su`` (gcc >= 10) in every build configuration the docs allow (``configs``:
the host's x86-64 gcc, Cortex-M4F, Cortex-M0+ and RV32IMAC; ``-Os`` and ``-O2``; float and ``WL_DOUBLE``;
``WL_P2A_ENDPOINT_CAP`` from the vehicle's own count to the default), the objects' frames and calls are merged
into one graph, and each public function's deepest path through it is summed.  The analysis refuses
(``StackError``, exit 1) rather than print a number it cannot stand behind:

- a frame gcc calls ``dynamic`` (a VLA or alloca; a ``dynamic,bounded`` frame counts at the bound gcc states);
- a cycle in the call graph (recursion);
- a call through a pointer other than the two kinds the library makes: the vehicle's wheel map
  (``veh->wheels(...)``, bounded by the deepest function whose address the sources take) and the HAL's
  callbacks (``hal.steer_to(...)``, ...);
- a call to a function that no object defines, other than libm, libgcc's arithmetic helpers and
  memset/memcpy/memmove.

Not counted, and named in the report: the HAL callbacks' own frames (firmware code, not the build's), and the
C library's (libm, libgcc, memset/memcpy), which the build does not compile.

Each public function's comment in ``<name>.h`` and ``<name>_runtime.h`` (and ``wl_plan2arc`` in
``wl_plan2arc.h``) states its bound, one line for every vehicle and every configuration above:
``Stack: at most F bytes with float, D with WL_DOUBLE`` (``F + f x WL_P2A_ENDPOINT_CAP`` where the planner's
buffers take part).  ``--check`` compares the measurements with them; tests/test_stack.py does so for the
example vehicles and random ones, and also fails when a bound lies more than ``SLACK`` above every
measurement (a figure that no longer describes the code).  The figures: docs/targets.md.

    python3 -m wlgen.tools.stack generated/*/ --markdown          # the table of docs/targets.md
    python3 -m wlgen.tools.stack vehicles/car4.yaml --target cortex-m4f --opt Os --all
    python3 -m wlgen.tools.stack generated/*/ --check              # exit 1 if a measurement exceeds a bound
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import subprocess
import sys
import tempfile
import threading
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wlgen.codegen.cbuild import LIBRARY_FOLDER, STRICT, BuildError, includes, library_of, vehicle_sources
from wlgen.codegen.emit_c import outputs
from wlgen.frontend.model import VehicleError, load_vehicle
from wlgen.tools import toolchains
from wlgen.tools.toolchains import Target

#: The host build (the machine's gcc, x86-64 on the CI runners): the tests, the simulator, the fuzz harnesses.
HOST = Target("x86-64", "x86-64", "", (), ("gcc",), True)
#: Every target whose stack the headers bound.
TARGETS = {HOST.name: HOST, **toolchains.TARGETS}
#: The optimisation levels the docs build with (docs/targets.md).
OPTS = toolchains.OPTS
PRECISIONS = ("float", "double")
#: WL_P2A_ENDPOINT_CAP: "vehicle" = the vehicle's own <NAME>_P2A_N_ENDPOINTS, the smallest a build of it may
#: set; "default" = not defined, WL_P2A_MAX_ENDPOINTS; a number = that value (where it is not below the
#: vehicle's count).  The planner's frame grows with it: the bound is linear in it (tests/test_stack.py also
#: measures the kink at WL_P2A_MAX_INTERVALS - 1, where one of its buffers stops growing).
CAPS = ("vehicle", "default")
#: A stated bound must lie within this fraction plus SLACK_BYTES of the deepest measurement it covers.
SLACK = 0.10
SLACK_BYTES = 32

_FLOAT_LIBM = (
    "sin cos tan asin acos atan atan2 sqrt exp exp2 expm1 log log2 log10 log1p pow fabs floor ceil trunc round "
    "lround rint lrint nearbyint fmod remainder fmin fmax fdim fma hypot copysign sincos cbrt ldexp frexp scalbn "
    "modf".split()
)
#: libm, float and double: not compiled by the build, their frames are the C library's.
LIBM = frozenset(_FLOAT_LIBM) | frozenset(n + "f" for n in _FLOAT_LIBM)
#: Compiler-generated block copies and fills.
MEM = frozenset({"memset", "memcpy", "memmove"})
#: libgcc's arithmetic helpers (soft float and double, integer division, Thumb-1 switch tables).
_HELPER = re.compile(
    r"^(__aeabi_\w+|__(add|sub|mul|div|neg|eq|ne|lt|le|gt|ge|unord|cmp)[sdt]f[23]|__extendsfdf2|__truncdfsf2"
    r"|__float(un)?[sdt]i[sdt]f|__fix(uns)?[sdt]f[sdt]i|__(u?div|u?mod|mul)[sd]i3|__clz[sd]i2|__ctz[sd]i2"
    r"|__popcount[sd]i2|__gnu_thumb1_case_\w+|__riscv_save_\d+|__riscv_restore_\d+)$"
)
#: gcc's qualifiers of a frame whose size it states: fixed, or adjusted in the body within the stated bytes
#: ("dynamic,bounded": pushes around a call, a realignment).  A bare "dynamic" (a VLA, alloca) has no bound.
BOUNDED = ("static", "dynamic,bounded")

_NODE = re.compile(r'^node: \{ title: "([^"]+)" label: "([^"]*)"', re.M)
_EDGE = re.compile(r'^edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"(?: label: "([^"]*)")?', re.M)
_FRAME = re.compile(r"\\n(\d+) bytes \(([a-z,]+)\)")
INDIRECT = "__indirect_call"
_HAL_CALL = re.compile(r"^[\w.\->\[\]\s]*\bhal\s*(?:\.|->)\s*\w+\s*\(")
_WHEELS_CALL = re.compile(r"^[\w.\->\[\]\s]*(?:\.|->)\s*wheels\s*\(")


class StackError(Exception):
    """The stack cannot be bounded (recursion, a dynamic frame, a call the analysis cannot follow)."""


@dataclass(frozen=True)
class Config:
    target: Target
    opt: str
    precision: str
    cap: str  # "vehicle", "default" or a number
    defines: tuple = ()  # configuration macros of wl_common.h, e.g. ("WL_NO_POSITION",)

    @property
    def label(self) -> str:
        return f"{self.target.title} {self.opt} {self.precision} cap={self.cap}" + "".join(
            f" {d}" for d in self.defines
        )

    def admits(self, folder: Path) -> bool:
        """A wheel-module macro the vehicle needs the code of does not build (its header's #error)."""
        header = (Path(folder) / f"{Path(folder).name}.h").read_text()
        return not any(f'#error "{d} leaves out' in header for d in self.defines)

    def cap_value(self, n_ends: int, default: int) -> int:
        return n_ends if self.cap == "vehicle" else default if self.cap == "default" else int(self.cap)

    def applies(self, n_ends: int) -> bool:
        """A numeric cap below the vehicle's count does not build (its header's #error)."""
        return not self.cap.isdigit() or int(self.cap) >= n_ends

    def flags(self, n_ends: int) -> list:
        out = ["-DWL_DOUBLE"] if self.precision == "double" else []
        if self.cap != "default":
            out.append(f"-DWL_P2A_ENDPOINT_CAP={n_ends if self.cap == 'vehicle' else int(self.cap)}")
        return out + [f"-D{d}" for d in self.defines]


def configs(
    targets: Iterable[str] | None = None,
    opts: Iterable[str] | None = None,
    precisions: Iterable[str] | None = None,
    caps: Iterable[str] | None = None,
    defines: Iterable[tuple] | None = None,
) -> list:
    """Every combination of the given (default: all) targets, levels, precisions, caps and sets of
    configuration macros (default: none)."""
    return [
        Config(TARGETS[t], o, p, c, tuple(d))
        for t in (targets or TARGETS)
        for o in (opts or OPTS)
        for p in (precisions or PRECISIONS)
        for c in (caps or CAPS)
        for d in (defines or [()])
    ]


# ------------------------------------------------------------------ the graph
@dataclass
class Graph:
    """Own frames (bytes) and calls of a set of objects.  A function is named as in gcc's .ci files: the plain
    name for an external one; a static one "file:name", made unique per object as "#tag:file:name"."""

    frames: dict = field(default_factory=dict)  # key -> bytes
    where: dict = field(default_factory=dict)  # key -> "file:line:col" of the definition
    calls: dict = field(default_factory=dict)  # key -> [(callee key, "file:line:col" of the call or "")]
    sources: dict = field(default_factory=dict)  # key -> the .c it was compiled from

    def merge(self, other: Graph) -> Graph:
        twice = sorted(set(self.frames) & set(other.frames))
        if twice:
            raise StackError(f"{twice[0]} defined twice ({self.where[twice[0]]}, {other.where[twice[0]]})")
        return Graph(
            {**self.frames, **other.frames},
            {**self.where, **other.where},
            {**self.calls, **other.calls},
            {**self.sources, **other.sources},
        )


def name_of(key: str) -> str:
    return key.rsplit(":", 1)[-1]


def read_object(ci: Path, su: Path | None, src: Path, tag: str) -> Graph:
    """The frames and calls gcc wrote for one object: its .ci (-fcallgraph-info=su), checked against its .su
    (-fstack-usage) when given.  StackError for a frame without a bound."""
    text = Path(ci).read_text()
    su_frames = set()
    if su is not None:
        for line in Path(su).read_text().splitlines():
            loc_name, size, kind = line.rsplit("\t", 2)
            if kind not in BOUNDED:
                raise StackError(f"{loc_name}: frame {size} bytes ({kind}): a VLA or alloca, no bound")
            su_frames.add((loc_name.rsplit(":", 1)[0], int(size), kind))

    def key(title: str) -> str:
        return f"#{tag}:{title}" if ":" in title else title

    g = Graph()
    for m in _NODE.finditer(text):
        title, label = m.group(1), m.group(2)
        f = _FRAME.search(label)
        if f is None:
            continue  # a declaration: defined in another object, or nowhere (the C library)
        parts = label.split("\\n")
        loc = parts[1] if len(parts) > 2 else "?"
        nbytes, kind = int(f.group(1)), f.group(2)
        if kind not in BOUNDED:
            raise StackError(f"{loc}: {parts[0]}: frame {nbytes} bytes ({kind}): a VLA or alloca, no bound")
        if su is not None and (loc, nbytes, kind) not in su_frames:
            raise StackError(f"{loc}: {parts[0]}: {nbytes} bytes ({kind}) in the .ci, not in the .su")
        k = key(title)
        g.frames[k], g.where[k], g.sources[k] = nbytes, loc, Path(src)
        g.calls.setdefault(k, [])
    for m in _EDGE.finditer(text):
        g.calls.setdefault(key(m.group(1)), []).append((key(m.group(2)), m.group(3) or ""))
    return g


def _source_at(loc: str, length: int = 240) -> str:
    """The source text from file:line:col on (what a call's location points at)."""
    m = re.match(r"^(.*):(\d+):(\d+)$", loc)
    if not m:
        return ""
    try:
        lines = Path(m.group(1)).read_text().splitlines()
    except OSError:
        return ""
    i, col = int(m.group(2)) - 1, int(m.group(3)) - 1
    if not 0 <= i < len(lines):
        return ""
    return " ".join([lines[i][col:], *lines[i + 1 : i + 4]])[:length]


def strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return re.sub(r'"(\\.|[^"\\])*"', '""', text)


def address_taken(g: Graph) -> list:
    """The functions whose address the sources take (the name used other than in a call or its own
    declaration): what a call through the vehicle descriptor's wheel map may reach."""
    texts: dict[Path, str] = {}
    out = []
    for k, src in g.sources.items():
        if src not in texts:
            texts[src] = strip_comments(src.read_text())
        if re.search(rf"\b{re.escape(name_of(k).split('.')[0])}\b(?!\s*\()", texts[src]):
            out.append(k)
    return sorted(out)


def is_library(sym: str) -> bool:
    """A function the build calls but does not compile: libm, libgcc, memset/memcpy/memmove."""
    return sym in LIBM or sym in MEM or bool(_HELPER.match(sym))


@dataclass(frozen=True)
class Worst:
    bytes: int
    path: tuple  # the names along the deepest path, the function first
    excluded: frozenset  # what the paths call whose own frames are not counted: "HAL", libm and helper names


def worst_paths(g: Graph) -> dict:
    """{key: Worst} for every function of g.  StackError on recursion or a call it cannot bound."""
    targets = address_taken(g)
    memo: dict[str, Worst] = {}
    active: list[str] = []

    def callees(k: str):
        for callee, loc in g.calls.get(k, ()):
            if callee == INDIRECT:
                text = _source_at(loc)
                if _HAL_CALL.match(text):
                    yield None, "HAL"
                elif _WHEELS_CALL.match(text) and targets:
                    for t in targets:
                        yield t, None
                else:
                    raise StackError(
                        f"{loc or g.where[k]}: {name_of(k)} calls through a pointer the analysis cannot bound"
                        f" ({text[:60].strip()!r})"
                    )
            elif callee in g.frames:
                yield callee, None
            elif is_library(callee):
                yield None, callee
            else:
                raise StackError(f"{g.where[k]}: {name_of(k)} calls {callee}, which no object of the build defines")

    def walk(k: str) -> Worst:
        if k in memo:
            return memo[k]
        if k in active:
            cycle = [name_of(x) for x in active[active.index(k) :]] + [name_of(k)]
            raise StackError(f"{g.where[k]}: recursion, no bound: {' -> '.join(cycle)}")
        active.append(k)
        deepest: Worst | None = None
        excluded: set = set()
        for callee, ext in callees(k):
            if callee is None:
                excluded.add(ext)
                continue
            w = walk(callee)
            excluded |= w.excluded
            if deepest is None or w.bytes > deepest.bytes:
                deepest = w
        active.pop()
        memo[k] = Worst(
            g.frames[k] + (deepest.bytes if deepest else 0),
            (name_of(k), *(deepest.path if deepest else ())),
            frozenset(excluded),
        )
        return memo[k]

    for k in g.frames:
        walk(k)
    return memo


# ------------------------------------------------------------------ building
def n_endpoints(folder: Path) -> int:
    """<NAME>_P2A_N_ENDPOINTS of a generated vehicle folder."""
    header = Path(folder) / f"{Path(folder).name}.h"
    m = re.search(r"^#define \w+_P2A_N_ENDPOINTS (\d+)$", header.read_text(), re.M)
    if not m:
        raise BuildError(f"{header}: no _P2A_N_ENDPOINTS")
    return int(m.group(1))


def default_cap(folder: Path) -> int:
    """WL_P2A_MAX_ENDPOINTS of the folder's library (the cap when WL_P2A_ENDPOINT_CAP is not defined)."""
    m = re.search(r"^#define WL_P2A_MAX_ENDPOINTS (\d+)$", (library_of(folder) / "wl_abi.h").read_text(), re.M)
    if not m:
        raise BuildError(f"{library_of(folder)}/wl_abi.h: no WL_P2A_MAX_ENDPOINTS")
    return int(m.group(1))


def declared(header: Path, prefix: str) -> list:
    """The functions a header declares whose names start with prefix, in file order."""
    code = re.sub(r"^\s*#.*$", " ", strip_comments(Path(header).read_text()), flags=re.M)
    out: list[str] = []
    for m in re.finditer(rf"\b({re.escape(prefix)}\w+)\s*\(", code):
        if m.group(1) not in out:
            out.append(m.group(1))
    return out


def public_functions(folder: Path) -> list:
    """The functions <name>.h and <name>_runtime.h declare, in file order."""
    folder = Path(folder)
    out: list[str] = []
    for h in (folder / f"{folder.name}.h", folder / f"{folder.name}_runtime.h"):
        if h.exists():
            out += [f for f in declared(h, folder.name + "_") if f not in out]
    return out


class Builder:
    """Compiles and reads objects; an object whose preprocessed source, target and level it has seen is read
    once (the library's files are shared by every vehicle, and most do not depend on the cap)."""

    def __init__(self, workdir: Path, jobs: int | None = None):
        self.workdir = Path(workdir)
        self.jobs = jobs or min(2, os.cpu_count() or 1)
        self._lock = threading.Lock()
        self._done: dict[Any, Future] = {}

    def _once(self, key: Any, make: Callable[[], Any]) -> Any:
        with self._lock:
            fut = self._done.get(key)
            mine = fut is None
            if fut is None:
                fut = self._done[key] = Future()
        if mine:
            try:
                fut.set_result(make())
            except BaseException as exc:
                fut.set_exception(exc)
        return fut.result()

    def compile(self, target: Target, opt: str, flags: Sequence[str], folder: Path, src: Path) -> Graph:
        """The graph of one object of folder's build (src compiled with the strict warning set)."""
        base = [target.cc, *target.flags(), *STRICT, opt, *flags, *includes(folder)]

        def preprocess() -> str:
            pre = subprocess.run([*base, "-E", str(src)], capture_output=True, text=True)
            if pre.returncode != 0:
                raise BuildError(f"{target.title} {opt} {' '.join(flags)}: {src.name}:\n{pre.stderr}")
            return hashlib.sha256("\0".join([target.name, opt, pre.stdout]).encode()).hexdigest()[:20]

        digest = self._once(("E", *base, str(src)), preprocess)

        def make() -> Graph:
            out = self.workdir / digest
            out.mkdir(parents=True, exist_ok=True)
            obj = out / (src.stem + ".o")
            if not (obj.exists() and obj.with_suffix(".ci").exists() and obj.with_suffix(".su").exists()):
                cmd = [*base, "-fstack-usage", "-fcallgraph-info=su", "-c", str(src), "-o", str(obj)]
                r = subprocess.run(cmd, capture_output=True, text=True, cwd=out)
                if r.returncode != 0:
                    raise BuildError(f"{target.title} {opt} {' '.join(flags)}: {src.name}:\n{r.stderr}")
            return read_object(obj.with_suffix(".ci"), obj.with_suffix(".su"), src, digest)

        return self._once(digest, make)

    def graph(self, folder: Path, cfg: Config) -> Graph:
        folder = Path(folder).resolve()
        flags = cfg.flags(n_endpoints(folder))
        g = Graph()
        for src in [*vehicle_sources(folder), *sorted(library_of(folder).glob("*.c"))]:
            g = g.merge(self.compile(cfg.target, cfg.opt, flags, folder, src))
        return g

    def measure_one(self, folder: Path, cfg: Config) -> Measure:
        folder = Path(folder).resolve()
        worst = worst_paths(self.graph(folder, cfg))
        n = n_endpoints(folder)
        return Measure(
            folder.name,
            folder,
            cfg,
            cfg.cap_value(n, default_cap(folder)),
            {k: w for k, w in worst.items() if ":" not in k},  # the external functions: what a header declares
        )

    def measure(self, folders: Sequence[Path], cfgs: Sequence[Config]) -> list:
        """[Measure] of every folder in every configuration that applies to it, jobs compilers at a time."""
        jobs = [(Path(f), c) for f in folders for c in cfgs if c.applies(n_endpoints(Path(f))) and c.admits(Path(f))]
        with ThreadPoolExecutor(self.jobs) as pool:
            return list(pool.map(lambda fc: self.measure_one(*fc), jobs))


@dataclass
class Measure:
    vehicle: str
    folder: Path
    cfg: Config
    cap: int  # the value of WL_P2A_ENDPOINT_CAP in this build
    worst: dict  # function name -> Worst


# ------------------------------------------------------------------ the bounds the headers state
@dataclass(frozen=True)
class Bound:
    base: int
    per_cap: int = 0  # bytes per unit of WL_P2A_ENDPOINT_CAP

    def at(self, cap: int) -> int:
        return self.base + self.per_cap * cap

    def __str__(self) -> str:
        return f"{self.base}" + (f" + {self.per_cap} x cap" if self.per_cap else "")


_TERM = r"(\d+)(?: \+ (\d+) x WL_P2A_ENDPOINT_CAP)?"
STATED = re.compile(rf"Stack: at most {_TERM} bytes with float, {_TERM} with WL_DOUBLE")


def stated_bounds(header: Path, prefix: str) -> dict:
    """{function: {"float": Bound, "double": Bound}}: the Stack: line of the comment just before each
    declaration of a function whose name starts with prefix."""
    text = Path(header).read_text()
    out: dict = {}
    pending = None
    for m in re.finditer(r"/\*.*?\*/|\b(" + re.escape(prefix) + r"\w+)\s*\(|;", text, re.S):
        if m.group(0).startswith("/*"):
            s = STATED.search(" ".join(re.sub(r"^\s*\*", " ", m.group(0), flags=re.M).split()))
            pending = s and {
                "float": Bound(int(s.group(1)), int(s.group(2) or 0)),
                "double": Bound(int(s.group(3)), int(s.group(4) or 0)),
            }
        elif m.group(0) == ";":
            pending = None
        elif pending and m.group(1) not in out:
            out[m.group(1)] = pending
    return out


def bounds_of(folder: Path) -> dict:
    """Every stated bound a vehicle folder's build carries: its two headers' and the library's."""
    folder = Path(folder)
    out: dict = {}
    for h in (folder / f"{folder.name}.h", folder / f"{folder.name}_runtime.h"):
        if h.exists():
            out.update(stated_bounds(h, folder.name + "_"))
    for h in sorted(library_of(folder).glob("*.h")):
        out.update(stated_bounds(h, "wl_"))
    return out


def short(fn: str, vehicle: str) -> str:
    """A vehicle's function by its name without the vehicle (the same bound for every vehicle)."""
    return fn[len(vehicle) + 1 :] if fn.startswith(vehicle + "_") else fn


def check(measures: Sequence[Measure], slack: float | None = None) -> list:
    """Problems: a public function without a bound, a measurement above its bound, and (slack given) a bound
    more than slack (a fraction) plus SLACK_BYTES above every measurement it covers."""
    problems: list[str] = []
    tight: dict = {}  # (function, precision) -> (the smallest room, where)
    folders = {m.vehicle: m.folder for m in measures}
    bounds = {v: bounds_of(f) for v, f in folders.items()}
    for v, f in folders.items():
        problems += [
            f"{v}: {fn}: the header states no stack bound" for fn in public_functions(f) if fn not in bounds[v]
        ]
    for m in measures:
        for fn, bound in bounds[m.vehicle].items():
            w = m.worst.get(fn)
            if w is None:
                continue
            b = bound[m.cfg.precision].at(m.cap)
            where = f"{m.vehicle} {m.cfg.label} ({m.cap})"
            if w.bytes > b:
                problems.append(
                    f"{fn}: {w.bytes} bytes on {where}, above the {b} its header states "
                    f"(deepest path {' -> '.join(w.path)})"
                )
            room = b - w.bytes * (1 + (slack or 0)) - SLACK_BYTES
            key = (short(fn, m.vehicle), m.cfg.precision)
            if key not in tight or room < tight[key][0]:
                tight[key] = (room, b, w.bytes, where)
    if slack is not None:
        for (fn, prec), (room, b, got, where) in sorted(tight.items()):
            if room > 0:
                problems.append(
                    f"{fn} ({prec}): the header's bound is {b} bytes where the deepest measurement is {got} "
                    f"({where}): more than {slack:.0%} + {SLACK_BYTES} bytes above it; lower it"
                )
    return problems


# ------------------------------------------------------------------ the report
def _table(rows: list, header: list, markdown: bool) -> str:
    cells = [header] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    right = [i > 0 and all(re.fullmatch(r"[\d ,+x-]*\d[\d ,]*|-", r[i]) for r in cells[1:]) for i in range(len(header))]

    def fmt(r):
        cols = [c.rjust(w) if ra else c.ljust(w) for c, w, ra in zip(r, widths, right)]
        return ("| " + " | ".join(cols) + " |") if markdown else "  ".join(cols).rstrip()

    sep = (
        "|" + "|".join(("-" * (w + 1) + ":") if ra else ("-" * (w + 2)) for w, ra in zip(widths, right)) + "|"
        if markdown
        else "  ".join("-" * w for w in widths)
    )
    return "\n".join([fmt(cells[0]), sep, *[fmt(r) for r in cells[1:]]])


def _not_counted(excluded: Iterable[str]) -> str:
    kinds = set()
    for e in excluded:
        kinds.add("HAL" if e == "HAL" else "libm" if e in LIBM else "memset" if e in MEM else "libgcc")
    return " ".join(k for k in ("HAL", "libm", "libgcc", "memset") if k in kinds) or "-"


def _span(values: set) -> str:
    """One value, or the smallest and the largest of several (the vehicles' bounds)."""
    if len(values) == 1:
        return str(next(iter(values)))
    if not all(str(v).isdigit() for v in values):  # bounds with a per-cap term (a vehicle with steering-axis offsets)
        return ", ".join(sorted(str(v) for v in values))
    nums = sorted(int(v) for v in values)
    return f"{nums[0]}-{nums[-1]}"


def format_summary(measures: Sequence[Measure], markdown: bool = False) -> str:
    """One row per public function (and per cap where the planner takes part): the deepest float measurement
    per target (over the vehicles and levels), the deepest with WL_DOUBLE, the headers' bounds (the smallest
    and the largest of the vehicles' where they differ)."""
    targets = [t for t in TARGETS.values() if any(m.cfg.target == t for m in measures)]
    rows: dict = {}
    order: list = []
    for m in measures:
        bounds = bounds_of(m.folder)
        for fn in public_functions(m.folder):
            if fn not in m.worst:
                continue
            s = short(fn, m.vehicle)
            bound = bounds.get(fn)
            scaled = bool(bound and (bound["float"].per_cap or bound["double"].per_cap))
            cap = "" if not scaled else "vehicle" if m.cfg.cap == "vehicle" else str(m.cap)
            key = (s, cap)
            if key not in rows:
                rows[key] = {"bounds": {"float": set(), "double": set()}, "cells": {}, "ex": set()}
                order.append(key)
            r = rows[key]
            if bound is not None:
                for prec in PRECISIONS:
                    b = bound[prec]
                    r["bounds"][prec].add(str(b) if scaled and cap == "vehicle" else str(b.at(m.cap)))
            col = m.cfg.target.name if m.cfg.precision == "float" else "double"
            r["cells"][col] = max(r["cells"].get(col, 0), m.worst[fn].bytes)
            r["ex"] |= m.worst[fn].excluded
    out = []
    for s, cap in order:
        r = rows[(s, cap)]
        label = s if not cap else f"{s}, cap = the vehicle's" if cap == "vehicle" else f"{s}, cap = {cap}"
        stated = " / ".join(_span(r["bounds"][p]) for p in PRECISIONS) if r["bounds"]["float"] else "-"
        out.append(
            [
                label,
                *[r["cells"].get(t.name, "-") for t in targets],
                r["cells"].get("double", "-"),
                stated,
                _not_counted(r["ex"]),
            ]
        )
    return _table(
        out,
        ["function", *[f"{t.title} float" for t in targets], "double, any", "header: float / double", "not counted"],
        markdown,
    )


def format_all(measures: Sequence[Measure], markdown: bool = False) -> str:
    """Every configuration: one row per vehicle and function, one column per configuration."""
    labels: list[str] = []
    rows: dict = {}
    for m in measures:
        if m.cfg.label not in labels:
            labels.append(m.cfg.label)
        for fn in public_functions(m.folder):
            if fn in m.worst:
                rows.setdefault((m.vehicle, fn), {})[m.cfg.label] = m.worst[fn].bytes
    return _table(
        [[v, short(fn, v), *[cols.get(lab, "-") for lab in labels]] for (v, fn), cols in rows.items()],
        ["vehicle", "function", *labels],
        markdown,
    )


# ------------------------------------------------------------------ command line
def resolve(inputs: Sequence[str], tmp: Path) -> list:
    """Vehicle files are generated into tmp; generated folders are used as they are (wl/ skipped)."""
    folders = []
    for item in inputs:
        p = Path(item)
        if p.is_dir():
            if p.name == LIBRARY_FOLDER:
                continue
            if not (p / f"{p.name}.h").exists():
                raise SystemExit(f"wlgen stack: {p}: not a generated vehicle folder (no {p.name}.h)")
            folders.append(p)
            continue
        v = load_vehicle(str(p), os.path.normpath(str(p)))
        for rel, text in outputs([v]).items():
            path = tmp / "src" / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        folders.append(tmp / "src" / v.name)
    return folders


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m wlgen.tools.stack", description=__doc__.split("\n\n")[0])
    p.add_argument("inputs", nargs="+", metavar="VEHICLE.yaml|FOLDER")
    p.add_argument("--target", action="append", choices=list(TARGETS), help="repeatable; default: all")
    p.add_argument("--opt", action="append", choices=[o.lstrip("-") for o in OPTS], help="repeatable; default: all")
    p.add_argument("--precision", action="append", choices=PRECISIONS, help="repeatable; default: both")
    p.add_argument(
        "--cap",
        action="append",
        help="WL_P2A_ENDPOINT_CAP: vehicle, default or a number (repeatable; default: the first two)",
    )
    p.add_argument("--all", action="store_true", help="one column per configuration and vehicle")
    p.add_argument("--check", action="store_true", help="exit 1 if a measurement exceeds its header's bound")
    p.add_argument("--markdown", action="store_true", help="Markdown tables")
    p.add_argument("--jobs", type=int, default=None, help="compilers at once (default 2)")
    args = p.parse_args(argv)
    for c in args.cap or ():
        if c not in CAPS and not c.isdigit():
            p.error(f"--cap {c}: vehicle, default or a number")
    wanted = args.target or list(TARGETS)
    missing = {t: toolchains.probe(TARGETS[t]) for t in wanted if t != HOST.name}
    missing = {t: why for t, why in missing.items() if why}
    for t, why in missing.items():
        print(f"wlgen stack: {t} not measured: {why}", file=sys.stderr)
    if missing and args.target:
        return 1
    cfgs = configs(
        [t for t in wanted if t not in missing],
        ["-" + o for o in args.opt] if args.opt else None,
        args.precision,
        args.cap,
    )
    with tempfile.TemporaryDirectory(prefix="wlgen-stack-") as tmp_name:
        tmp = Path(tmp_name)
        try:
            folders = resolve(args.inputs, tmp)
        except VehicleError as exc:
            print(f"wlgen: error: {exc}", file=sys.stderr)
            return 2
        try:
            measures = Builder(tmp / "obj", args.jobs).measure(folders, cfgs)
        except (StackError, BuildError) as exc:
            print(f"wlgen stack: {exc}", file=sys.stderr)
            return 1
        print(
            "Worst-case stack of each public function, bytes: gcc's frames (-fstack-usage) summed along the deepest"
            " path of the call graph; the own frames of what the last column names are not counted (the HAL"
            " callbacks, the C library).\n"
        )
        print(format_all(measures, args.markdown) if args.all else format_summary(measures, args.markdown))
        if args.check:
            problems = check(measures)
            for line in problems:
                print(f"  FAIL {line}")
            print("\nThe headers' bounds: " + ("all hold" if not problems else f"{len(problems)} FAILED"))
            return 1 if problems else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
