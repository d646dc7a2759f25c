#pragma once
// The significance part of the report (docs/report.md#intervals-and-tests) as JSON (the
// "significance" object of `report --json`) and CSV tables (`report --csv DIR`).
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/evaluation/significance.hpp"

namespace ta::io {

// An interval as {estimate, lower, upper} (null where undefined).
nlohmann::ordered_json intervalJson(const Interval& interval);
nlohmann::ordered_json significanceJson(const Significance& significance);
// One paired comparison over participants (the "comparisons" entries; ablation's "change").
nlohmann::ordered_json comparisonJson(const PairedComparison& comparison);

// (file name, CSV text): intervals.csv, and when they ran permutation_tests.csv,
// permutation_null.csv, paired_comparisons.csv, seeds.csv.
std::vector<std::pair<std::string, std::string>> significanceCsvTables(
    const Significance& significance);

}  // namespace ta::io
