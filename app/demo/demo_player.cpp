#include "app/demo/demo_player.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "app/gui/live_demo.hpp"
#include "core/error.hpp"

namespace ta::app {
namespace {

std::string percent(float p) {
  char b[16];
  std::snprintf(b, sizeof b, "%.0f%%", 100.0 * double(p));
  return b;
}

}  // namespace

DemoPlayer::DemoPlayer(std::shared_ptr<const Study> study, std::shared_ptr<const LiveModel> model,
                       DemoPlayerOptions options)
    : study_(std::move(study)), model_(std::move(model)), options_(std::move(options)) {
  if (!study_ || !model_) throw InputError("demo", "a study and a live model");
  if (options_.trials.empty()) throw InputError("demo", "at least one trial to play");
  for (int t : options_.trials)
    if (t < 0 || t >= int(study_->trials.size()))
      throw InputError("demo", "trial index in [0, " + std::to_string(study_->trials.size()) +
                                   "), got " + std::to_string(t));
  restart();
}

DemoPlayer::~DemoPlayer() = default;

void DemoPlayer::restart() {
  VirtualRobotOptions vo;
  vo.trials = options_.trials;
  vo.restSeconds = options_.restSeconds;
  vo.endOfStream = false;
  robot_ = std::make_unique<VirtualRobot>(*study_, vo);
  recognizer_ = std::make_unique<LiveRecognizer>(model_, options_.live);
  state_.emotionHistory.clear();
  historyTouch_ = -1;
  state_.model = model_;
  state_.source = "virtual robot";
  state_.status =
      "virtual robot: " +
      study_->participants[size_t(study_->trials[size_t(options_.trials[0])].participant)] +
      "'s touches, held out of the model";
  state_.latencyP50 = state_.latencyP99 = std::nan("");
}

void DemoPlayer::push(const Frame& frame) {
  const bool updated = recognizer_->push(frame);
  trial_ = robot_->currentTrial();
  if (trial_ >= 0) lastTrial_ = trial_;
  const LiveEstimate& e = recognizer_->estimate();
  if (e.valid && !e.final && updated) {
    if (e.touchNumber != historyTouch_) state_.emotionHistory.clear();  // a touch's own history
    historyTouch_ = e.touchNumber;
    state_.emotionHistory.push_back(e.emotionProbabilities);
  }
  if (updated && e.valid && e.final) {
    const float p = e.emotion >= 0 ? e.fusedProbabilities[size_t(e.emotion)] : 0.0f;
    state_.decisions.push_back({e.touchNumber, e.emotion, e.gesture, p, e.touchSeconds});
    if (state_.decisions.size() > 8) state_.decisions.erase(state_.decisions.begin());
    truths_.push_back(lastTrial_);
    if (lastTrial_ >= 0 && study_->trials[size_t(lastTrial_)].emotion == e.emotion) ++right_;
  }
}

void DemoPlayer::advance(double seconds) {
  seconds_ += seconds;
  owed_ += seconds * robot_->sampleRate();
  Frame frame;
  while (owed_ >= 1) {
    owed_ -= 1;
    if (!robot_->next(frame)) {  // the touches ran out: play them again
      restart();
      if (!robot_->next(frame)) return;
    }
    push(frame);
  }
}

std::string demoCaption(const views::LiveSnapshot& s) {
  const LiveEstimate& e = s.estimate;
  if (!s.model) return "Waiting for a live model";
  const auto& emotions = s.model->emotions;
  if (!e.touching) {
    if (s.decisions.empty() || s.decisions.back().emotion < 0) return "Waiting for a touch";
    const views::LiveSnapshot::Decision& d = s.decisions.back();
    return "Decided: " + emotions[size_t(d.emotion)].name + " (" + percent(d.probability) + ")";
  }
  if (!e.valid || e.emotion < 0 || e.fusedProbabilities.size() != emotions.size())
    return "A touch begins: the sensors light up";
  char b[160];
  std::snprintf(b, sizeof b, "Touch %d, %.1f s in: the grid leans to %s (%s)", e.touchNumber,
                e.touchSeconds, emotions[size_t(e.emotion)].name.c_str(),
                percent(e.fusedProbabilities[size_t(e.emotion)]).c_str());
  return b;
}

std::string DemoPlayer::detail() const {
  std::string line;
  const int shown = lastTrial_;  // the touch on screen, or the one just decided
  if (shown >= 0) {
    const Trial& t = study_->trials[size_t(shown)];
    line = "The person was asked to feel " + study_->emotions[size_t(t.emotion)].name;
    if (t.gesture >= 0) {
      std::string g = study_->gestures[size_t(t.gesture)];
      for (char& c : g)
        c = char(std::tolower(static_cast<unsigned char>(c)));
      line += " and chose to " + g;
    }
    line += ".  ";
  }
  if (!truths_.empty())
    line += std::to_string(right_) + " of " + std::to_string(truths_.size()) +
            " touches recognised (chance 1 in " + std::to_string(model_->emotions.size()) + ")";
  return line;
}

views::DemoFrame DemoPlayer::frame() const {
  auto snapshot = std::make_shared<views::LiveSnapshot>(state_);
  snapshot->estimate = recognizer_->estimate();
  snapshot->pressure = recognizer_->lastPressure();
  snapshot->accel = recognizer_->lastAccel();
  snapshot->mismatchedFrames = recognizer_->mismatchedFrames();
  return {snapshot, demoCaption(*snapshot), detail(), {}};
}

std::unique_ptr<DemoPlayer> makeDemoPlayer(std::shared_ptr<const Study> study, int trees,
                                           int touches, uint64_t seed) {
  LiveDemoOptions lo;
  lo.trees = trees;
  lo.touches = 1;
  lo.earlyFolds = 0;
  lo.seed = seed;
  LiveDemo demo = makeLiveDemo(*study, lo);
  if (!demo.model) throw InputError(study->name, "a study for the demo: " + demo.why);
  // The held-out participant's shortest touch of each emotion first (a demo keeps moving), then
  // their other touches, shortest first.
  const int heldOut = int(study->participants.size()) - 1;
  std::vector<int> mine;
  for (int i = 0; i < int(study->trials.size()); ++i)
    if (study->trials[size_t(i)].participant == heldOut && study->trials[size_t(i)].emotion >= 0)
      mine.push_back(i);
  std::stable_sort(mine.begin(), mine.end(), [&](int a, int b) {
    return study->trials[size_t(a)].pressure.rows() < study->trials[size_t(b)].pressure.rows();
  });
  std::vector<int> play, rest;
  std::vector<bool> seen(study->emotions.size(), false);
  for (int i : mine) {
    const int e = study->trials[size_t(i)].emotion;
    (seen[size_t(e)] ? rest : play).push_back(i);
    seen[size_t(e)] = true;
  }
  play.insert(play.end(), rest.begin(), rest.end());
  if (int(play.size()) > touches) play.resize(size_t(touches));
  DemoPlayerOptions po;
  po.trials = play;
  return std::make_unique<DemoPlayer>(study, demo.model, po);
}

}  // namespace ta::app
