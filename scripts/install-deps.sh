#!/bin/sh
# Installs, from Debian 12 packages, what tidepile needs to build, test and draw its report.
# Idempotent: prints nothing and touches nothing when every package is present.
# usage: scripts/install-deps.sh [--test] [--slurm]
#   --test: also what only the test suite uses
#   --slurm: Debian's Slurm and munge, for the tests against a real one-node cluster
#            (scripts/slurm-local-cluster.sh; CMake's TIDEPILE_SLURM_TESTS)
set -eu
packages="build-essential cmake git pkg-config
  libeigen3-dev libhdf5-dev libyaml-cpp-dev libspdlog-dev libcli11-dev libgtest-dev libssl-dev
  hdf5-tools python3 python3-matplotlib python3-h5py python3-numpy python3-yaml"
# valgrind: the readers and the runner under memcheck (ctest sanitize.readers-and-runner-under-valgrind);
# chromium: the run and report pages in a browser (ctest report.pages-in-a-browser)
for flag in "$@"; do
  case $flag in
    --test) packages="$packages valgrind chromium" ;;
    --slurm) packages="$packages slurm-wlm munge" ;;
    *) echo "usage: scripts/install-deps.sh [--test] [--slurm]" >&2; exit 2 ;;
  esac
done
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
echo "tidepile: installing missing Debian packages:$missing"
export DEBIAN_FRONTEND=noninteractive
# apt's own lines (E:, debconf's warnings) go to a log, shown only when it fails
log="${TMPDIR:-/tmp}/tidepile-apt.log"
# shellcheck disable=SC2086
if ! { $sudo apt-get update -qq && $sudo apt-get install -y -qq --no-install-recommends $missing; } >"$log" 2>&1; then
  echo "tidepile: apt-get failed; the end of its output ($log):" >&2
  tail -n 20 "$log" >&2
  exit 1
fi
echo "tidepile: installed (apt's output: $log)"
