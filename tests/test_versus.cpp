// Paired comparisons against a second run (core/evaluation/versus, docs/report.md#intervals-and-
// tests) against known answers: a planted difference is found, none is found under the null, the
// same-trials comparison uses exactly the shared trials, and end to end a learner compared with
// itself differs by nothing while a 3-emotion subset beats the 9 emotions as its chance level says.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "command_runner.hpp"
#include "core/evaluation/analysis.hpp"
#include "core/evaluation/versus.hpp"
#include "core/random.hpp"
#include "core/simulator/simulator.hpp"

namespace {

// `people` x `perPerson` samples of 3 classes, each decided correctly with probability `hit`.
ta::CvResult plantedRun(int people, int perPerson, double hit, uint64_t seed) {
  ta::Rng rng(seed);
  ta::CvResult r;
  r.classes = {"a", "b", "c"};
  for (int i = 0; i < people * perPerson; ++i) {
    const int truth = i % 3;
    r.truth.push_back(truth);
    r.participant.push_back(i / perPerson);
    r.decided.push_back(rng.uniform() < hit ? truth : (truth + 1) % 3);
  }
  return r;
}

std::vector<int> iota(size_t n) {
  std::vector<int> v(n);
  for (size_t i = 0; i < n; ++i)
    v[i] = int(i);
  return v;
}

ta::SignificanceOptions quickOptions(uint64_t seed) {
  ta::SignificanceOptions o;
  o.bootstrap.resamples = 400;
  o.bootstrap.seed = seed;
  o.paired.permutations = 999;
  o.paired.bootstrap = o.bootstrap;
  return o;
}

TEST(Versus, AccuracyByParticipantCountsOnlyTheKeptSamples) {
  ta::CvResult r;
  r.truth = {0, 1, 2, 0, 1, 2};
  r.decided = {0, 0, 2, -1, 1, 1};
  r.participant = {0, 0, 0, 2, 2, 2};
  const std::vector<double> all = ta::accuracyByParticipant(r, 3);
  EXPECT_DOUBLE_EQ(all[0], 2.0 / 3.0);
  EXPECT_TRUE(std::isnan(all[1]));  // no samples
  EXPECT_DOUBLE_EQ(all[2], 0.5);    // the untested sample is left out
  const std::vector<bool> keep = {false, true, true, true, true, false};
  const std::vector<double> kept = ta::accuracyByParticipant(r, 3, &keep);
  EXPECT_DOUBLE_EQ(kept[0], 0.5);
  EXPECT_DOUBLE_EQ(kept[2], 1.0);
}

TEST(Versus, FindsAPlantedDifference) {
  const ta::CvResult better = plantedRun(20, 30, 0.7, 1), worse = plantedRun(20, 30, 0.4, 2);
  const std::vector<int> trials = iota(better.truth.size());
  ta::Significance s;
  ta::addVersusComparison({"versus_learner_pooled", "b", &better, &trials},
                          {"affect_pooled", "a", &worse, &trials}, 20, quickOptions(1), s);
  ASSERT_EQ(s.comparisons.size(), 1u);  // the same trials: one comparison
  const ta::PairedComparison& c = s.comparisons[0];
  EXPECT_EQ(c.name, "b vs a");
  EXPECT_EQ(c.participants, 20);
  EXPECT_NEAR(c.meanDifference, 0.3, 0.06);
  EXPECT_GT(c.difference.lower, 0.15);
  EXPECT_LT(c.pValue, 0.002);
  EXPECT_EQ(c.positive, 20);
  ASSERT_EQ(s.intervals.size(), 1u);
  EXPECT_EQ(s.intervals[0].key, "versus_learner_pooled");
  EXPECT_LT(s.intervals[0].interval.lower, 0.7);  // brackets the true accuracy
  EXPECT_GT(s.intervals[0].interval.upper, 0.7);
}

TEST(Versus, FindsNoDifferenceUnderTheNull) {
  const int studies = 200;
  int below05 = 0;
  for (int k = 0; k < studies; ++k) {
    const ta::CvResult a = plantedRun(20, 20, 0.5, uint64_t(2 * k + 10)),
                       b = plantedRun(20, 20, 0.5, uint64_t(2 * k + 11));
    const std::vector<int> trials = iota(a.truth.size());
    ta::Significance s;
    ta::SignificanceOptions o = quickOptions(uint64_t(k + 1));
    o.bootstrap.resamples = 20;
    o.paired.bootstrap = o.bootstrap;
    ta::addVersusComparison({"x", "a", &a, &trials}, {"y", "b", &b, &trials}, 20, o, s);
    below05 += s.comparisons[0].pValue <= 0.05;
  }
  EXPECT_NEAR(double(below05) / studies, 0.05, 0.035);
}

TEST(Versus, SameTrialsComparisonUsesOnlyTheSharedTrials) {
  // The base ran on trials 0..59 (participant 0: 0..29, participant 1: 30..59) and is always
  // wrong; the other ran on trials 30..89 (participant 1: 30..59, participant 2: 60..89) and is
  // always right. Only participant 1's trials are shared: there the difference is exactly +1.
  const ta::CvResult base = plantedRun(2, 30, 0.0, 3);
  ta::CvResult other = plantedRun(2, 30, 1.0, 4);
  for (int& p : other.participant)
    p += 1;
  std::vector<int> baseTrials = iota(60), otherTrials = iota(60);
  for (int& t : otherTrials)
    t += 30;
  ta::Significance s;
  ta::addVersusComparison({"versus_subset_pooled", "subset", &other, &otherTrials},
                          {"affect_pooled", "all", &base, &baseTrials}, 3, quickOptions(2), s);
  ASSERT_EQ(s.comparisons.size(), 2u);
  EXPECT_EQ(s.comparisons[0].participants, 1);  // participant 1 ran in both
  EXPECT_EQ(s.comparisons[1].name, "subset vs all, same trials");
  EXPECT_EQ(s.comparisons[1].participants, 1);
  EXPECT_DOUBLE_EQ(s.comparisons[1].meanDifference, 1.0);
}

ta::Study smallStudy() {
  ta::SimulatorOptions sim;
  sim.participants = 8;
  sim.scale = 0.5;
  sim.threads = 2;
  return ta::simulateStudy(sim);
}

ta::AnalysisOptions smallAnalysis() {
  ta::AnalysisOptions o;
  o.forest.trees = 20;
  o.forest.threads = 2;
  o.folds = 3;
  o.individual = false;
  o.gestures = false;
  o.significance.bootstrap.resamples = 300;
  o.significance.paired.bootstrap = o.significance.bootstrap;
  return o;
}

TEST(Versus, ALearnerAgainstItselfDiffersByNothing) {
  const ta::Study study = smallStudy();
  ta::AnalysisOptions o = smallAnalysis();
  o.significance.versusLearner = ta::LearnerChoice{};  // the forest, as the analysis
  const ta::Analysis a = ta::analyzeStudy(study, o);
  const ta::Significance& s = a.significance;
  ASSERT_EQ(s.comparisons.size(), 1u);
  const ta::PairedComparison& c = s.comparisons[0];
  EXPECT_EQ(c.name, "forest vs forest");
  EXPECT_EQ(c.participants, 8);
  EXPECT_EQ(c.meanDifference, 0.0);
  EXPECT_EQ(c.positive + c.negative, 0);
  EXPECT_DOUBLE_EQ(c.pValue, 1.0);
  EXPECT_EQ(s.find("versus_learner_pooled")->estimate, a.affectPooled->accuracy);
}

TEST(Versus, APositiveValenceSubsetBeatsAllEmotionsByItsChanceLevel) {
  const ta::Study study = smallStudy();
  ta::AnalysisOptions o = smallAnalysis();
  o.significance.versusSubset = ta::positiveValence(study.emotions);
  const ta::Analysis a = ta::analyzeStudy(study, o);
  // The subset's run is the subset's own analysis (same folds seed, same forests).
  ta::AnalysisOptions subset = smallAnalysis();
  subset.subset = *o.significance.versusSubset;
  const ta::Analysis b = ta::analyzeStudy(study, subset);
  const ta::Significance& s = a.significance;
  EXPECT_EQ(s.find("versus_subset_pooled")->estimate, b.affectPooled->accuracy);
  ASSERT_EQ(s.comparisons.size(), 2u);
  EXPECT_EQ(s.comparisons[0].name, "positive valence vs all emotions");
  EXPECT_EQ(s.comparisons[1].name, "positive valence vs all emotions, same trials");
  // 3 classes (chance 1/3) against 9 (chance 1/9): every participant gains, at the smallest
  // two-sided p of 8 pairs, 2/256.
  for (const ta::PairedComparison& c : s.comparisons) {
    EXPECT_EQ(c.participants, 8);
    EXPECT_GT(c.difference.lower, 0.0) << c.name;
    EXPECT_DOUBLE_EQ(c.pValue, 2.0 / 256.0) << c.name;
  }
}

TEST(Versus, ReportCarriesTheComparisonsAndNamesBadOptions) {
  if (!ta::testing::touchaffectBuilt()) GTEST_SKIP() << "touchaffect not built";
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ta_versus_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string study = (dir / "s.h5").string();
  ASSERT_EQ(ta::testing::runTouchaffect(
                "simulate --participants 6 --scale 0.3 -q -o '" + study + "'", dir)
                .code,
            0);
  const std::string common = "report '" + study +
                             "' --trees 10 --folds 3 --no-individual --bootstrap 200 --quiet "
                             "--versus-subset positive-valence --versus-learner knn";
  const ta::testing::CommandResult json = ta::testing::runTouchaffect(common + " --json", dir);
  ASSERT_EQ(json.code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  std::vector<std::string> names;
  for (const auto& c : j["significance"]["paired_comparisons"])
    names.push_back(c["comparison"].get<std::string>());
  EXPECT_NE(std::find(names.begin(), names.end(), "positive valence vs all emotions"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "knn vs forest"), names.end());
  EXPECT_TRUE(j["significance"]["intervals"].contains("versus_subset_pooled"));
  EXPECT_TRUE(j["significance"]["intervals"].contains("versus_learner_pooled"));
  const ta::testing::CommandResult text = ta::testing::runTouchaffect(common, dir);
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("positive valence vs all emotions, same trials"), std::string::npos);
  EXPECT_NE(text.out.find("knn pooled"), std::string::npos);
  const ta::testing::CommandResult csv =
      ta::testing::runTouchaffect(common + " --csv '" + (dir / "csv").string() + "'", dir);
  ASSERT_EQ(csv.code, 0) << csv.err;
  EXPECT_NE(ta::testing::slurp(dir / "csv" / "paired_comparisons.csv").find("knn vs forest,6,"),
            std::string::npos);
  const ta::testing::CommandResult bad = ta::testing::runTouchaffect(
      "report '" + study + "' --trees 5 --quiet --versus-subset e1,e99", dir);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("--versus-subset"), std::string::npos) << bad.err;
  const ta::testing::CommandResult usage = ta::testing::runTouchaffect(
      "report '" + study + "' --trees 5 --quiet --versus-learner tree", dir);
  EXPECT_EQ(usage.code, 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
