"""Runs of `wlgen generate` into one folder at once: they take turns (an exclusive lock on the folder), so all
succeed and none removes another's temporary files; `--check` takes a shared lock and never sees a run half
way; the lock leaves no file behind, and its fallback (a lock file, where a folder cannot be locked) works."""

import os
import subprocess
import sys
import threading
import time

import pytest

from conftest import ROOT, VEHICLE_FILES

ALL = [f"vehicles/{p.name}" for p in VEHICLE_FILES]
PARALLEL = 8


def start(*args):
    return subprocess.Popen(
        [sys.executable, "-m", "wlgen.cli", *args], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def finish(procs):
    out = []
    for p in procs:
        stdout, stderr = p.communicate(timeout=600)
        out.append((p.returncode, stdout, stderr))
    return out


def check(vehicles, out):
    return subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "generate", "--check", *vehicles, "-o", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )


def no_temporaries(out):
    return not [p for p in out.rglob("*") if ".wlgen-tmp-" in p.name]


def test_parallel_runs_of_the_same_generate_all_succeed(tmp_path):
    for rnd in range(5):
        out = tmp_path / f"c{rnd}"
        if rnd % 2:  # an existing folder with work to do, as well as an empty one
            assert finish([start("generate", *ALL, "-o", str(out))])[0][0] == 0
            (out / "car4" / "car4.c").write_text("/* stale */\n")
            (out / ".wlgen-manifest").unlink()
        results = finish([start("generate", *ALL, "-o", str(out)) for _ in range(PARALLEL)])
        bad = [(rc, err) for rc, _, err in results if rc != 0]
        assert not bad, f"round {rnd}: {len(bad)} of {PARALLEL} failed: {bad[0]}"
        assert all("Traceback" not in err for _, _, err in results)
        r = check(ALL, out)
        assert (r.returncode, r.stdout, r.stderr) == (0, "", ""), (rnd, r.stdout)
        assert no_temporaries(out)
        assert sorted(p.name for p in out.iterdir()) == sorted(
            [".wlgen-manifest", "library.json", "wl"] + [p.stem for p in VEHICLE_FILES]
        )  # no lock file


SUBSETS = [
    ["car4"],
    ["rocky8"],
    ["diff2", "skid6"],
    ["asym3", "corner6"],
    ["car4", "rocky8", "diff2"],
    [p.stem for p in VEHICLE_FILES],
    ["corner6"],
    ["skid6", "asym3"],
]


def test_parallel_runs_with_different_vehicles_all_succeed_and_keep_every_vehicle(tmp_path):
    assert len(SUBSETS) == PARALLEL and set().union(*SUBSETS) == {p.stem for p in VEHICLE_FILES}
    for rnd in range(3):
        out = tmp_path / f"c{rnd}"
        order = SUBSETS[rnd:] + SUBSETS[:rnd]
        results = finish([start("generate", *[f"vehicles/{n}.yaml" for n in names], "-o", str(out)) for names in order])
        bad = [(names, rc, err) for names, (rc, _, err) in zip(order, results) if rc != 0]
        assert not bad, f"round {rnd}: {bad[0]}"
        assert not any(ln.startswith("removed:") for _, stdout, _ in results for ln in stdout.splitlines())
        r = check(ALL, out)  # every vehicle's files there and fresh, and all listed in the manifest
        assert (r.returncode, r.stdout, r.stderr) == (0, "", ""), (rnd, r.stdout)
        assert no_temporaries(out)


