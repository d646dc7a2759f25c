#pragma once
// A small persistent thread pool for data-parallel loops. Work items are claimed dynamically,
// but each item writes only its own output slot, so results never depend on the thread count.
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
  // threads <= 0: hardware concurrency. The calling thread works too, so `threads` - 1
  // workers are started.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threadCount() const { return int(workers_.size()) + 1; }

  // Calls fn(item, worker) for item in [0, count), worker in [0, threadCount()).
  // Blocks until all are done; rethrows the first exception (remaining items are skipped).
  void parallelFor(int64_t count, const std::function<void(int64_t item, int worker)>& fn);

  static int resolveThreads(int threads);

 private:
  void workerLoop(int worker);
  void runItems(int worker);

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
};

}  // namespace ta
