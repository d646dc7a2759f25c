#pragma once
// Learners behind one interface (docs/learners.md): fitted on a feature matrix and labels, giving
// class probabilities for new rows, so that the cross-validation protocols, losses, near misses,
// decision rules and fusion apply unchanged to every one. The Random Forest is ours
// (core/forest/); gradient-boosted trees come from XGBoost (its C API), the kernel SVM from
// libsvm, multinomial logistic regression and k-nearest neighbours are written on Eigen. The
// SVM, logistic regression and kNN see features standardised on the rows they are fitted on.
// None of them reads or writes a file: a fitted learner gives its state as bytes (serialize) and
// restoreLearner rebuilds it, for the model bundle io/live_model writes.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/features/features.hpp"
#include "core/forest/forest.hpp"

namespace ta {

namespace bytes {
class Reader;
class Writer;
}  // namespace bytes

enum class LearnerKind { Forest, Boosting, Svm, Logistic, Knn };

const std::vector<LearnerKind>& allLearners();  // in the order above
const char* learnerName(LearnerKind kind);      // "forest", "xgboost", "svm", "logistic", "knn"
const char* learnerTitle(LearnerKind kind);     // "Random Forest", "XGBoost", ...
std::optional<LearnerKind> parseLearner(const std::string& name);
std::string learnerNameList();  // "forest, xgboost, svm, logistic, knn"

// One learner's hyper-parameters; each learner reads its own fields.
struct HyperParameters {
  int rounds = 100;          // xgboost: boosting rounds
  int depth = 3;             // xgboost: max_depth
  double eta = 0.1;          // xgboost: learning rate
  double subsample = 1.0;    // xgboost: row subsample per round
  double colsample = 1.0;    // xgboost: column subsample per tree
  double cost = 1.0;         // svm: C; logistic: C (inverse L2 strength, as scikit-learn's)
  double gammaFactor = 1.0;  // svm: gamma = gammaFactor / (p * variance of the standardised rows)
  int neighbours = 5;        // knn: k
  std::string describe(LearnerKind kind) const;  // e.g. "C 10, gamma 1 x scale"
};

// Which learner, and how its hyper-parameters are set. The forest's own options (trees, mtry)
// travel beside it as ForestOptions, whose seed and threads serve every learner.
struct LearnerChoice {
  LearnerKind kind = LearnerKind::Forest;
  HyperParameters params;  // used as is when !tune
  bool tune = true;        // choose params by inner cross-validation on the training rows
  int innerFolds = 3;
  bool isForest() const { return kind == LearnerKind::Forest; }
  // e.g. "forest (500 trees)", "svm (tuned by inner 3-fold CV)", "knn (k 10)"
  std::string describe(const ForestOptions& forest) const;
};

class Learner {
 public:
  virtual ~Learner() = default;
  // labels[i] in [0, classCount). Throws std::invalid_argument for inconsistent inputs.
  virtual void fit(const FeatureMatrix& x, const std::vector<int>& labels, int classCount) = 0;
  // Rows of x -> rows of class probabilities (n x classCount), each row summing to 1.
  virtual Eigen::MatrixXf predictProbabilities(const FeatureMatrix& x) const = 0;
  // After fit (or restoreLearner): the columns and classes it was fitted on.
  virtual int featureCount() const = 0;
  virtual int classCount() const = 0;
  // The fitted state (core/learners/learner_bytes.hpp); restoreLearner reads it back into a
  // learner that predicts exactly the same probabilities.
  virtual std::string serialize() const = 0;
};

// Rebuilds a fitted learner of this kind from serialize()'s bytes. Throws InputError naming
// `source` and the field for truncated, corrupt or inconsistent bytes. `threads` (0 = all
// cores) serves prediction where the learner uses threads.
std::unique_ptr<Learner> restoreLearner(LearnerKind kind, const std::string& bytes,
                                        const std::string& source, int threads = 1);

// A learner with fixed hyper-parameters. `threads` 0 = all cores.
std::unique_ptr<Learner> makeLearner(LearnerKind kind, const HyperParameters& params,
                                     const ForestOptions& forest, uint64_t seed, int threads);

// The candidates inner cross-validation chooses from (one, the forest's options, for the forest).
std::vector<HyperParameters> tuningGrid(LearnerKind kind);

struct FittedLearner {
  std::unique_ptr<Learner> model;
  HyperParameters chosen;
  double innerAccuracy = 0;  // NaN when not tuned
};

// Chooses the hyper-parameters by `innerFolds`-fold cross-validation on these rows only (folds of
// whole groups, e.g. participants, when `groups` has at least innerFolds distinct values;
// stratified folds otherwise), then fits on all of them. Deterministic for a seed.
FittedLearner fitLearner(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
                         const std::vector<int>& groups, const LearnerChoice& choice,
                         const ForestOptions& forest, uint64_t seed, int threads);

// Column means and standard deviations of the rows a learner is fitted on (constant columns
// keep a scale of 1).
struct Standardizer {
  Eigen::RowVectorXf mean, scale;
  void fit(const FeatureMatrix& x);
  FeatureMatrix apply(const FeatureMatrix& x) const;
  void write(bytes::Writer& out) const;
  // `features` columns, every mean finite and every scale finite and > 0.
  void read(bytes::Reader& in, int features);
};

}  // namespace ta
