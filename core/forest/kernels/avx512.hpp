#pragma once
// The AVX-512 steps of the tiny-node kernels, shared by avx512.cpp and avx512vbmi2.cpp: the bitonic
// sort of keys in registers, the lane-parallel prefix sums and class masks, the scores of every
// boundary at once and their filter to the near ties of the best. Include only from a file built
// with at least the AVX-512 level's flags; the functions have internal linkage, so each such file
// keeps its own copy, built with its own flags.
#include <immintrin.h>

#include <array>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "core/forest/kernels/common.hpp"

// GCC 12's AVX-512 headers self-initialise their "undefined" registers, which -Wuninitialized
// reports at every inlined use.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace ta::detail {
namespace {

// v[b * R + r]: keys exchange with the key J apart; in blocks sorted ascending (descending where
// bit Down of the key's position is set; Down = 0: all ascending), the upper one keeps the larger.
template <int J, int Down, int B, int R>
__attribute__((always_inline)) inline void bitonicStep(__m512i* v) {
  if constexpr (J >= 16) {  // between registers J / 16 apart
    constexpr int apart = J / 16;
#pragma GCC unroll 16
    for (int i = 0; i < B * R; ++i) {
      const int r = i % R;
      if (r & apart) continue;
      const bool descending = ((16 * r) & Down) != 0;
      const __m512i lower = v[i], upper = v[i + apart];
      const __m512i small = _mm512_min_epu32(lower, upper), large = _mm512_max_epu32(lower, upper);
      v[i] = descending ? large : small;
      v[i + apart] = descending ? small : large;
    }
  } else {
    constexpr auto takesLargerIn = [](int r) {
      unsigned mask = 0;
      for (int lane = 0; lane < 16; ++lane)
        if (((lane & J) != 0) != (((16 * r + lane) & Down) != 0)) mask |= 1u << lane;
      return __mmask16(mask);
    };
    constexpr __mmask16 takesLarger[4] = {takesLargerIn(0), takesLargerIn(1), takesLargerIn(2),
                                          takesLargerIn(3)};
#pragma GCC unroll 16
    for (int i = 0; i < B * R; ++i) {
      __m512i partner;
      if constexpr (J == 1)
        partner = _mm512_shuffle_epi32(v[i], _MM_PERM_CDAB);
      else if constexpr (J == 2)
        partner = _mm512_shuffle_epi32(v[i], _MM_PERM_BADC);
      else if constexpr (J == 4)
        partner = _mm512_shuffle_i32x4(v[i], v[i], 0xB1);
      else
        partner = _mm512_shuffle_i32x4(v[i], v[i], 0x4E);
      v[i] = _mm512_mask_blend_epi32(takesLarger[i % R], _mm512_min_epu32(v[i], partner),
                                     _mm512_max_epu32(v[i], partner));
    }
  }
}

// Merges bitonic blocks: exchanges J, J/2, ..., 1 apart.
template <int J, int Down, int B, int R>
__attribute__((always_inline)) inline void bitonicMerge(__m512i* v) {
  bitonicStep<J, Down, B, R>(v);
  if constexpr (J > 1) bitonicMerge<J / 2, Down, B, R>(v);
}

// Sorts every block of Top keys ascending (Top = 16 R: each candidate's keys; less: segments of
// one register): blocks of 2, 4, ... up to Top keys merged in turn, the last one ascending.
template <int B, int R, int Top = 16 * R, int K = 2>
__attribute__((always_inline)) inline void sortKeys(__m512i* v) {
  bitonicMerge<K / 2, (K < Top ? K : 0), B, R>(v);
  if constexpr (K < Top) sortKeys<B, R, Top, 2 * K>(v);
}

// Inclusive prefix sum over the 16 int32 lanes.
__attribute__((always_inline)) inline __m512i prefixSum(__m512i x) {
  const __m512i zero = _mm512_setzero_si512();
  x = _mm512_add_epi32(x, _mm512_alignr_epi32(x, zero, 15));
  x = _mm512_add_epi32(x, _mm512_alignr_epi32(x, zero, 14));
  x = _mm512_add_epi32(x, _mm512_alignr_epi32(x, zero, 12));
  return _mm512_add_epi32(x, _mm512_alignr_epi32(x, zero, 8));
}

// The prefix sum over R registers: each one starts from the last lane of the one before.
template <int R>
__attribute__((always_inline)) inline void prefixSums(const __m512i* x, __m512i* sum) {
  sum[0] = prefixSum(x[0]);
#pragma GCC unroll 8
  for (int r = 1; r < R; ++r)
    sum[r] = _mm512_add_epi32(prefixSum(x[r]),
                              _mm512_permutexvar_epi32(_mm512_set1_epi32(15), sum[r - 1]));
}

// Per lane of `upper`, the lanes of `lower` with the same class (bit j: lane j of lower): in
// lanes 8-15 of vpconflictd over (8 lower lanes, 8 upper lanes), bits 0-7 are those lower lanes.
__attribute__((always_inline)) inline __m512i sameClassIn(__m512i lower, __m512i upper) {
  const __m512i byteMask = _mm512_set1_epi32(0xFF);
  const __m256i lowerA = _mm512_castsi512_si256(lower);
  const __m256i lowerB = _mm512_extracti64x4_epi64(lower, 1);
  __m512i half[2];
#pragma GCC unroll 8
  for (int h = 0; h < 2; ++h) {
    const __m256i u = h == 0 ? _mm512_castsi512_si256(upper) : _mm512_extracti64x4_epi64(upper, 1);
    const __m512i inA =
        _mm512_conflict_epi32(_mm512_inserti64x4(_mm512_castsi256_si512(lowerA), u, 1));
    const __m512i inB =
        _mm512_conflict_epi32(_mm512_inserti64x4(_mm512_castsi256_si512(lowerB), u, 1));
    half[h] = _mm512_or_si512(_mm512_and_si512(inA, byteMask),
                              _mm512_slli_epi32(_mm512_and_si512(inB, byteMask), 8));
  }
  return _mm512_shuffle_i64x2(half[0], half[1], 0xEE);  // the upper 8 lanes of each
}

// sum over the bit planes b of the draws: popcount(rows & plane b) << b, per lane: the draws of
// the rows in each lane's mask `rows` (bit j: lane j of the register whose planes are given).
__attribute__((always_inline)) inline __m512i drawsOf(__m512i rows, const __mmask16* plane) {
  __m512i sum[3];
#pragma GCC unroll 3
  for (int bit = 0; bit < 3; ++bit)
    sum[bit] = _mm512_slli_epi32(
        _mm512_popcnt_epi32(_mm512_and_si512(rows, _mm512_broadcastmw_epi32(plane[bit]))), bit);
  return _mm512_add_epi32(_mm512_add_epi32(sum[0], sum[1]), sum[2]);
}

// improves()'s numerator and denominator of 8 positions' scores. The explicitly rounded
// operations keep the compiler from fusing them (AVX-512 implies FMA; the kernels' files are
// also built with -ffp-contract=off).
struct ScoreParts {
  __m512d num, den;
};
constexpr int kRoundToNearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
__attribute__((always_inline)) inline ScoreParts scoreParts(__m256i nLeftI, __m256i sumLeftSqI,
                                                            __m256i sumRightI, __m512d total) {
  const __m512d left = _mm512_cvtepi32_pd(nLeftI);
  const __m512d right = _mm512_sub_round_pd(total, left, kRoundToNearest);
  const __m512d num = _mm512_add_round_pd(
      _mm512_mul_round_pd(_mm512_cvtepi32_pd(sumLeftSqI), right, kRoundToNearest),
      _mm512_mul_round_pd(_mm512_cvtepi32_pd(sumRightI), left, kRoundToNearest), kRoundToNearest);
  return {num, _mm512_mul_round_pd(left, right, kRoundToNearest)};
}

__attribute__((always_inline)) inline __mmask8 beats(const ScoreParts& s, __m512d floor) {
  return _mm512_cmp_pd_mask(s.num, _mm512_mul_round_pd(floor, s.den, kRoundToNearest), _CMP_GT_OQ);
}

// 16 lanes' numerators and denominators.
__attribute__((always_inline)) inline void storeScores(const ScoreParts* parts, double* num,
                                                       double* den) {
  _mm512_store_pd(num, parts[0].num);
  _mm512_store_pd(num + 8, parts[1].num);
  _mm512_store_pd(den, parts[0].den);
  _mm512_store_pd(den + 8, parts[1].den);
}

// Sums of the 8 int32 lanes of each of four codes' vectors, two codes a register (lanes 0-7 and
// 8-15 of a and of b): a register of 4 partial sums a code, codes in the order a's, b's.
__attribute__((always_inline)) inline __m512i pairSums(__m512i a, __m512i b) {
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
  return _mm512_add_epi32(_mm512_permutex2var_epi32(a, even, b),
                          _mm512_permutex2var_epi32(a, odd, b));
}

// A register of sorted keys code << 24 | class << 16 | draws, taken apart; plane[bit]: the lanes
// whose draws have that bit set (for drawsOf).
struct UnpackedKeys {
  __m512i code, cls, draws;
  __mmask16 plane[3];
};
__attribute__((always_inline)) inline UnpackedKeys unpackKeys(__m512i keys) {
  UnpackedKeys k;
  k.code = _mm512_srli_epi32(keys, 24);
  k.cls = _mm512_and_si512(_mm512_srli_epi32(keys, 16), _mm512_set1_epi32(0xFF));
  k.draws = _mm512_and_si512(keys, _mm512_set1_epi32(0xFFFF));
#pragma GCC unroll 3
  for (int bit = 0; bit < 3; ++bit)
    k.plane[bit] = _mm512_test_epi32_mask(k.draws, _mm512_set1_epi32(1 << bit));
  return k;
}

// What a row adds to sum l^2, w (2 l + w), from its draws w and the draws l of its class before
// it.
__attribute__((always_inline)) inline __m512i sumSqIncrement(__m512i draws,
                                                             __m512i sameClassBefore) {
  return _mm512_mullo_epi32(
      draws, _mm512_add_epi32(_mm512_add_epi32(sameClassBefore, sameClassBefore), draws));
}

// One register's 16 positions scored (parts[0..1]) and stored (num, den, code: 16 lanes each);
// returns the lanes whose score beats the floor.
__attribute__((always_inline)) inline uint32_t scoreRegister(
    __m512i nLeft, __m512i sumLeftSq, __m512i dot, __m512i code, __m512i sumSq, __m512d total,
    __m512d floor, ScoreParts* parts, double* num, double* den, int32_t* codeOut) {
  const __m512i sumRight =
      _mm512_add_epi32(_mm512_sub_epi32(sumSq, _mm512_add_epi32(dot, dot)), sumLeftSq);
  parts[0] = scoreParts(_mm512_castsi512_si256(nLeft), _mm512_castsi512_si256(sumLeftSq),
                        _mm512_castsi512_si256(sumRight), total);
  parts[1] =
      scoreParts(_mm512_extracti64x4_epi64(nLeft, 1), _mm512_extracti64x4_epi64(sumLeftSq, 1),
                 _mm512_extracti64x4_epi64(sumRight, 1), total);
  storeScores(parts, num, den);
  _mm512_store_si512(codeOut, code);
  return uint32_t(beats(parts[0], floor)) | uint32_t(beats(parts[1], floor)) << 8;
}

// The boundary lanes of a call that can be its last record, found from estimates of the scores.
// The forest's loop takes a call's lanes in order and keeps, as the best, each one's q = num /
// den that beats it (a record). Let Q be the largest q of the lanes that beat the floor. If no
// such lane's q is in [Q (1 - 2^-11), Q (1 - 2^-12)), the lanes below that band can be left out:
// before the first lane above it, every record is below it, so that lane is a record whether or
// not they were there (it beats them by 2^-13, far more than a rounding); after it, the best is
// above the band and they cannot beat it. That leaves only the near ties of the best, about one
// lane a call, instead of about half the boundaries. The estimates num x rcp14(den) are within
// 2^-14 of q, which the band's two margins take up. If a lane is in the band, all stay.
template <int Halves, typename Mask>
__attribute__((always_inline)) inline __m512d estimateScores(const ScoreParts* parts, Mask lanes,
                                                             double* estimate, __m512d largest) {
  const __m512d none = _mm512_set1_pd(-std::numeric_limits<double>::infinity());
#pragma GCC unroll 8
  for (int h = 0; h < Halves; ++h) {
    const __m512d q = _mm512_mask_mul_pd(none, __mmask8(lanes >> (8 * h)), parts[h].num,
                                         _mm512_rcp14_pd(parts[h].den));
    _mm512_store_pd(estimate + 8 * h, q);
    largest = _mm512_max_pd(largest, q);
  }
  return largest;
}
// Of the lanes estimateScores stored, those near the largest estimate; `inBand` is set if one is
// in the band below them.
template <int Halves, typename Mask>
__attribute__((always_inline)) inline Mask nearLargest(const double* estimate, double largest,
                                                       bool& inBand) {
  const __m512d nearLimit = _mm512_set1_pd(largest * (1 - 0x1p-12));
  const __m512d bandLimit = _mm512_set1_pd(largest * (1 - 0x1p-11));
  Mask near = 0;
  uint32_t band = 0;
#pragma GCC unroll 8
  for (int h = 0; h < Halves; ++h) {
    const __m512d q = _mm512_load_pd(estimate + 8 * h);
    const __mmask8 isNear = _mm512_cmp_pd_mask(q, nearLimit, _CMP_GE_OQ);
    near |= Mask(isNear) << (8 * h);
    band |= _mm512_cmp_pd_mask(q, bandLimit, _CMP_GE_OQ) & ~isNear;
  }
  inBand |= band != 0;
  return near;
}
// The call's filter: each of its Outputs (of Halves halves) keeps only the near ties of the
// largest estimate (lanes of `largest`), unless a lane of any of them is in the band.
template <int Halves, int Outputs, typename Scores>
__attribute__((always_inline)) inline void keepNearTies(__m512d largest, Scores* out) {
  using Mask = decltype(out->beatsFloor);
  const double best = _mm512_reduce_max_pd(largest);
  if (best == -std::numeric_limits<double>::infinity()) return;  // no lane beats the floor
  bool inBand = false;
  Mask near[Outputs];
#pragma GCC unroll 8
  for (int b = 0; b < Outputs; ++b)
    near[b] = nearLargest<Halves, Mask>(out[b].estimate, best, inBand);
  if (inBand) return;
#pragma GCC unroll 8
  for (int b = 0; b < Outputs; ++b)
    out[b].beatsFloor = near[b];
}

// The scoring steps of the tiny-node kernels, from each candidate's rows in ascending code order:
// rowsOf(b * R + r) takes apart candidate b's rows 16 r .. 16 r + 15. Lanes past the node's m
// rows may hold anything: no boundary is scored there, and the prefix sums and class masks of a
// lane only reach back. Called in the loop over candidates, so that only one candidate's rows
// are taken apart at a time (few registers live).
// The boundaries are filtered to the near ties of the call's best (estimateScores).
template <int L, int B, int R, typename RowsOf, typename Scores>
__attribute__((always_inline)) inline void scoreTinyNodeRows(RowsOf rowsOf, int m,
                                                             const NodeClasses& node, double floor,
                                                             Scores* out) {
  using Mask = typename Scores::Mask;
  static_assert(16 * R <= 8 * int(sizeof(Mask)));
  const __m512i count0 = _mm512_loadu_si512(node.count);
  const __m512i count1 = L == 32 ? _mm512_loadu_si512(node.count + 16) : count0;
  const __m512i sumSq = _mm512_set1_epi32(int32_t(node.sumSq));
  const __m512d total = _mm512_set1_pd(double(node.total));
  const __m512d floorV = _mm512_set1_pd(floor);
  // A boundary after lane i: lane i + 1 is a row and its code differs.
  const Mask beforeLastRow = (Mask(1) << (m - 1)) - 1;
  __m512d largest = _mm512_set1_pd(-std::numeric_limits<double>::infinity());
#pragma GCC unroll 8
  for (int b = 0; b < B; ++b) {
    __m512i code[R], cls[R], draws[R], sameClassBefore[R], inc[R], weighted[R];
    __mmask16 plane[R][3];
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      const UnpackedKeys k = rowsOf(b * R + r);
      code[r] = k.code;
      cls[r] = k.cls;
      draws[r] = k.draws;
#pragma GCC unroll 3
      for (int bit = 0; bit < 3; ++bit)
        plane[r][bit] = k.plane[bit];
      // l: draws of the same class in earlier lanes of this register.
      sameClassBefore[r] = drawsOf(_mm512_conflict_epi32(cls[r]), plane[r]);
    }
    // ... and in every lower register.
#pragma GCC unroll 8
    for (int r = 1; r < R; ++r)
#pragma GCC unroll 8
      for (int lower = 0; lower < r; ++lower)
        sameClassBefore[r] = _mm512_add_epi32(
            sameClassBefore[r], drawsOf(sameClassIn(cls[lower], cls[r]), plane[lower]));
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      inc[r] = sumSqIncrement(draws[r], sameClassBefore[r]);
      const __m512i classCount = L == 16 ? _mm512_permutexvar_epi32(cls[r], count0)
                                         : _mm512_permutex2var_epi32(count0, cls[r], count1);
      weighted[r] = _mm512_mullo_epi32(draws[r], classCount);
    }
    __m512i nLeft[R], sumLeftSq[R], dot[R];
    prefixSums<R>(draws, nLeft);
    prefixSums<R>(inc, sumLeftSq);
    prefixSums<R>(weighted, dot);
    Scores& o = out[b];
    Mask boundary = 0, beaten = 0;
    ScoreParts parts[2 * R];
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      const __m512i following = r + 1 < R ? code[r + 1] : _mm512_setzero_si512();
      boundary |= Mask(_mm512_mask_cmpneq_epi32_mask(__mmask16(beforeLastRow >> (16 * r)), code[r],
                                                     _mm512_alignr_epi32(following, code[r], 1)))
                  << (16 * r);
      beaten |= Mask(scoreRegister(nLeft[r], sumLeftSq[r], dot[r], code[r], sumSq, total, floorV,
                                   parts + 2 * r, o.num + 16 * r, o.den + 16 * r, o.code + 16 * r))
                << (16 * r);
    }
    o.beatsFloor = boundary & beaten;
    largest = estimateScores<2 * R>(parts, o.beatsFloor, o.estimate, largest);
  }
  keepNearTies<2 * R, B>(largest, out);
}

