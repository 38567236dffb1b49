#!/usr/bin/env python3
"""Footprint of linked firmware images (issue 23 points 3 and 5): what wlgen costs in flash per configuration
and target, against the budgets, with the libm and libgcc floating-point symbols that got linked; and the
instructions per call on an FPU-less core (Cortex-M0, QEMU microbit).

    python3 bench/footprint.py                                  # vehicles/*.yaml, every target, ~2 min
    python3 bench/footprint.py my_rover.yaml --target cortex-m4f --quick

Per vehicle (generated in a temporary folder with `wlgen generate`), target and configuration, a firmware
(bench/footprint_main.c) calls exactly the configuration's functions with volatile inputs; it is linked at -Os
with -ffunction-sections -fdata-sections -Wl,--gc-sections against the target's C library (newlib-nano on
Cortex-M, picolibc on RV32IMAC), libm and libgcc, and its .text + .rodata + .data (``size -A``) minus the
empty image's (the same main() returning 0, the same start-up and HAL) is the figure.  The link map splits the
figure by origin (wl library, vehicle, libm, libc, libgcc, the firmware's calls); nm names the libm and libgcc
floating-point symbols in the image.  Configurations (the -D flags are the configuration macros of
wl_common.h; a build without them ignores them):

* velocity IK + forward kinematics: ``<name>_velocity``, ``_wheels_to_twist``; -DWL_NO_POSITION
* velocity driving: ``<name>_velocity``, ``_twist``, ``_wheels_to_twist``, ``_odometry_step``; -DWL_NO_POSITION
* runtime, velocity: ``_rt_init``, ``_rt_velocity``, ``_rt_step``, ``_rt_stop``, ``_rt_pose`` through a HAL
  (velocity commands); -DWL_NO_POSITION
* position, no 2-arc: velocity + ``_arc``, ``_turn``, ``_crab``, ``_move`` + the runtime with
  ``_rt_position``; -DWL_NO_TWO_ARC
* everything: every public function, ``_two_arc`` included
* a second vehicle adds: everything for two vehicles (the vehicle and a renamed copy of it) minus everything
  for one; the library is linked once

Budgets (for a 6-wheel vehicle): velocity IK + forward kinematics <= 4 KiB, runtime velocity <= 8 KiB,
everything <= 16 KiB, a second vehicle <= 2 KiB; printed for every vehicle, judged on the 6-wheel ones, on what
wlgen links: the image above the empty one less the firmware's own calls (the "firmware" part: the code of
footprint_main.c that calls the functions, which a firmware has whatever library it calls), i.e. library,
vehicle, libm, libc and libgcc.  Both figures are printed.

Speed on the Cortex-M0 (--no-speed to leave it out): bench/perf_driver.c (the driver of bench/perf.py, the
same command sets, goals and seeds) built for -mcpu=cortex-m0plus at -Os and run on QEMU ``microbit``
(Cortex-M0, ARMv6-M: the M0+'s instruction set) with ``-icount shift=0``: SysTick counts the 16 MHz clock of
that virtual time (62.5 instructions a tick, calibrated in the image).  Per 6-wheel vehicle: ``_velocity``,
``_two_arc`` (worst and median over the goals) and ``_rt_step`` in steady velocity driving; then one run with
QEMU's per-instruction trace (``-singlestep -d exec,nochain``, a few commands and goals) splits each call's
instructions by the function executing them: the share in soft-float helpers (libgcc), libm and wlgen.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
for _p in (ROOT, ROOT / "targets", HERE):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

from wlgen.codegen import cbuild  # noqa: E402
from wlgen.codegen.cbuild import BuildError  # noqa: E402
from wlgen.tools import size, toolchains  # noqa: E402

KIB = 1024
#: configuration key: (title, FP_CONFIG of footprint_main.c, -D flags, budget in bytes or None)
CONFIGS = {
    "ik_fk": ("velocity IK + forward kinematics", 5, ("-DWL_NO_POSITION",), 4 * KIB),
    "velocity": ("velocity driving", 1, ("-DWL_NO_POSITION",), None),
    "rt_velocity": ("runtime, velocity", 2, ("-DWL_NO_POSITION",), 8 * KIB),
    "position": ("position, no 2-arc", 3, ("-DWL_NO_TWO_ARC",), None),
    "everything": ("everything", 4, (), 16 * KIB),
}
SECOND = ("a second vehicle adds", 2 * KIB)
#: A float build links none of these (issue 23 point 1); __ieee754_* by prefix.
FORBIDDEN = frozenset("sinf cosf tanf atan2f atanf asinf acosf fmodf expf logf powf hypotf".split())
FORBIDDEN_PREFIXES = ("__ieee754_",)
#: ... and, where the FPU has a square root instruction, not sqrtf either.
FORBIDDEN_HARD_FLOAT = frozenset({"sqrtf"})
#: The flags of the footprint images on top of the target's.
SECTION_FLAGS = ("-ffunction-sections", "-fdata-sections")
ORIGINS = ("wl library", "vehicle", "firmware", "libm", "libc", "libgcc")


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def libc_flags(t: toolchains.Target) -> tuple:
    """The C library of the image: newlib-nano on arm-none-eabi (the target's own selection otherwise)."""
    return ("--specs=nano.specs",) if t.prefix == "arm-none-eabi-" else ()


def forbidden(sym: str, t: toolchains.Target) -> bool:
    """sym must not be in a float image of target t."""
    return sym in FORBIDDEN or sym.startswith(FORBIDDEN_PREFIXES) or (t.hard_float and sym in FORBIDDEN_HARD_FLOAT)


# ---------------------------------------------------------------- vehicles
def generate(paths: list, out: Path, second: bool = True) -> list:
    """Generate every vehicle file into out with `wlgen generate` (and, with second, a copy renamed
    <name>b: the second vehicle); [(name, second name or None, wheels, wheel-module macros)]: the macros are
    those a firmware for the vehicle defines to leave out what it does not use (emit_c.leave_out_macros)."""
    from wlgen.codegen.emit_c import leave_out_macros
    from wlgen.frontend.model import load_vehicle

    out.mkdir(parents=True, exist_ok=True)
    files, rows = [], []
    for p in paths:
        p = Path(p)
        v = load_vehicle(str(p), str(p))
        files.append(p)
        twin = None
        if second:
            twin = v.name + "b"
            text = re.sub(rf"(?m)^name:\s*['\"]?{re.escape(v.name)}['\"]?\s*$", f"name: {twin}", p.read_text())
            if f"name: {twin}" not in text:
                raise BuildError(f"{p}: cannot rename the vehicle (no top-level 'name: {v.name}' line)")
            copy = out.parent / "vehicles" / f"{twin}.yaml"
            copy.parent.mkdir(parents=True, exist_ok=True)
            copy.write_text(text)
            files.append(copy)
        rows.append((v.name, twin, v.n, tuple(f"-D{m}" for m in leave_out_macros([v]))))
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "generate", *map(str, files), "-o", str(out)],
        cwd=str(ROOT),
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        raise BuildError(f"wlgen generate failed:\n{r.stdout}{r.stderr}")
    return rows


