"""The command line as a user meets it: --version, --help with examples on every subcommand, help for every
argument, a quiet exit when the reader of a pipe goes away."""

import os
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT
from wlgen import __version__, cli

SUBCOMMANDS = ("info", "generate", "exec", "simulate", "verify", "size", "schema", "plot")
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def run(*args, **kw):
    return subprocess.run(
        [sys.executable, "-m", "wlgen.cli", *args], cwd=ROOT, capture_output=True, text=True, env=ENV, **kw
    )


def test_version():
    r = run("--version")
    assert (r.returncode, r.stdout, r.stderr) == (0, f"wlgen {__version__}\n", "")


def test_cmake_dir_names_the_build_kit_and_the_package_ships_it(tmp_path):
    r = run("--cmake-dir")
    assert r.returncode == 0 and r.stderr == ""
    kit = r.stdout.strip()
    assert {"wlgen.cmake", "arm-none-eabi.cmake", "wlgen.mk"} <= set(os.listdir(kit))
    # An installed wlgen: a wheel built from this checkout, installed into a folder of its own, run from
    # elsewhere. It names its own copy of the kit and generates the same C as the checkout.
    src, site = tmp_path / "src", tmp_path / "site"
    shutil.copytree(
        ROOT,
        src,
        ignore=shutil.ignore_patterns(".git", "build", "*.egg-info", "__pycache__", ".pytest_cache", "generated"),
    )
    pip = [sys.executable, "-m", "pip", "-q", "--disable-pip-version-check"]
    subprocess.run(
        [*pip, "wheel", "--no-deps", "--no-build-isolation", str(src), "-w", str(tmp_path / "whl")],
        check=True,
        capture_output=True,
    )
    wheel = next((tmp_path / "whl").glob("wlgen_rover-*.whl"))  # the distribution name: tests/test_package.py
    subprocess.run([*pip, "install", "--no-deps", "--target", str(site), str(wheel)], check=True, capture_output=True)
    env = {**os.environ, "PYTHONPATH": str(site)}
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "--cmake-dir"], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert r.returncode == 0 and os.path.samefile(r.stdout.strip(), site / "wlgen" / "cmake"), r
    assert {"wlgen.cmake", "arm-none-eabi.cmake", "wlgen.mk"} <= set(os.listdir(r.stdout.strip()))
    (tmp_path / "vehicles").mkdir()
    shutil.copy(ROOT / "vehicles" / "rocky8.yaml", tmp_path / "vehicles")  # the path the preamble names
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "generate", "vehicles/rocky8.yaml", "-o", "out"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    for rel in ("wl/wl_plan2arc.c", "wl/wl_abi.h", "rocky8/rocky8.c"):
        assert (tmp_path / "out" / rel).read_text() == (ROOT / "generated" / rel).read_text(), rel


