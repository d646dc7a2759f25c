#pragma once
// View 5, the training panel: forest and evaluation options, Retrain, progress and Cancel, and
// the headline numbers of the current analysis.
#include <string>

#include "views/context.hpp"

namespace ta::views {

class TrainingView {
 public:
  void draw(const ViewContext& ctx);

 private:
  bool initialised_ = false;
  AnalysisOptions draft_;
  int subset_ = 0;  // index into the subset presets
  std::string subsetError_;
};

}  // namespace ta::views
