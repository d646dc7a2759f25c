#pragma once
// Per-class and summary metrics of a recogniser from its confusion matrix (docs/report.md#classes):
// precision, recall, F1 per class; accuracy, macro-F1, balanced accuracy and Cohen's kappa; the
// most confused pairs of classes with their share of the errors and the samples behind them.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace ta {

struct ClassMetrics {
  std::vector<double> precision;  // per class; NaN when the class was never decided
  std::vector<double> recall;     // per class; NaN when the class has no samples
  std::vector<double> f1;         // per class; NaN when precision or recall is NaN
  std::vector<double> support;    // samples of each class (row sums)
  double samples = 0;             // all counted samples
  double accuracy = 0;            // trace / samples
  double macroF1 = 0;             // mean F1 over classes with samples (an undefined F1 counts 0)
  double balancedAccuracy = 0;    // mean recall over classes with samples
  double kappa = 0;               // Cohen's kappa: (p_o - p_e) / (1 - p_e)
};

// From counts (rows true, columns decided). NaN summaries when the matrix holds no samples.
ClassMetrics classMetrics(const Eigen::MatrixXd& confusion);

// Counts of (truth, decided) over the samples with decided >= 0.
Eigen::MatrixXd confusionCounts(const std::vector<int>& truth, const std::vector<int>& decided,
                                int classes);

// Two classes mistaken for each other, in either direction.
struct ConfusedPair {
  int a = -1, b = -1;         // class indices, a < b
  double aAsB = 0, bAsA = 0;  // counts: true a decided b, true b decided a
  double count = 0;           // aAsB + bAsA
  double shareOfErrors = 0;   // count / all errors
  std::vector<int> samples;   // the samples behind the count (indices into truth)
};

// The `top` pairs with most confusions (ties: the lower pair of indices first).
std::vector<ConfusedPair> mostConfusedPairs(const std::vector<int>& truth,
                                            const std::vector<int>& decided, int classes, int top);

}  // namespace ta
