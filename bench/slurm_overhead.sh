#!/usr/bin/env bash
# The Slurm executor's overhead per job (issue 33, docs/BENCHMARKS.md "Slurm overhead"), on a
# running cluster (scripts/slurm-local-cluster.sh start; eval "$(scripts/slurm-local-cluster.sh env)"):
#   1. submit-to-start latency: a trivial job submitted, the time until its script runs (N times);
#   2. the runner's cost per 1000 jobs: `tidepile run` of a 1000-run matrix of a trivial stage with
#      --executor slurm; the runner's own CPU time (with its sbatch and squeue calls), its wall
#      time, and its sbatch calls.
#
#   bench/slurm_overhead.sh BUILD_DIR [N_LATENCY=20] [N_RUNS=1000]
set -euo pipefail
build=${1:?usage: bench/slurm_overhead.sh BUILD_DIR [N_LATENCY] [N_RUNS]}
build=$(cd "$build" && pwd)
n_latency=${2:-20}
n_runs=${3:-1000}
[[ -n ${SLURM_CONF:-} ]] || { echo "SLURM_CONF is not set (eval \"\$(scripts/slurm-local-cluster.sh env)\")" >&2; exit 2; }
work=$(mktemp -d /tmp/tidepile-slurm-bench.XXXXXX)
trap 'rm -rf "$work"' EXIT

now() { date +%s.%N; }

echo "submit-to-start latency, $n_latency jobs one after another:"
latencies=()
for i in $(seq "$n_latency"); do
  t0=$(now)
  sbatch --parsable --output=/dev/null --wrap "date +%s.%N > $work/started.$i" >/dev/null
  until [[ -s $work/started.$i ]]; do sleep 0.01; done
  latencies+=("$(awk -v a="$(cat "$work/started.$i")" -v b="$t0" 'BEGIN {print a - b}')")
done
printf '%s\n' "${latencies[@]}" | sort -g | awk '{a[NR]=$1} END {printf "  median %.2f s, min %.2f s, max %.2f s\n", a[int((NR+1)/2)], a[1], a[NR]}'

echo "the runner, $n_runs runs of a trivial stage as Slurm jobs:"
{
  echo "version: 1"
  echo "matrix:"
  echo "  v: [$(seq -s ', ' "$n_runs")]"
  echo "stages:"
  echo "  p: {run: teststage, params: {value: \"\${v}\"}}"
} >"$work/wf.yaml"
cd "$work"
mkdir shim
printf '#!/bin/sh\necho x >> %s/sbatch.calls\nexec %s "$@"\n' "$work" "$(command -v sbatch)" >shim/sbatch
chmod +x shim/sbatch
PATH=$work/shim:$PATH /usr/bin/time -f "%U %S %e" -o "$work/time" \
  "$build/bin/tidepile" run wf.yaml --stage-path "$build/bin" --executor slurm -j "$n_runs" --poll 2 --store "$work/store" \
  >"$work/run.log" 2>&1 || { tail -20 "$work/run.log"; exit 1; }
read -r user sys wall <"$work/time"
ran=$(grep -c "ran p\[" "$work/run.log" || true)
echo "  $ran of $n_runs ran; sbatch calls $(wc -l <"$work/sbatch.calls"); runner CPU $(awk -v u="$user" -v s="$sys" 'BEGIN {print u + s}') s (user $user, sys $sys), wall $wall s"
echo "  runner CPU per 1000 jobs: $(awk -v u="$user" -v s="$sys" -v n="$n_runs" 'BEGIN {printf "%.1f", (u + s) * 1000 / n}') s"
