// The simulated study: determinism, shape, survey/protocol consistency, and the knobs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "core/error.hpp"
#include "core/simulator/simulator.hpp"

namespace {

using ta::SimulatorOptions;
using ta::Study;

// The default study is generated once for the tests that only read it.
const Study& defaultStudy() {
  static const Study study = ta::simulateStudy(SimulatorOptions{});
  return study;
}

bool sameBytes(const ta::SignalMatrix& a, const ta::SignalMatrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * size_t(a.size())) == 0;
}

void expectIdentical(const Study& a, const Study& b) {
  ASSERT_EQ(a.trials.size(), b.trials.size());
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.survey.ratings, b.survey.ratings);
  EXPECT_EQ(a.gestures, b.gestures);
  ASSERT_EQ(a.layout.channelCount(), b.layout.channelCount());
  for (int c = 0; c < a.layout.channelCount(); ++c)
    EXPECT_EQ(a.layout.pressure[c].position, b.layout.pressure[c].position);
  for (size_t i = 0; i < a.trials.size(); ++i) {
    const ta::Trial& x = a.trials[i];
    const ta::Trial& y = b.trials[i];
    ASSERT_EQ(x.id, y.id);
    ASSERT_EQ(x.participant, y.participant);
    ASSERT_EQ(x.emotion, y.emotion);
    ASSERT_EQ(x.gesture, y.gesture);
    ASSERT_TRUE(sameBytes(x.pressure, y.pressure)) << x.id;
    ASSERT_TRUE(sameBytes(x.accel, y.accel)) << x.id;
  }
}

TEST(Simulator, SameSeedIsByteIdenticalForAnyThreadCount) {
  SimulatorOptions o;
  o.participants = 8;
  o.threads = 1;
  const Study one = ta::simulateStudy(o);
  o.threads = 2;
  const Study two = ta::simulateStudy(o);
  o.threads = 5;
  const Study five = ta::simulateStudy(o);
  expectIdentical(one, two);
  expectIdentical(one, five);
}

TEST(Simulator, DifferentSeedsGiveDifferentStudies) {
  SimulatorOptions o;
  o.participants = 4;
  const Study a = ta::simulateStudy(o);
  o.seed = 2;
  const Study b = ta::simulateStudy(o);
  EXPECT_NE(a.survey.ratings, b.survey.ratings);
  ASSERT_FALSE(a.trials.empty());
  ASSERT_FALSE(b.trials.empty());
  EXPECT_FALSE(sameBytes(a.trials[0].pressure, b.trials[0].pressure));
}

TEST(Simulator, DefaultStudyHasThePapersShape) {
  const Study& s = defaultStudy();
  EXPECT_NO_THROW(ta::validateStudy(s, "simulated"));
  EXPECT_EQ(s.participants.size(), 31u);
  EXPECT_TRUE(s.emotionsOnAffectGrid);
  ASSERT_EQ(s.emotions.size(), 9u);
  EXPECT_EQ(s.emotions[0].code, "e1");
  EXPECT_EQ(s.gestures, ta::paperGestures());
  EXPECT_EQ(s.survey.gestures, ta::surveyGestures());
  EXPECT_EQ(s.nominalSampleRate, 50);
  const ta::StudySummary sum = ta::summarize(s);
  // Paper: 2,474 trials; 223, 308, 337, 210, 275, 353, 237, 233, 298 per emotion.
  EXPECT_NEAR(sum.trials, 2474, 0.05 * 2474);
  const int paper[9] = {223, 308, 337, 210, 275, 353, 237, 233, 298};
  for (int e = 0; e < 9; ++e)
    EXPECT_NEAR(sum.trialsPerEmotion[e], paper[e], 0.2 * paper[e]) << e;
  for (int g = 0; g < 26; ++g)
    EXPECT_GT(sum.trialsPerGesture[g], 10) << s.gestures[g];
  // Durations: mean 8.8 s, sd 4.8 s, never below 1 s.
  EXPECT_NEAR(sum.meanDuration, 8.8, 0.5);
  EXPECT_NEAR(sum.sdDuration, 4.8, 0.6);
  EXPECT_GE(sum.minDuration, 1.0);
}

