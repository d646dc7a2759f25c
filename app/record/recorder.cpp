#include "app/record/recorder.hpp"

#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "app/record/input_reader.hpp"
#include "app/record/prompt_messages.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/study_edit.hpp"
#include "io/prompt_channel.hpp"
#include "io/protocol_file.hpp"
#include "io/stream_transport.hpp"
#include "io/study_journal.hpp"

namespace ta::app {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

std::string randomToken() {
  std::random_device rd;
  std::ostringstream o;
  o << std::hex << std::setfill('0') << std::setw(8) << rd() << std::setw(8) << rd();
  return o.str();
}

// Whatever was typed on the terminal (non-blocking), appended to `pending`.
void readTerminal(std::string& pending) {
  pollfd p{0, POLLIN, 0};
  if (::poll(&p, 1, 0) <= 0 || !(p.revents & POLLIN)) return;
  char buffer[4096];
  const ssize_t n = ::read(0, buffer, sizeof buffer);
  if (n > 0) pending.append(buffer, size_t(n));
}

// The first whole line of `pending` (without its end), taken out of it.
bool takeLine(std::string& pending, std::string& line) {
  const size_t end = pending.find('\n');
  if (end == std::string::npos) return false;
  line = pending.substr(0, end);
  pending.erase(0, end + 1);
  while (!line.empty() && line.back() == '\r')
    line.pop_back();
  return true;
}

// Ratings typed as "5 4 3 ..." or "543...": one per gesture.
std::vector<int> parseTypedRatings(const std::string& line, const Protocol& p) {
  std::vector<int> out;
  for (char c : line)
    if (c >= '0' && c <= '9') out.push_back(c - '0');
  if (out.size() != p.gestures.size()) return {};
  for (int r : out)
    if (r < p.scaleMin || r > p.scaleMax) return {};
  return out;
}

}  // namespace

void RecordControl::answerSurvey(std::vector<int> ratings) {
  std::lock_guard lock(mutex_);
  pending_.answers.push_back(std::move(ratings));
}
void RecordControl::acknowledge() {
  std::lock_guard lock(mutex_);
  ++pending_.acks;
}
void RecordControl::setPaused(bool paused) {
  std::lock_guard lock(mutex_);
  pending_.paused = paused ? 1 : 0;
}
void RecordControl::boundaryKey() {
  std::lock_guard lock(mutex_);
  ++pending_.keys;
}
void RecordControl::editTrial(const views::TrialEditAction& edit) {
  std::lock_guard lock(mutex_);
  pending_.edits.push_back(edit);
}
void RecordControl::select(const std::string& trialId) {
  std::lock_guard lock(mutex_);
  selected_ = trialId;
}
std::string RecordControl::selected() const {
  std::lock_guard lock(mutex_);
  return selected_;
}
void RecordControl::redoLast() {
  std::lock_guard lock(mutex_);
  pending_.redo = true;
}
void RecordControl::discard(const std::string& trialId) {
  std::lock_guard lock(mutex_);
  pending_.discards.push_back(trialId);
}
RecordControl::Pending RecordControl::take() {
  std::lock_guard lock(mutex_);
  Pending p = std::move(pending_);
  pending_ = Pending{};
  return p;
}

namespace {

class Session {
 public:
  Session(const RecordOptions& o, RecordControl* control)
      : o_(o), journal_(o.output), control_(control) {}

  RecordResult run(std::atomic<bool>& stop, const std::function<void(const RecordStatus&)>& cb);

