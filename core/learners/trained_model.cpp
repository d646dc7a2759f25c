#include "core/learners/trained_model.hpp"

#include <stdexcept>

namespace ta {

TrainedModel::TrainedModel() = default;

TrainedModel::TrainedModel(Forest forest) : forest_(std::move(forest)) {}

TrainedModel::TrainedModel(LearnerKind kind, const HyperParameters& params,
                           std::shared_ptr<const Learner> fitted)
    : kind_(kind), params_(params), other_(std::move(fitted)) {
  if (kind == LearnerKind::Forest || !other_)
    throw std::invalid_argument("TrainedModel: a fitted learner other than the forest");
}

TrainedModel TrainedModel::fit(const FeatureMatrix& x, const std::vector<int>& labels,
                               int classCount, const std::vector<int>& groups,
                               const LearnerChoice& choice, const ForestOptions& forest,
                               Progress* progress) {
  if (choice.isForest()) {
    Forest f;
    f.train(x, labels, classCount, forest, progress);
    return TrainedModel(std::move(f));
  }
  FittedLearner fitted =
      fitLearner(x, labels, classCount, groups, choice, forest, forest.seed, forest.threads);
  return TrainedModel(choice.kind, fitted.chosen, std::move(fitted.model));
}

const Forest& TrainedModel::forest() const {
  if (!isForest()) throw std::logic_error("TrainedModel: not a forest");
  return forest_;
}

std::string TrainedModel::describe() const {
  if (isForest()) return "forest (" + std::to_string(forest_.treeCount()) + " trees)";
  return std::string(learnerName(kind_)) + " (" + params_.describe(kind_) + ")";
}

int TrainedModel::featureCount() const {
  return isForest() ? forest_.featureCount() : other_->featureCount();
}

int TrainedModel::classCount() const {
  return isForest() ? forest_.classCount() : other_->classCount();
}

Eigen::MatrixXf TrainedModel::predictProbabilities(const FeatureMatrix& x) const {
  return isForest() ? forest_.predictProbabilities(x) : other_->predictProbabilities(x);
}

std::string TrainedModel::serialize() const {
  return isForest() ? forest_.serialize() : other_->serialize();
}

TrainedModel TrainedModel::deserialize(LearnerKind kind, const HyperParameters& params,
                                       const std::string& bytes, const std::string& source) {
  if (kind == LearnerKind::Forest) return TrainedModel(Forest::deserialize(bytes, source));
  return TrainedModel(kind, params, restoreLearner(kind, bytes, source, 1));
}

}  // namespace ta
