#!/usr/bin/env bash
# The permutation test's cost: PERMUTATIONS (1,000) permutations of the pooled emotion CV of the
# default simulated study at TREES (100) trees (`touchaffect cv --permutations`: labels permuted
# within participant, the whole 10-fold CV rerun on the same folds each time), the plain CV it
# permutes, and one ranger CV of the same features, folds, trees and mtry, all in one run. Prints
# the seconds per permutation against the plain CV and ranger's one CV
# (docs/planner.md#speed).
#
#   bash bench/permutations.sh                 # ~3 min on a quiet 2-core machine
#   PERMUTATIONS=100 bash bench/permutations.sh
# Knobs: TOUCHAFFECT (binary), PEERS (dir of peer_ranger.R), OUT, TREES, THREADS, MTRY.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BIN="${TOUCHAFFECT:-$ROOT/build/touchaffect}"
PEERS="${PEERS:-$ROOT/../shared/bench}"
OUT="${OUT:-${TMPDIR:-/tmp}/touchaffect-permutations}"
PERMUTATIONS="${PERMUTATIONS:-1000}"
TREES="${TREES:-100}"
THREADS="${THREADS:-2}"
MTRY="${MTRY:-6}"
mkdir -p "$OUT"
[ -x "$BIN" ] || { echo "no touchaffect binary at $BIN (set TOUCHAFFECT=...)" >&2; exit 1; }
CSV="$OUT/features.csv"
"$BIN" features -o "$CSV" --seed 1 > /dev/null 2> "$OUT/features.log" ||
  { cat "$OUT/features.log" >&2; exit 1; }
cv=("$BIN" cv --features-csv "$CSV" --label emotion --trees "$TREES" --mtry "$MTRY"
    --threads "$THREADS" --seed 1 --json -q)
load=$(cut -d' ' -f1 /proc/loadavg)
echo "one CV, $TREES trees" >&2
/usr/bin/time -f "%e %U %S" -o "$OUT/cv.time" "${cv[@]}" > "$OUT/cv.json"
echo "$PERMUTATIONS permutations" >&2
/usr/bin/time -f "%e %U %S" -o "$OUT/perm.time" "${cv[@]}" --permutations "$PERMUTATIONS" \
  > "$OUT/perm.json"
ranger="skipped (no $PEERS/peer_ranger.R or Rscript)"
if [ -f "$PEERS/peer_ranger.R" ] && command -v Rscript > /dev/null; then
  echo "ranger CV, $TREES trees" >&2
  OMP_NUM_THREADS=$THREADS Rscript "$PEERS/peer_ranger.R" "$CSV" --label emotion --mode cv \
    --trees "$TREES" --threads "$THREADS" --mtry "$MTRY" --seed 1 > "$OUT/ranger.json"
  ranger=ok
fi
python3 - "$OUT" "$PERMUTATIONS" "$TREES" "$load" "$ranger" "$THREADS" <<'PY'
import json, sys, os
out, perms, trees, load, ranger, threads = (sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4],
                                            sys.argv[5], sys.argv[6])
cv = json.load(open(os.path.join(out, "cv.json")))
pm = json.load(open(os.path.join(out, "perm.json")))
t = pm["permutation_test"]
wall, user, sys_ = (float(v) for v in open(os.path.join(out, "perm.time")).read().split())
each = t["seconds"] / perms
print(f"pooled emotion CV, {cv['samples']} samples, {trees} trees, 10 folds, load {load} before")
print(f"  one CV (touchaffect)        {cv['timing']['cv_s']:8.3f} s   accuracy {cv['accuracy']:.4f}")
print(f"  {perms} permutations          {t['seconds']:8.2f} s   ({each * 1000:.1f} ms each; "
      f"process {wall:.1f} s wall, {user + sys_:.1f} s CPU)")
print(f"  p = {t['p_value']:.4g}, null mean {t['null_mean']:.4f}")
print(f"  one permutation / one CV    {each / cv['timing']['cv_s']:8.2f}x  "
      f"(permutations side by side, one thread each; the CV on {threads} threads)")
if ranger == "ok":
    r = json.loads(open(os.path.join(out, "ranger.json")).read())
    print(f"  one CV (ranger)             {r['wall_s']:8.3f} s   accuracy {r['accuracy']:.4f}")
    print(f"  ranger CV / one permutation {r['wall_s'] / each:8.1f}x")
else:
    print(f"  ranger: {ranger}")
PY
