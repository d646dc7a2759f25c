#pragma once
// The Compare tab's figure (docs/learners.md#compare): every learner under the same protocol and
// folds — accuracy and macro-F1 with their 95% intervals over participants (bars with whiskers on
// a shared axis), the paired difference against the forest with its p-value, the six expected
// losses with intervals, and the cross-validation, fitting and prediction times — drawn from a
// finished comparison.
#include <string>

#include "core/evaluation/compare.hpp"

namespace ta::views {

// A finished comparison and what it was run on (the snapshot the tab draws).
struct CompareSnapshot {
  Comparison comparison;
  std::string study;     // the study's name
  std::string label;     // "emotion" or "gesture"
  std::string protocol;  // e.g. "pooled 10-fold CV"
  int samples = 0;
  bool tuned = false;  // hyper-parameters by inner CV (else the libraries' defaults)
  double seconds = 0;  // the whole comparison's wall time
};

// Draws into the current window's remaining content region.
void drawComparison(const CompareSnapshot& snapshot, float scale);

}  // namespace ta::views
