// Engine benchmarks: feature extraction of a default-size study, forest training, CV.
// Targets: features of the full default study <= 0.1 s on 2 threads (BM_ExtractFeatures
// with threads 2); forest/CV speed is compared against the peers by bench/compare_peers.sh.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "core/evaluation/cv.hpp"
#include "core/features/features.hpp"
#include "core/forest/forest.hpp"
#include "core/random.hpp"
#include "core/simulator/simulator.hpp"

namespace {

// A random study of the default study's size: 2,474 trials, durations ~ N(8.8 s, 4.8 s) clipped
// to >= 0.5 s, 50 Hz, 56 FSRs plus a 3-axis accelerometer. The feature cost depends mostly on
// the shapes (the values pick the paths: integer readings in [0, 4095], as here and in the
// simulator, take the exact integer channel sums and the counting median), so it stands in for
// the simulator and keeps this benchmark self-contained; BM_ExtractFeaturesSimulated runs the
// simulator's own study.
const ta::Study& defaultSizeStudy() {
  static const ta::Study study = [] {
    ta::Study s;
    for (int c = 0; c < 56; ++c)
      s.layout.pressure.push_back({"fsr" + std::to_string(c), "", {}});
    s.layout.hasAccelerometer = true;
    s.emotions = ta::affectGridEmotions();
    s.gestures = ta::paperGestures();
    for (int p = 0; p < 31; ++p)
      s.participants.push_back("P" + std::to_string(p));
    ta::Rng rng(7);
    s.trials.resize(2474);
    for (size_t i = 0; i < s.trials.size(); ++i) {
      ta::Trial& t = s.trials[i];
      t.participant = int(i % 31);
      t.emotion = int(i % 9);
      t.gesture = int(i % 26);
      t.sampleRate = 50;
      const double seconds = std::max(0.5, 8.8 + 4.8 * rng.normal());
      const int n = int(seconds * 50);
      t.pressure.resize(n, 56);
      t.accel.resize(n, 3);
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < 56; ++c)
          t.pressure(r, c) = float(rng.below(1024));
        for (int c = 0; c < 3; ++c)
          t.accel(r, c) = float(rng.normal());
      }
    }
    return s;
  }();
  return study;
}

// Features of every trial of `study`, on state.range(0) threads. CPU = the whole process (both
// threads), wall = real time.
void extractFeaturesOf(benchmark::State& state, const ta::Study& study) {
  ta::FeatureOptions options;
  options.threads = int(state.range(0));
  for (auto _ : state) {
    ta::FeatureMatrix x = ta::extractFeatures(study, options);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["trials"] = double(study.trials.size());
}

void BM_ExtractFeatures(benchmark::State& state) {
  extractFeaturesOf(state, defaultSizeStudy());
}
BENCHMARK(BM_ExtractFeatures)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The same on the real simulated default study (ta::simulateStudy: 31 participants, integer
// 10-bit FSR readings that are mostly 0, quantised accelerometer), the data the app extracts.
void BM_ExtractFeaturesSimulated(benchmark::State& state) {
  static const ta::Study study = ta::simulateStudy();
  extractFeaturesOf(state, study);
}
BENCHMARK(BM_ExtractFeaturesSimulated)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Forest training on a 2,400 x 48 table shaped like the peers' (9 classes, weak class signal):
// one fold of the pooled CV. Time per tree = reported time / trees.
void BM_ForestTrain(benchmark::State& state) {
  static const auto data = [] {
    ta::Rng rng(3);
    std::pair<ta::FeatureMatrix, std::vector<int>> d;
    d.first.resize(2160, 48);
    for (int i = 0; i < 2160; ++i) {
      const int c = int(rng.below(9));
      d.second.push_back(c);
      for (int j = 0; j < 48; ++j)
        d.first(i, j) = float((j % 9 == c ? 0.8 : 0.0) + rng.normal());
    }
    return d;
  }();
  ta::ForestOptions o;
  o.trees = 100;
  o.mtry = 7;
  o.threads = int(state.range(0));
  for (auto _ : state) {
    ta::Forest forest;
    forest.train(data.first, data.second, 9, o);
    benchmark::DoNotOptimize(forest.treeCount());
  }
  state.counters["trees"] = o.trees;
}
BENCHMARK(BM_ForestTrain)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
