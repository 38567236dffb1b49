"""`wlgen generate` on a folder that already exists: only changed files written, left-overs removed (with
--prune those of vehicles not named too), foreign files kept, atomic writes (a killed run leaves each file old
or new), `--check` and `--list-outputs`."""

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time

from conftest import ROOT

MANIFEST = ".wlgen-manifest"


def cli(*args, **kw):
    return subprocess.run(
        [sys.executable, "-m", "wlgen.cli", *args], capture_output=True, text=True, cwd=ROOT, timeout=300, **kw
    )


def files_of(root):
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def age(root, seconds=1000):
    """Set every file's mtime into the past: a rewrite then shows whatever the file system's granularity."""
    t = time.time() - seconds
    for p in root.rglob("*"):
        if p.is_file():
            os.utime(p, (t, t))
    return {p.relative_to(root).as_posix(): p.stat().st_mtime_ns for p in root.rglob("*") if p.is_file()}


def modified_diff2(tmp_path, diameter="0.25"):
    """diff2.yaml with another wheel diameter: the same file names, other contents."""
    text = (ROOT / "vehicles" / "diff2.yaml").read_text()
    lines = [("wheel_diameter: " + diameter) if ln.startswith("wheel_diameter:") else ln for ln in text.splitlines()]
    assert lines != text.splitlines()
    f = tmp_path / "diff2.yaml"
    f.write_text("\n".join(lines) + "\n")
    return str(f)


def test_fresh_folder_checks_clean_and_a_second_run_touches_nothing(tmp_path):
    out = tmp_path / "out"
    r = cli("generate", "vehicles/diff2.yaml", "vehicles/car4.yaml", "-o", str(out))
    assert r.returncode == 0, r.stderr
    written = set(r.stdout.split())
    on_disk = files_of(out)
    assert written == {str(out / rel) for rel in on_disk}
    # The manifest: sha256sum format, every file generate wrote with its hash (computed here independently).
    lines = (out / MANIFEST).read_text().splitlines()
    listed = dict(reversed(ln.split("  ", 1)) for ln in lines)
    assert set(listed) == set(on_disk) - {MANIFEST}
    assert all(listed[rel] == hashlib.sha256(on_disk[rel]).hexdigest() for rel in listed)
    if shutil.which("sha256sum"):
        assert subprocess.run(["sha256sum", "--quiet", "--strict", "-c", MANIFEST], cwd=out).returncode == 0
    r = cli("generate", "--check", "vehicles/diff2.yaml", "vehicles/car4.yaml", "-o", str(out))
    assert (r.returncode, r.stdout, r.stderr) == (0, "", "")
    r = cli("generate", "vehicles/diff2.yaml", "vehicles/car4.yaml", "-o", str(out))
    assert r.returncode == 0 and r.stdout == f"unchanged: {len(on_disk)} file(s) in {out}\n", r.stdout
    assert files_of(out) == on_disk


