#pragma once
// What the split-search kernels share: the node they score, the boundary they find, the scores
// they hand back, the presorted tree's tables, and the one scoring order they all follow.
//
// Every kernel finds, for one candidate column of one node, the best boundary "codes <= bin go
// left" by ranger's Gini form: score = sum_k l_k^2 / n_l + sum_k r_k^2 / n_r (larger is better).
// Counts are integers and the score is formed from exact doubles in one fixed order (improves()),
// so every kernel, at every instruction-set level, and the general weighted search
// (core/forest/grow/general_split.hpp) choose the same boundary: only a strictly better score
// than `floor` is taken, ties go to the lower code. The kernels themselves live one file per
// instruction set (portable.cpp, avx2.cpp, avx512.cpp, avx512vbmi2.cpp), reached through
// core/forest/kernels/table.hpp; docs/engine.md draws the whole.
#include <cstdint>
#include <type_traits>
#include <vector>

#include "core/forest/binned_data.hpp"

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

// A boundary with score num / den against the best so far. (Always inlined, like improves():
// the kernels' files, each built for its own instruction set, must not share an out-of-line copy.)
__attribute__((always_inline)) inline bool beatsScore(double num, double den, double& bestScore) {
  if (!(num > bestScore * den)) return false;
  bestScore = num / den;
  return true;
}

// One boundary's score, in the one order every kernel uses.
__attribute__((always_inline)) inline bool improves(int64_t sumLeftSq, int64_t dot, int64_t nLeft,
                                                    const NodeClasses& node, double& bestScore) {
  // sum_k (n_k - l_k)^2 = sumSq - 2 sum_k n_k l_k + sum_k l_k^2
  const double sumLeft = double(sumLeftSq);
  const double sumRight = double(node.sumSq - 2 * dot + sumLeftSq);
  const double left = double(nLeft);
  const double right = double(node.total) - left;
  return beatsScore(sumLeft * right + sumRight * left, left * right, bestScore);
}

// Nodes of at most kRankedSweepMaxRows rows skip the histogram: the rows are ranked by code (each
// key compared with all others in two registers, no branch), then swept in that order, each row
// adding its own class vector (rowClasses[q]: draws in its class's lane) to the left counts; a row
// is a boundary when the next row's code differs. The same boundaries, integers and improves()
// order as the histogram sweep, without scattering, listing occupied codes, or their mispredicted
// loops.
constexpr int kRankedSweepMaxRows = 32;  // (avx2.cpp)

// Tiny nodes (avx512.cpp): at most kTinyNodeMaxRows rows, none drawn more than kTinyNodeMaxDraws
// times, sorted in registers and every boundary scored at once.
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

// Presorted trees (avx512vbmi2.cpp): the trees of forests of at most kPresortedForestRows rows that
// draw at most kPresortedTreeRows distinct rows; their nodes are masks of the tree's local rows.
constexpr int kPresortedTreeRows = 127;
constexpr int kPresortedStride = 128;  // bytes a column of a tree's order and codes
constexpr int kNotDrawn = 0xFF;        // local number of a row the tree did not draw

struct LocalRows {
  uint64_t word[2];  // bit j of word j / 64: local row j
};

struct PresortedTree {
  // The kernels read whole registers of these; lanes past the tree's rows stay as they were
  // (zero at first, so no read is of uninitialised memory).
  alignas(64) uint8_t cls[kPresortedStride] = {};          // class of each local row
  alignas(64) uint8_t draws[kPresortedStride] = {};        // and its draws
  alignas(64) uint8_t row[kPresortedStride] = {};          // and its row of the forest's data
  alignas(64) uint8_t localOf[kPresortedForestRows] = {};  // per data row: its local row, kNotDrawn
  alignas(64) uint64_t classRows[2][32] = {};  // per word, per class (<= 32): its local rows
  uint64_t drawBitRows[2][3] = {};             // per word, per bit of the draws: rows with it
  // order[f * kPresortedStride + k]: the local row with the k-th smallest code of column f;
  // codes: that code. Past the tree's rows: local row 127 (never drawn) and code 0xFF.
  std::vector<uint8_t> order, codes;
};

// What the split search needs of a presorted tree's node: its draws per class (count[0..L), the
// caller's), their sum and sum of squares, the classes it has (a bit each) and its rows.
struct PresortedNode {
  int64_t total, sumSq;
  uint32_t classes;
  int rows;
};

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

}  // namespace ta::detail
