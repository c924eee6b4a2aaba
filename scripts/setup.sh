#!/bin/sh
# Installs what is missing (Debian 12 packages), then configures and builds tidepile
# (Release, -O3) in build/. Safe to run again: it rebuilds only what changed.
# usage: scripts/setup.sh [--all|--ci]
#   (none)  the runner and the stages only: what `tidepile run` needs (README command 1)
#   --all   everything: also the tests and the benchmarks
#   --ci    everything, compiler warnings as errors, and the tests against a real one-node Slurm
#           cluster (Debian's slurm-wlm and munge; started and stopped by the tests), as in CI
#           (README command 2)
set -eu
cd "$(dirname "$0")/.."
werror=OFF
target="--target tidepile-stages"
deps=""
slurm_tests=OFF
# the first run builds each library as a few large translation units (CMake's unity build): the
# headers (Eigen, spdlog, yaml-cpp, HDF5) are parsed once per library, ~30 % less compile time;
# the full builds keep one unit per file, the faster to rebuild after an edit
unity=ON
case "${1:-}" in
  --ci) werror=ON target="" deps="--test --slurm" unity=OFF slurm_tests=ON ;;
  --all) target="" deps="--test" unity=OFF ;;
  "") ;;
  *) echo "usage: scripts/setup.sh [--all|--ci]" >&2; exit 2 ;;
esac
# shellcheck disable=SC2086
scripts/install-deps.sh $deps
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DTIDEPILE_WERROR="$werror" -DCMAKE_UNITY_BUILD="$unity" \
  -DTIDEPILE_SLURM_TESTS="$slurm_tests" >/dev/null
# shellcheck disable=SC2086
cmake --build build -j"$(nproc)" $target
