"""A lower bound on the time any rigid-body way takes from one velocity command to the next, against `stop`.

    python3 bench/rigid_bound.py VEHICLE SEED      # VEHICLE: car4, rocky8 or quad4 (tests/test_continuous.py)

The continuous transition sends, at every tick, the wheel set-points of one twist, so every steer angle is a
function of the twist's direction alone, and no steer set-point moves faster than `steer_rate`.  Whatever the
way, the time to reach a command is then at least the shortest path over twist directions of
max_i |d theta_i| / steer_rate, theta_i the line of travel of steered wheel i.  The bound relaxes what the runtime
must also respect (angles are taken mod pi, so flips are free; steer limits and wheel accelerations are left out)
and stops at the first direction where every wheel's line is within the reach test's tolerance of the command's
(tests/test_continuous.py's reach_times: 2 % of the fastest wheel's speed + 2 mm/s), so it is a lower bound.
It is computed by Dijkstra on a latitude-longitude grid of the sphere of directions (vx, vy, 0.5 m * wz) with
16 neighbours, at two resolutions (the grid's overestimate shows as their difference).

It runs the seeded joystick sequence of tests/test_continuous.py in the kinematic world with `stop` and with
`continuous`, and for every command `continuous` reaches later than `stop` prints both reach times and the bound:
where the bound (the finer grid's, less the coarser grid's excess over it) is above `stop`'s time, no rigid-body
way reaches that command as soon as `stop` does.  About two minutes a vehicle.
"""

from __future__ import annotations

import functools
import heapq
import math
import pathlib
import sys
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests"), str(ROOT)]

import test_continuous as T  # noqa: E402
from wlgen.backends.motion import PythonBackend  # noqa: E402

L = 0.5  # m: the sphere's coordinates are (vx, vy, L wz)


def lines_of_travel(v, d):
    vx, vy, wz = d[..., 0], d[..., 1], d[..., 2] / L
    return np.stack([np.arctan2(vy + wz * w.x, vx - wz * w.y) for w in v.wheels if w.steered], -1)


def apart(a):
    """|a| mod pi, in [0, pi/2]: the angle between two lines."""
    return np.abs((a + math.pi / 2) % math.pi - math.pi / 2)


@functools.lru_cache(maxsize=4)
def sphere(v, nlat):
    """The grid of directions (nlat rows, 2 nlat columns) and every steered wheel's line of travel on it."""
    nlon = 2 * nlat
    lat = (np.arange(nlat) + 0.5) / nlat * math.pi - math.pi / 2
    lon = np.arange(nlon) / nlon * 2 * math.pi
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    grid = np.stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)], -1)
    return grid, lines_of_travel(v, grid)


def bound(v, tw0, tw1, tol, nlat):
    """The shortest way's steer time (s) from twist tw0 until every wheel's line is within tol (rad) of tw1's."""
    nlon = 2 * nlat
    grid, th = sphere(v, nlat)
    steps = [(a, b) for a in range(-2, 3) for b in range(-2, 3) if (a, b) != (0, 0) and math.gcd(a, b) == 1]

    def unit(t):
        d = np.array([t[0], t[1], L * t[2]])
        return d / np.linalg.norm(d)

    s, g = unit(tw0), unit(tw1)
    th0, th1 = lines_of_travel(v, s), lines_of_travel(v, g)
    if np.all(apart(th0 - th1) <= tol):
        return 0.0
    cell = math.pi / nlat
    heap = []
    for i, j in zip(*np.nonzero(np.arccos(np.clip(grid @ s, -1, 1)) < 2.5 * cell)):
        heapq.heappush(heap, (float(np.max(apart(th[i, j] - th0))), i, j))
    seen = np.zeros((nlat, nlon), bool)
    while heap:
        c, i, j = heapq.heappop(heap)
        if seen[i, j]:
            continue
        seen[i, j] = True
        if np.all(apart(th[i, j] - th1) <= tol):
            return c / v.limits.steer_rate
        for a, b in steps:
            ii, jj = i + a, (j + b) % nlon
            if 0 <= ii < nlat and not seen[ii, jj]:
                heapq.heappush(heap, (c + float(np.max(apart(th[ii, jj] - th[i, j]))), ii, jj))
    return math.inf


def main(name: str, seed: int) -> None:
    events = T.joystick(name, seed, 100)
    tmp = pathlib.Path(tempfile.mkdtemp())
    reach = {}
    for tr in ("stop", "continuous"):
        v = T.veh(name, tr)
        _, rows = T.run(v, events, tmp, tr)
        reach[tr] = T.reach_times(v, events, rows)
    v = T.veh(name)
    be = PythonBackend(v)
    cmds = [e for e in events if e["cmd"] != "end"]
    late = [k for k in range(1, len(cmds)) if reach["continuous"][k] > reach["stop"][k] + 1.5 / T.RATE]
    print(f"{name}, seed {seed}: {len(late)} of {len(cmds)} commands later than stop")
    print("| command | stop (s) | continuous (s) | rigid-way bound, grid 90 / 180 (s) | no rigid way as soon as stop |")
    print("|---:|---:|---:|---:|---|")
    for k in late:
        tw = [T.ik_of(be, cmds[j])["twist"] for j in (k - 1, k)]
        ik = T.ik_of(be, cmds[k])
        u = np.linalg.norm(T.wheel_vectors(ik["steer"], ik["speed"]), axis=1)
        tol = 0.02 * float(u.max()) + 2e-3
        tang = np.array(
            [math.asin(min(1.0, tol / u[i])) if u[i] > 0 else math.pi / 2 for i, w in enumerate(v.wheels) if w.steered]
        )
        b = [bound(v, tw[0], tw[1], tang, n) for n in (90, 180)]
        ts, tc = reach["stop"][k], reach["continuous"][k]
        print(
            f"| {k} | {ts:.2f} | {tc:.2f} | {b[0]:.2f} / {b[1]:.2f} | {'yes' if b[1] - max(0.0, b[0] - b[1]) > ts else 'no'} |",
            flush=True,
        )


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__.split("\n\n")[1])
    main(sys.argv[1], int(sys.argv[2]))
