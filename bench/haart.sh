#!/usr/bin/env bash
# HAART end to end: (a) the Touch Challenge '15 split with every choice made by CV inside the
# training participants, (b) leave-one-participant-out, (c) pooled 10-fold, with the published
# challenge numbers beside ours. Usage: bench/haart.sh [HAART_DIR] [extra `touchaffect haart` args]
# Env: BUILD_DIR (default build), TOUCHAFFECT_HAART (default ../shared/data/haart).
# Writes the table to stdout and the JSON to $OUT_JSON (default $BUILD_DIR/haart.json).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}
exe="$build_dir/touchaffect"
if [[ ! -x "$exe" ]]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build_dir" --target touchaffect --parallel "${JOBS:-$(nproc)}"
fi
dir=${1:-${TOUCHAFFECT_HAART:-../shared/data/haart}}
shift || true
if [[ ! -f "$dir/manifest.csv" && ! -f "$dir" ]]; then
  echo "haart.sh: no HAART data at $dir (set TOUCHAFFECT_HAART or pass the folder)" >&2
  exit 1
fi
echo "== touchaffect import-haart (load time) =="
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
/usr/bin/time -f "import-haart: %e s wall, %U s user, %M KB peak RSS" \
  "$exe" import-haart "$dir" -o "$tmp/haart.h5"
echo
echo "== touchaffect haart =="
out_json=${OUT_JSON:-$build_dir/haart.json}
"$exe" haart "$tmp/haart.h5" --json-out "$out_json" "$@"
echo "JSON: $out_json" >&2
