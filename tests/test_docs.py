"""The documentation cannot rot: every ```sh block of README.md and docs/*.md runs, on a fresh copy of the
checkout, with `wlgen` resolving to this checkout; every ```cmake, ```make and ```c block builds as a user pastes
it; docs/c-api.md names every public function and type of the C headers; the README's links lead somewhere.

A block directly under a `<!-- no-test -->` line is not run (it needs hardware or a cross toolchain, installs
from PyPI, or takes longer than about 20 s); the reason is stated next to it. The set-up command's
`python3 -m pip install -e '.[test]' &&` is left out: installing would change the environment that runs the
tests, and the copy runs from source with PYTHONPATH instead (`.ci/run` does the install itself, then runs the
test command).

Build blocks (```cmake, ```make, ```c) each carry `<!-- harness: NAME -->` (or `<!-- no-test -->`) on the line
above. The blocks of one document with one NAME are one firmware folder, built in a temporary folder by the
harness NAME of HARNESSES below, which supplies what the blocks leave out: the vehicle file, a main.c when no
block defines main(), the board stubs a block's code calls, and a CMakeLists.txt around a CMake fragment
(a block without project(): `cmake_minimum_required`, `project`, and `add_executable(firmware ...)` when the
block does not declare it) or around C blocks alone. A C block without main() is a file of its own, after the
harness's declarations; a harness marked "body" puts it inside a function (statements, as in a loop's body).
`path/to/wlgen` in a block is the copy of the checkout. Each folder is built for the host (and the harness's
main run), and, where the GNU Arm toolchain works, for the Cortex-M4F: CMake with
`-DCMAKE_TOOLCHAIN_FILE=<checkout>/cmake/arm-none-eabi.cmake` from a working directory that is neither the
source nor the build folder, Make with the toolchain file's flags (start-up code and linker script from
targets/, as a board's would be).
"""

import os
import re
import shutil
import subprocess

import pytest

from conftest import ROOT, checkout_env

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
NO_TEST = "<!-- no-test -->"
INSTALL = "python3 -m pip install -e '.[test]' && "
#: Documents other parts of the work write (linked from the README before they exist on every branch).
PENDING = {"docs/reliability.md", "docs/physics.md", "docs/performance.md"}


def sh_blocks(path):
    """(line, text) of every ```sh block not marked no-test."""
    lines = path.read_text(encoding="utf-8").split("\n")
    out, i = [], 0
    while i < len(lines):
        if lines[i].strip() == "```sh":
            j = i + 1
            while j < len(lines) and lines[j].strip() != "```":
                j += 1
            assert j < len(lines), f"{path.name}:{i + 1}: unclosed ```sh block"
            if not (i > 0 and lines[i - 1].strip() == NO_TEST):
                out.append((i + 1, "\n".join(lines[i + 1 : j])))
            i = j
        i += 1
    return out


BLOCKS = [(p, line, text) for p in DOCS for line, text in sh_blocks(p)]


@pytest.fixture(scope="module")
def checkout(tmp_path_factory):
    """A copy of the checkout's files (tracked, and new ones not ignored) and a bin folder with `wlgen` and
    `python3` running this interpreter on the copy."""
    base = tmp_path_factory.mktemp("docs")
    copy = base / "checkout"
    listed = (
        subprocess.run(
            ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT, capture_output=True
        )
        if shutil.which("git")
        else None
    )
    if listed is not None and listed.returncode == 0:
        for rel in filter(None, listed.stdout.decode().split("\0")):
            src = ROOT / rel
            if src.is_file():
                (copy / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, copy / rel)
    else:  # not a git checkout (an unpacked archive): the tree without caches and outputs
        shutil.copytree(ROOT, copy, ignore=shutil.ignore_patterns(".git", "__pycache__", "*.egg-info", "out"))
    return copy, checkout_env(copy, base / "bin")


def test_the_blocks_are_found():
    assert len(BLOCKS) >= 6 and any(p.name == "README.md" for p, _, _ in BLOCKS)
    assert (ROOT / "README.md").read_text().count(INSTALL) == 1, "the set-up command changed: update this test"


