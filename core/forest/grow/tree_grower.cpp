// The tree grower's node loop and the scheduling of a split node's children: depth first, the
// left child grown first, a pure child made a leaf at once (it would draw no random number).
#include "core/forest/grow/tree_grower.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <type_traits>

// The grower's steps, one concept a header, compiled here as one translation unit, so that the
// node loop's steps can inline into each other as they did when the grower was one class in one
// file (a per-participant tree takes a few microseconds: a call per step and node is a cost there).
#include "core/forest/grow/general_split.hpp"
#include "core/forest/grow/node_counts.hpp"
#include "core/forest/grow/partition.hpp"
#include "core/forest/grow/split_choice.hpp"
#include "core/forest/grow/tiny_node_split.hpp"

namespace ta::detail {

TreeGrower::TreeGrower(const TrainContext& ctx, Workspace& ws)
    : ctx_(ctx),
      ws_(ws),
      fastPath_(fastPathFits(ctx, ws)),
      lanes_(fastPath_ ? lanes(ctx) : 0),
      table_(kernelTable()),
      kernels_(table_.forLanes(lanes_)),
      segmentOffsetsFit_(int64_t(ctx.data->rows) * ctx.data->features <=
                         std::numeric_limits<int32_t>::max()),
      partition_(ctx.data->rows <= std::numeric_limits<int32_t>::max() ? table_.partition
                                                                       : nullptr) {}

inline bool TreeGrower::fastPathFits(const TrainContext& ctx, const Workspace& ws) {
  if (ctx.weighted || ctx.classes > 256) return false;
  if (ctx.data->rows <= 65535) return true;
  return *std::max_element(ws.multiplicity.begin(), ws.multiplicity.end()) <= 65535;
}

inline const Node* TreeGrower::grow(Rng& rng, Tree* tree, double* importance) {
  uint32_t drawBits = 0;
  const uint32_t drawn = compactDrawnRows(drawBits);
  startTree(drawn, drawBits);
  prepareScratch();
  while (ws_.stackTop > 0) {
    // Read in place: a copy would load the entry in wider pieces than it was stored in.
    if (presorted_) {
      processPresortedNode(ws_.stack[--ws_.stackTop], rng, importance);
      continue;
    }
    const Pending job = ws_.stack[--ws_.stackTop];
    if (fastPath_ && job.end - job.start == 2 && splitTwoRows(job, rng, importance)) continue;
    if (ctx_.weighted)
      processNode<true>(job, rng, importance);
    else
      processNode<false>(job, rng, importance);
  }
  if (tree) tree->nodes.assign(ws_.nodes.begin(), ws_.nodes.end());
  return ws_.nodes.data();
}

// The drawn rows into ws_.index, compacted without a branch (about a third of the rows are not
// drawn); drawBits: the or of their draws.
inline uint32_t TreeGrower::compactDrawnRows(uint32_t& drawBits) {
  const uint32_t allRows = uint32_t(ctx_.data->rows);
  ws_.index.resize(allRows);
  uint32_t drawn = 0;
  for (uint32_t i = 0; i < allRows; ++i) {
    ws_.index[drawn] = i;
    drawn += ws_.multiplicity[i] > 0;
    drawBits |= ws_.multiplicity[i];
  }
  ws_.index.resize(drawn);
  return drawn;
}

// The root on the stack; a tree of few rows with the presorted kernels is presorted.
inline void TreeGrower::startTree(uint32_t drawn, uint32_t drawBits) {
  const BinnedData& d = *ctx_.data;
  ws_.nodes.clear();
  ws_.nodes.emplace_back();
  if (ws_.stack.size() < ws_.index.size() + 2) ws_.stack.resize(ws_.index.size() + 2);
  presorted_ = fastPath_ && kernels_ && kernels_->hasPresortedTrees() && !d.orderedRows.empty() &&
               drawn <= uint32_t(kPresortedTreeRows) && drawBits <= kTinyNodeMaxDraws;
  wide_ = drawn > 64;
  ws_.stack[0] = {0, drawn, 0, 0,
                  presorted_
                      ? table_.presortTree(d, ws_.index.data(), drawn, ctx_.labels->data(),
                                           ctx_.classes, ws_.multiplicity.data(), ws_.presorted)
                      : LocalRows{}};
  ws_.stackTop = 1;
}

inline void TreeGrower::prepareScratch() {
  ws_.featurePerm.resize(size_t(ctx_.data->features));
  std::iota(ws_.featurePerm.begin(), ws_.featurePerm.end(), 0);
  const size_t c = size_t(ctx_.classes);
  ws_.classLeftInt.resize(c);
  ws_.nodeCountInt.resize(c);
  ws_.classLeftW.resize(c);
  ws_.nodeCountW.resize(c);
  if (fastPath_) prepareFastPath();
  ws_.partitionRight.resize(ws_.index.size());
  ws_.keys.resize(ws_.index.size());
  ws_.sortedKeys.resize(ws_.index.size());
  ws_.radixTemp.resize(ws_.index.size());
}

inline void TreeGrower::prepareFastPath() {
  const size_t rows = ws_.index.size();
  const int c = ctx_.classes;
  ws_.classDraws.resize(rows);
  ws_.partitionRightClassDraws.resize(rows);
  for (size_t j = 0; j < (presorted_ ? 0 : rows); ++j) {  // presorted: listed per node
    const uint32_t row = ws_.index[j];
    ws_.classDraws[j] = uint32_t((*ctx_.labels)[row]) << kKeyClassShift | ws_.multiplicity[row];
  }
  ws_.keys32.resize(rows);
  ws_.keysTemp32.resize(rows);
  ws_.left64.assign(size_t(c), 0);
  ws_.nodeCount32.assign(size_t(std::max(c, lanes_)), 0);
  ws_.rowClasses.resize(size_t((kRankedSweepMaxRows + 1) * lanes_));  // the last row stays 0
  ws_.rowDraws.resize(kRankedSweepMaxRows + 1);
  // All zero between uses (every sweep re-zeroes what its scatter wrote): set once per
  // workspace, not per tree (8-16 KB a tree is a tenth of a small per-participant tree).
  const size_t histogramSize = size_t(kHistogramRows * lanes_);
  if (ws_.hist16.size() != histogramSize) {
    ws_.hist16.assign(histogramSize, 0);
    ws_.binDraws.assign(kHistogramRows, 0);
    ws_.seenCodes.assign(256 + 32, 0);
  }
}

template <bool Weighted>
inline void TreeGrower::processNode(const Pending& job, Rng& rng, double* importance) {
  using W = std::conditional_t<Weighted, double, int64_t>;
  const int c = ctx_.classes;
  W* counts = Weighted ? reinterpret_cast<W*>(ws_.nodeCountW.data())
                       : reinterpret_cast<W*>(ws_.nodeCountInt.data());
  W* left = Weighted ? reinterpret_cast<W*>(ws_.classLeftW.data())
                     : reinterpret_cast<W*>(ws_.classLeftInt.data());
  const NodeDraws draws = countNode<Weighted>(job, counts);
  int nonEmpty = 0;
  W total = 0, sumSq = 0;
  for (int k = 0; k < c; ++k) {
    nonEmpty += counts[k] > 0;
    total += counts[k];
    sumSq += counts[k] * counts[k];
  }
  const bool stop = nonEmpty <= 1 || draws.samples <= ctx_.minNodeSize ||
                    (ctx_.maxDepth > 0 && job.depth >= ctx_.maxDepth);
  Split best;
  if (!stop) {
    if constexpr (!Weighted) {
      if (fastPath_)
        best =
            lanes_ == 16
                ? unweightedSplit<16>(job.start, job.end, rng, counts, total, sumSq, draws.drawBits)
            : lanes_ == 32
                ? unweightedSplit<32>(job.start, job.end, rng, counts, total, sumSq, draws.drawBits)
                : unweightedSplit<0>(job.start, job.end, rng, counts, total, sumSq, draws.drawBits);
      else
        best = findSplit<Weighted>(job, rng, counts, left, total, sumSq);
    } else {
      best = findSplit<Weighted>(job, rng, counts, left, total, sumSq);
    }
  }
  if (best.feature < 0) {
    makeLeaf(job.node, counts, rng);
    return;
  }
  const Sides sides = partition(job, best, !Weighted && fastPath_);
  const int32_t child = writeSplit(job.node, best, double(sumSq) / double(total), importance);
  // A pure leaf draws no random number (no tie to break), so growing it here instead of from
  // the stack leaves the random stream, and the tree, as they were.
  const bool leftPure =
      !Weighted && fastPath_ && ((sides.allLeft ^ sides.anyLeft) >> kKeyClassShift) == 0;
  const bool rightPure =
      !Weighted && fastPath_ && ((sides.allRight ^ sides.anyRight) >> kKeyClassShift) == 0;
  // Right pushed first so the left subtree is grown first (depth-first, deterministic).
  if (rightPure)
    ws_.nodes[size_t(child) + 1].left = int32_t(sides.anyRight >> kKeyClassShift);
  else
    ws_.stack[ws_.stackTop++] = {sides.lo, job.end, child + 1, job.depth + 1, {}};
  if (leftPure)
    ws_.nodes[size_t(child)].left = int32_t(sides.anyLeft >> kKeyClassShift);
  else
    ws_.stack[ws_.stackTop++] = {job.start, sides.lo, child, job.depth + 1, {}};
}

// processNode for a presorted tree: the node is its mask of local rows; its class counts and its
// children's rows are a few mask operations, without a pass over its rows.
// `job` is the stack's top entry, which the children's entries overwrite: read before.
inline void TreeGrower::processPresortedNode(const Pending& job, Rng& rng, double* importance) {
  const int32_t nodeIndex = job.node, depth = job.depth;
  const LocalRows rows = job.localRows;
  const PresortedTree& tree = ws_.presorted;
  int32_t* nodeCount = ws_.nodeCount32.data();  // lanes_ lanes: zero past the classes
  const PresortedNode n = kernels_->presortedCounts(wide_)(tree, rows, nodeCount);
  const bool oneClass = (n.classes & (n.classes - 1)) == 0;
  const bool stop =
      oneClass || n.total <= ctx_.minNodeSize || (ctx_.maxDepth > 0 && depth >= ctx_.maxDepth);
  Split best;
  if (!stop) {
    const NodeClasses node{nodeCount, n.total, n.sumSq};
    const uint32_t m = uint32_t(n.rows);
    // Presorted trees are grown only where every presorted kernel is there (presorted_).
    if (m > uint32_t(kTinyNodeMaxRows)) {
      best = wideNodeSplit(rng, m, rows, node);
    } else if (m == 2) {
      best = twoRowSplit(rng, rows, n.total);
    } else if (m <= uint32_t(kSegmentedTinyNodeMaxRows)) {
      best = segmentedTinySplit(rng, nullptr, nullptr, m, rows, node);
    } else {
      best = tinyNodeSplit(rng, nullptr, nullptr, m, rows, node);
    }
  }
  if (best.feature < 0) {
    if (oneClass) {  // makeLeaf's result, without its loop: no tie to break
      Node& leaf = ws_.nodes[size_t(nodeIndex)];
      leaf.feature = kLeaf;
      leaf.left = __builtin_ctz(n.classes);
    } else {  // with the counts as makeLeaf takes them
      int64_t* counts = ws_.nodeCountInt.data();
      for (int k = 0; k < ctx_.classes; ++k)
        counts[k] = nodeCount[k];
      makeLeaf(nodeIndex, counts, rng);
    }
    return;
  }
  LocalRows leftRows, rightRows;
  table_.splitNodeRows(ctx_.data->column(best.feature), tree, best.bin, rows, &leftRows,
                       &rightRows);
  const int32_t child = writeSplit(nodeIndex, best, double(n.sumSq) / double(n.total), importance);
  // A pure child is a leaf at once: growing it would draw no random number (no tie to break),
  // so the tree is the one processNode grows, without the child's trip through the stack.
  if (!makePureLeaf(child + 1, rightRows))
    ws_.stack[ws_.stackTop++] = {0, 0, child + 1, depth + 1, rightRows};
  if (!makePureLeaf(child, leftRows))
    ws_.stack[ws_.stackTop++] = {0, 0, child, depth + 1, leftRows};
}

// If all of a presorted tree's `rows` are of one class, makes node `nodeIndex` its leaf.
inline bool TreeGrower::makePureLeaf(int32_t nodeIndex, const LocalRows& rows) {
  const PresortedTree& tree = ws_.presorted;
  const int first = firstLocalRow(rows);
  const int cls = tree.cls[first];
  if (((rows.word[0] & ~tree.classRows[0][cls]) | (rows.word[1] & ~tree.classRows[1][cls])) != 0)
    return false;
  Node& leaf = ws_.nodes[size_t(nodeIndex)];
  leaf.feature = kLeaf;
  leaf.left = cls;
  return true;
}

// A node of two rows of two classes, the commonest size of node that splits: the first candidate
// whose codes of them differ splits it into two pure leaves, the lower code going left, which
// is what processNode finds (its score is the node's total: nothing can beat it), without the
// node's passes over its rows. False, having drawn nothing, if processNode has more to do:
// a pure node, or one that a limit stops.
inline bool TreeGrower::splitTwoRows(const Pending& job, Rng& rng, double* importance) {
  const uint32_t rowA = ws_.index[job.start], rowB = ws_.index[job.start + 1];
  const uint32_t a = ws_.classDraws[job.start], b = ws_.classDraws[job.start + 1];
  const int classA = int(a >> kKeyClassShift), classB = int(b >> kKeyClassShift);
  const int64_t drawsA = a & kKeyDrawsMask, drawsB = b & kKeyDrawsMask;
  if (classA == classB || drawsA + drawsB <= ctx_.minNodeSize ||
      (ctx_.maxDepth > 0 && job.depth >= ctx_.maxDepth))
    return false;
  const BinnedData& d = *ctx_.data;
  const int mtry = std::min(ctx_.mtry, d.features);
  for (int k = 0; k < mtry; ++k) {
    const int feature = drawCandidate(k, rng);
    const uint8_t* column = d.column(feature);
    const uint8_t codeA = column[rowA], codeB = column[rowB];
    if (codeA == codeB) continue;
    const int64_t total = drawsA + drawsB, sumSq = drawsA * drawsA + drawsB * drawsB;
    const int32_t child = writeSplit(job.node, {double(total), feature, std::min(codeA, codeB)},
                                     double(sumSq) / double(total), importance);
    const bool aGoesLeft = codeA < codeB;
    ws_.nodes[size_t(child)].left = aGoesLeft ? classA : classB;
    ws_.nodes[size_t(child) + 1].left = aGoesLeft ? classB : classA;
    return true;
  }
  int64_t* counts = ws_.nodeCountInt.data();  // no candidate separates them
  std::fill(counts, counts + ctx_.classes, 0);
  counts[classA] = drawsA;
  counts[classB] = drawsB;
  makeLeaf(job.node, counts, rng);
  return true;
}

// Node nodeIndex splits as `best`, its children appended (returns the left one's index); the
// decrease from the node's own score (sum n_k^2 / n) goes to the feature's importance.
inline int32_t TreeGrower::writeSplit(int32_t nodeIndex, const Split& best, double nodeScore,
                                      double* importance) {
  const BinnedData& d = *ctx_.data;
  Node& node = ws_.nodes[size_t(nodeIndex)];
  node.feature = uint16_t(best.feature);
  node.bin = uint8_t(best.bin);
  node.threshold = d.splitValue[d.binOffset[size_t(best.feature)] + uint32_t(best.bin)];
  const int32_t child = int32_t(ws_.nodes.size());
  node.left = child;
  importance[size_t(best.feature)] += best.score - nodeScore;
  ws_.nodes.emplace_back();
  ws_.nodes.emplace_back();
  return child;
}

template <typename W>
inline void TreeGrower::makeLeaf(int32_t nodeIndex, const W* counts, Rng& rng) {
  // Majority of the (weighted) bootstrap counts; ties broken at random like ranger.
  W best = -1;
  int bestClass = 0, ties = 0;
  for (int k = 0; k < ctx_.classes; ++k) {
    if (counts[k] > best) {
      best = counts[k];
      bestClass = k;
      ties = 1;
    } else if (counts[k] == best && counts[k] > 0) {
      ++ties;
      if (rng.below(uint32_t(ties)) == 0) bestClass = k;
    }
  }
  Node& node = ws_.nodes[size_t(nodeIndex)];
  node.feature = kLeaf;
  node.left = bestClass;
}

const Node* growTree(const TrainContext& ctx, Workspace& ws, Rng& rng, Tree* tree,
                     double* importance) {
  const int64_t n = ctx.data->rows;
  ws.multiplicity.assign(size_t(n), 0);
  for (int64_t i = 0; i < n; ++i)
    ++ws.multiplicity[rng.below(uint32_t(n))];
  return TreeGrower(ctx, ws).grow(rng, tree, importance);
}

}  // namespace ta::detail
