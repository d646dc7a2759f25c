// Per-class intervals (core/evaluation/class_intervals, docs/report.md#intervals-and-tests)
// against known answers: the estimates are the per-class metrics themselves, the intervals cover
// a known recall about 95% of the time, and the report's JSON and CSV carry them.
#include <gtest/gtest.h>

#include <cmath>

#include "core/evaluation/analysis.hpp"
#include "core/evaluation/class_intervals.hpp"
#include "core/evaluation/class_metrics.hpp"
#include "core/random.hpp"
#include "core/simulator/simulator.hpp"
#include "io/report_explain.hpp"

namespace {

// `people` x `perPerson` samples of 3 classes; class k is recognised with probability recall[k]
// (each person's own rate drawn around it), otherwise decided as the next class.
struct Planted {
  std::vector<int> truth, decided, participant;
};
Planted planted(int people, int perPerson, const std::vector<double>& recall, uint64_t seed) {
  ta::Rng rng(seed);
  Planted d;
  for (int p = 0; p < people; ++p) {
    std::vector<double> own;
    for (double r : recall)
      own.push_back(std::clamp(r + 0.05 * rng.normal(), 0.0, 1.0));
    for (int i = 0; i < perPerson; ++i) {
      const int t = i % 3;
      d.truth.push_back(t);
      d.participant.push_back(p);
      d.decided.push_back(rng.uniform() < own[size_t(t)] ? t : (t + 1) % 3);
    }
  }
  return d;
}

TEST(ClassIntervals, EstimatesAreTheMetricsAndIntervalsBracketThem) {
  const Planted d = planted(20, 30, {0.9, 0.5, 0.2}, 1);
  ta::BootstrapOptions o;
  o.resamples = 500;
  const ta::ClassIntervals ci =
      ta::classIntervals("affect_pooled", {"a", "b", "c"}, d.truth, d.decided, d.participant, o);
  const ta::ClassMetrics m = ta::classMetrics(ta::confusionCounts(d.truth, d.decided, 3));
  ASSERT_EQ(ci.recall.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(ci.precision[k].estimate, m.precision[k]);
    EXPECT_EQ(ci.recall[k].estimate, m.recall[k]);
    EXPECT_EQ(ci.f1[k].estimate, m.f1[k]);
    for (const ta::Interval* i : {&ci.precision[k], &ci.recall[k], &ci.f1[k]}) {
      EXPECT_LT(i->lower, i->estimate);
      EXPECT_GT(i->upper, i->estimate);
    }
  }
  EXPECT_LT(ci.recall[0].lower, 0.9);
  EXPECT_GT(ci.recall[0].upper, 0.9);
  EXPECT_GT(ci.recall[0].lower, ci.recall[1].upper);  // 0.9 and 0.5 are told apart
}

TEST(ClassIntervals, CoverTheTrueRecallAboutNinetyFivePercentOfTheTime) {
  const int studies = 200;
  int covered = 0;
  ta::BootstrapOptions o;
  o.resamples = 300;
  for (int s = 0; s < studies; ++s) {
    const Planted d = planted(25, 24, {0.6, 0.6, 0.6}, uint64_t(100 + s));
    o.seed = uint64_t(s + 1);
    const ta::ClassIntervals ci =
        ta::classIntervals("x", {"a", "b", "c"}, d.truth, d.decided, d.participant, o);
    covered += ci.recall[1].lower <= 0.6 && 0.6 <= ci.recall[1].upper;
  }
  const double coverage = double(covered) / studies;
  EXPECT_GE(coverage, 0.88) << coverage;
  EXPECT_LE(coverage, 0.99) << coverage;
}

TEST(ClassIntervals, AClassNeverDecidedHasNoPrecisionInterval) {
  const std::vector<int> truth = {0, 1, 2, 0, 1, 2}, decided = {0, 1, 0, 0, 1, 1},
                         who = {0, 0, 0, 1, 1, 1};
  ta::BootstrapOptions o;
  o.resamples = 50;
  const ta::ClassIntervals ci = ta::classIntervals("x", {"a", "b", "c"}, truth, decided, who, o);
  EXPECT_TRUE(std::isnan(ci.precision[2].estimate));
  EXPECT_TRUE(std::isnan(ci.precision[2].lower));
  EXPECT_EQ(ci.recall[2].estimate, 0.0);
  EXPECT_EQ(ci.recall[2].upper, 0.0);
}

TEST(ClassIntervals, TheReportCarriesThemForEveryRecogniser) {
  ta::SimulatorOptions sim;
  sim.participants = 6;
  sim.scale = 0.4;
  sim.threads = 2;
  const ta::Study study = ta::simulateStudy(sim);
  ta::AnalysisOptions o;
  o.forest.trees = 10;
  o.forest.threads = 2;
  o.folds = 3;
  o.explain.importance = false;
  o.significance.bootstrap.resamples = 200;
  const ta::Analysis a = ta::analyzeStudy(study, o);
  ASSERT_FALSE(a.explanation.recognisers.empty());
  for (const ta::RecogniserMetrics& r : a.explanation.recognisers) {
    SCOPED_TRACE(r.key);
    const ta::ClassIntervals* ci = a.significance.classIntervals(r.key);
    ASSERT_NE(ci, nullptr);
    ASSERT_EQ(ci->recall.size(), r.classes.size());
    for (size_t k = 0; k < r.classes.size(); ++k) {
      if (std::isnan(r.metrics.recall[k])) continue;
      EXPECT_EQ(ci->recall[k].estimate, r.metrics.recall[k]);
      EXPECT_LE(ci->recall[k].lower, r.metrics.recall[k]);
      EXPECT_GE(ci->recall[k].upper, r.metrics.recall[k]);
    }
  }
  const nlohmann::ordered_json j = ta::io::explanationJson(a);
  const auto& first = j["per_class"]["affect_pooled"]["classes"][0];
  EXPECT_EQ(first["recall_lower"], a.significance.classIntervals("affect_pooled")->recall[0].lower);
  EXPECT_TRUE(first.contains("f1_upper"));
  bool csv = false;
  for (const auto& [name, text] : ta::io::explanationCsvTables(a))
    if (name == "per_class.csv") {
      csv = true;
      EXPECT_EQ(text.substr(0, text.find('\n')),
                "recogniser,class,samples,precision,recall,f1,precision_lower,precision_upper,"
                "recall_lower,recall_upper,f1_lower,f1_upper");
    }
  EXPECT_TRUE(csv);
  // Without intervals, none are computed.
  o.significance.bootstrap.resamples = 0;
  EXPECT_TRUE(ta::analyzeStudy(study, o).significance.perClass.empty());
}

}  // namespace
