// Features of docs/method.md#features, checked against values computed by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <complex>
#include <cstring>
#include <limits>
#include <numeric>

#include "core/error.hpp"
#include "core/features/features.hpp"
#include "core/random.hpp"

namespace {

using ta::FeatureOptions;

std::array<float, 8> features(std::vector<float> s, double fs, FeatureOptions o = {}) {
  return ta::signalFeatures(s.data(), int64_t(s.size()), 1, fs, o);
}

TEST(SignalFeatures, HandComputedFourSamples) {
  // s = 1 3 2 6 at 4 Hz. X[1] = 1 - 3i - 2 + 6i = -1 + 3i (|.| = sqrt 10), X[2] = 1-3+2-6 = -6.
  const auto f = features({1, 3, 2, 6}, 4.0);
  EXPECT_FLOAT_EQ(f[0], 3.0f);          // mean
  EXPECT_FLOAT_EQ(f[1], 2.5f);          // median of an even count: mean of 2 and 3
  EXPECT_FLOAT_EQ(f[2], 14.0f / 3.0f);  // sample variance, divisor T-1
  EXPECT_FLOAT_EQ(f[3], 1.0f);          // min
  EXPECT_FLOAT_EQ(f[4], 6.0f);          // max
  EXPECT_FLOAT_EQ(f[5], 7.0f);          // total variation 2 + 1 + 4
  EXPECT_NEAR(f[6], 6.0f, 1e-5);        // FFT peak |X[2]|
  EXPECT_FLOAT_EQ(f[7], 2.0f);          // k* fs / T = 2 * 4 / 4

  FeatureOptions pop;
  pop.varianceDivisor = ta::VarianceDivisor::Population;
  pop.excludeDcBin = false;
  const auto g = features({1, 3, 2, 6}, 4.0, pop);
  EXPECT_FLOAT_EQ(g[2], 14.0f / 4.0f);
  EXPECT_NEAR(g[6], 12.0f, 1e-5);  // DC bin included: X[0] = sum = 12
  EXPECT_FLOAT_EQ(g[7], 0.0f);
}

TEST(SignalFeatures, OddLengthMedianAndStride) {
  // Interleaved with another channel: stride 2 picks 5, 1, 4.
  const std::vector<float> s = {5, -1, 1, -1, 4, -1};
  const auto f = ta::signalFeatures(s.data(), 3, 2, 10.0, {});
  EXPECT_FLOAT_EQ(f[0], 10.0f / 3.0f);
  EXPECT_FLOAT_EQ(f[1], 4.0f);
  EXPECT_FLOAT_EQ(f[3], 1.0f);
  EXPECT_FLOAT_EQ(f[4], 5.0f);
  EXPECT_FLOAT_EQ(f[5], 7.0f);  // |1-5| + |4-1|
}

TEST(SignalFeatures, SpectralTiesPickLowestBin) {
  // An impulse has |X[k]| = 1 for every k: the peak is the lowest allowed bin.
  const auto f = features({1, 0, 0, 0, 0}, 10.0);
  EXPECT_NEAR(f[6], 1.0f, 1e-6);
  EXPECT_FLOAT_EQ(f[7], 2.0f);  // k = 1: 10 / 5
  FeatureOptions dc;
  dc.excludeDcBin = false;
  EXPECT_FLOAT_EQ(features({1, 0, 0, 0, 0}, 10.0, dc)[7], 0.0f);
}

TEST(SignalFeatures, ConstantSignal) {
  const auto f = features({5, 5, 5}, 3.0);
  EXPECT_FLOAT_EQ(f[0], 5.0f);
  EXPECT_FLOAT_EQ(f[1], 5.0f);
  EXPECT_FLOAT_EQ(f[2], 0.0f);
  EXPECT_FLOAT_EQ(f[3], 5.0f);
  EXPECT_FLOAT_EQ(f[4], 5.0f);
  EXPECT_FLOAT_EQ(f[5], 0.0f);
  EXPECT_NEAR(f[6], 0.0f, 1e-5);
  EXPECT_FLOAT_EQ(f[7], 1.0f);  // all bins zero: lowest k = 1, 1 * 3 / 3
}

TEST(SignalFeatures, OneAndTwoSamples) {
  const auto one = features({7}, 50.0);
  EXPECT_FLOAT_EQ(one[0], 7.0f);
  EXPECT_FLOAT_EQ(one[1], 7.0f);
  EXPECT_FLOAT_EQ(one[2], 0.0f);  // T-1 = 0: defined as 0
  EXPECT_FLOAT_EQ(one[5], 0.0f);
  EXPECT_FLOAT_EQ(one[6], 0.0f);  // no bin k >= 1
  EXPECT_FLOAT_EQ(one[7], 0.0f);
  const auto two = features({1, 3}, 50.0);
  EXPECT_FLOAT_EQ(two[0], 2.0f);
  EXPECT_FLOAT_EQ(two[1], 2.0f);
  EXPECT_FLOAT_EQ(two[2], 2.0f);
  EXPECT_FLOAT_EQ(two[5], 2.0f);
  EXPECT_NEAR(two[6], 2.0f, 1e-6);  // X[1] = 1 - 3
  EXPECT_FLOAT_EQ(two[7], 25.0f);
}

TEST(SignalFeatures, FftMatchesNaiveDftForAwkwardLengths) {
  ta::Rng rng(3);
  for (int n : {7, 64, 97, 440, 443, 512, 1009}) {
    std::vector<float> s(static_cast<size_t>(n));
    for (float& v : s)
      v = float(rng.normal()) + 0.3f * float(std::sin(0.37 * (&v - s.data())));
    double best = -1;
    int bestK = 0;
    for (int k = 1; k <= n / 2; ++k) {
      std::complex<double> acc = 0;
      for (int t = 0; t < n; ++t)
        acc += double(s[t]) * std::polar(1.0, -2 * M_PI * k * t / n);
      if (std::abs(acc) > best + 1e-9) {
        best = std::abs(acc);
        bestK = k;
      }
    }
    const auto f = ta::signalFeatures(s.data(), n, 1, 50.0, {});
    EXPECT_NEAR(f[6], best, 1e-3 * best) << n;
    EXPECT_NEAR(f[7], bestK * 50.0 / n, 1e-4) << n;
  }
}

ta::Study smallStudy(bool accel, int channels = 5) {
  ta::Study study;
  for (int c = 0; c < channels; ++c) {
    ta::PressureChannel ch;
    ch.name = "fsr" + std::to_string(c);
    ch.position = Eigen::Vector3f(float(c), 0, 0);
    study.layout.pressure.push_back(ch);
  }
  study.layout.hasAccelerometer = accel;
  study.participants = {"P01"};
  study.gestures = {"PAT"};
  study.emotions = ta::affectGridEmotions();
  return study;
}

TEST(TopChannels, DecreasingVarianceTiesToLowerIndex) {
  ta::Trial trial;
  trial.sampleRate = 10;
  trial.pressure.resize(4, 5);
  // ch0 constant, ch1 and ch2 identical variance (tie), ch3 largest, ch4 constant.
  trial.pressure << 1, 0, 2, 0, 9,  //
      1, 1, 3, 10, 9,               //
      1, 0, 2, 0, 9,                //
      1, 1, 3, 10, 9;
  EXPECT_EQ(ta::topVarianceChannels(trial, 3), (std::vector<int>{3, 1, 2}));
  // Only two active channels: the third pick is the lowest-index constant channel.
  trial.pressure.col(3).setConstant(4);
  EXPECT_EQ(ta::topVarianceChannels(trial, 3), (std::vector<int>{1, 2, 0}));
  EXPECT_EQ(ta::topVarianceChannels(trial, 9).size(), 5u);
}

TEST(ExtractFeatures, LayoutWithAndWithoutAccelerometer) {
  for (bool accel : {true, false}) {
    ta::Study study = smallStudy(accel);
    ta::Trial trial;
    trial.participant = 0;
    trial.gesture = 0;
    trial.emotion = 0;
    trial.sampleRate = 4;
    trial.pressure = ta::SignalMatrix::Zero(4, 5);
    trial.pressure.col(2) << 1, 3, 2, 6;  // the only active channel
    if (accel) {
      trial.accel.resize(4, 3);
      trial.accel << 0, 1, 1,  //
          0, 3, 1,             //
          0, 2, 1,             //
          0, 6, 1;
    } else {
      trial.accel.resize(0, 3);
    }
    study.trials.push_back(trial);
    const ta::FeatureMatrix x = ta::extractFeatures(study);
    ASSERT_EQ(x.cols(), accel ? 48 : 24);
    ASSERT_EQ(ta::featureNames(study, {}).size(), size_t(x.cols()));
    EXPECT_EQ(ta::featureNames(study, {})[0], "fsr1_mean");
    EXPECT_FLOAT_EQ(x(0, 0), 3.0f);  // rank 1 = channel 2
    EXPECT_FLOAT_EQ(x(0, 2), 14.0f / 3.0f);
    EXPECT_NEAR(x(0, 6), 6.0f, 1e-5);
    EXPECT_FLOAT_EQ(x(0, 8), 0.0f);  // rank 2 = channel 0 (constant zero)
    if (accel) {
      EXPECT_EQ(ta::featureNames(study, {})[24 + 8], "accy_mean");
      EXPECT_FLOAT_EQ(x(0, 24 + 8 + 0), 3.0f);  // accel y = 1 3 2 6
      EXPECT_FLOAT_EQ(x(0, 24 + 8 + 5), 7.0f);
      EXPECT_NEAR(x(0, 24 + 8 + 6), 6.0f, 1e-5);
      EXPECT_FLOAT_EQ(x(0, 24 + 8 + 7), 2.0f);
      EXPECT_FLOAT_EQ(x(0, 24 + 16 + 0), 1.0f);  // accel z constant 1
      EXPECT_NEAR(x(0, 24 + 16 + 6), 0.0f, 1e-5);
    }
    ta::FeatureOptions loc;
    loc.locationFeatures = true;
    const ta::FeatureMatrix xl = ta::extractFeatures(study, loc);
    ASSERT_EQ(xl.cols(), x.cols() + 12);
    EXPECT_FLOAT_EQ(xl(0, x.cols() + 0), 2.0f);  // rank-1 channel's x position
  }
}

TEST(ExtractFeatures, DeterministicForAnyThreadCount) {
  ta::Study study = smallStudy(true, 12);
  ta::Rng rng(11);
  for (int i = 0; i < 100; ++i) {
    ta::Trial t;
    t.id = std::to_string(i);
    t.participant = 0;
    t.gesture = 0;
    t.emotion = i % 9;
    t.sampleRate = 50;
    const int n = 20 + int(rng.below(300));
    t.pressure.resize(n, 12);
    t.accel.resize(n, 3);
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < 12; ++c)
        t.pressure(r, c) = float(rng.uniform() * c);
      for (int c = 0; c < 3; ++c)
        t.accel(r, c) = float(rng.normal());
    }
    study.trials.push_back(std::move(t));
  }
  ta::FeatureOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const ta::FeatureMatrix a = ta::extractFeatures(study, one);
  const ta::FeatureMatrix b = ta::extractFeatures(study, two);
  EXPECT_TRUE((a.array() == b.array()).all());
  EXPECT_TRUE(a.allFinite());
}

