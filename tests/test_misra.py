"""MISRA C:2012 (issue 22 point 10): cppcheck's MISRA addon, with the deviations of misra/suppressions.txt,
over the library (csrc/*.c), every example vehicle's generated C and three random valid vehicles freshly
generated, in float and in double: no finding left.  A canary file with three planted required-rule
violations is checked with them, and its findings (exactly those) must come out: the check is not vacuous.
The deviations and their rationale: docs/misra.md."""

import random
import re
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, VEHICLES, need_tools

SUPPRESSIONS = ROOT / "misra" / "suppressions.txt"
#: Three required-rule violations (MISRA C:2012 14.4, 10.4, 17.7) no deviation covers.
CANARY = """\
extern int wl_canary(int x, unsigned u);
extern int wl_canary_log(int r);
int wl_canary(int x, unsigned u)
{
    int r = 0;
    if (x) {
        r = 1;
    }
    if (x == u) {
        r = 2;
    }
    wl_canary_log(r);
    return r;
}
"""
CANARY_RULES = {("canary/canary.c", "14.4"), ("canary/canary.c", "10.4"), ("canary/canary.c", "17.7")}
FINDING = re.compile(r"^(\S+):(\d+): misra-c2012-([\d.]+)$")


def random_vehicle(rng, name):
    """A vehicle file of tests/test_properties.py's family: 1-6 axles, 1-4 wheels an axle, any steering mix."""
    xs = rng.sample(range(-20, 21), rng.randint(1, 6))
    lines = [f"name: {name}", f"wheel_diameter: {rng.choice([0.1, 0.2, 0.35])}", "axles:"]
    for x in sorted(xs, reverse=True):
        ys = rng.sample(range(-10, 11), rng.randint(1, 4))
        steered = rng.choice(["true", "false"])
        lines.append(f"  - {{x: {x / 10:g}, steered: {steered}, wheels: [{', '.join(f'{y / 10:g}' for y in ys)}]}}")
    lo = rng.choice([-0.5, -1.0, -1.5707963267948966, -2.5])
    hi = rng.choice([0.5, 1.0, 1.5707963267948966, 2.5])
    lines.append(f"limits: {{steer: [{lo!r}, {hi!r}], wheel_speed: 1.0}}")
    return "\n".join(lines) + "\n"


def valid_random_vehicles(rng, count):
    from wlgen.frontend.model import VehicleError, parse_vehicle

    texts = []
    while len(texts) < count:
        name = f"misra{len(texts)}"
        text = random_vehicle(rng, name)
        try:
            parse_vehicle(text, f"{name}.yaml")
        except VehicleError:
            continue  # a layout no valid vehicle has (e.g. one that cannot turn): draw again
        texts.append((name, text))
    return texts


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    """The checked tree: csrc/, generated/<vehicle>/ for the examples and the random vehicles, canary/.
    A copy, because cppcheck writes its dump files beside the sources."""
    need_tools(["cppcheck"], "the MISRA C:2012 check")
    root = tmp_path_factory.mktemp("misra")
    shutil.copytree(ROOT / "csrc", root / "csrc")
    for name in VEHICLES:
        shutil.copytree(ROOT / "generated" / name, root / "generated" / name)
    spec = root / "spec"
    spec.mkdir()
    files = []
    for name, text in valid_random_vehicles(random.Random(22_10), 3):
        (spec / f"{name}.yaml").write_text(text)
        files.append(str(spec / f"{name}.yaml"))
    out = root / "random"
    r = subprocess.run(
        [sys.executable, "-m", "wlgen.cli", "generate", *files, "-o", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    for d in sorted(out.iterdir()):
        if d.is_dir() and d.name != "wl":
            shutil.move(str(d), str(root / "generated" / d.name))
    (root / "canary").mkdir()
    (root / "canary" / "canary.c").write_text(CANARY)
    return root


def findings(root, precision):
    gen = sorted(p for p in (root / "generated").iterdir() if p.is_dir())
    r = subprocess.run(
        [
            "nice",
            "cppcheck",
            "--addon=misra",
            "--std=c99",
            "--quiet",
            "--max-configs=1",  # the configuration given: WL_DOUBLE set or not, the other options default
            "--suppress=toomanyconfigs",  # its note that the others are not checked
            "--template={file}:{line}: {id}",
            *(["-DWL_DOUBLE"] if precision == "double" else ["-UWL_DOUBLE"]),
            f"--suppressions-list={SUPPRESSIONS}",
            "-Icsrc",
            *[f"-I{p.relative_to(root)}" for p in gen],
            *sorted(str(p.relative_to(root)) for p in (root / "csrc").glob("*.c")),
            *sorted(str(p.relative_to(root)) for d in gen for p in d.glob("*.c")),
            "canary/canary.c",
        ],
        capture_output=True,
        text=True,
        cwd=root,
        timeout=900,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    found, other = set(), []
    for line in r.stderr.splitlines():
        m = FINDING.match(line)
        if m:
            found.add((m.group(1), m.group(3)))
        elif line.strip():
            other.append(line)  # anything else cppcheck says (an addon that failed, a bail-out) fails too
    return found, other, r.stderr


@pytest.mark.parametrize("precision", ["float", "double"])
def test_no_misra_finding_left_in_the_library_and_the_generated_c(tree, precision):
    found, other, text = findings(tree, precision)
    assert not other, text[-3000:]
    assert found >= CANARY_RULES, f"the planted violations were not reported: the check is not working\n{text[-3000:]}"
    left = sorted(f for f in found if not f[0].startswith("canary/"))
    assert not left, f"MISRA findings without a deviation ({precision}): {left}\n{text[-6000:]}"
