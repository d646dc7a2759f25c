// kissfft (Eigen's FFT) is instantiated in this file, so this file's code generation decides its
// speed: -O3 and limited-range complex multiplication (no NaN re-check and __mulsc3 call after
// each product; finite results are the same bits) cut the FFT's instructions by ~30%. Before
// every include, so that the std::complex and Eigen templates are compiled with it.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3", "cx-limited-range")
#endif

#include "core/features.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <numeric>
#include <shared_mutex>
#include <stdexcept>
#include <unordered_map>
#include <unsupported/Eigen/FFT>

#include "core/error.hpp"
#include "core/thread_pool.hpp"

// The pressure-grid features (docs/haart.md): used when both their header and their source exist
// (checking the .cpp too keeps the link working with the header alone).
#if __has_include("core/grid_features.hpp") && __has_include("core/grid_features.cpp")
#include "core/grid_features.hpp"
#define TA_HAVE_GRID_FEATURES 1
#endif

namespace ta {
namespace {

using Complex = std::complex<float>;

// Estimated cost of kissfft's direct transform of length n: its stages (factorize(): 4s first,
// then 2s, then 3, 5, 7, ...) times instructions per point of each stage, measured with callgrind
// on this file's build: radix 4: 28, 2: 49, 3: 33, 5: 35, and the generic O(p) butterfly for
// other primes ~23 p, counted as 30 p for its lower instruction rate.
double directCost(int64_t n) {
  double perPoint = 0;
  int64_t rest = n, p = 4;
  while (rest > 1) {
    while (rest % p) {
      p = p == 4 ? 2 : p == 2 ? 3 : p + 2;
      if (p * p > rest) p = rest;
    }
    rest /= p;
    perPoint += p == 4 ? 28 : p == 2 ? 49 : p == 3 ? 33 : p == 5 ? 35 : 30.0 * double(p);
  }
  return perPoint * double(n);
}

bool isSmooth235(int64_t n) {
  for (int64_t p : {2, 3, 5})
    while (n % p == 0)
      n /= p;
  return n == 1;
}

// Bluestein's FFT length: the smallest 2^a 3^b 5^c >= 2n - 1 (kissfft's fast radices).
int64_t bluesteinLength(int64_t n) {
  int64_t m = 2 * n - 1;
  while (!isSmooth235(m))
    ++m;
  return m;
}

// Direct transform or Bluestein, whichever the cost model says is cheaper: Bluestein is 2 FFTs
// of length m ~ 2n plus 3 pointwise passes, so it pays only for a prime factor above ~20 (or
// several above 7). Either is the exact DFT up to float rounding.
bool useBluestein(int64_t n) {
  if (n <= 2) return false;
  const int64_t m = bluesteinLength(n);
  return 2 * directCost(m) + 12.0 * double(m) + 10.0 * double(n) < directCost(n);
}

// The length-n DFT of arbitrary n via Bluestein's chirp-z algorithm on top of Eigen's FFT of a
// smooth length: 2 FFTs of length m >= 2n-1 per transform instead of kissfft's O(n p) for a
// large prime factor p (a 443-point transform: ~340 us with kissfft, ~10 us here).
struct BluesteinPlan {
  int64_t n = 0, m = 0;
  std::vector<Complex> chirp;      // w_k = exp(-i pi k^2 / n), k < n
  std::vector<Complex> filterFft;  // FFT of conj(w) arranged circularly, length m
};

// Process-wide cache of Bluestein plans (immutable once built): the threads of every pool share
// them, so a new pool does not rebuild chirps and filter FFTs for every length.
class BluesteinCache {
 public:
  std::shared_ptr<const BluesteinPlan> get(int64_t n, Eigen::FFT<float>& fft) {
    {
      std::shared_lock lock(mutex_);
      auto it = plans_.find(n);
      if (it != plans_.end()) return it->second;
    }
    std::shared_ptr<const BluesteinPlan> plan = build(n, fft);  // outside the lock
    std::unique_lock lock(mutex_);
    // Bound the memory for studies of very varied lengths; holders keep their shared_ptr.
    if (bytes_ > (size_t(64) << 20)) {
      plans_.clear();
      bytes_ = 0;
    }
    auto [it, inserted] = plans_.emplace(n, plan);
    if (inserted) bytes_ += sizeof(Complex) * size_t(plan->n + plan->m);
    return it->second;
  }

