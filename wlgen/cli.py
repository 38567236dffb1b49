"""The ``wlgen`` command line: the arguments of every command, each carried out by its module.

What writes files: ``generate`` its output folder, through ``wlgen.codegen.outdir`` (each file atomically,
under the folder's lock); ``plot -o``, ``simulate --trace`` and ``verify --junit`` the file their user names;
``python3 -m wlgen.codegen.library --update``, ``python3 -m wlgen.frontend.spec --update`` and
``python3 -m wlgen.tools.plot --docs`` the committed files of the source tree they render.  The C backend (``exec --backend c``, ``simulate``, ``verify``) keeps its compiled libraries in
a private cache folder (``WLGEN_CACHE``), and ``size`` and ``verify`` build in temporary folders.  Everything
else only reads.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import shlex
import sys
from collections.abc import Sequence

from wlgen import SOURCE_TREE, __version__
from wlgen.abi import moves_of, tightest_radius
from wlgen.codegen import outdir
from wlgen.codegen.admissible import admissible_set
from wlgen.codegen.cbuild import BuildError
from wlgen.frontend import commands
from wlgen.frontend.model import (
    FULLY,
    VehicleError,
    classification_note,
    effective_values,
    file_label,
    load_vehicle,
    physics_values,
)
from wlgen.frontend.spec import schema_text
from wlgen.tools import toolchains

EXIT_BAD_INPUT = 2


_label = file_label


def _load(path):
    return load_vehicle(path, _label(path))


def _load_noting(path):
    """_load, and the line generate and verify print when the kinematics hold steerable wheels at 0."""
    v = _load(path)
    note = classification_note(v)
    if note:
        print(f"wlgen: warning: {note}", file=sys.stderr)
    return v


def _command(module: str):
    """The module that carries out a command (``wlgen.codegen.emit_c``, ``wlgen.tools.plot``, ...), imported when
    the command runs: the CLI's one import inside a function, so that ``wlgen info`` and a vehicle file's errors
    need neither CasADi, Jinja nor NumPy, and a command that needs a missing one says so (``_main``)."""
    return importlib.import_module(module)


def cmd_info(args: argparse.Namespace) -> int:
    v = _load(args.vehicle)
    intervals = admissible_set(v)
    out = [
        f"vehicle: {v.name} ({v.source})",
        f"class: {v.kind}",
        f"reference point R: ({v.x_ref:g}, 0); reference line x = {v.x_ref:g}",
        f"wheel diameter: {v.wheel_diameter:g} m",
        "wheels:",
    ]
    head = f"  {'index':>5}  {'name':<8} {'x':>9} {'y':>9}  steered" + ("  steer_offset" if v.has_offsets else "")
    w0 = 64 if v.has_offsets else 50  # where the per-wheel range column starts
    if v.own_ranges:
        head = f"{head:<{w0}}  steer range (rad)"
    if v.own_diameters:
        head = f"{head:<{w0 + 26 if v.own_ranges else w0}}  diameter (m)"
    out.append(head)
    for w in v.wheels:
        st = "yes" if w.steered else ("held at 0" if w.steerable else "no")
        off = f"{'':{9 - len(st)}}{float(w.offset):>+9.4f} m" if v.has_offsets else ""
        row = f"  {w.index:>5}  {w.name:<8} {w.x:>9.4f} {v.body_y(w):>9.4f}  {st}{off}"
        if v.own_ranges:  # each steered wheel's range: its own (steer: in its mapping), else limits.steer
            lo, hi = v.steer_range(w)
            own = f"[{lo:.4f}, {hi:.4f}]" + ("" if w.steer is None else " own") if w.steered else "-"
            row = f"{row:<{w0}}  {own}"
        if v.own_diameters:  # each wheel's diameter: its own (diameter: in its mapping), else wheel_diameter
            row = f"{row:<{w0 + 26 if v.own_ranges else w0}}  {v.diameter_of(w):g}" + (
                "" if w.diameter is None else " own"
            )
        out.append(row)
    r = tightest_radius(intervals)
    if r == 0.0:
        out.append("tightest turning radius: 0 m (point turn about R)")
    elif math.isfinite(r):
        out.append(f"tightest turning radius: {r:.4f} m (ICR on the reference line, measured at R)")
    else:
        out.append("tightest turning radius: none (only straight lines fit the steer limits)")
    if v.has_steering:

        def end(x):
            return "inf" if x == math.inf else ("-inf" if x == -math.inf else f"{x:.4f}")

        parts = [f"[{end(a)}, {end(b)}]" for a, b in intervals]
        out.append("ICR offsets from R the steer limits allow (m, on the reference line): " + " u ".join(parts))
    out += effective_values(v)
    out += physics_values(v)
    out.append(
        "moves: " + ", ".join(moves_of(v.kind)) + ("" if v.kind == FULLY else " (crab needs every wheel steered)")
    )
    warnings = list(v.warnings)
    out.append("warnings: none" if not warnings else "warnings:")
    out.extend(f"  - {w}" for w in warnings)
    print("\n".join(out))
    return 0


def cmd_generate(args: argparse.Namespace) -> int:
    outputs = _command("wlgen.codegen.emit_c").outputs
    vehicles = [_load_noting(p) for p in args.vehicles]  # validate all before writing any
    _command("wlgen.codegen.emit_c").check_names(vehicles)  # one folder each, no symbol collisions
    if args.list_defines:  # nothing is generated or written
        for macro in _command("wlgen.codegen.emit_c").leave_out_macros(vehicles):
            print(macro)
        return 0
    if not args.list_outputs:  # the folder is usable, before anything is generated or written
        outdir.check_output_folder(args.output, "-o", write=not args.check)
    files = outputs(vehicles)  # the library once (wl/), then one folder per vehicle
    if args.list_outputs:
        for rel in files:
            print(os.path.join(args.output, *rel.split("/")))
        return 0

    def waiting():
        print(f"wlgen: {args.output}: waiting for another wlgen generate to finish with it", file=sys.stderr)

    def held(path):
        others = ", ".join(f"{o}/" for o in plan.others if o) or "other files"
        print(
            f"wlgen: warning: {path}: the library no longer has it, kept: {args.output} also holds {others}, "
            f"which may still include it (wlgen generate --prune removes the vehicles not named, and it)",
            file=sys.stderr,
        )

    if args.check:
        with outdir.locked(args.output, shared=True, wait=waiting):  # never while a generate writes
            plan = outdir.plan(files, args.output, prune=args.prune)
        items = plan.problem_items()
        for _, line in items:
            print(f"{args.output}: {line}")
        for rel in plan.held:
            held(os.path.join(args.output, *rel.split("/")))
        if items:
            by_hand = set(plan.by_hand())
            fix = [rel for rel, _ in items if rel not in by_hand]
            # The advice: exactly the run that rewrites what is stale, removes what is left over, nothing else.
            cmd = shlex.join(
                ["wlgen", "generate", *(["--prune"] if args.prune else []), *args.vehicles, "-o", args.output]
            )
            advice = [f"run: {cmd}"] if fix else []
            if by_hand:
                advice.append(f"{len(by_hand)} of them generate never removes: remove them by hand")
            print(
                f"wlgen: {args.output} is not what wlgen generate writes: {len(items)} file(s) differ "
                f"({'; '.join(advice)})",
                file=sys.stderr,
            )
            return 1
        return 0

    def report(kind, path):
        if kind == "wrote":
            print(path)  # one path a line, as before: the files this run (re)wrote
        elif kind == "removed":
            print(f"removed: {path}")
        elif kind == "kept-edited":
            print(
                f"wlgen: warning: {path}: no longer generated, but edited since wlgen wrote it: kept "
                f"(remove it by hand)",
                file=sys.stderr,
            )
        elif kind == "kept-library":
            held(path)
        else:
            print(
                f"wlgen: warning: {path}: not written by wlgen, kept; the C build compiles every file of this "
                f"folder (remove it or move it out)",
                file=sys.stderr,
            )

    # One run at a time per folder: the plan is made and carried out under the same exclusive lock.
    try:
        with outdir.locked(args.output, wait=waiting):
            plan = outdir.plan(files, args.output, prune=args.prune)
            outdir.apply(plan, args.output, report)
    except OSError as exc:  # met on the way despite the check (a file in the way inside, a race): named
        name = os.fsdecode(exc.filename2 or exc.filename or args.output)
        inside = os.path.normpath(name) != os.path.normpath(args.output)
        raise outdir.os_error(exc, what="-o", folder=True, inside=inside) from None  # -o names a folder
    if plan.unchanged:
        print(f"unchanged: {len(plan.unchanged)} file(s) in {args.output}")
    return 0


def cmd_exec(args: argparse.Namespace) -> int:
    v = _load(args.vehicle)
    if args.backend == "c":
        backend = _command("wlgen.backends.cbackend").CBackend(v, double=(args.precision == "double"))
    else:
        backend = _command("wlgen.backends.motion").PythonBackend(v)
    out = sys.stdout
    for line in sys.stdin.buffer:  # bytes: decoded line by line, a clear error for one not UTF-8
        if not line.strip():
            continue
        out.write(commands.dumps(commands.execute(backend, line)) + "\n")
        out.flush()
    return 0


#: s: the largest --clock-start.  The runtime's clock (wl_time_t) counts microseconds in 32 bits and wraps every
#: 2^32 us = 4294.967296 s, so any uptime is one within a wrap; up to this bound (about 31.7 years) S converts
#: to its exact microsecond (S * 1e6 is within 0.2 us of it in doubles; from a few times it on, not always).
CLOCK_START_MAX = 1e9


def _simulate_arguments(args: argparse.Namespace) -> str:
    """The problem with the options of simulate that need no vehicle ('' if none): checked first, so a bad
    one is named before any work."""
    if not (math.isfinite(args.rate) and 1.0 <= args.rate <= 10000.0):
        return "--rate must be between 1 and 10000 Hz"
    if not (math.isfinite(args.clock_start) and 0.0 <= args.clock_start <= CLOCK_START_MAX):
        return (
            f"--clock-start: expected seconds of uptime from 0 to {CLOCK_START_MAX:.0f} (about 31.7 years), found "
            f"{args.clock_start:g}; the runtime's microsecond clock is 32 bits and wraps every 4294.967296 s, so "
            "give a longer uptime modulo 4294.967296"
        )
    if args.trace is not None:
        outdir.check_output_file(args.trace, "--trace", "trace.jsonl")  # raises outdir.PathError
    return ""


def cmd_simulate(args: argparse.Namespace) -> int:
    problem = _simulate_arguments(args)
    if problem:
        print(f"wlgen: error: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    run = _command("wlgen.tools.simulate").run
    v = _load(args.vehicle)
    world = None
    if args.world == "mujoco" or args.terrain or args.calibrate:
        wm = _command("wlgen.tools.world_mujoco")
        if args.world != "mujoco":
            print("wlgen: error: --terrain and --calibrate need --world mujoco", file=sys.stderr)
            return EXIT_BAD_INPUT
        try:
            terrain = wm.parse_terrain(args.terrain, v)
            if args.calibrate:
                return _calibrate(v, terrain)
            world = wm.MujocoWorld(v, terrain)
        except (wm.PhysicsUnavailable, wm.TerrainError, ValueError) as exc:
            print(f"wlgen: error: {exc}", file=sys.stderr)
            return EXIT_BAD_INPUT
    try:
        return run(
            v,
            sys.stdin.buffer,
            sys.stdout,
            rate=args.rate,
            trace_path=args.trace,
            clock_start=args.clock_start,
            world=world,
            gyro=args.gyro,
        )
    except OSError as exc:
        if args.trace is None or exc.filename != args.trace:
            raise
        raise outdir.os_error(exc, what="--trace", folder=False, example="trace.jsonl") from None


def _calibrate(v, terrain) -> int:
    """Fit the skid model in the physics world and print the YAML to paste into the vehicle file."""
    wm = _command("wlgen.tools.world_mujoco")
    k, history = wm.calibrate(v, terrain)
    for used, turned, *arc in history:
        what = f"arc of {wm.cal_arc_length(v):g} m" if arc else "point turn"
        print(
            f"# {what} by {wm.CAL_HEADING:g} rad with track_factor {used:.4g}: turned {turned:.4f} rad", file=sys.stderr
        )
    print(f"# measured by wlgen calibrate in the physics world ({terrain.describe()})")
    print(f"skid:\n  track_factor: {k:.4f}")
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    wm = _command("wlgen.tools.world_mujoco")
    v = _load(args.vehicle)
    try:
        return _calibrate(v, wm.parse_terrain(args.terrain, v))
    except (wm.PhysicsUnavailable, wm.TerrainError, ValueError) as exc:
        print(f"wlgen: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


def cmd_verify(args: argparse.Namespace) -> int:
    main_args = _command("wlgen.tools.verify").main_args
    if not 1 <= args.commands <= 1_000_000:
        print("wlgen: error: --commands must be between 1 and 1000000", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.generated is not None and not os.path.isdir(args.generated):
        wrong = "is a file, not a folder" if os.path.lexists(args.generated) else "no such folder"
        print(
            f"wlgen: error: {args.generated}: {wrong}; give --generated the folder `wlgen generate -o DIR` wrote",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    if args.junit is not None:  # before the checks, which take minutes: a report that cannot be written
        outdir.check_output_file(args.junit, "--junit", "verify.xml")
    return main_args(args, _load_noting)


def cmd_size(args: argparse.Namespace) -> int:
    return _command("wlgen.tools.size").cmd_size(args)


def cmd_schema(args: argparse.Namespace) -> int:
    sys.stdout.write(schema_text())
    return 0


VEHICLE_HELP = "the vehicle file (YAML, schema version 1: docs/vehicle-file.md)"


class _RAW(argparse.RawDescriptionHelpFormatter):
    """Descriptions wrapped to the terminal, the examples (epilog) kept exactly as written."""

    def _fill_text(self, text, width, indent):
        if text.startswith("examples:"):
            return super()._fill_text(text, width, indent)
        return argparse.HelpFormatter._fill_text(self, text, width, indent)


EPILOGS = {
    "wlgen": """examples:
  wlgen info vehicles/car4.yaml
  wlgen generate vehicles/*.yaml -o generated
  echo '{"cmd":"move","x":6,"y":1}' | wlgen exec vehicles/car4.yaml
  wlgen schema > vehicle.schema.json

`wlgen COMMAND --help` shows each command's options and examples; the documentation is in docs/.""",
    "info": """examples:
  wlgen info vehicles/car4.yaml
  wlgen info vehicles/rocky8.yaml > /dev/null && echo "the file is valid"

A bad file gets FILE:LINE: PATH: what was expected, and exit status 2.""",
    "generate": """examples:
  wlgen generate vehicles/rocky8.yaml -o out         # out/wl/ (the library) and out/rocky8/
  wlgen generate vehicles/*.yaml -o firmware/wlgen   # several vehicles share one library
  wlgen generate --check vehicles/*.yaml -o firmware/wlgen   # CI: exit 1 naming stale, missing, left-over files

Build: cc -std=c99 -I out/wl -I out/rocky8 -c out/wl/*.c out/rocky8/*.c, link with -lm (docs/c-api.md).""",
    "exec": """examples:
  echo '{"cmd":"move","x":6,"y":1}' | wlgen exec vehicles/car4.yaml
  echo '{"cmd":"velocity","v":0.2,"w":0.1}' | wlgen exec vehicles/corner6.yaml --backend c
  printf '%s\\n' '{"cmd":"turn","heading":1.57}' '{"cmd":"crab","x":1,"y":1}' | wlgen exec vehicles/rocky8.yaml

Commands and results: docs/usage.md.""",
    "simulate": """examples:
  echo '{"t":0,"cmd":"two_arc","x":6,"y":1,"heading":0}' | wlgen simulate vehicles/car4.yaml
  printf '%s\\n' '{"t":0,"cmd":"velocity","v":0.2,"w":0}' '{"t":2,"cmd":"stop"}' \\
      | wlgen simulate vehicles/rocky8.yaml --rate 1000 --trace trace.jsonl
  echo '{"t":0,"cmd":"turn","heading":0.5}' | wlgen simulate vehicles/skid6.yaml --world mujoco --gyro
  printf '%s\\n' '{"t":0,"cmd":"velocity","v":0.22,"w":0}' '{"t":1,"cmd":"end"}' \\
      | wlgen simulate vehicles/diff2.yaml --world mujoco --terrain patch:left:0.01

Events and output: docs/runtime.md; the physics world (--world mujoco): docs/physics.md.""",
    "calibrate": """examples:
  wlgen calibrate vehicles/skid6.yaml
  wlgen calibrate vehicles/skid6.yaml --terrain patch:0:0.3

Prints the skid: section to paste into the vehicle file; the runs it made go to standard error.
The skid model and the manoeuvre: docs/physics.md.""",
    "verify": """examples:
  wlgen verify vehicles/rover.yaml --generated firmware/gen --junit verify.xml
  wlgen verify vehicles/*.yaml --commands 200 --json

CI recipes: docs/ci.md.""",
    "size": """examples:
  wlgen size vehicles/car4.yaml
  wlgen size generated/*/ --target cortex-m4f --markdown

