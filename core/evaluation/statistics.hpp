#pragma once
// Uncertainty and significance over participants (docs/report.md#intervals-and-tests): the
// participant is the unit a study samples, so intervals resample participants and paired tests
// compare two results participant by participant. Everything is deterministic in its seed.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace ta {

// The value of a statistic that is undefined (no samples, no participants).
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A point estimate and its interval (NaN where it is undefined: no participants).
struct Interval {
  double estimate = kNaN;
  double lower = kNaN;
  double upper = kNaN;
  double width() const { return upper - lower; }
};

struct BootstrapOptions {
  int resamples = 2000;
  double level = 0.95;  // two-sided coverage of the percentile interval
  uint64_t seed = 1;
};

// A statistic of the study as a function of how often each participant is drawn: weights[p] is
// participant p's multiplicity (1 for every participant = the study as it is).
using ParticipantStatistic = std::function<double(const std::vector<double>& weights)>;

// The percentile bootstrap over participants: `resamples` draws of `participants` participants
// with replacement (Efron & Tibshirani 1993, ch. 13); the estimate is statistic(all ones).
// Resamples whose statistic is NaN (e.g. no participant with samples drawn) are left out.
Interval bootstrapOverParticipants(int participants, const ParticipantStatistic& statistic,
                                   const BootstrapOptions& options = {});

// The multiplicities of resample r (what bootstrapOverParticipants passes to the statistic).
std::vector<double> bootstrapWeights(int participants, int resample, uint64_t seed);

// The q-quantile (0..1) of `values` by linear interpolation between order statistics (type 7,
// as R's and NumPy's default). NaN for an empty vector.
double quantile(std::vector<double> values, double q);

// Mean and sample standard deviation (n - 1); NaN where undefined.
double mean(const std::vector<double>& values);
double standardDeviation(const std::vector<double>& values);

// Per-participant correct/tested counts: the sufficient statistic of a pooled accuracy.
struct ParticipantCounts {
  std::vector<double> correct, tested;  // per participant index
};
// From per-sample truth, decision (-1 = untested) and participant (0..participants-1).
ParticipantCounts participantCounts(const std::vector<int>& truth, const std::vector<int>& decided,
                                    const std::vector<int>& participant, int participants);
// Σ w_p correct_p / Σ w_p tested_p.
double weightedAccuracy(const ParticipantCounts& counts, const std::vector<double>& weights);
// Σ w_p v_p / Σ w_p over participants whose value is not NaN (a mean over participants).
double weightedMean(const std::vector<double>& values, const std::vector<double>& weights);

// A paired comparison of two results over the same participants (a[p] against b[p]).
struct PairedComparison {
  std::string name;      // what is compared ("fused vs direct", ...)
  int participants = 0;  // pairs with both values defined
  double meanDifference = std::numeric_limits<double>::quiet_NaN();  // mean of a - b
  double sdDifference = std::numeric_limits<double>::quiet_NaN();    // their sd (n - 1)
  Interval difference;  // bootstrap interval of the mean difference
  double effectSize = std::numeric_limits<double>::quiet_NaN();  // Cohen's d_z = mean / sd
  double pValue = std::numeric_limits<double>::quiet_NaN();      // sign-flip permutation, 2-sided
  bool exact = false;              // p from all 2^n sign patterns (n <= 16)
  int positive = 0, negative = 0;  // pairs with a > b, a < b (ties are left out)
  double signTestP = std::numeric_limits<double>::quiet_NaN();  // exact binomial, 2-sided
};

struct PairedOptions {
  int permutations = 10000;  // random sign patterns when there are more than 16 pairs
  BootstrapOptions bootstrap;
};

// Pairs where either value is NaN are left out. The permutation p-value counts sign patterns
// whose |mean| is at least the observed |mean| (the observed one included), so it is never 0.
PairedComparison pairedComparison(const std::string& name, const std::vector<double>& a,
                                  const std::vector<double>& b, const PairedOptions& options = {});

// Two-sided exact binomial test of k successes in n trials at p = 1/2.
double signTestPValue(int positive, int negative);

// The power of a two-sided paired test at level `alpha` to detect a true mean difference `delta`
// with `participants` pairs whose differences have standard deviation `sd` (the normal
// approximation: Φ(|δ|√n/σ − z_{1−α/2}) + Φ(−|δ|√n/σ − z_{1−α/2})).
double pairedPower(double delta, double sd, int participants, double alpha);

// The standard normal distribution function and its inverse.
double normalCdf(double z);
double normalQuantile(double p);

}  // namespace ta
