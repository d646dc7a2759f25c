#pragma once
// Multinomial logistic regression with an L2 penalty on the weights (not the intercepts), as
// scikit-learn's LogisticRegression: minimises C * sum of log losses + |W|^2 / 2 by L-BFGS, on
// standardised features. Written on Eigen (docs/learners.md says why).
#include <memory>

#include "core/learners/learner.hpp"

namespace ta {

std::unique_ptr<Learner> makeLogistic(const HyperParameters& params);
std::unique_ptr<Learner> restoreLogistic(const std::string& bytes, const std::string& source);

}  // namespace ta
