"""``wlgen size``: the generated C on firmware targets: flash, RAM, stack, and what it imports.

For every vehicle (a vehicle file, generated in memory, or a generated folder)
and every target (Cortex-M4F, Cortex-M0+, RV32IMAC), each ``.c`` of the folder
is cross-compiled with the strict warning set and ``-Werror``; the objects are
measured (code, read-only data, data, bss per file: kinematics, planner,
runtime, ...), linked with the target's libm and libgcc to see what the
library really pulls into flash, and their call graphs (gcc
``-fcallgraph-info=su``) give the worst stack depth of each public function
(the generated code's own frames; calls into libm are named, not counted).

The targets and their toolchains are ``wlgen.tools.toolchains``; tests/test_targets.py
and bench/ build and check with this module's ``compile_folder``, ``check_objects`` and ``measure``.

    python3 -m wlgen.tools.size generated/*/            # or: wlgen size vehicles/*.yaml
    python3 -m wlgen.tools.size vehicles/rocky8.yaml --target cortex-m4f --opt O2 --markdown
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wlgen.codegen.cbuild import LIBRARY_FOLDER, STRICT, BuildError, endpoint_cap, includes, library_of
from wlgen.codegen.cbuild import sources as _sources
from wlgen.codegen.emit_c import outputs
from wlgen.frontend.model import load_vehicle
from wlgen.tools import stack as _stack
from wlgen.tools import toolchains
from wlgen.tools.toolchains import Target, probe

#: Single-precision libm: the only library functions a float build may call.
LIBM_FLOAT = frozenset(
    "sinf cosf tanf asinf acosf atanf atan2f sqrtf expf exp2f expm1f logf log2f log10f log1pf powf fabsf floorf "
    "ceilf truncf roundf lroundf rintf lrintf nearbyintf fmodf remainderf fminf fmaxf fdimf fmaf hypotf copysignf "
    "sincosf cbrtf ldexpf frexpf scalbnf modff".split()
)
#: Double-precision libm names: never allowed in a float build.
LIBM_DOUBLE = frozenset(n[:-1] for n in LIBM_FLOAT) | {"sincos"}
#: Soft-float single-precision helpers (targets without an FPU): ARM EABI and libgcc names.
_SOFT_FLOAT = re.compile(
    r"^(__aeabi_(f(add|sub|rsub|mul|div|cmpeq|cmplt|cmple|cmpge|cmpgt|cmpun)|i2f|ui2f|l2f|ul2f|f2iz|f2uiz|f2lz|f2ulz)"
    r"|__(add|sub|mul|div|neg)sf3|__(eq|ne|lt|le|gt|ge|unord)sf2|__float(un)?(si|di)sf|__fix(uns)?sf(si|di))$"
)
#: Integer helpers (M0+ has no divide instruction; Thumb-1 switch tables): harmless.
_INT_HELPER = re.compile(
    r"^(__aeabi_(u?idiv(mod)?|u?ldivmod|llsl|llsr|lasr|lmul)|__(u?div|u?mod)(si|di)3|__mulsi3"
    r"|__clz[sd]i2|__ctz[sd]i2|__popcount[sd]i2|__gnu_thumb1_case_(uqi|sqi|uhi|shi|si))$"
)
#: Double-precision helpers: a sign of double arithmetic somewhere.
_DOUBLE_HELPER = re.compile(r"^(__aeabi_d\w*|__aeabi_f2d|__aeabi_[iu]?l?2d|__\w*df\d?)$")
#: Compiler-generated block copies/fills (struct initialisation, zeroing loops): allowed, reported.
MEM_BUILTINS = frozenset({"memset", "memcpy", "memmove"})

PUBLIC_SUFFIXES = ("velocity", "arc", "turn", "crab", "move", "move_pose", "two_arc", "twist_to_wheels", "twist_pose")


def sources(folder: Path) -> list:
    """Every C file a generated vehicle folder builds from: its own (kinematics, runtime) and the wl/ library's."""
    return _sources(folder)


