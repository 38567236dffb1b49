"""Everything ``wlgen generate`` emits for the example vehicles and for a seeded set of random valid ones.

    python3 tests/repro/generate_all.py OUT [--random N] [--seed S]

writes OUT/examples/<the generate output of vehicles/*.yaml>, OUT/random/<name>.yaml (the random files)
and OUT/random/out/<their generate output>, and prints one line: the versions it ran with.  Run it
under two environments (numpy, Python, locale, hash seed) and compare the folders byte for byte
(tests/test_reproducible.py).  It imports wlgen from the checkout it sits in, and writes through the
same pure function generate uses (emit_c.outputs), so no lock or manifest logic takes part.
"""

from __future__ import annotations

import argparse
import os
import random
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from wlgen.codegen import emit_c
from wlgen.frontend.model import VehicleError, load_vehicle, parse_vehicle


def _dec(rng: random.Random, lo: float, hi: float, digits: int) -> str:
    """A decimal in [lo, hi] with up to `digits` decimals, written as a file would write it."""
    v = round(rng.uniform(lo, hi), rng.randint(1, digits))
    return repr(v)


def random_vehicle(rng: random.Random, name: str) -> str:
    """The text of a random vehicle file (perhaps invalid: the caller keeps the ones parse_vehicle accepts)."""
    lines = [f"name: {name}", f"wheel_diameter: {_dec(rng, 0.05, 1.5, 4)}", "axles:"]
    n_axles = rng.randint(1, 4)
    style = rng.choice(["fully", "partially", "skid", "any"])
    xs = sorted({_dec(rng, -2.5, 2.5, 4) for _ in range(n_axles)}, key=float, reverse=True)
    fixed_x = rng.choice(xs)
    for _i, x in enumerate(xs):
        steered = {"fully": True, "skid": False, "partially": x != fixed_x}.get(style, rng.random() < 0.5)
        n_w = rng.randint(1, 3)
        ys = {_dec(rng, -1.2, 1.2, 4) for _ in range(n_w)}
        if rng.random() < 0.7:  # mostly symmetric pairs, as real rovers are
            y = _dec(rng, 0.1, 1.2, 4)
            ys = {y, "-" + y}
        wheels = ", ".join(sorted(ys, key=float))
        lines += [f"  - x: {x}", f"    steered: {'true' if steered else 'false'}", f"    wheels: [{wheels}]"]
    if rng.random() < 0.8:
        lines.append("limits:")
        lim = rng.choice([None, 0.3, 0.8, 1.5708, 2.5, 3.14159])
        if lim is not None:
            lines.append(f"  steer: [-{_dec(rng, 0.1, lim + 0.2, 4)}, {_dec(rng, 0.1, lim + 0.2, 4)}]")
        lines.append(f"  steer_rate: {_dec(rng, 0.1, 3.0, 3)}")
        if rng.random() < 0.7:
            lines.append(f"  wheel_speed: {_dec(rng, 0.1, 5.0, 3)}")
        lines.append(f"  wheel_accel: {_dec(rng, 0.1, 4.0, 3)}")
    if style == "skid" and rng.random() < 0.5:
        lines += ["skid:", f"  track_factor: {_dec(rng, 1.0, 3.5, 3)}"]
    return "\n".join(lines) + "\n"


def random_vehicles(n: int, seed: int) -> dict:
    """{name: text} of n random files that parse."""
    rng = random.Random(seed)
    out: dict = {}
    tries = 0
    while len(out) < n and tries < 100 * n:
        tries += 1
        name = f"r{len(out)}"
        text = random_vehicle(rng, name)
        try:
            parse_vehicle(text, f"{name}.yaml")
        except VehicleError:
            continue
        out[name] = text
    return out


def _write(root: Path, files: dict) -> None:
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(text.encode("utf-8"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--random", type=int, default=24)
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args(argv)
    out = Path(args.out)
    examples = sorted((ROOT / "vehicles").glob("*.yaml"))
    # labels as `wlgen generate vehicles/x.yaml` run in the checkout writes them
    _write(out / "examples", emit_c.outputs([load_vehicle(str(p), f"vehicles/{p.name}") for p in examples]))
    rand = random_vehicles(args.random, args.seed)
    _write(out / "random", {f"{k}.yaml": t for k, t in rand.items()})
    vs = [parse_vehicle(t, f"{k}.yaml") for k, t in rand.items()]
    _write(out / "random" / "out", emit_c.outputs(vs))
    import casadi
    import numpy

    print(
        f"python {sys.version.split()[0]} numpy {numpy.__version__} casadi {casadi.__version__} "
        f"LC_ALL={os.environ.get('LC_ALL', '')} PYTHONHASHSEED={os.environ.get('PYTHONHASHSEED', '')} "
        f"random vehicles {len(rand)}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
