#pragma once
// The GUI's Plan tab: the study planner (docs/planner.md) run on a worker thread with progress
// and Cancel, cells cached in memory for the session (a rerun with the same options and knobs
// reuses them), the chart drawn from the finished cells as they arrive. Hook into the app with
// a member `PlanPanel plan_;` and, in a tab: `plan_.draw(scale);` (UI thread only).
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/planner/study_plan.hpp"

namespace ta::app {

class PlanPanel {
 public:
  PlanPanel();
  ~PlanPanel();  // cancels and joins a run
  void draw(float scale);

  // For scripted use and tests: runs `options`' sweep in the background.
  void start(const PlanOptions& options);
  void cancel();
  bool running() const { return running_.load(); }
  double fraction() const;                      // of the current or last run
  std::vector<PlanCellResult> results() const;  // the finished cells of the last run, in order
  std::string message() const;

 private:
  void run(PlanOptions options);
  void join();

  char participants_[128] = "10,20,30,40,50,60";
  int trees_ = 100;
  float difference_ = 0.02f;
  PlanOptions runOptions_;
  std::thread worker_;
  std::atomic<bool> running_{false}, cancelRequested_{false};
  std::atomic<int64_t> treesDone_{0}, treesTotal_{0};
  mutable std::mutex mutex_;  // guards the members below
  std::vector<PlanCellResult> results_;
  std::map<std::string, PlanCellResult> cache_;  // io::planCellKey -> result
  std::string message_;
};

}  // namespace ta::app