def test_every_subcommand_is_listed_and_has_examples(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--help"])
    top = capsys.readouterr().out
    assert e.value.code == 0 and "examples:" in top
    for name in SUBCOMMANDS:
        assert name in top
        with pytest.raises(SystemExit) as e:
            cli.main([name, "--help"])
        out = capsys.readouterr().out
        assert e.value.code == 0, name
        examples = out.split("examples:\n", 1)[1]
        lines = [ln.strip() for ln in examples.splitlines() if ln.strip().startswith("wlgen ") or "| wlgen " in ln]
        assert lines and f"wlgen {name}" in lines[0], (name, lines)


def test_every_argument_has_help(capsys):
    for name in SUBCOMMANDS:
        with pytest.raises(SystemExit):
            cli.main([name, "--help"])
        out = capsys.readouterr().out
        body = out.split("examples:")[0]
        if name in ("info", "exec", "simulate", "plot"):
            assert (
                "vehicle               the vehicle file" in body
                or "vehicle  the vehicle file" in body
                or "the vehicle file (YAML" in body
            ), name
    with pytest.raises(SystemExit):
        cli.main(["exec", "--help"])
    out = capsys.readouterr().out
    assert "--backend {python,c}  python: the Python backend" in out


def test_the_examples_in_help_run():
    """The first example of `info`, `schema` and `exec` --help, run as written (with this checkout's wlgen)."""
    r = run("info", "vehicles/car4.yaml")
    assert r.returncode == 0 and r.stdout.startswith("vehicle: car4")
    r = run("exec", "vehicles/car4.yaml", input='{"cmd":"move","x":6,"y":1}\n')
    assert r.returncode == 0 and r.stdout.startswith('{"ok":true')


@pytest.mark.skipif(shutil.which("sh") is None, reason="no sh")
@pytest.mark.parametrize("cmd", ["info vehicles/car4.yaml", "schema"])
def test_a_closed_pipe_ends_quietly(cmd):
    """`wlgen info FILE | head -1`: the first line, nothing on stderr, and wlgen's status 0 or 141 (SIGPIPE)."""
    py = sys.executable
    script = f'"{py}" -m wlgen.cli {cmd} | head -c 1 >/dev/null; echo "status=${{PIPESTATUS[0]:-0}}"'
    # bash for PIPESTATUS; then a reader that closes the pipe at once, so even short output may meet a closed pipe
    r = subprocess.run(
        [
            "bash",
            "-c",
            f'set -o pipefail; "{py}" -m wlgen.cli {cmd} | (exec 0<&-; true); echo "status=${{PIPESTATUS[0]}}"',
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=ENV,
    )
    assert r.stderr == "", r.stderr
    status = int(r.stdout.split("status=")[1])
    assert status in (0, 141), status
    r = subprocess.run(["bash", "-c", script], cwd=ROOT, capture_output=True, text=True, env=ENV)
    assert r.stderr == "" and int(r.stdout.split("status=")[1]) in (0, 141)


def test_a_long_output_into_a_closed_pipe_exits_141_quietly(tmp_path):
    """exec writing 5,000 results into `head -1`: one line through, no message, status 141 (as a shell reports
    SIGPIPE), never 1 with `[Errno 32] Broken pipe`."""
    commands = tmp_path / "in.jsonl"
    commands.write_bytes(b'{"cmd":"turn","heading":0.1}\n' * 5000)
    with open(commands, "rb") as stdin:
        p = subprocess.Popen(
            [sys.executable, "-m", "wlgen.cli", "exec", "vehicles/car4.yaml"],
            cwd=ROOT,
            env=ENV,
            stdin=stdin,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
    first = p.stdout.readline()
    p.stdout.close()
    err = p.stderr.read()
    rc = p.wait(timeout=60)
    assert first.startswith(b'{"') and err == b"" and rc == 141, (rc, err)


@pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("clang") is None, reason="no C compiler")
@pytest.mark.parametrize(
    "backend",
    [(), ("--backend", "c"), ("--backend", "c", "--precision", "float")],
    ids=["python", "c-double", "c-float"],
)
def test_refusals_name_the_wheel_from_the_file_in_radians(backend):
    """car4 (steer limits +-0.6 rad) cannot follow an arc of radius 2.5 m: its front-left wheel, named fl in the
    file, would need 0.9864 rad (atan(2.6 / (2.5 - 0.78))); the message says so in radians only, on every backend."""
    lines = [
        '{"cmd":"move","x":2,"y":1}',
        '{"cmd":"arc","length":1,"heading":1,"prev_steer":[0,0,1e9,0]}',
        '{"cmd":"turn","heading":1,"prev_steer":[0,0]}',
    ]
    r = run("exec", "vehicles/car4.yaml", *backend, input="".join(x + "\n" for x in lines))
    first, second, third = [__import__("json").loads(x) for x in r.stdout.splitlines()]
    assert first["error"] == "steer_limit"
    assert first["message"].startswith("wheel 'fl' (0): its line of travel at 0.9864 rad"), first
    import math

    assert abs(math.atan(2.6 / (2.5 - 0.78)) - 0.9864) < 5e-5
    for res in (first, second, third):
        assert "deg" not in res["message"] and res["ok"] is False
    assert "wheel 'rl' (2)" in second["message"] or "prev_steer" in second["message"], second
    assert "fl, fr, rl, rr" in third["message"], third


@pytest.mark.skipif(shutil.which("bash") is None, reason="no bash")
@pytest.mark.parametrize("name", ["wlgen", "info", "generate", "exec", "simulate", "schema", "calibrate"])
def test_every_example_in_help_runs(name, tmp_path):
    """The examples of these --help texts, run as written in a folder with the example vehicles, `wlgen` being
    this checkout (verify, size and plot's examples name a user's files or need cross toolchains)."""
    (tmp_path / "vehicles").symlink_to(ROOT / "vehicles")
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "wlgen").write_text(f'#!/bin/sh\nPYTHONPATH="{ROOT}" exec "{sys.executable}" -m wlgen.cli "$@"\n')
    (bin_dir / "wlgen").chmod(0o755)
    env = {**ENV, "PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}"}
    examples = cli.EPILOGS[name].split("examples:\n", 1)[1].split("\n\n", 1)[0].replace("\\\n", "")
    lines = [ln.strip() for ln in examples.splitlines() if ln.strip() and not ln.strip().startswith("#")]
    assert lines
    for line in lines:
        r = subprocess.run(
            ["bash", "-e", "-o", "pipefail", "-c", line],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert r.returncode == 0 and "Traceback" not in r.stderr, (line, r.returncode, r.stderr[-1500:])


def test_every_argument_of_every_subcommand_has_help_text():
    ap = cli.build_parser()
    (sub,) = [a for a in ap._actions if a.__class__.__name__ == "_SubParsersAction"]
    assert set(SUBCOMMANDS) <= set(sub.choices), set(sub.choices)
    missing = []
    for name, p in sub.choices.items():
        assert p.epilog and p.epilog.startswith("examples:"), name
        for a in p._actions:
            if a.help is None or not a.help.strip():
                missing.append(f"{name} {'/'.join(a.option_strings) or a.dest}")
    assert not missing, missing


# ---------------------------------------------------------------------------------------------------------------
# Paths and options that cannot be used: one line `wlgen: error: PATH: what is wrong; what to do`, exit 2, nothing
# written (issue 22.8: they were bare errno text, `[Errno 17] File exists: 'afile'`, with exit status 1)

ROCKY8 = str(ROOT / "vehicles" / "rocky8.yaml")
LONG = "a" * 300  # longer than any file system's name (NAME_MAX is 255 on Linux and macOS)


def _in(tmp_path, monkeypatch, capsys, *args):
    """cli.main in tmp_path holding afile (a file), adir/ (an empty folder); rc, stdout, stderr and every path
    under tmp_path afterwards."""
    (tmp_path / "afile").write_text("")
    (tmp_path / "adir").mkdir()
    monkeypatch.chdir(tmp_path)
    rc = cli.main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err, sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*"))


PATH_CASES = [
    (("generate", ROCKY8, "-o", "afile"), "afile: is a file, not a folder; give -o a folder, or remove the file"),
    (
        ("generate", "--check", ROCKY8, "-o", "afile"),
        "afile: is a file, not a folder; give -o a folder, or remove the file",
    ),
    (
        ("generate", ROCKY8, "-o", "afile/out"),
        "afile/out: afile is a file, not a folder; give -o a path inside a folder",
    ),
    (
        ("generate", ROCKY8, "-o", LONG),
        f"{LONG}: a name in it is too long for the file system; give -o a shorter path",
    ),
    (
        ("simulate", ROCKY8, "--trace", "adir"),
        "adir: is a folder, not a file; give --trace a file name (such as adir/trace.jsonl)",
    ),
    (
        ("simulate", ROCKY8, "--trace", "afile/t.jsonl"),
        "afile/t.jsonl: afile is a file, not a folder; give --trace a path inside a folder",
    ),
    (
        ("simulate", ROCKY8, "--trace", "missing/t.jsonl"),
        "missing/t.jsonl: the folder missing does not exist; create it first (mkdir -p missing) or give --trace a "
        "path in a folder that exists",
    ),
    (
        ("simulate", ROCKY8, "--trace", LONG),
        f"{LONG}: a name in it is too long for the file system; give --trace a shorter path",
    ),
    (("generate", ROCKY8, "-o", ""), "-o: the path is empty; give -o a folder"),
    (("simulate", ROCKY8, "--trace", ""), "--trace: the path is empty; give --trace a file name (such as trace.jsonl)"),
    (("plot", ROCKY8, "-o", "adir"), "adir: is a folder, not a file; give -o a file name (such as adir/picture.svg)"),
    (
        ("plot", ROCKY8, "-o", "missing/v.svg"),
        "missing/v.svg: the folder missing does not exist; create it first (mkdir -p missing) or give -o a path "
        "in a folder that exists",
    ),
    (
        ("verify", ROCKY8, "--junit", "adir"),
        "adir: is a folder, not a file; give --junit a file name (such as adir/verify.xml)",
    ),
    (
        ("verify", ROCKY8, "--generated", "missing"),
        "missing: no such folder; give --generated the folder `wlgen generate -o DIR` wrote",
    ),
    (
        ("verify", ROCKY8, "--generated", "afile"),
        "afile: is a file, not a folder; give --generated the folder `wlgen generate -o DIR` wrote",
    ),
]


@pytest.mark.parametrize(
    "args,message", PATH_CASES, ids=[" ".join(x for x in a if x != ROCKY8)[:40] for a, _ in PATH_CASES]
)
def test_a_path_that_cannot_be_used_is_one_line_naming_it_and_what_to_do(args, message, tmp_path, monkeypatch, capsys):
    rc, out, err, after = _in(tmp_path, monkeypatch, capsys, *args)
    assert (rc, out, err) == (2, "", f"wlgen: error: {message}\n")
    assert after == ["adir", "afile"]  # nothing written


def _no_writing(monkeypatch, read_only):
    """The file system as an unprivileged user on a folder without write permission, or on a read-only mount, sees
    it (the tests may run as root, whom neither stops)."""
    from wlgen.codegen import outdir

    monkeypatch.setattr(outdir.os, "access", lambda path, mode, *a, **k: mode != os.W_OK)
    monkeypatch.setattr(outdir, "_read_only", lambda folder: read_only)


@pytest.mark.parametrize("read_only", [False, True], ids=["permission", "read-only"])
@pytest.mark.parametrize(
    "args,path,kind",
    [
        (("generate", ROCKY8, "-o", "adir/out"), "adir/out", ("-o", "folder")),
        (("simulate", ROCKY8, "--trace", "adir/t.jsonl"), "adir/t.jsonl", ("--trace", "file")),
        (("plot", ROCKY8, "-o", "adir/v.svg"), "adir/v.svg", ("-o", "file")),
        (("verify", ROCKY8, "--junit", "adir/r.xml"), "adir/r.xml", ("--junit", "file")),
    ],
    ids=["generate", "simulate", "plot", "verify"],
)
def test_an_output_that_may_not_be_written_is_named_before_any_work(
    args, path, kind, read_only, tmp_path, monkeypatch, capsys
):
    _no_writing(monkeypatch, read_only)
    rc, out, err, after = _in(tmp_path, monkeypatch, capsys, *args)
    what, noun = kind
    why = (
        f"the file system is read-only; give {what} a {noun} on a writable one"
        if read_only
        else f"permission denied; give {what} a {noun} you may write to, or change its permissions"
    )
    assert (rc, out, err) == (2, "", f"wlgen: error: {path}: {why}\n")
    assert after == ["adir", "afile"]


@pytest.mark.parametrize(
    "block,message",
    [
        (
            "rocky8",
            "out/rocky8: is a file, not a folder; move out/rocky8 away (generate writes a folder there) or give -o another folder",
        ),
        (
            "rocky8/rocky8.h/",
            "out/rocky8/rocky8.h: is a folder, not a file; move it away (generate writes a file there)",
        ),
        (
            ".wlgen-manifest/",
            "out/.wlgen-manifest: is a folder, not a file; move it away (generate writes a file there)",
        ),
    ],
    ids=["a file for its folder", "a folder for its file", "a folder for its manifest"],
)
def test_generate_names_what_is_in_the_way_inside_its_folder_and_writes_nothing(
    block, message, tmp_path, monkeypatch, capsys
):
    out_dir = tmp_path / "out"
    target = out_dir / block.rstrip("/")
    target.parent.mkdir(parents=True, exist_ok=True)
    target.mkdir() if block.endswith("/") else target.write_text("")
    before = sorted(tmp_path.rglob("*"))
    monkeypatch.chdir(tmp_path)
    rc = cli.main(["generate", ROCKY8, "-o", "out"])
    out, err = capsys.readouterr()
    assert (rc, out, err) == (2, "", f"wlgen: error: {message}\n")
    assert sorted(tmp_path.rglob("*")) == before


def test_a_write_that_fails_late_is_named_as_the_file_not_its_temporary(tmp_path, monkeypatch, capsys):
    """The check passed (the tests run as root, or the mount turned read-only since): the write's own error
    names the file generate writes, never `[Errno 30] Read-only file system: 'out/.x.wlgen-tmp-1a2b'`."""
    import errno

    from wlgen.codegen import outdir

    real = os.open

    def refuse(path, flags, *a, **k):
        if flags & os.O_CREAT:
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), path)
        return real(path, flags, *a, **k)

    (tmp_path / "out").mkdir()
    monkeypatch.setattr(outdir.os, "open", refuse)
    monkeypatch.chdir(tmp_path)
    rc = cli.main(["generate", ROCKY8, "-o", "out"])
    out, err = capsys.readouterr()
    assert (rc, out) == (2, "")
    assert (
        err == "wlgen: error: out/.wlgen-manifest: the file system is read-only; give -o a folder on a writable one\n"
    )
    assert os.listdir(tmp_path / "out") == []