TEST(Simulator, EveryPerformedGestureWasRatedFourOrFiveAndViceVersa) {
  const Study& s = defaultStudy();
  const ta::Survey& survey = s.survey;
  ASSERT_EQ(survey.participants, 31);
  ASSERT_EQ(survey.emotions, 9);
  for (uint8_t r : survey.ratings) {
    EXPECT_GE(r, 1);
    EXPECT_LE(r, 5);
  }
  std::set<std::tuple<int, int, int>> performed;
  for (const ta::Trial& t : s.trials) {
    const auto& name = s.gestures[t.gesture];
    const int g = int(std::find(survey.gestures.begin(), survey.gestures.end(), name) -
                      survey.gestures.begin());
    ASSERT_LT(g, int(survey.gestures.size()));
    EXPECT_GE(survey.rating(t.participant, t.emotion, g), 4) << t.id;
    performed.insert({t.participant, t.emotion, g});
  }
  // With scale 1 every kept gesture rated 4-5 was performed exactly once.
  EXPECT_EQ(performed.size(), s.trials.size());
  int cells = 0;
  for (int p = 0; p < 31; ++p)
    for (int e = 0; e < 9; ++e)
      for (int g = 0; g < int(survey.gestures.size()); ++g)
        if (survey.rating(p, e, g) >= 4 && g < 26) {
          ++cells;
          EXPECT_TRUE(performed.count({p, e, g})) << p << " " << e << " " << g;
        }
  EXPECT_EQ(cells, int(s.trials.size()));
  // The four dropped gestures are the least performed in the survey.
  std::vector<int> count(survey.gestures.size(), 0);
  for (int p = 0; p < 31; ++p)
    for (int e = 0; e < 9; ++e)
      for (size_t g = 0; g < survey.gestures.size(); ++g)
        count[g] += survey.rating(p, e, g) >= 4;
  const int keptMin = *std::min_element(count.begin(), count.begin() + 26);
  for (size_t g = 26; g < count.size(); ++g)
    EXPECT_LE(count[g], keptMin) << survey.gestures[g];
}

TEST(Simulator, SignalsLookLikeTheHapticCreature) {
  const Study& s = defaultStudy();
  ASSERT_EQ(s.layout.channelCount(), 56);
  EXPECT_TRUE(s.layout.hasAccelerometer);
  EXPECT_EQ(s.layout.pressureFullScale, 1023.0f);
  std::set<std::string> regions;
  for (const auto& ch : s.layout.pressure) {
    regions.insert(ch.region);
    EXPECT_TRUE(ch.position.allFinite());
    EXPECT_GE(ch.position.z(), 0.0f);
    EXPECT_LT(ch.position.head<2>().norm(), 0.5f);  // a lap-sized pet, metres
  }
  EXPECT_EQ(regions, (std::set<std::string>{"head", "neck", "back", "flanks", "rump", "chest"}));
  int touched = 0;
  for (size_t i = 0; i < s.trials.size(); i += 7) {
    const ta::Trial& t = s.trials[i];
    // 10-bit ADC readings: integers in 0..1023.
    for (int64_t k = 0; k < t.pressure.size(); k += 13) {
      const float v = t.pressure.data()[k];
      ASSERT_GE(v, 0.0f);
      ASSERT_LE(v, 1023.0f);
      ASSERT_EQ(v, std::floor(v));
    }
    touched += t.pressure.maxCoeff() > 100;
    // The accelerometer feels about 1 g on average (gravity), less when tossed.
    const double g = t.accel.colwise().mean().norm();
    EXPECT_GT(g, 0.3) << t.id;
    EXPECT_LT(g, 1.8) << t.id;
  }
  EXPECT_GT(touched, int(s.trials.size() / 7) * 8 / 10);  // most touches register clearly
}

TEST(Simulator, DescriptionRecordsSeedAndKnobs) {
  SimulatorOptions o;
  o.seed = 42;
  o.participants = 2;
  o.noise = 2.5;
  const Study s = ta::simulateStudy(o);
  EXPECT_EQ(s.name, "simulated (seed 42)");
  EXPECT_NE(s.description.find("seed=42"), std::string::npos);
  EXPECT_NE(s.description.find("noise=2.5"), std::string::npos);
  EXPECT_NE(s.description.find("affectStrength=1"), std::string::npos);
}

TEST(Simulator, SensorDensityKnob) {
  for (int n : {8, 112, 224}) {
    SimulatorOptions o;
    o.sensorCount = n;
    o.participants = 1;
    const Study s = ta::simulateStudy(o);
    EXPECT_EQ(s.layout.channelCount(), n);
    for (const auto& t : s.trials)
      EXPECT_EQ(t.pressure.cols(), n);
  }
  // Denser sensors see more of each touch: more channels above the noise.
  auto activeChannels = [](int n) {
    SimulatorOptions o;
    o.sensorCount = n;
    o.participants = 3;
    const Study s = ta::simulateStudy(o);
    double active = 0;
    for (const auto& t : s.trials)
      active += ((t.pressure.colwise().maxCoeff().array() > 50).count()) / double(n);
    return active / double(s.trials.size());
  };
  EXPECT_GT(activeChannels(224), activeChannels(56));
}