# A generate whose every os.write puts at most 256 bytes on disk and then pauses, so it spends a second or so
# with its temporary files on disk.
SLOW = """
import os, sys, time
real_write = os.write
def slow_write(fd, data):
    n = real_write(fd, bytes(memoryview(data)[:256]))
    time.sleep(0.001)
    return n
os.write = slow_write
from wlgen.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_check_waits_for_a_run_in_progress_and_sees_it_whole(tmp_path):
    out = tmp_path / "c"
    assert finish([start("generate", *ALL, "-o", str(out))])[0][0] == 0
    original = (ROOT / "vehicles" / "diff2.yaml").read_text()
    variant = tmp_path / "diff2.yaml"  # the same name, other contents: runs alternate between the two
    variant.write_text(original.replace("wheel_diameter:", "wheel_diameter: 0.27 #", 1))
    assert variant.read_text() != original
    stop = time.monotonic() + 6  # and at least 3 checks, however slow the machine
    done = threading.Event()
    writers_failed = []

    def writer():
        i = 0
        while not done.is_set():
            src = str(variant) if i % 2 else "vehicles/diff2.yaml"
            r = subprocess.run(
                [sys.executable, "-c", SLOW, "generate", src, "-o", str(out)],
                cwd=ROOT,
                capture_output=True,
                text=True,
                timeout=300,
            )
            if r.returncode != 0:
                writers_failed.append(r.stderr)
            i += 1

    threads = [threading.Thread(target=writer) for _ in range(2)]
    for t in threads:
        t.start()
    seen = []
    try:
        while time.monotonic() < stop or len(seen) < 3:
            r = check(["vehicles/diff2.yaml"], out)
            seen.append(r)
    finally:
        done.set()
        for t in threads:
            t.join()
    assert not writers_failed, writers_failed[0]
    assert len(seen) >= 3
    for r in seen:
        # Either diff2's state is fresh or it is the variant's, whole: never a temporary file, never an error.
        assert r.returncode in (0, 1) and "Traceback" not in r.stderr and "error" not in r.stderr, r.stderr
        for ln in r.stdout.splitlines():
            assert ln.startswith((f"{out}: stale: diff2/", f"{out}: stale: .wlgen-manifest")), ln


def test_a_second_run_says_it_waits_and_both_succeed(tmp_path):
    out = tmp_path / "c"
    slow = subprocess.Popen(
        [sys.executable, "-c", SLOW, "generate", *ALL, "-o", str(out)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 120
        while not (out.is_dir() and any(".wlgen-tmp-" in p.name for p in out.rglob("*"))):
            assert slow.poll() is None and time.monotonic() < deadline, "the slow run never started writing"
            time.sleep(0.01)
        fast = finish([start("generate", *ALL, "-o", str(out))])[0]
    finally:
        slow_out = finish([slow])[0]
    assert slow_out[0] == 0, slow_out[2]
    assert fast[0] == 0 and f"wlgen: {out}: waiting for another wlgen generate to finish with it" in fast[2], fast
    assert fast[1] == f"unchanged: {len(slow_out[1].splitlines())} file(s) in {out}\n"  # the slow run wrote it all
    assert check(ALL, out).returncode == 0


@pytest.mark.parametrize("how", ["folder", "lock-file"])
def test_the_lock_excludes_and_shares(tmp_path, monkeypatch, how):
    """In one process (flock locks belong to the open file, so two opens exclude each other as two processes'
    do): a second exclusive lock waits for the first; shared locks do not wait for each other but for an
    exclusive one. "lock-file": the fallback where a folder cannot be locked (NFS), with LOCK inside."""
    sys.path.insert(0, str(ROOT))
    from wlgen.codegen import outdir

    if how == "lock-file":
        monkeypatch.setattr(outdir, "_lock_folder", lambda root, shared, wait: None)
    root = str(tmp_path / "c")
    events = []

    def hold(name, shared, seconds):
        with outdir.locked(root, shared=shared, wait=lambda: events.append(f"{name} waits")):
            events.append(f"{name} in")
            time.sleep(seconds)
            events.append(f"{name} out")

    with outdir.locked(root):  # exclusive: creates the folder
        t = threading.Thread(target=hold, args=("b", False, 0))
        t.start()
        time.sleep(0.3)
        assert events == ["b waits"]
    t.join()
    assert events == ["b waits", "b in", "b out"]
    events.clear()
    with outdir.locked(root, shared=True):
        t = threading.Thread(target=hold, args=("s", True, 0))
        t.start()
        t.join(5)
        assert events == ["s in", "s out"]  # shared with shared: no wait
        t = threading.Thread(target=hold, args=("x", False, 0))
        t.start()
        time.sleep(0.3)
        assert events[-1] == "x waits"
    t.join()
    assert events[-2:] == ["x in", "x out"]
    assert os.listdir(root) == ([outdir.LOCK] if how == "lock-file" else [])
    # A check of a folder that is not there creates nothing.
    with outdir.locked(str(tmp_path / "absent"), shared=True):
        pass
    assert not (tmp_path / "absent").exists()


def test_without_fcntl_the_module_imports_and_generate_runs(tmp_path):
    """A platform with neither fcntl nor msvcrt: import works, and generate runs (unlocked)."""
    code = (
        "import sys; sys.modules['fcntl'] = None; sys.modules['msvcrt'] = None\n"
        "from wlgen.codegen import outdir\nassert outdir.fcntl is None and outdir.msvcrt is None\n"
        "from wlgen.cli import main\nsys.exit(main(sys.argv[1:]))\n"
    )
    out = tmp_path / "c"
    r = subprocess.run(
        [sys.executable, "-c", code, "generate", "vehicles/car4.yaml", "-o", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert check(["vehicles/car4.yaml"], out).returncode == 0 and not (out / ".wlgen-lock").exists()
