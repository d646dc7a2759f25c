#pragma once
// Comparing two `report --json` results number by number (`touchaffect report --json --compare
// EXPECTED.json --tolerance T`, docs/ci.md): a number changed when |actual - expected| > T; any
// other difference (a string, null against a number, a field missing from the new report, arrays
// of different lengths) is a change whatever T; fields only in the new report are additions
// (the schema grows, docs/report.md) and not compared. Run times (`timings_seconds`, every
// `seconds`) and the kernel level (`isa`) are not results and are skipped. Each change is
// attributed to the figure or table it belongs to (`figureOf`).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ta::io {

struct ReportChange {
  std::string path;      // e.g. affect.pooled.confusion[2][3]
  std::string expected;  // the values as JSON text ("(absent)" for a missing field)
  std::string actual;
  double delta = 0;  // |actual - expected| for two numbers, else NaN
};

struct ReportComparison {
  int64_t numbersCompared = 0;
  std::vector<ReportChange> changes;
  std::vector<std::string> changedFigures;  // in order of first change, each once
};

// The figure or table a JSON path belongs to: "affect.pooled", "grid.losses", "fusion", ...
std::string figureOf(const std::string& path);

ReportComparison compareReports(const nlohmann::ordered_json& expected,
                                const nlohmann::ordered_json& actual, double tolerance);

}  // namespace ta::io
