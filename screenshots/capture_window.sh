#!/bin/sh
# Captures the real GLFW window of `touchaffect gui` from a virtual X server (what a user sees,
# not the headless EGL path): one PNG per tab at 1280x800. Needs xvfb, x11-apps (xwd) and
# imagemagick (convert).
#   screenshots/capture_window.sh [BUILD_DIR] [OUT_DIR] [TREES] [TAB...]
set -eu
build=${1:-build}
out=${2:-screenshots/window}
trees=${3:-50}
shift $(( $# < 3 ? $# : 3 ))
tabs=${*:-fsr_map confusion losses fusion all live}
mkdir -p "$out"
for tab in $tabs; do
  # Wait for the analysis (the status line says so), then grab the root window: no window
  # manager, so the app's window is the whole 1280x800 screen.
  xvfb-run -a -s "-screen 0 1280x800x24" sh -c "
    '$build/touchaffect' gui --no-settings --trees $trees --tab $tab --quit-after \${TA_QUIT:-40} --verbose &
    app=\$!
    sleep \${TA_WAIT:-25}
    xwd -root -silent | convert xwd:- '$out/$tab.png'
    wait \$app" 2>&1 | grep -v '^$' || true
  echo "$out/$tab.png"
done
