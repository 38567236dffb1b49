"""How generated C is built: the one strict warning set, and which sources and include folders a vehicle needs.

A generate output is ``OUTPUT/wl/`` (the fixed library) beside ``OUTPUT/<name>/`` (each vehicle);
a vehicle folder builds together with its sibling ``wl/``.  Everything that compiles generated C
(the C backend, ``wlgen size``, the tests, the firmware images, the benchmark) takes its flags and
file lists from here.
"""

from __future__ import annotations

import re
from pathlib import Path


class BuildError(RuntimeError):
    """Generated C that did not compile (the compiler's message), or no compiler."""


#: The strict warning set every generated file and every library file compiles under (gcc and clang).
STRICT = (
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
    "-Wconversion",
    "-Wdouble-promotion",
    "-Wshadow",
    "-Wstrict-prototypes",
    "-Wmissing-prototypes",
    "-Wcast-qual",
    "-Wundef",
    "-Wvla",
)

#: The library folder's name beside the vehicle folders (reserved as a vehicle name).
LIBRARY_FOLDER = "wl"


def library_of(folder: str | Path) -> Path:
    """The wl/ library folder that belongs to a generated vehicle folder (its sibling)."""
    return Path(folder).resolve().parent / LIBRARY_FOLDER


def vehicle_sources(folder: str | Path) -> list:
    return sorted(Path(folder).glob("*.c"))


def sources(folder: str | Path) -> list:
    """Every C file a vehicle folder builds from: its own, then the library's."""
    return vehicle_sources(folder) + sorted(library_of(folder).glob("*.c"))


def endpoint_cap(folder: str | Path) -> list:
    """-DWL_P2A_ENDPOINT_CAP=<the vehicle's count>: the 2-arc planner's buffers sized for this vehicle, as in a
    firmware holding only it (the library's default holds any vehicle; see wl_abi.h).  [] if not stated."""
    folder = Path(folder)
    header = folder / f"{folder.name}.h"
    m = re.search(r"^#define \w+_P2A_N_ENDPOINTS (\d+)$", header.read_text(), re.M) if header.is_file() else None
    return [f"-DWL_P2A_ENDPOINT_CAP={m.group(1)}"] if m else []


def includes(folder: str | Path) -> list:
    """-I flags for a vehicle folder and its library."""
    return [f"-I{Path(folder).resolve()}", f"-I{library_of(folder)}"]
