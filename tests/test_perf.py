"""bench/perf.py (issue 13's table on the emulated Cortex-M4F) in its quick mode, on a vehicle that is not in
the repository: the plain hand-written baseline computes the same steer angles and speeds as the generated code
on every command of the four sets (prev_steer NULL with and without flips, near the target, random), and every
figure of the table is measured."""

import re
import subprocess
import sys

from conftest import ROOT, need

sys.path.insert(0, str(ROOT / "targets"))
import m4image  # noqa: E402

ROVER = """\
name: perfrover
wheel_diameter: 0.25
axles:
  - x: 0.6
    steered: true
    wheels: [{y: 0.42}, {y: -0.38}]
  - x: 0.05
    steered: false
    wheels: [{y: 0.45}, {y: -0.45}]
  - x: -0.5
    steered: true
    wheels: [{y: 0.4}, {y: -0.4}]
limits:
  steer: [-1.2, 1.3]
  steer_rate: 1.0
  wheel_speed: 0.8
  wheel_accel: 1.0
"""


def test_perf_quick(tmp_path):
    missing = m4image.missing_tools()
    need(f"{', '.join(missing)} not installed" if missing else None, "Cortex-M4F toolchain and QEMU")
    (tmp_path / "perfrover.yaml").write_text(ROVER)
    r = subprocess.run(
        [
            sys.executable,
            str(ROOT / "bench" / "perf.py"),
            "--quick",
            str(tmp_path / "perfrover.yaml"),
            "--out",
            str(tmp_path / "perf.md"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    text = (tmp_path / "perf.md").read_text()
    assert "DIFFERS" not in text, text
    rows = [ln for ln in text.splitlines() if ln.startswith("| perfrover | prev")]
    assert len(rows) == 4, text  # every command set has commands on this vehicle
    for ln in rows:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        wl, plain = (float(c.replace(",", "")) for c in cells[3:5])
        assert 100 < plain < 5000 and 100 < wl < 5000, ln  # 4 steered wheels: atan2f + sqrtf each
    row = next(ln for ln in text.splitlines() if ln.startswith("| perfrover | 6 |"))
    worst, median = (float(c.strip().replace(",", "")) for c in row.strip("|").split("|")[2:4])
    assert worst >= median > 1000, row
    assert re.search(r"flash, kinematics \+ planner \+ runtime, 6 wheels, `-Os` \| \d+\.\d KiB", text), text
    # rt_step in every state: the session reaches all seven on a partially steered vehicle, each step timed
    row = next(ln for ln in text.splitlines() if ln.startswith("| perfrover | ") and "(" in ln)
    cells = [c.strip() for c in row.strip("|").split("|")][1:]
    assert len(cells) == 7 and all(c != "-" for c in cells), row
    for c in cells:
        most, mean = (float(x.replace(",", "")) for x in re.fullmatch(r"([\d,]+) \(([\d,]+)\)", c).groups())
        assert most >= mean > 200, row  # reading 6 wheels and the odometry fit, at the least
    assert "`rt_step`, the most of one step in any state, 6 wheels" in text, text
