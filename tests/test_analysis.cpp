// analyzeStudy end to end on small hand-built studies: the snapshot's parts are consistent with
// each other (shared folds, alpha = 1 equals direct recognition, tables from the confusions),
// gesture-only studies give a reason instead of grid parts, progress and cancellation work.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>

#include "core/error.hpp"
#include "core/evaluation/analysis.hpp"
#include "core/evaluation/participant_share.hpp"

namespace {

// 4 participants x 9 emotions x 3 gestures x 2 repetitions. Pressure level encodes the emotion
// (with noise), the accelerometer's frequency encodes the gesture.
ta::Study handStudy(bool withEmotions = true, bool withSurvey = true) {
  ta::Study s;
  s.name = "hand-made";
  s.layout.hasAccelerometer = true;
  for (int c = 0; c < 4; ++c)
    s.layout.pressure.push_back({"fsr" + std::to_string(c), "back", {}});
  if (withEmotions) {
    s.emotions = ta::affectGridEmotions();
    s.emotionsOnAffectGrid = true;
  }
  s.gestures = {"PAT", "STROKE", "HUG"};
  s.participants = {"P1", "P2", "P3", "P4"};
  s.nominalSampleRate = 20;
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.6f);
  const int emotions = withEmotions ? 9 : 1;
  for (int p = 0; p < 4; ++p)
    for (int e = 0; e < emotions; ++e)
      for (int g = 0; g < 3; ++g)
        for (int r = 0; r < 2; ++r) {
          ta::Trial t;
          t.id = "p" + std::to_string(p) + "e" + std::to_string(e) + "g" + std::to_string(g) + "r" +
                 std::to_string(r);
          t.participant = p;
          t.emotion = withEmotions ? e : -1;
          t.gesture = g;
          t.sampleRate = 20;
          const int T = 24;
          t.pressure.resize(T, 4);
          t.accel.resize(T, 3);
          for (int k = 0; k < T; ++k) {
            for (int c = 0; c < 4; ++c)
              t.pressure(k, c) = float(10 * (e + 1) * (c + 1)) + 8 * noise(rng) * float(c + 1);
            const float w = float(2 * M_PI * (g + 1) * k) / T;
            t.accel(k, 0) = std::sin(w) + 0.1f * noise(rng);
            t.accel(k, 1) = std::cos(w) + 0.1f * noise(rng);
            t.accel(k, 2) = noise(rng);
          }
          s.trials.push_back(std::move(t));
        }
  if (withEmotions && withSurvey) {
    s.survey.resize(4, 9, {"pat", "Stroke", "hug", "toss"});
    for (int p = 0; p < 4; ++p)
      for (int e = 0; e < 9; ++e)
        for (int g = 0; g < 4; ++g)
          s.survey.rating(p, e, g) = uint8_t(1 + (p + e + 2 * g) % 5);
  }
  ta::validateStudy(s, "hand-made");
  return s;
}

ta::AnalysisOptions smallOptions() {
  ta::AnalysisOptions o;
  o.forest.trees = 12;
  o.forest.threads = 2;
  o.folds = 3;
  o.features.threads = 2;
  return o;
}

