#pragma once
// What every view reads (an immutable snapshot plus UI state) and the one way it changes
// anything: pushing a Command. The main loop applies commands between frames, so no view ever
// mutates shared state while another view is drawing from it.
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include "core/evaluation/ablation.hpp"
#include "core/evaluation/analysis.hpp"
#include "core/study.hpp"

namespace ta::views {

class HeatmapRenderer;

// Commands a view (or a test, or the CLI) can ask the app to perform.
struct RetrainCommand {
  AnalysisOptions options;
};
struct CancelTrainingCommand {};
struct SetAlphaCommand {
  double alpha = 1;
};
struct SelectTrialCommand {
  int trial = 0;
};
struct SetTimeCommand {
  double seconds = 0;
};
struct SetPlayingCommand {
  bool playing = false;
};
struct SetSpeedCommand {
  float speed = 1;
};
struct QuitCommand {};
// The loss the sidebar's decision and the Loss tab's table use (one selection for both).
struct SelectLossCommand {
  std::string key;
};
// Writes every figure the analysis has (SVG and CSV at column width) into the figures folder.
struct SaveFiguresCommand {};
// Shows one participant: their trials in the FSR map's browser, their share of the results in the
// confusion, loss and fusion views; -1 = everyone.
struct SetParticipantCommand {
  int participant = -1;
};
// Brings a tab of the interactive layout to the front: a view name (fsr_map, confusion, losses,
// fusion, live) or "all" for the "All views" tab.
struct SelectTabCommand {
  std::string tab;
};
// Retrains the analysis on screen without a feature group (ablationGroups' key), in the
// background; the Features view shows the accuracy change beside the full model.
struct AblateCommand {
  std::string key;
  bool gestures = false;  // the gesture recogniser instead of the affect one
};
struct CancelAblationCommand {};
// Shows these study trials alone in the FSR map's browser (a confused pair's, picked in the
// Features view), under `name`, and brings the FSR map to the front with the first of them; an
// empty list shows every trial again.
struct ShowTrialsCommand {
  std::string name;
  std::vector<int> trials;
};
using Command =
    std::variant<RetrainCommand, CancelTrainingCommand, SetAlphaCommand, SelectTrialCommand,
                 SetTimeCommand, SetPlayingCommand, SetSpeedCommand, QuitCommand, SelectTabCommand,
                 SelectLossCommand, SetParticipantCommand, SaveFiguresCommand, AblateCommand,
                 CancelAblationCommand, ShowTrialsCommand>;

// Thread-safe: a test thread may push while the UI thread drains.
class CommandQueue {
 public:
  void push(Command command) {
    std::function<void()> wake;
    {
      std::lock_guard lock(mutex_);
      queue_.push_back(std::move(command));
      wake = onPush_;
    }
    if (wake) wake();
  }
  std::vector<Command> drain() {
    std::lock_guard lock(mutex_);
    std::vector<Command> out(std::make_move_iterator(queue_.begin()),
                             std::make_move_iterator(queue_.end()));
    queue_.clear();
    return out;
  }
  // Called after every push (the windowed app wakes its event loop here).
  void setOnPush(std::function<void()> f) {
    std::lock_guard lock(mutex_);
    onPush_ = std::move(f);
  }

 private:
  std::mutex mutex_;
  std::deque<Command> queue_;
  std::function<void()> onPush_;
};

// The trainer's state as the UI last saw it (copied once per frame).
struct TrainingStatus {
  bool running = false;
  double fraction = 0;  // 0..1, by stage (a stage's trees differ in cost from another's)
  int64_t treesDone = 0, treesTotal = 0;
  std::string stage;  // the running stage ("affect, pooled CV", ..., "evaluation")
  int stageIndex = 0, stageCount = 0;
  int64_t stageTreesDone = 0, stageTreesTotal = 0;
  bool cancelled = false;  // the last run was cancelled (its bar stops where it was)
  double cancelledAt = 0;  // the fraction it had reached
  double elapsedSeconds = 0;
  std::string message;  // last outcome: "cancelled", an error, or "" after success
  bool failed = false;
  int generation = 0;      // number of analyses published so far
  double lastSeconds = 0;  // wall time of the last published analysis
};

// The background ablations as the UI last saw them (app/gui/ablation_runner).
struct AblationStatus {
  bool running = false;
  std::string runningTitle;  // the group being left out
  double fraction = 0;
  std::string message;                  // "cancelled", an error, or ""
  std::shared_ptr<const Analysis> of;   // the analysis the results compare with
  std::vector<AblationResult> results;  // finished, oldest first
};

struct PlaybackState {
  int trial = 0;    // study trial index
  double time = 0;  // seconds into the trial
  bool playing = false;
  float speed = 1;
};

struct UiState {
  PlaybackState playback;
  double alpha = 0.7;          // fusion weight of the direct affect recogniser
  int participant = -1;        // the participant chosen (SetParticipantCommand; -1: everyone)
  float figureScale = 1;       // layout scale of saved figures (504 px x scale at 3.5 in)
  AnalysisOptions options;     // what the current (or running) analysis was asked for
  std::string lossKey = "LD";  // the selected loss (sidebar and Loss tab), SelectLossCommand
  std::vector<int> trialSet;   // ShowTrialsCommand's trials, ascending (empty: no such set)
  std::string trialSetName;
};

struct ViewContext {
  std::shared_ptr<const Study> study;        // null when loading failed
  std::string studyError;                    // why there is no study
  std::shared_ptr<const Analysis> analysis;  // null until the first training finishes
  // Non-empty: `analysis` is this participant's share of the results on screen (the participant
  // chosen in the Features view, core/evaluation/participant_share.hpp). The confusion, loss and
  // fusion views draw it with a banner saying so.
  std::string participantShown;
  TrainingStatus training;
  AblationStatus ablation;
  const UiState* ui = nullptr;
  CommandQueue* commands = nullptr;
  HeatmapRenderer* heatmap = nullptr;  // GL resources of the FSR map (UI thread only)
  float scale = 1;                     // UI scale (fonts, line widths)
  bool screenshot = false;             // headless capture: no hover tooltips
  // The analysis on screen is the quick first one (fewer trees); the requested one follows.
  bool preview = false;
  // Settings in the sidebar differ from those of the results on screen (until a Retrain).
  bool stale = false;
};

}  // namespace ta::views
