// Random Forest training and prediction. Layout and tricks (see docs/engine.md):
// - columns binned once per training set into 8-bit codes (core/forest/binning.hpp), column-major,
//   so one candidate column of a node is a small, cache-resident byte array;
// - bootstrap as per-row multiplicities (identical to ranger's duplicated rows for Gini, counts,
//   and leaf votes) so a node holds each distinct row once;
// - a node is a [start, end) range of one per-tree index array, partitioned stably; nothing is
//   allocated per node (all scratch lives in a per-thread Workspace);
// - split search (core/forest/split.hpp): with AVX-512, nodes of up to 64 rows sorted in
//   registers and all boundaries scored at once, several candidates per call; otherwise small
//   nodes ranked by code and swept row by row; larger ones through a histogram of draws per
//   (code, class) swept in ascending code order, the left class counts in SIMD lanes; more than
//   32 classes: a sort of packed (code, class, draws) keys and one sweep with O(1) Gini updates;
//   class-weighted forests use the general double-precision search. All evaluate ranger's
//   criterion sum_l/n_l + sum_r/n_r identically, so they grow the same trees;
// - trees are independent tasks seeded by (seed, tree), written to their own slot: output is
//   identical for any thread count.
#include "core/forest/forest.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <numeric>
#include <stdexcept>

#include "core/error.hpp"
#include "core/forest/binning.hpp"
#include "core/forest/split.hpp"
#include "core/random.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace {

constexpr uint16_t kLeaf = 0xFFFF;
// Nothing in a forest file grows with the class count, yet every prediction allocates
// rows x classes votes: a tiny file must not be able to declare millions of classes.
constexpr uint32_t kMaxClasses = 1u << 16;

struct Node {
  float threshold = 0;  // x <= threshold goes left
  uint16_t feature = kLeaf;
  uint8_t bin = 0;  // the same split on the training codes (OOB prediction)
  uint8_t reserved = 0;
  int32_t left = 0;  // right child = left + 1; for a leaf: the class
};
static_assert(sizeof(Node) == 12);

struct Tree {
  std::vector<Node> nodes;
};

template <typename Fetch>
int32_t leafClass(const Node* nodes, Fetch value) {
  int32_t i = 0;
  while (nodes[i].feature != kLeaf)
    i = nodes[i].left + (value(nodes[i]) ? 0 : 1);
  return nodes[i].left;
}

int predictRow(const Node* nodes, const float* row) {
  return leafClass(nodes, [row](const Node& n) { return row[n.feature] <= n.threshold; });
}

// kWalkTogether consecutive rows (row-major, `stride` floats apart) walk one tree in lock step:
// their node loads are independent, so the memory system serves them at once, where one walk
// waits on each node in turn (a forest of 500 deep trees does not fit the caches). A row at its
// leaf stays there; the walk ends when all are. Yields each row's leaf class.
constexpr int kWalkTogether = 8;
void walkTogether(const Node* nodes, const float* rows, int64_t stride, int32_t* leafClass) {
  int32_t at[kWalkTogether] = {};
  for (bool moving = true; moving;) {
    moving = false;
    for (int k = 0; k < kWalkTogether; ++k) {
      const Node& node = nodes[at[k]];
      const bool leaf = node.feature == kLeaf;
      const float value = rows[k * stride + (leaf ? 0 : node.feature)];
      const int32_t next = node.left + (value <= node.threshold ? 0 : 1);
      at[k] = leaf ? at[k] : next;
      moving |= !leaf;
    }
  }
  for (int k = 0; k < kWalkTogether; ++k)
    leafClass[k] = nodes[at[k]].left;
}

// Adds the vote of the tree `nodes` for each of the rows [begin, end) of x to votes (rows x
// classes).
void addVotes(const Node* nodes, const FeatureMatrix& x, int64_t begin, int64_t end,
              Eigen::MatrixXi& votes) {
  int64_t i = begin;
  for (; i + kWalkTogether <= end; i += kWalkTogether) {
    int32_t leaf[kWalkTogether];
    walkTogether(nodes, &x(i, 0), x.cols(), leaf);
    for (int k = 0; k < kWalkTogether; ++k)
      ++votes(i + k, leaf[k]);
  }
  for (; i < end; ++i)
    ++votes(i, predictRow(nodes, x.row(i).data()));
}

// Copies n 32-bit words. Most nodes are small, and for them a plain loop beats the call to
// memmove that std::copy (and the compiler, for a plain loop) makes of it.
__attribute__((optimize("no-tree-loop-distribute-patterns"))) inline void copyWords(
    const uint32_t* from, uint32_t n, uint32_t* to) {
  if (n > 64) {
    std::copy(from, from + n, to);
    return;
  }
  for (uint32_t i = 0; i < n; ++i)
    to[i] = from[i];
}

constexpr int64_t kTreesPerProgressReport = 16;

// Scratch of one worker thread, reused for every tree it grows.
struct alignas(64) Workspace {           // one cache-line-aligned slot per worker: no false sharing
  std::vector<uint32_t> multiplicity;    // bootstrap count per row
  std::vector<uint32_t> index;           // rows of the current tree, node ranges partitioned stably
  std::vector<uint32_t> partitionRight;  // a node's right-child rows while partitioning
  std::vector<uint64_t> keys;            // (code << 48 | class << 32 | weight) for the sort path
  std::vector<uint64_t> sortedKeys;
  std::vector<uint64_t> radixTemp;
  // The unweighted kernels (core/forest/split.hpp). hist16, binDraws and seenCodes are all zero
  // between uses.
  // Beside index, partitioned with it (fast path): each row's class << 16 | draws, so a node's
  // rows are one contiguous read instead of two random ones per row.
  std::vector<uint32_t> classDraws, partitionRightClassDraws;
  std::vector<uint32_t> keys32, keysTemp32;
  std::vector<int64_t> left64;
  std::vector<int32_t> nodeCount32;
  std::vector<int16_t> hist16;
  std::vector<int16_t> rowClasses;  // the ranked sweep: per row, its draws in its class's lane
  std::vector<int32_t> rowDraws;
  std::vector<int32_t> binDraws;
  std::vector<uint8_t> seenCodes;  // for sweeps that do not take binDraws: 0xFF per occupied code
  std::vector<int64_t> classLeftInt, nodeCountInt;
  std::vector<double> classLeftW, nodeCountW;
  std::vector<int> featurePerm;
  std::vector<Node> nodes;
  struct Pending {
    uint32_t start, end;
    int32_t node;
    int32_t depth;
    detail::LocalRows localRows;  // presorted trees: the node's rows (detail::PresortedTree)
  };
  // Nodes still to grow, depth first: at most one pending right sibling per level, so never more
  // than rows + 1 entries; sized once per workspace, used through stackTop (no push_back and
  // its reallocation path in the node loop).
  std::vector<Pending> stack;
  size_t stackTop = 0;
  std::vector<uint32_t> oob;
  std::vector<uint8_t> permutedCodes;
  int64_t treesUnreported = 0;      // grown since this worker last advanced the progress
  detail::PresortedTree presorted;  // the tree's tables when it is presorted (TreeGrower::grow)
};

struct TrainContext {
  const detail::BinnedData* data;
  const std::vector<int>* labels;
  int classes;
  int mtry;
  int maxDepth;
  int minNodeSize;
  bool weighted;
  std::vector<double> classWeight;
};

struct Split {
  double score = -1;  // sum_l/n_l + sum_r/n_r (larger is better)
  int feature = -1;
  int bin = -1;
};

// Sweep of a node's candidate column sorted by code. `entry(j)` yields (code, class, weight) of
// the j-th smallest; evaluates every boundary between distinct codes.
template <bool Weighted>
struct Sweeper {
  using W = std::conditional_t<Weighted, double, int64_t>;
  W* left;         // per class, zeroed by the caller
  const W* total;  // per class
  W totalWeight;
  W sumSqTotal;
  const double* classWeight;

  W weightOf(uint32_t cls, uint32_t count) const {
    if constexpr (Weighted)
      return double(count) * classWeight[cls];
    else
      return int64_t(count);
  }
};

class TreeGrower {
 public:
  struct Kernels;
  // The split kernels for the forest's class count on this CPU: chosen once per forest.
  static Kernels kernelsFor(const TrainContext& ctx);

  TreeGrower(const TrainContext& ctx, const Kernels& kernels, Workspace& ws)
      : ctx_(ctx),
        ws_(ws),
        fastPath_(fastPathFits(ctx, ws)),
        lanes_(fastPath_ ? lanes(ctx) : 0),
        kernels_(kernels) {}

