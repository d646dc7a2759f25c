#pragma once
// Out-of-bag estimates (ranger's): each tree predicts the rows its bootstrap left out; the
// forest's OOB error is the majority vote's error over the rows ever left out, and a feature's
// permutation importance the mean drop in a tree's OOB accuracy when the feature is shuffled among
// that tree's OOB rows.
#include <cstdint>
#include <utility>
#include <vector>

#include "core/forest/grow/tree_grower.hpp"

namespace ta::detail {

struct TreeOob {
  std::vector<std::pair<uint32_t, int32_t>> votes;  // (row, predicted class) per OOB row
  std::vector<double> permutationDrop;              // per feature
};

// The OOB votes and accuracy drops of the tree `nodes`, whose bootstrap is in ws.multiplicity;
// the permutations continue the tree's random stream.
TreeOob treeOutOfBag(const BinnedData& data, const std::vector<int>& labels, const Node* nodes,
                     Workspace& ws, Rng& rng);
// The majority vote's error over the rows some tree left out (NaN if none was).
double oobError(const std::vector<TreeOob>& trees, const std::vector<int>& labels, int classes);
// The mean accuracy drop per feature over the trees.
std::vector<double> permutationImportance(const std::vector<TreeOob>& trees, int features);

}  // namespace ta::detail