# ---------------------------------------------------------------- images
def build_image(
    gen: Path, vehicles: list, t: toolchains.Target, config: int, defines: tuple, work: Path, opt: str = "-Os"
) -> Path:
    """Link footprint_main.c (FP_CONFIG config) for the vehicles (names of folders of gen, the first one's
    wl library) with the start-up; the ELF (and its .map beside it)."""
    work.mkdir(parents=True, exist_ok=True)
    extra = (*SECTION_FLAGS, *defines)
    objs: list = []
    for k, name in enumerate(vehicles):
        got = size.compile_folder(gen / name, t, opt, work / name, extra=extra, callgraph=False)
        objs += [o.obj for o in got if k == 0 or not size.is_shared(o.part)]
    inc = [f for name in vehicles for f in cbuild.includes(gen / name)]
    veh = [f"-DVEH={vehicles[0]}"] + ([f"-DVEH2={vehicles[1]}"] if len(vehicles) > 1 else [])
    for src in (HERE / "footprint_main.c", HERE / "footprint_startup.c"):
        obj = work / (src.stem + ".o")
        cmd = [
            t.cc,
            *t.flags(),
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            opt,
            *extra,
            f"-DFP_CONFIG={config}",
            *veh,
            *inc,
            "-c",
            str(src),
            "-o",
            str(obj),
        ]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise BuildError(f"{t.title}: {' '.join(cmd)}\n{r.stderr}")
        objs.append(obj)
    elf = work / "image.elf"
    cmd = [
        t.cc,
        *t.flags(),
        *libc_flags(t),
        "-nostartfiles",
        "-Wl,-e,fp_reset",
        "-Wl,--gc-sections",
        f"-Wl,-Map={work / 'image.map'}",
        *map(str, objs),
        "-lm",
        "-lc",
        "-lgcc",
        "-o",
        str(elf),
    ]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise BuildError(f"{t.title}: linking failed: {' '.join(cmd)}\n{r.stderr}")
    return elf


