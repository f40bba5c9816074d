#!/usr/bin/env bash
# The 10x corpus benchmark (issue 17, item 7): runs pipelines/scale.toml one step at a time at
# each corpus size and prints, per stage, records in and out, CPU seconds (user + sys, the figure
# that stays comparable on a shared machine), records per CPU second, wall seconds and peak RSS,
# as a Markdown table for tests/bench/README.md.  Not run by ctest: 150,000 samples take minutes.
#   tests/bench/scale_bench.sh [--explica BIN] [--out DIR] [--samples N]...
# Defaults: build/explica, /tmp/explica_scale_bench, --samples 15000 --samples 150000.  A size N
# generates N/10 training problems (permute makes 10 samples of each) and N/100 test problems.
# Each step is its own `explica run --only STEP --force` process under /usr/bin/time, so the
# peak RSS is that stage's alone.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
explica=$top/build/explica
out=/tmp/explica_scale_bench
sizes=()
usage() { sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while (($#)); do
  case $1 in
    --explica) explica=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --samples) sizes+=("$2"); shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "scale_bench: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
((${#sizes[@]})) || sizes=(15000 150000)
[[ -x $explica ]] || { echo "scale_bench: no explica binary at $explica (build it, or pass --explica BIN)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "scale_bench: needs /usr/bin/time (Debian package 'time')" >&2; exit 2; }
for n in "${sizes[@]}"; do
  [[ $n =~ ^[0-9]+$ ]] && ((n >= 100 && n % 100 == 0)) ||
    { echo "scale_bench: --samples $n: want a multiple of 100, at least 100" >&2; exit 2; }
done

steps=(train_problems train_plans train_labeled train_permuted train_features model
       test_problems test_plans test_labeled scores)
echo "scale_bench: $explica, $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start"
echo
echo "| samples | step (stage) | records in → out | CPU s | records per CPU s | wall s | peak RSS |"
echo "|---|---|---|---|---|---|---|"
for n in "${sizes[@]}"; do
  dir=$out/$n
  mkdir -p "$dir"
  sets=(--set "train_problems.count=$((n / 10))" --set "test_problems.count=$((n / 100))")
  for step in "${steps[@]}"; do
    log=$dir/$step.log
    /usr/bin/time -o "$dir/$step.time" -f '%U %S %e %M' \
      "$explica" run "$top/pipelines/scale.toml" --out "$dir" --only "$step" --force "${sets[@]}" >"$log" 2>&1 ||
      { echo "scale_bench: step $step at $n samples failed, see $log" >&2; exit 1; }
    read -r user sys wall rss_kb <"$dir/$step.time"
    # The runner's line: "[step] N records in T s (from M: ...)" (no "from" for generate).
    line=$(grep -E "^\[$step\] [0-9]+ records in" "$log" | tail -1)
    records_out=$(sed -E 's/^\[[^]]*\] ([0-9]+) records.*/\1/' <<<"$line")
    records_in=$(sed -nE 's/.*\(from ([0-9]+):.*/\1/p' <<<"$line")
    stage=$(grep -E "^\[$step\] running stage" "$log" | sed -E 's/.*running stage ([a-z_]+).*/\1/' | tail -1)
    cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
    # Throughput in the records a stage consumes (plans solved, sequences trained on); generate's in
    # the records it makes.
    rate=$(awk -v r="${records_in:-$records_out}" -v c="$cpu" 'BEGIN { if (c > 0) printf "%.0f", r / c; else print "-" }')
    echo "| $n | $step ($stage) | ${records_in:-–} → $records_out | $cpu | $rate | $wall | $(awk -v k="$rss_kb" 'BEGIN { printf "%.1f MB", k / 1024 }') |"
  done
done
echo
echo "scale_bench: load average $(cut -d' ' -f1-3 /proc/loadavg) at the end"
