#!/usr/bin/env bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Builds oneTBB with ThreadSanitizer, for the TSan step of scripts/sanitize.sh, and prints the
# directory to pass as -DTBB_DIR. Debian's libtbb is not built with TSan, so TSan cannot see the
# synchronisation inside it and reports every task hand-over as a race; a libtbb built with
# -fsanitize=thread (TBB's own TBB_SANITIZE option) lets TSan see it, and then no suppression is
# needed. The source is Debian's own (apt-get source), at the version of the installed
# libtbb-dev, so the headers and the library agree with the Release build's.
# Usage: scripts/tbb_tsan.sh [DIR]   (default build-tbb-tsan; reused when already built)
set -euo pipefail
cd "$(dirname "$0")/.."

dir="$(realpath -m "${1:-build-tbb-tsan}")"
version="$(dpkg-query -W -f='${Version}' libtbb-dev 2>/dev/null || true)"
if [ -z "$version" ]; then
    echo "tbb_tsan: libtbb-dev is not installed (scripts/setup.sh installs it)" >&2
    exit 1
fi
config="$dir/install/lib/cmake/TBB"
if [ -f "$config/TBBConfig.cmake" ] && [ "$(cat "$dir/version" 2>/dev/null)" = "$version" ]; then
    echo "$config"
    exit 0
fi
rm -rf "$dir"
mkdir -p "$dir/src"

# The source package needs a deb-src entry; Debian's images have only binary ones. One is added
# for the same mirror and release, signed by the same key.
if ! apt-cache showsrc onetbb 2>/dev/null | grep "^Version: $version\$" >/dev/null; then
    SUDO=""
    [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    . /etc/os-release
    echo "tbb_tsan: adding a deb-src entry for $VERSION_CODENAME (onetbb $version)" >&2
    printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: %s %s-updates\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
        "$VERSION_CODENAME" "$VERSION_CODENAME" |
        $SUDO tee /etc/apt/sources.list.d/recur3d-src.sources >/dev/null
    $SUDO apt-get update -qq
fi
# apt checks the downloaded files against the signed Sources index.
if ! (cd "$dir/src" && apt-get source --download-only -qq "onetbb=$version" >&2); then
    echo "tbb_tsan: could not fetch Debian's source of onetbb $version (needs deb.debian.org);" \
        "RECUR3D_TSAN=0 skips the TSan step" >&2
    exit 1
fi
orig="$(ls "$dir"/src/onetbb_*.orig.tar.*)"
tar -xf "$orig" -C "$dir/src"
top="$(tar -tf "$orig" | awk -F/ 'NR == 1 { print $1 }')"

echo "tbb_tsan: building oneTBB $version with -fsanitize=thread" >&2
if ! cmake -S "$dir/src/$top" -B "$dir/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DTBB_SANITIZE=thread \
    -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF -DTBBMALLOC_BUILD=OFF \
    -DCMAKE_INSTALL_PREFIX="$dir/install" -DCMAKE_INSTALL_LIBDIR=lib >"$dir/build.log" 2>&1 ||
    ! cmake --build "$dir/build" -j "$(nproc)" >>"$dir/build.log" 2>&1 ||
    ! cmake --install "$dir/build" >>"$dir/build.log" 2>&1; then
    tail -40 "$dir/build.log" >&2
    echo "tbb_tsan: the oneTBB build failed (log: $dir/build.log)" >&2
    exit 1
fi
echo "$version" >"$dir/version"
echo "$config"
