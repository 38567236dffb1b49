"""C that reads as C: the shape of the library (csrc/) and of the generated vehicles.

* no function (library, rendered or generated, static or not) takes more than six parameters: clang's AST;
* the library's files use each other in one direction only: a file and its header are one unit, a unit
  uses another when it includes its header or names what that header declares; the graph has no cycle;
* every function returning wl_status_t is marked WL_CHECK_RESULT (nanopb's checkreturn), and a firmware
  that ignores a generated function's status gets a warning (-Werror: an error) from gcc and clang.
"""

import json
import re
import shutil
import subprocess

import pytest

from conftest import ROOT, VEHICLES

CSRC = ROOT / "csrc"
GENERATED = ROOT / "generated"
COMPILERS = [cc for cc in ("gcc", "clang") if shutil.which(cc)]
MAX_PARAMS = 6


def _strip_comments(text):
    return re.sub(r"//[^\n]*", "", re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S))


def _functions(src, includes, defines=()):
    """(file, name, number of parameters) of every function declared or defined in the translation unit."""
    r = subprocess.run(
        [
            "clang",
            "-std=c99",
            "-fsyntax-only",
            *defines,
            *[f"-I{i}" for i in includes],
            "-Xclang",
            "-ast-dump=json",
            str(src),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    out = []

    def walk(node, file):
        loc = node.get("loc", {})
        file = loc.get("file") or (loc.get("expansionLoc") or {}).get("file") or file
        if node.get("kind") == "FunctionDecl":
            n = sum(1 for c in node.get("inner", []) if c.get("kind") == "ParmVarDecl")
            out.append((file, node.get("name"), n))
        for c in node.get("inner", []):
            file = walk(c, file)
        return file

    file = None
    for node in json.loads(r.stdout)["inner"]:
        file = walk(node, file)
    return out


@pytest.mark.skipif(not shutil.which("clang"), reason="clang not installed (CI installs it)")
@pytest.mark.parametrize("precision", ["float", "double"])
def test_no_function_takes_more_than_six_parameters(precision):
    """Every function of csrc/ (the hand-written files and the rendered wl_abi.h, wl_maps.h) and of every
    generated vehicle (its maps, wrappers, runtime) takes at most six parameters: related values travel
    in small const structs (the steer table, the velocity IK's constants, the wheel motions)."""
    defines = ["-DWL_P2A_STATS"] + (["-DWL_DOUBLE"] if precision == "double" else [])
    ours = (str(CSRC), str(GENERATED))
    seen, wide = set(), []
    units = [(src, [CSRC]) for src in sorted(CSRC.glob("*.c"))]
    units += [(src, [GENERATED / "wl", src.parent]) for n in VEHICLES for src in sorted((GENERATED / n).glob("*.c"))]
    for src, inc in units:
        for file, name, n in _functions(src, inc, defines):
            if file and file.startswith(ours) and (file, name) not in seen:
                seen.add((file, name))
                if n > MAX_PARAMS:
                    wide.append(f"{file}: {name} ({n} parameters)")
    assert len(seen) > 100
    assert not wide, "\n".join(wide)


def _declared(text):
    """The identifiers a header declares at file scope: functions, typedefs, macros, enum constants."""
    code = _strip_comments(text)
    names = set(re.findall(r"^\s*#\s*define\s+(\w+)", code, flags=re.M))
    names -= {m for m in names if m.endswith("_H")}  # include guards
    names |= set(
        re.findall(r"typedef\s+(?:struct|enum|union)\s*\w*\s*{[^}]*}\s*(\w+)\s*;", code)
    )  # typedef struct {...} x;
    names |= set(re.findall(r"typedef[^;{]*?\(\s*\*\s*(\w+)\s*\)", code))  # function pointer types
    names |= set(re.findall(r"typedef\s+[\w\s\*]+?\b(\w+)\s*;", code))
    names |= set(re.findall(r"^(?!typedef)[A-Za-z_][\w \*]*?\b(wl_\w+)\s*\((?!\s*\*)", code, flags=re.M))  # functions
    for body in re.findall(r"enum\s*{([^}]*)}", code):
        names |= set(re.findall(r"\b(WL_\w+)\s*=", body))
    return names


#: Rendered headers that are part of a hand-written unit: wl_abi.h is wl_common.h's rendered half (only
#: wl_common.h includes it; its constants are written with wl_common.h's WL_C).
PART_OF = {"wl_abi": "wl_common"}


def _units():
    """Library unit (a file name without .c/.h) -> {file name: text}."""
    units = {}
    for p in sorted(CSRC.iterdir()):
        if p.suffix in (".c", ".h"):
            units.setdefault(PART_OF.get(p.stem, p.stem), {})[p.name] = p.read_text()
    return units


def _use_graph():
    units = _units()
    declares = {
        u: set().union(*(_declared(text) for name, text in files.items() if name.endswith(".h")))
        for u, files in units.items()
    }
    graph = {}
    for u, files in units.items():
        deps = set()
        for text in files.values():
            deps |= {PART_OF.get(inc[:-2], inc[:-2]) for inc in re.findall(r'#\s*include\s+"(wl_\w+\.h)"', text)}
            words = set(re.findall(r"\b\w+\b", _strip_comments(text)))
            deps |= {v for v, names in declares.items() if words & names}
        graph[u] = deps - {u}
    return graph


def test_library_files_use_each_other_in_one_direction():
    """No two library units use each other, directly or round a longer circle (what two need is in a unit of
    its own: wl_core.h holds the argument checks and the admissible ICR set of wl_kinematics and wl_plan2arc)."""
    graph = _use_graph()
    assert {"wl_kinematics", "wl_plan2arc", "wl_core", "wl_common"} <= set(graph)
    assert "wl_plan2arc" in graph["wl_kinematics"] and "wl_core" in graph["wl_plan2arc"]
    state = {}

    def visit(u, path):
        if state.get(u) == 1:
            raise AssertionError("library files that use each other: " + " -> ".join(path + [u]))
        if state.get(u) == 2:
            return
        state[u] = 1
        for d in sorted(graph[u]):
            visit(d, path + [u])
        state[u] = 2

    for u in sorted(graph):
        visit(u, [])


def test_the_use_graph_sees_a_circle():
    """The checker itself: the old layout (wl_plan2arc.h including wl_kinematics.h, whose wl_arg_ok and
    wl_icr_set_t it used, while wl_kinematics.c calls wl_plan2arc) is a circle to it."""
    declares = _declared((CSRC / "wl_kinematics.h").read_text() + (CSRC / "wl_core.h").read_text())
    assert {
        "wl_arg_ok",
        "wl_icr_set_t",
        "wl_steer_limits_t",
        "wl_velocity_ik_t",
        "wl_wheels_fn_t",
        "wl_fit_twist",
    } <= declares
    assert {"wl_plan2arc", "wl_p2a_stats_t"} <= _declared((CSRC / "wl_plan2arc.h").read_text())


def _status_functions(text):
    """(name, marked) of every function declared or defined returning wl_status_t (not function pointer types)."""
    code = _strip_comments(text)
    out = []
    for m in re.finditer(r"^([A-Za-z_][\w ]*?)\bwl_status_t\s+(\w+)\s*\(", code, flags=re.M):
        prefix = m.group(1)
        if "typedef" in prefix:
            continue
        out.append((m.group(2), "WL_CHECK_RESULT" in prefix))
    return out


def test_every_status_function_is_marked():
    """Every function returning wl_status_t, in the library and in each generated vehicle, header or source,
    is WL_CHECK_RESULT: the compiler warns where a caller ignores the status."""
    files = sorted(CSRC.glob("*.[ch]")) + sorted(p for n in VEHICLES for p in (GENERATED / n).glob("*.[ch]"))
    found, unmarked = 0, []
    for p in files:
        for name, marked in _status_functions(p.read_text()):
            found += 1
            if not marked:
                unmarked.append(f"{p.relative_to(ROOT)}: {name}")
    assert found > 120
    assert not unmarked, "\n".join(unmarked)


IGNORES = """#include "rocky8_runtime.h"

int main(void)
{
    rocky8_sequence_t seq;
    rocky8_arc(WL_C(1.0), WL_C(0.5), NULL, &seq); /* the status ignored */
    return (int)seq.count;
}
"""


@pytest.mark.parametrize("cc", COMPILERS)
def test_an_ignored_status_warns(cc, tmp_path):
    """A firmware that drops a generated function's status gets a warning, an error with -Werror; using it
    builds clean."""
    src = tmp_path / "ignores.c"
    src.write_text(IGNORES)
    inc = [f"-I{GENERATED / 'wl'}", f"-I{GENERATED / 'rocky8'}"]
    r = subprocess.run(
        [cc, "-std=c99", "-Werror", *inc, "-c", str(src), "-o", str(tmp_path / "i.o")], capture_output=True, text=True
    )
    assert r.returncode != 0 and "rocky8_arc" in r.stderr and "unused" in r.stderr.lower(), r.stderr
    src.write_text(
        IGNORES.replace("    rocky8_arc(", "    if (rocky8_arc(").replace(
            "&seq); /* the status ignored */", "&seq) != WL_OK) {\n        return 1;\n    }"
        )
    )
    r = subprocess.run(
        [cc, "-std=c99", "-Werror", "-Wall", "-Wextra", *inc, "-c", str(src), "-o", str(tmp_path / "i.o")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
