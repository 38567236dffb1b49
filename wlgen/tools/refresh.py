"""Refresh every committed output of the checkout, or check that each is fresh: the one command.

    python3 -m wlgen.tools.refresh            # rewrite what is stale (and only that)
    python3 -m wlgen.tools.refresh --check    # change nothing; list every stale output, exit 1 if any

The committed outputs, each rendered from its sources by the code path that makes it elsewhere:

- ``generated/``: what ``wlgen generate --prune vehicles/*.yaml -o generated`` writes (``emit_c.outputs``
  planned and applied by ``outdir``, under its lock; a file left over from a renamed vehicle is removed);
- ``csrc/wl_abi.h`` and ``csrc/wl_maps.h``: rendered from ``wlgen/abi.py`` and the CasADi maps
  (``codegen.library``);
- ``docs/vehicle-file.md``: the vehicle file's reference (``frontend.spec.markdown``);
- the pictures of ``docs/images/``: ``vehicle_``, ``move_``, ``trace_<name>.svg`` (``plot.DOCS``) and the
  README's physics picture (``PHYSICS`` below, MuJoCo).  A picture counts as stale when it shows something
  else than a fresh drawing (``plot.svg_differences``: coordinates to 0.01 px), not when only its bytes
  differ (another matplotlib), so a refresh leaves such a picture alone.

``--skip-pictures`` leaves the pictures out (they need matplotlib and MuJoCo and take ~15 s).  Without
MuJoCo the physics picture is skipped with a note.  tests/test_refresh.py runs ``--check`` on the checkout
(the CI's check: part of pytest) and, on a copy, sees each kind of stale output named and refreshed.
"""

from __future__ import annotations

import argparse
import importlib.util
import io
import json
import os
import sys
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TextIO

from wlgen import SOURCE_TREE
from wlgen.codegen import library as lib
from wlgen.codegen import outdir
from wlgen.codegen.emit_c import outputs
from wlgen.frontend import spec
from wlgen.frontend.model import load_vehicle
from wlgen.tools import plot, simulate
from wlgen.tools import world_mujoco as wm

#: The README's physics picture: (vehicle file, the simulate event, picture). The trace is named after the
#: picture (the title shows the trace's name), as the README's two commands write it.
PHYSICS = (("vehicles/skid6.yaml", '{"t":0,"cmd":"arc","length":1.0,"heading":0.5}', "docs/images/physics_skid6.svg"),)
#: The kinds of output, in the order they are refreshed.
KINDS = ("library", "generated", "docs", "pictures")
COMMAND = "python3 -m wlgen.tools.refresh"


@dataclass
class Finding:
    kind: str  # one of KINDS
    path: str  # relative to the checkout, '/'-separated
    line: str  # what --check prints


def _rel(path) -> str:
    return os.path.relpath(path, SOURCE_TREE).replace(os.sep, "/")


def _write(rel: str, data: bytes) -> None:
    path = SOURCE_TREE / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    outdir.write_atomic(str(path), data)


def _read(rel: str):
    try:
        return (SOURCE_TREE / rel).read_bytes()
    except FileNotFoundError:
        return None


def _texts(kind: str, fresh: dict, update: bool, out) -> list:
    """Byte-compared outputs {rel: text}: the stale ones (rewritten when update)."""
    found = []
    for rel, text in fresh.items():
        data = text.encode("utf-8")
        cur = _read(rel)
        if cur == data:
            continue
        found.append(Finding(kind, rel, f"{'missing' if cur is None else 'stale'}: {rel}"))
        if update:
            _write(rel, data)
            print(f"wrote: {rel}", file=out)
    return found


def library(update: bool, out: TextIO) -> list:
    return _texts("library", {"csrc/wl_abi.h": lib.render_abi(), "csrc/wl_maps.h": lib.render_maps()}, update, out)


def docs(update: bool, out: TextIO) -> list:
    return _texts("docs", {spec.DOC_PATH: spec.markdown()}, update, out)


def vehicle_files() -> list:
    """The example vehicles as generate is given them: vehicles/<name>.yaml, in name order."""
    return sorted(f"vehicles/{p.name}" for p in (SOURCE_TREE / "vehicles").glob("*.yaml"))


def generated(update: bool, out: TextIO) -> list:
    root = str(SOURCE_TREE / "generated")
    files = outputs([load_vehicle(str(SOURCE_TREE / rel), rel) for rel in vehicle_files()])
    with outdir.locked(root, shared=not update):
        plan = outdir.plan(files, root, prune=True)
        items = plan.problem_items()
        if update and items:

            def report(kind, path):
                print(f"{kind}: {_rel(path)}", file=out)

            outdir.apply(plan, root, report)
    return [Finding("generated", f"generated/{rel}", line.replace(rel, f"generated/{rel}", 1)) for rel, line in items]


