// Committing a recorded trial (docs/recording.md#commit): the recorder appends each trial to the
// study's journal as one synced record. The budget is 50 ms per commit with 300 trials already in
// the study. Measured against the alternative, a full atomic rewrite of the study file per trial
// (saveStudy: HDF5 image, temporary file, fsync, rename), in the same run. Trials are the paper's
// size: lognormal durations of mean 8.8 s / sd 4.8 s at 50 Hz, 56 FSRs + a 3-axis accelerometer.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "io/protocol_file.hpp"
#include "io/study_h5.hpp"
#include "io/study_journal.hpp"

namespace {
namespace fs = std::filesystem;
using namespace ta;

Trial paperSizeTrial(std::mt19937_64& rng, int index, int participant) {
  const double m = 8.8, sd = 4.8;
  const double sigma2 = std::log(1 + sd * sd / (m * m));
  std::lognormal_distribution<double> duration(std::log(m) - sigma2 / 2, std::sqrt(sigma2));
  std::uniform_int_distribution<int> adc(0, 1023);
  Trial t;
  t.id = "T" + std::to_string(index);
  t.participant = participant;
  t.emotion = index % 9;
  t.gesture = index % 26;
  t.sampleRate = 50;
  const int T = int(std::max(1.0, duration(rng)) * 50);
  t.pressure.resize(T, 56);
  for (Eigen::Index k = 0; k < t.pressure.size(); ++k)
    t.pressure.data()[k] = float(adc(rng));
  t.accel.setConstant(T, 3, 0.5f);
  return t;
}

// A recorded study with `trials` trials in its file, its journal open.
struct Recording {
  fs::path dir;
  std::string path;
  std::unique_ptr<io::StudyJournal> journal;
  std::mt19937_64 rng{2015};
  int next = 0;

  explicit Recording(int trials) {
    dir = fs::temp_directory_path() / ("ta-bench-record-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    path = (dir / "study.h5").string();
    const Protocol p = io::paperProtocol();
    journal = std::make_unique<io::StudyJournal>(path);
    journal->study = emptyStudyFor(p, io::layoutFor(p.sensors));
    journal->recording.protocol = io::protocolToJson(p);
    journal->recording.token = "bench";
    journal->study.participants = {"P01"};
    journal->study.survey.resize(1, 9, p.surveyGestureNames());
    for (; next < trials; ++next)
      journal->study.trials.push_back(paperSizeTrial(rng, next, 0));
    journal->compact();
  }
  ~Recording() {
    journal.reset();
    fs::remove_all(dir);
  }
  Trial nextTrial() { return paperSizeTrial(rng, next++, 0); }
};

// The recorder's commit: one journal record, written and fdatasync'ed.
void BM_CommitJournal(benchmark::State& state) {
  Recording r(int(state.range(0)));
  for (auto _ : state) {
    state.PauseTiming();
    Trial t = r.nextTrial();
    state.ResumeTiming();
    r.journal->addTrial(std::move(t));
  }
  state.counters["trials_in_file"] = double(state.range(0));
}
BENCHMARK(BM_CommitJournal)->Arg(300)->Unit(benchmark::kMillisecond)->Iterations(30);

// The alternative: the whole study rewritten atomically for every trial.
void BM_CommitFullRewrite(benchmark::State& state) {
  Recording r(int(state.range(0)));
  io::SaveOptions options;
  options.recording = &r.journal->recording;
  for (auto _ : state) {
    state.PauseTiming();
    r.journal->study.trials.push_back(r.nextTrial());
    state.ResumeTiming();
    io::saveStudy(r.journal->study, r.path, options);
  }
  state.counters["trials_in_file"] = double(state.range(0));
}
BENCHMARK(BM_CommitFullRewrite)->Arg(300)->Unit(benchmark::kMillisecond)->Iterations(10);

}  // namespace

BENCHMARK_MAIN();