// ---------------------------------------------------------------------------------------------
// The fast paths (integer channel sums, counting and radix medians, interleaved moments, the
// magnitude prefilter) against a plain reference written as docs/method.md#features reads.
namespace reference {

struct Peak {
  double magnitude = 0;
  int64_t bin = 0;
  std::vector<double> magnitudes;  // per bin, for judging near-ties
};

// Naive DFT in double over the one-sided bins; ties: lowest k.
Peak spectralPeak(const std::vector<float>& s, bool excludeDc) {
  const int64_t n = int64_t(s.size());
  Peak p;
  p.magnitudes.assign(size_t(n / 2 + 1), 0.0);
  double best = -1;
  std::vector<std::complex<double>> w(static_cast<size_t>(n));  // exp(-2 pi i j / n)
  for (int64_t j = 0; j < n; ++j)
    w[size_t(j)] = std::polar(1.0, -2 * M_PI * double(j) / double(n));
  for (int64_t k = excludeDc ? 1 : 0; k <= n / 2; ++k) {
    std::complex<double> acc = 0;
    for (int64_t t = 0; t < n; ++t)
      acc += double(s[size_t(t)]) * w[size_t((k * t) % n)];
    p.magnitudes[size_t(k)] = std::abs(acc);
    if (std::abs(acc) > best) {
      best = std::abs(acc);
      p.bin = k;
    }
  }
  p.magnitude = std::max(best, 0.0);
  return p;
}

// Features 1-6 in double, summed in time order (so equal to the fast path bit for bit).
std::array<float, 6> timeDomain(const std::vector<float>& s, ta::VarianceDivisor divisor) {
  const size_t n = s.size();
  double sum = 0, tv = 0;
  for (size_t t = 0; t < n; ++t) {
    sum += s[t];
    if (t > 0) tv += std::abs(double(s[t]) - double(s[t - 1]));
  }
  const double mean = sum / double(n);
  double ss = 0;
  for (float v : s)
    ss += (double(v) - mean) * (double(v) - mean);
  const int64_t d = divisor == ta::VarianceDivisor::SampleMinusOne ? int64_t(n) - 1 : int64_t(n);
  std::vector<float> sorted = s;
  std::sort(sorted.begin(), sorted.end());
  const double median =
      n % 2 ? sorted[n / 2] : 0.5 * (double(sorted[n / 2 - 1]) + double(sorted[n / 2]));
  return {float(mean),    float(median), float(d > 0 ? ss / double(d) : 0.0),
          sorted.front(), sorted.back(), float(tv)};
}

// The documented top-channel rule: double sums of d and d^2 with d = v - (first value), the
// shifted-mean correction, decreasing, ties to the lower index.
std::vector<int> topChannels(const ta::SignalMatrix& p, int count) {
  const int64_t rows = p.rows(), cols = p.cols();
  std::vector<double> score(static_cast<size_t>(cols));
  for (int64_t c = 0; c < cols; ++c) {
    double s = 0, q = 0;
    for (int64_t r = 0; r < rows; ++r) {
      const double d = double(p(r, c)) - double(p(0, c));
      s += d;
      q += d * d;
    }
    const double shiftedMean = s * (1.0 / double(std::max<int64_t>(rows, 1)));
    score[size_t(c)] = std::max(0.0, q - shiftedMean * s);
  }
  std::vector<int> order(static_cast<size_t>(cols));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return score[size_t(a)] > score[size_t(b)]; });
  order.resize(size_t(std::min<int64_t>(count, cols)));
  return order;
}

}  // namespace reference