def part_name(vehicle: str, src: Path) -> str:
    """kinematics for <name>.c, runtime for <name>_runtime.c; a library file: "wl: <stem>" (shared by every vehicle)."""
    stem = src.stem
    if stem == vehicle:
        return "kinematics"
    if stem.startswith(vehicle + "_"):
        return stem[len(vehicle) + 1 :]
    return f"wl: {stem}"


def is_shared(part: str) -> bool:
    """A part of the wl library: linked once however many vehicles the firmware holds."""
    return part.startswith("wl: ")


@dataclass
class Obj:
    src: Path
    obj: Path
    ci: Path  # gcc call-graph file
    part: str


def compile_folder(
    folder: Path, target: Target, opt: str, outdir: Path, *, extra: Sequence[str] = (), callgraph: bool = True
) -> list:
    """Compile each .c of folder for target into outdir; raises BuildError with the compiler's message."""
    folder, outdir = Path(folder).resolve(), Path(outdir).resolve()
    outdir.mkdir(parents=True, exist_ok=True)
    name = folder.name
    objs = []
    for src in sources(folder):
        obj = outdir / (src.stem + ".o")  # vehicle and library stems never collide (wl_* is reserved)
        cmd = [
            target.cc,
            *target.flags(),
            *STRICT,
            opt,
            *extra,
            *endpoint_cap(folder),
            *includes(folder),
            "-c",
            str(src),
            "-o",
            str(obj),
        ]
        if callgraph:
            cmd.insert(-4, "-fcallgraph-info=su")
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=outdir)
        if r.returncode != 0:
            raise BuildError(f"{target.title} {opt}: {' '.join(cmd)}\n{r.stderr}")
        objs.append(Obj(src, obj, obj.with_suffix(".ci"), part_name(name, src)))
    if not objs:
        raise BuildError(f"{folder}: no .c files")
    return objs


def nm(target: Target, obj: Path) -> list:
    """[(kind, name)] of an object."""
    r = subprocess.run([target.tool("nm"), str(obj)], capture_output=True, text=True, check=True)
    out = []
    for line in r.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 2:
            out.append((parts[-2], parts[-1]))
    return out


def sections(target: Target, obj: Path) -> dict:
    """{section: size} (``size -A``)."""
    r = subprocess.run([target.tool("size"), "-A", str(obj)], capture_output=True, text=True, check=True)
    out: dict[str, Any] = {}
    for line in r.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            out[parts[0]] = out.get(parts[0], 0) + int(parts[1])
    return out


def classify(sec: dict) -> dict:
    """code / rodata / data / bss bytes of a section table."""
    out = {"code": 0, "rodata": 0, "data": 0, "bss": 0}
    for s, n in sec.items():
        if s.startswith(".text"):
            out["code"] += n
        elif s.startswith((".rodata", ".srodata")):
            out["rodata"] += n
        elif s.startswith((".data", ".sdata")):
            out["data"] += n
        elif s.startswith((".bss", ".sbss", ".tbss", ".tdata")) or s == "COMMON":
            out["bss"] += n
    return out


def undefined_problem(sym: str, target: Target) -> str | None:
    """None if a float build may import sym, else why not."""
    if sym in LIBM_FLOAT or sym in MEM_BUILTINS or _INT_HELPER.match(sym):
        return None
    if not target.hard_float and _SOFT_FLOAT.match(sym):
        return None
    if _DOUBLE_HELPER.match(sym):
        return "double-precision arithmetic helper"
    if sym in LIBM_DOUBLE:
        return "double-precision libm function"
    return "not single-precision libm"


