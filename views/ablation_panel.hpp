#pragma once
// The Features view's ablation panel: choose a feature group (a sensor group or a statistic),
// retrain without it in the background (progress, Cancel), and read the accuracy change beside
// the full model with its 95% interval over participants.
#include "views/context.hpp"

namespace ta::views {

class AblationPanel {
 public:
  // `gestures`: the gesture recogniser (else the affect one) is retrained.
  void draw(const ViewContext& ctx, const Analysis& analysis, bool gestures);

 private:
  int group_ = 1;  // index into ablationGroups (1: the second sensor group)
};

}  // namespace ta::views