 private:
  void openStudy();
  void restoreRunner();
  void openInput();
  void pump();
  void checkHealth(size_t received);
  bool frameFits(const Frame& f);
  void onFrame(const Frame& f);
  void armOnQuiet(double t);
  void onFrameKeyed(const Frame& f, const SegmenterEvent& ev, double t);
  void onBoundaryKey();
  bool keyBoundaries() const { return o_.boundaries == RecordOptions::Boundaries::Key; }
  void commitTrial(int64_t first, int64_t last);
  void takeAnswers();
  void answer(const std::vector<int>& ratings);
  void enterPrompt();
  void announce(bool force);
  void logEvent(json event);
  void applyControl();
  void discardTrial(const std::string& id);
  void editTrial(const views::TrialEditAction& e);
  void addSelectedTrace(RecordStatus& s) const;
  void publish(const std::function<void(const RecordStatus&)>& onStatus);
  void say(const std::string& text) {
    if (!o_.quiet) std::cerr << "record: " << o_.participant << ": " << text << "\n";
    log_.push_back(text);  // the Record tab's log
    if (log_.size() > 40) log_.erase(log_.begin());
  }
  std::string describePrompt() const;

  RecordOptions o_;
  io::StudyJournal journal_;
  RecordControl* control_ = nullptr;
  bool paused_ = false;
  double lastFrameSeconds_ = 0;
  std::vector<float> lastPressure_, lastAccel_;
  Clock::time_point lastPublish_{};
  Protocol protocol_;
  std::unique_ptr<ProtocolRunner> runner_;
  std::unique_ptr<InputReader> input_;
  std::unique_ptr<io::PromptChannel> prompts_;
  PromptContext ctx_;
  int participant_ = -1;
  int layoutChannels_ = 0, layoutAccel_ = 0;
  Clock::time_point start_ = Clock::now(), lastFrame_ = Clock::now(), lastAnnounce_{};
  Clock::time_point restUntil_{}, lastProblemCheck_ = Clock::now();
  bool resting_ = false, stopped_ = false, connected_ = true;
  uint64_t wrongWidth_ = 0, loggedProblems_ = 0;
  Segmenter segmenter_;
  std::vector<io::ReceivedFrame> frames_;  // taken from the input, not yet handled
  std::vector<Frame> buffer_;              // frames since the Perform prompt
  double performStartSeconds_ = -1;
  std::vector<std::string> log_;
  int64_t armedAt_ = -1;         // buffer index from which a touch counts
  bool keyOpen_ = false;         // --boundaries key: the key started a trial, buffer_ is its frames
  std::string terminalPending_;  // typed, not yet a whole line
  double quietSince_ = -1;       // sender time the current quiet run began
  RecordResult result_;
  struct {
    bool inputOk = true;
    std::string lastEvent;
  } status_;
};

void Session::openStudy() {
  const bool exists = std::filesystem::exists(o_.output);
  if (exists) {
    journal_.study = io::loadStudy(o_.output, journal_.recording);
    if (journal_.recording.empty())
      throw InputError(o_.output, "a study made by `touchaffect record` (this one was not)");
    protocol_ = io::parseProtocol(journal_.recording.protocol, o_.output + ":/recording/protocol");
    if (!o_.protocolPath.empty() &&
        io::protocolToJson(io::loadProtocol(o_.protocolPath)) != journal_.recording.protocol)
      throw InputError(o_.protocolPath, "the protocol " + o_.output + " was recorded with");
  } else {
    if (o_.resume) throw InputError(o_.output, "an existing study to --resume (no such file)");
    protocol_ = o_.protocolPath.empty() ? io::paperProtocol() : io::loadProtocol(o_.protocolPath);
    journal_.study = emptyStudyFor(protocol_, io::layoutFor(protocol_.sensors));
    journal_.recording.protocol = io::protocolToJson(protocol_);
    journal_.recording.token = randomToken();
  }
  participant_ = journal_.study.participantIndex(o_.participant);
  if (participant_ >= 0 && !o_.resume)
    throw InputError(o_.output, "already holds participant " + o_.participant +
                                    "; --resume continues their protocol");
  if (participant_ < 0 && o_.resume)
    throw InputError(o_.output, "no participant " + o_.participant + " to --resume");
  journal_.compact();  // the study file now holds everything recorded so far
  if (participant_ < 0) {
    journal_.addParticipant(o_.participant);
    participant_ = journal_.study.participantIndex(o_.participant);
  }
  layoutChannels_ = journal_.study.layout.channelCount();
  layoutAccel_ = journal_.study.layout.hasAccelerometer ? 3 : 0;
}

void Session::restoreRunner() {
  runner_ = std::make_unique<ProtocolRunner>(protocol_, o_.participant);
  const Study& s = journal_.study;
  std::vector<std::vector<int>> answers(protocol_.emotions.size());
  if (!s.survey.empty())
    for (int e = 0; e < int(protocol_.emotions.size()); ++e) {
      std::vector<int> row;
      for (int g = 0; g < int(s.survey.gestures.size()); ++g)
        row.push_back(s.survey.rating(participant_, e, g));
      if (std::find(row.begin(), row.end(), 0) == row.end()) answers[size_t(e)] = row;
    }
  std::vector<std::string> done;
  for (const Trial& t : s.trials)
    if (t.participant == participant_) done.push_back(t.id);
  runner_->restore(answers, done);
  if (o_.resume)
    say("resuming at step " + std::to_string(runner_->current().step) + " with " +
        std::to_string(done.size()) + " trials recorded");
}

void Session::openInput() {
  io::StreamAddress address = io::StreamAddress::parse(o_.input);
  if (address.accelValues < 0) address.accelValues = layoutAccel_;
  input_ = std::make_unique<InputReader>(io::FrameReceiver::open(address));
  if (!o_.prompts.empty())
    prompts_ = io::PromptChannel::announceTo(io::StreamAddress::parse(o_.prompts));
  say("frames from " + input_->describe() + (prompts_ ? ", prompts to " + o_.prompts : ""));
}

void Session::logEvent(json event) {
  event["participant"] = o_.participant;
  event["session"] = ctx_.session;
  event["seconds"] = std::round(secondsSince(start_) * 1000) / 1000;
  const std::string line = event.dump();
  journal_.addEvent(line);
  result_.events.push_back(line);
  status_.lastEvent = line;
  say(line);
}

bool Session::frameFits(const Frame& f) {
  if (int(f.pressure.size()) == layoutChannels_ && int(f.accel.size()) == layoutAccel_) {
    if (wrongWidth_ > 0) logEvent({{"event", "wrong_width_end"}, {"frames", wrongWidth_}});
    wrongWidth_ = 0;
    return true;
  }
  if (wrongWidth_++ == 0)
    logEvent({{"event", "wrong_width"},
              {"expected", {layoutChannels_, layoutAccel_}},
              {"got", {f.pressure.size(), f.accel.size()}}});
  return false;
}

void Session::checkHealth(size_t received) {
  if (received > 0) {
    lastFrame_ = Clock::now();
    if (stopped_) logEvent({{"event", "input_resumed"}});
    stopped_ = false;
  } else if (!stopped_ && secondsSince(lastFrame_) > o_.stallSeconds) {
    stopped_ = true;
    logEvent({{"event", "input_stopped"}, {"after_seconds", o_.stallSeconds}});
  }
  if (input_->connected() != connected_) {
    connected_ = input_->connected();
    logEvent({{"event", connected_ ? "input_reconnected" : "input_disconnected"},
              {"input", input_->describe()}});
  }
  if (secondsSince(lastProblemCheck_) > 2) {
    lastProblemCheck_ = Clock::now();
    const StreamStats s = input_->stats();
    if (s.problems() + input_->overflowed() > loggedProblems_) {
      logEvent({{"event", "stream_problems"},
                {"malformed", s.malformed},
                {"truncated", s.truncated},
                {"out_of_order", s.outOfOrder},
                {"missing", s.missing},
                {"layout_changes", s.layoutChanges},
                {"overflowed", input_->overflowed()}});
      loggedProblems_ = s.problems() + input_->overflowed();
    }
  }
  status_.inputOk = connected_ && !stopped_ && wrongWidth_ == 0;
}

void Session::pump() {
  frames_.clear();
  input_->take(frames_, 10);
  const std::vector<io::ReceivedFrame>& frames = frames_;
  size_t good = 0;
  for (const io::ReceivedFrame& rf : frames) {
    if (rf.frame.type != FrameType::Samples || !frameFits(rf.frame)) continue;
    ++good;
    lastPressure_ = rf.frame.pressure;
    lastAccel_ = rf.frame.accel;
    if (!resting_ && !paused_ && runner_->current().kind == Prompt::Kind::Perform)
      onFrame(rf.frame);
  }
  checkHealth(good);
}

void Session::onFrame(const Frame& f) {
  const double t = double(f.timestampUs) * 1e-6;
  if (performStartSeconds_ < 0) performStartSeconds_ = t;
  lastFrameSeconds_ = t;
  buffer_.push_back(f);
  const SegmenterEvent ev = segmenter_.push(f.pressure.data(), int(f.pressure.size()),
                                            f.accel.data(), int(f.accel.size()), t);
  if (keyBoundaries()) return onFrameKeyed(f, ev, t);
  armOnQuiet(t);
  if (ev.kind == SegmenterEvent::Offset) {
    if (armedAt_ >= 0 && ev.startFrame >= armedAt_) return commitTrial(ev.startFrame, ev.endFrame);
    // A touch already going on when the prompt came (a resumed recording, a late hand) is not
    // the prompted one.
    logEvent({{"event", "touch_before_prompt"}, {"trial", runner_->current().trialId}});
  }
  if (!segmenter_.touching() && t - performStartSeconds_ > protocol_.trialSeconds) {
    logEvent(
        {{"event", "no_touch"}, {"trial", runner_->current().trialId}, {"attempt", ctx_.attempt}});
    ++ctx_.attempt;
    performStartSeconds_ = t;
    buffer_.clear();
    segmenter_.reset();
    armedAt_ = -1;
    quietSince_ = -1;
    announce(true);
  }
}

// --boundaries key: the frames between the two presses are the trial, whatever the segmenter
// says; it only tells the researcher when the touch seems over. No key, no timeout.
void Session::onFrameKeyed(const Frame& f, const SegmenterEvent& ev, double t) {
  (void)f;
  (void)t;
  if (!keyOpen_) buffer_.clear();
  if (keyOpen_ && ev.kind == SegmenterEvent::Offset)
    say("the touch seems over: the key ends trial " + runner_->current().trialId);
}

void Session::onBoundaryKey() {
  const Prompt& p = runner_->current();
  if (p.kind != Prompt::Kind::Perform || resting_ || paused_)
    return say("key: no trial to start or end now");
  if (!keyOpen_) {
    keyOpen_ = true;
    buffer_.clear();
    return say("trial " + p.trialId + " started by the key");
  }
  keyOpen_ = false;
  if (buffer_.size() < 2) {
    buffer_.clear();
    return say("trial " + p.trialId + " ended by the key with fewer than 2 frames: not recorded");
  }
  commitTrial(0, int64_t(buffer_.size()) - 1);
}

// The prompt's touch must start after the sensor has been quiet for kArmSeconds in its window.
void Session::armOnQuiet(double t) {
  constexpr double kArmSeconds = 0.2;
  if (armedAt_ >= 0) return;
  if (segmenter_.touching() || segmenter_.activity() >= o_.segmenter.offLevel) {
    quietSince_ = -1;
    return;
  }
  if (quietSince_ < 0) quietSince_ = t;
  if (t - quietSince_ >= kArmSeconds) armedAt_ = int64_t(buffer_.size()) - 1;
}

void Session::commitTrial(int64_t first, int64_t last) {
  const Prompt p = runner_->current();
  Trial trial;
  trial.id = p.trialId;
  trial.participant = participant_;
  trial.emotion = p.emotion;
  trial.gesture =
      p.gesture >= 0 ? journal_.study.gestureIndex(protocol_.gestures[size_t(p.gesture)].name) : -1;
  trial.sampleRate = protocol_.sensors.sampleRate;
  const int64_t n = last - first + 1;
  trial.pressure.resize(n, layoutChannels_);
  trial.accel.resize(layoutAccel_ ? n : 0, 3);
  for (int64_t i = 0; i < n; ++i) {
    const Frame& f = buffer_[size_t(first + i)];
    std::copy(f.pressure.begin(), f.pressure.end(), trial.pressure.row(i).data());
    if (layoutAccel_) std::copy(f.accel.begin(), f.accel.end(), trial.accel.row(i).data());
  }
  json info = {{"first_sequence", buffer_[size_t(first)].sequence},
               {"last_sequence", buffer_[size_t(last)].sequence},
               {"frames", n},
               {"session", ctx_.session}};
  // Frames lost inside the trial (the decoder counted them missing): [after sequence, count].
  json gaps = json::array();
  for (int64_t i = first + 1; i <= last; ++i) {
    const uint32_t jump = buffer_[size_t(i)].sequence - buffer_[size_t(i - 1)].sequence;
    if (jump > 1) gaps.push_back({buffer_[size_t(i - 1)].sequence, jump - 1});
  }
  if (!gaps.empty()) info["gaps"] = gaps;
  journal_.addTrial(std::move(trial), info.dump());
  ++result_.trialsRecorded;
  std::ostringstream o;
  o << "trial " << p.trialId << " committed (" << n << " frames, commit " << std::fixed
    << std::setprecision(2) << journal_.lastAppendSeconds() * 1000 << " ms)";
  say(o.str());
  runner_->completeTrial(true);
  resting_ = true;
  restUntil_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(protocol_.restSeconds));
  if (prompts_) prompts_->send(restLine(ctx_, p.step, protocol_.restSeconds));
}

