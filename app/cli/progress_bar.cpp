#include "app/cli/progress_bar.hpp"

#include <unistd.h>

#include <cstdio>

#include "core/progress.hpp"

namespace ta::app {

ProgressBar::ProgressBar(const Progress& progress, std::string label, bool enabled)
    : progress_(progress),
      label_(std::move(label)),
      tty_(isatty(STDERR_FILENO) == 1),
      enabled_(enabled),
      start_(std::chrono::steady_clock::now()) {
  if (enabled_) thread_ = std::thread([this] { run(); });
}

ProgressBar::~ProgressBar() {
  finish();
}

void ProgressBar::finish() {
  if (!enabled_ || stop_.exchange(true)) return;
  if (thread_.joinable()) thread_.join();
  draw(true);
}

void ProgressBar::run() {
  while (!stop_.load()) {
    draw(false);
    for (int i = 0; i < 10 && !stop_.load(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void ProgressBar::draw(bool final) {
  const double fraction = progress_.fraction();
  const double seconds = secondsSince(start_);
  if (tty_) {
    constexpr int width = 30;
    const int filled = int(fraction * width + 0.5);
    std::string bar(size_t(filled), '#');
    bar.append(size_t(width - filled), '.');
    std::fprintf(stderr, "\r%s [%s] %3d%%  %.1f s%s", label_.c_str(), bar.c_str(),
                 int(fraction * 100 + 0.5), seconds, final ? "\n" : "");
    std::fflush(stderr);
    return;
  }
  const int quarter = int(fraction * 4 + 1e-9);
  if (quarter > lastQuarter_ && (quarter < 4 || final)) {
    lastQuarter_ = quarter;
    std::fprintf(stderr, "%s: %d%% (%.1f s)\n", label_.c_str(), quarter * 25, seconds);
  }
}

}  // namespace ta::app
