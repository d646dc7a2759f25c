#pragma once
// Quantile binning of feature columns for the forest: each column is cut into at most 256 bins
// between distinct training values, so a node's split search sorts 8-bit codes instead of floats.
// With <= 256 distinct values per column (every per-participant forest, integer features) the
// bins are the distinct values and the split search is exact.
#include <cstdint>
#include <vector>

#include "core/features/features.hpp"

namespace ta::detail {

// Zero bytes after the last column: a kernel may load 4 bytes at any row's code (a gather), and
// 128 bytes from a column's start (splitNodeRows).
constexpr size_t kCodePadding = 128;
// Forests of at most this many rows also keep each column's order (the presorted tiny-node
// kernels, core/forest/split.hpp).
constexpr int kPresortedRows = 128;

struct BinnedData {
  int64_t rows = 0;
  int features = 0;
  std::vector<uint8_t> codes;       // column-major: codes[f * rows + i], then kCodePadding
  std::vector<int> binCount;        // per feature
  std::vector<uint32_t> binOffset;  // per feature, into splitValue
  // splitValue[binOffset[f] + b]: a value v with (max of bin b) <= v < (min of bin b + 1), so
  // "x <= splitValue" sends exactly the bins 0..b left for the training data.
  std::vector<float> splitValue;
  // At most kPresortedRows rows (else empty): [f * kPresortedRows + k] is the row with the k-th
  // smallest code of column f, and that code; past the last row, row 127 and code 0xFF.
  std::vector<uint8_t> orderedRows, orderedCodes;

  const uint8_t* column(int f) const { return codes.data() + size_t(f) * size_t(rows); }
};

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