void Session::answer(const std::vector<int>& ratings) {
  const Prompt p = runner_->current();
  journal_.addSurvey(participant_, p.emotion, std::vector<uint8_t>(ratings.begin(), ratings.end()));
  runner_->answerSurvey(ratings);
  say("survey of " + protocol_.emotions[size_t(p.emotion)].name + " answered");
  enterPrompt();
}

void Session::takeAnswers() {
  const Prompt& p = runner_->current();
  std::string line;
  while (prompts_ && prompts_->receive(line, 0)) {
    std::string error;
    const auto a = parseAnswer(line, protocol_, error);
    if (!a || a->step != p.step || (!a->session.empty() && a->session != ctx_.session)) continue;
    if (a->kind == PromptAnswer::Kind::Answer && p.kind == Prompt::Kind::Survey)
      return answer(a->ratings);
    if (a->kind == PromptAnswer::Kind::Ack && p.kind == Prompt::Kind::Instructions) {
      runner_->acknowledgeInstructions();
      return enterPrompt();
    }
  }
  if (o_.autoAdvance || !o_.terminal) return;
  readTerminal(terminalPending_);
  if (!takeLine(terminalPending_, line)) return;
  if (p.kind == Prompt::Kind::Perform && keyBoundaries()) {
    onBoundaryKey();
  } else if (p.kind == Prompt::Kind::Instructions) {
    runner_->acknowledgeInstructions();
    enterPrompt();
  } else if (p.kind == Prompt::Kind::Survey) {
    const std::vector<int> ratings = parseTypedRatings(line, protocol_);
    if (ratings.empty())
      say("type " + std::to_string(protocol_.gestures.size()) + " ratings " +
          std::to_string(protocol_.scaleMin) + ".." + std::to_string(protocol_.scaleMax));
    else
      answer(ratings);
  }
}