TEST(Simulator, DeadSensorsNoiseAndAccelerometerKnobs) {
  SimulatorOptions o;
  o.participants = 2;
  o.deadSensors = 5;
  o.weakSensors = 0;
  o.noise = 0;
  o.accelerometer = false;
  const Study s = ta::simulateStudy(o);
  EXPECT_FALSE(s.layout.hasAccelerometer);
  EXPECT_NO_THROW(ta::validateStudy(s, "simulated"));
  int deadChannels = 0;
  for (int c = 0; c < s.layout.channelCount(); ++c) {
    bool allZero = true;
    for (const auto& t : s.trials)
      allZero = allZero && (t.pressure.col(c).array() == 0).all();
    deadChannels += allZero;
  }
  EXPECT_GE(deadChannels, 5);
  for (const auto& t : s.trials)
    EXPECT_EQ(t.accel.size(), 0);
  // Without noise an untouched live channel is constant (its preload).
  const auto& t = s.trials[0];
  int constant = 0;
  for (int c = 0; c < t.pressure.cols(); ++c)
    constant += t.pressure.col(c).maxCoeff() == t.pressure.col(c).minCoeff();
  EXPECT_GT(constant, 20);
}

TEST(Simulator, ScaleMultipliesTheTrials) {
  SimulatorOptions o;
  o.participants = 6;
  const size_t base = ta::simulateStudy(o).trials.size();
  o.scale = 2;
  EXPECT_EQ(ta::simulateStudy(o).trials.size(), 2 * base);
  o.scale = 0.5;
  const size_t half = ta::simulateStudy(o).trials.size();
  EXPECT_NEAR(double(half), base / 2.0, base * 0.15);
  o.scale = 0;
  EXPECT_TRUE(ta::simulateStudy(o).trials.empty());
}

TEST(Simulator, ArousalRaisesForce) {
  // Mean top-channel reading of high-arousal trials above low-arousal ones, when affect is on;
  // indistinguishable (within noise) when affectStrength = 0 and gesture choice is off.
  auto ratio = [](double strength) {
    SimulatorOptions o;
    o.participants = 12;
    o.affectStrength = strength;
    o.gestureChoiceStrength = strength;
    const Study s = ta::simulateStudy(o);
    double hi = 0, lo = 0;
    int nh = 0, nl = 0;
    for (const auto& t : s.trials) {
      const double peak = t.pressure.colwise().maxCoeff().maxCoeff();
      if (s.emotions[t.emotion].arousal > 0) hi += peak, ++nh;
      if (s.emotions[t.emotion].arousal < 0) lo += peak, ++nl;
    }
    return (hi / nh) / (lo / nl);
  };
  EXPECT_GT(ratio(1.0), 1.2);
  EXPECT_NEAR(ratio(0.0), 1.0, 0.15);
}

TEST(Simulator, ProgressAndCancellation) {
  SimulatorOptions o;
  o.participants = 3;
  ta::Progress progress;
  const Study s = ta::simulateStudy(o, &progress);
  EXPECT_EQ(progress.total.load(), int64_t(s.trials.size()));
  EXPECT_EQ(progress.done.load(), int64_t(s.trials.size()));
  ta::Progress cancelled;
  cancelled.cancelRequested = true;
  EXPECT_THROW(ta::simulateStudy(o, &cancelled), ta::Cancelled);
}

TEST(Simulator, RejectsBadOptions) {
  auto bad = [](auto change) {
    SimulatorOptions o;
    change(o);
    EXPECT_THROW(ta::simulateStudy(o), std::invalid_argument);
  };
  bad([](SimulatorOptions& o) { o.participants = 0; });
  bad([](SimulatorOptions& o) { o.sampleRate = 0; });
  bad([](SimulatorOptions& o) { o.sensorCount = 0; });
  bad([](SimulatorOptions& o) { o.scale = -1; });
  bad([](SimulatorOptions& o) { o.noise = std::nan(""); });
  bad([](SimulatorOptions& o) { o.meanDuration = 0; });
}

TEST(Simulator, LayoutMatchesTheStudy) {
  SimulatorOptions o;
  o.participants = 1;
  const ta::SensorLayout layout = ta::simulatedLayout(o);
  const Study s = ta::simulateStudy(o);
  ASSERT_EQ(layout.channelCount(), s.layout.channelCount());
  for (int c = 0; c < layout.channelCount(); ++c) {
    EXPECT_EQ(layout.pressure[c].name, "fsr" + std::to_string(c + 1));
    EXPECT_EQ(layout.pressure[c].position, s.layout.pressure[c].position);
  }
}

}  // namespace
