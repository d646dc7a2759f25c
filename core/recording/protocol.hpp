#pragma once
// A study protocol (docs/recording.md): what the participant is asked, in which order, and what is
// recorded. The paper's protocol is the default (io/protocol_file: paperProtocol()): emotions in a
// random order; for each, a survey of how likely the participant is to perform each gesture
// (1..5); then every gesture rated at or above the threshold, performed while imagining that
// emotion. Plain data: parsing and validation of the file live in io/protocol_file.
#include <cstdint>
#include <string>
#include <vector>

#include "core/study.hpp"

namespace ta {

struct ProtocolEmotion {
  std::string name;      // e.g. "distressed"
  std::string code;      // e.g. "e1" (unique; the study's emotion code)
  std::string scenario;  // optional text shown with the emotion
  int valence = 0;       // affect-grid coordinates, when known (-1, 0, +1)
  int arousal = 0;
};

struct ProtocolGesture {
  std::string name;         // e.g. "STROKE" (unique, case-insensitive)
  std::string description;  // optional text shown with the gesture
  bool performed = true;    // false: surveyed only (the paper surveyed 30, recorded 26)
};

// Which gestures a participant performs for an emotion.
enum class PerformRule {
  Threshold,  // every performed gesture rated >= threshold in the survey
  List,       // the fixed list `performList` (a survey is optional)
  FreeTouch,  // one unlabelled touch of the participant's choice per repetition
};

struct ProtocolSensors {
  std::string layout =
      "haptic-creature";           // "haptic-creature" (the simulated body), "grid", "channels"
  int channels = 56;               // pressure channels
  int gridRows = 0, gridCols = 0;  // for "grid"
  bool accelerometer = true;
  double sampleRate = 50;    // Hz
  float fullScale = 1023.f;  // largest pressure reading
};

struct Protocol {
  std::string name = "protocol";
  std::string instructions;  // shown once before the first emotion
  std::vector<ProtocolEmotion> emotions;
  std::vector<ProtocolGesture> gestures;
  int scaleMin = 1, scaleMax = 5;  // survey scale
  std::string scaleLowLabel = "very unlikely", scaleHighLabel = "very likely";
  bool survey = true;  // ask the survey (required by Threshold)
  PerformRule rule = PerformRule::Threshold;
  int threshold = 4;                     // Threshold: lowest rating that is performed
  std::vector<std::string> performList;  // List: gesture names
  int repetitions = 1;                   // of each performed gesture
  double trialSeconds = 10;              // time given for one performance (the countdown)
  double restSeconds = 5;                // rest after each performance
  bool shuffleEmotions = true;           // seeded per participant
  bool shuffleGestures = true;           // seeded per participant and emotion
  uint64_t seed = 1;
  ProtocolSensors sensors;

  std::vector<std::string> performedGestures() const;   // the study's gesture vocabulary
  std::vector<std::string> surveyGestureNames() const;  // every gesture, in file order
  int performedIndex(
      const std::string& gestureName) const;  // -1 if not performed (case-insensitive)
};

// Gesture names compare without regard to case ("Stroke" is STROKE).
bool sameGestureName(const std::string& a, const std::string& b);

// The study a recording starts from: layout and rate from `sensors`, the emotion and gesture
// vocabularies, no participants or trials, an empty survey over the protocol's gestures.
// The layout comes from io/protocol_file (layoutFor), which knows the body of the simulator.
Study emptyStudyFor(const Protocol& protocol, const SensorLayout& layout);

// The seed of a participant's randomisation: the protocol seed and the participant id (FNV-1a),
// so each participant's order is fixed by the file and the id alone (resumable, reproducible).
uint64_t participantSeed(const Protocol& protocol, const std::string& participantId);

}  // namespace ta
