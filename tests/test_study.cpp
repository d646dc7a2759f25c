#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/study.hpp"

namespace ta {
namespace {

Study tinyStudy() {
  Study s;
  s.layout.pressure = {{"a", "back", {}}, {"b", "back", {}}};
  s.emotions = affectGridEmotions();
  s.emotionsOnAffectGrid = true;
  s.gestures = paperGestures();
  s.participants = {"P01"};
  Trial t;
  t.id = "t1";
  t.participant = 0;
  t.emotion = 4;
  t.gesture = s.gestureIndex("stroke");
  t.sampleRate = 50;
  t.pressure = SignalMatrix::Zero(100, 2);
  s.trials.push_back(t);
  return s;
}

TEST(Study, VocabulariesFollowMethod) {
  const auto emotions = affectGridEmotions();
  ASSERT_EQ(emotions.size(), 9u);
  EXPECT_EQ(emotions[0].name, "distressed");
  EXPECT_EQ(emotions[0].valence, -1);
  EXPECT_EQ(emotions[0].arousal, 1);
  EXPECT_EQ(emotions[8].name, "relaxed");
  EXPECT_EQ(emotions[8].valence, 1);
  EXPECT_EQ(emotions[8].arousal, -1);
  EXPECT_EQ(paperGestures().size(), 26u);
  EXPECT_EQ(surveyGestures().size(), 30u);
}

TEST(Study, LooksUpLabelsCaseInsensitively) {
  const Study s = tinyStudy();
  EXPECT_EQ(s.emotionIndex("E5"), 4);
  EXPECT_EQ(s.emotionIndex("Neutral"), 4);
  EXPECT_EQ(s.gestureIndex("finger idly"), 2);
  EXPECT_EQ(s.gestureIndex("wave"), -1);
}

TEST(Study, ValidationAcceptsConsistentStudy) {
  EXPECT_NO_THROW(validateStudy(tinyStudy(), "tiny"));
  const StudySummary sum = summarize(tinyStudy());
  EXPECT_EQ(sum.trials, 1);
  EXPECT_DOUBLE_EQ(sum.meanDuration, 2.0);
  EXPECT_EQ(sum.trialsPerEmotion[4], 1);
}

TEST(Study, ValidationNamesTheBadTrial) {
  Study s = tinyStudy();
  s.trials[0].pressure(3, 1) = std::numeric_limits<float>::quiet_NaN();
  try {
    validateStudy(s, "tiny.h5");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trial 't1'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos);
  }
  s = tinyStudy();
  s.trials.push_back(s.trials[0]);
  EXPECT_THROW(validateStudy(s, "tiny.h5"), InputError);
  s = tinyStudy();
  s.trials[0].sampleRate = 0;
  EXPECT_THROW(validateStudy(s, "tiny.h5"), InputError);
}

}  // namespace
}  // namespace ta
