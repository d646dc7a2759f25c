#include "core/features.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

#include "core/thread_pool.hpp"

// The HAART helper's grid features: used once both its header and its source exist (checking the
// .cpp too keeps the link working while only the header is committed).
#if __has_include("core/grid_features.hpp") && __has_include("core/grid_features.cpp")
#include "core/grid_features.hpp"
#define TA_HAVE_GRID_FEATURES 1
#endif

namespace ta {
namespace {

using Complex = std::complex<float>;

bool isSmooth(int64_t n) {
  // kissfft (inside Eigen's FFT) has fast butterflies for radix 2, 3, 4, 5 and a generic O(p^2)
  // one for other primes; lengths with a prime factor above 7 go through Bluestein instead.
  for (int64_t p : {2, 3, 5, 7})
    while (n % p == 0)
      n /= p;
  return n == 1;
}

bool isSmooth235(int64_t n) {
  for (int64_t p : {2, 3, 5})
    while (n % p == 0)
      n /= p;
  return n == 1;
}

// The length-n DFT of arbitrary n via Bluestein's chirp-z algorithm on top of Eigen's FFT of a
// power-of-two length: 2 FFTs of length m >= 2n-1 per transform instead of kissfft's O(n p) for a
// large prime factor p (a 443-point transform: ~340 us with kissfft, ~10 us here).
struct BluesteinPlan {
  int64_t n = 0, m = 0;
  std::vector<Complex> chirp;      // w_k = exp(-i pi k^2 / n), k < n
  std::vector<Complex> filterFft;  // FFT of conj(w) arranged circularly, length m
};

// Per-thread transform state: one Eigen::FFT object (it caches twiddles per length) and the
// Bluestein plans, reused across trials.
class Transformer {
 public:
  Transformer() = default;

  // Full complex DFT of `in` (length n) into `out` (length n).
  void dft(const std::vector<Complex>& in, std::vector<Complex>& out) {
    const int64_t n = int64_t(in.size());
    if (n <= 1) {  // kissfft does not handle length 1
      out = in;
      return;
    }
    if (n <= 64 || isSmooth(n)) {
      fft_.fwd(out, in);
      return;
    }
    const BluesteinPlan& plan = planFor(n);
    a_.assign(size_t(plan.m), Complex(0, 0));
    for (int64_t k = 0; k < n; ++k)
      a_[k] = in[k] * plan.chirp[k];
    fft_.fwd(b_, a_);
    for (int64_t k = 0; k < plan.m; ++k)
      b_[k] *= plan.filterFft[k];
    fft_.inv(a_, b_);  // Eigen scales inv by 1/m
    out.resize(size_t(n));
    for (int64_t k = 0; k < n; ++k)
      out[k] = a_[k] * plan.chirp[k];
  }

 private:
  const BluesteinPlan& planFor(int64_t n) {
    auto it = plans_.find(n);
    if (it != plans_.end()) return *it->second;
    if (plans_.size() > 4096) plans_.clear();  // bound the cache for studies of varied lengths
    auto plan = std::make_unique<BluesteinPlan>();
    plan->n = n;
    // The smallest 2^a 3^b 5^c >= 2n - 1 (kissfft's fast radices), not just a power of two.
    plan->m = 2 * n - 1;
    while (!isSmooth235(plan->m))
      ++plan->m;
    plan->chirp.resize(size_t(n));
    for (int64_t k = 0; k < n; ++k) {
      // k^2 mod 2n keeps the angle exact for long signals.
      const double angle = M_PI * double((k * k) % (2 * n)) / double(n);
      plan->chirp[k] = Complex(float(std::cos(angle)), float(-std::sin(angle)));
    }
    std::vector<Complex> filter(size_t(plan->m), Complex(0, 0));
    filter[0] = std::conj(plan->chirp[0]);
    for (int64_t k = 1; k < n; ++k)
      filter[k] = filter[plan->m - k] = std::conj(plan->chirp[k]);
    fft_.fwd(plan->filterFft, filter);
    return *plans_.emplace(n, std::move(plan)).first->second;
  }

