#!/bin/sh
# Installs, from Debian 12 packages, what tidepile needs to build, test and draw its report.
# Idempotent: prints nothing and touches nothing when every package is present.
set -eu
packages="build-essential cmake git pkg-config
  libeigen3-dev libhdf5-dev libyaml-cpp-dev libspdlog-dev libcli11-dev libgtest-dev libssl-dev
  hdf5-tools python3 python3-matplotlib python3-h5py python3-numpy python3-yaml"
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
echo "tidepile: installing missing Debian packages:$missing"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
# shellcheck disable=SC2086
$sudo apt-get install -y -qq --no-install-recommends $missing >/dev/null
