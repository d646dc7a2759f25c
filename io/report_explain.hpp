#pragma once
// The report's explanation parts (docs/report.md#explaining-the-results): `per_class`,
// `per_participant` and `importance` in the JSON, and their CSV tables.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/evaluation/analysis.hpp"

namespace ta::io {

// {"per_class": ..., "per_participant": ..., "importance": ...}, appended to analysisJson.
nlohmann::ordered_json explanationJson(const Analysis& analysis);

// per_class.csv, confused_pairs.csv, per_participant.csv, importance_affect.csv,
// importance_gesture.csv, importance_groups.csv, importance_per_participant.csv (those that apply).
std::vector<std::pair<std::string, std::string>> explanationCsvTables(const Analysis& analysis);

// One recogniser's feature importance as CSV: rank, feature, sensor, group, statistic,
// permutation (mean, sd over folds), impurity (mean, sd).
std::string importanceCsv(const FeatureImportance& importance,
                          const std::vector<FeatureInfo>& features);

}  // namespace ta::io