def flash_of(t: toolchains.Target, elf: Path) -> int:
    """.text + .rodata + .data of a linked image (size -A)."""
    c = size.classify(size.sections(t, elf))
    return c["code"] + c["rodata"] + c["data"]


_MAP_ENTRY = re.compile(r"^ (\S+)?\s+0x([0-9a-fA-F]+)\s+0x([0-9a-fA-F]+)\s+(\S.*)$")


def map_sections(map_file: Path) -> list:
    """[(address, size, input file)] of every input section the link kept in a flash output section
    (.text, .rodata, .data and their RISC-V small-data kin), from the GNU ld map."""
    out, pending, counted, started = [], None, False, False
    for line in map_file.read_text(errors="replace").splitlines():
        if not started:
            started = line.startswith("Linker script and memory map")
            continue
        if line and not line[0].isspace():
            sec = line.split()[0]
            counted = sec.startswith((".text", ".rodata", ".srodata", ".data", ".sdata"))
            pending = None
            continue
        m = _MAP_ENTRY.match(line)
        if m:
            name = m.group(1) or pending
            pending = None
            if name and counted and not name.startswith("*") and int(m.group(3), 16):
                out.append((int(m.group(2), 16), int(m.group(3), 16), m.group(4).strip()))
            continue
        s = line.strip()
        pending = s if (s.startswith(".") and " " not in s) else None
    return out


def origin(path: str, vehicles: list, objdir: Path) -> str:
    """Which of ORIGINS an input file of the link is."""
    base = os.path.basename(path)
    if "libgcc" in base:
        return "libgcc"
    if "(" in base:  # archive(member)
        arch, member = base.split("(", 1)
        if arch.startswith("libm") or re.match(r"(libm_|lib_a-[sekw]f_|[sekw]f_|libm-)", member):
            return "libm"
        return "libc"
    stem = Path(base).stem
    if stem in ("footprint_main", "footprint_startup"):
        return "firmware"
    if stem.startswith("wl_"):
        return "wl library"
    if any(stem == v or stem.startswith(v + "_") for v in vehicles):
        return "vehicle"
    return "libc" if ".a" in base else "firmware"


def by_origin(map_file: Path, vehicles: list) -> dict:
    out = dict.fromkeys(ORIGINS, 0)
    for _, n, f in map_sections(map_file):
        out[origin(f, vehicles, map_file.parent)] += n
    return out


def float_symbols(t: toolchains.Target, elf: Path, map_file: Path, vehicles: list) -> dict:
    """{'libm': {name: bytes}, 'libgcc': {name: bytes}}: the floating-point functions and tables of libm and
    libgcc in the image (libgcc's integer helpers left out)."""
    spans = [(a, a + n, origin(f, vehicles, map_file.parent)) for a, n, f in map_sections(map_file)]
    r = subprocess.run([t.tool("nm"), "-S", str(elf)], capture_output=True, text=True, check=True)
    out: dict = {"libm": {}, "libgcc": {}}
    for line in r.stdout.splitlines():
        parts = line.split()
        if len(parts) != 4 or parts[2] not in "TtRrDdWw":
            continue
        addr, n, sym = int(parts[0], 16), int(parts[1], 16), parts[3]
        where = next((o for lo, hi, o in spans if lo <= addr < hi), None)
        if where == "libm" or (where is None and (sym in size.LIBM_FLOAT or sym.startswith("__ieee754_"))):
            out["libm"][sym] = n
        elif where == "libgcc" and not size._INT_HELPER.match(sym):
            out["libgcc"][sym] = n
    return out


