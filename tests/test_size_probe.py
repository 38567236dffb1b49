"""`wlgen size` on a machine with a half-installed toolchain: the targets that work are measured, the
broken one is named with its Debian package, exit 0; `--target` naming it exits 1.  The test suite
skips (or under CI fails) a target by the same probe."""

import dataclasses
import shutil

import pytest

from conftest import ROOT, need_target
from wlgen.tools import size, toolchains


def fake_target(tmp_path, name="fakerv"):
    """A toolchain whose compiler runs but whose C library is absent (gcc -nostdinc: no <math.h>)."""
    cc = shutil.which("gcc")
    if cc is None:
        pytest.skip("no host gcc to build the fake toolchain from")
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / f"{name}-gcc").write_text(f'#!/bin/sh\nexec {cc} -nostdinc "$@"\n')
    (bin_dir / f"{name}-gcc").chmod(0o755)
    for tool in ("nm", "size"):
        (bin_dir / f"{name}-{tool}").symlink_to(shutil.which(tool))
    return toolchains.Target(name, "Fake RV32", str(bin_dir / f"{name}-"), (), ("gcc-fake-elf", "libc-fake-elf"), False)


def test_probe_finds_a_missing_c_library_and_a_missing_compiler(tmp_path):
    t = fake_target(tmp_path)
    problem = toolchains.probe(t)
    assert problem and "math.h" in problem and "apt-get install libc-fake-elf" in problem, problem
    gone = dataclasses.replace(t, name="gone", prefix=str(tmp_path / "nowhere-"))
    problem = toolchains.probe(gone)
    assert "nowhere-gcc" in problem and "apt-get install gcc-fake-elf libc-fake-elf" in problem, problem
    assert not t.available() and not gone.available()


def test_size_measures_the_working_targets_and_names_the_broken_one(tmp_path, monkeypatch, capsys):
    m4 = need_target("cortex-m4f")
    fake = fake_target(tmp_path)
    monkeypatch.setattr(toolchains, "TARGETS", {"cortex-m4f": m4, fake.name: fake})
    folder = str(ROOT / "generated" / "diff2")
    rc = size.main([folder])
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert "Cortex-M4F" in out and "Fake RV32" not in out
    assert any(ln.split()[:4] == ["diff2", "Cortex-M4F", "-Os", "kinematics"] for ln in out.splitlines()), out
    assert err.count("\n") == 1 and "Fake RV32 not measured" in err and "apt-get install libc-fake-elf" in err, err
    # Named by --target: it must be measured, so its absence is an error.
    rc = size.main([folder, "--target", fake.name])
    out, err = capsys.readouterr()
    assert rc == 1 and out == "" and "Fake RV32 not measured" in err
    # Nothing works at all: exit 1 with every package to install.
    monkeypatch.setattr(toolchains, "TARGETS", {fake.name: fake})
    rc = size.main([folder])
    out, err = capsys.readouterr()
    assert rc == 1 and out == "" and "no working cross toolchain" in err


def test_the_suite_skips_or_fails_a_target_by_the_same_probe(tmp_path, monkeypatch):
    import test_targets

    fake = fake_target(tmp_path)
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception, match="math.h"):
        test_targets.require_target(fake)
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="CI must run this test"):
        test_targets.require_target(fake)
