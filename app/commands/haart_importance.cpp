#include "app/commands/haart_importance.hpp"

#include <chrono>
#include <cstdio>

#include "core/evaluation/cv.hpp"
#include "core/progress.hpp"

namespace ta::app {

HaartImportance haartImportance(const Study& study, const std::vector<int>& labels, int classCount,
                                FeatureCache& cache, const PipelineConfig& best,
                                const HaartImportanceOptions& o, Progress* progress) {
  const auto start = std::chrono::steady_clock::now();
  PipelineConfig whole = best;
  whole.windowSeconds = 0;  // one row per trial: a trial's windows would share its bag
  whole.hopSeconds = 0;
  const WindowedFeatures& f = cache.get(whole);
  std::vector<int> rowLabels, rowFold;
  const std::vector<int> trialFold = stratifiedFolds(labels, o.folds, o.seed);
  for (int trial : f.trialOfRow)
    rowLabels.push_back(labels[size_t(trial)]), rowFold.push_back(trialFold[size_t(trial)]);
  ForestOptions forest;
  forest.trees = o.trees;
  forest.mtry = whole.mtryFor(int(f.x.cols()));
  forest.seed = o.seed;
  forest.threads = o.threads;
  if (progress) progress->total.store(int64_t(o.folds) * o.trees);
  HaartImportance h;
  h.config = "forests of " + std::to_string(o.trees) + " trees, mtry " +
             std::to_string(forest.mtry) + ", " + std::to_string(f.x.cols()) +
             " features of whole trials, one per pooled fold (" + std::to_string(o.folds) + ")";
  h.features = describeFeatures(f.names);
  h.importance = foldImportance(f.x, rowLabels, classCount, rowFold, forest, progress);
  h.byGroup = groupImportance(h.features, h.importance, FeatureGrouping::Group);
  h.bySensor = groupImportance(h.features, h.importance, FeatureGrouping::Sensor);
  h.byStatistic = groupImportance(h.features, h.importance, FeatureGrouping::Statistic);
  h.seconds = secondsSince(start);
  return h;
}

namespace {

nlohmann::json groupsJson(const std::vector<GroupImportance>& groups) {
  nlohmann::json out = nlohmann::json::array();
  for (const GroupImportance& g : groups)
    out.push_back({{"name", g.name},
                   {"features", g.features},
                   {"permutation", g.permutation},
                   {"impurity", g.impurity}});
  return out;
}

void printGroups(const char* title, const std::vector<GroupImportance>& groups, size_t top,
                 std::ostream& out) {
  out << title << "\n";
  char b[160];
  for (size_t k = 0; k < groups.size() && k < top; ++k) {
    std::snprintf(b, sizeof b, "  %-24s %3d features  permutation %.4f  impurity %.2f\n",
                  groups[k].name.c_str(), groups[k].features, groups[k].permutation,
                  groups[k].impurity);
    out << b;
  }
}

}  // namespace

nlohmann::json haartImportanceJson(const HaartImportance& h) {
  nlohmann::json features = nlohmann::json::array();
  for (size_t k = 0; k < h.importance.ranking.size(); ++k) {
    const size_t f = size_t(h.importance.ranking[k]);
    features.push_back({{"rank", k + 1},
                        {"feature", h.features[f].name},
                        {"column", h.features[f].column},
                        {"group", h.features[f].group},
                        {"statistic", h.features[f].statistic},
                        {"permutation", h.importance.permutation[f]},
                        {"permutation_sd", h.importance.permutationSpread[f]},
                        {"impurity", h.importance.impurity[f]}});
  }
  return {{"config", h.config},
          {"forests", h.importance.forests},
          {"seconds", h.seconds},
          {"features", features},
          {"by_group", groupsJson(h.byGroup)},
          {"by_sensor", groupsJson(h.bySensor)},
          {"by_statistic", groupsJson(h.byStatistic)}};
}

void printHaartImportance(const HaartImportance& h, int top, std::ostream& out) {
  out << "\n## feature importance (" << h.config << ")\n";
  char b[200];
  for (int k = 0; k < top && k < int(h.importance.ranking.size()); ++k) {
    const size_t f = size_t(h.importance.ranking[size_t(k)]);
    std::snprintf(b, sizeof b, "%3d  %-32s %-9s permutation %.4f (sd %.4f)  impurity %.2f\n", k + 1,
                  h.features[f].name.c_str(), h.features[f].group.c_str(),
                  h.importance.permutation[f], h.importance.permutationSpread[f],
                  h.importance.impurity[f]);
    out << b;
  }
  printGroups("by group:", h.byGroup, 10, out);
  printGroups("by sensor (top 10):", h.bySensor, 10, out);
  printGroups("by statistic (top 10):", h.byStatistic, 10, out);
}

}  // namespace ta::app
