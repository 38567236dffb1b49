"""Write the committed seed corpus of the harnesses (tests/fuzz/corpus/<harness>/): a few hand-made
inputs per example vehicle that exercise every operation of the harness's decoder (see the harness
sources for the byte layout), beside the findings kept as regressions (<vehicle>-finding-<what>, left
alone).  Deterministic; run again after changing a decoder:

    python3 tests/fuzz/make_seeds.py
"""

from __future__ import annotations

import hashlib
import struct
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
VEHICLES = sorted(p.stem for p in (ROOT / "vehicles").glob("*.yaml"))
N_WHEELS = {"asym3": 5, "car4": 4, "corner6": 6, "diff2": 2, "rocky8": 6, "skid6": 6}
SPECIAL_NAN, SPECIAL_INF = b"\x02" + struct.pack(">I", 1), b"\x02" + struct.pack(">I", 2)
RUNAWAY = b"\x01" + struct.pack(">I", 21)  # fz_real's special[21]: a speed reading of 1e30 m/s


def real(x: float) -> bytes:
    """fz_real's encoding of x: small values (|x| <= 10) to 3e-4, integers exactly, big ones to 5e-4."""
    if float(x).is_integer() and -128 <= x <= 127:
        return b"\x07" + struct.pack(">I", int(x) & 0xFF)
    if abs(x) <= 10:
        return b"\x03" + struct.pack(">I", round((x / 10 + 1) * 32768) & 0xFFFF)
    return b"\x06" + struct.pack(">i", max(-(2**31), min(2**31 - 1, round(x / 1e6 * 2**31))))


def kinematics(n: int) -> list:
    calls = [
        (0, 0, (2.0, 0.5, 0)),
        (1, 2, (1.0, 0, 0)),
        (2, 0, (1.0, 0.5, 0)),
        (3, 2, (3.0, 1.0, 0)),
        (4, 0, (2.0, 1.0, 0.5)),
        (5, 2, (2.0, 1.0, 0.0)),
        (6, 0, (0.3, 0.2, 0)),
        (7, 0, (1.0, 0, 0.2)),
        (8, 0, (1.0, 0.5, 0.3)),
    ]
    out = [b"".join(bytes([op, pk]) + b"".join(real(x) for x in args) for op, pk, args in calls)]
    fwd = bytes([9, 0]) + real(0.1) + real(0.1) + real(0.2) + b"".join(real(0.1) for _ in range(2 * n - 3))
    odo = (
        bytes([10, 0])
        + real(0.0)
        + real(0.0)
        + real(0.2)
        + b"".join(real(0.2) for _ in range(2 * n - 3))
        + real(0.1)
        + b"\x01"
    )
    out.append(fwd + odo)
    out.append(
        bytes([0, 1])
        + real(1.0)
        + real(0.3)
        + real(0)
        + b"".join(real(0.5) for _ in range(n))
        + bytes([3, 0])
        + real(-1e6)
        + real(1e-3)
        + real(0)
        + bytes([5, 0])
        + real(0)
        + real(3)
        + SPECIAL_NAN
    )
    return out


def plan2arc(n: int) -> list:
    goals = [(4.0, 1.0, 0.0), (2.0, 1.0, 0.5), (-3.0, 2.0, -1.0), (0.0, 0.0, 3.0), (1e5, -2e5, 2.0)]
    body = b"".join(real(x) + real(y) + real(h) for x, y, h in goals)
    own = bytes([1, 1, 80, 120, 1, 1, 13])  # decoded S: two intervals' breakpoints, open ends, x_ref 0.3
    return [b"\x00" + body, own + body]


def runtime(n: int) -> list:
    def tick(k=0, times=1):
        return bytes([0, k]) * times

    start = struct.pack(">I", 4294000000)  # just before the clock wraps
    move = bytes([7, 3]) + real(2.0) + real(1.0) + real(0) + b"\x01"
    arc = bytes([7, 0]) + real(1.0) + real(0.3) + real(0) + b"\x01"
    vel = bytes([10]) + real(0.3) + real(0.1) + real(0)
    stop, clear = bytes([11]), bytes([12, 1])
    fb = lambda wheel, k, extra=b"": bytes([13, wheel, k]) + extra  # noqa: E731
    tamper = bytes([9]) + struct.pack(">I", 8) + bytes([4, 0xFF, 0xFF, 0x7F, 0x7F])
    return [
        start + move + tick(0, 200),  # a move driven to the end
        start + arc + tick(0, 30) + stop + tick(0, 80) + arc + tick(0, 60),  # stopped mid-way, driven again
        start + vel + tick(0, 50) + tick(8) + tick(0, 20),  # velocity, then the watchdog after 30 s
        start + vel + tick(0, 10) + fb(0, 8) + tick(0, 5) + clear + fb(0, 11) + clear + tick(0, 20),  # a fault
        start + arc + fb(1 % n, 2) + tick(0, 10) + fb(0, 1, b"\x01") + stop + tick(0, 40),  # NaN, out-of-limit angle
        start + arc + fb(0, 6) + fb(0, 7, RUNAWAY) + tick(0, 30) + stop + tick(7, 5),  # stuck drive, runaway
        start + arc + tick(9) + tick(11) + tick(12) + tick(13) + tick(4, 3) + tick(10) + tick(0, 30),  # time abuse
        start + arc + tick(0, 5) + tamper + tick(0, 30) + move + tamper + tick(0, 100),  # tampered sequences
    ]


MAKERS = {"kinematics": kinematics, "plan2arc": plan2arc, "runtime": runtime}


def main() -> None:
    for harness, make in MAKERS.items():
        folder = HERE / "corpus" / harness
        folder.mkdir(parents=True, exist_ok=True)
        for old in folder.iterdir():  # findings kept as regressions (<vehicle>-finding-<what>) stay
            if "-finding-" not in old.name:
                old.unlink()
        for vi, name in enumerate(VEHICLES):
            for seed in make(N_WHEELS[name]):
                data = bytes([vi]) + seed
                (folder / f"{name}-{hashlib.sha1(data).hexdigest()[:12]}").write_bytes(data)
        print(folder.relative_to(ROOT), len(list(folder.iterdir())))


if __name__ == "__main__":
    main()
