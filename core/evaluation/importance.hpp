#pragma once
// Which features a recogniser relies on (docs/report.md#feature-importance): permutation
// importance (out-of-bag accuracy drop when a feature is shuffled) and impurity importance (mean
// decrease in Gini) of forests grown on the training part of every cross-validation fold, with
// their spread over the folds; one forest per participant for the individual models; readable
// feature names and their sensor and statistic groups.
#include <string>
#include <vector>

#include "core/features/features.hpp"
#include "core/forest/forest.hpp"
#include "core/progress.hpp"

namespace ta {

// A feature column named for people: "fsr2.variance", "accel.z.fft_peak_freq",
// "grid.flux.mean". `sensor` is the signal it is computed from ("fsr2", "accel.z", "grid.flux"),
// `group` the kind of sensor ("pressure", "accelerometer", "location", "grid"), `statistic` what
// is computed ("variance", "fft_peak_freq", ...).
struct FeatureInfo {
  std::string column;  // the column name of featureNames ("fsr2_var")
  std::string name;    // the readable name
  std::string sensor, group, statistic;
};
FeatureInfo describeFeature(const std::string& column);
std::vector<FeatureInfo> describeFeatures(const std::vector<std::string>& columns);

struct FeatureImportance {
  int forests = 0, trees = 0;             // forests averaged (folds), trees each
  std::vector<double> permutation;        // mean over forests, per feature
  std::vector<double> permutationSpread;  // standard deviation over forests (0 for one)
  std::vector<double> impurity, impuritySpread;
  std::vector<int> ranking;  // features by permutation, largest first
};

// One forest (options, computeOob on) per fold, grown on the samples of the other folds.
// labels and fold are per row of x; folds with no training or no samples are skipped. Advances
// `progress` one step per tree (the caller sets the total: folds x trees).
FeatureImportance foldImportance(const FeatureMatrix& x, const std::vector<int>& labels,
                                 int classCount, const std::vector<int>& fold,
                                 ForestOptions options, Progress* progress = nullptr);

// One forest per participant (their samples only, computeOob on): rows = participants (index
// as in `participants`; empty rows for participants with fewer than 2 samples or 1 class).
struct ParticipantImportance {
  int trees = 0;
  std::vector<std::vector<double>> permutation;  // participant -> feature
};
ParticipantImportance participantImportance(const FeatureMatrix& x, const std::vector<int>& labels,
                                            int classCount, const std::vector<int>& participants,
                                            int participantCount, ForestOptions options,
                                            Progress* progress = nullptr);

// The importance summed over the features of each group ("pressure", ...), sensor or statistic.
enum class FeatureGrouping { Group, Sensor, Statistic };
struct GroupImportance {
  std::string name;
  double permutation = 0, impurity = 0;
  int features = 0;
};
// Largest permutation importance first.
std::vector<GroupImportance> groupImportance(const std::vector<FeatureInfo>& features,
                                             const FeatureImportance& importance,
                                             FeatureGrouping by);

}  // namespace ta
