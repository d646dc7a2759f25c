#include "core/learners/learner.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "core/error.hpp"
#include "core/learners/boosted_trees.hpp"
#include "core/learners/knn.hpp"
#include "core/learners/learner_bytes.hpp"
#include "core/learners/logistic.hpp"
#include "core/learners/svm.hpp"
#include "core/random.hpp"

namespace ta {
namespace {

struct LearnerInfo {
  LearnerKind kind;
  const char* name;
  const char* title;
};
constexpr LearnerInfo kLearners[] = {
    {LearnerKind::Forest, "forest", "Random Forest"},
    {LearnerKind::Boosting, "xgboost", "XGBoost"},
    {LearnerKind::Svm, "svm", "SVM (RBF)"},
    {LearnerKind::Logistic, "logistic", "logistic regression"},
    {LearnerKind::Knn, "knn", "k-nearest neighbours"},
};

const LearnerInfo& info(LearnerKind kind) {
  for (const LearnerInfo& l : kLearners)
    if (l.kind == kind) return l;
  throw std::invalid_argument("unknown learner");
}

// Our Random Forest (core/forest/) as a learner.
class ForestLearner final : public Learner {
 public:
  ForestLearner(const ForestOptions& options, uint64_t seed, int threads) : options_(options) {
    options_.seed = seed;
    options_.threads = threads;
  }
  explicit ForestLearner(Forest forest) : forest_(std::move(forest)) {}
  void fit(const FeatureMatrix& x, const std::vector<int>& labels, int classCount) override {
    forest_.train(x, labels, classCount, options_);
  }
  Eigen::MatrixXf predictProbabilities(const FeatureMatrix& x) const override {
    return forest_.predictProbabilities(x);
  }
  int featureCount() const override { return forest_.featureCount(); }
  int classCount() const override { return forest_.classCount(); }
  std::string serialize() const override { return forest_.serialize(); }

