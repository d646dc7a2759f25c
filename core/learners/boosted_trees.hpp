#pragma once
// Gradient-boosted trees through XGBoost's C API (multi:softprob, hist). Data is passed in memory;
// no model or data file is read or written: the fitted booster is stored as XGBoost's own binary
// model (UBJSON, XGBoosterSaveModelToBuffer) inside our bytes and loaded back from memory.
#include <memory>

#include "core/learners/learner.hpp"

namespace ta {

std::unique_ptr<Learner> makeBoostedTrees(const HyperParameters& params, uint64_t seed,
                                          int threads);
std::unique_ptr<Learner> restoreBoostedTrees(const std::string& bytes, const std::string& source,
                                             int threads);

}  // namespace ta