std::string Session::describePrompt() const {
  const Prompt& p = runner_->current();
  std::string text = promptKindName(p.kind);
  if (p.emotion >= 0) text += " " + protocol_.emotions[size_t(p.emotion)].name;
  if (p.gesture >= 0) text += " " + protocol_.gestures[size_t(p.gesture)].name;
  if (p.kind == Prompt::Kind::Perform && p.gesture < 0) text += " (free touch)";
  return text;
}

void Session::enterPrompt() {
  ctx_.attempt = 1;
  keyOpen_ = false;
  buffer_.clear();
  segmenter_.reset();
  performStartSeconds_ = -1;
  armedAt_ = -1;
  quietSince_ = -1;
  say("prompt: " + describePrompt());
  announce(true);
  if (o_.autoAdvance && runner_->current().kind == Prompt::Kind::Instructions) {
    runner_->acknowledgeInstructions();
    enterPrompt();
  }
}

void Session::announce(bool force) {
  if (!prompts_ || (!force && secondsSince(lastAnnounce_) < 1.0)) return;
  lastAnnounce_ = Clock::now();
  prompts_->send(promptLine(protocol_, runner_->current(), ctx_));
}

void Session::discardTrial(const std::string& id) {
  const auto& trials = journal_.study.trials;
  const auto it = std::find_if(trials.begin(), trials.end(), [&](const Trial& t) {
    return t.id == id && t.participant == participant_;
  });
  if (it == trials.end()) return;
  journal_.discardTrial(id);
  logEvent({{"event", "discarded"}, {"trial", id}});
  restoreRunner();  // back to the first prompt not recorded: the discarded trial's
  resting_ = false;
  enterPrompt();
}

