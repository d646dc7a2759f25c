#pragma once
// The split-search kernels of one instruction-set level, as one table of named entries. Each
// instruction set's file (portable.cpp, avx2.cpp, avx512.cpp, avx512vbmi2.cpp) is built with its
// own compiler flags and exports only the table of what it adds; a level's table is the portable
// one with every higher file's entries laid over it up to that level (an empty entry keeps the
// lower level's kernel). The tree grower takes the table of the level in use (core/isa.hpp), built
// once; the tests take every level this CPU supports and compare them.
#include <cstdint>

#include "core/forest/kernels/common.hpp"
#include "core/isa.hpp"

namespace ta::detail {

// The histogram sweep of a node of more than kRankedSweepMaxRows rows: hist[code * L + class]
// (int16 draws), binDraws[code], the occupied codes ascending; zeroes what it reads.
using HistogramSweepFn = Boundary (*)(int16_t* hist, int32_t* binDraws, const uint16_t* codes,
                                      int n, const NodeClasses& node, double floor);
struct HistogramSweep {
  HistogramSweepFn sweep = nullptr;
  // Whether the sweep reads binDraws (else its caller leaves them zero and lists the occupied
  // codes through listOccupiedOfSeen).
  bool takesDraws = true;
};
// A node of at most kRankedSweepMaxRows rows, ranked by code and swept row by row.
using RankedSweepFn = Boundary (*)(const uint16_t* keys, int m, const int16_t* rowClasses,
                                   const int32_t* draws, const NodeClasses& node, double floor);
// Several candidate columns of a tiny node scored in one call (cols[b]: candidate b's codes).
using TinyNodeFn = void (*)(const uint8_t* const* cols, const uint32_t* idx,
                            const uint32_t* classDraws, int m, const NodeClasses& node,
                            double floor, TinyNodeScores* out);
// Candidates of a node of at most kSegmentedTinyNodeMaxRows rows, several to a register.
using SegmentedNodeFn = void (*)(const uint8_t* codes, const int32_t* offset, int candidates,
                                 const uint32_t* idx, const uint32_t* classDraws, int m,
                                 const NodeClasses& node, double floor, TinySegmentScores* out);
// The same two for a node of a presorted tree (its local rows `rows`).
using PresortedTinyNodeFn = void (*)(const uint8_t* const* order, const uint8_t* const* codes,
                                     const LocalRows& rows, const PresortedTree& tree, int m,
                                     const NodeClasses& node, double floor, TinyNodeScores* out);
using PresortedSegmentsFn = void (*)(const uint8_t* const* order, const uint8_t* const* codes,
                                     int candidates, const LocalRows& rows,
                                     const PresortedTree& tree, int m, const NodeClasses& node,
                                     double floor, TinySegmentScores* out);
// One candidate of a presorted tree's node of 65 to 127 rows.
using PresortedWideNodeFn = void (*)(const uint8_t* order, const uint8_t* codes,
                                     const LocalRows& rows, const PresortedTree& tree, int m,
                                     const NodeClasses& node, double floor, WideNodeScores* out);
// A presorted tree's node: its draws per class (count, L lanes), total, sum of squares, classes.
using PresortedCountsFn = PresortedNode (*)(const PresortedTree& tree, const LocalRows& rows,
                                            int32_t* count);
using PartitionFn = PartitionedNode (*)(const uint8_t* column, int bin, uint32_t* rows,
                                        uint32_t* classDraws, uint32_t m, uint32_t* right,
                                        uint32_t* rightClassDraws);
// The occupied codes, ascending, padded with kEmptyCode: from a byte per code (0xFF: occupied;
// zeroes the bytes), or from the draws per code.
using ListOccupiedOfSeenFn = int (*)(uint8_t* seen, int bins, uint16_t* codes);
using ListOccupiedOfDrawsFn = int (*)(const int32_t* binDraws, int bins, uint16_t* codes);
// A presorted tree's tables from its drawn rows rows[0..u) (ascending); returns the root's rows.
using PresortTreeFn = LocalRows (*)(const BinnedData& data, const uint32_t* rows, uint32_t u,
                                    const int* labels, int classes, const uint32_t* draws,
                                    PresortedTree& tree);
// A presorted tree's split node's children: its rows whose code in `column` is at most `bin`,
// and the others.
using SplitNodeRowsFn = void (*)(const uint8_t* column, const PresortedTree& tree, int bin,
                                 const LocalRows& node, LocalRows* left, LocalRows* right);

// Tiny-node calls: 16 rows of a candidate to a register; nodes of up to 16 rows score up to
// kTinyNodeMostCandidates candidates in one call, of 17-32 rows one fewer, of 33-64 rows up to
// kLargeTinyNodeMostCandidates (three or four registers a candidate).
constexpr int kTinyNodeMostRegisters = 4;
constexpr int kTinyNodeMostCandidates = 7;
constexpr int kLargeTinyNodeMostCandidates = 3;
// Segmented calls: segments of 4 or 8 lanes, up to this many registers a call.
constexpr int kMostSegmentRegisters = 4;
// The wide presorted kernels by the most rows they take: a node takes the first that fits it.
constexpr int kWideNodeKernelRows[3] = {80, 96, kWideNodeLanes};

// The kernels of nodes of up to L classes (L = 16 or 32 int16 or int32 lanes a class vector).
// Empty entries: not at this level (the grower then takes the next kernel down the list of
// docs/engine.md).
struct LaneKernels {
  HistogramSweep histogram;
  RankedSweepFn rankedSweep = nullptr;
  // By registers a candidate (1-4: nodes of up to 16, 32, 48, 64 rows), then candidates a call.
  TinyNodeFn tinyNodes[kTinyNodeMostRegisters][kTinyNodeMostCandidates] = {};
  // By segment (4 or 8 lanes: [0], [1]), then registers a call.
  SegmentedNodeFn segmentedNodes[2][kMostSegmentRegisters] = {};
  // By tree (narrow, of at most 64 rows, or wide), then as tinyNodes and segmentedNodes.
  PresortedTinyNodeFn presortedTinyNodes[2][kTinyNodeMostRegisters][kTinyNodeMostCandidates] = {};
  PresortedSegmentsFn presortedSegmentedNodes[2][2][kMostSegmentRegisters] = {};
  PresortedCountsFn presortedNodeCounts[2] = {};
  PresortedWideNodeFn presortedWideNodes[3] = {};  // by kWideNodeKernelRows

