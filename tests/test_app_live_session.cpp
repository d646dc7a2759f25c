// The GUI's Live mode end to end: app::LiveSession listening on loopback TCP, the virtual robot
// streaming simulated trials into it, the published snapshots showing the incoming frames and
// each finished touch, the same decisions as the frames pushed in-process, and a clean stop.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "app/gui/live_demo.hpp"
#include "app/gui/live_panel.hpp"
#include "app/live/session.hpp"
#include "core/live/recognizer.hpp"
#include "core/live/virtual_robot.hpp"
#include "io/stream_transport.hpp"
#include "tests/live_fixture.hpp"

namespace ta {
namespace {

VirtualRobotOptions firstTrials(int n) {
  VirtualRobotOptions vo;
  vo.trials = testing::firstTrials(n);
  return vo;
}

TEST(AppLiveSession, StreamsIntoSnapshotsAndStops) {
  const testing::LiveFixture& fx = testing::liveFixture();
  app::LiveSession session(fx.model, "tcp://127.0.0.1:0");
  ASSERT_GT(session.port(), 0);
  std::atomic<int> published{0};
  session.setOnPublish([&] { ++published; });

  uint64_t framesSent = 0;
  {
    auto out = io::FrameSender::open(
        io::StreamAddress::parse("tcp://127.0.0.1:" + std::to_string(session.port())));
    VirtualRobot robot(fx.study, firstTrials(4));
    Frame f;
    while (robot.next(f))
      out->send(f);
    framesSent = robot.framesSent();
  }  // closing the sender ends the stream

  // The same frames in-process: the touches the session must report.
  LiveRecognizer direct(fx.model);
  std::vector<int> directEmotions;
  {
    VirtualRobot robot(fx.study, firstTrials(4));
    Frame f;
    while (robot.next(f))
      if (direct.push(f) && direct.estimate().final && direct.estimate().valid)
        directEmotions.push_back(direct.estimate().emotion);
  }
  ASSERT_GE(directEmotions.size(), 3u);

  // Liveness only: a slow (sanitizer) build takes longer, the outcome is the same.
  std::shared_ptr<const app::LiveSnapshot> snap;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    snap = session.snapshot();
    if (snap && snap->decisions.size() >= directEmotions.size() &&
        snap->stream.frames + 1 >= framesSent)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(snap);
  EXPECT_GT(published.load(), 0);
  EXPECT_EQ(snap->stream.problems(), 0u);
  EXPECT_EQ(snap->mismatchedFrames, 0u);
  EXPECT_EQ(snap->pressure.size(), fx.study.layout.pressure.size());  // the last frame is shown
  ASSERT_EQ(snap->decisions.size(), directEmotions.size());
  for (size_t i = 0; i < directEmotions.size(); ++i)
    EXPECT_EQ(snap->decisions[i].emotion, directEmotions[i]) << "touch " << i;
  // The virtual robot's frames carry the true labels: every decision is scored against them.
  int right = 0;
  for (const auto& d : snap->decisions) {
    ASSERT_TRUE(d.truth.has_value()) << "touch " << d.touch;
    EXPECT_GE(d.truth->trial, 0);
    EXPECT_LT(d.truth->trial, 4);
    EXPECT_EQ(d.truth->emotion, fx.study.trials[size_t(d.truth->trial)].emotion);
    right += d.emotion == d.truth->emotion;
  }
  EXPECT_EQ(snap->score.decisions, int(directEmotions.size()));
  EXPECT_EQ(snap->score.emotionScored, int(directEmotions.size()));
  EXPECT_EQ(snap->score.emotionRight, right);
  EXPECT_GT(snap->latencyP99, 0);

  session.stop();
  EXPECT_FALSE(session.snapshot()->status.empty());
}

// "Save session": one row per decision with the true labels and the verdicts, read back as a
// user's spreadsheet would; a session without labels leaves those columns empty.
TEST(AppLiveSession, SavedSessionCarriesTheTrueLabels) {
  const testing::LiveFixture& fx = testing::liveFixture();
  app::LiveReplayOptions ro;
  ro.trials = testing::firstTrials(6);
  ro.stopFraction = 1.0;
  ro.measureLatency = false;
  const auto snap = app::replayLive(fx.study, fx.model, ro);
  ASSERT_GE(snap->decisions.size(), 4u);
  const auto dir =
      std::filesystem::temp_directory_path() / ("ta_live_csv_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "session.csv").string();
  EXPECT_NE(app::saveSession(*snap, path).find("saved"), std::string::npos);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "touch,seconds,emotion,gesture,probability,true_trial,true_emotion,true_gesture,"
            "emotion_verdict,gesture_verdict");
  int rows = 0, right = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');)
      f.push_back(x);
    ASSERT_EQ(f.size(), 10u) << line;
    const auto& d = snap->decisions[size_t(rows)];
    const Trial& t = fx.study.trials[size_t(std::stoi(f[5]))];
    EXPECT_EQ(std::stoi(f[5]), d.truth->trial);
    EXPECT_EQ(f[6], fx.study.emotions[size_t(t.emotion)].name);
    EXPECT_EQ(f[7], fx.study.gestures[size_t(t.gesture)]);
    EXPECT_EQ(f[8] == "right", f[2] == f[6]) << line;
    EXPECT_TRUE(f[8] == "right" || f[8] == "near miss" || f[8] == "wrong") << line;
    EXPECT_EQ(f[9] == "right", f[3] == f[7]) << line;
    right += f[8] == "right";
    ++rows;
  }
  EXPECT_EQ(rows, int(snap->decisions.size()));
  EXPECT_EQ(right, snap->score.emotionRight);

  views::LiveSnapshot unlabelled = *snap;
  for (auto& d : unlabelled.decisions)
    d.truth.reset();
  app::saveSession(unlabelled, path);
  std::ifstream in2(path);
  std::getline(in2, line);
  std::getline(in2, line);
  EXPECT_EQ(line.substr(line.size() - 5), ",,,,,") << line;
  std::filesystem::remove_all(dir);
}

TEST(AppLiveSession, BadAddressIsAClearError) {
  const testing::LiveFixture& fx = testing::liveFixture();
  EXPECT_ANY_THROW(app::LiveSession(fx.model, "carrier-pigeon://nowhere"));
}

}  // namespace
}  // namespace ta
