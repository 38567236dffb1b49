"""Every compile-time option of the C, listed in the commented block at the top of csrc/wl_common.h, built
with the strict flags and tested: the library and a vehicle with tests/c/test_api.c, and the planner's own
C test (tests/c/test_plan2arc.c, which checks the work bounds in a WL_P2A_STATS build).  The configuration
macros that leave code out (WL_NO_TWO_ARC, WL_NO_POSITION; issue 23 point 2) are built with tests/c/test_config.c
on every example vehicle instead: what they keep behaves bit for bit as in the full build, what they leave out
is neither declared nor defined."""

import json
import os
import re
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, VEHICLES
from wlgen.codegen import cbuild

CSRC = ROOT / "csrc"
GENERATED = ROOT / "generated"
CC = "gcc" if shutil.which("gcc") else "clang"


def _endpoints(name):
    hdr = (GENERATED / name / f"{name}.h").read_text()
    return int(re.search(rf"#define {name.upper()}_P2A_N_ENDPOINTS (\d+)", hdr).group(1))


CAP = max(_endpoints(n) for n in VEHICLES)
#: option -> the defines of its build (each option alone, beside the default build).
CONFIGS = {
    "default": [],
    "WL_DOUBLE": ["-DWL_DOUBLE"],
    "WL_P2A_ENDPOINT_CAP": [f"-DWL_P2A_ENDPOINT_CAP={CAP}"],
    "WL_P2A_STATS": ["-DWL_P2A_STATS"],
    "WL_SOFT_SQRT": ["-DWL_SOFT_SQRT"],
    "WL_NO_TWO_ARC": ["-DWL_NO_TWO_ARC"],
    "WL_NO_POSITION": ["-DWL_NO_POSITION"],
    "WL_NO_OWN_RANGES": ["-DWL_NO_OWN_RANGES"],
    "WL_NO_STEER_OFFSETS": ["-DWL_NO_STEER_OFFSETS"],
}
#: The wheel-module macros: what a firmware whose vehicles have no per-wheel steer range and no offset defines.
PLAIN_WHEELS = ["-DWL_NO_OWN_RANGES", "-DWL_NO_STEER_OFFSETS"]
#: The configurations of the feature macros (issue 23 point 2): name -> defines.
FEATURES = {
    "everything": [],
    "no 2-arc": ["-DWL_NO_TWO_ARC"],
    "velocity only": ["-DWL_NO_POSITION"],
    "plain wheels": PLAIN_WHEELS,
    "velocity only, plain wheels": ["-DWL_NO_POSITION", *PLAIN_WHEELS],
}
#: What each configuration leaves out: library symbols, and vehicle symbols (<name>_ + suffix).
LEFT_OUT_LIB = {
    "everything": set(),
    "no 2-arc": {"wl_plan2arc", "wl_two_arc"},
    "velocity only": {"wl_plan2arc", "wl_two_arc", "wl_arc", "wl_crab", "wl_move", "wl_move_pose", "wl_rt_position"},
    "plain wheels": set(),  # in the objects still (unreferenced): the linker drops them (test_plain_wheels_...)
}
LEFT_OUT_LIB["velocity only, plain wheels"] = LEFT_OUT_LIB["velocity only"]
POSITION_MOVES = ("arc", "turn", "crab", "move", "move_pose", "two_arc", "rt_position")


def _block_options():
    text = (CSRC / "wl_common.h").read_text()
    block = text[: text.index("#ifndef WL_COMMON_H")]
    return set(re.findall(r"^ \*   (WL_\w+)\s", block, flags=re.M))


def test_every_option_is_in_the_block_and_built_here():
    """The block names every macro the C tests with #ifdef/#ifndef/defined() that the C does not define itself
    (include guards and the compiler's own aside), and this file builds each."""
    tested, defined = set(), set()
    for p in [*CSRC.glob("*.[ch]"), *(ROOT / "templates").glob("*.jinja")]:
        text = p.read_text()
        tested |= set(re.findall(r"#\s*if(?:n?def)?\s+(?:!?\s*defined\s*\(?\s*)?(WL_\w+)", text))
        tested |= set(re.findall(r"defined\s*\(\s*(WL_\w+)\s*\)", text))
        defined |= set(re.findall(r"#\s*define\s+(WL_\w+)", text))
    # WL_P2A_ENDPOINT_CAP has a default, WL_NO_TWO_ARC follows from WL_NO_POSITION: both defined by the C too
    options = {m for m in tested if not m.endswith("_H")} - (defined - {"WL_P2A_ENDPOINT_CAP", "WL_NO_TWO_ARC"})
    assert options == _block_options() == set(CONFIGS) - {"default"}, (options, _block_options())


