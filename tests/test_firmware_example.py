"""examples/firmware built with the CMake kit for the host and for the Cortex-M4F (run on QEMU mps2-an386):
the poses it prints agree with `wlgen simulate` for the same commands.

Missing tools (cmake, the host compiler, the Arm toolchain with newlib, QEMU) skip these tests on a
developer machine and fail them under CI=true (.ci/run installs them)."""

import json
import math
import re
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, need_target, need_tools

EXAMPLE = ROOT / "examples" / "firmware"
QEMU = [
    "qemu-system-arm",
    "-M",
    "mps2-an386",
    "-cpu",
    "cortex-m4",
    "-nographic",
    "-monitor",
    "none",
    "-serial",
    "none",
    "-semihosting-config",
    "enable=on,target=native",
    "-kernel",
]

#: The example's stub motors are first-order (5 ms) inside the same rate and acceleration limits as
#: simulate's ideal ones, without encoder quantisation: the poses agree to this (m and rad), the time the
#: move completes to COMPLETION_TOL s (the first-order motors settle onto their targets a little later).
#: Measured: crude poses equal to 1e-6, odometry within 1e-4 m / 7e-5 rad, the move done 0.14 s later.
POSE_TOL = 1e-3
COMPLETION_TOL = 0.3
#: Host (glibc libm) against the Cortex-M4F (newlib libm), both float: the same computation.
TARGET_TOL = 1e-4


def cmake_build(build, *extra):
    gen = ["-G", "Ninja"] if shutil.which("ninja") else []
    r = subprocess.run(
        ["cmake", "-S", str(EXAMPLE), "-B", str(build), *gen, f"-DWLGEN_PYTHON={sys.executable}", *extra],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    r = subprocess.run(["cmake", "--build", str(build)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "warning" not in r.stdout.lower(), r.stdout


LINE = re.compile(r"^(stopped|moved) t=(\S+) crude=(\S+),(\S+),(\S+) odometry=(\S+),(\S+),(\S+)$")


def parse(text: str) -> dict:
    out = {}
    for line in text.splitlines():
        m = LINE.match(line.strip())
        if m:
            vals = [float(x) for x in m.groups()[1:]]
            out[m.group(1)] = {"t": vals[0], "crude": vals[1:4], "odometry": vals[4:7]}
    assert set(out) == {"stopped", "moved"} and text.rstrip().endswith("ok"), text
    return out


def simulate(events: list) -> dict:
    stream = "".join(json.dumps(e) + "\n" for e in events)
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "simulate", "vehicles/rocky8.yaml", "--rate", "1000"],
        input=stream,
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    lines = [json.loads(x) for x in r.stdout.splitlines()]
    assert not [x for x in lines if x["event"] == "error"], lines
    return lines[-1]


def reference() -> dict:
    """What `wlgen simulate` says for the commands main.c sends (at the same times, at 1 kHz)."""
    drive = [{"t": round(0.1 * i, 1), "cmd": "velocity", "v": 0.3, "w": 0.2} for i in range(20)]
    drive.append({"t": 2.0, "cmd": "stop"})
    stopped = simulate(drive + [{"t": 3.0, "cmd": "end"}])
    moved = simulate(drive + [{"t": 3.0, "cmd": "move", "x": 1.5, "y": 0.5, "heading": 0.5}])
    return {
        "stopped": {"t": 3.0, "crude": stopped["crude_pose"], "odometry": stopped["odometry"]},
        "moved": {"t": moved["t"], "crude": moved["crude_pose"], "odometry": moved["odometry"]},
    }


def close(a, b, tol):
    return all(abs(x - y) <= tol for x, y in zip(a, b))


def check_against_simulate(got: dict, ref: dict):
    for phase in ("stopped", "moved"):
        for est in ("crude", "odometry"):
            assert close(got[phase][est], ref[phase][est], POSE_TOL), (phase, est, got[phase][est], ref[phase][est])
    assert got["stopped"]["t"] == 3.0
    assert abs(got["moved"]["t"] - ref["moved"]["t"]) <= COMPLETION_TOL, (got["moved"]["t"], ref["moved"]["t"])
    # The move went where it was sent: 1.5 m ahead, 0.5 m left, turned 0.5 rad from the stopped pose.
    x, y, h = ref["stopped"]["crude"]
    c, s = math.cos(h), math.sin(h)
    goal = [x + c * 1.5 - s * 0.5, y + s * 1.5 + c * 0.5, h + 0.5]
    assert close(got["moved"]["crude"], goal, 1e-4), (got["moved"]["crude"], goal)


@pytest.fixture(scope="module")
def ref():
    return reference()


@pytest.fixture(scope="module")
def host_run(tmp_path_factory):
    need_tools(["cmake", "cc"], "the host build of examples/firmware")
    build = tmp_path_factory.mktemp("fw-host")
    cmake_build(build)
    r = subprocess.run([str(build / "firmware")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    return parse(r.stdout)


def test_host_firmware_prints_the_poses_simulate_computes(host_run, ref):
    check_against_simulate(host_run, ref)


def test_cortex_m4f_firmware_on_qemu_prints_the_same_poses(host_run, ref, tmp_path):
    need_tools(["cmake", "qemu-system-arm"], "the Cortex-M4F build of examples/firmware")
    need_target("cortex-m4f")
    build = tmp_path / "m4"
    # The toolchain argument exactly as docs/integration.md and the example's CMakeLists.txt write it, run
    # where they say (the checkout): a relative cmake/arm-none-eabi.cmake was not found from there.
    for doc in (ROOT / "docs" / "integration.md", EXAMPLE / "CMakeLists.txt"):
        line = next(x for x in doc.read_text().splitlines() if "cmake -S examples/firmware" in x and "TOOLCHAIN" in x)
        arg = re.search(r"-DCMAKE_TOOLCHAIN_FILE=(\S+)", line).group(1)
        toolchain = subprocess.run(["sh", "-c", f"printf %s {arg}"], cwd=ROOT, capture_output=True, text=True).stdout
        assert toolchain == str(ROOT / "cmake" / "arm-none-eabi.cmake"), (doc.name, line)
    cmake_build(build, f"-DCMAKE_TOOLCHAIN_FILE={toolchain}")
    elf = build / "firmware.elf"
    head = elf.read_bytes()[:20]
    assert head[:4] == b"\x7fELF" and head[18] == 40  # EM_ARM
    r = subprocess.run([*QEMU, str(elf)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    m4 = parse(r.stdout + r.stderr)  # semihosting writes to the host console (stderr)
    check_against_simulate(m4, ref)
    for phase in ("stopped", "moved"):
        assert m4[phase]["t"] == host_run[phase]["t"]
        for est in ("crude", "odometry"):
            assert close(m4[phase][est], host_run[phase][est], TARGET_TOL), (phase, est)
