# SPDX-License-Identifier: MIT
"""Build and run the Cortex-M4F images of targets/ under QEMU (mps2-an386), and read what they print.

Used by tests/test_targets.py (the cross-check) and bench/bench.py (the
instruction counts).  Toolchain and flags come from wlgen.tools.toolchains.TARGETS, so the
library objects in the image are compiled exactly as `wlgen size` measures them.

    elf = build_image(ROOT / "generated" / "rocky8", ROOT / "targets" / "crosscheck_main.c", out,
                        headers={"commands.h": command_table(commands, 6)})
    text = run_qemu(elf)
"""

from __future__ import annotations

import math
import shutil
import struct
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if not __package__ and str(ROOT) not in sys.path:  # imported as m4image from targets/ (not as wlgen.targets.m4image)
    sys.path.insert(0, str(ROOT))

from wlgen import abi
from wlgen.abi import MotionError
from wlgen.codegen import cbuild
from wlgen.codegen.cbuild import STRICT
from wlgen.tools.size import compile_folder
from wlgen.tools.toolchains import TARGETS, probe

HARNESS = HERE  # wl_veh.h, the harness header of every main (tests, images, benchmark)

M4 = TARGETS["cortex-m4f"]
QEMU = "qemu-system-arm"
OPS = ("velocity", "arc", "turn", "crab", "move", "move_pose", "two_arc")
MODES = tuple(m.name for m in abi.Mode)  # indexed by wl_mode_t


def missing_tools() -> list:
    """What is absent to build and run the M4 images (empty: everything is there)."""
    problem = probe(M4)  # the probe of `wlgen size`: compiler, binutils, <math.h> and libm link
    out = [problem] if problem else []
    if shutil.which(QEMU) is None:
        out.append(f"{QEMU} (Debian: qemu-system-arm)")
    return out


