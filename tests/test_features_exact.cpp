// The paper features (docs/method.md#features) against a double-precision reference written here
// from the spec alone: every feature must agree with the exact value within
// |got - ref| <= 1e-5 |ref| or |got - ref| <= 1e-9 (float32 features: rounding 6e-8), with the
// same bin for the peak frequency, on flat, sparse, tied and DC-heavy signals and on the whole
// default simulated study. The worst errors are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "core/features/features.hpp"
#include "core/random.hpp"
#include "core/simulator/simulator.hpp"

namespace {

constexpr double kRelative = 1e-5;
constexpr double kAbsolute = 1e-9;
// Spectral magnitudes this close (relative to the largest) are one tie: far below float32
// resolution, far above the rounding of a double-precision transform.
constexpr double kTie = 1e-10;

// ---------------------------------------------------------------------------------------------
// The reference: the spec read literally, in double (sums in long double), naive DFT.
namespace spec {

__extension__ typedef __int128 Int128;
using Signal = std::vector<double>;

double sum(const Signal& s) {
  long double acc = 0;
  for (double v : s)
    acc += v;
  return double(acc);
}

double mean(const Signal& s) {
  return sum(s) / double(s.size());
}

double median(Signal s) {
  std::sort(s.begin(), s.end());
  const size_t n = s.size();
  return n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
}

double variance(const Signal& s) {  // sample variance, divisor T - 1 (0 for T = 1)
  if (s.size() < 2) return 0;
  const long double m = mean(s);
  long double acc = 0;
  for (double v : s)
    acc += (v - m) * (v - m);
  return double(acc / (long double)(s.size() - 1));
}

double totalVariation(const Signal& s) {
  long double acc = 0;
  for (size_t t = 1; t < s.size(); ++t)
    acc += std::abs(s[t] - s[t - 1]);
  return double(acc);
}

// |X[k]| for k = 0..T/2 by the DFT's definition (the twiddle index reduced exactly mod T);
// bins k >= 1 from the mean-removed signal, which has the same spectrum there.
std::vector<double> magnitudes(const Signal& s) {
  const int64_t n = int64_t(s.size());
  const double m = mean(s);
  std::vector<std::complex<double>> w(static_cast<size_t>(n));
  for (int64_t j = 0; j < n; ++j)
    w[size_t(j)] = std::polar(1.0, -2 * M_PI * double(j) / double(n));
  std::vector<double> mags(size_t(n / 2 + 1));
  mags[0] = std::abs(sum(s));
  for (int64_t k = 1; k <= n / 2; ++k) {
    std::complex<double> acc = 0;
    int64_t index = 0;  // k * t mod n
    for (int64_t t = 0; t < n; ++t) {
      acc += (s[size_t(t)] - m) * w[size_t(index)];
      index += k;
      if (index >= n) index -= n;
    }
    mags[size_t(k)] = std::abs(acc);
  }
  return mags;
}

// FFT peak and its frequency over bins first..T/2, ties (see kTie) to the lowest k.
std::pair<double, double> fftPeak(const Signal& s, double rate, bool excludeDc) {
  const int64_t n = int64_t(s.size());
  const int64_t first = excludeDc ? 1 : 0;
  if (first > n / 2) return {0, 0};
  const std::vector<double> mags = magnitudes(s);
  const double peak = *std::max_element(mags.begin() + first, mags.end());
  int64_t k = first;
  while (mags[size_t(k)] < peak * (1 - kTie))
    ++k;
  return {peak, double(k) * rate / double(n)};
}

std::array<double, 8> features(const Signal& s, double rate, bool excludeDc = true) {
  const auto [peak, hz] = fftPeak(s, rate, excludeDc);
  return {mean(s),
          median(s),
          variance(s),
          *std::min_element(s.begin(), s.end()),
          *std::max_element(s.begin(), s.end()),
          totalVariation(s),
          peak,
          hz};
}

Signal column(const ta::SignalMatrix& m, int64_t c) {
  Signal s(static_cast<size_t>(m.rows()));
  for (int64_t t = 0; t < m.rows(); ++t)
    s[size_t(t)] = m(t, c);
  return s;
}

// T^2 times the population variance, exactly (integers in __int128) when every reading is an
// integer, else in long double: equal variances compare equal.
long double varianceScore(const Signal& s) {
  const bool integers = std::all_of(
      s.begin(), s.end(), [](double v) { return v == std::trunc(v) && std::abs(v) < 1e9; });
  const auto n = (long double)(s.size());
  if (integers) {
    Int128 total = 0, squares = 0;
    for (double v : s) {
      total += int64_t(v);
      squares += Int128(int64_t(v)) * int64_t(v);
    }
    return (long double)(Int128(s.size()) * squares - total * total);
  }
  const long double m = mean(s);
  long double acc = 0;
  for (double v : s)
    acc += (v - m) * (v - m);
  return acc * n;
}

// The `count` channels of largest variance, decreasing, ties to the lower index.
std::vector<int> topChannels(const ta::SignalMatrix& p, int count) {
  std::vector<long double> score(static_cast<size_t>(p.cols()));
  for (int64_t c = 0; c < p.cols(); ++c)
    score[size_t(c)] = varianceScore(column(p, c));
  std::vector<int> order(static_cast<size_t>(p.cols()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return score[size_t(a)] > score[size_t(b)]; });
  order.resize(std::min<size_t>(order.size(), size_t(count)));
  return order;
}

// The 48 features of a trial: top-3 FSRs by rank, then accel x, y, z.
std::vector<double> trialFeatures(const ta::Trial& trial) {
  std::vector<double> out;
  for (int c : topChannels(trial.pressure, 3))
    for (double v : features(column(trial.pressure, c), trial.sampleRate))
      out.push_back(v);
  for (int axis = 0; axis < 3; ++axis)
    for (double v : features(column(trial.accel, axis), trial.sampleRate))
      out.push_back(v);
  return out;
}

}  // namespace spec

// ---------------------------------------------------------------------------------------------
// Comparison, with the worst errors kept for the report.

const char* const kKinds[8] = {"mean", "median", "var",      "min",
                               "max",  "tv",     "fft_peak", "fft_peak_hz"};

struct Worst {
  double relative = 0;  // over references != 0
  double absolute = 0;  // over references == 0
  std::string relativeWhere, absoluteWhere;
  int failures = 0;

