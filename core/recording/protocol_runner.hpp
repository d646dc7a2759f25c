#pragma once
// The protocol as a state machine (no I/O, no clock): what to prompt next, the survey answers and
// trial boundaries it is given, and where to resume from what a study already holds.
// Steps for one participant: Instructions, then for each emotion (seeded order): Survey (unless the
// protocol has none) and one Perform per chosen gesture and repetition (seeded order), then Done.
// Rest between performances is the caller's (Protocol::restSeconds).
#include <cstdint>
#include <string>
#include <vector>

#include "core/recording/protocol.hpp"

namespace ta {

struct Prompt {
  enum class Kind { Instructions, Survey, Perform, Done };
  Kind kind = Kind::Done;
  int step = 0;        // increases by one per prompt of this participant (stable across resumes)
  int emotion = -1;    // index into Protocol::emotions (Survey, Perform)
  int gesture = -1;    // index into Protocol::gestures (Perform; -1 = free touch)
  int repetition = 0;  // 1-based (Perform)
  int emotionOrdinal = 0;  // 1-based position of the emotion in this participant's order
  std::string trialId;     // Perform: the id the trial gets in the study
};

const char* promptKindName(Prompt::Kind kind);  // "instructions", "survey", "perform", "done"

class ProtocolRunner {
 public:
  ProtocolRunner(Protocol protocol, std::string participantId);

  const Prompt& current() const { return current_; }
  bool done() const { return current_.kind == Prompt::Kind::Done; }
  const Protocol& protocol() const { return protocol_; }
  const std::string& participant() const { return participant_; }
  const std::vector<int>& emotionOrder() const { return emotionOrder_; }

  // Instructions read: on to the first emotion.
  void acknowledgeInstructions();
  // Survey of the current emotion: one rating per Protocol::gestures entry, each within the
  // scale. Throws std::invalid_argument when the prompt is not a survey or a rating is out of
  // range.
  void answerSurvey(const std::vector<int>& ratings);
  // The current performance was recorded (or discarded: `recorded` false repeats it).
  void completeTrial(bool recorded = true);

  // Resume: the ratings already answered (ratings[emotion] empty when not answered) and the trial
  // ids already recorded; moves to the first step not done. Call on a fresh runner.
  void restore(const std::vector<std::vector<int>>& surveyAnswers,
               const std::vector<std::string>& recordedTrialIds);

  int performancesDone() const { return performed_; }
  // Performances of the current emotion (known once its survey is answered).
  const std::vector<Prompt>& emotionPerformances() const { return performances_; }

 private:
  void enterEmotion(int ordinal);  // 0-based position in emotionOrder_
  void planPerformances(const std::vector<int>& ratings);
  void nextPerformanceOrEmotion();
  std::string trialIdFor(int emotion, int gesture, int repetition) const;

  Protocol protocol_;
  std::string participant_;
  std::vector<int> emotionOrder_;
  int ordinal_ = -1;  // position in emotionOrder_
  std::vector<Prompt> performances_;
  size_t performance_ = 0;
  int step_ = 0;
  int performed_ = 0;
  Prompt current_;
};

}  // namespace ta
