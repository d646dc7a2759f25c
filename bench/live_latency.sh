#!/usr/bin/env bash
# Live recognition measured end to end over loopback (docs/live.md section 6):
#  1. decision latency, frame arrival -> updated probabilities (p50/p99/max), at real time;
#  2. sustained frame rate without drops: the virtual robot over UDP at rising speeds, counting
#     missing/malformed frames reported by `touchaffect live`;
#  3. early recognition: accuracy after 10/25/50/75/100% of each gesture (`touchaffect early`).
# Env: TOUCHAFFECT (binary), OUT (output dir), TREES (500), COUNT (trials at real time, 8),
#      SPEEDS ("1 5 10 20 40 0"), EARLY_TREES (100), SKIP_EARLY=1.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${TOUCHAFFECT:-build/touchaffect}
OUT=${OUT:-/tmp/touchaffect_live_bench}
TREES=${TREES:-500}
COUNT=${COUNT:-8}
SPEEDS=${SPEEDS:-"1 5 10 20 40 0"}
PORT=${PORT:-9761}
mkdir -p "$OUT"
echo "# live bench: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $TREES trees"
[[ -f "$OUT/model.talive" ]] || "$BIN" train --trees "$TREES" -o "$OUT/model.talive"

run() {  # transport speed count
  local t=$1 s=$2 n=$3 stats="$OUT/stats_$1_$2.json"
  "$BIN" live --model "$OUT/model.talive" --listen "$t://127.0.0.1:$PORT" --idle-exit 3 \
    --stats-json "$stats" >"$OUT/live_$1_$2.txt" 2>"$OUT/live_$1_$2.err" &
  local pid=$!
  sleep 1
  "$BIN" stream --to "$t://127.0.0.1:$PORT" --speed "$s" --count "$n" --quiet 2>"$OUT/stream_$1_$2.err"
  wait "$pid"
  python3 - "$stats" "$t" "$s" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
lat = j["latency_ms"]
print(f'{sys.argv[2]}\t{sys.argv[3] if sys.argv[3] != "0" else "max"}\t{j["frames"]}\t'
      f'{j["frames_per_second"]:.0f}\t{j["missing"]}\t{j["malformed"] + j["truncated"] + j["out_of_order"]}\t'
      f'{j["touches"]}\t{lat["p50"]:.2f}\t{lat["p99"]:.2f}\t{lat["max"]:.2f}')
PY
}

echo -e "transport\tspeed\tframes\tframes/s\tmissing\tother_problems\ttouches\tp50_ms\tp99_ms\tmax_ms"
for s in $SPEEDS; do
  if [[ $s == 1 ]]; then n=$COUNT; else n=$((COUNT * 4)); fi
  run udp "$s" "$n"
done
run tcp 0 $((COUNT * 4))

if [[ -z "${SKIP_EARLY:-}" ]]; then
  echo "# early recognition (10-fold CV, ${EARLY_TREES:-100} trees, forests trained on whole trials)"
  "$BIN" early --trees "${EARLY_TREES:-100}" --json "$OUT/early.json"
fi
