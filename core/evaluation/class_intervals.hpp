#pragma once
// 95% intervals of every recogniser's per-class precision, recall and F1 (the per_class table of
// docs/report.md#classes) by the bootstrap over participants of docs/report.md#intervals-and-tests:
// each resample's confusion is the participants' confusion counts weighted by how often each was
// drawn, and its per-class metrics are those of classMetrics on it. The estimates are the
// analysis' own per-class numbers (every weight 1).
#include <string>
#include <vector>

#include "core/evaluation/statistics.hpp"

namespace ta {

struct Analysis;

struct ClassIntervals {
  std::string key;  // the recogniser, as Explanation's ("affect_pooled", "gesture_pooled", ...)
  std::vector<std::string> classes;
  std::vector<Interval> precision, recall, f1;  // per class; NaN where undefined
};

// Per-class intervals of `truth`/`decided` (decided -1 = untested) over `participant` (ids >= 0).
ClassIntervals classIntervals(const std::string& key, const std::vector<std::string>& classes,
                              const std::vector<int>& truth, const std::vector<int>& decided,
                              const std::vector<int>& participant, const BootstrapOptions& options);

// The intervals of every recogniser the analysis' explanation lists; none when resamples = 0.
std::vector<ClassIntervals> analysisClassIntervals(const Analysis& a,
                                                   const BootstrapOptions& options);

}  // namespace ta