void expectMatchesReference(const std::vector<float>& s, double fs, const FeatureOptions& o,
                            const std::array<float, 8>& f, const std::string& what) {
  SCOPED_TRACE(what + ", T = " + std::to_string(s.size()));
  const std::array<float, 6> t = reference::timeDomain(s, o.varianceDivisor);
  // Which zero std::sort puts in the middle when -0.0 and +0.0 both occur is unspecified.
  const bool bothZeros =
      std::any_of(s.begin(), s.end(), [](float v) { return v == 0 && std::signbit(v); }) &&
      std::any_of(s.begin(), s.end(), [](float v) { return v == 0 && !std::signbit(v); });
  for (int i = 0; i < 6; ++i) {  // same arithmetic in the same order: the same bits
    if (i == 1 && bothZeros && t[1] == 0) {
      EXPECT_EQ(f[1], 0.0f);
      continue;
    }
    EXPECT_EQ(std::bit_cast<uint32_t>(f[size_t(i)]), std::bit_cast<uint32_t>(t[size_t(i)]))
        << "feature " << i << ": " << f[size_t(i)] << " vs " << t[size_t(i)];
  }
  const reference::Peak peak = reference::spectralPeak(s, o.excludeDcBin);
  double scale = 1;
  for (float v : s)
    scale += std::abs(v);
  const double tol = 2e-5 * scale;  // float FFT rounding, relative to the signal's size
  EXPECT_NEAR(f[6], peak.magnitude, tol);
  if (s.size() == 1 && o.excludeDcBin) {
    EXPECT_EQ(f[7], 0.0f);
    return;
  }
  const int64_t bin = std::llround(double(f[7]) * double(s.size()) / fs);
  ASSERT_GE(bin, o.excludeDcBin ? 1 : 0);
  ASSERT_LE(bin, int64_t(s.size()) / 2);
  EXPECT_FLOAT_EQ(f[7], float(double(bin) * fs / double(s.size())));
  // Another bin only for a tie within rounding, and then never a higher one of equal size.
  if (bin != peak.bin) {
    EXPECT_NEAR(peak.magnitudes[size_t(bin)], peak.magnitude, tol);
  }
}

