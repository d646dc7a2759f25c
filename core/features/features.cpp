// The interleaved time-domain kernels were tuned under -O3 (vectorised chains across signals).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3")
#endif

#include "core/features/features.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "core/error.hpp"
#include "core/features/median.hpp"
#include "core/features/spectrum.hpp"
#include "core/isa.hpp"
#include "core/thread_pool.hpp"

// The pressure-grid features (docs/haart.md): used when both their header and their source exist
// (checking the .cpp too keeps the link working with the header alone).
#if __has_include("core/features/grid_features.hpp") && \
                  __has_include("core/features/grid_features.cpp")
#include "core/features/grid_features.hpp"
#define TA_HAVE_GRID_FEATURES 1
#endif

namespace ta {
namespace {

__extension__ typedef __int128 Int128;  // exact variance scores of integer channels

// GCC/clang vector extensions: SSE2 on x86-64, NEON on ARM, scalar code elsewhere.
#if defined(__GNUC__)
#define TA_VECTOR_EXTENSIONS 1
typedef float Float4 __attribute__((vector_size(16)));
typedef int32_t Int4 __attribute__((vector_size(16)));
#endif

// Scratch reused across the trials of one worker (no allocation per trial once warm).
struct FeatureWorkspace {
  MedianScratch median;                      // the signals' medians
  std::vector<float> signals;                // the trial's chosen signals, interleaved: [t * S + j]
  std::vector<CentredSignal> centred;        // the signals minus their means (transform inputs)
  std::vector<int> paired;                   // the signals that take the float32 transforms
  std::vector<std::complex<float>> spectra;  // float32 spectra of one transform
  std::vector<double> approx;                // their squared magnitudes
  std::vector<std::complex<double>> exact;   // a spectrum in double
  std::vector<int64_t> candidates;           // bins whose exact value decides the peak
  std::vector<double> power;                 // their exact squared magnitudes
  std::vector<double> signalSums;            // sum of each chosen signal (its mean and DC bin)
  std::vector<double> signalSquares;         // its sum of squared deviations (variance, flatness)
  std::vector<double> sums, sumSquares;
  std::vector<int64_t> isums, isquares;
  std::vector<Int128> iscores;
  std::vector<int> order;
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

// The 8 features except the FFT pair for `count` signals interleaved with `stride` (signal j
// at x[t * stride + j]); out[j] receives 6 values, sums[j] the signal's sum and squares[j] its
// sum of squared deviations from the mean. Same arithmetic, in the same order, as one signal at
// a time.
void timeDomainFeatures(const float* x, int64_t length, int64_t stride, int count,
                        const FeatureOptions& options, FeatureWorkspace& ws, float* const* out,
                        double* sums, double* squares) {
  if (length <= 0) {
    for (int j = 0; j < count; ++j) {
      std::fill(out[j], out[j] + 6, 0.0f);
      sums[j] = squares[j] = 0;
    }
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
      const double median = signalMedian(base + j, length, stride, lo[j], hi[j], ws.median);
      float* o = out[first + j];
      sums[first + j] = sum[j];
      squares[first + j] = ss[j];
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

// Spectral magnitudes within this fraction of the largest are one tie (docs/method.md#features:
// ties go to the lowest k): far below float32 resolution (6e-8), far above the rounding of the
// double-precision values (~1e-16 log T relative to the signal), so exact ties are decided as ties.
constexpr double kTieTolerance = 1e-10;
// The float32 spectrum locates the peak: the candidate bins are those whose power is within this
// fraction of its largest (magnitude within 5e-5, where a float32 transform of a signal rounded
// to its own size errs by ~1e-7 log T). A lone candidate is the peak, its float32 magnitude
// within ~1e-6 of the exact one; between several (a tie or a near-tie) their exact values
// decide. More candidates than kMaxCandidates (a nearly uniform spectrum, such as an
// impulse's): the whole spectrum in double.
constexpr double kCandidateMargin = 1e-4;
constexpr int64_t kMaxCandidates = 16;

// Features 7 and 8 from exact squared magnitudes power[k] of the bins `bins` (increasing k): the
// largest, and the lowest bin within the tie tolerance of it.
void spectralPeak(const double* power, const int64_t* bins, int64_t count, int64_t n,
                  double sampleRate, float* out) {
  double peak = -1;
  for (int64_t i = 0; i < count; ++i)
    peak = std::max(peak, power[i]);  // NaN powers are skipped
  if (peak < 0) return;               // every power NaN: out stays 0
  int64_t i = 0;
  while (!(power[i] >= peak * (1.0 - 2 * kTieTolerance)))  // |X|^2 within 2 kTieTolerance
    ++i;
  out[0] = float(std::sqrt(peak));
  out[1] = float(double(bins[i]) * sampleRate / double(n));
}

// Features 7 and 8 of one signal whose float32 power spectrum is `approx` (bins k >= 1; bin 0
// is the exact sum^2): the candidate bins from it, then the peak among them (see
// kCandidateMargin).
void exactPeak(const CentredSignal& x, int64_t n, double sum, const double* approx, int64_t first,
               double sampleRate, FeatureWorkspace& ws, float* out) {
  const int64_t last = n / 2;
  double top = first == 0 ? sum * sum : 0;
  for (int64_t k = 1; k <= last; ++k)
    top = std::max(top, approx[k]);
  const double threshold = top * (1.0 - kCandidateMargin);
  ws.candidates.clear();
  for (int64_t k = first; k <= last && int64_t(ws.candidates.size()) <= kMaxCandidates; ++k)
    if ((k == 0 ? sum * sum : approx[k]) >= threshold) ws.candidates.push_back(k);
  RealSpectrum& spectrum = threadRealSpectrum();
  // Every bin in double: too many candidates, or float32 overflowed (readings beyond ~1e35).
  if (int64_t(ws.candidates.size()) > kMaxCandidates || !std::isfinite(top)) {
    ws.exact.resize(size_t(last + 1));
    spectrum.compute(x, n, ws.exact.data());
    ws.candidates.resize(size_t(last - first + 1));
    std::iota(ws.candidates.begin(), ws.candidates.end(), first);
    ws.power.resize(ws.candidates.size());
    for (size_t i = 0; i < ws.candidates.size(); ++i)
      ws.power[i] = ws.candidates[i] == 0 ? sum * sum : std::norm(ws.exact[ws.candidates[i]]);
  } else if (ws.candidates.size() == 1) {
    ws.power.assign(1, ws.candidates[0] == 0 ? sum * sum : approx[ws.candidates[0]]);
  } else {
    ws.power.resize(ws.candidates.size());
    for (size_t i = 0; i < ws.candidates.size(); ++i)
      ws.power[i] =
          ws.candidates[i] == 0 ? sum * sum : std::norm(spectrum.bin(x, n, ws.candidates[i]));
  }
  spectralPeak(ws.power.data(), ws.candidates.data(), int64_t(ws.candidates.size()), n, sampleRate,
               out);
}

// FFT peak and its frequency (features 7 and 8) of `count` signals of `n` samples interleaved
// with `stride` (signal j at x[t * stride + j], its sum sums[j] and sum of squared deviations
// squares[j]); out[j] receives 2 values. Bins k >= 1 are those of the mean-removed signal: a
// constant signal's are exactly 0 (no transform; peak 0 at the lowest bin) and a large DC level
// adds no rounding to them. The others go through float32 transforms by twos
// (RealSpectrum::computePair, each rounded to its own size) that locate the peak, whose value
// and bin are then decided on exact (double) bins; a NaN signal takes the double transform
// alone. The DC bin, when included, is |sum| itself.
void spectralFeatures(const float* x, int64_t stride, int count, int64_t n, const double* sums,
                      const double* squares, double sampleRate, const FeatureOptions& options,
                      FeatureWorkspace& ws, float* const* out) {
  const int64_t first = options.excludeDcBin ? 1 : 0;
  const int64_t bins = n / 2 + 1;
  for (int j = 0; j < count; ++j)
    out[j][0] = out[j][1] = 0;
  if (n <= 0 || first >= bins) return;  // no bins at all (T = 1 with the DC bin excluded)
  ws.centred.resize(size_t(count));
  ws.paired.clear();
  for (int j = 0; j < count; ++j) {
    const CentredSignal c{x + j, stride, sums[j] / double(n), squares[j]};
    ws.centred[size_t(j)] = c;
    if (std::isfinite(squares[j]) && squares[j] > 0) {
      ws.paired.push_back(j);
      continue;
    }
    // Flat (every reading equals the mean: every bin k >= 1 exactly 0) or not finite.
    ws.exact.resize(size_t(bins));
    std::fill(ws.exact.begin(), ws.exact.end(), std::complex<double>(0, 0));
    if (!std::isfinite(squares[j])) threadRealSpectrum().compute(c, n, ws.exact.data());
    ws.candidates.resize(size_t(bins - first));
    std::iota(ws.candidates.begin(), ws.candidates.end(), first);
    ws.power.resize(ws.candidates.size());
    for (size_t i = 0; i < ws.candidates.size(); ++i)
      ws.power[i] =
          ws.candidates[i] == 0 ? sums[j] * sums[j] : std::norm(ws.exact[ws.candidates[i]]);
    spectralPeak(ws.power.data(), ws.candidates.data(), int64_t(ws.candidates.size()), n,
                 sampleRate, out[j]);
  }
  ws.approx.resize(size_t(2 * bins));
  ws.spectra.resize(size_t(2 * bins));
  std::complex<float>* spectrumA = ws.spectra.data();
  std::complex<float>* spectrumB = spectrumA + bins;
  double* approxA = ws.approx.data();
  double* approxB = approxA + bins;
  RealSpectrum& spectrum = threadRealSpectrum();
  for (size_t i = 0; i < ws.paired.size(); i += 2) {
    const int a = ws.paired[i];
    const bool pair = i + 1 < ws.paired.size();
    const int b = pair ? ws.paired[i + 1] : -1;
    if (pair)
      spectrum.computePair(ws.centred[size_t(a)], ws.centred[size_t(b)], n, spectrumA, spectrumB);
    else
      spectrum.compute(ws.centred[size_t(a)], n, spectrumA);
    const auto powerOf = [](std::complex<float> z) {
      return double(z.real()) * z.real() + double(z.imag()) * z.imag();
    };
    for (int64_t k = 1; k < bins; ++k) {
      approxA[k] = powerOf(spectrumA[k]);
      if (pair) approxB[k] = powerOf(spectrumB[k]);
    }
    exactPeak(ws.centred[size_t(a)], n, sums[a], approxA, first, sampleRate, ws, out[a]);
    if (pair) exactPeak(ws.centred[size_t(b)], n, sums[b], approxB, first, sampleRate, ws, out[b]);
  }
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
  static const bool avx2 = isaLevel() >= Isa::Avx2;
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
// Sums of d and d^2, d = v - (first value of the channel), over the row-major samples (contiguous
// per time step). Integer readings take an exact integer path and are ranked by
// T sum d^2 - (sum d)^2 = T^2 x population variance, exact in 128 bits: equal variances tie
// exactly (identical channels, a channel and its time reversal). Other readings use double sums,
// where the shift makes a constant channel exactly 0 and keeps the cancellation error tiny.
// Fewer channels than `count`: the list is shorter. Leaves the channel means in ws.sums.
const std::vector<int>& topChannels(const Trial& trial, int count, FeatureWorkspace& ws) {
  const int64_t rows = trial.pressure.rows();
  const int64_t cols = trial.pressure.cols();
  ws.sums.assign(size_t(cols), 0.0);
  ws.sumSquares.assign(size_t(cols), 0.0);
  ws.isums.resize(size_t(cols));
  ws.isquares.resize(size_t(cols));
  ws.iscores.resize(size_t(cols));
  const float* data = trial.pressure.data();
  double* sums = ws.sums.data();
  double* squares = ws.sumSquares.data();
  const bool integers =
      rows > 0 && integerChannelSums(data, rows, cols, ws.isums.data(), ws.isquares.data());
  if (integers) {
    for (int64_t c = 0; c < cols; ++c) {
      sums[c] = double(ws.isums[c]);
      ws.iscores[size_t(c)] =
          Int128(rows) * ws.isquares[size_t(c)] - Int128(ws.isums[c]) * ws.isums[c];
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
  // The divisor is the same for every channel, so comparing the scores is enough.
  const Int128* scores = ws.iscores.data();
  std::partial_sort(ws.order.begin(), ws.order.begin() + k, ws.order.end(), [&](int x, int y) {
    if (integers && scores[x] != scores[y]) return scores[x] > scores[y];
    if (!integers && squares[x] != squares[y]) return squares[x] > squares[y];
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
                   FeatureWorkspace& ws, float* out) {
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
    ws.signalSums.resize(size_t(count));
    ws.signalSquares.resize(size_t(count));
    timeDomainFeatures(g, n, count, count, options, ws, outs.data(), ws.signalSums.data(),
                       ws.signalSquares.data());
    std::vector<float*> spectralOuts(outs);
    for (float*& o : spectralOuts)
      o += 6;
    spectralFeatures(g, count, count, n, ws.signalSums.data(), ws.signalSquares.data(),
                     trial.sampleRate, options, ws, spectralOuts.data());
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
          "grid features are not available in this build (core/features/grid_features.hpp "
          "missing)");
#endif
  }
  return 0;
}

}  // namespace

std::array<float, 8> signalFeatures(const float* signal, int64_t length, int64_t stride,
                                    double sampleRate, const FeatureOptions& options) {
  std::array<float, 8> out{};
  FeatureWorkspace ws;
  float* outs[1] = {out.data()};
  double sum = 0, squares = 0;
  timeDomainFeatures(signal, length, stride, 1, options, ws, outs, &sum, &squares);
  float* spectralOut[1] = {out.data() + 6};
  spectralFeatures(signal, stride, 1, length, &sum, &squares, sampleRate, options, ws, spectralOut);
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
        "grid features are not available in this build (core/features/grid_features.hpp missing)");
#endif
  }
  return names;
}

std::vector<int> topVarianceChannels(const Trial& trial, int count) {
  FeatureWorkspace ws;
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
  std::vector<FeatureWorkspace> workspaces(size_t(pool.threadCount()));
  // Blocks of trials keep the per-item overhead small; each row depends only on its trial.
  const int64_t block = 8;
  pool.parallelFor((n + block - 1) / block, [&](int64_t item, int worker) {
    FeatureWorkspace& ws = workspaces[size_t(worker)];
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
