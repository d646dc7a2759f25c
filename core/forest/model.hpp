#pragma once
// The trained forest's internal form, shared by training (forest.cpp), prediction (predict.cpp)
// and the file form (serialize.cpp): a tree is an array of 12-byte nodes, children after their
// parent, the right child next to the left one.
#include <cstdint>
#include <limits>
#include <vector>

#include "core/forest/forest.hpp"

namespace ta::detail {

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

// Adds the vote of the tree `nodes` for each of the rows [begin, end) of x to votes (rows x
// classes).
void addVotes(const Node* nodes, const FeatureMatrix& x, int64_t begin, int64_t end,
              Eigen::MatrixXi& votes);

}  // namespace ta::detail

namespace ta {

struct Forest::Impl {
  int classes = 0;
  int features = 0;
  std::vector<detail::Tree> trees;
  double oobError = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> impurity;
  std::vector<double> permutation;
};

}  // namespace ta
