// Explaining the results: per-class metrics and confused pairs against hand-computed answers,
// readable feature names, importance on data whose informative feature is known, and on the
// simulated study the sensor group that the simulator makes carry the emotion ranks on top.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "core/evaluation/analysis.hpp"
#include "core/evaluation/class_metrics.hpp"
#include "core/evaluation/cv.hpp"
#include "core/evaluation/importance.hpp"
#include "core/simulator/model.hpp"
#include "simulated_truth.hpp"

namespace {

TEST(ClassMetrics, MatchHandComputedAnswers) {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 0,  //
      1, 2, 1,   //
      0, 2, 3;
  const ta::ClassMetrics m = ta::classMetrics(c);
  EXPECT_DOUBLE_EQ(m.samples, 14);
  EXPECT_NEAR(m.accuracy, 9.0 / 14, 1e-12);
  EXPECT_NEAR(m.precision[0], 0.8, 1e-12);
  EXPECT_NEAR(m.precision[1], 0.4, 1e-12);
  EXPECT_NEAR(m.precision[2], 0.75, 1e-12);
  EXPECT_NEAR(m.recall[0], 0.8, 1e-12);
  EXPECT_NEAR(m.recall[1], 0.5, 1e-12);
  EXPECT_NEAR(m.recall[2], 0.6, 1e-12);
  EXPECT_NEAR(m.f1[1], 0.4 / 0.9, 1e-12);
  EXPECT_NEAR(m.f1[2], 0.9 / 1.35, 1e-12);
  EXPECT_NEAR(m.macroF1, (0.8 + 0.4 / 0.9 + 0.9 / 1.35) / 3, 1e-12);
  EXPECT_NEAR(m.balancedAccuracy, (0.8 + 0.5 + 0.6) / 3, 1e-12);
  // p_o = 126/196, p_e = (5*5 + 4*5 + 5*4)/196 = 65/196.
  EXPECT_NEAR(m.kappa, 61.0 / 131.0, 1e-12);
  EXPECT_EQ(m.support, (std::vector<double>{5, 4, 5}));
}

TEST(ClassMetrics, ClassWithoutSamplesIsLeftOutOfTheAverages) {
  Eigen::MatrixXd c(3, 3);
  c << 2, 0, 1,  //
      0, 3, 0,   //
      0, 0, 0;
  const ta::ClassMetrics m = ta::classMetrics(c);
  EXPECT_TRUE(std::isnan(m.recall[2]));
  EXPECT_DOUBLE_EQ(m.precision[2], 0);
  EXPECT_TRUE(std::isnan(m.f1[2]));
  EXPECT_NEAR(m.macroF1, (0.8 + 1.0) / 2, 1e-12);
  EXPECT_NEAR(m.balancedAccuracy, (2.0 / 3 + 1.0) / 2, 1e-12);
  // A class never decided has NaN precision; an empty matrix has NaN summaries.
  Eigen::MatrixXd d(2, 2);
  d << 1, 0, 1, 0;
  EXPECT_TRUE(std::isnan(ta::classMetrics(d).precision[1]));
  EXPECT_TRUE(std::isnan(ta::classMetrics(Eigen::MatrixXd::Zero(2, 2)).kappa));
  // Chance-level agreement: kappa 0.
  Eigen::MatrixXd e(2, 2);
  e << 1, 1, 1, 1;
  EXPECT_NEAR(ta::classMetrics(e).kappa, 0.0, 1e-12);
}

TEST(ClassMetrics, MostConfusedPairsCountBothDirections) {
  const std::vector<int> truth = {0, 0, 1, 1, 2, 2, 0};
  const std::vector<int> decided = {1, 1, 0, 2, 2, -1, 2};
  const auto pairs = ta::mostConfusedPairs(truth, decided, 3, 10);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].a, 0);
  EXPECT_EQ(pairs[0].b, 1);
  EXPECT_DOUBLE_EQ(pairs[0].aAsB, 2);
  EXPECT_DOUBLE_EQ(pairs[0].bAsA, 1);
  EXPECT_DOUBLE_EQ(pairs[0].shareOfErrors, 0.6);
  EXPECT_EQ(pairs[0].samples, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(pairs[1].a, 0);  // ties keep index order: (0, 2) before (1, 2)
  EXPECT_EQ(pairs[1].b, 2);
  EXPECT_DOUBLE_EQ(pairs[1].shareOfErrors, 0.2);
  EXPECT_EQ(pairs[2].a, 1);
  EXPECT_EQ(ta::mostConfusedPairs(truth, decided, 3, 1).size(), 1u);
}

