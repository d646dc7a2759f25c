// Fusion (docs/method.md#fusion), the minimum-expected-loss decision rule and emotion subsets,
// checked against hand computations.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/evaluation/decision.hpp"
#include "core/evaluation/fusion.hpp"

namespace {

Eigen::MatrixXf rows(std::initializer_list<std::initializer_list<float>> values) {
  Eigen::MatrixXf m(Eigen::Index(values.size()), Eigen::Index(values.begin()->size()));
  Eigen::Index i = 0;
  for (auto r : values) {
    Eigen::Index j = 0;
    for (float v : r)
      m(i, j++) = v;
    ++i;
  }
  return m;
}

// Two emotions, three gestures; gesture 0 means emotion 1, gesture 1 means emotion 0,
// gesture 2 says nothing.
ta::GesturePriors deterministicPriors() {
  ta::GesturePriors p;
  p.emotionGivenGesture.resize(3, 2);
  p.emotionGivenGesture << 0, 1, 1, 0, 0.5, 0.5;
  p.surveyGesture = {0, 1, 2};
  p.uniform = {false, false, true};
  return p;
}

struct Fixture {
  Eigen::MatrixXf affect = rows({{0.7f, 0.3f}, {0.9f, 0.1f}, {0.2f, 0.8f}, {0.6f, 0.4f}});
  Eigen::MatrixXf gestures =
      rows({{0.5f, 0.5f, 0.0f}, {0.0f, 0.0f, 1.0f}, {0.0f, 1.0f, 0.0f}, {0.25f, 0.75f, 0.0f}});
  std::vector<int> truth{1, 1, 1, 0};
  std::vector<int> gestureTruth{0, 0, 0, 1};
};

TEST(Fusion, AlphaOneEqualsDirectRecognition) {
  Fixture f;
  const auto cache =
      ta::buildFusionCache(f.affect, f.gestures, f.truth, f.gestureTruth, deterministicPriors());
  const auto direct = ta::decide(f.affect, ta::DecisionRule::Argmax);
  for (auto source : {ta::GestureSource::Recogniser, ta::GestureSource::Oracle}) {
    const auto r = ta::fuse(cache, 1.0, source);
    EXPECT_EQ(r.decided, direct);
    EXPECT_DOUBLE_EQ(r.accuracy, ta::accuracyOf(f.truth, direct));
  }
  EXPECT_DOUBLE_EQ(ta::accuracyOf(f.truth, direct), 0.5);  // samples 2 and 3 right
}

TEST(Fusion, EquationOneIsPriorWeightedGestures) {
  Fixture f;
  const auto cache =
      ta::buildFusionCache(f.affect, f.gestures, f.truth, f.gestureTruth, deterministicPriors());
  // sample 0: 0.5 * (0,1) + 0.5 * (1,0) = (0.5, 0.5); sample 3: 0.25 (0,1) + 0.75 (1,0).
  EXPECT_FLOAT_EQ(cache.fromRecogniser(0, 0), 0.5f);
  EXPECT_FLOAT_EQ(cache.fromRecogniser(1, 1), 0.5f);
  EXPECT_FLOAT_EQ(cache.fromRecogniser(3, 0), 0.75f);
  EXPECT_FLOAT_EQ(cache.fromRecogniser(3, 1), 0.25f);
  for (Eigen::Index k = 0; k < 4; ++k)
    EXPECT_NEAR(cache.fromRecogniser.row(k).sum(), 1.0, 1e-6);
}

TEST(Fusion, OracleWithDeterministicPriorByHand) {
  Fixture f;
  const auto cache =
      ta::buildFusionCache(f.affect, f.gestures, f.truth, f.gestureTruth, deterministicPriors());
  // alpha = 0: the oracle's prior alone decides emotion 1 for gesture 0 and 0 for gesture 1,
  // which is the truth for every sample here.
  EXPECT_EQ(ta::fuse(cache, 0.0, ta::GestureSource::Oracle).decided,
            (std::vector<int>{1, 1, 1, 0}));
  EXPECT_DOUBLE_EQ(ta::fusedAccuracy(cache, 0.0, ta::GestureSource::Oracle), 1.0);
  // alpha = 0.5: sample 0 (0.35, 0.65) -> 1; sample 1 (0.45, 0.55) -> 1; sample 2 -> 1;
  // sample 3 (0.8, 0.2) -> 0.
  EXPECT_EQ(ta::fuse(cache, 0.5, ta::GestureSource::Oracle).decided,
            (std::vector<int>{1, 1, 1, 0}));
  // alpha = 0.8: sample 1 (0.72 + 0, 0.08 + 0.2) = (0.72, 0.28) -> 0 (wrong);
  // sample 0 (0.56, 0.24 + 0.2) = (0.56, 0.44) -> 0 (wrong).
  const auto r = ta::fuse(cache, 0.8, ta::GestureSource::Oracle);
  EXPECT_EQ(r.decided, (std::vector<int>{0, 0, 1, 0}));
  EXPECT_DOUBLE_EQ(r.accuracy, 0.5);
}

TEST(Fusion, SweepFindsBestAlphaLargestOnTies) {
  Fixture f;
  const auto cache =
      ta::buildFusionCache(f.affect, f.gestures, f.truth, f.gestureTruth, deterministicPriors());
  const auto sw = ta::sweepAlpha(cache, 0.1);
  ASSERT_EQ(sw.alphas.size(), 11u);
  EXPECT_DOUBLE_EQ(sw.alphas.front(), 0.0);
  EXPECT_DOUBLE_EQ(sw.alphas.back(), 1.0);
  EXPECT_DOUBLE_EQ(sw.directAccuracy, 0.5);
  EXPECT_DOUBLE_EQ(sw.bestAccuracyOracle, 1.0);
  // Oracle: sample 0 is right while 0.7a < 0.3a + (1-a), i.e. a < 1/1.4 = 0.714; sample 1 while
  // 0.9a < 0.1a + (1-a), a < 0.556. Best (all right) up to 0.5; largest such alpha = 0.5.
  EXPECT_DOUBLE_EQ(sw.bestAlphaOracle, 0.5);
  EXPECT_DOUBLE_EQ(sw.oracleAccuracy[6], 0.75);  // 0.6: sample 1 wrong
  EXPECT_DOUBLE_EQ(sw.oracleAccuracy[7], 0.75);  // 0.7: sample 0 still right
  EXPECT_DOUBLE_EQ(sw.oracleAccuracy[8], 0.5);
  for (size_t i = 0; i < sw.alphas.size(); ++i)
    EXPECT_DOUBLE_EQ(sw.recogniserAccuracy[i],
                     ta::fusedAccuracy(cache, sw.alphas[i], ta::GestureSource::Recogniser));
}

TEST(Fusion, UntestedSamplesAreSkipped) {
  Fixture f;
  f.affect.row(1).setZero();
  const auto cache =
      ta::buildFusionCache(f.affect, f.gestures, f.truth, f.gestureTruth, deterministicPriors());
  const auto r = ta::fuse(cache, 0.0, ta::GestureSource::Oracle);
  EXPECT_EQ(r.decided[1], -1);
  EXPECT_DOUBLE_EQ(r.accuracy, 1.0);
}

TEST(Fusion, MismatchedInputsThrow) {
  Fixture f;
  EXPECT_THROW(ta::buildFusionCache(f.affect, f.gestures.topRows(2), f.truth, f.gestureTruth,
                                    deterministicPriors()),
               std::invalid_argument);
}

ta::Study surveyStudy() {
  ta::Study s;
  s.emotions = {{"sad", "e1", -1, 0}, {"happy", "e2", 1, 0}};
  s.gestures = {"PAT", "Hug", "TOSS"};
  // Survey gestures in another order, different case, one extra.
  s.survey.resize(2, 2, {"hug", "extra", "pat"});
  // participant 0: sad: hug 5, pat 1; happy: hug 3, pat 5
  s.survey.rating(0, 0, 0) = 5;
  s.survey.rating(0, 0, 2) = 1;
  s.survey.rating(0, 1, 0) = 3;
  s.survey.rating(0, 1, 2) = 5;
  // participant 1: sad: hug 3, pat not rated; happy: hug 1, pat 3
  s.survey.rating(1, 0, 0) = 3;
  s.survey.rating(1, 1, 0) = 1;
  s.survey.rating(1, 1, 2) = 3;
  return s;
}

TEST(Priors, ShiftedMeanRatingsNormalisedOverEmotions) {
  const auto p = ta::surveyPriors(surveyStudy());
  // PAT: sad mean 1 (only p0 rated it) -> 0; happy mean 4 -> 3. P = (0, 1).
  EXPECT_DOUBLE_EQ(p.emotionGivenGesture(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(p.emotionGivenGesture(0, 1), 1.0);
  // Hug: sad mean 4 -> 3; happy mean 2 -> 1. P = (0.75, 0.25).
  EXPECT_DOUBLE_EQ(p.emotionGivenGesture(1, 0), 0.75);
  EXPECT_DOUBLE_EQ(p.emotionGivenGesture(1, 1), 0.25);
  // TOSS is not in the survey: uniform, flagged.
  EXPECT_EQ(p.surveyGesture, (std::vector<int>{2, 0, -1}));
  EXPECT_TRUE(p.uniform[2]);
  EXPECT_DOUBLE_EQ(p.emotionGivenGesture(2, 0), 0.5);
}

TEST(Priors, RawScalingAndSubset) {
  const auto raw = ta::surveyPriors(surveyStudy(), {}, ta::PriorScaling::Raw);
  EXPECT_DOUBLE_EQ(raw.emotionGivenGesture(0, 0), 1.0 / 5.0);  // PAT: 1 vs 4
  EXPECT_DOUBLE_EQ(raw.emotionGivenGesture(1, 0), 4.0 / 6.0);  // Hug: 4 vs 2
  const auto sub = ta::surveyPriors(surveyStudy(), {1});
  ASSERT_EQ(sub.emotionGivenGesture.cols(), 1);
  EXPECT_DOUBLE_EQ(sub.emotionGivenGesture(1, 0), 1.0);
}

TEST(Priors, MissingOrMismatchedSurveyIsAnInputError) {
  ta::Study s = surveyStudy();
  s.emotions.push_back({"calm", "e3", 0, -1});
  EXPECT_THROW(ta::surveyPriors(s), ta::InputError);
  s.survey = {};
  EXPECT_THROW(ta::surveyPriors(s), ta::InputError);
}

TEST(Decision, MinimumExpectedLossPicksTheNearMiss) {
  const auto emotions = ta::affectGridEmotions();
  const auto le = ta::gridLoss("LE", emotions).matrix;
  Eigen::MatrixXf p = Eigen::MatrixXf::Zero(2, 9);
  p(0, 0) = 0.4f;  // e1
  p(0, 1) = 0.3f;  // e2
  p(0, 2) = 0.3f;  // e3
  // Hand: risk(e1) = .3 * .354 + .3 * .707 = .318; risk(e2) = .4 * .354 + .3 * .354 = .247;
  // risk(e3) = .4 * .707 + .3 * .354 = .389. Argmax says e1, minimum expected loss e2.
  EXPECT_EQ(ta::decide(p, ta::DecisionRule::Argmax)[0], 0);
  EXPECT_EQ(ta::decide(p, ta::DecisionRule::MinimumExpectedLoss, le)[0], 1);
  // Under L_D minimum expected loss is argmax.
  EXPECT_EQ(
      ta::decide(p, ta::DecisionRule::MinimumExpectedLoss, ta::gridLoss("LD", emotions).matrix)[0],
      0);
  EXPECT_EQ(ta::decide(p, ta::DecisionRule::Argmax)[1], -1);  // untested
  EXPECT_THROW(ta::decide(p, ta::DecisionRule::MinimumExpectedLoss, Eigen::MatrixXd::Zero(2, 2)),
               std::invalid_argument);
}

TEST(Decision, AsymmetricLossShiftsDecisions) {
  // Two classes: missing class 0 (deciding 1 when truth is 0) costs 1, the reverse 0.25.
  Eigen::MatrixXd loss(2, 2);
  loss << 0, 1, 0.25, 0;
  const Eigen::MatrixXf p = rows({{0.3f, 0.7f}, {0.15f, 0.85f}});
  // risk(0) = 0.25 P(1), risk(1) = 1 P(0): sample 0: .175 vs .3 -> 0; sample 1: .2125 vs .15 -> 1.
  EXPECT_EQ(ta::decide(p, ta::DecisionRule::MinimumExpectedLoss, loss), (std::vector<int>{0, 1}));
}

TEST(Decision, EvaluatedUnderEveryLoss) {
  const auto emotions = ta::affectGridEmotions();
  const auto losses = ta::gridLosses(emotions);
  Eigen::MatrixXf p = Eigen::MatrixXf::Zero(3, 9);
  p.row(0) << 0.4f, 0.3f, 0.3f, 0, 0, 0, 0, 0, 0;
  p(1, 4) = 1;
  p(2, 8) = 1;
  const std::vector<int> truth{1, 4, 8};
  const auto argmax = ta::evaluateDecision(p, truth, {}, losses);
  EXPECT_EQ(argmax.decided, (std::vector<int>{0, 4, 8}));
  EXPECT_NEAR(argmax.accuracy, 2.0 / 3.0, 1e-12);
  ASSERT_EQ(argmax.tables.size(), 6u);
  EXPECT_NEAR(argmax.tables[1].classifier.perClass[1], 0.3536, 1e-4);  // e2 decided e1 under LE
  const auto mel =
      ta::evaluateDecision(p, truth, {ta::DecisionRule::MinimumExpectedLoss, "LE"}, losses);
  EXPECT_EQ(mel.decided, (std::vector<int>{1, 4, 8}));
  EXPECT_DOUBLE_EQ(mel.accuracy, 1.0);
  EXPECT_EQ(mel.lossKey, "LE");
  EXPECT_THROW(
      ta::evaluateDecision(p, truth, {ta::DecisionRule::MinimumExpectedLoss, "nope"}, losses),
      ta::InputError);
}

TEST(Subsets, NamedAndListed) {
  const auto e = ta::affectGridEmotions();
  EXPECT_EQ(ta::positiveValence(e).emotions, (std::vector<int>{2, 5, 8}));
  EXPECT_EQ(ta::negativeValence(e).emotions, (std::vector<int>{0, 3, 6}));
  EXPECT_EQ(ta::highArousal(e).emotions, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(ta::lowArousal(e).emotions, (std::vector<int>{6, 7, 8}));
  EXPECT_TRUE(ta::parseEmotionSubset("all", e).all());
  EXPECT_EQ(ta::parseEmotionSubset("High-Arousal", e).emotions, (std::vector<int>{0, 1, 2}));
  const auto listed = ta::parseEmotionSubset("e9, E1 ,pleased", e);
  EXPECT_EQ(listed.emotions, (std::vector<int>{0, 5, 8}));
  EXPECT_EQ(listed.name, "e1,e6,e9");
  EXPECT_THROW(ta::parseEmotionSubset("e1,joyful", e), ta::InputError);
  EXPECT_THROW(ta::parseEmotionSubset("e1", e), ta::InputError);
}

TEST(Subsets, SelectionRemapsLabels) {
  ta::Study s;
  s.emotions = ta::affectGridEmotions();
  s.participants = {"P1", "P2"};
  for (int t = 0; t < 9; ++t) {
    ta::Trial trial;
    trial.id = "t" + std::to_string(t);
    trial.emotion = t;
    trial.gesture = t % 2;
    trial.participant = t % 2;
    s.trials.push_back(trial);
  }
  s.trials[4].emotion = -1;  // unlabelled: never selected
  const auto sel = ta::selectEmotionSubset(s, ta::positiveValence(s.emotions));
  EXPECT_EQ(sel.trials, (std::vector<int>{2, 5, 8}));
  EXPECT_EQ(sel.labels, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(sel.classes, (std::vector<std::string>{"e3", "e6", "e9"}));
  EXPECT_EQ(sel.gestureLabels, (std::vector<int>{0, 1, 0}));
  EXPECT_EQ(sel.participants, (std::vector<int>{0, 1, 0}));
  const auto all = ta::selectEmotionSubset(s, ta::allEmotions());
  EXPECT_EQ(all.trials.size(), 8u);
  EXPECT_EQ(all.labels[4], 5);

  ta::FeatureMatrix x(9, 2);
  for (int r = 0; r < 9; ++r)
    x.row(r) << float(r), float(10 * r);
  const auto picked = ta::selectRows(x, sel.trials);
  EXPECT_EQ(picked.rows(), 3);
  EXPECT_EQ(picked(1, 1), 50.0f);
}

}  // namespace
