#!/usr/bin/env bash
# Figures as CI checks (docs/ci.md): render every view of a study headless and compare each with
# the expected image, then the report's numbers with the expected report. Fails (exit 1) when a
# figure or a number moved; the diff images and compare.json are left in OUT for the CI's
# artifacts. `--update` writes the expected files instead (look at them before committing).
# Usage: scripts/ci_figures.sh [--update] [STUDY]   (env: BUILD_DIR, EXPECTED, OUT, TREES)
set -euo pipefail
cd "$(dirname "$0")/.."
update=0
if [[ "${1:-}" == "--update" ]]; then update=1; shift; fi
bin="${BUILD_DIR:-build}/touchaffect"
expected=${EXPECTED:-ci/expected}
out=${OUT:-${BUILD_DIR:-build}/ci-figures}
trees=${TREES:-100}
study=("$@")
# The significance view with its Compare... panel open on the positive-valence comparison.
shots=(screenshot "${study[@]}" --trees "$trees" --size 960x600 -q --versus-subset positive-valence)
report=(report "${study[@]}" --trees "$trees" --json --quiet)
if ((update)); then
  "$bin" "${shots[@]}" --out "$expected" >/dev/null
  "$bin" "${report[@]}" >"$expected/report.json"
  echo "ci_figures: expected figures and report written to $expected/" >&2
  exit 0
fi
mkdir -p "$out"
status=0
"$bin" "${shots[@]}" --out "$out" --compare "$expected" >/dev/null || status=1
"$bin" "${report[@]}" --compare "$expected/report.json" --tolerance 1e-9 >"$out/report.json" ||
  status=1
exit $status
