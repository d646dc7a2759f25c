#pragma once
// The report's breakdown by condition column (docs/report.md#conditions): `by_condition` in the
// JSON and `by_condition.csv`, both only when the study's trials have conditions (so a study
// without them reports exactly as before).
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/evaluation/analysis.hpp"

namespace ta::io {

// [{"column", "values": [{"value", "samples", "affect_pooled", "affect_individual",
// "gesture_pooled"}]}]; accuracies null when the recogniser did not run.
nlohmann::ordered_json conditionsJson(const Analysis& analysis);

// by_condition.csv: column, value, samples, affect_pooled, affect_individual, gesture_pooled.
// None when there are no condition columns.
std::vector<std::pair<std::string, std::string>> conditionsCsvTables(const Analysis& analysis);

}  // namespace ta::io
