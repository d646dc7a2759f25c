#!/usr/bin/env bash
# Runs every libFuzzer target (or the ones named) for SECONDS each.
#   tests/fuzz/run.sh SECONDS [TARGET...]       e.g. tests/fuzz/run.sh 30   or   run.sh 600 fuzz_forest
# Builds the targets with clang into $FUZZ_BUILD_DIR (default build-fuzz) if needed: io and core are
# instrumented too (-fsanitize=fuzzer-no-link), so the fuzzer sees coverage inside the parsers.
# Each target starts from its seed corpus tests/fuzz/corpus/NAME (copied into the build dir, which
# keeps what the fuzzer learns between runs) and its dictionary tests/fuzz/dict/NAME.dict if any.
# Crashes land in $FUZZ_BUILD_DIR/artifacts/NAME/. A summary table (markdown) is written to
# $FUZZ_BUILD_DIR/fuzz_summary.md. Exit status 1 if any target found a crash.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
seconds=${1:?usage: tests/fuzz/run.sh SECONDS [TARGET...]}
shift
build=${FUZZ_BUILD_DIR:-build-fuzz}
jobs=${JOBS:-2}

if [[ ! -f "$build/CMakeCache.txt" ]]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DTOUCHAFFECT_BUILD_FUZZ=ON -DTOUCHAFFECT_BUILD_APP=OFF -DTOUCHAFFECT_BUILD_TESTS=OFF \
    -DTOUCHAFFECT_BUILD_BENCH=OFF \
    "-DCMAKE_CXX_FLAGS=-g1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined" \
    "-DCMAKE_C_FLAGS=-g1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined" \
    >/dev/null
else
  cmake "$build" >/dev/null  # re-glob: new targets
fi

targets=("$@")
if ((${#targets[@]} == 0)); then
  for src in tests/fuzz/fuzz_*.cpp; do targets+=("$(basename "$src" .cpp)"); done
fi
cmake --build "$build" --target "${targets[@]}" -j "$jobs"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
summary="$build/fuzz_summary.md"
{
  echo "| target | seconds | executions | exec/s | corpus (seed -> now) | coverage (cov/ft) | crashes |"
  echo "|---|---|---|---|---|---|---|"
} >"$summary"
status=0
for t in "${targets[@]}"; do
  name=${t#fuzz_}
  corpus="$build/corpus/$name"
  artifacts="$build/artifacts/$name"
  mkdir -p "$corpus" "$artifacts"
  seeds=0
  if [[ -d "tests/fuzz/corpus/$name" ]]; then
    seeds=$(find "tests/fuzz/corpus/$name" -type f | wc -l)
    cp -n tests/fuzz/corpus/"$name"/* "$corpus"/ 2>/dev/null || true
  fi
  args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512
        -max_len=65536 -print_final_stats=1 -artifact_prefix="$artifacts/")
  [[ -f "tests/fuzz/dict/$name.dict" ]] && args+=(-dict="tests/fuzz/dict/$name.dict")
  log="$build/$t.log"
  before=$(find "$artifacts" -type f | wc -l)
  echo "== $t for ${seconds}s" >&2
  set +e
  "$build/$t" "${args[@]}" "$corpus" >"$log" 2>&1
  rc=$?
  set -e
  after=$(find "$artifacts" -type f | wc -l)
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
  cov=$(grep -oE '(DONE|INITED|pulse|NEW|REDUCE) +cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 |
        sed -E 's/.*cov: ([0-9]+) ft: ([0-9]+)/\1\/\2/' || true)
  now=$(find "$corpus" -type f | wc -l)
  crashes=$((after - before))
  if ((rc != 0 || crashes > 0)); then
    status=1
    echo "!! $t: exit $rc, $crashes new artifact(s) in $artifacts (log: $log)" >&2
    grep -m3 -E 'ERROR: |fuzz finding|runtime error' "$log" >&2 || true
  fi
  echo "| $t | $seconds | ${runs:-?} | ${rate:-?} | $seeds -> $now | ${cov:-?} | $crashes |" >>"$summary"
done
cat "$summary"
exit $status