// Per lane, its segment's lanes before it (bit j: lane j).
template <int S>
constexpr std::array<uint32_t, 16> earlierLanesOfSegment() {
  std::array<uint32_t, 16> bits{};
  for (int lane = 0; lane < 16; ++lane)
    bits[size_t(lane)] = ((1u << lane) - 1) & ~((1u << (lane - lane % S)) - 1);
  return bits;
}

// Inclusive prefix sum within each segment of S lanes.
template <int S>
__attribute__((always_inline)) inline __m512i segmentedPrefixSum(__m512i x) {
  const __m512i zero = _mm512_setzero_si512();
  const __m512i rowOfLane =
      _mm512_and_si512(_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
                       _mm512_set1_epi32(S - 1));
  x = _mm512_add_epi32(
      x, _mm512_maskz_alignr_epi32(_mm512_cmpge_epi32_mask(rowOfLane, _mm512_set1_epi32(1)), x,
                                   zero, 15));
  x = _mm512_add_epi32(
      x, _mm512_maskz_alignr_epi32(_mm512_cmpge_epi32_mask(rowOfLane, _mm512_set1_epi32(2)), x,
                                   zero, 14));
  if constexpr (S == 8)
    x = _mm512_add_epi32(
        x, _mm512_maskz_alignr_epi32(_mm512_cmpge_epi32_mask(rowOfLane, _mm512_set1_epi32(4)), x,
                                     zero, 12));
  return x;
}

