// `touchaffect live`: recognise affect from a live frame stream (docs/live.md), and
// `touchaffect stream`: the virtual robot, playing a study's trials as such a stream.
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/stop_signals.hpp"
#include "app/cli/study_source.hpp"
#include "app/live/session.hpp"
#include "app/live/stream_player.hpp"
#include "app/record/follower.hpp"
#include "core/error.hpp"
#include "core/isa.hpp"
#include "core/live/truth.hpp"
#include "io/atomic_file.hpp"
#include "io/live_model.hpp"

namespace ta::app {
namespace {

constexpr double kMaxSessionSeconds = 1e7;  // about 115 days
constexpr double kMaxRestSeconds = 3600;
constexpr int kMaxTrialIndex = 1000000000;

struct LiveArgs {
  std::string model;
  std::string listen = "udp://127.0.0.1:9750";
  double alpha = 1.0;
  double window = 0;
  int updateEvery = 1;
  double minTouch = 0.2;
  double offset = 1.5;
  double pressureThreshold = 30;
  double accelThreshold = 0.08;
  double duration = 0;
  double idleExit = 0;
  bool ignoreEnd = false;
  bool updates = false;
  bool json = false;
  std::string statsJson;
};

std::string top(const std::vector<float>& p, const std::vector<std::string>& names, int k) {
  std::vector<int> idx(p.size());
  for (size_t i = 0; i < idx.size(); ++i)
    idx[i] = int(i);
  std::stable_sort(idx.begin(), idx.end(),
                   [&](int a, int b) { return p[size_t(a)] > p[size_t(b)]; });
  std::ostringstream o;
  o << std::fixed << std::setprecision(2);
  for (int i = 0; i < std::min<int>(k, int(idx.size())); ++i)
    o << (i ? " " : "") << names[size_t(idx[size_t(i)])] << ":" << p[size_t(idx[size_t(i)])];
  return o.str();
}

// A final decision against the stream's true labels, as " true HA STROKE (emotion right, gesture
// wrong)"; empty when the touch carried none.
std::string truthText(const LiveModel& m, const LiveEstimate& e) {
  if (!e.final || !e.valid || !e.truth) return "";
  const Verdict ve = emotionVerdict(m, e.emotion, e.truth->emotion);
  const Verdict vg = gestureVerdict(m, e.gesture, e.truth->gesture);
  std::string s = "  true";
  if (ve != Verdict::Unknown) s += " " + m.emotions[size_t(e.truth->emotion)].code;
  if (vg != Verdict::Unknown) s += " " + m.gestures[size_t(e.truth->gesture)];
  if (ve == Verdict::Unknown && vg == Verdict::Unknown) return "";
  s += " (";
  if (ve != Verdict::Unknown) s += std::string("emotion ") + verdictName(ve);
  if (vg != Verdict::Unknown)
    s += std::string(ve != Verdict::Unknown ? ", " : "") + "gesture " + verdictName(vg);
  return s + ")";
}

void printEstimate(const LiveModel& m, const LiveEstimate& e, bool json) {
  std::vector<std::string> emotionNames;
  for (const Emotion& em : m.emotions)
    emotionNames.push_back(em.code.empty() ? em.name : em.code);
  if (json) {
    nlohmann::json j;
    j["event"] = e.final ? "touch_end" : "update";
    j["touch"] = e.touchNumber;
    j["frames"] = e.touchFrames;
    j["seconds"] = e.touchSeconds;
    if (e.valid) {
      j["emotion"] = emotionNames[size_t(e.emotion)];
      j["emotion_name"] = m.emotions[size_t(e.emotion)].name;
      j["p_emotion"] = e.emotionProbabilities;
      j["p_fused"] = e.fusedProbabilities;
      if (e.gesture >= 0) {
        j["gesture"] = m.gestures[size_t(e.gesture)];
        j["p_gesture"] = e.gestureProbabilities;
      }
    }
    if (e.final && e.truth)
      j["truth"] = {
          {"trial", e.truth->trial}, {"emotion", e.truth->emotion}, {"gesture", e.truth->gesture}};
    std::cout << j.dump() << "\n";
  } else {
    std::cout << (e.final ? "touch " : "  ... ") << e.touchNumber << (e.final ? " ended " : " at ")
              << std::fixed << std::setprecision(2) << e.touchSeconds << " s";
    if (e.valid) {
      const Emotion& em = m.emotions[size_t(e.emotion)];
      std::cout << "  emotion " << em.code << " " << em.name << " "
                << e.fusedProbabilities[size_t(e.emotion)];
      if (e.gesture >= 0)
        std::cout << "  gesture " << m.gestures[size_t(e.gesture)] << " "
                  << e.gestureProbabilities[size_t(e.gesture)];
      std::cout << "  [" << top(e.fusedProbabilities, emotionNames, 3) << "]" << truthText(m, e);
    } else {
      std::cout << "  (too short to decide)";
    }
    std::cout << "\n";
  }
  std::cout.flush();
}

// The decisions against the stream's true labels, when it carried them.
void printScore(const LiveScore& s) {
  if (s.emotionScored + s.gestureScored == 0) return;
  std::cerr << std::fixed << std::setprecision(1) << "live: against the true labels:";
  if (s.emotionScored > 0)
    std::cerr << " emotion " << s.emotionRight << "/" << s.emotionScored << " right ("
              << 100 * s.emotionAccuracy() << "%, " << s.emotionNearMiss << " near misses)";
  if (s.gestureScored > 0)
    std::cerr << (s.emotionScored > 0 ? "," : "") << " gesture " << s.gestureRight << "/"
              << s.gestureScored << " right (" << 100 * s.gestureAccuracy() << "%)";
  std::cerr << "\n";
}

void runLive(const LiveArgs& a) {
  checkOutputFile(a.statsJson, "--stats-json",
                  {a.model});  // before the session, which may run for hours
  auto model = std::make_shared<const LiveModel>(io::loadLiveModel(a.model));
  if (a.alpha < 1 && !model->canFuse())
    throw InputError(a.model,
                     "a model with a gesture recogniser and survey priors for --alpha < 1");
  LiveOptions lo;
  lo.alpha = a.alpha;
  lo.windowSeconds = a.window;
  lo.updateEvery = a.updateEvery;
  lo.minTouchSeconds = a.minTouch;
  lo.segmenter.offsetSeconds = a.offset;
  lo.segmenter.pressureThreshold = a.pressureThreshold;
  lo.segmenter.accelThreshold = a.accelThreshold;
  LiveRecognizer recognizer(model, lo);
  auto receiver = io::FrameReceiver::open(io::StreamAddress::parse(a.listen));
  std::cerr << "live: " << model->description << "\n"
            << "live: listening on " << receiver->describe() << " (" << model->layout.channelCount()
            << " pressure channels" << (model->layout.hasAccelerometer ? " + accelerometer" : "")
            << ", " << model->sampleRate << " Hz)\n";
  std::atomic<bool> stop{false};
  const StopOnSignals stopOnSignals(stop);  // Ctrl-C ends the loop; the summary is still printed
  LiveLoopOptions loop;
  loop.durationSeconds = a.duration;
  loop.idleExitSeconds = a.idleExit;
  loop.stopAtEndOfStream = !a.ignoreEnd;
  LiveScore score;
  const LiveLoopResult r = runLiveLoop(
      *receiver, recognizer, loop,
      [&](const LiveRecognizer& rec, bool updated, double) {
        if (!updated) return;
        const LiveEstimate& e = rec.estimate();
        if (e.final || a.updates) printEstimate(*model, e, a.json);
        if (e.final && e.valid)
          score.add(emotionVerdict(*model, e.emotion, e.truth ? e.truth->emotion : -1),
                    gestureVerdict(*model, e.gesture, e.truth ? e.truth->gesture : -1));
      },
      stop);

  const StreamStats& s = r.stream;
  const double p50 = r.latency.percentile(50) / 1000, p99 = r.latency.percentile(99) / 1000,
               pmax = r.latency.percentile(100) / 1000;
  const double fps = r.seconds > 0 ? double(r.framesProcessed) / r.seconds : 0;
  std::cerr << std::fixed << std::setprecision(3) << "live: " << r.framesProcessed << " frames, "
            << r.touches << " touches, " << r.updates << " updates in " << r.seconds << " s ("
            << std::setprecision(1) << fps << " frames/s)\n"
            << "live: problems: " << s.malformed << " malformed, " << s.truncated << " truncated, "
            << s.outOfOrder << " out of order, " << s.missing << " missing, "
            << s.layoutChanges + r.mismatchedFrames << " wrong channel count, " << s.garbageBytes
            << " garbage bytes\n"
            << std::setprecision(3) << "live: latency frame arrival -> probabilities: p50 " << p50
            << " ms, p99 " << p99 << " ms, max " << pmax << " ms\n";
  printScore(score);
  if (!a.statsJson.empty()) {
    nlohmann::json j;
    j["frames"] = r.framesProcessed;
    j["touches"] = r.touches;
    j["updates"] = r.updates;
    j["seconds"] = r.seconds;
    j["frames_per_second"] = fps;
    j["end_of_stream"] = r.endOfStream;
    j["malformed"] = s.malformed;
    j["truncated"] = s.truncated;
    j["out_of_order"] = s.outOfOrder;
    j["missing"] = s.missing;
    j["layout_changes"] = s.layoutChanges;
    j["mismatched_frames"] = r.mismatchedFrames;
    j["garbage_bytes"] = s.garbageBytes;
    j["latency_ms"] = {{"p50", p50}, {"p99", p99}, {"max", pmax}};
    j["isa"] = isaName(isaLevel());
    if (score.emotionScored + score.gestureScored > 0)
      j["truth"] = {
          {"decisions", score.decisions},          {"emotion_scored", score.emotionScored},
          {"emotion_right", score.emotionRight},   {"emotion_near_miss", score.emotionNearMiss},
          {"gesture_scored", score.gestureScored}, {"gesture_right", score.gestureRight}};
    io::writeFileAtomically(a.statsJson, j.dump(2) + "\n");
  }
}

CommandRegistration liveReg{
    {"live", "Recognise affect from a live frame stream (UDP/TCP/stdin)",
     [](CLI::App& sub) {
       auto a = std::make_shared<LiveArgs>();
       sub.add_option("--model", a->model, "Model bundle from `touchaffect train`")->required();
       sub.add_option("--listen", a->listen, "udp://HOST:PORT, tcp://HOST:PORT or stdio")
           ->capture_default_str();
       sub.add_option("--alpha", a->alpha, "Fusion weight of direct affect (1 = direct)")
           ->transform(numberIn(0, 1))
           ->capture_default_str();
       sub.add_option("--window", a->window, "Feature window in s (0 = the whole touch so far)")
           ->transform(numberIn(0, LiveLimits::maxWindowSeconds, "s"));
       sub.add_option("--update-every", a->updateEvery, "Recompute every N frames")
           ->transform(integerIn(1, LiveLimits::maxUpdateEvery));
       sub.add_option("--min-touch", a->minTouch, "No decision before a touch is this long (s)")
           ->transform(numberIn(0, LiveLimits::maxMinTouchSeconds, "s"))
           ->capture_default_str();
       sub.add_option("--offset", a->offset, "Quiet time (s) that ends a touch")
           ->transform(numberIn(LiveLimits::minOffsetSeconds, LiveLimits::maxOffsetSeconds, "s"))
           ->capture_default_str();
       sub.add_option("--pressure-threshold", a->pressureThreshold,
                      "Readings above baseline that start a touch")
           ->transform(numberIn(LiveLimits::minThreshold, LiveLimits::maxPressureThreshold))
           ->capture_default_str();
       sub.add_option("--accel-threshold", a->accelThreshold, "Motion in g that starts a touch")
           ->transform(numberIn(LiveLimits::minThreshold, LiveLimits::maxAccelThreshold, "g"))
           ->capture_default_str();
       sub.add_option("--duration", a->duration, "Stop after this many seconds (0 = no limit)")
           ->transform(numberIn(0, kMaxSessionSeconds, "s"));
       sub.add_option("--idle-exit", a->idleExit,
                      "Stop after this many seconds without frames, counted from the start or the "
                      "last frame (0 = never)")
           ->transform(numberIn(0, kMaxSessionSeconds, "s"));
       sub.add_flag("--ignore-end", a->ignoreEnd, "Keep listening after an end-of-stream frame");
       sub.add_flag("--updates", a->updates, "Print every update, not only each touch's decision");
       sub.add_flag("--json", a->json, "JSON lines on stdout");
       sub.add_option("--stats-json", a->statsJson, "Write counts and latency percentiles to FILE");
       sub.callback([a] { runLive(*a); });
     },
     60}};

struct StreamArgs {
  StudyChoice study;
  StreamPlayOptions play;
  FollowOptions follow;  // --follow-prompts: play the participant of a recording
};

void runStream(StreamArgs& a) {
  a.play.seed = a.study.simSeed;  // the shuffle's seed too
  checkOutputFile(a.follow.sentLog, "--sent-log", {a.study.path});
  const Study study = openChosenStudy(a.study);
  if (a.follow.prompts.empty()) return void(playStudy(study, a.play));
  a.follow.to = a.play.address;
  a.follow.speed = a.play.speed;
  a.follow.seed = a.study.simSeed;
  a.follow.quiet = a.play.quiet;
  std::atomic<bool> stop{false};
  FollowResult r;
  {
    const StopOnSignals signals(stop);
    r = followPrompts(study, a.follow, stop);
  }
  if (!r.done) throw std::runtime_error("stopped before the recorder said the protocol was done");
}

CommandRegistration streamReg{
    {"stream", "Virtual robot: play a study's trials as a live frame stream",
     [](CLI::App& sub) {
       auto a = std::make_shared<StreamArgs>();
       addStudyArgument(sub, a->study.path);
       sub.add_option("--to,--stream", a->play.address, "udp://HOST:PORT, tcp://HOST:PORT or stdio")
           ->required();
       addStreamPlayOptions(sub, a->play);
       sub.add_option("--rest", a->play.restSeconds, "Rest between trials (s)")
           ->transform(numberIn(0, kMaxRestSeconds, "s"))
           ->capture_default_str();
       sub.add_option("--first", a->play.first, "First trial index")
           ->transform(integerIn(0, kMaxTrialIndex));
       sub.add_flag("--shuffle", a->play.shuffle, "Random order (seeded by --seed)");
       addSimulatedStudyOptions(sub, a->study, "--seed");
       sub.add_flag("--quiet", a->play.quiet, "No per-trial lines on stderr");
       sub.add_option("--follow-prompts", a->follow.prompts,
                      "Play the participant of `record --prompts udp://HOST:PORT`: perform each "
                      "prompt, answer each survey, until the protocol is done");
       sub.add_option("--lead", a->follow.leadSeconds, "Rest before each performance (s)")
           ->transform(numberIn(0, kMaxRestSeconds, "s"))
           ->capture_default_str();
       sub.add_option("--sent-log", a->follow.sentLog,
                      "With --follow-prompts: write every frame sent (binary frames) to FILE");
       sub.callback([a] { runStream(*a); });
     },
     61}};

}  // namespace
}  // namespace ta::app
