#pragma once
// A node's class counts: its rows' bootstrap draws per class (class-weighted in a weighted
// forest), read on the fast path from classDraws beside the rows, one contiguous pass.
#include <algorithm>

#include "core/forest/grow/tree_grower.hpp"

namespace ta::detail {

template <bool Weighted, typename W>
inline TreeGrower::NodeDraws TreeGrower::countNode(const Pending& job, W* counts) const {
  const std::vector<int>& labels = *ctx_.labels;
  const uint32_t* idx = ws_.index.data();
  std::fill(counts, counts + ctx_.classes, W(0));
  NodeDraws draws{0, 0};
  if (!Weighted && fastPath_) {
    const uint32_t* classDraws = ws_.classDraws.data();
    for (uint32_t j = job.start; j < job.end; ++j) {
      const uint32_t e = classDraws[j], m = e & kKeyDrawsMask;
      draws.samples += m;
      draws.drawBits |= m;
      counts[e >> kKeyClassShift] += W(m);
    }
  } else {
    for (uint32_t j = job.start; j < job.end; ++j) {
      const uint32_t row = idx[j];
      const uint32_t m = ws_.multiplicity[row];
      draws.samples += m;
      const int cls = labels[row];
      if constexpr (Weighted)
        counts[cls] += double(m) * ctx_.classWeight[size_t(cls)];
      else
        counts[cls] += m;
    }
  }
  return draws;
}

}  // namespace ta::detail
