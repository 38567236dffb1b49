"""The ``wlgen`` command line: the only part of wlgen that touches the disk."""

from __future__ import annotations

import argparse
import math
import os
import sys

from . import __version__
from .abi import tightest_radius
from .cbuild import BuildError
from .model import SKID, VehicleError, effective_values, load_vehicle

EXIT_BAD_INPUT = 2


def _label(path: str) -> str:
    """How a vehicle file is named in messages and generated files: never an absolute path."""
    return os.path.basename(path) if os.path.isabs(path) else os.path.normpath(path)


def _load(path):
    return load_vehicle(path, _label(path))


def cmd_info(args) -> int:
    from .plan2arc import admissible_set

    v = _load(args.vehicle)
    intervals = admissible_set(v)
    out = [f"vehicle: {v.name} ({v.source})", f"class: {v.kind}",
           f"reference point R: ({v.x_ref:g}, 0); reference line x = {v.x_ref:g}",
           f"wheel diameter: {v.wheel_diameter:g} m", "wheels:",
           f"  {'index':>5}  {'name':<8} {'x':>9} {'y':>9}  steered"]
    for w in v.wheels:
        st = "yes" if w.steered else ("held at 0" if w.steerable else "no")
        out.append(f"  {w.index:>5}  {w.name:<8} {w.x:>9.4f} {w.y:>9.4f}  {st}")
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
    if v.kind == SKID:
        out.append("moves: arc, turn, move (x, y); crab and 2-arc need steering")
    warnings = list(v.warnings)
    out.append("warnings: none" if not warnings else "warnings:")
    out.extend(f"  - {w}" for w in warnings)
    print("\n".join(out))
    return 0


def cmd_generate(args) -> int:
    from .emit_c import outputs

    vehicles = [_load(p) for p in args.vehicles]  # validate all before writing any
    seen = {}
    for p, v in zip(args.vehicles, vehicles):
        if v.name in seen:
            raise VehicleError(_label(p), None, "name", f"name {v.name!r} is also used by {seen[v.name]}: each vehicle needs its own folder")
        seen[v.name] = _label(p)
    for p, v in zip(args.vehicles, vehicles):
        for other in vehicles:
            if other.name != v.name and v.name.startswith(other.name + "_"):
                raise VehicleError(_label(p), None, "name", f"name {v.name!r} starts with {other.name + '_'!r} "
                                   f"(vehicle {other.name!r}): their symbols could collide in one firmware")
    files = outputs(vehicles)  # the library once (wl/), then one folder per vehicle
    if args.list_outputs:
        for rel in files:
            print(os.path.join(args.output, *rel.split("/")))
        return 0
    from . import outdir

    plan = outdir.plan(files, args.output)
    if args.check:
        problems = plan.problems()
        for line in problems:
            print(f"{args.output}: {line}")
        if problems:
            print(f"wlgen: {args.output} is not what wlgen generate writes: {len(problems)} file(s) differ "
                  f"(run: wlgen generate {' '.join(args.vehicles)} -o {args.output})", file=sys.stderr)
            return 1
        return 0

    def report(kind, path):
        if kind == "wrote":
            print(path)  # one path a line, as before: the files this run (re)wrote
        elif kind == "removed":
            print(f"removed: {path}")
        elif kind == "kept-edited":
            print(f"wlgen: warning: {path}: no longer generated, but edited since wlgen wrote it: kept "
                  f"(remove it by hand)", file=sys.stderr)
        else:
            print(f"wlgen: warning: {path}: not written by wlgen, kept; the C build compiles every file of this "
                  f"folder (remove it or move it out)", file=sys.stderr)

    outdir.apply(plan, args.output, report)
    if plan.unchanged:
        print(f"unchanged: {len(plan.unchanged)} file(s) in {args.output}")
    return 0


def cmd_exec(args) -> int:
    from . import commands

    v = _load(args.vehicle)
    if args.backend == "c":
        from .cbackend import CBackend

        backend = CBackend(v, double=(args.precision == "double"))
    else:
        from .motion import PythonBackend

        backend = PythonBackend(v)
    out = sys.stdout
    for line in sys.stdin.buffer:  # bytes: decoded line by line, a clear error for one not UTF-8
        if not line.strip():
            continue
        out.write(commands.dumps(commands.execute(backend, line)) + "\n")
        out.flush()
    return 0


def cmd_simulate(args) -> int:
    from .simulate import run

    v = _load(args.vehicle)
    if not (math.isfinite(args.rate) and 1.0 <= args.rate <= 10000.0):
        print("wlgen: error: --rate must be between 1 and 10000 Hz", file=sys.stderr)
        return EXIT_BAD_INPUT
    if not (math.isfinite(args.clock_start) and 0.0 <= args.clock_start <= 1e12):
        print("wlgen: error: --clock-start must be a non-negative number of seconds", file=sys.stderr)
        return EXIT_BAD_INPUT
    return run(v, sys.stdin.buffer, sys.stdout, rate=args.rate, trace_path=args.trace, clock_start=args.clock_start)


def cmd_verify(args) -> int:
    from .verify import main_args

    if not 1 <= args.commands <= 1_000_000:
        print("wlgen: error: --commands must be between 1 and 1000000", file=sys.stderr)
        return EXIT_BAD_INPUT
    return main_args(args, _load)


