// Generating the default simulated study (31 participants, ~2,474 trials, ~1.1 M samples x 59
// channels at 50 Hz). Target: under 1 s on 2 cores. Compare threads:1 with threads:2 for the
// parallel speed-up, and the study_copy peer (a plain copy of the same amount of signal memory)
// for how close the generator is to the cost of just writing its output.
#include <benchmark/benchmark.h>

#include "core/simulator/simulator.hpp"

namespace {

void BM_SimulateDefaultStudy(benchmark::State& state) {
  ta::SimulatorOptions o;
  o.threads = int(state.range(0));
  int64_t samples = 0;
  for (auto _ : state) {
    ta::Study s = ta::simulateStudy(o);
    samples = 0;
    for (const auto& t : s.trials)
      samples += t.samples();
    benchmark::DoNotOptimize(s.trials.data());
  }
  state.counters["samples"] = double(samples);
  state.counters["samples_per_s"] =
      benchmark::Counter(double(samples), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SimulateDefaultStudy)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Peer: allocate and copy a study's worth of signals (the floor for any generator).
void BM_StudyCopy(benchmark::State& state) {
  ta::SimulatorOptions o;
  const ta::Study source = ta::simulateStudy(o);
  for (auto _ : state) {
    ta::Study copy = source;
    benchmark::DoNotOptimize(copy.trials.data());
  }
}
BENCHMARK(BM_StudyCopy)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimulateDenseSensors(benchmark::State& state) {
  ta::SimulatorOptions o;
  o.sensorCount = int(state.range(0));
  o.threads = 2;
  for (auto _ : state) {
    ta::Study s = ta::simulateStudy(o);
    benchmark::DoNotOptimize(s.trials.data());
  }
}
BENCHMARK(BM_SimulateDenseSensors)->Arg(56)->Arg(224)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
