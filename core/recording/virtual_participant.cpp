#include "core/recording/virtual_participant.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/random.hpp"

namespace ta {
namespace {

uint64_t hashOf(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace

VirtualParticipant::VirtualParticipant(const Study& study, uint64_t seed, double restNoise)
    : study_(study), restNoise_(restNoise), rng_(seed) {
  rate_ = study.nominalSampleRate > 0 ? study.nominalSampleRate
          : study.trials.empty()      ? 50
                                      : study.trials.front().sampleRate;
}

int VirtualParticipant::participantFor(const std::string& id) const {
  const int p = study_.participantIndex(id);
  if (p >= 0 || study_.participants.empty()) return p;
  return int(hashOf(id) % study_.participants.size());
}

std::vector<int> VirtualParticipant::answerSurvey(const Protocol& protocol, const std::string& id,
                                                  const std::string& emotionCode) const {
  const int p = participantFor(id);
  const int e = study_.emotionIndex(emotionCode);
  const Survey& s = study_.survey;
  const int middle = (protocol.scaleMin + protocol.scaleMax + 1) / 2;
  std::vector<int> out;
  for (const ProtocolGesture& g : protocol.gestures) {
    int rating = 0;
    if (p >= 0 && e >= 0 && !s.empty() && p < s.participants)
      for (size_t k = 0; k < s.gestures.size(); ++k)
        if (sameGestureName(s.gestures[k], g.name)) rating = s.rating(p, e, int(k));
    out.push_back(rating == 0 ? middle : std::clamp(rating, protocol.scaleMin, protocol.scaleMax));
  }
  return out;
}

int VirtualParticipant::trialFor(const std::string& id, const std::string& emotionCode,
                                 const std::string& gesture, int repetition) const {
  const int p = participantFor(id);
  const int e = study_.emotionIndex(emotionCode);
  const int g = gesture.empty() ? -1 : study_.gestureIndex(gesture);
  // Best first: this participant's trials of the emotion and gesture, anyone's of both, anyone's
  // of the gesture; a free touch: this participant's of the emotion, then anyone's.
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<int> found;
    for (int i = 0; i < int(study_.trials.size()); ++i) {
      const Trial& t = study_.trials[size_t(i)];
      const bool gestureOk = g < 0 ? gesture.empty() : t.gesture == g;
      const bool emotionOk = pass == 2 || t.emotion == e;
      const bool personOk = pass >= 1 || t.participant == p;
      if (gestureOk && emotionOk && personOk) found.push_back(i);
    }
    if (!found.empty()) return found[size_t(std::max(repetition - 1, 0)) % found.size()];
  }
  return -1;
}

void VirtualParticipant::perform(int trial, double leadSeconds) {
  const int64_t lead = int64_t(std::llround(leadSeconds * rate_));
  for (int64_t i = 0; i < lead; ++i)
    queue_.push_back({-1, 0});
  const int64_t n = study_.trials.at(size_t(trial)).samples();
  for (int64_t i = 0; i < n; ++i)
    queue_.push_back({trial, i});
}

void VirtualParticipant::next(Frame& frame) {
  frame.type = FrameType::Samples;
  frame.flags = sequence_ == 0 ? kFrameFlagRestart : 0;
  frame.sequence = sequence_;
  frame.timestampUs = uint64_t(std::llround(double(sequence_) * 1e6 / rate_));
  ++sequence_;
  const int np = study_.layout.channelCount();
  frame.pressure.resize(size_t(np));
  frame.accel.resize(study_.layout.hasAccelerometer ? 3 : 0);
  Step step;
  if (!queue_.empty()) {
    step = queue_.front();
    queue_.pop_front();
  }
  if (step.trial < 0) {
    for (float& v : frame.pressure) {
      double u = 0;  // |N(0,1)| by the sum of 4 uniforms, as the virtual robot's rest
      for (int i = 0; i < 4; ++i)
        u += double(splitmix64(rng_) >> 11) * 0x1.0p-53;
      v = float(std::round(std::abs((u - 2.0) * std::sqrt(3.0)) * restNoise_));
    }
    for (size_t i = 0; i < frame.accel.size(); ++i)
      frame.accel[i] = restAccel_[i];
    return;
  }
  const Trial& t = study_.trials[size_t(step.trial)];
  for (int c = 0; c < np; ++c)
    frame.pressure[size_t(c)] = t.pressure(step.sample, c);
  if (!frame.accel.empty() && t.accel.rows() > step.sample) {
    for (int i = 0; i < 3; ++i)
      frame.accel[size_t(i)] = t.accel(step.sample, i);
    if (step.sample + 1 == t.samples()) restAccel_ = frame.accel;  // rests where it ends
  }
}

}  // namespace ta
