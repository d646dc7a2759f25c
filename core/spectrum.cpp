// kissfft (Eigen's FFT) is instantiated in this file, so this file's code generation decides its
// speed: -O3 and limited-range complex multiplication (no NaN re-check and __muldc3 call after
// each product; finite results are the same bits) cut the FFT's instructions by ~30%. Before
// every include, so that the std::complex and Eigen templates are compiled with it.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3", "cx-limited-range")
#endif

#include "core/spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <unordered_map>
#include <unsupported/Eigen/FFT>

namespace ta {
namespace {

using Complex = std::complex<double>;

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

// Bluestein's cost for FFT length m: 2 transforms of m and the pointwise passes.
double bluesteinCost(int64_t n, int64_t m) {
  return 2 * directCost(m) + 12.0 * double(m) + 10.0 * double(n);
}

// Bluestein's FFT length: the 2^a 3^b 5^c >= 2n - 1 (kissfft's fast radices) of least cost,
// which is not always the smallest (1024 = 4^5 costs less than 1000 = 8 * 5^3). The power of two
// at or above 2n - 1 is a candidate, so no longer one can win.
int64_t bluesteinLength(int64_t n) {
  const int64_t low = 2 * n - 1;
  int64_t best = 1;
  while (best < low)
    best *= 2;
  for (int64_t m = low; m < best; ++m)
    if (isSmooth235(m) && bluesteinCost(n, m) < bluesteinCost(n, best)) best = m;
  return best;
}

// Direct transform or Bluestein, whichever the cost model says is cheaper: Bluestein is 2 FFTs
// of length m ~ 2n plus 3 pointwise passes, so it pays only for a prime factor above ~20 (or
// several above 7). Either is the exact DFT up to double rounding.
bool useBluestein(int64_t n) {
  if (n <= 2) return false;
  return bluesteinCost(n, bluesteinLength(n)) < directCost(n);
}

// The length-n DFT of arbitrary n via Bluestein's chirp-z algorithm on top of Eigen's FFT of a
// smooth length: 2 FFTs of length m >= 2n-1 per transform instead of kissfft's O(n p) for a
// large prime factor p (a 443-point transform: ~340 us with kissfft, ~10 us here).
struct BluesteinPlan {
  int64_t n = 0, m = 0;
  std::vector<Complex> chirp;      // w_k = exp(-i pi k^2 / n), k < n
  std::vector<Complex> filterFft;  // FFT of conj(w) arranged circularly, length m, over m
};

// Process-wide cache of Bluestein plans (immutable once built): the threads of every pool share
// them, so a new pool does not rebuild chirps and filter FFTs for every length.
class BluesteinCache {
 public:
  std::shared_ptr<const BluesteinPlan> get(int64_t n, Eigen::FFT<double>& fft) {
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
  static std::shared_ptr<const BluesteinPlan> build(int64_t n, Eigen::FFT<double>& fft) {
    auto plan = std::make_shared<BluesteinPlan>();
    plan->n = n;
    plan->m = bluesteinLength(n);
    plan->chirp.resize(size_t(n));
    for (int64_t k = 0; k < n; ++k) {
      // k^2 mod 2n keeps the angle exact for long signals.
      const double angle = M_PI * double((k * k) % (2 * n)) / double(n);
      plan->chirp[k] = Complex(std::cos(angle), -std::sin(angle));
    }
    std::vector<Complex> filter(size_t(plan->m), Complex(0, 0));
    filter[0] = std::conj(plan->chirp[0]);
    for (int64_t k = 1; k < n; ++k)
      filter[k] = filter[plan->m - k] = std::conj(plan->chirp[k]);
    plan->filterFft.resize(size_t(plan->m));
    fft.fwd(plan->filterFft.data(), filter.data(), plan->m);
    // The inverse transform's 1 / m, applied here once instead of after every inverse.
    for (Complex& f : plan->filterFft)
      f /= double(plan->m);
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

}  // namespace

// Per-thread transform state: one Eigen::FFT object (it caches twiddles per length) and the
// Bluestein plan last used (trials arrive sorted by length, so it is usually the one needed).
// The caller fills input(n), then run(n) returns the full complex DFT of it (n values).
class RealSpectrum::Transformer {
 public:
  Transformer() { fft_.SetFlag(Eigen::FFT<double>::Unscaled); }

  Complex* input(int64_t n) {
    if (n != decidedN_) {
      decidedN_ = n;
      bluestein_ = useBluestein(n);
    }
    if (!bluestein_) {
      in_.resize(size_t(n));
      return in_.data();
    }
    if (!plan_ || plan_->n != n) plan_ = bluesteinCache().get(n, fft_);
    if (paddedN_ != n) {  // a_[n..m) is zero and stays so while n does
      paddedN_ = n;
      a_.assign(size_t(plan_->m), Complex(0, 0));
      b_.resize(size_t(plan_->m));
      c_.resize(size_t(plan_->m));
    }
    return a_.data();
  }

  const Complex* run(int64_t n) {
    if (n <= 1) return in_.data();  // kissfft does not handle length 1: the DFT is the input
    if (!bluestein_) {
      out_.resize(size_t(n));
      fft_.fwd(out_.data(), in_.data(), n);
      return out_.data();
    }
    const BluesteinPlan& plan = *plan_;
    for (int64_t k = 0; k < n; ++k)
      a_[k] *= plan.chirp[k];
    fft_.fwd(b_.data(), a_.data(), plan.m);
    for (int64_t k = 0; k < plan.m; ++k)
      b_[k] *= plan.filterFft[k];
    fft_.inv(c_.data(), b_.data(), plan.m);  // unscaled: filterFft holds the 1 / m
    for (int64_t k = 0; k < n; ++k)
      c_[k] *= plan.chirp[k];
    return c_.data();
  }

 private:
  Eigen::FFT<double> fft_;
  int64_t decidedN_ = -1;  // the length last decided on, and the decision
  bool bluestein_ = false;
  std::shared_ptr<const BluesteinPlan> plan_;
  int64_t paddedN_ = -1;
  std::vector<Complex> in_, out_;   // direct transforms
  std::vector<Complex> a_, b_, c_;  // Bluestein: chirped and padded input, its FFT, the result
};

RealSpectrum::RealSpectrum() : transformer_(new Transformer) {}

RealSpectrum::~RealSpectrum() {
  delete transformer_;
}

// An even length takes one complex transform of half the length, z[t] = x[2t] + i x[2t+1]:
// with Z its DFT, the even and odd samples' spectra are E[k] = (Z[k] + conj(Z[m-k])) / 2 and
// O[k] = (Z[k] - conj(Z[m-k])) / 2i, and X[k] = E[k] + exp(-2 pi i k / n) O[k]. An odd length
// takes the full complex transform of x + 0i.
void RealSpectrum::compute(const CentredSignal& x, int64_t n, Complex* out) {
  if (n % 2 == 1) {
    Complex* in = transformer_->input(n);
    for (int64_t t = 0; t < n; ++t)
      in[t] = Complex(x[t], 0.0);
    const Complex* z = transformer_->run(n);
    std::copy(z, z + n / 2 + 1, out);
    return;
  }
  const int64_t m = n / 2;
  if (twiddleN_ != n) {
    twiddleN_ = n;
    twiddles_.resize(size_t(m + 1));
    for (int64_t k = 0; k <= m; ++k)
      twiddles_[size_t(k)] = std::polar(1.0, -2.0 * M_PI * double(k) / double(n));
  }
  Complex* in = transformer_->input(m);
  for (int64_t t = 0; t < m; ++t)
    in[t] = Complex(x[2 * t], x[2 * t + 1]);
  const Complex* z = transformer_->run(m);
  for (int64_t k = 0; k <= m; ++k) {
    const Complex zk = z[k == m ? 0 : k];
    const Complex zc = std::conj(z[k == 0 ? 0 : m - k]);
    const Complex even = 0.5 * (zk + zc);
    const Complex diff = 0.5 * (zk - zc);
    const Complex odd(diff.imag(), -diff.real());  // diff / i
    out[k] = even + twiddles_[size_t(k)] * odd;
  }
}

// With Z the DFT of z = a + i s b: A[k] = (Z[k] + conj(Z[n-k])) / 2 and
// B[k] = (Z[k] - conj(Z[n-k])) / (2 i s).
void RealSpectrum::computePair(const CentredSignal& a, const CentredSignal& b, int64_t n,
                               Complex* outA, Complex* outB) {
  const int exponent = int(std::lround(0.5 * std::log2(a.energy / b.energy)));
  const double scale = std::ldexp(1.0, exponent), inverse = std::ldexp(1.0, -exponent);
  Complex* in = transformer_->input(n);
  for (int64_t t = 0; t < n; ++t)
    in[t] = Complex(a[t], scale * b[t]);
  const Complex* z = transformer_->run(n);
  for (int64_t k = 0; k <= n / 2; ++k) {
    const Complex zk = z[k], zc = std::conj(z[k == 0 ? 0 : n - k]);
    outA[k] = 0.5 * (zk + zc);
    const Complex diff = (0.5 * inverse) * (zk - zc);
    outB[k] = Complex(diff.imag(), -diff.real());  // diff / i
  }
}

RealSpectrum& threadRealSpectrum() {
  thread_local RealSpectrum spectrum;
  return spectrum;
}

}  // namespace ta
