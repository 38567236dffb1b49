#!/usr/bin/env python3
"""Performance on the emulated Cortex-M4F: the figures of issue 13, now against their goals.

One command prints the whole table:

    python3 bench/perf.py                          # vehicles/*.yaml, ~2 min on two cores
    python3 bench/perf.py my_rover.yaml --callgrind  # any vehicle files; host Ir too
    python3 bench/perf.py --generated DIR          # measure an existing generated tree (e.g. an older wlgen's)
    python3 bench/perf.py --opt Os                 # the code built at -Os (default -O2; flash is always -Os)

Per vehicle (generated with `wlgen generate`, the path users take, unless --generated):

* velocity IK, instructions per call of ``<name>_velocity`` and of the plain
  hand-written baseline (bench/plain.c: per wheel the body velocity at the
  wheel, atan2f, sqrtf, a flip by pi into the steer limits; no argument
  checks, no speed scaling) over four command sets: prev_steer NULL with no
  flipped wheel, prev_steer NULL with flips, prev_steer near the target, and
  prev_steer random inside the limits.  The driver first checks that both
  compute the same steer angles and speeds on every command;
* one 2-arc solve (``<name>_two_arc``, prev_steer NULL) for each of 200 random
  goals (x, y uniform in +-5 m, heading in [-pi, pi], seeded): the worst and
  the median;
* one ``<name>_rt_step`` in steady velocity driving (a HAL whose motors
  follow at once, 1 kHz);
* flash at -Os of the kinematics + planner + runtime objects (vehicle and
  wl/ library) and what a second vehicle adds (its own objects only).

Instructions: QEMU ``mps2-an386`` (Cortex-M4F) with ``-icount shift=0``, read
through SysTick (calibrated in the image; ~40 instructions a tick) over
PERF_REPS passes of each command set, the same loop around an empty function
subtracted; one 2-arc solve is timed alone (resolution one tick).  With
--callgrind also the host's instructions (valgrind, x86-64).  --opt Os|O2 (default
O2): the optimisation level of the measured images (library, vehicle and driver)
and of the callgrind build; the flash column is always -Os.
"""

from __future__ import annotations

import argparse
import math
import shutil
import statistics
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
from wlgen.codegen import cbuild
from wlgen.frontend.model import FULLY, PARTIALLY, load_vehicle
from wlgen.tools import size, toolchains

#: The runtime's states (wl_rt_state_t of wl_abi.h), by value.
STATES = ("IDLE", "POSITION_STEERING", "POSITION_DRIVING", "VELOCITY_STEERING", "VELOCITY_DRIVING", "STOPPING", "FAULT")
SETS = ("prev NULL, no flip", "prev NULL, flips", "prev near the target", "prev random in the limits")
GOALS = {  # figure: (goal, comparison)
    "velocity": 0.7,
    "two_arc": 20000,
    "rt_step": 1000,
    "flash": 8.0,
}


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def run(cmd, **kw):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))}\n{r.stdout[-2000:]}{r.stderr[-4000:]}")
    return r.stdout


# ---------------------------------------------------------------- commands
def _steered_speeds(v, res):
    return [s for s, w in zip(res["speed"], v.wheels) if w.steered]


