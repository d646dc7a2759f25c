#!/usr/bin/env bash
# The sanitizer and fuzzing jobs of CI (docs/reliability.md). Three steps, each timed:
#   1. ASan+UBSan: build the test executables into build-asan (-DTOUCHAFFECT_SANITIZE=address) and
#      run the whole suite (ctest), including the fuzz-regression replay.
#   2. TSan: build the concurrency, determinism, GUI-trainer and live (loopback streaming) tests
#      into build-tsan (-DTOUCHAFFECT_SANITIZE=thread) and run them.
#   3. Fuzz: build every libFuzzer target with clang into build-fuzz and run each for
#      FUZZ_SECONDS (default 30) via tests/fuzz/run.sh.
# Usage: scripts/ci_sanitizers.sh [asan] [tsan] [fuzz]   (default: all three)
# Env: JOBS (default nproc), FUZZ_SECONDS, CTEST_TIMEOUT (per test, default 900 s).
# A timing summary is printed at the end and written to build-sanitizers-summary.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}
fuzz_seconds=${FUZZ_SECONDS:-30}
ctest_timeout=${CTEST_TIMEOUT:-900}
steps=("$@")
((${#steps[@]})) || steps=(asan tsan fuzz)

# These builds compile once and are thrown away: each library compiles as one unity translation
# unit (docs/reliability.md#compile-time), which parses and instruments the headers they share
# once instead of once per file.
unity=(-DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=0)

summary=build-sanitizers-summary.txt
: >"$summary"
failed=0
record() {  # name seconds status
  printf '%-6s %5ds  %s\n' "$1" "$2" "$3" | tee -a "$summary" >&2
}

setup_start=$SECONDS
bash scripts/setup.sh --fuzz  # clang + its runtime (sanitizer and libFuzzer libraries)
record setup $((SECONDS - setup_start)) ok

# The test executables CMake would build (tests/test_*.cpp, tests/system/test_*.cpp), optionally
# filtered by a regex.
test_targets() {
  local filter=${1:-.}
  for src in tests/test_*.cpp tests/system/test_*.cpp; do
    local name
    name=$(basename "$src" .cpp)
    [[ $name =~ $filter ]] && echo "$name"
  done
}

run_asan() {
  local start=$SECONDS status=ok
  # GCC's ASan+UBSan (the CMake option adds -fsanitize=address,undefined and makes UBSan fatal).
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release -DTOUCHAFFECT_SANITIZE=address \
    -DTOUCHAFFECT_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS=-g1 "${unity[@]}" >/dev/null
  mapfile -t targets < <(test_targets)
  # touchaffect itself: tests that run the binary (exit codes, CLI) exercise it under ASan too.
  cmake --build build-asan --target touchaffect "${targets[@]}" -j "$jobs"
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # Leaks inside the GL driver, X11 and font libraries (not ours) are suppressed by library name.
  export LSAN_OPTIONS=suppressions=$(pwd)/tests/sanitizers/lsan.supp:print_suppressions=0
  # The option-range sweep (every numeric option of every command just outside its range: 1,695
  # runs of the binary, 48 s plain, each run many times slower under ASan) checks parsing that the
  # other CLI tests also reach under ASan; it runs in the plain suite only.
  if ! (cd build-asan && ctest -E 'Gui|Screenshot|Renders|Figures|EveryNumericOptionRefusesValuesOutOfItsRange' --output-on-failure --timeout "$ctest_timeout" -j "$jobs"); then
    status=FAILED
  fi
  # The GUI tests (every test suite that renders is named Gui*; any other test that renders names Screenshot, Figures
  # or Renders) load Mesa's GL driver with dlopen; its allocations are reported as leaks
  # from an "<unknown module>" once it is unloaded, which no suppression can name. ASan and UBSan still check every access in them; only leak
  # detection is off.
  if ! (cd build-asan && ASAN_OPTIONS=${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0} \
    ctest -R 'Gui|Screenshot|Renders|Figures' --output-on-failure --timeout "$ctest_timeout" -j "$jobs"); then
    status=FAILED
  fi
  unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS
  [[ $status == ok ]] || failed=1
  record asan $((SECONDS - start)) "$status"
}

run_tsan() {
  local start=$SECONDS status=ok
  cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=Release -DTOUCHAFFECT_SANITIZE=thread \
    -DTOUCHAFFECT_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS=-g1 "${unity[@]}" >/dev/null
  # The concurrency patterns: our tests, the GUI's background trainer, and the live session's
  # sender/receiver threads over loopback (paced by acknowledgement, not by the clock, so TSan's
  # ~10x slowdown makes them slower, never lossy).
  mapfile -t targets < <(test_targets '^test_(concurrency|determinism|foreground|gui_trainer|live)$')
  cmake --build build-tsan --target "${targets[@]}" -j "$jobs"
  export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:history_size=4
  for t in "${targets[@]}"; do
    echo "== tsan: $t" >&2
    if ! "build-tsan/$t"; then status=FAILED; fi
  done
  unset TSAN_OPTIONS
  [[ $status == ok ]] || failed=1
  record tsan $((SECONDS - start)) "$status"
}

run_fuzz() {
  local start=$SECONDS status=ok
  if ! FUZZ_BUILD_DIR=build-fuzz JOBS=$jobs tests/fuzz/run.sh "$fuzz_seconds"; then
    status=FAILED
  fi
  [[ $status == ok ]] || failed=1
  local built
  built=$(grep -o 'build of [0-9]* target(s): [0-9]* s' build-fuzz/fuzz_summary.md 2>/dev/null || true)
  record fuzz $((SECONDS - start)) "$status (${built:-build ?}; each target ${fuzz_seconds}s; table in build-fuzz/fuzz_summary.md)"
}

for step in "${steps[@]}"; do
  case $step in
    asan) run_asan ;;
    tsan) run_tsan ;;
    fuzz) run_fuzz ;;
    *) echo "unknown step $step (asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
done
echo "== sanitizer jobs:" >&2
cat "$summary" >&2
exit $failed
