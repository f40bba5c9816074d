#!/usr/bin/env bash
# Remakes the record_fuzz seeds (tests/fuzz/corpus/record_fuzz/) with an explica binary: a
# tiny rover run through every stage that writes records (Problem, Plan, LabeledPlan,
# FeatureSequence, CrfModel, Score; Selection needs candidate sets, and its decoder is
# reached through the direct payload path of record_fuzz), then a truncated and a bit-flipped copy.
#   tests/fuzz/make_record_seeds.sh [EXPLICA_BINARY]      (default build/explica)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
explica=${1:-$top/build/explica}
out=$top/tests/fuzz/corpus/record_fuzz
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$explica" stage generate -o problems.rec -p domain=rover -p count=2 -p seed=3
"$explica" stage solve --in problems=problems.rec -o plans.rec -p threads=1
"$explica" stage label --in plans=plans.rec -o labeled.rec
"$explica" stage featurize --in plans=labeled.rec -o sequences.rec
"$explica" stage train --in sequences=sequences.rec -o model.rec -p max_iterations=2
"$explica" stage score --in plans=labeled.rec --in model=model.rec -o scores.rec
mkdir -p "$out"
for f in problems plans labeled sequences model scores; do cp $f.rec "$out/$f.rec"; done
head -c 200 plans.rec > "$out/broken-truncated.rec"
python3 - plans.rec "$out/broken-flipped.rec" <<'PY'
import sys
data = bytearray(open(sys.argv[1], "rb").read())
data[len(data) // 2] ^= 0x10
open(sys.argv[2], "wb").write(data)
PY
: > "$out/broken-empty.rec"
ls -l "$out"
