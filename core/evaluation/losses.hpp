#pragma once
// docs/method.md#losses: losses on the affect grid, expected loss per emotion, the class-frequency,
// chance and worst-case baselines, the near-miss analysis and the confusion-grid layout.
//
// Convention used everywhere in this header: a loss matrix has rows = TRUE class i and
// columns = DECIDED class j, i.e. matrix(i, j) = L(e_j; e_i), the same orientation as a confusion
// matrix. Expected loss of class i is then the dot product of row i of the loss with row i of the
// row-normalised confusion.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "core/study.hpp"

namespace ta {

struct Loss {
  std::string key;         // "LD", "LE", "LE2", "LC", "LV", "LA", or a user name
  std::string name;        // "discrete", "Euclidean", ...
  Eigen::MatrixXd matrix;  // rows true, columns decided; non-negative, max 1 after normalisation
  bool symmetric() const { return matrix.isApprox(matrix.transpose(), 1e-12); }
};

// The keys of the six grid losses, in the paper's order: LD, LE, LE2, LC, LV, LA.
const std::vector<std::string>& standardLossKeys();

// One grid loss by key for emotions with grid coordinates (Emotion::valence/arousal).
// Throws std::invalid_argument for an unknown key. For LC the emotion at (0,0) is the circumplex
// centre and the others sit on a circle of diameter 1 at their compass direction.
Loss gridLoss(const std::string& key, const std::vector<Emotion>& emotions);

// All six, in standardLossKeys() order.
std::vector<Loss> gridLosses(const std::vector<Emotion>& emotions);

// The same loss restricted to a subset of classes (rows and columns `classes`, in that order).
// Not renormalised: the grid geometry keeps its scale, so subset losses compare with full ones.
Loss restrictLoss(const Loss& loss, const std::vector<int>& classes);

// Scales so the largest entry is 1 (an all-zero matrix is returned unchanged).
Eigen::MatrixXd normaliseToMaxOne(const Eigen::MatrixXd& matrix);

// Expected losses of one decision distribution ("column" of the paper's Table 2).
struct ExpectedLosses {
  std::vector<double> perClass;  // NaN where the class has no samples (never divided by zero)
  std::vector<bool> hasSamples;  // false = the row had no samples
  double average = std::numeric_limits<double>::quiet_NaN();  // mean over classes with samples
  int classesWithSamples = 0;
};

// Row i divided by its sum. A row with a zero sum stays zero and hasSamples[i] = false.
struct RowDistribution {
  Eigen::MatrixXd p;  // P(e_j; e_i), rows true
  std::vector<bool> hasSamples;
};
RowDistribution rowNormalise(const Eigen::MatrixXd& counts);

// L_i = sum_j L(e_j; e_i) P(e_j; e_i). `distribution` rows must sum to 1 (or be flagged empty).
ExpectedLosses expectedLoss(const RowDistribution& distribution, const Eigen::MatrixXd& loss);

// Baselines. Their per-class values are defined whether or not a class has samples; `hasSamples`
// (from the classifier's confusion) decides which classes enter the average, so every column of a
// table averages over the same emotions.
// class frequency: decides e_j with probability N_j / N (classCounts = N_j, e.g. row sums).
ExpectedLosses classFrequencyBaseline(const Eigen::VectorXd& classCounts,
                                      const Eigen::MatrixXd& loss,
                                      const std::vector<bool>& hasSamples);
ExpectedLosses chanceBaseline(const Eigen::MatrixXd& loss, const std::vector<bool>& hasSamples);
ExpectedLosses worstCaseBaseline(const Eigen::MatrixXd& loss, const std::vector<bool>& hasSamples);

// One loss's table: the classifier column(s) and the three baselines.
struct LossTable {
  std::string key;
  std::string name;
  ExpectedLosses classifier;  // from the confusion (pooled) or the averaged row-normalised matrix
  ExpectedLosses classFrequency, chance, worstCase;
};

// Table for a count or probability confusion matrix (rows true). `classCounts` feeds the
// class-frequency baseline; pass the confusion's row sums for counts.
LossTable lossTable(const Loss& loss, const RowDistribution& distribution,
                    const Eigen::VectorXd& classCounts);
std::vector<LossTable> lossTables(const std::vector<Loss>& losses,
                                  const RowDistribution& distribution,
                                  const Eigen::VectorXd& classCounts);

// Near-miss analysis (the paper's Fig. 11), for one loss X against L_D:
// d_X(i) = 100 (L_i(L_D) - L_i(X)) / L_i(L_D), for the classifier and the class-frequency
// baseline; bar(i) = d_X^RF(i) - d_X^CF(i). NaN (with defined[i] = false) where L_i(L_D) = 0
// (a class without errors or without samples): there is nothing to decrease.
struct NearMiss {
  std::string key;  // loss X
  std::vector<double> classifierDecrease, classFrequencyDecrease, bar;
  std::vector<bool> defined;
};
// `tables` must contain the LD table; one NearMiss per other table, in order.
std::vector<NearMiss> nearMissAnalysis(const std::vector<LossTable>& tables);

// The paper's Fig. 10: a 3x3 arrangement of blocks (one per true emotion at its grid position),
// each a 3x3 arrangement of cells (one per decided emotion at its grid position).
// cells(3 * blockRow + cellRow, 3 * blockCol + cellCol) = P(decided; true); grid row 0 = high
// arousal, column 0 = negative valence. NaN where the grid position has no emotion or the true
// emotion has no samples.
struct ConfusionGrid {
  std::string title;
  Eigen::Matrix<double, 9, 9> cells;
};
ConfusionGrid confusionGrid(const RowDistribution& distribution,
                            const std::vector<Emotion>& emotions, std::string title);
ConfusionGrid perfectConfusionGrid(const std::vector<Emotion>& emotions);

// Everything `touchaffect evaluate` reports for an external confusion matrix of counts.
struct ConfusionEvaluation {
  std::vector<Emotion> emotions;
  Eigen::MatrixXd confusion;                                   // counts, rows true
  Eigen::VectorXd samples;                                     // row sums
  double accuracy = std::numeric_limits<double>::quiet_NaN();  // trace / total (NaN if empty)
  std::vector<double> classAccuracy;  // diagonal / row sum, NaN for rows without samples
  std::vector<LossTable> tables;      // one per loss, in the order given
  std::vector<NearMiss> nearMiss;     // empty when there is no LD table
  ConfusionGrid grid;
};
ConfusionEvaluation evaluateConfusion(const Eigen::MatrixXd& counts,
                                      const std::vector<Loss>& losses,
                                      const std::vector<Emotion>& emotions);

// Grid position of an emotion: row 0 = arousal +1, column 0 = valence -1.
inline int gridRow(const Emotion& e) {
  return 1 - e.arousal;
}
inline int gridCol(const Emotion& e) {
  return e.valence + 1;
}

}  // namespace ta
