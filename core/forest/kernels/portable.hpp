#pragma once
// The portable kernels: the sweeps every CPU runs (SSE2 is the x86-64 baseline) and the ones the
// tree grower calls directly. Built with the baseline flags only: include this header from
// baseline-built files (the grower, portable.cpp), never from a file built for a wider
// instruction set, which would give these inline functions a second, wider body.
#include <cstdint>

#include "core/forest/kernels/common.hpp"
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace ta::detail {

// sweepSortedKeys: the node's rows as 32-bit keys (code << 24 | class << 16 | draws), sorted by
// code; one pass with O(1) updates per row. More than 32 classes, or huge nodes.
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

// The best of a tiny-node call's boundary lanes (TinyNodeScores), taken in order.
inline Boundary bestTinyNodeBoundary(const TinyNodeScores& s, const NodeClasses& node,
                                     double floor) {
  Boundary best{floor, -1};
  for (uint64_t lanes = s.beatsFloor; lanes != 0; lanes &= lanes - 1) {
    const int i = __builtin_ctzll(lanes);
    if (beatsScore(s.num[i], s.den[i], best.score)) best.bin = s.code[i];
  }
  return best;
}

}  // namespace ta::detail
