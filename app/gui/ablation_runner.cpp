#include "app/gui/ablation_runner.hpp"

#include "app/gui/background_job.hpp"
#include "core/error.hpp"

namespace ta::app {

AblationRunner::AblationRunner(std::function<void()> onChange) : onChange_(std::move(onChange)) {
  worker_ = startWorkerThread("ablation thread", [this] { run(); });
}

AblationRunner::~AblationRunner() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    queue_.clear();
    if (current_) current_->cancelRequested = true;
  }
  cv_.notify_all();
  worker_.join();
}

void AblationRunner::request(std::shared_ptr<const Analysis> analysis, const std::string& key,
                             AblationTarget target) {
  Job job{analysis, ablationGroup(analysis->explanation.features, key), target};
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(job));
  }
  cv_.notify_all();
}

void AblationRunner::cancel() {
  std::lock_guard lock(mutex_);
  queue_.clear();
  if (current_) current_->cancelRequested = true;
}

views::AblationStatus AblationRunner::status() const {
  std::lock_guard lock(mutex_);
  views::AblationStatus s = status_;
  s.running = current_ != nullptr || !queue_.empty();
  if (current_) {
    const int64_t total = current_->total.load(std::memory_order_relaxed);
    s.fraction =
        total > 0 ? double(current_->done.load(std::memory_order_relaxed)) / double(total) : 0.0;
    s.runningTitle = currentTitle_;
  } else if (!queue_.empty()) {
    s.runningTitle = queue_.front().group.title;
  }
  return s;
}

bool AblationRunner::busy() const {
  std::lock_guard lock(mutex_);
  return current_ != nullptr || !queue_.empty();
}

bool AblationRunner::waitIdle(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] { return !current_ && queue_.empty(); });
}

void AblationRunner::run() {
  std::unique_lock lock(mutex_);
  while (true) {
    cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (stop_) return;
    Job job = std::move(queue_.front());
    queue_.erase(queue_.begin());
    auto progress = std::make_shared<Progress>();
    current_ = progress;
    currentTitle_ = job.group.title;
    lock.unlock();

    std::optional<AblationResult> result;
    std::string message;
    try {
      result = ablate(*job.analysis, job.group, job.target, progress.get(),
                      job.analysis->options.significance.paired);
    } catch (const Cancelled&) {
      message = "Ablation cancelled.";
    } catch (const std::exception& e) {
      message = std::string("Ablation failed: ") + e.what();
    }

    lock.lock();
    current_.reset();
    if (status_.of != job.analysis) status_.results.clear(), status_.of = job.analysis;
    if (result) status_.results.push_back(std::move(*result));
    status_.message = message;
    lock.unlock();
    cv_.notify_all();
    if (onChange_) onChange_();
    lock.lock();
  }
}

}  // namespace ta::app
