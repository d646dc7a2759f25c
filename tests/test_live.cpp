// Live recognition end to end over loopback: virtual robot -> UDP/TCP -> live recogniser, the model
// bundle, and the `touchaffect train | stream | live` commands.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <thread>

#include "core/error.hpp"
#include "core/live/recognizer.hpp"
#include "core/live/truth.hpp"
#include "core/live/virtual_robot.hpp"
#include "core/simulator/simulator.hpp"
#include "io/atomic_file.hpp"
#include "io/live_model.hpp"
#include "io/stream_transport.hpp"
#include "tests/live_fixture.hpp"

namespace ta {
namespace {

using Fixture = testing::LiveFixture;
const Fixture& fixture() {
  return testing::liveFixture();
}
std::vector<int> someTrials(int n) {
  return testing::firstTrials(n);
}

struct Decision {
  int touch;
  int emotion, gesture;
  std::vector<float> probabilities;
  int trueEmotion;
};

// Feeds frames to a recogniser, collecting each touch's final decision and the trial it overlaps.
struct Collector {
  LiveRecognizer recognizer;
  std::vector<Decision> decisions;
  int updates = 0;
  explicit Collector(std::shared_ptr<const LiveModel> m) : recognizer(std::move(m)) {}
  void push(const Frame& f, int trueEmotion) {
    if (!recognizer.push(f)) return;
    ++updates;
    const LiveEstimate& e = recognizer.estimate();
    if (e.final && e.valid)
      decisions.push_back({e.touchNumber, e.emotion, e.gesture, e.fusedProbabilities, trueEmotion});
  }
};

TEST(LiveRecognizer, DecidesEveryTrialOfTheVirtualRobot) {
  const Fixture& fx = fixture();
  VirtualRobotOptions vo;
  vo.trials = someTrials(12);
  VirtualRobot robot(fx.study, vo);
  Collector c(fx.model);
  Frame f;
  int lastTrial = -1;
  while (robot.next(f)) {
    if (robot.currentTrial() >= 0) lastTrial = robot.currentTrial();
    c.push(f, lastTrial >= 0 ? fx.study.trials[size_t(lastTrial)].emotion : -1);
  }
  // Every trial that touches the sensors is found; some gestures with long pauses split in two.
  EXPECT_GE(c.decisions.size(), 10u);
  EXPECT_LE(c.decisions.size(), 24u);
  EXPECT_GT(c.updates, int(c.decisions.size()) * 10);  // probabilities update during touches
  int correct = 0;
  for (const Decision& d : c.decisions) {
    ASSERT_EQ(d.probabilities.size(), 9u);
    EXPECT_NEAR(std::accumulate(d.probabilities.begin(), d.probabilities.end(), 0.0f), 1.0f, 1e-4);
    correct += d.emotion == d.trueEmotion;
  }
  // Trained on these very trials: far above chance (1/9) even with segmentation differences.
  EXPECT_GT(double(correct) / double(c.decisions.size()), 0.4);
}

// The virtual robot's frames carry their trial's labels; each final decision names the trial most
// of its touch's frames came from, with that trial's emotion and gesture.
TEST(LiveTruth, EachDecisionCarriesTheTrialItsTouchPlayed) {
  const Fixture& fx = fixture();
  VirtualRobotOptions vo;
  vo.trials = someTrials(8);
  for (bool labelled : {true, false}) {
    vo.truth = labelled;
    VirtualRobot robot(fx.study, vo);
    LiveRecognizer r(fx.model);
    Frame f;
    int lastTrial = -1, decisions = 0;
    LiveScore score;
    while (robot.next(f)) {
      if (robot.currentTrial() >= 0) lastTrial = robot.currentTrial();
      EXPECT_EQ(f.truth.has_value(), labelled && robot.currentTrial() >= 0);
      if (!r.push(f) || !r.estimate().final || !r.estimate().valid) continue;
      ++decisions;
      const LiveEstimate& e = r.estimate();
      const Trial& t = fx.study.trials[size_t(lastTrial)];
      score.add(emotionVerdict(*fx.model, e.emotion, e.truth ? e.truth->emotion : -1),
                gestureVerdict(*fx.model, e.gesture, e.truth ? e.truth->gesture : -1));
      if (!labelled) {
        EXPECT_FALSE(e.truth.has_value());
        continue;
      }
      ASSERT_TRUE(e.truth.has_value()) << "touch " << e.touchNumber;
      EXPECT_EQ(e.truth->trial, lastTrial);  // a touch ends in rest after its own trial
      EXPECT_EQ(e.truth->emotion, t.emotion);
      EXPECT_EQ(e.truth->gesture, t.gesture);
    }
    ASSERT_GE(decisions, 6);
    EXPECT_EQ(score.decisions, decisions);
    EXPECT_EQ(score.emotionScored, labelled ? decisions : 0);
    EXPECT_EQ(score.gestureScored, labelled ? decisions : 0);
    if (labelled) {
      EXPECT_GT(score.emotionRight, 0);  // trained on these trials
    }
  }
}

TEST(LiveTruth, VerdictsAndVotes) {
  const LiveModel& m = *fixture().model;
  ASSERT_TRUE(m.emotionsOnAffectGrid);
  const int centre = [&] {
    for (int i = 0; i < int(m.emotions.size()); ++i)
      if (m.emotions[size_t(i)].valence == 0 && m.emotions[size_t(i)].arousal == 0) return i;
    return -1;
  }();
  ASSERT_GE(centre, 0);
  for (int i = 0; i < int(m.emotions.size()); ++i)  // every cell is a neighbour of the centre
    EXPECT_EQ(emotionVerdict(m, i, centre), i == centre ? Verdict::Right : Verdict::NearMiss);
  int corners = 0;
  for (int i = 0; i < int(m.emotions.size()); ++i)
    for (int j = 0; j < int(m.emotions.size()); ++j) {
      const Emotion &a = m.emotions[size_t(i)], &b = m.emotions[size_t(j)];
      if (std::abs(a.valence - b.valence) == 2 || std::abs(a.arousal - b.arousal) == 2) {
        EXPECT_EQ(emotionVerdict(m, i, j), Verdict::Wrong);
        ++corners;
      }
    }
  EXPECT_GT(corners, 0);
  EXPECT_EQ(emotionVerdict(m, 0, -1), Verdict::Unknown);
  EXPECT_EQ(emotionVerdict(m, 0, int(m.emotions.size())), Verdict::Unknown);  // not the model's
  EXPECT_EQ(gestureVerdict(m, 2, 2), Verdict::Right);
  EXPECT_EQ(gestureVerdict(m, 2, 3), Verdict::Wrong);
  EXPECT_EQ(gestureVerdict(m, 2, 9999), Verdict::Unknown);

  TruthVotes v;
  EXPECT_FALSE(v.winner().has_value());
  v.add(std::nullopt);
  v.add(FrameTruth{1, 2, 3});
  v.add(FrameTruth{4, 5, 6});
  v.add(FrameTruth{4, 5, 6});
  v.add(std::nullopt);
  EXPECT_EQ(v.winner(), (FrameTruth{4, 5, 6}));
  LiveScore s;
  EXPECT_TRUE(std::isnan(s.emotionAccuracy()));
  s.add(Verdict::Right, Verdict::Wrong);
  s.add(Verdict::NearMiss, Verdict::Unknown);
  EXPECT_DOUBLE_EQ(s.emotionAccuracy(), 0.5);
  EXPECT_EQ(s.emotionNearMiss, 1);
  EXPECT_DOUBLE_EQ(s.gestureAccuracy(), 0.0);
  EXPECT_EQ(s.gestureScored, 1);
}

TEST(LiveRecognizer, IgnoresFramesWithTheWrongChannelCount) {
  Collector c(fixture().model);
  Frame f;
  f.pressure.assign(10, 500.0f);
  f.accel = {0, 0, 1};
  for (int i = 0; i < 100; ++i) {
    f.sequence = uint32_t(i);
    f.timestampUs = uint64_t(i) * 20000;
    c.push(f, -1);
  }
  EXPECT_EQ(c.recognizer.mismatchedFrames(), 100u);
  EXPECT_EQ(c.recognizer.estimate().touchNumber, 0);
}

// Plays `trials` through a real socket and returns the decisions on the receiving side.
struct NetResult {
  std::vector<Decision> decisions;
  StreamStats stats;
  uint64_t framesSent = 0, framesReceived = 0;
};

// No wall-clock pacing and no deadline on the whole run, so a slow build (TSan, ~10x) changes the
// duration, never the outcome: TCP flow-controls itself; over UDP the sender keeps at most
// `window` frames ahead of what the receiver has taken (acknowledged through `received`), so the
// socket buffer never overflows however slowly the recogniser runs. A frame the kernel drops
// anyway stalls the window, and the sender goes on after kStall. The only timeout is for
// liveness: no frame at all for kSilence fails the test instead of hanging it.
constexpr auto kStall = std::chrono::milliseconds(500);
constexpr auto kSilence = std::chrono::seconds(120);

NetResult playOverNetwork(const std::string& scheme, int trials, uint64_t window) {
  const Fixture& fx = fixture();
  auto receiver = io::FrameReceiver::open(io::StreamAddress::parse(scheme + "://127.0.0.1:0"));
  const std::string address = scheme + "://127.0.0.1:" + std::to_string(receiver->port());
  NetResult r;
  std::atomic<bool> done{false};
  std::atomic<uint64_t> received{0};
  std::thread sender([&] {
    VirtualRobotOptions vo;
    vo.trials = someTrials(trials);
    VirtualRobot robot(fx.study, vo);
    auto out = io::FrameSender::open(io::StreamAddress::parse(address));
    Frame f;
    while (robot.next(f)) {
      if (window > 0) {
        uint64_t seen = received.load();
        auto since = std::chrono::steady_clock::now();
        while (robot.framesSent() > seen + window) {
          std::this_thread::sleep_for(std::chrono::microseconds(200));
          const uint64_t now = received.load();
          if (now != seen) {
            seen = now;
            since = std::chrono::steady_clock::now();
          } else if (std::chrono::steady_clock::now() - since > kStall) {
            break;  // a frame was dropped: it will never be acknowledged
          }
        }
      }
      out->send(f);
    }
    r.framesSent = robot.framesSent();
    done = true;
  });
  Collector c(fx.model);
  std::vector<io::ReceivedFrame> batch;
  bool ended = false;
  auto lastFrame = std::chrono::steady_clock::now();
  while (!ended) {
    batch.clear();
    receiver->receive(batch, 50);
    if (!batch.empty()) lastFrame = std::chrono::steady_clock::now();
    for (auto& rf : batch) {
      ++r.framesReceived;
      received.store(r.framesReceived);
      if (rf.frame.type == FrameType::EndOfStream) ended = true;
      c.push(rf.frame, -1);
    }
    if (done && batch.empty() && scheme == "udp") break;  // the end frame itself may be lost
    if (std::chrono::steady_clock::now() - lastFrame > kSilence) {
      ADD_FAILURE() << scheme << ": no frame for " << kSilence.count() << " s after "
                    << r.framesReceived << " frames";
      break;
    }
  }
  sender.join();
  r.decisions = c.decisions;
  r.stats = receiver->stats();
  return r;
}

TEST(LiveOverLoopback, TcpIsLosslessAndMatchesTheInProcessResult) {
  const NetResult net = playOverNetwork("tcp", 6, 0);  // TCP: no window, its own flow control
  EXPECT_EQ(net.framesReceived, net.framesSent);
  EXPECT_EQ(net.stats.problems(), 0u);
  // The same frames pushed directly give the same decisions, bit for bit.
  VirtualRobotOptions vo;
  vo.trials = someTrials(6);
  VirtualRobot robot(fixture().study, vo);
  Collector direct(fixture().model);
  Frame f;
  while (robot.next(f))
    direct.push(f, -1);
  ASSERT_EQ(net.decisions.size(), direct.decisions.size());
  ASSERT_GE(net.decisions.size(), 5u);
  for (size_t i = 0; i < net.decisions.size(); ++i) {
    EXPECT_EQ(net.decisions[i].emotion, direct.decisions[i].emotion);
    EXPECT_EQ(net.decisions[i].probabilities, direct.decisions[i].probabilities);
  }
}

TEST(LiveOverLoopback, UdpDeliversAndAccountsForEveryFrame) {
  const NetResult net = playOverNetwork("udp", 4, 32);
  ASSERT_GT(net.framesReceived, 0u);
  // Whatever the kernel dropped is counted as missing, never silently lost.
  EXPECT_GE(net.framesReceived + net.stats.missing + 1, net.framesSent);
  EXPECT_EQ(net.stats.malformed, 0u);
  EXPECT_GE(net.decisions.size(), 3u);
}

TEST(LiveOverLoopback, MalformedBytesOverTcpAreCountedAndSkipped) {
  auto receiver = io::FrameReceiver::open(io::StreamAddress::parse("tcp://127.0.0.1:0"));
  const auto address =
      io::StreamAddress::parse("tcp://127.0.0.1:" + std::to_string(receiver->port()));
  std::thread sender([&] {
    auto out = io::FrameSender::open(address);
    Frame f;
    f.pressure.assign(56, 1.0f);
    f.accel = {0, 0, 1};
    f.flags = kFrameFlagRestart;
    out->send(f);
    out->sendRaw({'g', 'a', 'r', 'b', 'a', 'g', 'e'});
    f.flags = 0;
    f.sequence = 1;
    std::vector<uint8_t> bad = encodeFrame(f);
    bad[30] ^= 1;  // CRC mismatch
    out->sendRaw(bad);
    f.sequence = 3;
    out->send(f);
    f.sequence = 2;  // late
    out->send(f);
    f.sequence = 4;
    std::vector<uint8_t> cut = encodeFrame(f);
    cut.resize(cut.size() / 2);  // the connection closes mid-frame
    out->sendRaw(cut);
  });
  std::vector<io::ReceivedFrame> got;
  // Liveness only: the loop ends as soon as everything arrived, however slow the build.
  const auto deadline = std::chrono::steady_clock::now() + kSilence;
  while (std::chrono::steady_clock::now() < deadline) {
    receiver->receive(got, 20);
    if (receiver->connections() == 1 && receiver->stats().truncated == 1) break;
  }
  sender.join();
  const StreamStats s = receiver->stats();
  EXPECT_EQ(got.size(), 2u);  // seq 0 and 3
  // The garbage and the corrupt frame right after it form one run of skipped bytes.
  EXPECT_EQ(s.malformed, 1u);
  EXPECT_EQ(s.garbageBytes, 7u + 24 + 4 * 59 + 4);
  EXPECT_EQ(s.missing, 2u);
  EXPECT_EQ(s.outOfOrder, 1u);
  EXPECT_EQ(s.truncated, 1u);
}

TEST(StreamAddress, ParsesAndRejects) {
  EXPECT_EQ(io::StreamAddress::parse("udp://127.0.0.1:9750").port, 9750);
  EXPECT_EQ(io::StreamAddress::parse("tcp://localhost:1").kind, io::StreamAddress::Kind::Tcp);
  EXPECT_EQ(io::StreamAddress::parse("-").kind, io::StreamAddress::Kind::Stdio);
  for (const char* bad : {"udp://127.0.0.1", "http://x:1", "tcp://:80", "udp://1.2.3.4:99999",
                          "udp://not-an-ip:80", "9750", "tcp://127.0.0.1:8a"})
    EXPECT_THROW(io::StreamAddress::parse(bad), InputError) << bad;
}

TEST(LiveModelFile, RoundTripsAndRejectsCorruption) {
  const LiveModel& m = *fixture().model;
  const std::string bytes = io::serializeLiveModel(m);
  const LiveModel back = io::deserializeLiveModel(bytes, "model");
  EXPECT_EQ(back.layout.channelCount(), m.layout.channelCount());
  EXPECT_EQ(back.gestures, m.gestures);
  EXPECT_EQ(back.emotion.serialize(), m.emotion.serialize());
  EXPECT_EQ(back.canFuse(), m.canFuse());
  std::string cut = bytes.substr(0, bytes.size() / 2);
  EXPECT_THROW(io::deserializeLiveModel(cut, "cut"), InputError);
  std::string flipped = bytes;
  flipped[bytes.size() / 3] ^= 0x10;
  EXPECT_THROW(io::deserializeLiveModel(flipped, "flipped"), InputError);
  EXPECT_THROW(io::deserializeLiveModel("hello", "foreign"), InputError);
}

TEST(EarlyRecognition, AccuracyPerFractionIsMeasured) {
  EarlyRecognitionOptions o;
  o.folds = 3;
  o.forest.trees = 20;
  o.fractions = {0.1, 1.0};
  const EarlyRecognitionResult r = earlyRecognition(fixture().study, o);
  ASSERT_EQ(r.emotionAccuracy.size(), 2u);
  ASSERT_EQ(r.gestureAccuracy.size(), 2u);
  EXPECT_LT(r.meanSecondsSeen[0], r.meanSecondsSeen[1] * 0.2);
  for (double a : r.emotionAccuracy)
    EXPECT_TRUE(a >= 0 && a <= 1);
  // Whole trials: clearly above chance (out-of-fold).
  EXPECT_GT(r.emotionAccuracy[1], r.emotionChance * 1.5);
  EXPECT_GT(r.gestureAccuracy[1], r.gestureChance * 2);
}

// The commands, end to end: train a bundle, stream text frames through a pipe into `live`.
TEST(LiveCommands, TrainStreamLiveOverStdio) {
  const std::string exe = TOUCHAFFECT_BINARY;
  if (exe.empty() || !std::filesystem::exists(exe)) GTEST_SKIP() << "touchaffect not built";
  const auto dir = std::filesystem::temp_directory_path() / ("ta_live_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string model = (dir / "m.talive").string(), out = (dir / "out.txt").string(),
                    stats = (dir / "stats.json").string();
  // The forest (a version-1 bundle) and another learner (version 2) recognise the same stream.
  for (const std::string learner : {"forest", "knn"}) {
    SCOPED_TRACE(learner);
    ASSERT_EQ(std::system((exe + " train --participants 2 --trees 20 --learner " + learner +
                           " -o " + model + " 2>/dev/null")
                              .c_str()),
              0);
    const std::string pipeline =
        exe + " stream --participants 2 --count 3 --speed 0 --quiet --to stdio | " + exe +
        " live --model " + model + " --listen stdio --json --stats-json " + stats + " > " + out +
        " 2>/dev/null";
    ASSERT_EQ(std::system(pipeline.c_str()), 0);
    std::ifstream in(out);
    std::string line;
    int ends = 0;
    while (std::getline(in, line))
      ends += line.find("\"touch_end\"") != std::string::npos;
    EXPECT_GE(ends, 3);
    const std::string s = io::readFile(stats);
    EXPECT_NE(s.find("\"malformed\": 0"), std::string::npos) << s;
    EXPECT_NE(s.find("\"p99\""), std::string::npos);
  }
  // A model file that is not one: exit code 1 with a message, never a crash.
  io::writeFileAtomically(model, "not a model");
  EXPECT_EQ(
      WEXITSTATUS(std::system(
          (exe + " live --model " + model + " --listen stdio < /dev/null 2>/dev/null").c_str())),
      1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ta
