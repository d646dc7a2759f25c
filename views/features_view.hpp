#pragma once
// The Features view: why recognition succeeds or fails. Sorted feature importance (permutation,
// coloured by sensor group) for the emotion or the gesture recogniser; the selected feature's
// distribution per emotion (affect-grid order) and per gesture; accuracy per participant with
// the pooled figure marked (click: the FSR map shows that participant's trials); importance per
// participant; the per-class table of every recogniser.
#include "views/context.hpp"

namespace ta::views {

class FeaturesView {
 public:
  void draw(const ViewContext& ctx);

 private:
  void drawTables(const ViewContext& ctx, const Analysis& a, float width, float height);
  void drawParticipantImportance(const Analysis& a, float width, float height, float scale);

  bool gestures_ = false;  // importance of the gesture recogniser instead of the affect one
  int feature_ = -1;       // selected feature column (-1: the most important)
  int recogniser_ = 0;     // index into explanation.recognisers for the table
};

}  // namespace ta::views