  Eigen::FFT<float> fft_;
  std::map<int64_t, std::unique_ptr<BluesteinPlan>> plans_;
  std::vector<Complex> a_, b_;
};

// The 8 features except the FFT pair (filled in by the caller, which may transform two real
// signals at once).
void timeDomainFeatures(const float* s, int64_t length, int64_t stride,
                        const FeatureOptions& options, std::vector<float>& scratch, float* out) {
  if (length <= 0) {
    std::fill(out, out + 6, 0.0f);
    return;
  }
  double sum = 0;
  float lo = s[0], hi = s[0];
  double tv = 0;
  scratch.resize(size_t(length));
  for (int64_t t = 0; t < length; ++t) {
    const float v = s[t * stride];
    scratch[t] = v;
    sum += v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    if (t > 0) tv += std::abs(double(v) - double(s[(t - 1) * stride]));
  }
  const double mean = sum / double(length);
  double ss = 0;
  for (int64_t t = 0; t < length; ++t) {
    const double d = double(scratch[t]) - mean;
    ss += d * d;
  }
  const int64_t divisor =
      options.varianceDivisor == VarianceDivisor::SampleMinusOne ? length - 1 : length;
  const double variance = divisor > 0 ? ss / double(divisor) : 0.0;
  // Median: the middle value, or the mean of the two middle values for even lengths.
  const int64_t mid = length / 2;
  std::nth_element(scratch.begin(), scratch.begin() + mid, scratch.end());
  double median = scratch[mid];
  if (length % 2 == 0) {
    const float below = *std::max_element(scratch.begin(), scratch.begin() + mid);
    median = 0.5 * (double(below) + median);
  }
  out[0] = float(mean);
  out[1] = float(median);
  out[2] = float(variance);
  out[3] = lo;
  out[4] = hi;
  out[5] = float(tv);
}

// Peak magnitude and its frequency over the one-sided spectrum X[0..n/2] (k from 1 when the DC
// bin is excluded). Ties: lowest k.
void spectralPeak(const Complex* x, int64_t n, int64_t step, double sampleRate,
                  const FeatureOptions& options, float* out) {
  float best = -1;
  int64_t bestK = 0;
  for (int64_t k = options.excludeDcBin ? 1 : 0; k <= n / 2; ++k) {
    const float mag = std::abs(x[k * step]);
    if (mag > best) {
      best = mag;
      bestK = k;
    }
  }
  if (best < 0) {  // T = 1 with the DC bin excluded: no bins at all
    out[0] = 0;
    out[1] = 0;
    return;
  }
  out[0] = best;
  out[1] = float(double(bestK) * sampleRate / double(n));
}

// One transformer per thread, kept across calls: Eigen's FFT caches twiddles per length and the
// Bluestein plans are per length, so a retrain does not rebuild them.
Transformer& threadTransformer() {
  thread_local Transformer transformer;
  return transformer;
}

struct Workspace {
  std::vector<float> scratch;
  std::vector<Complex> in, out;
  std::vector<double> sums, sumSquares;
};

// The FFT pair of two real signals a and b with one complex transform of a + i b:
// A[k] = (Z[k] + conj(Z[n-k])) / 2, B[k] = (Z[k] - conj(Z[n-k])) / 2i.
void spectralPairFeatures(const float* a, int64_t aStride, const float* b, int64_t bStride,
                          int64_t n, double sampleRate, const FeatureOptions& options,
                          Workspace& ws, float* outA, float* outB) {
  if (n <= 0) {
    outA[0] = outA[1] = 0;
    if (outB) outB[0] = outB[1] = 0;
    return;
  }
  ws.in.resize(size_t(n));
  for (int64_t t = 0; t < n; ++t)
    ws.in[t] = Complex(a[t * aStride], b ? b[t * bStride] : 0.0f);
  threadTransformer().dft(ws.in, ws.out);
  if (!b) {
    spectralPeak(ws.out.data(), n, 1, sampleRate, options, outA);
    return;
  }
  const int64_t half = n / 2;
  ws.in.resize(size_t(2 * (half + 1)));
  Complex* sa = ws.in.data();
  Complex* sb = sa + (half + 1);
  for (int64_t k = 0; k <= half; ++k) {
    const Complex z = ws.out[k];
    const Complex zc = std::conj(ws.out[(n - k) % n]);
    sa[k] = 0.5f * (z + zc);
    sb[k] = Complex(0, -0.5f) * (z - zc);
  }
  spectralPeak(sa, n, 1, sampleRate, options, outA);
  spectralPeak(sb, n, 1, sampleRate, options, outB);
}

// Variance of every channel and the `count` largest in decreasing order, ties to the lower index.
// One pass of double sums of d and d^2, d = v - (first value of the channel), over the row-major
// samples (contiguous per time step): the shift makes a constant channel exactly 0 (so constant
// channels tie and fall back to the lower index) and keeps the cancellation error tiny.
// Fewer channels than `count`: the list is shorter.
std::vector<int> topChannels(const Trial& trial, int count, Workspace& ws) {
  const int64_t rows = trial.pressure.rows();
  const int64_t cols = trial.pressure.cols();
  ws.sums.assign(size_t(cols), 0.0);
  ws.sumSquares.assign(size_t(cols), 0.0);
  const float* data = trial.pressure.data();
  double* sums = ws.sums.data();
  double* squares = ws.sumSquares.data();
  for (int64_t t = 0; t < rows; ++t) {
    const float* row = data + t * cols;
    for (int64_t c = 0; c < cols; ++c) {
      const double d = double(row[c]) - double(data[c]);
      sums[c] += d;
      squares[c] += d * d;
    }
  }
  const double inv = 1.0 / double(std::max<int64_t>(rows, 1));
  for (int64_t c = 0; c < cols; ++c) {
    const double shiftedMean = sums[c] * inv;
    squares[c] = std::max(0.0, squares[c] - shiftedMean * sums[c]);
    sums[c] = rows > 0 ? shiftedMean + double(data[c]) : 0.0;  // now the channel mean
  }
  std::vector<int> order(static_cast<size_t>(cols));
  std::iota(order.begin(), order.end(), 0);
  const int k = int(std::min<int64_t>(count, cols));
  // The divisor is the same for every channel, so comparing sums of squares is enough.
  std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int x, int y) {
    if (ws.sumSquares[x] != ws.sumSquares[y]) return ws.sumSquares[x] > ws.sumSquares[y];
    return x < y;
  });
  order.resize(size_t(k));
  return order;
}

