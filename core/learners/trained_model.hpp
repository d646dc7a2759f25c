#pragma once
// One fitted recogniser as the live model bundle keeps it (core/live/recognizer.hpp): our Random
// Forest or any other learner (core/learners/learner.hpp), with the hyper-parameters it was fitted
// with. Moved, not copied (as a Forest); never changed after fitting.
#include <memory>
#include <string>

#include "core/learners/learner.hpp"
#include "core/progress.hpp"

namespace ta {

class TrainedModel {
 public:
  TrainedModel();               // an empty forest
  TrainedModel(Forest forest);  // NOLINT(google-explicit-constructor): a forest is a model
  TrainedModel(LearnerKind kind, const HyperParameters& params,
               std::shared_ptr<const Learner> fitted);

  // Fits `choice` on these rows (hyper-parameters by inner CV over `groups`, e.g. participants,
  // when choice.tune); the forest through Forest::train, reporting to `progress`.
  static TrainedModel fit(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
                          const std::vector<int>& groups, const LearnerChoice& choice,
                          const ForestOptions& forest, Progress* progress = nullptr);

  LearnerKind kind() const { return kind_; }
  bool isForest() const { return kind_ == LearnerKind::Forest; }
  const Forest& forest() const;  // throws std::logic_error for another learner
  const HyperParameters& parameters() const { return params_; }
  std::string describe() const;  // "forest (500 trees)", "xgboost (300 rounds, depth 3, eta 0.1)"

  int featureCount() const;
  int classCount() const;
  Eigen::MatrixXf predictProbabilities(const FeatureMatrix& x) const;

  // The learner's state (a forest: Forest::serialize, unchanged) and back; deserialize throws
  // InputError naming `source` and the field.
  std::string serialize() const;
  static TrainedModel deserialize(LearnerKind kind, const HyperParameters& params,
                                  const std::string& bytes, const std::string& source);

 private:
  LearnerKind kind_ = LearnerKind::Forest;
  HyperParameters params_;
  Forest forest_;                         // the forest
  std::shared_ptr<const Learner> other_;  // any other learner
};

}  // namespace ta
