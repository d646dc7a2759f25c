#include "core/evaluation/importance.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "core/evaluation/decision.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace {

// The statistics of core/features (and grid_features) spelled out.
std::string statisticName(const std::string& kind) {
  static const std::map<std::string, std::string> names = {
      {"var", "variance"}, {"tv", "total_variation"}, {"fft_peak_hz", "fft_peak_freq"},
      {"mean", "mean"},    {"median", "median"},      {"min", "min"},
      {"max", "max"},      {"fft_peak", "fft_peak"},
  };
  const auto it = names.find(kind);
  return it == names.end() ? kind : it->second;
}

// "fsr2_var" -> prefix "fsr2", kind "var"; the kinds with an underscore are matched first.
bool splitKind(const std::string& column, const std::string& kind, std::string& prefix) {
  const std::string tail = "_" + kind;
  if (column.size() <= tail.size() ||
      column.compare(column.size() - tail.size(), tail.size(), tail))
    return false;
  prefix = column.substr(0, column.size() - tail.size());
  return true;
}

bool splitSignalKind(const std::string& column, std::string& prefix, std::string& kind) {
  for (const char* k : {"fft_peak_hz", "fft_peak", "median", "mean", "var", "min", "max", "tv"})
    if (splitKind(column, k, prefix)) {
      kind = k;
      return true;
    }
  return false;
}

FeatureInfo describeSignalFeature(const std::string& column, const std::string& prefix,
                                  const std::string& kind) {
  FeatureInfo f{column, column, prefix, "pressure", statisticName(kind)};
  if (prefix.rfind("acc", 0) == 0 && prefix.size() == 4) {
    f.sensor = "accel." + prefix.substr(3);
    f.group = "accelerometer";
  } else if (prefix.rfind("grid_", 0) == 0) {
    f.sensor = "grid." + prefix.substr(5);
    f.group = "grid";
  }
  f.name = f.sensor + "." + f.statistic;
  return f;
}

double meanOrZero(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

double sd(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = meanOrZero(v);
  double s = 0;
  for (double x : v)
    s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

// Mean and spread over forests of per-feature values (forest -> feature).
void summarise(const std::vector<std::vector<double>>& perForest, std::vector<double>& meanOut,
               std::vector<double>& spreadOut) {
  const size_t p = perForest.empty() ? 0 : perForest.front().size();
  meanOut.assign(p, 0.0);
  spreadOut.assign(p, 0.0);
  std::vector<double> column(perForest.size());
  for (size_t f = 0; f < p; ++f) {
    for (size_t k = 0; k < perForest.size(); ++k)
      column[k] = perForest[k][f];
    meanOut[f] = meanOrZero(column);
    spreadOut[f] = sd(column);
  }
}

std::vector<int> rankDescending(const std::vector<double>& values) {
  std::vector<int> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return values[size_t(a)] > values[size_t(b)]; });
  return order;
}

bool trainable(const std::vector<int>& labels) {
  return labels.size() >= 2 && std::set<int>(labels.begin(), labels.end()).size() >= 2;
}

}  // namespace

FeatureInfo describeFeature(const std::string& column) {
  std::string prefix, kind;
  if (splitSignalKind(column, prefix, kind)) return describeSignalFeature(column, prefix, kind);
  // Location features: "fsr1_pos_x", "centroid_y".
  if (const size_t pos = column.find("_pos_"); pos != std::string::npos) {
    const std::string sensor = column.substr(0, pos);
    const std::string stat = "position_" + column.substr(pos + 5);
    return {column, sensor + "." + stat, sensor, "location", stat};
  }
  if (column.rfind("centroid_", 0) == 0)
    return {column, "centroid." + column.substr(9), "centroid", "location", column.substr(9)};
  // Grid scalars: "grid_taxel_var_max" -> grid.taxel_var_max.
  if (column.rfind("grid_", 0) == 0) {
    const std::string stat = column.substr(5);
    return {column, "grid." + stat, "grid", "grid", stat};
  }
  return {column, column, column, "other", column};
}

std::vector<FeatureInfo> describeFeatures(const std::vector<std::string>& columns) {
  std::vector<FeatureInfo> out;
  out.reserve(columns.size());
  for (const std::string& c : columns)
    out.push_back(describeFeature(c));
  return out;
}

FeatureImportance foldImportance(const FeatureMatrix& x, const std::vector<int>& labels,
                                 int classCount, const std::vector<int>& fold,
                                 ForestOptions options, Progress* progress) {
  options.computeOob = true;
  ThreadPool pool(options.threads);
  std::vector<std::vector<double>> permutation, impurity;
  const std::set<int> folds(fold.begin(), fold.end());
  for (int k : folds) {
    if (k < 0) continue;
    std::vector<int> rows, y;
    for (size_t i = 0; i < fold.size(); ++i)
      if (fold[i] != k) {
        rows.push_back(int(i));
        y.push_back(labels[i]);
      }
    if (!trainable(y)) continue;
    Forest forest;
    forest.train(selectRows(x, rows), y, classCount, options, progress, pool);
    permutation.push_back(forest.permutationImportance());
    impurity.push_back(forest.impurityImportance());
  }
  FeatureImportance out;
  out.forests = int(permutation.size());
  out.trees = options.trees;
  summarise(permutation, out.permutation, out.permutationSpread);
  summarise(impurity, out.impurity, out.impuritySpread);
  out.ranking = rankDescending(out.permutation);
  return out;
}

ParticipantImportance participantImportance(const FeatureMatrix& x, const std::vector<int>& labels,
                                            int classCount, const std::vector<int>& participants,
                                            int participantCount, ForestOptions options,
                                            Progress* progress) {
  options.computeOob = true;
  ThreadPool pool(options.threads);
  ParticipantImportance out;
  out.trees = options.trees;
  out.permutation.resize(size_t(std::max(0, participantCount)));
  for (int p = 0; p < participantCount; ++p) {
    std::vector<int> rows, y;
    for (size_t i = 0; i < participants.size(); ++i)
      if (participants[i] == p) {
        rows.push_back(int(i));
        y.push_back(labels[i]);
      }
    if (!trainable(y)) continue;
    Forest forest;
    forest.train(selectRows(x, rows), y, classCount, options, progress, pool);
    out.permutation[size_t(p)] = forest.permutationImportance();
  }
  return out;
}

std::vector<GroupImportance> groupImportance(const std::vector<FeatureInfo>& features,
                                             const FeatureImportance& importance,
                                             FeatureGrouping by) {
  std::vector<GroupImportance> groups;
  for (size_t f = 0; f < features.size() && f < importance.permutation.size(); ++f) {
    const FeatureInfo& info = features[f];
    const std::string& key = by == FeatureGrouping::Group    ? info.group
                             : by == FeatureGrouping::Sensor ? info.sensor
                                                             : info.statistic;
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const GroupImportance& g) { return g.name == key; });
    if (it == groups.end()) it = groups.insert(groups.end(), GroupImportance{key});
    it->permutation += importance.permutation[f];
    it->impurity += importance.impurity[f];
    ++it->features;
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [](const GroupImportance& a, const GroupImportance& b) {
                     return a.permutation > b.permutation;
                   });
  return groups;
}

}  // namespace ta
