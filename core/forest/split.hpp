#pragma once
// The split-search kernels of the unweighted forest (internal to core/forest/forest.cpp; a header so
// the tests can check them against a brute-force search).
//
// All find, for one candidate column of one node, the best boundary "codes <= bin go left" by
// ranger's Gini form: score = sum_k l_k^2 / n_l + sum_k r_k^2 / n_r (larger is better). Counts
// are integers, the score is formed from exact doubles in one fixed order, so the kernels (and
// the generic weighted search in forest.cpp) choose the same boundary: only a strictly better
// score than `floor` is taken, ties go to the lower code.
//
// - sweepSortedKeys: the node's rows as 32-bit keys (code << 24 | class << 16 | draws), sorted
//   by code; one pass with O(1) updates per row. More than 32 classes, or huge nodes.
// - sweepHistogram(Avx2): the node's draws per (code, class) in int16 lanes; one pass over the
//   occupied codes with the left counts in SIMD registers (two pmaddwd give sum l^2 and
//   sum l*n). Nodes of more than 32 rows.
// - sweepRankedNodeAvx2: nodes of at most 32 rows, ranked by code and swept row by row.
// - scoreTinyNodeAvx512: with AVX-512, nodes of at most 64 rows (no row drawn more than 7
//   times), sorted in 1, 2 or 4 registers; every boundary scored at once from lane-parallel prefix
//   sums, several candidate columns per call. scoreSegmentedTinyNodeAvx512: the same for nodes of
//   at most 8 rows, 2 or 4 candidates a register.
// - scorePresortedTinyNodeAvx512, scorePresortedSegmentsAvx512: the same two for the trees of
//   forests of at most 128 rows (PresortedTree), whose columns come sorted: no gather, no sort.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "core/forest/binning.hpp"
#include "core/isa.hpp"
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace ta::detail {

constexpr int kKeyCodeShift = 24;
constexpr int kKeyClassShift = 16;
constexpr uint32_t kKeyDrawsMask = 0xFFFF;

// Histogram rows: one per 8-bit code plus kEmptyCode, a row that is always zero.
constexpr int kEmptyCode = 256;
constexpr int kHistogramRows = 257;
// The occupied codes' lists end in this many kEmptyCode entries (the sweeps take codes in
// groups of 4 or 8). A list takes kOccupiedListSize slots: listOccupiedOfSeenAvx512 stores 32
// codes at a time.
constexpr int kOccupiedPadding = 8;
constexpr int kOccupiedListSize = 256 + 32;

struct NodeClasses {
  const int32_t* count;  // per class, zero padded to the kernel's lane count
  int64_t total;         // sum of counts (bootstrap draws in the node)
  int64_t sumSq;         // sum of squared counts
};

struct Boundary {
  double score;
  int bin;  // -1: no boundary better than the floor
};

// A boundary with score num / den against the best so far.
inline bool beatsScore(double num, double den, double& bestScore) {
  if (!(num > bestScore * den)) return false;
  bestScore = num / den;
  return true;
}

// One boundary's score, in the one order every kernel uses.
inline bool improves(int64_t sumLeftSq, int64_t dot, int64_t nLeft, const NodeClasses& node,
                     double& bestScore) {
  // sum_k (n_k - l_k)^2 = sumSq - 2 sum_k n_k l_k + sum_k l_k^2
  const double sumLeft = double(sumLeftSq);
  const double sumRight = double(node.sumSq - 2 * dot + sumLeftSq);
  const double left = double(nLeft);
  const double right = double(node.total) - left;
  return beatsScore(sumLeft * right + sumRight * left, left * right, bestScore);
}

// `left` has a slot per class and is all zero on entry; it is left dirty (the caller re-zeroes).
inline Boundary sweepSortedKeys(const uint32_t* keys, uint32_t m, const NodeClasses& node,
                                int64_t* left, double floor) {
  Boundary best{floor, -1};
  int64_t sumLeftSq = 0, dot = 0, nLeft = 0;
  for (uint32_t q = 0; q + 1 < m; ++q) {
    const uint32_t key = keys[q];
    const uint32_t cls = (key >> kKeyClassShift) & 0xFF;
    const int64_t w = key & kKeyDrawsMask;
    const int64_t l = left[cls];
    left[cls] = l + w;
    sumLeftSq += w * (2 * l + w);
    dot += w * node.count[cls];
    nLeft += w;
    if (((key ^ keys[q + 1]) >> kKeyCodeShift) != 0 &&
        improves(sumLeftSq, dot, nLeft, node, best.score))
      best.bin = int(key >> kKeyCodeShift);
  }
  return best;
}

// The occupied codes of a node's candidate column, ascending, padded with kEmptyCode to a
// multiple of 8 (codes needs 256 + kOccupiedPadding slots); returns how many are real.
// From a bitmap of the occupied codes (built while scattering; for few rows per bin):
inline int listOccupied(const uint64_t occupied[4], uint16_t* codes) {
  int n = 0;
  for (int word = 0; word < 4; ++word)
    for (uint64_t bits = occupied[word]; bits != 0; bits &= bits - 1)
      codes[n++] = uint16_t(word * 64 + __builtin_ctzll(bits));
  for (int i = 0; i < kOccupiedPadding; ++i)
    codes[n + i] = kEmptyCode;
  return n;
}

// From the draws per code (a scan of the first `bins` codes; for several rows per bin, where it
// is cheaper than a bitmap update per row).
inline int listOccupied(const int32_t* binDraws, int bins, uint16_t* codes) {
  int n = 0;
  for (int b = 0; b < bins; ++b) {
    codes[n] = uint16_t(b);
    n += binDraws[b] != 0;
  }
  for (int i = 0; i < kOccupiedPadding; ++i)
    codes[n + i] = kEmptyCode;
  return n;
}

// hist[code * L + class]: draws (int16); binDraws[code]: their sum; codes[0..n): the occupied
// codes ascending (listOccupied). Zeroes what it reads, so the caller's buffers are all zero
// again afterwards. The node total must be <= 32767 (int16 lanes; the pmaddwd sums stay below
// 2^31).
template <int L>
Boundary sweepHistogram(int16_t* hist, int32_t* binDraws, const uint16_t* codes, int n,
                        const NodeClasses& node, double floor) {
  static_assert(L % 8 == 0);
  Boundary best{floor, -1};
  int64_t nLeft = 0;
#if defined(__SSE2__)
  constexpr int V = L / 8;
  __m128i left[V], count[V];
  for (int v = 0; v < V; ++v) {
    left[v] = _mm_setzero_si128();
    alignas(16) int16_t c[8];
    for (int i = 0; i < 8; ++i)
      c[i] = int16_t(node.count[8 * v + i]);
    count[v] = _mm_load_si128(reinterpret_cast<const __m128i*>(c));
  }
#else
  int32_t left[L] = {};
#endif
  for (int i = 0; i < n; ++i) {
    const int b = codes[i];
    nLeft += binDraws[b];
    binDraws[b] = 0;
    int16_t* h = hist + b * L;
#if defined(__SSE2__)
    __m128i* hv = reinterpret_cast<__m128i*>(h);
    __m128i sq = _mm_setzero_si128(), dt = _mm_setzero_si128();
    for (int v = 0; v < V; ++v) {
      left[v] = _mm_add_epi16(left[v], _mm_loadu_si128(hv + v));
      _mm_storeu_si128(hv + v, _mm_setzero_si128());
      sq = _mm_add_epi32(sq, _mm_madd_epi16(left[v], left[v]));
      dt = _mm_add_epi32(dt, _mm_madd_epi16(left[v], count[v]));
    }
    if (nLeft == node.total) continue;  // the last code: no boundary after it
    // [sq0+sq2, sq1+sq3, dt0+dt2, dt1+dt3], then pairwise: lane 0 = sum sq, lane 2 = sum dt.
    __m128i s = _mm_add_epi32(_mm_unpacklo_epi64(sq, dt), _mm_unpackhi_epi64(sq, dt));
    s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xB1));
    const int64_t sumLeftSq = _mm_cvtsi128_si32(s);
    const int64_t dot = _mm_cvtsi128_si32(_mm_unpackhi_epi64(s, s));
#else
    int64_t sumLeftSq = 0, dot = 0;
    for (int c = 0; c < L; ++c) {
      left[c] += h[c];
      h[c] = 0;
      sumLeftSq += int64_t(left[c]) * left[c];
      dot += int64_t(left[c]) * node.count[c];
    }
    if (nLeft == node.total) continue;
#endif
    if (improves(sumLeftSq, dot, nLeft, node, best.score)) best.bin = b;
  }
  return best;
}

