"""The layout's contracts: one C library written as C, rendered files fresh, one source per formula,
an import graph that lets `wlgen info` run without CasADi or Jinja, and what a second vehicle costs.
"""

import ast
import math
import random
import re
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, VEHICLES
from wlgen import abi
from wlgen.codegen import cbuild, library

CSRC = ROOT / "csrc"
COMPILERS = [cc for cc in ("gcc", "clang") if shutil.which(cc)]


def test_rendered_library_files_are_fresh():
    """csrc/wl_abi.h and csrc/wl_maps.h are what abi.py and the CasADi maps render (python3 -m wlgen.tools.refresh)."""
    assert library.stale() == [], "run `python3 -m wlgen.tools.refresh`"


def test_generated_library_is_the_csrc_copy():
    """generate's OUTPUT/wl/ is csrc/ byte for byte (the hand-written files copied, the rendered ones fresh)."""
    files = library.files()
    assert set(files) == {p.name for p in CSRC.iterdir() if p.suffix in (".c", ".h")}
    for name, text in files.items():
        assert (CSRC / name).read_text() == text, name
        assert (ROOT / "generated" / cbuild.LIBRARY_FOLDER / name).read_text() == text, name


@pytest.mark.parametrize("precision", ["float", "double"])
@pytest.mark.parametrize("cc", COMPILERS)
def test_library_compiles_on_its_own(cc, precision, tmp_path):
    """csrc/ is C that is C: every file builds alone with the strict set, no generated vehicle needed."""
    flags = list(cbuild.STRICT) + (["-DWL_DOUBLE"] if precision == "double" else [])
    for src in sorted(CSRC.glob("*.c")):
        r = subprocess.run(
            [cc, *flags, "-O2", f"-I{CSRC}", "-c", str(src), "-o", str(tmp_path / (src.stem + ".o"))],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, (src.name, r.stderr)
    for hdr in sorted(CSRC.glob("*.h")):  # every header is self-contained
        (tmp_path / "h.c").write_text(f'#include "{hdr.name}"\n')
        r = subprocess.run(
            [cc, *flags, f"-I{CSRC}", "-c", str(tmp_path / "h.c"), "-o", str(tmp_path / "h.o")],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, (hdr.name, r.stderr)


def test_no_c_algorithm_in_templates():
    """Templates substitute and loop: no C control flow beyond the wrappers' one-line NULL check."""
    for tpl in sorted((ROOT / "templates").glob("*.jinja")):
        text = tpl.read_text()
        code = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
        loops = re.findall(r"\b(for|while|switch)\s*\(", code)
        assert not loops, (tpl.name, loops)
        ifs = [ln.strip() for ln in code.splitlines() if re.search(r"\bif\s*\(", ln)]
        allowed = (
            "if (out == NULL) {",
            "if (rt == NULL) {",
            "if (prev != NULL) {",
            "if (wl_steer_wheel(",
            "if (wl_steer_wheel_prev(",
        )
        assert all(ln.startswith(allowed) for ln in ifs), (tpl.name, ifs)


def test_python_rendering_of_the_maps_equals_casadi():
    """The Python planner's maps (cgen.python_function) evaluate the same graphs as casadi.Function."""
    from wlgen.codegen import cgen, kinematics

    rng = random.Random(7)
    for name, e in kinematics.library_maps().items():
        f = cgen.python_function(e.fn)
        for _ in range(300):
            args = []
            for i in range(e.fn.n_in()):
                k = e.fn.sparsity_in(i).numel()
                v = [rng.uniform(-3.0, 3.0) * 10.0 ** rng.randint(-6, 1) for _ in range(k)]
                args.append(v[0] if k == 1 else v)
            ours = f(*args)
            theirs = e.fn(*args)
            theirs = theirs if isinstance(theirs, (list, tuple)) else [theirs]
            for a, b in zip(ours, theirs):
                a = [a] if isinstance(a, float) else a
                b = [float(x) for x in b.full().ravel()]
                for x, y in zip(a, b):
                    assert x == y or abs(x - y) <= 4e-16 * max(1.0, abs(y)) or (math.isnan(x) and math.isnan(y)), (
                        name,
                        args,
                        a,
                        b,
                    )


def test_planner_constants_come_from_the_contract():
    """The Python planner's tolerances are abi.PLANNER['double']; wl_abi.h holds both precisions' sets."""
    from wlgen.backends import plan2arc

    t = abi.PLANNER["double"]
    assert (
        plan2arc.N_BISECT,
        plan2arc.RHO_TOL_ABS,
        plan2arc.RHO_TOL_REL,
        plan2arc.HEADING_SNAP,
        plan2arc.TIE_REL,
        plan2arc.NUDGES,
    ) == (t.n_bisect, t.rho_tol_abs, t.rho_tol_rel, t.heading_snap, t.tie_rel, t.nudges)
    hdr = (CSRC / "wl_abi.h").read_text()
    for prec in ("double", "float"):
        assert f"#define WL_P2A_N_BISECT {abi.PLANNER[prec].n_bisect}" in hdr


#: The layers of the package, bottom up: a module may import its own layer's modules and those below,
#: never one above (the CLI sits on top of everything).
LAYERS = [
    ("contract", {"wlgen", "wlgen.abi", "wlgen.exact", "wlgen.licence"}),
    ("frontend", "wlgen.frontend"),
    ("codegen", "wlgen.codegen"),
    ("backends", "wlgen.backends"),
    ("tools", ("wlgen.tools", "wlgen.targets")),  # targets/ (the package wlgen.targets): the firmware images
    ("cli", {"wlgen.cli", "wlgen.__main__", "wlgen.api"}),
]


def _module_name(path):
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _layer(mod):
    for i, (_, members) in enumerate(LAYERS):
        if isinstance(members, set) and mod in members:
            return i
        prefixes = (members,) if isinstance(members, str) else members if isinstance(members, tuple) else ()
        if any(mod == p or mod.startswith(p + ".") for p in prefixes):
            return i
    raise AssertionError(f"{mod}: in no layer of tests/test_architecture.py's LAYERS")


def _imports(path):
    """The wlgen modules a file imports (absolute or relative; a name imported from a package counts as
    its module when there is one), and whether each import sits at module level."""
    mod = _module_name(path)
    pkg = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    tree = ast.parse(path.read_text())
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = pkg.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([base] if base else []))
            if base == "wlgen" or base.startswith("wlgen."):
                for a in node.names:
                    sub = f"{base}.{a.name}"
                    out.append(
                        (
                            sub
                            if (ROOT / (sub.replace(".", "/") + ".py")).exists()
                            or (ROOT / sub.replace(".", "/")).is_dir()
                            else base,
                            node.col_offset == 0,
                        )
                    )
        elif isinstance(node, ast.Import):
            out += [(a.name, node.col_offset == 0) for a in node.names if a.name.startswith("wlgen")]
    return mod, out


def _package_graph():
    graph = {}
    for p in sorted((ROOT / "wlgen").rglob("*.py")):
        mod, deps = _imports(p)
        graph[mod] = {d for d, _ in deps if d != mod}
    return graph


def test_package_imports_form_a_dag():
    graph = _package_graph()
    graph = {m: {d for d in deps if d in graph} for m, deps in graph.items()}
    state = {}

    def visit(m, path):
        if state.get(m) == 1:
            raise AssertionError("import circle: " + " -> ".join(path + [m]))
        if state.get(m) == 2:
            return
        state[m] = 1
        for d in sorted(graph[m]):
            visit(d, path + [m])
        state[m] = 2

    for m in sorted(graph):
        visit(m, [])


def _upward(graph: dict) -> list:
    """The imports of a module graph that go up a layer."""
    return sorted(
        f"{m} ({LAYERS[_layer(m)][0]}) imports {d} ({LAYERS[_layer(d)][0]})"
        for m, deps in graph.items()
        for d in deps
        if _layer(d) > _layer(m)
    )


def test_layers_import_only_downwards():
    """contract < frontend < codegen < backends < tools < cli: the compiler never uses a backend or a tool,
    the front end nothing but the contract."""
    bad = _upward(_package_graph())
    assert not bad, "\n".join(bad)


def test_layer_check_sees_a_violation():
    """The layer test itself: a codegen module importing a tool, or the front end importing the compiler, is
    reported; the same imports the other way round are not."""
    assert _upward({"wlgen.codegen.emit_c": {"wlgen.tools.plot"}}) == [
        "wlgen.codegen.emit_c (codegen) imports wlgen.tools.plot (tools)"
    ]
    assert _upward({"wlgen.frontend.model": {"wlgen.codegen.kinematics", "wlgen.abi"}}) == [
        "wlgen.frontend.model (frontend) imports wlgen.codegen.kinematics (codegen)"
    ]
    assert _upward({"wlgen.tools.plot": {"wlgen.codegen.emit_c"}, "wlgen.cli": {"wlgen.tools.plot"}}) == []


#: The only imports inside functions (module, function) -> the modules they import: the optional heavy
#: dependencies, each behind one function (matplotlib for plot's pictures, MuJoCo for the physics world).
#: Everything else is imported at the top of its module.
FUNCTION_IMPORTS = {
    ("wlgen.tools.plot", "_matplotlib"): {
        "matplotlib",
        "matplotlib.pyplot",
        "matplotlib.figure",
        "matplotlib.gridspec",
        "matplotlib.lines",
        "matplotlib.patches",
    },
    ("wlgen.tools.world_mujoco", "load_mujoco"): {"mujoco"},
}
#: The CLI's one lazy import (importlib.import_module): each command's module, when the command runs, so that
#: `wlgen info` and a vehicle file's errors need neither CasADi, Jinja nor NumPy (the test below).
#: And the package's re-export of the Python API (wlgen.load, ...: wlgen.api on first use, PEP 562), which keeps
#: `import wlgen` light and the contract layer's imports below the API's.
DYNAMIC_IMPORTS = {("wlgen.cli", "_command"), ("wlgen", "__getattr__")}


def _function_imports(path):
    """[(function, imported module, is a dynamic import)] of a file: every import statement inside a function
    (at any depth, methods too) and every call of importlib.import_module or __import__ anywhere."""
    out = []

    def walk(node, func):
        for child in ast.iter_child_nodes(node):
            inner = child.name if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)) else func
            if func is not None and isinstance(child, ast.Import):
                out.extend((func, a.name, False) for a in child.names)
            elif func is not None and isinstance(child, ast.ImportFrom):
                base = "." * child.level + (child.module or "")
                out.extend(
                    (func, f"{base}.{a.name}" if base != "." * child.level else base + a.name, False)
                    for a in child.names
                )
            elif isinstance(child, ast.Call):
                f = child.func
                name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
                if name in ("import_module", "__import__"):
                    out.append((func, ast.unparse(child.args[0]) if child.args else "?", True))
            walk(child, inner)

    walk(ast.parse(path.read_text()), None)
    return out