def check_objects(objs: list, target: Target) -> list:
    """Problems of a float build's objects: imports beyond float libm, writable static data."""
    problems = []
    defined = set()
    undefined: dict[str, Any] = {}
    for o in objs:
        for kind, sym in nm(target, o.obj):
            if kind == "U":
                undefined.setdefault(sym, o.src.name)
            else:
                defined.add(sym)
            if kind in ("D", "d", "B", "b", "C", "S", "s", "G", "g", "V"):
                problems.append(f"{o.src.name}: writable static data: {sym} ({kind})")
        c = classify(sections(target, o.obj))
        if c["data"] or c["bss"]:
            problems.append(f"{o.src.name}: .data {c['data']} bytes, .bss {c['bss']} bytes (must be 0)")
    for sym, src in sorted(undefined.items()):
        if sym in defined:
            continue  # defined by another file of the folder (the runtime calling the kinematics)
        why = undefined_problem(sym, target)
        if why:
            problems.append(f"{src}: imports {sym}: {why}")
    return problems


def imports(objs: list, target: Target) -> list:
    """Symbols the folder takes from outside (libm, libgcc helpers, memset/memcpy)."""
    defined: set[str] = set()
    undefined: set[str] = set()
    for o in objs:
        for kind, sym in nm(target, o.obj):
            (undefined if kind == "U" else defined).add(sym)
    return sorted(undefined - defined)


def public_functions(objs: list, target: Target) -> list:
    out = []
    for o in objs:
        out += [sym for kind, sym in nm(target, o.obj) if kind == "T"]
    return sorted(set(out))


# ------------------------------------------------------------------ stack
def worst_stacks(objs: list) -> Any:
    """({function: (bytes, what its paths call whose own frames are not counted, True)}, None) over the
    objects' call graph, as wlgen.tools.stack computes it (calls through the vehicle's wheel map followed; the
    HAL callbacks and the C library not counted); ({}, why) where it finds no bound (StackError)."""
    g = _stack.Graph()
    try:
        for o in objs:
            g = g.merge(_stack.read_object(o.ci, None, o.src, o.obj.stem))
        worst = _stack.worst_paths(g)
    except _stack.StackError as exc:
        return {}, str(exc)
    return {k: (w.bytes, sorted(w.excluded), True) for k, w in worst.items() if ":" not in k}, None


# ------------------------------------------------------------------ linking
def linked_size(objs: list, target: Target, opt: str, outdir: Path) -> Any:
    """Flash and RAM of the library linked with the target's libm/libgcc (every public function kept).

    Returns the sizes of the linked image and what the libraries add on top of
    the objects, or None if the target cannot link (no C library installed).
    """
    pub = public_functions(objs, target)
    if not pub:
        return None
    elf = Path(outdir) / "linked.elf"
    cmd = [
        target.cc,
        *target.flags(),
        opt,
        "-nostartfiles",
        "-Wl,--gc-sections",
        f"-Wl,-e,{pub[0]}",
        *[f"-Wl,-u,{p}" for p in pub],
        *[str(o.obj) for o in objs],
        "-lm",
        "-lc",
        "-lgcc",
        "-o",
        str(elf),
    ]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        return None
    sec = classify(sections(target, elf))
    return sec


# ------------------------------------------------------------------ report
@dataclass
class Report:
    vehicle: str
    target: Target
    opt: str
    parts: list = field(default_factory=list)  # (part, {code, rodata, data, bss})
    linked: dict | None = None
    stack: dict = field(default_factory=dict)  # fn -> (bytes, external, bounded)
    imports: list = field(default_factory=list)
    problems: list = field(default_factory=list)


def measure(folder: Path, target: Target, opt: str, workdir: Path) -> Report:
    folder = Path(folder)
    name = folder.name
    objs = compile_folder(folder, target, opt, workdir)
    rep = Report(name, target, opt)
    for o in objs:
        rep.parts.append((o.part, classify(sections(target, o.obj))))
    rep.problems = check_objects(objs, target)
    rep.imports = imports(objs, target)
    stacks, why = worst_stacks(objs)
    if why:
        rep.problems.append(f"stack: no bound: {why}")
    for fn in public_functions(objs, target):
        if not fn.startswith(name + "_"):
            continue  # the library's own entry points: reached through the vehicle's wrappers, measured there
        if fn in stacks:
            rep.stack[fn] = stacks[fn]
    rep.linked = linked_size(objs, target, opt, workdir)
    return rep