@pytest.mark.skipif(shutil.which("bash") is None, reason="no bash")
@pytest.mark.parametrize("path,line,text", BLOCKS, ids=[f"{p.name}:{ln}" for p, ln, _ in BLOCKS])
def test_every_shell_block_runs(path, line, text, checkout):
    copy, env = checkout
    script = text.replace(INSTALL, "")
    r = subprocess.run(
        ["bash", "-e", "-o", "pipefail", "-c", script], cwd=copy, env=env, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, f"{path.name}:{line}: exit {r.returncode}\n{r.stderr[-2000:]}"
    assert "Traceback" not in r.stderr, r.stderr


def test_the_setup_command_generates_the_example(checkout):
    copy, env = checkout
    ((line, text),) = [(ln, t) for ln, t in sh_blocks(ROOT / "README.md") if INSTALL in t]
    shutil.rmtree(copy / "out", ignore_errors=True)
    subprocess.run(
        ["bash", "-e", "-c", text.replace(INSTALL, "")], cwd=copy, env=env, check=True, capture_output=True, timeout=60
    )
    assert (copy / "out" / "rocky8" / "rocky8.h").is_file() and (copy / "out" / "wl" / "wl_runtime.c").is_file()


def test_the_test_command_is_what_ci_runs():
    readme = (ROOT / "README.md").read_text()
    assert "```sh\npython3 -m pytest -q\n```" in readme
    assert "python3 -m pytest -q" in (ROOT / ".ci" / "run").read_text()


def _declared(header_text):
    """Function names and typedef names a header declares (comments removed)."""
    code = re.sub(r"/\*.*?\*/", "", header_text, flags=re.S)
    code = re.sub(r"//[^\n]*", "", code)
    funcs = set(re.findall(r"^[A-Za-z_][\w \t\*]*?\b([a-z]\w*)\s*\([^;{]*\)\s*[;{]", code, re.M | re.S))
    funcs -= {"void", "if", "while", "for", "return", "sizeof", "switch", "defined"}
    types = (
        set(re.findall(r"}\s*(\w+_t)\s*;", code))
        | set(re.findall(r"typedef\s[^;{}()]*?\b(\w+_t)\s*;", code))
        | set(re.findall(r"typedef\s[^;]*?\(\s*\*\s*(\w+_t)\s*\)", code))
    )
    return funcs, types


def test_c_api_names_every_public_function_and_type():
    doc = (ROOT / "docs" / "c-api.md").read_text()
    headers = sorted((ROOT / "csrc").glob("*.h"))
    vehicles = [p for p in sorted((ROOT / "generated").iterdir()) if p.is_dir() and p.name != "wl"]
    missing, seen = [], 0
    for h in headers:
        funcs, types = _declared(h.read_text())
        for name in sorted(funcs | types):
            seen += 1
            if f"`{name}" not in doc and f" {name}" not in doc:
                missing.append(f"{h.name}: {name}")
    for v in vehicles:
        for h in sorted(v.glob("*.h")):
            funcs, types = _declared(h.read_text())
            for name in sorted(funcs | types):
                seen += 1
                generic = "<name>_" + name[len(v.name) + 1 :] if name.startswith(v.name + "_") else name
                if f"`{generic}" not in doc:
                    missing.append(f"{v.name}/{h.name}: {name} (as {generic})")
    assert seen >= 80, seen
    assert not missing, missing


def test_c_api_names_every_macro():
    """Every macro of wl_abi.h and wl_common.h, and every per-vehicle macro of a generated header (as <NAME>_...)."""
    doc = (ROOT / "docs" / "c-api.md").read_text()
    missing = []
    for h in (ROOT / "csrc" / "wl_abi.h", ROOT / "csrc" / "wl_common.h"):
        for name in set(re.findall(r"^#define (WL_\w+)", h.read_text(), re.M)) - {"WL_ABI_H", "WL_COMMON_H"}:
            if f"`{name}" not in doc:
                missing.append(name)
    for v in (p for p in (ROOT / "generated").iterdir() if p.is_dir() and p.name != "wl"):
        up = v.name.upper() + "_"
        for h in v.glob("*.h"):
            for name in set(re.findall(rf"^#define ({up}\w+)", h.read_text(), re.M)):
                generic = "<NAME>_" + name[len(up) :]
                if not name.endswith("_H") and f"`{generic}" not in doc:
                    missing.append(f"{name} (as {generic})")
    assert not missing, sorted(set(missing))


def test_every_status_code_and_state_is_documented():
    from wlgen import abi

    doc = (ROOT / "docs" / "c-api.md").read_text()
    for st in abi.Status:
        assert f"`WL_{st.name}`" in doc, st
    for s in abi.State:
        assert f"`WL_{s.name}`" in doc, s
    for e in abi.Event:
        assert f"`WL_EV_{e.name}`" in doc, e


def test_links_between_documents_resolve():
    bad = []
    for path in DOCS:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", path.read_text()):
            if "://" in target:
                continue
            resolved = (path.parent / target).resolve()
            rel = os.path.relpath(resolved, ROOT)
            if not resolved.exists() and rel not in PENDING:
                bad.append(f"{path.name}: {target}")
    assert not bad, bad


def _close(a, b):
    """A documented JSON value against the printed one: equal keys and strings, numbers as written (rounded)."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(map(_close, a, b))
    if isinstance(a, (int, float)) and not isinstance(a, bool):
        return isinstance(b, (int, float)) and abs(a - b) <= max(1e-12, 0.05 * abs(a))
    return a == b


OUTPUTS = [
    (p, ln, text.split("\n")[i], text.split("\n")[i + 1][2:])
    for p, ln, text in BLOCKS
    for i in range(len(text.split("\n")) - 1)
    if text.split("\n")[i + 1].startswith("# {") and not text.split("\n")[i].startswith("#")
]


@pytest.mark.skipif(shutil.which("bash") is None, reason="no bash")
@pytest.mark.parametrize("path,line,command,shown", OUTPUTS, ids=[f"{p.name}:{ln}" for p, ln, _, _ in OUTPUTS])
def test_documented_outputs_are_what_the_command_prints(path, line, command, shown, checkout):
    """A `# {...}` line under a command in a block is its output: the command prints that (numbers as rounded)."""
    import json

    copy, env = checkout
    r = subprocess.run(
        ["bash", "-e", "-o", "pipefail", "-c", command], cwd=copy, env=env, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stderr
    printed, documented = json.loads(r.stdout.splitlines()[0]), json.loads(shown)
    assert _close(documented, printed), (path.name, line, printed)


def test_documented_outputs_are_found():
    assert len(OUTPUTS) >= 2, OUTPUTS


# ---------------------------------------------------------------------------
# Build blocks: ```cmake, ```make and ```c, built in a firmware folder as pasted
# ---------------------------------------------------------------------------

BUILD_LANGS = ("cmake", "make", "c")
HARNESS = re.compile(r"^<!-- harness: ([\w-]+) -->$")
#: A block's opening line: three backticks and the language, nothing else (not ```` ```c ```` in a sentence).
FENCE = re.compile(r"^```([\w+-]+)$")


def build_blocks(path):
    """(line, lang, harness name or None for no-test, text) of every ```cmake, ```make and ```c block."""
    lines = path.read_text(encoding="utf-8").split("\n")
    out, i = [], 0
    while i < len(lines):
        fence = FENCE.match(lines[i].strip())
        lang = fence.group(1) if fence else None
        if lang:
            j = i + 1
            while j < len(lines) and lines[j].strip() != "```":
                j += 1
            assert j < len(lines), f"{path.name}:{i + 1}: unclosed ```{lang} block"
            if lang in BUILD_LANGS:
                above = lines[i - 1].strip() if i > 0 else ""
                m = HARNESS.match(above)
                name = m.group(1) if m else (None if above == NO_TEST else "?")
                out.append((i + 1, lang, name, "\n".join(lines[i + 1 : j])))
            i = j
        i += 1
    return out


#: A main for a folder whose blocks define none: one velocity command, its status as the exit status.
MAIN_STUB = """#include "{v}.h"
int main(void)
{{
    {v}_wheel_cmd_t cmd;
    return (int){v}_velocity(WL_C(0.5), WL_C(0.0), WL_C(0.0), NULL, &cmd);
}}
"""
#: What a board provides to the README's firmware (board.h, board.c): stubs that build and link.
BOARD_H = """#ifndef BOARD_H
#define BOARD_H
#include "wl_common.h"
wl_time_t board_micros(void);
void board_wait_tick(void);
int board_twist(float *vx, float *vy, float *wz);
wl_hal_t board_motors(void);
void board_fault(wl_status_t status);
#endif
"""
BOARD_C = """#include "board.h"
static void steer_to(void *u, int w, wl_real_t a) { (void)u; (void)w; (void)a; }
static void drive_to(void *u, int w, wl_real_t p, wl_real_t s, wl_real_t a) { (void)u; (void)w; (void)p; (void)s; (void)a; }
static void drive_at(void *u, int w, wl_real_t v, wl_real_t a) { (void)u; (void)w; (void)v; (void)a; }
static void read_wheel(void *u, int w, wl_wheel_state_t *s) { (void)u; (void)w; s->steer = 0; s->position = 0; s->velocity = 0; s->fault = 0; }
static void set_home(void *u, int w) { (void)u; (void)w; }
static void stop_all(void *u, wl_real_t a) { (void)u; (void)a; }
static wl_time_t now;
wl_time_t board_micros(void) { return now; }
void board_wait_tick(void) { now += 1000u; }
int board_twist(float *vx, float *vy, float *wz) { *vx = 0.5f; *vy = 0.0f; *wz = 0.1f; return 1; }
wl_hal_t board_motors(void)
{
    wl_hal_t h = {0};
    h.steer_to = steer_to; h.drive_to = drive_to; h.drive_at = drive_at; h.read = read_wheel;
    h.set_home = set_home; h.stop_all = stop_all;
    return h;
}
void board_fault(wl_status_t status) { (void)status; }
"""
#: A control loop's surroundings (docs/integration.md, docs/runtime.md): the clock, a panic, a status handler.
LOOP_DECLS = """#include "rocky8_runtime.h"
wl_time_t micros(void);
void panic(const char *why);
void handle(wl_status_t status);
void wait_until_next_millisecond(void);
"""
LOOP_STUBS = """#include "rocky8_runtime.h"
static wl_time_t t;
wl_time_t micros(void) { return t += 1000u; }
void panic(const char *why) { (void)why; }
void handle(wl_status_t status) { (void)status; }
void wait_until_next_millisecond(void) {}
"""

#: name -> the vehicle (file of vehicles/, name in the folder), files it adds, declarations before a C block
#: without main(), whether such a block is a function's body, and whether the folder's main is run on the host.
HARNESSES = {
    # a firmware around rover.yaml (car4 named rover): the CMake or Make block, the harness's main
    "firmware": dict(vehicle=("car4", "rover"), files={}, decls='#include "rover_runtime.h"\n', body=False),
    # the README's firmware: its CMakeLists.txt and main.c, with a board (board.h, board.c) of stubs
    "readme-firmware": dict(
        vehicle=("car4", "rover"), files={"board.h": BOARD_H, "board.c": BOARD_C}, decls="", body=False
    ),
    # a control loop for rocky8: functions calling micros(), panic() and handle()
    "rocky8-loop": dict(vehicle=("rocky8", "rocky8"), files={"stubs.c": LOOP_STUBS}, decls=LOOP_DECLS, body=False),
    # the firmware harness, `path/to/wlgen` a git repository of the checkout's copy tagged v0.1.0 (FetchContent)
    "fetchcontent": dict(vehicle=("car4", "rover"), files={}, decls="", body=False, repo=True),
    # statements of a loop for rocky8 (a function's body, with a HAL `hal`)
    "rocky8-body": dict(vehicle=("rocky8", "rocky8"), files={"stubs.c": LOOP_STUBS}, decls=LOOP_DECLS, body=True),
}

BUILD_BLOCKS = [(p, ln, lang, name, text) for p in DOCS for ln, lang, name, text in build_blocks(p)]


def groups(blocks):
    """{(document, harness, line): [(line, lang, text)]}: each CMake or Make block starts a firmware folder of its
    harness; a C block joins the latest of its harness in that document (or, with none before it, starts one)."""
    out, current = {}, {}
    for p, ln, lang, name, text in blocks:
        if name is None or name == "?":
            continue
        if lang != "c" or (p, name) not in current:
            current[(p, name)] = (p, name, ln)
            out[current[(p, name)]] = []
        out[current[(p, name)]].append((ln, lang, text))
    return out


GROUPS = groups(BUILD_BLOCKS)


def test_every_build_block_names_its_harness():
    """Every ```cmake, ```make and ```c block is built (a harness that exists) or marked no-test with a reason."""
    assert len(BUILD_BLOCKS) >= 4, BUILD_BLOCKS
    bad = [
        f"{p.name}:{ln}: ```{lang} without <!-- harness: NAME --> or <!-- no-test -->"
        for p, ln, lang, name, _ in BUILD_BLOCKS
        if name == "?"
    ]
    bad += [
        f"{p.name}:{ln}: harness {name!r} is not one of {sorted(HARNESSES)}"
        for p, name, ln in GROUPS
        if name not in HARNESSES
    ]
    assert not bad, bad


M4F_FLAGS = "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16"
#: Appended to a CMakeLists.txt: what a board's project adds to link a bare-metal firmware (start-up, linker script).
CROSS_TAIL = """
if(CMAKE_CROSSCOMPILING AND TARGET firmware)
  target_sources(firmware PRIVATE "{t}/startup_m4.c" "{t}/semihost.c")
  target_include_directories(firmware PRIVATE "{t}")
  target_link_options(firmware PRIVATE -nostartfiles "-T{t}/mps2_an386.ld")
endif()
"""


def assemble(folder, harness, blocks, copy, system):
    """Write the firmware folder of one document's blocks with one harness, for one build system ("cmake" or
    "make"); returns whether the folder's main is the harness's (then it is run)."""
    h = HARNESSES[harness]
    source, name = h["vehicle"]
    folder.mkdir(parents=True)
    text = (ROOT / "vehicles" / f"{source}.yaml").read_text()
    (folder / f"{name}.yaml").write_text(re.sub(r"^name: .*$", f"name: {name}", text, flags=re.M))
    for fname, body in h["files"].items():
        (folder / fname).write_text(body)
    c_files, has_main = [], False
    for i, (_, lang, block) in enumerate(blocks):
        if lang != "c":
            continue
        if re.search(r"\bint\s+main\s*\(", block):
            (folder / "main.c").write_text(block + "\n")
            has_main = True
            continue
        fname = f"block{i}.c"
        inner = (
            f"void docs_block{i}(const wl_hal_t *hal_ptr)\n{{\n    const wl_hal_t hal = *hal_ptr;\n{block}\n}}\n"
            if h["body"]
            else block + "\n"
        )
        (folder / fname).write_text(h["decls"] + inner)
        c_files.append(fname)
    if not has_main:
        (folder / "main.c").write_text(MAIN_STUB.format(v=name))
    sources = ["main.c", *c_files, *(f for f in h["files"] if f.endswith(".c"))]
    cmake = [b for _, lang, b in blocks if lang == "cmake"]
    make = [b for _, lang, b in blocks if lang == "make"]
    tail = CROSS_TAIL.format(t=copy / "targets")
    wlgen_path = copy
    if h.get("repo"):  # a clone's path for FetchContent: the copy as a git repository, tagged v0.1.0
        from conftest import need_tools

        need_tools(["git"], "FetchContent from a git repository")
        wlgen_path = folder.parent / "wlgen-repo"
        shutil.copytree(copy, wlgen_path, ignore=shutil.ignore_patterns("build", "out", "__pycache__"))
        git = ["git", "-c", "user.name=t", "-c", "user.email=t@t"]
        for args in (["init", "-q"], ["add", "-A"], ["commit", "-qm", "wlgen"], ["tag", "v0.1.0"]):
            subprocess.run([*git, *args], cwd=wlgen_path, check=True, capture_output=True)
    if system == "make":
        (folder / "Makefile").write_text("\n".join(make).replace("path/to/wlgen", str(copy)) + "\n")
        return not has_main
    if cmake:
        body = "\n".join(cmake).replace("path/to/wlgen", str(wlgen_path))
        if "project(" not in body:
            head = "cmake_minimum_required(VERSION 3.16)\nproject(docs_firmware C)\n"
            if "add_executable(firmware" not in body:
                head += f"add_executable(firmware {' '.join(sources)})\n"
            body = head + body
        (folder / "CMakeLists.txt").write_text(body + "\n" + tail)
    else:
        (folder / "CMakeLists.txt").write_text(
            "cmake_minimum_required(VERSION 3.16)\nproject(docs_firmware C)\n"
            f'include("{copy}/cmake/wlgen.cmake")\n'
            f"wlgen_generate(TARGET {name}_kinematics VEHICLES {name}.yaml)\n"
            f"add_executable(firmware {' '.join(sources)})\n"
            f"target_link_libraries(firmware PRIVATE {name}_kinematics)\n" + tail
        )
    return not has_main


def _arm_works():
    from wlgen.tools import toolchains

    return shutil.which("arm-none-eabi-gcc") is not None and not toolchains.probe(toolchains.TARGETS["cortex-m4f"])


@pytest.mark.parametrize("group", list(GROUPS), ids=[f"{p.name}:{ln}:{n}" for p, n, ln in GROUPS])
def test_every_build_block_builds_as_pasted(group, checkout, tmp_path):
    """One document's blocks of one harness, in a firmware folder: built for the host (the harness's main run),
    and for the Cortex-M4F (CMake's toolchain file given from another working directory; Make with its flags)."""
    from conftest import need_tools

    copy, env = checkout
    path, harness, _ = group
    blocks = GROUPS[group]
    system = "make" if any(lang == "make" for _, lang, _ in blocks) else "cmake"
    run_main = assemble(tmp_path / "fw", harness, blocks, copy, system)
    where = f"{path.name}:{blocks[0][0]} (harness {harness})"
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    targets = [("host", [], {})]
    if _arm_works():
        targets.append(("m4f", [f"-DCMAKE_TOOLCHAIN_FILE={copy / 'cmake' / 'arm-none-eabi.cmake'}"], {}))
    elif os.environ.get("CI"):
        pytest.fail("the GNU Arm toolchain (arm-none-eabi-gcc, newlib) does not work; CI must build the blocks for M4F")
    for target, cmake_args, _ in targets:
        if system == "cmake":
            need_tools(["cmake", "cc"], "the CMake blocks")
            build = tmp_path / f"build-{target}"
            r = subprocess.run(
                # the kit on CMAKE_PREFIX_PATH, as docs/integration.md configures for find_package
                ["cmake", "-S", str(tmp_path / "fw"), "-B", str(build), f"-DCMAKE_PREFIX_PATH={copy / 'cmake'}"]
                + cmake_args,
                cwd=elsewhere,
                env=env,
                capture_output=True,
                text=True,
                timeout=300,
            )
            assert r.returncode == 0, f"{where}: {target} configure\n{r.stdout[-3000:]}{r.stderr[-3000:]}"
            r = subprocess.run(
                ["cmake", "--build", str(build)], cwd=elsewhere, env=env, capture_output=True, text=True, timeout=600
            )
            exe = build / ("firmware" if target == "host" else "firmware")
        else:
            need_tools(["make", "cc"], "the Make blocks")
            fw = tmp_path / "fw"
            args = []
            if target == "m4f":
                t = copy / "targets"
                shutil.rmtree(fw / "build", ignore_errors=True)
                args = [
                    "CC=arm-none-eabi-gcc",
                    "AR=arm-none-eabi-ar",
                    f"CFLAGS={M4F_FLAGS} -Os",
                    f"LDFLAGS={M4F_FLAGS} -nostartfiles -T{t}/mps2_an386.ld -I{t} {t}/startup_m4.c {t}/semihost.c",
                ]
            subprocess.run(["make", "clean"], cwd=fw, env=env, capture_output=True)
            for o in fw.rglob("*.o"):
                o.unlink()
            for a in fw.rglob("*.a"):
                a.unlink()
            (fw / "firmware").unlink(missing_ok=True)
            r = subprocess.run(
                ["make", "firmware", *args], cwd=fw, env=env, capture_output=True, text=True, timeout=600
            )
            exe = fw / "firmware"
        assert r.returncode == 0, f"{where}: {target} build\n{r.stdout[-3000:]}{r.stderr[-3000:]}"
        assert "Traceback" not in r.stdout + r.stderr
        if target == "host":
            assert exe.is_file(), exe
            if run_main:
                done = subprocess.run([str(exe)], capture_output=True, timeout=60)
                assert done.returncode == 0, f"{where}: the firmware exited {done.returncode}"
        else:
            elf = exe if exe.is_file() else exe.with_suffix(".elf")
            assert elf.is_file(), elf
            head = elf.read_bytes()[:20]
            assert head[:4] == b"\x7fELF" and head[18] == 40, f"{where}: not an ARM ELF"  # e_machine EM_ARM
