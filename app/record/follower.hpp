#pragma once
// The virtual robot playing the participant of a recording (`touchaffect stream --follow-prompts`):
// listens on the prompt channel, answers each survey from the study's survey ratings, performs
// each prompted emotion and gesture with the study's touches (core/recording/virtual_participant),
// rests between them, and stops when the recorder says the protocol is done.
#include <atomic>
#include <cstdint>
#include <string>

#include "core/study.hpp"

namespace ta::app {

struct FollowOptions {
  std::string prompts;       // udp://HOST:PORT to listen on
  std::string to;            // frame output address (io/stream_transport)
  double speed = 1.0;        // > 0: 1 = real time
  double leadSeconds = 1.0;  // rest before each performance
  std::string sentLog;       // if set: every frame sent, binary-encoded, written here at the end
  uint64_t seed = 1;
  bool quiet = false;
};

struct FollowResult {
  uint64_t frames = 0;
  int performances = 0;
  int surveys = 0;
  bool done = false;  // the recorder said the protocol is over
};

FollowResult followPrompts(const Study& study, const FollowOptions& options,
                           std::atomic<bool>& stop);

}  // namespace ta::app
