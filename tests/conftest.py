import functools
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
VEHICLE_FILES = sorted((ROOT / "vehicles").glob("*.yaml"))


def pytest_addoption(parser):
    parser.addoption(
        "--update-generated", action="store_true", help="rewrite generated/ instead of failing when it is stale"
    )


@functools.cache
def vehicle(name):
    from wlgen.frontend.model import load_vehicle

    return load_vehicle(str(ROOT / "vehicles" / f"{name}.yaml"), f"vehicles/{name}.yaml")


@functools.cache
def backend(name, kind):
    if kind == "python":
        from wlgen.backends.motion import PythonBackend

        return PythonBackend(vehicle(name))
    from wlgen.backends.cbackend import CBackend

    return CBackend(vehicle(name), double=(kind == "c-double"))


VEHICLES = [p.stem for p in VEHICLE_FILES]
#: A firmware main calling a vehicle named "rover" (tests/test_package.py, tests/test_cmake_kit.py): prints the
#: build's precision, a velocity command's status and the first wheel's speed.
ROVER_MAIN = r"""
#include <stdio.h>
#include "rover.h"
int main(void)
{
    rover_wheel_cmd_t cmd;
    wl_status_t st = rover_velocity(WL_C(0.5), WL_C(0.0), WL_C(0.0), NULL, &cmd);
    printf("real=%u status=%d speed0=%.6f\n", (unsigned)sizeof(wl_real_t), (int)st, (double)cmd.speed[0]);
    return 0;
}
"""


def random_commands(v, rng, count, bound=10.0):
    """Random position and velocity commands a user could send this vehicle (the generator `wlgen verify` uses)."""
    from wlgen.tools.commandgen import random_commands as generate

    return generate(v, rng, count, bound)


def numbers_in(x):
    """Every number in a JSON-like value (dicts, lists), depth first; booleans are not numbers."""
    if isinstance(x, dict):
        for y in x.values():
            yield from numbers_in(y)
    elif isinstance(x, list):
        for y in x:
            yield from numbers_in(y)
    elif isinstance(x, (int, float)) and not isinstance(x, bool):
        yield x


def need(problem, what: str):
    """A missing tool or toolchain: skip the test on a developer machine, fail it under CI (which installs all)."""
    if problem:
        import pytest

        if os.environ.get("CI"):
            pytest.fail(f"{what}: {problem}; CI must run this test")
        pytest.skip(f"{what}: {problem}")


def need_tools(tools, what: str):
    import shutil

    missing = [t for t in tools if shutil.which(t) is None]
    need(f"{', '.join(missing)} not installed" if missing else None, what)


def need_target(name: str):
    """A firmware target whose toolchain passes `wlgen size`'s probe (compiles and links <math.h>); returns it."""
    from wlgen.tools import toolchains

    t = toolchains.TARGETS[name]
    need(toolchains.probe(t), t.title)
    return t


def checkout_env(copy, bin_dir):
    """The environment of a run in a copy of the checkout: `wlgen` and `python3` on PATH run the copy's wlgen
    (shims in bin_dir, created), PYTHONPATH the copy, CI unset (the commands run as a user runs them)."""
    bin_dir.mkdir()
    for name, args in (("wlgen", '-m wlgen.cli "$@"'), ("python3", '"$@"')):
        shim = bin_dir / name
        shim.write_text(f'#!/bin/sh\nPYTHONPATH="{copy}" exec "{sys.executable}" {args}\n')
        shim.chmod(0o755)
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}", "PYTHONPATH": str(copy)}
    env.pop("CI", None)
    return env
