#!/usr/bin/env bash
# The own-domain template per domain (issue 31): pipelines/own-domain.toml with only the settings
# docs/own-domain.md documents (domain, problems, tasks file), on every IPC domain shipped in
# datasets/ipc/ with a tasks file, and on any further domain folder given with --extra DIR (a
# domain.pddl, a domain.tasks and problems; the first half of the problems by name train, the rest
# are held out).  Prints, per domain: wall seconds of the whole run and of each step, the label
# and label-pair counts of the training corpus, the model's features, how many held-out problems
# FF-EXPD's plan differs from FF's on, and the report's verdicts (EXPD-SELECT vs RAND-SELECT,
# FF-EXPD vs FF: holds / does not hold with the p-value).  Anchor: issue 31's goal, each domain
# within 300 s on 2 cores, or stopped within 60 s by a message naming the setting to change.
#   tests/bench/own_domain_bench.sh [--explica BIN] [--out DIR] [--only NAME] [--extra DIR]...
# A shell script, not built; minutes (run it with nice on a shared machine).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
explica=$top/build/explica
out=/tmp/explica-own-domain-bench
only=
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --explica) explica=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --extra) extra+=("$2"); shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "own_domain_bench.sh: unknown argument $1 (--help)" >&2; exit 2 ;;
  esac
done
[ -x "$explica" ] || { echo "own_domain_bench.sh: no explica binary at $explica (build it, or --explica BIN)" >&2; exit 2; }
ipc=$top/datasets/ipc
# name | folder | training glob | held-out glob (the splits of docs/own-domain.md)
domains=(
  "gripper|$ipc/gripper|prob0[1-3].pddl|prob0[4-6].pddl"
  "logistics00|$ipc/logistics00|probLOGISTICS-4-?.pddl|probLOGISTICS-[56]-?.pddl"
  "blocks|$ipc/blocks|probBLOCKS-4-?.pddl|probBLOCKS-[56]-?.pddl"
  "depot|$ipc/depot|p0[1-2].pddl|p0[3-4].pddl"
  "rovers|$ipc/rovers|p0[1-3].pddl|p0[4-7].pddl"
  "elevators|$ipc/elevators-opt08-strips|p0[1-2].pddl|p0[3-5].pddl"
  "transport|$ipc/transport-opt08-strips|p0[1-3].pddl|p0[4-6].pddl"
)
for dir in "${extra[@]}"; do
  problems=($(cd "$dir" && ls *.pddl | grep -v '^domain' | sort))
  half=$(( (${#problems[@]} + 1) / 2 ))
  mkdir -p "$out/extra-$(basename "$dir")/train" "$out/extra-$(basename "$dir")/test"
  for ((k = 0; k < ${#problems[@]}; ++k)); do
    [ $k -lt $half ] && to=train || to=test
    cp "$dir/${problems[$k]}" "$out/extra-$(basename "$dir")/$to/"
  done
  cp "$dir/domain.pddl" "$dir/domain.tasks" "$out/extra-$(basename "$dir")/"
  domains+=("$(basename "$dir")|$out/extra-$(basename "$dir")|train/*.pddl|test/*.pddl")
done
printf '%-12s %7s %5s  %-32s %-10s  %s\n' domain seconds exit "labels (current) / features" "EXPD!=FF" "verdicts (report.md)"
for entry in "${domains[@]}"; do
  IFS='|' read -r name folder train test <<< "$entry"
  [ -n "$only" ] && [ "$only" != "$name" ] && continue
  run=$out/$name
  rm -rf "$run"
  start=$(date +%s.%N)
  set +e
  "$explica" run own-domain --out "$run" \
    --set "*_problems.domain_file=$folder/domain.pddl" --set "train_problems.problems=$folder/$train" \
    --set "test_problems.problems=$folder/$test" --set "*_labeled.tasks_file=$folder/domain.tasks" > "$run.log" 2>&1
  code=$?
  set -e
  seconds=$(echo "$(date +%s.%N) - $start" | bc)
  labels=$(grep -o '\[featurize\] [0-9]* sequences, [0-9]* distinct labels\( (current>next pairs of [0-9]* current labels)\)\?' "$run.log" | head -1 |
           sed -E 's/.*sequences, ([0-9]+) distinct labels( \(current>next pairs of ([0-9]+) current labels\))?/\1 (\3)/')
  features=$(grep -o '\[train\] [0-9]* iterations, objective [0-9.-]* ([^)]*), [0-9]* features' "$run.log" | grep -o '[0-9]* features' | head -1)
  differ=$(grep -o 'FF-EXPD.s plan differs from FF.s on [0-9]* of [0-9]*' "$run/report.md" 2>/dev/null | grep -o '[0-9]* of [0-9]*' || echo "-")
  verdicts=$(grep -E '^- .*(EXPD-SELECT chooses|FF-EXPD \(θ only\)).* here\*\*' "$run/report.md" 2>/dev/null |
             sed -E 's/^- (explicability θ\*: )?([^—]*) — \*\*([^*]*)\*\*.*p = ([0-9.e-]+).*/\2: \3 (p = \4)/' |
             sed -E 's/ chooses significantly better plans than /> /; s/ is significantly more explicable than /> /' | paste -sd ';' - || true)
  printf '%-12s %7.1f %5s  %-32s %-10s  %s\n' "$name" "$seconds" "$code" "${labels:-?} / ${features:-?}" "$differ" "${verdicts:-(no report)}"
  grep -E '^\[[a-z_]+\] [0-9]+ records in ' "$run.log" | sed -E 's/^\[([a-z_]+)\] [0-9]+ records in ([0-9.]+) s.*/\1=\2/' | paste -sd ' ' - | sed 's/^/             steps (s): /'
  [ $code -eq 0 ] || grep -E '^explica: ' "$run.log" | head -2 | sed 's/^/             /'
done
