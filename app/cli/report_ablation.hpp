#pragma once
// `report --ablation`: which groups to leave out (the option's values) and the text section.
#include <string>
#include <vector>

#include "core/evaluation/ablation.hpp"

namespace ta::app {

// The groups named by --ablation values: a key ("group:accelerometer", "statistic:variance"), a
// bare name ("accelerometer", "variance": the group, else the statistic), "groups" (every sensor
// group) or "all" (every group and shared statistic). InputError for an unknown name.
std::vector<FeatureGroupMask> ablationMasks(const std::vector<FeatureInfo>& features,
                                            const std::vector<std::string>& names);

// "Ablation" section: accuracy without each group beside the full model's, the paired change
// over participants with its 95% interval.
std::string renderAblation(const std::vector<AblationResult>& results);

}  // namespace ta::app