@dataclass
class Row:
    vehicle: str
    wheels: int
    target: toolchains.Target
    config: str
    bytes: int
    budget: int | None
    parts: dict = field(default_factory=dict)
    symbols: dict = field(default_factory=dict)

    @property
    def title(self) -> str:
        return CONFIGS[self.config][0] if self.config in CONFIGS else SECOND[0]

    @property
    def bad(self) -> list:
        return sorted(s for s in self.symbols.get("libm", {}) if forbidden(s, self.target))

    @property
    def wlgen(self) -> int:
        """What wlgen links: the bytes above the empty image less the firmware's own calls."""
        return self.bytes - self.parts.get("firmware", 0)

    @property
    def verdict(self) -> str:
        if self.budget is None:
            return "-"
        return ("met" if self.wlgen <= self.budget else "not met") + ("" if self.wheels == 6 else " (not 6 wheels)")


def measure_vehicle(
    gen: Path, name: str, twin: str | None, wheels: int, t: toolchains.Target, work: Path, wheel_macros: tuple = ()
) -> list:
    """The rows of one vehicle on one target: every configuration, then what the second vehicle adds; every
    image with wheel_macros (the -D flags of the wheel-module macros the vehicle allows) added."""
    base = work / t.name / name
    empty = build_image(gen, [name], t, 0, wheel_macros, base / "empty")
    e_flash, e_parts = flash_of(t, empty), by_origin(empty.with_suffix(".map"), [name])
    rows, everything = [], None
    for key, (_, cfg, defines, budget) in CONFIGS.items():
        elf = build_image(gen, [name], t, cfg, (*defines, *wheel_macros), base / key)
        m = elf.with_suffix(".map")
        parts = {o: n - e_parts[o] for o, n in by_origin(m, [name]).items()}
        row = Row(name, wheels, t, key, flash_of(t, elf) - e_flash, budget, parts, float_symbols(t, elf, m, [name]))
        rows.append(row)
        if key == "everything":
            everything = (flash_of(t, elf), by_origin(m, [name]))
    if twin and everything:
        elf = build_image(gen, [name, twin], t, 4, wheel_macros, base / "two")
        m = elf.with_suffix(".map")
        parts = {o: n - everything[1][o] for o, n in by_origin(m, [name, twin]).items()}
        rows.append(
            Row(
                name,
                wheels,
                t,
                "second",
                flash_of(t, elf) - everything[0],
                SECOND[1],
                parts,
                float_symbols(t, elf, m, [name, twin]),
            )
        )
    return rows


# ---------------------------------------------------------------- the report
def kib(n: int) -> str:
    return f"{n / KIB:.2f}"


def symbols_cell(row: Row) -> str:
    libm = row.symbols.get("libm", {})
    gcc = row.symbols.get("libgcc", {})
    cell = ", ".join(f"{s} {n}" for s, n in sorted(libm.items(), key=lambda x: (-x[1], x[0]))) or "none"
    if gcc:
        cell += f"; libgcc: {len(gcc)} soft-float helpers, {sum(gcc.values()):,} B"
    return cell


