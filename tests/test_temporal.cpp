// The temporal model on the raw frames (core/temporal/, docs/haart.md#temporal-model): it sees
// motion that window statistics cannot, is deterministic for a seed whatever the threads, fits
// nothing on the trials it tests, and learns the real HAART gestures.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "core/evaluation/model_selection.hpp"
#include "core/temporal/minirocket.hpp"
#include "core/temporal/temporal_model.hpp"
#include "grid_study.hpp"
#include "io/haart.hpp"

namespace ta {
namespace {

// 4 participants on a 4x4 grid. Gesture "rise" presses ever harder and lets go at once, at an
// irregular rhythm; each "fall" trial is a "rise" trial's frames in reverse order: the same frames,
// so the same window statistics (mean, median, variance, extremes, total variation, spectrum,
// contact counts), but the opposite motion in time.
Study reversedPairsStudy() {
  Study s = testing::gridStudy(4, 4, {"rise", "fall"}, 4);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> period(8, 20), level(60, 140), noise(0, 3);
  const int frames = 160;
  for (int p = 0; p < 4; ++p)
    for (int k = 0; k < 8; ++k) {
      Trial rise;
      rise.participant = p;
      rise.gesture = 0;
      rise.sampleRate = 20;
      rise.pressure = SignalMatrix::Zero(frames, 16);
      float phase = 0, len = period(rng), top = level(rng);
      for (int i = 0; i < frames; ++i) {
        if (++phase >= len) {  // let go, then a new ramp of another length and height
          phase = 0;
          len = period(rng);
          top = level(rng);
        }
        for (int c : {5, 6, 9, 10})
          rise.pressure(i, c) = top * phase / len + noise(rng);
      }
      Trial fall = rise;
      fall.gesture = 1;
      fall.pressure = rise.pressure.colwise().reverse();
      rise.id = "P" + std::to_string(p) + "/rise" + std::to_string(k);
      fall.id = "P" + std::to_string(p) + "/fall" + std::to_string(k);
      s.trials.push_back(rise);
      s.trials.push_back(fall);
    }
  return s;
}

PipelineConfig temporalOnly() {
  PipelineConfig c;
  c.learners.clear();
  c.temporal = true;
  c.rocket.featuresPerKernel = 8;
  return c;
}

TEST(Temporal, SeesTheMotionThatWindowStatisticsLose) {
  const Study s = reversedPairsStudy();
  const auto labels = testing::gestureLabels(s);
  FeatureCache cache(s);
  PipelineConfig forest;
  forest.features = FeatureSet::Grid;
  forest.trees = 100;
  const Evaluation windows = evaluateLopo(s, labels, s.gestures, forest, cache, 1, 2);
  const Evaluation temporal = evaluateLopo(s, labels, s.gestures, temporalOnly(), cache, 1, 2);
  std::printf("reversed pairs, LOPO: window-feature forest %.1f%%, temporal model %.1f%%\n",
              100 * windows.accuracy, 100 * temporal.accuracy);
  EXPECT_EQ(temporal.trials.size(), 64u);
  EXPECT_GE(temporal.accuracy, 0.9);
  EXPECT_LE(windows.accuracy, 0.65);  // chance: 0.5
  // forest+rocket: the window forest's and the temporal model's probabilities averaged.
  PipelineConfig both = forest;
  both.temporal = true;
  both.rocket = temporalOnly().rocket;
  const std::vector<int> train = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  const std::vector<int> test = {16, 17, 18, 19};
  const WindowedFeatures& f = cache.get(both);
  const Eigen::MatrixXf pf = trainAndPredict(f, labels, 2, train, test, forest, 1, 2);
  const Eigen::MatrixXf pt = trainAndPredict(f, labels, 2, train, test, temporalOnly(), 1, 2);
  const Eigen::MatrixXf pb = trainAndPredict(f, labels, 2, train, test, both, 1, 2);
  EXPECT_LT((pb - (pf + pt) / 2).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(pb.row(0).sum(), 1.0, 1e-5);
}

TEST(Temporal, SameSeedSameProbabilitiesOnAnyThreads) {
  const Study s = reversedPairsStudy();
  const auto labels = testing::gestureLabels(s);
  FeatureCache cache(s);
  const Evaluation one = evaluateLopo(s, labels, s.gestures, temporalOnly(), cache, 5, 1);
  const Evaluation two = evaluateLopo(s, labels, s.gestures, temporalOnly(), cache, 5, 2);
  const Evaluation other = evaluateLopo(s, labels, s.gestures, temporalOnly(), cache, 6, 2);
  ASSERT_EQ(one.probabilities.rows(), two.probabilities.rows());
  EXPECT_TRUE((one.probabilities.array() == two.probabilities.array()).all());
  EXPECT_FALSE((one.probabilities.array() == other.probabilities.array()).all());  // seeded
  const Evaluation held1 = evaluateHeldOut(s, labels, s.gestures, {3}, temporalOnly(), cache, 5, 1);
  const Evaluation held2 = evaluateHeldOut(s, labels, s.gestures, {3}, temporalOnly(), cache, 5, 2);
  EXPECT_TRUE((held1.probabilities.array() == held2.probabilities.array()).all());
}

TEST(Temporal, FitsNothingOnTheTestTrials) {
  const Study s = reversedPairsStudy();
  const auto labels = testing::gestureLabels(s);
  std::vector<int> train, test;
  for (size_t i = 0; i < s.trials.size(); ++i)
    (s.trials[i].participant == 3 ? test : train).push_back(int(i));
  // Change one test trial beyond recognition: the fitted transform (standardisation, biases) and
  // every other test trial's probabilities stay the same, bit for bit.
  Study changed = s;
  changed.trials[size_t(test[0])].pressure =
      (s.trials[size_t(test[0])].pressure * 7.0f).colwise().reverse();
  const auto a = studyChannels(s, 2), b = studyChannels(changed, 2);
  std::vector<const ChannelSeries*> trainA, trainB;
  for (int t : train) {
    trainA.push_back(&a[size_t(t)]);
    trainB.push_back(&b[size_t(t)]);
  }
  RocketOptions o;
  o.featuresPerKernel = 8;
  RocketTransform ta, tb;
  ta.fit(trainA, o, 3);
  tb.fit(trainB, o, 3);
  EXPECT_EQ(ta.biases(), tb.biases());
  EXPECT_EQ(ta.channelMean(), tb.channelMean());
  EXPECT_EQ(ta.channelScale(), tb.channelScale());
  EXPECT_EQ(ta.featureCount(), RocketTransform::kKernels * 8 + int(frameChannelNames().size()));
  const Eigen::MatrixXf pa = temporalTrainAndPredict(a, labels, 2, train, test, o, 3, 1);
  const Eigen::MatrixXf pb = temporalTrainAndPredict(b, labels, 2, train, test, o, 3, 1);
  EXPECT_FALSE((pa.row(0).array() == pb.row(0).array()).all());
  EXPECT_TRUE((pa.bottomRows(pa.rows() - 1).array() == pb.bottomRows(pb.rows() - 1).array()).all());
  // And the inner selection never reads the test participant (scrambled recordings and labels).
  ModelSelectionOptions sel;
  sel.featureSets = {FeatureSet::Grid};
  sel.windowSeconds = {0.0};
  sel.trees = {20};
  sel.mtryFactors = {1.0};
  sel.extras.push_back({{}, HyperParameters{}, true, o});
  sel.extras.push_back({{LearnerKind::Forest}, HyperParameters{}, true, o});
  Study scrambled = s;
  std::vector<int> scrambledLabels = labels;
  for (int t : test) {
    scrambled.trials[size_t(t)].pressure.setRandom();
    scrambledLabels[size_t(t)] = 1 - labels[size_t(t)];
  }
  FeatureCache cacheA(s), cacheB(scrambled);
  const ModelSelection ma = selectModel(s, labels, 2, train, sel, cacheA);
  const ModelSelection mb = selectModel(scrambled, scrambledLabels, 2, train, sel, cacheB);
  ASSERT_EQ(ma.candidates.size(), 3u);
  EXPECT_EQ(ma.candidates[1].config.describe(),
            "raw frames, rocket (84 kernels x 8 features, C 0.1)");
  for (size_t i = 0; i < ma.candidates.size(); ++i)
    EXPECT_EQ(ma.candidates[i].accuracy, mb.candidates[i].accuracy) << i;
}

TEST(Temporal, KernelsAreMiniRockets) {
  // Kernel 0 has its 2s at taps 0, 1, 2: on an impulse at 10 the output at t reads x[t + (k-4)d].
  std::vector<float> x(30, 0.0f);
  x[10] = 1;
  const std::vector<float> y = rocketConvolve(x, 0, 2);
  EXPECT_FLOAT_EQ(y[10 + 8], 2.0f);   // tap 0 (offset -8) reads the impulse: weight 2
  EXPECT_FLOAT_EQ(y[10 - 8], -1.0f);  // tap 8 (offset +8): weight -1
  EXPECT_FLOAT_EQ(y[11], 0.0f);       // odd offsets miss it at dilation 2
  std::vector<float> flat(30, 5.0f);
  EXPECT_FLOAT_EQ(rocketConvolve(flat, 17, 1)[15], 0.0f);  // weights sum to zero
}

// Two real participants (train on one, test on the other): the temporal model learns the gestures.
TEST(Temporal, LearnsRealHaartGestures) {
  const char* env = std::getenv("TOUCHAFFECT_HAART");
  const std::string dir = env ? env : TOUCHAFFECT_SOURCE_DIR "/../shared/data/haart";
  if (!io::isHaartFolder(dir)) GTEST_SKIP() << "no HAART folder at " << dir;
  const Study all = io::loadHaart(dir);
  Study two = all;
  two.trials.clear();
  for (const Trial& t : all.trials)
    if (all.participants[size_t(t.participant)] == "P2" ||
        all.participants[size_t(t.participant)] == "P8")
      two.trials.push_back(t);
  ASSERT_GT(two.trials.size(), 150u);
  const auto labels = testing::gestureLabels(two);
  const int p8 = two.participantIndex("P8");
  FeatureCache cache(two);
  const auto start = std::chrono::steady_clock::now();
  PipelineConfig c = temporalOnly();
  const Evaluation e = evaluateHeldOut(two, labels, two.gestures, {p8}, c, cache, 1, 2);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("HAART, trained on P2, tested on P8: temporal model %.1f%% (%zu trials, %.2f s)\n",
              100 * e.accuracy, e.trials.size(), seconds);
  EXPECT_GE(e.accuracy, 0.5);  // chance 14.3%
}

}  // namespace
}  // namespace ta
