#pragma once
// The general split search: any class count, class weights (ranger's class.weights in the Gini
// criterion), any number of draws. The node's rows as 64-bit keys (code, class, draws) sorted by
// code per candidate, then one pass in double precision; on unweighted data it finds what the
// kernels find (the same scores, in the same order, from exact integers).
#include <algorithm>

#include "core/forest/grow/sort_by_code.hpp"
#include "core/forest/grow/tree_grower.hpp"

namespace ta::detail {

template <bool Weighted, typename W>
inline Split TreeGrower::findSplit(const Pending& job, Rng& rng, const W* counts, W* left, W total,
                                   W sumSq) {
  const BinnedData& d = *ctx_.data;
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

}  // namespace ta::detail
