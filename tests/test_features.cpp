// Features of METHOD.md section 3, checked against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "core/features.hpp"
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

}  // namespace