def _pictures_fresh(tmp: str) -> dict:
    """{rel: fresh picture (bytes)} of every committed picture, drawn under tmp; PHYSICS only with MuJoCo."""
    fresh = {}
    for path in plot.docs_images(os.path.join(tmp, "docs"), str(SOURCE_TREE)):
        with open(path, "rb") as fh:
            fresh[f"docs/images/{os.path.basename(path)}"] = fh.read()
    if importlib.util.find_spec("mujoco") is None:
        return fresh
    for rel, event, picture in PHYSICS:
        v = load_vehicle(str(SOURCE_TREE / rel), rel)
        trace = os.path.join(tmp, os.path.splitext(os.path.basename(picture))[0] + ".jsonl")
        status = simulate.run(
            v,
            io.BytesIO((json.dumps(json.loads(event)) + "\n").encode()),
            io.StringIO(),
            trace_path=trace,
            world=wm.MujocoWorld(v, wm.parse_terrain(None, v)),
        )
        if status:
            raise RuntimeError(f"{rel}: simulate {event} --world mujoco: exit {status}")
        target = os.path.join(tmp, os.path.basename(picture))
        plot.save(plot.plot_trace(v, trace), target)
        with open(target, "rb") as fh:
            fresh[picture] = fh.read()
    return fresh


def pictures(update: bool, out: TextIO) -> list:
    found = []
    with tempfile.TemporaryDirectory() as tmp:
        fresh = _pictures_fresh(tmp)
    if not any(rel == p for rel in fresh for _, _, p in PHYSICS):
        print(
            f"skipped: {', '.join(p for _, _, p in PHYSICS)} (needs MuJoCo: python3 -m pip install -e '.[physics]')",
            file=out,
        )
    for rel, data in fresh.items():
        cur = _read(rel)
        diff = ["missing"] if cur is None else plot.svg_differences(cur, data)
        if not diff:
            continue  # the same picture, whatever the bytes
        found.append(
            Finding(
                "pictures",
                rel,
                f"{'missing' if cur is None else 'stale'}: {rel}" + ("" if cur is None else f" ({diff[0]})"),
            )
        )
        if update:
            _write(rel, data)
            print(f"wrote: {rel}", file=out)
    return found


STEPS = {"library": library, "generated": generated, "docs": docs, "pictures": pictures}


def refresh(*, check: bool, kinds: Iterable[str] = KINDS, out: TextIO = sys.stdout) -> list:
    """Check (check=True) or refresh the outputs of these kinds; returns what was stale (before a refresh)."""
    if not (SOURCE_TREE / "vehicles").is_dir() or not (SOURCE_TREE / "csrc").is_dir():
        raise RuntimeError(f"{SOURCE_TREE}: not a wlgen checkout (refresh works on the source tree)")
    found = []
    for kind in KINDS:
        if kind in kinds:
            found += STEPS[kind](not check, out)
    return found


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog=COMMAND,
        description="Refresh every committed output of the checkout "
        "(generated/, csrc/'s rendered files, docs/vehicle-file.md, docs/images/), "
        "or check them.",
    )
    ap.add_argument(
        "--check", action="store_true", help="change nothing: list every stale output and exit 1 if there is one"
    )
    ap.add_argument(
        "--skip-pictures", action="store_true", help="leave the pictures out (they need matplotlib and MuJoCo, ~15 s)"
    )
    ap.add_argument(
        "--only",
        action="append",
        choices=KINDS,
        metavar="KIND",
        help=f"only this kind of output (repeatable): {', '.join(KINDS)}",
    )
    args = ap.parse_args(argv)
    kinds = [k for k in (args.only or KINDS) if not (args.skip_pictures and k == "pictures")]
    try:
        found = refresh(check=args.check, kinds=kinds)
    except Exception as exc:  # a missing matplotlib, a vehicle file that does not load: one line
        print(f"wlgen: error: {exc}", file=sys.stderr)
        return 1
    if args.check:
        for f in found:
            print(f.line)
        if found:
            print(f"wlgen: {len(found)} committed output(s) stale: run {COMMAND}", file=sys.stderr)
            return 1
        print(f"fresh: {', '.join(kinds)}")
        return 0
    print(f"refreshed: {len(found)} output(s) were stale" if found else f"fresh: {', '.join(kinds)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
