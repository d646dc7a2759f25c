#include "core/evaluation/fusion.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>

#include "core/error.hpp"

namespace ta {
namespace {

// Argmax of Eq. 2 for sample k; -1 for a sample the affect recogniser never tested.
int fusedDecision(const FusionCache& cache, Eigen::Index k, double alpha,
                  const Eigen::MatrixXf& fromGestures) {
  const Eigen::Index c = cache.affect.cols();
  if (!(cache.affect.row(k).sum() > 0)) return -1;
  int best = -1;
  double bestValue = -1;
  for (Eigen::Index j = 0; j < c; ++j) {
    const double v =
        alpha * double(cache.affect(k, j)) + (1.0 - alpha) * double(fromGestures(k, j));
    if (v > bestValue) {
      bestValue = v;
      best = int(j);
    }
  }
  return best;
}

const Eigen::MatrixXf& source(const FusionCache& cache, GestureSource s) {
  return s == GestureSource::Oracle ? cache.fromOracle : cache.fromRecogniser;
}

}  // namespace

GesturePriors surveyPriors(const Study& study, const std::vector<int>& emotions,
                           PriorScaling scaling) {
  const Survey& survey = study.survey;
  if (survey.empty()) throw InputError("survey", "the study has no survey ratings");
  if (survey.emotions != int(study.emotions.size()))
    throw InputError("survey", "the survey rates " + std::to_string(survey.emotions) +
                                   " emotions, the study has " +
                                   std::to_string(study.emotions.size()));
  std::vector<int> columns = emotions;
  if (columns.empty())
    for (int e = 0; e < int(study.emotions.size()); ++e)
      columns.push_back(e);

  GesturePriors out;
  out.scaling = scaling;
  const int g = int(study.gestures.size()), c = int(columns.size());
  out.emotionGivenGesture = Eigen::MatrixXd::Zero(g, c);
  out.surveyGesture.assign(size_t(g), -1);
  out.uniform.assign(size_t(g), false);
  const double shift = scaling == PriorScaling::ShiftToZero ? 1.0 : 0.0;
  for (int sg = 0; sg < g; ++sg) {
    int found = -1;
    for (size_t q = 0; q < survey.gestures.size(); ++q)
      if (equalsIgnoreCase(survey.gestures[q], study.gestures[size_t(sg)])) found = int(q);
    out.surveyGesture[size_t(sg)] = found;
    if (found >= 0) {
      for (int k = 0; k < c; ++k) {
        double sum = 0;
        int count = 0;
        for (int p = 0; p < survey.participants; ++p) {
          const int r = survey.rating(p, columns[size_t(k)], found);
          if (r == 0) continue;  // not rated
          sum += r;
          ++count;
        }
        if (count > 0) out.emotionGivenGesture(sg, k) = std::max(0.0, sum / count - shift);
      }
    }
    const double total = out.emotionGivenGesture.row(sg).sum();
    if (total > 0) {
      out.emotionGivenGesture.row(sg) /= total;
    } else {
      // Not surveyed, or rated "very unlikely" for every emotion: the gesture says nothing.
      out.emotionGivenGesture.row(sg).setConstant(c > 0 ? 1.0 / c : 0.0);
      out.uniform[size_t(sg)] = true;
    }
  }
  return out;
}

Eigen::MatrixXf affectFromGestures(const Eigen::MatrixXf& gestureProbabilities,
                                   const Eigen::MatrixXd& emotionGivenGesture) {
  if (gestureProbabilities.cols() != emotionGivenGesture.rows())
    throw std::invalid_argument(
        "gesture probabilities have " + std::to_string(gestureProbabilities.cols()) +
        " columns, the prior has " + std::to_string(emotionGivenGesture.rows()) + " gestures");
  return (gestureProbabilities.cast<double>() * emotionGivenGesture).cast<float>();
}

FusionCache buildFusionCache(const Eigen::MatrixXf& affect, const Eigen::MatrixXf& gestures,
                             const std::vector<int>& truth, const std::vector<int>& gestureTruth,
                             const GesturePriors& priors) {
  const Eigen::Index n = affect.rows();
  if (gestures.rows() != n || Eigen::Index(truth.size()) != n ||
      Eigen::Index(gestureTruth.size()) != n)
    throw std::invalid_argument("fusion inputs disagree on the number of samples");
  if (priors.emotionGivenGesture.cols() != affect.cols())
    throw std::invalid_argument("prior emotion count differs from the affect recogniser's");
  FusionCache cache;
  cache.truth = truth;
  cache.gestureTruth = gestureTruth;
  cache.affect = affect;
  cache.fromRecogniser = affectFromGestures(gestures, priors.emotionGivenGesture);
  // The oracle puts P_G = 1 on the true gesture, so Eq. 1 is that gesture's prior row.
  cache.fromOracle = Eigen::MatrixXf::Zero(n, affect.cols());
  for (Eigen::Index k = 0; k < n; ++k) {
    const int g = gestureTruth[size_t(k)];
    if (g >= 0 && g < priors.emotionGivenGesture.rows())
      cache.fromOracle.row(k) = priors.emotionGivenGesture.row(g).cast<float>();
  }
  return cache;
}

FusionResult fuse(const FusionCache& cache, double alpha, GestureSource s) {
  FusionResult r;
  r.alpha = alpha;
  const Eigen::MatrixXf& g = source(cache, s);
  r.decided.resize(cache.truth.size());
  int64_t tested = 0, right = 0;
  for (Eigen::Index k = 0; k < Eigen::Index(cache.truth.size()); ++k) {
    const int d = fusedDecision(cache, k, alpha, g);
    r.decided[size_t(k)] = d;
    if (d < 0) continue;
    ++tested;
    right += d == cache.truth[size_t(k)];
  }
  r.accuracy = tested > 0 ? double(right) / double(tested) : 0.0;
  return r;
}

double fusedAccuracy(const FusionCache& cache, double alpha, GestureSource s) {
  const Eigen::MatrixXf& g = source(cache, s);
  int64_t tested = 0, right = 0;
  for (Eigen::Index k = 0; k < Eigen::Index(cache.truth.size()); ++k) {
    const int d = fusedDecision(cache, k, alpha, g);
    if (d < 0) continue;
    ++tested;
    right += d == cache.truth[size_t(k)];
  }
  return tested > 0 ? double(right) / double(tested) : 0.0;
}

FusionSweep sweepAlpha(const FusionCache& cache, double step) {
  if (!(step > 0 && step <= 1)) throw std::invalid_argument("alpha step must be in (0, 1]");
  FusionSweep sw;
  const int steps = int(std::lround(1.0 / step));
  for (int i = 0; i <= steps; ++i)
    sw.alphas.push_back(i == steps ? 1.0 : std::min(1.0, i * step));
  if (sw.alphas.back() != 1.0) sw.alphas.push_back(1.0);
  sw.bestAccuracyRecogniser = sw.bestAccuracyOracle = -1;
  for (double a : sw.alphas) {
    const double rf = fusedAccuracy(cache, a, GestureSource::Recogniser);
    const double oracle = fusedAccuracy(cache, a, GestureSource::Oracle);
    sw.recogniserAccuracy.push_back(rf);
    sw.oracleAccuracy.push_back(oracle);
    // >= : among ties the largest alpha wins (the least reliance on the survey prior).
    if (rf >= sw.bestAccuracyRecogniser) {
      sw.bestAccuracyRecogniser = rf;
      sw.bestAlphaRecogniser = a;
    }
    if (oracle >= sw.bestAccuracyOracle) {
      sw.bestAccuracyOracle = oracle;
      sw.bestAlphaOracle = a;
    }
  }
  sw.directAccuracy = sw.recogniserAccuracy.back();
  return sw;
}

}  // namespace ta
