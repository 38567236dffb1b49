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
