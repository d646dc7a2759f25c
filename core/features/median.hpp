#pragma once
// The median of one feature signal (features.cpp's time-domain features).
#include <cstdint>
#include <vector>

namespace ta {

// Scratch reused across the signals of one worker.
struct MedianScratch {
  std::vector<float> scratch;    // one signal, contiguous (nth_element fallback)
  std::vector<uint32_t> counts;  // counting histogram
  std::vector<uint32_t> keys;    // radix-select candidates
};

// The median of x[0], x[stride], ... (length values, all within [lo, hi], their min and max): the
// middle value, or the mean of the two middle values for even lengths.
double signalMedian(const float* x, int64_t length, int64_t stride, float lo, float hi,
                    MedianScratch& scratch);

}  // namespace ta
