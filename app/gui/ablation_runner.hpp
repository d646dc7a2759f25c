#pragma once
// Ablation on demand (the Features view): one worker thread retraining the analysis on screen
// without a feature group (core/evaluation/ablation), with progress and cancel, as the Trainer
// retrains. Results accumulate for one analysis; a request on another analysis starts afresh.
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "core/evaluation/ablation.hpp"
#include "core/progress.hpp"
#include "views/context.hpp"

namespace ta::app {

class AblationRunner {
 public:
  // `onChange` runs on the worker after a result, a cancel or a failure (wake the UI).
  explicit AblationRunner(std::function<void()> onChange = {});
  ~AblationRunner();  // cancels and joins
  AblationRunner(const AblationRunner&) = delete;
  AblationRunner& operator=(const AblationRunner&) = delete;

  // Queues one ablation (after the running one); InputError when the group is unknown.
  void request(std::shared_ptr<const Analysis> analysis, const std::string& key,
               AblationTarget target);
  void cancel();  // the running one and the queued ones
  views::AblationStatus status() const;
  bool busy() const;
  bool waitIdle(std::chrono::milliseconds timeout) const;  // tests

 private:
  struct Job {
    std::shared_ptr<const Analysis> analysis;
    FeatureGroupMask group;
    AblationTarget target;
  };
  void run();

  std::function<void()> onChange_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::vector<Job> queue_;
  std::shared_ptr<Progress> current_;
  std::string currentTitle_;
  views::AblationStatus status_;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace ta::app
