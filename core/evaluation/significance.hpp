#pragma once
// The analysis' numbers with their uncertainty (docs/report.md#intervals-and-tests): a bootstrap
// interval over participants for every accuracy, loss average and fused accuracy, permutation
// tests against chance, paired comparisons over participants, and the spread over forest seeds.
// Part of the Analysis snapshot (Analysis::significance), computed by analyzeStudy.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/evaluation/class_intervals.hpp"
#include "core/evaluation/decision.hpp"
#include "core/evaluation/permutation.hpp"
#include "core/evaluation/statistics.hpp"
#include "core/learners/learner.hpp"
#include "core/progress.hpp"

namespace ta {

struct SignificanceOptions {
  BootstrapOptions bootstrap;  // resamples = 0: no intervals
  int permutations = 0;        // per permutation test (affect pooled, gesture pooled)
  int seeds = 1;               // forest seeds: > 1 reruns the analysis with seeds 2..K
  PairedOptions paired;
  // Paired comparisons against a second run on the same participants (core/evaluation/versus):
  // another emotion subset retrained on its own trials, another learner on the same folds.
  std::optional<EmotionSubset> versusSubset;
  std::optional<LearnerChoice> versusLearner;
};

// A named number with its interval ("affect pooled", "LE pooled", "fused (RF gestures)", ...).
struct NamedInterval {
  std::string key;  // stable identifier for JSON/CSV ("affect_pooled", "loss_LE_pooled", ...)
  std::string name;
  Interval interval;
};

// One number over several forest seeds.
struct SeedSummary {
  std::string key, name;
  std::vector<double> values;  // seed 1 (the analysis itself) first
  double mean = 0, sd = 0, min = 0, max = 0;
};

struct Significance {
  SignificanceOptions options;
  int participants = 0;                  // the participants resampled (those with samples)
  std::vector<NamedInterval> intervals;  // accuracies, then loss averages
  std::vector<PermutationTest> permutationTests;
  std::vector<PairedComparison> comparisons;
  std::vector<SeedSummary> seeds;  // empty unless options.seeds > 1; forest seeds s, s+1, ...
  // Per recogniser of the explanation: its per-class precision, recall and F1 with intervals.
  std::vector<ClassIntervals> perClass;

  // The interval of `key`, or nullptr.
  const Interval* find(const std::string& key) const;
  // The per-class intervals of recogniser `key` ("affect_pooled", ...), or nullptr.
  const ClassIntervals* classIntervals(const std::string& key) const;
};

struct Analysis;
struct Study;

// The significance of `analysis` (computed from `study` with analysis.options). Intervals and
// paired comparisons reuse the analysis' out-of-fold decisions; permutation tests and extra seeds
// retrain (progress: one step per tree, as analyzeStudy). Throws Cancelled when cancelled.
Significance computeSignificance(const Study& study, const Analysis& analysis,
                                 const SignificanceOptions& options, Progress* progress = nullptr);

// The trees computeSignificance trains: the progress total it adds to analyzeStudy's.
int64_t significanceTrees(int64_t analysisTrees, int64_t pooledTrees, int64_t individualTrees,
                          int64_t gestureTrees, const SignificanceOptions& options);

}  // namespace ta
