#include "app/gui/trainer.hpp"

#include "app/gui/background_job.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"

namespace ta::app {

Trainer::Trainer(std::shared_ptr<const Study> study, std::function<void()> onChange)
    : study_(std::move(study)), onChange_(std::move(onChange)) {
  worker_ = startWorkerThread("background trainer's thread", [this] { run(); });
}

Trainer::~Trainer() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    pending_.reset();
    if (current_) current_->cancelRequested = true;
  }
  cv_.notify_all();
  worker_.join();
}

void Trainer::request(const AnalysisOptions& options) {
  {
    std::lock_guard lock(mutex_);
    pending_ = options;
    if (current_) current_->cancelRequested = true;  // superseded
  }
  cv_.notify_all();
}

void Trainer::cancel() {
  std::lock_guard lock(mutex_);
  pending_.reset();
  if (current_) current_->cancelRequested = true;
}

std::shared_ptr<const Analysis> Trainer::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

views::TrainingStatus Trainer::status() const {
  std::lock_guard lock(mutex_);
  views::TrainingStatus s = status_;
  s.running = current_ != nullptr || pending_.has_value();
  if (current_) {
    s.treesDone = current_->done.load(std::memory_order_relaxed);
    s.treesTotal = current_->total.load(std::memory_order_relaxed);
    s.fraction = current_->stagedFraction();
    s.stage = current_->stageName.load(std::memory_order_relaxed);
    s.stageIndex = current_->stage.load(std::memory_order_relaxed);
    s.stageCount = current_->stages.load(std::memory_order_relaxed);
    s.stageTreesDone = current_->stageDone.load(std::memory_order_relaxed);
    s.stageTreesTotal = current_->stageTotal.load(std::memory_order_relaxed);
    s.elapsedSeconds = secondsSince(started_);
  }
  return s;
}

std::vector<Trainer::Run> Trainer::runs() const {
  std::lock_guard lock(mutex_);
  return runs_;
}

bool Trainer::busy() const {
  std::lock_guard lock(mutex_);
  return current_ != nullptr || pending_.has_value();
}

bool Trainer::waitIdle(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] { return !current_ && !pending_; });
}

void Trainer::run() {
  // The trainer runs at the process's own priority, as the headless commands do: the window's
  // frames are paced (app/gui/frame_pacer.hpp), so the UI and the software rasteriser take a
  // small share of the cores and a GUI retrain costs about what the same work costs headless;
  // while a frame is drawn the training parks between trees (core/foreground.hpp), so the frame
  // takes what it takes on an idle machine.
  // (At SCHED_IDLE it would get only the CPU time no other process wants: on a shared, loaded
  // machine a retrain then takes more than twice the headless time.)
  std::unique_lock lock(mutex_);
  while (true) {
    cv_.wait(lock, [&] { return stop_ || pending_.has_value(); });
    if (stop_) return;
    const AnalysisOptions options = *pending_;
    pending_.reset();
    auto progress = std::make_shared<Progress>();
    current_ = progress;
    started_ = std::chrono::steady_clock::now();
    status_.cancelled = false;
    lock.unlock();

    std::shared_ptr<const Analysis> result;
    std::string message;
    bool failed = false, cancelled = false;
    try {
      if (!study_) throw std::runtime_error("no study is loaded");
      result = std::make_shared<const Analysis>(analyzeStudy(*study_, options, progress.get()));
    } catch (const Cancelled&) {
      cancelled = true;
    } catch (const std::exception& e) {
      failed = true;
      message = std::string("Training failed: ") + e.what();
    }
    const double seconds = secondsSince(started_);

    lock.lock();
    current_.reset();
    const bool superseded = pending_.has_value();
    if (result) {
      latest_ = result;
      ++status_.generation;
      status_.failed = false;
      char buf[96];
      std::snprintf(buf, sizeof buf, "Trained %d trees a forest in %.1f s.", options.forest.trees,
                    seconds);
      status_.lastSeconds = seconds;
      runs_.push_back({options.forest.trees, seconds});
      status_.message = buf;
    } else if (cancelled && !superseded) {
      status_.failed = false;
      status_.cancelled = true;
      status_.cancelledAt = progress->stagedFraction();
      status_.message = "Training cancelled; the previous results stay on screen.";
    } else if (failed) {
      status_.failed = true;
      status_.message = message;
    }
    lock.unlock();
    cv_.notify_all();
    if (onChange_) onChange_();
    lock.lock();
  }
}

}  // namespace ta::app
