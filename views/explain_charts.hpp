#pragma once
// The charts that explain the results, drawn through a Canvas (screen and SVG figures alike):
// sorted feature-importance bars coloured by sensor group, accuracy per participant with the
// pooled figure marked, and a feature's distribution per class as box plots.
#include <imgui.h>

#include <string>
#include <vector>

#include "core/evaluation/analysis.hpp"
#include "views/canvas.hpp"

namespace ta::views {

// The colour of a sensor group ("pressure", "accelerometer", "location", "grid", ...).
Colour groupColour(const std::string& group);

// Horizontal bars of permutation importance (mean, whisker = sd over the fold forests) of the
// `top` most important features, largest at the top. Returns the feature under the mouse (-1).
int drawImportanceChart(Canvas& canvas, ImVec2 min, ImVec2 max, const FeatureImportance& importance,
                        const std::vector<FeatureInfo>& features, int top, int selected,
                        const char* title, float scale,
                        const char* axisLabel = "accuracy drop when shuffled (points)");

// The importance chart's rows for sensors or statistics instead of single features: a row per
// group of features named "fsr2 (6)" (the group and its number of features), its bar their
// summed permutation importance (no whisker: the spread over folds is per feature), coloured by
// the sensor's kind (statistics, which span kinds, in grey).
struct ImportanceRows {
  FeatureImportance importance;
  std::vector<FeatureInfo> rows;
};
ImportanceRows groupedImportanceRows(const std::vector<FeatureInfo>& features,
                                     const FeatureImportance& importance, FeatureGrouping by);

// Accuracy of every participant's individual models and of leave-one-participant-out, sorted by
// the individual accuracy, with the pooled accuracy as a dashed line. Returns the participant
// (study index) under the mouse (-1).
int drawParticipantChart(Canvas& canvas, ImVec2 min, ImVec2 max, const Explanation& explanation,
                         int selected, const char* title, float scale);

// Box plots (quartiles, whiskers at 1.5 IQR, median line) of one feature per class, classes in
// the given order. values[k] holds class order[k]'s values.
void drawBoxPlots(Canvas& canvas, ImVec2 min, ImVec2 max,
                  const std::vector<std::vector<float>>& values,
                  const std::vector<std::string>& labels, const std::string& axisLabel,
                  const char* title, float scale);

}  // namespace ta::views
