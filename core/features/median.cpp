// The median of a feature signal: by counting (integer signals), by radix selection on the
// floats' keys, or by nth_element (NaN, signed zeros), each the value nth_element would give.
// Tuned with the time-domain kernels under -O3 (features.cpp).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3")
#endif

#include "core/features/median.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace ta {
namespace {

// Median of an integer-valued signal by counting (no data-dependent branches, unlike
// nth_element): the values must be integers spanning fewer than 4096 steps. Returns false (and
// leaves `median` alone) when they are not; -0.0 also falls back so that its sign is kept.
bool countingMedian(const float* x, int64_t length, int64_t stride, float lo, float hi,
                    std::vector<uint32_t>& counts, double& median) {
  if (!(hi - lo < 4096.0f) || lo != std::trunc(lo) || std::abs(lo) > 16777216.0f) return false;
  const int base = int(lo);
  const int range = int(hi) - base + 1;
  counts.assign(size_t(range), 0u);
  uint32_t* c = counts.data();
  for (int64_t t = 0; t < length; ++t) {
    const float v = x[t * stride];
    if (!(v >= lo && v <= hi)) return false;  // NaN (min/max skip it)
    const int i = int(v);
    if (float(i) != v || (v == 0.0f && std::signbit(v))) return false;
    ++c[i - base];
  }
  const int64_t mid = length / 2;
  const int64_t target = length % 2 == 0 ? mid - 1 : mid;  // rank of the (lower) middle value
  int64_t below = 0;
  int k = 0;
  while (below + c[k] <= target)
    below += c[k++];
  const float lower = float(base + k);
  if (length % 2 == 1) {
    median = lower;
    return true;
  }
  float upper = lower;
  if (below + c[k] <= mid) {  // rank mid is the next occupied bin
    ++k;
    while (c[k] == 0)
      ++k;
    upper = float(base + k);
  }
  median = 0.5 * (double(lower) + double(upper));
  return true;
}

// Order-preserving map of a float's bits to an unsigned key (negative values reversed).
inline uint32_t sortKey(float v) {
  const uint32_t bits = std::bit_cast<uint32_t>(v);
  return bits ^ (uint32_t(int32_t(bits) >> 31) | 0x80000000u);
}

inline float fromSortKey(uint32_t key) {
  return std::bit_cast<float>(key & 0x80000000u ? key ^ 0x80000000u : ~key);
}

// Median of any float signal by radix selection on the keys (8 bits at a time, keeping only the
// bucket that holds the wanted rank): a few branch-free passes instead of nth_element's
// mispredicted partitions. Falls back (returns false) for NaN, which nth_element orders
// arbitrarily, and when a chosen middle value is a zero while both -0.0 and +0.0 occur (which of
// them nth_element returns is unspecified, and the sign shows in the feature).
bool radixMedian(const float* x, int64_t length, int64_t stride, MedianScratch& ws,
                 double& median) {
  constexpr uint32_t kNegZero = 0x7fffffffu, kPosZero = 0x80000000u;
  ws.keys.resize(size_t(length));
  uint32_t* keys = ws.keys.data();
  uint32_t hist[256] = {};
  bool nan = false, negZero = false, posZero = false;
  for (int64_t t = 0; t < length; ++t) {
    const float v = x[t * stride];
    const uint32_t key = sortKey(v);
    nan |= v != v;
    negZero |= key == kNegZero;
    posZero |= key == kPosZero;
    keys[t] = key;
    ++hist[key >> 24];
  }
  if (nan) return false;
  const int64_t mid = length / 2;
  int64_t rank = mid, count = length;
  uint32_t key = 0;
  for (int shift = 24;; shift -= 8) {
    if (shift < 24) {
      std::fill(hist, hist + 256, 0u);
      for (int64_t i = 0; i < count; ++i)
        ++hist[(keys[i] >> shift) & 255u];
    }
    uint32_t bucket = 0;
    while (rank >= int64_t(hist[bucket]))
      rank -= hist[bucket++];
    // Keep the chosen bucket's keys (in place: the write index never passes the read index).
    int64_t kept = 0;
    for (int64_t i = 0; i < count; ++i) {
      keys[kept] = keys[i];
      kept += ((keys[i] >> shift) & 255u) == bucket;
    }
    count = kept;
    if (count == 1 || shift == 0) {
      key = keys[0];  // every kept key is equal once all 32 bits are fixed
      break;
    }
  }
  uint32_t lowerKey = key;
  if (length % 2 == 0) {
    // Rank mid - 1: the same value when it repeats below, else the largest key under it.
    int64_t less = 0;
    uint32_t largestBelow = 0;
    for (int64_t t = 0; t < length; ++t) {
      const uint32_t k = sortKey(x[t * stride]);
      const bool below = k < key;
      less += below;
      largestBelow = below && k > largestBelow ? k : largestBelow;
    }
    if (less == mid) lowerKey = largestBelow;
  }
  const auto isZero = [](uint32_t k) { return k == kNegZero || k == kPosZero; };
  if (negZero && posZero && (isZero(key) || isZero(lowerKey))) return false;
  const double upper = fromSortKey(key);
  median = length % 2 == 0 ? 0.5 * (double(fromSortKey(lowerKey)) + upper) : upper;
  return true;
}

}  // namespace

double signalMedian(const float* x, int64_t length, int64_t stride, float lo, float hi,
                    MedianScratch& ws) {
  double median = 0;
  if (countingMedian(x, length, stride, lo, hi, ws.counts, median)) return median;
  if (radixMedian(x, length, stride, ws, median)) return median;
  // The middle value, or the mean of the two middle values for even lengths.
  ws.scratch.resize(size_t(length));
  for (int64_t t = 0; t < length; ++t)
    ws.scratch[t] = x[t * stride];
  const int64_t mid = length / 2;
  std::nth_element(ws.scratch.begin(), ws.scratch.begin() + mid, ws.scratch.end());
  median = ws.scratch[mid];
  if (length % 2 == 0) {
    const float below = *std::max_element(ws.scratch.begin(), ws.scratch.begin() + mid);
    median = 0.5 * (double(below) + median);
  }
  return median;
}

}  // namespace ta
