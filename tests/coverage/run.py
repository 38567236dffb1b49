"""Branch coverage of csrc/ by the project's own tests, as gcov measures it, in float and in double.

    python3 tests/coverage/run.py [--precision float double] [--parts c fuzz python] [--workdir DIR] [--json FILE]

Everything is compiled by gcc with ``--coverage -O0`` (the branches are the source's, not an optimiser's):
the example vehicles rendered from the current tree (``emit_c.outputs``, into WORKDIR/gen/) with the library
(csrc/, as ``generate`` copies it), and

* the C tests of tests/c (the table C_TESTS: how each is built and run, as its pytest file does, without
  sanitizers), once per precision;
* the fuzz harnesses of tests/fuzz, built without libFuzzer (tests/coverage/replay.c calls their entry points)
  and run over the committed corpus, once per precision; tests/c/fuzz_api.c, which has no corpus, over
  20,000 fixed pseudo-random inputs per vehicle;
* the Python tests that load the C through ctypes (PYTHON_TESTS), run by pytest with CC set to this script's
  compiler wrapper (``CC`` is the compiler wlgen.backends.cbackend.build_shared calls) and a fresh
  WLGEN_CACHE, so that every shared library they load is a coverage build.  Their float and double builds
  count towards the two precisions.

Every object's counts are read back with ``gcov -b -c --json-format`` and merged by source line: a branch
is taken if any build took it.  The measure is of the production configuration: a build with
-DWL_P2A_STATS (the planner's work counting, tests only) adds its counts only on lines where its branches
are those of the production build.  Reported: per file of csrc/ (the .c files and the inline functions of
the headers) and in total, branches taken / branches, raw and with the justified exclusions of
tests/coverage/unreachable.tsv (each: precision, file, function, the line's code snippet, branch numbers,
reason; keyed by function and snippet, never by line number); then every branch not taken that the list
does not justify, and every list entry that no longer matches a branch not taken (stale).  The example
vehicles' generated files are reported beside, for information.

Exit status 0 if the run succeeded (the figures are printed whatever they are); 1 if a build or a test
failed; 2 on bad arguments.  tests/test_coverage.py runs it and holds the goal (>= 95 % raw, every branch
not taken justified, nothing stale).  docs/reliability.md ("Coverage") publishes the figures.
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import itertools
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
CSRC = ROOT / "csrc"
TESTS_C = ROOT / "tests" / "c"
FUZZ = ROOT / "tests" / "fuzz"
JUSTIFIED = HERE / "unreachable.tsv"
UNTESTED = HERE / "untested.tsv"
PRECISIONS = ("float", "double")
GCC = os.environ.get("WLCOV_GCC", "gcc")
GCOV = os.environ.get("WLCOV_GCOV", "gcov")
ENV_DIR = "WLCOV_DIR"  # the work folder, for the compiler wrapper (set by this script for pytest)
GOAL = 95.0  # % of the branches of csrc/ taken, each precision (issue 22 point 11)
FLOOR = 97.5  # % reached (raw, both precisions; tests/test_coverage.py holds it): raise it as gaps are tested
# (96.5 before the wheel-module code, whose gaps tests/coverage/untested.tsv lists: double 95.15 % with them)
#: The coverage build: no optimisation, and WL_INLINE's always_inline disarmed (an inlined copy per call site
#: would give one line as many branch sets as it has call sites in that file, differing from file to file).
COVERAGE = ("--coverage", "-O0", "-Dalways_inline=unused")

#: The Python tests that load the C through ctypes (CBackend, the simulator's runtime), run under coverage:
#: the runtime driven by the simulator and its refusals of tampered sequences, the velocity saturation, the
#: forward kinematics and odometry, the twist commands (the others that load the C, e.g. tests/test_simulate.py, take many minutes
#: at -O0 and are left out).
PYTHON_TESTS = (
    "tests/test_reliability.py",
    "tests/test_saturation.py",
    "tests/test_forward.py",
    "tests/test_twist.py",
    "tests/test_wheel_ranges.py",
    "tests/test_odom_cov.py",
    "tests/test_wheel_modules.py",  # own ranges with offsets (WL_OWN_RANGES_OFFSETS), the covariance and the transition together
    "tests/test_steer_offset.py",  # the library's paths for steering-axis offsets (no example vehicle has them)
    # the continuous velocity transition (the joystick runs are left out: minutes, and no branch of their own)
    "tests/test_continuous.py::test_every_transition_tick_is_one_twist_in_double",
    "tests/test_continuous.py::test_reversal_and_icr_crossing_fall_back_and_end_at_the_command",
    "tests/test_continuous.py::test_stop_and_a_new_command_during_a_transition",
    "tests/test_continuous.py::test_a_wheel_that_never_rests_in_the_fallback_ends_in_stopping",
    "tests/test_continuous.py::test_null_arguments_are_refused",
    "tests/test_continuous.py::test_late_steps_move_50_ms_worth_and_the_budget_falls_back_on_the_way",
    "tests/test_continuous.py::test_small_changes_refusals_and_converging_wheels_take_the_path_of_stop",
    "tests/test_continuous.py::test_a_transition_reaches_its_command",
    "tests/test_continuous.py::test_a_swerve_the_straight_way_is_slow_on_takes_a_pair_way",
)

#: Every C file of tests/c: how the coverage run builds and runs it (see each file's pytest test).
#: "api": one program per example vehicle with the vehicle and the library; "lib": one program with the
#: library; "header": the file alone (it includes what it tests); runs: argument lists (each one run), "prec":
#: the precisions it runs in, "expect": the start of its output, "skip": why the coverage run leaves it out,
#: "extra": False, not on EXTRA_VEHICLES; "special": True, on SPECIAL_VEHICLES too; "vehicle_defines": {vehicle: more
#: -D flags for that vehicle's build}.
C_TESTS = {
    "test_api.c": {"kind": "api", "runs": [[]], "expect": "ok", "extra": False},  # its tamperings assume narrow limits
    "test_contract.c": {"kind": "api", "runs": [[]], "expect": "ok"},
    "test_plan2arc.c": {"kind": "lib", "runs": "plan2arc"},
    "test_plan2arc_contract.c": {"kind": "lib", "runs": [[]], "expect": "ok"},
    "test_plan2arc_edges.c": {"kind": "lib", "runs": [[]], "expect": "ok"},
    "test_plan2arc_stationary.c": {"kind": "lib", "defines": ["-DWL_P2A_STATS"], "runs": [[]], "expect": "ok"},
    "odom_check.c": {"kind": "lib", "sources": ["wl_kinematics.c", "wl_math.c", "wl_plan2arc.c"], "runs": [[]]},
    "test_runtime_edges.c": {"kind": "api", "runs": [[]], "expect": "ok"},
    "test_steer_choice.c": {"kind": "api", "runs": [[]], "expect": "ok"},
    "test_runtime_gaps.c": {"kind": "api", "runs": [[]], "expect": "ok"},
    "test_steer_other.c": {"kind": "lib", "runs": [[]], "expect": "ok"},
    "test_math_special.c": {"kind": "header", "runs": [[]], "prec": ("float",), "expect": "ok"},
    # unit tests of static functions: the file includes csrc/wl_plan2arc.c itself (gcov counts its lines for
    # csrc/wl_plan2arc.c, merged with the library's by source line); only wl_math.c is linked beside it
    "test_p2a_units.c": {
        "kind": "lib",
        "sources": ["wl_math.c"],
        "defines": ["-DWL_P2A_STATS"],
        "runs": [[]],
        "expect": "ok",
    },
    "test_kin_units.c": {"kind": "lib", "runs": [[]], "expect": "ok"},
    # the configuration macros' session (tests/test_c_options.py builds it in each configuration): here in the
    # full one; its moves are sized for the example vehicles
    "test_config.c": {"kind": "api", "runs": [[]], "expect": "part velocity", "extra": False},
    # dense sweeps over every float of a range: minutes in a -O0 coverage build; test_math_special.c has the
    # special values of its SPECIAL line (the only branches the sweeps add)
    "math_check.c": {"skip": "dense sweeps (tests/test_math.py); its special values: test_math_special.c"},
    "hal_limits.c": {"kind": "api", "vehicles": ["car4"], "defines": ["-DWL_HOST"], "runs": [[]], "expect": "ok"},
    "fuzz_api.c": {"kind": "api", "replay": 20000},
    "clock_wrap.c": {"kind": "api", "vehicles": ["car4"], "runs": [[]], "expect": "RUN"},
    "test_kinematics_edges.c": {
        "kind": "api",
        "special": True,
        "vehicle_defines": {
            "wide": ["-DCASE_WIDE"],
            "wide_hi": ["-DCASE_WIDE_HI"],
            "wide_lo": ["-DCASE_WIDE_LO"],
            "refuse": ["-DCASE_REFUSE"],
        },
        "runs": [[]],
        "expect": "ok",
    },
}


#: The parts of a run: the C tests, the fuzz corpora, the ctypes tests.
PARTS = ("c", "fuzz", "python")


#: Vehicles the C tests run on beside the examples (not the fuzz harnesses: their corpus picks a vehicle by
#: its index among the examples): what no example vehicle has.
EXTRA_VEHICLES = (HERE / "wide.yaml",)
#: Vehicles rendered beside them that only the C tests naming them in "vehicles" run on (each made for one case:
#: limits on one side only beyond +-pi, a vehicle that refuses what it cannot follow; see each file).
SPECIAL_VEHICLES = (HERE / "wide_hi.yaml", HERE / "wide_lo.yaml", HERE / "refuse.yaml")


class Failed(RuntimeError):
    """A build or a test of the coverage run failed."""


# --------------------------------------------------------------------------------------------------------
# Compiling with coverage: every object in its own folder of WORKDIR/builds, with its .gcno and, once the
# program has run, its .gcda (libgcov writes to the object's absolute path), and a note of its precision.
# --------------------------------------------------------------------------------------------------------

_counter = itertools.count()


def _build_dir(workdir: Path) -> Path:
    d = workdir / "builds" / f"{time.time_ns()}-{os.getpid()}-{next(_counter)}"
    d.mkdir(parents=True)
    return d


def _meta(flags) -> dict:
    return {
        "precision": "double" if "-DWL_DOUBLE" in flags else "float",
        "stats": "-DWL_P2A_STATS" in flags,
        "by": os.environ.get("WLCOV_BY", "run.py"),  # "cc": the compiler wrapper (a ctypes test's build)
    }


def _kept(flag: str) -> bool:
    """Flags of the caller's command kept in the coverage build: not its optimisation or sanitizers."""
    return not (flag.startswith(("-O", "-fsanitize", "-fno-sanitize")) or flag == "-c")


