#pragma once
// View 4, gesture fusion: an alpha slider that re-fuses the cached out-of-fold distributions on
// every change (no retraining), and accuracy against alpha for the RF gesture recogniser and the
// gesture oracle (the paper's Fig. 12) with the current alpha marked.
#include "views/context.hpp"

namespace ta::views {

class FusionView {
 public:
  void draw(const ViewContext& ctx);
};

}  // namespace ta::views
