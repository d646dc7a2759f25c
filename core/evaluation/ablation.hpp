#pragma once
// Ablation (docs/report.md#ablation): the recogniser retrained without a group of feature columns
// (a sensor group such as the pressure channels or the accelerometer, or one statistic over every
// sensor) on the analysis' own pooled folds, learner and seeds, so that the only difference from
// the full model is the columns. The accuracy change is paired over participants (each
// participant's accuracy without the group minus with it), with its bootstrap interval.
#include <string>
#include <vector>

#include "core/evaluation/analysis.hpp"
#include "core/evaluation/statistics.hpp"
#include "core/progress.hpp"

namespace ta {

// A set of columns that can be left out: "group:accelerometer", "statistic:variance".
struct FeatureGroupMask {
  std::string key;         // "group:pressure", "statistic:fft_peak_freq"
  std::string title;       // "pressure", "every *.fft_peak_freq"
  std::vector<bool> drop;  // per feature column
  int dropped = 0;
};
// Every sensor group, then every statistic that more than one column shares, of the analysis'
// features (Explanation::features).
std::vector<FeatureGroupMask> ablationGroups(const std::vector<FeatureInfo>& features);
// The group with this key, or an InputError naming the known keys.
FeatureGroupMask ablationGroup(const std::vector<FeatureInfo>& features, const std::string& key);

enum class AblationTarget { Affect, Gestures };

struct AblationResult {
  std::string key, title;
  AblationTarget target = AblationTarget::Affect;
  int featuresKept = 0, featuresDropped = 0;
  double fullAccuracy = 0, ablatedAccuracy = 0;  // over every sample of the pooled CV
  // ablated - full per participant (their accuracy on their own samples).
  std::vector<double> fullPerParticipant, ablatedPerParticipant;
  PairedComparison change;
  double seconds = 0;
};

// Why the analysis cannot be ablated for `target` ("" when it can): no such recogniser, no
// features kept, or a protocol without folds to reuse.
std::string ablationUnavailable(const Analysis& a, const std::vector<bool>& drop,
                                AblationTarget target);

// Trees the ablation grows (the progress total): the pooled CV's.
int64_t plannedAblationTrees(const Analysis& a, AblationTarget target);

// Retrains the pooled CV of `target` on the analysis' samples without the columns `drop` marks,
// on the analysis' folds, and compares it with the analysis' own result. Throws InputError when
// ablationUnavailable says why not; Cancelled when progress is cancelled.
AblationResult ablate(const Analysis& a, const FeatureGroupMask& group, AblationTarget target,
                      Progress* progress = nullptr, const PairedOptions& paired = {});

}  // namespace ta
