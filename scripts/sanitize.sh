#!/usr/bin/env bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Hostile input (issue 14), run by scripts/test.sh after the Release suite:
#  1. build-asan: clang-14 with ASan+UBSan and libFuzzer coverage (-DRECUR3D_FUZZ=ON, -O1); the
#     unit tests and the replay of every fuzz corpus under the sanitizers;
#  2. a short fuzz pass: every target for RECUR3D_FUZZ_SECONDS (default 30) s, from the seeds;
#  3. build-tsan, opt-in (RECUR3D_TSAN=1): ThreadSanitizer, the flow-graph tests only. Debian's
#     libtbb is not built with TSan, so TSan cannot see the synchronisation inside it (a task
#     spawned by libtbb "races" with the main thread's writes before the spawn): every graph
#     test reports such races in TBB's task hand-over and in our task bodies' reads of data the
#     main thread wrote before the parallel loop. tests/tsan.supp silences the hand-over inside
#     TBB; the rest needs a libtbb built with -fsanitize=thread, which Debian does not ship.
# Environment: RECUR3D_FUZZ_SECONDS (0 skips the fuzz pass), RECUR3D_TSAN=1 runs step 3,
# RECUR3D_ASAN_EXCLUDE (a ctest -E regex of tests too slow under ASan; default below).
set -euo pipefail
cd "$(dirname "$0")/.."

jobs="$(nproc)"
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp}"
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

if [ "${RECUR3D_TSAN:-0}" != 0 ]; then
    t3=$(date +%s)
    # The tests whose code runs in the TBB flow graph (pipeline/graph.cpp) and its parallel nodes.
    tsan_tests=(graph_multiscan_test run_test)
    configure_and_build build-tsan -DRECUR3D_SANITIZE=thread -- recur3d "${tsan_tests[@]}"
    regex='^(GraphMultiScan|Run)\.'
    ctest --test-dir build-tsan --output-on-failure --timeout 600 -j "$jobs" -R "$regex"
    t4=$(date +%s)
    echo "sanitize: flow-graph tests under TSan passed in $((t4 - t3)) s (build included)"
fi
