// Ablation: the recogniser retrained without a feature group on the analysis' own folds. On a
// simulated study whose emotion acts only through the robot's motion (the simulator's own ground
// truth, tests/simulated_truth.hpp), leaving out the accelerometer costs accuracy for nearly
// every participant, and leaving out the pressure channels costs nothing beyond noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "core/evaluation/ablation.hpp"
#include "simulated_truth.hpp"

namespace {

const ta::Analysis& motionStudy() {
  static const ta::Analysis a = ta::testing::simulatedAnalysis(ta::testing::motionOnly());
  return a;
}

ta::AblationResult without(const std::string& key) {
  const ta::Analysis& a = motionStudy();
  ta::PairedOptions paired;
  paired.permutations = 2000;
  paired.bootstrap.resamples = 1000;
  return ta::ablate(a, ta::ablationGroup(a.explanation.features, key), ta::AblationTarget::Affect,
                    nullptr, paired);
}

TEST(Ablation, GroupsAreTheSensorGroupsAndTheSharedStatistics) {
  const auto groups = ta::ablationGroups(motionStudy().explanation.features);
  ASSERT_GE(groups.size(), 3u);
  EXPECT_EQ(groups[0].key, "group:pressure");
  EXPECT_EQ(groups[1].key, "group:accelerometer");
  int columns = 0;
  for (const auto& g : groups)
    if (g.key.rfind("group:", 0) == 0) columns += g.dropped;
  EXPECT_EQ(columns, int(motionStudy().explanation.features.size()));  // the groups partition
  bool variance = false;
  for (const auto& g : groups)
    variance = variance || g.key == "statistic:variance";
  EXPECT_TRUE(variance);
  EXPECT_THROW(ta::ablationGroup(motionStudy().explanation.features, "group:nose"), ta::InputError);
}

TEST(Ablation, DroppingTheInformativeGroupCostsAccuracy) {
  const ta::AblationResult r = without("group:accelerometer");
  EXPECT_EQ(r.featuresKept + r.featuresDropped, int(motionStudy().explanation.features.size()));
  EXPECT_EQ(r.fullAccuracy, motionStudy().affectPooled->pooledAccuracy);
  EXPECT_EQ(r.change.participants, 8);
  // Nine emotions: chance is 11%. Without the only sensor that carries them, about chance.
  EXPECT_LT(r.ablatedAccuracy, r.fullAccuracy - 0.10) << r.ablatedAccuracy << " " << r.fullAccuracy;
  EXPECT_LT(r.change.difference.upper, 0);
  EXPECT_GE(r.change.negative, 7);
  std::printf("without the accelerometer: %.3f -> %.3f, change %+.3f [%+.3f, %+.3f]\n",
              r.fullAccuracy, r.ablatedAccuracy, r.change.meanDifference, r.change.difference.lower,
              r.change.difference.upper);
}

TEST(Ablation, DroppingAnUninformativeGroupDoesNot) {
  const ta::AblationResult r = without("group:pressure");
  std::printf("without pressure: %.3f -> %.3f, change %+.3f [%+.3f, %+.3f]\n", r.fullAccuracy,
              r.ablatedAccuracy, r.change.meanDifference, r.change.difference.lower,
              r.change.difference.upper);
  // Not worse: the interval reaches zero or lies above it (leaving out noise may even help).
  EXPECT_GT(r.change.meanDifference, -0.02) << r.ablatedAccuracy << " " << r.fullAccuracy;
  EXPECT_GE(r.change.difference.upper, 0.0);
  // Same seed, same folds, same numbers.
  EXPECT_EQ(without("group:pressure").ablatedPerParticipant, r.ablatedPerParticipant);
}

TEST(Ablation, NothingLeftIsAClearError) {
  ta::FeatureGroupMask all{"all", "all",
                           std::vector<bool>(motionStudy().explanation.features.size(), true), 48};
  EXPECT_NE(ta::ablationUnavailable(motionStudy(), all.drop, ta::AblationTarget::Affect), "");
  EXPECT_THROW(ta::ablate(motionStudy(), all, ta::AblationTarget::Affect), ta::InputError);
  // The analysis has no gesture recogniser (gestures off).
  EXPECT_NE(ta::ablationUnavailable(motionStudy(), std::vector<bool>(all.drop.size(), false),
                                    ta::AblationTarget::Gestures),
            "");
}

TEST(Ablation, CancelledProgressStopsIt) {
  ta::Progress progress;
  progress.cancelRequested = true;
  const auto& a = motionStudy();
  EXPECT_THROW(ta::ablate(a, ta::ablationGroup(a.explanation.features, "group:pressure"),
                          ta::AblationTarget::Affect, &progress),
               ta::Cancelled);
}

}  // namespace
