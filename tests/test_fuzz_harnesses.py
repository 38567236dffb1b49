"""The libFuzzer harnesses of tests/fuzz/ (kinematics, 2-arc planner, runtime; every example vehicle in each):
each built and run for a bounded time from its committed seed corpus with no finding, and each invariant
check proved to have teeth: a build with a planted defect (-DFUZZ_INJECT=K) must abort on the seeds."""

import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, need, need_tools

sys.path.insert(0, str(ROOT / "tests" / "fuzz"))
import build as fuzz_build  # noqa: E402

SECONDS = 15  # per harness in CI; tests/fuzz/campaign.sh HOURS runs the long campaign


def _clang_fuzzer():
    need_tools(["clang"], "the libFuzzer harnesses")


@pytest.fixture(scope="module")
def bindir(tmp_path_factory):
    _clang_fuzzer()
    d = tmp_path_factory.mktemp("fuzz")
    try:
        for h in fuzz_build.HARNESSES:
            fuzz_build.build(d, h)
    except fuzz_build.BuildFailed as e:
        need(
            "clang's libFuzzer runtime is not installed" if "cannot find" in str(e) and "fuzzer" in str(e) else None,
            "the libFuzzer harnesses",
        )
        raise
    return d


def test_every_example_vehicle_is_fuzzed():
    assert set(fuzz_build.VEHICLES) == {p.stem for p in (ROOT / "vehicles").glob("*.yaml")}
    for h in fuzz_build.HARNESSES:
        seeds = list((ROOT / "tests" / "fuzz" / "corpus" / h).iterdir())
        assert {s.name.split("-")[0] for s in seeds} == set(fuzz_build.VEHICLES), h


@pytest.mark.parametrize("harness", fuzz_build.HARNESSES)
def test_harness_runs_clean_from_its_seed_corpus(bindir, harness, tmp_path):
    corpus = tmp_path / "corpus"
    shutil.copytree(ROOT / "tests" / "fuzz" / "corpus" / harness, corpus)
    r = subprocess.run(
        [
            str(bindir / f"fuzz_{harness}"),
            f"-max_total_time={SECONDS}",
            "-seed=1",
            "-rss_limit_mb=2048",
            "-print_final_stats=1",
            f"-artifact_prefix={tmp_path}/",
            str(corpus),
        ],
        capture_output=True,
        text=True,
        timeout=SECONDS + 120,
    )
    assert r.returncode == 0 and "INVARIANT" not in r.stderr, r.stderr[-4000:]
    execs = int(r.stderr.split("stat::number_of_executed_units:")[1].split()[0])
    assert execs > 1000, execs  # it really ran


# (harness, K, the message the planted defect must trigger)
PLANTED = [
    ("runtime", 1, "steer_to: set-point not finite or outside the limits"),
    ("runtime", 2, "drive_at: speed not finite or above wheel_speed"),
    ("runtime", 5, "drive_at: a wheel driven away from rest after a stop"),
    ("kinematics", 3, "steer set-point outside the limits"),
    ("plan2arc", 4, "more point evaluations than WL_P2A_MAX_EVAL"),
]


@pytest.mark.parametrize("harness,k,message", PLANTED, ids=[f"{h}-inject{k}" for h, k, _ in PLANTED])
def test_a_planted_defect_makes_the_harness_abort(bindir, harness, k, message, tmp_path):
    exe = fuzz_build.build(bindir, harness, vehicles=("car4",), inject=k)
    seeds = sorted((ROOT / "tests" / "fuzz" / "corpus" / harness).glob("car4-*"))
    r = subprocess.run(
        [str(exe), f"-artifact_prefix={tmp_path}/", *map(str, seeds)], capture_output=True, text=True, timeout=120
    )
    assert r.returncode != 0 and "INVARIANT VIOLATED" in r.stderr and message in r.stderr, r.stderr[-3000:]