// A trim or a note from the Record tab: one journal record, logged; a range that does not fit is
// reported, nothing changes.
void Session::editTrial(const views::TrialEditAction& e) {
  const auto& trials = journal_.study.trials;
  const auto it = std::find_if(trials.begin(), trials.end(), [&](const Trial& t) {
    return t.id == e.trial && t.participant == participant_;
  });
  if (it == trials.end()) return say("no trial " + e.trial + " of " + o_.participant + " to edit");
  try {
    journal_.editTrial(e.trial, e.edit);
  } catch (const InputError& error) {
    return say(error.what());
  }
  json event = {{"event", "edited"}, {"trial", e.trial}};
  if (e.edit.trim) event["trim"] = {e.edit.first, e.edit.end};
  if (e.edit.untrim) event["untrim"] = true;
  if (e.edit.setNote) event["note"] = e.edit.note;
  logEvent(event);
}

void Session::addSelectedTrace(RecordStatus& s) const {
  if (!control_) return;
  s.selectedTrial = control_->selected();
  for (const Trial& t : journal_.study.trials)
    if (t.id == s.selectedTrial && t.participant == participant_) {
      auto frames = std::make_shared<const SignalMatrix>(recordedPressure(t));
      s.selectedTrace.resize(size_t(frames->rows()));
      for (Eigen::Index r = 0; r < frames->rows(); ++r)
        s.selectedTrace[size_t(r)] = frames->row(r).sum();
      s.selectedFrames = std::move(frames);
    }
}

