#include "app/gui/live_demo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <future>
#include <limits>

#include "core/error.hpp"
#include "core/live/virtual_robot.hpp"
#include "core/progress.hpp"

namespace ta::app {
namespace {

double percentileOf(std::vector<float> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t k =
      std::min(v.size() - 1, size_t(std::ceil(p / 100.0 * double(v.size()))) - (p > 0 ? 1 : 0));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

}  // namespace

std::shared_ptr<const views::LiveSnapshot> replayLive(const Study& study,
                                                      std::shared_ptr<const LiveModel> model,
                                                      const LiveReplayOptions& options) {
  if (!model) throw InputError("live replay", "a live model");
  if (options.trials.empty()) throw InputError("live replay", "at least one trial to play");
  for (int t : options.trials)
    if (t < 0 || t >= int(study.trials.size()))
      throw InputError("live replay", "trial index in [0, " + std::to_string(study.trials.size()) +
                                          "), got " + std::to_string(t));
  if (study.layout.channelCount() != model->layout.channelCount())
    throw InputError(
        study.name,
        "the live model's " + std::to_string(model->layout.channelCount()) + " pressure channels");

  VirtualRobotOptions vo;
  vo.trials = options.trials;
  vo.restSeconds = options.restSeconds;
  vo.endOfStream = false;
  VirtualRobot robot(study, vo);
  LiveRecognizer recognizer(model, options.live);

  const int last = options.trials.back();
  const Trial& lastTrial = study.trials[size_t(last)];
  const int64_t stopSample = std::max<int64_t>(
      1, int64_t(std::lround(options.stopFraction * double(lastTrial.pressure.rows()))));
  size_t played = 0;  // trials started so far (the robot plays them in order)
  int previous = -1;

  auto snapshot = std::make_shared<views::LiveSnapshot>();
  snapshot->model = model;  // before the first decision, which it scores
  std::vector<float> latencies;
  using Clock = std::chrono::steady_clock;
  Frame frame;
  while (robot.next(frame)) {
    const int trial = robot.currentTrial();
    if (trial >= 0 && trial != previous) ++played;
    previous = trial;
    const auto t0 = Clock::now();
    const bool updated = recognizer.push(frame);
    const auto t1 = Clock::now();
    const LiveEstimate& e = recognizer.estimate();
    if (updated) {
      if (options.measureLatency)
        latencies.push_back(float(std::chrono::duration<double, std::micro>(t1 - t0).count()));
      // What LiveSession::publish keeps: the history of direct probabilities while a touch
      // updates, and each touch's final decision.
      if (e.valid && !e.final) snapshot->emotionHistory.push_back(e.emotionProbabilities);
      if (e.valid && e.final) snapshot->addDecision(views::LiveSnapshot::Decision::of(e));
    }
    if (played == options.trials.size() && trial == last && robot.currentSample() + 1 >= stopSample)
      break;
  }
  if (snapshot->emotionHistory.size() > 500)
    snapshot->emotionHistory.erase(snapshot->emotionHistory.begin(),
                                   snapshot->emotionHistory.end() - 500);
  snapshot->model = model;
  snapshot->estimate = recognizer.estimate();
  snapshot->pressure = recognizer.lastPressure();
  snapshot->accel = recognizer.lastAccel();
  snapshot->mismatchedFrames = recognizer.mismatchedFrames();
  snapshot->latencyP50 = percentileOf(latencies, 50);
  snapshot->latencyP99 = percentileOf(latencies, 99);
  snapshot->source = "virtual robot (in-process replay)";
  snapshot->status = options.status;
  return snapshot;
}

LiveDemo makeLiveDemo(const Study& study, const LiveDemoOptions& options) {
  LiveDemo demo;
  if (study.emotions.empty()) {
    demo.why = "the study has no emotion labels";
    return demo;
  }
  if (study.participants.size() < 2 || study.trials.empty()) {
    demo.why = "a live demo needs trials of at least two participants";
    return demo;
  }
  // Hold out the participant of the preferred last trial (else the last participant).
  int heldOut = int(study.participants.size()) - 1;
  if (options.lastTrial >= 0 && options.lastTrial < int(study.trials.size()))
    heldOut = study.trials[size_t(options.lastTrial)].participant;
  std::vector<int> train, mine;
  for (int i = 0; i < int(study.trials.size()); ++i) {
    const Trial& t = study.trials[size_t(i)];
    if (t.participant != heldOut)
      train.push_back(i);
    else if (t.emotion >= 0)
      mine.push_back(i);
  }
  if (train.empty() || mine.empty()) {
    demo.why = "a live demo needs trials of at least two participants";
    return demo;
  }
  // The whole trials' features, once: the live model learns the rows of the other participants,
  // the early-recognition CV all of them.
  const FeatureOptions featureOptions;  // what LiveTrainOptions and EarlyRecognitionOptions use
  std::shared_ptr<const FeatureMatrix> features = options.features;
  if (!features)
    features = std::make_shared<const FeatureMatrix>(extractFeatures(study, featureOptions));
  if (features->rows() != int64_t(study.trials.size()))
    throw std::invalid_argument("makeLiveDemo: features of " + std::to_string(features->rows()) +
                                " trials for " + std::to_string(study.trials.size()));

  // The CV needs neither the model nor the replay: it runs beside them (its pool and the model's
  // keep both cores busy while the replay uses one). Declared after what it reads, so that its
  // future (which waits in its destructor) goes first if anything below throws.
  Progress earlyProgress;  // cancelled if the model or the replay fails: the CV stops early
  std::future<EarlyRecognitionResult> early;
  struct CancelOnThrow {
    Progress& p;
    int exceptions = std::uncaught_exceptions();
    ~CancelOnThrow() {
      if (std::uncaught_exceptions() > exceptions) p.cancelRequested = true;
    }
  } cancelOnThrow{earlyProgress};
  if (options.earlyFolds > 1) {
    EarlyRecognitionOptions eo;
    eo.folds = options.earlyFolds;
    eo.forest.trees = options.earlyTrees;
    eo.seed = options.seed;
    eo.features = featureOptions;
    early = std::async(std::launch::async, [&study, eo, features, &earlyProgress] {
      return earlyRecognition(study, eo, *features, &earlyProgress);
    });
  }

  LiveTrainOptions lo;
  lo.forest.trees = options.trees;
  lo.forest.seed = options.seed;
  lo.features = featureOptions;
  demo.model = std::make_shared<const LiveModel>(trainLiveModel(study, *features, train, lo));

  // A few of the held-out participant's trials of different emotions, ending on the preferred one.
  std::vector<int> play;
  const int finalTrial = std::find(mine.begin(), mine.end(), options.lastTrial) != mine.end()
                             ? options.lastTrial
                             : mine.front();
  std::vector<bool> seen(study.emotions.size(), false);
  seen[size_t(study.trials[size_t(finalTrial)].emotion)] = true;
  for (int i : mine) {
    if (int(play.size()) + 1 >= options.touches) break;
    const int e = study.trials[size_t(i)].emotion;
    if (i == finalTrial || seen[size_t(e)]) continue;
    seen[size_t(e)] = true;
    play.push_back(i);
  }
  play.push_back(finalTrial);
  LiveReplayOptions ro;
  ro.trials = play;
  ro.status = "virtual robot: " + std::to_string(play.size()) + " trials of " +
              study.participants[size_t(heldOut)] + " (held out of the model), in-process";
  demo.snapshot = replayLive(study, demo.model, ro);
  if (early.valid()) demo.early = std::make_shared<const EarlyRecognitionResult>(early.get());
  return demo;
}

}  // namespace ta::app
