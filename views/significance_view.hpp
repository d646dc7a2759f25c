#pragma once
// The uncertainty view: every accuracy and loss with its 95% interval over participants (a bar
// with whiskers), the paired comparisons, and a small histogram of each permutation test's null
// distribution with the observed accuracy (docs/report.md#intervals-and-tests).
#include "views/context.hpp"

namespace ta::views {

class SignificanceView {
 public:
  void draw(const ViewContext& ctx);
};

}  // namespace ta::views
