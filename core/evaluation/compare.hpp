#pragma once
// Learners side by side (docs/learners.md): the same protocol and the same folds for every
// learner, and per learner the accuracy, macro-F1 and the expected losses with percentile
// intervals from a bootstrap over participants, a paired sign-flip test of the per-participant
// accuracies against the first learner (the forest), and the time to train on every row and to
// predict them. Small and local on purpose: general statistics live elsewhere.
#include <string>
#include <vector>

#include "core/evaluation/cv.hpp"
#include "core/evaluation/losses.hpp"
#include "core/evaluation/statistics.hpp"
#include "core/study.hpp"

namespace ta {

struct LearnerComparison {
  LearnerKind kind = LearnerKind::Forest;
  std::string description;  // LearnerChoice::describe
  CvResult cv;
  Interval accuracy, macroF1;
  std::vector<Interval> expectedLoss;  // one per loss given, in that order
  // Against the reference (first) learner: mean over participants of the accuracy difference
  // (this - reference) and the two-sided p-value of the paired sign-flip test.
  double meanDifference = 0, pValue = 1;
  double trainSeconds = 0;    // fitting on every row (hyper-parameter tuning included)
  double predictSeconds = 0;  // predicting every row with that fit
};

struct CompareOptions {
  CvOptions cv;  // the protocol, folds and forest options shared by every learner
  std::vector<LearnerKind> learners;  // the first is the reference of the paired test
  std::vector<Loss> losses;           // e.g. the six grid losses; may be empty
  int bootstrap = 1000;               // resamples of the participants
  int permutations = 10000;           // random sign flips (exact when 2^participants is fewer)
  uint64_t seed = 1;
  bool timeFullFit = true;
};

struct Comparison {
  std::vector<std::string> lossKeys;
  std::vector<LearnerComparison> learners;
  int participants = 0;  // participants with tested samples
};

// The labelled trials of a study as a comparison's input: their rows of `trialFeatures` (one row
// per study trial), labels and participants, the class names, and the six grid losses for
// emotions on the affect grid. Throws InputError naming `source` when there is nothing to compare.
struct CompareProblem {
  FeatureMatrix x;
  std::vector<int> labels, participants;
  std::vector<std::string> classes;
  std::vector<Loss> losses;
};
CompareProblem compareProblem(const Study& study, const FeatureMatrix& trialFeatures, bool emotion,
                              const std::string& source);

// Throws std::invalid_argument as crossValidate does.
Comparison compareLearners(const FeatureMatrix& x, const std::vector<int>& labels,
                           const std::vector<std::string>& classes,
                           const std::vector<int>& participants, const CompareOptions& options,
                           Progress* progress = nullptr);

}  // namespace ta