def f32(x: float) -> float:
    """x rounded to single precision (what the float build receives)."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def c_float(x: float) -> str:
    """An exact C literal of a float32 value."""
    x = f32(x)
    if x == 0.0:
        return "-0.0f" if math.copysign(1.0, x) < 0 else "0.0f"
    return float.hex(x) + "f"


def op_of(cmd: dict) -> tuple:
    """A command dict (wlgen exec JSON) -> (op name, a, b, c)."""
    k = cmd["cmd"]
    if k == "velocity":
        return "velocity", cmd["v"], cmd["w"], cmd.get("crab", 0.0)
    if k == "arc":
        return "arc", cmd["length"], cmd["heading"], 0.0
    if k == "turn":
        return "turn", cmd["heading"], 0.0, 0.0
    if k == "crab":
        return "crab", cmd["x"], cmd["y"], 0.0
    if k == "move":
        if "heading" in cmd:
            return "move_pose", cmd["x"], cmd["y"], cmd["heading"]
        return "move", cmd["x"], cmd["y"], 0.0
    if k == "two_arc":
        return "two_arc", cmd["x"], cmd["y"], cmd["heading"]
    raise ValueError(f"unknown command {k!r}")


def command_table(commands: list, n_wheels: int) -> str:
    """commands.h of crosscheck_main.c: wl_cmds[] and wl_prevs[][VEH_N] (exact float literals).

    A command may carry "prev": a list of n_wheels previous steer angles (else NULL).
    """
    prevs, rows = [], []
    for c in commands:
        op, a, b, cc = op_of(c)
        p = -1
        if c.get("prev") is not None:
            assert len(c["prev"]) == n_wheels
            p = len(prevs)
            prevs.append(c["prev"])
        rows.append(f"    {{ {OPS.index(op)}, {c_float(a)}, {c_float(b)}, {c_float(cc)}, {p} }},")
    if not prevs:
        prevs.append([0.0] * n_wheels)
    prow = ["    { " + ", ".join(c_float(x) for x in p) + " }," for p in prevs]
    return (
        "/* Written by targets/image.py: the command table of the cross-check image. */\n"
        f"#define WL_N_CMDS {len(rows)}\n"
        f"static const wl_cmd_t wl_cmds[WL_N_CMDS] = {{\n" + "\n".join(rows) + "\n};\n"
        f"static const wl_real_t wl_prevs[{len(prevs)}][VEH_N] = {{\n" + "\n".join(prow) + "\n};\n"
    )


def rounded(cmd: dict) -> dict:
    """The command with every number rounded to float32, so every backend sees the very same inputs."""
    out = {}
    for k, v in cmd.items():
        if k == "cmd":
            out[k] = v
        elif k == "prev":
            out[k] = None if v is None else [f32(x) for x in v]
        else:
            out[k] = f32(v)
    return out


def vehicle_defines(name: str, runtime: bool = False) -> list:
    """The harness header's selection of the vehicle (targets/wl_veh.h; runtime: kept for callers' clarity)."""
    return [f"-DVEH={name}", f"-DVEH_U={name.upper()}"]


#: The harness's own files (mains, start-up): strict, but they are test code, not library.
HARNESS_WARNINGS = tuple(
    f for f in STRICT[1:] if f not in ("-Wmissing-prototypes", "-Wstrict-prototypes", "-Wcast-qual", "-Wundef", "-Wvla")
)


def build_host(folder: Path, main_c: Path, outdir: Path, *, defines=(), opt: str = "-O2") -> Path:
    """The same main and library for the host (gcc, float build, -DWL_HOST), for transcripts to compare."""
    folder, outdir = Path(folder).resolve(), Path(outdir).resolve()
    outdir.mkdir(parents=True, exist_ok=True)
    cc = shutil.which("gcc") or shutil.which("cc")
    exe = outdir / "host"
    srcs = [str(s) for s in cbuild.sources(folder)] + [str(main_c)]
    r = subprocess.run(
        [
            cc,
            "-std=c99",
            *HARNESS_WARNINGS,
            opt,
            "-DWL_HOST",
            *cbuild.includes(folder),
            f"-I{HERE}",
            f"-I{HARNESS}",
            *defines,
            *srcs,
            "-lm",
            "-o",
            str(exe),
        ],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        raise RuntimeError(f"host build of {Path(main_c).name} failed:\n{r.stderr}")
    return exe


def build_image(
    folder: Path,
    main_c: Path,
    outdir: Path,
    *,
    headers: dict | None = None,
    defines=(),
    opt: str = "-O2",
    extra_sources=(),
    loose_sources=(),
    includes=(),
    lib_opt: str | None = None,
) -> Path:
    """Link main_c + start-up + semihosting + every .c of folder into an mps2-an386 ELF.

    The library objects get the strict flags (as `wlgen size`); the image's own
    files are built with the same target flags but without -Werror pedantry
    beyond -Wall.  headers: {file name: text} written into outdir (e.g. commands.h).
    loose_sources are compiled without warnings (third-party code such as CasADi's raw output).
    """
    folder, outdir = Path(folder).resolve(), Path(outdir).resolve()
    outdir.mkdir(parents=True, exist_ok=True)
    for fname, text in (headers or {}).items():
        (outdir / fname).write_text(text)
    lib = compile_folder(folder, M4, lib_opt or opt, outdir / "lib", extra=["-ffunction-sections"], callgraph=False)
    common = [
        *M4.flags(),
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        opt,
        "-ffunction-sections",
        "-fdata-sections",
        f"-I{HERE}",
        *cbuild.includes(folder),
        f"-I{HARNESS}",
        f"-I{outdir}",
        *[f"-I{d}" for d in includes],
        *defines,
    ]
    objs = [o.obj for o in lib]
    strict = [HERE / "startup_m4.c", HERE / "semihost.c", Path(main_c), *map(Path, extra_sources)]
    for src in strict + list(map(Path, loose_sources)):
        obj = outdir / (src.stem + ".o")
        flags = common if src in strict else [f for f in common if not f.startswith("-W")] + ["-w"]
        r = subprocess.run([M4.cc, *flags, "-c", str(src), "-o", str(obj)], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"compiling {src.name} for the image failed:\n{r.stderr}")
        objs.append(obj)
    elf = outdir / "image.elf"
    r = subprocess.run(
        [
            M4.cc,
            *M4.flags(),
            "-nostartfiles",
            f"-T{HERE / 'mps2_an386.ld'}",
            "-Wl,--gc-sections",
            f"-Wl,-Map={outdir / 'image.map'}",
            *map(str, objs),
            "-lm",
            "-lc",
            "-lgcc",
            "-o",
            str(elf),
        ],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        raise RuntimeError(f"linking the image failed:\n{r.stderr}")
    return elf


def run_qemu(elf: Path, *, icount: bool = False, timeout: float = 120.0) -> str:
    """Run an image on QEMU's mps2-an386 with semihosting; return what it printed.

    icount: `-icount shift=0`, one virtual nanosecond per instruction (the
    benchmark's instruction counter; see board.h).
    """
    cmd = [
        QEMU,
        "-M",
        "mps2-an386",
        "-cpu",
        "cortex-m4",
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
    if icount:
        cmd[1:1] = ["-icount", "shift=0,align=off,sleep=off"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    out = r.stdout + r.stderr
    if r.returncode != 0 or "FAULT" in out:
        raise RuntimeError(f"{' '.join(cmd)} exited {r.returncode}:\n{out[-3000:]}")
    return out


def _f(tok: str) -> float:
    return struct.unpack(">f", bytes.fromhex(tok))[0]


def parse_crosscheck(text: str, n: int) -> tuple:
    """Output of crosscheck_main.c -> ([result per command], {op: stack bytes}).

    A result is {"ok": True, ...} shaped like CBackend's (segments, pose, cost
    or steer, speed, scale) or {"ok": False, "error": code, "status": st, "zeroed": bool}.
    """
    results, stack, ended = [], {}, False
    for line in text.splitlines():
        tok = line.split()
        if not tok:
            continue
        if tok[0] == "STACK":
            stack[tok[1]] = int(tok[2])
            continue
        if tok[0] == "END":
            ended = True
            continue
        if tok[0] != "R":
            continue
        idx, st, kind = int(tok[1]), int(tok[2]), tok[3]
        assert idx == len(results), (idx, len(results))
        vals = tok[4:]
        if kind == "V":
            steer = [_f(t) for t in vals[:n]]
            speed = [_f(t) for t in vals[n : 2 * n]]
            scale = _f(vals[2 * n])
            res = {"steer": steer, "speed": speed, "scale": scale}
            zeroed = not any(steer + speed) and scale == 0.0
        else:
            count = int(vals[0])
            pose = [_f(t) for t in vals[1:4]]
            cost = _f(vals[4])
            pos, segs = 5, []
            for _ in range(count):
                mode = int(vals[pos])
                seg = [_f(t) for t in vals[pos + 1 : pos + 1 + 2 * n + 7]]
                icr_valid = int(vals[pos + 1 + 2 * n + 7])
                pos += 2 * n + 9
                segs.append(
                    {
                        "mode": MODES[mode],
                        "steer": seg[:n],
                        "drive": seg[n : 2 * n],
                        "twist": seg[2 * n : 2 * n + 3],
                        "length": seg[2 * n + 3],
                        "heading": seg[2 * n + 4],
                        "icr": seg[2 * n + 5 : 2 * n + 7] if icr_valid else None,
                    }
                )
            res = {"segments": segs, "pose": pose}
            if cost != 0.0:
                res["cost"] = cost
            assert pos == len(vals), (idx, pos, len(vals))
            zeroed = count == 0 and not any(pose) and cost == 0.0
        if st == 0:
            results.append({"ok": True, **res})
        else:
            results.append({"ok": False, "error": abi.error_kind(st), "status": st, "zeroed": zeroed})
    if not ended:
        raise RuntimeError("the image did not print END:\n" + text[-2000:])
    return results, stack


def host_result(backend, cmd: dict) -> dict:
    """The same command through a host backend (CBackend or PythonBackend), as a result dict."""
    op, a, b, c = op_of(cmd)
    prev = cmd.get("prev")
    try:
        if op == "velocity":
            res = backend.velocity(a, b, c, prev=prev)
        elif op == "arc":
            res = backend.arc(a, b, prev=prev)
        elif op == "turn":
            res = backend.turn(a, prev=prev)
        elif op == "crab":
            res = backend.crab(a, b, prev=prev)
        elif op == "move":
            res = backend.move(a, b, prev=prev)
        elif op == "move_pose":
            res = backend.move(a, b, c, prev=prev)
        else:
            res = backend.two_arc(a, b, c, prev=prev)
    except MotionError as exc:
        return {"ok": False, "error": exc.code}
    return {"ok": True, **res}


__all__ = [
    "M4",
    "QEMU",
    "OPS",
    "STRICT",
    "missing_tools",
    "command_table",
    "rounded",
    "vehicle_defines",
    "build_image",
    "run_qemu",
    "parse_crosscheck",
    "host_result",
    "f32",
]