void Session::applyControl() {
  if (!control_) return;
  RecordControl::Pending p = control_->take();
  for (const std::vector<int>& ratings : p.answers)
    if (runner_->current().kind == Prompt::Kind::Survey &&
        ratings.size() == protocol_.gestures.size())
      answer(ratings);
  for (int i = 0; i < p.acks; ++i)
    if (runner_->current().kind == Prompt::Kind::Instructions) {
      runner_->acknowledgeInstructions();
      enterPrompt();
    }
  if (p.paused >= 0 && bool(p.paused) != paused_) {
    paused_ = bool(p.paused);
    logEvent({{"event", paused_ ? "paused" : "unpaused"}});
    if (paused_) {
      keyOpen_ = false;
      buffer_.clear();
      segmenter_.reset();
      performStartSeconds_ = -1;
      armedAt_ = -1;
      quietSince_ = -1;
    }
  }
  if (p.redo) {
    std::string last;
    for (const Trial& t : journal_.study.trials)
      if (t.participant == participant_) last = t.id;
    if (!last.empty()) p.discards.push_back(last);
  }
  for (const std::string& id : p.discards)
    discardTrial(id);
  for (int i = 0; i < p.keys; ++i)
    onBoundaryKey();
  for (const views::TrialEditAction& e : p.edits)
    editTrial(e);
}

