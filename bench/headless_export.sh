#!/usr/bin/env bash
# The whole headless export, timed: simulate the default study, train and evaluate (affect pooled,
# affect per participant, gestures; 10-fold CV), the live view's demo (a 100-tree live model, the
# virtual robot's replay, 5-fold early recognition), render every view + the dashboard, write PNGs.
# Targets: whole export <= 5 s on 2 cores, rendering alone <= 0.5 s.
# Usage: bench/headless_export.sh [BUILD_DIR] [TREES...]   (default trees: 500 100 50)
# The command prints its own breakdown (study / training+evaluation / live demo / rendering /
# total), in wall seconds and in process CPU seconds (all threads); /usr/bin/time gives the process
# wall clock including start-up and PNG writing. The machine is shared: the load average before
# and after each run says how far the wall times are inflated; the CPU seconds compare across runs.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
trees=("$@")
((${#trees[@]})) || trees=(500 100 50)
bin="$build/touchaffect"
[[ -x "$bin" ]] || { echo "build $bin first (scripts/build.sh)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
load() { cut -d' ' -f1-3 /proc/loadavg; }
echo "cores: $(nproc); $(date -u +%FT%TZ)"
for t in "${trees[@]}"; do
  before=$(load)
  start=$(date +%s.%N)
  "$bin" screenshot --out "$out/t$t" --trees "$t" 2>"$out/log" >/dev/null
  end=$(date +%s.%N)
  printf 'trees %4d: %s; process wall %.2f s\n' "$t" "$(grep '^screenshot:' "$out/log" | sed 's/^screenshot: //')" \
    "$(echo "$end - $start" | bc)"
  printf '      CPU: %s; load average %s -> %s\n' \
    "$(grep '^screenshot CPU' "$out/log" | sed 's/^screenshot CPU (all threads): //')" "$before" "$(load)"
done
