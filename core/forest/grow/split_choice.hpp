#pragma once
// The unweighted split search of a node, by its size: tiny nodes (at most kTinyNodeMaxRows rows)
// to the batched AVX-512 kernels (tiny_node_split.hpp), nodes of at most kRankedSweepMaxRows rows
// to the ranked sweep, larger ones to the histogram sweep, more than 32 classes (or more than
// 32767 draws in a node) to a sort of 32-bit keys and one sweep. A kernel that the level in use
// lacks passes the node on to the next one down.
#include <algorithm>

#include "core/forest/grow/sort_by_code.hpp"
#include "core/forest/grow/tree_grower.hpp"
#include "core/forest/kernels/portable.hpp"

namespace ta::detail {

// Each row's draws in its class's lane, for the ranked sweep.
inline void TreeGrower::fillRankedRows(const uint32_t* classDraws, uint32_t m, int lanes) {
  int16_t* rows = ws_.rowClasses.data();
  std::fill(rows, rows + m * uint32_t(lanes), int16_t(0));
  for (uint32_t q = 0; q < m; ++q) {
    const uint32_t e = classDraws[q];
    ws_.rowDraws[q] = int32_t(e & kKeyDrawsMask);
    rows[q * uint32_t(lanes) + (e >> kKeyClassShift)] = int16_t(e & kKeyDrawsMask);
  }
}

template <int L>
inline Split TreeGrower::unweightedSplit(uint32_t start, uint32_t end, Rng& rng,
                                         const int64_t* counts, int64_t total, int64_t sumSq,
                                         uint32_t drawBits) {
  const BinnedData& d = *ctx_.data;
  const int mtry = std::min(ctx_.mtry, d.features);
  Split best;
  const uint32_t m = end - start;
  const uint32_t* idx = ws_.index.data() + start;
  const uint32_t* classDraws = ws_.classDraws.data() + start;
  int32_t* nodeCount = ws_.nodeCount32.data();
  for (int k = 0; k < ctx_.classes; ++k)
    nodeCount[k] = int32_t(counts[k]);
  const NodeClasses node{nodeCount, total, sumSq};
  const bool histogramFits = L > 0 && total <= 32767;
  const bool tinyNode = histogramFits && kernels_->hasTinyNodes() &&
                        m <= uint32_t(kTinyNodeMaxRows) && drawBits <= kTinyNodeMaxDraws;
  const bool rankedNode =
      !tinyNode && histogramFits && kernels_->rankedSweep && m <= uint32_t(kRankedSweepMaxRows);
  if (rankedNode) fillRankedRows(classDraws, m, L);
  if (tinyNode && m <= uint32_t(kSegmentedTinyNodeMaxRows) && segmentOffsetsFit_ &&
      kernels_->hasSegmentedNodes())
    return segmentedTinySplit(rng, idx, classDraws, m, LocalRows{}, node);
  if (tinyNode) return tinyNodeSplit(rng, idx, classDraws, m, LocalRows{}, node);
  uint32_t* keys = ws_.keys32.data();
  for (int k = 0; k < mtry; ++k) {
    const int f = drawCandidate(k, rng);
    const uint8_t* col = d.column(f);
    const int bins = d.binCount[size_t(f)];
    if (bins < 2) continue;
    Boundary found;
    if (rankedNode) {
      uint16_t rankedKeys[kRankedSweepMaxRows];
      for (uint32_t q = 0; q < m; ++q)
        rankedKeys[q] = uint16_t(col[idx[q]] << 8 | q);
      found = kernels_->rankedSweep(rankedKeys, int(m), ws_.rowClasses.data(), ws_.rowDraws.data(),
                                    node, best.score);
    } else if (histogramFits) {
      found = histogramBoundary<L>(col, bins, idx, classDraws, m, node, best.score);
    } else {
      sortByCode(col, idx, classDraws, m, bins, keys, ws_.keysTemp32.data());
      if ((keys[0] >> kKeyCodeShift) == (keys[m - 1] >> kKeyCodeShift))
        continue;  // constant in this node
      int64_t* left = ws_.left64.data();
      found = sweepSortedKeys(keys, m, node, left, best.score);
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

// One candidate column through the histogram of draws per (code, class): scattered, its occupied
// codes listed, swept.
template <int L>
inline Boundary TreeGrower::histogramBoundary(const uint8_t* col, int bins, const uint32_t* idx,
                                              const uint32_t* classDraws, uint32_t m,
                                              const NodeClasses& node, double floor) {
  int16_t* hist = ws_.hist16.data();
  int32_t* binDraws = ws_.binDraws.data();
  uint16_t codes[kOccupiedListSize];
  int occupiedCodes = 0;
  const auto scatter = [&](auto&& mark) {
#pragma GCC unroll 4
    for (uint32_t q = 0; q < m; ++q) {
      const uint32_t code = col[idx[q]];
      const uint32_t e = classDraws[q];
      const int32_t w = int32_t(e & kKeyDrawsMask);
      hist[code * uint32_t(L) + (e >> kKeyClassShift)] += int16_t(w);
      mark(code, w);
    }
  };
  // A node with few rows per bin marks its occupied codes in a bitmap while scattering;
  // otherwise a vectorised scan of the draws per code is cheaper (measured with callgrind),
  // or, for a sweep that does not take the draws per code, of a byte per code (a store
  // where the draws were a read-modify-write).
  const bool takesDraws = kernels_->histogram.takesDraws;
  if (m * 8 < uint32_t(bins)) {
    uint64_t occupied[4] = {0, 0, 0, 0};
    const auto mark = [&](uint32_t code) { occupied[code >> 6] |= uint64_t(1) << (code & 63); };
    if (takesDraws)
      scatter([&](uint32_t code, int32_t w) {
        binDraws[code] += w;
        mark(code);
      });
    else
      scatter([&](uint32_t code, int32_t) { mark(code); });
    occupiedCodes = listOccupied(occupied, codes);
  } else if (takesDraws) {
    scatter([&](uint32_t code, int32_t w) { binDraws[code] += w; });
    occupiedCodes = table_.listOccupiedOfDraws(binDraws, bins, codes);
  } else {
    uint8_t* seen = ws_.seenCodes.data();
    scatter([&](uint32_t code, int32_t) { seen[code] = 0xFF; });
    occupiedCodes = table_.listOccupiedOfSeen(seen, bins, codes);
  }
  return kernels_->histogram.sweep(hist, binDraws, codes, occupiedCodes, node, floor);
}

}  // namespace ta::detail