def report(rows: list) -> str:
    out = []
    targets = list(dict.fromkeys(r.target.name for r in rows))
    for tn in targets:
        t = toolchains.TARGETS[tn]
        trs = [r for r in rows if r.target.name == tn]
        out += [
            f"### {t.title} ({' '.join(t.flags() + list(libc_flags(t)))} -Os)",
            "",
            "| configuration | vehicle | wheels | bytes above empty | wlgen's (less the firmware's calls) | KiB | budget | "
            + " | ".join(ORIGINS)
            + " | libm symbols (bytes) | forbidden |",
            "|---|---|---:|---:|---:|---:|---|" + "---:|" * len(ORIGINS) + "---|---|",
        ]
        for r in trs:
            budget = "-" if r.budget is None else f"≤ {r.budget // KIB} KiB: {r.verdict}"
            bad = ", ".join(r.bad) or "none"
            out.append(
                f"| {r.title} | {r.vehicle} | {r.wheels} | {r.bytes:,} | {r.wlgen:,} | {kib(r.wlgen)} | {budget} | "
                + " | ".join(f"{r.parts.get(o, 0):,}" for o in ORIGINS)
                + f" | {symbols_cell(r)} | {bad} |"
            )
        helpers: dict = {}
        for r in trs:
            helpers.update(r.symbols.get("libgcc", {}))
        out.append("")
        if helpers:
            out += [
                "libgcc's floating-point helpers in these images (bytes): "
                + ", ".join(f"{s} {n}" for s, n in sorted(helpers.items())),
                "",
            ]
    six = [r for r in rows if r.wheels == 6 and r.budget is not None]
    if six:
        out += [
            "Budgets on the 6-wheel vehicles (worst vehicle; what wlgen links, the firmware's own calls left out):",
            "",
        ]
        out += ["| target | " + " | ".join(CONFIGS[k][0] for k in CONFIGS if CONFIGS[k][3]) + f" | {SECOND[0]} |"]
        keys = [k for k in CONFIGS if CONFIGS[k][3]] + ["second"]
        out += ["|---|" + "---|" * len(keys)]
        for tn in targets:
            cells = []
            for k in keys:
                rs = [r for r in six if r.target.name == tn and r.config == k]
                if not rs:
                    cells.append("-")
                    continue
                worst = max(rs, key=lambda r: r.wlgen)
                ok = all(r.wlgen <= r.budget for r in rs)
                cells.append(
                    f"{kib(worst.wlgen)} KiB ≤ {worst.budget // KIB}: {'met' if ok else 'not met'} ({worst.vehicle})"
                )
            out.append(f"| {toolchains.TARGETS[tn].title} | " + " | ".join(cells) + " |")
        out.append("")
    floats = [r for r in rows if r.bad]
    out.append(
        "Forbidden libm symbols in a float image (sinf cosf tanf atan2f atanf asinf acosf fmodf expf logf powf "
        "hypotf __ieee754_*, and sqrtf with an FPU): " + ("none" if not floats else f"found in {len(floats)} image(s)")
    )
    out.append("")
    return "\n".join(out)


# ---------------------------------------------------------------- Cortex-M0 speed (QEMU microbit)
M0_QEMU = ("qemu-system-arm", "-M", "microbit")


def m0_missing() -> list:
    t = toolchains.TARGETS["cortex-m0plus"]
    out = [p for p in [toolchains.probe(t)] if p]
    if shutil.which("qemu-system-arm") is None:
        out.append("qemu-system-arm (Debian: qemu-system-arm)")
    return out


