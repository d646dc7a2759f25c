#pragma once
// The AVX2 steps of the histogram sweeps, shared by avx2.cpp and avx512.cpp (the AVX-512 sweep
// reuses the second pass). Include only from a file built with at least AVX2; the functions have
// internal linkage, so each such file keeps its own copy, built with its own flags.
#include <immintrin.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "core/forest/kernels/common.hpp"

namespace ta::detail {
namespace {

// 16 of a node's int32 class counts (<= 32767) as int16 lanes, in order.
__attribute__((always_inline)) inline __m256i countsAvx2(const int32_t* count) {
  const __m256i lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(count));
  const __m256i hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(count + 8));
  return _mm256_permute4x64_epi64(_mm256_packs_epi32(lo, hi), 0xD8);
}

// The 4-lane masks of a 4-bit boundary pattern (bit j: lane j).
struct LaneMasks {
  alignas(32) int64_t of[16][4];
  constexpr LaneMasks() : of() {
    for (int bits = 0; bits < 16; ++bits)
      for (int j = 0; j < 4; ++j)
        of[bits][j] = (bits >> j & 1) ? -1 : 0;
  }
};
inline constexpr LaneMasks kLaneMasks{};

struct ScoreConstants {
  __m256d total, sumSq;
};
// A sweep's start: left counts zero, the node's counts as int16 lanes, the score constants.
template <int V>
__attribute__((always_inline)) inline ScoreConstants startSweepAvx2(const NodeClasses& node,
                                                                    __m256i* left, __m256i* count) {
  for (int v = 0; v < V; ++v) {
    left[v] = _mm256_setzero_si256();
    count[v] = countsAvx2(node.count + 16 * v);
  }
  return {_mm256_set1_pd(double(node.total)), _mm256_set1_pd(double(node.sumSq))};
}

// Four candidate boundaries at once, as four improves() calls in order would score them:
// sq[j], dt[j] hold boundary j's sum l^2 and sum l*n in 8 int32 lanes, nLeftI its left draws;
// `lanes` bit j says boundary j is one; binOf(j) is its code. The four sums are reduced together
// (three hadds), their scores compared with the best in 4 double lanes (the same double
// operations as improves(), never fused into an FMA: the same rounding), and only when a lane beats
// the best are the four re-scored one by one with improves(), so the result is exactly the
// sequential one (a lane that does not beat the older, lower best cannot beat a later one).
struct FourScores {
  __m128i sumLeftSqI, dotI;
  __m256d num, den;
};
// The scores of four boundaries: sq[j], dt[j] hold boundary j's sum l^2 and sum l*n in 8 int32
// lanes, nLeftI its left draws. As improves(): every integer here is below 2^53, so exact in a
// double, and the double operations are improves()'s.
__attribute__((always_inline)) inline FourScores fourScoresAvx2(const __m256i* sq,
                                                                const __m256i* dt, __m128i nLeftI,
                                                                const ScoreConstants& k) {
  const __m256i sq4 =
      _mm256_hadd_epi32(_mm256_hadd_epi32(sq[0], sq[1]), _mm256_hadd_epi32(sq[2], sq[3]));
  const __m256i dt4 =
      _mm256_hadd_epi32(_mm256_hadd_epi32(dt[0], dt[1]), _mm256_hadd_epi32(dt[2], dt[3]));
  FourScores f;
  f.sumLeftSqI = _mm_add_epi32(_mm256_castsi256_si128(sq4), _mm256_extracti128_si256(sq4, 1));
  f.dotI = _mm_add_epi32(_mm256_castsi256_si128(dt4), _mm256_extracti128_si256(dt4, 1));
  const __m256d sumLeft = _mm256_cvtepi32_pd(f.sumLeftSqI);
  const __m256d dot = _mm256_cvtepi32_pd(f.dotI);
  const __m256d leftN = _mm256_cvtepi32_pd(nLeftI);
  const __m256d sumRight = _mm256_add_pd(_mm256_sub_pd(k.sumSq, _mm256_add_pd(dot, dot)), sumLeft);
  const __m256d rightN = _mm256_sub_pd(k.total, leftN);
  f.num = _mm256_add_pd(_mm256_mul_pd(sumLeft, rightN), _mm256_mul_pd(sumRight, leftN));
  f.den = _mm256_mul_pd(leftN, rightN);
  return f;
}

