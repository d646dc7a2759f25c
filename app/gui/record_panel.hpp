#pragma once
// The GUI's Record tab (docs/recording.md#gui): a form (protocol, participant, input, study file,
// prompt channel), then the recording on a worker thread (app/record/recorder) with the
// researcher's side (views::ResearcherView) beside the participant's screen
// (views::ParticipantScreen), or the participant's screen alone filling the window. UI thread
// only; the worker publishes immutable snapshots.
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "app/record/recorder.hpp"
#include "views/record_view.hpp"

namespace ta::app {

class RecordPanel {
 public:
  RecordPanel() = default;
  ~RecordPanel();
  RecordPanel(const RecordPanel&) = delete;
  RecordPanel& operator=(const RecordPanel&) = delete;

  void draw(float scale);
  // Starts recording (the form's Start button); throws nothing: errors show in the tab.
  void start(const RecordOptions& options);
  void stop();
  // Starts recording `seconds` from now (at the first frame drawn after that).
  void scheduleStart(const RecordOptions& options, double seconds);
  bool running() const { return running_.load(); }
  // Shows this snapshot instead of a recording's (screenshots of a captured moment).
  void show(std::shared_ptr<const views::RecordSnapshot> snapshot, bool participantOnly);
  RecordControl& control() { return control_; }
  // The recording's latest snapshot (null before the first).
  std::shared_ptr<const views::RecordSnapshot> latest() const;

  // The keys that may start and end a trial (--boundaries key), by name: a foot switch or a
  // presenter remote is set to send one of them.
  static const std::vector<std::pair<const char*, int>>& boundaryKeys();

 private:
  void drawForm(float scale);
  void apply(const views::RecordActions& actions);
  void pollBoundaryKey(const views::RecordSnapshot& s);

  char protocol_[512] = "";
  char participant_[64] = "P01";
  char input_[256] = "serial:///dev/ttyACM0?baud=115200";
  char output_[512] = "study.h5";
  char prompts_[128] = "";
  bool resume_ = false;
  int boundaries_ = 0;   // 0 segmenter, 1 key
  int boundaryKey_ = 0;  // index into boundaryKeys()
  bool participantOnly_ = false;
  std::string message_;

  std::thread worker_;
  std::atomic<bool> stop_{false}, running_{false};
  RecordControl control_;
  mutable std::mutex mutex_;
  std::shared_ptr<const views::RecordSnapshot> snapshot_;
  bool injected_ = false;
  std::optional<RecordOptions> scheduled_;
  std::chrono::steady_clock::time_point scheduledAt_{};
  views::ParticipantScreen participantScreen_;
  views::ResearcherView researcher_;
};

}  // namespace ta::app
