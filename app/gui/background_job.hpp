#pragma once
// One piece of work on a worker thread with a Progress, Cancel and an outcome message: what the
// GUI's on-demand panels (Compare, the Uncertainty tab's Compare...) share. The work stores its
// result itself (under its owner's lock); the job records how it ended: "" when it returned,
// "cancelled" when it threw Cancelled, "failed: WHAT" for any other exception.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/progress.hpp"

namespace ta::app {

// Starts `body` on a new thread; when the process may start no more threads (EAGAIN), throws a
// runtime_error that names `what` ("cannot start the ablation thread: Resource temporarily
// unavailable") instead of std::system_error's bare message.
std::thread startWorkerThread(const char* what, std::function<void()> body);

class BackgroundJob {
 public:
  BackgroundJob() = default;
  ~BackgroundJob();  // cancels and joins
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;

  // Starts `work` with a fresh Progress unless a run is going on (then false); false too when no
  // thread can be started, with the reason as the message. The owner must
  // outlive the run or call cancel() and wait() in its destructor before its members go.
  bool start(std::function<void(Progress&)> work);
  void cancel();
  void wait();  // until the run ends (headless rendering, tests)
  bool running() const { return running_.load(); }
  // The current or last run's progress (null before the first run). UI thread only: start()
  // replaces it.
  const Progress* progress() const { return progress_.get(); }
  std::string message() const;
  void setMessage(std::string message);

 private:
  std::thread worker_;
  std::atomic<bool> running_{false};
  std::unique_ptr<Progress> progress_;
  mutable std::mutex mutex_;
  std::string message_;
};

}  // namespace ta::app
