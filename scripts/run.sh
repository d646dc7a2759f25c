#!/usr/bin/env bash
# Quick-start command 1: install what is missing, build, and run the main job on the embedded
# simulated study. With a display it opens the app; headless it prints the paper's analysis and
# renders every view to PNG under out/screenshots/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
bin="${BUILD_DIR:-build}/touchaffect"
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
  exec "$bin" gui "$@"
fi
"$bin" report "$@"
"$bin" screenshot "$@" --out out/screenshots
echo "screenshots written to out/screenshots/" >&2
