#include "core/live/segmenter.hpp"

#include <algorithm>
#include <cmath>

namespace ta {

void Segmenter::reset() {
  state_ = State::Idle;
  pressureBaseline_.clear();
  haveBaseline_ = false;
  activity_ = 0;
  frames_ = 0;
  start_ = lastActive_ = -1;
  startTime_ = lastActiveTime_ = lastTime_ = 0;
}

double Segmenter::measure(const float* pressure, int pressureCount, const float* accel,
                          int accelCount) {
  if (!haveBaseline_ || int(pressureBaseline_.size()) != pressureCount) {
    // First frame (or a new layout): readings at or below it are rest. Pressure starts from zero
    // rather than the first frame so a stream that begins mid-touch still sees the touch.
    pressureBaseline_.assign(size_t(pressureCount), 0.0f);
    for (int i = 0; i < 3; ++i)
      accelBaseline_[i] = i < accelCount ? accel[i] : 0.0f;
    haveBaseline_ = true;
  }
  double p = 0;
  for (int c = 0; c < pressureCount; ++c) {
    float& b = pressureBaseline_[size_t(c)];
    if (pressure[c] < b) b = pressure[c];  // follow a falling sensor offset at once
    p = std::max(p, double(pressure[c] - b));
  }
  double a2 = 0;
  for (int i = 0; i < std::min(accelCount, 3); ++i) {
    const double d = accel[i] - accelBaseline_[i];
    a2 += d * d;
  }
  const double pa = options_.pressureThreshold > 0 ? p / options_.pressureThreshold : 0;
  const double aa = options_.accelThreshold > 0 ? std::sqrt(a2) / options_.accelThreshold : 0;
  return std::max(pa, aa);
}

void Segmenter::adaptBaseline(const float* pressure, int pressureCount, double dt) {
  const double tau = options_.baselineSeconds;
  const float k = tau > 0 ? float(1.0 - std::exp(-std::max(dt, 0.0) / tau)) : 1.0f;
  for (int c = 0; c < pressureCount; ++c) {
    float& b = pressureBaseline_[size_t(c)];
    b += k * (pressure[c] - b);
  }
}

void Segmenter::adaptAccel(const float* accel, int accelCount, double dt) {
  const double tau = options_.accelBaselineSeconds;
  const float k = tau > 0 ? float(1.0 - std::exp(-std::max(dt, 0.0) / tau)) : 1.0f;
  for (int i = 0; i < std::min(accelCount, 3); ++i)
    accelBaseline_[i] += k * (accel[i] - accelBaseline_[i]);
}

SegmenterEvent Segmenter::push(const float* pressure, int pressureCount, const float* accel,
                               int accelCount, double timeSeconds) {
  const int64_t index = frames_++;
  const double dt = index == 0 ? 0.0 : timeSeconds - lastTime_;
  lastTime_ = timeSeconds;
  activity_ = measure(pressure, pressureCount, accel, accelCount);
  adaptAccel(accel, accelCount, dt);
  const bool on = activity_ >= options_.onLevel;
  const bool awake = activity_ >= options_.offLevel;
  SegmenterEvent event;
  switch (state_) {
    case State::Idle:
      if (on) {
        state_ = State::Pending;
        start_ = index;
        startTime_ = timeSeconds;
      } else {
        adaptBaseline(pressure, pressureCount, dt);
      }
      break;
    case State::Pending:
      if (!awake) {
        state_ = State::Idle;  // a blip: not a touch
        start_ = -1;
        adaptBaseline(pressure, pressureCount, dt);
      }
      break;
    case State::Touch:
      if (awake) {
        lastActive_ = index;
        lastActiveTime_ = timeSeconds;
      } else if (timeSeconds - lastActiveTime_ >= options_.offsetSeconds) {
        event = {SegmenterEvent::Offset, start_, lastActive_};
        state_ = State::Idle;
        start_ = -1;
      }
      break;
  }
  // Onset once the run has lasted onsetSeconds (checked on the frame that completes it, which may
  // be the run's first frame when onsetSeconds is 0).
  if (state_ == State::Pending && timeSeconds - startTime_ >= options_.onsetSeconds) {
    state_ = State::Touch;
    lastActive_ = index;
    lastActiveTime_ = timeSeconds;
    event = {SegmenterEvent::Onset, start_, -1};
  }
  return event;
}

SegmenterEvent Segmenter::finish() {
  SegmenterEvent event;
  if (state_ == State::Touch) event = {SegmenterEvent::Offset, start_, lastActive_};
  state_ = State::Idle;
  start_ = -1;
  return event;
}

}  // namespace ta
