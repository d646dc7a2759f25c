#include "core/temporal/minirocket.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/random.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace {

constexpr int kLength = 9;
constexpr int kMaxChannelsPerKernel = 9;

// The 84 kernels: the positions (a < b < c) of the three weights of 2 among 9.
const std::array<std::array<int, 3>, RocketTransform::kKernels>& kernelTaps() {
  static const auto taps = [] {
    std::array<std::array<int, 3>, RocketTransform::kKernels> t{};
    int k = 0;
    for (int a = 0; a < kLength; ++a)
      for (int b = a + 1; b < kLength; ++b)
        for (int c = b + 1; c < kLength; ++c)
          t[size_t(k++)] = {a, b, c};
    return t;
  }();
  return taps;
}

// Dilations 2^(i * log2(maxDilation) / (n - 1)), floored, and how often each distinct one occurs
// (its share of a kernel's features), as MiniRocket spreads them.
std::vector<std::pair<int, int>> dilationsFor(int length, int featuresPerKernel, int maxDilations) {
  const int n = std::max(1, std::min(featuresPerKernel, maxDilations));
  const double maxExponent = std::log2(std::max(1.0, double(length - 1) / (kLength - 1)));
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < n; ++i) {
    const double e = n > 1 ? maxExponent * i / (n - 1) : 0.0;
    const int d = std::max(1, int(std::floor(std::pow(2.0, e))));
    if (!out.empty() && out.back().first == d)
      ++out.back().second;
    else
      out.push_back({d, 1});
  }
  return out;
}

// Features of each distinct dilation: its count x (featuresPerKernel / n), the remainder to the
// first ones.
std::vector<int> featuresPerDilation(const std::vector<std::pair<int, int>>& dilations,
                                     int featuresPerKernel) {
  int n = 0;
  for (const auto& d : dilations)
    n += d.second;
  const int each = featuresPerKernel / n;
  std::vector<int> out;
  int total = 0;
  for (const auto& d : dilations) {
    out.push_back(d.second * each);
    total += out.back();
  }
  for (size_t i = 0; total < featuresPerKernel; i = (i + 1) % out.size(), ++total)
    ++out[i];
  return out;
}

