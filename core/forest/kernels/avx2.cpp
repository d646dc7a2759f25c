// The AVX2 level's kernels: the histogram sweep with 16 int16 lanes a register, the occupied codes
// listed 8 or 32 at a time, and the ranked sweep of nodes of at most kRankedSweepMaxRows rows.
// Built with -mavx2 (CMakeLists.txt); exports only its kernel table.
#if defined(__x86_64__)
#include "core/forest/kernels/avx2.hpp"

#include "core/forest/kernels/table.hpp"

namespace ta::detail {
namespace {

// The same sweep with 16 int16 lanes per AVX2 register (the AVX2 level and above), in
// two passes without a data-dependent branch. The first scores the occupied codes' boundaries four
// at a time (the same double operations as improves(), never fused into an FMA: the same rounding)
// and keeps their largest quotient; the second takes, in order, only the boundaries near it
// (nearLargestScores), so the result is exactly the sequential one. (Taking each record as the
// sweep met it cost a mispredicted branch and a division on the chain: on a node's first
// candidate, about every other group of four held one.) The codes come padded to a multiple of
// 4 with the always-empty code kEmptyCode. hist and binDraws need kHistogramRows rows (the last
// one zero).
template <int L>
Boundary sweepHistogramAvx2(int16_t* hist, int32_t* binDraws, const uint16_t* codes, int n,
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

inline int listOccupiedAvx2(const int32_t* binDraws, int bins, uint16_t* codes) {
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
inline int listOccupiedOfSeen(uint8_t* seen, int bins, uint16_t* codes) {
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

// Nodes of at most kRankedSweepMaxRows rows (common.hpp) skip the histogram.

// keys[q] = code << 8 | q for q < m (m <= kRankedSweepMaxRows; keys has kRankedSweepMaxRows slots,
// the rest ignored); rowClasses: kRankedSweepMaxRows + 1 vectors of L int16 lanes, row q's draws in
// its class's lane, the last row all zero; draws[q]: row q's draws, draws[kRankedSweepMaxRows] = 0.
template <int L>
Boundary sweepRankedNodeAvx2(const uint16_t* keys, int m, const int16_t* rowClasses,
                             const int32_t* draws, const NodeClasses& node, double floor) {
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

template <int L>
LaneKernels laneKernels() {
  LaneKernels k;
  k.histogram = {&sweepHistogramAvx2<L>, true};
  k.rankedSweep = &sweepRankedNodeAvx2<L>;
  return k;
}

KernelTable avx2Table() {
  KernelTable t;
  t.isa = Isa::Avx2;
  t.lanes16 = laneKernels<16>();
  t.lanes32 = laneKernels<32>();
  t.listOccupiedOfSeen = &listOccupiedOfSeen;
  t.listOccupiedOfDraws = &listOccupiedAvx2;
  return t;
}

}  // namespace

const KernelTable& avx2Kernels() {
  static const KernelTable table = avx2Table();
  return table;
}

}  // namespace ta::detail
#else  // not x86-64: nothing over the portable level
#include "core/forest/kernels/table.hpp"

namespace ta::detail {

const KernelTable& avx2Kernels() {
  static const KernelTable none;
  return none;
}

}  // namespace ta::detail
#endif