std::vector<std::vector<float>> edgeCaseSignals() {
  std::vector<std::vector<float>> out = {
      {7},
      {-0.0f},
      {1, 3},
      {3, 3},
      {5, 5, 5},
      {2, 1, 2, 1, 2},                   // ties in the median
      {0, 0, 0, 9, 0, 0, 0},             // mostly one value
      {-3, 4, -3, 4, -3, 4},             // negative integers, even length
      {0.5f, 0.25f, 0.5f, 0.75f},        // not integers
      {0.0f, -0.0f, 0.0f, -0.0f, 1},     // both zero signs: the median falls back
      {-0.0f, -0.0f, 2, 3},              // a -0.0 median
      {0, 4095, 0, 4095, 17},            // the widest counted integer range
      {0, 4096, 0, 4096, 17},            // one step wider: radix select
      {1e-30f, -1e-30f, 3e30f, -2e30f},  // huge and tiny magnitudes
      {1, 0, 0, 0, 0},                   // impulse: every bin ties
  };
  ta::Rng rng(5);
  for (int n : {2, 3, 17, 31, 64, 97, 127, 128, 129, 443, 500}) {
    std::vector<float> ints(static_cast<size_t>(n)), reals(ints), steps(ints);
    for (int t = 0; t < n; ++t) {
      ints[size_t(t)] = float(rng.below(1024));
      reals[size_t(t)] = float(rng.normal());
      steps[size_t(t)] = float(std::round(rng.normal() * 8) * 0.0625);  // quantised, repeats
    }
    out.push_back(ints);
    out.push_back(reals);
    out.push_back(steps);
  }
  return out;
}

