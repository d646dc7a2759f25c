#pragma once
// One participant's share of an analysis: what the GUI's confusion, loss and fusion views show
// when a participant is chosen (in the Features view's per-participant chart).
#include "core/evaluation/analysis.hpp"

namespace ta {

// `a` with every per-sample result restricted to the samples of study participant `participant`
// (their pooled-CV decisions, their individual model's, the gesture recogniser's and the
// leave-one-participant-out model's): confusions, accuracies, per-class scores, loss tables, near
// misses, the Fig. 10 grids, the decision rules and the fusion sweep, all recomputed from those
// samples. The forests are not retrained: these are the same out-of-fold decisions, counted on one
// person. What is about everyone stays everyone's: feature importance, the explanation's
// per-participant and per-class tables, intervals and tests, the condition breakdown.
// `studyName` gains the participant's id. Throws std::out_of_range for a participant without
// samples in the analysis.
Analysis participantShare(const Analysis& a, int participant, const std::string& participantId);

}  // namespace ta