@pytest.mark.parametrize("option", sorted(CONFIGS))
def test_option_builds_strictly_and_passes(option, tmp_path):
    flags = [*cbuild.STRICT, *CONFIGS[option]]
    src = GENERATED / "rocky8"
    for c_file in cbuild.sources(src):  # the library and the vehicle as firmware builds them
        r = subprocess.run(
            [CC, *flags, "-O2", *cbuild.includes(src), "-c", str(c_file), "-o", str(tmp_path / (c_file.stem + ".o"))],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, (c_file.name, r.stderr)
    if option in ("WL_NO_TWO_ARC", "WL_NO_POSITION"):
        return  # test_api.c and test_plan2arc.c call what these leave out: test_config.c below tests them
    exe = tmp_path / "api"
    r = subprocess.run(
        [
            CC,
            *[f for f in flags if f != "-Wmissing-prototypes"],
            "-O1",
            "-DVEH=rocky8",
            "-DVEH_U=ROCKY8",
            *cbuild.includes(src),
            f"-I{ROOT / 'targets'}",
            *map(str, cbuild.sources(src)),
            str(ROOT / "tests" / "c" / "test_api.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stdout + r.stderr
    exe = tmp_path / "p2a"
    r = subprocess.run(
        [
            CC,
            "-std=c99",
            "-O1",
            *CONFIGS[option],
            f"-I{CSRC}",
            str(ROOT / "tests" / "c" / "test_plan2arc.c"),
            *map(str, sorted(CSRC.glob("*.c"))),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    r = subprocess.run(
        [str(exe), "0.0", "2000", "-inf", "-2.0", "2.0", "inf"], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0 and r.stdout.startswith("ok"), r.stdout + r.stderr


def test_a_vehicle_over_the_endpoint_cap_does_not_build(tmp_path):
    """WL_P2A_ENDPOINT_CAP below a vehicle's endpoint count stops its build (#error in the vehicle header)."""
    name = max(VEHICLES, key=_endpoints)
    src = GENERATED / name
    r = subprocess.run(
        [
            CC,
            *cbuild.STRICT,
            f"-DWL_P2A_ENDPOINT_CAP={_endpoints(name) - 1}",
            *cbuild.includes(src),
            "-c",
            str(src / f"{name}.c"),
            "-o",
            str(tmp_path / "x.o"),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode != 0 and "#error" in r.stderr, r.stderr


def _vehicle_kind(name):
    hdr = (GENERATED / name / f"{name}.h").read_text()
    return re.search(rf"#define {name.upper()}_KIND (\w+)", hdr).group(1)


def _left_out(name, feature):
    """The vehicle's public functions the configuration leaves out."""
    if feature == "everything":
        return set()
    if feature.startswith("velocity only"):
        return {f"{name}_{s}" for s in POSITION_MOVES}
    if feature == "plain wheels":
        return set()
    out = {f"{name}_two_arc"}
    if _vehicle_kind(name) != "WL_FULLY_STEERED":
        out.add(f"{name}_move_pose")  # there it is the 2-arc
    return out


def _build_config(name, flags, exe, cc=CC):
    """tests/c/test_config.c linked with the library and vehicle name (the strict set, then flags) into exe."""
    src = GENERATED / name
    r = subprocess.run(
        [
            cc,
            *[f for f in cbuild.STRICT if f != "-Wmissing-prototypes"],
            *flags,
            f"-DVEH={name}",
            f"-DVEH_U={name.upper()}",
            *cbuild.includes(src),
            f"-I{ROOT / 'targets'}",
            *map(str, cbuild.sources(src)),
            str(ROOT / "tests" / "c" / "test_config.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr


def _run_config(name, feature, tmp_path, cc=CC):
    exe = tmp_path / f"config_{name}_{feature.replace(' ', '_')}"
    extra = ["-DTEST_FULLY_STEERED"] if _vehicle_kind(name) == "WL_FULLY_STEERED" else []
    san = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all"] if cc == "gcc" else []
    _build_config(name, ["-O1", *san, *FEATURES[feature], *extra], exe, cc)
    r = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.rstrip().endswith("ok"), r.stdout[-3000:] + r.stderr[-2000:]
    parts, cur = {}, None
    for line in r.stdout.splitlines()[:-1]:
        if line.startswith("part "):
            cur = line.split()[1]
            parts[cur] = []
        else:
            parts[cur].append(line)
    return parts


@pytest.mark.parametrize("name", VEHICLES)
def test_each_configuration_keeps_what_it_keeps_bit_for_bit(name, tmp_path):
    """tests/c/test_config.c in every configuration (strict flags, ASan and UBSan): its velocity session (the
    kinematics' results and every HAL call of the runtime, %a) is the same in all three, and each position
    move it drives is the same where the configuration has it; velocity-only has none."""
    runs = {f: _run_config(name, f, tmp_path) for f in FEATURES}
    full = runs["everything"]
    assert len(full["velocity"]) > 30 and any(ln.startswith("hal drive_at") for ln in full["velocity"])
    assert {"move", "arc", "turn", "two_arc", "move_pose"} <= set(full), sorted(full)
    for feature, parts in runs.items():
        assert parts["velocity"] == full["velocity"], feature
        for move, lines in parts.items():
            assert lines == full[move], (feature, move)
    assert set(runs["velocity only"]) == set(runs["velocity only, plain wheels"]) == {"velocity"}
    assert set(runs["plain wheels"]) == set(full)
    assert "two_arc" not in runs["no 2-arc"]
    assert ("move_pose" in runs["no 2-arc"]) == (_vehicle_kind(name) == "WL_FULLY_STEERED")


@pytest.mark.parametrize("feature", sorted(FEATURES))
def test_what_a_configuration_leaves_out_is_not_there(feature, tmp_path):
    """nm on the objects of every example vehicle: the left-out functions are neither defined nor called
    (the library's and the vehicle's), every other public function is defined; and a firmware that calls a
    left-out function does not build (it is not declared: -Werror=implicit-function-declaration)."""
    nm = shutil.which("nm")
    if nm is None:
        pytest.skip("nm not installed")
    for name in VEHICLES:
        src = GENERATED / name
        defined, undefined = set(), set()
        for c_file in cbuild.sources(src):
            obj = tmp_path / f"{name}_{c_file.stem}.o"
            r = subprocess.run(
                [
                    CC,
                    *cbuild.STRICT,
                    "-O2",
                    *FEATURES[feature],
                    *cbuild.includes(src),
                    "-c",
                    str(c_file),
                    "-o",
                    str(obj),
                ],
                capture_output=True,
                text=True,
            )
            assert r.returncode == 0, (name, c_file.name, r.stderr)
            for line in subprocess.run([nm, str(obj)], capture_output=True, text=True, check=True).stdout.splitlines():
                parts = line.split()
                (undefined if parts[-2] == "U" else defined).add(parts[-1]) if len(parts) >= 2 else None
        gone = LEFT_OUT_LIB[feature] | _left_out(name, feature)
        assert not gone & (defined | undefined), (name, feature, sorted(gone & (defined | undefined)))
        kept = {f"{name}_{s}" for s in (*POSITION_MOVES, "velocity", "twist", "wheels_to_twist", "odometry_step")}
        kept |= {"wl_rt_step", "wl_rt_velocity", "wl_velocity_saturate", "wl_odometry_step"}
        assert kept - gone <= defined, (name, feature, sorted(kept - gone - defined))
        for fn in sorted(_left_out(name, feature)):
            call = tmp_path / f"call_{fn}.c"
            args = "&rt, NULL, 0u" if fn.endswith("rt_position") else "0, 0, 0, NULL, NULL"
            call.write_text(
                f'#include "{name}_runtime.h"\n'
                f"int firmware(void);\nint firmware(void)\n{{\n    {name}_runtime_t rt;\n"
                f"    return (int){fn}({args});\n}}\n"
            )
            r = subprocess.run(
                [CC, *cbuild.STRICT, *FEATURES[feature], *cbuild.includes(src), "-c", str(call), "-o", os.devnull],
                capture_output=True,
                text=True,
            )
            assert r.returncode != 0 and "implicit declaration" in r.stderr, (fn, r.stderr[-500:])


#: Library functions only a vehicle with offsets runs, which the compiler keeps out of line (extern, or
#: WL_NOINLINE): a linked image of a vehicle without offsets built with WL_NO_STEER_OFFSETS holds none of them.
#: (The per-wheel ranges' code is inlined into the functions that read them: WL_NO_OWN_RANGES shrinks those.)
OFFSET_CODE = {"wl_fit_offsets", "wl_steer_rolls", "wl_roll_begin", "wl_roll_follow", "wl_roll_speeds"}


def _linked_symbols(name, defines, tmp_path, tag):
    """The functions (name -> bytes) of test_config.c's image for vehicle name, linked with --gc-sections."""
    exe = tmp_path / f"linked_{name}_{tag}"
    _build_config(name, ["-O2", "-ffunction-sections", "-fdata-sections", "-Wl,--gc-sections", *defines], exe)
    out = subprocess.run(["nm", "-S", "-t", "d", str(exe)], capture_output=True, text=True, check=True).stdout
    code = {}  # function -> bytes
    for ln in out.splitlines():
        parts = ln.split()
        if len(parts) == 4 and parts[2] in "Tt":
            code[parts[3].split(".")[0]] = code.get(parts[3].split(".")[0], 0) + int(parts[1])
    return code


@pytest.mark.parametrize("name", ["rocky8", "corner6"])
def test_plain_wheels_leave_the_wheel_module_code_out_of_the_image(name, tmp_path):
    """Linked with --gc-sections, a firmware of an example vehicle (test_config.c: every public function)
    holds the offset code without the macros (the descriptor chooses it at run time) and none of it with
    WL_NO_STEER_OFFSETS; WL_NO_OWN_RANGES shrinks the functions that read the per-wheel ranges and grows none;
    both together are smaller than either."""
    if shutil.which("nm") is None:
        pytest.skip("nm not installed")
    full = _linked_symbols(name, [], tmp_path, "full")
    assert OFFSET_CODE <= set(full), sorted(OFFSET_CODE - set(full))
    no_offsets = _linked_symbols(name, ["-DWL_NO_STEER_OFFSETS"], tmp_path, "o")
    assert not OFFSET_CODE & set(no_offsets) and sum(no_offsets.values()) < sum(full.values())
    no_ranges = _linked_symbols(name, ["-DWL_NO_OWN_RANGES"], tmp_path, "r")
    smaller = {f for f in full if no_ranges.get(f, 0) < full[f]}
    assert {"wl_rt_position", "wl_steer_phase"} <= smaller, sorted(smaller)
    assert all(no_ranges.get(f, 0) <= n for f, n in full.items())
    plain = _linked_symbols(name, PLAIN_WHEELS, tmp_path, "p")
    assert sum(plain.values()) < min(sum(no_offsets.values()), sum(no_ranges.values()))


WHEEL_MODULES = """name: {name}
wheel_diameter: 0.3
axles:
  - x: 0.5
    steered: true
    wheels: [{{y: 0.4{lf}}}, {{y: -0.4}}]
  - x: -0.5
    steered: true
    wheels: [{{y: 0.4}}, {{y: -0.4}}]
limits:
  steer: [-2.0, 2.0]
"""


@pytest.mark.parametrize(
    "lf, macro",
    [(", steer: [-1.5, 2.5]", "WL_NO_OWN_RANGES"), (", steer_offset: 0.04", "WL_NO_STEER_OFFSETS")],
)
def test_a_vehicle_that_needs_the_wheel_module_code_refuses_its_macro(lf, macro, tmp_path):
    """A vehicle whose wheels have their own range (or an offset) does not compile with the macro that leaves
    that code out (#error naming it), compiles without it, and leave_out_macros does not offer the macro."""
    from wlgen.codegen.emit_c import leave_out_macros
    from wlgen.frontend.model import parse_vehicle

    text = WHEEL_MODULES.format(name="wm4", lf=lf)
    (tmp_path / "wm4.yaml").write_text(text)
    plain = parse_vehicle(WHEEL_MODULES.format(name="pl4", lf=""), "pl4.yaml")
    v = parse_vehicle(text, "wm4.yaml")
    assert leave_out_macros([plain]) == ("WL_NO_OWN_RANGES", "WL_NO_STEER_OFFSETS")
    assert macro not in leave_out_macros([v]) and macro not in leave_out_macros([plain, v])
    assert len(leave_out_macros([plain, v])) == 1
    r = subprocess.run(
        [sys.executable, "-m", "wlgen", "generate", str(tmp_path / "wm4.yaml"), "-o", str(tmp_path / "gen")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    src = tmp_path / "gen" / "wm4"
    for defines, ok in (([], True), ([f"-D{macro}"], False)):
        for c_file in cbuild.sources(src):
            r = subprocess.run(
                [CC, *cbuild.STRICT, *defines, *cbuild.includes(src), "-c", str(c_file), "-o", os.devnull],
                capture_output=True,
                text=True,
            )
            if ok:
                assert r.returncode == 0, (c_file.name, r.stderr)
            elif c_file.parent == src:  # the vehicle's files include its header
                assert r.returncode != 0 and "#error" in r.stderr and macro in r.stderr, (c_file.name, r.stderr)
    # PlatformIO's manifest of the folder defines what its vehicles allow, also those a run leaves alone
    manifest = json.loads((tmp_path / "gen" / "library.json").read_text())
    assert [f for f in manifest["build"]["flags"] if f.startswith("-D")] == [f"-D{m}" for m in leave_out_macros([v])]
    (tmp_path / "pl4.yaml").write_text(WHEEL_MODULES.format(name="pl4", lf=""))
    r = subprocess.run(
        [sys.executable, "-m", "wlgen", "generate", str(tmp_path / "pl4.yaml"), "-o", str(tmp_path / "gen")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    manifest = json.loads((tmp_path / "gen" / "library.json").read_text())
    assert "-Iwm4" in manifest["build"]["flags"] and "-Ipl4" in manifest["build"]["flags"], manifest
    both = [f"-D{m}" for m in leave_out_macros([plain, v])]
    assert [f for f in manifest["build"]["flags"] if f.startswith("-D")] == both, manifest
