#include "core/learners/knn.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "core/learners/learner_bytes.hpp"

namespace ta {
namespace {

class Knn final : public Learner {
 public:
  explicit Knn(const HyperParameters& params) : params_(params) {}

  void fit(const FeatureMatrix& x, const std::vector<int>& labels, int classCount) override {
    if (int64_t(labels.size()) != x.rows() || x.rows() == 0 || classCount < 1 ||
        params_.neighbours < 1)
      throw std::invalid_argument("knn: bad inputs");
    standardizer_.fit(x);
    train_ = standardizer_.apply(x);
    norms_ = train_.rowwise().squaredNorm();
    labels_ = labels;
    classes_ = classCount;
  }

  Eigen::MatrixXf predictProbabilities(const FeatureMatrix& x) const override {
    const FeatureMatrix z = standardizer_.apply(x);
    const int k = std::min<int>(params_.neighbours, int(train_.rows()));
    Eigen::MatrixXf out = Eigen::MatrixXf::Zero(z.rows(), classes_);
    constexpr Eigen::Index kBlock = 256;
    std::vector<int> order(size_t(train_.rows()));
    for (Eigen::Index start = 0; start < z.rows(); start += kBlock) {
      const Eigen::Index rows = std::min(kBlock, z.rows() - start);
      // |a - b|^2 without |a|^2, which is the same for every training row.
      const Eigen::MatrixXf cross = z.middleRows(start, rows) * train_.transpose();
      for (Eigen::Index i = 0; i < rows; ++i) {
        const Eigen::VectorXf d = norms_ - 2 * cross.row(i).transpose();
        std::iota(order.begin(), order.end(), 0);
        std::partial_sort(order.begin(), order.begin() + k, order.end(),
                          [&](int a, int b) { return d[a] < d[b] || (d[a] == d[b] && a < b); });
        for (int j = 0; j < k; ++j)
          out(start + i, labels_[size_t(order[size_t(j)])]) += 1.0f / float(k);
      }
    }
    return out;
  }

  int featureCount() const override { return int(train_.cols()); }
  int classCount() const override { return classes_; }

  std::string serialize() const override {
    bytes::Writer out;
    out.put(uint32_t(classes_));
    out.put(uint32_t(train_.cols()));
    out.put(uint32_t(params_.neighbours));
    standardizer_.write(out);
    out.putArray(train_.data(), size_t(train_.size()));
    out.putArray(labels_.data(), labels_.size());
    return out.take();
  }

  void restore(const std::string& bytes, const std::string& source) {
    bytes::Reader in(bytes, source);
    classes_ = int(in.count("classes", 1, 1 << 16));
    const int p = int(in.count("features", 1, 1 << 20));
    params_.neighbours = int(in.count("neighbours", 1, 1 << 24));
    standardizer_.read(in, p);
    const std::vector<float> rows = in.getFiniteArray<float>("training rows", -1);
    if (rows.empty() || rows.size() % size_t(p) != 0)
      in.fail("training rows", "a whole number of rows of " + std::to_string(p) + " features");
    const int64_t n = int64_t(rows.size() / size_t(p));
    labels_ = in.getArray<int>("training labels", n);
    for (int l : labels_)
      if (l < 0 || l >= classes_)
        in.fail("training labels", "labels in 0.." + std::to_string(classes_ - 1));
    in.finish("knn");
    train_ = Eigen::Map<const FeatureMatrix>(rows.data(), n, p);
    norms_ = train_.rowwise().squaredNorm();
  }

 private:
  HyperParameters params_;
  Standardizer standardizer_;
  FeatureMatrix train_;
  Eigen::VectorXf norms_;
  std::vector<int> labels_;
  int classes_ = 0;
};

}  // namespace

std::unique_ptr<Learner> makeKnn(const HyperParameters& params) {
  return std::make_unique<Knn>(params);
}

std::unique_ptr<Learner> restoreKnn(const std::string& bytes, const std::string& source) {
  auto learner = std::make_unique<Knn>(HyperParameters{});
  learner->restore(bytes, source);
  return learner;
}

}  // namespace ta
