// Concurrency: the patterns the GUI and the live mode rely on, run under ThreadSanitizer by
// scripts/ci_sanitizers.sh (and as ordinary tests everywhere else).
//  - retraining in the background while readers read the published snapshot;
//  - cancelling a training part-way (Progress::cancelRequested from another thread);
//  - a newer request superseding a running one (cancel, then start the new one);
//  - several const readers of one trained Forest at once (views, live recognizer);
//  - independent jobs on their own pools at the same time (no hidden shared state);
//  - the same result on 1 and 2 threads.
// Sizes are small: under TSan everything runs 5-15x slower.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "core/evaluation/analysis.hpp"
#include "core/evaluation/cv.hpp"
#include "core/features/features.hpp"
#include "core/forest/forest.hpp"
#include "core/progress.hpp"
#include "core/simulator/simulator.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace {

struct Data {
  FeatureMatrix x;
  std::vector<int> labels, participants;
  std::vector<std::string> classes;
};

// Three noisy, overlapping classes over a few participants.
Data makeData(int n = 90, int features = 8) {
  Data d;
  d.x.resize(n, features);
  uint64_t s = 12345;
  auto next = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return float((s >> 33) % 1000) / 1000.0f;
  };
  for (int i = 0; i < n; ++i) {
    const int label = i % 3;
    d.labels.push_back(label);
    d.participants.push_back(i % 5);
    for (int j = 0; j < features; ++j)
      d.x(i, j) = next() + (j < 3 ? 0.6f * float(label) : 0.0f);
  }
  d.classes = {"a", "b", "c"};
  return d;
}

ForestOptions smallForest(int threads, int trees = 24, uint64_t seed = 3) {
  ForestOptions o;
  o.trees = trees;
  o.threads = threads;
  o.seed = seed;
  return o;
}

CvOptions smallCv(int threads, uint64_t seed = 3, int trees = 16) {
  CvOptions o;
  o.folds = 3;
  o.seed = seed;
  o.forest = smallForest(threads, trees, seed);
  return o;
}

template <typename A, typename B>
bool sameBits(const A& a, const B& b) {
  static_assert(sizeof(typename A::Scalar) == sizeof(typename B::Scalar));
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 ||
          std::memcmp(a.data(), b.data(), sizeof(typename A::Scalar) * size_t(a.size())) == 0);
}

// Internal consistency a reader can check on any snapshot it holds.
void checkConsistent(const CvResult& r, size_t n) {
  ASSERT_EQ(r.truth.size(), n);
  ASSERT_EQ(size_t(r.probabilities.rows()), n);
  double tested = 0;
  for (size_t i = 0; i < n; ++i) {
    if (r.decided[i] < 0) continue;
    ++tested;
    EXPECT_NEAR(r.probabilities.row(Eigen::Index(i)).sum(), 1.0f, 1e-4f);
  }
  EXPECT_DOUBLE_EQ(r.confusion.sum(), tested);
}

// The snapshot publisher the GUI uses (ARCHITECTURE.md): immutable results behind a
// shared_ptr swapped under a mutex; a worker thread; a newer request cancels the running one.
class Trainer {
 public:
  struct Result {
    uint64_t request = 0;
    CvResult cv;
  };

  explicit Trainer(const Data& data, int trees = 16)
      : data_(data), trees_(trees), worker_([this] { loop(); }) {}
  ~Trainer() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      if (progress_) progress_->cancelRequested = true;
    }
    wake_.notify_all();
    worker_.join();
  }

  // Supersedes whatever is running: it is cancelled and this request is trained next.
  uint64_t request(uint64_t seed) {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_ = seed;
    ++requested_;
    if (progress_) progress_->cancelRequested = true;
    wake_.notify_all();
    return requested_;
  }

  std::shared_ptr<const Result> snapshot() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return snapshot_;
  }

  // Blocks until the latest request has been published.
  std::shared_ptr<const Result> waitForLatest() {
    std::unique_lock<std::mutex> lock(mutex_);
    published_.wait(lock, [&] { return snapshot_ && snapshot_->request == requested_; });
    return snapshot_;
  }

  // Trees trained so far by the running request (0 when idle).
  int64_t runningProgress() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return progress_ ? progress_->done.load() : 0;
  }

  int cancelled() const { return cancelled_.load(); }
  int completed() const { return completed_.load(); }

 private:
  void loop() {
    for (;;) {
      uint64_t seed = 0, request = 0;
      auto progress = std::make_shared<Progress>();
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || pending_.has_value(); });
        if (stop_) return;
        seed = *pending_;
        pending_.reset();
        request = requested_;
        progress_ = progress;
      }
      try {
        auto result = std::make_shared<Result>();
        result->request = request;
        result->cv = crossValidate(data_.x, data_.labels, data_.classes, data_.participants,
                                   smallCv(2, seed, trees_), progress.get());
        std::lock_guard<std::mutex> lock(mutex_);
        progress_.reset();
        // A result whose request was superseded while it finished is still consistent, but
        // only the newest one is published as "latest".
        snapshot_ = std::move(result);
        ++completed_;
      } catch (const Cancelled&) {
        std::lock_guard<std::mutex> lock(mutex_);
        progress_.reset();
        ++cancelled_;
      }
      published_.notify_all();
    }
  }

  const Data& data_;
  const int trees_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, published_;
  bool stop_ = false;
  std::optional<uint64_t> pending_;
  uint64_t requested_ = 0;
  std::shared_ptr<Progress> progress_;
  std::shared_ptr<const Result> snapshot_;
  std::atomic<int> cancelled_{0}, completed_{0};
  std::thread worker_;  // last: started after every other member exists
};

