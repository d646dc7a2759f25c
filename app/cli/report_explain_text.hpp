#pragma once
// The report's explanation as text: every recogniser's macro-F1, balanced accuracy and kappa with
// its per-class precision, recall and F1; the most confused pairs; accuracy per participant; the
// features each recogniser relies on (docs/report.md#explaining-the-results).
#include <string>

#include "core/evaluation/analysis.hpp"

namespace ta::app {

std::string renderExplanation(const Analysis& analysis, int topFeatures = 15);

}  // namespace ta::app
