// The GUI's Live mode end to end: app::LiveSession listening on loopback TCP, the virtual robot
// streaming simulated trials into it, the published snapshots showing the incoming frames and
// each finished touch, the same decisions as the frames pushed in-process, and a clean stop.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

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
  EXPECT_GT(snap->latencyP99, 0);

  session.stop();
  EXPECT_FALSE(session.snapshot()->status.empty());
}

TEST(AppLiveSession, BadAddressIsAClearError) {
  const testing::LiveFixture& fx = testing::liveFixture();
  EXPECT_ANY_THROW(app::LiveSession(fx.model, "carrier-pigeon://nowhere"));
}

}  // namespace
}  // namespace ta
