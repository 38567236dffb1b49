"""Branch coverage of csrc/ by the project's own tests (issue 22 point 11), as gcov measures it: the C tests,
the fuzz corpora and the ctypes tests, in float and in double (tests/coverage/run.py, figures published in
docs/reliability.md "Coverage").  The goal holds: at least 95 % of the branches taken in each precision, raw;
the floor reached holds; every branch not taken is listed, in tests/coverage/unreachable.tsv with the reason it
cannot be reached, or in tests/coverage/untested.tsv as a known gap (reachable, no test takes it yet; the list may
only shrink), so new code without a test shows up here; and no entry of either list is stale (a branch now taken,
or a snippet that no longer finds its line)."""

import json
import subprocess
import sys

import pytest

from conftest import ROOT, need_tools

sys.path.insert(0, str(ROOT / "tests" / "coverage"))
import run as coverage  # noqa: E402

#: Entries of tests/coverage/untested.tsv now (lower it as they are tested or justified; 0 ends the list).
MAX_KNOWN_GAPS = 35
#: The unit tests of tests/c (static functions called directly, or a hand-made vehicle), also built here with
#: the strict flags and run in both precisions outside the coverage run (their build as in coverage.C_TESTS).
UNIT_TESTS = ("test_p2a_units.c", "test_kin_units.c")


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    need_tools(["gcc", "gcov"], "the coverage run")
    out = tmp_path_factory.mktemp("coverage") / "coverage.json"
    r = subprocess.run(
        [sys.executable, str(ROOT / "tests" / "coverage" / "run.py"), "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=3600,
    )
    print(r.stdout)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-4000:]
    return json.loads(out.read_text())


@pytest.mark.parametrize("precision", coverage.PRECISIONS)
def test_coverage_does_not_fall(measured, precision):
    """The floor reached (raw): a change that leaves more branches untaken fails here."""
    r = measured["precisions"][precision]
    assert r["branches"] > 1000, r["branches"]  # every file of csrc/ was measured
    assert r["raw"] >= coverage.FLOOR, f"{precision}: {r['taken']} of {r['branches']} branches taken ({r['raw']:.2f} %)"


@pytest.mark.parametrize("precision", coverage.PRECISIONS)
def test_at_least_95_percent_of_the_branches_are_taken(measured, precision):
    """The goal of issue 22 point 11, raw (every branch counted, the unreachable ones too)."""
    r = measured["precisions"][precision]
    assert r["raw"] >= coverage.GOAL, f"{precision}: {r['taken']} of {r['branches']} branches taken ({r['raw']:.2f} %)"
    assert r["with_exclusions"] >= coverage.GOAL


def test_the_known_gaps_are_few():
    """tests/coverage/untested.tsv: the branches that can be reached and no test takes yet.  None may be added
    (a new gap is a test to write, or a reason in unreachable.tsv); the list only shrinks."""
    gaps = coverage.read_justified(coverage.UNTESTED)
    assert len(gaps) <= MAX_KNOWN_GAPS, "\n".join(f"{e['function']}: {e['snippet']}" for e in gaps)


@pytest.mark.xfail(
    strict=True,
    reason="the wheel-module code (steering-axis offsets in the double runtime, per-wheel ranges' saturation corners, "
    "the continuous transition's failing wheel map) has 47 known gap branches (35 rows) in tests/coverage/untested.tsv",
)
def test_no_known_gaps():
    """Every branch not taken is unreachable, with its reason: the list of known gaps is empty (a gap added
    later fails here: a test to write, or a reason in unreachable.tsv)."""
    assert coverage.read_justified(coverage.UNTESTED) == []


