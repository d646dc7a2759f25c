#include "io/image_compare.hpp"

#include <algorithm>
#include <cstdlib>

namespace ta::io {
namespace {

// Grey at a third of the expected pixel's luminance, so the magenta of a change stands out.
void fadedGrey(const uint8_t* in, uint8_t* out) {
  const int y = (299 * in[0] + 587 * in[1] + 114 * in[2]) / 1000;
  const auto g = uint8_t(64 + y / 3);
  out[0] = out[1] = out[2] = g;
  out[3] = 255;
}

ImageComparison differentSizes(const Image& expected, const Image& actual) {
  ImageComparison c;
  c.sameSize = false;
  c.pixels = int64_t(expected.width) * expected.height;
  c.changedPixels = std::max<int64_t>(c.pixels, int64_t(actual.width) * actual.height);
  c.changedFraction = 1;
  c.maxChannelDelta = 255;
  c.meanChannelDelta = 255;
  c.diff = actual;
  for (size_t i = 0; i + 3 < c.diff.rgba.size(); i += 4) {
    c.diff.rgba[i] = 255, c.diff.rgba[i + 1] = 0, c.diff.rgba[i + 2] = 255,
    c.diff.rgba[i + 3] = 255;
  }
  return c;
}

}  // namespace

ImageComparison compareImages(const Image& expected, const Image& actual, int channelThreshold) {
  if (expected.width != actual.width || expected.height != actual.height ||
      expected.rgba.size() != actual.rgba.size())
    return differentSizes(expected, actual);
  ImageComparison c;
  c.pixels = int64_t(expected.width) * expected.height;
  c.diff.width = expected.width;
  c.diff.height = expected.height;
  c.diff.rgba.resize(expected.rgba.size());
  double sum = 0;
  for (size_t i = 0; i + 3 < expected.rgba.size(); i += 4) {
    int worst = 0;
    for (size_t k = 0; k < 3; ++k) {
      const int d = std::abs(int(expected.rgba[i + k]) - int(actual.rgba[i + k]));
      worst = std::max(worst, d);
      sum += d;
    }
    c.maxChannelDelta = std::max(c.maxChannelDelta, worst);
    uint8_t* out = c.diff.rgba.data() + i;
    if (worst > channelThreshold) {
      ++c.changedPixels;
      out[0] = 255, out[1] = 0, out[2] = 255, out[3] = 255;
    } else {
      fadedGrey(expected.rgba.data() + i, out);
    }
  }
  c.changedFraction = c.pixels > 0 ? double(c.changedPixels) / double(c.pixels) : 0;
  c.meanChannelDelta = c.pixels > 0 ? sum / (3.0 * double(c.pixels)) : 0;
  return c;
}

}  // namespace ta::io
