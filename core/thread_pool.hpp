#pragma once
// A small persistent thread pool for data-parallel loops. Work items are claimed dynamically,
// but each item writes only its own output slot, so results never depend on the thread count.
// Between two items a thread yields to the foreground (core/foreground.hpp).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace ta {

class ThreadPool {
 public:
  // threads <= 0: hardware concurrency; more than the cores run as many as the cores. The
  // calling thread works too, so at most threadCount() - 1 workers are started, each when a loop
  // first has an item for it: never more threads than a loop has items.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // The most threads a loop uses (the worker indices fn sees are below it).
  int threadCount() const { return threads_; }

  // Calls fn(item, worker) for item in [0, count), worker in [0, threadCount()).
  // Blocks until all are done; rethrows the first exception (remaining items are skipped).
  void parallelFor(int64_t count, const std::function<void(int64_t item, int worker)>& fn);

  // The threads a pool asked for `threads` runs: 1..hardware concurrency.
  static int resolveThreads(int threads);

 private:
  void workerLoop(int worker, uint64_t seen);
  void runItems(int worker);
  void startWorkers(int64_t items);  // under mutex_, before a new generation

  int threads_ = 1;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  uint64_t generation_ = 0;
  bool stop_ = false;
  const std::function<void(int64_t, int)>* job_ = nullptr;
  int64_t count_ = 0;
  std::atomic<int64_t> next_{0};
  int active_ = 0;
  std::exception_ptr error_;
  std::atomic<bool> failed_{false};
  bool forForeground_ = false;  // the loop was started by work for the foreground
};

}  // namespace ta
