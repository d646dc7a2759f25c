#pragma once
// One-sided DFT of real signals in double precision, for any length.
#include <complex>
#include <cstdint>
#include <vector>

namespace ta {

// Computes X[k] = sum_t x[t] exp(-2 pi i k t / n) for k = 0..n/2 of a real signal x[0..n).
// Each signal has its own transform, so the rounding is relative to that signal alone (about
// 1e-16 times log n of its size): a signal of zeros gives an exactly zero spectrum. Keeps plans
// and scratch across calls; one object per thread.
class RealSpectrum {
 public:
  RealSpectrum();
  ~RealSpectrum();
  RealSpectrum(const RealSpectrum&) = delete;
  RealSpectrum& operator=(const RealSpectrum&) = delete;

  // out[0..n/2] receives the bins; n >= 1.
  void compute(const double* x, int64_t n, std::complex<double>* out);

  // The same for two signals a and b of one length at the cost of one complex transform, of
  // a + i s b with s the power of two that brings b's energy nearest a's: the rounding each
  // signal gets from the other is then of its own size (s is exact, so the split B = (.) / s
  // adds nothing). For finite signals that are not all zero.
  void computePair(const double* a, const double* b, int64_t n, std::complex<double>* outA,
                   std::complex<double>* outB);

 private:
  class Transformer;
  Transformer* transformer_;
  int64_t twiddleN_ = -1;
  std::vector<std::complex<double>> twiddles_;  // exp(-2 pi i k / n), k = 0..n/2
  std::vector<std::complex<double>> in_, out_;
};

// The calling thread's RealSpectrum.
RealSpectrum& threadRealSpectrum();

}  // namespace ta