 private:
  ForestOptions options_;
  Forest forest_;
};

FeatureMatrix rowsOf(const FeatureMatrix& x, const std::vector<int>& rows) {
  FeatureMatrix out(Eigen::Index(rows.size()), x.cols());
  for (size_t i = 0; i < rows.size(); ++i)
    out.row(Eigen::Index(i)) = x.row(rows[i]);
  return out;
}

// Whole groups dealt to folds after a seeded shuffle, when there are enough of them.
std::vector<int> innerFoldsOf(const std::vector<int>& labels, const std::vector<int>& groups,
                              int folds, uint64_t seed) {
  const std::set<int> distinct(groups.begin(), groups.end());
  if (groups.size() == labels.size() && int(distinct.size()) >= folds) {
    std::vector<int> order(distinct.begin(), distinct.end());
    Rng rng(seed);
    rng.shuffle(order.begin(), order.end());
    std::map<int, int> foldOfGroup;
    for (size_t i = 0; i < order.size(); ++i)
      foldOfGroup[order[i]] = int(i % size_t(folds));
    std::vector<int> out;
    for (int g : groups)
      out.push_back(foldOfGroup[g]);
    return out;
  }
  std::vector<int> out(labels.size());
  std::map<int, std::vector<int>> byClass;
  for (size_t i = 0; i < labels.size(); ++i)
    byClass[labels[i]].push_back(int(i));
  Rng rng(seed);
  int position = 0;
  for (auto& [label, rows] : byClass) {
    rng.shuffle(rows.begin(), rows.end());
    for (size_t j = 0; j < rows.size(); ++j)
      out[size_t(rows[j])] = int((position + j) % size_t(folds));
    position = int((position + rows.size()) % size_t(folds));
  }
  return out;
}

double innerAccuracy(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
                     const std::vector<int>& fold, int folds, LearnerKind kind,
                     const ForestOptions& forest, const HyperParameters& params, uint64_t seed,
                     int threads) {
  int64_t correct = 0, tested = 0;
  for (int f = 0; f < folds; ++f) {
    std::vector<int> train, test, trainLabels;
    for (size_t i = 0; i < labels.size(); ++i)
      (fold[i] == f ? test : train).push_back(int(i));
    if (train.empty() || test.empty()) continue;
    for (int r : train)
      trainLabels.push_back(labels[size_t(r)]);
    auto model = makeLearner(kind, params, forest, deriveSeed(seed, uint64_t(f)), threads);
    model->fit(rowsOf(x, train), trainLabels, classCount);
    const Eigen::MatrixXf p = model->predictProbabilities(rowsOf(x, test));
    for (size_t i = 0; i < test.size(); ++i) {
      Eigen::Index best = 0;
      p.row(Eigen::Index(i)).maxCoeff(&best);
      correct += int(best) == labels[size_t(test[i])];
      ++tested;
    }
  }
  return tested > 0 ? double(correct) / double(tested) : 0.0;
}

}  // namespace

const std::vector<LearnerKind>& allLearners() {
  static const std::vector<LearnerKind> all = {LearnerKind::Forest, LearnerKind::Boosting,
                                               LearnerKind::Svm, LearnerKind::Logistic,
                                               LearnerKind::Knn};
  return all;
}

const char* learnerName(LearnerKind kind) {
  return info(kind).name;
}
const char* learnerTitle(LearnerKind kind) {
  return info(kind).title;
}

std::optional<LearnerKind> parseLearner(const std::string& name) {
  for (const LearnerInfo& l : kLearners)
    if (name == l.name) return l.kind;
  if (name == "rf") return LearnerKind::Forest;
  return std::nullopt;
}

std::string learnerNameList() {
  std::string out;
  for (const LearnerInfo& l : kLearners)
    out += (out.empty() ? "" : ", ") + std::string(l.name);
  return out;
}

std::string HyperParameters::describe(LearnerKind kind) const {
  switch (kind) {
    case LearnerKind::Forest:
      return "";
    case LearnerKind::Boosting:
      return std::to_string(rounds) + " rounds, depth " + std::to_string(depth) + ", eta " +
             messageNumber(eta) + (subsample < 1 ? ", subsample " + messageNumber(subsample) : "") +
             (colsample < 1 ? ", colsample " + messageNumber(colsample) : "");
    case LearnerKind::Svm:
      return "C " + messageNumber(cost) + ", gamma " + messageNumber(gammaFactor) + " x scale";
    case LearnerKind::Logistic:
      return "C " + messageNumber(cost);
    case LearnerKind::Knn:
      return "k " + std::to_string(neighbours);
  }
  return "";
}

std::string LearnerChoice::describe(const ForestOptions& forest) const {
  std::string s = learnerName(kind);
  if (kind == LearnerKind::Forest)
    return s + " (" + std::to_string(forest.trees) + " trees" +
           (forest.mtry > 0 ? ", mtry " + std::to_string(forest.mtry) : "") + ")";
  if (tune) return s + " (tuned by inner " + std::to_string(innerFolds) + "-fold CV)";
  return s + " (" + params.describe(kind) + ")";
}

std::unique_ptr<Learner> makeLearner(LearnerKind kind, const HyperParameters& params,
                                     const ForestOptions& forest, uint64_t seed, int threads) {
  switch (kind) {
    case LearnerKind::Forest:
      return std::make_unique<ForestLearner>(forest, seed, threads);
    case LearnerKind::Boosting:
      return makeBoostedTrees(params, seed, threads);
    case LearnerKind::Svm:
      return makeSvm(params, seed);
    case LearnerKind::Logistic:
      return makeLogistic(params);
    case LearnerKind::Knn:
      return makeKnn(params);
  }
  throw std::invalid_argument("makeLearner: unknown learner");
}

std::unique_ptr<Learner> restoreLearner(LearnerKind kind, const std::string& bytes,
                                        const std::string& source, int threads) {
  switch (kind) {
    case LearnerKind::Forest:
      return std::make_unique<ForestLearner>(Forest::deserialize(bytes, source));
    case LearnerKind::Boosting:
      return restoreBoostedTrees(bytes, source, threads);
    case LearnerKind::Svm:
      return restoreSvm(bytes, source);
    case LearnerKind::Logistic:
      return restoreLogistic(bytes, source);
    case LearnerKind::Knn:
      return restoreKnn(bytes, source);
  }
  throw std::invalid_argument("restoreLearner: unknown learner");
}

std::vector<HyperParameters> tuningGrid(LearnerKind kind) {
  std::vector<HyperParameters> grid;
  HyperParameters h;
  switch (kind) {
    case LearnerKind::Forest:
      grid.push_back(h);
      break;
    case LearnerKind::Boosting:
      for (int rounds : {100, 300}) {
        h.rounds = rounds;
        grid.push_back(h);
      }
      break;
    case LearnerKind::Svm:
      for (double c : {1.0, 10.0})
        for (double g : {0.5, 1.0}) {
          h.cost = c;
          h.gammaFactor = g;
          grid.push_back(h);
        }
      break;
    case LearnerKind::Logistic:
      for (double c : {0.01, 0.1, 1.0, 10.0}) {
        h.cost = c;
        grid.push_back(h);
      }
      break;
    case LearnerKind::Knn:
      for (int k : {5, 10, 20, 40}) {
        h.neighbours = k;
        grid.push_back(h);
      }
      break;
  }
  return grid;
}

FittedLearner fitLearner(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
                         const std::vector<int>& groups, const LearnerChoice& choice,
                         const ForestOptions& forest, uint64_t seed, int threads) {
  if (int64_t(labels.size()) != x.rows())
    throw std::invalid_argument("fitLearner: labels do not match the rows");
  FittedLearner out;
  out.chosen = choice.params;
  out.innerAccuracy = std::nan("");
  const std::vector<HyperParameters> grid = tuningGrid(choice.kind);
  const int folds = std::max(2, choice.innerFolds);
  if (choice.tune && grid.size() > 1 && int64_t(labels.size()) >= 2 * folds) {
    const uint64_t innerSeed = deriveSeed(seed, 0x1e4a7u);
    const std::vector<int> fold = innerFoldsOf(labels, groups, folds, innerSeed);
    for (const HyperParameters& h : grid) {
      const double a = innerAccuracy(x, labels, classCount, fold, folds, choice.kind, forest, h,
                                     innerSeed, threads);
      if (std::isnan(out.innerAccuracy) || a > out.innerAccuracy) {
        out.innerAccuracy = a;
        out.chosen = h;
      }
    }
  }
  out.model = makeLearner(choice.kind, out.chosen, forest, seed, threads);
  out.model->fit(x, labels, classCount);
  return out;
}

void Standardizer::fit(const FeatureMatrix& x) {
  const Eigen::Index p = x.cols();
  mean = Eigen::RowVectorXf::Zero(p);
  scale = Eigen::RowVectorXf::Ones(p);
  if (x.rows() == 0) return;
  for (Eigen::Index j = 0; j < p; ++j) {
    double s = 0, s2 = 0;
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      s += x(i, j);
    const double m = s / double(x.rows());
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      s2 += (x(i, j) - m) * (x(i, j) - m);
    const double sd = std::sqrt(s2 / double(x.rows()));
    mean[j] = float(m);
    scale[j] = sd > 1e-12 ? float(sd) : 1.0f;
  }
}

FeatureMatrix Standardizer::apply(const FeatureMatrix& x) const {
  FeatureMatrix out = x;
  for (Eigen::Index i = 0; i < out.rows(); ++i)
    out.row(i) = (out.row(i) - mean).cwiseQuotient(scale);
  return out;
}

void Standardizer::write(bytes::Writer& out) const {
  out.putArray(mean.data(), size_t(mean.size()));
  out.putArray(scale.data(), size_t(scale.size()));
}

void Standardizer::read(bytes::Reader& in, int features) {
  const std::vector<float> m = in.getFiniteArray<float>("standardisation means", features);
  const std::vector<float> s = in.getFiniteArray<float>("standardisation scales", features);
  for (float v : s)
    if (!(v > 0)) in.fail("standardisation scales", "positive scales");
  mean = Eigen::Map<const Eigen::RowVectorXf>(m.data(), features);
  scale = Eigen::Map<const Eigen::RowVectorXf>(s.data(), features);
}

}  // namespace ta
