#!/usr/bin/env bash
# The temporal model on HAART (docs/haart.md#temporal-model): the forest, the temporal model and
# their ensembles, each scored by leave-one-participant-out inside the training participants,
# then tested on the Touch Challenge '15 split and by LOPO over all 10, each run timed.
# Usage: bench/haart_temporal.sh [HAART_DIR]. Env: BUILD_DIR (default build), OUT (default
# $BUILD_DIR/haart_temporal), TOUCHAFFECT_HAART (default ../shared/data/haart).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}
exe="$build_dir/touchaffect"
[[ -x "$exe" ]] || cmake --build "$build_dir" --target touchaffect --parallel "${JOBS:-$(nproc)}"
dir=${1:-${TOUCHAFFECT_HAART:-../shared/data/haart}}
if [[ ! -f "$dir/manifest.csv" ]]; then
  echo "haart_temporal.sh: no HAART data at $dir (set TOUCHAFFECT_HAART or pass the folder)" >&2
  exit 1
fi
out=${OUT:-$build_dir/haart_temporal}
mkdir -p "$out"
# The feature set, windows and mtry the forest grid chooses inside the training participants.
fixed=(--sets paper+grid --windows 2 --trees 300 --mtry 2 --skip-pooled --quiet)
run() {  # name, then the arguments
  local name=$1
  shift
  /usr/bin/time -f "$name: %e s wall, %U s user" "$exe" haart "$dir" "${fixed[@]}" "$@" \
    --json-out "$out/$name.json" >"$out/$name.txt"
  grep -A1 -E '^ +challenge' "$out/$name.txt" | tail -1
}
run forest
run rocket --no-forest-grid --learners rocket
run forest_rocket --no-forest-grid --learners forest+rocket
run forest_xgboost --no-forest-grid --learners forest+xgboost
run forest_xgboost_rocket --no-forest-grid --learners forest+xgboost+rocket
echo "tables: $out/*.txt" >&2
