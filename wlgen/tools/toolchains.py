"""The firmware targets (``TARGETS``: Cortex-M4F, Cortex-M0+, RV32IMAC), their toolchains and flags, and
``probe``, which says whether a target's toolchain works (compiler, nm, size; <math.h> compiles and links
with the target's libm and C library) and, if not, the Debian packages that bring it.

``wlgen size`` and ``wlgen verify`` build for these targets, and so do tests/test_targets.py, targets/ (the
Cortex-M4F images) and bench/; ``size_arguments`` gives ``wlgen size`` the options that choose among them,
here so that the CLI builds its parser without importing the compiler.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

#: The optimisation levels ``wlgen size`` measures (``--opt``; -Os by default).
OPTS = ("-Os", "-O2")


@dataclass(frozen=True)
class Target:
    name: str
    title: str
    prefix: str  # binutils prefix: PREFIX-gcc, PREFIX-nm, PREFIX-size
    cflags: tuple
    debian: tuple  # the Debian packages that bring the toolchain
    hard_float: bool
    specs: tuple = ()  # libc selection (headers and libraries), tried in order

    @property
    def cc(self) -> str:
        return self.prefix + "gcc"

    def tool(self, name: str) -> str:
        return self.prefix + name

    def available(self) -> bool:
        """The toolchain works: see probe() (what wlgen size, verify and the tests decide by)."""
        return probe(self) is None

    def flags(self) -> list:
        """Target flags including the libc selection that provides <math.h>."""
        return [*self.cflags, *_libc_flags(self)]


TARGETS = {
    "cortex-m4f": Target(
        "cortex-m4f",
        "Cortex-M4F",
        "arm-none-eabi-",
        ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16"),
        ("gcc-arm-none-eabi", "libnewlib-arm-none-eabi"),
        True,
    ),
    "cortex-m0plus": Target(
        "cortex-m0plus",
        "Cortex-M0+",
        "arm-none-eabi-",
        ("-mcpu=cortex-m0plus", "-mthumb", "-mfloat-abi=soft"),
        ("gcc-arm-none-eabi", "libnewlib-arm-none-eabi"),
        False,
    ),
    "rv32imac": Target(
        "rv32imac",
        "RV32IMAC",
        "riscv64-unknown-elf-",
        ("-march=rv32imac", "-mabi=ilp32"),
        ("gcc-riscv64-unknown-elf", "picolibc-riscv64-unknown-elf"),
        False,
        specs=(("--specs=picolibc.specs",), ()),
    ),
}


_LIBC_CACHE: dict = {}


def _libc_flags(t: Target) -> tuple:
    """The first libc selection of the target whose <math.h> compiles (picolibc's specs may be absent)."""
    if not t.specs:
        return ()
    if t.name in _LIBC_CACHE:
        return _LIBC_CACHE[t.name]
    found = t.specs[-1]
    for specs in t.specs:
        r = subprocess.run(
            [t.cc, *t.cflags, *specs, "-x", "c", "-E", "-", "-o", os.devnull],
            input="#include <math.h>\n",
            capture_output=True,
            text=True,
        )
        if r.returncode == 0:
            found = specs
            break
    _LIBC_CACHE[t.name] = tuple(found)
    return _LIBC_CACHE[t.name]


#: The probe: a file that includes <math.h> and calls libm, compiled and linked as `wlgen size` links.
_PROBE_C = "#include <math.h>\nfloat wl_probe(float x);\nfloat wl_probe(float x) { return sinf(x) + sqrtf(x); }\n"
_PROBE_CACHE: dict = {}


def probe(t: Target) -> str | None:
    """None when t's toolchain works (compiler, nm and size found; a file including <math.h> compiles and
    links with the target's libm and C library); else one line saying what is missing and the Debian
    packages that provide it."""
    key = (t.name, t.prefix, t.cflags)
    if key in _PROBE_CACHE:
        return _PROBE_CACHE[key]
    missing = [tool for tool in (t.cc, t.tool("nm"), t.tool("size")) if shutil.which(tool) is None]
    if missing:
        problem = f"{', '.join(missing)} not found (Debian: apt-get install {' '.join(t.debian)})"
    else:
        problem = None
        with tempfile.TemporaryDirectory(prefix="wlgen-probe-") as tmp:
            src = Path(tmp) / "probe.c"
            src.write_text(_PROBE_C)
            steps = (
                ("compile", [t.cc, *t.flags(), "-std=c99", "-c", str(src), "-o", str(Path(tmp) / "probe.o")]),
                (
                    "link",
                    [
                        t.cc,
                        *t.flags(),
                        "-nostartfiles",
                        "-Wl,-e,wl_probe",
                        str(Path(tmp) / "probe.o"),
                        "-lm",
                        "-lc",
                        "-lgcc",
                        "-o",
                        str(Path(tmp) / "probe.elf"),
                    ],
                ),
            )
            for what, cmd in steps:
                try:
                    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
                except (OSError, subprocess.TimeoutExpired) as exc:
                    problem = f"{t.cc} does not run ({exc}; Debian: apt-get install {' '.join(t.debian)})"
                    break
                if r.returncode != 0:
                    err = next(
                        (ln.strip() for ln in r.stderr.splitlines() if "error" in ln.lower()),
                        r.stderr.strip().splitlines()[-1] if r.stderr.strip() else f"exit {r.returncode}",
                    )
                    err = err.replace(str(src), "probe.c").replace(tmp + "/", "")
                    libc = " ".join(t.debian[1:]) or " ".join(t.debian)
                    problem = (
                        f"{t.cc} cannot {what} a file that includes <math.h>: {err[:300]} "
                        f"(its C library is missing? Debian: apt-get install {libc})"
                    )
                    break
    _PROBE_CACHE[key] = problem
    return problem


def size_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``wlgen size`` (an argparse parser): the inputs, --target, --opt and --markdown."""
    p.add_argument(
        "inputs",
        nargs="+",
        metavar="VEHICLE.yaml|FOLDER",
        help="vehicle files (generated in a temporary folder) or generated folders",
    )
    p.add_argument(
        "--target",
        action="append",
        choices=sorted(TARGETS),
        help="target (repeatable; default: all whose toolchain is installed)",
    )
    p.add_argument(
        "--opt",
        action="append",
        choices=[o.lstrip("-") for o in OPTS],
        help="optimisation level without the dash (repeatable; default Os)",
    )
    p.add_argument("--markdown", action="store_true", help="print Markdown tables")