def pick_sets(v, count, seed):
    """The four velocity command sets: (v, w, crab, prev or None), each solved by the Python backend
    without saturation, speed scaling or a wheel at (near) zero speed, so the plain baseline's answer
    is the same one."""
    py = PythonBackend(v)
    rng = np.random.default_rng(seed)
    lo, hi = v.limits.steer
    fully = v.kind == FULLY
    steered = any(w.steered for w in v.wheels)
    f32 = m4image.f32

    def solve(a, b, c, prev):
        try:
            res = py.velocity(a, b, c, prev)
        except MotionError:
            return None
        if res["limited"]:
            return None
        if res["scale"] < 1.0:  # below the wheel speed limit: the plain baseline does no scaling
            k = res["scale"] * rng.uniform(0.5, 0.95)
            a, b = f32(a * k), f32(b * k)
            try:
                res = py.velocity(a, b, c, prev)
            except MotionError:
                return None
            if res["limited"] or res["scale"] < 1.0:
                return None
        top = max(abs(s) for s in res["speed"])
        if top == 0.0 or any(abs(s) < 1e-3 * top for s in _steered_speeds(v, res)):
            return None
        return (a, b, c), res

    def gen(backward):
        sign = -1.0 if backward else 1.0
        a = f32(sign * rng.uniform(0.05, 1.0))
        b = f32(rng.uniform(-0.8, 0.8))
        c = f32(rng.uniform(-1.2, 1.2)) if fully else 0.0
        return a, b, c

    out = [[] for _ in SETS]
    for _ in range(400 * count):
        if all(len(s) >= count for s in out):
            break
        k = int(rng.integers(0, 4))
        if len(out[k]) >= count:
            continue
        if k in (0, 1):
            got = solve(*gen(backward=(k == 1)), None)
            if got is None:
                continue
            flips = any(s < 0 for s in _steered_speeds(v, got[1]))
            if flips != (k == 1):
                continue
            out[k].append((*got[0], None))
        elif k == 2:
            got = solve(*gen(backward=bool(rng.integers(0, 2))), None)
            if got is None:
                continue
            prev = [
                f32(min(max(s + rng.uniform(-0.05, 0.05), lo + 1e-3), hi - 1e-3)) if w.steered else 0.0
                for s, w in zip(got[1]["steer"], v.wheels)
            ]
            again = solve(*got[0], prev)
            if again is None or again[0] != got[0]:
                continue
            out[k].append((*got[0], prev))
        else:
            prev = [f32(rng.uniform(lo, hi)) for _ in v.wheels]
            got = solve(*gen(backward=bool(rng.integers(0, 2))), prev)
            if got is None:
                continue
            out[k].append((*got[0], prev))
    if not steered:
        out[1] = []  # nothing to flip on a skid-steered vehicle
    return out


def write_headers(v, sets, goals, rt_cmd, build: Path):
    build.mkdir(parents=True, exist_ok=True)
    cf = m4image.c_float
    prevs, lines = (
        [],
        ["/* Written by bench/perf.py: the benchmark's command sets, prev_steer rows and 2-arc goals. */"],
    )
    for k, cmds in enumerate(sets):
        rows = []
        for a, b, c, prev in cmds:
            idx = -1
            if prev is not None:
                idx = len(prevs)
                prevs.append(prev)
            rows.append(f"{{ {cf(a)}, {cf(b)}, {cf(c)}, {idx} }}")
        rows = rows or ["{ 0.0f, 0.0f, 0.0f, -1 }"]
        lines.append(f"static const vcmd_t perf_set{k}[] = {{ {', '.join(rows)} }};")
    prevs = prevs or [[0.0] * v.n]
    lines.append(
        f"static const float perf_prev[{len(prevs)}][VEH_N] = {{ "
        + ", ".join("{ " + ", ".join(cf(x) for x in p) + " }" for p in prevs)
        + " };"
    )
    lines.append(f"#define PERF_N_SETS {len(sets)}")
    lines.append(
        "static const vcmd_t *const perf_sets[PERF_N_SETS] = { "
        + ", ".join(f"perf_set{k}" for k in range(len(sets)))
        + " };"
    )
    lines.append("static const int perf_set_n[PERF_N_SETS] = { " + ", ".join(str(len(s)) for s in sets) + " };")
    lines.append(f"#define PERF_N_GOALS {len(goals)}")
    lines.append(
        "static const goal_t perf_goals[PERF_N_GOALS] = { "
        + ", ".join(f"{{ {cf(x)}, {cf(y)}, {cf(h)} }}" for x, y, h in goals)
        + " };"
    )
    lines.append(f"static const vcmd_t perf_rt_cmd = {{ {cf(rt_cmd[0])}, {cf(rt_cmd[1])}, {cf(rt_cmd[2])}, -1 }};")
    (build / "perf_cmds.h").write_text("\n".join(lines) + "\n")
    kind = {FULLY: 0, PARTIALLY: 1}.get(v.kind, 2)
    lo, hi = v.limits.steer
    fl = lambda x: repr(float(x)) + "f"  # noqa: E731
    init = lambda vals, f: "{ " + ", ".join(f(x) for x in vals) + " }"  # noqa: E731
    (build / "plain_vehicle.h").write_text(
        "/* Written by bench/perf.py from the vehicle file: the constants of the plain baseline. */\n"
        f"#define PLAIN_N {v.n}\n#define PLAIN_KIND {kind} /* 0 fully, 1 partially, 2 skid steered */\n"
        f"#define PLAIN_X_REF {fl(v.x_ref)}\n#define PLAIN_STEER_MIN {fl(lo)}\n#define PLAIN_STEER_MAX {fl(hi)}\n"
        f"#define PLAIN_X_INIT {init([w.x for w in v.wheels], fl)}\n"
        f"#define PLAIN_Y_INIT {init([w.y for w in v.wheels], fl)}\n"
        f"#define PLAIN_STEERED_INIT {init([int(w.steered) for w in v.wheels], str)}\n"
    )