bool useAccelerometer(const Study& study) {
  return study.layout.hasAccelerometer;
}

int paperFeatureCount(const Study& study, const FeatureOptions& options) {
  int n = 8 * options.topChannels + (useAccelerometer(study) ? 24 : 0);
  if (options.locationFeatures) n += 3 * options.topChannels + 3;
  return n;
}

void paperFeatures(const Trial& trial, const Study& study, const FeatureOptions& options,
                   Workspace& ws, float* out) {
  const int64_t n = trial.pressure.rows();
  const int64_t cols = trial.pressure.cols();
  const std::vector<int> top = topChannels(trial, options.topChannels, ws);
  const int64_t used = int64_t(top.size());
  std::fill(out, out + paperFeatureCount(study, options), 0.0f);
  const float* p = trial.pressure.data();
  for (int64_t r = 0; r < used; ++r)
    timeDomainFeatures(p + top[r], n, cols, options, ws.scratch, out + 8 * r);
  // FFT pairs: (fsr1, fsr2), (fsr3, accx), (accy, accz) for the paper layout.
  struct Signal {
    const float* data;
    int64_t stride;
    float* out;
  };
  std::vector<Signal> signals;
  for (int64_t r = 0; r < used; ++r)
    signals.push_back({p + top[r], cols, out + 8 * r + 6});
  float* accOut = out + 8 * options.topChannels;
  if (useAccelerometer(study)) {
    const bool haveAccel = trial.accel.rows() == n && trial.accel.cols() == 3;
    for (int axis = 0; axis < 3; ++axis) {
      if (!haveAccel) continue;  // validateStudy rejects this; features stay 0
      const float* a = trial.accel.data() + axis;
      timeDomainFeatures(a, n, 3, options, ws.scratch, accOut + 8 * axis);
      signals.push_back({a, 3, accOut + 8 * axis + 6});
    }
  }
  for (size_t i = 0; i < signals.size(); i += 2) {
    const Signal& a = signals[i];
    const Signal* b = i + 1 < signals.size() ? &signals[i + 1] : nullptr;
    spectralPairFeatures(a.data, a.stride, b ? b->data : nullptr, b ? b->stride : 0, n,
                         trial.sampleRate, options, ws, a.out, b ? b->out : nullptr);
  }
  if (options.locationFeatures) {
    float* loc = accOut + (useAccelerometer(study) ? 24 : 0);
    for (int64_t r = 0; r < used; ++r) {
      const Eigen::Vector3f& pos = study.layout.pressure[size_t(top[r])].position;
      for (int d = 0; d < 3; ++d)
        loc[3 * r + d] = pos[d];
    }
    // Pressure centroid: channel positions weighted by mean pressure over the trial.
    float* centroid = loc + 3 * options.topChannels;
    double total = 0;
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    for (int64_t c = 0; c < cols; ++c) {
      const double w = std::max(0.0, ws.sums[c]);  // ws.sums holds channel means
      total += w;
      acc += w * study.layout.pressure[size_t(c)].position.cast<double>();
    }
    for (int d = 0; d < 3; ++d)
      centroid[d] = total > 0 ? float(acc[d] / total) : 0.0f;
  }
}

