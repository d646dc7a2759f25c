// kissfft (Eigen's FFT) is instantiated in this file, so this file's code generation decides its
// speed: -O3 and limited-range complex multiplication (no NaN re-check and __muldc3 call after
// each product; finite results are the same bits) cut the FFT's instructions by ~30%. Before
// every include, so that the std::complex and Eigen templates are compiled with it.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3", "cx-limited-range")
#endif

#include "core/features/spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <unordered_map>
#include <unsupported/Eigen/FFT>

namespace ta {
namespace {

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

// Bluestein's FFT length: the smallest 2^a 3^b 5^c >= 2n - 1 (kissfft's fast radices).
int64_t bluesteinLength(int64_t n) {
  int64_t m = 2 * n - 1;
  while (!isSmooth235(m))
    ++m;
  return m;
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
template <typename T>
struct BluesteinPlan {
  int64_t n = 0, m = 0;
  std::vector<std::complex<T>> chirp;      // w_k = exp(-i pi k^2 / n), k < n
  std::vector<std::complex<T>> filterFft;  // FFT of conj(w) arranged circularly, length m, over m
};

// Process-wide cache of Bluestein plans (immutable once built): the threads of every pool share
// them, so a new pool does not rebuild chirps and filter FFTs for every length.
template <typename T>
class BluesteinCache {
 public:
  using Plan = BluesteinPlan<T>;

  std::shared_ptr<const Plan> get(int64_t n, Eigen::FFT<T>& fft) {
    {
      std::shared_lock lock(mutex_);
      auto it = plans_.find(n);
      if (it != plans_.end()) return it->second;
    }
    std::shared_ptr<const Plan> plan = build(n, fft);  // outside the lock
    std::unique_lock lock(mutex_);
    // Bound the memory for studies of very varied lengths; holders keep their shared_ptr.
    if (bytes_ > (size_t(64) << 20)) {
      plans_.clear();
      bytes_ = 0;
    }
    auto [it, inserted] = plans_.emplace(n, plan);
    if (inserted) bytes_ += sizeof(std::complex<T>) * size_t(plan->n + plan->m);
    return it->second;
  }

 private:
  static std::shared_ptr<const Plan> build(int64_t n, Eigen::FFT<T>& fft) {
    using C = std::complex<T>;
    auto plan = std::make_shared<Plan>();
    plan->n = n;
    plan->m = bluesteinLength(n);
    plan->chirp.resize(size_t(n));
    for (int64_t k = 0; k < n; ++k) {
      // k^2 mod 2n keeps the angle exact for long signals.
      const double angle = M_PI * double((k * k) % (2 * n)) / double(n);
      plan->chirp[k] = C(T(std::cos(angle)), T(-std::sin(angle)));
    }
    std::vector<C> filter(size_t(plan->m), C(0, 0));
    filter[0] = std::conj(plan->chirp[0]);
    for (int64_t k = 1; k < n; ++k)
      filter[k] = filter[plan->m - k] = std::conj(plan->chirp[k]);
    plan->filterFft.resize(size_t(plan->m));
    fft.fwd(plan->filterFft.data(), filter.data(), plan->m);
    // The inverse transform's 1 / m, applied here once instead of after every inverse.
    for (C& f : plan->filterFft)
      f /= T(plan->m);
    return plan;
  }

  std::shared_mutex mutex_;
  std::unordered_map<int64_t, std::shared_ptr<const Plan>> plans_;
  size_t bytes_ = 0;
};

template <typename T>
BluesteinCache<T>& bluesteinCache() {
  static BluesteinCache<T> cache;
  return cache;
}

// Per-thread transform state: one Eigen::FFT object (it caches twiddles per length) and the
// Bluestein plan last used (trials arrive sorted by length, so it is usually the one needed).
// The caller fills input(n), then run(n) returns the full complex DFT of it (n values).
template <typename T>
class Transformer {
 public:
  using C = std::complex<T>;

  Transformer() { fft_.SetFlag(Eigen::FFT<T>::Unscaled); }

  C* input(int64_t n) {
    if (n != decidedN_) {
      decidedN_ = n;
      bluestein_ = useBluestein(n);
    }
    if (!bluestein_) {
      in_.resize(size_t(n));
      return in_.data();
    }
    if (!plan_ || plan_->n != n) plan_ = bluesteinCache<T>().get(n, fft_);
    if (paddedN_ != n) {  // a_[n..m) is zero and stays so while n does
      paddedN_ = n;
      a_.assign(size_t(plan_->m), C(0, 0));
      b_.resize(size_t(plan_->m));
      c_.resize(size_t(plan_->m));
    }
    return a_.data();
  }

  const C* run(int64_t n) {
    if (n <= 1) return in_.data();  // kissfft does not handle length 1: the DFT is the input
    if (!bluestein_) {
      out_.resize(size_t(n));
      fft_.fwd(out_.data(), in_.data(), n);
      return out_.data();
    }
    const BluesteinPlan<T>& plan = *plan_;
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
  Eigen::FFT<T> fft_;
  int64_t decidedN_ = -1;  // the length last decided on, and the decision
  bool bluestein_ = false;
  std::shared_ptr<const BluesteinPlan<T>> plan_;
  int64_t paddedN_ = -1;
  std::vector<C> in_, out_;   // direct transforms
  std::vector<C> a_, b_, c_;  // Bluestein: chirped and padded input, its FFT, the result
};

// A transformer and the half-length trick's twiddles for one precision.
template <typename T>
struct Precision {
  Transformer<T> transformer;
  int64_t twiddleN = -1;
  std::vector<std::complex<T>> twiddles;  // exp(-2 pi i k / n), k = 0..n/2
};

// An even length takes one complex transform of half the length, z[t] = x[2t] + i x[2t+1]:
// with Z its DFT, the even and odd samples' spectra are E[k] = (Z[k] + conj(Z[m-k])) / 2 and
// O[k] = (Z[k] - conj(Z[m-k])) / 2i, and X[k] = E[k] + exp(-2 pi i k / n) O[k]. An odd length
// takes the full complex transform of x + 0i.
template <typename T>
void realTransform(Precision<T>& p, const CentredSignal& x, int64_t n, std::complex<T>* out) {
  using C = std::complex<T>;
  if (n % 2 == 1) {
    C* in = p.transformer.input(n);
    for (int64_t t = 0; t < n; ++t)
      in[t] = C(T(x[t]), 0);
    const C* z = p.transformer.run(n);
    std::copy(z, z + n / 2 + 1, out);
    return;
  }
  const int64_t m = n / 2;
  if (p.twiddleN != n) {
    p.twiddleN = n;
    p.twiddles.resize(size_t(m + 1));
    for (int64_t k = 0; k <= m; ++k) {
      const std::complex<double> w = std::polar(1.0, -2.0 * M_PI * double(k) / double(n));
      p.twiddles[size_t(k)] = C(T(w.real()), T(w.imag()));
    }
  }
  C* in = p.transformer.input(m);
  for (int64_t t = 0; t < m; ++t)
    in[t] = C(T(x[2 * t]), T(x[2 * t + 1]));
  const C* z = p.transformer.run(m);
  for (int64_t k = 0; k <= m; ++k) {
    const C zk = z[k == m ? 0 : k];
    const C zc = std::conj(z[k == 0 ? 0 : m - k]);
    const C even = T(0.5) * (zk + zc);
    const C diff = T(0.5) * (zk - zc);
    const C odd(diff.imag(), -diff.real());  // diff / i
    out[k] = even + p.twiddles[size_t(k)] * odd;
  }
}

// With Z the DFT of z = a + i s b: A[k] = (Z[k] + conj(Z[n-k])) / 2 and
// B[k] = (Z[k] - conj(Z[n-k])) / (2 i s).
template <typename T>
void pairTransform(Precision<T>& p, const CentredSignal& a, const CentredSignal& b, int64_t n,
                   std::complex<T>* outA, std::complex<T>* outB) {
  using C = std::complex<T>;
  const int exponent = int(std::lround(0.5 * std::log2(a.energy / b.energy)));
  const double scale = std::ldexp(1.0, exponent);
  const T inverse = T(std::ldexp(1.0, -exponent));
  C* in = p.transformer.input(n);
  for (int64_t t = 0; t < n; ++t)
    in[t] = C(T(a[t]), T(scale * b[t]));
  const C* z = p.transformer.run(n);
  for (int64_t k = 0; k <= n / 2; ++k) {
    const C zk = z[k], zc = std::conj(z[k == 0 ? 0 : n - k]);
    outA[k] = T(0.5) * (zk + zc);
    const C diff = (T(0.5) * inverse) * (zk - zc);
    outB[k] = C(diff.imag(), -diff.real());  // diff / i
  }
}

}  // namespace

struct RealSpectrum::State {
  Precision<float> single;
  Precision<double> exact;
};

RealSpectrum::RealSpectrum() : state_(std::make_unique<State>()) {}

RealSpectrum::~RealSpectrum() = default;

void RealSpectrum::compute(const CentredSignal& x, int64_t n, std::complex<double>* out) {
  realTransform(state_->exact, x, n, out);
}

void RealSpectrum::computePair(const CentredSignal& a, const CentredSignal& b, int64_t n,
                               std::complex<float>* outA, std::complex<float>* outB) {
  pairTransform(state_->single, a, b, n, outA, outB);
}

void RealSpectrum::compute(const CentredSignal& x, int64_t n, std::complex<float>* out) {
  realTransform(state_->single, x, n, out);
}

// The twiddle exp(-2 pi i k t / n) by rotation, re-anchored to its exact value (index k t mod n)
// every kAnchor steps: no table per length, and a drift of ~kAnchor ulps at most.
std::complex<double> RealSpectrum::bin(const CentredSignal& x, int64_t n, int64_t k) {
  constexpr int64_t kAnchor = 64;
  const auto unit = [n](int64_t index) {
    return std::polar(1.0, -2.0 * M_PI * double(index) / double(n));
  };
  const std::complex<double> step = unit(k % n);
  double re = 0, im = 0;
  for (int64_t t0 = 0; t0 < n; t0 += kAnchor) {
    std::complex<double> w = unit((k * t0) % n);
    const int64_t t1 = std::min(n, t0 + kAnchor);
    for (int64_t t = t0; t < t1; ++t) {
      const double v = x[t];
      re += v * w.real();
      im += v * w.imag();
      w *= step;
    }
  }
  return {re, im};
}

RealSpectrum& threadRealSpectrum() {
  thread_local RealSpectrum spectrum;
  return spectrum;
}

}  // namespace ta
