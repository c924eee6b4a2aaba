#!/bin/sh
# Installs what is missing (Debian 12 packages), then configures and builds tidepile
# (Release, -O3) in build/. Safe to run again: it rebuilds only what changed.
# usage: scripts/setup.sh [--ci]     --ci: compiler warnings are errors, as in CI
set -eu
cd "$(dirname "$0")/.."
scripts/install-deps.sh
werror=OFF
[ "${1:-}" = "--ci" ] && werror=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DTIDEPILE_WERROR="$werror" >/dev/null
cmake --build build -j"$(nproc)"
