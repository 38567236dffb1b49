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
    """Random position and velocity commands a user could send this vehicle, |inputs| <= bound."""
    from wlgen.model import FULLY
    cmds = []
    kinds = ["arc", "arc_straight", "turn", "move", "velocity", "velocity_straight", "move_pose", "two_arc"]
    if v.kind == FULLY:
        kinds += ["crab", "velocity_crab"]
    for i in range(count):
        k = kinds[i % len(kinds)]
        u = lambda: float(rng.uniform(-bound, bound))
        if k == "arc":
            cmds.append({"cmd": "arc", "length": u(), "heading": u()})
        elif k == "arc_straight":
            cmds.append({"cmd": "arc", "length": u(), "heading": 0.0})
        elif k == "turn":
            cmds.append({"cmd": "turn", "heading": u()})
        elif k == "move":
            cmds.append({"cmd": "move", "x": u(), "y": u()})
        elif k == "crab":
            cmds.append({"cmd": "crab", "x": u(), "y": u()})
        elif k == "move_pose":
            cmds.append({"cmd": "move", "x": u(), "y": u(), "heading": u()})
        elif k == "two_arc":
            cmds.append({"cmd": "two_arc", "x": u(), "y": u(), "heading": u()})
        elif k == "velocity":
            cmds.append({"cmd": "velocity", "v": u(), "w": u()})
        elif k == "velocity_straight":
            cmds.append({"cmd": "velocity", "v": u(), "w": 0.0})
        else:
            cmds.append({"cmd": "velocity", "v": u(), "w": u(), "crab": u()})
    return cmds
