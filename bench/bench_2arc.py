#!/usr/bin/env python3
"""Benchmark of one 2-arc solve in the emitted C, over a random goal set (a benchmark, not a test).

Per example vehicle: N random goals (|x|, |y| <= 5 m, heading in [-pi, pi]);
instructions of every `<name>_two_arc` call on the host (valgrind
--tool=callgrind --dump-before=bench_one: one profile dump per call, its
instruction total minus that of an empty call), host nanoseconds per call
(best of 7, empty call subtracted), both as worst case and median; beside, for
scale, the Python planner (wlgen.backends.plan2arc) and the dense reference search of
the tests (tests/plan2arc_reference.py, vectorised numpy, on a subset).

    python3 bench/bench_2arc.py            # 10,000 goals per vehicle, writes bench/RESULTS_2arc.md (~3 min)
    python3 bench/bench_2arc.py --n 200    # fewer goals
"""

from __future__ import annotations

import argparse
import glob
import math
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from wlgen.backends import plan2arc
from wlgen.codegen import admissible, cbuild
from wlgen.frontend.model import load_vehicle


def goals_for(n, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-5, 5, n), rng.uniform(-5, 5, n), rng.uniform(-math.pi, math.pi, n)])


def build(name, goals, tmp):
    folder = ROOT / "generated" / name
    rows = ",\n".join("    {%rf, %rf, %rf}" % tuple(float(np.float32(x)) for x in g) for g in goals)
    (tmp / "bench_goals.h").write_text(
        f"#define BENCH_N {len(goals)}\nstatic const float bench_goals[BENCH_N][3] = {{\n{rows}\n}};\n"
    )
    exe = tmp / f"b_{name}"
    srcs = [str(p) for p in cbuild.sources(folder)]
    subprocess.run(
        [
            "gcc",
            "-std=c99",
            "-O2",
            "-g",
            *cbuild.endpoint_cap(folder),
            *cbuild.includes(folder),
            f"-I{tmp}",
            f"-I{ROOT / 'targets'}",
            f"-DVEH={name}",
            f"-DVEH_U={name.upper()}",
            str(HERE / "bench_2arc.c"),
            *srcs,
            "-o",
            str(exe),
            "-lm",
        ],
        check=True,
    )
    return exe


def callgrind_per_call(exe, tmp):
    out = tmp / "cg.out"
    subprocess.run(
        [
            "valgrind",
            "--tool=callgrind",
            "--dump-before=bench_one",
            "--dump-before=bench_nop",
            f"--callgrind-out-file={out}",
            str(exe),
        ],
        check=True,
        capture_output=True,
    )
    dumps = sorted(glob.glob(str(out) + ".*"), key=lambda p: int(p.rsplit(".", 1)[1]))
    totals = []
    for p in dumps:
        text = Path(p).read_text()
        m = re.search(r"^(?:summary|totals): (\d+)", text, re.M)
        totals.append(int(m.group(1)) if m else 0)
    # dump k (k >= 1) holds everything from entering call k-1 to entering call k
    # (the call plus a handful of loop instructions)
    return totals[1:]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=10000, help="random goals per vehicle (the tests use 10,000 too)")
    ap.add_argument("--ref", type=int, default=50, help="goals for the dense reference search timing")
    ap.add_argument("--out", default=str(HERE / "RESULTS_2arc.md"))
    args = ap.parse_args()
    if not shutil.which("valgrind"):
        sys.exit("bench_2arc: valgrind is needed (apt-get install valgrind)")
    import plan2arc_reference as ref

    lines = [
        "# One 2-arc solve in the emitted C (float, -O2, host)",
        "",
        f"Measured by `python3 bench/bench_2arc.py --n {args.n}`: {args.n} random goals per vehicle "
        "(|x|, |y| <= 5 m, heading in [-pi, pi], seeded), the same goals for every column. "
        "`Ir`: instructions per call from callgrind (one dump per call; includes the few instructions of the loop); "
        "`ns`: host time per call (best of 7, empty call subtracted); Python planner and dense reference "
        f"(tests/plan2arc_reference.py, on the first {args.ref} goals) for scale.",
        "",
        "| vehicle | solved | Ir median | Ir worst | ns median | ns worst | Python planner median (us) | dense reference per goal (ms) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for vf in sorted((ROOT / "vehicles").glob("*.yaml")):
        v = load_vehicle(str(vf), f"vehicles/{vf.name}")
        goals = goals_for(args.n, 7)
        with tempfile.TemporaryDirectory() as t:
            tmp = Path(t)
            exe = build(v.name, goals, tmp)
            ir = callgrind_per_call(exe, tmp)[: len(goals)]  # the dump at exit is not a call
            ns = [
                float(x)
                for x in subprocess.run([str(exe), "t"], capture_output=True, text=True, check=True).stdout.split()
            ]
        S = admissible.admissible_set(v)
        py_t, solved = [], 0
        for g in goals:
            t0 = time.perf_counter()
            sol = plan2arc.plan_2arc(g[0], g[1], g[2], v.x_ref, S)
            py_t.append(time.perf_counter() - t0)
            solved += sol is not None
        veh = ref.Vehicle(v.x_ref, [(w.x, w.y) for w in v.wheels if w.steered], *v.limits.steer)
        t0 = time.perf_counter()
        ref.reference_costs(goals[: args.ref], veh)
        ref_ms = (time.perf_counter() - t0) / args.ref * 1e3
        lines.append(
            f"| {v.name} | {solved}/{len(goals)} | {statistics.median(ir):,.0f} | {max(ir):,} | "
            f"{statistics.median(ns):.0f} | {max(ns):.0f} | {statistics.median(py_t) * 1e6:.0f} | {ref_ms:.1f} |"
        )
        print(lines[-1], flush=True)
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
