#!/bin/sh
# A long fuzzing campaign: every harness of tests/fuzz/ over every example vehicle, one after the
# other, HOURS in all (split evenly), at the lowest CPU priority, from the committed seed corpus.
#
#     tests/fuzz/campaign.sh HOURS [WORKDIR]      (e.g. tests/fuzz/campaign.sh 8)
#     HARNESSES="runtime" tests/fuzz/campaign.sh 1   (only these harnesses: the hours split over them)
#
# WORKDIR (default /tmp/wlgen-fuzz-campaign) keeps the binaries, the grown corpora, the logs and any
# finding (WORKDIR/findings/<harness>-crash-*; replay one with FUZZ_TRACE=1 WORKDIR/bin/fuzz_<harness> FILE).
# At the end it prints per harness the executions, the seconds, the findings, the harness's counters over
# the whole run (fuzzing: calls, faults injected, NaN readings, stuck motors, ...) and over a replay of the
# grown corpus (replay: ...); exit status 1 if anything was found.
set -eu
HOURS=${1:?usage: campaign.sh HOURS [WORKDIR]}
WORK=${2:-/tmp/wlgen-fuzz-campaign}
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
mkdir -p "$WORK/bin" "$WORK/findings" "$WORK/logs"
python3 "$HERE/build.py" "$WORK/bin" >/dev/null
HARNESSES=${HARNESSES:-kinematics plan2arc runtime}
EACH=$(python3 -c "import sys; print(max(1, int(float(sys.argv[1]) * 3600 / len(sys.argv[2].split()))))" "$HOURS" "$HARNESSES")
status=0
for h in $HARNESSES; do
    mkdir -p "$WORK/corpus/$h"
    cp -n "$HERE/corpus/$h/"* "$WORK/corpus/$h/" 2>/dev/null || true
    start=$(date +%s)
    if ! FUZZ_STATS=1 nice -n 19 "$WORK/bin/fuzz_$h" -max_total_time="$EACH" -print_final_stats=1 -rss_limit_mb=2048 \
        -artifact_prefix="$WORK/findings/$h-" "$WORK/corpus/$h" >"$WORK/logs/$h.log" 2>&1; then
        status=1
    fi
    secs=$(( $(date +%s) - start ))
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$WORK/logs/$h.log" | tail -1)
    found=$(ls "$WORK/findings" | grep -c "^$h-" || true)
    during=$(grep '^FUZZ_STATS' "$WORK/logs/$h.log" | tail -1 | sed 's/^FUZZ_STATS/fuzzing:/')
    replay=$(cd "$WORK" && FUZZ_STATS=1 "$WORK/bin/fuzz_$h" "$WORK/corpus/$h"/* 2>/dev/null | grep FUZZ_STATS | sed 's/^FUZZ_STATS/replay:/' || true)
    echo "$h: executions=${execs:-?} seconds=$secs findings=$found corpus=$(ls "$WORK/corpus/$h" | wc -l) ${during:-} ${replay:-}"
done
exit $status
