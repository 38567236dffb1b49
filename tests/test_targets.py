"""The generated C on firmware targets: strict cross-builds for Cortex-M4F, Cortex-M0+ and RV32IMAC
(-Os and -O2), object checks, `wlgen size`, and the cross-check run on an emulated Cortex-M4F
(QEMU mps2-an386) against the host C (float) and the Python backend.

CI installs the toolchains (.ci/run); a missing one skips its tests on a
developer machine, and fails them under CI=true.
"""

import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, VEHICLES, backend, need, random_commands, vehicle

sys.path.insert(0, str(ROOT / "targets"))
import m4image  # noqa: E402
from wlgen.tools import size, toolchains

GENERATED = ROOT / "generated"
TOL = 1e-4
ICR_LIMIT = 20.0  # float inputs: ICRs farther than this amplify input rounding (as in test_crosscheck)


def require(tools_missing: list, what: str):
    if not tools_missing:
        return
    msg = f"{what}: not installed: {', '.join(tools_missing)} (.ci/run installs it)"
    if os.environ.get("CI"):
        pytest.fail(msg + "; CI must run this test")
    pytest.skip(msg)


def require_target(t):
    """The probe `wlgen size` decides by (toolchains.probe: compiles and links a file that includes <math.h>)."""
    need(toolchains.probe(t), f"{t.title} toolchain")


# ---------------------------------------------------------------- cross builds and object checks
@pytest.mark.parametrize("opt", toolchains.OPTS)
@pytest.mark.parametrize("target", sorted(toolchains.TARGETS))
def test_cross_build_strict_and_objects_clean(target, opt, tmp_path):
    """Every .c of every generated folder: -Werror with the strict set; imports only float libm; no .data/.bss."""
    t = toolchains.TARGETS[target]
    require_target(t)
    problems, mem = [], set()
    for name in VEHICLES:
        objs = size.compile_folder(GENERATED / name, t, opt, tmp_path / name, callgraph=False)
        assert {o.src.name for o in objs} >= {f"{name}.c"}
        problems += [f"{name}: {p}" for p in size.check_objects(objs, t)]
        mem |= set(size.imports(objs, t)) & size.MEM_BUILTINS
        pub = size.public_functions(objs, t)
        own = size.public_functions([o for o in objs if not size.is_shared(o.part)], t)
        assert all(p.startswith(name + "_") for p in own), (name, own)  # the vehicle's files: its prefix
        assert all(p.startswith("wl_") for p in set(pub) - set(own)), (name, pub)  # the library's: wl_
        assert {f"{name}_{s}" for s in size.PUBLIC_SUFFIXES} <= set(pub), name
    assert not problems, "\n".join(problems)
    # memset/memcpy come from the compiler (zeroing loops, struct copies): every firmware libc has them.
    assert mem <= size.MEM_BUILTINS


@pytest.mark.parametrize("feature", ["-DWL_NO_TWO_ARC", "-DWL_NO_POSITION", "-DWL_NO_OWN_RANGES -DWL_NO_STEER_OFFSETS"])
@pytest.mark.parametrize("opt", toolchains.OPTS)
@pytest.mark.parametrize("target", sorted(toolchains.TARGETS))
def test_cross_build_strict_in_each_configuration(target, opt, feature, tmp_path):
    """The configurations that leave code out (wl_common.h, issue 23 point 2), as the full build above: every
    .c of every generated folder with -Werror and the strict set, the same object checks, and nothing left of
    what they leave out (tests/test_c_options.py runs them on the host)."""
    t = toolchains.TARGETS[target]
    require_target(t)
    problems = []
    gone = {"wl_plan2arc", "wl_two_arc"} if "TWO_ARC" in feature or "POSITION" in feature else set()
    gone |= {"wl_rt_position", "wl_arc", "wl_move"} if "POSITION" in feature else set()
    for name in VEHICLES:
        objs = size.compile_folder(GENERATED / name, t, opt, tmp_path / name, extra=feature.split(), callgraph=False)
        problems += [f"{name}: {p}" for p in size.check_objects(objs, t)]
        pub = set(size.public_functions(objs, t))
        assert not pub & (gone | ({f"{name}_two_arc"} if gone else set())), (name, sorted(pub & gone))
        assert {f"{name}_velocity", f"{name}_rt_step", "wl_rt_velocity"} <= pub, name
    assert not problems, "\n".join(problems)


