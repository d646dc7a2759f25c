#pragma once
// View 5, the training panel: the learner menu, forest and evaluation options, Retrain, progress
// and Cancel, and the headline numbers of the current analysis.
#include <string>

#include "views/context.hpp"

namespace ta::views {

class TrainingView {
 public:
  void draw(const ViewContext& ctx);
  // The settings drawn differ from those of the analysis on screen (results are stale until a
  // Retrain). False before the first draw or without results.
  bool stale() const { return stale_; }
  // True when `a` and `b` would give different results (the view settings α etc. excluded).
  static bool resultsDiffer(const AnalysisOptions& a, const AnalysisOptions& b);
  // Pushes a RetrainCommand with the settings drawn (the Retrain button, the R key).
  void retrain(const ViewContext& ctx);

 private:
  void drawStudySummary(const Study& study);
  void drawLearnerSettings(const ViewContext& ctx);
  void drawEvaluationSettings(const ViewContext& ctx);
  void drawProtocolChoice(const Study& study);
  void drawRetrainControls(const ViewContext& ctx);
  void drawProgress(const ViewContext& ctx);
  void drawResults(const ViewContext& ctx, const Analysis& a);
  void drawConfusedGestures(const Analysis& a);

  bool initialised_ = false;
  AnalysisOptions draft_;
  int subset_ = 0;  // index into the subset presets
  std::string subsetError_;
  bool stale_ = false;
};

}  // namespace ta::views
