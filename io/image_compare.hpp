#pragma once
// Comparing a rendered figure with an expected one, for figures checked in CI
// (`touchaffect screenshot --compare`, docs/ci.md). The measure is per pixel: a pixel has changed
// when any of its R, G, B channels differs by more than `channelThreshold` (0..255; the default 24
// absorbs anti-aliasing and rasteriser rounding, as the golden tests do), and a figure has changed
// when the fraction of changed pixels exceeds the tolerance. Images of different sizes differ in
// every pixel.
#include <cstdint>
#include <string>

#include "io/png.hpp"

namespace ta::io {

inline constexpr int kDefaultChannelThreshold = 24;
inline constexpr double kDefaultPixelTolerance = 0.0005;  // 0.05% of the pixels

struct ImageComparison {
  bool sameSize = true;
  int64_t pixels = 0;         // of the expected image
  int64_t changedPixels = 0;  // over the channel threshold (every pixel when the sizes differ)
  double changedFraction = 0;
  int maxChannelDelta = 0;  // largest |difference| of any channel (0..255)
  double meanChannelDelta = 0;
  // The expected image faded to grey, changed pixels in magenta; the actual image's size when
  // the sizes differ.
  Image diff;
};

ImageComparison compareImages(const Image& expected, const Image& actual,
                              int channelThreshold = kDefaultChannelThreshold);

}  // namespace ta::io
