#pragma once
// Quantile binning of feature columns for the forest: each column is cut into at most 256 bins
// between distinct training values, so a node's split search sorts 8-bit codes instead of floats.
// With <= 256 distinct values per column (every per-participant forest, integer features) the
// bins are the distinct values and the split search is exact.
#include <cstdint>
#include <vector>

#include "core/features.hpp"

namespace ta::detail {

// Zero bytes after the last column: a kernel may load 4 bytes at any row's code (a gather).
constexpr size_t kCodePadding = 4;

struct BinnedData {
  int64_t rows = 0;
  int features = 0;
  std::vector<uint8_t> codes;       // column-major: codes[f * rows + i], then kCodePadding
  std::vector<int> binCount;        // per feature
  std::vector<uint32_t> binOffset;  // per feature, into splitValue
  // splitValue[binOffset[f] + b]: a value v with (max of bin b) <= v < (min of bin b + 1), so
  // "x <= splitValue" sends exactly the bins 0..b left for the training data.
  std::vector<float> splitValue;

  const uint8_t* column(int f) const { return codes.data() + size_t(f) * size_t(rows); }
};

BinnedData binColumns(const FeatureMatrix& x, int maxBins = 256);

}  // namespace ta::detail
