#pragma once
// The permutation test of a recogniser against chance (docs/report.md#permutation-tests): the
// labels permuted within each participant, the whole cross-validation rerun on the same folds
// for each permutation, the observed accuracy compared with that null distribution.
#include <cstdint>
#include <string>
#include <vector>

#include "core/evaluation/cv.hpp"

namespace ta {

struct PermutationTest {
  std::string recogniser;    // "affect pooled", ...
  double observed = 0;       // the recogniser's accuracy (CvResult::accuracy)
  std::vector<double> null;  // the accuracy of each permutation, in permutation order
  double pValue = 1;         // (1 + #{null >= observed}) / (1 + permutations)
  double nullMean = 0;       // ~ chance for this protocol and these class frequencies
  double seconds = 0;        // wall clock of the permutations
  bool ran() const { return !null.empty(); }
};

// Labels permuted within participant: each participant's labels shuffled among their own samples
// (their class frequencies kept, any link to the touch broken), seeded by (seed, permutation).
std::vector<int> permuteWithinParticipants(const std::vector<int>& labels,
                                           const std::vector<int>& participants, uint64_t seed,
                                           int permutation);

// `observed` is the CV of `labels` on rows x; `options` its protocol (mode, forest). Each
// permutation reruns crossValidate on the observed folds (observed.fold) with the permuted
// labels: the features and the folds are the observed run's. The forest seeds are the observed
// run's too, so the identity permutation would give `observed` again. `progress` advances by each
// permutation's trees when it is done (the caller sets its total) and cancels between them.
PermutationTest permutationTest(const FeatureMatrix& x, const CvResult& observed,
                                const CvOptions& options, int permutations, uint64_t seed,
                                Progress* progress = nullptr);

}  // namespace ta
