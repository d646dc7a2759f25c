#include "core/forest/kernels/table.hpp"

#include <algorithm>
#include <array>

namespace ta::detail {
namespace {

// Each entry of `upper` that is there replaces the one of `base`.
template <typename Fn>
void layOver(Fn& base, Fn upper) {
  if (upper) base = upper;
}
template <typename T, size_t N>
void layOver(T (&base)[N], const T (&upper)[N]) {
  for (size_t i = 0; i < N; ++i)
    layOver(base[i], upper[i]);
}
void layOver(HistogramSweep& base, const HistogramSweep& upper) {
  if (upper.sweep) base = upper;
}
void layOver(LaneKernels& base, const LaneKernels& upper) {
  layOver(base.histogram, upper.histogram);
  layOver(base.rankedSweep, upper.rankedSweep);
  layOver(base.tinyNodes, upper.tinyNodes);
  layOver(base.segmentedNodes, upper.segmentedNodes);
  layOver(base.presortedTinyNodes, upper.presortedTinyNodes);
  layOver(base.presortedSegmentedNodes, upper.presortedSegmentedNodes);
  layOver(base.presortedNodeCounts, upper.presortedNodeCounts);
  layOver(base.presortedWideNodes, upper.presortedWideNodes);
}
void layOver(KernelTable& base, const KernelTable& upper) {
  layOver(base.lanes16, upper.lanes16);
  layOver(base.lanes32, upper.lanes32);
  layOver(base.partition, upper.partition);
  layOver(base.listOccupiedOfSeen, upper.listOccupiedOfSeen);
  layOver(base.listOccupiedOfDraws, upper.listOccupiedOfDraws);
  layOver(base.presortTree, upper.presortTree);
  layOver(base.splitNodeRows, upper.splitNodeRows);
}

// The tables of every level this CPU supports (the others stay portable, never handed out).
std::array<KernelTable, 4> tablesOfEveryLevel() {
  const KernelTable* added[4] = {&portableKernels(), &avx2Kernels(), &avx512Kernels(),
                                 &avx512Vbmi2Kernels()};
  std::array<KernelTable, 4> tables;
  KernelTable level = *added[0];
  for (int i = 0; i < 4; ++i) {
    if (i > 0 && Isa(i) <= isaSupported()) layOver(level, *added[i]);
    level.isa = Isa(std::min(i, int(isaSupported())));
    tables[size_t(i)] = level;
  }
  return tables;
}

}  // namespace

const KernelTable& kernelTableAt(Isa level) {
  static const std::array<KernelTable, 4> tables = tablesOfEveryLevel();
  return tables[size_t(std::min(level, isaSupported()))];
}

const KernelTable& kernelTable() {
  static const KernelTable& table = kernelTableAt(isaLevel());
  return table;
}

}  // namespace ta::detail
