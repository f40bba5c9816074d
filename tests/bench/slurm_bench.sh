#!/usr/bin/env bash
# The overhead of `explica run --slurm` (issue 25, item 6, the small part): on the two-node test
# cluster of tests/pipelines/slurm_cluster.sh (started and stopped here; needs root), prints
#   - the scheduling latency of one job and of one array task (sbatch of `true` until squeue
#     shows it COMPLETED, polled every 50 ms), and
#   - the quickstart (small: --set train_problems.count=N) run locally and with --slurm at a few
#     shard sizes: wall seconds, jobs (array tasks) submitted, and the overhead per task
#     ((slurm - local) / tasks), polling every 0.3 s (--slurm-poll; the default, 10 s, would
#     measure the interval rather than explica).
# Not run by ctest.  Usage: tests/bench/slurm_bench.sh [--explica BIN] [--count N]
# (defaults: build/explica, 200).  The figures are wall-clock on a shared 2-core machine, so
# they are an upper bound of the latency on an idle one.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
explica=$top/build/explica
count=200
while (($#)); do
  case $1 in
    --explica) explica=$2; shift 2 ;;
    --count) count=$2; shift 2 ;;
    -h|--help) sed -n '2,12p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "slurm_bench: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ -x $explica ]] || { echo "slurm_bench: no explica binary at $explica (build it, or pass --explica BIN)" >&2; exit 2; }
dir=$(mktemp -d /tmp/explica-slurm-bench.XXXXXX)
chmod 0755 "$dir"  # munged (user munge) must reach its socket in there
trap '"$top/tests/pipelines/slurm_cluster.sh" stop "$dir/cluster" >/dev/null 2>&1; rm -rf "$dir"' EXIT
"$top/tests/pipelines/slurm_cluster.sh" start "$dir/cluster" || exit $?
export SLURM_CONF=$dir/cluster/slurm.conf
now() { date +%s.%N; }
latency() {  # sbatch ARGS...: seconds until every task of the job is COMPLETED
  local t0 job
  t0=$(now)
  job=$(sbatch --parsable -o /dev/null "$@" --wrap true)
  while squeue -h -r --states=all -j "$job" -o %T | grep -qv COMPLETED; do sleep 0.05; done
  echo "$(now) - $t0" | bc -l
}
one=$(latency)
arr=$(latency --array=0-39)
printf 'one job: %.2f s from sbatch to COMPLETED\n' "$one"
printf 'array of 40 tasks on 4 CPUs: %.2f s, %.3f s per task\n' "$arr" "$(echo "$arr / 40" | bc -l)"
set_args=(--set "train_problems.count=$count" --set "test_problems.count=$((count / 4))")
t0=$(now)
"$explica" run quickstart "${set_args[@]}" --out "$dir/local" 2>/dev/null
local_s=$(echo "$(now) - $t0" | bc -l)
printf '| run | wall s | array tasks | overhead per task s |\n|---|---|---|---|\n'
printf '| local | %.2f | 0 | - |\n' "$local_s"
for shard in 100 25 10; do
  t0=$(now)
  "$explica" run quickstart "${set_args[@]}" --out "$dir/slurm-$shard" --slurm --shard-size "$shard" --slurm-poll 0.3 2>"$dir/log-$shard"
  s=$(echo "$(now) - $t0" | bc -l)
  tasks=$(grep -o 'submitted: [0-9]* array' "$dir/log-$shard" | awk '{n += $2} END {print n}')
  cmp -s <(grep -o '"content_hash": "[^"]*"' "$dir/local/manifest.json") \
         <(grep -o '"content_hash": "[^"]*"' "$dir/slurm-$shard/manifest.json") || echo "DIFFERENT BYTES at shard size $shard"
  printf '| --slurm --shard-size %s | %.2f | %s | %.3f |\n' "$shard" "$s" "$tasks" "$(echo "($s - $local_s) / $tasks" | bc -l)"
done
