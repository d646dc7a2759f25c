#include "core/forest_binning.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace ta::detail {

BinnedData binColumns(const FeatureMatrix& x, int maxBins) {
  if (maxBins < 2 || maxBins > 256) throw std::invalid_argument("maxBins must be in 2..256");
  BinnedData out;
  out.rows = x.rows();
  out.features = int(x.cols());
  const int64_t n = x.rows();
  out.codes.resize(size_t(n) * size_t(out.features) + kCodePadding);
  out.binCount.resize(size_t(out.features));
  out.binOffset.resize(size_t(out.features));
  std::vector<std::pair<float, uint32_t>> sorted(static_cast<size_t>(n));
  std::vector<float> lo, hi;  // value range of each bin
  for (int f = 0; f < out.features; ++f) {
    for (int64_t i = 0; i < n; ++i) {
      const float v = x(i, f);
      if (!std::isfinite(v))
        throw std::invalid_argument("feature " + std::to_string(f) + " of row " +
                                    std::to_string(i) + " is not finite");
      sorted[size_t(i)] = {v, uint32_t(i)};
    }
    std::sort(sorted.begin(), sorted.end());
    int64_t distinct = 0;
    for (int64_t i = 0; i < n; ++i)
      if (i == 0 || sorted[size_t(i)].first != sorted[size_t(i - 1)].first) ++distinct;
    uint8_t* codes = out.codes.data() + size_t(f) * size_t(n);
    lo.clear();
    hi.clear();
    // Equal-frequency bins that never split a run of equal values: close the current bin once it
    // holds its share of the remaining rows. With few distinct values every value is its own bin.
    int64_t i = 0;
    while (i < n) {
      const int64_t binsLeft = maxBins - int64_t(lo.size());
      const int64_t target =
          distinct <= maxBins ? 1 : std::max<int64_t>(1, (n - i + binsLeft - 1) / binsLeft);
      const int bin = int(lo.size());
      lo.push_back(sorted[size_t(i)].first);
      int64_t taken = 0;
      do {  // consume one run of equal values
        const float v = sorted[size_t(i)].first;
        const int64_t start = i;
        while (i < n && sorted[size_t(i)].first == v)
          codes[sorted[size_t(i++)].second] = uint8_t(bin);
        taken += i - start;
      } while (i < n && (taken < target || binsLeft == 1));
      hi.push_back(sorted[size_t(i - 1)].first);
    }
    const int bins = int(lo.size());
    out.binCount[size_t(f)] = bins;
    out.binOffset[size_t(f)] = uint32_t(out.splitValue.size());
    for (int b = 0; b < bins; ++b) {
      if (b + 1 < bins) {
        // Midpoint like ranger; guard against rounding up onto the next bin's minimum.
        float mid = hi[size_t(b)] + (lo[size_t(b + 1)] - hi[size_t(b)]) * 0.5f;
        if (!(mid < lo[size_t(b + 1)])) mid = hi[size_t(b)];
        out.splitValue.push_back(mid);
      } else {
        out.splitValue.push_back(hi[size_t(b)]);
      }
    }
  }
  return out;
}

}  // namespace ta::detail
