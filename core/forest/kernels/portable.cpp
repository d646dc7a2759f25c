// The portable level's kernels: the histogram sweep in SSE2 (the x86-64 baseline; plain C++
// elsewhere) and the occupied codes listed by a scan. Built with the baseline flags.
#include "core/forest/kernels/portable.hpp"

#include "core/forest/kernels/table.hpp"

namespace ta::detail {
namespace {

KernelTable portableTable() {
  KernelTable t;
  t.isa = Isa::Portable;
  t.lanes16.histogram = {&sweepHistogram<16>, true};
  t.lanes32.histogram = {&sweepHistogram<32>, true};
  t.listOccupiedOfDraws = [](const int32_t* binDraws, int bins, uint16_t* codes) {
    return listOccupied(binDraws, bins, codes);
  };
  return t;
}

}  // namespace

const KernelTable& portableKernels() {
  static const KernelTable table = portableTable();
  return table;
}

}  // namespace ta::detail
