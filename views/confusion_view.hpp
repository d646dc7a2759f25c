#pragma once
// View 2, the confusion grid (the paper's Fig. 10): 3x3 blocks (true emotion at its affect-grid
// position) of 3x3 cells (decided emotion), shaded by probability, for the pooled, individual-
// average and perfect classifiers (the pooled one large); flat 9x9 and gesture matrices on request.
#include <imgui.h>

#include "views/canvas.hpp"
#include "views/context.hpp"

namespace ta::views {

// One Fig. 10 panel of side `side` below a title at `min`: 3x3 blocks (true emotion at its grid
// position) of 3x3 cells (decided emotion). `counts` (may be null) gives counts in the tooltip.
void drawGridPanel(Canvas& canvas, ImVec2 min, float side, const ConfusionGrid& grid,
                   const std::vector<Emotion>& emotions, const Eigen::MatrixXd* counts,
                   const char* title, float scale, bool tooltips);

class ConfusionView {
 public:
  enum class Mode { Grid, FlatAffect, FlatGesture };
  void draw(const ViewContext& ctx);
  void setMode(Mode mode) { mode_ = mode; }

 private:
  void drawModeChoice(const Analysis& a);
  void drawGrids(const ViewContext& ctx, const Analysis& a, ImVec2 avail, bool tooltips);
  void drawFlatAffect(const ViewContext& ctx, const Analysis& a, ImVec2 avail, bool tooltips);
  void drawFlatGesture(const ViewContext& ctx, const Analysis& a, ImVec2 avail, bool tooltips);

  Mode mode_ = Mode::Grid;
};

// A flat confusion matrix (rows true), shaded by row-normalised probability, counts on hover.
// `counts` may be empty (then only probabilities are shown).
void drawConfusionMatrix(const char* id, const Eigen::MatrixXd& probabilities,
                         const Eigen::MatrixXd& counts, const std::vector<std::string>& labels,
                         ImVec2 size, float scale, bool tooltips);

}  // namespace ta::views
