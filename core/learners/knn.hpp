#pragma once
// k-nearest neighbours (Euclidean, on standardised features): a row's class probabilities are
// the fractions of its k nearest training rows in each class (ties in distance: the earlier
// training row), as scikit-learn's KNeighborsClassifier with uniform weights. Written on Eigen.
#include <memory>

#include "core/learners/learner.hpp"

namespace ta {

std::unique_ptr<Learner> makeKnn(const HyperParameters& params);
std::unique_ptr<Learner> restoreKnn(const std::string& bytes, const std::string& source);

}  // namespace ta