def test_an_os_error_no_command_foresaw_names_its_path_never_errno_text(monkeypatch, capsys):
    def boom(args):
        raise IsADirectoryError(21, "Is a directory", "adir")

    monkeypatch.setattr(cli, "cmd_info", boom)
    rc = cli.main(["info", "x.yaml"])
    out, err = capsys.readouterr()
    assert (rc, out) == (2, "")
    assert err == "wlgen: error: adir: is a folder, not a file; give a file name (such as adir/NAME)\n"
    assert "Errno" not in err


@pytest.mark.parametrize(
    "value,shown",
    [("2e13", "2e+13"), ("1000000000.5", "1e+09"), ("-1", "-1"), ("nan", "nan"), ("inf", "inf")],
)
def test_clock_start_beyond_its_real_bound_says_the_bound(value, shown, tmp_path, monkeypatch, capsys):
    """The runtime's clock is 32-bit microseconds (abi wl_time_t, simulate passes ctypes.c_uint32): a start is
    taken modulo 2^32 us; above 1e9 s it no longer converts to its exact microsecond, so it is refused."""
    rc, out, err, after = _in(tmp_path, monkeypatch, capsys, "simulate", ROCKY8, "--clock-start", value)
    assert (rc, out) == (2, "")
    assert err == (
        f"wlgen: error: --clock-start: expected seconds of uptime from 0 to 1000000000 (about 31.7 years), found "
        f"{shown}; the runtime's microsecond clock is 32 bits and wraps every 4294.967296 s, so give a longer "
        "uptime modulo 4294.967296\n"
    )
    assert after == ["adir", "afile"]


