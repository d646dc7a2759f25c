#pragma once
// The cross-validation protocols' splits run by a learner other than the forest
// (core/learners/): each split's learner has its hyper-parameters chosen by inner
// cross-validation on that split's training rows only (folds of whole participants where the
// training rows hold enough of them), is fitted on them, and gives the probabilities of the
// split's test rows. Splits run in parallel, each learner on one thread, so the result is the
// same for any thread count.
#include <vector>

#include "core/evaluation/cv.hpp"

namespace ta::detail {

struct LearnerSplit {
  const std::vector<int>* train;
  const std::vector<int>* test;
  int fold = 0;
};

// Fills result.probabilities, decided and fold for every split's test rows, and
// result.chosenParameters (one per split). Progress: options.forest.trees steps per split, as the
// forest's protocols count.
void fitSplitLearners(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
                      const std::vector<int>& participants, const std::vector<LearnerSplit>& splits,
                      const CvOptions& options, Progress* progress, CvResult& result);

}  // namespace ta::detail
