#pragma once
// The tree grower: one tree from its bootstrap, depth first, on the binned columns. Its steps live
// apart: the node loop and the children's scheduling (tree_grower.cpp), the node's class counts
// (node_counts.hpp), the choice of the split search by node size (split_choice.hpp) and the tiny
// nodes' batched searches (tiny_node_split.hpp), the partition of a node's rows (partition.hpp),
// and the general (class-weighted) search (general_split.hpp); tree_grower.cpp compiles them as
// one translation unit. The kernels come from the table of
// the instruction-set level in use (core/forest/kernels/table.hpp). docs/engine.md draws it.
#include <cstdint>
#include <utility>
#include <vector>

#include "core/forest/binning.hpp"
#include "core/forest/kernels/common.hpp"
#include "core/forest/kernels/table.hpp"
#include "core/forest/model.hpp"
#include "core/random.hpp"

namespace ta::detail {

// Scratch of one worker thread, reused for every tree it grows.
struct alignas(64) Workspace {           // one cache-line-aligned slot per worker: no false sharing
  std::vector<uint32_t> multiplicity;    // bootstrap count per row
  std::vector<uint32_t> index;           // rows of the current tree, node ranges partitioned stably
  std::vector<uint32_t> partitionRight;  // a node's right-child rows while partitioning
  std::vector<uint64_t> keys;            // (code << 48 | class << 32 | weight) for the sort path
  std::vector<uint64_t> sortedKeys;
  std::vector<uint64_t> radixTemp;
  // The unweighted kernels (core/forest/kernels/). hist16, binDraws and seenCodes are all zero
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
    LocalRows localRows;  // presorted trees: the node's rows (PresortedTree)
  };
  // Nodes still to grow, depth first: at most one pending right sibling per level, so never more
  // than rows + 1 entries; sized once per workspace, used through stackTop (no push_back and
  // its reallocation path in the node loop).
  std::vector<Pending> stack;
  size_t stackTop = 0;
  std::vector<uint32_t> oob;
  std::vector<uint8_t> permutedCodes;
  int64_t treesUnreported = 0;  // grown since this worker last advanced the progress
  PresortedTree presorted;      // the tree's tables when it is presorted (TreeGrower::grow)
};

struct TrainContext {
  const BinnedData* data;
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

// A tree's bootstrap (left in ws.multiplicity) and its nodes, from its random stream (tree t of a
// forest seeded s: Rng(deriveSeed(s, t))), which goes on to the OOB permutations. The nodes stay
// valid until the workspace grows another tree; they are also copied into `tree` unless it is
// null. Adds the impurity decrease per feature to `importance`.
const Node* growTree(const TrainContext& ctx, Workspace& ws, Rng& rng, Tree* tree,
                     double* importance);

class TreeGrower {
 public:
  TreeGrower(const TrainContext& ctx, Workspace& ws);

  // Grows one tree from the rows with multiplicity > 0 (growTree).
  const Node* grow(Rng& rng, Tree* tree, double* importance);

 private:
  using Pending = Workspace::Pending;
  // A node's bootstrap draws and the bits of its rows' draws (node_counts.hpp).
  struct NodeDraws {
    int64_t samples;    // bootstrap draws in the node (ranger's num_samples_node)
    uint32_t drawBits;  // >= the most draws of a row (fast path)
  };
  // A split node's rows after the partition (partition.hpp): the left ones are [start, lo). On
  // the fast path, the classDraws bits every row of a side has (all) and any row has (any).
  struct Sides {
    uint32_t lo;
    uint32_t allLeft = ~0u, anyLeft = 0, allRight = ~0u, anyRight = 0;
  };

