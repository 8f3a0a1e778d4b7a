#!/usr/bin/env bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Runs the libFuzzer targets of tests/fuzz (built with -DRECUR3D_FUZZ=ON), each for SECONDS on
# its seed corpus tests/data/fuzz_corpus/NAME (read only) plus a work corpus outside the repository
# that keeps what the fuzzer found between runs. Limits as issue 14 asks: a crash, a sanitizer
# report, an input slower than 10 s, an allocation or RSS above 2 GB is a finding. Findings are
# written to WORK/artifacts/NAME/ and the script exits 1.
#
# Usage: scripts/fuzz.sh [--build DIR] [--seconds S] [--jobs J] [--work DIR] [NAME...]
#   defaults: build-asan, 30 s, 1 target at a time, $RECUR3D_FUZZ_WORK or /tmp/recur3d_fuzz,
#   every target.
set -euo pipefail
cd "$(dirname "$0")/.."

build=build-asan
seconds=30
jobs=1
work="${RECUR3D_FUZZ_WORK:-/tmp/recur3d_fuzz}"
names=()
while [ $# -gt 0 ]; do
    case "$1" in
        --build) build="$2"; shift 2 ;;
        --seconds) seconds="$2"; shift 2 ;;
        --jobs) jobs="$2"; shift 2 ;;
        --work) work="$2"; shift 2 ;;
        -h|--help) sed -n '3,13p' "$0"; exit 0 ;;
        *) names+=("$1"); shift ;;
    esac
done
if [ ${#names[@]} -eq 0 ]; then
    for src in tests/fuzz/*_fuzz.cpp; do
        n=$(basename "$src" _fuzz.cpp)
        names+=("$n")
    done
fi

run_one() {
    local name="$1" bin="$build/tests/fuzz/${1}_fuzz"
    [ -x "$bin" ] || { echo "fuzz: $bin not built (cmake -DRECUR3D_FUZZ=ON)" >&2; return 1; }
    mkdir -p "$work/$name" "$work/artifacts/$name"
    local log="$work/$name.log" start end rc=0
    start=$(date +%s)
    LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0}" \
    ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}" \
    UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}" \
        "$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 \
        -print_final_stats=1 -artifact_prefix="$work/artifacts/$name/" \
        "$work/$name" "tests/data/fuzz_corpus/$name" >"$log" 2>&1 || rc=$?
    end=$(date +%s)
    local execs
    execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    if [ $rc -eq 0 ]; then
        printf 'fuzz: %-16s ok      %4d s  %10s runs\n' "$name" $((end - start)) "$execs"
    else
        printf 'fuzz: %-16s FOUND   %4d s  (log %s, inputs in %s)\n' "$name" $((end - start)) \
            "$log" "$work/artifacts/$name/" >&2
        grep -E 'ERROR|runtime error|recur3d fuzz finding|SUMMARY' "$log" | head -5 >&2 || true
    fi
    return $rc
}
export -f run_one
export build seconds work

failed=0
printf '%s\n' "${names[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {} || failed=1
exit $failed