// Linear-interpolated quantile q of v (sorted in place).
float quantile(std::vector<float>& v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const size_t lo = size_t(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  const double f = pos - double(lo);
  return float(double(v[lo]) * (1 - f) + double(v[hi]) * f);
}

// Each channel's mean and standard deviation over every frame of these series.
void channelMoments(const std::vector<const ChannelSeries*>& train, int channels,
                    std::vector<float>& mean, std::vector<float>& scale) {
  mean.assign(size_t(channels), 0.0f);
  scale.assign(size_t(channels), 1.0f);
  for (int c = 0; c < channels; ++c) {
    double s = 0, s2 = 0, n = 0;
    for (const ChannelSeries* x : train)
      for (Eigen::Index t = 0; t < x->cols(); ++t) {
        s += (*x)(c, t);
        n += 1;
      }
    const double m = s / n;
    for (const ChannelSeries* x : train)
      for (Eigen::Index t = 0; t < x->cols(); ++t)
        s2 += ((*x)(c, t) - m) * ((*x)(c, t) - m);
    const double sd = std::sqrt(s2 / n);
    mean[size_t(c)] = float(m);
    scale[size_t(c)] = sd > 1e-9 ? float(sd) : 1.0f;
  }
}

// A seeded subset of the channels: 2^u of them, u uniform in [0, log2(at most + 1)), as
// MiniRocket draws them for multivariate series.
std::vector<int> channelSubset(int channels, int atMost, Rng& rng) {
  const int count = int(std::floor(std::pow(2.0, rng.uniform() * std::log2(double(atMost) + 1))));
  std::vector<int> order(static_cast<size_t>(channels));
  for (int i = 0; i < channels; ++i)
    order[size_t(i)] = i;
  rng.shuffle(order.begin(), order.end());
  std::vector<int> out(order.begin(), order.begin() + std::clamp(count, 1, atMost));
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<float> rocketConvolve(const std::vector<float>& x, int kernel, int dilation) {
  const auto& taps = kernelTaps().at(size_t(kernel));
  const int n = int(x.size());
  std::vector<float> all(x.size(), 0.0f), twos(x.size(), 0.0f);
  // Tap k reads x[t + (k - 4) * dilation]; outside x it reads 0 (zero padding). Each tap is a
  // shifted add over the positions where it lands inside x.
  for (int k = 0; k < kLength; ++k) {
    const int offset = (k - kLength / 2) * dilation;
    const int from = std::max(0, -offset), to = std::min(n, n - offset);
    const bool two = k == taps[0] || k == taps[1] || k == taps[2];
    float* target = two ? twos.data() : all.data();
    for (int t = from; t < to; ++t)
      target[t] += x[size_t(t + offset)];
  }
  // Weights -1 at six taps and 2 at three: 2 * twos - others.
  for (int t = 0; t < n; ++t)
    all[size_t(t)] = 2.0f * twos[size_t(t)] - all[size_t(t)];
  return all;
}

std::string describeRocket(const RocketOptions& options) {
  std::ostringstream s;
  s << "rocket (" << RocketTransform::kKernels << " kernels x " << options.featuresPerKernel
    << " features, C " << options.cost << ")";
  return s.str();
}

int RocketTransform::featureCount() const {
  return int(biases_.size()) + channels_;
}

std::vector<float> RocketTransform::standardisedSum(const ChannelSeries& s,
                                                    const Combination& c) const {
  std::vector<float> sum(size_t(s.cols()), 0.0f);
  for (int ch : c.channels) {
    const float m = mean_[size_t(ch)], inv = 1.0f / scale_[size_t(ch)];
    for (Eigen::Index t = 0; t < s.cols(); ++t)
      sum[size_t(t)] += (s(ch, t) - m) * inv;
  }
  return sum;
}

void RocketTransform::fit(const std::vector<const ChannelSeries*>& train,
                          const RocketOptions& options, uint64_t seed) {
  if (train.empty()) throw std::invalid_argument("rocket: no training series");
  if (options.featuresPerKernel < 1 || options.maxDilations < 1)
    throw std::invalid_argument("rocket: featuresPerKernel and maxDilations must be >= 1");
  channels_ = int(train[0]->rows());
  Eigen::Index shortest = train[0]->cols();
  for (const ChannelSeries* s : train) {
    if (s->rows() != channels_) throw std::invalid_argument("rocket: channel counts differ");
    shortest = std::min(shortest, s->cols());
  }
  if (channels_ < 1 || shortest < 1) throw std::invalid_argument("rocket: empty series");

  channelMoments(train, channels_, mean_, scale_);

  // The (kernel, dilation) combinations, their channels and padding; then the biases.
  Rng rng(deriveSeed(seed, 0x70c4e7u));
  const auto dilations =
      dilationsFor(int(shortest), options.featuresPerKernel, options.maxDilations);
  const std::vector<int> perDilation = featuresPerDilation(dilations, options.featuresPerKernel);
  const int maxChannels = std::min(channels_, kMaxChannelsPerKernel);
  combinations_.clear();
  biases_.clear();
  const double phi = (std::sqrt(5.0) + 1) / 2;
  for (size_t d = 0; d < dilations.size(); ++d)
    for (int k = 0; k < kKernels; ++k) {
      Combination c;
      c.kernel = k;
      c.dilation = dilations[d].first;
      c.padded = (int(d) + k) % 2 == 0;
      c.channels = channelSubset(channels_, maxChannels, rng);
      c.firstFeature = int(biases_.size());
      c.featureCount = perDilation[d];
      const ChannelSeries& example = *train[rng.below(uint32_t(train.size()))];
      std::vector<float> out = rocketConvolve(standardisedSum(example, c), k, c.dilation);
      for (int f = 0; f < c.featureCount; ++f) {
        const double q = std::fmod(double(biases_.size() + 1) * phi, 1.0);
        std::vector<float> copy = out;
        biases_.push_back(quantile(copy, q));
      }
      combinations_.push_back(std::move(c));
    }
}

void RocketTransform::applyOne(const ChannelSeries& s, float* row) const {
  const int n = int(s.cols());
  for (const Combination& c : combinations_) {
    const std::vector<float> out = rocketConvolve(standardisedSum(s, c), c.kernel, c.dilation);
    int from = 0, to = n;
    const int margin = (kLength / 2) * c.dilation;
    if (!c.padded && n > 2 * margin) {
      from = margin;
      to = n - margin;
    }
    for (int f = 0; f < c.featureCount; ++f) {
      const float bias = biases_[size_t(c.firstFeature + f)];
      int positive = 0;
      for (int t = from; t < to; ++t)
        positive += out[size_t(t)] > bias;
      row[c.firstFeature + f] = float(positive) / float(std::max(1, to - from));
    }
  }
  for (int ch = 0; ch < channels_; ++ch)
    row[biases_.size() + size_t(ch)] =
        n > 0 ? (s.row(ch).mean() - mean_[size_t(ch)]) / scale_[size_t(ch)] : 0.0f;
}

FeatureMatrix RocketTransform::apply(const std::vector<const ChannelSeries*>& series,
                                     int threads) const {
  FeatureMatrix x = FeatureMatrix::Zero(Eigen::Index(series.size()), featureCount());
  for (const ChannelSeries* s : series)
    if (s->rows() != channels_)
      throw std::invalid_argument("rocket: a series' channel count differs from the fit's");
  ThreadPool pool(ThreadPool::resolveThreads(threads));
  pool.parallelFor(int64_t(series.size()), [&](int64_t i, int) {
    applyOne(*series[size_t(i)], x.row(Eigen::Index(i)).data());
  });
  return x;
}

}  // namespace ta