  // Grows one tree from the rows with multiplicity > 0 and adds the impurity decrease per feature
  // to `importance`. Returns its nodes (valid until the workspace grows another tree), which are
  // also copied into `tree` unless it is null.
  const Node* grow(Rng& rng, Tree* tree, double* importance) {
    const detail::BinnedData& d = *ctx_.data;
    // The drawn rows, compacted without a branch (about a third of the rows are not drawn).
    const uint32_t allRows = uint32_t(d.rows);
    ws_.index.resize(allRows);
    uint32_t drawn = 0, drawBits = 0;
    for (uint32_t i = 0; i < allRows; ++i) {
      ws_.index[drawn] = i;
      drawn += ws_.multiplicity[i] > 0;
      drawBits |= ws_.multiplicity[i];
    }
    ws_.index.resize(drawn);
    ws_.nodes.clear();
    ws_.nodes.emplace_back();
    if (ws_.stack.size() < ws_.index.size() + 2) ws_.stack.resize(ws_.index.size() + 2);
    presorted_ = fastPath_ && kernels_.presortedScore[0][0][0] && !d.orderedRows.empty() &&
                 drawn <= uint32_t(detail::kPresortedTreeRows) &&
                 drawBits <= detail::kTinyNodeMaxDraws;
    wide_ = drawn > 64;
    ws_.stack[0] = {0, drawn, 0, 0,
                    presorted_
                        ? detail::presortTree(d, ws_.index.data(), drawn, ctx_.labels->data(),
                                              ctx_.classes, ws_.multiplicity.data(), ws_.presorted)
                        : detail::LocalRows{}};
    ws_.stackTop = 1;
    ws_.featurePerm.resize(size_t(d.features));
    std::iota(ws_.featurePerm.begin(), ws_.featurePerm.end(), 0);
    const int c = ctx_.classes;
    ws_.classLeftInt.resize(size_t(c));
    ws_.nodeCountInt.resize(size_t(c));
    ws_.classLeftW.resize(size_t(c));
    ws_.nodeCountW.resize(size_t(c));
    if (fastPath_) {
      const size_t rows = ws_.index.size();
      ws_.classDraws.resize(rows);
      ws_.partitionRightClassDraws.resize(rows);
      for (size_t j = 0; j < (presorted_ ? 0 : rows); ++j) {  // presorted: listed per node
        const uint32_t row = ws_.index[j];
        ws_.classDraws[j] =
            uint32_t((*ctx_.labels)[row]) << detail::kKeyClassShift | ws_.multiplicity[row];
      }
      ws_.keys32.resize(rows);
      ws_.keysTemp32.resize(rows);
      ws_.left64.assign(size_t(c), 0);
      ws_.nodeCount32.assign(size_t(std::max(c, lanes_)), 0);
      ws_.rowClasses.resize(
          size_t((detail::kRankedSweepMaxRows + 1) * lanes_));  // the last row stays 0
      ws_.rowDraws.resize(detail::kRankedSweepMaxRows + 1);
      // All zero between uses (every sweep re-zeroes what its scatter wrote): set once per
      // workspace, not per tree (8-16 KB a tree is a tenth of a small per-participant tree).
      const size_t histogramSize = size_t(detail::kHistogramRows * lanes_);
      if (ws_.hist16.size() != histogramSize) {
        ws_.hist16.assign(histogramSize, 0);
        ws_.binDraws.assign(detail::kHistogramRows, 0);
        ws_.seenCodes.assign(256 + 32, 0);
      }
    }
    ws_.partitionRight.resize(ws_.index.size());
    ws_.keys.resize(ws_.index.size());
    ws_.sortedKeys.resize(ws_.index.size());
    ws_.radixTemp.resize(ws_.index.size());
    while (ws_.stackTop > 0) {
      // Read in place: a copy would load the entry in wider pieces than it was stored in.
      if (presorted_) {
        processPresortedNode(ws_.stack[--ws_.stackTop], rng, importance);
        continue;
      }
      const Workspace::Pending job = ws_.stack[--ws_.stackTop];
      if (fastPath_ && job.end - job.start == 2 && splitTwoRows(job, rng, importance)) continue;
      if (ctx_.weighted)
        processNode<true>(job, rng, importance);
      else
        processNode<false>(job, rng, importance);
    }
    if (tree) tree->nodes.assign(ws_.nodes.begin(), ws_.nodes.end());
    return ws_.nodes.data();
  }

