#pragma once
// A progress bar on stderr for long commands: redrawn in place when stderr is a terminal, a few
// plain lines (0/25/50/75/100%) otherwise, so logs stay short.
#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include "core/progress.hpp"

namespace ta::app {

class ProgressBar {
 public:
  ProgressBar(const Progress& progress, std::string label, bool enabled = true);
  ~ProgressBar();  // stops and draws the final state
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void finish();  // idempotent

 private:
  void run();
  void draw(bool final);

  const Progress& progress_;
  std::string label_;
  bool tty_ = false;
  bool enabled_ = true;
  int lastQuarter_ = -1;
  std::chrono::steady_clock::time_point start_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace ta::app
