#pragma once
// View 4, gesture fusion: an alpha slider that re-fuses the cached out-of-fold distributions on
// every change (no retraining), and accuracy against alpha for the RF gesture recogniser and the
// gesture oracle (the paper's Fig. 12) with the current alpha marked.
#include <imgui.h>

#include "views/canvas.hpp"
#include "views/context.hpp"

namespace ta::views {

// The plot inside a chart's axes, where alpha 0..1 runs from min.x to max.x.
struct PlotArea {
  ImVec2 min, max;
};

// Fig. 12 inside [min, max]: accuracy against alpha with the RF gestures and the oracle, the
// direct line, and alpha marked with the accuracies there.
PlotArea drawFusionCurve(Canvas& canvas, ImVec2 min, ImVec2 max, const FusionSweep& sweep,
                         double alpha, double rfAccuracy, double oracleAccuracy, float scale);

class FusionView {
 public:
  void draw(const ViewContext& ctx);
};

}  // namespace ta::views
