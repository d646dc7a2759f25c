#pragma once
// One-sided DFT of real signals in double precision, for any length.
#include <complex>
#include <cstdint>
#include <vector>

namespace ta {

// Samples x[t * stride] - offset, t < n, of a float signal (a channel of an interleaved block
// minus its mean), and the sum of their squares.
struct CentredSignal {
  const float* x = nullptr;
  int64_t stride = 1;
  double offset = 0;
  double energy = 0;
  double operator[](int64_t t) const { return double(x[t * stride]) - offset; }
};

// Computes X[k] = sum_t x[t] exp(-2 pi i k t / n) for k = 0..n/2 of real signals, in double.
// Each spectrum is rounded relative to its own signal (about 1e-16 log n of its size): a signal
// of zeros gives an exactly zero spectrum. Keeps plans and scratch across calls; one object per
// thread.
class RealSpectrum {
 public:
  RealSpectrum();
  ~RealSpectrum();
  RealSpectrum(const RealSpectrum&) = delete;
  RealSpectrum& operator=(const RealSpectrum&) = delete;

  // out[0..n/2] receives the bins; n >= 1. (The energy is not used.)
  void compute(const CentredSignal& x, int64_t n, std::complex<double>* out);

  // The same for two signals a and b of one length at the cost of one complex transform, of
  // a + i s b with s the power of two that brings b's energy nearest a's: the rounding each
  // signal gets from the other is then of its own size (s is exact, so the split B = (.) / s
  // adds nothing). For finite signals of non-zero energy.
  void computePair(const CentredSignal& a, const CentredSignal& b, int64_t n,
                   std::complex<double>* outA, std::complex<double>* outB);

 private:
  class Transformer;
  Transformer* transformer_;
  int64_t twiddleN_ = -1;
  std::vector<std::complex<double>> twiddles_;  // exp(-2 pi i k / n), k = 0..n/2
};

// The calling thread's RealSpectrum.
RealSpectrum& threadRealSpectrum();

}  // namespace ta