@pytest.mark.parametrize("precision", coverage.PRECISIONS)
@pytest.mark.parametrize("name", UNIT_TESTS)
def test_unit_tests_build_strictly_and_pass(name, precision, tmp_path):
    """The unit tests of tests/c with the library's strict warning set (-Werror), -O1, in float and double."""
    need_tools(["gcc"], "the C unit tests")
    from wlgen.codegen import cbuild

    spec = coverage.C_TESTS[name]
    csrc = ROOT / "csrc"
    sources = [csrc / s for s in spec["sources"]] if "sources" in spec else sorted(csrc.glob("*.c"))
    exe = tmp_path / name.removesuffix(".c")
    flags = [*cbuild.STRICT, "-O1", *spec.get("defines", []), *(["-DWL_DOUBLE"] if precision == "double" else [])]
    cmd = ["gcc", *flags, f"-I{csrc}", str(ROOT / "tests" / "c" / name), *map(str, sources), "-o", str(exe), "-lm"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    r = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.startswith(spec["expect"]), r.stdout[-3000:] + r.stderr[-2000:]


@pytest.mark.parametrize("precision", coverage.PRECISIONS)
def test_every_branch_not_taken_is_justified(measured, precision):
    r = measured["precisions"][precision]
    missed = [f"{m['file']}:{m['line']} {m['function']} branch {m['branch']}: {m['code']}" for m in r["not_justified"]]
    assert not missed, (
        f"{precision}: branches no test takes; add a test that takes each, or give the reason it cannot be "
        "reached in tests/coverage/unreachable.tsv:\n" + "\n".join(missed)
    )
    assert not r["stale"], "\n".join(r["stale"])


def test_one_branch_set_per_line(measured):
    """Every production build gave each line the same branches (the counts of two builds add up)."""
    assert not measured["conflicts"], measured["conflicts"]


def test_every_c_test_is_run():
    """A new C test in tests/c is counted: the run's table says how it is built and run."""
    assert {p.name for p in (ROOT / "tests" / "c").glob("*.c")} <= set(coverage.C_TESTS)


def test_the_report_finds_what_is_not_taken_and_what_is_stale():
    """The merge and the list on a made-up file: a branch not taken is reported unless listed; a listed
    branch that is taken, or a snippet that finds no line, is stale; the counts of two builds add up."""
    text = ["int f(int x)", "{", "    if (x > 0) {", "        return 1;", "    }", "    return x < -5 ? 2 : 3;", "}"]
    lines = {3: {"function": "f", "branches": [4, 0]}, 6: {"function": "f", "branches": [0, 2]}}
    data = {"lines": {"float": {"csrc/x.c": lines}}, "texts": {"csrc/x.c": text}, "conflicts": []}

    def entry(branches, snippet, row=1):
        return {
            "row": row,
            "precision": "both",
            "file": "csrc/x.c",
            "function": "f",
            "branches": branches,
            "snippet": snippet,
            "reason": "r",
        }

    r = coverage.report(data, [])["float"]
    assert (r["branches"], r["taken"], r["justified"]) == (4, 2, 0)
    assert [(m["line"], m["branch"]) for m in r["not_justified"]] == [(3, 1), (6, 0)]
    r = coverage.report(data, [entry("1", "if (x > 0)"), entry("0", "x < -5 ?", 2)])["float"]
    assert r["not_justified"] == [] and r["stale"] == [] and r["with_exclusions"] == 100.0 and r["raw"] == 50.0
    r = coverage.report(data, [entry("0", "if (x > 0)"), entry("0", "no such code", 2)])["float"]
    assert len(r["stale"]) == 2 and "taken now" in r["stale"][0] and "matches 0 lines" in r["stale"][1]
    gap = {**entry("0", "x < -5 ?", 3), "list": "untested.tsv"}
    r = coverage.report(data, [entry("1", "if (x > 0)")], [gap])["float"]
    assert r["not_justified"] == [] and (r["justified"], r["untested"]) == (1, 1)
    assert r["with_exclusions"] == 200.0 / 3  # a known gap stays counted as not taken


def test_the_lists_read():
    for e in [*coverage.read_justified(), *coverage.read_justified(coverage.UNTESTED)]:
        assert e["file"].startswith("csrc/") and e["function"] and e["snippet"] and len(e["reason"]) > 20, e
