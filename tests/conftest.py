import functools
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
VEHICLE_FILES = sorted((ROOT / "vehicles").glob("*.yaml"))


def pytest_addoption(parser):
    parser.addoption("--update-generated", action="store_true",
                     help="rewrite generated/ instead of failing when it is stale")


@functools.lru_cache(maxsize=None)
def vehicle(name):
    from wlgen.model import load_vehicle
    return load_vehicle(str(ROOT / "vehicles" / f"{name}.yaml"), f"vehicles/{name}.yaml")


@functools.lru_cache(maxsize=None)
def backend(name, kind):
    if kind == "python":
        from wlgen.motion import PythonBackend
        return PythonBackend(vehicle(name))
    from wlgen.cbackend import CBackend
    return CBackend(vehicle(name), double=(kind == "c-double"))


VEHICLES = [p.stem for p in VEHICLE_FILES]


def random_commands(v, rng, count, bound=10.0):
    """Random position and velocity commands a user could send this vehicle (the generator `wlgen verify` uses)."""
    from wlgen.verify import random_commands as generate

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
        import os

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
    from wlgen import size
    t = size.TARGETS[name]
    need(size.probe(t), t.title)
    return t
