"""The build integration kit: cmake/wlgen.cmake (wlgen_generate), cmake/arm-none-eabi.cmake and cmake/wlgen.mk
on a small project of their own: builds, PRECISION, regeneration only when needed, recompiling only what
changed, bad vehicle files reported at configure time, the cross toolchain file's flags.

Missing tools skip these tests on a developer machine and fail them under CI=true."""

import os
import re
import subprocess
import sys

import pytest

from conftest import ROOT, ROVER_MAIN, need_target, need_tools


def rover(path, diameter="0.3"):
    """car4 as a vehicle named "rover" (a file not in the repository), with a chosen wheel diameter."""
    text = (ROOT / "vehicles" / "car4.yaml").read_text()
    text = re.sub(r"^name: .*$", "name: rover", text, flags=re.M)
    text = re.sub(r"^wheel_diameter: .*$", f"wheel_diameter: {diameter}", text, flags=re.M)
    path.write_text(text)


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, **kw)


def objects(build):
    return {p.name: p.stat().st_mtime_ns for p in build.rglob("*.o")} | {
        p.name: p.stat().st_mtime_ns for p in build.rglob("*.obj")
    }


def test_wlgen_generate_builds_regenerates_and_recompiles_only_what_changed(tmp_path):
    need_tools(["cmake", "ninja", "cc"], "the CMake kit")
    src, build = tmp_path / "proj", tmp_path / "build"
    src.mkdir()
    rover(src / "rover.yaml")
    (src / "main.c").write_text(ROVER_MAIN)
    (src / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.16)\nproject(kit_test C)\n"
        f'include("{ROOT}/cmake/wlgen.cmake")\n'
        "wlgen_generate(TARGET kin VEHICLES rover.yaml OUTPUT_DIR gen PRECISION double)\n"
        "add_executable(app main.c)\ntarget_link_libraries(app PRIVATE kin)\n"
    )
    r = run(["cmake", "-S", str(src), "-B", str(build), "-G", "Ninja", f"-DWLGEN_PYTHON={sys.executable}"])
    assert r.returncode == 0, r.stdout + r.stderr
    assert not (build / "gen").exists()  # configure only lists the outputs; the build generates them
    # wlgen itself is a dependency of the generation step: its Python, templates and C library sources.
    ninja = (build / "build.ninja").read_text()
    stamp_edge = next(ln for ln in ninja.splitlines() if ln.startswith("build kin.wlgen-stamp "))
    for dep in ("wlgen/codegen/emit_c.py", "templates/vehicle.c.jinja", "csrc/wl_runtime.c", "rover.yaml"):
        assert dep in stamp_edge, (dep, stamp_edge[:300])
    r = run(["cmake", "--build", str(build)])
    assert r.returncode == 0, r.stdout + r.stderr
    out = run([str(build / "app")]).stdout
    assert out.startswith("real=8 status=0 "), out  # PRECISION double: WL_DOUBLE reaches the user's code too
    assert float(out.split("speed0=")[1]) == pytest.approx(0.5, rel=1e-9)  # straight ahead: every wheel 0.5 m/s
    assert (
        run(
            [sys.executable, "-m", "wlgen.cli", "generate", "--check", "rover.yaml", "-o", str(build / "gen")],
            cwd=src,
            env={**os.environ, "PYTHONPATH": str(ROOT)},
        ).returncode
        == 0
    )
    before = objects(build)
    assert {"wl_kinematics.c.o", "rover.c.o", "rover_runtime.c.o", "main.c.o"} <= set(before), before
    # Nothing changed: nothing to do.
    r = run(["cmake", "--build", str(build)])
    assert "no work to do" in r.stdout, r.stdout
    # The vehicle file touched, not changed: generate runs, every object stays.
    os.utime(src / "rover.yaml")
    r = run(["cmake", "--build", str(build)])
    assert r.returncode == 0 and "wlgen: generating kin" in r.stdout, r.stdout
    assert objects(build) == before
    # A real change (the wheel diameter): the vehicle's own files recompile, the wl library does not.
    rover(src / "rover.yaml", diameter="0.4")
    r = run(["cmake", "--build", str(build)])
    assert r.returncode == 0, r.stdout + r.stderr
    after = objects(build)
    changed = {n for n in after if after[n] != before[n]}
    assert {"rover.c.o", "main.c.o"} <= changed and not {n for n in changed if n.startswith("wl_")}, changed
    # A broken vehicle file: the build re-configures and stops with wlgen's one-line message.
    (src / "rover.yaml").write_text("name: rover\nwheel_diameter: -1\naxles: []\n")
    r = run(["cmake", "--build", str(build)])
    assert r.returncode != 0 and "rover.yaml:2" in r.stdout + r.stderr and "Traceback" not in r.stdout + r.stderr


