#!/usr/bin/env bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Hostile input (issue 14), run by scripts/test.sh after the Release suite:
#  1. build-asan: clang-14 with ASan+UBSan and libFuzzer coverage (-DRECUR3D_FUZZ=ON, -O1); the
#     unit tests and the replay of every fuzz corpus under the sanitizers;
#  2. a short fuzz pass: every target for RECUR3D_FUZZ_SECONDS (default 30) s, from the seeds;
#  3. build-tsan: ThreadSanitizer, the flow-graph tests, against a libtbb built with TSan from
#     Debian's source (scripts/tbb_tsan.sh, build-tbb-tsan/, under a minute, once). Debian's libtbb is
#     not built with TSan, so against it TSan cannot see the synchronisation inside TBB and
#     reports every task hand-over as a race; against the TSan-built one the graph tests run with
#     no suppression.
# Environment: RECUR3D_ASAN=0 skips steps 1 and 2, RECUR3D_FUZZ_SECONDS (0 skips the fuzz pass),
# RECUR3D_TSAN=0 skips step 3,
# RECUR3D_ASAN_EXCLUDE (a ctest -E regex of tests too slow under ASan; default below).
set -euo pipefail
cd "$(dirname "$0")/.."

jobs="$(nproc)"
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}"
# HDF5 leaks a few kB inside the library on corrupt files (tests/fuzz/lsan.supp).
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0}"

configure_and_build() {  # DIR, cmake options..., then -- and the targets ("" = all)
    local dir="$1"
    shift
    local opts=() targets=()
    while [ $# -gt 0 ] && [ "$1" != "--" ]; do opts+=("$1"); shift; done
    [ $# -gt 0 ] && shift
    targets=("$@")
    mkdir -p "$dir"
    if ! cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 \
        -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DRECUR3D_WERROR="$werror" \
        "${opts[@]}" >"$dir/configure.log" 2>&1; then
        cat "$dir/configure.log" >&2
        echo "sanitize: cmake configure of $dir failed" >&2
        exit 1
    fi
    local target_args=()
    for t in "${targets[@]}"; do target_args+=(--target "$t"); done
    if ! cmake --build "$dir" -j "$jobs" "${target_args[@]}" >"$dir/build.log" 2>&1; then
        grep -E 'error|Error' -A3 "$dir/build.log" | head -60 >&2
        echo "sanitize: build of $dir failed (log: $dir/build.log)" >&2
        exit 1
    fi
}

if [ "${RECUR3D_ASAN:-1}" != 0 ]; then
    t0=$(date +%s)
    configure_and_build build-asan -DRECUR3D_FUZZ=ON --
    t1=$(date +%s)
    echo "sanitize: build-asan (ASan+UBSan, fuzz targets) built in $((t1 - t0)) s"
    exclude="${RECUR3D_ASAN_EXCLUDE:-^$}"
    ctest --test-dir build-asan --output-on-failure --timeout 600 -j "$jobs" -E "$exclude"
    t2=$(date +%s)
    echo "sanitize: unit tests and fuzz corpora under ASan+UBSan passed in $((t2 - t1)) s"

    seconds="${RECUR3D_FUZZ_SECONDS:-30}"
    if [ "$seconds" != 0 ]; then
        work="$(mktemp -d /tmp/recur3d_fuzz_ci.XXXXXX)"
        bash scripts/fuzz.sh --build build-asan --seconds "$seconds" --jobs "$jobs" --work "$work"
        rm -rf "$work"
        t3=$(date +%s)
        echo "sanitize: fuzz pass (${seconds} s per target) found nothing in $((t3 - t2)) s"
    fi
fi

if [ "${RECUR3D_TSAN:-1}" != 0 ]; then
    t3=$(date +%s)
    tbb_dir="$(bash scripts/tbb_tsan.sh build-tbb-tsan)"
    t4=$(date +%s)
    echo "sanitize: libtbb with TSan ready in $((t4 - t3)) s ($tbb_dir)"
    # The tests whose code runs in a TBB flow graph and its parallel nodes: learning and encoding
    # (pipeline/graph.cpp) and the streamed compress (pipeline/compress.cpp), at several thread
    # counts.
    tsan_tests=(graph_multiscan_test run_test compact_test)
    configure_and_build build-tsan -DRECUR3D_SANITIZE=thread -DTBB_DIR="$tbb_dir" -- \
        recur3d "${tsan_tests[@]}"
    # The TSan build must run against that libtbb (CMake's build RPATH names it; checked). grep
    # reads all of ldd's output (not -q): under pipefail its early exit could kill ldd with
    # SIGPIPE and fail the check although the library matched (it did once, on a loaded machine).
    if ! ldd build-tsan/recur3d | grep "$(dirname "$(dirname "$(dirname "$tbb_dir")")")" >/dev/null; then
        echo "sanitize: build-tsan/recur3d does not load the TSan libtbb from $tbb_dir" >&2
        exit 1
    fi
    regex='^(GraphMultiScan\.|Run\.|Compact\.(StreamingFromAFile|RoundTripThroughBytes))'
    ctest --test-dir build-tsan --output-on-failure --timeout 900 -j "$jobs" -R "$regex"
    t5=$(date +%s)
    echo "sanitize: flow-graph tests under TSan (no suppressions) passed in $((t5 - t4)) s" \
        "(build included)"
fi