// The scoring steps of the segmented kernels, from each register's segments of rows in ascending
// code order: rowsOf(g) takes register g apart (lane l: candidate g * 16 / S + l / S, its row
// l % S; lanes past the node's m rows of a segment may hold anything, as in scoreTinyNodeRows).
template <int L, int S, int G, typename RowsOf>
__attribute__((always_inline)) inline void scoreSegments(RowsOf rowsOf, int candidates, int m,
                                                         const NodeClasses& node, double floor,
                                                         TinySegmentScores* out) {
  static_assert(L == 16 || L == 32);
  static_assert(S == 4 || S == 8);
  static_assert(G >= 1 && G <= 4);
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i rowOfLane = _mm512_and_si512(lane, _mm512_set1_epi32(S - 1));
  static constexpr std::array<uint32_t, 16> earlier = earlierLanesOfSegment<S>();
  const __m512i earlierInSegment = _mm512_loadu_si512(earlier.data());
  const __m512i count0 = _mm512_loadu_si512(node.count);
  const __m512i count1 = L == 32 ? _mm512_loadu_si512(node.count + 16) : count0;
  const __m512i sumSq = _mm512_set1_epi32(int32_t(node.sumSq));
  const __m512d total = _mm512_set1_pd(double(node.total));
  const __m512d floorV = _mm512_set1_pd(floor);
  const __mmask16 beforeLastRow = _mm512_cmplt_epi32_mask(rowOfLane, _mm512_set1_epi32(m - 1));
  const uint64_t used = candidates * S >= 64 ? ~uint64_t(0) : (uint64_t(1) << (candidates * S)) - 1;
  uint64_t boundary = 0, beaten = 0;
  ScoreParts parts[2 * G];
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    const UnpackedKeys k = rowsOf(g);
    const __m512i sameClassBefore =
        drawsOf(_mm512_and_si512(_mm512_conflict_epi32(k.cls), earlierInSegment), k.plane);
    const __m512i classCount = L == 16 ? _mm512_permutexvar_epi32(k.cls, count0)
                                       : _mm512_permutex2var_epi32(count0, k.cls, count1);
    const __m512i nLeft = segmentedPrefixSum<S>(k.draws);
    const __m512i sumLeftSq = segmentedPrefixSum<S>(sumSqIncrement(k.draws, sameClassBefore));
    const __m512i dot = segmentedPrefixSum<S>(_mm512_mullo_epi32(k.draws, classCount));
    boundary |= uint64_t(_mm512_mask_cmpneq_epi32_mask(
                    beforeLastRow, k.code, _mm512_alignr_epi32(_mm512_setzero_si512(), k.code, 1)))
                << (16 * g);
    beaten |=
        uint64_t(scoreRegister(nLeft, sumLeftSq, dot, k.code, sumSq, total, floorV, parts + 2 * g,
                               out->num + 16 * g, out->den + 16 * g, out->code + 16 * g))
        << (16 * g);
  }
  boundary &= used;
  out->beatsFloor = boundary & beaten;
  const __m512d none = _mm512_set1_pd(-std::numeric_limits<double>::infinity());
  keepNearTies<2 * G, 1>(estimateScores<2 * G>(parts, out->beatsFloor, out->estimate, none), out);
}

}  // namespace
}  // namespace ta::detail

#pragma GCC diagnostic pop
