#!/usr/bin/env bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Set-up (install what is missing, build), then the whole test suite through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure --timeout 300 -j "$(nproc)"
