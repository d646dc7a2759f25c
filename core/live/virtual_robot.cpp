#include "core/live/virtual_robot.hpp"

#include <cmath>
#include <stdexcept>

namespace ta {

namespace {

uint64_t splitmix(uint64_t& s) {
  uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// |N(0,1)| by the sum of 4 uniforms (cheap, bounded, good enough for rest noise).
float halfNormal(uint64_t& s) {
  double u = 0;
  for (int i = 0; i < 4; ++i)
    u += double(splitmix(s) >> 11) * 0x1.0p-53;
  return float(std::abs((u - 2.0) * std::sqrt(3.0)));
}

}  // namespace

VirtualRobot::VirtualRobot(const Study& study, VirtualRobotOptions options)
    : study_(study), options_(std::move(options)), rng_(options_.seed) {
  if (options_.trials.empty())
    for (int i = 0; i < int(study.trials.size()); ++i)
      options_.trials.push_back(i);
  for (int t : options_.trials)
    if (t < 0 || t >= int(study.trials.size()))
      throw std::invalid_argument("VirtualRobot: trial index out of range");
  rate_ = study.nominalSampleRate > 0 ? study.nominalSampleRate
          : study.trials.empty()      ? 50
                                      : study.trials.front().sampleRate;
  restFrames_ = int64_t(std::llround(options_.restSeconds * rate_));
  total_ = restFrames_ * int64_t(options_.trials.size() + 1);
  for (int t : options_.trials)
    total_ += study.trials[size_t(t)].samples();
  // The robot's rest pose before the first trial: that trial's first accel sample.
  if (!options_.trials.empty()) {
    const Trial& t = study.trials[size_t(options_.trials.front())];
    if (t.accel.rows() > 0) restAccel_ = {t.accel(0, 0), t.accel(0, 1), t.accel(0, 2)};
  }
}

bool VirtualRobot::next(Frame& frame) {
  if (ended_) return false;
  frame.flags = sequence_ == 0 ? kFrameFlagRestart : 0;
  frame.sequence = sequence_;
  frame.timestampUs = uint64_t(std::llround(double(sequence_) * 1e6 / rate_));
  const int np = study_.layout.channelCount();
  const bool accel = study_.layout.hasAccelerometer;
  const bool lastRest = position_ >= options_.trials.size();
  const Trial* t = lastRest ? nullptr : &study_.trials[size_t(options_.trials[position_])];
  if (lastRest && offset_ >= restFrames_) {
    if (!options_.endOfStream) return ended_ = true, false;
    frame.type = FrameType::EndOfStream;
    frame.pressure.clear();
    frame.accel.clear();
    frame.truth.reset();
    ended_ = true;
    ++sequence_;
    trial_ = -1;
    return true;
  }
  frame.type = FrameType::Samples;
  frame.truth.reset();
  frame.pressure.resize(size_t(np));
  frame.accel.resize(accel ? 3 : 0);
  if (offset_ < restFrames_) {
    if (trial_ >= 0) {
      // The robot rests where the last trial left it (a pose change is motion, seen at onset).
      const Trial& prev = study_.trials[size_t(trial_)];
      if (prev.accel.rows() > 0)
        for (int i = 0; i < 3; ++i)
          restAccel_[size_t(i)] = prev.accel(prev.accel.rows() - 1, i);
    }
    trial_ = -1;
    sample_ = -1;
    for (float& v : frame.pressure)
      v = options_.restNoise > 0 ? std::round(halfNormal(rng_) * float(options_.restNoise)) : 0.0f;
    for (size_t i = 0; i < frame.accel.size(); ++i)
      frame.accel[i] = restAccel_[i];
  } else {
    trial_ = options_.trials[position_];
    sample_ = offset_ - restFrames_;
    for (int c = 0; c < np; ++c)
      frame.pressure[size_t(c)] = t->pressure(sample_, c);
    for (size_t i = 0; i < frame.accel.size(); ++i)
      frame.accel[i] = t->accel(sample_, Eigen::Index(i));
    if (options_.truth) frame.truth = FrameTruth{trial_, int16_t(t->emotion), int16_t(t->gesture)};
  }
  ++offset_;
  if (t && offset_ >= restFrames_ + t->samples()) {
    ++position_;
    offset_ = 0;
  }
  ++sequence_;
  return true;
}

}  // namespace ta
