#include "core/learners/logistic.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "core/learners/learner_bytes.hpp"

namespace ta {
namespace {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

constexpr int kMaxIterations = 500;
constexpr int kMemory = 10;
constexpr double kGradientTolerance = 1e-6;

// Row-wise softmax of z, in place.
void softmaxRows(Matrix& z) {
  for (Eigen::Index i = 0; i < z.rows(); ++i) {
    const double m = z.row(i).maxCoeff();
    z.row(i) = (z.row(i).array() - m).exp();
    z.row(i) /= z.row(i).sum();
  }
}

// The objective (mean log loss + |W|^2 / (2 C n)) and its gradient, parameters stacked as
// [W (p x K) column-major; b (K)].
struct Objective {
  const Matrix& x;  // n x p
  const Matrix& y;  // n x K one-hot
  double penalty;   // 1 / (C n)

  double operator()(const Vector& theta, Vector& gradient) const {
    const Eigen::Index p = x.cols(), k = y.cols(), n = x.rows();
    const Eigen::Map<const Matrix> w(theta.data(), p, k);
    const Eigen::Map<const Vector> b(theta.data() + p * k, k);
    Matrix z = x * w;
    z.rowwise() += b.transpose();
    double loss = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double m = z.row(i).maxCoeff();
      const double lse = m + std::log((z.row(i).array() - m).exp().sum());
      loss += lse - z.row(i).dot(y.row(i));
    }
    softmaxRows(z);
    const Matrix residual = (z - y) / double(n);
    gradient.resize(theta.size());
    Eigen::Map<Matrix>(gradient.data(), p, k) = x.transpose() * residual + penalty * w;
    Eigen::Map<Vector>(gradient.data() + p * k, k) = residual.colwise().sum().transpose();
    return loss / double(n) + 0.5 * penalty * w.squaredNorm();
  }
};

// Limited-memory BFGS with a backtracking (Armijo) line search.
Vector minimise(const Objective& f, Vector theta) {
  Vector g;
  double fx = f(theta, g);
  std::deque<Vector> s, yv;
  std::deque<double> rho;
  for (int it = 0; it < kMaxIterations; ++it) {
    if (g.lpNorm<Eigen::Infinity>() < kGradientTolerance) break;
    Vector q = g;
    std::vector<double> alpha(s.size());
    for (int j = int(s.size()) - 1; j >= 0; --j) {
      alpha[size_t(j)] = rho[size_t(j)] * s[size_t(j)].dot(q);
      q -= alpha[size_t(j)] * yv[size_t(j)];
    }
    if (!s.empty()) q *= s.back().dot(yv.back()) / yv.back().squaredNorm();
    for (size_t j = 0; j < s.size(); ++j) {
      const double beta = rho[j] * yv[j].dot(q);
      q += s[j] * (alpha[j] - beta);
    }
    Vector direction = -q;
    double slope = g.dot(direction);
    if (slope >= 0) {  // not a descent direction: restart from the gradient
      s.clear();
      yv.clear();
      rho.clear();
      direction = -g;
      slope = -g.squaredNorm();
    }
    double step = 1.0;
    Vector next, gNext;
    double fNext = 0;
    for (int tries = 0; tries < 40; ++tries) {
      next = theta + step * direction;
      fNext = f(next, gNext);
      if (fNext <= fx + 1e-4 * step * slope) break;
      step *= 0.5;
    }
    const Vector ds = next - theta, dg = gNext - g;
    const double sy = ds.dot(dg);
    const double improvement = fx - fNext;
    theta = std::move(next);
    g = std::move(gNext);
    fx = fNext;
    if (sy > 1e-12) {
      s.push_back(ds);
      yv.push_back(dg);
      rho.push_back(1.0 / sy);
      if (int(s.size()) > kMemory) {
        s.pop_front();
        yv.pop_front();
        rho.pop_front();
      }
    }
    if (std::abs(improvement) < 1e-12 * std::max(1.0, std::abs(fx))) break;
  }
  return theta;
}

class Logistic final : public Learner {
 public:
  explicit Logistic(const HyperParameters& params) : params_(params) {}

  void fit(const FeatureMatrix& x, const std::vector<int>& labels, int classCount) override {
    if (int64_t(labels.size()) != x.rows() || x.rows() == 0 || classCount < 1 ||
        !(params_.cost > 0))
      throw std::invalid_argument("logistic: bad inputs");
    standardizer_.fit(x);
    const Matrix z = standardizer_.apply(x).cast<double>();
    Matrix y = Matrix::Zero(z.rows(), classCount);
    for (size_t i = 0; i < labels.size(); ++i)
      y(Eigen::Index(i), labels[i]) = 1;
    const Objective f{z, y, 1.0 / (params_.cost * double(z.rows()))};
    const Eigen::Index p = z.cols(), k = classCount;
    const Vector theta = minimise(f, Vector::Zero(p * k + k));
    features_ = int(p);
    weights_ = Eigen::Map<const Matrix>(theta.data(), p, k);
    bias_ = Eigen::Map<const Vector>(theta.data() + p * k, k);
  }

  Eigen::MatrixXf predictProbabilities(const FeatureMatrix& x) const override {
    Matrix z = standardizer_.apply(x).cast<double>() * weights_;
    z.rowwise() += bias_.transpose();
    softmaxRows(z);
    return z.cast<float>();
  }

  int featureCount() const override { return features_; }
  int classCount() const override { return int(bias_.size()); }

  std::string serialize() const override {
    bytes::Writer out;
    out.put(uint32_t(bias_.size()));
    out.put(uint32_t(features_));
    standardizer_.write(out);
    out.putArray(weights_.data(), size_t(weights_.size()));
    out.putArray(bias_.data(), size_t(bias_.size()));
    return out.take();
  }

  void restore(const std::string& bytes, const std::string& source) {
    bytes::Reader in(bytes, source);
    const int k = int(in.count("classes", 1, 1 << 16));
    features_ = int(in.count("features", 1, 1 << 20));
    standardizer_.read(in, features_);
    const std::vector<double> w = in.getFiniteArray<double>("weights", int64_t(features_) * k);
    const std::vector<double> b = in.getFiniteArray<double>("intercepts", k);
    in.finish("logistic");
    weights_ = Eigen::Map<const Matrix>(w.data(), features_, k);
    bias_ = Eigen::Map<const Vector>(b.data(), k);
  }

 private:
  HyperParameters params_;
  Standardizer standardizer_;
  int features_ = 0;
  Matrix weights_;
  Vector bias_;
};

}  // namespace

std::unique_ptr<Learner> makeLogistic(const HyperParameters& params) {
  return std::make_unique<Logistic>(params);
}

std::unique_ptr<Learner> restoreLogistic(const std::string& bytes, const std::string& source) {
  auto learner = std::make_unique<Logistic>(HyperParameters{});
  learner->restore(bytes, source);
  return learner;
}

}  // namespace ta
