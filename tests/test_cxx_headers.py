# SPDX-License-Identifier: MIT
"""C++ firmware includes the headers: every library header and every generated header compiles in a C++
translation unit that calls every public function of the vehicle's headers (and takes the address of every
function the library headers declare), with g++ and clang++ at C++11, 17 and 20, -Wall -Wextra -Werror
-pedantic; the unit is linked with the C objects (compiled as C) and run.

The calls are derived from the prototypes in the headers, so a function added later is called too.
"""

import re
import subprocess

import pytest

from conftest import need_tools

ROOT = __import__("pathlib").Path(__file__).resolve().parent.parent
GEN = ROOT / "generated"
VEHICLES = sorted(p.name for p in GEN.iterdir() if p.is_dir() and p.name != "wl")
LIB_HEADERS = sorted(p.name for p in (GEN / "wl").glob("*.h"))

PROTO = re.compile(r"^(?:WL_CHECK_RESULT\s+)?([A-Za-z_][\w\s\*]*?)\b(\w+)\(([^;{]*)\);", re.M)


def prototypes(text):
    """(return type, name, [parameter declarations]) of each function declared at file scope."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"^#[^\n]*(?:\\\n[^\n]*)*", "", text, flags=re.M)
    out = []
    for m in PROTO.finditer(text):
        ret, name, params = m.group(1).strip(), m.group(2), " ".join(m.group(3).split())
        if ret in ("return", "typedef") or "(" in params:
            continue
        out.append((ret, name, [] if params in ("", "void") else [p.strip() for p in params.split(",")]))
    return out


def argument(decl, locals_):
    """A C++ expression for one parameter; adds the storage it needs to locals_."""
    m = re.match(r"(const\s+)?(\w+)\s*(\*?)\s*(\w+)\s*(\[[^\]]*\])?$", decl)
    assert m, decl
    const, typ, star, name, array = m.groups()
    if name == "prev_steer":
        return "nullptr"
    if name == "hal":
        return "&hal"
    if star or array:
        var = f"a{len(locals_)}"
        if typ == "wl_real_t":
            locals_.append(f"wl_real_t {var}[64] = {{}};")
            return var
        var = f"the_{typ}"  # one object per type: rt_init's runtime is the one the later calls drive
        decl = f"static {typ} {var}{{}};"
        if decl not in locals_:
            locals_.append(decl)
        return f"&{var}"
    if typ == "wl_time_t":
        return "1000u"
    if typ == "wl_real_t":
        return "WL_C(0.0)" if name == "crab" else "WL_C(0.25)"  # not every vehicle crabs
    return f"static_cast<{typ}>(0)"


HAL = """
static int calls = 0;
static wl_hal_t make_hal() {
    wl_hal_t h{};
    h.user = &calls;
    h.steer_to = [](void *u, int, wl_real_t) { ++*static_cast<int *>(u); };
    h.drive_to = [](void *u, int, wl_real_t, wl_real_t, wl_real_t) { ++*static_cast<int *>(u); };
    h.drive_at = [](void *u, int, wl_real_t, wl_real_t) { ++*static_cast<int *>(u); };
    h.read = [](void *u, int, wl_wheel_state_t *s) { ++*static_cast<int *>(u); *s = wl_wheel_state_t{}; };
    h.set_home = [](void *u, int) { ++*static_cast<int *>(u); };
    h.stop_all = [](void *u, wl_real_t) { ++*static_cast<int *>(u); };
    return h;
}
"""


def translation_unit(name, defined=None):
    """A C++ main() that includes every header and calls every public function of vehicle `name`; of the
    library's functions it takes the address of those the C objects define (`defined`, from nm: a few are
    declared only under an option)."""
    calls, locals_ = [], ["wl_hal_t hal = make_hal();", "int failures = 0;", "int refused = 0;"]
    called = []
    for header in (f"{name}.h", f"{name}_runtime.h"):
        for ret, fn, params in prototypes((GEN / name / header).read_text()):
            args = ", ".join(argument(p, locals_) for p in params)
            called.append(fn)
            if ret == "void":
                calls.append(f"{fn}({args});")
            elif fn.endswith("_rt_init") or fn.endswith("_velocity") and "_rt_" not in fn:
                calls.append(f"if ({fn}({args}) != WL_OK) ++failures;")
            elif ret == "wl_status_t":
                calls.append(f"if ({fn}({args}) != WL_OK) ++refused;")
            else:
                calls.append(f"if (!{fn}({args})) ++refused;")
    lib = []
    for header in LIB_HEADERS:
        for _ret, fn, _params in prototypes((GEN / "wl" / header).read_text()):
            if defined is None or fn in defined:
                lib.append(f"(void)reinterpret_cast<const void *>(&{fn});")
    includes = "".join(f'#include "{h}"\n' for h in [*LIB_HEADERS, f"{name}.h", f"{name}_runtime.h"])
    body = "\n    ".join(locals_ + calls + lib)
    src = f"{includes}#include <cstdio>\n{HAL}\nint main() {{\n    {body}\n"
    src += '    std::printf("%d %d %d\\n", failures, refused, calls);\n    return failures != 0 || calls == 0;\n}\n'
    return src, called


def test_prototype_parser_sees_every_public_function():
    """The parser is what makes "every public function" true: it must find the documented API."""
    _, called = translation_unit("car4")
    for fn in ("car4_velocity", "car4_two_arc", "car4_odometry_step", "car4_rt_init", "car4_rt_step", "car4_rt_gyro"):
        assert fn in called
    header = (GEN / "car4" / "car4.h").read_text() + (GEN / "car4" / "car4_runtime.h").read_text()
    declared = set(re.findall(r"\b(car4_\w+)\(", re.sub(r"/\*.*?\*/", "", header, flags=re.S)))
    assert declared == set(called)


@pytest.fixture(scope="module")
def c_objects(tmp_path_factory):
    """The library and every example vehicle compiled as C, once per C compiler; and what they define."""
    built = {}

    def get(cc):
        if cc not in built:
            out = tmp_path_factory.mktemp(f"c_{cc}")
            objs = []
            for src in sorted((GEN / "wl").glob("*.c")) + [p for v in VEHICLES for p in sorted((GEN / v).glob("*.c"))]:
                obj = out / f"{src.parent.name}_{src.stem}.o"
                inc = ["-I", str(GEN / "wl"), "-I", str(src.parent)]
                subprocess.run([cc, "-std=c99", "-O1", "-c", str(src), "-o", str(obj), *inc], check=True)
                objs.append(str(obj))
            nm = subprocess.run(["nm", "--defined-only", "-g", *objs], capture_output=True, text=True, check=True)
            built[cc] = objs, {line.split()[-1] for line in nm.stdout.splitlines() if len(line.split()) == 3}
        return built[cc]

    return get


@pytest.mark.parametrize("cxx", ["g++", "clang++"])
@pytest.mark.parametrize("std", ["c++11", "c++17", "c++20"])
def test_headers_compile_link_and_run_as_cxx(cxx, std, c_objects, tmp_path):
    cc = "gcc" if cxx == "g++" else "clang"
    need_tools([cxx, cc, "nm"], "C++ headers")
    objs, defined = c_objects(cc)
    for name in VEHICLES:
        src, _ = translation_unit(name, defined)
        cpp = tmp_path / f"{name}.cpp"
        cpp.write_text(src)
        exe = tmp_path / f"{name}_cxx"
        flags = [f"-std={std}", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O1"]
        build = subprocess.run(
            [cxx, *flags, "-I", str(GEN / "wl"), "-I", str(GEN / name), str(cpp), *objs, "-lm", "-o", str(exe)],
            capture_output=True,
            text=True,
        )
        assert build.returncode == 0, f"{name} under {cxx} -std={std}:\n{build.stderr[-3000:]}"
        run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
        assert run.returncode == 0, f"{name}: {run.stdout} {run.stderr}"
