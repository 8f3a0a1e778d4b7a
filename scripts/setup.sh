#!/usr/bin/env bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Installs what is missing (Debian 12 packages, as root), then configures and builds Release
# into build/. Idempotent: quiet when everything is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
    build-essential cmake pkg-config clang-format
    libtbb-dev libeigen3-dev libnanoflann-dev libhdf5-dev libspdlog-dev libcli11-dev
    libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev liblzf-dev zlib1g-dev
    clang-14 libclang-rt-14-dev
    python3 python3-numpy python3-matplotlib python3-h5py draco
    libopenmpi-dev openmpi-bin  # the MPI build (RECUR3D_MPI, issue 15) and its mpirun tests
    chromium  # the browser tests of `recur3d view` (web/README.md)
)
missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
# Node.js and npm build the page template of `recur3d view` (web/); any node >= 18 will do, so
# a machine that has them from elsewhere (e.g. NodeSource's nodejs, which bundles npm) keeps them.
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}"
    SUDO=""
    [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# three.js, esbuild and playwright-core at the versions of web/package-lock.json, before CMake
# (which builds the page template from them); again only when the lock file changed.
if [ ! -f web/node_modules/.package-lock.json ] ||
    [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
    echo "setup: npm ci in web/"
    if ! (cd web && npm ci --no-audit --no-fund --loglevel=error); then
        echo "setup: npm ci in web/ failed (needs the npm registry)" >&2
        exit 1
    fi
fi

build_type="${RECUR3D_BUILD_TYPE:-Release}"
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
mkdir -p build
if ! cmake -S . -B build -DCMAKE_BUILD_TYPE="$build_type" -DRECUR3D_WERROR="$werror" \
    -DRECUR3D_BUILD_BENCHMARKS="${RECUR3D_BUILD_BENCHMARKS:-OFF}" \
    -DRECUR3D_MPI="${RECUR3D_MPI:-ON}" >build/configure.log 2>&1; then
    cat build/configure.log >&2
    echo "setup: cmake configure failed (log: build/configure.log)" >&2
    exit 1
fi
if ! cmake --build build -j "$(nproc)" >build/build.log 2>&1; then
    grep -E 'error|Error' -A3 build/build.log | head -60 >&2
    echo "setup: build failed (log: build/build.log)" >&2
    exit 1
fi
grep -E 'warning:' build/build.log | head -20 || true
[ -x build/recur3d ] || { echo "setup: build/recur3d was not built" >&2; exit 1; }
echo "setup: build/recur3d is ready"