def test_clock_start_up_to_its_bound_converts_to_the_exact_microsecond():
    """The bound is where seconds in doubles stop naming one microsecond: every S <= 1e9 written to the
    microsecond gives round(S * 1e6) = its microseconds exactly (reference: the decimal as a Fraction)."""
    import random
    from fractions import Fraction

    ap = cli.build_parser()
    assert cli._simulate_arguments(ap.parse_args(["simulate", "v.yaml", "--clock-start", "1e9"])) == ""
    assert cli._simulate_arguments(ap.parse_args(["simulate", "v.yaml", "--clock-start", "4294.9"])) == ""
    rng = random.Random(7)
    for us in [10**15, 10**15 - 1, *(rng.randrange(10**15) for _ in range(20000))]:
        s = float(Fraction(us, 10**6))  # the double a decimal with six places reads as
        assert round(s * 1e6) == us, us
    assert 4294.967296 == 2**32 / 1e6


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root may write into any folder")
def test_a_folder_without_write_permission_is_refused_for_real(tmp_path, monkeypatch, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        monkeypatch.chdir(tmp_path)
        for args, path, what in [
            (("generate", ROCKY8, "-o", "ro/out"), "ro/out", "-o a folder"),
            (("simulate", ROCKY8, "--trace", "ro/t.jsonl"), "ro/t.jsonl", "--trace a file"),
        ]:
            rc = cli.main(list(args))
            out, err = capsys.readouterr()
            assert (rc, out) == (2, "")
            assert (
                err
                == f"wlgen: error: {path}: permission denied; give {what} you may write to, or change its permissions\n"
            )
        assert os.listdir(ro) == []
    finally:
        ro.chmod(0o755)


def test_python_m_wlgen_is_the_command():
    """`python3 -m wlgen` (wlgen/__main__.py) runs the same CLI as the `wlgen` script, exit status included."""
    ok = subprocess.run([sys.executable, "-m", "wlgen", "info", "vehicles/car4.yaml"], cwd=ROOT, capture_output=True)
    assert ok.returncode == 0 and b"class: partially steered" in ok.stdout
    bad = subprocess.run([sys.executable, "-m", "wlgen", "info", "tests/hostile/axle_scalar.yaml"], cwd=ROOT)
    assert bad.returncode == 2
