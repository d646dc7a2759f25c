#!/usr/bin/env bash
# Re-measures the simulator's calibration (docs/calibration.md) with the paper's pipeline:
# 48 features, Random Forest, 10-fold CV, for several simulation seeds.
#   bench/calibrate.sh [TOUCHAFFECT] [TREES] [SEEDS...]
# Defaults: build/touchaffect, 500 trees, seeds 1 2 3. Prints one line per seed:
#   seed  affect_pooled  affect_individual  gesture_pooled  err_pos  err_neu  err_neg  top_pair
# Targets (seed 1, 500 trees): affect pooled 30-42%, individual 42-54%, gesture pooled 27-39%,
# err_pos < err_neg, and the top gesture confusion among CRADLE/HOLD/HUG, RUB/MESSAGE/STROKE, PAT/TAP.
set -euo pipefail
bin=${1:-build/touchaffect}
trees=${2:-500}
shift $(( $# > 2 ? 2 : $# ))
seeds=("$@")
[[ ${#seeds[@]} -gt 0 ]] || seeds=(1 2 3)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "seed\taffect_pooled\taffect_indiv\tgesture_pooled\terr_pos\terr_neu\terr_neg\ttop_gesture_pair\n"
for seed in "${seeds[@]}"; do
  "$bin" simulate --seed "$seed" -q -o "$tmp/s.h5"
  "$bin" cv "$tmp/s.h5" --label emotion --mode pooled --trees "$trees" --json -q > "$tmp/ep.json"
  "$bin" cv "$tmp/s.h5" --label emotion --mode individual --trees "$trees" --json -q > "$tmp/ei.json"
  "$bin" cv "$tmp/s.h5" --label gesture --mode pooled --trees "$trees" --json -q > "$tmp/gp.json"
  python3 - "$seed" "$tmp" <<'PY'
import json, sys
seed, d = sys.argv[1], sys.argv[2]
ep, ei, gp = (json.load(open(f"{d}/{n}.json")) for n in ("ep", "ei", "gp"))
c = ep["confusion"]
err = [1 - c[i][i] / max(1, sum(c[i])) for i in range(9)]
grp = lambda idx: sum(err[i] for i in idx) / 3
g, names = gp["confusion"], gp["labels"]
best = max(((g[i][j] + g[j][i]) / max(1, sum(g[i]) + sum(g[j])), names[i], names[j])
           for i in range(len(names)) for j in range(i + 1, len(names)))
print(f"{seed}\t{ep['accuracy']:.3f}\t{ei['accuracy']:.3f}\t{gp['accuracy']:.3f}\t"
      f"{grp([2,5,8]):.2f}\t{grp([1,4,7]):.2f}\t{grp([0,3,6]):.2f}\t{best[1]}/{best[2]} {best[0]:.2f}")
PY
done
