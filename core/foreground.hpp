#pragma once
// The cores for the foreground, a moment at a time. A thread that must not wait for the CPU --
// the window drawing a frame, with a software rasteriser that needs both cores for a few
// milliseconds -- holds a ForegroundTurn while it works. Background work (every ThreadPool loop,
// between two of its items, and a forest between two trees) parks at its next yield point until
// the turn ends. At 4 frames a second of ~7 ms each, training gives up ~3% of its time and the
// frame runs as fast as on an idle machine, whatever the training does.
//
// A yield point never parks a thread that holds a turn, nor a pool's worker running a loop that
// a turn's holder started (it would wait on itself), and it parks at most kMaxPark at a time, so
// a turn held too long slows the training and never stops it.
#include <chrono>

namespace ta {

class ForegroundTurn {
 public:
  ForegroundTurn();
  ~ForegroundTurn();
  ForegroundTurn(const ForegroundTurn&) = delete;
  ForegroundTurn& operator=(const ForegroundTurn&) = delete;

 private:
  bool previous_;
};

inline constexpr std::chrono::milliseconds kMaxPark{100};

// A yield point: returns at once unless a turn is held by another thread.
void yieldToForeground();

// True on a thread that holds a turn or runs work for one (its yield points do not park).
bool workingForForeground();

// Marks the current thread as running work for the foreground while it lives (a pool's worker
// running the items of a loop started by a turn's holder).
class ForegroundWork {
 public:
  explicit ForegroundWork(bool forForeground);
  ~ForegroundWork();
  ForegroundWork(const ForegroundWork&) = delete;
  ForegroundWork& operator=(const ForegroundWork&) = delete;

 private:
  bool previous_;
};

}  // namespace ta
