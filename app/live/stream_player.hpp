#pragma once
// The virtual robot on the wire: plays trials of a study as a live frame stream (docs/live.md),
// used by `touchaffect simulate --stream ADDRESS` and `touchaffect stream`.
#include <string>
#include <vector>

#include "core/study.hpp"

namespace ta::app {

struct StreamPlayOptions {
  std::string address;       // udp://HOST:PORT, tcp://HOST:PORT or stdio
  double speed = 1.0;        // 1 = real time, 10 = ten times faster, 0 = as fast as possible
  double restSeconds = 3.0;  // rest between trials (longer than the live offset time)
  std::vector<int> trials;   // trial indices; empty = `count` trials from `first`
  int first = 0;
  int count = 0;         // 0 = all (from `first`)
  bool shuffle = false;  // play the chosen trials in a seeded random order
  uint64_t seed = 1;
  bool quiet = false;  // no per-trial lines on stderr
  bool truth = true;   // frames carry their trial's true labels (docs/live.md, "True labels")
};

struct StreamPlayResult {
  uint64_t frames = 0;
  int trials = 0;
  double seconds = 0;  // wall clock
};

// Blocks until every frame is sent (ends with an EndOfStream frame). Per trial, writes
// "trial N ID emotion gesture" to stderr so a demo shows the ground truth. Throws InputError for a
// bad address or trial range, std::runtime_error when the connection fails.
StreamPlayResult playStudy(const Study& study, const StreamPlayOptions& options);

}  // namespace ta::app
