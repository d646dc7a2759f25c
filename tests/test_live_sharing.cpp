// The live demo's shared work (docs/app.md): features computed once and handed to the live model's
// training and the early-recognition CV, and the prefixes' features computed trial by trial, give
// exactly what the straightforward computations give; the CV stays out-of-fold.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <thread>

#include "core/error.hpp"
#include "core/evaluation/cv.hpp"
#include "core/features/features.hpp"
#include "core/live/recognizer.hpp"
#include "core/progress.hpp"
#include "tests/live_fixture.hpp"

namespace ta {
namespace {

const Study& study() {
  return testing::liveFixture().study;
}

// extractFeatures on a study holding a copy of every trial's prefix: the plain way.
FeatureMatrix copiedPrefixFeatures(const Study& s, double fraction, const FeatureOptions& o) {
  Study part = s;
  part.trials.clear();
  const double f = std::clamp(fraction, 0.0, 1.0);
  for (const Trial& t : s.trials)
    part.trials.push_back(trialPrefix(t, int64_t(std::ceil(f * double(t.samples())))));
  return extractFeatures(part, o);
}

TEST(LiveSharing, PrefixFeaturesEqualThoseOfCopiedPrefixes) {
  const std::vector<double> fractions = {0.0, 0.1, 0.25, 0.5, 0.999, 1.0, 1.5};
  const FeatureMatrix full = extractFeatures(study());
  for (int threads : {1, 2}) {
    FeatureOptions o;
    o.threads = threads;
    const std::vector<FeatureMatrix> shared = prefixFeatures(study(), fractions, o, &full);
    const std::vector<FeatureMatrix> fresh = prefixFeatures(study(), fractions, o);
    ASSERT_EQ(shared.size(), fractions.size());
    ASSERT_EQ(fresh.size(), fractions.size());
    for (size_t f = 0; f < fractions.size(); ++f) {
      const FeatureMatrix expected = copiedPrefixFeatures(study(), fractions[f], o);
      ASSERT_EQ(shared[f].rows(), expected.rows()) << fractions[f];
      ASSERT_EQ(shared[f].cols(), expected.cols()) << fractions[f];
      // Bit for bit (NaN-free features): the same function on the same samples.
      EXPECT_TRUE((shared[f].array() == expected.array()).all()) << "fraction " << fractions[f];
      EXPECT_TRUE((fresh[f].array() == expected.array()).all()) << "fraction " << fractions[f];
    }
  }
  // A short prefix really is shorter: its features differ from the whole trials'.
  EXPECT_FALSE((prefixFeatures(study(), {0.25}, {})[0].array() == full.array()).all());
}

TEST(LiveSharing, PrefixFeaturesOfAnEmptyStudyHaveTheColumns) {
  Study empty = study();
  empty.trials.clear();
  const std::vector<FeatureMatrix> x = prefixFeatures(empty, {0.5, 1.0}, {});
  ASSERT_EQ(x.size(), 2u);
  EXPECT_EQ(x[0].rows(), 0);
  EXPECT_EQ(x[0].cols(), extractFeatures(study()).cols());
}

TEST(LiveSharing, LiveModelOnSharedFeaturesEqualsModelOnACopiedStudy) {
  // The held-out session's model: every participant but the last.
  const int heldOut = int(study().participants.size()) - 1;
  Study train = study();
  std::erase_if(train.trials, [&](const Trial& t) { return t.participant == heldOut; });
  std::vector<int> rows;
  for (int i = 0; i < int(study().trials.size()); ++i)
    if (study().trials[size_t(i)].participant != heldOut) rows.push_back(i);
  ASSERT_LT(rows.size(), study().trials.size());

  LiveTrainOptions o;
  o.forest.trees = 15;
  o.forest.seed = 7;
  const LiveModel copied = trainLiveModel(train, o);
  const LiveModel shared = trainLiveModel(study(), extractFeatures(study()), rows, o);
  EXPECT_EQ(shared.emotion.serialize(), copied.emotion.serialize());
  ASSERT_TRUE(shared.hasGesture());
  EXPECT_EQ(shared.gesture->serialize(), copied.gesture->serialize());
  EXPECT_EQ(shared.description, copied.description);
  EXPECT_EQ(shared.sampleRate, copied.sampleRate);
  EXPECT_EQ(shared.gestures, copied.gestures);
  EXPECT_TRUE(shared.emotionGivenGesture.isApprox(copied.emotionGivenGesture));
  EXPECT_EQ(shared.canFuse(), copied.canFuse());

  // All rows: the same as the plain overload.
  std::vector<int> all(study().trials.size());
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(trainLiveModel(study(), extractFeatures(study()), all, o).emotion.serialize(),
            trainLiveModel(study(), o).emotion.serialize());
}

TEST(LiveSharing, MismatchedSharedFeaturesAreRejected) {
  const FeatureMatrix x = extractFeatures(study());
  const FeatureMatrix fewer = x.topRows(x.rows() - 1);
  EXPECT_THROW(trainLiveModel(study(), fewer, {0, 1}, {}), std::invalid_argument);
  EXPECT_THROW(trainLiveModel(study(), x, {0, int(x.rows())}, {}), std::invalid_argument);
  EXPECT_THROW(earlyRecognition(study(), {}, fewer), std::invalid_argument);
  EXPECT_THROW(prefixFeatures(study(), {0.5}, {}, &fewer), std::invalid_argument);
}

// The reference: the CV written out plainly (copied prefixes, one forest per fold and task,
// Forest::predict per fraction). Every tested trial is out of its forest's training rows.
EarlyRecognitionResult referenceEarly(const Study& s, const EarlyRecognitionOptions& o) {
  const int n = int(s.trials.size());
  const FeatureMatrix full = extractFeatures(s, o.features);
  std::vector<FeatureMatrix> prefix;
  for (double f : o.fractions)
    prefix.push_back(copiedPrefixFeatures(s, f, o.features));
  std::vector<int> emotion, gesture;
  for (const Trial& t : s.trials) {
    emotion.push_back(t.emotion);
    gesture.push_back(t.gesture);
  }
  const std::vector<int> folds = stratifiedFolds(emotion, o.folds, o.seed);
  EarlyRecognitionResult r;
  const size_t nf = o.fractions.size();
  std::vector<int> correctE(nf, 0), correctG(nf, 0);
  int testedE = 0, testedG = 0;
  for (int k = 0; k < o.folds; ++k)
    for (bool isGesture : {false, true}) {
      const std::vector<int>& labels = isGesture ? gesture : emotion;
      std::vector<int> trainRows, trainLabels, testRows;
      for (int i = 0; i < n; ++i) {
        if (labels[size_t(i)] < 0) continue;
        if (folds[size_t(i)] == k) {
          testRows.push_back(i);
        } else {
          trainRows.push_back(i);
          trainLabels.push_back(labels[size_t(i)]);
        }
      }
      if (testRows.empty() || trainRows.empty()) continue;
      FeatureMatrix xt(Eigen::Index(trainRows.size()), full.cols());
      for (size_t j = 0; j < trainRows.size(); ++j)
        xt.row(Eigen::Index(j)) = full.row(trainRows[j]);
      Forest forest;
      forest.train(xt, trainLabels, int(isGesture ? s.gestures.size() : s.emotions.size()),
                   o.forest);
      (isGesture ? testedG : testedE) += int(testRows.size());
      for (size_t f = 0; f < nf; ++f) {
        FeatureMatrix xs(Eigen::Index(testRows.size()), full.cols());
        for (size_t j = 0; j < testRows.size(); ++j)
          xs.row(Eigen::Index(j)) = prefix[f].row(testRows[j]);
        const std::vector<int> decided = forest.predict(xs);
        for (size_t j = 0; j < testRows.size(); ++j)
          if (decided[j] == labels[size_t(testRows[j])]) ++(isGesture ? correctG : correctE)[f];
      }
    }
  for (size_t f = 0; f < nf; ++f) {
    r.emotionAccuracy.push_back(double(correctE[f]) / testedE);
    r.gestureAccuracy.push_back(double(correctG[f]) / testedG);
  }
  return r;
}

TEST(LiveSharing, EarlyRecognitionOnSharedFeaturesIsTheOutOfFoldReference) {
  EarlyRecognitionOptions o;
  o.folds = 3;
  o.forest.trees = 12;
  o.seed = 5;
  o.fractions = {0.1, 0.5, 1.0};
  const FeatureMatrix full = extractFeatures(study(), o.features);
  Progress progress;
  const EarlyRecognitionResult shared = earlyRecognition(study(), o, full, &progress);
  const EarlyRecognitionResult plain = earlyRecognition(study(), o);
  const EarlyRecognitionResult reference = referenceEarly(study(), o);
  EXPECT_EQ(shared.emotionAccuracy, reference.emotionAccuracy);
  EXPECT_EQ(shared.gestureAccuracy, reference.gestureAccuracy);
  EXPECT_EQ(plain.emotionAccuracy, reference.emotionAccuracy);
  EXPECT_EQ(plain.gestureAccuracy, reference.gestureAccuracy);
  EXPECT_EQ(shared.meanSecondsSeen, plain.meanSecondsSeen);
  // Mean prefix durations: the copied prefixes' durations.
  for (size_t f = 0; f < o.fractions.size(); ++f) {
    Study part = study();
    double seconds = 0;
    for (const Trial& t : part.trials)
      seconds +=
          trialPrefix(t, int64_t(std::ceil(o.fractions[f] * double(t.samples())))).duration();
    EXPECT_DOUBLE_EQ(shared.meanSecondsSeen[f], seconds / double(part.trials.size()));
  }
  // One step per tree trained, and the total announced up front is what was trained.
  EXPECT_EQ(progress.total.load(), int64_t(o.folds) * o.forest.trees * 2);
  EXPECT_EQ(progress.done.load(), progress.total.load());
}

// What the export's live demo does: the CV on one thread and the live model on another, both
// reading the same features (each with its own pool). Same results as one after the other.
TEST(LiveSharing, ModelAndEarlyRecognitionConcurrentlyOnSharedFeatures) {
  const FeatureMatrix full = extractFeatures(study());
  std::vector<int> rows;
  for (int i = 0; i < int(study().trials.size()); ++i)
    if (study().trials[size_t(i)].participant != 0) rows.push_back(i);
  LiveTrainOptions lo;
  lo.forest.trees = 10;
  EarlyRecognitionOptions eo;
  eo.folds = 3;
  eo.forest.trees = 8;
  eo.fractions = {0.25, 1.0};
  EarlyRecognitionResult concurrent;
  std::thread cv([&] { concurrent = earlyRecognition(study(), eo, full); });
  const LiveModel model = trainLiveModel(study(), full, rows, lo);
  cv.join();
  EXPECT_EQ(model.emotion.serialize(), trainLiveModel(study(), full, rows, lo).emotion.serialize());
  const EarlyRecognitionResult alone = earlyRecognition(study(), eo, full);
  EXPECT_EQ(concurrent.emotionAccuracy, alone.emotionAccuracy);
  EXPECT_EQ(concurrent.gestureAccuracy, alone.gestureAccuracy);
}

TEST(LiveSharing, CancelledEarlyRecognitionStops) {
  EarlyRecognitionOptions o;
  o.folds = 3;
  o.forest.trees = 10;
  Progress progress;
  progress.cancelRequested = true;
  EXPECT_THROW(earlyRecognition(study(), o, extractFeatures(study()), &progress), Cancelled);
}

}  // namespace
}  // namespace ta
