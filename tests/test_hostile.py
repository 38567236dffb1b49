"""The hostile vehicle corpus (tests/hostile/): bad and borderline files, each with the exact outcome it must give
(tests/hostile/outcomes.tsv: `file<TAB>ok`, or `file<TAB>` the one-line error after the file's name). Errors are one
line on stderr, exit 2, nothing on stdout and nothing written; accepted files generate C that builds strictly."""

import json
import math
import os
import shutil
import stat
import subprocess
import sys

import pytest

from conftest import ROOT, numbers_in, vehicle
from wlgen import cli
from wlgen.backends import cbackend
from wlgen.codegen import cbuild, emit_c
from wlgen.frontend import commands

CORPUS = ROOT / "tests" / "hostile"
OUTCOMES = dict(line.split("\t", 1) for line in (CORPUS / "outcomes.tsv").read_text().splitlines())
OK = sorted(f for f, o in OUTCOMES.items() if o == "ok")
BAD = sorted(f for f, o in OUTCOMES.items() if o != "ok")


def test_the_corpus_is_complete():
    files = {p.name for p in CORPUS.glob("*.yaml")}
    assert files == set(OUTCOMES), files ^ set(OUTCOMES)
    assert len(BAD) >= 60 and len(OK) >= 5


def _cli(capsys, monkeypatch, *args):
    monkeypatch.chdir(ROOT)
    rc = cli.main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("name", BAD)
def test_a_bad_file_gives_its_exact_one_line_error_and_writes_nothing(name, capsys, monkeypatch, tmp_path):
    rel = f"tests/hostile/{name}"
    rc, out, err = _cli(capsys, monkeypatch, "info", rel)
    assert (rc, out) == (2, "")
    assert err == f"wlgen: error: {rel}{OUTCOMES[name]}\n"
    assert "Traceback" not in err and err.count("\n") == 1
    rc, out, err = _cli(capsys, monkeypatch, "generate", "vehicles/rocky8.yaml", rel, "-o", str(tmp_path / "out"))
    assert rc == 2 and err == f"wlgen: error: {rel}{OUTCOMES[name]}\n"
    assert not (tmp_path / "out").exists()  # not even the good vehicle given with it


def test_every_bound_a_message_or_the_reference_prints_is_the_bound_compared_against():
    """Issue 22.8: a bound is printed with six digits (`:.6g` in messages, `:g` in docs/vehicle-file.md), so each is
    a number of at most six: a turn (2 pi = 6.2831853...) is 6.28319 and half a turn 3.1416, rounded up, so
    `steer: [-6.28319, 1]` as the reference gives it is inside (tests/hostile/steer_full_turn.yaml) and the
    reference's bounds are the validator's and the schema's."""
    from wlgen.frontend import spec

    doc = (ROOT / spec.DOC_PATH).read_text()
    for sec in spec.tables():
        for key in sec.keys:
            for bound in (key.minimum, key.maximum):
                if bound is not None:
                    assert float(f"{bound:.6g}") == bound == float(f"{bound:g}"), (sec.name, key.name, bound)
    steer, threshold = spec.LIMITS.key("steer"), spec.CONTROL.key("steer_threshold")
    # rounded up (never short of the angle), by less than a unit of the sixth digit
    assert 0 < steer.maximum - 2 * math.pi < 1e-5 and 0 < threshold.maximum - math.pi < 1e-5
    assert "| -6.28319 rad <= lo " in doc and " hi <= 6.28319 rad |" in doc and "| 0.0001 to 3.1416 rad |" in doc
    schema = json.dumps(spec.schema()["$defs"]["limits"]["properties"]["steer"])
    assert '"maximum": 6.28319' in schema and "6.283185" not in schema


