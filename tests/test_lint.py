"""The Python's tooling (CONTRIBUTING.md, "Lint and format"): ruff's lint and format are clean with the
configuration in pyproject.toml, mypy passes on its configured files, and every public function and method of
the package has annotations on all its parameters and its return."""

import ast
import os
import subprocess
import sys

import pytest

from conftest import ROOT, need, need_tools


def _run(cmd):
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)


def test_ruff_check():
    need_tools(["ruff"], "ruff")
    r = _run(["ruff", "check", "--no-cache"])
    assert r.returncode == 0, r.stdout + r.stderr


def test_ruff_format():
    need_tools(["ruff"], "ruff")
    r = _run(["ruff", "format", "--check", "--no-cache"])
    assert r.returncode == 0, r.stdout + r.stderr


def test_mypy():
    try:
        import mypy  # noqa: F401
    except ImportError:
        need("mypy not installed", "mypy")
    # the files and the options are pyproject.toml's [tool.mypy]; no cache left in the checkout
    r = _run([sys.executable, "-m", "mypy", "--cache-dir", os.devnull])
    assert r.returncode == 0, r.stdout + r.stderr


def unannotated(path, root=ROOT):
    """'file:line: name (what is missing)' for every public function or method in the file (a name not starting
    with '_', at module level or in a class, at any depth of classes) that lacks the annotation of a parameter
    (self or cls of a method excepted) or of its return."""
    tree = ast.parse(path.read_text(), str(path))
    out = []

    def visit(body, in_class):
        for node in body:
            if isinstance(node, ast.ClassDef):
                visit(node.body, True)
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not node.name.startswith("_"):
                a = node.args
                params = a.posonlyargs + a.args
                static = any(isinstance(d, ast.Name) and d.id == "staticmethod" for d in node.decorator_list)
                if in_class and not static and params:
                    params = params[1:]
                params = params + a.kwonlyargs + [x for x in (a.vararg, a.kwarg) if x]
                missing = [p.arg for p in params if p.annotation is None]
                if node.returns is None:
                    missing.append("return")
                if missing:
                    out.append(f"{path.relative_to(root)}:{node.lineno}: {node.name} ({', '.join(missing)})")

    visit(tree.body, False)
    return out


def test_public_functions_are_annotated():
    files = sorted((ROOT / "wlgen").rglob("*.py"))
    assert len(files) > 20
    missing = [line for p in files for line in unannotated(p)]
    assert not missing, "public functions without annotations:\n" + "\n".join(missing)


def test_the_annotation_walker_reports(tmp_path):
    """The walker itself: what it must report, and what it must let pass."""
    sample = (
        "def a(x): return x\n"
        "def b(x: int): return x\n"
        "def c(x: int) -> int: return x\n"
        "def _d(x): return x\n"
        "class K:\n"
        "    def m(self, y) -> None: pass\n"
        "    def n(self, *a: int, **k: int) -> None: pass\n"
        "    @staticmethod\n"
        "    def s(z) -> None: pass\n"
    )
    (tmp_path / "sample.py").write_text(sample)

    got = unannotated(tmp_path / "sample.py", tmp_path)
    assert [g.split(": ", 1)[1] for g in got] == ["a (x, return)", "b (return)", "m (y)", "s (z)"], got


if __name__ == "__main__":
    sys.exit(pytest.main([__file__]))
