#pragma once
// Gradient-boosted trees through XGBoost's C API (multi:softprob, hist). Data is passed in memory;
// no model or data file is read or written.
#include <memory>

#include "core/learners/learner.hpp"

namespace ta {

std::unique_ptr<Learner> makeBoostedTrees(const HyperParameters& params, uint64_t seed,
                                          int threads);

}  // namespace ta