TEST(FastPath, SignalFeaturesMatchPlainReference) {
  FeatureOptions defaults, variant;
  variant.varianceDivisor = ta::VarianceDivisor::Population;
  variant.excludeDcBin = false;
  for (const std::vector<float>& s : edgeCaseSignals())
    for (const FeatureOptions& o : {defaults, variant}) {
      const auto f = ta::signalFeatures(s.data(), int64_t(s.size()), 1, 50.0, o);
      expectMatchesReference(s, 50.0, o, f, o.excludeDcBin ? "defaults" : "variant");
    }
}

TEST(FastPath, NegativeZeroMedianKeepsItsSign) {
  const std::vector<float> s = {-0.0f, 5, -0.0f};
  EXPECT_TRUE(std::signbit(features(s, 10.0)[1]));
  const std::vector<float> mixed = {-0.0f, 0.0f, -0.0f, 0.0f, 0.0f};
  EXPECT_EQ(features(mixed, 10.0)[1], 0.0f);
}

// validateStudy rejects NaN, but the single-signal API must still not crash or convert it.
TEST(FastPath, NaNTakesTheGeneralPath) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const std::vector<float>& s : {std::vector<float>{1, nan, 3}, {nan, 2, 2, 4}, {5, 6, nan}}) {
    const auto f = features(s, 10.0);
    EXPECT_TRUE(std::isnan(f[0]));
    EXPECT_TRUE(std::isnan(f[2]));
  }
}

// Random studies of every awkward shape through extractFeatures against the reference, trial by
// trial: integer readings (the exact integer path, including block boundaries at 128 rows and
// channel counts that are not a multiple of 4), readings that leave that path part-way (a
// non-integer, a negative value, 4096), tied channels, and very short trials.
TEST(FastPath, ExtractFeaturesMatchesPlainReference) {
  ta::Rng rng(21);
  for (int channels : {1, 2, 3, 5, 8, 13, 56}) {
    ta::Study study = smallStudy(true, channels);
    for (int i = 0; i < 40; ++i) {
      ta::Trial t;
      t.id = std::to_string(i);
      t.participant = 0;
      t.gesture = 0;
      t.emotion = i % 9;
      t.sampleRate = 50;
      const int lengths[] = {1, 2, 3, 127, 128, 129, 257, 443};
      const int n = i < 8 ? lengths[i] : 4 + int(rng.below(400));
      t.pressure.resize(n, channels);
      t.accel.resize(n, 3);
      const int kind = i % 5;
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < channels; ++c) {
          float v = float(rng.below(c % 3 == 0 ? 4096 : 64));
          if (kind == 1 && c == channels / 2) v = 7;                          // a constant channel
          if (kind == 2 && c > 0 && c == channels - 1) v = t.pressure(r, 0);  // ties channel 0
          t.pressure(r, c) = v;
        }
        for (int c = 0; c < 3; ++c)
          t.accel(r, c) = float(std::round(rng.normal() * 20) * 0.05);
      }
      if (kind == 3 && n > 1) t.pressure(n / 2, channels - 1) += 0.5f;  // leaves the integer path
      if (kind == 4 && n > 1) t.pressure(n - 1, 0) = (i % 2) ? -1.0f : 4096.0f;
      study.trials.push_back(std::move(t));
    }
    FeatureOptions o, two;
    o.threads = 1;
    two.threads = 2;
    const ta::FeatureMatrix x = ta::extractFeatures(study, o);
    const ta::FeatureMatrix x2 = ta::extractFeatures(study, two);
    EXPECT_EQ(std::memcmp(x.data(), x2.data(), sizeof(float) * size_t(x.size())), 0);
    {
      for (size_t i = 0; i < study.trials.size(); ++i) {
        const ta::Trial& t = study.trials[i];
        const std::vector<int> top = reference::topChannels(t.pressure, 3);
        ASSERT_EQ(ta::topVarianceChannels(t, 3), top) << channels << " channels, trial " << i;
        const std::string what = std::to_string(channels) + " channels, trial " + t.id;
        // The signals in feature order: top channels by rank, then accel x, y, z.
        std::vector<std::vector<float>> signals;
        for (int c : top) {
          signals.emplace_back(static_cast<size_t>(t.samples()));
          for (int64_t k = 0; k < t.samples(); ++k)
            signals.back()[size_t(k)] = t.pressure(k, c);
        }
        for (int axis = 0; axis < 3; ++axis) {
          signals.emplace_back(static_cast<size_t>(t.samples()));
          for (int64_t k = 0; k < t.samples(); ++k)
            signals.back()[size_t(k)] = t.accel(k, axis);
        }
        for (size_t j = 0; j < signals.size(); ++j) {
          const bool accel = j >= top.size();
          const int64_t column = accel ? 24 + 8 * int64_t(j - top.size()) : 8 * int64_t(j);
          std::array<float, 8> f;
          for (int q = 0; q < 8; ++q)
            f[size_t(q)] = x(int64_t(i), column + q);
          expectMatchesReference(signals[j], 50.0, o, f,
                                 what + (accel ? ", axis " : ", rank ") + std::to_string(j));
        }
      }
    }
  }
}

}  // namespace

