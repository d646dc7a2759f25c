// The statistics of docs/report.md#intervals-and-tests against known answers: bootstrap coverage
// on synthetic studies whose true accuracy is known, p-values uniform under the null, permutation
// tests that find a planted signal, and the analysis' intervals around its own numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/evaluation/analysis.hpp"
#include "core/evaluation/permutation.hpp"
#include "core/evaluation/statistics.hpp"
#include "core/random.hpp"
#include "core/simulator/simulator.hpp"

namespace {

using ta::Interval;

TEST(Statistics, QuantileMeanAndSd) {
  EXPECT_DOUBLE_EQ(ta::quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(ta::quantile({1, 2, 3, 4, 5}, 0.25), 2.0);
  EXPECT_DOUBLE_EQ(ta::quantile({1, 2}, 0.9), 1.9);
  EXPECT_TRUE(std::isnan(ta::quantile({}, 0.5)));
  EXPECT_DOUBLE_EQ(ta::mean({1, 2, 3, 6}), 3.0);
  EXPECT_NEAR(ta::standardDeviation({1, 2, 3, 6}), std::sqrt(14.0 / 3.0), 1e-12);
}

TEST(Statistics, BootstrapWeightsDrawEveryParticipantCount) {
  for (int r = 0; r < 20; ++r) {
    const std::vector<double> w = ta::bootstrapWeights(31, r, 7);
    EXPECT_EQ(std::accumulate(w.begin(), w.end(), 0.0), 31.0);
  }
  EXPECT_EQ(ta::bootstrapWeights(31, 3, 7), ta::bootstrapWeights(31, 3, 7));
  EXPECT_NE(ta::bootstrapWeights(31, 3, 7), ta::bootstrapWeights(31, 4, 7));
}

TEST(Statistics, NormalAndSignTest) {
  EXPECT_NEAR(ta::normalQuantile(0.975), 1.959963985, 1e-8);
  EXPECT_NEAR(ta::normalCdf(1.0), 0.841344746, 1e-8);
  // 9 of 10 pairs positive: 2 (1 + 10) / 1024.
  EXPECT_NEAR(ta::signTestPValue(9, 1), 22.0 / 1024.0, 1e-12);
  EXPECT_DOUBLE_EQ(ta::signTestPValue(5, 5), 1.0);
  // delta 0.5 sd, 32 pairs, alpha 0.05: Φ(2√2 − 1.96) + Φ(−2√2 − 1.96).
  EXPECT_NEAR(
      ta::pairedPower(0.5, 1.0, 32, 0.05),
      ta::normalCdf(2 * std::sqrt(2.0) - 1.959964) + ta::normalCdf(-2 * std::sqrt(2.0) - 1.959964),
      1e-5);
  EXPECT_NEAR(ta::pairedPower(0.0, 1.0, 32, 0.05), 0.05, 1e-9);
}

TEST(Statistics, ExactSignFlipPValue) {
  // Differences 1, 2, 3: of the 8 sign patterns, |sum| >= 6 for 2.
  const ta::PairedComparison c = ta::pairedComparison("a vs b", {2, 3, 4}, {1, 1, 1});
  EXPECT_TRUE(c.exact);
  EXPECT_EQ(c.participants, 3);
  EXPECT_DOUBLE_EQ(c.pValue, 0.25);
  EXPECT_DOUBLE_EQ(c.meanDifference, 2.0);
  EXPECT_DOUBLE_EQ(c.effectSize, 2.0);  // mean 2, sd 1
  EXPECT_EQ(c.positive, 3);
  EXPECT_EQ(c.negative, 0);
  EXPECT_LE(c.difference.lower, 2.0);
  EXPECT_GE(c.difference.upper, 2.0);
  // NaN pairs are left out.
  EXPECT_EQ(ta::pairedComparison("", {1, NAN, 2}, {0, 0, NAN}).participants, 1);
}

// A study of `participants` people with `trials` trials each, person p's true accuracy uniform
// in truth ± 0.1: the population's accuracy is exactly `truth`.
ta::ParticipantCounts syntheticStudy(ta::Rng& rng, int participants, int trials, double truth) {
  ta::ParticipantCounts c;
  for (int p = 0; p < participants; ++p) {
    const double own = truth + 0.2 * (rng.uniform() - 0.5);
    double correct = 0;
    for (int t = 0; t < trials; ++t)
      correct += rng.uniform() < own;
    c.correct.push_back(correct);
    c.tested.push_back(trials);
  }
  return c;
}

TEST(Statistics, BootstrapIntervalCoversTheTrueAccuracy) {
  ta::Rng rng(11);
  const double truth = 0.35;
  const int studies = 400;
  int covered = 0;
  double width = 0;
  ta::BootstrapOptions options;
  options.resamples = 1000;
  for (int s = 0; s < studies; ++s) {
    const ta::ParticipantCounts c = syntheticStudy(rng, 31, 80, truth);
    options.seed = uint64_t(s + 1);
    const Interval i = ta::bootstrapOverParticipants(
        31, [&](const std::vector<double>& w) { return ta::weightedAccuracy(c, w); }, options);
    covered += i.lower <= truth && truth <= i.upper;
    width += i.width();
  }
  const double coverage = double(covered) / studies;
  EXPECT_GE(coverage, 0.90) << "coverage " << coverage;
  EXPECT_LE(coverage, 0.985) << "coverage " << coverage;
  // Between-person spread sd 0.058 and binomial noise over 80 trials: sd of the mean ~0.013,
  // so the 95% interval is ~5 points wide.
  EXPECT_NEAR(width / studies, 0.05, 0.012);
}

TEST(Statistics, PairedPValuesAreUniformUnderTheNull) {
  ta::Rng rng(5);
  const int tests = 400;
  int below05 = 0, below50 = 0;
  ta::PairedOptions options;
  options.permutations = 999;
  options.bootstrap.resamples = 50;
  for (int k = 0; k < tests; ++k) {
    std::vector<double> a, b;
    for (int p = 0; p < 31; ++p) {
      const double person = rng.normal();
      a.push_back(person + 0.5 * rng.normal());
      b.push_back(person + 0.5 * rng.normal());
    }
    options.bootstrap.seed = uint64_t(k + 1);
    const double p = ta::pairedComparison("null", a, b, options).pValue;
    below05 += p <= 0.05;
    below50 += p <= 0.5;
  }
  EXPECT_NEAR(double(below05) / tests, 0.05, 0.03);
  EXPECT_NEAR(double(below50) / tests, 0.5, 0.08);
}

TEST(Statistics, PairedTestFindsAPlantedDifference) {
  ta::Rng rng(6);
  std::vector<double> a, b;
  for (int p = 0; p < 31; ++p) {
    const double person = rng.normal();
    a.push_back(person + 0.6 + 0.5 * rng.normal());  // a beats b by 0.6 on average
    b.push_back(person + 0.5 * rng.normal());
  }
  const ta::PairedComparison c = ta::pairedComparison("planted", a, b);
  EXPECT_FALSE(c.exact);
  EXPECT_LT(c.pValue, 0.001);
  EXPECT_GT(c.difference.lower, 0.0);
  EXPECT_GT(c.effectSize, 0.5);
}

// `people` x `perPerson` samples of 3 classes; feature 0 carries the class when `signal`.
struct CvData {
  ta::FeatureMatrix x;
  std::vector<int> y, participant;
};
CvData cvData(int people, int perPerson, bool signal, uint64_t seed) {
  ta::Rng rng(seed);
  CvData d;
  d.x.resize(people * perPerson, 3);
  for (int i = 0; i < people * perPerson; ++i) {
    const int c = i % 3;
    d.y.push_back(c);
    d.participant.push_back(i / perPerson);
    for (int j = 0; j < 3; ++j)
      d.x(i, j) = float((signal && j == 0 ? 1.5 * c : 0.0) + rng.normal());
  }
  return d;
}

ta::CvOptions tinyCv() {
  ta::CvOptions o;
  o.folds = 5;
  o.forest.trees = 10;
  o.forest.threads = 2;
  return o;
}

TEST(Permutation, WithinParticipantKeepsEachPersonsLabels) {
  const std::vector<int> labels = {0, 1, 2, 0, 1, 1, 2, 2}, who = {0, 0, 0, 0, 1, 1, 1, 1};
  const std::vector<int> perm = ta::permuteWithinParticipants(labels, who, 3, 0);
  EXPECT_EQ(std::count(perm.begin(), perm.begin() + 4, 0), 2);
  EXPECT_EQ(std::count(perm.begin() + 4, perm.end(), 2), 2);
  EXPECT_EQ(perm, ta::permuteWithinParticipants(labels, who, 3, 0));
}

TEST(Permutation, FindsAPlantedSignal) {
  const CvData d = cvData(6, 30, true, 1);
  const ta::CvOptions o = tinyCv();
  const ta::CvResult observed = ta::crossValidate(d.x, d.y, {"a", "b", "c"}, d.participant, o);
  const ta::PermutationTest t = ta::permutationTest(d.x, observed, o, 19, 1);
  ASSERT_EQ(t.null.size(), 19u);
  EXPECT_GT(observed.accuracy, 0.5);
  EXPECT_DOUBLE_EQ(t.pValue, 1.0 / 20.0);  // above every permutation
  EXPECT_NEAR(t.nullMean, 1.0 / 3.0, 0.1);
}

TEST(Permutation, SameFoldsAndSeedsRepeatTheObservedRun) {
  const CvData d = cvData(6, 30, true, 2);
  ta::CvOptions o = tinyCv();
  const ta::CvResult observed = ta::crossValidate(d.x, d.y, {"a", "b", "c"}, d.participant, o);
  o.foldOverride = observed.fold;
  const ta::CvResult again = ta::crossValidate(d.x, d.y, {"a", "b", "c"}, d.participant, o);
  EXPECT_EQ(again.decided, observed.decided);
}

// Permutations run side by side, one thread each, or one after another on every thread: the
// same null, permutation for permutation.
TEST(Permutation, NullIsTheSameForAnyThreadCount) {
  const CvData d = cvData(5, 24, true, 3);
  ta::CvOptions o = tinyCv();
  const ta::CvResult observed = ta::crossValidate(d.x, d.y, {"a", "b", "c"}, d.participant, o);
  o.forest.threads = 1;
  const ta::PermutationTest one = ta::permutationTest(d.x, observed, o, 7, 4);
  o.forest.threads = 2;
  const ta::PermutationTest two = ta::permutationTest(d.x, observed, o, 7, 4);
  const ta::PermutationTest single = ta::permutationTest(d.x, observed, o, 1, 4);
  EXPECT_EQ(one.null, two.null);
  EXPECT_EQ(one.pValue, two.pValue);
  EXPECT_EQ(one.nullMean, two.nullMean);
  EXPECT_EQ(single.null[0], two.null[0]);  // one permutation: its CV on both threads
}

TEST(Permutation, PValuesAreNearUniformWithoutSignal) {
  std::vector<double> p;
  for (uint64_t s = 1; s <= 20; ++s) {
    const CvData d = cvData(4, 24, false, 100 + s);
    const ta::CvOptions o = tinyCv();
    const ta::CvResult observed = ta::crossValidate(d.x, d.y, {"a", "b", "c"}, d.participant, o);
    p.push_back(ta::permutationTest(d.x, observed, o, 19, s).pValue);
  }
  EXPECT_NEAR(ta::mean(p), 0.5, 0.2);
  EXPECT_LE(std::count_if(p.begin(), p.end(), [](double v) { return v <= 0.05; }), 4);
}

// End to end on a small simulated study: the intervals bracket the analysis' own numbers, whose
// estimates they repeat exactly, and the seed spread is measured.
TEST(Significance, AnalysisIntervalsBracketItsNumbers) {
  ta::SimulatorOptions sim;
  sim.participants = 8;
  sim.scale = 0.5;
  sim.threads = 2;
  const ta::Study study = ta::simulateStudy(sim);
  ta::AnalysisOptions o;
  o.forest.trees = 20;
  o.forest.threads = 2;
  o.folds = 3;
  o.significance.seeds = 2;
  o.significance.bootstrap.resamples = 500;
  const ta::Analysis a = ta::analyzeStudy(study, o);
  const ta::Significance& s = a.significance;
  EXPECT_EQ(s.participants, 8);
  const ta::Interval* pooled = s.find("affect_pooled");
  ASSERT_NE(pooled, nullptr);
  EXPECT_DOUBLE_EQ(pooled->estimate, a.affectPooled->accuracy);
  EXPECT_LT(pooled->lower, pooled->estimate);
  EXPECT_GT(pooled->upper, pooled->estimate);
  ASSERT_NE(s.find("affect_individual"), nullptr);
  EXPECT_NEAR(s.find("affect_individual")->estimate, a.affectIndividual->accuracy, 1e-12);
  EXPECT_DOUBLE_EQ(s.find("gesture_pooled")->estimate, a.gesturePooled->accuracy);
  EXPECT_DOUBLE_EQ(s.find("fused_rf_gestures")->estimate, a.sweep->bestAccuracyRecogniser);
  for (size_t k = 0; k < a.grid->losses.size(); ++k) {
    const std::string key = a.grid->losses[k].key;
    EXPECT_NEAR(s.find("loss_" + key + "_pooled")->estimate, a.grid->pooled[k].classifier.average,
                1e-12);
    EXPECT_NEAR(s.find("loss_" + key + "_individual")->estimate,
                a.grid->individual[k].classifier.average, 1e-12);
  }
  ASSERT_EQ(s.comparisons.size(), 3u);
  EXPECT_EQ(s.comparisons[2].name, "individual vs pooled");
  EXPECT_EQ(s.comparisons[2].participants, 8);
  ASSERT_FALSE(s.seeds.empty());
  EXPECT_EQ(s.seeds[0].values.size(), 2u);
  EXPECT_DOUBLE_EQ(s.seeds[0].values[0], a.affectPooled->accuracy);
  EXPECT_GE(s.seeds[0].sd, 0.0);
  EXPECT_TRUE(s.permutationTests.empty());
}

}  // namespace
