#pragma once
// One-sided DFT of real signals in double precision, for any length.
#include <complex>
#include <cstdint>
#include <memory>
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

// One-sided DFT X[k] = sum_t x[t] exp(-2 pi i k t / n), k = 0..n/2, of real signals: in
// double, in float32 (about 1e-7 log n of the signal's size, to locate peaks quickly), and
// single bins by the definition in double. Each spectrum is rounded relative to its own signal:
// a signal of zeros gives an exactly zero spectrum. Keeps plans and scratch across calls; one
// object per thread.
class RealSpectrum {
 public:
  RealSpectrum();
  ~RealSpectrum();
  RealSpectrum(const RealSpectrum&) = delete;
  RealSpectrum& operator=(const RealSpectrum&) = delete;

  // out[0..n/2] receives the bins; n >= 1. (The energy is not used.)
  void compute(const CentredSignal& x, int64_t n, std::complex<double>* out);
  void compute(const CentredSignal& x, int64_t n, std::complex<float>* out);

  // The float32 spectra of two signals of one length at the cost of one complex transform, of
  // a + i s b with s the power of two that brings b's energy nearest a's: the rounding each
  // signal gets from the other is then of its own size (s is exact, so the split B = (.) / s
  // adds nothing). For finite signals of non-zero energy.
  void computePair(const CentredSignal& a, const CentredSignal& b, int64_t n,
                   std::complex<float>* outA, std::complex<float>* outB);

  // X[k] alone, summed in double (relative rounding ~1e-14 of the signal's size).
  std::complex<double> bin(const CentredSignal& x, int64_t n, int64_t k);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The calling thread's RealSpectrum.
RealSpectrum& threadRealSpectrum();

}  // namespace ta
