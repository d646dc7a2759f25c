#pragma once
// A C-SVM with an RBF kernel and probability outputs (Platt scaling, pairwise coupling) through
// libsvm, on standardised features. Data is passed in memory; no model file is read or written:
// the fitted model's fields are copied into our own arrays and stored exactly (docs/learners.md).
#include <memory>

#include "core/learners/learner.hpp"

namespace ta {

std::unique_ptr<Learner> makeSvm(const HyperParameters& params, uint64_t seed);
std::unique_ptr<Learner> restoreSvm(const std::string& bytes, const std::string& source);

}  // namespace ta
