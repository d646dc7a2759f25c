#pragma once
// The JSON lines of the prompt channel (docs/recording.md#prompts): what the recorder announces
// and what a participant's program answers. Shared by the recorder and the virtual participant.
#include <optional>
#include <string>
#include <vector>

#include "core/recording/protocol_runner.hpp"

namespace ta::app {

struct PromptContext {
  std::string participant;
  std::string session;  // changes each time the recorder starts (a resumed run is a new session)
  int attempt = 1;      // a Perform prompt repeated because no touch came
};

// The prompt's line: {"type": "instructions" | "survey" | "perform" | "done", ...}.
std::string promptLine(const Protocol& protocol, const Prompt& prompt, const PromptContext& ctx);
// {"type": "rest", "seconds": S, ...}: after each performance.
std::string restLine(const PromptContext& ctx, int step, double seconds);

// An answer on the channel: {"type": "answer", "session", "step", "ratings": {NAME: r} | [r...]}
// or {"type": "ack", "session", "step"}.
struct PromptAnswer {
  enum class Kind { Answer, Ack };
  Kind kind = Kind::Ack;
  std::string session;
  int step = -1;
  std::vector<int> ratings;  // in protocol.gestures order (Answer)
};
// Parses an answer for `protocol`; nullopt (with `error` set) when it is not one.
std::optional<PromptAnswer> parseAnswer(const std::string& line, const Protocol& protocol,
                                        std::string& error);
std::string answerLine(const PromptContext& ctx, int step, const Protocol& protocol,
                       const std::vector<int>& ratings);

// A prompt as the participant's side reads it.
struct ReceivedPrompt {
  std::string type;  // instructions, survey, perform, rest, done
  std::string participant, session;
  int step = -1, attempt = 1, repetition = 1;
  std::string emotionCode, gesture;  // gesture "" = free touch
  double seconds = 0;
};
std::optional<ReceivedPrompt> parsePrompt(const std::string& line);

}  // namespace ta::app