def test_imports_sit_at_module_top():
    """Every import of the package (wlgen/ and targets/, the package wlgen.targets) at the top of its module,
    but FUNCTION_IMPORTS and the CLI's DYNAMIC_IMPORTS."""
    found, dynamic = {}, set()
    files = sorted((ROOT / "wlgen").rglob("*.py")) + sorted((ROOT / "targets").glob("*.py"))
    for p in files:
        mod = _module_name(p)
        mod = f"wlgen.{mod}" if mod.split(".")[0] == "targets" else mod
        for func, name, is_dynamic in _function_imports(p):
            if is_dynamic:
                dynamic.add((mod, func))
            else:
                found.setdefault((mod, func), set()).add(name)
    assert found == FUNCTION_IMPORTS, "imports inside functions (move them to the module's top): " + "; ".join(
        f"{m}.{f}: {', '.join(sorted(n))}" for (m, f), n in sorted(found.items()) if FUNCTION_IMPORTS.get((m, f)) != n
    )
    assert dynamic == DYNAMIC_IMPORTS, sorted(dynamic)


def test_function_import_check_sees_one(tmp_path):
    """The check itself: an import inside a method, a nested function and a dynamic import are all found."""
    p = tmp_path / "m.py"
    p.write_text(
        "import os\nclass A:\n    def f(self):\n        def g():\n            from x import y\n"
        "        import z\n        return __import__('w')\n"
    )
    assert sorted(_function_imports(p)) == [("f", "'w'", True), ("f", "z", False), ("g", "x.y", False)]


