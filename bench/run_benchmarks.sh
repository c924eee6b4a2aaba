#!/bin/sh
# Runs the DEM benchmark set recorded in docs/BENCHMARKS.md (about 9 minutes on 2 cores).
#   bench/run_benchmarks.sh BUILD_DIR [NATIVE_BUILD_DIR]
set -eu
bin="$1/bin/tidepile-bench-dem"
native="${2:-}"
repeat() { for run in 1 2 3; do "$@"; done; }
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# full model, timed 20 s after 1000 warm-up steps"
repeat "$bin" --scene pile2000 --threads 1,2 --seconds 20
repeat "$bin" --scene bed20000 --threads 1,2 --seconds 20
echo "# variants on one frozen configuration (dt = 1e-12 s), 1 thread"
for variant in "--material smooth" "--material glass_beads" "--material gravel" "--walls off" "--gravity 0"; do
  # shellcheck disable=SC2086
  repeat "$bin" --scene pile2000 --threads 1 --dt 1e-12 --warmup 10 --seconds 5 $variant
done
echo "# particle order"
for order in file morton shuffled; do repeat "$bin" --scene pile2000 --threads 1 --seconds 5 --order "$order"; done
for order in morton shuffled; do repeat "$bin" --scene bed20000 --threads 1 --seconds 5 --order "$order"; done
if [ -n "$native" ]; then
  echo "# -march=native build"
  repeat "$native/bin/tidepile-bench-dem" --scene pile2000 --threads 1,2 --seconds 10
fi
echo "# load at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
