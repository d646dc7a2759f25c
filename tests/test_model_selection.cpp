// Model selection and the windowed evaluations on a small synthetic grid study.
#include <gtest/gtest.h>

#include <random>

#include "core/evaluation/model_selection.hpp"
#include "grid_study.hpp"

namespace ta {
namespace {

// 4 participants x 3 gestures x 4 trials on a 4x4 grid: gesture g taps at (g + 1) Hz.
Study syntheticStudy() {
  Study s = testing::gridStudy(4, 4, {"slow", "mid", "fast"}, 4);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0, 2);
  for (int p = 0; p < 4; ++p)
    for (int g = 0; g < 3; ++g)
      for (int k = 0; k < 4; ++k) {
        Trial t;
        t.id = "P" + std::to_string(p) + "g" + std::to_string(g) + "k" + std::to_string(k);
        t.participant = p;
        t.gesture = g;
        t.sampleRate = 20;
        t.pressure = SignalMatrix::Zero(80, 16);
        for (int i = 0; i < 80; ++i) {
          const bool on = std::sin(2 * M_PI * (g + 1) * i / 20.0 + k) > 0;
          for (int c = 5; c < 7; ++c)
            t.pressure(i, c) = (on ? 100.0f : 0.0f) + std::abs(noise(rng));
        }
        t.conditions["cover"] = k % 2 ? "fur" : "none";
        s.trials.push_back(t);
      }
  return s;
}

TEST(ModelSelection, WindowsStayWithTheirTrial) {
  const Study s = syntheticStudy();
  const WindowedFeatures f = windowedFeatures(s, FeatureSet::Grid, 1.0, 0.5);
  // 80 samples at 20 Hz, 20-sample windows every 10: 7 windows per trial.
  ASSERT_EQ(f.rowsOfTrial.size(), s.trials.size());
  for (size_t i = 0; i < s.trials.size(); ++i) {
    EXPECT_EQ(f.rowsOfTrial[i].size(), 7u);
    for (int r : f.rowsOfTrial[i])
      EXPECT_EQ(f.trialOfRow[size_t(r)], int(i));
  }
  const WindowedFeatures whole = windowedFeatures(s, FeatureSet::Grid, 0, 0);
  EXPECT_EQ(whole.x.rows(), Eigen::Index(s.trials.size()));
}

TEST(ModelSelection, NeverReadsTheTestParticipants) {
  Study s = syntheticStudy();
  const auto labels = testing::gestureLabels(s);
  std::vector<int> train;
  for (size_t i = 0; i < s.trials.size(); ++i)
    if (s.trials[i].participant != 3) train.push_back(int(i));
  ModelSelectionOptions o;
  o.featureSets = {FeatureSet::Paper, FeatureSet::Grid};
  o.windowSeconds = {0.0, 1.0};
  o.trees = {20};
  o.mtryFactors = {1.0};
  o.threads = 2;
  FeatureCache cacheA(s);
  const ModelSelection a = selectModel(s, labels, 3, train, o, cacheA);
  // Scramble the test participant's recordings and labels: selection must not change.
  Study scrambled = s;
  std::vector<int> scrambledLabels = labels;
  for (size_t i = 0; i < s.trials.size(); ++i)
    if (s.trials[i].participant == 3) {
      scrambled.trials[i].pressure.setRandom();
      scrambledLabels[i] = (labels[i] + 1) % 3;
    }
  FeatureCache cacheB(scrambled);
  const ModelSelection b = selectModel(scrambled, scrambledLabels, 3, train, o, cacheB);
  ASSERT_EQ(a.candidates.size(), 4u);
  EXPECT_EQ(a.bestIndex, b.bestIndex);
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].accuracy, b.candidates[i].accuracy);
    EXPECT_EQ(a.candidates[i].participantAccuracy.size(), 3u);  // 3 inner folds
  }
  EXPECT_GT(a.candidates[size_t(a.bestIndex)].accuracy, 0.8);  // the tap rate is learnable
}

TEST(ModelSelection, EvaluationsCoverTheRightTrials) {
  const Study s = syntheticStudy();
  const auto labels = testing::gestureLabels(s);
  PipelineConfig c;
  c.features = FeatureSet::Grid;
  c.windowSeconds = 1.0;
  c.trees = 30;
  FeatureCache cache(s);
  const Evaluation held = evaluateHeldOut(s, labels, s.gestures, {0, 2}, c, cache, 1, 2);
  EXPECT_EQ(held.trials.size(), 24u);
  for (int t : held.trials)
    EXPECT_TRUE(s.trials[size_t(t)].participant == 0 || s.trials[size_t(t)].participant == 2);
  EXPECT_EQ(held.byParticipant.size(), 2u);
  EXPECT_DOUBLE_EQ(held.confusion.sum(), 24);
  EXPECT_GT(held.accuracy, 0.8);
  EXPECT_EQ(held.byCondition.at("cover").at("fur").second, 12);
  const Evaluation lopo = evaluateLopo(s, labels, s.gestures, c, cache, 1, 2);
  EXPECT_EQ(lopo.trials.size(), s.trials.size());
  EXPECT_EQ(lopo.byParticipant.size(), 4u);
  const Evaluation pooled = evaluatePooled(s, labels, s.gestures, c, 4, cache, 1, 2);
  EXPECT_EQ(pooled.trials.size(), s.trials.size());
  EXPECT_NEAR(pooled.probabilities.row(0).sum(), 1.0, 1e-4);
  // Same seed, same result on 1 thread.
  const Evaluation again = evaluatePooled(s, labels, s.gestures, c, 4, cache, 1, 1);
  EXPECT_EQ(again.decided, pooled.decided);
}

TEST(ModelSelection, DescribesConfigs) {
  PipelineConfig c;
  c.features = FeatureSet::PaperAndGrid;
  c.windowSeconds = 2;
  c.trees = 300;
  c.mtryFactor = 2;
  EXPECT_EQ(c.describe(), "paper+grid, 2 s windows (1 s hop), 300 trees, mtry 2 x sqrt(p)");
  EXPECT_EQ(c.mtryFor(100), 20);
  EXPECT_EQ(c.mtryFor(1), 1);
}

}  // namespace
}  // namespace ta
