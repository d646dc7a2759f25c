#pragma once
// docs/method.md#fusion: fusing gesture information into affect recognition.
//   Eq. 1  P_E(G)(e_i | x) = sum_j P_{E|G}(e_i | g_j) P_G(g_j | x)
//   Eq. 2  P_E(e_i | x) = alpha P_E(RF)(e_i | x) + (1 - alpha) P_E(G)(e_i | x)
// The cache holds out-of-fold distributions from the same folds, so re-fusing at a new alpha
// never retrains (the GUI's alpha slider calls fuse() every frame).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/study.hpp"

namespace ta {

// How survey ratings (1 very unlikely .. 5 very likely) become prior weights before normalising.
enum class PriorScaling {
  ShiftToZero,  // weight = mean rating - 1, so "very unlikely" contributes nothing (default)
  Raw,          // weight = mean rating
};

// P(e | g) for the study's gestures. Row g sums to 1 over `emotions` (columns).
struct GesturePriors {
  Eigen::MatrixXd emotionGivenGesture;  // study gestures x emotions
  std::vector<int> surveyGesture;       // study gesture -> survey gesture index, -1 if not surveyed
  std::vector<bool> uniform;            // true where the prior fell back to uniform (no ratings)
  PriorScaling scaling = PriorScaling::ShiftToZero;
};

// Average over participants of the non-zero ratings, scaled, normalised over `emotions`
// (study emotion indices, e.g. a subset; empty = all). Survey gestures are matched to the
// study's by name, case-insensitively. Throws InputError if the survey is empty or its emotion
// count differs from the study's.
GesturePriors surveyPriors(const Study& study, const std::vector<int>& emotions = {},
                           PriorScaling scaling = PriorScaling::ShiftToZero);

// Eq. 1 for every sample: (n x G) * (G x E) -> n x E.
Eigen::MatrixXf affectFromGestures(const Eigen::MatrixXf& gestureProbabilities,
                                   const Eigen::MatrixXd& emotionGivenGesture);

enum class GestureSource {
  Recogniser,  // P_G from the RF gesture recogniser (out-of-fold)
  Oracle,      // P_G = 1 for the true gesture
};

struct FusionCache {
  std::vector<int> truth;          // affect label per sample
  std::vector<int> gestureTruth;   // gesture label per sample
  Eigen::MatrixXf affect;          // P_E(RF), n x E, out-of-fold
  Eigen::MatrixXf fromRecogniser;  // Eq. 1 with the RF gesture probabilities (same folds)
  Eigen::MatrixXf fromOracle;      // Eq. 1 with the perfect gesture oracle
  bool empty() const { return truth.empty(); }
};

// `affect` and `gestures` must be out-of-fold from the same folds (n rows each).
FusionCache buildFusionCache(const Eigen::MatrixXf& affect, const Eigen::MatrixXf& gestures,
                             const std::vector<int>& truth, const std::vector<int>& gestureTruth,
                             const GesturePriors& priors);

struct FusionResult {
  double alpha = 1;
  std::vector<int> decided;  // argmax of Eq. 2, ties lowest class; -1 for untested samples
  double accuracy = 0;       // over tested samples
};
// Eq. 2 at one alpha in [0, 1]: no training, O(n E).
FusionResult fuse(const FusionCache& cache, double alpha,
                  GestureSource source = GestureSource::Recogniser);
// Accuracy only (no allocation of the decision vector), for sweeps and per-frame use.
double fusedAccuracy(const FusionCache& cache, double alpha, GestureSource source);

struct FusionSweep {
  std::vector<double> alphas;  // 0, 0.1, ..., 1
  std::vector<double> recogniserAccuracy, oracleAccuracy;
  double bestAlphaRecogniser = 1, bestAccuracyRecogniser = 0;  // ties: the largest alpha
  double bestAlphaOracle = 1, bestAccuracyOracle = 0;
  double directAccuracy = 0;  // alpha = 1
};
FusionSweep sweepAlpha(const FusionCache& cache, double step = 0.1);

}  // namespace ta
