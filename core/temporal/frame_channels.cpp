#include "core/temporal/frame_channels.hpp"

#include <algorithm>
#include <cmath>

#include "core/features/grid_features.hpp"  // kContactThreshold: the grid features' touch

namespace ta {
namespace {

enum Channel { Sum, Area, Max, Cx, Cy, Flux, Spread, DSum, DCx, DCy, Q00, Q01, Q10, Q11, Count };

struct Grid {
  int rows = 1, cols = 1;
};

Grid gridOf(const SensorLayout& layout) {
  if (layout.isGrid()) return {layout.gridRows, layout.gridCols};
  return {1, std::max(1, layout.channelCount())};
}

// The frame's own statistics (everything but the differences and the flux).
void frameStatistics(const float* p, int taxels, const Grid& g, float* out) {
  double sum = 0, sx = 0, sy = 0, area = 0, peak = 0, quad[4] = {0, 0, 0, 0};
  for (int c = 0; c < taxels; ++c) {
    const double v = std::max(0.0f, p[c]);
    const int row = c / g.cols, col = c % g.cols;
    sum += v;
    sx += v * col;
    sy += v * row;
    area += p[c] > kContactThreshold;
    peak = std::max(peak, v);
    quad[(2 * row >= g.rows ? 2 : 0) + (2 * col >= g.cols ? 1 : 0)] += v;
  }
  out[Sum] = float(sum);
  out[Area] = float(area);
  out[Max] = float(peak);
  for (int q = 0; q < 4; ++q)
    out[Q00 + q] = float(quad[q]);
  if (sum <= 0) {
    out[Spread] = 0;
    return;  // the centroid is held by the caller
  }
  const double cx = sx / sum, cy = sy / sum;
  double radius = 0;
  for (int c = 0; c < taxels; ++c) {
    const double v = std::max(0.0f, p[c]);
    const double dx = c % g.cols - cx, dy = c / g.cols - cy;
    radius += v * std::sqrt(dx * dx + dy * dy);
  }
  out[Cx] = float(cx);
  out[Cy] = float(cy);
  out[Spread] = float(radius / sum);
}

}  // namespace

const std::vector<std::string>& frameChannelNames() {
  static const std::vector<std::string> names = {"sum",  "area",   "max",   "cx",   "cy",
                                                 "flux", "spread", "d_sum", "d_cx", "d_cy",
                                                 "q00",  "q01",    "q10",   "q11"};
  return names;
}

ChannelSeries frameChannels(const Trial& t, const SensorLayout& layout) {
  const Grid g = gridOf(layout);
  const int taxels = int(t.pressure.cols());
  const Eigen::Index frames = t.pressure.rows();
  ChannelSeries out = ChannelSeries::Zero(Count, frames);
  std::vector<float> column(Count, 0.0f);
  // Until the first touch the centroid sits at the middle of the grid.
  float cx = 0.5f * float(g.cols - 1), cy = 0.5f * float(g.rows - 1);
  for (Eigen::Index f = 0; f < frames; ++f) {
    const float* p = t.pressure.row(f).data();
    column[Cx] = cx;
    column[Cy] = cy;
    frameStatistics(p, taxels, g, column.data());
    cx = column[Cx];
    cy = column[Cy];
    double flux = 0;
    if (f > 0) {
      const float* prev = t.pressure.row(f - 1).data();
      for (int c = 0; c < taxels; ++c)
        flux += std::abs(p[c] - prev[c]);
    }
    column[Flux] = float(flux);
    for (int k = 0; k < Count; ++k)
      out(k, f) = column[size_t(k)];
    if (f > 0) {
      out(DSum, f) = out(Sum, f) - out(Sum, f - 1);
      out(DCx, f) = out(Cx, f) - out(Cx, f - 1);
      out(DCy, f) = out(Cy, f) - out(Cy, f - 1);
    } else {
      out(DSum, f) = out(DCx, f) = out(DCy, f) = 0;
    }
  }
  return out;
}

}  // namespace ta
