#include "app/gui/background_job.hpp"

#include <system_error>

#include "core/error.hpp"

namespace ta::app {

std::thread startWorkerThread(const char* what, std::function<void()> body) {
  try {
    return std::thread(std::move(body));
  } catch (const std::system_error& e) {
    throw std::runtime_error(std::string("cannot start the ") + what + ": " + e.what());
  }
}

BackgroundJob::~BackgroundJob() {
  cancel();
  wait();
}

bool BackgroundJob::start(std::function<void(Progress&)> work) {
  if (running_) return false;
  wait();
  progress_ = std::make_unique<Progress>();
  running_ = true;
  setMessage("");
  auto run = [this, work = std::move(work), progress = progress_.get()] {
    std::string outcome;
    try {
      work(*progress);
    } catch (const Cancelled&) {
      outcome = "cancelled";
    } catch (const std::exception& e) {
      outcome = std::string("failed: ") + e.what();
    }
    setMessage(std::move(outcome));
    running_ = false;
  };
  try {
    worker_ = startWorkerThread("background job's thread", std::move(run));
  } catch (const std::exception& e) {
    setMessage(std::string("failed: ") + e.what());
    running_ = false;
  }
  return running_;
}

void BackgroundJob::cancel() {
  if (progress_) progress_->cancelRequested = true;
}

void BackgroundJob::wait() {
  if (worker_.joinable()) worker_.join();
}

std::string BackgroundJob::message() const {
  std::lock_guard lock(mutex_);
  return message_;
}

void BackgroundJob::setMessage(std::string message) {
  std::lock_guard lock(mutex_);
  message_ = std::move(message);
}

}  // namespace ta::app
