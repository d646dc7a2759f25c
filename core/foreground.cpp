#include "core/foreground.hpp"

#include <atomic>
#include <condition_variable>
#include <mutex>

namespace ta {
namespace {

std::atomic<int> turns{0};
std::mutex mutex;
std::condition_variable turnEnded;
thread_local bool forForeground = false;

}  // namespace

ForegroundTurn::ForegroundTurn() : previous_(forForeground) {
  turns.fetch_add(1, std::memory_order_acq_rel);
  forForeground = true;
}

ForegroundTurn::~ForegroundTurn() {
  forForeground = previous_;
  if (turns.fetch_sub(1, std::memory_order_acq_rel) == 1) {
    std::lock_guard lock(mutex);  // a parking thread either sees the count or gets the notify
    turnEnded.notify_all();
  }
}

void yieldToForeground() {
  if (turns.load(std::memory_order_acquire) == 0 || forForeground) return;
  std::unique_lock lock(mutex);
  turnEnded.wait_for(lock, kMaxPark, [] { return turns.load(std::memory_order_acquire) == 0; });
}

bool workingForForeground() {
  return forForeground;
}

ForegroundWork::ForegroundWork(bool forForegroundWork) : previous_(forForeground) {
  forForeground = previous_ || forForegroundWork;
}

ForegroundWork::~ForegroundWork() {
  forForeground = previous_;
}

}  // namespace ta
