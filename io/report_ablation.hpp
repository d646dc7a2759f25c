#pragma once
// Ablation in the report (docs/report.md#ablation): the "ablation" array of `report --json
// --ablation ...` and its CSV table (ablation.csv).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/evaluation/ablation.hpp"

namespace ta::io {

// [{"key", "left_out", "recogniser", "features_kept", ..., "change": {...}, "per_participant"}].
nlohmann::ordered_json ablationJson(const std::vector<AblationResult>& results,
                                    const std::vector<std::string>& participantIds);

// One row per ablation: key, left out, recogniser, features kept and dropped, accuracies, the
// paired change with its interval and p-value.
std::string ablationCsv(const std::vector<AblationResult>& results);

const char* ablationTargetName(AblationTarget target);  // "affect", "gestures"

}  // namespace ta::io
