#!/bin/sh
# Work-precision study of tidepile-flyby (docs/flyby.md): error against the analytic orbit, the
# invariants and a tight-tolerance reference, against wall time, for several tolerances.
# Usage: apps/flyby/work_precision.sh BUILD_DIR [extra --set options for tidepile-flyby]
# Needs h5dump (hdf5-tools) and python3.
set -eu
build=${1:?usage: $0 BUILD_DIR [--set key=value ...]}
shift
bin=$build/bin
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin/tidepile-rubblepile" --quiet --out "$work/body.h5"
value() { h5dump -m %.17g -d "$2" "$1" | awk '/\(0\):/{print $2; exit}'; }
quaternions() { h5dump -m %.17g -d /attitude/quaternion -w 0 "$1" | awk '/\([0-9]+,0\):/{sub(/^ *\([0-9]+,0\): */, ""); gsub(/,/, " "); print}'; }
run() {  # tolerance -> flyby file; the wall time is the best of three runs
  tol=$1
  shift
  best=
  for i in 1 2 3; do
    "$bin/tidepile-flyby" --quiet --in body="$work/body.h5" --out "$work/$tol.h5" --set tolerance="$tol" "$@"
    t=$(h5dump -a /wall_time_s "$work/$tol.h5" | awk '/\(0\):/{print $2; exit}')
    best=$(python3 -c "print(min(float(x) for x in '$best $t'.split()))")
  done
  echo "$best"
}
run 1e-14 "$@" > /dev/null
quaternions "$work/1e-14.h5" > "$work/ref.txt"
echo "| tolerance | steps (rejected) | RHS evaluations | wall time [s] | wall time, cadence 600 s [s] | orbit error (rel.) | energy drift (rel.) | L drift (rel.) | attitude vs 1e-14 [rad] | error estimate |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for tol in 1e-6 1e-8 1e-10 1e-11 1e-12 1e-13; do
  wall_coarse=$(run "$tol" "$@" --set cadence=600)
  wall=$(run "$tol" "$@")
  f="$work/$tol.h5"
  quaternions "$f" > "$work/q.txt"
  attitude=$(python3 - "$work/q.txt" "$work/ref.txt" <<'PY'
import math, sys
worst = 0.0
for a, b in zip(open(sys.argv[1]), open(sys.argv[2])):
    p = [float(x) for x in a.split()]; q = [float(x) for x in b.split()]
    sign = 1.0 if sum(x * y for x, y in zip(p, q)) >= 0 else -1.0  # q and -q are one attitude
    chord = math.sqrt(sum((x - sign * y) ** 2 for x, y in zip(p, q)))
    worst = max(worst, 4 * math.asin(min(1.0, chord / 2)))  # rotation angle between unit quaternions
print(f"{worst:.2e}")
PY
)
  printf "| %s | %s (%s) | %s | %.3f | %.3f | %.2e | %.2e | %.2e | %s | %.2e |\n" "$tol" \
    "$(value "$f" /integrator/accepted_steps)" "$(value "$f" /integrator/rejected_steps)" \
    "$(value "$f" /integrator/evaluations)" "$wall" "$wall_coarse" \
    "$(value "$f" /error_estimates/orbit_position_error_relative)" \
    "$(value "$f" /error_estimates/energy_drift_relative)" \
    "$(value "$f" /error_estimates/angular_momentum_drift_relative)" "$attitude" \
    "$(value "$f" /error_estimates/integration_error_estimate)"
done