template <typename BinOf>
__attribute__((always_inline)) inline void scoreFourAvx2(const __m256i* sq, const __m256i* dt,
                                                         __m128i nLeftI, uint32_t lanes,
                                                         BinOf binOf, const NodeClasses& node,
                                                         const ScoreConstants& k, Boundary& best) {
  const FourScores f = fourScoresAvx2(sq, dt, nLeftI, k);
  const __m128i sumLeftSqI = f.sumLeftSqI, dotI = f.dotI;
  const __m256d num = f.num, den = f.den;
  // With nLeft == total (after the last code) num = den = 0: never greater than best * 0.
  const __m256d better =
      _mm256_and_pd(_mm256_load_pd(reinterpret_cast<const double*>(kLaneMasks.of[lanes])),
                    _mm256_cmp_pd(num, _mm256_mul_pd(_mm256_set1_pd(best.score), den), _CMP_GT_OQ));
  if (_mm256_movemask_pd(better) == 0) [[likely]]
    return;
  alignas(16) int32_t sumLeftSqOf[4], dotOf[4], nLeftOf[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(sumLeftSqOf), sumLeftSqI);
  _mm_store_si128(reinterpret_cast<__m128i*>(dotOf), dotI);
  _mm_store_si128(reinterpret_cast<__m128i*>(nLeftOf), nLeftI);
  for (int j = 0; j < 4; ++j)
    if ((lanes >> j & 1) && nLeftOf[j] != node.total &&
        improves(sumLeftSqOf[j], dotOf[j], nLeftOf[j], node, best.score))
      best.bin = binOf(j);
}

// Adds code b's histogram row to the left counts (and zeroes it); yields the left draws and
// sum l^2, sum l*n in 8 int32 lanes each.
template <int L>
__attribute__((always_inline)) inline int32_t addCodeAvx2(int b, int16_t* hist, int32_t* binDraws,
                                                          __m256i* left, const __m256i* count,
                                                          int32_t& nLeft, __m256i& sq,
                                                          __m256i& dt) {
  nLeft += binDraws[b];
  binDraws[b] = 0;
  __m256i* hv = reinterpret_cast<__m256i*>(hist + b * L);
  sq = dt = _mm256_setzero_si256();
  for (int v = 0; v < L / 16; ++v) {
    left[v] = _mm256_add_epi16(left[v], _mm256_loadu_si256(hv + v));
    _mm256_storeu_si256(hv + v, _mm256_setzero_si256());
    sq = _mm256_add_epi32(sq, _mm256_madd_epi16(left[v], left[v]));
    dt = _mm256_add_epi32(dt, _mm256_madd_epi16(left[v], count[v]));
  }
  return nLeft;
}

// The near-ties of a sweep's largest score (sweepHistogramAvx2's second pass): the boundaries
// i < n, in order, whose quotient[i] = num[i] / den[i] is within 2^-40 of the largest (none when
// the largest is 2^-40 below the floor: no boundary can beat it). Why the
// others cannot change the sweep's result, as long as none falls in the guard band 2^-39 to 2^-40
// below the largest (then it returns -1, and every boundary has to be taken):
// - num and den are exact integers (< 2^53), the quotient and best * den are correctly rounded,
//   so a boundary whose quotient is 2^-40 above the best beats it, and one 2^-40 below does not;
// - every boundary left out is 2^-39 below the largest, every one kept within 2^-40 of it;
// - so before the first kept boundary the best is below every kept one by more than a rounding,
//   and the first kept boundary that beats the floor raises the best into the kept range, which no
//   boundary left out can beat afterwards.
struct SweepScores {
  alignas(64) double num[256 + kOccupiedPadding], den[256 + kOccupiedPadding],
      quotient[256 + kOccupiedPadding];
};
inline int nearLargestScores(const SweepScores& s, int n, __m256d largest4, double floor,
                             int* kept) {
  largest4 = _mm256_max_pd(largest4, _mm256_permute4x64_pd(largest4, 0x4E));
  largest4 = _mm256_max_pd(largest4, _mm256_permute_pd(largest4, 0x5));
  const double largest = _mm256_cvtsd_f64(largest4);  // NaN lanes (den 0) were never taken
  if (largest < floor - std::abs(floor) * 0x1p-40) return 0;
  const __m256d near = _mm256_set1_pd(largest - largest * 0x1p-40);
  const __m256d band = _mm256_set1_pd(largest - largest * 0x1p-39);
  int count = 0, inBand = 0;
  for (int i = 0; i < n; i += 4) {
    const __m256d q = _mm256_load_pd(s.quotient + i);
    const int nearLanes = _mm256_movemask_pd(_mm256_cmp_pd(q, near, _CMP_GE_OQ));
    inBand |= _mm256_movemask_pd(_mm256_cmp_pd(q, band, _CMP_GE_OQ)) & ~nearLanes;
    for (int lanes = nearLanes; lanes != 0; lanes &= lanes - 1)
      kept[count++] = i + __builtin_ctz(unsigned(lanes));
  }
  return inBand != 0 ? -1 : count;
}

// A sweep's second pass: its boundaries near the largest quotient (nearLargestScores, or all of
// them), taken in order against the floor.
inline Boundary takeNearLargest(const SweepScores& s, const uint16_t* codes, int n, __m256d largest,
                                double floor) {
  Boundary best{floor, -1};
  int kept[256 + kOccupiedPadding];
  const int nKept = nearLargestScores(s, n, largest, floor, kept);
  const auto take = [&](int i) {
    if (s.num[i] > best.score * s.den[i]) {
      best.score = s.quotient[i];
      best.bin = codes[i];
    }
  };
  if (nKept >= 0)
    for (int j = 0; j < nKept; ++j)
      take(kept[j]);
  else
    for (int i = 0; i < n; ++i)
      take(i);
  return best;
}

}  // namespace
}  // namespace ta::detail