TEST(Analysis, FullStudyPartsAreConsistent) {
  const ta::Study study = handStudy();
  ta::Progress progress;
  const ta::Analysis a = ta::analyzeStudy(study, smallOptions(), &progress);
  ASSERT_TRUE(a.affectPooled);
  ASSERT_TRUE(a.affectIndividual);
  ASSERT_TRUE(a.gesturePooled);
  ASSERT_TRUE(a.grid) << a.gridAbsentReason;
  ASSERT_TRUE(a.sweep) << a.fusionAbsentReason;
  EXPECT_EQ(a.sampleTrial.size(), study.trials.size());
  EXPECT_EQ(a.emotionLabels.size(), 9u);
  EXPECT_EQ(a.featureNames.size(), 48u);
  // The features it keeps for others (the live demo) are every trial's, as extracted afresh.
  ASSERT_TRUE(a.trialFeatures);
  EXPECT_TRUE(*a.trialFeatures == ta::extractFeatures(study, smallOptions().features));

  // Progress counted every planned tree, exactly once.
  EXPECT_EQ(progress.total.load(), ta::plannedTrees(study, smallOptions()));
  EXPECT_EQ(progress.done.load(), progress.total.load());
  // Pooled, 4 participants' own CVs and gestures at 3 folds; leave-one-participant-out (4
  // forests); importance forests of 50 trees: 3 folds each for affect and gestures, 4 participants.
  EXPECT_EQ(progress.total.load(), 3 * 12 * (1 + 4 + 1) + 4 * 12 + (3 + 4 + 3) * 50);
  ASSERT_TRUE(a.affectLopo);
  ASSERT_TRUE(a.explanation.affectImportance);
  ASSERT_TRUE(a.explanation.gestureImportance);
  EXPECT_EQ(a.explanation.affectImportance->forests, 3);
  EXPECT_EQ(a.explanation.participantImportance.permutation.size(), 4u);
  // affect pooled, individual, leave-one-participant-out, gestures, fused.
  ASSERT_EQ(a.explanation.recognisers.size(), 5u);
  EXPECT_DOUBLE_EQ(a.explanation.recogniser("affect_pooled")->metrics.accuracy,
                   a.affectPooled->pooledAccuracy);
  EXPECT_DOUBLE_EQ(a.explanation.recogniser("fused")->metrics.accuracy,
                   a.sweep->bestAccuracyRecogniser);
  ASSERT_EQ(a.explanation.participants.size(), 4u);
  EXPECT_DOUBLE_EQ(a.explanation.participants[2].individual,
                   a.affectIndividual->participantAccuracy[2]);
  EXPECT_DOUBLE_EQ(a.explanation.participants[2].lopo, a.affectLopo->participantAccuracy[2]);

  // The pressure level encodes the emotion: far above chance.
  EXPECT_GT(a.affectPooled->accuracy, 0.5);
  // Gesture recogniser used the affect recogniser's folds.
  EXPECT_EQ(a.gesturePooled->fold, a.affectPooled->fold);

  // Fusion at alpha = 1 is direct recognition.
  EXPECT_DOUBLE_EQ(a.sweep->directAccuracy, a.affectPooled->accuracy);
  EXPECT_EQ(ta::fuse(a.fusion, 1.0).decided, a.affectPooled->decided);
  EXPECT_EQ(a.sweep->alphas.size(), 11u);
  EXPECT_GE(a.sweep->bestAccuracyRecogniser, a.sweep->directAccuracy);
  EXPECT_GE(a.sweep->bestAccuracyOracle, a.sweep->directAccuracy);
  ASSERT_TRUE(a.priors);
  EXPECT_EQ(a.priors->emotionGivenGesture.rows(), 3);
  for (Eigen::Index g = 0; g < 3; ++g)
    EXPECT_NEAR(a.priors->emotionGivenGesture.row(g).sum(), 1.0, 1e-12);

  // Grid parts: six losses, LD classifier column = 1 - per-class accuracy of the pooled confusion.
  const ta::AffectGridResults& g = *a.grid;
  ASSERT_EQ(g.losses.size(), 6u);
  ASSERT_EQ(g.pooled.size(), 6u);
  ASSERT_EQ(g.individual.size(), 6u);
  EXPECT_EQ(g.nearMissPooled.size(), 5u);
  const Eigen::MatrixXd& c = a.affectPooled->confusion;
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(g.pooled[0].classifier.perClass[size_t(i)], 1 - c(i, i) / c.row(i).sum(), 1e-12);
    EXPECT_NEAR(g.individual[0].classifier.perClass[size_t(i)],
                1 - a.affectIndividual->rowNormalised(i, i), 1e-9);
    EXPECT_NEAR(g.gridPooled.cells(
                    3 * ta::gridRow(a.emotions[size_t(i)]) + ta::gridRow(a.emotions[size_t(i)]),
                    3 * ta::gridCol(a.emotions[size_t(i)]) + ta::gridCol(a.emotions[size_t(i)])),
                c(i, i) / c.row(i).sum(), 1e-12);
  }
  // Decision rules: argmax first, then minimum expected loss for each of the other five.
  ASSERT_EQ(g.decisions.size(), 6u);
  EXPECT_EQ(g.decisions[0].decided, a.affectPooled->decided);
  EXPECT_DOUBLE_EQ(g.decisions[0].accuracy, a.affectPooled->accuracy);
  EXPECT_EQ(g.decisions[1].lossKey, "LE");
  // Minimising expected L_E on the decision leaves average L_E no worse than argmax... on the
  // probabilities; on the out-of-fold truth it need not, so only check it is a valid number.
  EXPECT_TRUE(std::isfinite(g.decisions[1].tables[1].classifier.average));

  // Top confusions: every off-diagonal cell with a count, largest first (up to the limit).
  const Eigen::MatrixXd& gc = a.gesturePooled->confusion;
  int offDiagonal = 0;
  for (Eigen::Index i = 0; i < gc.rows(); ++i)
    for (Eigen::Index j = 0; j < gc.cols(); ++j)
      offDiagonal += i != j && gc(i, j) > 0;
  EXPECT_EQ(int(a.topGestureConfusions.size()), std::min(offDiagonal, 12));
  for (const ta::GestureConfusion& tc : a.topGestureConfusions) {
    EXPECT_NE(tc.truth, tc.decided);
    EXPECT_DOUBLE_EQ(tc.count, gc(tc.truth, tc.decided));
  }
  for (size_t k = 1; k < a.topGestureConfusions.size(); ++k)
    EXPECT_GE(a.topGestureConfusions[k - 1].count, a.topGestureConfusions[k].count);
}