def test_unchanged_files_keep_their_mtime_and_only_changed_ones_are_rewritten(tmp_path):
    out = tmp_path / "out"
    assert cli("generate", "vehicles/diff2.yaml", "vehicles/car4.yaml", "-o", str(out)).returncode == 0
    before = age(out)
    r = cli("generate", "vehicles/diff2.yaml", "vehicles/car4.yaml", "-o", str(out))
    assert r.returncode == 0
    after = {p.relative_to(out).as_posix(): p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    assert after == before  # nothing rewritten
    # A changed vehicle: exactly its own files (and the manifest) are rewritten; wl/ and car4/ keep their mtime.
    old = files_of(out)
    r = cli("generate", modified_diff2(tmp_path), "vehicles/car4.yaml", "-o", str(out))
    assert r.returncode == 0, r.stderr
    new = files_of(out)
    changed = {rel for rel in new if new[rel] != old[rel]}
    assert changed and all(rel.startswith("diff2/") or rel == MANIFEST for rel in changed), changed
    after = {p.relative_to(out).as_posix(): p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    assert {rel for rel in after if after[rel] != before[rel]} == changed
    assert set(r.stdout.splitlines()[:-1]) == {str(out / rel) for rel in changed}
    assert r.stdout.splitlines()[-1] == f"unchanged: {len(new) - len(changed)} file(s) in {out}"


def test_check_names_stale_missing_and_left_over_files_and_writes_nothing(tmp_path):
    out = tmp_path / "out"
    vehicles = ["vehicles/diff2.yaml", "vehicles/car4.yaml"]
    # Nothing there yet: every file missing, and --check creates nothing.
    r = cli("generate", "--check", *vehicles, "-o", str(out))
    assert r.returncode == 1 and not out.exists()
    assert f"{out}: missing: car4/car4.c" in r.stdout.splitlines() and f"{out}: missing: {MANIFEST}" in r.stdout
    assert "wlgen generate" in r.stderr
    assert cli("generate", *vehicles, "-o", str(out)).returncode == 0
    (out / "car4" / "car4.c").write_text("/* edited */\n")
    (out / "diff2" / "diff2.h").unlink()
    snapshot = files_of(out)
    # diff2 alone: car4's folder is not looked at ...
    r = cli("generate", "--check", "vehicles/diff2.yaml", "-o", str(out))
    assert r.returncode == 1 and r.stdout.splitlines() == [f"{out}: missing: diff2/diff2.h"], r.stdout
    r = cli("generate", "--check", "--prune", "vehicles/diff2.yaml", "-o", str(out))  # ... unless car4 is dropped
    assert r.returncode == 1
    lines = set(r.stdout.splitlines())
    assert f"{out}: missing: diff2/diff2.h" in lines
    assert any(ln.startswith(f"{out}: left over: car4/car4.h ") for ln in lines), lines
    assert any(ln.startswith(f"{out}: left over: car4/car4.c ") and "edited" in ln for ln in lines), lines
    r = cli("generate", "--check", *vehicles, "-o", str(out))
    assert r.returncode == 1
    lines = r.stdout.splitlines()
    assert f"{out}: stale: car4/car4.c (differs from what this wlgen generates; run wlgen generate)" in lines
    assert f"{out}: missing: diff2/diff2.h" in lines and len(lines) == 2, lines  # the manifest is right
    assert files_of(out) == snapshot  # --check wrote nothing
    assert cli("generate", *vehicles, "-o", str(out)).returncode == 0
    assert cli("generate", "--check", *vehicles, "-o", str(out)).returncode == 0


def test_files_no_longer_produced_are_removed_foreign_and_edited_ones_kept(tmp_path):
    out = tmp_path / "out"
    assert cli("generate", "vehicles/diff2.yaml", "vehicles/car4.yaml", "-o", str(out)).returncode == 0
    (out / "CMakeLists.txt").write_text("# the user's\n")  # beside the generated folders
    (out / "diff2" / "notes.txt").write_text("mine\n")
    (out / "diff2" / "extra.c").write_text("int extra;\n")  # foreign C in a generated folder
    r = cli("generate", "--prune", "vehicles/diff2.yaml", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert {f"removed: {out / 'car4' / n}" for n in ("car4.c", "car4.h", "car4_runtime.c", "car4_runtime.h")} <= set(
        r.stdout.splitlines()
    )
    assert not (out / "car4").exists()  # its folder emptied and removed
    assert (out / "CMakeLists.txt").read_text() == "# the user's\n" and (out / "diff2" / "notes.txt").exists()
    assert (out / "diff2" / "extra.c").read_text() == "int extra;\n"
    assert f"{out / 'diff2' / 'extra.c'}: not written by wlgen, kept" in r.stderr
    # --check: the foreign .c would be compiled with the folder, so the folder is not clean; the others are fine.
    r = cli("generate", "--check", "vehicles/diff2.yaml", "-o", str(out))
    assert (
        r.returncode == 1 and r.stdout.count("\n") == 1 and "left over: diff2/extra.c (not written by wlgen" in r.stdout
    )
    (out / "diff2" / "extra.c").unlink()
    assert cli("generate", "--check", "vehicles/diff2.yaml", "-o", str(out)).returncode == 0
    # A file generate wrote and the user edited is kept when it is no longer produced, and named.
    assert cli("generate", "vehicles/diff2.yaml", "vehicles/car4.yaml", "-o", str(out)).returncode == 0
    (out / "car4" / "car4.c").write_text("/* my changes */\n")
    r = cli("generate", "--prune", "vehicles/diff2.yaml", "-o", str(out))
    assert r.returncode == 0 and (out / "car4" / "car4.c").read_text() == "/* my changes */\n"
    assert not (out / "car4" / "car4.h").exists() and "edited since" in r.stderr
    # ... and stays named (by --check and every generate) until it is removed by hand.
    r = cli("generate", "--check", "--prune", "vehicles/diff2.yaml", "-o", str(out))
    assert r.returncode == 1 and r.stdout.splitlines() == [
        f"{out}: left over: car4/car4.c (written by wlgen, edited since; generate no longer writes it: "
        f"remove it by hand)"
    ], r.stdout
    assert "edited since" in cli("generate", "--prune", "vehicles/diff2.yaml", "-o", str(out)).stderr
    (out / "car4" / "car4.c").unlink()
    assert cli("generate", "--prune", "vehicles/diff2.yaml", "-o", str(out)).returncode == 0
    assert cli("generate", "--check", "--prune", "vehicles/diff2.yaml", "-o", str(out)).returncode == 0
    # A file the manifest never listed, at a path a vehicle once used, is not touched either.
    (out / "skid6").mkdir()
    (out / "skid6" / "skid6.c").write_text("/* not wlgen's */\n")
    assert cli("generate", "--prune", "vehicles/diff2.yaml", "-o", str(out)).returncode == 0
    assert (out / "skid6" / "skid6.c").exists()


def test_list_outputs_is_what_generate_writes(tmp_path):
    out = tmp_path / "out"
    vehicles = ["vehicles/rocky8.yaml", "vehicles/skid6.yaml"]
    r = cli("generate", "--list-outputs", *vehicles, "-o", str(out))
    assert r.returncode == 0 and not out.exists()
    listed = r.stdout.splitlines()
    assert len(listed) == len(set(listed))
    assert cli("generate", *vehicles, "-o", str(out)).returncode == 0
    assert set(listed) == {str(out / rel) for rel in files_of(out) if rel != MANIFEST}
    # Bad input: the one-line error and exit 2, as for generate.
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nwheel_diameter: -1\naxles: []\n")
    for mode in ("--list-outputs", "--check"):
        r = cli("generate", mode, str(bad), "-o", str(out))
        assert r.returncode == 2 and r.stdout == "" and "bad.yaml:2" in r.stderr and "Traceback" not in r.stderr


# A generate whose every os.write puts at most 256 bytes on disk and then pauses: a kill at any moment
# lands while some file is half written to its temporary file (or between files, or between rename and
# the next write).  The code under test is the real one; only the disk is slow.
SLOW = """
import os, sys, time
real_write = os.write
marked = []
def slow_write(fd, data):
    if not marked:
        marked.append(1)
        sys.stderr.write("writing\\n"); sys.stderr.flush()
    n = real_write(fd, bytes(memoryview(data)[:256]))
    sys.stderr.write("w\\n"); sys.stderr.flush()  # one line per write and per rename: the test kills
    time.sleep(0.002)                               # the run after the line it chose
    return n
real_replace = os.replace
def replace(src, dst):
    real_replace(src, dst)
    sys.stderr.write("r\\n"); sys.stderr.flush()
os.write = slow_write
os.replace = replace
from wlgen.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_killed_generate_leaves_every_file_old_or_new_never_partial(tmp_path):
    sys.path.insert(0, str(ROOT))
    from wlgen.codegen import outdir
    from wlgen.codegen.emit_c import outputs
    from wlgen.frontend.model import load_vehicle

    new_yaml = modified_diff2(tmp_path, "0.31")
    old_args = ["vehicles/diff2.yaml", "vehicles/car4.yaml"]  # the folder before: diff2 and car4
    new_args = ["--prune", new_yaml]  # the run that is killed: diff2 changed, car4 dropped
    old = {k: v.encode() for k, v in outputs([load_vehicle(str(ROOT / p), p) for p in old_args]).items()}
    new = {k: v.encode() for k, v in outputs([load_vehicle(new_yaml, "diff2.yaml")]).items()}
    assert any(old[k] != new[k] for k in new if k in old) and set(old) - set(new)
    pristine = tmp_path / "pristine"
    assert cli("generate", *old_args, "-o", str(pristine)).returncode == 0
    total = sum(len(v) for k, v in new.items() if old.get(k) != v)
    # A whole slow run, to learn its sequence of writes and renames; the kills then land after chosen
    # renames (a count of events, not a time: the same spread of outcomes on a loaded machine).
    calibrate = tmp_path / "calibrate"
    shutil.copytree(pristine, calibrate)
    r = subprocess.run(
        [sys.executable, "-c", SLOW, "generate", *new_args, "-o", str(calibrate)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    events = [ln for ln in r.stderr.splitlines() if ln in ("w", "r")]
    renames = [k + 1 for k, ln in enumerate(events) if ln == "r"]  # lines to read before the kill
    assert len(renames) >= 3 and total > 0, events
    kills = [0, *(renames[(i * (len(renames) - 2)) // 4] for i in range(5))]
    outcomes = set()
    for i, k in enumerate(kills):
        out = tmp_path / f"out{i}"
        shutil.copytree(pristine, out)
        p = subprocess.Popen(
            [sys.executable, "-c", SLOW, "generate", *new_args, "-o", str(out)],
            cwd=ROOT,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            assert p.stderr.readline() == "writing\n"
            for _ in range(k):
                if p.stderr.readline() not in ("w\n", "r\n"):
                    break
            os.kill(p.pid, signal.SIGKILL)
        finally:
            p.wait(timeout=60)
            p.stderr.close()
        on_disk = files_of(out)
        state = []
        for rel in sorted(set(old) | set(new)):
            got = on_disk.get(rel)
            if got is None:
                assert rel not in new, f"{rel}: missing after the kill"
                state.append("removed")
            elif rel in new and got == new[rel]:
                state.append("new")
            else:
                assert rel in old and got == old[rel], f"{rel}: neither the old nor the new contents (partial write)"
                state.append("old")
        outcomes.add(tuple(state))
        # The next generate completes the job: the folder is then exactly the new one, temporaries gone.
        r = cli("generate", *new_args, "-o", str(out))
        assert r.returncode == 0, r.stderr
        assert outdir.problems({k: v.decode() for k, v in new.items()}, str(out)) == []  # what --check runs
        assert not [p for p in out.rglob("*") if ".wlgen-tmp-" in p.name]
        assert set(files_of(out)) == set(new) | {MANIFEST}
    assert len(outcomes) >= 3, outcomes  # the kills landed at different points of the run
