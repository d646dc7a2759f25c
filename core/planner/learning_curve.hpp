#pragma once
// Learning curves on a loaded study (docs/planner.md#learning-curves): how much would more data
// help? The participants are dealt into groups; each group in turn is the test set, and forests
// are trained on m of the other participants (chosen at random) or on a fraction of every other
// participant's trials (stratified by class). Accuracy over all test samples, with a bootstrap
// interval over the test participants.
#include <cstdint>
#include <vector>

#include "core/evaluation/statistics.hpp"
#include "core/progress.hpp"
#include "core/study.hpp"

namespace ta {

struct LearningCurveOptions {
  std::vector<int> trainingParticipants;  // empty: 2, 4, 8, ... and all the others
  std::vector<double> trialFractions = {0.25, 0.5, 0.75, 1.0};
  int groups = 5;  // test groups of participants
  int trees = 100;
  uint64_t seed = 1;
  int threads = 0;
  int resamples = 1000;
};

struct LearningCurvePoint {
  int trainingParticipants = 0;  // per test group (at most the others)
  double trialFraction = 1;      // of each training participant's trials
  double trainingSamples = 0;    // mean over test groups
  Interval accuracy;
};

struct LearningCurve {
  std::string label;  // "emotion" or "gesture"
  int participants = 0;
  std::vector<LearningCurvePoint> byParticipants;  // all trials of m participants
  std::vector<LearningCurvePoint> byTrials;        // a fraction of every other participant's
};

// Throws InputError when the study has fewer than 3 participants with labelled trials.
LearningCurve learningCurve(const Study& study, const LearningCurveOptions& options,
                            Progress* progress = nullptr);

}  // namespace ta
