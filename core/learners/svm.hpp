#pragma once
// A C-SVM with an RBF kernel and probability outputs (Platt scaling, pairwise coupling) through
// libsvm, on standardised features. Data is passed in memory; no model file is read or written.
#include <memory>

#include "core/learners/learner.hpp"

namespace ta {

std::unique_ptr<Learner> makeSvm(const HyperParameters& params, uint64_t seed);

}  // namespace ta