@pytest.mark.skipif(shutil.which("gcc") is None, reason="no gcc")
@pytest.mark.parametrize("name", OK)
def test_an_accepted_file_generates_c_that_builds_strictly(name, capsys, monkeypatch, tmp_path):
    rel = f"tests/hostile/{name}"
    rc, out, err = _cli(capsys, monkeypatch, "info", rel)
    assert rc == 0 and out.startswith("vehicle: "), err
    rc, out, err = _cli(capsys, monkeypatch, "generate", rel, "-o", str(tmp_path))
    assert rc == 0, err
    (folder,) = [p for p in tmp_path.iterdir() if p.is_dir() and p.name != cbuild.LIBRARY_FOLDER]
    for src in cbuild.sources(folder):
        r = subprocess.run(
            [
                "gcc",
                *cbuild.STRICT,
                "-O1",
                *cbuild.includes(folder),
                *cbuild.endpoint_cap(folder),
                "-c",
                str(src),
                "-o",
                str(tmp_path / (src.stem + ".o")),
            ],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, (src.name, r.stderr)


EXEC_LINES = [tuple(line.split("\t", 1)) for line in (CORPUS / "exec_lines.tsv").read_text().splitlines()]


@pytest.mark.parametrize(
    "backend",
    [("--backend", "python"), ("--backend", "c", "--precision", "double"), ("--backend", "c", "--precision", "float")],
    ids=["python", "c-double", "c-float"],
)
def test_hostile_exec_lines_give_their_outcome_on_every_backend(backend):
    """tests/hostile/exec_lines.tsv: `outcome<TAB>line` (ok or the error code); one finite result line for each
    input line, steer set points inside the limits, exit 0, nothing on stderr."""

    v = vehicle("rocky8")
    lo, hi = v.limits.steer
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "exec", "vehicles/rocky8.yaml", *backend],
        cwd=ROOT,
        input="".join(line + "\n" for _, line in EXEC_LINES),
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0 and r.stderr == ""
    results = r.stdout.splitlines()
    assert len(results) == len(EXEC_LINES) >= 60
    for (want, line), text in zip(EXEC_LINES, results):
        res = json.loads(text, parse_constant=lambda c, line=line: pytest.fail(f"{c} in the result of {line}"))
        assert ("ok" if res["ok"] else res["error"]) == want, (line, res)
        assert all(math.isfinite(x) for x in numbers_in(res)), line
        steers = [res["steer"]] if "steer" in res else [s["steer"] for s in res.get("segments", [])]
        for steer in steers:
            assert all(lo - 1e-6 <= s <= hi + 1e-6 for s in steer), (line, steer)


def test_a_hostile_simulate_stream_gives_its_exact_events():
    """tests/hostile/simulate_events.jsonl: bad times (NaN, negative, huge, strings, missing, out of order), bad
    fields, faults on wheels that do not exist, commands that replace each other in one tick, a 50 m/s velocity,
    subnormals, stop and clear_fault repeated, events after the end.  The C runtime's events (time, kind, state,
    error) are exactly tests/hostile/simulate_events.expected.jsonl; every number finite; exit 0."""

    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "simulate", "vehicles/rocky8.yaml"],
        cwd=ROOT,
        input=(CORPUS / "simulate_events.jsonl").read_text(),
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0 and r.stderr == ""
    events = [json.loads(x, parse_constant=lambda c: pytest.fail(c)) for x in r.stdout.splitlines()]
    assert all(math.isfinite(x) for x in numbers_in(events))
    got = [{k: e[k] for k in ("t", "event", "state", "error") if k in e} for e in events if e["event"] != "tick"]
    want = [json.loads(x) for x in (CORPUS / "simulate_events.expected.jsonl").read_text().splitlines()]
    assert got == want
    assert not any(e.get("error") == "nonfinite_command" for e in events)