// A participant's share counts their own out-of-fold decisions: the shares add up to the whole,
// and each share's accuracies are the per-participant accuracies the analysis already reports.
TEST(Analysis, ParticipantShareCountsOnlyTheirSamples) {
  const ta::Study study = handStudy();
  const ta::Analysis a = ta::analyzeStudy(study, smallOptions());
  ASSERT_TRUE(a.affectLopo);
  Eigen::MatrixXd affect = Eigen::MatrixXd::Zero(9, 9), gestures = Eigen::MatrixXd::Zero(3, 3);
  for (int p = 0; p < 4; ++p) {
    const ta::Analysis s = ta::participantShare(a, p, study.participants[size_t(p)]);
    EXPECT_EQ(s.studyName, a.studyName + ", " + study.participants[size_t(p)]);
    ASSERT_EQ(s.sampleTrial.size(), 54u);  // 9 emotions x 3 gestures x 2 repetitions
    for (int trial : s.sampleTrial)
      EXPECT_EQ(study.trials[size_t(trial)].participant, p);
    affect += s.affectPooled->confusion;
    gestures += s.gesturePooled->confusion;
    EXPECT_DOUBLE_EQ(s.affectPooled->accuracy, a.explanation.participants[size_t(p)].pooled);
    EXPECT_DOUBLE_EQ(s.affectIndividual->accuracy,
                     a.affectIndividual->participantAccuracy[size_t(p)]);
    EXPECT_DOUBLE_EQ(s.affectLopo->accuracy, a.affectLopo->participantAccuracy[size_t(p)]);
    // The grid parts and the fusion sweep are recomputed from the share.
    ASSERT_TRUE(s.grid);
    const Eigen::MatrixXd& c = s.affectPooled->confusion;
    for (int i = 0; i < 9; ++i) {
      if (c.row(i).sum() == 0) continue;
      EXPECT_NEAR(s.grid->pooled[0].classifier.perClass[size_t(i)], 1 - c(i, i) / c.row(i).sum(),
                  1e-12);
    }
    EXPECT_NEAR(s.grid->individual[0].classifier.average,
                1 - s.affectIndividual->confusion.trace() / 54.0, 1e-12);
    EXPECT_DOUBLE_EQ(s.grid->decisions[0].accuracy, s.affectPooled->accuracy);
    ASSERT_TRUE(s.sweep);
    EXPECT_DOUBLE_EQ(s.sweep->directAccuracy, s.affectPooled->accuracy);
  }
  EXPECT_EQ(affect, a.affectPooled->confusion);
  EXPECT_EQ(gestures, a.gesturePooled->confusion);
  EXPECT_THROW(ta::participantShare(a, 4, "P5"), std::out_of_range);
}

TEST(Analysis, DeterministicForAnyThreadCount) {
  const ta::Study study = handStudy();
  ta::AnalysisOptions one = smallOptions();
  one.individual = false;
  one.forest.threads = 1;
  ta::AnalysisOptions two = one;
  two.forest.threads = 2;
  const auto a = ta::analyzeStudy(study, one);
  const auto b = ta::analyzeStudy(study, two);
  EXPECT_EQ(a.affectPooled->decided, b.affectPooled->decided);
  EXPECT_EQ(a.sweep->recogniserAccuracy, b.sweep->recogniserAccuracy);
}

