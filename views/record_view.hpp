#pragma once
// The recording's two screens (docs/recording.md#gui), drawn from an immutable RecordSnapshot that
// the recording loop (app/record/recorder) publishes:
//  - the participant's: one big, calm prompt at a time (instructions, the emotion and the gesture
//    to perform with a countdown, rest, thank you); the survey one gesture at a time, answered with
//    the mouse or the keys 1..5;
//  - the researcher's: the live FSR map of the incoming frames, the input's health, the trial list,
//    the log, and pause / redo / discard.
// The views change nothing: what the user does comes back as RecordActions.
#include <imgui.h>

#include <optional>
#include <string>
#include <vector>

#include "core/recording/protocol_runner.hpp"
#include "core/study.hpp"

namespace ta::views {

struct RecordSnapshot {
  Prompt prompt;
  std::string promptText;  // e.g. "perform pleased STROKE"
  std::string instructions, emotionName, scenario, gestureName, gestureDescription;
  std::vector<std::string> surveyGestures;
  int scaleMin = 1, scaleMax = 5;
  std::string scaleLow, scaleHigh;
  double performSeconds = 0;  // the countdown's length, and how much of it has passed
  double performElapsed = 0;
  bool resting = false;
  double restLeft = 0;
  bool touching = false;
  bool paused = false;
  bool done = false;
  std::vector<float> pressure, accel;  // the last frame
  SensorLayout layout;
  double sampleRate = 50;
  struct TrialRow {
    std::string id, emotion, gesture;
    int64_t frames = 0;
  };
  std::vector<TrialRow> trials;     // this participant's, in the study
  std::vector<std::string> events;  // the recorder's latest lines (prompts, commits, problems)
  int trialsRecorded = 0;
  int emotionOrdinal = 0, emotions = 0;
  bool inputOk = true;
  std::string input;
  // Trials started and ended by a key (a foot switch) rather than the segmenter: whether one is
  // open, and the key's name (set by the GUI).
  bool keyBoundaries = false;
  bool keyTrialOpen = false;
  std::string keyName = "Space";
};

struct RecordActions {
  std::optional<std::vector<int>> surveyAnswer;  // every gesture rated
  bool acknowledge = false;
  std::optional<bool> pause;
  bool redoLast = false;
  std::string discard;  // a trial id
};

class ParticipantScreen {
 public:
  // Fills the current window's remaining area.
  RecordActions draw(const RecordSnapshot& s, float scale);

 private:
  RecordActions drawSurvey(const RecordSnapshot& s, float scale, ImVec2 p0, ImVec2 avail);
  int surveyStep_ = -1;       // the prompt step the ratings below belong to
  std::vector<int> ratings_;  // so far, one per surveyed gesture
};

class ResearcherView {
 public:
  RecordActions draw(const RecordSnapshot& s, float scale);

 private:
  int selected_ = -1;  // row of the trial list
};

}  // namespace ta::views
