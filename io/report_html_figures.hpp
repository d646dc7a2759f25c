#pragma once
// The HTML report's figures as inline SVG (io/svg_writer.hpp), drawn from the `report --json`
// result (docs/report.md), so the page shows exactly the numbers the JSON holds. Each returns the
// <svg> element; an empty string when the report has no data for it.
#include <nlohmann/json.hpp>
#include <string>

namespace ta::io {

// Fig. 10: 3x3 blocks (true emotion at its grid place), each 3x3 cells (decided emotion), shaded
// by P(decided | true). `grid` is one of report.grid.confusion_grid.*.
std::string confusionGridSvg(const nlohmann::ordered_json& grid,
                             const nlohmann::ordered_json& emotions);
// A row-normalised confusion matrix as a heat map (the gestures, or a study's emotions off the
// grid); `labels` name the classes.
std::string confusionMatrixSvg(const nlohmann::ordered_json& rowNormalised,
                               const nlohmann::ordered_json& labels, const std::string& title);
// Fig. 11: per emotion, the near-miss bar of every loss (report.grid.near_miss.pooled).
std::string nearMissSvg(const nlohmann::ordered_json& nearMiss, const std::string& title);
// Fig. 12: fused accuracy against alpha, RF gestures and the oracle, the direct accuracy dashed.
std::string fusionSvg(const nlohmann::ordered_json& fusion);
// Accuracy per participant (individual models), chance dashed.
std::string participantSvg(const nlohmann::ordered_json& accuracies, double chance,
                           const std::string& title);

}  // namespace ta::io
