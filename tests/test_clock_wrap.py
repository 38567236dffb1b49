"""The runtime's watchdog across the wrap of its microsecond clock (issue 22, point 12a).

tests/c/clock_wrap.c gives one velocity command and then only rt_step calls, DT apart, from now = 0 and from
starts just before 2^32 chosen so that the wrap falls between the command and its time-out (on the first step,
midway, on the steps just before the time-out, on the time-out's own step).  The time-out must come at the same
step in every run, and at the step the physics gives: the first whose elapsed time reaches command_timeout.
A clock step that took the tick crossing 2^32 for one going backwards (a direct unsigned compare in
wl_advance) delays the time-out of the runs whose wrap falls before it by one step: this test fails on it.
"""

import math
import shutil
import subprocess

import pytest

from conftest import ROOT, VEHICLES, need, vehicle
from wlgen.codegen import cbuild

HARNESS = ROOT / "targets"


def _run(name, tmp_path, cc="gcc"):
    need(None if shutil.which(cc) else f"{cc} not installed", "the clock-wrap test")
    src = ROOT / "generated" / name
    exe = tmp_path / "wrap"
    r = subprocess.run(
        [
            cc,
            *[f for f in cbuild.STRICT if f != "-Wmissing-prototypes"],
            "-O2",
            f"-DVEH={name}",
            f"-DVEH_U={name.upper()}",
            *cbuild.includes(src),
            f"-I{HARNESS}",
            *map(str, cbuild.sources(src)),
            str(ROOT / "tests" / "c" / "clock_wrap.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    out = subprocess.run([str(exe)], capture_output=True, text=True, timeout=600, check=True).stdout
    assert out.rstrip().endswith("END"), out[-500:]
    runs = {}
    for line in out.splitlines():
        t = line.split()
        if t[0] == "RUN":
            runs.setdefault(int(t[1]), []).append((int(t[2]), int(t[3])))
    return runs


@pytest.mark.parametrize("name", VEHICLES)
def test_watchdog_times_out_at_the_same_step_across_the_wrap(name, tmp_path):
    runs = _run(name, tmp_path)
    timeout_us = round(vehicle(name).control.command_timeout * 1e6)
    assert timeout_us % 1000 == 0, timeout_us  # the runtime counts whole milliseconds
    assert set(runs) == {1000, 10000, 7000, 333}
    for dt, results in runs.items():
        start0, ref = results[0]
        assert start0 == 0
        # the physics: the first step at which the time since the command reaches command_timeout
        assert ref == math.ceil(timeout_us / dt), (dt, ref)
        starts = [s for s, _ in results[1:]]
        assert all(s > 2**32 - 2 * timeout_us - 20 * dt for s in starts)  # every wrapped run starts before 2^32
        late = [(s, k) for s, k in results[1:] if k != ref]
        assert not late, f"dt {dt} us: from 0 the time-out comes at step {ref}; across the wrap {late[:4]}"