def cmd_plot(args) -> int:
    from .plot import main_args

    return main_args(args, _load)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="wlgen", description="Kinematics compiler for wheeled rovers.")
    ap.add_argument("--version", action="version", version=f"wlgen {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("info", help="classification, reference point, wheels, limits of a vehicle")
    p.add_argument("vehicle")
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("generate", help="write the C library (OUTPUT/wl/) and the C folder of each vehicle")
    p.add_argument("vehicles", nargs="+")
    p.add_argument("-o", "--output", required=True,
                   help="output folder: the shared library in OUTPUT/wl/, each vehicle in OUTPUT/<name>/")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true",
                      help="write nothing; exit 1 naming every file of OUTPUT that is stale, missing or left over, "
                           "0 when OUTPUT is exactly what generate writes (for CI)")
    mode.add_argument("--list-outputs", action="store_true",
                      help="write nothing; print the path of every file generate writes, one a line (for build systems)")
    p.set_defaults(func=cmd_generate)
    p = sub.add_parser("exec", help="run JSON Lines commands from stdin, one JSON result line each")
    p.add_argument("vehicle")
    p.add_argument("--backend", choices=("python", "c"), default="python")
    p.add_argument("--precision", choices=("double", "float"), default="double",
                   help="build of the emitted C for --backend c: double (WL_DOUBLE, for cross-checking "
                        "against Python) or float (the firmware default)")
    p.set_defaults(func=cmd_exec)
    p = sub.add_parser("simulate", help="run the emitted C runtime against simulated motors (JSON Lines events on stdin)")
    p.add_argument("vehicle")
    p.add_argument("--rate", type=float, default=100.0, help="control-loop rate in Hz (default 100)")
    p.add_argument("--trace", metavar="FILE", help="write one JSON line per tick: time, state, wheel commands, true pose")
    p.add_argument("--clock-start", type=float, default=0.0, metavar="S",
                   help="the runtime's microsecond clock at t = 0, in seconds of uptime (default 0; it wraps "
                        "every 4294.967296 s: e.g. 4294.9 starts just before a wrap, 2592000 after 30 days)")
    p.set_defaults(func=cmd_simulate)
    p = sub.add_parser("verify", help="check generated C against this wlgen: fresh, builds, agrees with Python, physics",
                       description="For each vehicle file: the generated folder is exactly what generate writes "
                                   "(--generated), the C builds with the strict warnings under every compiler and "
                                   "cross toolchain found, random and singular commands give the same results in the "
                                   "compiled C (float, double) as in Python, and every result passes the physical "
                                   "checks. Exit 0 only when everything holds.",
                       epilog="example: wlgen verify vehicles/rover.yaml --generated firmware/gen --junit verify.xml")
    p.add_argument("vehicles", nargs="+", metavar="VEHICLE.yaml")
    p.add_argument("--generated", metavar="DIR", help="the folder `wlgen generate -o DIR` wrote (default: generate afresh)")
    p.add_argument("--skip-fresh", action="store_true", help="do not compare DIR with a fresh generation")
    p.add_argument("--target", choices=("host", "cortex-m4f", "all"), default="host",
                   help="also run the agreement on the emulated Cortex-M4F (needs arm-none-eabi-gcc, newlib, qemu)")
    p.add_argument("--commands", type=int, default=1000, metavar="N", help="random commands per vehicle (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="random seed (the same seed, the same commands)")
    p.add_argument("--junit", metavar="FILE", help="write a JUnit XML report (one test case per check per vehicle)")
    p.add_argument("--json", action="store_true", help="print a JSON report instead of the summary")
    p.set_defaults(func=cmd_verify)
    p = sub.add_parser("plot", help="draw a vehicle, a planned move (--cmd) or a simulate trace (--trace) as PNG or SVG",
                       description="Draw the vehicle from above (wheels, steer limits, reference line, the ICR set\n"
                                   "the steer limits admit), or the move one exec command plans (--cmd), or a\n"
                                   "`wlgen simulate --trace` file (--trace). Needs matplotlib: pip install 'wlgen[plot]'.\n"
                                   "Exit 0: drawn; 1: drawn, but the vehicle refuses the command; 2: bad input.",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="examples:\n  wlgen plot vehicles/car4.yaml -o car4.svg\n"
                              "  wlgen plot vehicles/car4.yaml --cmd '{\"cmd\":\"two_arc\",\"x\":8,\"y\":3,\"heading\":0.6}' "
                              "-o move.png\n  wlgen simulate vehicles/corner6.yaml --trace trace.jsonl < events.jsonl\n"
                              "  wlgen plot vehicles/corner6.yaml --trace trace.jsonl -o trace.svg\n"
                              "every element of the pictures: docs/plot.md")
    p.add_argument("vehicle", metavar="VEHICLE.yaml")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--cmd", metavar="JSON", help="one `wlgen exec` command (a JSON object) to plan and draw "
                                                   "(-: the first line of standard input)")
    what.add_argument("--trace", metavar="TRACE", help="a `wlgen simulate --trace` file to draw")
    p.add_argument("-o", "--output", metavar="FILE", help="write the picture: FILE.png or FILE.svg")
    p.add_argument("--show", action="store_true", help="open a window (needs a display)")
    p.set_defaults(func=cmd_plot)
    from . import size

    p = sub.add_parser("size", help="flash, RAM and stack of the generated C per firmware target")
    size.configure_parser(p)
    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except VehicleError as exc:
        print(f"wlgen: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"wlgen: error: {exc}", file=sys.stderr)
        return 1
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