  void check(double got, double ref, const std::string& where) {
    const double error = std::abs(got - ref);
    if (ref != 0 && error / std::abs(ref) > relative) {
      relative = error / std::abs(ref);
      relativeWhere = where;
    }
    if (ref == 0 && error > absolute) {
      absolute = error;
      absoluteWhere = where;
    }
    const bool ok = error <= kRelative * std::abs(ref) || error <= kAbsolute;
    if (!ok && ++failures <= 20)
      ADD_FAILURE() << where << ": got " << got << ", reference " << ref << " (error " << error
                    << ")";
  }

  void print(const char* what) const {
    std::printf("%s: worst relative error %.3g (%s), worst absolute error at 0 %.3g (%s)\n", what,
                relative, relativeWhere.c_str(), absolute, absoluteWhere.c_str());
  }
};

void checkTrial(const ta::FeatureMatrix& x, int64_t row, const ta::Trial& trial,
                const std::string& what, Worst& worst) {
  const std::vector<double> ref = spec::trialFeatures(trial);
  ASSERT_EQ(int64_t(ref.size()), x.cols()) << what;
  static const char* const blocks[6] = {"fsr1", "fsr2", "fsr3", "accx", "accy", "accz"};
  for (size_t i = 0; i < ref.size(); ++i)
    worst.check(x(row, int64_t(i)), ref[i],
                what + " " + blocks[i / 8] + "_" + kKinds[i % 8] + " (trial " + trial.id + ")");
}

ta::Study paperStudy(int channels = 56) {
  ta::Study study;
  for (int c = 0; c < channels; ++c)
    study.layout.pressure.push_back({"fsr" + std::to_string(c), "", {}});
  study.layout.hasAccelerometer = true;
  study.participants = {"P01"};
  study.gestures = {"PAT"};
  study.emotions = ta::affectGridEmotions();
  return study;
}

ta::Trial emptyTrial(const std::string& id, int64_t samples, int channels = 56) {
  ta::Trial t;
  t.id = id;
  t.participant = 0;
  t.gesture = 0;
  t.emotion = 0;
  t.sampleRate = 50;
  t.pressure = ta::SignalMatrix::Zero(samples, channels);
  t.accel = ta::SignalMatrix::Zero(samples, 3);
  return t;
}

// Extracts the study's features and checks every trial against the reference.
Worst checkStudy(const ta::Study& study, const std::string& what) {
  const ta::FeatureMatrix x = ta::extractFeatures(study);
  Worst worst;
  for (size_t i = 0; i < study.trials.size(); ++i)
    checkTrial(x, int64_t(i), study.trials[i], what, worst);
  return worst;
}

// A signal with two exactly equal spectral peaks, at k = T/4 and k = T/3 (|X| = T both, every
// other bin 0): 2 0 -2 0 repeating plus 2 -1 -1 repeating, T a multiple of 12.
std::vector<float> twoEqualPeaks(int64_t n, float offset) {
  std::vector<float> s(static_cast<size_t>(n));
  const float four[4] = {2, 0, -2, 0}, three[3] = {2, -1, -1};
  for (int64_t t = 0; t < n; ++t)
    s[size_t(t)] = offset + four[t % 4] + three[t % 3];
  return s;
}

// ---------------------------------------------------------------------------------------------
// Single signals.

TEST(ExactFeatures, TwoEqualPeaksGiveTheLowerBin) {
  for (int64_t n = 12; n <= 600; n += 12)
    for (float offset : {0.0f, 1.0f, 517.0f, -3.25f, 1e6f}) {
      const std::vector<float> s = twoEqualPeaks(n, offset);
      const ta::FeatureOptions options;
      const auto f = ta::signalFeatures(s.data(), n, 1, 50.0, options);
      SCOPED_TRACE("T = " + std::to_string(n) + ", offset " + std::to_string(offset));
      EXPECT_NEAR(f[6], double(n), kRelative * double(n));
      EXPECT_EQ(f[7], 50.0f / 4);  // k = T/4, not T/3
    }
}

TEST(ExactFeatures, FlatSignalsHaveAZeroPeakAtTheFirstBin) {
  for (int64_t n : {2, 3, 7, 64, 97, 443, 500})
    for (float level : {0.0f, 1.0f, -9.81f, 0.3f, 4095.0f, 1e6f, 1e-30f}) {
      const std::vector<float> s(static_cast<size_t>(n), level);
      const auto f = ta::signalFeatures(s.data(), n, 1, 50.0, {});
      SCOPED_TRACE("T = " + std::to_string(n) + ", level " + std::to_string(level));
      EXPECT_EQ(f[6], 0.0f);
      EXPECT_EQ(f[7], float(50.0 / double(n)));
      ta::FeatureOptions dc;
      dc.excludeDcBin = false;  // then the DC bin |sum| is the peak (k = 0), or every bin ties
      const auto g = ta::signalFeatures(s.data(), n, 1, 50.0, dc);
      EXPECT_NEAR(g[6], std::abs(double(level) * double(n)), kRelative * std::abs(level) * n);
      EXPECT_EQ(g[7], 0.0f);
    }
}

TEST(ExactFeatures, SignalsOfEveryKindMatchTheReference) {
  ta::Rng rng(17);
  std::vector<std::vector<float>> signals;
  for (int64_t n : {1, 2, 3, 4, 5, 12, 31, 64, 97, 128, 443, 500, 1009}) {
    std::vector<float> reals(static_cast<size_t>(n)), negative(reals), dcHeavy(reals),
        sparse(reals.size(), 0.0f), impulse(reals.size(), 0.0f);
    for (int64_t t = 0; t < n; ++t) {
      reals[size_t(t)] = float(rng.normal());
      negative[size_t(t)] = float(std::round(rng.normal() * 40) * 0.25 - 30);
      dcHeavy[size_t(t)] = 1e6f + float(rng.below(16));
    }
    sparse[size_t(n / 2)] = 3;  // one touch
    impulse[0] = 1;             // every bin ties
    for (auto* s : {&reals, &negative, &dcHeavy, &sparse, &impulse})
      signals.push_back(*s);
  }
  Worst worst;
  for (const std::vector<float>& s : signals) {
    const auto f = ta::signalFeatures(s.data(), int64_t(s.size()), 1, 50.0, {});
    const auto ref = spec::features(spec::Signal(s.begin(), s.end()), 50.0);
    for (int i = 0; i < 8; ++i)
      worst.check(f[size_t(i)], ref[size_t(i)],
                  std::string(kKinds[i]) + ", T = " + std::to_string(s.size()));
  }
  worst.print("signals");
}

// ---------------------------------------------------------------------------------------------
// Whole trials: the top-3 choice with flat and identical channels, flat axes.

TEST(ExactFeatures, FlatAndSparseTrials) {
  ta::Study study = paperStudy();
  ta::Rng rng(3);
  // Nothing touched and the robot at rest: every channel and axis flat, zeros included.
  ta::Trial rest = emptyTrial("rest", 300);
  rest.accel.col(1).setConstant(-9.81f);
  rest.accel.col(2).setConstant(0.25f);
  study.trials.push_back(rest);
  // Sparse contact: one FSR touched a few times, ranks 2 and 3 are flat zero channels (ties:
  // channels 0 and 1), one axis flat.
  ta::Trial sparse = emptyTrial("sparse", 443);
  for (int64_t t = 100; t < 120; ++t)
    sparse.pressure(t, 17) = float(200 + rng.below(50));
  for (int64_t t = 0; t < sparse.samples(); ++t) {
    sparse.accel(t, 0) = float(rng.normal() * 0.05);
    sparse.accel(t, 2) = 1.0f;
  }
  study.trials.push_back(sparse);
  // Two touched FSRs, one flat non-zero one (a resting weight) and the rest zero.
  ta::Trial two = emptyTrial("two", 97);
  for (int64_t t = 0; t < two.samples(); ++t) {
    two.pressure(t, 30) = float(rng.below(1024));
    two.pressure(t, 8) = t % 10 == 0 ? 5.0f : 0.0f;
    two.pressure(t, 3) = 40;
    two.accel(t, 1) = float(rng.normal());
  }
  study.trials.push_back(two);
  const Worst worst = checkStudy(study, "flat");
  const ta::FeatureMatrix x = ta::extractFeatures(study);
  for (int64_t row = 0; row < x.rows(); ++row)  // a flat signal's peak is 0 at k = 1
    for (int block = 0; block < 6; ++block)
      if (x(row, 8 * block + 2) == 0.0f) {
        EXPECT_EQ(x(row, 8 * block + 6), 0.0f) << row << " " << block;
        EXPECT_EQ(x(row, 8 * block + 7), float(50.0 / double(study.trials[size_t(row)].samples())));
      }
  worst.print("flat and sparse trials");
}

TEST(ExactFeatures, TiedChannelsKeepTheLowerIndex) {
  ta::Study study = paperStudy();
  ta::Rng rng(5);
  for (int64_t n : {12, 96, 443, 600}) {
    ta::Trial t = emptyTrial("tied" + std::to_string(n), n);
    for (int64_t r = 0; r < n; ++r) {
      t.pressure(r, 41) = float(rng.below(1024));
      t.pressure(r, 6) = t.pressure(r, 41);  // identical: rank 1 is 6, rank 2 is 41
      t.pressure(r, 20) = float(rng.below(512));
      for (int axis = 0; axis < 3; ++axis)
        t.accel(r, axis) = float(rng.normal());
    }
    // Channel 2: channel 20 reversed in time, the same variance exactly (rank 3 is 2, not 20).
    for (int64_t r = 0; r < n; ++r)
      t.pressure(r, 2) = t.pressure(n - 1 - r, 20);
    // Two equal spectral peaks on accel z.
    const std::vector<float> peaks = twoEqualPeaks(n, 0.5f);
    for (int64_t r = 0; r < n; ++r)
      t.accel(r, 2) = peaks[size_t(r)];
    EXPECT_EQ(ta::topVarianceChannels(t, 3), (std::vector<int>{6, 41, 2}));
    study.trials.push_back(t);
  }
  checkStudy(study, "tied").print("tied trials");
}

TEST(ExactFeatures, NonIntegerNegativeAndDcHeavyTrials) {
  ta::Study study = paperStudy(13);
  ta::Rng rng(9);
  for (int i = 0; i < 24; ++i) {
    const int64_t n = 2 + int64_t(rng.below(700));
    ta::Trial t = emptyTrial("mixed" + std::to_string(i), n, 13);
    const float dc = i % 3 == 0 ? 1e6f : i % 3 == 1 ? -2500.5f : 0.0f;
    for (int64_t r = 0; r < n; ++r) {
      for (int c = 0; c < 13; ++c)  // baseline-removed pressure: fractions and negatives
        t.pressure(r, c) = dc + float(std::round(rng.normal() * (c + 1) * 16) / 16);
      t.accel(r, 0) = float(rng.normal() * 0.01);  // tiny next to the pressure
      t.accel(r, 1) = dc + float(rng.normal());
      t.accel(r, 2) = float(-9.81 + 0.002 * rng.normal());
    }
    study.trials.push_back(t);
  }
  checkStudy(study, "mixed").print("non-integer, negative and DC-heavy trials");
}

// ---------------------------------------------------------------------------------------------
// The default simulated study, every feature of every trial.

TEST(ExactFeatures, DefaultStudyMatchesTheReference) {
  const ta::Study study = ta::simulateStudy();
  ASSERT_GT(study.trials.size(), 2000u);
  const Worst worst = checkStudy(study, "default study");
  EXPECT_EQ(worst.failures, 0);
  worst.print("default study");
}

}  // namespace