TEST(FeatureNames, ReadableWithSensorAndStatistic) {
  const ta::FeatureInfo a = ta::describeFeature("fsr2_var");
  EXPECT_EQ(a.name, "fsr2.variance");
  EXPECT_EQ(a.sensor, "fsr2");
  EXPECT_EQ(a.group, "pressure");
  EXPECT_EQ(a.statistic, "variance");
  const ta::FeatureInfo b = ta::describeFeature("accz_fft_peak_hz");
  EXPECT_EQ(b.name, "accel.z.fft_peak_freq");
  EXPECT_EQ(b.group, "accelerometer");
  EXPECT_EQ(ta::describeFeature("accx_fft_peak").statistic, "fft_peak");
  EXPECT_EQ(ta::describeFeature("fsr1_tv").name, "fsr1.total_variation");
  const ta::FeatureInfo g = ta::describeFeature("grid_flux_mean");
  EXPECT_EQ(g.name, "grid.flux.mean");
  EXPECT_EQ(g.group, "grid");
  EXPECT_EQ(ta::describeFeature("grid_sum_band_0_1hz").name, "grid.sum_band_0_1hz");
  EXPECT_EQ(ta::describeFeature("fsr1_pos_x").group, "location");
  EXPECT_EQ(ta::describeFeature("centroid_y").name, "centroid.y");
}

TEST(FeatureImportance, GroupsSumTheirFeatures) {
  const std::vector<ta::FeatureInfo> info =
      ta::describeFeatures({"fsr1_mean", "fsr1_var", "accx_mean"});
  ta::FeatureImportance imp;
  imp.permutation = {0.1, 0.05, 0.2};
  imp.impurity = {1, 2, 3};
  const auto groups = ta::groupImportance(info, imp, ta::FeatureGrouping::Group);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].name, "accelerometer");
  EXPECT_NEAR(groups[1].permutation, 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(groups[1].impurity, 3);
  EXPECT_EQ(groups[1].features, 2);
  const auto stats = ta::groupImportance(info, imp, ta::FeatureGrouping::Statistic);
  EXPECT_EQ(stats[0].name, "mean");
  EXPECT_NEAR(stats[0].permutation, 0.3, 1e-12);
}

TEST(FeatureImportance, TheFeatureThatDecidesTheLabelRanksFirst) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0, 1);
  const int n = 240;
  ta::FeatureMatrix x(n, 4);
  std::vector<int> labels(n), participants(n);
  for (int i = 0; i < n; ++i) {
    labels[size_t(i)] = i % 3;
    participants[size_t(i)] = i % 4;
    for (int f = 0; f < 4; ++f)
      x(i, f) = noise(rng);
    x(i, 2) += 3.0f * float(labels[size_t(i)]);  // feature 2 carries the label
  }
  ta::ForestOptions o;
  o.trees = 60;
  o.threads = 2;
  const std::vector<int> fold = ta::stratifiedFolds(labels, 4, 1);
  const ta::FeatureImportance imp = ta::foldImportance(x, labels, 3, fold, o);
  EXPECT_EQ(imp.forests, 4);
  EXPECT_EQ(imp.trees, 60);
  EXPECT_EQ(imp.ranking.front(), 2);
  EXPECT_GT(imp.permutation[2], 0.3);
  for (int f : {0, 1, 3}) {
    EXPECT_LT(imp.permutation[size_t(f)], 0.05);
    EXPECT_LT(imp.impurity[size_t(f)], imp.impurity[2]);
  }
  EXPECT_GT(imp.permutationSpread[2], 0);  // four different forests
  const ta::ParticipantImportance per = ta::participantImportance(x, labels, 3, participants, 5, o);
  ASSERT_EQ(per.permutation.size(), 5u);
  EXPECT_TRUE(per.permutation[4].empty());  // no samples
  for (int p = 0; p < 4; ++p) {
    ASSERT_EQ(per.permutation[size_t(p)].size(), 4u);
    EXPECT_GT(per.permutation[size_t(p)][2], per.permutation[size_t(p)][0]);
  }
  // Same seed, same numbers.
  EXPECT_EQ(ta::foldImportance(x, labels, 3, fold, o).permutation, imp.permutation);
}

// The simulator's own ground truth (tests/simulated_truth.hpp): the group that carries the
// emotion ranks on top.
std::set<std::string> topGroups(const ta::sim::Calibration& calibration, int top) {
  const ta::Analysis a = ta::testing::simulatedAnalysis(calibration);
  EXPECT_TRUE(a.explanation.affectImportance);
  std::set<std::string> groups;
  if (!a.explanation.affectImportance) return groups;
  const auto& ranking = a.explanation.affectImportance->ranking;
  for (int k = 0; k < top; ++k)
    groups.insert(a.explanation.features[size_t(ranking[size_t(k)])].group);
  return groups;
}

TEST(FeatureImportance, SimulatedMotionEmotionRanksTheAccelerometerFirst) {
  EXPECT_EQ(topGroups(ta::testing::motionOnly(), 3), std::set<std::string>{"accelerometer"});
}

TEST(FeatureImportance, SimulatedPressureEmotionRanksThePressureChannelsFirst) {
  EXPECT_EQ(topGroups(ta::testing::pressureOnly(), 3), std::set<std::string>{"pressure"});
}

}  // namespace