BLOCK = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in ('casadi', 'jinja2', 'numpy'):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, Block())
from wlgen import cli
sys.exit(cli.main(sys.argv[1:]))
"""


def test_info_and_vehicle_errors_need_neither_casadi_nor_jinja(tmp_path):
    r = subprocess.run(
        [sys.executable, "-c", BLOCK, "info", "vehicles/car4.yaml"], capture_output=True, text=True, cwd=ROOT
    )
    assert r.returncode == 0 and "class: partially steered" in r.stdout, r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nwheel_diameter: -1\naxles: []\n")
    r = subprocess.run([sys.executable, "-c", BLOCK, "info", str(bad)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "bad.yaml:2" in r.stderr and "Traceback" not in r.stderr, r.stderr
    # A command that needs CasADi says what is missing, once, without a traceback.
    r = subprocess.run(
        [sys.executable, "-c", BLOCK, "generate", "vehicles/car4.yaml", "-o", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 1 and "Traceback" not in r.stderr and "not installed" in r.stderr, r.stderr


def test_second_vehicle_flash(tmp_path):
    """What a vehicle adds to a firmware that already has the library (Cortex-M4F, -Os): <= 3 KiB for six wheels."""
    t = __import__("wlgen.tools.toolchains", fromlist=["TARGETS"]).TARGETS["cortex-m4f"]
    problem = __import__("wlgen.tools.toolchains", fromlist=["probe"]).probe(t)
    if problem:
        import os

        if os.environ.get("CI"):
            pytest.fail(f"{t.title}: {problem}: CI must run this test")
        pytest.skip(f"{t.title}: {problem}")
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "wlgen.tools.size",
            *[str(ROOT / "generated" / n) for n in VEHICLES],
            "--target",
            "cortex-m4f",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    per = {}
    for line in r.stdout.splitlines():
        m = re.match(r"^(\w+)\s+Cortex-M4F\s+-Os\s+= per vehicle .*?\s(\d+)\s+(\d+)\s*$", line)
        if m:
            per[m.group(1)] = int(m.group(2))
    assert set(per) == set(VEHICLES), r.stdout
    print("\nflash a vehicle adds (bytes, Cortex-M4F -Os):", per)
    from conftest import vehicle

    for name, flash in per.items():
        if vehicle(name).n <= 6:
            assert flash <= 3072, (name, flash)