 private:
  // processNode for a presorted tree: the node is its mask of local rows; its class counts and its
  // children's rows are a few mask operations, without a pass over its rows.
  // `job` is the stack's top entry, which the children's entries overwrite: read before.
  void processPresortedNode(const Workspace::Pending& job, Rng& rng, double* importance) {
    const int32_t nodeIndex = job.node, depth = job.depth;
    const detail::LocalRows rows = job.localRows;
    const detail::PresortedTree& tree = ws_.presorted;
    int32_t* nodeCount = ws_.nodeCount32.data();  // lanes_ lanes: zero past the classes
    const detail::PresortedNode n = kernels_.presortedCounts[wide_](tree, rows, nodeCount);
    const bool oneClass = (n.classes & (n.classes - 1)) == 0;
    const bool stop =
        oneClass || n.total <= ctx_.minNodeSize || (ctx_.maxDepth > 0 && depth >= ctx_.maxDepth);
    Split best;
    if (!stop) {
      const detail::NodeClasses node{nodeCount, n.total, n.sumSq};
      const uint32_t m = uint32_t(n.rows);
      // Presorted trees are grown only where every presorted kernel is there (presorted_).
      if (m > uint32_t(detail::kTinyNodeMaxRows)) {
        best = wideNodeSplit(rng, m, rows, node);
      } else if (m == 2) {
        best = twoRowSplit(rng, rows, n.total);
      } else if (m <= uint32_t(detail::kSegmentedTinyNodeMaxRows)) {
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
    const detail::BinnedData& d = *ctx_.data;
    detail::LocalRows leftRows, rightRows;
    detail::splitNodeRows(d.column(best.feature), tree, best.bin, rows, &leftRows, &rightRows);
    const int32_t child =
        writeSplit(nodeIndex, best, double(n.sumSq) / double(n.total), importance);
    // A pure child is a leaf at once: growing it would draw no random number (no tie to break),
    // so the tree is the one processNode grows, without the child's trip through the stack.
    if (!makePureLeaf(child + 1, rightRows))
      ws_.stack[ws_.stackTop++] = {0, 0, child + 1, depth + 1, rightRows};
    if (!makePureLeaf(child, leftRows))
      ws_.stack[ws_.stackTop++] = {0, 0, child, depth + 1, leftRows};
  }

  static int firstLocalRow(const detail::LocalRows& rows) {
    return rows.word[0] != 0 ? __builtin_ctzll(rows.word[0]) : 64 + __builtin_ctzll(rows.word[1]);
  }

  // A presorted tree's node of two rows, of two classes (else it is a leaf): the first candidate
  // whose codes of them differ splits it into two pure children, which ends the search, as in
  // segmentedTinySplit (between the codes, the lower goes left).
  Split twoRowSplit(Rng& rng, const detail::LocalRows& rows, int64_t total) {
    const detail::BinnedData& d = *ctx_.data;
    const int first = firstLocalRow(rows);
    detail::LocalRows others = rows;
    others.word[first / 64] &= others.word[first / 64] - 1;
    const uint32_t rowA = ws_.presorted.row[first], rowB = ws_.presorted.row[firstLocalRow(others)];
    const int mtry = std::min(ctx_.mtry, d.features);
    for (int k = 0; k < mtry; ++k) {
      const int feature = drawCandidate(k, rng);
      const uint8_t* column = d.column(feature);
      if (column[rowA] != column[rowB])
        return {double(total), feature, std::min(column[rowA], column[rowB])};
    }
    return {};
  }

  // If all of a presorted tree's `rows` are of one class, makes node `nodeIndex` its leaf.
  bool makePureLeaf(int32_t nodeIndex, const detail::LocalRows& rows) {
    const detail::PresortedTree& tree = ws_.presorted;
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
  bool splitTwoRows(const Workspace::Pending& job, Rng& rng, double* importance) {
    const uint32_t rowA = ws_.index[job.start], rowB = ws_.index[job.start + 1];
    const uint32_t a = ws_.classDraws[job.start], b = ws_.classDraws[job.start + 1];
    const int classA = int(a >> detail::kKeyClassShift), classB = int(b >> detail::kKeyClassShift);
    const int64_t drawsA = a & detail::kKeyDrawsMask, drawsB = b & detail::kKeyDrawsMask;
    if (classA == classB || drawsA + drawsB <= ctx_.minNodeSize ||
        (ctx_.maxDepth > 0 && job.depth >= ctx_.maxDepth))
      return false;
    const detail::BinnedData& d = *ctx_.data;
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

  template <bool Weighted>
  void processNode(const Workspace::Pending& job, Rng& rng, double* importance) {
    using W = typename Sweeper<Weighted>::W;
    const std::vector<int>& labels = *ctx_.labels;
    const uint32_t* idx = ws_.index.data();
    const int c = ctx_.classes;
    W* counts = Weighted ? reinterpret_cast<W*>(ws_.nodeCountW.data())
                         : reinterpret_cast<W*>(ws_.nodeCountInt.data());
    W* left = Weighted ? reinterpret_cast<W*>(ws_.classLeftW.data())
                       : reinterpret_cast<W*>(ws_.classLeftInt.data());
    std::fill(counts, counts + c, W(0));
    int64_t samples = 0;    // bootstrap draws in the node (ranger's num_samples_node)
    uint32_t drawBits = 0;  // >= the most draws of a row (fast path)
    if (!Weighted && fastPath_) {
      const uint32_t* classDraws = ws_.classDraws.data();
      for (uint32_t j = job.start; j < job.end; ++j) {
        const uint32_t e = classDraws[j], m = e & detail::kKeyDrawsMask;
        samples += m;
        drawBits |= m;
        counts[e >> detail::kKeyClassShift] += W(m);
      }
    } else {
      for (uint32_t j = job.start; j < job.end; ++j) {
        const uint32_t row = idx[j];
        const uint32_t m = ws_.multiplicity[row];
        samples += m;
        const int cls = labels[row];
        if constexpr (Weighted)
          counts[cls] += double(m) * ctx_.classWeight[size_t(cls)];
        else
          counts[cls] += m;
      }
    }
    int nonEmpty = 0;
    W total = 0, sumSq = 0;
    for (int k = 0; k < c; ++k) {
      nonEmpty += counts[k] > 0;
      total += counts[k];
      sumSq += counts[k] * counts[k];
    }
    const bool stop = nonEmpty <= 1 || samples <= ctx_.minNodeSize ||
                      (ctx_.maxDepth > 0 && job.depth >= ctx_.maxDepth);
    Split best;
    if (!stop) {
      if constexpr (!Weighted) {
        if (fastPath_)
          best = lanes_ == 16
                     ? unweightedSplit<16>(job.start, job.end, rng, counts, total, sumSq, drawBits)
                 : lanes_ == 32
                     ? unweightedSplit<32>(job.start, job.end, rng, counts, total, sumSq, drawBits)
                     : unweightedSplit<0>(job.start, job.end, rng, counts, total, sumSq, drawBits);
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
    // Partition [start, end): bins <= best.bin first. Stable and without a data-dependent branch
    // (a branchy in-place partition mispredicts about every other row); stable keeps each
    // node's rows ascending, so the per-candidate column reads go forward through memory.
    const uint8_t* col = ctx_.data->column(best.feature);
    uint32_t* ix = ws_.index.data();
    uint32_t* right = ws_.partitionRight.data();
    uint32_t lo = job.start, r = 0;
    // Fast path: the bits every row of a side has (all) and any row has (any). A side whose rows
    // agree on the class bits is pure: it becomes a leaf here, without a pass of its own.
    uint32_t allLeft = ~0u, anyLeft = 0, allRight = ~0u, anyRight = 0;
    if (!Weighted && fastPath_ && kernels_.partition) {
      const detail::PartitionedNode sides =
          kernels_.partition(col, best.bin, ix + job.start, ws_.classDraws.data() + job.start,
                             job.end - job.start, right, ws_.partitionRightClassDraws.data());
      lo = job.start + sides.left;
      allLeft = sides.allLeft;
      anyLeft = sides.anyLeft;
      allRight = sides.allRight;
      anyRight = sides.anyRight;
    } else if (!Weighted && fastPath_) {
      uint32_t* cd = ws_.classDraws.data();
      uint32_t* cdRight = ws_.partitionRightClassDraws.data();
      // The left side's bits in the low word, the right side's in the high one: two accumulators
      // instead of four keep the loop in registers.
      uint64_t all = ~uint64_t(0), any = 0;
      for (uint32_t j = job.start; j < job.end; ++j) {
        const uint32_t row = ix[j], e = cd[j];
        const bool goesLeft = col[row] <= best.bin;
        const unsigned side = goesLeft ? 0 : 32;
        const uint64_t placed = uint64_t(e) << side;
        any |= placed;
        all &= placed | (~uint64_t(0) << 32 >> side);
        ix[lo] = row;
        cd[lo] = e;
        right[r] = row;
        cdRight[r] = e;
        lo += goesLeft;
        r += !goesLeft;
      }
      allLeft = uint32_t(all);
      anyLeft = uint32_t(any);
      allRight = uint32_t(all >> 32);
      anyRight = uint32_t(any >> 32);
      copyWords(cdRight, r, cd + lo);
      copyWords(right, r, ix + lo);
    } else {
      for (uint32_t j = job.start; j < job.end; ++j) {
        const uint32_t row = ix[j];
        const bool goesLeft = col[row] <= best.bin;
        ix[lo] = row;
        right[r] = row;
        lo += goesLeft;
        r += !goesLeft;
      }
      copyWords(right, r, ix + lo);
    }
    const int32_t child = writeSplit(job.node, best, double(sumSq) / double(total), importance);
    // A pure leaf draws no random number (no tie to break), so growing it here instead of from
    // the stack leaves the random stream, and the tree, as they were.
    const bool leftPure =
        !Weighted && fastPath_ && ((allLeft ^ anyLeft) >> detail::kKeyClassShift) == 0;
    const bool rightPure =
        !Weighted && fastPath_ && ((allRight ^ anyRight) >> detail::kKeyClassShift) == 0;
    // Right pushed first so the left subtree is grown first (depth-first, deterministic).
    if (rightPure)
      ws_.nodes[size_t(child) + 1].left = int32_t(anyRight >> detail::kKeyClassShift);
    else
      ws_.stack[ws_.stackTop++] = {lo, job.end, child + 1, job.depth + 1, {}};
    if (leftPure)
      ws_.nodes[size_t(child)].left = int32_t(anyLeft >> detail::kKeyClassShift);
    else
      ws_.stack[ws_.stackTop++] = {job.start, lo, child, job.depth + 1, {}};
  }

  // Node nodeIndex splits as `best`, its children appended (returns the left one's index); the
  // decrease from the node's own score (sum n_k^2 / n) goes to the feature's importance.
  int32_t writeSplit(int32_t nodeIndex, const Split& best, double nodeScore, double* importance) {
    const detail::BinnedData& d = *ctx_.data;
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
  void makeLeaf(int32_t nodeIndex, const W* counts, Rng& rng) {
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

  // The k-th of the node's mtry candidate features: a partial Fisher-Yates over featurePerm, so
  // the candidates are distinct.
  int drawCandidate(int k, Rng& rng, int* swappedWith = nullptr) {
    int* perm = ws_.featurePerm.data();
    const int j = k + int(rng.below(uint32_t(ctx_.data->features - k)));
    std::swap(perm[k], perm[j]);
    if (swappedWith) *swappedWith = j;
    return perm[k];
  }

  // Candidates k..k+batch-1 were drawn from `before` on; the search ended at k+b: the later
  // draws are undone, so the random stream and featurePerm are the one-at-a-time search's.
  void takeBackDrawsAfter(int b, int k, int batch, const int* swappedWith, const Rng& before,
                          Rng& rng) {
    int* perm = ws_.featurePerm.data();
    for (int later = batch - 1; later > b; --later)
      std::swap(perm[k + later], perm[swappedWith[later]]);
    rng = before;
    for (int drawn = 0; drawn <= b; ++drawn)
      rng.below(uint32_t(ctx_.data->features - (k + drawn)));
  }

  // One step of a resolve loop, which takes a kernel's boundary lanes in the one-at-a-time
  // search's order: whether lane i beats the best so far (as beatsScore), which it then becomes.
  // Without a branch: records are unpredictable, so the loops keep the last one in a conditional
  // move and act on it once, after the loop. The quotient is taken before the comparison, off the
  // chain from one lane to the next.
  template <typename Scores>
  static bool raiseBest(const Scores& scores, int i, double& best) {
    const double num = scores.num[i], den = scores.den[i];
    const double quotient = num / den;
    const bool beats = num > best * den;
    uint64_t bestBits = std::bit_cast<uint64_t>(best);
    const uint64_t quotientBits = std::bit_cast<uint64_t>(quotient);
    bestBits = beats ? quotientBits : bestBits;  // integers: a cmov, where a double may branch
    best = std::bit_cast<double>(bestBits);
    return beats;
  }

  // Nodes of up to 8 rows (scoreSegmentedTinyNodeAvx512): one register holds 4 candidates (up to
  // 4 rows) or 2 (up to 8), so the first call scores that many at the cost of one, and the next
  // call all the others (up to 4 registers). But a node of 5 to 8 rows, and a pooled tree's of up
  // to 4, scores all its candidates in one call (mtry 7: four registers of two, two of four):
  // with 9 classes most nodes of 8 rows and half of 4 need a second call, which costs more than
  // the registers (measured, emotions: 8 rows -2.1% pooled and per participant; 4 rows -2.1%
  // pooled, +1.2% per participant, whose kernels differ).
  static constexpr int kMostSegmentRegisters = 4;
  Split segmentedTinySplit(Rng& rng, const uint32_t* idx, const uint32_t* classDraws, uint32_t m,
                           const detail::LocalRows& localRows, const detail::NodeClasses& node) {
    const detail::BinnedData& d = *ctx_.data;
    const int mtry = std::min(ctx_.mtry, d.features);
    const int eightLanes = m > 4;  // segments of 8 lanes, else 4
    const int segmentBits = eightLanes ? 3 : 2, perRegister = 16 >> segmentBits;
    const int firstRegisters = eightLanes ? 4 : presorted_ ? 1 : 2;
    Split best;
    detail::TinySegmentScores scores;
    for (int k = 0; k < mtry;) {
      const int registers = std::min(k == 0 ? firstRegisters : kMostSegmentRegisters,
                                     (mtry - k + perRegister - 1) / perRegister);
      const int batch = std::min(registers * perRegister, mtry - k);
      const Rng before = rng;
      int feature[16], swappedWith[16];
      int32_t offset[16];
      const uint8_t* order[16];
      const uint8_t* codes[16];
      for (int b = 0; b < batch; ++b) {
        feature[b] = drawCandidate(k + b, rng, &swappedWith[b]);
        if (presorted_) {
          const size_t at = size_t(feature[b]) * detail::kPresortedStride;
          order[b] = ws_.presorted.order.data() + at;
          codes[b] = ws_.presorted.codes.data() + at;
        } else {
          offset[b] = int32_t(int64_t(feature[b]) * d.rows);
        }
      }
      if (presorted_) {
        kernels_.presortedSegments[wide_][eightLanes][registers - 1](
            order, codes, batch, localRows, ws_.presorted, int(m), node, best.score, &scores);
      } else {
        for (int b = batch; b < registers * perRegister; ++b)
          offset[b] = offset[0];  // unused slots: any column
        kernels_.segmentScore[eightLanes][registers - 1](
            d.codes.data(), offset, batch, idx, classDraws, int(m), node, best.score, &scores);
      }
      int record = -1;
      for (uint64_t lanes = scores.beatsFloor; lanes != 0; lanes &= lanes - 1) {
        const int i = __builtin_ctzll(lanes);
        record = raiseBest(scores, i, best.score) ? i : record;
      }
      if (record >= 0) {
        const int b = record >> segmentBits;
        best.feature = feature[b];
        best.bin = scores.code[record];
        if (best.score >= double(node.total)) {  // see tinyNodeSplit
          takeBackDrawsAfter(b, k, batch, swappedWith, before, rng);
          return best;
        }
      }
      k += batch;
    }
    return best;
  }

  // Tiny nodes (scoreTinyNodeAvx512). A perfect split ends the search, but with 9 classes a node
  // of more than 8 rows rarely has one (3% of those of 9-16 rows), so a node of up to 16 rows
  // scores up to kTinyBatch candidates, all of mtry 7, in its first call (measured: -1% pooled,
  // -2.7% per participant). Larger nodes take a first call of one or two candidates, then the
  // others kTinyBatch - 1 (17-32 rows) or kWideTinyBatch at a time. If a perfect split ends the
  // search inside a batch, the draws after it are taken back, so the random stream is exactly
  // that of the one-at-a-time search.
  static constexpr int kTinyBatch = 7;      // 20 ns a candidate at 6, 45 alone
  static constexpr int kWideTinyBatch = 3;  // 33-64 rows: three or four registers a candidate
  Split tinyNodeSplit(Rng& rng, const uint32_t* idx, const uint32_t* classDraws, uint32_t m,
                      const detail::LocalRows& localRows, const detail::NodeClasses& node) {
    const detail::BinnedData& d = *ctx_.data;
    const int mtry = std::min(ctx_.mtry, d.features);
    Split best;
    detail::TinyNodeScores scores[kTinyBatch];
    // Registers of 16 rows a candidate (33-48 rows: three; measured -1.2% pooled against four).
    const int registers = m > 48 ? 4 : m > 32 ? 3 : m > 16 ? 2 : 1;
    const int kernel = registers == 4 ? 2 : registers == 3 ? 3 : registers - 1;  // tinyScore's
    const int largestBatch = registers == 1   ? kTinyBatch
                             : registers == 2 ? kTinyBatch - 1
                                              : kWideTinyBatch;
    // Two in the first call of 17-48 rows, where a second candidate costs little more than the
    // first (measured: -1% per participant, -0.4% pooled); one of 49-64.
    const int firstBatch = registers == 1 ? largestBatch : registers == 4 ? 1 : 2;
    for (int k = 0; k < mtry;) {
      const int batch = std::min(k == 0 ? firstBatch : largestBatch, mtry - k);
      const Rng before = rng;
      int feature[kTinyBatch], swappedWith[kTinyBatch];
      const uint8_t* cols[kTinyBatch];  // or the presorted order
      const uint8_t* presortedCodes[kTinyBatch];
      for (int b = 0; b < batch; ++b) {
        feature[b] = drawCandidate(k + b, rng, &swappedWith[b]);
        // A constant column has no boundary: nothing beats.
        if (presorted_) {
          const size_t at = size_t(feature[b]) * detail::kPresortedStride;
          cols[b] = ws_.presorted.order.data() + at;
          presortedCodes[b] = ws_.presorted.codes.data() + at;
        } else {
          cols[b] = d.column(feature[b]);
        }
      }
      if (presorted_)
        kernels_.presortedScore[wide_][kernel][batch - 1](
            cols, presortedCodes, localRows, ws_.presorted, int(m), node, best.score, scores);
      else
        kernels_.tinyScore[kernel][batch - 1](cols, idx, classDraws, int(m), node, best.score,
                                              scores);
      // The boundaries that beat the floor, in the one-at-a-time search's order (candidate by
      // candidate, codes ascending), packed into words of `perWord` candidates: one loop over all
      // of them rather than one per candidate (each loop's exit is a mispredicted branch).
      const int lanesPerCandidate = 16 * registers, perWord = 64 / lanesPerCandidate;
      const int candidateShift = __builtin_ctz(uint32_t(lanesPerCandidate));  // if perWord > 1
      int recordCandidate = -1, recordLane = 0;
      for (int first = 0; first < batch; first += perWord) {
        uint64_t lanes = 0;
        for (int b = first; b < std::min(batch, first + perWord); ++b)
          lanes |= scores[b].beatsFloor << ((b - first) * lanesPerCandidate);
        for (; lanes != 0; lanes &= lanes - 1) {
          const int bit = __builtin_ctzll(lanes);
          const int b = perWord == 1 ? first : first + (bit >> candidateShift);
          const int i = perWord == 1 ? bit : bit & (lanesPerCandidate - 1);
          const bool record = raiseBest(scores[b], i, best.score);
          recordCandidate = record ? b : recordCandidate;
          recordLane = record ? i : recordLane;
        }
      }
      if (recordCandidate >= 0) {
        const int b = recordCandidate;
        best.feature = feature[b];
        best.bin = scores[b].code[recordLane];
        // Both children pure: nothing later can beat it (its score is the node's total, and
        // improves() is strict), so the search ends at candidate b, the first to reach it.
        if (best.score >= double(node.total)) {
          takeBackDrawsAfter(b, k, batch, swappedWith, before, rng);
          return best;
        }
      }
      k += batch;
    }
    return best;
  }

  // A presorted tree's node of 65 to 127 rows (scorePresortedWideNodeAvx512): one candidate a
  // call, by the smallest kernel that fits the node.
  Split wideNodeSplit(Rng& rng, uint32_t m, const detail::LocalRows& localRows,
                      const detail::NodeClasses& node) {
    const int mtry = std::min(ctx_.mtry, ctx_.data->features);
    Split best;
    detail::WideNodeScores scores;
    const int size = m <= uint32_t(kWideKernelRows[0])   ? 0
                     : m <= uint32_t(kWideKernelRows[1]) ? 1
                                                         : 2;
    for (int k = 0; k < mtry; ++k) {
      const int feature = drawCandidate(k, rng);
      const size_t at = size_t(feature) * detail::kPresortedStride;
      kernels_.presortedWide[size](ws_.presorted.order.data() + at, ws_.presorted.codes.data() + at,
                                   localRows, ws_.presorted, int(m), node, best.score, &scores);
      int record = -1;
      for (int w = 0; w < 2; ++w)
        for (uint64_t lanes = uint64_t(scores.beatsFloor >> (64 * w)); lanes != 0;
             lanes &= lanes - 1) {
          const int i = 64 * w + __builtin_ctzll(lanes);
          record = raiseBest(scores, i, best.score) ? i : record;
        }
      if (record >= 0) {
        best.feature = feature;
        best.bin = scores.code[record];
        if (best.score >= double(node.total)) return best;  // see tinyNodeSplit
      }
    }
    return best;
  }

  // The unweighted split search (core/forest/split.hpp) of the node of ws_.index[start, end):
  // with <= 32 classes the ranked sweep (<= 32 rows, AVX2) or the histogram kernel, else a
  // sort of 32-bit keys and one sweep.
  template <int L>
  Split unweightedSplit(uint32_t start, uint32_t end, Rng& rng, const int64_t* counts,
                        int64_t total, int64_t sumSq, uint32_t drawBits) {
    const detail::BinnedData& d = *ctx_.data;
    const int p = d.features;
    const int mtry = std::min(ctx_.mtry, p);
    Split best;
    const uint32_t m = end - start;
    const uint32_t* idx = ws_.index.data() + start;
    const uint32_t* classDraws = ws_.classDraws.data() + start;
    int32_t* nodeCount = ws_.nodeCount32.data();
    for (int k = 0; k < ctx_.classes; ++k)
      nodeCount[k] = int32_t(counts[k]);
    const detail::NodeClasses node{nodeCount, total, sumSq};
    const bool histogramFits = L > 0 && total <= 32767;
    const bool tinyNode = histogramFits && kernels_.tinyScore[0][0] &&
                          m <= uint32_t(detail::kTinyNodeMaxRows) &&
                          drawBits <= detail::kTinyNodeMaxDraws;
    const bool rankedNode = !tinyNode && histogramFits && kernels_.rankedSweep &&
                            m <= uint32_t(detail::kRankedSweepMaxRows);
    if (rankedNode) {  // each row's draws in its class's lane, for sweepRankedNodeAvx2
      int16_t* rows = ws_.rowClasses.data();
      std::fill(rows, rows + m * uint32_t(L), int16_t(0));
      for (uint32_t q = 0; q < m; ++q) {
        const uint32_t e = classDraws[q];
        ws_.rowDraws[q] = int32_t(e & detail::kKeyDrawsMask);
        rows[q * uint32_t(L) + (e >> detail::kKeyClassShift)] = int16_t(e & detail::kKeyDrawsMask);
      }
    }
    if (tinyNode && m <= uint32_t(detail::kSegmentedTinyNodeMaxRows) && kernels_.segmentScore[0][0])
      return segmentedTinySplit(rng, idx, classDraws, m, detail::LocalRows{}, node);
    if (tinyNode) return tinyNodeSplit(rng, idx, classDraws, m, detail::LocalRows{}, node);
    uint32_t* keys = ws_.keys32.data();
    for (int k = 0; k < mtry; ++k) {
      const int f = drawCandidate(k, rng);
      const uint8_t* col = d.column(f);
      const int bins = d.binCount[size_t(f)];
      if (bins < 2) continue;
      detail::Boundary found;
      if (rankedNode) {
        uint16_t rankedKeys[detail::kRankedSweepMaxRows];
        for (uint32_t q = 0; q < m; ++q)
          rankedKeys[q] = uint16_t(col[idx[q]] << 8 | q);
        found = kernels_.rankedSweep(rankedKeys, int(m), ws_.rowClasses.data(), ws_.rowDraws.data(),
                                     node, best.score);
      } else if (histogramFits) {
        int16_t* hist = ws_.hist16.data();
        int32_t* binDraws = ws_.binDraws.data();
        uint16_t codes[detail::kOccupiedListSize];
        int occupiedCodes = 0;
        const auto scatter = [&](auto&& mark) {
#pragma GCC unroll 4
          for (uint32_t q = 0; q < m; ++q) {
            const uint32_t code = col[idx[q]];
            const uint32_t e = classDraws[q];
            const int32_t w = int32_t(e & detail::kKeyDrawsMask);
            hist[code * uint32_t(L) + (e >> detail::kKeyClassShift)] += int16_t(w);
            mark(code, w);
          }
        };
        // A node with few rows per bin marks its occupied codes in a bitmap while scattering;
        // otherwise a vectorised scan of the draws per code is cheaper (measured with callgrind),
        // or, for a sweep that does not take the draws per code, of a byte per code (a store
        // where the draws were a read-modify-write).
        const bool takesDraws = kernels_.sweepTakesDraws;
        if (m * 8 < uint32_t(bins)) {
          uint64_t occupied[4] = {0, 0, 0, 0};
          const auto mark = [&](uint32_t code) {
            occupied[code >> 6] |= uint64_t(1) << (code & 63);
          };
          if (takesDraws)
            scatter([&](uint32_t code, int32_t w) {
              binDraws[code] += w;
              mark(code);
            });
          else
            scatter([&](uint32_t code, int32_t) { mark(code); });
          occupiedCodes = detail::listOccupied(occupied, codes);
        } else if (takesDraws) {
          scatter([&](uint32_t code, int32_t w) { binDraws[code] += w; });
          occupiedCodes = detail::listOccupiedOfDraws(binDraws, bins, codes);
        } else {
#if defined(TA_HAVE_AVX2_KERNEL)
          uint8_t* seen = ws_.seenCodes.data();
          scatter([&](uint32_t code, int32_t) { seen[code] = 0xFF; });
          occupiedCodes = kernels_.listSeen(seen, bins, codes);
#endif
        }
        found = kernels_.sweep(hist, binDraws, codes, occupiedCodes, node, best.score);
      } else {
        sortByCode(col, idx, classDraws, m, bins, keys, ws_.keysTemp32.data());
        if ((keys[0] >> detail::kKeyCodeShift) == (keys[m - 1] >> detail::kKeyCodeShift))
          continue;  // constant in this node
        int64_t* left = ws_.left64.data();
        found = detail::sweepSortedKeys(keys, m, node, left, best.score);
        std::fill(left, left + ctx_.classes, 0);
      }
      if (found.bin >= 0) {
        best.score = found.score;
        best.feature = f;
        best.bin = found.bin;
      }
      // Both children pure (score == node total) cannot be beaten: skip the other candidates.
      if (best.score >= double(total)) break;
    }
    return best;
  }

  // keys[0..m) = code << (bits of Key - 8) | payload[q], ascending by code; stable but for the
  // smallest nodes (insertion sort on the whole key), which the sweeps do not depend on.
  template <typename Key>
  static void sortByCode(const uint8_t* col, const uint32_t* idx, const Key* payload, uint32_t m,
                         int bins, Key* keys, Key* tmp) {
    constexpr int s = int(sizeof(Key)) * 8 - 8;
    if (m <= 16) {
      for (uint32_t q = 0; q < m; ++q) {
        const Key v = (Key(col[idx[q]]) << s) | payload[q];
        uint32_t r = q;
        while (r > 0 && keys[r - 1] > v) {
          keys[r] = keys[r - 1];
          --r;
        }
        keys[r] = v;
      }
    } else if (bins <= 32 || m >= 64) {
      // Counting sort over the column's bins: O(m + bins).
      uint32_t start[257] = {0};
      for (uint32_t q = 0; q < m; ++q)
        ++start[col[idx[q]] + 1];
      for (int b = 0; b < bins; ++b)
        start[b + 1] += start[b];
      for (uint32_t q = 0; q < m; ++q) {
        const uint32_t code = col[idx[q]];
        keys[start[code]++] = (Key(code) << s) | payload[q];
      }
    } else {
      // Mid-size node, many bins: two stable passes on 4-bit digits of the code, O(m + 16).
      uint32_t lo[17] = {0}, hi[17] = {0};
      for (uint32_t q = 0; q < m; ++q) {
        const uint32_t code = col[idx[q]];
        ++lo[(code & 15) + 1];
        ++hi[(code >> 4) + 1];
      }
      for (int b = 0; b < 16; ++b) {
        lo[b + 1] += lo[b];
        hi[b + 1] += hi[b];
      }
      for (uint32_t q = 0; q < m; ++q) {
        const uint32_t code = col[idx[q]];
        tmp[lo[code & 15]++] = (Key(code) << s) | payload[q];
      }
      for (uint32_t q = 0; q < m; ++q) {
        const Key key = tmp[q];
        keys[hi[key >> (s + 4)]++] = key;
      }
    }
  }

  template <bool Weighted, typename W>
  Split findSplit(const Workspace::Pending& job, Rng& rng, const W* counts, W* left, W total,
                  W sumSq) {
    const detail::BinnedData& d = *ctx_.data;
    const int p = d.features;
    const int mtry = std::min(ctx_.mtry, p);
    Split best;
    const uint32_t m = job.end - job.start;
    const uint32_t* idx = ws_.index.data() + job.start;
    const std::vector<int>& labels = *ctx_.labels;
    const uint32_t* mult = ws_.multiplicity.data();
    uint64_t* keys = ws_.keys.data();
    uint64_t* sorted = ws_.sortedKeys.data();
    // Pack class and weight once per node; the code is or-ed in per candidate.
    for (uint32_t j = 0; j < m; ++j) {
      const uint32_t row = idx[j];
      sorted[j] = (uint64_t(uint32_t(labels[row])) << 32) | mult[row];
    }
    for (int k = 0; k < mtry; ++k) {
      const int f = drawCandidate(k, rng);
      const uint8_t* col = d.column(f);
      const int bins = d.binCount[size_t(f)];
      if (bins < 2) continue;
      sortByCode(col, idx, sorted, m, bins, keys, ws_.radixTemp.data());
      const uint64_t* ordered = keys;
      if ((ordered[0] >> 56) == (ordered[m - 1] >> 56)) continue;  // constant in this node
      std::fill(left, left + ctx_.classes, W(0));
      // One pass in sorted order. The score of "codes <= this one go left" is computed at every
      // position and kept only where the next code differs: no data-dependent branch but the
      // (rare) improvement, which matters because in mid-size nodes nearly every position is a
      // boundary. Doubles hold the integer counts exactly (< 2^53).
      const double nodeTotal = double(total);
      double nLeft = 0, sumLeft = 0, sumRight = double(sumSq);
      double bestScore = best.score;
      int bestBin = -1;
      for (uint32_t q = 0; q + 1 < m; ++q) {
        const uint64_t key = ordered[q];
        const uint32_t cls = uint32_t(key >> 32) & 0xFFFFFFu;
        double w;
        if constexpr (Weighted)
          w = double(uint32_t(key)) * ctx_.classWeight[cls];
        else
          w = double(uint32_t(key));
        const double l = double(left[cls]);
        const double r = double(counts[cls]) - l;
        sumLeft += w * (2 * l + w);
        sumRight -= w * (2 * r - w);
        left[cls] = W(l + w);
        nLeft += w;
        const double nRight = nodeTotal - nLeft;
        const double num = sumLeft * nRight + sumRight * nLeft;
        const double den = nLeft * nRight;
        const bool boundary = (key >> 56) != (ordered[q + 1] >> 56);
        if (boundary & (num > bestScore * den)) {
          bestScore = num / den;
          bestBin = int(key >> 56);
        }
      }
      if (bestBin >= 0) {
        best.score = bestScore;
        best.feature = f;
        best.bin = bestBin;
      }
      // Both children pure (score == node total) cannot be beaten: skip the other candidates.
      if (best.score >= double(total)) break;
    }
    return best;
  }

  // The 32-bit keys hold a class in 8 bits and a row's draws in 16: any number of rows, as long
  // as no row was drawn more than 65,535 times (with n draws of n rows, in practice a handful).
  static bool fastPathFits(const TrainContext& ctx, const Workspace& ws) {
    if (ctx.weighted || ctx.classes > 256) return false;
    if (ctx.data->rows <= 65535) return true;
    return *std::max_element(ws.multiplicity.begin(), ws.multiplicity.end()) <= 65535;
  }
  // int16 lanes of the histogram kernel: 16 or 32 classes; 0 = sort kernel only.
  static int lanes(const TrainContext& ctx) {
    return ctx.classes <= 16 ? 16 : ctx.classes <= 32 ? 32 : 0;
  }

  const TrainContext& ctx_;
  Workspace& ws_;
  using HistogramKernel = detail::Boundary (*)(int16_t*, int32_t*, const uint16_t*, int,
                                               const detail::NodeClasses&, double);
  static HistogramKernel histogramKernel(int lanes) {
#if defined(TA_HAVE_AVX2_KERNEL)
    if (detail::cpuHasAvx512() && lanes == 16) return &detail::sweepHistogramAvx512<16>;
    if (detail::cpuHasAvx2())
      return lanes == 16 ? &detail::sweepHistogramAvx2<16> : &detail::sweepHistogramAvx2<32>;
#endif
    return lanes == 16 ? &detail::sweepHistogram<16> : &detail::sweepHistogram<32>;
  }

  using RankedSweepKernel = detail::Boundary (*)(const uint16_t*, int, const int16_t*,
                                                 const int32_t*, const detail::NodeClasses&,
                                                 double);
  static RankedSweepKernel rankedSweepKernel(int lanes) {
#if defined(TA_HAVE_AVX2_KERNEL)
    if (detail::cpuHasAvx2() && lanes > 0)
      return lanes == 16 ? &detail::sweepRankedNodeAvx2<16> : &detail::sweepRankedNodeAvx2<32>;
#endif
    (void)lanes;
    return nullptr;
  }

  using TinyNodeKernel = void (*)(const uint8_t* const*, const uint32_t*, const uint32_t*, int,
                                  const detail::NodeClasses&, double, detail::TinyNodeScores*);
  template <int Batch, int Rows>
  static TinyNodeKernel tinyNodeKernel(int lanes) {
#if defined(TA_HAVE_AVX2_KERNEL)
    if (detail::cpuHasAvx512() && lanes > 0)
      return lanes == 16 ? &detail::scoreTinyNodeAvx512<16, Batch, Rows>
                         : &detail::scoreTinyNodeAvx512<32, Batch, Rows>;
#endif
    (void)lanes;
    return nullptr;
  }

  using PresortedKernel = void (*)(const uint8_t* const*, const uint8_t* const*,
                                   const detail::LocalRows&, const detail::PresortedTree&, int,
                                   const detail::NodeClasses&, double, detail::TinyNodeScores*);
  template <int Batch, int Rows, int Words>
  static PresortedKernel presortedKernel(int lanes) {
#if defined(TA_HAVE_AVX2_KERNEL)
    if (detail::cpuHasAvx512Presorted() && lanes > 0)
      return lanes == 16 ? &detail::scorePresortedTinyNodeAvx512<16, Batch, Rows, Words>
                         : &detail::scorePresortedTinyNodeAvx512<32, Batch, Rows, Words>;
#endif
    (void)lanes;
    return nullptr;
  }

  // [nodes of up to 16, 32, 64, 48 rows][1 to kTinyBatch candidates (48, 64 rows: kWideTinyBatch)]
  template <int Words>
  static std::array<std::array<PresortedKernel, kTinyBatch>, 4> presortedKernels(int l) {
    return {{{presortedKernel<1, 16, Words>(l), presortedKernel<2, 16, Words>(l),
              presortedKernel<3, 16, Words>(l), presortedKernel<4, 16, Words>(l),
              presortedKernel<5, 16, Words>(l), presortedKernel<6, 16, Words>(l),
              presortedKernel<7, 16, Words>(l)},
             {presortedKernel<1, 32, Words>(l), presortedKernel<2, 32, Words>(l),
              presortedKernel<3, 32, Words>(l), presortedKernel<4, 32, Words>(l),
              presortedKernel<5, 32, Words>(l), presortedKernel<6, 32, Words>(l)},
             {presortedKernel<1, 64, Words>(l), presortedKernel<2, 64, Words>(l),
              presortedKernel<3, 64, Words>(l)},
             {presortedKernel<1, 48, Words>(l), presortedKernel<2, 48, Words>(l),
              presortedKernel<3, 48, Words>(l)}}};
  }

  using WideKernel = void (*)(const uint8_t*, const uint8_t*, const detail::LocalRows&,
                              const detail::PresortedTree&, int, const detail::NodeClasses&, double,
                              detail::WideNodeScores*);
  template <int Rows>
  static WideKernel presortedWideKernel(int lanes) {
#if defined(TA_HAVE_AVX2_KERNEL)
    if (detail::cpuHasAvx512Presorted() && lanes > 0)
      return lanes == 16 ? &detail::scorePresortedWideNodeAvx512<16, Rows>
                         : &detail::scorePresortedWideNodeAvx512<32, Rows>;
#endif
    (void)lanes;
    return nullptr;
  }
  // The wide kernels by the most rows they take: a node takes the first that fits it.
  static constexpr int kWideKernelRows[3] = {80, 96, detail::kWideNodeLanes};
  static std::array<WideKernel, 3> presortedWideKernels(int lanes) {
    return {presortedWideKernel<kWideKernelRows[0]>(lanes),
            presortedWideKernel<kWideKernelRows[1]>(lanes),
            presortedWideKernel<kWideKernelRows[2]>(lanes)};
  }

  using PresortedCounts = detail::PresortedNode (*)(const detail::PresortedTree&,
                                                    const detail::LocalRows&, int32_t*);
  template <int Words>
  static PresortedCounts presortedCounts(int lanes) {
#if defined(TA_HAVE_AVX2_KERNEL)
    if (detail::cpuHasAvx512Presorted() && lanes > 0)
      return lanes == 16 ? &detail::presortedNodeCounts<16, Words>
                         : &detail::presortedNodeCounts<32, Words>;
#endif
    (void)lanes;
    return nullptr;
  }

  using PresortedSegments = void (*)(const uint8_t* const*, const uint8_t* const*, int,
                                     const detail::LocalRows&, const detail::PresortedTree&, int,
                                     const detail::NodeClasses&, double,
                                     detail::TinySegmentScores*);
  template <int S, int G, int Words>
  static PresortedSegments presortedSegment(int lanes) {
#if defined(TA_HAVE_AVX2_KERNEL)
    if (detail::cpuHasAvx512Presorted() && lanes > 0)
      return lanes == 16 ? &detail::scorePresortedSegmentsAvx512<16, S, G, Words>
                         : &detail::scorePresortedSegmentsAvx512<32, S, G, Words>;
#endif
    (void)lanes;
    return nullptr;
  }
  template <int S, int Words>
  static std::array<PresortedSegments, kMostSegmentRegisters> presortedSegments(int lanes) {
    return {presortedSegment<S, 1, Words>(lanes), presortedSegment<S, 2, Words>(lanes),
            presortedSegment<S, 3, Words>(lanes), presortedSegment<S, 4, Words>(lanes)};
  }
  template <int Words>
  static std::array<std::array<PresortedSegments, kMostSegmentRegisters>, 2> presortedSegmentsOf(
      int lanes) {
    return {presortedSegments<4, Words>(lanes), presortedSegments<8, Words>(lanes)};
  }

  using SegmentKernel = void (*)(const uint8_t*, const int32_t*, int, const uint32_t*,
                                 const uint32_t*, int, const detail::NodeClasses&, double,
                                 detail::TinySegmentScores*);
  // Null without AVX-512, or when a column's start does not fit the gather's 32-bit offsets.
  template <int S, int G>
  static SegmentKernel segmentKernel(const TrainContext& ctx, int lanes) {
#if defined(TA_HAVE_AVX2_KERNEL)
    const bool offsetsFit =
        int64_t(ctx.data->rows) * ctx.data->features <= std::numeric_limits<int32_t>::max();
    if (detail::cpuHasAvx512() && lanes > 0 && offsetsFit)
      return lanes == 16 ? &detail::scoreSegmentedTinyNodeAvx512<16, S, G>
                         : &detail::scoreSegmentedTinyNodeAvx512<32, S, G>;
#endif
    (void)ctx;
    (void)lanes;
    return nullptr;
  }

  using PartitionKernel = detail::PartitionedNode (*)(const uint8_t*, int, uint32_t*, uint32_t*,
                                                      uint32_t, uint32_t*, uint32_t*);
  using ListSeenKernel = int (*)(uint8_t* seen, int bins, uint16_t* codes);
  // Null without AVX-512, or when a row number does not fit the gather's 32-bit offsets.
  static PartitionKernel partitionKernel(const TrainContext& ctx) {
#if defined(TA_HAVE_AVX2_KERNEL)
    if (detail::cpuHasAvx512() && ctx.data->rows <= std::numeric_limits<int32_t>::max())
      return &detail::partitionNodeAvx512;
#endif
    (void)ctx;
    return nullptr;
  }

  template <int S>
  static std::array<SegmentKernel, kMostSegmentRegisters> segmentKernels(const TrainContext& ctx,
                                                                         int lanes) {
    return {segmentKernel<S, 1>(ctx, lanes), segmentKernel<S, 2>(ctx, lanes),
            segmentKernel<S, 3>(ctx, lanes), segmentKernel<S, 4>(ctx, lanes)};
  }

 public:
  struct Kernels {
    HistogramKernel sweep;
    bool sweepTakesDraws;           // the sweep reads binDraws (all but sweepHistogramAvx512)
    RankedSweepKernel rankedSweep;  // null: no AVX2, those nodes take the histogram
    // [nodes of up to 16, 32, 64, 48 rows][scoring 1 to kTinyBatch candidates at once (48, 64
    // rows: up to kWideTinyBatch)]; null: no AVX-512, tiny nodes take the ranked sweep or
    // histogram.
    TinyNodeKernel tinyScore[4][kTinyBatch];
    // The same for presorted trees; null: not this CPU (cpuHasAvx512Presorted).
    // [narrow, wide tree][as tinyScore, and nodes of up to 48 rows][as tinyScore]
    std::array<std::array<std::array<PresortedKernel, kTinyBatch>, 4>, 2> presortedScore;
    PresortedCounts presortedCounts[2];
    // Nodes of 65 to 127 rows of a wide presorted tree [up to kWideKernelRows rows].
    std::array<WideKernel, 3> presortedWide;
    // [narrow, wide tree][as segmentScore]
    std::array<std::array<std::array<PresortedSegments, kMostSegmentRegisters>, 2>, 2>
        presortedSegments;
    // [segments of 4, 8 lanes][registers - 1]
    std::array<SegmentKernel, kMostSegmentRegisters> segmentScore[2];
    PartitionKernel partition;  // null: no AVX-512, the scalar loop
    ListSeenKernel listSeen;    // the fastest listOccupiedOfSeen; null: no AVX2
  };

 private:
  const bool fastPath_;
  const int lanes_;
  bool presorted_ = false;  // this tree's nodes are masks (processPresortedNode)
  bool wide_ = false;       // and it has more than 64 rows: two words a mask
  const Kernels& kernels_;
};

TreeGrower::Kernels TreeGrower::kernelsFor(const TrainContext& ctx) {
  const int l = lanes(ctx);
  const HistogramKernel sweep = histogramKernel(l);
#if defined(TA_HAVE_AVX2_KERNEL)
  const bool sweepTakesDraws = sweep != &detail::sweepHistogramAvx512<16>;
#else
  const bool sweepTakesDraws = true;
#endif
#if defined(TA_HAVE_AVX2_KERNEL)
  const ListSeenKernel listSeen = detail::cpuHasAvx512Presorted()
                                      ? &detail::listOccupiedOfSeenAvx512
                                      : &detail::listOccupiedOfSeen;
#else
  const ListSeenKernel listSeen = nullptr;  // the sweeps here take binDraws
#endif
  return {sweep,
          sweepTakesDraws,
          rankedSweepKernel(l),
          {{tinyNodeKernel<1, 16>(l), tinyNodeKernel<2, 16>(l), tinyNodeKernel<3, 16>(l),
            tinyNodeKernel<4, 16>(l), tinyNodeKernel<5, 16>(l), tinyNodeKernel<6, 16>(l),
            tinyNodeKernel<7, 16>(l)},
           {tinyNodeKernel<1, 32>(l), tinyNodeKernel<2, 32>(l), tinyNodeKernel<3, 32>(l),
            tinyNodeKernel<4, 32>(l), tinyNodeKernel<5, 32>(l), tinyNodeKernel<6, 32>(l)},
           {tinyNodeKernel<1, 64>(l), tinyNodeKernel<2, 64>(l), tinyNodeKernel<3, 64>(l)},
           {tinyNodeKernel<1, 48>(l), tinyNodeKernel<2, 48>(l), tinyNodeKernel<3, 48>(l)}},
          {presortedKernels<1>(l), presortedKernels<2>(l)},
          {presortedCounts<1>(l), presortedCounts<2>(l)},
          presortedWideKernels(l),
          {presortedSegmentsOf<1>(l), presortedSegmentsOf<2>(l)},
          {segmentKernels<4>(ctx, l), segmentKernels<8>(ctx, l)},
          partitionKernel(ctx),
          listSeen};
}

constexpr char kMagic[8] = {'T', 'A', 'F', 'O', 'R', 'E', 'S', 'T'};
constexpr uint32_t kFormatVersion = 1;

uint64_t fnv1a(const char* data, size_t size) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < size; ++i) {
    h ^= uint8_t(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

class Reader {
 public:
  Reader(const std::string& bytes, size_t end, const std::string& source)
      : bytes_(bytes), end_(end), source_(source) {}
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void need(size_t n, const char* what) const {
    if (end_ - pos_ < n)
      throw InputError(source_, std::string("truncated forest file: ") + what + " at byte " +
                                    std::to_string(pos_) + " needs " + std::to_string(n) +
                                    " bytes, " + std::to_string(end_ - pos_) + " left");
  }
  size_t remaining() const { return end_ - pos_; }
  size_t pos() const { return pos_; }
  void read(void* dst, size_t n, const char* what) {
    need(n, what);
    std::memcpy(dst, bytes_.data() + pos_, n);
    pos_ += n;
  }

 private:
  const std::string& bytes_;
  size_t end_;
  size_t pos_ = 0;
  const std::string& source_;
};

}  // namespace

struct Forest::Impl {
  int classes = 0;
  int features = 0;
  std::vector<Tree> trees;
  double oobError = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> impurity;
  std::vector<double> permutation;
};

Forest::Forest() : impl_(std::make_unique<Impl>()) {}
Forest::~Forest() = default;
Forest::Forest(Forest&&) noexcept = default;
Forest& Forest::operator=(Forest&&) noexcept = default;

int Forest::classCount() const {
  return impl_->classes;
}
int Forest::featureCount() const {
  return impl_->features;
}
int Forest::treeCount() const {
  return int(impl_->trees.size());
}
double Forest::oobError() const {
  return impl_->oobError;
}
std::vector<double> Forest::impurityImportance() const {
  return impl_->impurity;
}
std::vector<double> Forest::permutationImportance() const {
  return impl_->permutation;
}

void Forest::train(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
                   const ForestOptions& options, Progress* progress) {
  ThreadPool pool(options.threads);
  if (progress) progress->addTotal(options.trees);
  train(x, labels, classCount, options, progress, pool);
}

namespace {
void checkTrainingInput(int64_t n, int p, const std::vector<int>& labels, int classCount,
                        const ForestOptions& options) {
  if (n == 0) throw std::invalid_argument("Forest::train: no training rows");
  if (int64_t(labels.size()) != n)
    throw std::invalid_argument("Forest::train: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(n) + " rows");
  if (classCount < 1 || uint32_t(classCount) > kMaxClasses)
    throw std::invalid_argument("Forest::train: class count out of range");
  if (p < 1 || p >= kLeaf) throw std::invalid_argument("Forest::train: feature count out of range");
  if (n > int64_t(std::numeric_limits<uint32_t>::max() / 2))
    throw std::invalid_argument("Forest::train: too many rows");
  for (int label : labels)
    if (label < 0 || label >= classCount)
      throw std::invalid_argument("Forest::train: label " + std::to_string(label) + " outside 0.." +
                                  std::to_string(classCount - 1));
  if (options.trees < 1) throw std::invalid_argument("Forest::train: trees must be >= 1");
  if (options.mtry < 0) throw std::invalid_argument("Forest::train: mtry must be >= 0");
  if (options.maxDepth < 0) throw std::invalid_argument("Forest::train: maxDepth must be >= 0");
  if (options.minNodeSize < 1)
    throw std::invalid_argument("Forest::train: minNodeSize must be >= 1");
  if (!options.classWeights.empty() && int(options.classWeights.size()) != classCount)
    throw std::invalid_argument("Forest::train: need one class weight per class");
  for (double w : options.classWeights)
    if (!(w >= 0) || !std::isfinite(w))
      throw std::invalid_argument("Forest::train: class weights must be finite and >= 0");
}
}  // namespace

SortedColumns::SortedColumns(const FeatureMatrix& x, const std::vector<int>& rows)
    : x_(x), order_(std::make_unique<const detail::ColumnOrder>(detail::sortColumns(x, rows))) {}
SortedColumns::~SortedColumns() = default;

void Forest::train(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
                   const ForestOptions& options, Progress* progress, ThreadPool& pool) {
  checkTrainingInput(x.rows(), int(x.cols()), labels, classCount, options);
  trainBinned(detail::binColumns(x, 256), labels, classCount, options, progress, pool);
}

void Forest::train(const SortedColumns& sorted, const std::vector<int>& rows,
                   const std::vector<int>& labels, int classCount, const ForestOptions& options,
                   Progress* progress, ThreadPool& pool) {
  checkTrainingInput(int64_t(rows.size()), int(sorted.matrix().cols()), labels, classCount,
                     options);
  trainBinned(detail::binRows(sorted.matrix(), sorted.order(), rows, 256), labels, classCount,
              options, progress, pool);
}

namespace {
TrainContext trainContext(const detail::BinnedData& data, const std::vector<int>& labels,
                          int classCount, const ForestOptions& options) {
  const int p = data.features;
  TrainContext ctx;
  ctx.data = &data;
  ctx.labels = &labels;
  ctx.classes = classCount;
  ctx.mtry = options.mtry > 0 ? std::min(options.mtry, p)
                              : std::max(1, int(std::floor(std::sqrt(double(p)))));
  ctx.maxDepth = options.maxDepth;
  ctx.minNodeSize = std::max(1, options.minNodeSize);
  ctx.weighted = !options.classWeights.empty();
  ctx.classWeight = options.classWeights;
  return ctx;
}

// A tree's bootstrap (left in ws.multiplicity) and its nodes, from its random stream (tree t of a
// forest seeded s: Rng(deriveSeed(s, t))), which goes on to the OOB permutations.
const Node* growTree(const TrainContext& ctx, const TreeGrower::Kernels& kernels, Workspace& ws,
                     Rng& rng, Tree* tree, double* importance) {
  const int64_t n = ctx.data->rows;
  ws.multiplicity.assign(size_t(n), 0);
  for (int64_t i = 0; i < n; ++i)
    ++ws.multiplicity[rng.below(uint32_t(n))];
  return TreeGrower(ctx, kernels, ws).grow(rng, tree, importance);
}
}  // namespace

void Forest::trainBinned(const detail::BinnedData& data, const std::vector<int>& labels,
                         int classCount, const ForestOptions& options, Progress* progress,
                         ThreadPool& pool) {
  const int64_t n = data.rows;
  const int p = data.features;
  const TrainContext ctx = trainContext(data, labels, classCount, options);

  const bool computeOob = options.computeOob;
  auto impl = std::make_unique<Impl>();
  impl->classes = classCount;
  impl->features = p;
  const int trees = options.trees;
  impl->trees.resize(size_t(trees));
  // Row t: tree t's impurity decrease per feature (one allocation, not one per tree).
  std::vector<double> treeImportance(size_t(trees) * size_t(p), 0.0);
  // OOB: per tree, the (row, predicted class) of its out-of-bag rows, and the accuracy drop per
  // permuted feature; reduced in tree order afterwards.
  std::vector<std::vector<std::pair<uint32_t, int32_t>>> treeOob(computeOob ? trees : 0);
  std::vector<std::vector<double>> treePermDrop(computeOob ? trees : 0);

  const TreeGrower::Kernels kernels = TreeGrower::kernelsFor(ctx);
  std::vector<Workspace> workspaces(size_t(pool.threadCount()));
  pool.parallelFor(trees, [&](int64_t t, int worker) {
    if (progress && progress->cancelled()) throw Cancelled();
    Workspace& ws = workspaces[size_t(worker)];
    Rng rng(deriveSeed(options.seed, uint64_t(t)));
    double* importance = treeImportance.data() + size_t(t) * size_t(p);
    const Node* nodes = growTree(ctx, kernels, ws, rng, &impl->trees[size_t(t)], importance);
    if (computeOob) {
      ws.oob.clear();
      for (int64_t i = 0; i < n; ++i)
        if (ws.multiplicity[size_t(i)] == 0) ws.oob.push_back(uint32_t(i));
      auto& out = treeOob[size_t(t)];
      out.reserve(ws.oob.size());
      int64_t correct = 0;
      for (uint32_t row : ws.oob) {
        const int32_t cls = leafClass(
            nodes, [&](const Node& nd) { return data.column(nd.feature)[row] <= nd.bin; });
        out.emplace_back(row, cls);
        correct += cls == labels[row];
      }
      // Permutation importance (ranger's unscaled "permutation"): this tree's OOB accuracy drop
      // when feature f is shuffled among its OOB rows.
      auto& drop = treePermDrop[size_t(t)];
      drop.assign(size_t(p), 0.0);
      if (!ws.oob.empty()) {
        ws.permutedCodes.resize(ws.oob.size());
        for (int f = 0; f < p; ++f) {
          const uint8_t* col = data.column(f);
          for (size_t q = 0; q < ws.oob.size(); ++q)
            ws.permutedCodes[q] = col[ws.oob[q]];
          rng.shuffle(ws.permutedCodes.begin(), ws.permutedCodes.end());
          int64_t permutedCorrect = 0;
          for (size_t q = 0; q < ws.oob.size(); ++q) {
            const uint32_t row = ws.oob[q];
            const uint8_t shuffled = ws.permutedCodes[q];
            const int32_t cls = leafClass(nodes, [&](const Node& nd) {
              const uint8_t code = nd.feature == f ? shuffled : data.column(nd.feature)[row];
              return code <= nd.bin;
            });
            permutedCorrect += cls == labels[row];
          }
          drop[size_t(f)] = double(correct - permutedCorrect) / double(ws.oob.size());
        }
      }
    }
    // Reported a few trees at a time: the counter's cache line, shared with the watcher and
    // the other workers, is not passed around for every tree of a few microseconds.
    if (progress && ++ws.treesUnreported == kTreesPerProgressReport) {
      progress->advance(ws.treesUnreported);
      ws.treesUnreported = 0;
    }
  });
  if (progress)
    for (const Workspace& ws : workspaces)
      progress->advance(ws.treesUnreported);

  impl->impurity.assign(size_t(p), 0.0);
  for (int t = 0; t < trees; ++t)  // in tree order: the same sums for any thread count
    for (int f = 0; f < p; ++f)
      impl->impurity[size_t(f)] +=
          treeImportance[size_t(t) * size_t(p) + size_t(f)] / double(trees);
  if (computeOob) {
    std::vector<int32_t> votes(size_t(n) * size_t(classCount), 0);
    for (const auto& list : treeOob)
      for (const auto& [row, cls] : list)
        ++votes[size_t(row) * classCount + size_t(cls)];
    int64_t counted = 0, wrong = 0;
    for (int64_t i = 0; i < n; ++i) {
      const int32_t* v = votes.data() + size_t(i) * classCount;
      const int32_t* top = std::max_element(v, v + classCount);
      if (*top == 0) continue;  // never out of bag
      ++counted;
      wrong += int(top - v) != labels[size_t(i)];
    }
    impl->oobError =
        counted > 0 ? double(wrong) / double(counted) : std::numeric_limits<double>::quiet_NaN();
    impl->permutation.assign(size_t(p), 0.0);
    for (const auto& drop : treePermDrop)
      for (int f = 0; f < p; ++f)
        impl->permutation[size_t(f)] += drop[size_t(f)] / double(trees);
  }
  impl_ = std::move(impl);
}

struct HeldOutForest::State {
  detail::BinnedData data;
  std::vector<int> labels;
  FeatureMatrix heldOut;
  ForestOptions options;
  TrainContext ctx;
  TreeGrower::Kernels kernels;
  std::mutex mutex;  // guards counts
  Eigen::MatrixXi counts;
};

HeldOutForest::HeldOutForest(const SortedColumns& sorted, const std::vector<int>& rows,
                             std::vector<int> labels, int classCount, const ForestOptions& options,
                             FeatureMatrix heldOut) {
  checkTrainingInput(int64_t(rows.size()), int(sorted.matrix().cols()), labels, classCount,
                     options);
  if (heldOut.cols() != sorted.matrix().cols())
    throw std::invalid_argument("HeldOutForest: held-out rows of " +
                                std::to_string(sorted.matrix().cols()) + " features expected");
  auto state = std::make_unique<State>();
  state->data = detail::binRows(sorted.matrix(), sorted.order(), rows, 256);
  state->labels = std::move(labels);
  state->heldOut = std::move(heldOut);
  state->options = options;
  state->ctx = trainContext(state->data, state->labels, classCount, options);
  state->kernels = TreeGrower::kernelsFor(state->ctx);
  state->counts = Eigen::MatrixXi::Zero(state->heldOut.rows(), classCount);
  state_ = std::move(state);
}
HeldOutForest::~HeldOutForest() = default;

void HeldOutForest::growTrees(int first, int last, Progress* progress) {
  State& s = *state_;
  auto ws = std::make_unique<Workspace>();
  std::vector<double> importance(size_t(s.data.features), 0.0);  // scratch: not kept
  Eigen::MatrixXi votes = Eigen::MatrixXi::Zero(s.heldOut.rows(), s.ctx.classes);
  for (int t = first; t < last; ++t) {
    if (progress && progress->cancelled()) throw Cancelled();
    Rng rng(deriveSeed(s.options.seed, uint64_t(t)));
    const Node* nodes = growTree(s.ctx, s.kernels, *ws, rng, nullptr, importance.data());
    addVotes(nodes, s.heldOut, 0, s.heldOut.rows(), votes);
    if (progress && ++ws->treesUnreported == kTreesPerProgressReport) {
      progress->advance(ws->treesUnreported);
      ws->treesUnreported = 0;
    }
  }
  if (progress) progress->advance(ws->treesUnreported);
  const std::lock_guard<std::mutex> lock(s.mutex);
  s.counts += votes;
}

const Eigen::MatrixXi& HeldOutForest::counts() const {
  return state_->counts;
}

Eigen::MatrixXi Forest::voteCounts(const FeatureMatrix& x, ThreadPool* pool) const {
  const Impl& m = *impl_;
  if (m.trees.empty()) throw std::logic_error("Forest: not trained");
  if (x.cols() != m.features)
    throw std::invalid_argument("Forest: " + std::to_string(x.cols()) + " features given, " +
                                std::to_string(m.features) + " expected");
  const int64_t n = x.rows();
  Eigen::MatrixXi votes = Eigen::MatrixXi::Zero(n, m.classes);
  if (n == 0) return votes;
  // Blocks of rows: each block walks every tree (the trees' top nodes stay cached across the
  // rows of a block) and writes only its own rows.
  const int64_t block = 64;
  const int64_t blocks = (n + block - 1) / block;
  auto work = [&](int64_t b, int) {
    const int64_t begin = b * block, end = std::min(n, (b + 1) * block);
    for (const Tree& tree : m.trees)
      addVotes(tree.nodes.data(), x, begin, end, votes);
  };
  if (pool) {
    pool->parallelFor(blocks, work);
  } else {
    for (int64_t b = 0; b < blocks; ++b)
      work(b, 0);
  }
  return votes;
}

Eigen::MatrixXf Forest::predictProbabilities(const FeatureMatrix& x) const {
  return voteCounts(x).cast<float>() / float(std::max<size_t>(1, impl_->trees.size()));
}

std::vector<int> Forest::predict(const FeatureMatrix& x) const {
  const Eigen::MatrixXi votes = voteCounts(x);
  std::vector<int> out(size_t(votes.rows()));
  for (int64_t i = 0; i < votes.rows(); ++i) {
    int best = 0;
    for (int k = 1; k < votes.cols(); ++k)
      if (votes(i, k) > votes(i, best)) best = k;
    out[size_t(i)] = best;
  }
  return out;
}

std::string Forest::serialize() const {
  const Impl& m = *impl_;
  std::string out;
  out.append(kMagic, sizeof(kMagic));
  put(out, kFormatVersion);
  put(out, uint32_t(m.classes));
  put(out, uint32_t(m.features));
  put(out, uint32_t(m.trees.size()));
  put(out, m.oobError);
  put(out, uint32_t(m.permutation.empty() ? 0 : 1));
  for (double v : m.impurity)
    put(out, v);
  if (m.impurity.size() != size_t(m.features))
    for (size_t i = m.impurity.size(); i < size_t(m.features); ++i)
      put(out, 0.0);
  for (double v : m.permutation)
    put(out, v);
  for (const Tree& tree : m.trees) {
    put(out, uint32_t(tree.nodes.size()));
    for (const Node& node : tree.nodes) {
      put(out, node.threshold);
      put(out, node.feature);
      put(out, node.bin);
      put(out, node.reserved);
      put(out, node.left);
    }
  }
  put(out, fnv1a(out.data(), out.size()));
  return out;
}

Forest Forest::deserialize(const std::string& bytes, const std::string& source) {
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    throw InputError(source, "not a TouchAffect forest file (magic 'TAFOREST' missing)");
  if (bytes.size() < sizeof(kMagic) + 4 + 8)
    throw InputError(source, "truncated forest file (" + std::to_string(bytes.size()) + " bytes)");
  uint32_t version;
  std::memcpy(&version, bytes.data() + sizeof(kMagic), 4);
  if (version > kFormatVersion)
    throw InputError(source, "forest file format version " + std::to_string(version) +
                                 " is newer than this build supports (" +
                                 std::to_string(kFormatVersion) + ")");
  if (version == 0) throw InputError(source, "forest file format version 0 is invalid");
  const size_t body = bytes.size() - 8;
  uint64_t stored;
  std::memcpy(&stored, bytes.data() + body, 8);
  if (stored != fnv1a(bytes.data(), body))
    throw InputError(source, "forest file is corrupt or truncated (checksum mismatch)");

  Reader r(bytes, body, source);
  r.need(sizeof(kMagic) + 4, "header");
  char magic[8];
  r.read(magic, 8, "magic");
  r.get<uint32_t>("version");
  const uint32_t classes = r.get<uint32_t>("class count");
  const uint32_t features = r.get<uint32_t>("feature count");
  const uint32_t trees = r.get<uint32_t>("tree count");
  const double oob = r.get<double>("OOB error");
  const uint32_t hasPerm = r.get<uint32_t>("flags");
  if (classes < 1 || classes > kMaxClasses)
    throw InputError(source, "class count " + std::to_string(classes) + " out of range (1.." +
                                 std::to_string(kMaxClasses) + ")");
  if (features < 1 || features >= kLeaf)
    throw InputError(source, "feature count " + std::to_string(features) + " out of range");
  if (trees < 1) throw InputError(source, "forest has no trees");
  if (hasPerm > 1) throw InputError(source, "unknown flags " + std::to_string(hasPerm));
  // Sizes are checked against the bytes present before anything is allocated.
  const size_t importanceBytes = size_t(features) * 8 * (hasPerm ? 2 : 1);
  r.need(importanceBytes, "feature importances");
  if (r.remaining() - importanceBytes < size_t(trees) * (4 + sizeof(Node)))
    throw InputError(source, std::to_string(trees) + " trees cannot fit in the " +
                                 std::to_string(r.remaining()) + " bytes left");
  Forest forest;
  Impl& m = *forest.impl_;
  m.classes = int(classes);
  m.features = int(features);
  m.oobError = oob;
  m.impurity.resize(features);
  for (double& v : m.impurity)
    v = r.get<double>("impurity importance");
  if (hasPerm) {
    m.permutation.resize(features);
    for (double& v : m.permutation)
      v = r.get<double>("permutation importance");
  }
  m.trees.resize(trees);
  for (uint32_t t = 0; t < trees; ++t) {
    const uint32_t count = r.get<uint32_t>("node count");
    if (count < 1 || size_t(count) > r.remaining() / 12)
      throw InputError(source, "tree " + std::to_string(t) + ": node count " +
                                   std::to_string(count) + " does not fit the file");
    std::vector<Node>& nodes = m.trees[t].nodes;
    nodes.resize(count);
    for (uint32_t i = 0; i < count; ++i) {
      Node& nd = nodes[i];
      nd.threshold = r.get<float>("threshold");
      nd.feature = r.get<uint16_t>("feature");
      nd.bin = r.get<uint8_t>("bin");
      nd.reserved = r.get<uint8_t>("reserved");
      nd.left = r.get<int32_t>("child");
      const std::string where = "tree " + std::to_string(t) + ", node " + std::to_string(i);
      if (nd.feature == kLeaf) {
        if (nd.left < 0 || uint32_t(nd.left) >= classes)
          throw InputError(source,
                           where + ": leaf class " + std::to_string(nd.left) + " out of range");
      } else {
        if (nd.feature >= features)
          throw InputError(source,
                           where + ": feature " + std::to_string(nd.feature) + " out of range");
        // Children come after their parent, so a valid file cannot loop.
        if (nd.left <= int32_t(i) || int64_t(nd.left) + 1 >= int64_t(count))
          throw InputError(source,
                           where + ": child index " + std::to_string(nd.left) + " out of range");
        if (!std::isfinite(nd.threshold))
          throw InputError(source, where + ": threshold is not finite");
      }
    }
  }
  if (r.remaining() != 0)
    throw InputError(source, std::to_string(r.remaining()) + " unexpected bytes after the trees");
  return forest;
}

}  // namespace ta
