#pragma once
// View 3, loss charts (the paper's Fig. 11): per emotion, grouped bars of the near-miss measure
// (RF minus class frequency, percentage decrease of the expected loss against L_D) for L_E,
// L_E2, L_C, L_V, L_A, pooled and individual; beside them the expected-loss table with baselines.
#include <imgui.h>

#include "views/canvas.hpp"
#include "views/context.hpp"

namespace ta::views {

// One Fig. 11 panel inside [min, max]: per emotion, a bar per graded loss (RF minus class
// frequency, points). Tooltips when the canvas has a mouse over a bar.
void drawNearMissChart(Canvas& canvas, ImVec2 min, ImVec2 max, const std::vector<NearMiss>& bars,
                       const std::vector<Emotion>& emotions, const char* title, float scale,
                       bool tooltips);

class LossView {
 public:
  void draw(const ViewContext& ctx);

 private:
  void drawCharts(const ViewContext& ctx, const Analysis& a, ImVec2 size);
  void drawTable(const ViewContext& ctx, const Analysis& a);
  int drawLossChoice(const ViewContext& ctx, const AffectGridResults& g);
};

}  // namespace ta::views
