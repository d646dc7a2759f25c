#pragma once
// View 3, loss charts (the paper's Fig. 11): per emotion, grouped bars of the near-miss measure
// (RF minus class frequency, percentage decrease of the expected loss against L_D) for L_E,
// L_E2, L_C, L_V, L_A, pooled and individual; beside them the expected-loss table with baselines.
#include <imgui.h>

#include "views/context.hpp"

namespace ta::views {

class LossView {
 public:
  void draw(const ViewContext& ctx);

 private:
  void drawCharts(const ViewContext& ctx, const Analysis& a, ImVec2 size);
  void drawTable(const ViewContext& ctx, const Analysis& a);
  int drawLossChoice(const ViewContext& ctx, const AffectGridResults& g);
};

}  // namespace ta::views