def cov_compile(workdir: Path, src: Path, flags, *, copy: bool = False) -> Path:
    """One object compiled with coverage; copy: the source's folder is copied first (a temporary folder the
    caller removes, as build_shared's: the source must still be there when gcov reads the counts)."""
    d = _build_dir(workdir)
    src = Path(src).resolve()
    if copy:
        for p in src.parent.iterdir():
            if p.suffix in (".c", ".h") and p.is_file():
                shutil.copy2(p, d / p.name)
        src = d / src.name
    obj = d / (src.stem + ".o")
    (d / "meta.json").write_text(json.dumps(_meta(flags)))
    cmd = [GCC, *[f for f in flags if _kept(f) and f != "-shared"], *COVERAGE, "-c", str(src), "-o", str(obj)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise Failed(f"compiling {src} failed:\n{' '.join(cmd)}\n{r.stderr[-3000:]}")
    return obj


def cov_link(objs, out: Path, flags=(), libs=("-lm",)) -> Path:
    cmd = [GCC, *[f for f in flags if _kept(f)], "--coverage", *map(str, objs), "-o", str(out), *libs]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise Failed(f"linking {out} failed:\n{r.stderr[-3000:]}")
    return out


def cov_build(workdir: Path, sources, out: Path, flags, libs=("-lm",)) -> Path:
    """A program (or, with -shared in flags, a shared library) from sources, every object with coverage."""
    objs = [cov_compile(workdir, s, flags) for s in sources]
    return cov_link(objs, out, _link_flags(flags), libs)


def _link_flags(flags) -> list:
    return [f for f in flags if not f.startswith(("-D", "-I", "-W", "-std"))]


def wrapper_main(argv) -> int:
    """The compiler the Python tests get as CC: a gcc command line (sources, flags, -o, -l) built with coverage.
    Each source's folder is copied first (build_shared compiles in a temporary folder it then renames)."""
    workdir = Path(os.environ[ENV_DIR])
    flags, sources, libs, out, compile_only = [], [], [], None, False
    it = iter(argv)
    for a in it:
        if a == "-o":
            out = Path(next(it))
        elif a == "-c":
            compile_only = True
        elif a.startswith("-l"):
            libs.append(a)
        elif not a.startswith("-") and a.endswith(".c"):
            sources.append(Path(a))
        else:
            flags.append(a)
    if out is None or not sources:  # not a build this wrapper knows (a probe): gcc as asked
        return subprocess.run([GCC, *argv]).returncode
    try:
        objs = [cov_compile(workdir, s, flags, copy=True) for s in sources]
        if compile_only:
            shutil.copy2(objs[0], out)
        else:
            cov_link(objs, out, _link_flags(flags), libs)
    except Failed as e:
        print(e, file=sys.stderr)
        return 1
    return 0


# --------------------------------------------------------------------------------------------------------
# The runs
# --------------------------------------------------------------------------------------------------------


def _run(cmd, *, expect=None, timeout=600, env=None, what=""):
    r = subprocess.run(list(map(str, cmd)), capture_output=True, text=True, timeout=timeout, env=env)
    if r.returncode != 0 or (expect is not None and not r.stdout.startswith(expect)):
        raise Failed(f"{what or cmd[0]}: exit {r.returncode}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return r


def render(workdir: Path) -> tuple:
    """The example vehicles and the library as `generate` writes them now, in WORKDIR/gen; (gen, vehicles)."""
    sys.path.insert(0, str(ROOT))
    from wlgen.codegen import emit_c
    from wlgen.frontend.model import load_vehicle

    files = sorted((ROOT / "vehicles").glob("*.yaml"))
    vehicles = [load_vehicle(str(p), f"vehicles/{p.name}") for p in files]
    extra = [load_vehicle(str(p), str(p.relative_to(ROOT))) for p in (*EXTRA_VEHICLES, *SPECIAL_VEHICLES)]
    gen = workdir / "gen"
    for rel, text in emit_c.outputs(vehicles + extra).items():
        p = gen / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return gen, vehicles, extra


def _plan2arc_runs(vehicles) -> list:
    """test_plan2arc's argument lists: x_ref, goals, S's ends; sets of tests/test_plan2arc.py and the vehicles'."""
    from wlgen.codegen.admissible import admissible_intervals, admissible_set

    six = [(0.5, 0.35), (0.5, -0.35), (0.0, 0.4), (0.0, -0.4), (-0.5, 0.35), (-0.5, -0.35)]
    sets = [
        (0.0, admissible_intervals(six, -1.0, 1.2)),
        (0.1, admissible_intervals([(x - 0.1, y) for x, y in six], -1.0, 1.2)),
        (0.0, ((-3.0, -2.0), (0.5, 0.5), (1.0, 2.0))),
        (0.0, tuple((-8.0 + i, -8.0 + i + 0.3 + 0.02 * i) for i in range(8))),
        (0.0, ((-float("inf"), -2.0), (2.0, float("inf")))),
    ]
    sets += [(v.x_ref, admissible_set(v)) for v in vehicles]
    return [[repr(float(x)), "3000", *[repr(float(e)) for iv in S for e in iv]] for x, S in sets]


def c_test_tasks(workdir: Path, gen: Path, vehicles, precision: str, log) -> list:
    """One task (a function) per C test of C_TESTS in this precision: build it with coverage, run it."""
    P = ["-std=c99"] + (["-DWL_DOUBLE"] if precision == "double" else [])
    lib = sorted((gen / "wl").glob("*.c"))
    bins = workdir / "bin"
    replay = HERE / "replay.c"

    def task(name, spec):
        src = TESTS_C / name
        t0 = time.time()
        defines = spec.get("defines", [])
        if spec["kind"] == "api":
            special = {p.stem for p in SPECIAL_VEHICLES}
            names = [
                x.name
                for x in vehicles
                if (spec.get("extra", True) or x.source.startswith("vehicles/"))
                and (x.name not in special or spec.get("special"))
            ]
            for v in spec.get("vehicles") or names:
                flags = [*P, *defines, *spec.get("vehicle_defines", {}).get(v, [])]
                flags += [f"-DVEH={v}", f"-DVEH_U={v.upper()}", f"-I{gen / v}", f"-I{gen / 'wl'}"]
                flags += [f"-I{ROOT / 'targets'}", f"-I{TESTS_C}"]
                srcs = [*sorted((gen / v).glob("*.c")), *lib, src] + ([replay] if "replay" in spec else [])
                exe = cov_build(workdir, srcs, bins / f"{src.stem}-{v}-{precision}", flags)
                for args in [["-random", str(spec["replay"])]] if "replay" in spec else spec["runs"]:
                    _run([exe, *args], expect=spec.get("expect"), what=f"{name} ({v}, {precision})")
        else:
            flags = [*P, *defines, f"-I{gen / 'wl'}", f"-I{TESTS_C}"]
            if spec["kind"] == "header":
                srcs = [src]
            else:
                srcs = [src, *[gen / "wl" / s for s in spec["sources"]]] if "sources" in spec else [src, *lib]
            exe = cov_build(workdir, srcs, bins / f"{src.stem}-{precision}", flags)
            runs = _plan2arc_runs(vehicles) if spec["runs"] == "plan2arc" else spec["runs"]
            for args in runs:
                _run([exe, *args], expect=spec.get("expect"), what=f"{name} ({precision})")
        log(f"  {precision}: tests/c/{name} ({time.time() - t0:.0f} s)")

    return [
        functools.partial(task, name, spec)
        for name, spec in C_TESTS.items()
        if (TESTS_C / name).is_file() and "skip" not in spec and precision in spec.get("prec", PRECISIONS)
    ]


def fuzz_tasks(workdir: Path, gen: Path, vehicles, precision: str, log) -> list:
    """One task per harness of tests/fuzz: the harness over every example vehicle (as tests/fuzz/build.py
    links it), without libFuzzer and without WL_P2A_STATS, run over its committed corpus."""
    P = ["-std=c99"] + (["-DWL_DOUBLE"] if precision == "double" else [])
    lib_flags = [*P, f"-I{gen / 'wl'}"]
    names = [v.name for v in vehicles]

    def task(h):
        t0 = time.time()
        objs = [cov_compile(workdir, s, lib_flags) for s in sorted((gen / "wl").glob("*.c"))]
        for v in names:
            vf = [*lib_flags, f"-I{gen / v}", f"-I{ROOT / 'targets'}", f"-DVEH={v}", f"-DVEH_U={v.upper()}"]
            objs += [cov_compile(workdir, s, vf) for s in sorted((gen / v).glob("*.c"))]
            objs.append(
                cov_compile(workdir, FUZZ / f"{h}.c", [*vf, f"-I{TESTS_C}", "-DFUZZ_INJECT=0", f"-DVEH_OBJ={v}"])
            )
        listing = " ".join(f"X({v})" for v in names)
        objs.append(cov_compile(workdir, FUZZ / "main.c", [*lib_flags, f"-DHARNESS={h}", f"-DFUZZ_VEHICLES={listing}"]))
        objs.append(cov_compile(workdir, HERE / "replay.c", [*P, "-DREPLAY_INIT"]))
        exe = cov_link(objs, workdir / "bin" / f"fuzz_{h}-{precision}")
        corpus = sorted((FUZZ / "corpus" / h).iterdir())
        _run([exe, *corpus], what=f"tests/fuzz/{h}.c over its corpus ({precision})")
        log(f"  {precision}: tests/fuzz/{h}.c over {len(corpus)} inputs ({time.time() - t0:.0f} s)")

    return [functools.partial(task, p.name) for p in sorted((FUZZ / "corpus").iterdir())]


def run_python_tests(workdir: Path, tests, log) -> None:
    wrapper = workdir / "cc"
    wrapper.write_text(f'#!/bin/sh\nexec "{sys.executable}" "{Path(__file__).resolve()}" --cc "$@"\n')
    wrapper.chmod(0o755)
    cache = workdir / "cache"
    cache.mkdir(mode=0o700, exist_ok=True)
    env = {**os.environ, "CC": str(wrapper), "WLGEN_CACHE": str(cache), ENV_DIR: str(workdir), "WLCOV_BY": "cc"}
    t0 = time.time()
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=3600)
    if r.returncode != 0:
        raise Failed(f"the ctypes tests failed:\n{r.stdout[-4000:]}\n{r.stderr[-2000:]}")
    log(f"  both: {' '.join(tests)} ({time.time() - t0:.0f} s)")


# --------------------------------------------------------------------------------------------------------
# Reading the counts back
# --------------------------------------------------------------------------------------------------------


def _sources_index(gen: Path) -> dict:
    """{sha256 of a file's text: its report name}: the library files (named as in csrc/ when csrc/ holds the
    same text) and each example vehicle's rendered files (generated/<name>/...)."""
    index = {}
    for p in sorted(gen.glob("*/*")):
        key = f"csrc/{p.name}" if p.parent.name == "wl" else f"generated/{p.parent.name}/{p.name}"
        index[hashlib.sha256(p.read_bytes()).hexdigest()] = key
    return index


def collect(workdir: Path, gen: Path) -> dict:
    """{precision: {file: {line: {"function", "branches": [counts]}}}}, merged over every build."""
    index = _sources_index(gen)
    texts: dict = {}
    canonical: dict = {p: {} for p in PRECISIONS}
    stats_records: dict = {p: [] for p in PRECISIONS}
    conflicts = []
    for d in sorted((workdir / "builds").iterdir()):
        gcnos = sorted(d.glob("*.gcno"))
        if not gcnos:
            continue
        meta = json.loads((d / "meta.json").read_text())
        r = subprocess.run(
            [GCOV, "-b", "-c", "--json-format", "--stdout", *map(str, gcnos)],
            cwd=d,
            capture_output=True,
            text=True,
        )
        for doc in r.stdout.splitlines():
            doc = doc.strip()
            if not doc.startswith("{"):
                continue
            data = json.loads(doc)
            cwd = Path(data.get("current_working_directory", d))
            for f in data["files"]:
                path = (cwd / f["file"]).resolve()
                try:
                    digest = hashlib.sha256(path.read_bytes()).hexdigest()
                except OSError:
                    continue
                key = index.get(digest)
                if key is None:
                    continue  # test code, or a vehicle that is not an example
                texts.setdefault(key, path.read_text().splitlines())
                for ln in f["lines"]:
                    rec = (key, ln["line_number"], ln.get("function_name", "?"), [b["count"] for b in ln["branches"]])
                    if meta["stats"]:
                        stats_records[meta["precision"]].append(rec)
                        continue
                    lines = canonical[meta["precision"]].setdefault(key, {})
                    old = lines.get(rec[1])
                    if old is None:
                        lines[rec[1]] = {"function": rec[2], "branches": list(rec[3])}
                    elif len(old["branches"]) != len(rec[3]):
                        conflicts.append(f"{key}:{rec[1]}: {len(old['branches'])} and {len(rec[3])} branches")
                        if len(rec[3]) > len(old["branches"]):
                            old["branches"] = list(rec[3])
                    else:
                        old["branches"] = [a + b for a, b in zip(old["branches"], rec[3])]
    for p in PRECISIONS:
        for key, line, _fn, counts in stats_records[p]:
            old = canonical[p].get(key, {}).get(line)
            if old is not None and len(old["branches"]) == len(counts):
                old["branches"] = [a + b for a, b in zip(old["branches"], counts)]
    return {"lines": canonical, "texts": texts, "conflicts": sorted(set(conflicts))}


# --------------------------------------------------------------------------------------------------------
# The justified list and the report
# --------------------------------------------------------------------------------------------------------


def _norm(s: str) -> str:
    return " ".join(s.split())


def read_justified(path: Path = JUSTIFIED) -> list:
    """Entries of unreachable.tsv (or, with path=UNTESTED, of untested.tsv: the same columns, the reason saying
    what would take the branch).  Columns: precision (float, double or both), file, function, branches (numbers
    as gcov counts them on that line, comma-separated, or * for all), the line's code snippet, reason."""
    out = []
    for k, raw in enumerate(path.read_text().splitlines(), 1) if path.is_file() else []:
        if not raw.strip() or raw.startswith("#"):
            continue
        cols = raw.split("\t")
        if len(cols) != 6:
            raise SystemExit(f"{path}:{k}: 6 tab-separated columns expected, got {len(cols)}")
        prec, file, function, branches, snippet, reason = (c.strip() for c in cols)
        if prec not in (*PRECISIONS, "both") or not reason:
            raise SystemExit(f"{path}:{k}: precision must be float, double or both, and a reason given")
        out.append(
            {
                "list": path.name,
                "row": k,
                "precision": prec,
                "file": file,
                "function": function,
                "branches": branches,
                "snippet": snippet,
                "reason": reason,
            }
        )
    return out


def report(data: dict, justified: list, untested: list = ()) -> dict:
    """Per precision: the figures per file and in total, the branches not taken and listed in neither list, and
    the stale entries.  justified: entries of unreachable.tsv (excluded from "with_exclusions"); untested: of
    untested.tsv (known gaps: reachable, no test takes them yet; counted as not taken)."""
    result = {}
    texts = data["texts"]
    for p, files in data["lines"].items():
        if not files:
            continue
        excluded, gaps, stale = set(), set(), []
        for e in [*justified, *untested]:
            if e["precision"] not in (p, "both"):
                continue
            lines = files.get(e["file"], {})
            text = texts.get(e["file"], [])
            hits = [
                n
                for n, rec in lines.items()
                if rec["function"] == e["function"]
                and rec["branches"]
                and n <= len(text)
                and _norm(e["snippet"]) in _norm(text[n - 1])
            ]
            where = f"{e.get('list', 'unreachable.tsv')}:{e['row']} ({e['file']} {e['function']}: {e['snippet']})"
            branches, _, nth = e["branches"].partition("@")  # @k: the k-th line the snippet matches (same code)
            if nth and len(hits) >= int(nth) >= 1:
                hits = [sorted(hits)[int(nth) - 1]]
            if len(hits) != 1:
                stale.append(f"{where}: the snippet matches {len(hits)} lines with branches in the function")
                continue
            counts = lines[hits[0]]["branches"]
            want = range(len(counts)) if branches == "*" else [int(b) for b in branches.split(",")]
            for b in want:
                if b >= len(counts):
                    stale.append(f"{where}: the line has no branch {b}")
                elif counts[b]:
                    stale.append(f"{where}: branch {b} is taken now (remove it from the list)")
                else:
                    (gaps if e.get("list") == "untested.tsv" else excluded).add((e["file"], hits[0], b))
        per_file, missed = {}, []
        for file in sorted(files):
            total = taken = just = gap = 0
            for n in sorted(files[file]):
                rec = files[file][n]
                for b, c in enumerate(rec["branches"]):
                    total += 1
                    if c:
                        taken += 1
                    elif (file, n, b) in excluded:
                        just += 1
                    elif (file, n, b) in gaps:
                        gap += 1
                    elif file.startswith("csrc/"):
                        code = texts[file][n - 1].strip() if n <= len(texts[file]) else ""
                        missed.append(
                            {
                                "file": file,
                                "line": n,
                                "function": rec["function"],
                                "branch": b,
                                "of": len(rec["branches"]),
                                "code": code,
                            }
                        )
            per_file[file] = {"branches": total, "taken": taken, "justified": just, "untested": gap}
        csrc = [v for f, v in per_file.items() if f.startswith("csrc/")]
        total = sum(v["branches"] for v in csrc)
        taken = sum(v["taken"] for v in csrc)
        just = sum(v["justified"] for v in csrc)
        gap = sum(v["untested"] for v in csrc)
        result[p] = {
            "files": per_file,
            "branches": total,
            "taken": taken,
            "justified": just,
            "untested": gap,
            "raw": 100.0 * taken / total if total else 0.0,
            "with_exclusions": 100.0 * taken / (total - just) if total > just else 100.0,
            "not_justified": missed,
            "stale": stale,
        }
    return result


def _pct(a, b):
    return f"{100.0 * a / b:6.2f} %" if b else "     - "


def print_report(result: dict, conflicts, out=sys.stdout) -> None:
    w = out.write
    for p, r in result.items():
        w(f"\nbranch coverage of csrc/, {p} (gcov -b: branches taken / branches)\n")
        w(f"  {'file':28} {'taken':>6} {'of':>6} {'raw':>9} {'unreachable':>11} {'untested':>8} {'excl.':>9}\n")
        for f, v in r["files"].items():
            if not f.startswith("csrc/"):
                continue
            rest = v["branches"] - v["justified"]
            w(
                f"  {f:28} {v['taken']:6} {v['branches']:6} {_pct(v['taken'], v['branches']):>9} {v['justified']:11} "
                f"{v['untested']:8} {_pct(v['taken'], rest):>9}\n"
            )
        w(
            f"  {'total':28} {r['taken']:6} {r['branches']:6} {r['raw']:7.2f} % {r['justified']:11} {r['untested']:8} "
            f"{r['with_exclusions']:7.2f} %\n"
        )
        gen = [(f, v) for f, v in r["files"].items() if not f.startswith("csrc/")]
        if gen:
            t, b = sum(v["taken"] for _, v in gen), sum(v["branches"] for _, v in gen)
            w(f"  the vehicles' generated files (for information): {t} of {b} taken ({_pct(t, b).strip()})\n")
        w("  excl.: with the unreachable branches (tests/coverage/unreachable.tsv) left out; untested: known gaps\n")
        w("  (tests/coverage/untested.tsv)\n")
        w(f"  branches not taken and in neither list ({p}): {len(r['not_justified'])}\n")
        for m in r["not_justified"]:
            w(f"    {m['file']}:{m['line']} {m['function']} branch {m['branch']} (of {m['of']}): {m['code']}\n")
        for s in r["stale"]:
            w(f"    stale: {s}\n")
    for c in conflicts:
        w(f"warning: different branch counts for one line in two production builds: {c}\n")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--cc"]:
        return wrapper_main(argv[1:])
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--precision", nargs="+", choices=PRECISIONS, default=list(PRECISIONS))
    ap.add_argument("--parts", nargs="+", choices=PARTS, default=list(PARTS), help="what runs (default: all)")
    ap.add_argument("--python-tests", nargs="+", default=list(PYTHON_TESTS), help="the ctypes tests run")
    ap.add_argument("--workdir", help="keep the builds and counts here (default: a temporary folder, removed)")
    ap.add_argument("--jobs", type=int, default=2, help="builds and tests run at once (default 2)")
    ap.add_argument("--collect-only", action="store_true", help="only read back the counts already in --workdir")
    ap.add_argument("--json", help="write the figures and the lists as JSON to this file")
    a = ap.parse_args(argv)
    if shutil.which(GCC) is None or shutil.which(GCOV) is None:
        print(f"run.py: {GCC} and {GCOV} are needed", file=sys.stderr)
        return 2
    keep = a.workdir is not None
    if a.collect_only and not keep:
        ap.error("--collect-only needs --workdir")
    workdir = Path(a.workdir) if keep else Path(tempfile.mkdtemp(prefix="wlcov-"))
    if keep and workdir.exists() and not a.collect_only:
        shutil.rmtree(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    workdir = workdir.resolve()

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    try:
        t0 = time.time()
        gen, vehicles, extra = (workdir / "gen", [], []) if a.collect_only else render(workdir)
        (workdir / "bin").mkdir(exist_ok=True)
        tasks = []
        if "python" in a.parts and not a.collect_only:  # the longest first
            tasks.append(functools.partial(run_python_tests, workdir, a.python_tests, log))
        for p in a.precision if not a.collect_only else ():
            if "c" in a.parts:
                tasks += c_test_tasks(workdir, gen, vehicles + extra, p, log)
            if "fuzz" in a.parts:
                tasks += fuzz_tasks(workdir, gen, vehicles, p, log)
        with ThreadPoolExecutor(max_workers=max(1, a.jobs)) as pool:
            for f in [pool.submit(t) for t in tasks]:
                f.result()
        data = collect(workdir, gen)
        result = report(data, read_justified(), read_justified(UNTESTED))
        result = {p: r for p, r in result.items() if p in a.precision}
        print_report(result, data["conflicts"])
        log(f"coverage run: {time.time() - t0:.0f} s")
        if a.json:
            Path(a.json).write_text(json.dumps({"precisions": result, "conflicts": data["conflicts"]}, indent=1))
    except Failed as e:
        print(f"run.py: {e}", file=sys.stderr)
        return 1
    finally:
        if not keep:
            shutil.rmtree(workdir, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
