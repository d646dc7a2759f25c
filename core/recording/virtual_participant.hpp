#pragma once
// The virtual participant: plays a recording protocol's prompts with a study's trials (the
// simulated study by default). A survey is answered with the study's survey ratings of the matching
// participant; a prompted emotion and gesture is performed with one of that participant's trials of
// it (another participant's when they have none). Between performances the robot rests (FSR noise),
// so the stream, like a real robot's, never stops. Frames are numbered and timed continuously.
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "core/live/stream_protocol.hpp"
#include "core/recording/protocol.hpp"
#include "core/study.hpp"

namespace ta {

class VirtualParticipant {
 public:
  VirtualParticipant(const Study& study, uint64_t seed = 1, double restNoise = 2.0);

  // The study's participant who plays `participantId`: the one of that id, else one chosen by
  // the id's hash.
  int participantFor(const std::string& participantId) const;
  // Ratings for protocol.gestures (by name in the study's survey; the middle of the scale when the
  // study did not rate a gesture), clamped to the protocol's scale.
  std::vector<int> answerSurvey(const Protocol& protocol, const std::string& participantId,
                                const std::string& emotionCode) const;
  // The trial that performs a prompt (-1 when the study has no trial of the gesture at all; a
  // free touch takes any trial of the emotion). `repetition` picks among several.
  int trialFor(const std::string& participantId, const std::string& emotionCode,
               const std::string& gesture, int repetition) const;

  // Queues a performance: `leadSeconds` of rest, then the trial's samples.
  void perform(int trial, double leadSeconds);
  bool performing() const { return !queue_.empty(); }
  // Stops the performance in progress (the recorder restarted: the prompt will come again).
  void cancel() { queue_.clear(); }
  // The next frame: the queued performance's, or rest.
  void next(Frame& frame);
  double sampleRate() const { return rate_; }
  uint32_t framesSent() const { return sequence_; }

 private:
  struct Step {
    int trial = -1;  // -1: a rest frame
    int64_t sample = 0;
  };
  const Study& study_;
  double rate_ = 50;
  double restNoise_;
  uint64_t rng_;
  std::deque<Step> queue_;
  uint32_t sequence_ = 0;
  std::vector<float> restAccel_ = {0, 0, 1};
};

}  // namespace ta
