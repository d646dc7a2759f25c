// The AVX-512 VBMI2 level's kernels (the AVX-512 level's flags and VBMI, VBMI2, BITALG): presorted
// trees, whose nodes are bit masks of the tree's rows and whose columns come sorted, and the
// occupied codes listed 64 at a time. Built with the VBMI2 flags of CMakeLists.txt; exports only
// its kernel table.
#if defined(__x86_64__)
#include <algorithm>
#include <iterator>

#include "core/forest/kernels/avx512.hpp"
#include "core/forest/kernels/table.hpp"

// GCC 12's AVX-512 headers self-initialise their "undefined" registers, which -Wuninitialized
// reports at every inlined use.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace ta::detail {
namespace {

// Trees of a forest of at most kPresortedForestRows rows (every per-participant forest; at most 127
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

__attribute__((always_inline)) inline __m512i byteLanes() {
  return _mm512_set_epi8(63, 62, 61, 60, 59, 58, 57, 56, 55, 54, 53, 52, 51, 50, 49, 48, 47, 46, 45,
                         44, 43, 42, 41, 40, 39, 38, 37, 36, 35, 34, 33, 32, 31, 30, 29, 28, 27, 26,
                         25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6,
                         5, 4, 3, 2, 1, 0);
}

// listOccupiedOfSeen with AVX-512 VBMI2: 64 codes a step, the occupied ones' numbers compressed
// out of registers of 32 words (no table of positions, no loop over bytes of the mask).
inline int listOccupiedOfSeenAvx512(uint8_t* seen, int bins, uint16_t* codes) {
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
__attribute__((always_inline)) inline __m512i appendBytes(__m512i low, int count, __m512i high) {
  const __mmask64 behind = count >= 64 ? 0 : ~uint64_t(0) << count;
  return _mm512_mask_permutexvar_epi8(
      low, behind, _mm512_sub_epi8(byteLanes(), _mm512_set1_epi8(char(count))), high);
}

// All of them, in two registers: out[1] takes `fill` where `high` runs out.
__attribute__((always_inline)) inline void concatenate(__m512i low, int count, __m512i high,
                                                       __m512i fill, __m512i* out) {
  const __mmask64 behind = count >= 64 ? 0 : ~uint64_t(0) << count;
  out[0] = appendBytes(low, count, high);
  out[1] = _mm512_mask_permutexvar_epi8(
      fill, ~behind, _mm512_add_epi8(byteLanes(), _mm512_set1_epi8(char(64 - count))), high);
}

// tree.classRows and tree.drawBitRows from tree.cls and tree.draws (u local rows, `classes`
// classes); tree.order and tree.codes of every column, from the forest's per-column order
// (orderedRows, orderedCodes: kPresortedForestRows bytes a column) and tree.localOf.
inline void orderTreeColumns(const uint8_t* orderedRows, const uint8_t* orderedCodes, int features,
                             uint32_t u, int classes, PresortedTree& tree) {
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
    const uint8_t* rows = orderedRows + size_t(f) * kPresortedForestRows;
    const uint8_t* codes = orderedCodes + size_t(f) * kPresortedForestRows;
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
// most kPresortedForestRows rows), with their classes and draws (<= kTinyNodeMaxDraws) indexed by
// row: its tables, and the root's local rows.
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
inline void splitNodeRows(const uint8_t* column, const PresortedTree& tree, int bin,
                          const LocalRows& node, LocalRows* left, LocalRows* right) {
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

// From the bit masks of the classes and of the draws' bits (Words: 1 in a narrow tree).
template <int L, int Words>
PresortedNode presortedNodeCounts(const PresortedTree& tree, const LocalRows& rows,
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
__attribute__((always_inline)) inline __m128i quarterOf(__m512i v, int r) {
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
__attribute__((always_inline)) inline __mmask64 inNode(__m512i ids, const LocalRows& rows) {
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
__attribute__((always_inline)) inline void wideNodeRowsInOrder(const uint8_t* order,
                                                               const uint8_t* codes,
                                                               const LocalRows& rows,
                                                               __m512i* local, __m512i* code) {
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
__attribute__((always_inline)) inline void nodeRowsInOrder(const uint8_t* order,
                                                           const uint8_t* codes,
                                                           const LocalRows& rows, __m512i& local,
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
void scorePresortedTinyNodeAvx512(const uint8_t* const* order, const uint8_t* const* codes,
                                  const LocalRows& rows, const PresortedTree& tree, int m,
                                  const NodeClasses& node, double floor, TinyNodeScores* out) {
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
  const auto rowsOf = [&](int i) __attribute__((always_inline)) {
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
void scorePresortedWideNodeAvx512(const uint8_t* order, const uint8_t* codes, const LocalRows& rows,
                                  const PresortedTree& tree, int m, const NodeClasses& node,
                                  double floor, WideNodeScores* out) {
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
  const auto rowsOf = [&](int r) __attribute__((always_inline)) {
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

// scoreSegmentedTinyNodeAvx512 for a node of a presorted tree (as scorePresortedTinyNodeAvx512):
// each candidate's node rows in order, compressed from its tree order, to its segment.
template <int L, int S, int G, int Words>
void scorePresortedSegmentsAvx512(const uint8_t* const* order, const uint8_t* const* codes,
                                  int candidates, const LocalRows& rows, const PresortedTree& tree,
                                  int m, const NodeClasses& node, double floor,
                                  TinySegmentScores* out) {
  constexpr int C = 16 / S;  // candidates a register
  // Candidate b's node rows (local numbers, codes) in order, in the low bytes.
  const auto nodeRowsOf = [&](int b, __m128i& local, __m128i& code) __attribute__((always_inline)) {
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
  const auto rowsOf = [&](int g) __attribute__((always_inline)) {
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

template <int L, int Rows, int Words, size_t... B>
void addPresortedTinyNodes(PresortedTinyNodeFn* kernels, std::index_sequence<B...>) {
  ((kernels[B] = &scorePresortedTinyNodeAvx512<L, int(B) + 1, Rows, Words>), ...);
}

template <int L, int S, int Words, size_t... G>
void addPresortedSegments(PresortedSegmentsFn* kernels, std::index_sequence<G...>) {
  ((kernels[G] = &scorePresortedSegmentsAvx512<L, S, int(G) + 1, Words>), ...);
}

// The kernels of a narrow (Words 1) or wide (2) tree.
template <int L, int Words>
void addPresortedTree(LaneKernels& k) {
  constexpr int tree = Words - 1;
  PresortedTinyNodeFn(*tiny)[kTinyNodeMostCandidates] = k.presortedTinyNodes[tree];
  addPresortedTinyNodes<L, 16, Words>(tiny[0], std::make_index_sequence<kTinyNodeMostCandidates>());
  addPresortedTinyNodes<L, 32, Words>(tiny[1],
                                      std::make_index_sequence<kTinyNodeMostCandidates - 1>());
  addPresortedTinyNodes<L, 48, Words>(tiny[2],
                                      std::make_index_sequence<kLargeTinyNodeMostCandidates>());
  addPresortedTinyNodes<L, 64, Words>(tiny[3],
                                      std::make_index_sequence<kLargeTinyNodeMostCandidates>());
  addPresortedSegments<L, 4, Words>(k.presortedSegmentedNodes[tree][0],
                                    std::make_index_sequence<kMostSegmentRegisters>());
  addPresortedSegments<L, 8, Words>(k.presortedSegmentedNodes[tree][1],
                                    std::make_index_sequence<kMostSegmentRegisters>());
  k.presortedNodeCounts[tree] = &presortedNodeCounts<L, Words>;
}

template <int L>
LaneKernels laneKernels() {
  LaneKernels k;
  addPresortedTree<L, 1>(k);
  addPresortedTree<L, 2>(k);
  k.presortedWideNodes[0] = &scorePresortedWideNodeAvx512<L, kWideNodeKernelRows[0]>;
  k.presortedWideNodes[1] = &scorePresortedWideNodeAvx512<L, kWideNodeKernelRows[1]>;
  k.presortedWideNodes[2] = &scorePresortedWideNodeAvx512<L, kWideNodeKernelRows[2]>;
  return k;
}

KernelTable avx512Vbmi2Table() {
  KernelTable t;
  t.isa = Isa::Avx512Vbmi2;
  t.lanes16 = laneKernels<16>();
  t.lanes32 = laneKernels<32>();
  t.listOccupiedOfSeen = &listOccupiedOfSeenAvx512;
  t.presortTree = &presortTree;
  t.splitNodeRows = &splitNodeRows;
  return t;
}

}  // namespace

const KernelTable& avx512Vbmi2Kernels() {
  static const KernelTable table = avx512Vbmi2Table();
  return table;
}

}  // namespace ta::detail

#pragma GCC diagnostic pop
#else  // not x86-64: nothing over the portable level
#include "core/forest/kernels/table.hpp"

namespace ta::detail {

const KernelTable& avx512Vbmi2Kernels() {
  static const KernelTable none;
  return none;
}

}  // namespace ta::detail
#endif
