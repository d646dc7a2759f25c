#pragma once
// The text report's "Accuracy by condition" section (docs/report.md#conditions): one table per
// condition column of the trials; "" when they have none.
#include <string>

#include "core/evaluation/analysis.hpp"

namespace ta::app {

std::string renderConditions(const Analysis& analysis);

}  // namespace ta::app