#if defined(__x86_64__) && defined(__GNUC__)
#define TA_HAVE_AVX2_KERNEL 1
// 16 of a node's int32 class counts (<= 32767) as int16 lanes, in order.
__attribute__((target("avx2"), always_inline)) inline __m256i countsAvx2(const int32_t* count) {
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
__attribute__((target("avx2"), always_inline)) inline ScoreConstants startSweepAvx2(
    const NodeClasses& node, __m256i* left, __m256i* count) {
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
// operations as improves(), no FMA in this target: the same rounding), and only when a lane beats
// the best are the four re-scored one by one with improves(), so the result is exactly the
// sequential one (a lane that does not beat the older, lower best cannot beat a later one).
struct FourScores {
  __m128i sumLeftSqI, dotI;
  __m256d num, den;
};
// The scores of four boundaries: sq[j], dt[j] hold boundary j's sum l^2 and sum l*n in 8 int32
// lanes, nLeftI its left draws. As improves(): every integer here is below 2^53, so exact in a
// double, and the double operations are improves()'s.
__attribute__((target("avx2"), always_inline)) inline FourScores fourScoresAvx2(
    const __m256i* sq, const __m256i* dt, __m128i nLeftI, const ScoreConstants& k) {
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
__attribute__((target("avx2"), always_inline)) inline void scoreFourAvx2(
    const __m256i* sq, const __m256i* dt, __m128i nLeftI, uint32_t lanes, BinOf binOf,
    const NodeClasses& node, const ScoreConstants& k, Boundary& best) {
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
__attribute__((target("avx2"), always_inline)) inline int32_t addCodeAvx2(
    int b, int16_t* hist, int32_t* binDraws, __m256i* left, const __m256i* count, int32_t& nLeft,
    __m256i& sq, __m256i& dt) {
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
__attribute__((target("avx2"))) inline int nearLargestScores(const SweepScores& s, int n,
                                                             __m256d largest4, double floor,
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
__attribute__((target("avx2"))) inline Boundary takeNearLargest(const SweepScores& s,
                                                                const uint16_t* codes, int n,
                                                                __m256d largest, double floor) {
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

// The same sweep with 16 int16 lanes per AVX2 register (chosen at run time, see cpuHasAvx2), in
// two passes without a data-dependent branch. The first scores the occupied codes' boundaries four
// at a time (the same double operations as improves(), no FMA in this target: the same rounding)
// and keeps their largest quotient; the second takes, in order, only the boundaries near it
// (nearLargestScores), so the result is exactly the sequential one. (Taking each record as the
// sweep met it cost a mispredicted branch and a division on the chain: on a node's first
// candidate, about every other group of four held one.) The codes come padded to a multiple of
// 4 with the always-empty code kEmptyCode. hist and binDraws need kHistogramRows rows (the last
// one zero).
template <int L>
__attribute__((target("avx2"))) Boundary sweepHistogramAvx2(int16_t* hist, int32_t* binDraws,
                                                            const uint16_t* codes, int n,
                                                            const NodeClasses& node, double floor) {
  static_assert(L % 16 == 0);
  constexpr int V = L / 16;
  __m256i left[V], count[V];
  const ScoreConstants k = startSweepAvx2<V>(node, left, count);
  SweepScores s;
  // With nLeft == total (the last code and the padding) num = den = 0: a NaN quotient, which
  // max_pd (it returns its second operand) and the >= compares pass over.
  __m256d largest = _mm256_set1_pd(-std::numeric_limits<double>::infinity());
  int32_t nLeft = 0;
  for (int i = 0; i < n; i += 4) {
    __m256i sq[4], dt[4];
    const int32_t n0 = addCodeAvx2<L>(codes[i], hist, binDraws, left, count, nLeft, sq[0], dt[0]);
    const int32_t n1 =
        addCodeAvx2<L>(codes[i + 1], hist, binDraws, left, count, nLeft, sq[1], dt[1]);
    const int32_t n2 =
        addCodeAvx2<L>(codes[i + 2], hist, binDraws, left, count, nLeft, sq[2], dt[2]);
    const int32_t n3 =
        addCodeAvx2<L>(codes[i + 3], hist, binDraws, left, count, nLeft, sq[3], dt[3]);
    const FourScores f = fourScoresAvx2(sq, dt, _mm_setr_epi32(n0, n1, n2, n3), k);
    const __m256d quotient = _mm256_div_pd(f.num, f.den);
    _mm256_store_pd(s.num + i, f.num);
    _mm256_store_pd(s.den + i, f.den);
    _mm256_store_pd(s.quotient + i, quotient);
    largest = _mm256_max_pd(quotient, largest);
  }
  return takeNearLargest(s, codes, n, largest, floor);
}

// listOccupied(binDraws, bins, codes) with 8 codes per step: a compare gives an 8-bit mask of
// the occupied ones, and a table maps each mask to its set positions (left-packed).
struct PackedPositions {
  alignas(16) uint8_t at[256][8];
  uint8_t count[256];
  constexpr PackedPositions() : at(), count() {
    for (int mask = 0; mask < 256; ++mask) {
      int n = 0;
      for (int bit = 0; bit < 8; ++bit)
        if (mask >> bit & 1) at[mask][n++] = uint8_t(bit);
      count[mask] = uint8_t(n);
    }
  }
};
inline constexpr PackedPositions kPackedPositions{};

__attribute__((target("avx2"))) inline int listOccupiedAvx2(const int32_t* binDraws, int bins,
                                                            uint16_t* codes) {
  int n = 0;
  const __m256i zero = _mm256_setzero_si256();
  for (int b = 0; b < bins; b += 8) {  // binDraws has kHistogramRows >= 256 + 1 entries
    const __m256i draws = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(binDraws + b));
    int mask = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(draws, zero)));
    if (bins - b < 8) mask &= (1 << (bins - b)) - 1;
    const __m128i at = _mm_cvtepu8_epi16(
        _mm_loadl_epi64(reinterpret_cast<const __m128i*>(kPackedPositions.at[mask])));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(codes + n),
                     _mm_add_epi16(at, _mm_set1_epi16(int16_t(b))));
    n += kPackedPositions.count[mask];
  }
  for (int i = 0; i < kOccupiedPadding; ++i)
    codes[n + i] = kEmptyCode;
  return n;
}

// The occupied codes from a byte per code (0xFF: occupied, else 0), 32 codes a step, for the
// sweeps that do not take binDraws; zeroes the bytes (seen has 256 + 32 of them).
__attribute__((target("avx2"))) inline int listOccupiedOfSeen(uint8_t* seen, int bins,
                                                              uint16_t* codes) {
  int n = 0;
  for (int b = 0; b < bins; b += 32) {
    __m256i* at = reinterpret_cast<__m256i*>(seen + b);
    uint32_t mask = uint32_t(_mm256_movemask_epi8(_mm256_loadu_si256(at)));
    _mm256_storeu_si256(at, _mm256_setzero_si256());
    if (bins - b < 32) mask &= (1u << (bins - b)) - 1;
    for (int k = 0; k < 4; ++k) {
      const uint32_t part = mask >> (8 * k) & 0xFF;
      const __m128i positions = _mm_cvtepu8_epi16(
          _mm_loadl_epi64(reinterpret_cast<const __m128i*>(kPackedPositions.at[part])));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(codes + n),
                       _mm_add_epi16(positions, _mm_set1_epi16(int16_t(b + 8 * k))));
      n += kPackedPositions.count[part];
    }
  }
  for (int i = 0; i < kOccupiedPadding; ++i)
    codes[n + i] = kEmptyCode;
  return n;
}

// Nodes of at most kRankedSweepMaxRows rows skip the histogram: the rows are ranked by code (each
// key compared with all others in two registers, no branch), then swept in that order, each row
// adding its own class vector (rowClasses[q]: draws in its class's lane) to the left counts; a row
// is a boundary when the next row's code differs. The same boundaries, integers and improves()
// order as the histogram sweep, without scattering, listing occupied codes, or their mispredicted
// loops.
constexpr int kRankedSweepMaxRows = 32;

// keys[q] = code << 8 | q for q < m (m <= kRankedSweepMaxRows; keys has kRankedSweepMaxRows slots,
// the rest ignored); rowClasses: kRankedSweepMaxRows + 1 vectors of L int16 lanes, row q's draws in
// its class's lane, the last row all zero; draws[q]: row q's draws, draws[kRankedSweepMaxRows] = 0.
template <int L>
__attribute__((target("avx2"))) Boundary sweepRankedNodeAvx2(const uint16_t* keys, int m,
                                                             const int16_t* rowClasses,
                                                             const int32_t* draws,
                                                             const NodeClasses& node,
                                                             double floor) {
  static_assert(L % 16 == 0);
  constexpr int V = L / 16;
  const __m256i lane = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m256i lane16 = _mm256_add_epi16(lane, _mm256_set1_epi16(16));
  const __m256i rows = _mm256_set1_epi16(int16_t(m));
  // Rank sort, in signed 16-bit compares (sign bit flipped); keys past m become the largest key,
  // so they never count as smaller than a row's key.
  const __m256i sign = _mm256_set1_epi16(int16_t(0x8000));
  const __m256i largest = _mm256_set1_epi16(0x7FFF);
  alignas(32) uint16_t flipped[kRankedSweepMaxRows];
  const __m256i k0 = _mm256_blendv_epi8(
      largest, _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(keys)), sign),
      _mm256_cmpgt_epi16(rows, lane));
  const __m256i k1 = _mm256_blendv_epi8(
      largest,
      _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(keys + 16)), sign),
      _mm256_cmpgt_epi16(rows, lane16));
  _mm256_store_si256(reinterpret_cast<__m256i*>(flipped), k0);
  _mm256_store_si256(reinterpret_cast<__m256i*>(flipped + 16), k1);
  alignas(32) uint16_t sorted[kRankedSweepMaxRows + 8];
  // rank[i] = how many keys are smaller than key i: all 16 (or 32) ranks at once, one broadcast
  // key per step. A fixed trip count per size class: few mispredicted loop exits.
  __m256i rank0 = _mm256_setzero_si256(), rank1 = _mm256_setzero_si256();
  const int ranked = m <= 8 ? 8 : m <= 16 ? 16 : kRankedSweepMaxRows;
  if (ranked <= 16) {
    for (int j = 0; j < ranked; ++j)
      rank0 =
          _mm256_sub_epi16(rank0, _mm256_cmpgt_epi16(k0, _mm256_set1_epi16(int16_t(flipped[j]))));
  } else {
    for (int j = 0; j < kRankedSweepMaxRows; ++j) {
      const __m256i k = _mm256_set1_epi16(int16_t(flipped[j]));
      rank0 = _mm256_sub_epi16(rank0, _mm256_cmpgt_epi16(k0, k));
      rank1 = _mm256_sub_epi16(rank1, _mm256_cmpgt_epi16(k1, k));
    }
  }
  alignas(32) uint16_t rankOf[kRankedSweepMaxRows];
  _mm256_store_si256(reinterpret_cast<__m256i*>(rankOf), rank0);
  _mm256_store_si256(reinterpret_cast<__m256i*>(rankOf + 16), rank1);
  for (int q = 0; q < ranked; ++q)  // past m: the largest key, ranked m, under the sentinel
    sorted[rankOf[q]] = uint16_t(flipped[q] ^ 0x8000);
  for (int i = 0; i < 8; ++i)
    sorted[m + i] = uint16_t(kRankedSweepMaxRows);  // code 0, the zero row: adds nothing
  // Boundary after sorted row r: r + 1 < m and the next row's code differs. Bit r of `boundary`.
  const __m256i before = _mm256_set1_epi16(int16_t(m - 1));
  const __m256i s0 = _mm256_load_si256(reinterpret_cast<const __m256i*>(sorted));
  const __m256i n0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sorted + 1));
  const __m256i s1 = _mm256_load_si256(reinterpret_cast<const __m256i*>(sorted + 16));
  const __m256i n1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sorted + 17));
  const __m256i b0 =
      _mm256_andnot_si256(_mm256_cmpeq_epi16(_mm256_srli_epi16(s0, 8), _mm256_srli_epi16(n0, 8)),
                          _mm256_cmpgt_epi16(before, lane));
  const __m256i b1 =
      _mm256_andnot_si256(_mm256_cmpeq_epi16(_mm256_srli_epi16(s1, 8), _mm256_srli_epi16(n1, 8)),
                          _mm256_cmpgt_epi16(before, lane16));
  // Pack to bytes (per 128-bit half: b0 lo, b1 lo, b0 hi, b1 hi), reorder to 0..31, one bit each.
  const uint32_t boundary =
      uint32_t(_mm256_movemask_epi8(_mm256_permute4x64_epi64(_mm256_packs_epi16(b0, b1), 0xD8)));

  Boundary best{floor, -1};
  __m256i left[V], count[V];
  const ScoreConstants k = startSweepAvx2<V>(node, left, count);
  int32_t nLeft = 0;
  for (int r = 0; r < m; r += 4) {
    __m256i sq[4], dt[4];
    alignas(16) int32_t nLeftOf[4];
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j) {
      const int q = sorted[r + j] & 0xFF;
      const __m256i* row = reinterpret_cast<const __m256i*>(rowClasses + q * L);
      nLeft += draws[q];
      sq[j] = dt[j] = _mm256_setzero_si256();
      for (int v = 0; v < V; ++v) {
        left[v] = _mm256_add_epi16(left[v], _mm256_loadu_si256(row + v));
        sq[j] = _mm256_add_epi32(sq[j], _mm256_madd_epi16(left[v], left[v]));
        dt[j] = _mm256_add_epi32(dt[j], _mm256_madd_epi16(left[v], count[v]));
      }
      nLeftOf[j] = nLeft;
    }
    scoreFourAvx2(
        sq, dt, _mm_load_si128(reinterpret_cast<const __m128i*>(nLeftOf)), boundary >> r & 15,
        [&](int j) { return int(sorted[r + j] >> 8); }, node, k, best);
  }
  return best;
}