# ---------------------------------------------------------------- measuring
def measure_m4(folder: Path, build: Path, name: str, reps: int, opt: str = "-O2"):
    elf = m4image.build_image(
        folder,
        HERE / "perf_driver.c",
        build / "m4",
        defines=[*m4image.vehicle_defines(name), "-DBENCH_TARGET", f"-DPERF_REPS={reps}"],
        extra_sources=[HERE / "plain.c"],
        includes=[build, HERE],
        opt=opt,
    )
    text = m4image.run_qemu(elf, icount=True, timeout=900)
    res = {"vel": {}, "check": {}, "arc": [], "arc_status": []}
    cal = arc0 = None
    for line in text.splitlines():
        t = line.split()
        if not t:
            continue
        if t[0] == "CAL":
            cal = (int(t[1]), int(t[2]))
        elif t[0] == "VEL":
            res["vel"][(int(t[1]), t[2])] = (int(t[3]), int(t[4]), int(t[5]))
        elif t[0] == "CHECK":
            d = t[4]
            res["check"][int(t[1])] = (int(t[2]), int(t[3]), m4image._f(d[1:]) if d.startswith("x") else float(d))
        elif t[0] == "ARC0":
            arc0 = int(t[1])
        elif t[0] == "ARC":
            res["arc"].append(int(t[2]))
            res["arc_status"].append(int(t[3]))
        elif t[0] == "RT":
            res["rt"] = (int(t[1]), int(t[2]), int(t[3]))
        elif t[0] == "RTS":
            res.setdefault("rts", {})[int(t[1])] = (int(t[2]), int(t[3]), int(t[4]))
    per_tick = 2 * cal[0] / cal[1]
    res["per_tick"] = per_tick
    out = {"per_tick": per_tick, "vel": {}, "check": res["check"]}
    for set_ in range(len(SETS)):
        if (set_, "nop") not in res["vel"]:
            continue
        calls, e0, _ = res["vel"][(set_, "nop")]
        base = e0 / calls
        for impl in ("wlgen", "plain"):
            calls, e, refused = res["vel"][(set_, impl)]
            out["vel"][(set_, impl)] = ((e / calls - base) * per_tick, refused)
    out["arc"] = [(t - arc0) * per_tick for t in res["arc"]]
    out["arc_solved"] = sum(1 for s in res["arc_status"] if s == 0)
    if "rt" in res:
        calls, e, e0 = res["rt"][:3]
        out["rt"] = (e - e0) / calls * per_tick
    # rt_step per state: steps, the most and the mean instructions of one step (one step timed alone: a tick of
    # resolution, per_tick instructions)
    out["rt_states"] = {
        STATES[k]: (n, mx * per_tick, sm / n * per_tick) for k, (n, mx, sm) in res.get("rts", {}).items() if n
    }
    return out