def _resolve(inputs: list, tmp: Path) -> list:
    """Vehicle files are generated into tmp; folders are used as they are."""
    folders = []
    for item in inputs:
        p = Path(item)
        if p.is_dir():
            if p.name == LIBRARY_FOLDER and (p / "wl_common.h").exists():
                continue  # the shared library: measured with every vehicle beside it (generated/*/ names it too)
            if not (p / f"{p.name}.h").exists():
                raise SystemExit(f"wlgen size: {p}: not a generated vehicle folder (no {p.name}.h)")
            if not (library_of(p) / "wl_common.h").exists():
                raise SystemExit(f"wlgen size: {p}: no wl/ library beside it (generate writes OUTPUT/wl/)")
            folders.append(p)
            continue
        v = load_vehicle(str(p), os.path.normpath(str(p)))
        for rel, text in outputs([v]).items():
            path = tmp / "src" / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        folders.append(tmp / "src" / v.name)
    return folders


def _table(rows: list, header: list, markdown: bool) -> str:
    cells = [header] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    right = [
        i > 0
        and all(
            r[i].replace("-", "").replace("+", "").replace(" ", "").isdigit() or r[i] in ("", "-") for r in cells[1:]
        )
        for i in range(len(header))
    ]

    def fmt(r):
        cols = [c.rjust(w) if ra else c.ljust(w) for c, w, ra in zip(r, widths, right)]
        return ("| " + " | ".join(cols) + " |") if markdown else "  ".join(cols).rstrip()

    lines = [fmt(cells[0])]
    if markdown:
        lines.append(
            "|" + "|".join(("-" * (w + 1) + ":") if ra else ("-" * (w + 2)) for w, ra in zip(widths, right)) + "|"
        )
    else:
        lines.append("  ".join("-" * w for w in widths))
    lines += [fmt(r) for r in cells[1:]]
    return "\n".join(lines)


def _external_label(sym: str) -> str:
    if sym == "__indirect_call":
        return "HAL"
    if _SOFT_FLOAT.match(sym) or _INT_HELPER.match(sym):
        return "softfp"
    return sym


