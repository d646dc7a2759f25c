#pragma once
// A Random Forest classifier on the model of ranger (Breiman 2001): bootstrap, mtry candidate
// features per split, Gini, grown to purity. Probabilities are the fraction of tree votes.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/features/features.hpp"
#include "core/progress.hpp"

namespace ta {

class ThreadPool;
namespace detail {
struct BinnedData;
struct ColumnOrder;
}  // namespace detail

struct ForestOptions {
  int trees = 500;
  int mtry = 0;         // 0 = floor(sqrt(p))
  int maxDepth = 0;     // 0 = unlimited
  int minNodeSize = 1;  // a node with fewer samples becomes a leaf
  uint64_t seed = 1;    // tree t's seed is derived from (seed, t): results independent of threads
  int threads = 0;      // 0 = hardware concurrency
  // Empty = all 1. Like ranger's class.weights: they weight the class counts in the Gini split
  // criterion and in the leaf's majority vote (the bootstrap stays uniform).
  std::vector<double> classWeights;
  bool computeOob = false;  // out-of-bag error and permutation importance
};

// A feature matrix's columns sorted once over some of its rows, so that forests trained on
// subsets of those rows (the folds of a cross-validation) bin each column in one pass instead of
// sorting it again. Keeps a reference to x, which must outlive it.
class SortedColumns {
 public:
  // Throws std::invalid_argument for a row outside x or a feature value that is not finite.
  SortedColumns(const FeatureMatrix& x, const std::vector<int>& rows);
  ~SortedColumns();
  SortedColumns(const SortedColumns&) = delete;
  SortedColumns& operator=(const SortedColumns&) = delete;

  const FeatureMatrix& matrix() const { return x_; }
  const detail::ColumnOrder& order() const { return *order_; }

 private:
  const FeatureMatrix& x_;
  std::unique_ptr<const detail::ColumnOrder> order_;
};

// A forest grown only for its votes on held-out rows, and dropped (a cross-validation fold's):
// the trees of Forest::train with the same options, grown in blocks that several threads may
// grow at once, each tree voting as soon as it is grown. The votes are integers, so the counts
// are the same however the blocks are shared out.
class HeldOutForest {
 public:
  // Bins the columns of the rows `rows` of sorted.matrix() once, in sorted's order (as
  // Forest::train does); labels[i] is row rows[i]'s. Throws std::invalid_argument as train does.
  HeldOutForest(const SortedColumns& sorted, const std::vector<int>& rows, std::vector<int> labels,
                int classCount, const ForestOptions& options, FeatureMatrix heldOut);
  ~HeldOutForest();
  HeldOutForest(const HeldOutForest&) = delete;
  HeldOutForest& operator=(const HeldOutForest&) = delete;

  // Grows trees [first, last) of the forest on the calling thread and adds their votes; safe to
  // call from several threads at once. Advances `progress` per tree and throws Cancelled when
  // progress->cancelled() between trees.
  void growTrees(int first, int last, Progress* progress);
  // The votes of the trees grown so far: held-out rows x classes.
  const Eigen::MatrixXi& counts() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

class Forest {
 public:
  Forest();
  ~Forest();
  Forest(Forest&&) noexcept;
  Forest& operator=(Forest&&) noexcept;

  // labels[i] in [0, classCount). Reports one step per tree to `progress` (if given) and throws
  // Cancelled when progress->cancelled() between trees.
  void train(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
             const ForestOptions& options, Progress* progress = nullptr);
  // The same on an existing pool (options.threads is ignored): cross-validation reuses one.
  // Advances `progress` per tree but leaves progress->total to the caller (who knows the
  // whole job, e.g. folds x trees).
  void train(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
             const ForestOptions& options, Progress* progress, ThreadPool& pool);
  // The same forest as the above on the rows `rows` of sorted.matrix() copied out (distinct, each
  // among the rows sorted), without the copy and the sorts; labels[i] is row rows[i]'s.
  void train(const SortedColumns& sorted, const std::vector<int>& rows,
             const std::vector<int>& labels, int classCount, const ForestOptions& options,
             Progress* progress, ThreadPool& pool);

  // Rows of x -> rows of vote fractions (n x classCount).
  Eigen::MatrixXf predictProbabilities(const FeatureMatrix& x) const;
  std::vector<int> predict(const FeatureMatrix& x) const;  // argmax, ties: lowest class
  // Rows of x -> number of trees voting for each class (n x classCount); parallel over row
  // blocks when a pool is given (same result for any thread count).
  Eigen::MatrixXi voteCounts(const FeatureMatrix& x, ThreadPool* pool = nullptr) const;

  int classCount() const;
  int featureCount() const;
  int treeCount() const;
  double oobError() const;                            // NaN unless computeOob
  std::vector<double> impurityImportance() const;     // mean decrease in Gini, per feature
  std::vector<double> permutationImportance() const;  // OOB accuracy drop; empty unless computeOob

  // Versioned binary form (io/forest_file.hpp writes and reads it as a file); deserialize rejects
  // corrupt, truncated or foreign bytes with InputError naming `source`.
  std::string serialize() const;
  static Forest deserialize(const std::string& bytes, const std::string& source);

 private:
  void trainBinned(const detail::BinnedData& data, const std::vector<int>& labels, int classCount,
                   const ForestOptions& options, Progress* progress, ThreadPool& pool);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ta
