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
# Hostile input (issue 14): ASan+UBSan unit tests, a short fuzz pass, TSan graph tests. Opt-in
# (RECUR3D_SANITIZERS=1) until one whole pass has been run and timed: it builds the tree twice
# more and was estimated at +30 min, not measured.
if [ "${RECUR3D_SANITIZERS:-0}" != 0 ]; then
    bash scripts/sanitize.sh
fi