// Samples at the bound loaders enforce (kMaxSampleMagnitude): every feature of both sets stays
// finite, on a long trial of prime length (the Bluestein transform) swinging between the extremes.
TEST(ExtractFeatures, SamplesAtTheMagnitudeBoundGiveFiniteFeatures) {
  ta::Study study = smallStudy(true, 4);
  study.layout.gridRows = 2;
  study.layout.gridCols = 2;
  ta::Trial t;
  t.id = "extreme";
  t.participant = 0;
  t.sampleRate = 50;
  const int64_t T = 4099;  // prime
  const float b = ta::kMaxSampleMagnitude;
  t.pressure.resize(T, 4);
  t.accel.resize(T, 3);
  for (int64_t k = 0; k < T; ++k) {
    const float sign = (k / 3) % 2 ? 1.0f : -1.0f;
    t.pressure.row(k) << b, sign * b, k % 2 ? b : 0.0f, -b;
    t.accel.row(k) << sign * b, -sign * b, b;
  }
  study.trials.push_back(t);
  ta::validateStudy(study, "extreme");
  for (ta::FeatureSet set : {ta::FeatureSet::Paper, ta::FeatureSet::PaperAndGrid}) {
    FeatureOptions o;
    o.set = set;
    EXPECT_TRUE(ta::extractFeatures(study, o).allFinite()) << ta::featureSetName(set);
  }
}

// Beyond the bound: loaders refuse the sample (trial, channel, sample named), and a study built
// in code gets the trial and the feature named instead of inf cells.
TEST(ExtractFeatures, OverflowingSamplesAreNamed) {
  ta::Study study = smallStudy(true, 4);
  ta::Trial t;
  t.id = "loud";
  t.participant = 0;
  t.sampleRate = 50;
  t.pressure.setOnes(40, 4);
  t.accel.setZero(40, 3);
  t.accel(7, 1) = 1e30f;
  study.trials.push_back(t);
  try {
    ta::validateStudy(study, "s.h5");
    ADD_FAILURE() << "accepted";
  } catch (const ta::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "s.h5, trial 'loud', channel 'acc_y', sample 8: value 1e+30 is beyond +-1e+12, "
                 "the largest sample magnitude whose features stay finite");
  }
  study.name = "built";
  try {
    ta::extractFeatures(study);
    ADD_FAILURE() << "no error";
  } catch (const ta::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("built, trial 'loud': feature 'accy_var' is infinite"),
              std::string::npos)
        << e.what();
  }
  study.trials[0].accel(7, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(ta::validateStudy(study, "s.h5"), ta::InputError);
}
