#include "core/evaluation/class_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/evaluation/statistics.hpp"

namespace ta {
namespace {

void perClass(const Eigen::MatrixXd& c, ClassMetrics& m) {
  const Eigen::Index k = c.rows();
  m.precision.assign(size_t(k), kNaN);
  m.recall.assign(size_t(k), kNaN);
  m.f1.assign(size_t(k), kNaN);
  m.support.assign(size_t(k), 0.0);
  for (Eigen::Index i = 0; i < k; ++i) {
    const double tp = c(i, i), decided = c.col(i).sum(), actual = c.row(i).sum();
    m.support[size_t(i)] = actual;
    if (decided > 0) m.precision[size_t(i)] = tp / decided;
    if (actual > 0) m.recall[size_t(i)] = tp / actual;
    const double p = m.precision[size_t(i)], r = m.recall[size_t(i)];
    if (!std::isnan(p) && !std::isnan(r)) m.f1[size_t(i)] = p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
}

void summaries(const Eigen::MatrixXd& c, ClassMetrics& m) {
  m.samples = c.sum();
  if (!(m.samples > 0)) {
    m.accuracy = m.macroF1 = m.balancedAccuracy = m.kappa = kNaN;
    return;
  }
  const double observed = c.trace() / m.samples;
  double expected = 0, f1Sum = 0, recallSum = 0;
  int present = 0;
  for (Eigen::Index i = 0; i < c.rows(); ++i) {
    expected += (c.row(i).sum() / m.samples) * (c.col(i).sum() / m.samples);
    if (m.support[size_t(i)] <= 0) continue;
    ++present;
    recallSum += m.recall[size_t(i)];
    f1Sum += std::isnan(m.f1[size_t(i)]) ? 0.0 : m.f1[size_t(i)];
  }
  m.accuracy = observed;
  m.macroF1 = f1Sum / present;
  m.balancedAccuracy = recallSum / present;
  // Every sample in one class decided as that class: agreement is certain, kappa is 1 by
  // convention (0/0 otherwise).
  m.kappa = expected < 1 ? (observed - expected) / (1 - expected) : 1.0;
}

}  // namespace

ClassMetrics classMetrics(const Eigen::MatrixXd& confusion) {
  ClassMetrics m;
  perClass(confusion, m);
  summaries(confusion, m);
  return m;
}

Eigen::MatrixXd confusionCounts(const std::vector<int>& truth, const std::vector<int>& decided,
                                int classes) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(classes, classes);
  for (size_t i = 0; i < truth.size() && i < decided.size(); ++i)
    if (decided[i] >= 0 && decided[i] < classes && truth[i] >= 0 && truth[i] < classes)
      c(truth[i], decided[i]) += 1;
  return c;
}

std::vector<ConfusedPair> mostConfusedPairs(const std::vector<int>& truth,
                                            const std::vector<int>& decided, int classes, int top) {
  std::vector<ConfusedPair> pairs;
  if (classes < 2 || top <= 0) return pairs;
  auto index = [classes](int a, int b) { return size_t(a) * size_t(classes) + size_t(b); };
  std::vector<ConfusedPair> grid(size_t(classes) * size_t(classes));
  double errors = 0;
  for (size_t i = 0; i < truth.size() && i < decided.size(); ++i) {
    const int t = truth[i], d = decided[i];
    if (d < 0 || t < 0 || t >= classes || d >= classes || t == d) continue;
    ConfusedPair& p = grid[index(std::min(t, d), std::max(t, d))];
    (t < d ? p.aAsB : p.bAsA) += 1;
    p.samples.push_back(int(i));
    errors += 1;
  }
  for (int a = 0; a < classes; ++a)
    for (int b = a + 1; b < classes; ++b) {
      ConfusedPair& p = grid[index(a, b)];
      p.count = p.aAsB + p.bAsA;
      if (p.count <= 0) continue;
      p.a = a;
      p.b = b;
      p.shareOfErrors = p.count / errors;
      pairs.push_back(std::move(p));
    }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const ConfusedPair& x, const ConfusedPair& y) { return x.count > y.count; });
  if (pairs.size() > size_t(top)) pairs.resize(size_t(top));
  return pairs;
}

}  // namespace ta