Targets and figures: docs/targets.md.""",
    "schema": """examples:
  wlgen schema > vehicle.schema.json
  # then, on the first line of a vehicle file, for the YAML language server (VS Code, Neovim, Helix):
  # yaml-language-server: $schema=vehicle.schema.json

The keys, units, defaults and bounds: docs/vehicle-file.md.""",
}


def cmd_plot(args: argparse.Namespace) -> int:
    if args.output:  # before the drawing: a picture that cannot be written is named first
        outdir.check_output_file(args.output, "-o", "picture.svg")
    return _command("wlgen.tools.plot").main_args(args, _load)


def main(argv: Sequence[str] | None = None) -> int:
    try:
        rc = _main(argv)
        sys.stdout.flush()  # here, not at exit: a closed pipe then ends quietly below, never "Exception ignored"
        return rc
    except BrokenPipeError:
        # The reader closed the pipe (`wlgen info FILE | head -1`): exit quietly, as the Python documentation
        # recommends: point stdout at devnull so the interpreter's final flush cannot fail again.
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError, AttributeError):
            pass
        return 141  # 128 + SIGPIPE, as a shell reports a process a closed pipe ended


def cmake_dir() -> str:
    """The build kit's folder: cmake/ of this checkout, else the copy installed as the package wlgen.cmake."""
    here = os.path.dirname(os.path.realpath(__file__))
    local = str(SOURCE_TREE / "cmake")
    if os.path.isfile(os.path.join(local, "wlgen.cmake")):
        return local
    # installed: the data-only package wlgen.cmake beside this module (a namespace package, so not
    # importlib.resources.files, which names it as a MultiplexedPath rather than a folder)
    return os.path.join(here, "cmake")


