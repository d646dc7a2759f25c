#!/bin/sh
# Renders every screenshot the README and the docs show, into screenshots/:
#  - the views and the dashboard at 1280x800 (`touchaffect screenshot`, the simulated default
#    study, 500 trees; the Uncertainty view with the positive-valence comparison open), the
#    trial's playback (fsr_map.gif) and the live demo (demo.gif) as GIFs;
#  - the Record tab and the participant's screens, from a real recording by
#    tests/test_gui_record (TOUCHAFFECT_SCREENSHOT_DIR);
#  - the study plan's chart (plan.png; slow: SKIP_PLAN=1 leaves it);
#  - the HAART views (haart/), when the real data is at ../shared/data/haart;
#  - the real GLFW window under Xvfb (window.png: All views; window_loading.png: 1.6 s after
#    launch), with screenshots/capture_window.sh (needs xvfb, x11-apps, imagemagick).
# Look at every image before committing it.
#   screenshots/render.sh [BUILD_DIR]
set -eu
cd "$(dirname "$0")/.."
build=${1:-build}
bin="$build/touchaffect"
[ -x "$bin" ] || { echo "build $bin first (scripts/build.sh)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$bin" screenshot --out screenshots -q \
  --view fsr_map confusion losses fusion features training live dashboard
"$bin" screenshot --out screenshots -q --view significance --versus-subset positive-valence \
  --live-trees 0
"$bin" screenshot --animate 4.3 --view fsr_map --size 960x600 --fps 10 --out "$tmp" -q
mv "$tmp/fsr_map.gif" screenshots/fsr_map.gif
"$bin" screenshot --animate 10 --view live --size 960x600 --fps 8 --out "$tmp" -q
mv "$tmp/live.gif" screenshots/demo.gif
TOUCHAFFECT_SCREENSHOT_DIR=screenshots "$build/test_gui_record" >/dev/null
if [ -z "${SKIP_PLAN:-}" ]; then
  "$bin" plan --png screenshots/plan.png -q >/dev/null
fi
if [ -d ../shared/data/haart ]; then
  "$bin" screenshot ../shared/data/haart --out screenshots/haart --view fsr_map confusion \
    --no-individual -q
fi
if command -v xvfb-run >/dev/null && command -v xwd >/dev/null && command -v convert >/dev/null; then
  screenshots/capture_window.sh "$build" "$tmp/window" 50 all
  mv "$tmp/window/all.png" screenshots/window.png
  TA_WAIT=1.6 TA_QUIT=3 screenshots/capture_window.sh "$build" "$tmp/loading" 50 fsr_map
  mv "$tmp/loading/fsr_map.png" screenshots/window_loading.png
fi
ls -l screenshots/*.png screenshots/*.gif
