#pragma once
// The background trainer: one worker thread running analyzeStudy with a Progress. A newer
// request supersedes the running one (cancel, then start the new one); finished analyses are
// published as an immutable std::shared_ptr<const Analysis> under a mutex.
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "core/evaluation/analysis.hpp"
#include "core/progress.hpp"
#include "views/context.hpp"

namespace ta::app {

class Trainer {
 public:
  // `onChange` runs on the worker thread after a result or failure is published (wake the UI).
  explicit Trainer(std::shared_ptr<const Study> study, std::function<void()> onChange = {});
  ~Trainer();  // cancels and joins
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  void request(const AnalysisOptions& options);  // supersedes anything running or pending
  void cancel();                                 // the running one; a pending one is dropped
  std::shared_ptr<const Analysis> latest() const;
  views::TrainingStatus status() const;
  bool busy() const;  // running or pending
  // Blocks until idle (tests and the headless export); false on timeout.
  bool waitIdle(std::chrono::milliseconds timeout) const;
  // Every published analysis: its trees a forest and wall seconds (`gui --verbose` prints them).
  struct Run {
    int trees = 0;
    double seconds = 0;
  };
  std::vector<Run> runs() const;

 private:
  void run();

  std::shared_ptr<const Study> study_;
  std::function<void()> onChange_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::optional<AnalysisOptions> pending_;
  std::shared_ptr<Progress> current_;  // progress of the running analysis, null when idle
  std::chrono::steady_clock::time_point started_;
  std::shared_ptr<const Analysis> latest_;
  views::TrainingStatus status_;
  std::vector<Run> runs_;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace ta::app
