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
#include <string>
#include <vector>

#include "core/live/segmenter.hpp"
#include "core/recording/protocol_runner.hpp"

namespace ta::app {

struct RecordOptions {
  std::string protocolPath;  // empty: the study's own protocol, or the paper's for a new study
  std::string participant;
  std::string input;   // frame input address (io/stream_transport)
  std::string output;  // the study file
  bool resume = false;
  bool autoAdvance = false;   // --auto: no keyboard; prompts advance by themselves
  std::string prompts;        // udp://HOST:PORT, or empty
  double stallSeconds = 1.0;  // no frames this long: the input has stopped
  SegmenterOptions segmenter;
  bool quiet = false;
};

// What the researcher's side sees (the Record tab, the terminal).
struct RecordStatus {
  std::string prompt;  // human text of the current prompt
  int trialsRecorded = 0;
  int trialsThisEmotion = 0;
  bool inputOk = true;
  std::string lastEvent;
};

struct RecordResult {
  int trialsRecorded = 0;  // this run
  int trialsInStudy = 0;
  bool protocolDone = false;
  std::vector<std::string> events;  // this run's events (also in the study)
};

// Runs until the protocol is done or `stop` is set. Throws InputError (bad protocol, study or
// participant) and std::runtime_error (input or study cannot be opened).
RecordResult runRecording(const RecordOptions& options, std::atomic<bool>& stop,
                          const std::function<void(const RecordStatus&)>& onStatus = {});

}  // namespace ta::app
