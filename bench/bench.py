#!/usr/bin/env python3
"""Benchmark of the emitted C: instructions and time per call, beside three baselines.

Per example vehicle and function (velocity IK, every position move the vehicle
supports, the 2-arc and one runtime step once they exist):

* instructions per call on the host: valgrind --tool=callgrind, the inclusive
  Ir of the called function (libm included) divided by its number of calls;
* instructions per call on an emulated Cortex-M4F: QEMU mps2-an386 with
  `-icount shift=0` (1 ns of virtual time per instruction) read through
  SysTick (25 MHz, so ~40 instructions a tick; calibrated in the image on a loop
  of known length), over many calls, minus the loop overhead measured the same way;
* nanoseconds per call on the host (best of 5 rounds, loop overhead subtracted);

for the generated code (`wlgen`), a hand-written C velocity IK (bench/hand.c),
CasADi's own code generation of the same maps (casadi_real=float; its wheel
map and velocity map, then the same steer flip and scaling as hand.c), and the
Python backend (ns per call only).  Every implementation is built with -O2;
the Cortex-M4F with -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16.

    python3 bench/bench.py                       # all vehicles, writes bench/RESULTS.md
    python3 bench/bench.py --vehicle rocky8      # one vehicle
    python3 bench/bench.py --quick --out /tmp/R.md   # the tests' smoke run: few calls
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "targets"))

import numpy as np  # noqa: E402

import m4image  # noqa: E402
from wlgen.backends.motion import MotionError, PythonBackend
from wlgen.codegen import cbuild, kinematics
from wlgen.frontend.model import FULLY, PARTIALLY, load_vehicle
from wlgen.tools import size

VEHICLES = sorted(p.stem for p in (ROOT / "vehicles").glob("*.yaml"))
HOST_CFLAGS = ["-std=c99", "-O2"]
STRICT_BASELINE = ["-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-Wdouble-promotion", "-Wshadow"]
FUNCTIONS = ("velocity", "arc", "turn", "move", "crab", "move_pose", "two_arc", "rt_step")
IMPLS = ("wlgen", "hand", "casadi")


def log(msg):
    print(msg, file=sys.stderr, flush=True)


# ---------------------------------------------------------------- commands
def pick_commands(v, count, seed):
    """Per function, `count` commands that succeed on this vehicle (else the reason none does)."""
    py = PythonBackend(v)
    rng = np.random.default_rng(seed)
    fully = v.kind == FULLY
    gens = {
        "velocity": lambda: (rng.uniform(-1, 1), rng.uniform(-0.6, 0.6), rng.uniform(-1.2, 1.2) if fully else 0.0),
        "arc": lambda: (rng.uniform(-3, 3), rng.uniform(-2, 2), 0.0),
        "turn": lambda: (rng.uniform(-3, 3), 0.0, 0.0),
        "move": lambda: (rng.uniform(-4, 4), rng.uniform(-4, 4), 0.0),
        "crab": lambda: (rng.uniform(-4, 4), rng.uniform(-4, 4), 0.0),
        "move_pose": lambda: (rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-2, 2)),
        "two_arc": lambda: (rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-2, 2)),
    }
    calls = {
        "velocity": lambda a, b, c: py.velocity(a, b, c),
        "arc": lambda a, b, c: py.arc(a, b),
        "turn": lambda a, b, c: py.turn(a),
        "move": lambda a, b, c: py.move(a, b),
        "crab": lambda a, b, c: py.crab(a, b),
        "move_pose": lambda a, b, c: py.move(a, b, c),
        "two_arc": lambda a, b, c: py.two_arc(a, b, c),
    }
    out, why = {}, {}
    for op, gen in gens.items():
        if op == "move_pose" and not fully:
            why[op] = "is the 2-arc on this vehicle"
            continue
        got, err = [], None
        for _ in range(40 * count):
            a, b, c = (m4image.f32(float(x)) for x in gen())
            try:
                res = calls[op](a, b, c)
            except MotionError as exc:
                err = exc.code
                continue
            if res.get("limited"):  # saturated: not the IK's common path (and an older generator refuses it)
                err = "steer_limit"
                continue
            got.append((a, b, c))
            if len(got) == count:
                break
        if got:
            out[op] = got
        else:
            why[op] = f"refused ({err})"
    return out, why, calls, py


def write_inputs(v, cmds, build: Path, runtime: bool):
    build.mkdir(parents=True, exist_ok=True)
    lines = ["/* Written by bench/bench.py: the benchmark's command lists. */"]
    for op, lst in cmds.items():
        rows = ", ".join("{ %s, %s, %s }" % tuple(m4image.c_float(x) for x in c) for c in lst)
        lines.append(f"#define HAVE_{op} 1")
        lines.append(f"static const bcmd_t cmds_{op}[] = {{ {rows} }};")
    (build / "bench_cmds.h").write_text("\n".join(lines) + "\n")
    kind = {FULLY: 0, PARTIALLY: 1}.get(v.kind, 2)
    lo, hi = v.limits.steer
    ws = v.limits.wheel_speed

    def init(vals, fmt):
        return "{ " + ", ".join(fmt(x) for x in vals) + " }"

    fl = lambda x: repr(float(x)) + "f"  # noqa: E731
    (build / "bench_vehicle.h").write_text(
        "/* Written by bench/bench.py from the vehicle file: the constants of the hand-written baseline. */\n"
        f"#define HAND_N {v.n}\n#define HAND_KIND {kind} /* 0 fully, 1 partially, 2 skid steered */\n"
        f"#define HAND_X_REF {fl(v.x_ref)}\n#define HAND_STEER_MIN {fl(lo)}\n#define HAND_STEER_MAX {fl(hi)}\n"
        f"#define HAND_HAS_SPEED_LIMIT {int(ws is not None)}\n#define HAND_SPEED_MAX {fl(ws or 0.0)}\n"
        f"#define HAND_X_INIT {init([w.x for w in v.wheels], fl)}\n"
        f"#define HAND_Y_INIT {init([w.y for w in v.wheels], fl)}\n"
        f"#define HAND_STEERED_INIT {init([int(w.steered) for w in v.wheels], str)}\n"
    )
    # CasADi's own code generation of the same two maps, single precision.
    import casadi as cs

    ex = kinematics.vehicle_maps(v)
    fns = [ex["velocity_twist"].fn, ex["wheels"].fn]
    cg = cs.CodeGenerator("cas.c", {"casadi_real": "float", "casadi_int": "int", "with_header": True, "prefix": "cas_"})
    for f in fns:
        cg.add(f)
    cg.generate(str(build) + os.sep)
    hdr = (build / "cas.h").read_text()
    sizes = {k: max(getattr(f, f"sz_{k}")() for f in fns) for k in ("arg", "res", "iw", "w")}
    (build / "cas.h").write_text(hdr + "".join(f"#define CAS_SZ_{k.upper()} {max(n, 4)}\n" for k, n in sizes.items()))


# ---------------------------------------------------------------- builds
def defines(name, runtime):
    d = m4image.vehicle_defines(name)
    if runtime:
        d += ["-DBENCH_RUNTIME"]
    return d


def build_host(folder: Path, build: Path, name: str, runtime: bool, reps: int, cg_reps: int) -> Path:
    cc = shutil.which("gcc") or shutil.which("cc")
    objs = []
    for src in size.sources(folder):
        o = build / f"lib_{src.stem}.o"
        run([cc, *HOST_CFLAGS, *size.STRICT, *cbuild.includes(folder), "-c", str(src), "-o", str(o)])
        objs.append(o)
    common = [
        *HOST_CFLAGS,
        *cbuild.includes(folder),
        f"-I{build}",
        f"-I{HERE}",
        f"-I{m4image.HARNESS}",
        *defines(name, runtime),
        f"-DBENCH_REPS={reps}",
        f"-DBENCH_CG_REPS={cg_reps}",
    ]
    run([cc, *common, *STRICT_BASELINE, "-c", str(HERE / "hand.c"), "-o", str(build / "hand.o")])
    run([cc, *common, "-Wall", "-Wextra", "-Werror", "-c", str(HERE / "driver.c"), "-o", str(build / "driver.o")])
    run([cc, *common, "-w", "-c", str(build / "cas.c"), "-o", str(build / "cas.o")])
    exe = build / "bench_host"
    # -z now: libm symbols are bound at load time, so no first call pays for lazy binding.
    run(
        [
            cc,
            *map(str, objs),
            str(build / "hand.o"),
            str(build / "driver.o"),
            str(build / "cas.o"),
            "-lm",
            "-Wl,-z,now",
            "-o",
            str(exe),
        ]
    )
    return exe


def build_m4(folder: Path, build: Path, name: str, runtime: bool, reps: int) -> Path:
    return m4image.build_image(
        folder,
        HERE / "driver.c",
        build / "m4",
        defines=[*defines(name, runtime), "-DBENCH_TARGET", f"-DBENCH_REPS={reps}"],
        extra_sources=[HERE / "hand.c"],
        loose_sources=[build / "cas.c"],
        includes=[build, HERE],
        opt="-O2",
    )


def run(cmd, **kw):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))}\n{r.stdout[-2000:]}{r.stderr[-4000:]}")
    return r.stdout


def parse_runs(text):
    runs, checks, cal, refused = {}, {}, None, {}
    for line in text.splitlines():
        t = line.split()
        if not t:
            continue
        if t[0] == "RUN":
            runs.setdefault(t[1], []).append((int(t[2]), int(t[3])))
            refused[t[1]] = int(t[4])
        elif t[0] == "CHECK":
            d = t[4]
            d = m4image._f(d[1:]) if d.startswith("x") else float(d)
            checks[t[1]] = (int(t[2]), int(t[3]), d)
        elif t[0] == "CAL":
            cal = (int(t[1]), int(t[2]))
    return runs, checks, cal, refused


# ---------------------------------------------------------------- measurements
def entry_function(runner, name):
    op, impl = runner.rsplit("_", 1)
    if impl == "hand":
        return "hand_velocity"
    if impl == "casadi":
        return "cas_velocity"
    return f"{name}_{op}"


def callgrind(exe: Path, runner: str, fn: str, work: Path):
    """Inclusive Ir per call of fn when only `runner` runs (valgrind --tool=callgrind)."""
    out = work / f"cg.{runner}.out"
    subprocess.run(
        [
            "valgrind",
            "--tool=callgrind",
            f"--callgrind-out-file={out}",
            "--compress-strings=no",
            "--compress-pos=no",
            str(exe),
            "cg",
            runner,
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    calls = cost = 0
    caller, cfn, pending = None, None, 0
    for line in out.read_text().splitlines():
        if line.startswith("fn="):
            caller = line[3:].strip()
        elif line.startswith("cfn="):
            cfn = line[4:].strip()
        elif line.startswith("calls="):
            pending = int(line[6:].split()[0])
        elif pending:
            # Only the runner's own calls (not, say, the runtime's set-up calling the velocity IK).
            if cfn is not None and cfn.split(".")[0] == fn and caller is not None and caller.startswith("run_"):
                calls += pending
                cost += int(line.split()[1])
            pending = 0
    return cost / calls if calls else None


def python_ns(calls, py, cmds, op, reps):
    f = calls[op]
    best = None
    for _ in range(3):
        t0 = time.perf_counter_ns()
        for _ in range(reps):
            for a, b, c in cmds:
                f(a, b, c)
        dt = (time.perf_counter_ns() - t0) / (reps * len(cmds))
        best = dt if best is None else min(best, dt)
    return best


def bench_vehicle(name, args, work: Path, generated=None):
    v = load_vehicle(str(ROOT / "vehicles" / f"{name}.yaml"), f"vehicles/{name}.yaml")
    folder = Path(generated or args.generated).resolve() / name
    cmds, why, calls, py = pick_commands(v, args.commands, 7000 + sum(map(ord, name)))
    if "velocity" not in cmds:
        raise RuntimeError(f"{name}: no velocity command succeeds")
    build = work / name
    runtime = (folder / f"{name}_runtime.h").exists()
    write_inputs(v, cmds, build, runtime)
    try:
        exe = build_host(folder, build, name, runtime, args.host_reps, args.cg_reps)
    except RuntimeError as exc:
        if not runtime:
            raise
        log(f"{name}: the runtime benchmark does not build against this runtime API; measured without it:\n{exc}")
        runtime = False
        why["rt_step"] = "runtime API changed (see stderr)"
        exe = build_host(folder, build, name, runtime, args.host_reps, args.cg_reps)
    if not runtime and "rt_step" not in why:
        why["rt_step"] = f"no {name}_runtime.h"
    res = {"name": name, "why": why, "ir": {}, "m4": {}, "ns": {}, "py": {}, "checks": {}, "m4checks": {}}
    # host ns
    runs, res["checks"], _, refused = parse_runs(run([exe]))
    for r, k in refused.items():
        # The Python backend accepted these commands; if the C refuses some, its time is not the function's.
        if k and r.endswith("_wlgen"):
            op = r[: -len("_wlgen")]
            if op == "velocity":
                raise RuntimeError(f"{name}: the C velocity IK refused {k} benchmark commands")
            why[op] = f"the C refuses {k} of the {len(cmds[op])} commands the Python backend accepts"
            runs.pop(r)
    per = {r: min(e / c for c, e in lst) for r, lst in runs.items()}
    for r, x in per.items():
        if r != "empty":
            res["ns"][r] = max(x - per["empty"], 0.0)
    # callgrind
    if shutil.which("valgrind"):
        for r in per:
            if r != "empty":
                res["ir"][r] = callgrind(exe, r, entry_function(r, name), build)
    else:
        log("valgrind not installed: no host instruction counts")
    # Cortex-M4F under QEMU
    if not m4image.missing_tools():
        elf = build_m4(folder, build, name, runtime, args.m4_reps)
        runs, res["m4checks"], cal, _ = parse_runs(m4image.run_qemu(elf, icount=True, timeout=600))
        runs = {r: v for r, v in runs.items() if r == "empty" or r in res["ns"]}
        per_tick = 2 * cal[0] / cal[1]  # instructions per SysTick tick (40 expected)
        res["per_tick"] = per_tick
        per = {r: sum(e for _, e in lst) / sum(c for c, _ in lst) for r, lst in runs.items()}
        for r, x in per.items():
            if r != "empty":
                res["m4"][r] = (x - per["empty"]) * per_tick
    else:
        log(f"no Cortex-M4F image: missing {', '.join(m4image.missing_tools())}")
    # Python backend
    for op, lst in cmds.items():
        res["py"][op] = python_ns(calls, py, lst, op, args.py_reps)
    res["n_cmds"] = {op: len(lst) for op, lst in cmds.items()}
    return res


# ---------------------------------------------------------------- report
def fmt(x, digits=0):
    if x is None:
        return "-"
    return f"{x:,.{digits}f}"


def ratio(a, b):
    if a is None or b is None or b == 0:
        return "-"
    return f"{a / b:.2f}"


def table(results):
    head = [
        "vehicle",
        "function",
        "Ir wlgen",
        "Ir hand",
        "Ir CasADi",
        "Ir wlgen/hand",
        "M4 wlgen",
        "M4 hand",
        "M4 CasADi",
        "M4 wlgen/hand",
        "M4 CasADi/wlgen",
        "ns wlgen",
        "ns hand",
        "ns CasADi",
        "ns Python",
        "Python/wlgen",
    ]
    rows = []
    for res in results:
        for fn in FUNCTIONS:
            key = f"{fn}_wlgen"
            if key not in res["ns"]:
                rows.append([res["name"], fn] + ["-"] * 13 + [f"n/a: {res['why'].get(fn, 'not measured')}"])
                continue
            g = lambda d, impl, fn=fn: d.get(f"{fn}_{impl}")  # noqa: E731
            rows.append(
                [
                    res["name"],
                    fn,
                    fmt(g(res["ir"], "wlgen")),
                    fmt(g(res["ir"], "hand")),
                    fmt(g(res["ir"], "casadi")),
                    ratio(g(res["ir"], "wlgen"), g(res["ir"], "hand")),
                    fmt(g(res["m4"], "wlgen")),
                    fmt(g(res["m4"], "hand")),
                    fmt(g(res["m4"], "casadi")),
                    ratio(g(res["m4"], "wlgen"), g(res["m4"], "hand")),
                    ratio(g(res["m4"], "casadi"), g(res["m4"], "wlgen")),
                    fmt(g(res["ns"], "wlgen"), 1),
                    fmt(g(res["ns"], "hand"), 1),
                    fmt(g(res["ns"], "casadi"), 1),
                    fmt(res["py"].get(fn), 0),
                    fmt(res["py"][fn] / g(res["ns"], "wlgen"), 0) if fn in res["py"] and g(res["ns"], "wlgen") else "-",
                ]
            )
    return head, rows


def compare_table(before, after):
    """wlgen's instruction counts per function: the baseline generator's output against the current one."""
    head = [
        "vehicle",
        "function",
        "Ir before",
        "Ir after",
        "Ir after/before",
        "M4 before",
        "M4 after",
        "M4 after/before",
    ]
    rows = []
    for b, a in zip(before, after):
        for fn in FUNCTIONS:
            key = f"{fn}_wlgen"
            if key not in a["ns"] or key not in b["ns"]:
                continue
            rows.append(
                [
                    a["name"],
                    fn,
                    fmt(b["ir"].get(key)),
                    fmt(a["ir"].get(key)),
                    ratio(a["ir"].get(key), b["ir"].get(key)),
                    fmt(b["m4"].get(key)),
                    fmt(a["m4"].get(key)),
                    ratio(a["m4"].get(key), b["m4"].get(key)),
                ]
            )
    return head, rows


def markdown(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "|".join("---:" if i > 1 else "---" for i in range(len(head))) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def plain(head, rows):
    w = [max(len(r[i]) for r in [head] + rows) for i in range(len(head))]
    return "\n".join(
        "  ".join(c.rjust(w[i]) if i > 1 else c.ljust(w[i]) for i, c in enumerate(r)).rstrip()
        for r in [head, ["-" * x for x in w]] + rows
    )


def versions():
    def first(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True).stdout.splitlines()[0].strip()
        except (OSError, IndexError):
            return "absent"

    cpu = "unknown"
    try:
        cpu = next(ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return [
        f"host: {cpu}, {platform.system()} {platform.machine()}, {first(['gcc', '--version'])}",
        f"target compiler: {first([m4image.M4.cc, '--version'])}",
        f"emulator: {first([m4image.QEMU, '--version'])}",
        f"valgrind: {first(['valgrind', '--version'])}",
        f"Python {platform.python_version()}",
    ]


def checks_text(results):
    out = []
    for res in results:
        for where, ch in (("host", res["checks"]), ("Cortex-M4F", res["m4checks"])):
            for impl, (n, mism, d) in sorted(ch.items()):
                flag = "" if mism == 0 and d < 1e-4 else "  <-- DIFFERS"
                out.append(
                    f"- {res['name']} {where}: {impl} vs wlgen over {n} velocity commands: "
                    f"{mism} status mismatches, max |difference| {d:.3g}{flag}"
                )
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--vehicle", action="append", choices=VEHICLES, help="vehicle (repeatable; default: all)")
    ap.add_argument("--quick", action="store_true", help="tiny run (smoke test): few commands and repetitions")
    ap.add_argument("--out", default=str(HERE / "RESULTS.md"), help="Markdown results file (default bench/RESULTS.md)")
    ap.add_argument(
        "--generated",
        metavar="DIR",
        default=str(ROOT / "generated"),
        help="the generated folders to measure (default generated/; e.g. a candidate generator's output)",
    )
    ap.add_argument("--keep", metavar="DIR", help="build in DIR and keep it (default: a temporary folder)")
    ap.add_argument(
        "--baseline",
        metavar="DIR",
        help="also measure another generated tree (e.g. an older wlgen's output) in the same run and "
        "print wlgen's instruction counts before (DIR) and after (--generated) side by side",
    )
    args = ap.parse_args(argv)
    args.commands = 4 if args.quick else 16
    args.host_reps = 20 if args.quick else 2000
    args.cg_reps = 1 if args.quick else 10
    args.m4_reps = 2 if args.quick else 64
    args.py_reps = 1 if args.quick else 20
    names = args.vehicle or VEHICLES
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="wlgen-bench-"))
    t0 = time.time()
    try:
        results, baseline = [], []
        for name in names:
            if args.baseline:
                log(f"{name} (baseline {args.baseline}) ...")
                baseline.append(bench_vehicle(name, args, work / "baseline", generated=args.baseline))
            log(f"{name} ...")
            results.append(bench_vehicle(name, args, work))
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    head, rows = table(results)
    print(plain(head, rows))
    compare = []
    if baseline:
        chead, crows = compare_table(baseline, results)
        print(plain(chead, crows))
        rel = os.path.relpath(args.generated)
        after = args.generated if rel.startswith("..") else rel
        compare = [
            f"Before and after, measured in the same run: `--baseline {args.baseline}` (before) against "
            f"`--generated {after}` (after), the same commands, harness and compilers:",
            "",
            markdown(chead, crows),
            "",
        ]
    checks = checks_text(results)
    print("\n".join(checks))
    cmd = (
        "python3 bench/bench.py"
        + "".join(f" --vehicle {n}" for n in (args.vehicle or []))
        + (" --quick" if args.quick else "")
        + (f" --baseline {args.baseline}" if args.baseline else "")
    )
    per_tick = sorted({round(r.get("per_tick", 0.0), 3) for r in results if "per_tick" in r})
    text = [
        "# Benchmark of the emitted C",
        "",
        f"Measured by `{cmd}` ({time.time() - t0:.0f} s); reproduce from a checkout with:",
        "",
        "```sh",
        "apt-get install gcc valgrind gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm",
        "python3 -m pip install -e '.[test]'",
        *(
            [
                f"# the baseline: an older wlgen's generated tree, e.g. of commit COMMIT: mkdir -p "
                f"{os.path.dirname(os.path.normpath(args.baseline))} && git archive COMMIT generated | tar -x -C "
                f"{os.path.dirname(os.path.normpath(args.baseline))}"
            ]
            if args.baseline
            else []
        ),
        cmd,
        "```",
        "",
        "Columns: instructions per call on the host (`Ir`, valgrind --tool=callgrind: inclusive Ir of the "
        "called function, libm included, divided by its calls); on the emulated Cortex-M4F (`M4`: QEMU "
        "mps2-an386 `-icount shift=0`, counted with SysTick, "
        f"{', '.join(f'{p:g}' for p in per_tick) or '-'} instructions per tick by calibration, loop overhead "
        "subtracted); host nanoseconds per call (`ns`, best of 5 rounds, loop overhead subtracted). "
        "`wlgen`: the generated code through its header (prev_steer NULL); `hand`: bench/hand.c, a plain "
        "hand-written float velocity IK (per wheel: body velocity at the wheel, atan2f, sqrtf, flip by pi "
        "into the steer limits, speed-limit scaling); `CasADi`: CasADi's own code generation of the same "
        "velocity and wheel maps with casadi_real=float, followed by the same flip and scaling as hand.c; "
        "`Python`: wlgen's Python backend. All C at -O2, float. Each function runs over "
        f"{', '.join(sorted({str(n) for r in results for n in r['n_cmds'].values()}))} commands that succeed "
        "on the vehicle; rt_step is one step of the runtime in steady velocity driving (a HAL whose motors "
        "follow at once).",
        "",
        markdown(head, rows),
        "",
        *compare,
        "Why the generated code loses to the hand-written C, what to change in the generator, and what that "
        "change measured: bench/README.md (the change itself, applied by hand to two vehicles: "
        "bench/generator_fix.diff).",
        "",
        "Agreement of the baselines with the generated code (same commands):",
        "",
        *checks,
        "",
        "Machine:",
        "",
        *[f"- {x}" for x in versions()],
        "",
    ]
    Path(args.out).write_text("\n".join(text))
    log(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