 private:
  static std::shared_ptr<const BluesteinPlan> build(int64_t n, Eigen::FFT<float>& fft) {
    auto plan = std::make_shared<BluesteinPlan>();
    plan->n = n;
    plan->m = bluesteinLength(n);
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
    plan->filterFft.resize(size_t(plan->m));
    fft.fwd(plan->filterFft.data(), filter.data(), plan->m);
    return plan;
  }

  std::shared_mutex mutex_;
  std::unordered_map<int64_t, std::shared_ptr<const BluesteinPlan>> plans_;
  size_t bytes_ = 0;
};

BluesteinCache& bluesteinCache() {
  static BluesteinCache cache;
  return cache;
}

// Per-thread transform state: one Eigen::FFT object (it caches twiddles per length) and the
// Bluestein plan last used (trials arrive sorted by length, so it is usually the one needed).
class Transformer {
 public:
  // Full complex DFT of in[0..n) into out[0..n).
  void dft(const Complex* in, int64_t n, Complex* out) {
    if (n <= 1) {  // kissfft does not handle length 1
      if (n == 1) out[0] = in[0];
      return;
    }
    if (n != decidedN_) {
      decidedN_ = n;
      bluestein_ = useBluestein(n);
    }
    if (!bluestein_) {
      fft_.fwd(out, in, n);
      return;
    }
    if (!plan_ || plan_->n != n) plan_ = bluesteinCache().get(n, fft_);
    const BluesteinPlan& plan = *plan_;
    a_.resize(size_t(plan.m));
    b_.resize(size_t(plan.m));
    for (int64_t k = 0; k < n; ++k)
      a_[k] = in[k] * plan.chirp[k];
    std::fill(a_.begin() + n, a_.end(), Complex(0, 0));
    fft_.fwd(b_.data(), a_.data(), plan.m);
    for (int64_t k = 0; k < plan.m; ++k)
      b_[k] *= plan.filterFft[k];
    fft_.inv(a_.data(), b_.data(), plan.m);  // Eigen scales inv by 1/m
    for (int64_t k = 0; k < n; ++k)
      out[k] = a_[k] * plan.chirp[k];
  }

