#pragma once
// The Features view's "Confused pairs" tab: a recogniser's most confused pairs of classes with
// their counts in each direction and their share of its errors; a row shows the trials behind it
// alone in the FSR map's browser (ShowTrialsCommand).
#include "views/context.hpp"

namespace ta::views {

// The study trials behind a pair's confusions (in the analysis' sample order).
std::vector<int> trialsOfPair(const Analysis& a, const ConfusedPair& pair);

// The table of `r`'s pairs (classes named by r.classes), in `a`'s order: most errors first.
void drawConfusedPairs(const ViewContext& ctx, const Analysis& a, const RecogniserMetrics& r);

}  // namespace ta::views
