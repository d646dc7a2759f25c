// Calibration bands of the simulated study (docs/calibration.md) with the paper's pipeline:
// 48 features, Random Forest, 10-fold CV. The bands (default seed, 500 trees) are
// pooled affect 30-42%, individual 42-54%, pooled gesture 27-39%. Here the forest has 100 trees
// to keep the suite fast, and other seeds vary, so every band is widened by kMargin on each side.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "core/evaluation/cv.hpp"
#include "core/features/features.hpp"
#include "core/simulator/simulator.hpp"

namespace {

constexpr double kMargin = 0.02;
constexpr int kTrees = 100;

struct Measured {
  double affectPooled = 0, affectIndividual = 0, gesturePooled = 0;
  double positiveError = 0, negativeError = 0;
  ta::CvResult gesture;
};

ta::CvResult runCv(const ta::FeatureMatrix& x, const std::vector<int>& labels,
                   const std::vector<std::string>& classes, const std::vector<int>& participants,
                   ta::CvMode mode) {
  ta::CvOptions cv;
  cv.mode = mode;
  cv.folds = 10;
  cv.seed = 1;
  cv.forest.trees = kTrees;
  cv.forest.seed = 1;
  return ta::crossValidate(x, labels, classes, participants, cv);
}

Measured measure(const ta::Study& study, bool individual = true) {
  const ta::FeatureMatrix x = ta::extractFeatures(study);
  std::vector<int> emotion, gesture, participant;
  for (const auto& t : study.trials) {
    emotion.push_back(t.emotion);
    gesture.push_back(t.gesture);
    participant.push_back(t.participant);
  }
  std::vector<std::string> emotions;
  for (const auto& e : study.emotions)
    emotions.push_back(e.code);
  Measured m;
  const ta::CvResult pooled = runCv(x, emotion, emotions, participant, ta::CvMode::Pooled);
  m.affectPooled = pooled.accuracy;
  double pos = 0, neg = 0;
  for (int e = 0; e < 9; ++e) {
    const double err = 1 - pooled.confusion(e, e) / pooled.confusion.row(e).sum();
    if (study.emotions[e].valence > 0) pos += err / 3;
    if (study.emotions[e].valence < 0) neg += err / 3;
  }
  m.positiveError = pos;
  m.negativeError = neg;
  if (individual)
    m.affectIndividual = runCv(x, emotion, emotions, participant, ta::CvMode::Individual).accuracy;
  m.gesture = runCv(x, gesture, study.gestures, participant, ta::CvMode::Pooled);
  m.gesturePooled = m.gesture.accuracy;
  return m;
}

void expectInBands(const Measured& m, const std::string& label) {
  std::printf(
      "%s: affect pooled %.1f%%, individual %.1f%%, gesture pooled %.1f%%, error "
      "positive %.2f negative %.2f\n",
      label.c_str(), 100 * m.affectPooled, 100 * m.affectIndividual, 100 * m.gesturePooled,
      m.positiveError, m.negativeError);
  EXPECT_GE(m.affectPooled, 0.30 - kMargin) << label;
  EXPECT_LE(m.affectPooled, 0.42 + kMargin) << label;
  EXPECT_GE(m.affectIndividual, 0.42 - kMargin) << label;
  EXPECT_LE(m.affectIndividual, 0.54 + kMargin) << label;
  EXPECT_GE(m.gesturePooled, 0.27 - kMargin) << label;
  EXPECT_LE(m.gesturePooled, 0.39 + kMargin) << label;
  // The paper: positive-valence emotions are recognised best, negative worst.
  EXPECT_LT(m.positiveError, m.negativeError) << label;
}

TEST(Calibration, DefaultSeedLandsInThePapersBands) {
  const Measured m = measure(ta::simulateStudy());
  expectInBands(m, "seed 1");
  // The most confused gesture pair is one of the paper's similar groups.
  const auto& c = m.gesture.confusion;
  const std::vector<std::string>& names = m.gesture.classes;
  double best = -1;
  std::pair<std::string, std::string> worst;
  for (int i = 0; i < c.rows(); ++i)
    for (int j = i + 1; j < c.cols(); ++j) {
      const double rate = (c(i, j) + c(j, i)) / (c.row(i).sum() + c.row(j).sum());
      if (rate > best) best = rate, worst = {names[i], names[j]};
    }
  const std::vector<std::vector<std::string>> similar = {
      {"CRADLE", "HOLD", "HUG"}, {"MESSAGE", "RUB", "STROKE"}, {"PAT", "TAP"}};
  bool inGroup = false;
  for (const auto& group : similar)
    inGroup = inGroup || (std::count(group.begin(), group.end(), worst.first) &&
                          std::count(group.begin(), group.end(), worst.second));
  std::printf("most confused gestures: %s / %s (%.2f)\n", worst.first.c_str(), worst.second.c_str(),
              best);
  EXPECT_TRUE(inGroup) << worst.first << " / " << worst.second;
}

TEST(Calibration, OtherSeedsLandInTheBandsToo) {
  for (uint64_t seed : {2u, 3u}) {
    ta::SimulatorOptions o;
    o.seed = seed;
    expectInBands(measure(ta::simulateStudy(o)), "seed " + std::to_string(seed));
  }
}

TEST(Calibration, WithoutAffectRecognitionFallsToChance) {
  // affectStrength 0 and no emotion-driven gesture choice: the touch carries no emotion.
  ta::SimulatorOptions o;
  o.affectStrength = 0;
  o.gestureChoiceStrength = 0;
  const Measured m = measure(ta::simulateStudy(o), false);
  // Chance is 1/9 = 11.1%; the largest class is 14% of the trials.
  std::printf("no affect: pooled affect %.1f%%\n", 100 * m.affectPooled);
  EXPECT_LT(m.affectPooled, 0.17);
}

}  // namespace
