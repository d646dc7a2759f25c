#include "app/record/follower.hpp"

#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "app/record/prompt_messages.hpp"
#include "core/error.hpp"
#include "core/recording/virtual_participant.hpp"
#include "io/atomic_file.hpp"
#include "io/prompt_channel.hpp"
#include "io/stream_transport.hpp"

namespace ta::app {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr std::chrono::milliseconds kMaxBurst{20};

// The part of a protocol a survey prompt carries: its gestures and scale.
Protocol surveyProtocol(const json& j) {
  Protocol p;
  for (const json& g : j.at("gestures"))
    p.gestures.push_back({g.at("name").get<std::string>(), "", true});
  p.scaleMin = j.at("scale").at("min").get<int>();
  p.scaleMax = j.at("scale").at("max").get<int>();
  return p;
}

class Follower {
 public:
  Follower(const Study& study, const FollowOptions& o)
      : o_(o), robot_(study, o.seed), study_(study) {}

  FollowResult run(std::atomic<bool>& stop);

 private:
  void handle(const std::string& line);
  void say(const std::string& text) const {
    if (!o_.quiet) std::cerr << "follow: " << text << "\n";
  }

  const FollowOptions& o_;
  VirtualParticipant robot_;
  const Study& study_;
  std::unique_ptr<io::PromptChannel> channel_;
  std::set<std::string> performed_;  // session/step/attempt keys
  std::string session_;
  FollowResult result_;
};

void Follower::handle(const std::string& line) {
  const auto prompt = parsePrompt(line);
  if (!prompt) return;
  const PromptContext ctx{prompt->participant, prompt->session, prompt->attempt};
  if (prompt->session != session_) {  // a recorder (re)started: what it did not see is void
    if (robot_.performing()) say("a new recording session: the touch in progress is dropped");
    robot_.cancel();
    session_ = prompt->session;
  }
  if (prompt->type == "done") {
    result_.done = true;
    say("the protocol is done");
  } else if (prompt->type == "instructions") {
    channel_->send(json{{"type", "ack"}, {"session", ctx.session}, {"step", prompt->step}}.dump());
  } else if (prompt->type == "survey") {
    const Protocol p = surveyProtocol(json::parse(line));
    channel_->send(answerLine(ctx, prompt->step, p,
                              robot_.answerSurvey(p, prompt->participant, prompt->emotionCode)));
    ++result_.surveys;
  } else if (prompt->type == "perform") {
    const std::string key = prompt->session + "/" + std::to_string(prompt->step) + "/" +
                            std::to_string(prompt->attempt);
    if (!performed_.insert(key).second) return;  // prompts are repeated until answered
    const int trial = robot_.trialFor(prompt->participant, prompt->emotionCode, prompt->gesture,
                                      prompt->repetition);
    if (trial < 0) return say("no touch of " + prompt->gesture + " to perform");
    robot_.perform(trial, o_.leadSeconds);
    ++result_.performances;
    say("performing " + prompt->emotionCode + " " +
        (prompt->gesture.empty() ? "free touch" : prompt->gesture) + " with " +
        study_.trials[size_t(trial)].id);
  }
}

FollowResult Follower::run(std::atomic<bool>& stop) {
  if (!(o_.speed > 0)) throw InputError("--speed", "a speed > 0 to follow prompts");
  channel_ = io::PromptChannel::listenOn(io::StreamAddress::parse(o_.prompts));
  auto sender = io::FrameSender::open(io::StreamAddress::parse(o_.to));
  say("listening for prompts on " + o_.prompts + ", frames to " + o_.to);
  std::vector<uint8_t> log;
  auto start = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / (robot_.sampleRate() * o_.speed)));
  Frame frame;
  while (!result_.done && !stop.load()) {
    const auto due = start + period * robot_.framesSent();
    const auto now = Clock::now();
    if (now >= due) {
      // A robot does not queue up the time it could not send (a port that held it back, a
      // sender descheduled): it goes on from now, catching up at most kMaxBurst, so it never
      // floods a datagram socket with a backlog the receiver's buffer cannot hold.
      if (now - due > kMaxBurst) start = now - kMaxBurst - period * robot_.framesSent();
      robot_.next(frame);
      sender->send(frame);
      if (!o_.sentLog.empty()) encodeFrame(frame, log);
      ++result_.frames;
    }
    const auto next = start + period * robot_.framesSent();
    int waitMs = int(std::max<int64_t>(
        0, std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count()));
    std::string line;
    while (channel_->receive(line, waitMs)) {  // every prompt waiting, even when behind
      handle(line);
      waitMs = 0;
    }
  }
  sender->flush();
  if (!o_.sentLog.empty())
    io::writeFileAtomically(
        o_.sentLog, std::string_view(reinterpret_cast<const char*>(log.data()), log.size()));
  say(std::to_string(result_.frames) + " frames sent, " + std::to_string(result_.performances) +
      " performances, " + std::to_string(result_.surveys) + " survey answers");
  return result_;
}

}  // namespace

FollowResult followPrompts(const Study& study, const FollowOptions& options,
                           std::atomic<bool>& stop) {
  Follower f(study, options);
  return f.run(stop);
}

}  // namespace ta::app
