#include "core/evaluation/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/random.hpp"

namespace ta {
namespace {
constexpr int kExactSignFlips = 16;  // at most 2^16 patterns: enumerated
}  // namespace

std::vector<double> bootstrapWeights(int participants, int resample, uint64_t seed) {
  std::vector<double> weights(size_t(std::max(0, participants)), 0.0);
  Rng rng(deriveSeed(seed, uint64_t(resample)));
  for (int i = 0; i < participants; ++i)
    weights[rng.below(uint32_t(participants))] += 1;
  return weights;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double h = (double(values.size()) - 1) * std::clamp(q, 0.0, 1.0);
  const size_t lo = size_t(std::floor(h));
  const size_t hi = std::min(values.size() - 1, lo + 1);
  return values[lo] + (h - double(lo)) * (values[hi] - values[lo]);
}

double mean(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  double sum = 0;
  for (double v : values)
    sum += v;
  return sum / double(values.size());
}

double standardDeviation(const std::vector<double>& values) {
  if (values.size() < 2) return kNaN;
  const double m = mean(values);
  double ss = 0;
  for (double v : values)
    ss += (v - m) * (v - m);
  return std::sqrt(ss / double(values.size() - 1));
}

Interval bootstrapOverParticipants(int participants, const ParticipantStatistic& statistic,
                                   const BootstrapOptions& options) {
  Interval out;
  if (participants < 1) return out;
  if (options.resamples < 1 || !(options.level > 0 && options.level < 1))
    throw std::invalid_argument("bootstrap: resamples >= 1 and a level in (0, 1) expected");
  out.estimate = statistic(std::vector<double>(size_t(participants), 1.0));
  std::vector<double> draws;
  draws.reserve(size_t(options.resamples));
  for (int r = 0; r < options.resamples; ++r) {
    const double v = statistic(bootstrapWeights(participants, r, options.seed));
    if (!std::isnan(v)) draws.push_back(v);
  }
  const double tail = (1 - options.level) / 2;
  out.lower = quantile(draws, tail);
  out.upper = quantile(draws, 1 - tail);
  return out;
}

ParticipantCounts participantCounts(const std::vector<int>& truth, const std::vector<int>& decided,
                                    const std::vector<int>& participant, int participants) {
  if (truth.size() != decided.size() || truth.size() != participant.size())
    throw std::invalid_argument("participantCounts: truth, decisions and participants differ");
  ParticipantCounts c;
  c.correct.assign(size_t(std::max(0, participants)), 0.0);
  c.tested.assign(size_t(std::max(0, participants)), 0.0);
  for (size_t i = 0; i < truth.size(); ++i) {
    const int p = participant[i];
    if (decided[i] < 0 || p < 0 || p >= participants) continue;
    c.tested[size_t(p)] += 1;
    c.correct[size_t(p)] += decided[i] == truth[i];
  }
  return c;
}

double weightedAccuracy(const ParticipantCounts& counts, const std::vector<double>& weights) {
  double correct = 0, tested = 0;
  for (size_t p = 0; p < weights.size() && p < counts.tested.size(); ++p) {
    correct += weights[p] * counts.correct[p];
    tested += weights[p] * counts.tested[p];
  }
  return tested > 0 ? correct / tested : kNaN;
}

double weightedMean(const std::vector<double>& values, const std::vector<double>& weights) {
  double sum = 0, total = 0;
  for (size_t p = 0; p < weights.size() && p < values.size(); ++p) {
    if (std::isnan(values[p]) || weights[p] == 0) continue;
    sum += weights[p] * values[p];
    total += weights[p];
  }
  return total > 0 ? sum / total : kNaN;
}

double signTestPValue(int positive, int negative) {
  const int n = positive + negative;
  if (n == 0) return kNaN;
  const int k = std::min(positive, negative);
  // P(X <= k) for X ~ Binomial(n, 1/2), in logs (n may be large), doubled.
  double tail = 0;
  for (int i = 0; i <= k; ++i)
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                     n * std::log(2.0));
  return std::min(1.0, 2 * tail);
}

namespace {

// Two-sided sign-flip p-value of the mean of `d`: the share of sign patterns (the observed one
// counted) whose |sum| reaches the observed |sum|. Exact for small n, Monte Carlo otherwise.
double signFlipPValue(const std::vector<double>& d, int permutations, uint64_t seed, bool& exact) {
  double observed = 0;
  for (double v : d)
    observed += v;
  observed = std::abs(observed);
  const double tolerance = 1e-12 * (1 + observed);
  const size_t n = d.size();
  exact = n <= size_t(kExactSignFlips);
  if (exact) {
    int64_t atLeast = 0;
    const uint64_t patterns = uint64_t(1) << n;
    for (uint64_t mask = 0; mask < patterns; ++mask) {
      double s = 0;
      for (size_t i = 0; i < n; ++i)
        s += (mask >> i & 1) ? -d[i] : d[i];
      atLeast += std::abs(s) >= observed - tolerance;
    }
    return double(atLeast) / double(patterns);
  }
  Rng rng(seed);
  int64_t atLeast = 1;  // the observed pattern
  for (int k = 0; k < permutations; ++k) {
    double s = 0;
    for (size_t i = 0; i < n; ++i)
      s += (rng.next() >> 63) ? -d[i] : d[i];
    atLeast += std::abs(s) >= observed - tolerance;
  }
  return double(atLeast) / double(permutations + 1);
}

}  // namespace

PairedComparison pairedComparison(const std::string& name, const std::vector<double>& a,
                                  const std::vector<double>& b, const PairedOptions& options) {
  if (a.size() != b.size()) throw std::invalid_argument("pairedComparison: sizes differ");
  PairedComparison out;
  out.name = name;
  std::vector<double> d;
  for (size_t p = 0; p < a.size(); ++p)
    if (!std::isnan(a[p]) && !std::isnan(b[p])) d.push_back(a[p] - b[p]);
  out.participants = int(d.size());
  if (d.empty()) return out;
  out.meanDifference = mean(d);
  const double sd = standardDeviation(d);
  out.sdDifference = sd;
  out.effectSize = sd > 0 ? out.meanDifference / sd : kNaN;
  for (double v : d) {
    out.positive += v > 0;
    out.negative += v < 0;
  }
  out.signTestP = signTestPValue(out.positive, out.negative);
  out.pValue =
      signFlipPValue(d, options.permutations, deriveSeed(options.bootstrap.seed, 0x5F), out.exact);
  out.difference = bootstrapOverParticipants(
      out.participants, [&](const std::vector<double>& w) { return weightedMean(d, w); },
      options.bootstrap);
  return out;
}

double normalCdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

double normalQuantile(double p) {
  if (!(p > 0 && p < 1)) return p == 0 ? -INFINITY : p == 1 ? INFINITY : kNaN;
  // Bisection to a bracket, then Newton steps on the distribution function.
  double lo = -40, hi = 40;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (normalCdf(mid) < p ? lo : hi) = mid;
  }
  double z = 0.5 * (lo + hi);
  for (int i = 0; i < 3; ++i) {
    const double density = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI);
    if (density <= 0) break;
    z -= (normalCdf(z) - p) / density;
  }
  return z;
}

double pairedPower(double delta, double sd, int participants, double alpha) {
  if (!(sd > 0) || participants < 2 || !(alpha > 0 && alpha < 1)) return kNaN;
  const double z = normalQuantile(1 - alpha / 2);
  const double shift = std::abs(delta) * std::sqrt(double(participants)) / sd;
  return normalCdf(shift - z) + normalCdf(-shift - z);
}

}  // namespace ta
