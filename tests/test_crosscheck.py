"""The emitted C against the Python backend: the same commands through `wlgen exec --backend c|python`."""

import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, VEHICLES, random_commands, vehicle
from wlgen.tools.verify import flatten, shape

N_COMMANDS = 1200


def exec_lines(name, backend, lines, precision="double"):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "wlgen.cli",
            "exec",
            f"vehicles/{name}.yaml",
            "--backend",
            backend,
            "--precision",
            precision,
        ],
        input="".join(lines),
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    out = r.stdout.splitlines()
    assert len(out) == len(lines)
    return [json.loads(x) for x in out]


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", VEHICLES)
def test_c_matches_python(name, precision):
    v = vehicle(name)
    rng = np.random.default_rng(1000 + sum(map(ord, name)))
    cmds = random_commands(v, rng, N_COMMANDS)
    # Bad lines go through the same path and must be refused identically.
    bad = [
        '{"cmd":"arc","length":1}\n',
        "not json\n",
        '{"cmd":"jump"}\n',
        '{"cmd":"turn","heading":"1"}\n',
        '{"cmd":"turn","heading":1,"speed":2}\n',
        '{"cmd":"turn","heading":NaN}\n',
        '{"cmd":"turn","heading":1e400}\n',
        '{"cmd":"turn","heading":true}\n',
        "[1,2]\n",
        '{"cmd":"velocity","v":1,"w":0,"crab":0.5}\n',
        '{"cmd":"crab","x":1,"y":1}\n',
        '{"cmd":"two_arc","x":1,"y":1,"heading":1}\n',
        '{"cmd":"arc","length":3e6,"heading":0}\n',
    ]
    lines = [json.dumps(c) + "\n" for c in cmds] + bad
    py = exec_lines(name, "python", lines)
    c = exec_lines(name, "c", lines, precision)
    # A float build reads its inputs to 6e-8 relative; an ICR far from the
    # vehicle (near-straight arcs) amplifies that by |ICR| / |heading change|,
    # so in float only ICRs within 20 m are compared (all others still are).
    icr_limit = 1e30 if precision == "double" else 20.0
    worst = 0.0
    mismatched = []
    for line, a, b in zip(lines, py, c):
        if shape(a) != shape(b):
            mismatched.append((line, a, b))
            continue
        if a["ok"]:
            fa, fb = np.array(flatten(a, icr_limit)), np.array(flatten(b, icr_limit))
            # double: absolute difference; float: relative to 1 + |value| (float rounds relatively, and
            # near-straight second arcs of the 2-arc magnify it)
            scale = 1.0 if precision == "double" else 1.0 + np.abs(fa)
            d = float(np.max(np.abs(fa - fb) / scale)) if len(fa) else 0.0
            if d > worst:
                worst = d
    what = "|C - Python|" if precision == "double" else "|C - Python| / (1 + |Python|)"
    print(f"\n{name} ({precision} C): {len(lines)} commands, largest {what} = {worst:.3g}")
    assert not mismatched, mismatched[:3]
    assert worst < 1e-4
    assert sum(1 for a in py if a["ok"]) > N_COMMANDS // 3
    for x in py[-len(bad) :][:9]:
        assert x["ok"] is False and x["error"] in ("invalid_command", "unsupported") and x["message"]
