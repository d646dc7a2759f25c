#pragma once
// Accuracy broken down by each condition column of a study's trials (docs/report.md#conditions):
// HAART's substrate and cover, a lab's own manifest columns, anything a recording adds. Columns
// are free categorical metadata: every column any trial has, every value it takes (trials without
// the column count under "-"), in the order the values sort. Computed from the analysis'
// out-of-fold decisions, so no forest is grown for it.
#include <string>
#include <vector>

#include "core/evaluation/cv.hpp"
#include "core/study.hpp"

namespace ta {

struct ConditionValueResult {
  std::string value;  // "-" for trials without the column
  int samples = 0;    // the analysis' samples (trials) with this value
  // Accuracy of each recogniser on them (NaN when the recogniser did not run or tested none).
  double affectPooled = 0, affectIndividual = 0, gesturePooled = 0;
};

struct ConditionBreakdown {
  std::string column;  // e.g. "substrate"
  std::vector<ConditionValueResult> values;
};

inline constexpr const char* kNoConditionValue = "-";

// The columns of the trials that `sampleTrial` maps the samples to (a column that is the CV's
// own split, `challenge_split`, is left out); empty when no trial has a condition.
std::vector<ConditionBreakdown> breakDownByCondition(const Study& study,
                                                     const std::vector<int>& sampleTrial,
                                                     const CvResult* affectPooled,
                                                     const CvResult* affectIndividual,
                                                     const CvResult* gesturePooled);

}  // namespace ta