inline bool cpuHasAvx2() {
  return isaLevel() >= Isa::Avx2;
}

// Nodes of at most kTinyNodeMaxRows rows, none drawn more than kTinyNodeMaxDraws times, with
// AVX-512 (chosen at run time, see cpuHasAvx512): no histogram and no scattered stores; one
// register per 16 rows of a candidate column, and B candidate columns of the node at once, their
// instructions interleaved: one candidate is a single chain of dependent steps, too long for the
// CPU to overlap with the next one on its own.
// - The rows' keys code << 24 | class << 16 | draws (the code gathered from the column, the rest
//   from classDraws) are sorted in one, two or four registers by a bitonic network.
// - In that order, every position's left draws, sum l^2 and sum l*n are prefix sums over lanes:
//   a row adds w to the draws, w (2 l + w) to sum l^2 and w n_c to sum l*n, where l is the draws
//   of its class in the earlier rows, read from vpconflictd's mask of those rows (summed by the
//   bit planes of w, hence the bound on the draws). With several registers, each one's rows find
//   their class in every lower one by vpconflictd on each pair of 8-lane halves.
// - The scores are improves()'s double operations, 8 lanes at a time, compared with the floor
//   and kept as improves() rounds them; bestTinyNodeBoundary() (or the forest's loop over a
//   batch) then takes, in order, only the boundaries that beat it, as improves() would. A
//   boundary that does not beat a lower floor cannot beat a higher best, so the result is the
//   sequential one, also for candidates scored against an earlier floor. Of those, a call keeps
//   only the near ties of its best (estimateScores): the same last record, in a few lanes.
// Each column must be readable 3 bytes past every row (BinnedData pads its codes).
constexpr int kTinyNodeMaxRows = 64;
constexpr uint32_t kTinyNodeMaxDraws = 7;

// One candidate column's boundaries, in ascending code order (lane i: codes <= code[i] go left),
// in a node of at most Lanes rows.
__extension__ using Uint128 = unsigned __int128;
template <int Lanes>
struct BoundaryScores {
  using Mask = std::conditional_t<(Lanes > 64), Uint128, uint64_t>;  // a bit per lane
  alignas(64) double num[Lanes];  // improves()'s numerator and denominator, as it rounds them
  alignas(64) double den[Lanes];
  alignas(64) int32_t code[Lanes];
  alignas(64) double estimate[Lanes];  // of num / den (estimateScores)
  Mask beatsFloor;  // the boundary lanes that beat the floor they were scored with and can be the
                    // call's last record (estimateScores)
};
using TinyNodeScores = BoundaryScores<kTinyNodeMaxRows>;
// Nodes of 65 to 127 rows of a presorted tree (scorePresortedWideNodeAvx512).
constexpr int kWideNodeLanes = 128;
using WideNodeScores = BoundaryScores<kWideNodeLanes>;

inline Boundary bestTinyNodeBoundary(const TinyNodeScores& s, const NodeClasses& node,
                                     double floor) {
  Boundary best{floor, -1};
  for (uint64_t lanes = s.beatsFloor; lanes != 0; lanes &= lanes - 1) {
    const int i = __builtin_ctzll(lanes);
    if (beatsScore(s.num[i], s.den[i], best.score)) best.bin = s.code[i];
  }
  return best;
}

// GCC 12's AVX-512 headers self-initialise their "undefined" registers, which -Wuninitialized
// reports at every inlined use.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#define TA_AVX512_TARGET target("avx512f,avx512cd,avx512bw,avx512dq,avx512vl,avx512vpopcntdq")

