#pragma once
// The report's "Uncertainty and significance" section (docs/report.md#intervals-and-tests) and
// the " [32.6, 37.8]" a number's line carries when its interval was computed.
#include <string>

#include "core/evaluation/analysis.hpp"

namespace ta::app {

// " [lower, upper]" of interval `key` in percent (or in the value's own units with `percent`
// false, 3 decimals); "" when there is no such interval.
std::string intervalSuffix(const Significance& significance, const std::string& key,
                           bool percent = true);

std::string renderSignificance(const Analysis& analysis);

}  // namespace ta::app
