#!/usr/bin/env bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Set-up (install what is missing, build), then the whole test suite through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Formatting (../shared/STYLE.md): every C++ source as clang-format 14 writes it.
if ! git ls-files -z '*.cpp' '*.hpp' | xargs -0 clang-format --dry-run --Werror; then
    echo "test: unformatted files above; run: git ls-files '*.cpp' '*.hpp' | xargs clang-format -i" >&2
    exit 1
fi
ctest --test-dir build --output-on-failure --timeout 300 -j "$(nproc)"
# Hostile input (issue 14), scripts/sanitize.sh: the unit tests and the fuzz corpora under
# ASan+UBSan, every fuzz target for 30 s, then the flow-graph tests under TSan (against a libtbb
# built with TSan, scripts/tbb_tsan.sh). On this 2-core machine, loaded by other builds: the ASan
# build 41 min, its tests 23 min, the fuzz pass 4 min (sanitize.sh prints each time, so the CI
# log shows them there). RECUR3D_SANITIZERS=0 skips it (a quick local check).
if [ "${RECUR3D_SANITIZERS:-1}" != 0 ]; then
    bash scripts/sanitize.sh
fi