def build_m0(folder: Path, name: str, build: Path, reps: int, opt: str = "-Os") -> Path:
    """bench/perf_driver.c (+ plain.c) for the Cortex-M0+ on QEMU microbit (footprint_m0.c, footprint_m0.ld)."""
    import m4image

    t = toolchains.TARGETS["cortex-m0plus"]
    out = build / "m0"
    lib = size.compile_folder(folder, t, opt, out / "lib", extra=["-ffunction-sections"], callgraph=False)
    objs = [o.obj for o in lib]
    common = [
        *t.flags(),
        "-std=c99",
        *m4image.HARNESS_WARNINGS,
        "-Werror",
        opt,
        "-ffunction-sections",
        "-fdata-sections",
        f"-I{ROOT / 'targets'}",
        *cbuild.includes(folder),
        f"-I{build}",
        f"-I{HERE}",
        *m4image.vehicle_defines(name),
        "-DBENCH_TARGET",
        f"-DPERF_REPS={reps}",
    ]
    for src in (HERE / "footprint_m0.c", ROOT / "targets" / "semihost.c", HERE / "perf_driver.c", HERE / "plain.c"):
        obj = out / (src.stem + ".o")
        r = subprocess.run([t.cc, *common, "-c", str(src), "-o", str(obj)], capture_output=True, text=True)
        if r.returncode != 0:
            raise BuildError(f"compiling {src.name} for the Cortex-M0 image failed:\n{r.stderr}")
        objs.append(obj)
    elf = out / "image.elf"
    cmd = [
        t.cc,
        *t.flags(),
        *libc_flags(t),
        "-nostartfiles",
        f"-T{HERE / 'footprint_m0.ld'}",
        "-Wl,--gc-sections",
        *map(str, objs),
        "-lm",
        "-lc",
        "-lgcc",
        "-o",
        str(elf),
    ]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise BuildError(f"linking the Cortex-M0 image failed:\n{r.stderr}")
    return elf


def qemu_m0(elf: Path, trace: bool = False, timeout: float = 900) -> tuple:
    """Run on QEMU microbit with -icount shift=0 and semihosting: (what it printed, Counter of
    (root, function) -> instructions when trace)."""
    cmd = [
        *M0_QEMU,
        "-icount",
        "shift=0,align=off,sleep=off",
        "-nographic",
        "-monitor",
        "none",
        "-serial",
        "none",
        "-semihosting-config",
        "enable=on,target=native",
        "-kernel",
        str(elf),
    ]
    if not trace:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        text = r.stdout + r.stderr
        if r.returncode != 0 or "FAULT" in text:
            raise RuntimeError(f"{' '.join(cmd)} exited {r.returncode}:\n{text[-3000:]}")
        return text, None
    cmd += ["-singlestep", "-d", "exec,nochain"]
    counts: Counter = Counter()
    root = "-"
    driver = {"main", "run_set", "check_set", "bench_sets", "bench_two_arc", "bench_rt", "wl_m0_reset"}
    prev_driver, prev_fn = True, ""
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) as p:
        assert p.stderr is not None and p.stdout is not None
        for line in p.stderr:
            if not line.startswith("Trace "):
                continue
            fn = line.rsplit("] ", 1)[-1].strip()
            is_driver = fn in driver
            if is_driver:
                root = fn
            elif prev_driver:
                root = fn  # the function the driver called: every instruction until the driver runs again
                counts[(root, "#calls")] += 1
            prev_driver = is_driver
            counts[(root, fn)] += 1
            if fn != prev_fn and classify_fn(fn) == "soft-float":
                counts[(root, "#enter:" + fn)] += 1
            prev_fn = fn
        text = p.stdout.read()
        if p.wait() != 0:
            raise RuntimeError(f"{' '.join(cmd)} exited {p.returncode}:\n{text[-3000:]}")
    return text, counts


def parse_perf(text: str) -> dict:
    """perf_driver.c's output (as bench/perf.py's measure_m4 reads it), in instructions."""
    cal, vel, arcs, arc0, rt = None, {}, [], None, None
    for line in text.splitlines():
        t = line.split()
        if not t:
            continue
        if t[0] == "CAL":
            cal = (int(t[1]), int(t[2]))
        elif t[0] == "VEL":
            vel[(int(t[1]), t[2])] = (int(t[3]), int(t[4]))
        elif t[0] == "ARC0":
            arc0 = int(t[1])
        elif t[0] == "ARC":
            arcs.append((int(t[2]), int(t[3])))
        elif t[0] == "RT":
            rt = (int(t[1]), int(t[2]), int(t[3]))
    if cal is None or rt is None or arc0 is None or "END" not in text:
        raise RuntimeError("the Cortex-M0 image did not report everything:\n" + text[-2000:])
    per_tick = 2 * cal[0] / cal[1]
    out: dict = {"per_tick": per_tick, "vel": {}, "plain": {}}
    for (k, impl), (calls, e) in vel.items():
        if impl == "nop":
            continue
        base = vel[(k, "nop")][1] / vel[(k, "nop")][0]
        out["vel" if impl == "wlgen" else "plain"][k] = (e / calls - base) * per_tick
    out["arc"] = [(e - arc0) * per_tick for e, s in arcs]
    out["arc_solved"] = sum(1 for _, s in arcs if s == 0)
    out["rt"] = (rt[1] - rt[2]) / rt[0] * per_tick
    return out