int totalFeatureCount(const Study& study, const FeatureOptions& options) {
  switch (options.set) {
    case FeatureSet::Paper:
      return paperFeatureCount(study, options);
#ifdef TA_HAVE_GRID_FEATURES
    case FeatureSet::Grid:
      return gridFeatureCount(study, options);
    case FeatureSet::PaperAndGrid:
      return paperFeatureCount(study, options) + gridFeatureCount(study, options);
#else
    default:
      throw std::runtime_error(
          "grid features are not available in this build (core/grid_features.hpp missing)");
#endif
  }
  return 0;
}

}  // namespace

std::array<float, 8> signalFeatures(const float* signal, int64_t length, int64_t stride,
                                    double sampleRate, const FeatureOptions& options) {
  std::array<float, 8> out{};
  Workspace ws;
  timeDomainFeatures(signal, length, stride, options, ws.scratch, out.data());
  spectralPairFeatures(signal, stride, nullptr, 0, length, sampleRate, options, ws, out.data() + 6,
                       nullptr);
  return out;
}

std::vector<std::string> featureNames(const Study& study, const FeatureOptions& options) {
  static const char* kinds[8] = {"mean", "median", "var",      "min",
                                 "max",  "tv",     "fft_peak", "fft_peak_hz"};
  std::vector<std::string> names;
  if (options.set == FeatureSet::Paper || options.set == FeatureSet::PaperAndGrid) {
    for (int r = 0; r < options.topChannels; ++r)
      for (const char* k : kinds)
        names.push_back("fsr" + std::to_string(r + 1) + "_" + k);
    if (useAccelerometer(study))
      for (const char* axis : {"accx", "accy", "accz"})
        for (const char* k : kinds)
          names.push_back(std::string(axis) + "_" + k);
    if (options.locationFeatures) {
      for (int r = 0; r < options.topChannels; ++r)
        for (const char* d : {"x", "y", "z"})
          names.push_back("fsr" + std::to_string(r + 1) + "_pos_" + d);
      for (const char* d : {"x", "y", "z"})
        names.push_back(std::string("centroid_") + d);
    }
  }
  if (options.set == FeatureSet::Grid || options.set == FeatureSet::PaperAndGrid) {
#ifdef TA_HAVE_GRID_FEATURES
    for (std::string& name : gridFeatureNames(study, options))
      names.push_back(std::move(name));
#else
    throw std::runtime_error(
        "grid features are not available in this build (core/grid_features.hpp missing)");
#endif
  }
  return names;
}

std::vector<int> topVarianceChannels(const Trial& trial, int count) {
  Workspace ws;
  return topChannels(trial, count, ws);
}

FeatureMatrix extractFeatures(const Study& study, const FeatureOptions& options) {
  if (options.topChannels < 0) throw std::invalid_argument("topChannels must be >= 0");
  const int p = totalFeatureCount(study, options);
  const int64_t n = int64_t(study.trials.size());
  FeatureMatrix x(n, p);
  if (n == 0) return x;
  ThreadPool pool(int(std::min<int64_t>(ThreadPool::resolveThreads(options.threads), n)));
  std::vector<Workspace> workspaces(size_t(pool.threadCount()));
  // Blocks of trials keep the per-item overhead small; each row depends only on its trial.
  const int64_t block = 16;
  pool.parallelFor((n + block - 1) / block, [&](int64_t item, int worker) {
    Workspace& ws = workspaces[size_t(worker)];
    for (int64_t i = item * block; i < std::min(n, (item + 1) * block); ++i) {
      const Trial& trial = study.trials[size_t(i)];
      float* row = x.row(i).data();
      int offset = 0;
      if (options.set == FeatureSet::Paper || options.set == FeatureSet::PaperAndGrid) {
        paperFeatures(trial, study, options, ws, row);
        offset = paperFeatureCount(study, options);
      }
#ifdef TA_HAVE_GRID_FEATURES
      if (options.set == FeatureSet::Grid || options.set == FeatureSet::PaperAndGrid)
        appendGridFeatures(trial, study, options, row + offset);
#else
      (void)offset;
#endif
    }
  });
  return x;
}

const char* featureSetName(FeatureSet set) {
  switch (set) {
    case FeatureSet::Paper:
      return "paper";
    case FeatureSet::Grid:
      return "grid";
    case FeatureSet::PaperAndGrid:
      return "paper+grid";
  }
  return "paper";
}

}  // namespace ta