 private:
  Eigen::FFT<float> fft_;
  int64_t decidedN_ = -1;  // the length last decided on, and the decision
  bool bluestein_ = false;
  std::shared_ptr<const BluesteinPlan> plan_;
  std::vector<Complex> a_, b_;
};

// One transformer per thread, kept across calls: Eigen's FFT caches twiddles per length.
Transformer& threadTransformer() {
  thread_local Transformer transformer;
  return transformer;
}

// GCC/clang vector extensions: SSE2 on x86-64, NEON on ARM, scalar code elsewhere.
#if defined(__GNUC__)
#define TA_VECTOR_EXTENSIONS 1
typedef float Float4 __attribute__((vector_size(16)));
typedef int32_t Int4 __attribute__((vector_size(16)));
#endif

// Scratch reused across the trials of one worker (no allocation per trial once warm).
struct Workspace {
  std::vector<float> scratch;    // one signal, contiguous (median fallback)
  std::vector<float> signals;    // the trial's chosen signals, interleaved: [t * S + j]
  std::vector<uint32_t> counts;  // median histogram
  std::vector<Complex> in, out;  // FFT input/output
  std::vector<double> power;     // squared magnitudes of one spectrum (peak prefilter)
  std::vector<double> sums, sumSquares;
  std::vector<int64_t> isums, isquares;
  std::vector<int> order;
  std::vector<uint32_t> keys;  // radix-select candidates
};

// ---------------------------------------------------------------------------------------------
// Time-domain features.

// Sum, min, max and total variation of W signals interleaved with `stride`, each accumulated in
// time order exactly as a lone signal would be (bit-identical); the W chains overlap.
template <int W>
void momentsKernel(const float* x, int64_t length, int64_t stride, double* sum, float* lo,
                   float* hi, double* tv) {
  double s[W], v[W];
  float mn[W], mx[W], prev[W];
  for (int j = 0; j < W; ++j) {
    prev[j] = mn[j] = mx[j] = x[j];
    s[j] = 0.0;  // 0 + x[0], not x[0]: a lone -0.0 sums to +0.0 as it always did
    s[j] += x[j];
    v[j] = 0;
  }
  for (int64_t t = 1; t < length; ++t) {
    const float* row = x + t * stride;
    for (int j = 0; j < W; ++j) {
      const float value = row[j];
      s[j] += value;
      mn[j] = std::min(mn[j], value);
      mx[j] = std::max(mx[j], value);
      v[j] += std::abs(double(value) - double(prev[j]));
      prev[j] = value;
    }
  }
  for (int j = 0; j < W; ++j) {
    sum[j] = s[j];
    lo[j] = mn[j];
    hi[j] = mx[j];
    tv[j] = v[j];
  }
}

template <int W>
void squaresKernel(const float* x, int64_t length, int64_t stride, const double* mean,
                   double* out) {
  double ss[W] = {};
  for (int64_t t = 0; t < length; ++t) {
    const float* row = x + t * stride;
    for (int j = 0; j < W; ++j) {
      const double d = double(row[j]) - mean[j];
      ss[j] += d * d;
    }
  }
  for (int j = 0; j < W; ++j)
    out[j] = ss[j];
}

// Median of an integer-valued signal by counting (no data-dependent branches, unlike
// nth_element): the values must be integers spanning fewer than 4096 steps. Returns false (and
// leaves `median` alone) when they are not; -0.0 also falls back so that its sign is kept.
bool countingMedian(const float* x, int64_t length, int64_t stride, float lo, float hi,
                    std::vector<uint32_t>& counts, double& median) {
  if (!(hi - lo < 4096.0f) || lo != std::trunc(lo) || std::abs(lo) > 16777216.0f) return false;
  const int base = int(lo);
  const int range = int(hi) - base + 1;
  counts.assign(size_t(range), 0u);
  uint32_t* c = counts.data();
  for (int64_t t = 0; t < length; ++t) {
    const float v = x[t * stride];
    if (!(v >= lo && v <= hi)) return false;  // NaN (min/max skip it)
    const int i = int(v);
    if (float(i) != v || (v == 0.0f && std::signbit(v))) return false;
    ++c[i - base];
  }
  const int64_t mid = length / 2;
  const int64_t target = length % 2 == 0 ? mid - 1 : mid;  // rank of the (lower) middle value
  int64_t below = 0;
  int k = 0;
  while (below + c[k] <= target)
    below += c[k++];
  const float lower = float(base + k);
  if (length % 2 == 1) {
    median = lower;
    return true;
  }
  float upper = lower;
  if (below + c[k] <= mid) {  // rank mid is the next occupied bin
    ++k;
    while (c[k] == 0)
      ++k;
    upper = float(base + k);
  }
  median = 0.5 * (double(lower) + double(upper));
  return true;
}

// Order-preserving map of a float's bits to an unsigned key (negative values reversed).
inline uint32_t sortKey(float v) {
  const uint32_t bits = std::bit_cast<uint32_t>(v);
  return bits ^ (uint32_t(int32_t(bits) >> 31) | 0x80000000u);
}

inline float fromSortKey(uint32_t key) {
  return std::bit_cast<float>(key & 0x80000000u ? key ^ 0x80000000u : ~key);
}

// Median of any float signal by radix selection on the keys (8 bits at a time, keeping only the
// bucket that holds the wanted rank): a few branch-free passes instead of nth_element's
// mispredicted partitions. Falls back (returns false) for NaN, which nth_element orders
// arbitrarily, and when a chosen middle value is a zero while both -0.0 and +0.0 occur (which of
// them nth_element returns is unspecified, and the sign shows in the feature).
bool radixMedian(const float* x, int64_t length, int64_t stride, Workspace& ws, double& median) {
  constexpr uint32_t kNegZero = 0x7fffffffu, kPosZero = 0x80000000u;
  ws.keys.resize(size_t(length));
  uint32_t* keys = ws.keys.data();
  uint32_t hist[256] = {};
  bool nan = false, negZero = false, posZero = false;
  for (int64_t t = 0; t < length; ++t) {
    const float v = x[t * stride];
    const uint32_t key = sortKey(v);
    nan |= v != v;
    negZero |= key == kNegZero;
    posZero |= key == kPosZero;
    keys[t] = key;
    ++hist[key >> 24];
  }
  if (nan) return false;
  const int64_t mid = length / 2;
  int64_t rank = mid, count = length;
  uint32_t key = 0;
  for (int shift = 24;; shift -= 8) {
    if (shift < 24) {
      std::fill(hist, hist + 256, 0u);
      for (int64_t i = 0; i < count; ++i)
        ++hist[(keys[i] >> shift) & 255u];
    }
    uint32_t bucket = 0;
    while (rank >= int64_t(hist[bucket]))
      rank -= hist[bucket++];
    // Keep the chosen bucket's keys (in place: the write index never passes the read index).
    int64_t kept = 0;
    for (int64_t i = 0; i < count; ++i) {
      keys[kept] = keys[i];
      kept += ((keys[i] >> shift) & 255u) == bucket;
    }
    count = kept;
    if (count == 1 || shift == 0) {
      key = keys[0];  // every kept key is equal once all 32 bits are fixed
      break;
    }
  }
  uint32_t lowerKey = key;
  if (length % 2 == 0) {
    // Rank mid - 1: the same value when it repeats below, else the largest key under it.
    int64_t less = 0;
    uint32_t largestBelow = 0;
    for (int64_t t = 0; t < length; ++t) {
      const uint32_t k = sortKey(x[t * stride]);
      const bool below = k < key;
      less += below;
      largestBelow = below && k > largestBelow ? k : largestBelow;
    }
    if (less == mid) lowerKey = largestBelow;
  }
  const auto isZero = [](uint32_t k) { return k == kNegZero || k == kPosZero; };
  if (negZero && posZero && (isZero(key) || isZero(lowerKey))) return false;
  const double upper = fromSortKey(key);
  median = length % 2 == 0 ? 0.5 * (double(fromSortKey(lowerKey)) + upper) : upper;
  return true;
}

double selectMedian(const float* x, int64_t length, int64_t stride, float lo, float hi,
                    Workspace& ws) {
  double median = 0;
  if (countingMedian(x, length, stride, lo, hi, ws.counts, median)) return median;
  if (radixMedian(x, length, stride, ws, median)) return median;
  // The middle value, or the mean of the two middle values for even lengths.
  ws.scratch.resize(size_t(length));
  for (int64_t t = 0; t < length; ++t)
    ws.scratch[t] = x[t * stride];
  const int64_t mid = length / 2;
  std::nth_element(ws.scratch.begin(), ws.scratch.begin() + mid, ws.scratch.end());
  median = ws.scratch[mid];
  if (length % 2 == 0) {
    const float below = *std::max_element(ws.scratch.begin(), ws.scratch.begin() + mid);
    median = 0.5 * (double(below) + median);
  }
  return median;
}

// The 8 features except the FFT pair for `count` signals interleaved with `stride` (signal j
// at x[t * stride + j]); out[j] receives 6 values. Same arithmetic, in the same order, as one
// signal at a time.
void timeDomainFeatures(const float* x, int64_t length, int64_t stride, int count,
                        const FeatureOptions& options, Workspace& ws, float* const* out) {
  if (length <= 0) {
    for (int j = 0; j < count; ++j)
      std::fill(out[j], out[j] + 6, 0.0f);
    return;
  }
  constexpr int kMaxWidth = 8;
  for (int first = 0; first < count; first += kMaxWidth) {
    const int width = std::min(kMaxWidth, count - first);
    const float* base = x + first;
    double sum[kMaxWidth], tv[kMaxWidth], mean[kMaxWidth], ss[kMaxWidth];
    float lo[kMaxWidth], hi[kMaxWidth];
    switch (width) {
#define TA_WIDTH(W)                                          \
  case W:                                                    \
    momentsKernel<W>(base, length, stride, sum, lo, hi, tv); \
    for (int j = 0; j < W; ++j)                              \
      mean[j] = sum[j] / double(length);                     \
    squaresKernel<W>(base, length, stride, mean, ss);        \
    break;
      TA_WIDTH(1)
      TA_WIDTH(2)
      TA_WIDTH(3)
      TA_WIDTH(4)
      TA_WIDTH(5)
      TA_WIDTH(6)
      TA_WIDTH(7)
      TA_WIDTH(8)
#undef TA_WIDTH
    }
    const int64_t divisor =
        options.varianceDivisor == VarianceDivisor::SampleMinusOne ? length - 1 : length;
    for (int j = 0; j < width; ++j) {
      const double variance = divisor > 0 ? ss[j] / double(divisor) : 0.0;
      const double median = selectMedian(base + j, length, stride, lo[j], hi[j], ws);
      float* o = out[first + j];
      o[0] = float(mean[j]);
      o[1] = float(median);
      o[2] = float(variance);
      o[3] = lo[j];
      o[4] = hi[j];
      o[5] = float(tv[j]);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Spectral features.

// Peak magnitude and its frequency over the one-sided spectrum, bins k = first..n/2 with
// bin k = (re[k], im[k]) given by `bin`. Ties: lowest k. The magnitude is std::abs (hypotf),
// evaluated only on the bins whose squared magnitude is within 1e-4 of the
// largest: every bin that could hold the largest hypotf (1 ulp ~ 1.2e-7) is among them.
template <typename Bin>
void spectralPeak(int64_t n, double sampleRate, const FeatureOptions& options, Workspace& ws,
                  Bin bin, float* out) {
  const int64_t first = options.excludeDcBin ? 1 : 0;
  const int64_t last = n / 2;
  if (first > last) {  // T = 1 with the DC bin excluded: no bins at all
    out[0] = 0;
    out[1] = 0;
    return;
  }
  ws.power.resize(size_t(last + 1));
  double* power = ws.power.data();  // double: no overflow or underflow for float inputs
  double top = -1;
  for (int64_t k = first; k <= last; ++k) {
    const Complex z = bin(k);
    power[k] = double(z.real()) * z.real() + double(z.imag()) * z.imag();
    top = std::max(top, power[k]);
  }
  const double threshold = top * (1.0 - 1e-4);
  float best = -1;
  int64_t bestK = 0;
  for (int64_t k = first; k <= last; ++k) {
    if (!(power[k] >= threshold) && top >= 0) continue;  // NaN powers: check every bin
    const float mag = std::abs(bin(k));
    if (mag > best) {
      best = mag;
      bestK = k;
    }
  }
  if (best < 0) {  // every magnitude NaN
    out[0] = 0;
    out[1] = 0;
    return;
  }
  out[0] = best;
  out[1] = float(double(bestK) * sampleRate / double(n));
}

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
  ws.out.resize(size_t(n));
  for (int64_t t = 0; t < n; ++t)
    ws.in[t] = Complex(a[t * aStride], b ? b[t * bStride] : 0.0f);
  threadTransformer().dft(ws.in.data(), n, ws.out.data());
  const Complex* z = ws.out.data();
  if (!b) {
    spectralPeak(
        n, sampleRate, options, ws, [z](int64_t k) { return z[k]; }, outA);
    return;
  }
  // The same float operations as forming 0.5f * (z + zc) and Complex(0, -0.5f) * (z - zc): the
  // latter is (0.5 d.imag, -0.5 d.real) up to the sign of zero, which |.| ignores.
  spectralPeak(
      n, sampleRate, options, ws,
      [z, n](int64_t k) {
        const Complex zk = z[k], zc = std::conj(z[k == 0 ? 0 : n - k]);
        return Complex(0.5f * (zk.real() + zc.real()), 0.5f * (zk.imag() + zc.imag()));
      },
      outA);
  spectralPeak(
      n, sampleRate, options, ws,
      [z, n](int64_t k) {
        const Complex zk = z[k], zc = std::conj(z[k == 0 ? 0 : n - k]);
        return Complex(0.5f * (zk.imag() - zc.imag()), -0.5f * (zk.real() - zc.real()));
      },
      outB);
}

// ---------------------------------------------------------------------------------------------
// Channel variances.

// Exact sums of d and d^2, d = v - (first value of the channel), when every reading is an
// integer in [0, 4095] (10- and 12-bit ADCs): d^2 < 2^24 is exact in float and the sums are
// exact in int32 over blocks of 128 rows, so the results equal the double sums bit for bit.
// Rows are read in memory order (the prefetcher streams the trial in), L channels per vector.
// Returns false (sums undefined) when a reading is not such an integer.
#ifdef TA_VECTOR_EXTENSIONS
constexpr int64_t kMaxLaneGroups = 64;  // wider layouts take the 4-lane path or the scalar one

template <typename F, typename I, int L>
__attribute__((always_inline)) inline bool integerChannelSumsLanes(const float* data, int64_t rows,
                                                                   int64_t cols, int64_t* sums,
                                                                   int64_t* squares) {
  constexpr int64_t kBlock = 128;  // 128 * 4095^2 < 2^31
  const int64_t groups = cols / L;
  F firstF[kMaxLaneGroups];
  I firstI[kMaxLaneGroups], s[kMaxLaneGroups], q[kMaxLaneGroups];
  F zero, top;
  for (int j = 0; j < L; ++j) {
    zero[j] = 0;
    top[j] = 4095;
  }
  for (int64_t g = 0; g < groups; ++g) {
    std::memcpy(&firstF[g], data + L * g, sizeof(F));
    const I inRange = (firstF[g] >= zero) & (firstF[g] <= top);
    firstI[g] = __builtin_convertvector((F)((I)firstF[g] & inRange), I);
  }
  for (int64_t r0 = 0; r0 < rows; r0 += kBlock) {
    const int64_t r1 = std::min(rows, r0 + kBlock);
    I bad = zero < zero;  // all false
    for (int64_t g = 0; g < groups; ++g)
      s[g] = q[g] = bad;
    bool badTail = false;
    for (int64_t r = r0; r < r1; ++r) {
      const float* row = data + r * cols;
      for (int64_t g = 0; g < groups; ++g) {
        F v;
        std::memcpy(&v, row + L * g, sizeof v);
        const I inRange = (v >= zero) & (v <= top);
        const F clamped = (F)((I)v & inRange);  // out of range -> 0: a safe conversion
        const I i = __builtin_convertvector(clamped, I);
        bad |= ~inRange | (__builtin_convertvector(i, F) != v);
        s[g] += i - firstI[g];
        const F d = v - firstF[g];
        q[g] += __builtin_convertvector(d * d, I);
      }
      for (int64_t c = L * groups; c < cols; ++c) {
        const float v = row[c];
        if (!(v >= 0.0f && v <= 4095.0f) || float(int(v)) != v) {
          badTail = true;
          break;
        }
        const int64_t d = int64_t(v) - int64_t(data[c]);
        sums[c] += d;
        squares[c] += d * d;
      }
    }
    int anyBad = 0;
    for (int j = 0; j < L; ++j)
      anyBad |= bad[j];
    if (badTail || anyBad) return false;
    for (int64_t g = 0; g < groups; ++g)
      for (int j = 0; j < L; ++j) {
        sums[L * g + j] += s[g][j];
        squares[L * g + j] += q[g][j];
      }
  }
  return true;
}

bool integerChannelSums4(const float* data, int64_t rows, int64_t cols, int64_t* sums,
                         int64_t* squares) {
  return integerChannelSumsLanes<Float4, Int4, 4>(data, rows, cols, sums, squares);
}

#if defined(__x86_64__)
#define TA_HAVE_AVX2_PATH 1
typedef float Float8 __attribute__((vector_size(32)));
typedef int32_t Int8 __attribute__((vector_size(32)));
// The same integer sums 8 lanes wide where the CPU has AVX2 (chosen at run time; exact either
// way, so the results do not depend on the machine).
__attribute__((target("avx2"))) bool integerChannelSums8(const float* data, int64_t rows,
                                                         int64_t cols, int64_t* sums,
                                                         int64_t* squares) {
  return integerChannelSumsLanes<Float8, Int8, 8>(data, rows, cols, sums, squares);
}
#endif
#endif

bool integerChannelSums(const float* data, int64_t rows, int64_t cols, int64_t* sums,
                        int64_t* squares) {
  std::fill(sums, sums + cols, 0);
  std::fill(squares, squares + cols, 0);
#ifdef TA_VECTOR_EXTENSIONS
#ifdef TA_HAVE_AVX2_PATH
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2 && cols / 8 <= kMaxLaneGroups)
    return integerChannelSums8(data, rows, cols, sums, squares);
#endif
  if (cols / 4 <= kMaxLaneGroups) return integerChannelSums4(data, rows, cols, sums, squares);
#endif
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < cols; ++c) {
      const float v = data[r * cols + c];
      if (!(v >= 0.0f && v <= 4095.0f) || float(int(v)) != v) return false;
      const int64_t d = int64_t(v) - int64_t(data[c]);
      sums[c] += d;
      squares[c] += d * d;
    }
  return true;
}

// Variance of every channel and the `count` largest in decreasing order, ties to the lower index.
// Double sums of d and d^2, d = v - (first value of the channel), over the row-major samples
// (contiguous per time step): the shift makes a constant channel exactly 0 (so constant
// channels tie and fall back to the lower index) and keeps the cancellation error tiny. Integer
// readings take an exact integer path with the same results. Fewer channels than `count`: the
// list is shorter. Leaves the channel means in ws.sums.
const std::vector<int>& topChannels(const Trial& trial, int count, Workspace& ws) {
  const int64_t rows = trial.pressure.rows();
  const int64_t cols = trial.pressure.cols();
  ws.sums.assign(size_t(cols), 0.0);
  ws.sumSquares.assign(size_t(cols), 0.0);
  ws.isums.resize(size_t(cols));
  ws.isquares.resize(size_t(cols));
  const float* data = trial.pressure.data();
  double* sums = ws.sums.data();
  double* squares = ws.sumSquares.data();
  if (rows > 0 && integerChannelSums(data, rows, cols, ws.isums.data(), ws.isquares.data())) {
    for (int64_t c = 0; c < cols; ++c) {
      sums[c] = double(ws.isums[c]);
      squares[c] = double(ws.isquares[c]);
    }
  } else {
    for (int64_t t = 0; t < rows; ++t) {
      const float* row = data + t * cols;
      for (int64_t c = 0; c < cols; ++c) {
        const double d = double(row[c]) - double(data[c]);
        sums[c] += d;
        squares[c] += d * d;
      }
    }
  }
  const double inv = 1.0 / double(std::max<int64_t>(rows, 1));
  for (int64_t c = 0; c < cols; ++c) {
    const double shiftedMean = sums[c] * inv;
    squares[c] = std::max(0.0, squares[c] - shiftedMean * sums[c]);
    sums[c] = rows > 0 ? shiftedMean + double(data[c]) : 0.0;  // now the channel mean
  }
  ws.order.resize(static_cast<size_t>(cols));
  std::iota(ws.order.begin(), ws.order.end(), 0);
  const int k = int(std::min<int64_t>(count, cols));
  // The divisor is the same for every channel, so comparing sums of squares is enough.
  std::partial_sort(ws.order.begin(), ws.order.begin() + k, ws.order.end(), [&](int x, int y) {
    if (squares[x] != squares[y]) return squares[x] > squares[y];
    return x < y;
  });
  ws.order.resize(size_t(k));
  return ws.order;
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
  const std::vector<int>& top = topChannels(trial, options.topChannels, ws);
  const int used = int(top.size());
  std::fill(out, out + paperFeatureCount(study, options), 0.0f);
  float* accOut = out + 8 * options.topChannels;
  // validateStudy rejects a mismatched accelerometer; its features then stay 0.
  const bool accel = useAccelerometer(study) && trial.accel.rows() == n && trial.accel.cols() == 3;
  // The chosen signals, gathered once into one interleaved block while the trial is in cache:
  // the top channels by rank, then accel x, y, z.
  const int count = used + (accel ? 3 : 0);
  std::vector<float*> outs;
  outs.reserve(size_t(count));
  for (int r = 0; r < used; ++r)
    outs.push_back(out + 8 * r);
  if (accel)
    for (int axis = 0; axis < 3; ++axis)
      outs.push_back(accOut + 8 * axis);
  if (count > 0 && n > 0) {
    ws.signals.resize(size_t(n * count));
    float* g = ws.signals.data();
    const float* p = trial.pressure.data();
    const float* acc = accel ? trial.accel.data() : nullptr;
    for (int64_t t = 0; t < n; ++t) {
      float* row = g + t * count;
      for (int r = 0; r < used; ++r)
        row[r] = p[t * cols + top[size_t(r)]];
      if (accel)
        for (int axis = 0; axis < 3; ++axis)
          row[used + axis] = acc[t * 3 + axis];
    }
    timeDomainFeatures(g, n, count, count, options, ws, outs.data());
    // FFT pairs: (fsr1, fsr2), (fsr3, accx), (accy, accz) for the paper layout.
    for (int i = 0; i < count; i += 2) {
      const bool pair = i + 1 < count;
      spectralPairFeatures(g + i, count, pair ? g + i + 1 : nullptr, count, n, trial.sampleRate,
                           options, ws, outs[size_t(i)] + 6,
                           pair ? outs[size_t(i) + 1] + 6 : nullptr);
    }
  }
  if (options.locationFeatures) {
    float* loc = accOut + (useAccelerometer(study) ? 24 : 0);
    for (int r = 0; r < used; ++r) {
      const Eigen::Vector3f& pos = study.layout.pressure[size_t(top[size_t(r)])].position;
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
  float* outs[1] = {out.data()};
  timeDomainFeatures(signal, length, stride, 1, options, ws, outs);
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

namespace {

// A feature that overflowed float32 (samples beyond kMaxSampleMagnitude, which loaders refuse,
// in a study built some other way) is named with its trial rather than passed on.
void requireFiniteFeatures(const Study& study, const FeatureOptions& options,
                           const FeatureMatrix& x) {
  if (x.allFinite()) return;
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    for (Eigen::Index k = 0; k < x.cols(); ++k)
      if (!std::isfinite(x(i, k))) {
        char bound[32];
        std::snprintf(bound, sizeof bound, "%g", double(kMaxSampleMagnitude));
        throw InputError(study.name + ", trial '" + study.trials[size_t(i)].id + "'",
                         "feature '" + featureNames(study, options)[size_t(k)] + "' is " +
                             (std::isnan(x(i, k)) ? "NaN" : "infinite") +
                             "; expected samples within +-" + bound +
                             ", where every feature is finite");
      }
}

}  // namespace

FeatureMatrix extractFeatures(const Study& study, const FeatureOptions& options) {
  if (options.topChannels < 0) throw std::invalid_argument("topChannels must be >= 0");
  const int p = totalFeatureCount(study, options);
  const int64_t n = int64_t(study.trials.size());
  FeatureMatrix x(n, p);
  if (n == 0) return x;
  // Longest trials first: the threads end together (a long trial costs several short ones),
  // and trials of one length follow each other, so their FFT plans stay in cache.
  std::vector<int64_t> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) {
    return study.trials[size_t(a)].samples() > study.trials[size_t(b)].samples();
  });
  ThreadPool pool(int(std::min<int64_t>(ThreadPool::resolveThreads(options.threads), n)));
  std::vector<Workspace> workspaces(size_t(pool.threadCount()));
  // Blocks of trials keep the per-item overhead small; each row depends only on its trial.
  const int64_t block = 8;
  pool.parallelFor((n + block - 1) / block, [&](int64_t item, int worker) {
    Workspace& ws = workspaces[size_t(worker)];
    for (int64_t j = item * block; j < std::min(n, (item + 1) * block); ++j) {
      const int64_t i = order[size_t(j)];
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
  requireFiniteFeatures(study, options, x);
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