def test_object_check_is_not_vacuous(tmp_path):
    """The checker itself: a double libm call, a double helper and writable data are all caught."""
    t = next((t for t in toolchains.TARGETS.values() if t.available() and not t.hard_float), None)
    require([] if t else ["a soft-float cross compiler"], "Cortex-M0+ or RV32 toolchain")
    folder = tmp_path / "bad"
    folder.mkdir()
    (folder / "bad.h").write_text("double bad_f(double x);\nfloat bad_g(float x);\n")
    (folder / "bad.c").write_text(
        '#include <math.h>\n#include "bad.h"\nstatic int counter;\n'
        "double bad_f(double x) { counter++; return sin(x) * x; }\n"
        "float bad_g(float x) { return (float)((double)x * 1.5); }\n"
    )
    objs = size.compile_folder(folder, t, "-O2", tmp_path / "o", callgraph=False)
    text = "\n".join(size.check_objects(objs, t))
    assert "imports sin: double-precision libm" in text
    assert "double-precision arithmetic helper" in text
    assert "writable static data" in text


def test_wlgen_size_report(tmp_path):
    """`wlgen size` (python3 -m wlgen.tools.size): per file flash/RAM, linked libm, stack of every public function."""
    t = toolchains.TARGETS["cortex-m4f"]
    require_target(t)
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "wlgen.tools.size",
            str(GENERATED / "rocky8"),
            "vehicles/car4.yaml",
            "--target",
            "cortex-m4f",
            "--target",
            "rv32imac",
        ]
        if toolchains.TARGETS["rv32imac"].available()
        else [
            sys.executable,
            "-m",
            "wlgen.tools.size",
            str(GENERATED / "rocky8"),
            "vehicles/car4.yaml",
            "--target",
            "cortex-m4f",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    out = r.stdout
    assert re.search(r"^rocky8\s+Cortex-M4F\s+-Os\s+kinematics\s", out, re.M), out
    assert re.search(r"^car4\s+Cortex-M4F\s+-Os\s+kinematics\s", out, re.M)  # the vehicle file, generated on the fly
    assert re.search(r"^rocky8\s+Cortex-M4F\s+-Os\s+runtime\s", out, re.M)  # every .c of the folder
    assert "+ libm/libgcc (linked)" in out
    assert "Object checks (imports only single-precision libm, no .data/.bss): all passed" in out
    for fn in ("velocity", "arc", "turn", "move", "two_arc", "twist_to_wheels"):
        line = next(ln for ln in out.splitlines() if ln.startswith("rocky8") and f" rocky8_{fn} " in ln)
        depth = int(line.split()[2])
        assert 0 <= depth < 1024, line
    for line in out.splitlines():
        if "kinematics" in line:
            cols = line.split()
            assert cols[-4] == "0" and cols[-3] == "0" and cols[-1] == "0", line  # data, bss, RAM


# ---------------------------------------------------------------- the cross-check on the emulated Cortex-M4F
def crosscheck_commands(name):
    """A fixed list per vehicle: random moves of every kind it supports, singular cases, previous steers, errors."""
    from wlgen.frontend.model import FULLY

    v = vehicle(name)
    rng = np.random.default_rng(5000 + sum(map(ord, name)))
    cmds = random_commands(v, rng, 27, bound=5.0)
    cmds += [
        {"cmd": "velocity", "v": 0.4, "w": 0.0},
        {"cmd": "velocity", "v": 0.0, "w": 0.5},
        {"cmd": "velocity", "v": 0.0, "w": 0.0},
        {"cmd": "arc", "length": 2.0, "heading": 0.0},
        {"cmd": "arc", "length": -1.0, "heading": 0.0},
        {"cmd": "turn", "heading": math.pi},
        {"cmd": "turn", "heading": -2.0},
        {"cmd": "move", "x": 3.0, "y": 0.0},
        {"cmd": "move", "x": -1.0, "y": 2.0},
        {"cmd": "move", "x": 1.0, "y": 1.0, "heading": 0.5},
        {"cmd": "two_arc", "x": 2.0, "y": 1.0, "heading": 0.3},
        {"cmd": "two_arc", "x": -1.5, "y": 0.5, "heading": -1.0},
        {"cmd": "crab", "x": 1.0, "y": -0.5},
        {"cmd": "arc", "length": 2e6, "heading": 0.0},  # over WL_INPUT_MAX: refused, outputs zeroed
        {"cmd": "velocity", "v": 1.0, "w": 3e6},
    ]
    if v.kind == FULLY:
        cmds += [{"cmd": "velocity", "v": 0.3, "w": 0.0, "crab": 1.2}, {"cmd": "crab", "x": 0.0, "y": 2.0}]
    lo, hi = v.limits.steer
    steered = [w.steered for w in v.wheels]
    for i in range(0, len(cmds), 4):  # every 4th command starts from random previous steer angles
        cmds[i] = dict(cmds[i], prev=[float(rng.uniform(lo, hi)) if s else 0.0 for s in steered])
    return [m4image.rounded(c) for c in cmds]


def flatten(res):
    out = [res.get("cost", 0.0)]  # the 2-arc cost (absent: 0, as the C struct has it)
    for key in ("steer", "speed", "pose"):
        out += res.get(key, [])
    if "scale" in res:
        out.append(res["scale"])
    for seg in res.get("segments", []):
        out += seg["steer"] + seg["drive"] + seg["twist"] + [seg["length"], seg["heading"]]
        if seg["icr"] is not None and math.hypot(*seg["icr"]) < ICR_LIMIT:
            out += seg["icr"]
    return np.array(out)


def shape(res):
    if not res["ok"]:
        return ("error", res["error"])
    return (
        "ok",
        tuple(s["mode"] for s in res.get("segments", [])),
        len(res.get("segments", [])),
        len(res.get("steer", [])),
        tuple(s["icr"] is None for s in res.get("segments", [])),
    )


@pytest.mark.parametrize("name", VEHICLES)
def test_cortex_m4f_matches_host_c_and_python(name, tmp_path):
    require(m4image.missing_tools(), "Cortex-M4F image (arm-none-eabi-gcc, newlib, qemu-system-arm)")
    v = vehicle(name)
    cmds = crosscheck_commands(name)
    elf = m4image.build_image(
        GENERATED / name,
        ROOT / "targets" / "crosscheck_main.c",
        tmp_path,
        headers={"commands.h": m4image.command_table(cmds, v.n)},
        defines=m4image.vehicle_defines(name),
    )
    target, stack = m4image.parse_crosscheck(m4image.run_qemu(elf, timeout=120), v.n)
    assert len(target) == len(cmds)
    host_c = [m4image.host_result(backend(name, "c-float"), c) for c in cmds]
    py = [m4image.host_result(backend(name, "python"), c) for c in cmds]
    worst = {"host C": 0.0, "Python": 0.0}
    bad = []
    for i, (c, t) in enumerate(zip(cmds, target)):
        if not t["ok"]:
            assert t["zeroed"], (i, c, t)  # a refused command leaves nothing for a motor
        for label, ref in (("host C", host_c[i]), ("Python", py[i])):
            if shape(t) != shape(ref):
                bad.append((i, label, c, t, ref))
                continue
            if t["ok"]:
                d = float(np.max(np.abs(flatten(t) - flatten(ref)), initial=0.0))
                worst[label] = max(worst[label], d)
                if not d < TOL:
                    bad.append((i, label, c, d))
    ok = sum(1 for t in target if t["ok"])
    print(
        f"\n{name}: {len(cmds)} commands on the Cortex-M4F ({ok} ok), largest |M4 - host C (float)| = "
        f"{worst['host C']:.3g}, |M4 - Python| = {worst['Python']:.3g}; stack (bytes): "
        + ", ".join(f"{k} {d}" for k, d in sorted(stack.items()))
    )
    assert not bad, bad[:3]
    assert ok >= len(cmds) // 3
    assert max(stack.values()) < 2048, stack  # measured by stack painting, libm included


def parse_runtime(text):
    phases = {}
    for line in text.splitlines():
        t = line.split()
        if t and t[0] not in ("END",) and not t[0].startswith("FAULT"):
            if t[0] == "REFUSED":
                phases[f"REFUSED {t[1]}"] = (int(t[2]),)
            else:
                phases[t[0]] = (tuple(int(x) for x in t[1:5]), [m4image._f(x) for x in t[5:]])
    assert text.rstrip().endswith("END"), text[-500:]
    return phases


@pytest.mark.parametrize("name", VEHICLES)
def test_cortex_m4f_runtime_matches_host(name, tmp_path):
    """The runtime against simulated motors (targets/runtime_main.c): on the Cortex-M4F and on the host,
    the same events at the same ticks and the same pose estimates (1e-4)."""
    require(m4image.missing_tools(), "Cortex-M4F image (arm-none-eabi-gcc, newlib, qemu-system-arm)")
    if not (GENERATED / name / f"{name}_runtime.h").exists():
        pytest.fail(f"generated/{name} has no runtime")
    d = m4image.vehicle_defines(name, runtime=True)
    main_c = ROOT / "targets" / "runtime_main.c"
    on_target = parse_runtime(
        m4image.run_qemu(m4image.build_image(GENERATED / name, main_c, tmp_path / "m4", defines=d), timeout=120)
    )
    exe = m4image.build_host(GENERATED / name, main_c, tmp_path / "host", defines=d)
    on_host = parse_runtime(subprocess.run([str(exe)], capture_output=True, text=True, timeout=60, check=True).stdout)
    assert on_target.keys() == on_host.keys()
    assert {"ARC", "VELOCITY", "STOP", "WATCHDOG"} <= on_target.keys(), on_target.keys()
    worst = 0.0
    for phase, t in on_target.items():
        h = on_host[phase]
        assert t[0] == h[0], (phase, t, h)  # ticks, state, error, events
        if len(t) > 1:
            worst = max(worst, float(np.max(np.abs(np.array(t[1]) - np.array(h[1])))))
    print(
        f"\n{name}: runtime scenario, largest |M4 - host| pose/slip difference {worst:.3g}: "
        + ", ".join(f"{k} {v[0][0]} ticks" for k, v in on_target.items() if len(v) > 1)
    )
    assert worst < TOL
    assert on_target["ARC"][0][1] == 0 and on_target["ARC"][0][3] & 2, on_target["ARC"]  # IDLE, WL_EV_DONE
    assert on_target["WATCHDOG"][0][3] & 4, on_target["WATCHDOG"]  # WL_EV_TIMEOUT


# ---------------------------------------------------------------- the benchmark, smoke-run only
def test_bench_smoke(tmp_path):
    """bench/bench.py in its tiny mode: builds and runs every measurement path once on one vehicle."""
    r = subprocess.run(
        [
            sys.executable,
            str(ROOT / "bench" / "bench.py"),
            "--quick",
            "--vehicle",
            "car4",
            "--out",
            str(tmp_path / "RESULTS.md"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=240,
    )
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    text = (tmp_path / "RESULTS.md").read_text()
    assert "| car4 | velocity |" in text
    assert "hand" in text and "CasADi" in text
