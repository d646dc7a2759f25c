// Touch segmentation: onset/offset with hysteresis, debounce, pauses inside a touch, baselines.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/live/segmenter.hpp"

namespace ta {
namespace {

constexpr double kRate = 50;

// Pushes a frame with every channel at `level` over `offset`, accel at rest + `shake`.
struct Driver {
  Segmenter seg;
  std::vector<SegmenterEvent> events;
  std::vector<float> p = std::vector<float>(8, 0);
  float a[3] = {0, 0, 1};
  int64_t n = 0;
  std::mt19937 rng{7};
  float noise = 0;

  explicit Driver(SegmenterOptions o = testOptions()) : seg(o) {}
  static SegmenterOptions testOptions() {
    SegmenterOptions o;
    o.pressureThreshold = 40;
    o.offsetSeconds = 0.6;  // 30 frames
    return o;
  }
  void frames(int count, float level, float shake = 0, float offset = 0) {
    std::normal_distribution<float> g(0, 1);
    for (int i = 0; i < count; ++i, ++n) {
      for (size_t c = 0; c < p.size(); ++c)
        p[c] = offset + (c == 2 ? level : level * 0.3f) + noise * std::abs(g(rng));
      float acc[3] = {a[0] + shake * float(i % 2 ? 1 : -1), a[1], a[2]};
      auto e = seg.push(p.data(), int(p.size()), acc, 3, double(n) / kRate);
      if (e.kind != SegmenterEvent::None) events.push_back(e);
    }
  }
};

TEST(Segmenter, FindsOnsetAndOffsetOfOneTouch) {
  Driver d;
  d.frames(100, 0);    // 2 s idle
  d.frames(200, 300);  // 4 s touch, frames 100..299
  d.frames(100, 0);
  ASSERT_EQ(d.events.size(), 2u);
  EXPECT_EQ(d.events[0].kind, SegmenterEvent::Onset);
  EXPECT_EQ(d.events[0].startFrame, 100);
  EXPECT_EQ(d.events[1].kind, SegmenterEvent::Offset);
  EXPECT_EQ(d.events[1].startFrame, 100);
  EXPECT_EQ(d.events[1].endFrame, 299);
  EXPECT_FALSE(d.seg.touching());
}

// The stream ends during a touch: finish() gives the Offset that quiet frames would have given.
TEST(Segmenter, FinishEndsAnOpenTouchAsQuietFramesWould) {
  Driver open, quiet;
  for (Driver* d : {&open, &quiet}) {
    d->frames(100, 0);
    d->frames(150, 300);  // frames 100..249
    d->frames(10, 0);     // 0.2 s of quiet: shorter than the offset time
  }
  quiet.frames(100, 0);
  ASSERT_EQ(quiet.events.size(), 2u);
  const SegmenterEvent end = open.seg.finish();
  EXPECT_EQ(end.kind, SegmenterEvent::Offset);
  EXPECT_EQ(end.startFrame, quiet.events[1].startFrame);
  EXPECT_EQ(end.endFrame, quiet.events[1].endFrame);
  EXPECT_FALSE(open.seg.touching());
  EXPECT_EQ(open.seg.finish().kind, SegmenterEvent::None);  // nothing open any more
}

TEST(Segmenter, OnsetWaitsForTheDebounceTime) {
  SegmenterOptions o = Driver::testOptions();
  o.onsetSeconds = 0.1;  // 5 frames
  Driver d(o);
  d.frames(10, 0);
  d.frames(3, 300);  // a blip shorter than the debounce
  d.frames(10, 0);
  EXPECT_TRUE(d.events.empty());
  d.frames(10, 300);
  ASSERT_EQ(d.events.size(), 1u);
  EXPECT_EQ(d.events[0].startFrame, 23);  // dates back to the run's first frame
}

TEST(Segmenter, PausesShorterThanOffsetTimeDoNotSplitATouch) {
  Driver d;  // offsetSeconds 0.6 = 30 frames
  d.frames(50, 0);
  for (int tap = 0; tap < 5; ++tap) {
    d.frames(5, 400);
    d.frames(20, 0);  // 0.4 s between taps
  }
  d.frames(60, 0);
  ASSERT_EQ(d.events.size(), 2u);
  EXPECT_EQ(d.events[1].startFrame, 50);
  EXPECT_EQ(d.events[1].endFrame, 50 + 4 * 25 + 4);
}

TEST(Segmenter, HysteresisKeepsATouchBetweenOffAndOnLevels) {
  Driver d;  // on at 40 readings above baseline, off below 20
  d.frames(50, 0);
  d.frames(10, 100);
  d.frames(100, 25);  // between off and on: still touching
  EXPECT_TRUE(d.seg.touching());
  d.frames(100, 10);  // below off
  EXPECT_FALSE(d.seg.touching());
  ASSERT_EQ(d.events.size(), 2u);
  EXPECT_EQ(d.events[1].endFrame, 159);
  // The same level 25 from idle never starts a touch.
  d.events.clear();
  d.frames(200, 25);
  EXPECT_TRUE(d.events.empty());
}

TEST(Segmenter, AccelerometerAloneStartsATouch) {
  Driver d;
  d.frames(50, 0);
  d.frames(50, 0, 0.3f);  // shaking the robot (TOSS, SWING) without pressure
  d.frames(50, 0);
  ASSERT_EQ(d.events.size(), 2u);
  EXPECT_EQ(d.events[0].startFrame, 50);
  EXPECT_EQ(d.events[1].endFrame, 99);
}

TEST(Segmenter, SensorOffsetAndRestPoseAreNotTouch) {
  Driver d;
  d.a[0] = 0.3f;  // robot tilted: gravity not on z
  d.frames(20, 0, 0, 0);
  // A sensor offset that appears slowly (drift): the idle baseline follows it.
  for (int step = 1; step <= 60; ++step)
    d.frames(10, 0, 0, float(step));  // 60 readings in 12 s
  EXPECT_TRUE(d.events.empty());
  d.frames(50, 200, 0, 60);
  EXPECT_EQ(d.events.size(), 1u);
}

TEST(Segmenter, NoiseBelowThresholdIsIgnored) {
  Driver d;
  d.noise = 5;  // |N(0,5)|: rarely above 20, never 40 for long
  d.frames(2000, 0);
  EXPECT_TRUE(d.events.empty());
}

TEST(Segmenter, ARestingPoseChangeEndsAsMotionDecays) {
  Driver d;
  d.frames(50, 0);
  d.a[0] = 0.5f;  // lifted and set down tilted: a step in the accelerometer
  d.frames(150, 0);
  ASSERT_EQ(d.events.size(), 2u);
  EXPECT_EQ(d.events[0].startFrame, 50);
  EXPECT_LT(d.events[1].endFrame, 50 + 75);  // motion fades with the 0.5 s low-pass
}

TEST(Segmenter, StreamStartingMidTouchStillSeesTheTouch) {
  Driver d;
  d.frames(100, 300);
  d.frames(100, 0);
  ASSERT_EQ(d.events.size(), 2u);
  EXPECT_EQ(d.events[0].startFrame, 0);
}

}  // namespace
}  // namespace ta
