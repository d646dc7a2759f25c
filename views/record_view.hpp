#pragma once
// The recording's two screens (docs/recording.md#gui), drawn from an immutable RecordSnapshot that
// the recording loop (app/record/recorder) publishes:
//  - the participant's: one big, calm prompt at a time (instructions, the emotion and the gesture
//    to perform with a countdown, rest, thank you); the survey one gesture at a time, answered with
//    the mouse or the keys 1..5;
//  - the researcher's: the live FSR map of the incoming frames, the input's health, the trial list,
//    the log, and pause / redo / discard; a selected trial's trace to trim it, the map showing the
//    frame under the mouse or at the trim slider being dragged.
// The views change nothing: what the user does comes back as RecordActions.
#include <imgui.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/recording/protocol_runner.hpp"
#include "core/study.hpp"
#include "io/study_journal.hpp"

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
    int64_t frames = 0;          // kept (the trimmed range)
    int64_t recordedFrames = 0;  // as recorded
    int64_t first = 0;           // first kept frame
    std::string note;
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
  // The trial selected in the researcher's list: its summed pressure per recorded frame (for
  // trimming it), and its recorded frames, which the map shows while the trim range is scrubbed.
  std::string selectedTrial;
  std::vector<float> selectedTrace;
  std::shared_ptr<const SignalMatrix> selectedFrames;
};

// A trim or a note for a recorded trial (the recorder applies it through the study's journal).
struct TrialEditAction {
  std::string trial;
  io::TrialEdit edit;  // as the recorded study's journal stores it
};

struct RecordActions {
  std::optional<std::vector<int>> surveyAnswer;  // every gesture rated
  bool acknowledge = false;
  std::optional<bool> pause;
  bool redoLast = false;
  std::string discard;                // a trial id
  std::optional<std::string> select;  // the trial now selected in the list
  std::optional<TrialEditAction> edit;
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
  void drawTrialEditor(const RecordSnapshot& s, float scale, RecordActions& act);
  int selected_ = -1;    // row of the trial list
  std::string editing_;  // the trial the editor's fields below belong to
  int64_t first_ = 0, last_ = 0;
  char note_[256] = "";
  // The selected trial's frame under the trace or the trim slider being dragged (-1: none); the
  // map shows it instead of the incoming frames on the next frame.
  int64_t previewFrame_ = -1;
};

}  // namespace ta::views