def classify_fn(fn: str) -> str:
    if size._SOFT_FLOAT.match(fn) or fn.startswith(("__aeabi_f", "__aeabi_i2f", "__aeabi_ui2f")):
        return "soft-float"
    if fn.startswith(("__aeabi_", "__gnu_", "__udiv", "__div", "__clz")):
        return "int helper"
    if fn in size.LIBM_FLOAT or fn.startswith(("__ieee754_", "__kernel_", "__math_")):
        return "libm"
    return "wlgen"


def breakdown(counts: Counter, name: str) -> dict:
    """{api function: {class: instructions, "#calls": calls, "#helper:NAME": instructions in the helper,
    "#enter:NAME": calls of it}} from a trace's (root, function) counts."""
    keep = {name + "_velocity", name + "_two_arc", name + "_rt_step", "plain_velocity"}
    out: dict = {}
    for (root, fn), n in counts.items():
        if root in keep:
            d = out.setdefault(root, Counter())
            if fn.startswith("#"):
                d[fn] += n
                continue
            d[classify_fn(fn)] += n
            if classify_fn(fn) == "soft-float":
                d["#helper:" + fn] += n
    return out


def speed_vehicle(path: Path, gen: Path, name: str, work: Path, quick: bool) -> dict:
    import numpy as np

    import m4image
    import perf
    from wlgen.frontend.model import load_vehicle

    v = load_vehicle(str(path), str(path))
    seed = 1300 + sum(map(ord, name))  # bench/perf.py's seeds: the same commands and goals
    n_goals = 20 if quick else 200
    sets = perf.pick_sets(v, 4 if quick else 16, seed)
    rng = np.random.default_rng(seed + 1)
    f32 = m4image.f32
    goals = [
        (f32(rng.uniform(-5, 5)), f32(rng.uniform(-5, 5)), f32(rng.uniform(-math.pi, math.pi))) for _ in range(n_goals)
    ]
    rt_cmd = next((c for s in sets for c in s if c[3] is None), None) or (0.1, 0.0, 0.0, None)
    build = work / "m0" / name
    perf.write_headers(v, sets, goals, rt_cmd, build)
    res = parse_perf(qemu_m0(build_m0(gen / name, name, build, 1 if quick else 4))[0])
    # The trace run: a few commands of each set, a few goals; the split of each call's instructions.
    small = build / "trace"
    perf.write_headers(v, [s[:2] for s in sets], goals[: 4 if quick else 10], rt_cmd, small)
    _, counts = qemu_m0(build_m0(gen / name, name, small, 1), trace=True)
    res["split"] = breakdown(counts, name)
    res["name"], res["n"] = name, v.n
    return res