TEST(Concurrency, ReadersSeeConsistentSnapshotsWhileRetraining) {
  const Data data = makeData();
  Trainer trainer(data);
  trainer.request(1);
  std::atomic<bool> done{false};
  std::atomic<int> reads{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < 2; ++r)
    readers.emplace_back([&] {
      while (!done.load()) {
        if (auto s = trainer.snapshot()) {
          checkConsistent(s->cv, data.labels.size());
          ++reads;
        }
        std::this_thread::yield();
      }
    });
  // The readers keep reading through every retraining. Each round waits until they have read at
  // least once, so the consistency check is never vacuous, however fast the forests grow.
  const auto readersCatchUp = [&](int before) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (reads.load() <= before && std::chrono::steady_clock::now() < deadline)
      std::this_thread::yield();
    return reads.load() > before;
  };
  for (uint64_t seed = 2; seed <= 4; ++seed) {
    trainer.waitForLatest();
    EXPECT_TRUE(readersCatchUp(reads.load())) << "no reader saw the snapshot of seed " << seed - 1;
    trainer.request(seed);
  }
  const auto last = trainer.waitForLatest();
  done = true;
  for (auto& t : readers)
    t.join();
  // The latest snapshot is exactly what a fresh, single-threaded run with its seed gives.
  const CvResult fresh =
      crossValidate(data.x, data.labels, data.classes, data.participants, smallCv(1, 4));
  EXPECT_TRUE(sameBits(last->cv.probabilities, fresh.probabilities));
  EXPECT_EQ(last->cv.fold, fresh.fold);
}

TEST(Concurrency, NewerRequestSupersedesRunningOne) {
  const Data data = makeData(150, 10);
  // Long enough to be caught running: the cancel takes effect between trees, so a run that
  // ends before request(99) arrives would (rightly) count as completed, not cancelled.
  constexpr int kTrees = 6000;
  Trainer trainer(data, kTrees);
  trainer.request(10);
  while (trainer.runningProgress() < 3)
    std::this_thread::yield();
  const uint64_t last = trainer.request(99);  // supersedes the running one
  const auto result = trainer.waitForLatest();
  EXPECT_EQ(result->request, last);
  EXPECT_EQ(trainer.cancelled(), 1);
  EXPECT_EQ(trainer.completed(), 1);
  const CvResult fresh =
      crossValidate(data.x, data.labels, data.classes, data.participants, smallCv(1, 99, kTrees));
  EXPECT_TRUE(sameBits(result->cv.probabilities, fresh.probabilities));

  // A burst of requests while one runs: whatever was overtaken, the last request is published.
  for (uint64_t seed = 20; seed < 26; ++seed)
    trainer.request(seed);
  EXPECT_EQ(trainer.waitForLatest()->request, last + 6);
}

TEST(Concurrency, CancelStopsForestTrainingPartWay) {
  const Data data = makeData(200, 10);
  for (int threads : {1, 2}) {
    Progress progress;
    progress.total = 5000;
    std::thread canceller([&] {
      while (progress.done.load() < 5)
        std::this_thread::yield();
      progress.cancelRequested = true;
    });
    Forest forest;
    EXPECT_THROW(forest.train(data.x, data.labels, 3, smallForest(threads, 5000), &progress),
                 Cancelled);
    canceller.join();
    EXPECT_LT(progress.done.load(), 5000) << threads << " threads: ran to the end";
  }
}

TEST(Concurrency, CancelStopsAnalysisPartWay) {
  SimulatorOptions sim;
  sim.participants = 3;
  sim.scale = 0.15;
  sim.threads = 2;
  const Study study = simulateStudy(sim);
  AnalysisOptions options;
  // Far more trees than can finish before the canceller thread is scheduled, even on a busy box.
  options.forest = smallForest(2, 20000);
  options.folds = 3;
  options.individual = false;
  Progress progress;
  std::thread canceller([&] {
    while (progress.done.load() < 3)
      std::this_thread::yield();
    progress.cancelRequested = true;
  });
  EXPECT_THROW(analyzeStudy(study, options, &progress), Cancelled);
  canceller.join();
  EXPECT_LT(progress.done.load(), plannedTrees(study, options));
}

