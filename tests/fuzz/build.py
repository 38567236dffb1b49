"""Build the libFuzzer harnesses of tests/fuzz/ (clang, -fsanitize=fuzzer,address,undefined).

    python3 tests/fuzz/build.py OUTDIR [--harness kinematics|plan2arc|runtime ...] [--vehicles car4 ...]
                                       [--inject K] [--double] [--jobs N] [--cflags "-O2 -ffast-math ..."]

Each harness is one program over every example vehicle (generated/<name>/ and generated/wl/, the library
built with -DWL_P2A_STATS so the planner counts its work): OUTDIR/fuzz_<harness>[_inject<K>].  Objects are
cached in OUTDIR/obj (the library and vehicles are compiled once for all harnesses).  --cflags: extra flags for
the library and the vehicles only (e.g. -ffast-math -fno-finite-math-only; the harness's own checks stay plain
IEEE 754), the program then OUTDIR/fuzz_<harness>..._<hash of the flags>.  Used by tests/test_fuzz_harnesses.py,
tests/test_fastmath.py and tests/fuzz/campaign.sh.
"""

from __future__ import annotations

import argparse
import hashlib
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
TESTS_C = ROOT / "tests" / "c"  # the C tests' helper headers (icr_sets.h)
HARNESSES = ("kinematics", "plan2arc", "runtime")
VEHICLES = tuple(sorted(p.stem for p in (ROOT / "vehicles").glob("*.yaml")))
SAN = ["-fsanitize=fuzzer-no-link,address,undefined", "-fno-sanitize-recover=all", "-g", "-O1", "-std=c99"]


class BuildFailed(RuntimeError):
    pass


def _compile(src: Path, obj: Path, flags: list) -> Path:
    """An object cached by its source and flags (the flags carry a hash of every header, -DHDR=...)."""
    key = hashlib.sha256(repr((src.read_bytes(), flags)).encode()).hexdigest()[:12]
    out = obj / f"{src.stem}-{key}.o"
    if not out.exists():
        r = subprocess.run(
            ["clang", *SAN, *flags, "-c", str(src), "-o", str(out) + ".tmp"], capture_output=True, text=True
        )
        if r.returncode != 0:
            raise BuildFailed(f"{src}: {r.stderr}")
        Path(str(out) + ".tmp").replace(out)
    return out


def build(
    outdir: Path,
    harness: str,
    vehicles=VEHICLES,
    inject: int = 0,
    double: bool = False,
    jobs: int = 2,
    cflags=(),
) -> Path:
    outdir = Path(outdir)
    cflags = list(cflags)
    obj = outdir / "obj"
    obj.mkdir(parents=True, exist_ok=True)
    gen = ROOT / "generated"
    prec = ["-DWL_DOUBLE"] if double else []
    lib_flags = [*prec, "-DWL_P2A_STATS", f"-I{gen / 'wl'}"]
    headers = hashlib.sha256(
        b"".join(
            p.read_bytes()
            for p in sorted(HERE.glob("*.h")) + sorted(TESTS_C.glob("*.h")) + sorted((gen / "wl").glob("*.h"))
        )
    ).hexdigest()[:8]
    tasks = [(src, lib_flags + cflags + [f"-DHDR={headers}"]) for src in sorted((gen / "wl").glob("*.c"))]
    for v in vehicles:
        vf = [
            *lib_flags,
            f"-I{gen / v}",
            f"-I{ROOT / 'targets'}",
            f"-DVEH={v}",
            f"-DVEH_U={v.upper()}",
            f"-DHDR={headers}",
        ]
        tasks += [(src, vf + cflags) for src in sorted((gen / v).glob("*.c"))]
        tasks.append((HERE / f"{harness}.c", vf + [f"-I{TESTS_C}", f"-DFUZZ_INJECT={inject}", f"-DVEH_OBJ={v}"]))
    listing = " ".join(f"X({v})" for v in vehicles)
    tasks.append((HERE / "main.c", [*prec, f"-I{gen / 'wl'}", f"-DHARNESS={harness}", f"-DFUZZ_VEHICLES={listing}"]))
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        objs = list(pool.map(lambda t: _compile(t[0], obj, t[1]), tasks))
    tag = "_" + hashlib.sha256(" ".join(cflags).encode()).hexdigest()[:8] if cflags else ""
    exe = outdir / (f"fuzz_{harness}" + (f"_inject{inject}" if inject else "") + ("_double" if double else "") + tag)
    r = subprocess.run(
        ["clang", "-fsanitize=fuzzer,address,undefined", "-g", *map(str, objs), "-o", str(exe), "-lm"],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        raise BuildFailed(r.stderr)
    return exe


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir")
    ap.add_argument("--harness", nargs="*", default=list(HARNESSES), choices=HARNESSES)
    ap.add_argument("--vehicles", nargs="*", default=list(VEHICLES))
    ap.add_argument("--inject", type=int, default=0)
    ap.add_argument("--double", action="store_true")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--cflags", default="", help="extra flags for the library and the vehicles (one string)")
    a = ap.parse_args(argv)
    for h in a.harness:
        try:
            print(build(Path(a.outdir), h, tuple(a.vehicles), a.inject, a.double, a.jobs, a.cflags.split()))
        except BuildFailed as e:
            print(f"build.py: {e}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