def test_arm_toolchain_file_builds_the_library_for_m4f_and_m0plus(tmp_path):
    need_tools(["cmake", "ninja"], "the CMake kit")
    for name, arch in (("cortex-m4f", "v7E-M"), ("cortex-m0plus", "v6S-M")):
        t = need_target(name)
        # The toolchain file uses exactly the flags wlgen size measures with.
        text = (ROOT / "cmake" / "arm-none-eabi.cmake").read_text()
        assert f'"{" ".join(t.cflags)}"' in text, t.cflags
        src, build = tmp_path / f"p-{name}", tmp_path / f"b-{name}"
        src.mkdir()
        rover(src / "rover.yaml")
        (src / "CMakeLists.txt").write_text(
            "cmake_minimum_required(VERSION 3.16)\nproject(kit_cross C)\n"
            f'include("{ROOT}/cmake/wlgen.cmake")\nwlgen_generate(TARGET kin VEHICLES rover.yaml)\n'
            'get_target_property(libs kin INTERFACE_LINK_LIBRARIES)\nmessage(STATUS "kin links: ${libs}")\n'
        )
        r = run(
            [
                "cmake",
                "-S",
                str(src),
                "-B",
                str(build),
                "-G",
                "Ninja",
                f"-DWLGEN_PYTHON={sys.executable}",
                f"-DCMAKE_TOOLCHAIN_FILE={ROOT / 'cmake' / 'arm-none-eabi.cmake'}",
                f"-DWLGEN_ARM_CPU={name}",
            ]
        )
        assert r.returncode == 0, r.stdout + r.stderr
        assert "kin links: m" in r.stdout  # libm linked by name when cross-compiling (find_library finds nothing)
        r = run(["cmake", "--build", str(build)])
        assert r.returncode == 0, r.stdout + r.stderr
        lib = build / "libkin.a"
        attrs = run([t.tool("readelf"), "-A", str(lib)]).stdout
        assert re.search(rf"^\s*Tag_CPU_arch: {arch}$", attrs, re.M), attrs[:600]
        assert ("Tag_ABI_VFP_args: VFP registers" in attrs) == t.hard_float  # the M4F's FPU, hard-float calls
        assert ("Tag_FP_arch: VFPv4-D16" in attrs) == t.hard_float