TEST(Concurrency, ManyReadersOfOneForest) {
  const Data data = makeData();
  Forest forest;
  forest.train(data.x, data.labels, 3, smallForest(2));
  const Eigen::MatrixXf expected = forest.predictProbabilities(data.x);
  std::vector<std::thread> readers;
  std::atomic<int> mismatches{0};
  for (int r = 0; r < 3; ++r)
    readers.emplace_back([&] {
      for (int k = 0; k < 20; ++k)
        if (!sameBits(forest.predictProbabilities(data.x), expected)) ++mismatches;
    });
  ThreadPool pool(2);  // and the parallel path, at the same time
  const Eigen::MatrixXi votes = forest.voteCounts(data.x, &pool);
  for (auto& t : readers)
    t.join();
  EXPECT_EQ(mismatches.load(), 0);
  const Eigen::MatrixXf fromVotes = votes.cast<float>() / float(forest.treeCount());
  EXPECT_TRUE(sameBits(fromVotes, expected));
}

TEST(Concurrency, IndependentJobsInParallelMatchSequentialRuns) {
  // Two trainings, two feature extractions and two simulations at once, each on its own pool:
  // any shared scratch state (FFT plans, caches, RNGs) would show as a race or a difference.
  SimulatorOptions sim;
  sim.participants = 2;
  sim.scale = 0.15;
  sim.threads = 2;
  const Study study = simulateStudy(sim);
  FeatureOptions fo;
  fo.threads = 2;
  const FeatureMatrix features = extractFeatures(study, fo);
  const Data data = makeData();
  Forest reference;
  reference.train(data.x, data.labels, 3, smallForest(1));
  const std::string referenceBytes = reference.serialize();

  std::vector<std::string> forests(2);
  std::vector<FeatureMatrix> extracted(2);
  std::vector<Study> simulated(2);
  std::vector<std::thread> jobs;
  for (int k = 0; k < 2; ++k) {
    jobs.emplace_back([&, k] {
      Forest f;
      f.train(data.x, data.labels, 3, smallForest(2));
      forests[size_t(k)] = f.serialize();
    });
    jobs.emplace_back([&, k] { extracted[size_t(k)] = extractFeatures(study, fo); });
    jobs.emplace_back([&, k] { simulated[size_t(k)] = simulateStudy(sim); });
  }
  for (auto& t : jobs)
    t.join();
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(forests[size_t(k)], referenceBytes);
    EXPECT_TRUE(sameBits(extracted[size_t(k)], features));
    ASSERT_EQ(simulated[size_t(k)].trials.size(), study.trials.size());
    for (size_t t = 0; t < study.trials.size(); ++t)
      ASSERT_TRUE(sameBits(simulated[size_t(k)].trials[t].pressure, study.trials[t].pressure)) << t;
  }
}

TEST(Concurrency, OneAndTwoThreadsGiveIdenticalForestsAndCv) {
  const Data data = makeData();
  Forest one, two;
  one.train(data.x, data.labels, 3, smallForest(1));
  two.train(data.x, data.labels, 3, smallForest(2));
  EXPECT_EQ(one.serialize(), two.serialize());
  const CvResult a =
      crossValidate(data.x, data.labels, data.classes, data.participants, smallCv(1));
  const CvResult b =
      crossValidate(data.x, data.labels, data.classes, data.participants, smallCv(2));
  EXPECT_TRUE(sameBits(a.probabilities, b.probabilities));
  EXPECT_EQ(a.decided, b.decided);
}

TEST(Concurrency, ThreadPoolPropagatesTheFirstExceptionAndStaysUsable) {
  ThreadPool pool(2);
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.parallelFor(100,
                                [&](int64_t i, int) {
                                  ++ran;
                                  if (i == 7) throw std::runtime_error("item 7");
                                }),
               std::runtime_error);
  std::vector<int> out(50, 0);
  pool.parallelFor(50, [&](int64_t i, int) { out[size_t(i)] = int(i) * 2; });
  for (int i = 0; i < 50; ++i)
    EXPECT_EQ(out[size_t(i)], i * 2);
}

// A pool asked for far more threads than the machine has runs as many as the cores, and starts
// a worker only when a loop has an item for it.
TEST(Concurrency, ThreadPoolNeverRunsMoreThreadsThanCoresOrItems) {
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(ThreadPool::resolveThreads(100000), cores);
  EXPECT_EQ(ThreadPool::resolveThreads(-1), cores);
  ThreadPool pool(100000);
  EXPECT_EQ(pool.threadCount(), cores);
  std::mutex m;
  std::set<std::thread::id> seen;
  std::atomic<int> maxWorker{0};
  auto record = [&](int64_t, int worker) {
    std::lock_guard lock(m);
    seen.insert(std::this_thread::get_id());
    maxWorker = std::max(maxWorker.load(), worker);
  };
  pool.parallelFor(1, record);
  EXPECT_EQ(seen.size(), 1u);  // one item: the calling thread alone
  pool.parallelFor(1000, record);
  EXPECT_LE(int(seen.size()), cores);
  EXPECT_LT(maxWorker.load(), cores);
}

}  // namespace
}  // namespace ta
