#pragma once
// A split node's rows, partitioned stably in place: the rows whose code in the split column is at
// most the split's bin first, then the others. Stable and without a data-dependent branch (a
// branchy in-place partition mispredicts about every other row); stable keeps each node's rows
// ascending, so the per-candidate column reads go forward through memory.
#include <algorithm>

#include "core/forest/grow/tree_grower.hpp"

namespace ta::detail {
namespace {

// Copies n 32-bit words. Most nodes are small, and for them a plain loop beats the call to
// memmove that std::copy (and the compiler, for a plain loop) makes of it.
__attribute__((optimize("no-tree-loop-distribute-patterns"))) inline void copyWords(
    const uint32_t* from, uint32_t n, uint32_t* to) {
  if (n > 64) {
    std::copy(from, from + n, to);
    return;
  }
  for (uint32_t i = 0; i < n; ++i)
    to[i] = from[i];
}

}  // namespace

inline TreeGrower::Sides TreeGrower::partition(const Pending& job, const Split& best,
                                               bool fastPath) {
  const uint8_t* col = ctx_.data->column(best.feature);
  uint32_t* ix = ws_.index.data();
  uint32_t* right = ws_.partitionRight.data();
  Sides sides{job.start};
  // Fast path: the bits every row of a side has (all) and any row has (any). A side whose rows
  // agree on the class bits is pure: it becomes a leaf at once, without a pass of its own.
  if (fastPath && partition_) {
    const PartitionedNode split =
        partition_(col, best.bin, ix + job.start, ws_.classDraws.data() + job.start,
                   job.end - job.start, right, ws_.partitionRightClassDraws.data());
    return {job.start + split.left, split.allLeft, split.anyLeft, split.allRight, split.anyRight};
  }
  uint32_t lo = job.start, r = 0;
  if (fastPath) {
    uint32_t* cd = ws_.classDraws.data();
    uint32_t* cdRight = ws_.partitionRightClassDraws.data();
    // The left side's bits in the low word, the right side's in the high one: two accumulators
    // instead of four keep the loop in registers.
    uint64_t all = ~uint64_t(0), any = 0;
    for (uint32_t j = job.start; j < job.end; ++j) {
      const uint32_t row = ix[j], e = cd[j];
      const bool goesLeft = col[row] <= best.bin;
      const unsigned side = goesLeft ? 0 : 32;
      const uint64_t placed = uint64_t(e) << side;
      any |= placed;
      all &= placed | (~uint64_t(0) << 32 >> side);
      ix[lo] = row;
      cd[lo] = e;
      right[r] = row;
      cdRight[r] = e;
      lo += goesLeft;
      r += !goesLeft;
    }
    copyWords(cdRight, r, cd + lo);
    copyWords(right, r, ix + lo);
    return {lo, uint32_t(all), uint32_t(any), uint32_t(all >> 32), uint32_t(any >> 32)};
  }
  for (uint32_t j = job.start; j < job.end; ++j) {
    const uint32_t row = ix[j];
    const bool goesLeft = col[row] <= best.bin;
    ix[lo] = row;
    right[r] = row;
    lo += goesLeft;
    r += !goesLeft;
  }
  copyWords(right, r, ix + lo);
  sides.lo = lo;
  return sides;
}

}  // namespace ta::detail