def measure_callgrind(folder: Path, build: Path, name: str, sets, opt: str = "-O2"):
    """Host instructions per call (valgrind --tool=callgrind, at opt): (set, impl) -> Ir."""
    cc = shutil.which("gcc") or shutil.which("cc")
    exe = build / "perf_host"
    reps = 4
    run(
        [
            cc,
            "-std=c99",
            opt,
            *cbuild.includes(folder),
            f"-I{build}",
            f"-I{HERE}",
            f"-I{m4image.HARNESS}",
            *m4image.vehicle_defines(name),
            f"-DPERF_REPS={reps}",
            *map(str, size.sources(folder)),
            str(HERE / "plain.c"),
            str(HERE / "perf_driver.c"),
            "-lm",
            "-Wl,-z,now",
            "-o",
            str(exe),
        ]
    )
    out = {}
    for k, cmds in enumerate(sets):
        if not cmds:
            continue
        ir = {}
        for impl in (0, 1, 2):
            cg = build / f"cg.{k}.{impl}"
            subprocess.run(
                [
                    "valgrind",
                    "--tool=callgrind",
                    f"--callgrind-out-file={cg}",
                    "--toggle-collect=run_set*",
                    str(exe),
                    "vel",
                    str(k),
                    str(impl),
                ],
                capture_output=True,
                text=True,
                check=True,
            )
            tot = next(int(ln.split()[1]) for ln in cg.read_text().splitlines() if ln.startswith("totals:"))
            ir[impl] = tot / (reps * len(cmds))
        out[(k, "wlgen")] = ir[1] - ir[0]
        out[(k, "plain")] = ir[2] - ir[0]
    return out


def flash(folder: Path, work: Path):
    rep = size.measure(folder, toolchains.TARGETS["cortex-m4f"], "-Os", work)
    tot = veh = 0
    for part, c in rep.parts:
        b = c["code"] + c["rodata"] + c["data"]
        tot += b
        if not size.is_shared(part):
            veh += b
    return tot, veh


def bench_vehicle(path: Path, folder: Path, args, work: Path):
    v = load_vehicle(str(path), str(path))
    name = v.name
    seed = 1300 + sum(map(ord, name))
    sets = pick_sets(v, args.commands, seed)
    rng = np.random.default_rng(seed + 1)
    f32 = m4image.f32
    goals = [
        (f32(rng.uniform(-5, 5)), f32(rng.uniform(-5, 5)), f32(rng.uniform(-math.pi, math.pi)))
        for _ in range(args.goals)
    ]
    rt_cmd = next((c for s in sets for c in s if c[3] is None), None) or (0.1, 0.0, 0.0, None)
    build = work / name
    write_headers(v, sets, goals, rt_cmd, build)
    res = {"name": name, "n": v.n, "steered": any(w.steered for w in v.wheels), "sets": [len(s) for s in sets]}
    res.update(measure_m4(folder / name, build, name, args.reps, "-" + args.opt))
    if args.callgrind:
        res["ir"] = measure_callgrind(folder / name, build, name, sets, "-" + args.opt)
    res["flash"], res["flash_vehicle"] = flash(folder / name, build / "size")
    return res


# ---------------------------------------------------------------- report
def fmt(x, d=0):
    return "-" if x is None else f"{x:,.{d}f}"


def rng_of(xs, d=0, suffix=""):
    xs = [x for x in xs if x is not None]
    if not xs:
        return "-"
    lo, hi = min(xs), max(xs)
    return (f"{lo:,.{d}f}" if round(lo, d) == round(hi, d) else f"{lo:,.{d}f}–{hi:,.{d}f}") + suffix