  // grow's steps (tree_grower.cpp).
  uint32_t compactDrawnRows(uint32_t& drawBits);
  void startTree(uint32_t drawn, uint32_t drawBits);
  void prepareScratch();
  void prepareFastPath();
  // One node from the stack: split it and schedule its children, or make it a leaf.
  template <bool Weighted>
  void processNode(const Pending& job, Rng& rng, double* importance);
  void processPresortedNode(const Pending& job, Rng& rng, double* importance);
  bool splitTwoRows(const Pending& job, Rng& rng, double* importance);
  int32_t writeSplit(int32_t nodeIndex, const Split& best, double nodeScore, double* importance);
  template <typename W>
  void makeLeaf(int32_t nodeIndex, const W* counts, Rng& rng);
  bool makePureLeaf(int32_t nodeIndex, const LocalRows& rows);

  // node_counts.hpp
  template <bool Weighted, typename W>
  NodeDraws countNode(const Pending& job, W* counts) const;

  // split_choice.hpp: the unweighted search of the node of ws_.index[start, end).
  template <int L>
  Split unweightedSplit(uint32_t start, uint32_t end, Rng& rng, const int64_t* counts,
                        int64_t total, int64_t sumSq, uint32_t drawBits);
  template <int L>
  Boundary histogramBoundary(const uint8_t* col, int bins, const uint32_t* idx,
                             const uint32_t* classDraws, uint32_t m, const NodeClasses& node,
                             double floor);
  void fillRankedRows(const uint32_t* classDraws, uint32_t m, int lanes);

  // tiny_node_split.hpp
  Split segmentedTinySplit(Rng& rng, const uint32_t* idx, const uint32_t* classDraws, uint32_t m,
                           const LocalRows& localRows, const NodeClasses& node);
  Split tinyNodeSplit(Rng& rng, const uint32_t* idx, const uint32_t* classDraws, uint32_t m,
                      const LocalRows& localRows, const NodeClasses& node);
  Split wideNodeSplit(Rng& rng, uint32_t m, const LocalRows& localRows, const NodeClasses& node);
  Split twoRowSplit(Rng& rng, const LocalRows& rows, int64_t total);
  void takeBackDrawsAfter(int b, int k, int batch, const int* swappedWith, const Rng& before,
                          Rng& rng);
  static int firstLocalRow(const LocalRows& rows) {
    return rows.word[0] != 0 ? __builtin_ctzll(rows.word[0]) : 64 + __builtin_ctzll(rows.word[1]);
  }

  // partition.hpp
  Sides partition(const Pending& job, const Split& best, bool fastPath);

  // general_split.hpp
  template <bool Weighted, typename W>
  Split findSplit(const Pending& job, Rng& rng, const W* counts, W* left, W total, W sumSq);

  // The k-th of the node's mtry candidate features: a partial Fisher-Yates over featurePerm, so
  // the candidates are distinct.
  int drawCandidate(int k, Rng& rng, int* swappedWith = nullptr) {
    int* perm = ws_.featurePerm.data();
    const int j = k + int(rng.below(uint32_t(ctx_.data->features - k)));
    std::swap(perm[k], perm[j]);
    if (swappedWith) *swappedWith = j;
    return perm[k];
  }

  // The 32-bit keys hold a class in 8 bits and a row's draws in 16: any number of rows, as long
  // as no row was drawn more than 65,535 times (with n draws of n rows, in practice a handful).
  static bool fastPathFits(const TrainContext& ctx, const Workspace& ws);
  // int16 lanes of the histogram kernel: 16 or 32 classes; 0 = sort kernel only.
  static int lanes(const TrainContext& ctx) {
    return ctx.classes <= 16 ? 16 : ctx.classes <= 32 ? 32 : 0;
  }

  const TrainContext& ctx_;
  Workspace& ws_;
  const bool fastPath_;
  const int lanes_;
  const KernelTable& table_;
  const LaneKernels* kernels_;  // the table's for lanes_; null: more than 32 classes
  // The gathers take 32-bit offsets: a column's start (segmented kernels) and a row number (the
  // partition kernel) must fit.
  const bool segmentOffsetsFit_;
  const PartitionFn partition_;  // null: the scalar loop
  bool presorted_ = false;       // this tree's nodes are masks (processPresortedNode)
  bool wide_ = false;            // and it has more than 64 rows: two words a mask
};

}  // namespace ta::detail
