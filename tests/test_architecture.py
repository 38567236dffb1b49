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
from wlgen import abi, cbuild, library

CSRC = ROOT / "csrc"
COMPILERS = [cc for cc in ("gcc", "clang") if shutil.which(cc)]


def test_rendered_library_files_are_fresh():
    """csrc/wl_abi.h and csrc/wl_maps.h are what abi.py and the CasADi maps render (python3 -m wlgen.library --update)."""
    assert library.stale() == [], "run `python3 -m wlgen.library --update`"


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
        r = subprocess.run([cc, *flags, "-O2", f"-I{CSRC}", "-c", str(src), "-o", str(tmp_path / (src.stem + ".o"))],
                           capture_output=True, text=True)
        assert r.returncode == 0, (src.name, r.stderr)
    for hdr in sorted(CSRC.glob("*.h")):  # every header is self-contained
        (tmp_path / "h.c").write_text(f'#include "{hdr.name}"\n')
        r = subprocess.run([cc, *flags, f"-I{CSRC}", "-c", str(tmp_path / "h.c"), "-o", str(tmp_path / "h.o")],
                           capture_output=True, text=True)
        assert r.returncode == 0, (hdr.name, r.stderr)


def test_no_c_algorithm_in_templates():
    """Templates substitute and loop: no C control flow beyond the wrappers' one-line NULL check."""
    for tpl in sorted((ROOT / "templates").glob("*.jinja")):
        text = tpl.read_text()
        code = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
        loops = re.findall(r"\b(for|while|switch)\s*\(", code)
        assert not loops, (tpl.name, loops)
        ifs = [ln.strip() for ln in code.splitlines() if re.search(r"\bif\s*\(", ln)]
        allowed = ("if (out == NULL) {", "if (rt == NULL) {", "if (prev != NULL) {", "if (wl_steer_wheel(")
        assert all(ln.startswith(allowed) for ln in ifs), (tpl.name, ifs)


def test_python_rendering_of_the_maps_equals_casadi():
    """The Python planner's maps (cgen.python_function) evaluate the same graphs as casadi.Function."""
    from wlgen import cgen, kinematics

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
                    assert x == y or abs(x - y) <= 4e-16 * max(1.0, abs(y)) or (math.isnan(x) and math.isnan(y)), \
                        (name, args, a, b)


def test_planner_constants_come_from_the_contract():
    """The Python planner's tolerances are abi.PLANNER['double']; wl_abi.h holds both precisions' sets."""
    from wlgen import plan2arc

    t = abi.PLANNER["double"]
    assert (plan2arc.N_BISECT, plan2arc.RHO_TOL_ABS, plan2arc.RHO_TOL_REL, plan2arc.HEADING_SNAP,
            plan2arc.TIE_REL, plan2arc.NUDGES) == (t.n_bisect, t.rho_tol_abs, t.rho_tol_rel, t.heading_snap,
                                                   t.tie_rel, t.nudges)
    hdr = (CSRC / "wl_abi.h").read_text()
    for prec in ("double", "float"):
        assert f"#define WL_P2A_N_BISECT {abi.PLANNER[prec].n_bisect}" in hdr


def _imports(path):
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level:
            mod = node.module or ""
            out |= {mod.split(".")[0]} if mod else {a.name for a in node.names}
    return out - {""}


def test_package_imports_form_a_dag():
    mods = {p.stem: _imports(p) for p in (ROOT / "wlgen").glob("*.py") if p.stem != "__init__"}
    graph = {m: {d for d in deps if d in mods} for m, deps in mods.items()}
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
    r = subprocess.run([sys.executable, "-c", BLOCK, "info", "vehicles/car4.yaml"], capture_output=True, text=True,
                       cwd=ROOT)
    assert r.returncode == 0 and "class: partially steered" in r.stdout, r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nwheel_diameter: -1\naxles: []\n")
    r = subprocess.run([sys.executable, "-c", BLOCK, "info", str(bad)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "bad.yaml:2" in r.stderr and "Traceback" not in r.stderr, r.stderr
    # A command that needs CasADi says what is missing, once, without a traceback.
    r = subprocess.run([sys.executable, "-c", BLOCK, "generate", "vehicles/car4.yaml", "-o", str(tmp_path / "o")],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 1 and "Traceback" not in r.stderr and "not installed" in r.stderr, r.stderr


def test_second_vehicle_flash(tmp_path):
    """What a vehicle adds to a firmware that already has the library (Cortex-M4F, -Os): <= 3 KiB for six wheels."""
    t = __import__("wlgen.size", fromlist=["TARGETS"]).TARGETS["cortex-m4f"]
    problem = __import__("wlgen.size", fromlist=["probe"]).probe(t)
    if problem:
        import os
        if os.environ.get("CI"):
            pytest.fail(f"{t.title}: {problem}: CI must run this test")
        pytest.skip(f"{t.title}: {problem}")
    r = subprocess.run([sys.executable, "-m", "wlgen.size", *[str(ROOT / "generated" / n) for n in VEHICLES],
                        "--target", "cortex-m4f"], capture_output=True, text=True, cwd=ROOT, timeout=600)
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