def report(results, args):
    lines = []
    head = ["vehicle", "set", "cmds", "M4 wlgen", "M4 plain", "M4 wlgen/plain"]
    if args.callgrind:
        head += ["Ir wlgen", "Ir plain", "Ir wlgen/plain"]
    rows = []
    for r in results:
        for k, label in enumerate(SETS):
            if (k, "wlgen") not in r["vel"]:
                continue
            w, wr = r["vel"][(k, "wlgen")]
            p, pr = r["vel"][(k, "plain")]
            n, mism, diff = r["check"][k]
            row = [r["name"], label, str(n), fmt(w), fmt(p), f"{w / p:.2f}"]
            if args.callgrind:
                iw, ip = r["ir"][(k, "wlgen")], r["ir"][(k, "plain")]
                row += [fmt(iw), fmt(ip), f"{iw / ip:.2f}"]
            if mism or wr or pr or diff > 1e-5:
                row[1] += f" (DIFFERS: {mism} status, {wr}/{pr} refused, max diff {diff:.2g})"
            rows.append(row)
    lines += [
        "Velocity IK, instructions per call (plain: bench/plain.c; the driver checked that both give the same "
        "angles and speeds on every command)",
        "",
        markdown(head, rows),
        "",
    ]
    head = [
        "vehicle",
        "wheels",
        "2-arc worst",
        "2-arc median",
        "solved",
        "rt_step",
        "flash -Os (KiB)",
        "second vehicle adds (KiB)",
    ]
    rows = [
        [
            r["name"],
            str(r["n"]),
            fmt(max(r["arc"])),
            fmt(statistics.median(r["arc"])),
            f"{r['arc_solved']}/{len(r['arc'])}",
            fmt(r.get("rt")),
            f"{r['flash'] / 1024:.1f}",
            f"{r['flash_vehicle'] / 1024:.1f}",
        ]
        for r in results
    ]
    lines += [
        f"2-arc solve over {args.goals} random goals (x, y in +-5 m, heading in [-pi, pi]), rt_step in steady "
        f"velocity driving, M4 instructions per call at -{args.opt}; flash (code + rodata + data) of kinematics + "
        "planner + "
        "runtime at -Os",
        "",
        markdown(head, rows),
        "",
    ]
    head = ["vehicle", *STATES]
    rows = [
        [
            r["name"],
            *(
                f"{fmt(r['rt_states'][k][1])} ({fmt(r['rt_states'][k][2])})" if k in r.get("rt_states", {}) else "-"
                for k in STATES
            ),
        ]
        for r in results
    ]
    lines += [
        f"rt_step in every state, the most (and the mean) M4 instructions of one step at -{args.opt} (each step "
        "timed alone: "
        "a SysTick tick of resolution, 40 instructions; a session through idle, velocity steering and driving, "
        "a reversal, stopping, a 2-arc position move, a motor fault; '-': a state the session did not reach)",
        "",
        markdown(head, rows),
        "",
    ]
    st = [r for r in results if r["steered"]]
    six = [r for r in results if r["n"] == 6]
    rts_all = [x[1] for r in six for x in r.get("rt_states", {}).values()]
    ratios = [
        r["vel"][(k, "wlgen")][0] / r["vel"][(k, "plain")][0]
        for r in st
        for k in range(len(SETS))
        if (k, "wlgen") in r["vel"]
    ]
    ratios0 = [r["vel"][(0, "wlgen")][0] / r["vel"][(0, "plain")][0] for r in st if (0, "wlgen") in r["vel"]]
    arcs = [max(r["arc"]) for r in results]
    rts = [r.get("rt") for r in six]
    fl = [r["flash"] / 1024 for r in six]
    flv = [r["flash_vehicle"] / 1024 for r in six]

    def met(xs, goal):
        xs = [x for x in xs if x is not None]
        return "-" if not xs else ("met" if max(xs) <= goal else "not met")

    head = ["figure", "now", "goal", ""]
    rows = [
        [
            "velocity IK, wlgen / plain hand-written, vehicles with steered wheels, all four sets",
            rng_of(ratios, 2) + f" ({rng_of(ratios0, 2)} with prev_steer NULL and no flip)",
            "≤ 0.7",
            met(ratios, GOALS["velocity"]),
        ],
        [
            f"2-arc solve, worst over {args.goals} random goals (x, y in ±5 m, any heading)",
            rng_of(arcs) + " instructions",
            "≤ 20,000",
            met(arcs, GOALS["two_arc"]),
        ],
        ["`rt_step` in steady velocity driving, 6 wheels", rng_of(rts), "≤ 1,000", met(rts, GOALS["rt_step"])],
        [
            "`rt_step`, the most of one step in any state, 6 wheels",
            rng_of(rts_all),
            "≤ 1,000",
            met(rts_all, GOALS["rt_step"]),
        ],
        [
            "flash, kinematics + planner + runtime, 6 wheels, `-Os`",
            rng_of(fl, 1, " KiB") + f" (a second vehicle adds {rng_of(flv, 1, ' KiB')})",
            "≤ 8 KiB",
            met(fl, GOALS["flash"]),
        ],
    ]
    names = ", ".join(r["name"] for r in results)
    lines += [
        f"Issue 13's table (vehicles: {names}; 6 wheels: {', '.join(r['name'] for r in six) or '-'})",
        "",
        markdown(head, rows),
        "",
    ]
    ticks = sorted({round(r["per_tick"], 3) for r in results})
    lines.append(
        f"QEMU mps2-an386 -icount shift=0, SysTick {', '.join(f'{t:g}' for t in ticks)} instructions a tick; "
        f"{args.reps} passes per command set; arm-none-eabi-gcc -{args.opt} (flash -Os)."
    )
    return "\n".join(lines) + "\n"


