"""`wlgen generate` removes only what it was asked about: left-overs in the folders of the vehicles it names
(and in wl/ once no other vehicle is listed), the rest only with --prune; `--check`'s advice is the exact command
that rewrites what is stale and deletes nothing else; `--check` and `wlgen verify`'s fresh check agree."""

import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time

import pytest

from conftest import ROOT

MANIFEST = ".wlgen-manifest"
CAR4, ROCKY8, DIFF2 = "vehicles/car4.yaml", "vehicles/rocky8.yaml", "vehicles/diff2.yaml"


def cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "wlgen.cli", *args], capture_output=True, text=True, cwd=ROOT, timeout=300
    )


def state(root):
    """{rel: (bytes, mtime_ns)} of every file under root."""
    return {
        p.relative_to(root).as_posix(): (p.read_bytes(), p.stat().st_mtime_ns)
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def age(root, seconds=1000):
    t = time.time() - seconds
    for p in root.rglob("*"):
        if p.is_file():
            os.utime(p, (t, t))


def manifest(root):
    return dict(reversed(ln.split("  ", 1)) for ln in (root / MANIFEST).read_text().splitlines())


def list_in_manifest(root, rel, data: bytes):
    """rel written with data and listed in the manifest, as an older wlgen that generated it would leave it."""
    (root / rel).parent.mkdir(parents=True, exist_ok=True)
    (root / rel).write_bytes(data)
    lines = (root / MANIFEST).read_text().splitlines()
    lines.append(f"{hashlib.sha256(data).hexdigest()}  {rel}")
    (root / MANIFEST).write_text("".join(ln + "\n" for ln in sorted(lines, key=lambda ln: ln.split("  ", 1)[1])))


def advice(stderr):
    m = re.search(r"\(run: (.+?)(?:\)$|; )", stderr.strip())
    assert m, stderr
    return shlex.split(m.group(1))


def test_a_run_naming_fewer_vehicles_leaves_the_others_alone(tmp_path):
    out = tmp_path / "fw"
    assert cli("generate", CAR4, ROCKY8, "-o", str(out)).returncode == 0
    age(out)
    before = state(out)
    r = cli("generate", CAR4, "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert "removed" not in r.stdout and r.stderr == ""
    assert state(out) == before  # rocky8/ byte for byte, every mtime, and the manifest still listing rocky8
    # Both are still generate's: fresh for car4, for rocky8 and for both.
    for vehicles in ([CAR4], [ROCKY8], [CAR4, ROCKY8]):
        r = cli("generate", "--check", *vehicles, "-o", str(out))
        assert (r.returncode, r.stdout, r.stderr) == (0, "", ""), (vehicles, r.stdout, r.stderr)
    # --prune: the vehicles not named are dropped; --check --prune names them first, and its advice is --prune.
    r = cli("generate", "--check", "--prune", CAR4, "-o", str(out))
    assert r.returncode == 1
    rocky = sorted(rel for rel in before if rel.startswith("rocky8/"))
    assert r.stdout.splitlines() == [
        # library.json (PlatformIO's): the folder's library no longer has rocky8's include folder
        f"{out}: stale: library.json (differs from what this wlgen generates; run wlgen generate)",
        f"{out}: stale: {MANIFEST} (generate's list of the files it wrote)",
    ] + [f"{out}: left over: {rel} (generate no longer writes it; wlgen generate --prune removes it)" for rel in rocky]
    assert advice(r.stderr) == ["wlgen", "generate", "--prune", CAR4, "-o", str(out)]
    r = cli("generate", "--prune", CAR4, "-o", str(out))
    assert r.returncode == 0 and {f"removed: {out / rel}" for rel in rocky} <= set(r.stdout.splitlines())
    assert not (out / "rocky8").exists() and not any(rel.startswith("rocky8/") for rel in manifest(out))
    assert cli("generate", "--check", "--prune", CAR4, "-o", str(out)).returncode == 0
    after = state(out)
    mine = (MANIFEST, "library.json")  # library.json: PlatformIO's manifest of the folder, now without rocky8
    assert {rel: v for rel, v in after.items() if rel not in mine} == {
        rel: v for rel, v in before.items() if rel not in mine and not rel.startswith("rocky8/")
    }
    assert b"-Irocky8" in before["library.json"][0] and b"-Irocky8" not in after["library.json"][0]


def test_left_overs_are_removed_in_the_named_folders_only(tmp_path):
    """A file an older wlgen wrote into a vehicle's folder and this one no longer writes: removed by a run
    naming that vehicle; in the folder of a vehicle not named it stays, listed, until a run names it."""
    out = tmp_path / "fw"
    assert cli("generate", CAR4, ROCKY8, "-o", str(out)).returncode == 0
    list_in_manifest(out, "car4/car4_old.c", b"/* car4, older wlgen */\n")
    list_in_manifest(out, "rocky8/rocky8_old.c", b"/* rocky8, older wlgen */\n")
    r = cli("generate", "--check", CAR4, "-o", str(out))
    assert r.returncode == 1 and r.stdout.splitlines() == [
        f"{out}: stale: {MANIFEST} (generate's list of the files it wrote)",
        f"{out}: left over: car4/car4_old.c (generate no longer writes it; wlgen generate removes it)",
    ], r.stdout
    r = cli("generate", CAR4, "-o", str(out))
    assert r.returncode == 0 and f"removed: {out / 'car4' / 'car4_old.c'}" in r.stdout.splitlines()
    assert not (out / "car4" / "car4_old.c").exists()
    assert (out / "rocky8" / "rocky8_old.c").read_bytes() == b"/* rocky8, older wlgen */\n"
    assert "rocky8/rocky8_old.c" in manifest(out) and "car4/car4_old.c" not in manifest(out)
    assert cli("generate", "--check", CAR4, "-o", str(out)).returncode == 0
    r = cli("generate", "--check", ROCKY8, "-o", str(out))
    assert r.returncode == 1 and "left over: rocky8/rocky8_old.c" in r.stdout
    assert cli("generate", ROCKY8, "-o", str(out)).returncode == 0
    assert not (out / "rocky8" / "rocky8_old.c").exists()
    assert cli("generate", "--check", CAR4, ROCKY8, "-o", str(out)).returncode == 0


def test_library_left_overs_stay_while_another_vehicle_is_listed(tmp_path):
    out = tmp_path / "fw"
    assert cli("generate", CAR4, ROCKY8, "-o", str(out)).returncode == 0
    list_in_manifest(out, "wl/wl_old.c", b"/* the library of an older wlgen */\n")
    # car4 alone: rocky8/ (generated with that library) could still need it: kept, listed, warned about.
    for args in (["--check", CAR4], [CAR4]):
        r = cli("generate", *args, "-o", str(out))
        assert r.returncode == 0 and re.fullmatch(r"(unchanged: \d+ file\(s\) in .*\n)?", r.stdout), (args, r.stdout)
        assert f"{out / 'wl' / 'wl_old.c'}: the library no longer has it, kept: {out} also holds rocky8/" in r.stderr
    assert (out / "wl" / "wl_old.c").exists() and "wl/wl_old.c" in manifest(out)
    # Every vehicle the manifest lists named: no vehicle left that could include it.
    r = cli("generate", "--check", CAR4, ROCKY8, "-o", str(out))
    assert r.returncode == 1 and "left over: wl/wl_old.c (generate no longer writes it" in r.stdout
    assert advice(r.stderr) == ["wlgen", "generate", CAR4, ROCKY8, "-o", str(out)]
    r = cli("generate", CAR4, ROCKY8, "-o", str(out))
    assert r.returncode == 0 and f"removed: {out / 'wl' / 'wl_old.c'}" in r.stdout
    # With --prune too (car4 alone: rocky8 goes, and the library's left-over with it).
    list_in_manifest(out, "wl/wl_old.c", b"/* the library of an older wlgen */\n")
    r = cli("generate", "--prune", CAR4, "-o", str(out))
    assert r.returncode == 0 and f"removed: {out / 'wl' / 'wl_old.c'}" in r.stdout and not (out / "rocky8").exists()
    assert cli("generate", "--check", "--prune", CAR4, "-o", str(out)).returncode == 0


@pytest.mark.parametrize("prune", [False, True], ids=["scoped", "prune"])
def test_the_advice_rewrites_exactly_what_is_stale_and_touches_nothing_else(tmp_path, prune):
    out = tmp_path / "fw"
    assert cli("generate", CAR4, ROCKY8, DIFF2, "-o", str(out)).returncode == 0
    list_in_manifest(out, "car4/car4_old.h", b"/* older */\n")  # left over, car4's
    list_in_manifest(out, "diff2/diff2_old.h", b"/* older */\n")  # left over, diff2's (not named)
    (out / "car4" / "car4.c").write_text("/* edited */\n")  # stale
    (out / "car4" / "car4.h").unlink()  # missing
    (out / "car4" / ".car4.c.wlgen-tmp-0badf00d").write_text("half")  # an interrupted run's
    (out / "rocky8" / "rocky8.c").write_text("/* edited, rocky8 not named */\n")
    (out / "diff2" / "diff2.c").write_text("/* edited, diff2 not named */\n")
    (out / "notes.txt").write_text("mine\n")
    age(out)
    before = state(out)
    check = ["generate", "--check", *(["--prune"] if prune else []), CAR4, ROCKY8, "-o", str(out)]
    r = cli(*check)
    assert r.returncode == 1
    named = {ln.split(": ", 2)[2].split(" ")[0] for ln in r.stdout.splitlines()}
    expect = {
        "car4/car4.c",
        "car4/car4.h",
        "car4/car4_old.h",
        "car4/.car4.c.wlgen-tmp-0badf00d",
        MANIFEST,
        "rocky8/rocky8.c",
    }
    if prune:  # diff2's files: listed and unchanged ones left over, the edited one to be removed by hand
        expect |= {rel for rel in before if rel.startswith("diff2/")}
        expect.add("library.json")  # PlatformIO's manifest of the folder: without diff2's include folder
    assert named == expect, r.stdout
    cmd = advice(r.stderr)
    assert cmd == ["wlgen", "generate", *(["--prune"] if prune else []), CAR4, ROCKY8, "-o", str(out)]
    assert state(out) == before  # --check wrote nothing
    r = cli(*cmd[1:])
    assert r.returncode == 0, r.stderr
    r = cli(*check)
    if prune:  # only what generate never removes is left: diff2.c, edited since wlgen wrote it
        assert r.returncode == 1 and r.stdout.splitlines() == [
            f"{out}: left over: diff2/diff2.c (written by wlgen, edited since; generate no longer writes it: "
            f"remove it by hand)"
        ], r.stdout
        assert "(1 of them generate never removes: remove them by hand)" in r.stderr and "run:" not in r.stderr
    else:
        assert (r.returncode, r.stdout, r.stderr) == (0, "", "")
    after = state(out)
    for rel in set(before) - named:  # everything --check did not name: byte for byte, and its mtime
        assert after.get(rel) == before[rel], rel
    removed = {"car4/car4_old.h", "car4/.car4.c.wlgen-tmp-0badf00d"}  # the left-overs, nothing else
    if prune:
        removed |= {rel for rel in before if rel.startswith("diff2/") and rel != "diff2/diff2.c"}
    assert set(before) - set(after) == removed


# ---------------------------------------------------------------------------------------------------------
# --check and wlgen verify agree on every folder
# ---------------------------------------------------------------------------------------------------------


def _folders(tmp_path):
    """(name, folder) of a range of folders around car4 (and rocky8 beside it)."""
    base = tmp_path / "base"
    assert cli("generate", CAR4, ROCKY8, "-o", str(base)).returncode == 0
    edits = {
        "fresh": lambda d: None,
        "rocky8-edited": lambda d: (d / "rocky8" / "rocky8.c").write_text("/* x */\n"),
        "rocky8-gone": lambda d: shutil.rmtree(d / "rocky8"),
        "car4-edited": lambda d: (d / "car4" / "car4.c").write_text("/* x */\n"),
        "car4-missing": lambda d: (d / "car4" / "car4.h").unlink(),
        "wl-edited": lambda d: (d / "wl" / "wl_runtime.c").write_text("/* x */\n"),
        "no-manifest": lambda d: (d / MANIFEST).unlink(),
        "manifest-edited": lambda d: (d / MANIFEST).write_text((d / MANIFEST).read_text()[:-200]),
        "foreign-car4": lambda d: (d / "car4" / "extra.c").write_text("int x;\n"),
        "foreign-rocky8": lambda d: (d / "rocky8" / "extra.c").write_text("int x;\n"),
        "tmp-top": lambda d: (d / "..wlgen-manifest.wlgen-tmp-00000000").write_text("x"),
        "tmp-rocky8": lambda d: (d / "rocky8" / ".rocky8.c.wlgen-tmp-00000000").write_text("x"),
        "old-car4": lambda d: list_in_manifest(d, "car4/car4_old.c", b"x\n"),
        "old-rocky8": lambda d: list_in_manifest(d, "rocky8/rocky8_old.c", b"x\n"),
        "old-wl": lambda d: list_in_manifest(d, "wl/wl_old.c", b"x\n"),
    }
    out = []
    for name, edit in edits.items():
        d = tmp_path / name
        shutil.copytree(base, d)
        edit(d)
        out.append((name, d))
    return out


def check_in_process(*args):
    """`wlgen generate --check ARGS` in this process (the same code as the command, without the start-up)."""
    import contextlib
    import io

    from wlgen.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(["generate", "--check", *args])
    return rc, out.getvalue()


def test_verify_fresh_agrees_with_check_on_every_folder(tmp_path):
    sys.path.insert(0, str(ROOT))
    from wlgen.frontend.model import load_vehicle
    from wlgen.tools import verify

    for vehicles in ([CAR4], [CAR4, ROCKY8]):
        models = [load_vehicle(str(ROOT / p), p) for p in vehicles]
        for name, d in _folders(tmp_path / "-".join(os.path.basename(p)[:-5] for p in vehicles)):
            rc, stdout = check_in_process(*vehicles, "-o", str(d))
            check = [ln[len(f"{d}: ") :] for ln in stdout.splitlines()]
            per_vehicle = verify.freshness_by_vehicle(models, d)
            assert sorted({ln for lines in per_vehicle.values() for ln in lines}) == sorted(check), (name, vehicles)
            assert (rc == 0) == all(not lines for lines in per_vehicle.values()), (name, vehicles)
            assert verify.freshness(models, d) == check, (name, vehicles)


@pytest.mark.parametrize("edit", ["rocky8-beside", "no-manifest"])
def test_wlgen_verify_fresh_case_is_generate_check(tmp_path, edit):
    """Through the command: `wlgen verify car4 --generated DIR`'s fresh case passes exactly when
    `wlgen generate --check car4 -o DIR` does (a folder also holding rocky8: fresh for car4 in both;
    without its manifest: stale in both)."""
    out = tmp_path / "fw"
    assert cli("generate", CAR4, ROCKY8, "-o", str(out)).returncode == 0
    if edit == "no-manifest":
        (out / MANIFEST).unlink()
    check = cli("generate", "--check", CAR4, "-o", str(out))
    r = cli("verify", CAR4, "--generated", str(out), "--commands", "20", "--json")
    fresh = [c for c in json.loads(r.stdout)["cases"] if c["check"] == "fresh"]
    assert len(fresh) == 1
    assert fresh[0]["ok"] == (check.returncode == 0) == (edit == "rocky8-beside"), (fresh, check.stdout)
