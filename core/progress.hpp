#pragma once
// Progress and cancellation shared between a worker and whoever watches it (CLI bar, GUI).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>

namespace ta {

// Wall seconds since `start` on the steady clock: how long a piece of work has taken.
inline double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Progress {
  // Workers write `done` and read `cancelRequested` all the time: on cache lines of their own.
  alignas(64) std::atomic<int64_t> done{0};
  std::atomic<int64_t> total{0};
  alignas(64) std::atomic<bool> cancelRequested{false};
  // The work in stages (e.g. pooled CV, per-participant CV, gestures, evaluation): a stage's
  // trees are not worth the same time as another's, so a watcher shows the stage it is in.
  // `stageName` points to a string literal; stages count from 1 (0: not started).
  std::atomic<const char*> stageName{""};
  std::atomic<int> stage{0}, stages{0};
  std::atomic<int64_t> stageDone{0}, stageTotal{0};

  void beginStage(int index, int count, const char* name, int64_t trees) {
    stageDone.store(0, std::memory_order_relaxed);
    stageTotal.store(trees, std::memory_order_relaxed);
    stageName.store(name, std::memory_order_relaxed);
    stages.store(count, std::memory_order_relaxed);
    stage.store(index, std::memory_order_relaxed);
  }
  // (stage - 1 + the stage's own fraction) / stages; the tree fraction without stages.
  double stagedFraction() const {
    const int n = stages.load(std::memory_order_relaxed);
    if (n <= 0) return fraction();
    const int64_t t = stageTotal.load(std::memory_order_relaxed);
    const double inStage =
        t > 0 ? double(stageDone.load(std::memory_order_relaxed)) / double(t) : 0.0;
    const int k = stage.load(std::memory_order_relaxed);
    return (std::max(0, k - 1) + std::min(1.0, inStage)) / double(n);
  }

  // A part of a larger job (a stage of it, or a run inside one): what it does also counts into
  // `parent`'s done and its stage's done, and a cancel of the parent cancels it, while its total
  // stays its own (the parent's total counted the part).
  Progress* parent = nullptr;

  void addTotal(int64_t n) { total.fetch_add(n, std::memory_order_relaxed); }
  void advance(int64_t n = 1) {
    done.fetch_add(n, std::memory_order_relaxed);
    if (parent) {
      parent->stageDone.fetch_add(n, std::memory_order_relaxed);
      parent->advance(n);
    }
  }
  bool cancelled() const {
    return cancelRequested.load(std::memory_order_relaxed) || (parent && parent->cancelled());
  }
  double fraction() const {
    const int64_t t = total.load(std::memory_order_relaxed);
    return t > 0 ? double(done.load(std::memory_order_relaxed)) / double(t) : 0.0;
  }
};

}  // namespace ta
