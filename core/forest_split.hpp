#pragma once
// The two split-search kernels of the unweighted forest (internal to core/forest.cpp; a header
// so the tests can check them against a brute-force search).
//
// Both find, for one candidate column of one node, the best boundary "codes <= bin go left" by
// ranger's Gini form: score = sum_k l_k^2 / n_l + sum_k r_k^2 / n_r (larger is better). Counts
// are integers, the score is formed from exact doubles in one fixed order, so the two kernels
// (and the generic weighted search in forest.cpp) choose the same boundary: only a strictly
// better score than `floor` is taken, ties go to the lower code.
//
// - sweepSortedKeys: the node's rows as 32-bit keys (code << 24 | class << 16 | draws), sorted
//   by code; one pass with O(1) updates per row. For small and mid-size nodes.
// - sweepHistogram: the node's draws per (code, class) in int16 lanes; one pass over the codes
//   with the left counts in SIMD registers (two pmaddwd give sum l^2 and sum l*n). For nodes with
//   several rows per code, where it visits bins instead of rows.
#include <cstdint>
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

struct NodeClasses {
  const int32_t* count;  // per class, zero padded to the kernel's lane count
  int64_t total;         // sum of counts (bootstrap draws in the node)
  int64_t sumSq;         // sum of squared counts
};

struct Boundary {
  double score;
  int bin;  // -1: no boundary better than the floor
};

// One boundary's score, in the one order every kernel uses.
inline bool improves(int64_t sumLeftSq, int64_t dot, int64_t nLeft, const NodeClasses& node,
                     double& bestScore) {
  // sum_k (n_k - l_k)^2 = sumSq - 2 sum_k n_k l_k + sum_k l_k^2
  const double sumLeft = double(sumLeftSq);
  const double sumRight = double(node.sumSq - 2 * dot + sumLeftSq);
  const double left = double(nLeft);
  const double right = double(node.total) - left;
  const double num = sumLeft * right + sumRight * left;
  const double den = left * right;
  if (!(num > bestScore * den)) return false;
  bestScore = num / den;
  return true;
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

// hist[code * L + class]: draws (int16); binDraws[code]: their sum; occupied: bit per code with
// draws. Visits the occupied codes in ascending order and zeroes what it reads, so the caller's
// buffers are all zero again afterwards. The node total must be <= 32767 (int16 lanes; the
// pmaddwd sums stay below 2^31).
template <int L>
Boundary sweepHistogram(int16_t* hist, int32_t* binDraws, const uint64_t occupied[4],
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
  for (int word = 0; word < 4; ++word) {
    for (uint64_t bits = occupied[word]; bits != 0; bits &= bits - 1) {
      const int b = word * 64 + __builtin_ctzll(bits);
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
  }
  return best;
}

#if defined(__x86_64__) && defined(__GNUC__)
#define TA_HAVE_AVX2_KERNEL 1
// The same sweep with 16 int16 lanes per AVX2 register (chosen at run time, see cpuHasAvx2).
template <int L>
__attribute__((target("avx2"))) Boundary sweepHistogramAvx2(int16_t* hist, int32_t* binDraws,
                                                            const uint64_t occupied[4],
                                                            const NodeClasses& node, double floor) {
  static_assert(L % 16 == 0);
  constexpr int V = L / 16;
  Boundary best{floor, -1};
  int64_t nLeft = 0;
  __m256i left[V], count[V];
  for (int v = 0; v < V; ++v) {
    left[v] = _mm256_setzero_si256();
    alignas(32) int16_t c[16];
    for (int i = 0; i < 16; ++i)
      c[i] = int16_t(node.count[16 * v + i]);
    count[v] = _mm256_load_si256(reinterpret_cast<const __m256i*>(c));
  }
  for (int word = 0; word < 4; ++word) {
    for (uint64_t bits = occupied[word]; bits != 0; bits &= bits - 1) {
      const int b = word * 64 + __builtin_ctzll(bits);
      nLeft += binDraws[b];
      binDraws[b] = 0;
      __m256i* hv = reinterpret_cast<__m256i*>(hist + b * L);
      __m256i sq = _mm256_setzero_si256(), dt = _mm256_setzero_si256();
      for (int v = 0; v < V; ++v) {
        left[v] = _mm256_add_epi16(left[v], _mm256_loadu_si256(hv + v));
        _mm256_storeu_si256(hv + v, _mm256_setzero_si256());
        sq = _mm256_add_epi32(sq, _mm256_madd_epi16(left[v], left[v]));
        dt = _mm256_add_epi32(dt, _mm256_madd_epi16(left[v], count[v]));
      }
      if (nLeft == node.total) continue;  // the last code: no boundary after it
      // 8 + 8 lanes -> [sq, sq, dt, dt] partial sums -> lane 0 = sum sq, lane 2 = sum dt.
      const __m256i pair = _mm256_hadd_epi32(sq, dt);  // per 128-bit half: sq01 sq23 dt01 dt23
      __m128i s = _mm_add_epi32(_mm256_castsi256_si128(pair), _mm256_extracti128_si256(pair, 1));
      s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xB1));
      const int64_t sumLeftSq = _mm_cvtsi128_si32(s);
      const int64_t dot = _mm_cvtsi128_si32(_mm_unpackhi_epi64(s, s));
      if (improves(sumLeftSq, dot, nLeft, node, best.score)) best.bin = b;
    }
  }
  return best;
}

inline bool cpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#endif

}  // namespace ta::detail
