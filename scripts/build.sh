#!/usr/bin/env bash
# Configures and builds TouchAffect into build/ (or $BUILD_DIR). Extra args go to cmake configure.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}
fresh=()
if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  if command -v ninja >/dev/null; then fresh=(-G Ninja); fi
  # A fresh build compiles the libraries in unity batches of 8 files: 2.5x less CPU than a
  # translation unit per file (docs/reliability.md#compile-time). An existing build directory keeps
  # its own setting (-DCMAKE_UNITY_BUILD=OFF for file-by-file incremental builds).
  fresh+=(-DCMAKE_UNITY_BUILD=ON)
fi
cmake -S . -B "$build_dir" "${fresh[@]}" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "$@" >/dev/null
cmake --build "$build_dir" --parallel "${JOBS:-$(nproc)}"