// One step of the bitonic network on the R registers (16 R keys) of each of B candidates,
// v[b * R + r]: keys exchange with the key J apart; in blocks sorted ascending (descending where
// bit Down of the key's position is set; Down = 0: all ascending), the upper one keeps the larger.
template <int J, int Down, int B, int R>
__attribute__((TA_AVX512_TARGET, always_inline)) inline void bitonicStep(__m512i* v) {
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
__attribute__((TA_AVX512_TARGET, always_inline)) inline void bitonicMerge(__m512i* v) {
  bitonicStep<J, Down, B, R>(v);
  if constexpr (J > 1) bitonicMerge<J / 2, Down, B, R>(v);
}

// Sorts every block of Top keys ascending (Top = 16 R: each candidate's keys; less: segments of
// one register): blocks of 2, 4, ... up to Top keys merged in turn, the last one ascending.
template <int B, int R, int Top = 16 * R, int K = 2>
__attribute__((TA_AVX512_TARGET, always_inline)) inline void sortKeys(__m512i* v) {
  bitonicMerge<K / 2, (K < Top ? K : 0), B, R>(v);
  if constexpr (K < Top) sortKeys<B, R, Top, 2 * K>(v);
}

// Inclusive prefix sum over the 16 int32 lanes.
__attribute__((TA_AVX512_TARGET, always_inline)) inline __m512i prefixSum(__m512i x) {
  const __m512i zero = _mm512_setzero_si512();
  x = _mm512_add_epi32(x, _mm512_alignr_epi32(x, zero, 15));
  x = _mm512_add_epi32(x, _mm512_alignr_epi32(x, zero, 14));
  x = _mm512_add_epi32(x, _mm512_alignr_epi32(x, zero, 12));
  return _mm512_add_epi32(x, _mm512_alignr_epi32(x, zero, 8));
}

// The prefix sum over R registers: each one starts from the last lane of the one before.
template <int R>
__attribute__((TA_AVX512_TARGET, always_inline)) inline void prefixSums(const __m512i* x,
                                                                        __m512i* sum) {
  sum[0] = prefixSum(x[0]);
#pragma GCC unroll 8
  for (int r = 1; r < R; ++r)
    sum[r] = _mm512_add_epi32(prefixSum(x[r]),
                              _mm512_permutexvar_epi32(_mm512_set1_epi32(15), sum[r - 1]));
}

// Per lane of `upper`, the lanes of `lower` with the same class (bit j: lane j of lower): in
// lanes 8-15 of vpconflictd over (8 lower lanes, 8 upper lanes), bits 0-7 are those lower lanes.
__attribute__((TA_AVX512_TARGET, always_inline)) inline __m512i sameClassIn(__m512i lower,
                                                                            __m512i upper) {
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
__attribute__((TA_AVX512_TARGET, always_inline)) inline __m512i drawsOf(__m512i rows,
                                                                        const __mmask16* plane) {
  __m512i sum[3];
#pragma GCC unroll 3
  for (int bit = 0; bit < 3; ++bit)
    sum[bit] = _mm512_slli_epi32(
        _mm512_popcnt_epi32(_mm512_and_si512(rows, _mm512_broadcastmw_epi32(plane[bit]))), bit);
  return _mm512_add_epi32(_mm512_add_epi32(sum[0], sum[1]), sum[2]);
}

// improves()'s numerator and denominator of 8 positions' scores. The explicitly rounded
// operations keep the compiler from fusing them (AVX-512 implies FMA).
struct ScoreParts {
  __m512d num, den;
};
constexpr int kNearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
__attribute__((TA_AVX512_TARGET, always_inline)) inline ScoreParts scoreParts(__m256i nLeftI,
                                                                              __m256i sumLeftSqI,
                                                                              __m256i sumRightI,
                                                                              __m512d total) {
  const __m512d left = _mm512_cvtepi32_pd(nLeftI);
  const __m512d right = _mm512_sub_round_pd(total, left, kNearest);
  const __m512d num = _mm512_add_round_pd(
      _mm512_mul_round_pd(_mm512_cvtepi32_pd(sumLeftSqI), right, kNearest),
      _mm512_mul_round_pd(_mm512_cvtepi32_pd(sumRightI), left, kNearest), kNearest);
  return {num, _mm512_mul_round_pd(left, right, kNearest)};
}

__attribute__((TA_AVX512_TARGET, always_inline)) inline __mmask8 beats(const ScoreParts& s,
                                                                       __m512d floor) {
  return _mm512_cmp_pd_mask(s.num, _mm512_mul_round_pd(floor, s.den, kNearest), _CMP_GT_OQ);
}

// 16 lanes' numerators and denominators.
__attribute__((TA_AVX512_TARGET, always_inline)) inline void storeScores(const ScoreParts* parts,
                                                                         double* num, double* den) {
  _mm512_store_pd(num, parts[0].num);
  _mm512_store_pd(num + 8, parts[1].num);
  _mm512_store_pd(den, parts[0].den);
  _mm512_store_pd(den + 8, parts[1].den);
}

// Sums of the 8 int32 lanes of each of four codes' vectors, two codes a register (lanes 0-7 and
// 8-15 of a and of b): a register of 4 partial sums a code, codes in the order a's, b's.
__attribute__((TA_AVX512_TARGET, always_inline)) inline __m512i pairSums(__m512i a, __m512i b) {
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
  return _mm512_add_epi32(_mm512_permutex2var_epi32(a, even, b),
                          _mm512_permutex2var_epi32(a, odd, b));
}

// sweepHistogramAvx2's two passes with AVX-512, 16 classes, 8 codes a group: two codes' left
// counts in one register for the pmaddwd, the sums reduced by lane permutes (no phaddd), the
// scores in 8 double lanes (scoreParts: the same operations as improves()). The left draws are
// the sum of the left counts' lanes, so binDraws is not read: the caller leaves it zero, and
// lists the occupied codes another way (listOccupiedOfSeen). The codes come padded to a multiple
// of 8 with kEmptyCode.
template <int L>
__attribute__((TA_AVX512_TARGET)) Boundary sweepHistogramAvx512(int16_t* hist, int32_t*,
                                                                const uint16_t* codes, int n,
                                                                const NodeClasses& node,
                                                                double floor) {
  static_assert(L == 16, "one register of int16 lanes a code");
  const __m256i count = countsAvx2(node.count);
  const __m512i countPair = _mm512_broadcast_i64x4(count);
  const __m512d total = _mm512_set1_pd(double(node.total));
  const __m256i sumSq = _mm256_set1_epi32(int32_t(node.sumSq));  // < 2^30: int32 is exact
  SweepScores s;
  __m512d largest = _mm512_set1_pd(-std::numeric_limits<double>::infinity());
  __m256i left = _mm256_setzero_si256();
  const __m512i ones = _mm512_set1_epi16(1);
  for (int i = 0; i < n; i += 8) {
    __m512i nl[4], sq[4], dt[4];
#pragma GCC unroll 4
    for (int pair = 0; pair < 4; ++pair) {
      __m256i both[2];
      for (int j = 0; j < 2; ++j) {
        const int b = codes[i + 2 * pair + j];
        __m256i* row = reinterpret_cast<__m256i*>(hist + b * L);
        left = _mm256_add_epi16(left, _mm256_loadu_si256(row));
        _mm256_storeu_si256(row, _mm256_setzero_si256());
        both[j] = left;
      }
      const __m512i lefts = _mm512_inserti64x4(_mm512_castsi256_si512(both[0]), both[1], 1);
      nl[pair] = _mm512_madd_epi16(lefts, ones);
      sq[pair] = _mm512_madd_epi16(lefts, lefts);
      dt[pair] = _mm512_madd_epi16(lefts, countPair);
    }
    // Four partial sums a code, then two, then sum l^2 of the 8 codes in lanes 0-7 and
    // sum l*n in lanes 8-15 (and sum l in both halves of the other).
    const __m512i nlTwo = pairSums(pairSums(nl[0], nl[1]), pairSums(nl[2], nl[3]));
    const __m512i sqTwo = pairSums(pairSums(sq[0], sq[1]), pairSums(sq[2], sq[3]));
    const __m512i dtTwo = pairSums(pairSums(dt[0], dt[1]), pairSums(dt[2], dt[3]));
    const __m512i sums = pairSums(sqTwo, dtTwo);
    const __m256i sumLeftSq = _mm512_castsi512_si256(sums);
    const __m256i dot = _mm512_extracti64x4_epi64(sums, 1);
    const __m256i sumRight =
        _mm256_add_epi32(_mm256_sub_epi32(sumSq, _mm256_add_epi32(dot, dot)), sumLeftSq);
    const __m256i nLefts = _mm512_castsi512_si256(pairSums(nlTwo, nlTwo));
    const ScoreParts parts = scoreParts(nLefts, sumLeftSq, sumRight, total);
    const __m512d quotient = _mm512_div_round_pd(parts.num, parts.den, kNearest);
    _mm512_store_pd(s.num + i, parts.num);
    _mm512_store_pd(s.den + i, parts.den);
    _mm512_store_pd(s.quotient + i, quotient);
    largest = _mm512_max_pd(quotient, largest);
  }
  const __m256d largest4 =
      _mm256_max_pd(_mm512_castpd512_pd256(largest), _mm512_extractf64x4_pd(largest, 1));
  return takeNearLargest(s, codes, n, largest4, floor);
}

// A register of sorted keys code << 24 | class << 16 | draws, taken apart; plane[bit]: the lanes
// whose draws have that bit set (for drawsOf).
struct UnpackedKeys {
  __m512i code, cls, draws;
  __mmask16 plane[3];
};
__attribute__((TA_AVX512_TARGET, always_inline)) inline UnpackedKeys unpackKeys(__m512i keys) {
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
__attribute__((TA_AVX512_TARGET, always_inline)) inline __m512i sumSqIncrement(
    __m512i draws, __m512i sameClassBefore) {
  return _mm512_mullo_epi32(
      draws, _mm512_add_epi32(_mm512_add_epi32(sameClassBefore, sameClassBefore), draws));
}

// One register's 16 positions scored (parts[0..1]) and stored (num, den, code: 16 lanes each);
// returns the lanes whose score beats the floor.
__attribute__((TA_AVX512_TARGET, always_inline)) inline uint32_t scoreRegister(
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
__attribute__((TA_AVX512_TARGET, always_inline)) inline __m512d estimateScores(
    const ScoreParts* parts, Mask lanes, double* estimate, __m512d largest) {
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
__attribute__((TA_AVX512_TARGET, always_inline)) inline Mask nearLargest(const double* estimate,
                                                                         double largest,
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
__attribute__((TA_AVX512_TARGET, always_inline)) inline void keepNearTies(__m512d largest,
                                                                          Scores* out) {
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
__attribute__((TA_AVX512_TARGET, always_inline)) inline void scoreTinyNodeRows(
    RowsOf rowsOf, int m, const NodeClasses& node, double floor, Scores* out) {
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

// Scores B candidate columns of one node of m <= Rows (16, 32, 48 or 64) rows: cols[b]; idx[0..m):
// the node's rows; classDraws[q] = class << 16 | draws of row idx[q]; node.count has L (16 or 32)
// zero-padded lanes. 48 rows sort in four registers (the network's width is a power of two), the
// fourth all padding, and score in three.
template <int L, int B, int Rows>
__attribute__((TA_AVX512_TARGET)) void scoreTinyNodeAvx512(const uint8_t* const* cols,
                                                           const uint32_t* idx,
                                                           const uint32_t* classDraws, int m,
                                                           const NodeClasses& node, double floor,
                                                           TinyNodeScores* out) {
  static_assert(L == 16 || L == 32);
  static_assert(Rows == 16 || Rows == 32 || Rows == 48 || Rows == 64);
  constexpr int R = Rows == 48 ? 4 : Rows / 16, Scored = Rows / 16;
  const uint64_t rowMask = m >= 64 ? ~uint64_t(0) : (uint64_t(1) << m) - 1;
  const __m512i byteMask = _mm512_set1_epi32(0xFF);
  // Lanes past m sort last (above any real key: their class is 0xFF) and carry no draws.
  const __m512i padding = _mm512_set1_epi32(int32_t(0xFFFF0000u));
  __mmask16 rows[R];
  __m512i index[R], payload[R];
#pragma GCC unroll 8
  for (int r = 0; r < Scored; ++r) {
    rows[r] = __mmask16(rowMask >> (16 * r));
    index[r] = _mm512_maskz_loadu_epi32(rows[r], idx + 16 * r);
    payload[r] = _mm512_maskz_loadu_epi32(rows[r], classDraws + 16 * r);
  }
  __m512i sorted[B * R];
#pragma GCC unroll 16
  for (int i = 0; i < B * R; ++i) {
    const int b = i / R, r = i % R;
    if (r >= Scored) {
      sorted[i] = padding;
      continue;
    }
    const __m512i codes = _mm512_and_si512(
        _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), rows[r], index[r], cols[b], 1),
        byteMask);
    sorted[i] = _mm512_mask_or_epi32(padding, rows[r], _mm512_slli_epi32(codes, 24), payload[r]);
  }
  sortKeys<B, R>(sorted);
  const auto rowsOf = [&](int i) __attribute__((TA_AVX512_TARGET, always_inline)) {
    return unpackKeys(sorted[i / Scored * R + i % Scored]);
  };
  scoreTinyNodeRows<L, B, Scored>(rowsOf, m, node, floor, out);
}

// Trees of a forest of at most kPresortedRows rows (every per-participant forest; at most 127
// distinct rows drawn), with AVX-512 VBMI2 and BITALG: the nodes are bit masks, and the tiny-node
// kernels read each candidate's rows already in order of code instead of gathering and sorting.
// - Per forest (binRows): each column's rows in order of code, and those codes.
// - Per tree (presortTree): the tree's drawn rows numbered 0..u-1 ("local rows", ascending);
//   each column's local rows in order of code, and their codes: a byte lookup (vpermi2b) of the
//   forest's order through the local numbers, compressed (vpcompressb).
// - Per node: the bit mask of its local rows (two words; the second one is 0 in a "narrow"
//   tree of at most 64 rows, whose kernels read one register a column). A candidate's node rows
//   in order are its tree order compressed by the mask (vpshufbitqmb tests each row's bit);
//   their class and draws are byte lookups by local row; the class counts are popcounts of the
//   mask and the classes' masks (presortedNodeCounts); the children's masks are one compare of
//   the split column's codes of the local rows (splitNodeRows).
// Rows with equal codes come in another order than the sort's, which changes no score at a
// boundary (a prefix sum over the same rows), so the scores are those of scoreTinyNodeAvx512.
constexpr int kPresortedTreeRows = 127;
constexpr int kPresortedStride = 128;  // bytes a column of a tree's order and codes
constexpr int kNotDrawn = 0xFF;        // local number of a row the tree did not draw

struct LocalRows {
  uint64_t word[2];  // bit j of word j / 64: local row j
};

struct PresortedTree {
  // The kernels read whole registers of these; lanes past the tree's rows stay as they were
  // (zero at first, so no read is of uninitialised memory).
  alignas(64) uint8_t cls[kPresortedStride] = {};    // class of each local row
  alignas(64) uint8_t draws[kPresortedStride] = {};  // and its draws
  alignas(64) uint8_t row[kPresortedStride] = {};    // and its row of the forest's data
  alignas(64) uint8_t localOf[kPresortedRows] = {};  // per data row: its local row, kNotDrawn
  alignas(64) uint64_t classRows[2][32] = {};        // per word, per class (<= 32): its local rows
  uint64_t drawBitRows[2][3] = {};                   // per word, per bit of the draws: rows with it
  // order[f * kPresortedStride + k]: the local row with the k-th smallest code of column f;
  // codes: that code. Past the tree's rows: local row 127 (never drawn) and code 0xFF.
  std::vector<uint8_t> order, codes;
};

#define TA_PRESORTED_TARGET                                                                 \
  target(                                                                                   \
      "avx512f,avx512cd,avx512bw,avx512dq,avx512vl,avx512vpopcntdq,avx512vbmi,avx512vbmi2," \
      "avx512bitalg")

__attribute__((TA_PRESORTED_TARGET, always_inline)) inline __m512i byteLanes() {
  return _mm512_set_epi8(63, 62, 61, 60, 59, 58, 57, 56, 55, 54, 53, 52, 51, 50, 49, 48, 47, 46, 45,
                         44, 43, 42, 41, 40, 39, 38, 37, 36, 35, 34, 33, 32, 31, 30, 29, 28, 27, 26,
                         25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6,
                         5, 4, 3, 2, 1, 0);
}

// listOccupiedOfSeen with AVX-512 VBMI2: 64 codes a step, the occupied ones' numbers compressed
// out of registers of 32 words (no table of positions, no loop over bytes of the mask).
__attribute__((TA_PRESORTED_TARGET)) inline int listOccupiedOfSeenAvx512(uint8_t* seen, int bins,
                                                                         uint16_t* codes) {
  const __m512i wordLanes = _mm512_cvtepu8_epi16(_mm512_castsi512_si256(byteLanes()));
  int n = 0;
  for (int b = 0; b < bins; b += 64) {
    void* at = seen + b;
    const __m512i bytes = _mm512_loadu_si512(at);
    uint64_t occupied = _mm512_test_epi8_mask(bytes, bytes);
    _mm512_storeu_si512(at, _mm512_setzero_si512());
    if (bins - b < 64) occupied &= (uint64_t(1) << (bins - b)) - 1;
#pragma GCC unroll 2
    for (int h = 0; h < 2; ++h) {
      const __mmask32 half = __mmask32(occupied >> (32 * h));
      const __m512i numbers = _mm512_add_epi16(wordLanes, _mm512_set1_epi16(int16_t(b + 32 * h)));
      _mm512_storeu_si512(codes + n, _mm512_maskz_compress_epi16(half, numbers));
      n += __builtin_popcount(half);
    }
  }
  for (int i = 0; i < kOccupiedPadding; ++i)
    codes[n + i] = kEmptyCode;
  return n;
}

// The first `count` bytes of `low` followed by those of `high`, the first 64 of them.
__attribute__((TA_PRESORTED_TARGET, always_inline)) inline __m512i appendBytes(__m512i low,
                                                                               int count,
                                                                               __m512i high) {
  const __mmask64 behind = count >= 64 ? 0 : ~uint64_t(0) << count;
  return _mm512_mask_permutexvar_epi8(
      low, behind, _mm512_sub_epi8(byteLanes(), _mm512_set1_epi8(char(count))), high);
}

// All of them, in two registers: out[1] takes `fill` where `high` runs out.
__attribute__((TA_PRESORTED_TARGET, always_inline)) inline void concatenate(__m512i low, int count,
                                                                            __m512i high,
                                                                            __m512i fill,
                                                                            __m512i* out) {
  const __mmask64 behind = count >= 64 ? 0 : ~uint64_t(0) << count;
  out[0] = appendBytes(low, count, high);
  out[1] = _mm512_mask_permutexvar_epi8(
      fill, ~behind, _mm512_add_epi8(byteLanes(), _mm512_set1_epi8(char(64 - count))), high);
}

// tree.classRows and tree.drawBitRows from tree.cls and tree.draws (u local rows, `classes`
// classes); tree.order and tree.codes of every column, from the forest's per-column order
// (orderedRows, orderedCodes: kPresortedRows bytes a column) and tree.localOf.
__attribute__((TA_PRESORTED_TARGET)) inline void orderTreeColumns(const uint8_t* orderedRows,
                                                                  const uint8_t* orderedCodes,
                                                                  int features, uint32_t u,
                                                                  int classes,
                                                                  PresortedTree& tree) {
  for (int w = 0; w < 2; ++w) {
    const uint32_t inWord = u > 64u * w ? std::min(u - 64 * w, 64u) : 0;
    const uint64_t local = inWord >= 64 ? ~uint64_t(0) : (uint64_t(1) << inWord) - 1;
    const __m512i cls = _mm512_load_si512(tree.cls + 64 * w);
    const __m512i draws = _mm512_load_si512(tree.draws + 64 * w);
    for (int k = 0; k < 32; ++k)
      tree.classRows[w][k] =
          k < classes ? _mm512_cmpeq_epi8_mask(cls, _mm512_set1_epi8(char(k))) & local : 0;
    for (int bit = 0; bit < 3; ++bit)
      tree.drawBitRows[w][bit] =
          _mm512_test_epi8_mask(draws, _mm512_set1_epi8(char(1 << bit))) & local;
  }
  const __m512i localLo = _mm512_load_si512(tree.localOf);
  const __m512i localHi = _mm512_load_si512(tree.localOf + 64);
  const __m512i notDrawn = _mm512_set1_epi8(char(kNotDrawn));
  const __m512i lastLocal = _mm512_set1_epi8(kPresortedStride - 1);
  for (int f = 0; f < features; ++f) {
    const uint8_t* rows = orderedRows + size_t(f) * kPresortedRows;
    const uint8_t* codes = orderedCodes + size_t(f) * kPresortedRows;
    // The two halves of the column's order, each compressed to its drawn rows, then one after
    // the other.
    const __m512i local0 = _mm512_permutex2var_epi8(localLo, _mm512_loadu_si512(rows), localHi);
    const __m512i local1 =
        _mm512_permutex2var_epi8(localLo, _mm512_loadu_si512(rows + 64), localHi);
    const __mmask64 drawn0 = _mm512_cmpneq_epi8_mask(local0, notDrawn);
    const __mmask64 drawn1 = _mm512_cmpneq_epi8_mask(local1, notDrawn);
    const int first = int(_mm_popcnt_u64(drawn0));
    __m512i order[2], ordered[2];
    concatenate(_mm512_maskz_compress_epi8(drawn0, local0), first,
                _mm512_mask_compress_epi8(lastLocal, drawn1, local1), lastLocal, order);
    concatenate(_mm512_mask_compress_epi8(notDrawn, drawn0, _mm512_loadu_si512(codes)), first,
                _mm512_mask_compress_epi8(notDrawn, drawn1, _mm512_loadu_si512(codes + 64)),
                notDrawn, ordered);
    uint8_t* orderOut = tree.order.data() + size_t(f) * kPresortedStride;
    uint8_t* codesOut = tree.codes.data() + size_t(f) * kPresortedStride;
    _mm512_storeu_si512(orderOut, order[0]);
    _mm512_storeu_si512(orderOut + 64, order[1]);
    _mm512_storeu_si512(codesOut, ordered[0]);
    _mm512_storeu_si512(codesOut + 64, ordered[1]);
  }
}

// The tree of the drawn rows rows[0..u) (ascending; 0 < u <= kPresortedTreeRows) of `data` (at
// most kPresortedRows rows), with their classes and draws (<= kTinyNodeMaxDraws) indexed by row:
// its tables, and the root's local rows.
inline LocalRows presortTree(const BinnedData& data, const uint32_t* rows, uint32_t u,
                             const int* labels, int classes, const uint32_t* draws,
                             PresortedTree& tree) {
  std::fill(std::begin(tree.localOf), std::end(tree.localOf), uint8_t(kNotDrawn));
  for (uint32_t j = 0; j < u; ++j) {
    const uint32_t row = rows[j];
    tree.localOf[row] = uint8_t(j);
    tree.row[j] = uint8_t(row);
    tree.cls[j] = uint8_t(labels[row]);
    tree.draws[j] = uint8_t(draws[row]);
  }
  const size_t bytes = size_t(data.features) * kPresortedStride;
  tree.order.resize(bytes);
  tree.codes.resize(bytes);
  orderTreeColumns(data.orderedRows.data(), data.orderedCodes.data(), data.features, u, classes,
                   tree);
  const auto lowest = [](uint32_t bits) {
    return bits >= 64 ? ~uint64_t(0) : (uint64_t(1) << bits) - 1;
  };
  return {{lowest(u), lowest(u > 64 ? u - 64 : 0)}};
}

// A split node's children: its local rows whose code in `column` (the forest's data, readable
// 128 bytes from its start) is at most `bin`, and the others. Each is written in one 16-byte
// store, so the node loop's loads of them (a stack entry, a word) are forwarded from it.
__attribute__((TA_PRESORTED_TARGET)) inline void splitNodeRows(const uint8_t* column,
                                                               const PresortedTree& tree, int bin,
                                                               const LocalRows& node,
                                                               LocalRows* left, LocalRows* right) {
  const __m512i lo = _mm512_loadu_si512(column), hi = _mm512_loadu_si512(column + 64);
  const __m512i limit = _mm512_set1_epi8(char(bin));
  uint64_t atMost[2];
  for (int w = 0; w < 2; ++w)
    atMost[w] = _mm512_cmple_epu8_mask(
        _mm512_permutex2var_epi8(lo, _mm512_load_si512(tree.row + 64 * w), hi), limit);
  const __m128i rows = _mm_loadu_si128(reinterpret_cast<const __m128i*>(node.word));
  const __m128i low = _mm_set_epi64x(int64_t(atMost[1]), int64_t(atMost[0]));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(left->word), _mm_and_si128(rows, low));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(right->word), _mm_andnot_si128(low, rows));
}

// What the split search needs of a presorted tree's node: its draws per class (count[0..L), the
// caller's), their sum and sum of squares, the classes it has (a bit each) and its rows.
struct PresortedNode {
  int64_t total, sumSq;
  uint32_t classes;
  int rows;
};
// From the bit masks of the classes and of the draws' bits (Words: 1 in a narrow tree).
template <int L, int Words>
__attribute__((TA_PRESORTED_TARGET)) PresortedNode presortedNodeCounts(const PresortedTree& tree,
                                                                       const LocalRows& rows,
                                                                       int32_t* count) {
  __m512i node[Words], plane[Words][3];
#pragma GCC unroll 2
  for (int w = 0; w < Words; ++w) {
    node[w] = _mm512_set1_epi64(int64_t(rows.word[w]));
#pragma GCC unroll 3
    for (int bit = 0; bit < 3; ++bit)
      plane[w][bit] = _mm512_set1_epi64(int64_t(tree.drawBitRows[w][bit]));
  }
  __m512i sum = _mm512_setzero_si512(), sumSq = _mm512_setzero_si512();
  uint32_t classes = 0;
#pragma GCC unroll 4
  for (int v = 0; v < L / 8; ++v) {
    __m512i draws = _mm512_setzero_si512();
#pragma GCC unroll 2
    for (int w = 0; w < Words; ++w) {
      const __m512i inNode =
          _mm512_and_si512(_mm512_load_si512(tree.classRows[w] + 8 * v), node[w]);
#pragma GCC unroll 3
      for (int bit = 0; bit < 3; ++bit)
        draws = _mm512_add_epi64(
            draws,
            _mm512_slli_epi64(_mm512_popcnt_epi64(_mm512_and_si512(inNode, plane[w][bit])), bit));
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(count + 8 * v), _mm512_cvtepi64_epi32(draws));
    sum = _mm512_add_epi64(sum, draws);
    sumSq = _mm512_add_epi64(sumSq, _mm512_mul_epu32(draws, draws));
    classes |= uint32_t(_mm512_test_epi64_mask(draws, draws)) << (8 * v);
  }
  int nodeRows = 0;
  for (int w = 0; w < Words; ++w)
    nodeRows += int(_mm_popcnt_u64(rows.word[w]));
  return {_mm512_reduce_add_epi64(sum), _mm512_reduce_add_epi64(sumSq), classes, nodeRows};
}

// The r-th 128 bits of v (r a constant once unrolled: every case has its immediate).
__attribute__((TA_AVX512_TARGET, always_inline)) inline __m128i quarterOf(__m512i v, int r) {
  switch (r) {
    case 0:
      return _mm512_castsi512_si128(v);
    case 1:
      return _mm512_extracti32x4_epi32(v, 1);
    case 2:
      return _mm512_extracti32x4_epi32(v, 2);
    default:
      return _mm512_extracti32x4_epi32(v, 3);
  }
}

// The lanes of `ids` (local rows) that are among a node's `rows` (Words: 1 in a narrow tree).
template <int Words>
__attribute__((TA_PRESORTED_TARGET, always_inline)) inline __mmask64 inNode(__m512i ids,
                                                                            const LocalRows& rows) {
  const __mmask64 first =
      _mm512_bitshuffle_epi64_mask(_mm512_set1_epi64(int64_t(rows.word[0])), ids);
  if constexpr (Words == 1) return first;
  const __mmask64 second = _mm512_test_epi8_mask(ids, _mm512_set1_epi8(64));
  return (first & ~second) |
         (_mm512_bitshuffle_epi64_mask(_mm512_set1_epi64(int64_t(rows.word[1])), ids) & second);
}

// A candidate's rows of a node of up to 127 rows of a wide tree, in order of code, in two
// registers each (lanes past the node's rows: zero): its tree order (`order`) and codes
// compressed to the node's local rows (`rows`).
__attribute__((TA_PRESORTED_TARGET, always_inline)) inline void wideNodeRowsInOrder(
    const uint8_t* order, const uint8_t* codes, const LocalRows& rows, __m512i* local,
    __m512i* code) {
  const __m512i local0 = _mm512_loadu_si512(order), local1 = _mm512_loadu_si512(order + 64);
  const __mmask64 in0 = inNode<2>(local0, rows), in1 = inNode<2>(local1, rows);
  const int before = int(_mm_popcnt_u64(in0));
  const __m512i zero = _mm512_setzero_si512();
  concatenate(_mm512_maskz_compress_epi8(in0, local0), before,
              _mm512_maskz_compress_epi8(in1, local1), zero, local);
  concatenate(_mm512_maskz_compress_epi8(in0, _mm512_loadu_si512(codes)), before,
              _mm512_maskz_compress_epi8(in1, _mm512_loadu_si512(codes + 64)), zero, code);
}

// The same for a node of at most 64 rows: one register each (Words: 1 in a narrow tree, whose
// order is one register; in a wide tree the first register of wideNodeRowsInOrder's pair).
template <int Words>
__attribute__((TA_PRESORTED_TARGET, always_inline)) inline void nodeRowsInOrder(
    const uint8_t* order, const uint8_t* codes, const LocalRows& rows, __m512i& local,
    __m512i& code) {
  if constexpr (Words == 2) {
    __m512i localPair[2], codePair[2];
    wideNodeRowsInOrder(order, codes, rows, localPair, codePair);
    local = localPair[0];
    code = codePair[0];
  } else {
    const __m512i local0 = _mm512_loadu_si512(order);
    const __mmask64 in0 = inNode<1>(local0, rows);
    local = _mm512_maskz_compress_epi8(in0, local0);
    code = _mm512_maskz_compress_epi8(in0, _mm512_loadu_si512(codes));
  }
}

// scoreTinyNodeAvx512 for a node of at most 64 rows of a presorted tree: `rows` its local rows
// (m of them), order[b] and codes[b] candidate b's tree order and codes. Words: 1 in a narrow
// tree (its order in one register a column), else 2.
template <int L, int B, int Rows, int Words>
__attribute__((TA_PRESORTED_TARGET)) void scorePresortedTinyNodeAvx512(
    const uint8_t* const* order, const uint8_t* const* codes, const LocalRows& rows,
    const PresortedTree& tree, int m, const NodeClasses& node, double floor, TinyNodeScores* out) {
  static_assert(L == 16 || L == 32);
  static_assert(Rows == 16 || Rows == 32 || Rows == 48 || Rows == 64);
  static_assert(Words == 1 || Words == 2);
  constexpr int R = Rows / 16;
  __m512i classOf[Words], drawsOf[Words];
#pragma GCC unroll 2
  for (int w = 0; w < Words; ++w) {
    classOf[w] = _mm512_load_si512(tree.cls + 64 * w);
    drawsOf[w] = _mm512_load_si512(tree.draws + 64 * w);
  }
  __m512i code8[B], cls8[B], draws8[B];  // byte lane k: the node's k-th row in order of code
#pragma GCC unroll 8
  for (int b = 0; b < B; ++b) {
    __m512i nodeLocal;
    nodeRowsInOrder<Words>(order[b], codes[b], rows, nodeLocal, code8[b]);
    if constexpr (Words == 2) {
      cls8[b] = _mm512_permutex2var_epi8(classOf[0], nodeLocal, classOf[1]);
      draws8[b] = _mm512_permutex2var_epi8(drawsOf[0], nodeLocal, drawsOf[1]);
    } else {
      cls8[b] = _mm512_permutexvar_epi8(nodeLocal, classOf[0]);
      draws8[b] = _mm512_permutexvar_epi8(nodeLocal, drawsOf[0]);
    }
  }
  // Bytes 16 r .. 16 r + 15 of a candidate's, one to an int32 lane.
  const auto rowsOf = [&](int i) __attribute__((TA_AVX512_TARGET, always_inline)) {
    const int b = i / R, r = i % R;
    UnpackedKeys k;
    k.code = _mm512_cvtepu8_epi32(quarterOf(code8[b], r));
    k.cls = _mm512_cvtepu8_epi32(quarterOf(cls8[b], r));
    k.draws = _mm512_cvtepu8_epi32(quarterOf(draws8[b], r));
#pragma GCC unroll 3
    for (int bit = 0; bit < 3; ++bit)
      k.plane[bit] = _mm512_test_epi32_mask(k.draws, _mm512_set1_epi32(1 << bit));
    return k;
  };
  scoreTinyNodeRows<L, B, R>(rowsOf, m, node, floor, out);
}

// scorePresortedTinyNodeAvx512 for a node of 65 to Rows (80, 96 or 127) rows of a (wide)
// presorted tree: a candidate's rows in order of code take two byte registers, Rows / 16 registers
// of keys (fewer registers cost less than the pairs of registers, R^2, that sameClassIn takes
// apart).
template <int L, int Rows = kWideNodeLanes>
__attribute__((TA_PRESORTED_TARGET)) void scorePresortedWideNodeAvx512(
    const uint8_t* order, const uint8_t* codes, const LocalRows& rows, const PresortedTree& tree,
    int m, const NodeClasses& node, double floor, WideNodeScores* out) {
  static_assert(L == 16 || L == 32);
  static_assert(Rows > 64 && Rows <= kWideNodeLanes);
  constexpr int R = (Rows + 15) / 16;
  const __m512i classOf0 = _mm512_load_si512(tree.cls), classOf1 = _mm512_load_si512(tree.cls + 64);
  const __m512i drawsOf0 = _mm512_load_si512(tree.draws);
  const __m512i drawsOf1 = _mm512_load_si512(tree.draws + 64);
  __m512i nodeLocal[2], code8[2], cls8[2], draws8[2];  // byte k of the pair: the k-th row by code
  wideNodeRowsInOrder(order, codes, rows, nodeLocal, code8);
#pragma GCC unroll 2
  for (int h = 0; h < 2; ++h) {
    cls8[h] = _mm512_permutex2var_epi8(classOf0, nodeLocal[h], classOf1);
    draws8[h] = _mm512_permutex2var_epi8(drawsOf0, nodeLocal[h], drawsOf1);
  }
  const auto rowsOf = [&](int r) __attribute__((TA_AVX512_TARGET, always_inline)) {
    UnpackedKeys k;
    k.code = _mm512_cvtepu8_epi32(quarterOf(code8[r / 4], r % 4));
    k.cls = _mm512_cvtepu8_epi32(quarterOf(cls8[r / 4], r % 4));
    k.draws = _mm512_cvtepu8_epi32(quarterOf(draws8[r / 4], r % 4));
#pragma GCC unroll 3
    for (int bit = 0; bit < 3; ++bit)
      k.plane[bit] = _mm512_test_epi32_mask(k.draws, _mm512_set1_epi32(1 << bit));
    return k;
  };
  scoreTinyNodeRows<L, 1, R>(rowsOf, m, node, floor, out);
}

// Nodes of at most S = 8 or 4 rows: 16 / S candidates share a register, one per segment of S
// lanes (lane l: candidate l / S, row l % S), so one register scores two or four candidates.
// The steps of scoreTinyNodeAvx512 within segments: a sorting network of S keys, vpconflictd's
// masks cut to the lane's segment, prefix sums restarting at each segment.
constexpr int kSegmentedTinyNodeMaxRows = 8;

// Boundaries of up to 16 candidates of one node; lane b * S + i: candidate b's boundary i.
struct TinySegmentScores {
  alignas(64) double num[64];
  alignas(64) double den[64];
  alignas(64) int32_t code[64];
  alignas(64) double estimate[64];  // as in TinyNodeScores
  uint64_t beatsFloor;              // as in TinyNodeScores, one bit per lane
};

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
__attribute__((TA_AVX512_TARGET, always_inline)) inline __m512i segmentedPrefixSum(__m512i x) {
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
__attribute__((TA_AVX512_TARGET, always_inline)) inline void scoreSegments(RowsOf rowsOf,
                                                                           int candidates, int m,
                                                                           const NodeClasses& node,
                                                                           double floor,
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

// Scores `candidates` (<= 16 G / S) candidate columns of a node of m <= S rows in G registers:
// column b starts at codes + offset[b] (offset has 16 G / S entries; unused ones any column's).
template <int L, int S, int G>
__attribute__((TA_AVX512_TARGET)) void scoreSegmentedTinyNodeAvx512(
    const uint8_t* codes, const int32_t* offset, int candidates, const uint32_t* idx,
    const uint32_t* classDraws, int m, const NodeClasses& node, double floor,
    TinySegmentScores* out) {
  constexpr int C = 16 / S;  // candidates a register
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i rowOfLane = _mm512_and_si512(lane, _mm512_set1_epi32(S - 1));
  const __m512i candidateOfLane = _mm512_srli_epi32(lane, S == 8 ? 3 : 2);
  const __mmask16 rows = _mm512_cmplt_epi32_mask(rowOfLane, _mm512_set1_epi32(m));
  const __mmask16 nodeRows = __mmask16((1u << m) - 1);
  // Every segment holds the node's rows: lane l takes row l % S.
  const __m512i index =
      _mm512_permutexvar_epi32(rowOfLane, _mm512_maskz_loadu_epi32(nodeRows, idx));
  const __m512i payload =
      _mm512_permutexvar_epi32(rowOfLane, _mm512_maskz_loadu_epi32(nodeRows, classDraws));
  const __m512i byteMask = _mm512_set1_epi32(0xFF);
  const __m512i padding = _mm512_set1_epi32(int32_t(0xFFFF0000u));
  __m512i sorted[G];
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    const __m512i columnStart = _mm512_permutexvar_epi32(
        candidateOfLane, _mm512_maskz_loadu_epi32(__mmask16((1u << C) - 1), offset + g * C));
    const __m512i codesOf = _mm512_and_si512(
        _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), rows,
                                    _mm512_add_epi32(columnStart, index), codes, 1),
        byteMask);
    sorted[g] = _mm512_mask_or_epi32(padding, rows, _mm512_slli_epi32(codesOf, 24), payload);
  }
  sortKeys<G, 1, S>(sorted);
  const auto rowsOf = [&](int g) __attribute__((TA_AVX512_TARGET, always_inline)) {
    return unpackKeys(sorted[g]);
  };
  scoreSegments<L, S, G>(rowsOf, candidates, m, node, floor, out);
}

// scoreSegmentedTinyNodeAvx512 for a node of a presorted tree (as scorePresortedTinyNodeAvx512):
// each candidate's node rows in order, compressed from its tree order, to its segment.
template <int L, int S, int G, int Words>
__attribute__((TA_PRESORTED_TARGET)) void scorePresortedSegmentsAvx512(
    const uint8_t* const* order, const uint8_t* const* codes, int candidates, const LocalRows& rows,
    const PresortedTree& tree, int m, const NodeClasses& node, double floor,
    TinySegmentScores* out) {
  constexpr int C = 16 / S;  // candidates a register
  // Candidate b's node rows (local numbers, codes) in order, in the low bytes.
  const auto nodeRowsOf = [&](int b, __m128i& local, __m128i& code)
      __attribute__((TA_PRESORTED_TARGET, always_inline)) {
    __m512i l, c;
    nodeRowsInOrder<Words>(order[b], codes[b], rows, l, c);
    local = _mm512_castsi512_si128(l);
    code = _mm512_castsi512_si128(c);
  };
  const __m512i classOf0 = _mm512_load_si512(tree.cls), classOf1 = _mm512_load_si512(tree.cls + 64);
  const __m512i drawsOf0 = _mm512_load_si512(tree.draws),
                drawsOf1 = _mm512_load_si512(tree.draws + 64);
  __m128i code8[G], cls8[G], draws8[G];  // per register, byte lane l as the segments' int32 lanes
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    __m128i local[C], code[C];
#pragma GCC unroll 4
    for (int c = 0; c < C; ++c) {
      const int b = g * C + c;
      nodeRowsOf(b < candidates ? b : 0, local[c], code[c]);  // unused slots: any candidate's
    }
    __m128i locals, codesOf;
    if constexpr (S == 8) {
      locals = _mm_unpacklo_epi64(local[0], local[1]);
      codesOf = _mm_unpacklo_epi64(code[0], code[1]);
    } else {
      locals = _mm_unpacklo_epi64(_mm_unpacklo_epi32(local[0], local[1]),
                                  _mm_unpacklo_epi32(local[2], local[3]));
      codesOf = _mm_unpacklo_epi64(_mm_unpacklo_epi32(code[0], code[1]),
                                   _mm_unpacklo_epi32(code[2], code[3]));
    }
    const __m512i ids = _mm512_castsi128_si512(locals);
    code8[g] = codesOf;
    if constexpr (Words == 2) {
      cls8[g] = _mm512_castsi512_si128(_mm512_permutex2var_epi8(classOf0, ids, classOf1));
      draws8[g] = _mm512_castsi512_si128(_mm512_permutex2var_epi8(drawsOf0, ids, drawsOf1));
    } else {
      cls8[g] = _mm512_castsi512_si128(_mm512_permutexvar_epi8(ids, classOf0));
      draws8[g] = _mm512_castsi512_si128(_mm512_permutexvar_epi8(ids, drawsOf0));
    }
  }
  const auto rowsOf = [&](int g) __attribute__((TA_AVX512_TARGET, always_inline)) {
    UnpackedKeys k;
    k.code = _mm512_cvtepu8_epi32(code8[g]);
    k.cls = _mm512_cvtepu8_epi32(cls8[g]);
    k.draws = _mm512_cvtepu8_epi32(draws8[g]);
#pragma GCC unroll 3
    for (int bit = 0; bit < 3; ++bit)
      k.plane[bit] = _mm512_test_epi32_mask(k.draws, _mm512_set1_epi32(1 << bit));
    return k;
  };
  scoreSegments<L, S, G>(rowsOf, candidates, m, node, floor, out);
}

// A split node's rows, partitioned stably in place: of rows[0..m) (and classDraws beside them),
// those whose code in `column` is at most `bin` first, then the others, 16 rows a step (a code
// gathered per row, the two sides compressed out of the register) where the scalar loop takes a
// row at a time. right and rightClassDraws take m words of scratch. Returns the left side's size
// and, per side, the classDraws bits every row has (all) and any row has (any): a side whose
// rows agree on the class bits is pure.
struct PartitionedNode {
  uint32_t left;
  uint32_t allLeft, anyLeft, allRight, anyRight;
};
__attribute__((TA_AVX512_TARGET)) inline PartitionedNode partitionNodeAvx512(
    const uint8_t* column, int bin, uint32_t* rows, uint32_t* classDraws, uint32_t m,
    uint32_t* right, uint32_t* rightClassDraws) {
  const __m512i limit = _mm512_set1_epi32(bin), byteMask = _mm512_set1_epi32(0xFF);
  const __m512i none = _mm512_setzero_si512(), every = _mm512_set1_epi32(-1);
  __m512i allLeft = every, anyLeft = none, allRight = every, anyRight = none;
  const auto firstLanes = [](uint32_t n) {  // the lowest min(n, 16) lanes
    return n >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << n) - 1);
  };
  uint32_t lo = 0, r = 0;
  for (uint32_t j = 0; j < m; j += 16) {
    const __mmask16 valid = firstLanes(m - j);
    const __m512i row = _mm512_maskz_loadu_epi32(valid, rows + j);
    const __m512i e = _mm512_maskz_loadu_epi32(valid, classDraws + j);
    const __m512i code =
        _mm512_and_si512(_mm512_mask_i32gather_epi32(none, valid, row, column, 1), byteMask);
    const __mmask16 goesLeft = _mm512_mask_cmple_epu32_mask(valid, code, limit);
    const __mmask16 goesRight = valid & ~goesLeft;
    anyLeft = _mm512_mask_or_epi32(anyLeft, goesLeft, anyLeft, e);
    allLeft = _mm512_mask_and_epi32(allLeft, goesLeft, allLeft, e);
    anyRight = _mm512_mask_or_epi32(anyRight, goesRight, anyRight, e);
    allRight = _mm512_mask_and_epi32(allRight, goesRight, allRight, e);
    // The left rows go back in place: [lo, lo + nLeft) lies within the rows this step has read.
    const uint32_t nLeft = uint32_t(__builtin_popcount(goesLeft));
    const uint32_t nRight = uint32_t(__builtin_popcount(goesRight));
    const __mmask16 leftLanes = firstLanes(nLeft), rightLanes = firstLanes(nRight);
    _mm512_mask_storeu_epi32(rows + lo, leftLanes, _mm512_maskz_compress_epi32(goesLeft, row));
    _mm512_mask_storeu_epi32(classDraws + lo, leftLanes, _mm512_maskz_compress_epi32(goesLeft, e));
    _mm512_mask_storeu_epi32(right + r, rightLanes, _mm512_maskz_compress_epi32(goesRight, row));
    _mm512_mask_storeu_epi32(rightClassDraws + r, rightLanes,
                             _mm512_maskz_compress_epi32(goesRight, e));
    lo += nLeft;
    r += nRight;
  }
  for (uint32_t j = 0; j < r; j += 16) {
    const __mmask16 valid = firstLanes(r - j);
    _mm512_mask_storeu_epi32(rows + lo + j, valid, _mm512_maskz_loadu_epi32(valid, right + j));
    _mm512_mask_storeu_epi32(classDraws + lo + j, valid,
                             _mm512_maskz_loadu_epi32(valid, rightClassDraws + j));
  }
  return {lo, uint32_t(_mm512_reduce_and_epi32(allLeft)), uint32_t(_mm512_reduce_or_epi32(anyLeft)),
          uint32_t(_mm512_reduce_and_epi32(allRight)), uint32_t(_mm512_reduce_or_epi32(anyRight))};
}
#undef TA_AVX512_TARGET
#undef TA_PRESORTED_TARGET
#pragma GCC diagnostic pop

