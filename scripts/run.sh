#!/usr/bin/env bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Set-up (install what is missing, build), then the main job on the built-in default.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec build/recur3d demo "$@"
