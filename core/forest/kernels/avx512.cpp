// The AVX-512 level's kernels (F, CD, BW, DQ, VL, VPOPCNTDQ): the histogram sweep of 16 classes
// eight codes a group, the tiny-node kernels (nodes of up to kTinyNodeMaxRows rows sorted in
// registers, every boundary scored at once, several candidates a call), their segmented form for
// nodes of up to kSegmentedTinyNodeMaxRows rows, and the partition of a node's rows 16 at a time.
// Built with the AVX-512 flags of CMakeLists.txt; exports only its kernel table.
#if defined(__x86_64__)
#include "core/forest/kernels/avx512.hpp"

#include "core/forest/kernels/avx2.hpp"
#include "core/forest/kernels/table.hpp"

// GCC 12's AVX-512 headers self-initialise their "undefined" registers, which -Wuninitialized
// reports at every inlined use.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace ta::detail {
namespace {

// sweepHistogramAvx2's two passes with AVX-512, 16 classes, 8 codes a group: two codes' left
// counts in one register for the pmaddwd, the sums reduced by lane permutes (no phaddd), the
// scores in 8 double lanes (scoreParts: the same operations as improves()). The left draws are
// the sum of the left counts' lanes, so binDraws is not read: the caller leaves it zero, and
// lists the occupied codes another way (listOccupiedOfSeen). The codes come padded to a multiple
// of 8 with kEmptyCode.
template <int L>
Boundary sweepHistogramAvx512(int16_t* hist, int32_t*, const uint16_t* codes, int n,
                              const NodeClasses& node, double floor) {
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
    const __m512d quotient = _mm512_div_round_pd(parts.num, parts.den, kRoundToNearest);
    _mm512_store_pd(s.num + i, parts.num);
    _mm512_store_pd(s.den + i, parts.den);
    _mm512_store_pd(s.quotient + i, quotient);
    largest = _mm512_max_pd(quotient, largest);
  }
  const __m256d largest4 =
      _mm256_max_pd(_mm512_castpd512_pd256(largest), _mm512_extractf64x4_pd(largest, 1));
  return takeNearLargest(s, codes, n, largest4, floor);
}

// Nodes of at most kTinyNodeMaxRows rows, none drawn more than kTinyNodeMaxDraws times, with
// AVX-512: no histogram and no scattered stores; one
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

// Scores B candidate columns of one node of m <= Rows (16, 32, 48 or 64) rows: cols[b]; idx[0..m):
// the node's rows; classDraws[q] = class << 16 | draws of row idx[q]; node.count has L (16 or 32)
// zero-padded lanes. 48 rows sort in four registers (the network's width is a power of two), the
// fourth all padding, and score in three.
template <int L, int B, int Rows>
void scoreTinyNodeAvx512(const uint8_t* const* cols, const uint32_t* idx,
                         const uint32_t* classDraws, int m, const NodeClasses& node, double floor,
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
  const auto rowsOf = [&](int i) __attribute__((always_inline)) {
    return unpackKeys(sorted[i / Scored * R + i % Scored]);
  };
  scoreTinyNodeRows<L, B, Scored>(rowsOf, m, node, floor, out);
}

// Scores `candidates` (<= 16 G / S) candidate columns of a node of m <= S rows in G registers:
// column b starts at codes + offset[b] (offset has 16 G / S entries; unused ones any column's).
template <int L, int S, int G>
void scoreSegmentedTinyNodeAvx512(const uint8_t* codes, const int32_t* offset, int candidates,
                                  const uint32_t* idx, const uint32_t* classDraws, int m,
                                  const NodeClasses& node, double floor, TinySegmentScores* out) {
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
  const auto rowsOf = [&](int g) __attribute__((always_inline)) {
    return unpackKeys(sorted[g]);
  };
  scoreSegments<L, S, G>(rowsOf, candidates, m, node, floor, out);
}

inline PartitionedNode partitionNodeAvx512(const uint8_t* column, int bin, uint32_t* rows,
                                           uint32_t* classDraws, uint32_t m, uint32_t* right,
                                           uint32_t* rightClassDraws) {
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

// Every (registers, candidates) instance of the tiny-node kernel for nodes of up to 16 R rows.
template <int L, int Rows, size_t... B>
void addTinyNodes(TinyNodeFn* kernels, std::index_sequence<B...>) {
  ((kernels[B] = &scoreTinyNodeAvx512<L, int(B) + 1, Rows>), ...);
}

template <int L, int S, size_t... G>
void addSegmentedNodes(SegmentedNodeFn* kernels, std::index_sequence<G...>) {
  ((kernels[G] = &scoreSegmentedTinyNodeAvx512<L, S, int(G) + 1>), ...);
}

template <int L>
LaneKernels laneKernels() {
  LaneKernels k;
  if constexpr (L == 16) k.histogram = {&sweepHistogramAvx512<16>, false};
  addTinyNodes<L, 16>(k.tinyNodes[0], std::make_index_sequence<kTinyNodeMostCandidates>());
  addTinyNodes<L, 32>(k.tinyNodes[1], std::make_index_sequence<kTinyNodeMostCandidates - 1>());
  addTinyNodes<L, 48>(k.tinyNodes[2], std::make_index_sequence<kLargeTinyNodeMostCandidates>());
  addTinyNodes<L, 64>(k.tinyNodes[3], std::make_index_sequence<kLargeTinyNodeMostCandidates>());
  addSegmentedNodes<L, 4>(k.segmentedNodes[0], std::make_index_sequence<kMostSegmentRegisters>());
  addSegmentedNodes<L, 8>(k.segmentedNodes[1], std::make_index_sequence<kMostSegmentRegisters>());
  return k;
}

KernelTable avx512Table() {
  KernelTable t;
  t.isa = Isa::Avx512;
  t.lanes16 = laneKernels<16>();
  t.lanes32 = laneKernels<32>();
  t.partition = &partitionNodeAvx512;
  return t;
}

}  // namespace

const KernelTable& avx512Kernels() {
  static const KernelTable table = avx512Table();
  return table;
}

}  // namespace ta::detail

#pragma GCC diagnostic pop
#else  // not x86-64: nothing over the portable level
#include "core/forest/kernels/table.hpp"

namespace ta::detail {

const KernelTable& avx512Kernels() {
  static const KernelTable none;
  return none;
}

}  // namespace ta::detail
#endif
