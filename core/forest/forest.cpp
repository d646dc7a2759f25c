// Random Forest training: the public API's orchestration. Layout and tricks (docs/engine.md):
// - columns binned once per training set into 8-bit codes (binning.hpp), column-major, so one
//   candidate column of a node is a small, cache-resident byte array;
// - bootstrap as per-row multiplicities (identical to ranger's duplicated rows for Gini, counts,
//   and leaf votes) so a node holds each distinct row once;
// - each tree grown by the tree grower (grow/tree_grower.hpp) with the split kernels of the
//   instruction-set level in use (kernels/table.hpp); every level grows the same trees;
// - trees are independent tasks seeded by (seed, tree), written to their own slot: output is
//   identical for any thread count.
#include "core/forest/forest.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "core/foreground.hpp"
#include "core/forest/binning.hpp"
#include "core/forest/grow/tree_grower.hpp"
#include "core/forest/model.hpp"
#include "core/forest/oob.hpp"
#include "core/random.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace {

using detail::TrainContext;
using detail::Workspace;

constexpr int64_t kTreesPerProgressReport = 16;

void checkTrainingInput(int64_t n, int p, const std::vector<int>& labels, int classCount,
                        const ForestOptions& options) {
  if (n == 0) throw std::invalid_argument("Forest::train: no training rows");
  if (int64_t(labels.size()) != n)
    throw std::invalid_argument("Forest::train: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(n) + " rows");
  if (classCount < 1 || uint32_t(classCount) > detail::kMaxClasses)
    throw std::invalid_argument("Forest::train: class count out of range");
  if (p < 1 || p >= detail::kLeaf)
    throw std::invalid_argument("Forest::train: feature count out of range");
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

// Reported a few trees at a time: the counter's cache line, shared with the watcher and the
// other workers, is not passed around for every tree of a few microseconds.
void reportTree(Progress* progress, Workspace& ws) {
  if (progress && ++ws.treesUnreported == kTreesPerProgressReport) {
    progress->advance(ws.treesUnreported);
    ws.treesUnreported = 0;
  }
}

// The mean over the trees of each one's impurity decrease per feature (row t: tree t's), summed
// in tree order: the same sums for any thread count.
std::vector<double> meanImportance(const std::vector<double>& treeImportance, int trees, int p) {
  std::vector<double> mean(size_t(p), 0.0);
  for (int t = 0; t < trees; ++t)
    for (int f = 0; f < p; ++f)
      mean[size_t(f)] += treeImportance[size_t(t) * size_t(p) + size_t(f)] / double(trees);
  return mean;
}

}  // namespace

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

SortedColumns::SortedColumns(const FeatureMatrix& x, const std::vector<int>& rows)
    : x_(x), order_(std::make_unique<const detail::ColumnOrder>(detail::sortColumns(x, rows))) {}
SortedColumns::~SortedColumns() = default;

void Forest::train(const FeatureMatrix& x, const std::vector<int>& labels, int classCount,
                   const ForestOptions& options, Progress* progress) {
  ThreadPool pool(options.threads);
  if (progress) progress->addTotal(options.trees);
  train(x, labels, classCount, options, progress, pool);
}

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

void Forest::trainBinned(const detail::BinnedData& data, const std::vector<int>& labels,
                         int classCount, const ForestOptions& options, Progress* progress,
                         ThreadPool& pool) {
  const int p = data.features;
  const TrainContext ctx = trainContext(data, labels, classCount, options);
  auto impl = std::make_unique<Impl>();
  impl->classes = classCount;
  impl->features = p;
  const int trees = options.trees;
  impl->trees.resize(size_t(trees));
  // Row t: tree t's impurity decrease per feature (one allocation, not one per tree).
  std::vector<double> treeImportance(size_t(trees) * size_t(p), 0.0);
  // Per tree, its OOB votes and accuracy drops; reduced in tree order afterwards.
  std::vector<detail::TreeOob> treeOob(options.computeOob ? trees : 0);
  std::vector<Workspace> workspaces(size_t(pool.threadCount()));
  pool.parallelFor(trees, [&](int64_t t, int worker) {
    if (progress && progress->cancelled()) throw Cancelled();
    Workspace& ws = workspaces[size_t(worker)];
    Rng rng(deriveSeed(options.seed, uint64_t(t)));
    double* importance = treeImportance.data() + size_t(t) * size_t(p);
    const detail::Node* nodes = detail::growTree(ctx, ws, rng, &impl->trees[size_t(t)], importance);
    if (options.computeOob) treeOob[size_t(t)] = detail::treeOutOfBag(data, labels, nodes, ws, rng);
    reportTree(progress, ws);
  });
  if (progress)
    for (const Workspace& ws : workspaces)
      progress->advance(ws.treesUnreported);
  impl->impurity = meanImportance(treeImportance, trees, p);
  if (options.computeOob) {
    impl->oobError = detail::oobError(treeOob, labels, classCount);
    impl->permutation = detail::permutationImportance(treeOob, p);
  }
  impl_ = std::move(impl);
}

struct HeldOutForest::State {
  detail::BinnedData data;
  std::vector<int> labels;
  FeatureMatrix heldOut;
  ForestOptions options;
  TrainContext ctx;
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
    yieldToForeground();
    if (progress && progress->cancelled()) throw Cancelled();
    Rng rng(deriveSeed(s.options.seed, uint64_t(t)));
    const detail::Node* nodes = detail::growTree(s.ctx, *ws, rng, nullptr, importance.data());
    detail::addVotes(nodes, s.heldOut, 0, s.heldOut.rows(), votes);
    reportTree(progress, *ws);
  }
  if (progress) progress->advance(ws->treesUnreported);
  const std::lock_guard<std::mutex> lock(s.mutex);
  s.counts += votes;
}

const Eigen::MatrixXi& HeldOutForest::counts() const {
  return state_->counts;
}

}  // namespace ta
