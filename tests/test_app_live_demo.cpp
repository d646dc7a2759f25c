// The export's live demo (app::makeLiveDemo) with its shared work: the whole trials' features
// extracted once (or handed in) feed both the held-out live model and the early-recognition CV,
// which runs beside the replay. What it shows equals the separate, plain computations.
#include <gtest/gtest.h>

#include <stdexcept>

#include "app/gui/live_demo.hpp"
#include "core/features/features.hpp"
#include "core/live/recognizer.hpp"
#include "tests/live_fixture.hpp"

namespace ta {
namespace {

const Study& study() {
  return testing::liveFixture().study;
}

app::LiveDemoOptions demoOptions() {
  app::LiveDemoOptions o;
  o.trees = 12;
  o.earlyTrees = 10;
  o.earlyFolds = 3;
  o.touches = 3;
  o.seed = 3;
  o.lastTrial = 5;
  return o;
}

void expectSameSnapshot(const views::LiveSnapshot& a, const views::LiveSnapshot& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.emotionHistory, b.emotionHistory);
  EXPECT_EQ(a.estimate.emotionProbabilities, b.estimate.emotionProbabilities);
  EXPECT_EQ(a.estimate.touchNumber, b.estimate.touchNumber);
  ASSERT_EQ(a.decisions.size(), b.decisions.size());
  for (size_t i = 0; i < a.decisions.size(); ++i) {
    EXPECT_EQ(a.decisions[i].emotion, b.decisions[i].emotion);
    EXPECT_EQ(a.decisions[i].gesture, b.decisions[i].gesture);
    EXPECT_EQ(a.decisions[i].probability, b.decisions[i].probability);
  }
}

TEST(AppLiveDemo, EqualsTheSeparatePlainComputations) {
  const app::LiveDemoOptions o = demoOptions();
  const app::LiveDemo demo = app::makeLiveDemo(study(), o);
  ASSERT_TRUE(demo.snapshot) << demo.why;
  ASSERT_TRUE(demo.early);

  // The live model: trained on a copy of the study without the held-out participant.
  const int heldOut = study().trials[size_t(o.lastTrial)].participant;
  Study train = study();
  std::erase_if(train.trials, [&](const Trial& t) { return t.participant == heldOut; });
  LiveTrainOptions lo;
  lo.forest.trees = o.trees;
  lo.forest.seed = o.seed;
  const LiveModel model = trainLiveModel(train, lo);
  EXPECT_EQ(demo.model->emotion.serialize(), model.emotion.serialize());
  ASSERT_TRUE(demo.model->hasGesture());
  EXPECT_EQ(demo.model->gesture->serialize(), model.gesture->serialize());
  EXPECT_EQ(demo.model->description, model.description);

  // The early-recognition chart: the CV on the whole study, computed on its own.
  EarlyRecognitionOptions eo;
  eo.folds = o.earlyFolds;
  eo.forest.trees = o.earlyTrees;
  eo.seed = o.seed;
  const EarlyRecognitionResult early = earlyRecognition(study(), eo);
  EXPECT_EQ(demo.early->fractions, early.fractions);
  EXPECT_EQ(demo.early->emotionAccuracy, early.emotionAccuracy);
  EXPECT_EQ(demo.early->gestureAccuracy, early.gestureAccuracy);
  EXPECT_EQ(demo.early->meanSecondsSeen, early.meanSecondsSeen);
  EXPECT_EQ(demo.early->samples, int(study().trials.size()));
  ASSERT_FALSE(demo.snapshot->decisions.empty());
}

TEST(AppLiveDemo, HandedInFeaturesGiveTheSameDemo) {
  app::LiveDemoOptions o = demoOptions();
  const app::LiveDemo fresh = app::makeLiveDemo(study(), o);
  o.features = std::make_shared<const FeatureMatrix>(extractFeatures(study()));
  const app::LiveDemo shared = app::makeLiveDemo(study(), o);
  ASSERT_TRUE(fresh.snapshot && shared.snapshot);
  EXPECT_EQ(shared.model->emotion.serialize(), fresh.model->emotion.serialize());
  EXPECT_EQ(shared.model->gesture->serialize(), fresh.model->gesture->serialize());
  EXPECT_EQ(shared.early->emotionAccuracy, fresh.early->emotionAccuracy);
  EXPECT_EQ(shared.early->gestureAccuracy, fresh.early->gestureAccuracy);
  expectSameSnapshot(*shared.snapshot, *fresh.snapshot);
}

TEST(AppLiveDemo, NoEarlyChartUnlessAsked) {
  app::LiveDemoOptions o = demoOptions();
  o.earlyFolds = 0;
  const app::LiveDemo demo = app::makeLiveDemo(study(), o);
  ASSERT_TRUE(demo.snapshot);
  EXPECT_FALSE(demo.early);
}

TEST(AppLiveDemo, FeaturesOfAnotherStudyAreRejected) {
  app::LiveDemoOptions o = demoOptions();
  const FeatureMatrix x = extractFeatures(study());
  o.features = std::make_shared<const FeatureMatrix>(x.topRows(x.rows() - 1));
  EXPECT_THROW(app::makeLiveDemo(study(), o), std::invalid_argument);
}

}  // namespace
}  // namespace ta
