#pragma once
// docs/method.md#features: 8 features per signal, top-3 pressure channels by variance, 3 accel
// axes.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/study.hpp"

namespace ta {

// n samples x p features, row-major float32 (one sample contiguous).
using FeatureMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

enum class VarianceDivisor { SampleMinusOne, Population };  // T-1 (default) or T

enum class FeatureSet {
  Paper,  // top-3 channels by variance x 8 (+ accel x/y/z x 8 when the study has one)
  Grid,   // pressure-grid features in the spirit of Cang et al. (sum, area, centroid x/y, motion)
  PaperAndGrid,
};

const char* featureSetName(FeatureSet set);  // "paper", "grid", "paper+grid"

struct FeatureOptions {
  FeatureSet set = FeatureSet::Paper;
  int topChannels = 3;
  VarianceDivisor varianceDivisor = VarianceDivisor::SampleMinusOne;
  bool excludeDcBin = true;       // FFT peak over k = 1..T/2 (the mean-removed spectrum)
  bool locationFeatures = false;  // position of the top channels / pressure centroid (off: paper)
  int threads = 0;                // 0 = hardware concurrency

  // The same features (the thread count does not change them).
  bool sameFeaturesAs(const FeatureOptions& o) const {
    return set == o.set && topChannels == o.topChannels && varianceDivisor == o.varianceDivisor &&
           excludeDcBin == o.excludeDcBin && locationFeatures == o.locationFeatures;
  }
};

// The 8 features of one signal, in docs/method.md#features order:
// mean, median, variance, min, max, total variation, FFT peak, FFT peak frequency (Hz).
std::array<float, 8> signalFeatures(const float* signal, int64_t length, int64_t stride,
                                    double sampleRate, const FeatureOptions& options);

// Feature names in column order, e.g. "fsr1_mean", "accx_fft_peak_hz".
std::vector<std::string> featureNames(const Study& study, const FeatureOptions& options);

// One row per trial, in study.trials order. Deterministic for any thread count.
FeatureMatrix extractFeatures(const Study& study, const FeatureOptions& options = {});

// The channel indices of the `count` largest-variance channels of a trial, in decreasing
// variance (ties: lower index). Shown highlighted in the FSR map.
std::vector<int> topVarianceChannels(const Trial& trial, int count);

}  // namespace ta
