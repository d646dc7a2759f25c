#pragma once
// The recording session behind `touchaffect record` (docs/recording.md): runs a protocol for one
// participant over a frame input, announces each prompt on the prompt channel, finds each trial
// with the live segmenter, and commits it to the study's journal as it ends (io/study_journal), so
// a killed recorder loses at most the trial in progress and `--resume` continues where it stopped.
// Input problems (a stopped sensor, a dropped device, frames of the wrong width, decoder errors)
// are reported on stderr and logged in the study; recording goes on when frames come back.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/live/segmenter.hpp"
#include "core/recording/protocol_runner.hpp"
#include "core/study.hpp"
#include "views/record_view.hpp"

namespace ta::app {

struct RecordOptions {
  std::string protocolPath;  // empty: the study's own protocol, or the paper's for a new study
  std::string participant;
  std::string input;   // frame input address (io/stream_transport)
  std::string output;  // the study file
  bool resume = false;
  bool autoAdvance = false;  // --auto: no keyboard; prompts advance by themselves
  bool terminal = false;     // the terminal answers too (Enter, typed ratings); not with --auto
  // What starts and ends a trial: the live segmenter (a touch's onset and offset), or a key
  // pressed twice (a foot switch; in the GUI the Record tab's key, on the terminal Enter).
  enum class Boundaries { Segmenter, Key };
  Boundaries boundaries = Boundaries::Segmenter;
  std::string prompts;        // udp://HOST:PORT, or empty
  double stallSeconds = 1.0;  // no frames this long: the input has stopped
  SegmenterOptions segmenter;
  bool quiet = false;
};

// What the participant's screen and the researcher's side show (views/record_view).
using RecordStatus = views::RecordSnapshot;

// What the researcher and the participant do from the GUI, applied by the recording loop.
// Thread-safe: the GUI thread pushes, the recording thread takes.
class RecordControl {
 public:
  void answerSurvey(std::vector<int> ratings);
  void acknowledge();                        // instructions read
  void setPaused(bool paused);               // frames are not recorded while paused
  void redoLast();                           // discard the last trial and prompt it again
  void discard(const std::string& trialId);  // remove a trial; its prompt comes again next
  void boundaryKey();                        // --boundaries key: starts, then ends a trial
  // A trim or a note for a trial of this participant, committed through the study's journal.
  void editTrial(const views::TrialEditAction& edit);
  // The trial the researcher selected: its trace comes with each snapshot.
  void select(const std::string& trialId);
  std::string selected() const;
  struct Pending {
    std::vector<std::vector<int>> answers;
    int acks = 0;
    int paused = -1;  // -1 unchanged
    bool redo = false;
    std::vector<std::string> discards;
    int keys = 0;
    std::vector<views::TrialEditAction> edits;
  };
  Pending take();

 private:
  mutable std::mutex mutex_;
  Pending pending_;
  std::string selected_;
};

struct RecordResult {
  int trialsRecorded = 0;  // this run
  int trialsInStudy = 0;
  bool protocolDone = false;
  std::vector<std::string> events;  // this run's events (also in the study)
};

// Runs until the protocol is done or `stop` is set. Throws InputError (bad protocol, study or
// participant) and std::runtime_error (input or study cannot be opened).
// `control` (optional) carries the GUI's answers and commands.
RecordResult runRecording(const RecordOptions& options, std::atomic<bool>& stop,
                          const std::function<void(const RecordStatus&)>& onStatus = {},
                          RecordControl* control = nullptr);

}  // namespace ta::app
