#!/usr/bin/env bash
# TouchAffect's learners against their scikit-learn references on identical features and folds
# (the features CSV of the default simulated study, pooled 10-fold, emotion and gesture):
# `touchaffect cv --features-csv --learner L --no-tune` (library defaults, no tuning) beside
# bench/learners_sklearn.py. Prints a table of accuracies and the differences in points.
#   bash bench/compare_learners.sh          # ~3 min on a 2-core machine without xgboost
#   LEARNERS=xgboost LABELS=emotion bash bench/compare_learners.sh   # GradientBoosting is the slow part
# Knobs: TOUCHAFFECT (binary), OUT, THREADS, LABELS, LEARNERS.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BIN="${TOUCHAFFECT:-$ROOT/build/touchaffect}"
OUT="${OUT:-${TMPDIR:-/tmp}/touchaffect-learners}"
THREADS="${THREADS:-2}"
LABELS="${LABELS:-emotion gesture}"
LEARNERS="${LEARNERS:-svm logistic knn xgboost}"
PY="${PY:-/usr/bin/python3}"
mkdir -p "$OUT"
CSV="$OUT/features.csv"
"$BIN" features -o "$CSV" --seed 1 2> "$OUT/features.log"
printf "%-8s %-9s %-31s %10s %10s %8s %9s %9s\n" label learner reference ours sklearn diff ours_s sklearn_s
for label in $LABELS; do
  "$PY" "$HERE/learners_sklearn.py" "$CSV" --label "$label" --learners $LEARNERS > "$OUT/sk_$label.jsonl"
  for l in $LEARNERS; do
    ours=$("$BIN" cv --features-csv "$CSV" --label "$label" --learner "$l" --no-tune \
           --threads "$THREADS" --json -q)
    "$PY" - "$label" "$l" "$ours" "$OUT/sk_$label.jsonl" <<'PY'
import json, sys
label, learner, ours, skfile = sys.argv[1], sys.argv[2], json.loads(sys.argv[3]), sys.argv[4]
for sk in [json.loads(x) for x in open(skfile) if json.loads(x)["learner"] == learner]:
    a, b = ours["accuracy"], sk["accuracy"]
    print(f"{label:8s} {learner:9s} {sk['reference']:31s} {100*a:9.2f}% {100*b:9.2f}% "
          f"{100*(a-b):+7.2f} {ours['timing']['cv_s']:9.2f} {sk['seconds']:9.2f}")
PY
  done
done
