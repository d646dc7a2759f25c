// Prediction: every row walks every tree to a leaf, which votes for its class.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/forest/model.hpp"
#include "core/thread_pool.hpp"

namespace ta {
namespace detail {
namespace {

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
}  // namespace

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

}  // namespace detail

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
    for (const detail::Tree& tree : m.trees)
      detail::addVotes(tree.nodes.data(), x, begin, end, votes);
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

}  // namespace ta
