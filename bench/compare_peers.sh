#!/usr/bin/env bash
# TouchAffect's Random Forest side by side with the peers of ../shared/bench (ranger, scikit-learn)
# on identical features and folds: pooled 10-fold CV (emotion, gesture) and the per-participant
# mode, 500 trees, mtry 7, 2 threads; then how our cost grows at 10x / 100x the rows; peak RSS of
# every run from /usr/bin/time -v. Prints a table (also in $OUT/table.txt).
#
#   bash bench/compare_peers.sh                       # everything (~10 min on a quiet 2-core box)
#   DATA=synth bash bench/compare_peers.sh            # make_synth.py's CSV instead of our features
#   IMPLS="touchaffect ranger" bash bench/compare_peers.sh   # skip scikit-learn
#   SEEDS="1 2 3" ...   forest seeds for our accuracy (averaged); peers use PEER_SEEDS (default 1)
#   SCALES="10 100" TREES_BIG=100 ...  scaling rows (ours; ranger too at 10x when SCALE_PEERS=1)
#   PERPART_SKLEARN=1   also run scikit-learn's per-participant mode (~4 min)
# Knobs: TOUCHAFFECT (binary), PEERS (dir of the peer scripts), OUT, TREES, THREADS, MTRY.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BIN="${TOUCHAFFECT:-$ROOT/build/touchaffect}"
PEERS="${PEERS:-$ROOT/../shared/bench}"
OUT="${OUT:-${TMPDIR:-/tmp}/touchaffect-compare}"
DATA="${DATA:-features}"
IMPLS="${IMPLS:-touchaffect ranger sklearn}"
TREES="${TREES:-500}"
THREADS="${THREADS:-2}"
MTRY="${MTRY:-7}"
SEEDS="${SEEDS:-1 2 3}"
PEER_SEEDS="${PEER_SEEDS:-1}"
SCALES="${SCALES:-10 100}"
TREES_BIG="${TREES_BIG:-100}"
SCALE_PEERS="${SCALE_PEERS:-1}"
PERPART_SKLEARN="${PERPART_SKLEARN:-0}"
PY="${PY:-/usr/bin/python3}"
mkdir -p "$OUT"
RES="$OUT/results.jsonl"
: > "$RES"
[ -x "$BIN" ] || { echo "no touchaffect binary at $BIN (set TOUCHAFFECT=...)" >&2; exit 1; }
[ -d "$PEERS" ] || { echo "no peer scripts at $PEERS (../shared/bench beside the checkout; set PEERS=...)" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "need /usr/bin/time (apt-get install time)" >&2; exit 1; }

CSV="$OUT/data_x1.csv"
if [ "$DATA" = features ]; then
  echo "exporting features of the default simulated study" >&2
  "$BIN" features -o "$CSV" --seed 1 2> "$OUT/features.log" || { cat "$OUT/features.log" >&2; exit 1; }
else
  "$PY" "$PEERS/make_synth.py" --seed 42 --out "$CSV"
fi

run() {  # run IMPL LABEL MODE SCALE SEED CSV TREES
  local impl=$1 label=$2 mode=$3 scale=$4 seed=$5 csv=$6 trees=$7
  local tf; tf=$(mktemp)
  local load1; load1=$(cut -d' ' -f1 /proc/loadavg)
  local cmd
  case "$impl" in
    touchaffect)
      local m=pooled; [ "$mode" = perpart ] && m=individual
      cmd=("$BIN" cv --features-csv "$csv" --label "$label" --mode "$m" --trees "$trees"
           --mtry "$MTRY" --threads "$THREADS" --seed "$seed" --json -q) ;;
    ranger)
      cmd=(Rscript "$PEERS/peer_ranger.R" "$csv" --label "$label" --mode "$mode" --trees "$trees"
           --threads "$THREADS" --mtry "$MTRY" --seed "$seed") ;;
    sklearn)
      cmd=("$PY" "$PEERS/peer_sklearn.py" "$csv" --label "$label" --mode "$mode" --trees "$trees"
           --threads "$THREADS" --mtry "$MTRY" --seed "$seed") ;;
  esac
  echo "  $impl $label $mode x$scale seed $seed" >&2
  OMP_NUM_THREADS=$THREADS OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \
    /usr/bin/time -v -o "$tf" "${cmd[@]}" > "$tf.json"
  "$PY" "$HERE/compare_peers.py" record "$impl" "$label" "$mode" "$scale" "$seed" "$trees" \
    "$load1" "$tf" "$tf.json" >> "$RES"
  rm -f "$tf" "$tf.json"
}

for label in emotion gesture; do
  for impl in $IMPLS; do
    seeds="$PEER_SEEDS"; [ "$impl" = touchaffect ] && seeds="$SEEDS"
    for s in $seeds; do run "$impl" "$label" cv 1 "$s" "$CSV" "$TREES"; done
  done
done
for label in emotion gesture; do
  for impl in $IMPLS; do
    [ "$impl" = sklearn ] && [ "$PERPART_SKLEARN" != 1 ] && continue
    seeds="$PEER_SEEDS"; [ "$impl" = touchaffect ] && seeds="$SEEDS"
    for s in $seeds; do run "$impl" "$label" perpart 1 "$s" "$CSV" "$TREES"; done
  done
done
# Scaling: make_synth.py's rows at 10x / 100x (our features are one study; the generator scales).
"$PY" "$PEERS/make_synth.py" --seed 42 --out "$OUT/synth_x1.csv" 2>/dev/null
run touchaffect emotion cv 1 1 "$OUT/synth_x1.csv" "$TREES_BIG"
[ "$SCALE_PEERS" = 1 ] && run ranger emotion cv 1 1 "$OUT/synth_x1.csv" "$TREES_BIG"
for sc in $SCALES; do
  "$PY" "$PEERS/make_synth.py" --seed 42 --scale "$sc" --out "$OUT/synth_x$sc.csv" 2>/dev/null
  run touchaffect emotion cv "$sc" 1 "$OUT/synth_x$sc.csv" "$TREES_BIG"
  [ "$SCALE_PEERS" = 1 ] && [ "$sc" = 10 ] && run ranger emotion cv "$sc" 1 "$OUT/synth_x$sc.csv" "$TREES_BIG"
done
"$PY" "$HERE/compare_peers.py" table "$RES" "$DATA" | tee "$OUT/table.txt"
