#!/usr/bin/env bash
# The real app against headless work: the same analysis (TREES trees a forest, 10-fold CV, affect
# pooled + per participant + gestures, on the default simulated study saved to a file) trained
# once by `touchaffect report --json` (headless: no window) and once by the GUI under Xvfb with
# software rendering (llvmpipe), at each window size and at --scale 2. The GUI run opens the
# study, trains it in the background while the window draws (the FSR map tab, paced frames) and
# closes after QUIT seconds; `--verbose` prints the analysis' wall time and the frame times,
# loading, training and idle frames apart; the idle frames (after the results arrived, same
# window, same run) are the baseline of the training frames.
# Targets: GUI retrain <= 1.2x headless; p95 frame time while training <= 16 ms. At 100 trees a
# retrain lasts ~3 s, 10-12 frames at 4 fps, so its p95 is its slowest frame: TREES=1000 (~11 s,
# ~45 frames) gives a p95 that is one.
# Usage: bench/gui_retrain.sh [BUILD_DIR]   (TREES=100, SIZES="800x500 1024x640 1280x800 1920x1080")
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
bin="$build/touchaffect"
trees=${TREES:-100}
sizes=${SIZES:-"800x500 1024x640 1280x800 1920x1080"}
[[ -x "$bin" ]] || { echo "build $bin first (scripts/build.sh)" >&2; exit 1; }
command -v xvfb-run >/dev/null || { echo "needs xvfb-run" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
load() { cut -d' ' -f1-3 /proc/loadavg; }
"$bin" simulate --seed 1 -o "$out/study.h5" >/dev/null 2>&1

headless() {
  "$bin" report "$out/study.h5" --trees "$trees" --json 2>/dev/null |
    python3 -c 'import json,sys; print("%.3f" % json.load(sys.stdin)["timings_seconds"]["total"])'
}

# gui SIZE [EXTRA...]: prints "<analysis seconds> <training frames> <p95 ms while training>"
gui() {
  local size=$1
  shift
  local quit=$(python3 -c "print(round(4 + 4 * $h, 1))")
  # A fresh Xvfb sometimes refuses its first client ("Failed to open display"): retried.
  for attempt in 1 2 3; do
    XDG_CONFIG_HOME="$out/config" xvfb-run -a -s "-screen 0 1920x1080x24" \
      "$bin" gui "$out/study.h5" --trees "$trees" --preview-trees 0 --size "$size" --verbose \
      --no-settings --quit-after "$quit" "$@" 2>"$out/gui.log" >/dev/null || true
    grep -q "cannot open the window" "$out/gui.log" || break
  done
  python3 - "$out/gui.log" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
a = re.search(r"analysis: \d+ trees a forest in ([0-9.]+) s", text)
t = re.search(r"training: (\d+) frames, mean ([0-9.]+) ms, p95 ([0-9.]+) ms", text)
i = re.search(r"idle: (\d+) frames, mean ([0-9.]+) ms, p95 ([0-9.]+) ms", text)
print(a.group(1) if a else "nan", t.group(1) if t else "0", t.group(3) if t else "nan",
      t.group(2) if t else "nan", i.group(3) if i else "nan")
PY
}

echo "cores: $(nproc); trees $trees; load average $(load)"
printf '%-16s %10s %10s %7s %8s %12s %12s %12s\n' size headless_s gui_s ratio frames mean_ms p95_ms \
  idle_p95_ms
for size in $sizes "1280x800 --scale 2"; do
  h=$(headless)
  read -r g frames p95 mean idle < <(gui $size)
  ratio=$(python3 -c "print('%.2f' % ($g / $h))" 2>/dev/null || echo nan)
  printf '%-16s %10s %10s %7s %8s %12s %12s %12s\n' "$size" "$h" "$g" "$ratio" "$frames" "$mean" \
    "$p95" "$idle"
done
echo "load average after: $(load)"
