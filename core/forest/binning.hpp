#pragma once
// Quantile binning of feature columns for the forest: each column is cut into at most 256 bins
// between distinct training values, so a node's split search sorts 8-bit codes instead of floats.
// With <= 256 distinct values per column (every per-participant forest, integer features) the
// bins are the distinct values and the split search is exact.
#include <cstdint>
#include <vector>

#include "core/features/features.hpp"
#include "core/forest/binned_data.hpp"

namespace ta::detail {

BinnedData binColumns(const FeatureMatrix& x, int maxBins = 256);

// Each column's rows in increasing order of value (ties by row), over a set of rows of x:
// sorted once, it bins any subset of those rows in one pass per column (binRows).
struct ColumnOrder {
  int64_t sourceRows = 0;      // x.rows()
  int features = 0;            // x.cols()
  int64_t size = 0;            // rows sorted per column
  std::vector<uint32_t> rows;  // rows[f * size + k]: the row of the k-th smallest value of f
};
// Throws std::invalid_argument for a row outside x or a value that is not finite.
ColumnOrder sortColumns(const FeatureMatrix& x, const std::vector<int>& rows);
// binColumns of the matrix of x's rows `rows` (distinct, each among order's), without a sort.
BinnedData binRows(const FeatureMatrix& x, const ColumnOrder& order, const std::vector<int>& rows,
                   int maxBins = 256);

}  // namespace ta::detail
