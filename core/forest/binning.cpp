#include "core/forest/binning.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace ta::detail {
namespace {

// A float's bits mapped so that unsigned order is numeric order (-0 as +0: they are one value).
uint32_t orderedBits(float v) {
  const uint32_t bits = v == 0.0f ? 0u : std::bit_cast<uint32_t>(v);
  return bits & 0x80000000u ? ~bits : bits | 0x80000000u;
}

// Bins one column given its rows in increasing order of value (`sorted`: local row indices,
// `values`: theirs). Equal-frequency bins that never split a run of equal values: the current bin
// closes once it holds its share of the remaining rows. With few distinct values every value is
// its own bin.
void binSortedColumn(const std::vector<uint32_t>& sorted, const std::vector<float>& values,
                     int maxBins, uint8_t* codes, std::vector<float>& lo, std::vector<float>& hi) {
  const int64_t n = int64_t(sorted.size());
  auto value = [&](int64_t k) { return values[size_t(k)]; };
  int64_t distinct = 0;
  for (int64_t i = 0; i < n; ++i)
    if (i == 0 || value(i) != value(i - 1)) ++distinct;
  lo.clear();
  hi.clear();
  int64_t i = 0;
  while (i < n) {
    const int64_t binsLeft = maxBins - int64_t(lo.size());
    const int64_t target =
        distinct <= maxBins ? 1 : std::max<int64_t>(1, (n - i + binsLeft - 1) / binsLeft);
    const int bin = int(lo.size());
    lo.push_back(value(i));
    int64_t taken = 0;
    do {  // consume one run of equal values
      const float v = value(i);
      const int64_t start = i;
      while (i < n && value(i) == v)
        codes[sorted[size_t(i++)]] = uint8_t(bin);
      taken += i - start;
    } while (i < n && (taken < target || binsLeft == 1));
    hi.push_back(value(i - 1));
  }
}

void appendSplitValues(const std::vector<float>& lo, const std::vector<float>& hi,
                       std::vector<float>& splitValue) {
  const size_t bins = lo.size();
  for (size_t b = 0; b < bins; ++b) {
    if (b + 1 < bins) {
      // Midpoint like ranger; guard against rounding up onto the next bin's minimum.
      float mid = hi[b] + (lo[b + 1] - hi[b]) * 0.5f;
      if (!(mid < lo[b + 1])) mid = hi[b];
      splitValue.push_back(mid);
    } else {
      splitValue.push_back(hi[b]);
    }
  }
}

}  // namespace

ColumnOrder sortColumns(const FeatureMatrix& x, const std::vector<int>& rows) {
  ColumnOrder out;
  out.sourceRows = x.rows();
  out.size = int64_t(rows.size());
  out.features = int(x.cols());
  out.rows.resize(size_t(out.size) * size_t(out.features));
  std::vector<uint64_t> keys(rows.size());
  for (int f = 0; f < out.features; ++f) {
    for (size_t k = 0; k < rows.size(); ++k) {
      const int row = rows[k];
      if (row < 0 || row >= x.rows())
        throw std::invalid_argument("sortColumns: row " + std::to_string(row) + " outside 0.." +
                                    std::to_string(x.rows() - 1));
      const float v = x(row, f);
      if (!std::isfinite(v))
        throw std::invalid_argument("feature " + std::to_string(f) + " of row " +
                                    std::to_string(row) + " is not finite");
      keys[k] = uint64_t(orderedBits(v)) << 32 | uint32_t(row);
    }
    std::sort(keys.begin(), keys.end());  // by value, ties by row
    uint32_t* sorted = out.rows.data() + size_t(f) * size_t(out.size);
    for (size_t k = 0; k < keys.size(); ++k)
      sorted[k] = uint32_t(keys[k]);
  }
  return out;
}

BinnedData binRows(const FeatureMatrix& x, const ColumnOrder& order, const std::vector<int>& rows,
                   int maxBins) {
  if (maxBins < 2 || maxBins > 256) throw std::invalid_argument("maxBins must be in 2..256");
  if (order.sourceRows != x.rows() || order.features != int(x.cols()))
    throw std::invalid_argument("binRows: the column order is of another matrix");
  BinnedData out;
  const int64_t n = int64_t(rows.size());
  out.rows = n;
  out.features = int(x.cols());
  out.codes.resize(size_t(n) * size_t(out.features) + kCodePadding);
  out.binCount.resize(size_t(out.features));
  out.binOffset.resize(size_t(out.features));
  // Local index of each row of x in `rows`, -1 elsewhere.
  std::vector<int32_t> local(size_t(x.rows()), -1);
  for (int64_t i = 0; i < n; ++i) {
    const int row = rows[size_t(i)];
    if (row < 0 || row >= x.rows() || local[size_t(row)] >= 0)
      throw std::invalid_argument("binRows: row " + std::to_string(row) +
                                  " is outside the matrix or repeated");
    local[size_t(row)] = int32_t(i);
  }
  std::vector<uint32_t> sorted;  // this column's local rows, in order of value
  std::vector<float> values;     // and their values
  sorted.reserve(size_t(n));
  values.reserve(size_t(n));
  std::vector<float> lo, hi;  // value range of each bin
  const bool presorted = n <= kPresortedForestRows;
  if (presorted) {
    out.orderedRows.assign(size_t(kPresortedForestRows) * size_t(out.features),
                           kPresortedForestRows - 1);
    out.orderedCodes.assign(size_t(kPresortedForestRows) * size_t(out.features), 0xFF);
  }
  for (int f = 0; f < out.features; ++f) {
    sorted.clear();
    values.clear();
    const uint32_t* ordered = order.rows.data() + size_t(f) * size_t(order.size);
    for (int64_t k = 0; k < order.size; ++k)
      if (const int32_t i = local[ordered[k]]; i >= 0) {
        sorted.push_back(uint32_t(i));
        values.push_back(x(ordered[k], f));
      }
    if (int64_t(sorted.size()) != n)
      throw std::invalid_argument("binRows: " + std::to_string(n - int64_t(sorted.size())) +
                                  " of the rows are not among the sorted ones");
    uint8_t* codes = out.codes.data() + size_t(f) * size_t(n);
    binSortedColumn(sorted, values, maxBins, codes, lo, hi);
    if (presorted)
      for (int64_t k = 0; k < n; ++k) {
        out.orderedRows[size_t(f) * kPresortedForestRows + size_t(k)] = uint8_t(sorted[size_t(k)]);
        out.orderedCodes[size_t(f) * kPresortedForestRows + size_t(k)] = codes[sorted[size_t(k)]];
      }
    out.binCount[size_t(f)] = int(lo.size());
    out.binOffset[size_t(f)] = uint32_t(out.splitValue.size());
    appendSplitValues(lo, hi, out.splitValue);
  }
  return out;
}

BinnedData binColumns(const FeatureMatrix& x, int maxBins) {
  std::vector<int> all(size_t(x.rows()));
  std::iota(all.begin(), all.end(), 0);
  return binRows(x, sortColumns(x, all), all, maxBins);
}

}  // namespace ta::detail