def speed_report(results: list, quick: bool) -> str:
    out = [
        "### Cortex-M0+ (soft float, -Os): instructions per call (QEMU microbit, -icount shift=0)",
        "",
        "| vehicle | velocity (prev NULL) | velocity, 4 sets | plain hand-written | 2-arc worst | 2-arc median "
        "| solved | rt_step | velocity µs at 48 MHz* | 2-arc worst ms* | rt_step µs* |",
        "|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|",
    ]
    for r in results:
        vel = list(r["vel"].values())
        v0 = r["vel"].get(0, vel[0])
        worst, med = max(r["arc"]), statistics.median(r["arc"])
        out.append(
            f"| {r['name']} | {v0:,.0f} | {min(vel):,.0f}–{max(vel):,.0f} | "
            f"{min(r['plain'].values()):,.0f}–{max(r['plain'].values()):,.0f} | {worst:,.0f} | {med:,.0f} | "
            f"{r['arc_solved']}/{len(r['arc'])} | {r['rt']:,.0f} | {v0 / 48:,.0f} | {worst / 48e3:.2f} | "
            f"{r['rt'] / 48:,.0f} |"
        )
    out += [
        "",
        "\\* instructions / 48 MHz, i.e. one instruction a cycle: a lower bound (loads, stores and taken branches "
        "take 2 cycles on an M0+).",
        "",
        "Where the instructions go (QEMU per-instruction trace, a few commands and goals): share of each call's "
        "instructions executed in",
        "",
        "| vehicle | function | instructions per call | soft-float helpers | libm | integer helpers | wlgen "
        "| helper calls per call | the largest helpers: share of the call, instructions per helper call |",
        "|---|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in results:
        for fn, d in sorted(r["split"].items()):
            calls = d["#calls"]
            total = sum(n for k, n in d.items() if not k.startswith("#"))
            if total == 0 or calls == 0:
                continue
            pct = lambda k, d=d, total=total: f"{100 * d[k] / total:.0f} %"  # noqa: E731
            helpers = sorted(((n, k[8:]) for k, n in d.items() if k.startswith("#helper:")), reverse=True)
            entries = sum(n for k, n in d.items() if k.startswith("#enter:"))
            top = ", ".join(f"{h} {100 * n / total:.0f} % ({n / max(d['#enter:' + h], 1):.0f})" for n, h in helpers[:4])
            out.append(
                f"| {r['name']} | {fn} | {total / calls:,.0f} | {pct('soft-float')} | {pct('libm')} | "
                f"{pct('int helper')} | {pct('wlgen')} | {entries / calls:,.0f} | {top} |"
            )
    t = results[0]["per_tick"] if results else 0
    out += ["", f"SysTick {t:g} instructions a tick (calibrated); {'--quick' if quick else 'full'} run.", ""]
    return "\n".join(out)


# ---------------------------------------------------------------- main
def main(argv: list | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("vehicles", nargs="*", help="vehicle files (default: vehicles/*.yaml)")
    ap.add_argument("--target", action="append", choices=sorted(toolchains.TARGETS), help="repeatable; default all")
    ap.add_argument("--quick", action="store_true", help="smoke run: no second vehicle, fewer goals in the M0 run")
    ap.add_argument("--no-speed", action="store_true", help="leave out the Cortex-M0 instruction counts")
    ap.add_argument("--keep", metavar="DIR", help="build in DIR and keep it")
    args = ap.parse_args(argv)
    paths = [Path(p) for p in args.vehicles] or sorted((ROOT / "vehicles").glob("*.yaml"))
    targets = [toolchains.TARGETS[t] for t in (args.target or toolchains.TARGETS)]
    usable = []
    for t in targets:
        problem = toolchains.probe(t)
        if problem:
            log(f"bench/footprint.py: {t.title} not measured: {problem}")
            if args.target:
                return 2
        else:
            usable.append(t)
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="fp23_"))
    t0 = time.time()
    rows: list = []
    speed: list = []
    try:
        gen = work / "generated"
        vehicles = generate(paths, gen, second=not args.quick)
        for t in usable:
            for name, twin, n, macros in vehicles:
                log(f"{t.title} {name} {' '.join(macros)} ...")
                rows += measure_vehicle(gen, name, twin, n, t, work / "fp", macros)
        if not args.no_speed:
            missing = m0_missing()
            if missing:
                log(f"bench/footprint.py: Cortex-M0 speed not measured: {', '.join(missing)}")
            else:
                for p, (name, _, n, _m) in zip(paths, vehicles):
                    if n == 6:
                        log(f"Cortex-M0 {name} ...")
                        speed.append(speed_vehicle(p, gen, name, work, args.quick))
    except (BuildError, RuntimeError) as exc:
        print(f"bench/footprint.py: {exc}", file=sys.stderr)
        return 1
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    print(f"## Footprint (bench/footprint.py, {time.strftime('%Y-%m-%d')}, commit {commit.stdout.strip() or '?'})\n")
    print(report(rows))
    if speed:
        print(speed_report(speed, args.quick))
    log(f"{time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
