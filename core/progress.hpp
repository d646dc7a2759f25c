#pragma once
// Progress and cancellation shared between a worker and whoever watches it (CLI bar, GUI).
#include <atomic>
#include <cstdint>

namespace ta {

struct Progress {
  // Workers write `done` and read `cancelRequested` all the time: on cache lines of their own.
  alignas(64) std::atomic<int64_t> done{0};
  std::atomic<int64_t> total{0};
  alignas(64) std::atomic<bool> cancelRequested{false};

  void addTotal(int64_t n) { total.fetch_add(n, std::memory_order_relaxed); }
  void advance(int64_t n = 1) { done.fetch_add(n, std::memory_order_relaxed); }
  bool cancelled() const { return cancelRequested.load(std::memory_order_relaxed); }
  double fraction() const {
    const int64_t t = total.load(std::memory_order_relaxed);
    return t > 0 ? double(done.load(std::memory_order_relaxed)) / double(t) : 0.0;
  }
};

}  // namespace ta
