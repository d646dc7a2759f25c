#pragma once
// `touchaffect haart --importance`: which features the chosen HAART pipeline relies on
// (docs/haart.md#which-features-carry-the-gestures). The chosen feature set on whole trials, one
// forest per pooled stratified fold grown on the other folds (core/evaluation/importance): the
// out-of-bag permutation and impurity importance, their spread over the folds, and the sums by
// group, sensor and statistic.
#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "core/evaluation/importance.hpp"
#include "core/evaluation/model_selection.hpp"
#include "core/progress.hpp"

namespace ta::app {

struct HaartImportance {
  std::string config;  // what the forests were grown on
  std::vector<FeatureInfo> features;
  FeatureImportance importance;
  std::vector<GroupImportance> byGroup, bySensor, byStatistic;
  double seconds = 0;
};

struct HaartImportanceOptions {
  int folds = 10, trees = 300;
  uint64_t seed = 1;
  int threads = 0;
};

HaartImportance haartImportance(const Study& study, const std::vector<int>& labels, int classCount,
                                FeatureCache& cache, const PipelineConfig& best,
                                const HaartImportanceOptions& options, Progress* progress);

nlohmann::json haartImportanceJson(const HaartImportance& h);
// The top `top` features and the group, sensor and statistic sums.
void printHaartImportance(const HaartImportance& h, int top, std::ostream& out);

}  // namespace ta::app
