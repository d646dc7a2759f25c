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

build_start=$SECONDS  # configure + build
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DTOUCHAFFECT_BUILD_FUZZ=ON -DTOUCHAFFECT_BUILD_APP=OFF -DTOUCHAFFECT_BUILD_TESTS=OFF \
    -DTOUCHAFFECT_BUILD_BENCH=OFF -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=0 \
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
build_seconds=$((SECONDS - build_start))

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0}
summary="$build/fuzz_summary.md"
{
  echo "Configure + build of ${#targets[@]} target(s): ${build_seconds} s. \"seconds\" is each target's measured wall time."
  echo
  echo "| target | seconds | executions | exec/s | corpus (seed -> now) | coverage (cov/ft) | crashes | known third-party |"
  echo "|---|---|---|---|---|---|---|---|"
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
  args=(-timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512
        -max_len=65536 -print_final_stats=1 -artifact_prefix="$artifacts/")
  [[ -f "tests/fuzz/dict/$name.dict" ]] && args+=(-dict="tests/fuzz/dict/$name.dict")
  log="$build/$t.log"
  known_re=$(awk -v n="$name" '$1 == n {print $2}' tests/fuzz/known_third_party.txt 2>/dev/null || true)
  echo "== $t for ${seconds}s" >&2
  # A crash inside a system library listed in known_third_party.txt (e.g. libhdf5) is counted
  # and set aside, and the fuzzer restarts for the rest of its time: one unfixable upstream bug
  # must not stop the search for ours.
  # libhdf5 mallocs sizes read from a damaged file (object header chunks); as in a normal build,
  # malloc then returns NULL for the absurd ones and libhdf5 fails cleanly, where ASan's default
  # would abort. C malloc only: operator new still aborts on a huge size, so an unchecked size of
  # ours is still a finding (and -malloc_limit_mb still reports any allocation above 512 MB).
  target_asan=$ASAN_OPTIONS
  [[ $name == study_h5 ]] && target_asan=${ASAN_OPTIONS/allocator_may_return_null=0/allocator_may_return_null=1}
  runs=0 rate=0 cov="" crashes=0 known=0 rc=0 t0=$SECONDS
  : >"$log"
  while :; do
    left=$((seconds - (SECONDS - t0)))
    ((left > 0)) || break
    before=$(find "$artifacts" -maxdepth 1 -type f | wc -l)
    set +e
    ASAN_OPTIONS=$target_asan "$build/$t" "${args[@]}" -max_total_time="$left" "$corpus" >"$log.part" 2>&1
    rc=$?
    set -e
    cat "$log.part" >>"$log"
    r=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log.part" | grep -o '[0-9]*$' | tail -1 || true)
    runs=$((runs + ${r:-0}))
    c=$(grep -oE '(DONE|INITED|pulse|NEW|REDUCE) +cov: [0-9]+ ft: [0-9]+' "$log.part" | tail -1 |
        sed -E 's/.*cov: ([0-9]+) ft: ([0-9]+)/\1\/\2/' || true)
    [[ -n $c ]] && cov=$c
    new=$(($(find "$artifacts" -maxdepth 1 -type f | wc -l) - before))
    if ((rc == 0 && new == 0)); then break; fi
    # Top frames of the report (skipping sanitizer interceptors): third-party if they match.
    # (allocator frames too: a leak report starts at malloc, the culprit is the frame below it).
    # libFuzzer's own reports (malloc limit, timeout) put its hooks and the allocator on top.
    top=$(grep -m1 -A24 -E '^==[0-9]+== ?ERROR|^SUMMARY|deadly signal' "$log.part" |
          grep -E '^ +#[0-9]' | grep -v -E 'interceptor|__sanitizer|__asan|__lsan|fuzzer::|libclang_rt' |
          grep -v -E ' in (malloc|calloc|realloc|free|operator new|operator delete|str[a-z]*|mem[a-z]*) ' |
          head -1 || true)
    if [[ -n $known_re && $top =~ $known_re ]]; then
      known=$((known + new))
      mkdir -p "$artifacts/known"
      find "$artifacts" -maxdepth 1 -type f -exec mv {} "$artifacts/known/" \;
      echo "   known third-party crash ($known_re): set aside, restarting" >&2
      continue
    fi
    crashes=$((crashes + new))
    ((crashes > 0)) || crashes=1  # a non-zero exit without an artifact is still a failure
    break
  done
  rm -f "$log.part"
  elapsed=$((SECONDS - t0))
  ((elapsed > 0)) && rate=$((runs / elapsed))
  now=$(find "$corpus" -type f | wc -l)
  if ((crashes > 0)); then
    status=1
    echo "!! $t: exit $rc, $crashes crash(es) in $artifacts (log: $log)" >&2
    grep -m3 -E 'ERROR: |fuzz finding|runtime error' "$log" >&2 || true
  fi
  echo "| $t | $elapsed | $runs | $rate | $seeds -> $now | ${cov:-?} | $crashes | $known |" >>"$summary"
done
cat "$summary"
exit $status
