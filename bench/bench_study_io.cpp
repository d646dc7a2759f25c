// Study file I/O at the paper's full size: 2,474 trials, durations of mean 8.8 s / sd 4.8 s at
// 50 Hz, 56 FSRs + a 3-axis accelerometer (about 1.1 M samples, 260 MB of float32). The study is
// random (this benchmark does not depend on the simulator), generated once and saved to /tmp.
// Target: loadStudy under 1 s. Also: saving, gzip-compressed files, and CSV import
// throughput on a 100-trial subset.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "io/atomic_file.hpp"
#include "io/csv_import.hpp"
#include "io/study_h5.hpp"

namespace {
namespace fs = std::filesystem;
using namespace ta;

Study fullSizeStudy(int trials = 2474) {
  std::mt19937_64 rng(2015);
  Study s;
  s.name = "bench";
  for (int c = 0; c < 56; ++c)
    s.layout.pressure.push_back({"fsr" + std::to_string(c), "body", Eigen::Vector3f::Zero()});
  s.layout.hasAccelerometer = true;
  s.emotions = affectGridEmotions();
  s.emotionsOnAffectGrid = true;
  s.gestures = paperGestures();
  for (int p = 0; p < 31; ++p)
    s.participants.push_back("P" + std::to_string(p + 1));
  s.nominalSampleRate = 50;
  // Lognormal durations with the paper's mean and sd, at least 1 s.
  const double m = 8.8, sd = 4.8;
  const double sigma2 = std::log(1 + sd * sd / (m * m));
  std::lognormal_distribution<double> duration(std::log(m) - sigma2 / 2, std::sqrt(sigma2));
  std::uniform_int_distribution<int> adc(0, 1023);
  std::normal_distribution<float> acc(0.0f, 0.3f);
  for (int i = 0; i < trials; ++i) {
    Trial t;
    t.id = "T" + std::to_string(i);
    t.participant = i % 31;
    t.emotion = i % 9;
    t.gesture = i % 26;
    t.sampleRate = 50;
    const int T = int(std::max(1.0, duration(rng)) * 50);
    t.pressure.resize(T, 56);
    for (Eigen::Index k = 0; k < t.pressure.size(); ++k)
      t.pressure.data()[k] = float(adc(rng));
    t.accel.resize(T, 3);
    for (Eigen::Index k = 0; k < t.accel.size(); ++k)
      t.accel.data()[k] = acc(rng);
    s.trials.push_back(std::move(t));
  }
  return s;
}

const Study& study() {
  static const Study s = fullSizeStudy();
  return s;
}

int64_t totalSamples(const Study& s) {
  int64_t n = 0;
  for (const Trial& t : s.trials)
    n += t.samples();
  return n;
}

std::string benchPath(int compression) {
  return "/tmp/touchaffect_bench_study_c" + std::to_string(compression) + ".h5";
}

void setCounters(benchmark::State& state, const Study& s, const std::string& file) {
  const double bytes = double(totalSamples(s)) * (56 + 3) * sizeof(float);
  state.counters["trials"] = double(s.trials.size());
  state.counters["samples"] = double(totalSamples(s));
  state.counters["file_MB"] = double(fs::file_size(file)) / 1e6;
  state.SetBytesProcessed(int64_t(bytes) * int64_t(state.iterations()));
}

void BM_SaveStudy(benchmark::State& state) {
  const int compression = int(state.range(0));
  const Study& s = study();
  const std::string file = benchPath(compression);
  for (auto _ : state)
    ta::io::saveStudy(s, file, ta::io::SaveOptions{compression});
  setCounters(state, s, file);
}

void BM_LoadStudy(benchmark::State& state) {
  const int compression = int(state.range(0));
  const std::string file = benchPath(compression);
  if (!fs::exists(file)) ta::io::saveStudy(study(), file, ta::io::SaveOptions{compression});
  size_t trials = 0;
  for (auto _ : state) {
    Study loaded = ta::io::loadStudy(file);
    trials = loaded.trials.size();
    benchmark::DoNotOptimize(loaded.trials.data());
  }
  if (trials != study().trials.size()) state.SkipWithError("loaded the wrong number of trials");
  setCounters(state, study(), file);
}

// CSV import of 100 full-size trials (56 integer channels + 3 accelerometer columns), to show
// the parser's throughput; the whole study would be about 25x this.
void BM_ImportCsv(benchmark::State& state) {
  static const std::string dir = [] {
    const std::string d = "/tmp/touchaffect_bench_csv";
    fs::create_directories(d + "/trials");
    const Study& s = study();
    std::string manifest = "trial_id,participant,emotion,gesture,file\n";
    for (int i = 0; i < 100; ++i) {
      const Trial& t = s.trials[size_t(i)];
      manifest += t.id + "," + s.participants[size_t(t.participant)] + "," +
                  s.emotions[size_t(t.emotion)].code + "," + s.gestures[size_t(t.gesture)] +
                  ",trials/" + t.id + ".csv\n";
      std::string csv = "time";
      for (const auto& ch : s.layout.pressure)
        csv += "," + ch.name;
      csv += ",acc_x,acc_y,acc_z\n";
      char buf[32];
      for (Eigen::Index r = 0; r < t.pressure.rows(); ++r) {
        std::snprintf(buf, sizeof buf, "%.2f", double(r) / t.sampleRate);
        csv += buf;
        for (Eigen::Index c = 0; c < 56; ++c)
          csv += "," + std::to_string(int(t.pressure(r, c)));
        for (Eigen::Index c = 0; c < 3; ++c) {
          std::snprintf(buf, sizeof buf, ",%.5f", double(t.accel(r, c)));
          csv += buf;
        }
        csv += "\n";
      }
      ta::io::writeFileAtomically(d + "/trials/" + t.id + ".csv", csv);
    }
    ta::io::writeFileAtomically(d + "/manifest.csv", manifest);
    return d;
  }();
  ta::io::ImportOptions options;
  options.threads = int(state.range(0));
  int64_t samples = 0, bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) bytes += int64_t(e.file_size());
  for (auto _ : state) {
    Study s = ta::io::importManifest(dir + "/manifest.csv", options);
    samples = totalSamples(s);
    benchmark::DoNotOptimize(s.trials.data());
  }
  state.counters["samples"] = double(samples);
  state.counters["csv_MB"] = double(bytes) / 1e6;
  state.SetBytesProcessed(bytes * int64_t(state.iterations()));
}

BENCHMARK(BM_SaveStudy)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_LoadStudy)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_ImportCsv)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
