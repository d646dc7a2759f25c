// The foreground's turn (core/foreground.hpp): while the window draws a frame, background loops
// park between items; the turn's own work never waits on itself; a turn held too long slows the
// background and never stops it. Timing margins are wide (tens of milliseconds) so that a loaded
// machine cannot fail them.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "core/foreground.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace {

using Clock = std::chrono::steady_clock;

void spin(std::chrono::microseconds d) {
  const auto end = Clock::now() + d;
  while (Clock::now() < end) {
  }
}

// A background loop of short items, each noting when it started, running until `stop`.
struct BackgroundLoop {
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::vector<Clock::time_point> starts;
  std::thread thread;

  BackgroundLoop() {
    thread = std::thread([this] {
      ThreadPool pool(2);
      while (!stop)
        pool.parallelFor(64, [&](int64_t, int) {
          {
            std::lock_guard lock(mutex);
            starts.push_back(Clock::now());
          }
          spin(std::chrono::microseconds(200));
        });
    });
  }
  ~BackgroundLoop() {
    stop = true;
    thread.join();
  }
  int startedBetween(Clock::time_point a, Clock::time_point b) {
    std::lock_guard lock(mutex);
    return int(std::count_if(starts.begin(), starts.end(),
                             [&](Clock::time_point t) { return t > a && t < b; }));
  }
};

TEST(Foreground, BackgroundLoopsParkWhileATurnIsHeld) {
  BackgroundLoop loop;
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  Clock::time_point begun, ended;
  {
    const ForegroundTurn turn;
    begun = Clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(70));
    ended = Clock::now();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  // Items in flight when the turn began may finish; none starts in the turn's middle.
  EXPECT_EQ(loop.startedBetween(begun + std::chrono::milliseconds(15), ended), 0);
  EXPECT_GT(loop.startedBetween(ended, Clock::now()), 0) << "the loop resumes after the turn";
}

TEST(Foreground, ATurnsOwnLoopsNeverWaitOnThemselves) {
  BackgroundLoop loop;
  const ForegroundTurn turn;
  ThreadPool pool(2);
  std::atomic<int> ran{0};
  const auto start = Clock::now();
  pool.parallelFor(200, [&](int64_t, int) { ++ran; });
  EXPECT_EQ(ran.load(), 200);
  EXPECT_LT(Clock::now() - start, kMaxPark) << "the turn's workers must not park";
}

TEST(Foreground, ATurnHeldTooLongSlowsTheBackgroundButNeverStopsIt) {
  BackgroundLoop loop;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const ForegroundTurn turn;
  const auto begun = Clock::now();
  std::this_thread::sleep_for(kMaxPark * 4);
  EXPECT_GT(loop.startedBetween(begun + kMaxPark / 2, Clock::now()), 0);
}

}  // namespace
}  // namespace ta
