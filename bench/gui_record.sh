#!/usr/bin/env bash
# The GUI's frame time while recording, against idle, in the same run of the real app: the window
# (Xvfb, software rendering) opens on the Record tab, stays idle for IDLE seconds, then records a
# virtual participant (`touchaffect stream --follow-prompts` over a virtual serial port, the paper's
# protocol: 56 FSRs + accelerometer, surveys answered, gestures performed at SPEED x real time) for
# the rest of the run; `--verbose` prints the frame times per activity on exit.
# Target: p95 frame time while recording <= 16 ms.
# Usage: bench/gui_record.sh [BUILD_DIR]   (IDLE=25 RECORD=25 SPEED=4 SIZE=1280x800)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
bin="$build/touchaffect"
idle=${IDLE:-25}
record=${RECORD:-25}
speed=${SPEED:-4}
size=${SIZE:-1280x800}
[[ -x "$bin" ]] || { echo "build $bin first (scripts/build.sh)" >&2; exit 1; }
command -v xvfb-run >/dev/null || { echo "needs xvfb-run" >&2; exit 1; }
out=$(mktemp -d)
follower=
trap '[[ -n "$follower" ]] && kill "$follower" 2>/dev/null; rm -rf "$out"' EXIT
load() { cut -d' ' -f1-3 /proc/loadavg; }
port=$((20000 + RANDOM % 20000))

# The virtual participant: frames to a virtual serial port, prompts from the recorder.
"$bin" stream --follow-prompts "udp://127.0.0.1:$port" --to "pty://$out/tty" --speed "$speed" \
  --participants 5 --quiet 2>"$out/follow.log" &
follower=$!
for _ in $(seq 100); do [[ -e "$out/tty" ]] && break; sleep 0.1; done
[[ -e "$out/tty" ]] || { echo "the virtual robot did not start" >&2; cat "$out/follow.log" >&2; exit 1; }

echo "cores: $(nproc); $size; idle ${idle} s, then recording ${record} s at ${speed}x; load average $(load)"
quit=$(python3 -c "print($idle + $record)")
for attempt in 1 2 3; do
  XDG_CONFIG_HOME="$out/config" xvfb-run -a -s "-screen 0 1920x1080x24" \
    "$bin" gui --trees 20 --folds 2 --no-individual --preview-trees 0 --size "$size" --verbose --no-settings \
    --record-input "serial://$out/tty" --record-output "$out/study.h5" \
    --record-prompts "udp://127.0.0.1:$port" --record-after "$idle" --quit-after "$quit" \
    2>"$out/gui.log" >/dev/null || true
  grep -q "cannot open the window" "$out/gui.log" || break
done
trials=$("$bin" info "$out/study.h5" --json 2>/dev/null |
  python3 -c 'import json,sys; print(json.load(sys.stdin)["trials"])' || echo 0)
python3 - "$out/gui.log" "$trials" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
def stats(name):
    m = re.search(name + r": (\d+) frames, mean ([0-9.]+) ms, p95 ([0-9.]+) ms, max ([0-9.]+) ms", text)
    return m.groups() if m else ("0", "nan", "nan", "nan")
print("%-10s %8s %9s %9s %9s" % ("activity", "frames", "mean_ms", "p95_ms", "max_ms"))
for a in ("idle", "recording"):
    print("%-10s %8s %9s %9s %9s" % ((a,) + stats(a)))
i, r = stats("idle"), stats("recording")
try:
    print("p95 recording / idle: %.2f; trials recorded: %s" % (float(r[2]) / float(i[2]), sys.argv[2]))
except (ValueError, ZeroDivisionError):
    print("no figures; the app's log:\n" + text)
PY
echo "load average after: $(load)"