def test_make_fragment_builds_and_rebuilds_only_what_changed(tmp_path):
    need_tools(["make", "cc"], "the Make fragment")
    rover(tmp_path / "rover.yaml")
    (tmp_path / "main.c").write_text(ROVER_MAIN)
    (tmp_path / "Makefile").write_text(
        "WLGEN_VEHICLES := rover.yaml\nWLGEN_OUTPUT_DIR := gen\nWLGEN_PRECISION := double\n"
        f"WLGEN_PYTHON := {sys.executable}\ninclude {ROOT}/cmake/wlgen.mk\nCFLAGS := -O2 -Wall -Werror\n"
        "app: main.o $(WLGEN_LIB)\n\t$(CC) -o $@ main.o $(WLGEN_LIB) $(WLGEN_LDLIBS)\n"
        "main.o: CPPFLAGS += $(WLGEN_CPPFLAGS)\nmain.o: $(WLGEN_HEADERS)\n"
    )
    r = run(["make"], cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert run([str(tmp_path / "app")]).stdout.startswith("real=8 status=0 ")
    assert run(["make", "wlgen-check"], cwd=tmp_path).returncode == 0
    before = objects(tmp_path)
    wl_objects = len(list((ROOT / "csrc").glob("*.c")))  # the library's .c files, each one object
    assert len(before) == 1 + wl_objects + 2, before  # main + wl + rover (2)
    assert "is up to date" in run(["make"], cwd=tmp_path).stdout
    os.utime(tmp_path / "rover.yaml")
    r = run(["make"], cwd=tmp_path)
    assert r.returncode == 0 and objects(tmp_path) == before, r.stdout
    rover(tmp_path / "rover.yaml", diameter="0.4")
    r = run(["make"], cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    after = objects(tmp_path)
    changed = {n for n in after if after[n] != before[n]}
    assert "rover.o" in changed and "main.o" in changed and not {n for n in changed if n.startswith("wl_")}, changed
    (tmp_path / "rover.yaml").write_text("name: rover\nwheel_diameter: -1\naxles: []\n")
    r = run(["make"], cwd=tmp_path)
    assert r.returncode != 0 and "rover.yaml:2" in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_make_fragment_values_with_trailing_comments(tmp_path):
    """The fragment as an engineer writes it, a comment after each value (spaces before `#` are part of the
    value in Make): it used to stop with `*** multiple target patterns`; and the header of cmake/wlgen.mk,
    pasted as it reads, builds."""
    need_tools(["make", "cc"], "the Make fragment")
    rover(tmp_path / "rover.yaml")
    (tmp_path / "main.c").write_text(ROVER_MAIN)
    rules = (
        "app: main.o $(WLGEN_LIB)\n\t$(CC) -o $@ main.o $(WLGEN_LIB) $(WLGEN_LDLIBS)\n"
        "main.o: CPPFLAGS += $(WLGEN_CPPFLAGS)\nmain.o: $(WLGEN_HEADERS)\n"
    )
    (tmp_path / "Makefile").write_text(
        "WLGEN_VEHICLES   := rover.yaml       # the rover\nWLGEN_OUTPUT_DIR := build/wlgen      # default wlgen-out\n"
        "WLGEN_PRECISION  := double           # or float\n"
        f"WLGEN_PYTHON := {sys.executable}\ninclude {ROOT}/cmake/wlgen.mk\n" + rules
    )
    r = run(["make"], cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (tmp_path / "build" / "wlgen" / "rover" / "rover.c").is_file()
    assert run([str(tmp_path / "app")]).stdout.startswith("real=8 status=0 ")
    head = (ROOT / "cmake" / "wlgen.mk").read_text().split("# It defines")[0]
    pasted = "\n".join(line[4:] for line in head.split("\n") if line.startswith("#   ") or line == "#")
    pasted = pasted.replace("path/to/wlgen", str(ROOT))
    (tmp_path / "header").mkdir()
    rover(tmp_path / "header" / "rover.yaml")
    (tmp_path / "header" / "main.c").write_text(ROVER_MAIN)
    (tmp_path / "header" / "Makefile").write_text(f"WLGEN_PYTHON := {sys.executable}\n" + pasted + "\n")
    r = run(["make", "firmware"], cwd=tmp_path / "header")
    assert r.returncode == 0, pasted + r.stdout + r.stderr


def test_wlgen_generate_refuses_bad_arguments_at_configure_time(tmp_path):
    need_tools(["cmake"], "the CMake kit")
    rover(tmp_path / "rover.yaml")
    cases = {
        "PRECISION must be float or double, not 'long'": "wlgen_generate(TARGET a VEHICLES rover.yaml PRECISION long)",
        "vehicle file nothere.yaml not found": "wlgen_generate(TARGET a VEHICLES nothere.yaml)",
        "is already used by another wlgen_generate": "wlgen_generate(TARGET a VEHICLES rover.yaml OUTPUT_DIR g)\n"
        "wlgen_generate(TARGET b VEHICLES rover.yaml OUTPUT_DIR g)",
        "unknown arguments: VEHICLE": "wlgen_generate(TARGET a VEHICLE rover.yaml)",
        "FEATURES must be all, position (no 2-arc) or velocity (velocity driving only), not 'some'": (
            "wlgen_generate(TARGET a VEHICLES rover.yaml FEATURES some)"
        ),
    }
    for i, (message, call) in enumerate(cases.items()):
        (tmp_path / "CMakeLists.txt").write_text(
            f'cmake_minimum_required(VERSION 3.16)\nproject(bad C)\ninclude("{ROOT}/cmake/wlgen.cmake")\n{call}\n'
        )
        r = run(["cmake", "-S", str(tmp_path), "-B", str(tmp_path / f"b{i}"), f"-DWLGEN_PYTHON={sys.executable}"])
        text = " ".join((r.stdout + r.stderr).split())
        assert r.returncode != 0 and message in text, text


def test_a_checkouts_kit_finds_the_venv_inside_it_without_it_being_active(tmp_path):
    """From an IDE (PATH without any wlgen or Python that could run it): a checkout's kit runs its wlgen with
    the python of the checkout's own .venv/, and without one stops with one message naming WLGEN_EXECUTABLE."""
    import shutil

    from test_integrations import stripped_env

    need_tools(["cmake", "cc"], "the CMake kit")
    checkout = tmp_path / "wlgen"
    for part in ("wlgen", "templates", "csrc", "cmake"):
        shutil.copytree(ROOT / part, checkout / part, ignore=shutil.ignore_patterns("__pycache__"))
    src = tmp_path / "proj"
    src.mkdir()
    rover(src / "rover.yaml")
    (src / "main.c").write_text(ROVER_MAIN)
    (src / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.16)\nproject(kit_ide C)\n"
        f'include("{checkout}/cmake/wlgen.cmake")\n'
        "wlgen_generate(TARGET kin VEHICLES rover.yaml)\nadd_executable(app main.c)\n"
        "target_link_libraries(app PRIVATE kin)\n"
    )
    env = stripped_env(tmp_path / "tools")
    cmake = [shutil.which("cmake"), "-S", str(src), f"-DCMAKE_C_COMPILER={shutil.which('cc')}"]
    r = run([*cmake, "-B", str(tmp_path / "b1")], env=env)
    text = " ".join((r.stdout + r.stderr).split())
    assert r.returncode != 0 and text.count("CMake Error") == 1 and "set WLGEN_EXECUTABLE" in text, text
    (checkout / ".venv" / "bin").mkdir(parents=True)
    (checkout / ".venv" / "bin" / "python").symlink_to(sys.executable)  # an interpreter with wlgen's dependencies
    r = run([*cmake, "-B", str(tmp_path / "b2")], env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    r = run([shutil.which("cmake"), "--build", str(tmp_path / "b2")], env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (tmp_path / "b2" / "kin" / "rover" / "rover.c").is_file()


VELOCITY_MAIN = """#include <stdio.h>
#include "rover.h"
int main(void)
{
    rover_wheel_cmd_t cmd;
    wl_status_t st = rover_velocity(WL_C(0.5), WL_C(0.0), WL_C(0.0), NULL, &cmd);
    printf("status=%d speed0=%g\\n", (int)st, (double)cmd.speed[0]);
    return 0;
}
"""


def _defined(lib):
    r = run(["nm", "--defined-only", str(lib)])
    assert r.returncode == 0, r.stderr
    return {ln.split()[-1] for ln in r.stdout.splitlines() if len(ln.split()) == 3}


#: The kits define the wheel-module macros the vehicles allow (car4 has no own steer range and no offset), for
#: the firmware's own files too.
PLAIN_WHEELS_CHECK = """#if !defined(WL_NO_OWN_RANGES) || !defined(WL_NO_STEER_OFFSETS)
#error "the kit did not define the wheel-module macros this vehicle allows"
#endif
"""


def _build_kit(kit, tmp_path, features="all"):
    """The firmware app (main.c) against rover.yaml through the kit; (app, the library)."""
    if kit == "cmake":
        (tmp_path / "CMakeLists.txt").write_text(
            "cmake_minimum_required(VERSION 3.16)\nproject(kit_wheels C)\n"
            f'include("{ROOT}/cmake/wlgen.cmake")\n'
            f"wlgen_generate(TARGET kin VEHICLES rover.yaml OUTPUT_DIR gen FEATURES {features})\n"
            "add_executable(app main.c)\ntarget_link_libraries(app PRIVATE kin)\n"
        )
        build = tmp_path / "build"
        r = run(["cmake", "-S", str(tmp_path), "-B", str(build), "-G", "Ninja", f"-DWLGEN_PYTHON={sys.executable}"])
        assert r.returncode == 0, r.stdout + r.stderr
        r = run(["cmake", "--build", str(build)])
        assert r.returncode == 0, r.stdout + r.stderr
        return build / "app", next(build.rglob("*kin*.a"))
    (tmp_path / "Makefile").write_text(
        f"WLGEN_VEHICLES := rover.yaml\nWLGEN_OUTPUT_DIR := gen\nWLGEN_FEATURES := {features}\n"
        f"WLGEN_PYTHON := {sys.executable}\ninclude {ROOT}/cmake/wlgen.mk\nCFLAGS := -O2 -Wall -Werror\n"
        "app: main.o $(WLGEN_LIB)\n\t$(CC) -o $@ main.o $(WLGEN_LIB) $(WLGEN_LDLIBS)\n"
        "main.o: CPPFLAGS += $(WLGEN_CPPFLAGS)\nmain.o: $(WLGEN_HEADERS)\n"
    )
    r = run(["make", "app"], cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    return tmp_path / "app", next(tmp_path.rglob("libwlgen.a"))


@pytest.mark.parametrize("kit", ["cmake", "make"])
def test_a_vehicle_with_offsets_keeps_the_offset_code(kit, tmp_path):
    """A vehicle with a steering-axis offset and no own steer range: the kit defines WL_NO_OWN_RANGES only (a
    WL_NO_STEER_OFFSETS would stop the build at the vehicle header's #error), the library keeps the offset
    code, and the firmware builds and runs."""
    need_tools(["nm", "cc"] + (["cmake", "ninja"] if kit == "cmake" else ["make"]), f"the {kit} kit")
    rover(tmp_path / "rover.yaml")
    text = (tmp_path / "rover.yaml").read_text()
    assert text.count("name: fl}") == 1, text
    (tmp_path / "rover.yaml").write_text(text.replace("name: fl}", "name: fl, steer_offset: 0.04}"))
    check = (
        "#if !defined(WL_NO_OWN_RANGES) || defined(WL_NO_STEER_OFFSETS)\n"
        '#error "the kit defined the wrong wheel-module macros"\n#endif\n'
    )
    (tmp_path / "main.c").write_text(check + VELOCITY_MAIN)
    app, lib = _build_kit(kit, tmp_path)
    out = run([str(app)]).stdout
    assert out.startswith("status=0 "), out
    assert "wl_fit_offsets" in _defined(lib)


@pytest.mark.parametrize("kit", ["cmake", "make"])
def test_features_velocity_leaves_the_position_code_out(kit, tmp_path):
    """FEATURES velocity (CMake) and WLGEN_FEATURES := velocity (Make): the library is built with WL_NO_POSITION,
    which reaches the firmware's own files too (PUBLIC, WLGEN_CPPFLAGS); it links no position move, no 2-arc
    and no rt_position, and a firmware calling the velocity IK builds and runs.  A bad value is refused."""
    need_tools(["nm", "cc"] + (["cmake", "ninja"] if kit == "cmake" else ["make"]), f"the {kit} kit")
    rover(tmp_path / "rover.yaml")
    (tmp_path / "main.c").write_text(PLAIN_WHEELS_CHECK + VELOCITY_MAIN)
    app, lib = _build_kit(kit, tmp_path, "velocity")
    if kit == "make":
        bad = run(["make", "app", "WLGEN_FEATURES=some"], cwd=tmp_path)
        assert bad.returncode != 0 and "WLGEN_FEATURES must be all, position" in bad.stderr, bad.stderr
    out = run([str(app)]).stdout
    assert out.startswith("status=0 ") and float(out.split("speed0=")[1]) == pytest.approx(0.5, rel=1e-5), out
    syms = _defined(lib)
    assert {"rover_velocity", "wl_rt_velocity", "wl_rt_step"} <= syms
    assert not syms & {"wl_plan2arc", "wl_two_arc", "wl_arc", "wl_rt_position", "rover_arc", "rover_rt_position"}
