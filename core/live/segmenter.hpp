#pragma once
// Touch onset/offset from a live stream of frames, by activity with hysteresis (docs/live.md).
// Activity of a frame = max(pressure activity / pressureThreshold, accel activity /
// accelThreshold):
//  - pressure activity: the largest channel reading above that channel's idle baseline;
//  - accel activity: |a - a low-passed| in g, i.e. motion; a robot left resting in a new pose
//  (after
//    LIFT, or a stream starting tilted) is quiet again after about accelBaselineSeconds.
// The pressure baseline adapts only while idle (and follows any reading below it at once), so
// sensor offsets and drift do not count as touch.
// A touch starts when activity stays >= onLevel for onsetSeconds (the touch then dates back to the
// first frame of that run) and ends once activity has stayed < offLevel for offsetSeconds (the
// touch ends at the last frame that was >= offLevel), so the pauses inside PAT or TAP do not split
// it.
#include <cstdint>
#include <vector>

namespace ta {

struct SegmenterOptions {
  double pressureThreshold = 30;      // readings above baseline that count as activity 1
  double accelThreshold = 0.08;       // g away from the rest pose that counts as activity 1
  double onLevel = 1.0;               // activity to start a touch
  double offLevel = 0.5;              // activity below which the touch is quiet (hysteresis)
  double onsetSeconds = 0.04;         // activity must last this long to be a touch (debounce)
  double offsetSeconds = 1.5;         // quiet this long ends the touch (pauses in PAT, STROKE)
  double baselineSeconds = 2.0;       // idle pressure baseline time constant
  double accelBaselineSeconds = 0.5;  // accelerometer low-pass time constant (always adapting)
};

struct SegmenterEvent {
  enum Kind { None, Onset, Offset };
  Kind kind = None;
  int64_t startFrame = -1;  // Onset/Offset: index (0-based count of frames pushed) of the first
  int64_t endFrame = -1;    // Offset: index of the last active frame of the touch (inclusive)
};

class Segmenter {
 public:
  explicit Segmenter(SegmenterOptions options = {}) : options_(options) {}

  // One frame at `timeSeconds` (non-decreasing). Returns the event this frame completes, if any.
  SegmenterEvent push(const float* pressure, int pressureCount, const float* accel, int accelCount,
                      double timeSeconds);

  // The stream ended: an open touch ends at its last active frame (the Offset event it would
  // have got had quiet frames followed); a pending run is dropped. Returns None when idle.
  SegmenterEvent finish();

  bool touching() const { return state_ == State::Touch; }
  double activity() const { return activity_; }  // of the last frame
  int64_t frames() const { return frames_; }
  int64_t touchStart() const { return touching() ? start_ : -1; }
  void reset();

  const SegmenterOptions& options() const { return options_; }

 private:
  enum class State { Idle, Pending, Touch };
  double measure(const float* pressure, int pressureCount, const float* accel, int accelCount);
  void adaptBaseline(const float* pressure, int pressureCount, double dt);
  void adaptAccel(const float* accel, int accelCount, double dt);

  SegmenterOptions options_;
  State state_ = State::Idle;
  std::vector<float> pressureBaseline_;
  float accelBaseline_[3] = {0, 0, 0};
  bool haveBaseline_ = false;
  double activity_ = 0;
  int64_t frames_ = 0;
  int64_t start_ = -1;  // first frame of the pending run / touch
  double startTime_ = 0;
  int64_t lastActive_ = -1;  // last frame with activity >= offLevel
  double lastActiveTime_ = 0;
  double lastTime_ = 0;
};

}  // namespace ta