void Session::publish(const std::function<void(const RecordStatus&)>& onStatus) {
  if (!onStatus || secondsSince(lastPublish_) < 0.03) return;
  lastPublish_ = Clock::now();
  RecordStatus s;
  const Prompt& p = runner_->current();
  s.prompt = p;
  s.promptText = describePrompt();
  s.instructions = protocol_.instructions;
  if (p.emotion >= 0) {
    s.emotionName = protocol_.emotions[size_t(p.emotion)].name;
    s.scenario = protocol_.emotions[size_t(p.emotion)].scenario;
  }
  if (p.gesture >= 0) {
    s.gestureName = protocol_.gestures[size_t(p.gesture)].name;
    s.gestureDescription = protocol_.gestures[size_t(p.gesture)].description;
  }
  s.surveyGestures = protocol_.surveyGestureNames();
  s.scaleMin = protocol_.scaleMin;
  s.scaleMax = protocol_.scaleMax;
  s.scaleLow = protocol_.scaleLowLabel;
  s.scaleHigh = protocol_.scaleHighLabel;
  s.performSeconds = protocol_.trialSeconds;
  s.performElapsed = performStartSeconds_ < 0 ? 0 : lastFrameSeconds_ - performStartSeconds_;
  s.resting = resting_;
  s.restLeft = resting_ ? std::max(0.0, -secondsSince(restUntil_)) : 0;
  s.touching = segmenter_.touching();
  s.paused = paused_;
  s.keyBoundaries = keyBoundaries();
  s.keyTrialOpen = keyOpen_;
  s.done = runner_->done();
  s.pressure = lastPressure_;
  s.accel = lastAccel_;
  s.layout = journal_.study.layout;
  s.sampleRate = protocol_.sensors.sampleRate;
  for (const Trial& t : journal_.study.trials)
    if (t.participant == participant_)
      s.trials.push_back({t.id,
                          t.emotion >= 0 ? journal_.study.emotions[size_t(t.emotion)].name : "",
                          t.gesture >= 0 ? journal_.study.gestures[size_t(t.gesture)] : "free",
                          t.samples(), recordedSamples(t), trimFirst(t), t.note});
  addSelectedTrace(s);
  s.events = log_;
  s.trialsRecorded = result_.trialsRecorded;
  s.emotionOrdinal = p.emotionOrdinal;
  s.emotions = int(protocol_.emotions.size());
  s.inputOk = status_.inputOk;
  s.input = input_ ? input_->describe() : o_.input;
  onStatus(s);
}

RecordResult Session::run(std::atomic<bool>& stop,
                          const std::function<void(const RecordStatus&)>& onStatus) {
  openStudy();
  ctx_.participant = o_.participant;
  ctx_.session = randomToken();
  segmenter_ = Segmenter(o_.segmenter);
  restoreRunner();
  openInput();
  logEvent({{"event", "session_start"}, {"input", o_.input}, {"resume", o_.resume}});
  enterPrompt();
  while (!runner_->done() && !stop.load()) {
    pump();
    if (resting_ && Clock::now() >= restUntil_) {
      resting_ = false;
      enterPrompt();
    }
    applyControl();
    if (!resting_) {
      takeAnswers();
      announce(false);
    }
    publish(onStatus);
  }
  lastPublish_ = {};
  publish(onStatus);
  result_.protocolDone = runner_->done();
  logEvent({{"event", result_.protocolDone ? "protocol_done" : "session_stopped"},
            {"trials", result_.trialsRecorded}});
  for (int i = 0; i < 3 && prompts_ && result_.protocolDone; ++i)
    prompts_->send(promptLine(protocol_, runner_->current(), ctx_));
  result_.trialsInStudy = int(journal_.study.trials.size());
  journal_.close();  // one atomic rewrite with everything; the journal is removed
  say(std::to_string(result_.trialsRecorded) + " trials recorded, " +
      std::to_string(result_.trialsInStudy) + " in " + o_.output);
  return result_;
}

}  // namespace

RecordResult runRecording(const RecordOptions& options, std::atomic<bool>& stop,
                          const std::function<void(const RecordStatus&)>& onStatus,
                          RecordControl* control) {
  if (options.participant.empty()) throw InputError("--participant", "a participant id");
  Session session(options, control);
  return session.run(stop, onStatus);
}

}  // namespace ta::app
