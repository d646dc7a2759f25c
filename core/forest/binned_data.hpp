#pragma once
// The binned training data the tree grower and its kernels read (binning.hpp builds it): 8-bit
// codes, column-major, and the split value of every boundary. No Eigen here: the kernels' files,
// each built for its own instruction set, include it.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ta::detail {

// Zero bytes after the last column: a kernel may load 4 bytes at any row's code (a gather), and
// 128 bytes from a column's start (splitNodeRows).
constexpr size_t kCodePadding = 128;
// Forests of at most this many rows also keep each column's order (the presorted tiny-node
// kernels, core/forest/kernels/avx512vbmi2.cpp).
constexpr int kPresortedForestRows = 128;

struct BinnedData {
  int64_t rows = 0;
  int features = 0;
  std::vector<uint8_t> codes;       // column-major: codes[f * rows + i], then kCodePadding
  std::vector<int> binCount;        // per feature
  std::vector<uint32_t> binOffset;  // per feature, into splitValue
  // splitValue[binOffset[f] + b]: a value v with (max of bin b) <= v < (min of bin b + 1), so
  // "x <= splitValue" sends exactly the bins 0..b left for the training data.
  std::vector<float> splitValue;
  // At most kPresortedForestRows rows (else empty): [f * kPresortedForestRows + k] is the row with
  // the k-th smallest code of column f, and that code; past the last row, row 127 and code 0xFF.
  std::vector<uint8_t> orderedRows, orderedCodes;

  const uint8_t* column(int f) const { return codes.data() + size_t(f) * size_t(rows); }
};

}  // namespace ta::detail
