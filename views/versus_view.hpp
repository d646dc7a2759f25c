#pragma once
// The Uncertainty tab's Compare... result (docs/app.md, the views): a second run of the pooled
// recogniser — an emotion subset retrained on its own trials or another learner on the same folds
// (core/evaluation/versus) — against the analysis, as the report gives it: both pooled accuracies
// with their 95% intervals, each paired comparison over participants (mean difference, its
// interval, d_z, p, participants better/worse, sign test) and a paired chart per comparison (each
// participant's difference a dot, named on hover, the interval a band, the mean a line, zero
// marked).
#include <optional>
#include <string>
#include <vector>

#include "core/evaluation/analysis.hpp"
#include "core/evaluation/versus.hpp"

namespace ta::views {

// A finished comparison and what it was computed from (the snapshot the panel draws).
struct VersusSnapshot {
  std::string title;  // "positive valence vs all emotions", "svm vs forest"
  // What was compared with the analysis: one of the two.
  std::optional<EmotionSubset> subset;
  std::optional<LearnerChoice> learner;
  NamedInterval other, base;  // the two pooled accuracies
  std::vector<PairedComparison> comparisons;
  std::vector<VersusPairs> pairs;         // per comparison, its per-participant accuracies
  std::vector<std::string> participants;  // the study's participant names (pairs' index)
  AnalysisOptions options;                // of the analysis it compared with (stale marking)
  int resamples = 0;                      // bootstrap resamples of the intervals
  double seconds = 0;                     // the second run's wall time
};

// Draws into the current window: the numbers, then the paired charts in `chartHeight` (<= 0:
// the remaining height). `stale`: the settings it depended on changed since (a warning line).
void drawVersus(const VersusSnapshot& snapshot, bool stale, float scale, float chartHeight = 0);

// The text of the rows drawn (also noted as shown messages, for tests): "NAME: 52.1% [49.0,
// 55.3]" per accuracy; "NAME: +12.3 pts [+9.0, +15.1], d_z 1.20, p 0.0001, 20 better / 3 worse"
// per comparison.
std::string versusAccuracyText(const NamedInterval& n);
std::string versusComparisonText(const PairedComparison& c);

}  // namespace ta::views