class _CmakeDir(argparse.Action):
    def __call__(self, parser, namespace, values, option_string=None):
        print(cmake_dir())
        parser.exit(0)


def build_parser() -> argparse.ArgumentParser:
    """The command line: every subcommand with its arguments, help and examples."""
    ap = argparse.ArgumentParser(
        prog="wlgen",
        description="Kinematics compiler for wheeled rovers: a vehicle "
        "file in, dependency-free C99 kinematics and runtime out.",
        epilog=EPILOGS["wlgen"],
        formatter_class=_RAW,
    )
    ap.add_argument("--version", action="version", version=f"wlgen {__version__}")
    ap.add_argument(
        "--cmake-dir",
        action=_CmakeDir,
        nargs=0,
        help="print the folder of the build kit (wlgen.cmake, arm-none-eabi.cmake, wlgen.mk) and exit: "
        "the checkout's cmake/ or the installed copy",
    )
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "info",
        help="classification, reference point, wheels, limits of a vehicle",
        description="Check a vehicle file and print its class, reference point, wheels, tightest "
        "turn, admissible ICR set and the limits in force.",
        epilog=EPILOGS["info"],
        formatter_class=_RAW,
    )
    p.add_argument("vehicle", help=VEHICLE_HELP)
    p.set_defaults(func=cmd_info)
    p = sub.add_parser(
        "generate",
        help="write the C library (OUTPUT/wl/) and the C folder of each vehicle",
        description="Validate every vehicle file, then write the shared C library to OUTPUT/wl/ and "
        "each vehicle's C to OUTPUT/<name>/ (each file atomically, unchanged files left "
        "alone); prints what it wrote. The folders of vehicles not named are left alone "
        "(--prune removes them); runs into one OUTPUT take turns.",
        epilog=EPILOGS["generate"],
        formatter_class=_RAW,
    )
    p.add_argument(
        "vehicles", nargs="+", metavar="vehicle", help="vehicle files (YAML; all checked before any is written)"
    )
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="output folder: the shared library in OUTPUT/wl/, each vehicle in OUTPUT/<name>/",
    )
    mode = p.add_mutually_exclusive_group()
    mode.add_argument(
        "--check",
        action="store_true",
        help="write nothing; exit 1 naming every file of OUTPUT that is stale, missing or left over "
        "(in wl/ and the named vehicles' folders), and the exact command that fixes them; 0 when "
        "OUTPUT is exactly what generate writes (for CI)",
    )
    mode.add_argument(
        "--list-outputs",
        action="store_true",
        help="write nothing; print the path of every file generate writes, one a line (for build systems)",
    )
    mode.add_argument(
        "--list-defines",
        action="store_true",
        help="write nothing; print the configuration macros (wl_common.h) that leave out code none of the "
        "named vehicles runs, one a line: WL_NO_OWN_RANGES when no wheel has its own steer range, "
        "WL_NO_STEER_OFFSETS when none has a steer_offset (the CMake and Make kits define them)",
    )
    p.add_argument(
        "--prune",
        action="store_true",
        help="also remove the files generate wrote into OUTPUT for vehicles not named in this run (by "
        "default a run removes left-overs only in the folders of the vehicles it names and in "
        "wl/); with --check, report them",
    )
    p.set_defaults(func=cmd_generate)
    p = sub.add_parser(
        "exec",
        help="run JSON Lines commands from stdin, one JSON result line each",
        description="Read one JSON command a line from standard input (arc, turn, crab, move, "
        "two_arc, velocity, forward) and print one JSON result line for each.",
        epilog=EPILOGS["exec"],
        formatter_class=_RAW,
    )
    p.add_argument("vehicle", help=VEHICLE_HELP)
    p.add_argument(
        "--backend",
        choices=("python", "c"),
        default="python",
        help="python: the Python backend (default); c: the emitted C, compiled on the fly and called "
        "through ctypes (needs gcc or clang)",
    )
    p.add_argument(
        "--precision",
        choices=("double", "float"),
        default="double",
        help="build of the emitted C for --backend c: double (WL_DOUBLE, for cross-checking "
        "against Python) or float (the firmware default)",
    )
    p.set_defaults(func=cmd_exec)
    p = sub.add_parser(
        "simulate",
        help="run the emitted C runtime against simulated motors (JSON Lines events on stdin)",
        description="Run the compiled runtime (float build) against simulated motors: timed events "
        '(JSON Lines with "t") on standard input, its events and the final poses on '
        "standard output.",
        epilog=EPILOGS["simulate"],
        formatter_class=_RAW,
    )
    p.add_argument("vehicle", help=VEHICLE_HELP)
    p.add_argument("--rate", type=float, default=100.0, help="control-loop rate in Hz (default 100)")
    p.add_argument(
        "--trace", metavar="FILE", help="write one JSON line per tick: time, state, wheel commands, true pose"
    )
    p.add_argument(
        "--clock-start",
        type=float,
        default=0.0,
        metavar="S",
        help="the runtime's microsecond clock at t = 0, in seconds of uptime from 0 to 1000000000 (default 0; it "
        "wraps every 4294.967296 s: e.g. 4294.9 starts just before a wrap, 2592000 after 30 days)",
    )
    p.add_argument(
        "--world",
        choices=("kinematic", "mujoco"),
        default="kinematic",
        help="kinematic: ideal motors (default); mujoco: a MuJoCo model of the vehicle (pip install mujoco)",
    )
    p.add_argument(
        "--terrain",
        action="append",
        metavar="SPEC",
        help="with --world mujoco: flat, slope:DEG or patch:WHEEL:MU (repeatable; docs/physics.md)",
    )
    p.add_argument(
        "--gyro",
        action="store_true",
        help="feed the runtime a gyro (rt_gyro: the world's true heading): the odometry's yaw, and wheels "
        "that disagree (scrub, slip) raise the slip indicator",
    )
    p.add_argument(
        "--calibrate",
        action="store_true",
        help="with --world mujoco: fit the skid model (as `wlgen calibrate`) instead of reading events",
    )
    p.set_defaults(func=cmd_simulate)
    p = sub.add_parser(
        "calibrate",
        help="fit a skid-steered vehicle's skid model in the physics world, print the YAML",
        description="Drive a short standard manoeuvre (point turns, then an arc) of a skid-steered "
        "vehicle in the physics world (MuJoCo: pip install mujoco), fit the "
        "skid model's track factor and print it as YAML.",
        epilog=EPILOGS["calibrate"],
        formatter_class=_RAW,
    )
    p.add_argument("vehicle", help=VEHICLE_HELP)
    p.add_argument("--terrain", action="append", metavar="SPEC", help="the ground: flat, slope:DEG or patch:WHEEL:MU")
    p.set_defaults(func=cmd_calibrate)
    p = sub.add_parser(
        "verify",
        help="check generated C against this wlgen: fresh, builds, agrees with Python, physics",
        description="For each vehicle file: the generated folder is exactly what generate writes "
        "(--generated), the C builds with the strict warnings under every compiler and "
        "cross toolchain found, random and singular commands give the same results in the "
        "compiled C (float, double) as in Python, and every result passes the physical "
        "checks. Exit 0 only when everything holds.",
        epilog=EPILOGS["verify"],
        formatter_class=_RAW,
    )
    p.add_argument("vehicles", nargs="+", metavar="VEHICLE.yaml", help="vehicle files (YAML) to check")
    p.add_argument(
        "--generated", metavar="DIR", help="the folder `wlgen generate -o DIR` wrote (default: generate afresh)"
    )
    p.add_argument("--skip-fresh", action="store_true", help="do not compare DIR with a fresh generation")
    p.add_argument(
        "--target",
        choices=("host", "cortex-m4f", "all"),
        default="host",
        help="also run the agreement on the emulated Cortex-M4F (needs arm-none-eabi-gcc, newlib, qemu)",
    )
    p.add_argument("--commands", type=int, default=1000, metavar="N", help="random commands per vehicle (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="random seed (the same seed, the same commands)")
    p.add_argument("--junit", metavar="FILE", help="write a JUnit XML report (one test case per check per vehicle)")
    p.add_argument("--json", action="store_true", help="print a JSON report instead of the summary")
    p.set_defaults(func=cmd_verify)
    p = sub.add_parser(
        "plot",
        help="draw a vehicle, a planned move (--cmd) or a simulate trace (--trace) as PNG or SVG",
        description="Draw the vehicle from above (wheels, steer limits, reference line, the ICR set\n"
        "the steer limits admit), or the move one exec command plans (--cmd), or a\n"
        "`wlgen simulate --trace` file (--trace). Needs matplotlib: pip install matplotlib.\n"
        "Exit 0: drawn; 1: drawn, but the vehicle refuses the command; 2: bad input.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  wlgen plot vehicles/car4.yaml -o car4.svg\n"
        '  wlgen plot vehicles/car4.yaml --cmd \'{"cmd":"two_arc","x":8,"y":3,"heading":0.6}\' '
        "-o move.png\n  wlgen simulate vehicles/corner6.yaml --trace trace.jsonl < events.jsonl\n"
        "  wlgen plot vehicles/corner6.yaml --trace trace.jsonl -o trace.svg\n"
        "every element of the pictures: docs/plot.md",
    )
    p.add_argument("vehicle", metavar="VEHICLE.yaml", help=VEHICLE_HELP)
    what = p.add_mutually_exclusive_group()
    what.add_argument(
        "--cmd",
        metavar="JSON",
        help="one `wlgen exec` command (a JSON object) to plan and draw (-: the first line of standard input)",
    )
    what.add_argument("--trace", metavar="TRACE", help="a `wlgen simulate --trace` file to draw")
    p.add_argument("-o", "--output", metavar="FILE", help="write the picture: FILE.png or FILE.svg")
    p.add_argument("--show", action="store_true", help="open a window (needs a display)")
    p.set_defaults(func=cmd_plot)
    p = sub.add_parser(
        "size",
        help="flash, RAM and stack of the generated C per firmware target",
        epilog=EPILOGS["size"],
        formatter_class=_RAW,
    )
    toolchains.size_arguments(p)
    p.set_defaults(func=cmd_size)
    p = sub.add_parser(
        "schema",
        help="print the JSON Schema of the vehicle file (for editors)",
        description="Print the JSON Schema (draft 2020-12) of the vehicle file: every key with its "
        "description, unit, default and bounds.",
        epilog=EPILOGS["schema"],
        formatter_class=_RAW,
    )
    p.set_defaults(func=cmd_schema)
    return ap


def _main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except VehicleError as exc:
        print(f"wlgen: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except outdir.PathError as exc:  # a path given that cannot be used: PATH: what is wrong; what to do
        print(f"wlgen: error: {exc}", file=sys.stderr)
        return exc.status
    except BrokenPipeError:
        raise  # main(): a closed pipe ends quietly
    except OSError as exc:  # met on a path no command check foresaw: named, with what to do, never bare errno
        err = outdir.os_error(exc)
        print(f"wlgen: error: {err}", file=sys.stderr)
        return err.status
    except KeyboardInterrupt:
        return 130
    except BuildError as exc:  # the C backend could not compile: a message, not a traceback
        print(f"wlgen: error: {exc}", file=sys.stderr)
        return 1
    except ModuleNotFoundError as exc:  # a dependency missing from this installation
        print(f"wlgen: error: {exc.name or exc} is not installed (python3 -m pip install -e .)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
