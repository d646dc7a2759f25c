#include "core/forest/oob.hpp"

#include <algorithm>
#include <limits>

namespace ta::detail {

TreeOob treeOutOfBag(const BinnedData& data, const std::vector<int>& labels, const Node* nodes,
                     Workspace& ws, Rng& rng) {
  const int64_t n = data.rows;
  const int p = data.features;
  ws.oob.clear();
  for (int64_t i = 0; i < n; ++i)
    if (ws.multiplicity[size_t(i)] == 0) ws.oob.push_back(uint32_t(i));
  TreeOob out;
  out.votes.reserve(ws.oob.size());
  int64_t correct = 0;
  for (uint32_t row : ws.oob) {
    const int32_t cls =
        leafClass(nodes, [&](const Node& nd) { return data.column(nd.feature)[row] <= nd.bin; });
    out.votes.emplace_back(row, cls);
    correct += cls == labels[row];
  }
  // Permutation importance (ranger's unscaled "permutation"): this tree's OOB accuracy drop
  // when feature f is shuffled among its OOB rows.
  out.permutationDrop.assign(size_t(p), 0.0);
  if (ws.oob.empty()) return out;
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
    out.permutationDrop[size_t(f)] = double(correct - permutedCorrect) / double(ws.oob.size());
  }
  return out;
}

double oobError(const std::vector<TreeOob>& trees, const std::vector<int>& labels, int classes) {
  const size_t n = labels.size();
  std::vector<int32_t> votes(n * size_t(classes), 0);
  for (const TreeOob& tree : trees)
    for (const auto& [row, cls] : tree.votes)
      ++votes[size_t(row) * classes + size_t(cls)];
  int64_t counted = 0, wrong = 0;
  for (size_t i = 0; i < n; ++i) {
    const int32_t* v = votes.data() + i * classes;
    const int32_t* top = std::max_element(v, v + classes);
    if (*top == 0) continue;  // never out of bag
    ++counted;
    wrong += int(top - v) != labels[i];
  }
  return counted > 0 ? double(wrong) / double(counted) : std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> permutationImportance(const std::vector<TreeOob>& trees, int features) {
  std::vector<double> importance(size_t(features), 0.0);
  for (const TreeOob& tree : trees)
    for (int f = 0; f < features; ++f)
      importance[size_t(f)] += tree.permutationDrop[size_t(f)] / double(trees.size());
  return importance;
}

}  // namespace ta::detail
