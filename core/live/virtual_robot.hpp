#pragma once
// The virtual robot: turns trials of a study into the frame stream a real robot would send —
// each trial's samples in order, with rest (no touch) between trials — so live recognition can be
// run, tested and demoed without hardware. Unlike a real robot it knows what it plays: each
// trial's frames carry the trial's true labels, so a receiver can score its decisions.
#include <cstdint>
#include <vector>

#include "core/live/stream_protocol.hpp"
#include "core/study.hpp"

namespace ta {

struct VirtualRobotOptions {
  std::vector<int> trials;   // trial indices to play, in order; empty = every trial
  double restSeconds = 3.0;  // rest before each trial and after the last one (> offsetSeconds)
  double restNoise = 2.0;    // FSR noise at rest (readings, |N(0, s)|), so rest is not silent
  uint64_t seed = 1;         // of the rest noise
  bool endOfStream = true;   // finish with an EndOfStream frame
  bool truth = true;         // a trial's frames carry its true labels (Frame::truth); rest none
};

class VirtualRobot {
 public:
  VirtualRobot(const Study& study, VirtualRobotOptions options = {});

  // The next frame (sequence and timestamp filled in; the first has kFrameFlagRestart).
  // Returns false when the stream is over.
  bool next(Frame& frame);

  // Which trial the last frame belongs to (-1 during rest), and its sample index.
  int currentTrial() const { return trial_; }
  int64_t currentSample() const { return sample_; }
  double sampleRate() const { return rate_; }
  int64_t totalFrames() const { return total_; }
  uint64_t framesSent() const { return sequence_; }
  double timeSeconds() const { return double(sequence_) / rate_; }  // of the next frame

 private:
  const Study& study_;
  VirtualRobotOptions options_;
  double rate_ = 50;
  int64_t restFrames_ = 0;
  int64_t total_ = 0;
  size_t position_ = 0;  // index into options_.trials; == size() after the last trial
  int64_t offset_ = 0;   // frames into the current rest + trial block
  int trial_ = -1;
  int64_t sample_ = -1;
  uint32_t sequence_ = 0;
  uint64_t rng_;
  bool ended_ = false;
  std::vector<float> restAccel_ = {0, 0, 1};
};

}  // namespace ta