// One candidate column (the tests' entry point; the forest scores several at once).
template <int L>
Boundary sweepTinyNodeAvx512(const uint8_t* col, const uint32_t* idx, const uint32_t* classDraws,
                             int m, const NodeClasses& node, double floor) {
  TinyNodeScores scores;
  if (m <= 16)
    scoreTinyNodeAvx512<L, 1, 16>(&col, idx, classDraws, m, node, floor, &scores);
  else if (m <= 32)
    scoreTinyNodeAvx512<L, 1, 32>(&col, idx, classDraws, m, node, floor, &scores);
  else if (m <= 48)
    scoreTinyNodeAvx512<L, 1, 48>(&col, idx, classDraws, m, node, floor, &scores);
  else
    scoreTinyNodeAvx512<L, 1, 64>(&col, idx, classDraws, m, node, floor, &scores);
  return bestTinyNodeBoundary(scores, node, floor);
}

inline bool cpuHasAvx512() {
  return isaLevel() >= Isa::Avx512;
}

// What the presorted kernels need besides cpuHasAvx512.
inline bool cpuHasAvx512Presorted() {
  return isaLevel() >= Isa::Avx512Vbmi2;
}
#endif

// listOccupied from the draws per code, vectorised where the CPU allows.
inline int listOccupiedOfDraws(const int32_t* binDraws, int bins, uint16_t* codes) {
#if defined(TA_HAVE_AVX2_KERNEL)
  if (cpuHasAvx2()) return listOccupiedAvx2(binDraws, bins, codes);
#endif
  return listOccupied(binDraws, bins, codes);
}

}  // namespace ta::detail