TEST(Analysis, SubsetRetrainsOnItsEmotions) {
  const ta::Study study = handStudy();
  ta::AnalysisOptions o = smallOptions();
  o.individual = false;
  o.subset = ta::positiveValence(study.emotions);
  const ta::Analysis a = ta::analyzeStudy(study, o);
  ASSERT_TRUE(a.affectPooled);
  EXPECT_EQ(a.affectPooled->classes, (std::vector<std::string>{"e3", "e6", "e9"}));
  EXPECT_EQ(a.sampleTrial.size(), 4u * 3 * 3 * 2);
  for (int t : a.sampleTrial)
    EXPECT_GT(study.emotions[size_t(study.trials[size_t(t)].emotion)].valence, 0);
  ASSERT_TRUE(a.grid);
  EXPECT_EQ(a.grid->losses[1].matrix.rows(), 3);
  EXPECT_NEAR(a.grid->losses[1].matrix(0, 2), 0.7071, 1e-4);  // e3 -> e9 keeps the grid scale
  EXPECT_TRUE(a.grid->individual.empty());
  // Grid panels: e3's block is top-right; cells of emotions outside the subset are NaN.
  EXPECT_TRUE(std::isnan(a.grid->gridPooled.cells(0, 0)));
  EXPECT_TRUE(std::isfinite(a.grid->gridPooled.cells(0, 8)));
  ASSERT_TRUE(a.sweep);
  EXPECT_EQ(a.priors->emotionGivenGesture.cols(), 3);
}

TEST(Analysis, ExtraAsymmetricLossIsEvaluated) {
  const ta::Study study = handStudy();
  ta::AnalysisOptions o = smallOptions();
  o.individual = false;
  ta::Loss therapy;
  therapy.key = "therapy";
  therapy.name = "missing negative emotions costs most";
  therapy.matrix = Eigen::MatrixXd::Constant(9, 9, 0.5);
  therapy.matrix.topRows(3).setConstant(1.0);
  therapy.matrix.diagonal().setZero();
  o.extraLosses.push_back(therapy);
  o.decision = {ta::DecisionRule::MinimumExpectedLoss, "therapy"};
  const ta::Analysis a = ta::analyzeStudy(study, o);
  ASSERT_TRUE(a.grid);
  ASSERT_EQ(a.grid->losses.size(), 7u);
  EXPECT_EQ(a.grid->pooled.back().key, "therapy");
  EXPECT_EQ(a.grid->chosen.lossKey, "therapy");
  EXPECT_EQ(a.grid->decisions.size(), 7u);

  o.extraLosses[0].matrix = Eigen::MatrixXd::Zero(4, 4);
  EXPECT_THROW(ta::analyzeStudy(study, o), ta::InputError);
}

TEST(Analysis, GestureOnlyStudyHasReasonsInsteadOfGridParts) {
  const ta::Study study = handStudy(false);
  const ta::Analysis a = ta::analyzeStudy(study, smallOptions());
  EXPECT_FALSE(a.affectPooled);
  EXPECT_FALSE(a.affectIndividual);
  EXPECT_FALSE(a.grid);
  EXPECT_FALSE(a.sweep);
  EXPECT_FALSE(a.affectAbsentReason.empty());
  EXPECT_FALSE(a.gridAbsentReason.empty());
  EXPECT_FALSE(a.fusionAbsentReason.empty());
  ASSERT_TRUE(a.gesturePooled);
  EXPECT_GT(a.gesturePooled->accuracy, 0.6);  // the accelerometer frequency gives it away
  EXPECT_EQ(ta::plannedTrees(study, smallOptions()), 3 * 12 + 3 * 50);  // + importance forests
}

TEST(Analysis, NoSurveyMeansNoFusionWithReason) {
  ta::AnalysisOptions o = smallOptions();
  o.individual = false;
  const ta::Analysis a = ta::analyzeStudy(handStudy(true, false), o);
  EXPECT_TRUE(a.grid);
  EXPECT_FALSE(a.sweep);
  EXPECT_NE(a.fusionAbsentReason.find("survey"), std::string::npos);
}

TEST(Analysis, CancellationStopsIt) {
  const ta::Study study = handStudy();
  ta::Progress progress;
  progress.cancelRequested = true;
  EXPECT_THROW(ta::analyzeStudy(study, smallOptions(), &progress), ta::Cancelled);
}

TEST(Analysis, CancellationMidwayStopsIt) {
  const ta::Study study = handStudy();
  ta::AnalysisOptions o = smallOptions();
  o.forest.trees = 200;
  ta::Progress progress;
  std::thread canceller([&] {
    while (progress.done.load() == 0)
      std::this_thread::yield();
    progress.cancelRequested = true;
  });
  EXPECT_THROW(ta::analyzeStudy(study, o, &progress), ta::Cancelled);
  canceller.join();
  EXPECT_LT(progress.done.load(), progress.total.load());
}

TEST(Analysis, BadOptionsAreInputErrors) {
  const ta::Study study = handStudy();
  ta::AnalysisOptions o = smallOptions();
  o.folds = 1;
  EXPECT_THROW(ta::analyzeStudy(study, o), ta::InputError);
  o = smallOptions();
  o.alphaStep = 0;
  EXPECT_THROW(ta::analyzeStudy(study, o), ta::InputError);
}

}  // namespace
