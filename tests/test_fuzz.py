"""A short libFuzzer run over the public C API of two vehicles (the smoke test of tests/c/fuzz_api.c).

Longer campaigns: build the same way and run with -max_total_time=3600.
"""

import shutil
import subprocess

import pytest

from conftest import ROOT
from wlgen.codegen import cbuild


@pytest.mark.parametrize("name", ["rocky8", "asym3"])
def test_fuzz_public_api(name, tmp_path):
    if not shutil.which("clang"):
        pytest.skip("clang not installed (CI installs it)")
    src = ROOT / "generated" / name
    exe = tmp_path / "fuzz"
    r = subprocess.run(
        [
            "clang",
            "-std=c99",
            "-g",
            "-O1",
            "-fsanitize=fuzzer,address,undefined",
            "-fno-sanitize-recover=all",
            f"-DVEH={name}",
            f"-DVEH_U={name.upper()}",
            *cbuild.includes(src),
            f"-I{ROOT / 'targets'}",
            *map(str, cbuild.sources(src)),
            str(ROOT / "tests" / "c" / "fuzz_api.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0 and "fuzzer" in r.stderr and "cannot find" in r.stderr:
        pytest.skip("clang's libFuzzer runtime is not installed")
    assert r.returncode == 0, r.stderr
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    r = subprocess.run(
        [str(exe), "-max_total_time=8", "-seed=1", "-rss_limit_mb=1024", str(corpus)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    assert "Done" in r.stderr