  TinyNodeFn tinyNode(int registers, int candidates) const {
    return tinyNodes[registers - 1][candidates - 1];
  }
  SegmentedNodeFn segmentedNode(int segmentLanes, int registers) const {
    return segmentedNodes[segmentLanes == 8][registers - 1];
  }
  PresortedTinyNodeFn presortedTinyNode(bool wideTree, int registers, int candidates) const {
    return presortedTinyNodes[wideTree][registers - 1][candidates - 1];
  }
  PresortedSegmentsFn presortedSegments(bool wideTree, int segmentLanes, int registers) const {
    return presortedSegmentedNodes[wideTree][segmentLanes == 8][registers - 1];
  }
  PresortedCountsFn presortedCounts(bool wideTree) const { return presortedNodeCounts[wideTree]; }
  // The smallest wide kernel that takes a node of m rows (65 <= m <= kPresortedTreeRows).
  PresortedWideNodeFn presortedWideNode(uint32_t m) const {
    return presortedWideNodes[m <= uint32_t(kWideNodeKernelRows[0])   ? 0
                              : m <= uint32_t(kWideNodeKernelRows[1]) ? 1
                                                                      : 2];
  }
  bool hasTinyNodes() const { return tinyNodes[0][0] != nullptr; }
  bool hasSegmentedNodes() const { return segmentedNodes[0][0] != nullptr; }
  bool hasPresortedTrees() const { return presortedTinyNodes[0][0][0] != nullptr; }
};

struct KernelTable {
  Isa isa = Isa::Portable;
  LaneKernels lanes16, lanes32;
  PartitionFn partition = nullptr;  // empty: the grower's scalar loop
  ListOccupiedOfSeenFn listOccupiedOfSeen = nullptr;
  ListOccupiedOfDrawsFn listOccupiedOfDraws = nullptr;
  PresortTreeFn presortTree = nullptr;  // with the presorted kernels
  SplitNodeRowsFn splitNodeRows = nullptr;

  // The kernels of nodes of `lanes` (16 or 32) class lanes; null for 0 (more than 32 classes).
  const LaneKernels* forLanes(int lanes) const {
    return lanes == 16 ? &lanes16 : lanes == 32 ? &lanes32 : nullptr;
  }
};

// The table of the level in use (isaLevel()), built at the first call.
const KernelTable& kernelTable();
// The table of `level` (at most isaSupported()).
const KernelTable& kernelTableAt(Isa level);

// What each instruction set's file adds over the level below.
const KernelTable& portableKernels();
const KernelTable& avx2Kernels();
const KernelTable& avx512Kernels();
const KernelTable& avx512Vbmi2Kernels();

}  // namespace ta::detail
