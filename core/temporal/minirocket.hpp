#pragma once
// MiniRocket-style random convolutional kernels over a trial's per-frame channels (Dempster,
// Schmidt & Webb, "MiniRocket", KDD 2021), the transform of the temporal model
// (docs/haart.md#temporal-model). The 84 kernels of length 9 with weights in {-1, 2} (three 2s,
// sum 0) run at dilations spread exponentially up to the sequence length, each over a seeded
// random subset of the channels (summed); every (kernel, dilation) gives a few features, the
// proportion of positive values (PPV) of its output minus a bias. Half of the (kernel, dilation)
// pairs pad the sequence with zeros, the others read only the positions the kernel covers fully.
//
// What is fitted, on the training trials only: each channel's mean and standard deviation over
// the training frames, and the biases (quantiles, at low-discrepancy positions, of the kernel's
// output on one seeded training trial). Everything else is a function of the seed. Because the
// kernels sum to zero they cannot see a channel's level, so the transform also gives each
// channel's mean over the trial (standardised) as a feature.
#include <cstdint>
#include <string>
#include <vector>

#include "core/features/features.hpp"
#include "core/temporal/frame_channels.hpp"

namespace ta {

struct RocketOptions {
  int featuresPerKernel = 24;  // PPV features of each of the 84 kernels, over its dilations
  int maxDilations = 8;        // distinct dilations at most (exponentially spaced)
  double cost = 0.1;           // C of the logistic regression on the transform
};

// e.g. "rocket (84 kernels x 24 features, C 0.1)"
std::string describeRocket(const RocketOptions& options);

class RocketTransform {
 public:
  static constexpr int kKernels = 84;  // C(9, 3) positions of the three weights of 2

  // Fits the standardisation and the biases on `train` (at least one series, all with the
  // same channel count). Deterministic for a seed.
  void fit(const std::vector<const ChannelSeries*>& train, const RocketOptions& options,
           uint64_t seed);
  // One feature row per series (PPV features, then the channel means). threads 0 = all cores;
  // the result does not depend on it.
  FeatureMatrix apply(const std::vector<const ChannelSeries*>& series, int threads) const;
  int featureCount() const;

  // The fitted state, for the tests: biases (one per PPV feature), channel means and scales.
  const std::vector<float>& biases() const { return biases_; }
  const std::vector<float>& channelMean() const { return mean_; }
  const std::vector<float>& channelScale() const { return scale_; }

 private:
  struct Combination {
    int kernel = 0, dilation = 1;
    bool padded = true;
    std::vector<int> channels;
    int firstFeature = 0, featureCount = 0;
  };
  std::vector<float> standardisedSum(const ChannelSeries& s, const Combination& c) const;
  void applyOne(const ChannelSeries& s, float* row) const;

  int channels_ = 0;
  std::vector<Combination> combinations_;
  std::vector<float> biases_;
  std::vector<float> mean_, scale_;
};

// The convolution of x with kernel `kernel` (kernelTaps) at `dilation`, zero outside x, at every
// position of x. Exposed for the tests.
std::vector<float> rocketConvolve(const std::vector<float>& x, int kernel, int dilation);

}  // namespace ta