def test_standard_input_is_read_as_bytes_whatever_the_locale():
    """A line that is not UTF-8 gets a clear error of its own, the next line still runs, in any locale."""

    for lc in ("C", "C.UTF-8", "POSIX"):
        env = {**os.environ, "LC_ALL": lc, "PYTHONUTF8": "0", "PYTHONIOENCODING": ""}
        r = subprocess.run(
            [sys.executable, "-m", "wlgen.cli", "exec", "vehicles/rocky8.yaml"],
            cwd=ROOT,
            env=env,
            input=b'{"cmd":"turn","heading":"\xff"}\n{"cmd":"turn","heading":0}\n',
            capture_output=True,
        )
        assert r.returncode == 0 and r.stderr == b"", r.stderr
        bad, good = [json.loads(x) for x in r.stdout.splitlines()]
        assert bad == {
            "ok": False,
            "error": "invalid_command",
            "message": "not UTF-8 text (invalid start byte at byte 25)",
        }
        assert good["ok"] is True
        r = subprocess.run(
            [sys.executable, "-m", "wlgen.cli", "simulate", "vehicles/rocky8.yaml"],
            cwd=ROOT,
            env=env,
            input=b'{"t":0,"cmd":"st\xc3op"}\n{"t":1,"cmd":"end"}\n',
            capture_output=True,
        )
        assert r.returncode == 0 and r.stderr == b""
        events = [json.loads(x) for x in r.stdout.splitlines()]
        assert events[0] == {"t": 0.0, "event": "error", "error": "invalid_command"} and events[-1]["event"] == "end"


def test_the_json_writer_never_fails():

    assert commands.dumps({"ok": True, "twist": [5e-324, -0.0, 1e-310]}) == '{"ok":true,"twist":[5e-324,-0.0,1e-310]}'
    out = commands.dumps({"ok": True, "twist": [float("nan")]})
    assert '"ok":false' in out and "NaN" not in out


def test_the_compiled_code_cache_is_private_and_verified(tmp_path, monkeypatch):
    """The cache is created 0700; a folder others can write is refused (they could plant the library we load);
    a cached library whose content no longer matches its digest is built again, not loaded."""

    files = emit_c.standalone(vehicle("diff2"))
    monkeypatch.setenv("WLGEN_CACHE", str(tmp_path / "cache"))
    lib = cbackend.build_shared(files)
    assert stat.S_IMODE(os.stat(tmp_path / "cache").st_mode) == 0o700
    good = lib.read_bytes()
    lib.write_bytes(b"not a library")  # damaged (or planted) content
    assert cbackend.build_shared(files) == lib and lib.read_bytes() == good
    shared = tmp_path / "shared"
    shared.mkdir()
    os.chmod(shared, 0o777)
    monkeypatch.setenv("WLGEN_CACHE", str(shared))
    with pytest.raises(cbackend.BuildError, match="is not private"):
        cbackend.build_shared(files)
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "cache")
    monkeypatch.setenv("WLGEN_CACHE", str(link))
    with pytest.raises(cbackend.BuildError, match="is not private"):
        cbackend.build_shared(files)


def test_a_held_steerable_axle_is_said_once_on_stderr_unless_the_file_states_it(capsys, monkeypatch, tmp_path):
    """Issue 21.7: fixed axles at two x and a steered axle: generate and verify name the axles in one line on
    stderr (exit 0); `steering: skid` (tests/hostile/steering_held_stated.yaml) states the intent and silences it;
    a `steering:` the axles contradict is refused (steering_says_*.yaml, above); vehicles the axles classify
    without holding a wheel get no line."""
    stated = (CORPUS / "steering_held_stated.yaml").read_text()
    silent = tmp_path / "held.yaml"
    silent.write_text(stated.replace("steering: skid\n", ""))
    line = (
        "wlgen: warning: held.yaml: classified skid steered: the fixed axles axles[1] (x=0), axles[2] (x=-0.6) "
        "sit at different x, so the steerable wheels of axles[0] (x=0.8) are held at 0 (add `steering: skid` to "
        "the file to say this is intended)\n"
    )
    monkeypatch.chdir(tmp_path)
    assert cli.main(["generate", "held.yaml", "-o", "out"]) == 0
    assert capsys.readouterr().err == line
    assert cli.main(["verify", "held.yaml", "--commands", "20"]) == 0
    assert capsys.readouterr().err.startswith(line)
    (tmp_path / "stated.yaml").write_text(stated)
    assert cli.main(["generate", "stated.yaml", "-o", "out2"]) == 0
    assert capsys.readouterr().err == ""
    monkeypatch.chdir(ROOT)
    for v in ("car4", "skid6", "rocky8", "diff2"):
        assert cli.main(["generate", f"vehicles/{v}.yaml", "-o", str(tmp_path / v)]) == 0
        assert capsys.readouterr().err == "", v
