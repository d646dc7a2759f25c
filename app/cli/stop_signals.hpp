#pragma once
// SIGINT and SIGTERM set a flag for as long as this object lives (a long-running command stops
// cleanly: the recorder folds its journal, the follower writes its log), then the previous
// handlers are back.
#include <atomic>
#include <csignal>

namespace ta::app {

class StopOnSignals {
 public:
  explicit StopOnSignals(std::atomic<bool>& flag);
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  void (*oldInt_)(int) = nullptr;
  void (*oldTerm_)(int) = nullptr;
};

}  // namespace ta::app
