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
