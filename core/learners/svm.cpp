#include "core/learners/svm.hpp"

#include <libsvm/svm.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>

namespace ta {
namespace {

void quiet(const char*) {}

// libsvm draws the folds of its probability calibration from rand(): training holds this lock
// and seeds rand() first, so a fit is the same whatever else runs.
std::mutex& randMutex() {
  static std::mutex m;
  return m;
}

class Svm final : public Learner {
 public:
  Svm(const HyperParameters& params, uint64_t seed) : params_(params), seed_(seed) {}
  ~Svm() override { release(); }

  void fit(const FeatureMatrix& x, const std::vector<int>& labels, int classCount) override {
    if (int64_t(labels.size()) != x.rows() || x.rows() == 0 || classCount < 1)
      throw std::invalid_argument("svm: labels do not match the rows");
    release();
    classes_ = classCount;
    standardizer_.fit(x);
    const FeatureMatrix z = standardizer_.apply(x);
    const int n = int(z.rows()), p = int(z.cols());
    nodes_.assign(size_t(n) * size_t(p + 1), svm_node{-1, 0.0});
    rows_.resize(size_t(n));
    y_.resize(size_t(n));
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
      svm_node* row = &nodes_[size_t(i) * size_t(p + 1)];
      for (int j = 0; j < p; ++j) {
        row[j] = svm_node{j + 1, double(z(i, j))};
        sum += z(i, j);
        sum2 += double(z(i, j)) * z(i, j);
      }
      rows_[size_t(i)] = row;
      y_[size_t(i)] = labels[size_t(i)];
    }
    // scikit-learn's gamma='scale': 1 / (p * variance of all the training values).
    const double count = double(n) * double(p);
    const double var = count > 0 ? sum2 / count - (sum / count) * (sum / count) : 1.0;
    svm_parameter param{};
    param.svm_type = C_SVC;
    param.kernel_type = RBF;
    param.gamma = params_.gammaFactor / (double(std::max(1, p)) * (var > 0 ? var : 1.0));
    param.C = params_.cost;
    param.cache_size = 200;
    param.eps = 1e-3;
    param.shrinking = 1;
    param.probability = 1;
    problem_.l = n;
    problem_.y = y_.data();
    problem_.x = rows_.data();
    if (const char* why = svm_check_parameter(&problem_, &param))
      throw std::invalid_argument(std::string("svm: ") + why);
    std::lock_guard lock(randMutex());
    svm_set_print_string_function(quiet);
    std::srand(unsigned(seed_ ^ (seed_ >> 32)));
    model_ = svm_train(&problem_, &param);
    labelOrder_.assign(size_t(svm_get_nr_class(model_)), 0);
    svm_get_labels(model_, labelOrder_.data());
    probabilistic_ = svm_check_probability_model(model_) != 0;
  }

  Eigen::MatrixXf predictProbabilities(const FeatureMatrix& x) const override {
    if (!model_) throw std::logic_error("svm: predict before fit");
    const FeatureMatrix z = standardizer_.apply(x);
    const int p = int(z.cols());
    Eigen::MatrixXf out = Eigen::MatrixXf::Zero(z.rows(), classes_);
    std::vector<svm_node> row(size_t(p + 1), svm_node{-1, 0.0});
    std::vector<double> estimates(labelOrder_.size(), 0.0);
    for (Eigen::Index i = 0; i < z.rows(); ++i) {
      for (int j = 0; j < p; ++j)
        row[size_t(j)] = svm_node{j + 1, double(z(i, j))};
      if (probabilistic_) {
        svm_predict_probability(model_, row.data(), estimates.data());
        for (size_t k = 0; k < labelOrder_.size(); ++k)
          out(i, labelOrder_[k]) = float(estimates[k]);
      } else {  // a single class in training: certain
        out(i, int(svm_predict(model_, row.data()))) = 1;
      }
    }
    return out;
  }

 private:
  void release() {
    if (model_) svm_free_and_destroy_model(&model_);
    model_ = nullptr;
  }

  HyperParameters params_;
  uint64_t seed_;
  int classes_ = 0;
  Standardizer standardizer_;
  std::vector<svm_node> nodes_;  // the support vectors point into these rows
  std::vector<svm_node*> rows_;
  std::vector<double> y_;
  svm_problem problem_{};
  svm_model* model_ = nullptr;
  std::vector<int> labelOrder_;
  bool probabilistic_ = false;
};

}  // namespace

std::unique_ptr<Learner> makeSvm(const HyperParameters& params, uint64_t seed) {
  return std::make_unique<Svm>(params, seed);
}

}  // namespace ta