def markdown(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "|".join("---:" if i > 1 else "---" for i in range(len(head))) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("vehicles", nargs="*", help="vehicle files (default: vehicles/*.yaml)")
    ap.add_argument(
        "--generated",
        metavar="DIR",
        help="measure this generated tree instead of generating (the vehicle files still give the commands)",
    )
    ap.add_argument("--quick", action="store_true", help="smoke run: few commands, goals and passes")
    ap.add_argument("--goals", type=int, help="2-arc goals (default 200)")
    ap.add_argument("--callgrind", action="store_true", help="also the host's instructions (valgrind)")
    ap.add_argument(
        "--opt",
        choices=("Os", "O2"),
        default="O2",
        help="optimisation level of the measured code (default O2; the flash column is always -Os)",
    )
    ap.add_argument("--out", help="also write the report (Markdown) to this file")
    ap.add_argument("--keep", metavar="DIR", help="build in DIR and keep it")
    args = ap.parse_args(argv)
    args.commands = 4 if args.quick else 16
    args.reps = 2 if args.quick else 16
    args.goals = args.goals or (20 if args.quick else 200)
    paths = [Path(p) for p in args.vehicles] or sorted((ROOT / "vehicles").glob("*.yaml"))
    missing = m4image.missing_tools()
    if missing:
        print(f"bench/perf.py: missing {', '.join(missing)} (the Cortex-M4F toolchain and QEMU)", file=sys.stderr)
        return 2
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="wlgen-perf-"))
    t0 = time.time()
    try:
        if args.generated:
            gen = Path(args.generated).resolve()
        else:
            gen = work / "generated"
            run([sys.executable, "-m", "wlgen.cli", "generate", *map(str, paths), "-o", str(gen)], cwd=str(ROOT))
        results = []
        for p in paths:
            log(f"{p.stem} ...")
            results.append(bench_vehicle(p, gen, args, work))
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    text = report(results, args)
    print(text)
    log(f"{time.time() - t0:.0f} s")
    if args.out:
        Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