def format_reports(reports: list, markdown: bool = False) -> str:
    rows = []
    for r in reports:
        tot = {"code": 0, "rodata": 0, "data": 0, "bss": 0}
        for part, c in r.parts:
            rows.append(
                [
                    r.vehicle,
                    r.target.title,
                    r.opt,
                    part,
                    c["code"],
                    c["rodata"],
                    c["data"],
                    c["bss"],
                    c["code"] + c["rodata"] + c["data"],
                    c["data"] + c["bss"],
                    "",
                ]
            )
            for k in tot:
                tot[k] += c[k]
        veh = [c for part, c in r.parts if not is_shared(part)]
        shared = [c for part, c in r.parts if is_shared(part)]
        for label, group in (
            ("= per vehicle (what each vehicle adds)", veh),
            ("= wl library (once per firmware)", shared),
        ):
            if group:
                g = {k: sum(c[k] for c in group) for k in tot}
                rows.append(
                    [
                        r.vehicle,
                        r.target.title,
                        r.opt,
                        label,
                        g["code"],
                        g["rodata"],
                        g["data"],
                        g["bss"],
                        g["code"] + g["rodata"] + g["data"],
                        g["data"] + g["bss"],
                        "",
                    ]
                )
        if r.linked is not None:
            lib_flash = (r.linked["code"] + r.linked["rodata"] + r.linked["data"]) - (tot["code"] + tot["rodata"])
            lib_ram = r.linked["data"] + r.linked["bss"]
            rows.append(
                [
                    r.vehicle,
                    r.target.title,
                    r.opt,
                    "+ libm/libgcc (linked)",
                    "",
                    "",
                    "",
                    "",
                    lib_flash,
                    lib_ram,
                    r.linked["code"] + r.linked["rodata"] + r.linked["data"],
                ]
            )
    out = [
        "Flash and RAM (bytes; flash = code + rodata + data, RAM = data + bss; static, stack excluded)",
        "",
        _table(
            rows,
            ["vehicle", "target", "opt", "part", "code", "rodata", "data", "bss", "flash", "RAM", "linked flash"],
            markdown,
        ),
        "",
    ]
    # Stack: one row per vehicle and public function, one column per target/opt.
    cols = []
    for r in reports:
        key = f"{r.target.title} {r.opt}"
        if key not in cols:
            cols.append(key)
    by: dict[Any, Any] = {}
    libm: dict[Any, Any] = {}
    for r in reports:
        for fn, (b, ext, bounded) in r.stack.items():
            by.setdefault((r.vehicle, fn), {})[f"{r.target.title} {r.opt}"] = f"{b}" + ("" if bounded else "?")
            libm.setdefault((r.vehicle, fn), set()).update(_external_label(e) for e in ext if e not in MEM_BUILTINS)
    srows = [
        [v, fn, *[by[(v, fn)].get(c, "-") for c in cols], " ".join(sorted(libm[(v, fn)])) or "-"] for (v, fn) in by
    ]
    out += [
        "Worst stack depth of each public function (bytes, gcc -fcallgraph-info=su over the folder's call graph,"
        ' "?" if unbounded; what the last column names adds its own frames: libm, the soft-float'
        " helpers of targets without an FPU, the HAL callbacks of the runtime)",
        "",
        _table(srows, ["vehicle", "function", *cols, "+ calls out to"], markdown),
        "",
    ]
    problems = [f"{r.vehicle} {r.target.title} {r.opt}: {p}" for r in reports for p in r.problems]
    mem = sorted({f"{r.vehicle}: {s}" for r in reports for s in r.imports if s in MEM_BUILTINS})
    out.append(
        "Object checks (imports only single-precision libm, no .data/.bss): "
        + ("all passed" if not problems else f"{len(problems)} FAILED")
    )
    out += [f"  FAIL {p}" for p in problems]
    if mem:
        names = sorted({m.split(": ")[1] for m in mem})
        out.append(
            f"  note: {', '.join(names)} imported (compiler-generated for zeroing loops and struct copies) by "
            f"{len({m.split(':')[0] for m in mem})} vehicle(s)"
        )
    return "\n".join(out) + "\n"


def cmd_size(args: argparse.Namespace) -> int:
    targets = [toolchains.TARGETS[t] for t in (args.target or toolchains.TARGETS)]
    problems = {t.name: probe(t) for t in targets}
    broken = [t for t in targets if problems[t.name]]
    for t in broken:
        print(f"wlgen size: {t.title} not measured: {problems[t.name]}", file=sys.stderr)
    if args.target and broken:
        return 1  # a target asked for by name must be measured
    targets = [t for t in targets if not problems[t.name]]
    if not targets:
        print(
            "wlgen size: no working cross toolchain (Debian: apt-get install "
            + " ".join(sorted({p for t in toolchains.TARGETS.values() for p in t.debian}))
            + ")",
            file=sys.stderr,
        )
        return 1
    opts = ["-" + o for o in (args.opt or ["Os"])]
    reports = []
    with tempfile.TemporaryDirectory(prefix="wlgen-size-") as tmp_name:
        tmp = Path(tmp_name)
        folders = _resolve(args.inputs, tmp)
        for folder in folders:
            for t in targets:
                for opt in opts:
                    try:
                        reports.append(measure(folder, t, opt, tmp / "obj" / folder.name / t.name / opt.lstrip("-")))
                    except BuildError as exc:
                        print(f"wlgen size: {folder.name}: {exc}", file=sys.stderr)
                        return 1
    sys.stdout.write(format_reports(reports, args.markdown))
    return 1 if any(r.problems for r in reports) else 0


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="wlgen size", description=__doc__.split("\n\n")[0])
    toolchains.size_arguments(p)
    p.set_defaults(func=cmd_size)
    args = p.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
