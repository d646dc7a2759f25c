#include "core/thread_pool.hpp"

#include <algorithm>

#include "core/foreground.hpp"

namespace ta {

int ThreadPool::resolveThreads(int threads) {
  const unsigned hw = std::thread::hardware_concurrency();
  const int cores = hw > 0 ? int(hw) : 1;
  return threads > 0 ? std::min(threads, cores) : cores;
}

ThreadPool::ThreadPool(int threads) : threads_(resolveThreads(threads)) {}

void ThreadPool::startWorkers(int64_t items) {
  const int wanted = int(std::min<int64_t>(threads_, items)) - 1;
  // A new worker waits for the generation after this one: the loop being set up.
  for (int w = int(workers_.size()) + 1; w <= wanted; ++w)
    workers_.emplace_back([this, w, seen = generation_] { workerLoop(w, seen); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_)
    t.join();
}

void ThreadPool::runItems(int worker) {
  const ForegroundWork scope(forForeground_);
  for (;;) {
    yieldToForeground();
    if (failed_.load(std::memory_order_relaxed)) return;
    const int64_t item = next_.fetch_add(1, std::memory_order_relaxed);
    if (item >= count_) return;
    try {
      (*job_)(item, worker);
    } catch (...) {
      std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
      failed_.store(true);
    }
  }
}

void ThreadPool::workerLoop(int worker, uint64_t seen) {
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    runItems(worker);
    {
      std::lock_guard lock(mutex_);
      if (--active_ == 0) finished_.notify_all();
    }
  }
}

void ThreadPool::parallelFor(int64_t count, const std::function<void(int64_t, int)>& fn) {
  if (count <= 0) return;
  if (threads_ == 1 || count == 1) {
    for (int64_t i = 0; i < count; ++i) {
      yieldToForeground();
      fn(i, 0);
    }
    return;
  }
  {
    std::lock_guard lock(mutex_);
    startWorkers(count);
    job_ = &fn;
    count_ = count;
    next_.store(0);
    error_ = nullptr;
    failed_.store(false);
    forForeground_ = workingForForeground();
    active_ = int(workers_.size());
    ++generation_;
  }
  wake_.notify_all();
  runItems(0);
  {
    std::unique_lock lock(mutex_);
    finished_.wait(lock, [&] { return active_ == 0; });
    job_ = nullptr;
  }
  if (error_) std::rethrow_exception(error_);
}

}  // namespace ta
