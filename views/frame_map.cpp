#include "views/frame_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {

// The incoming frame on the sensor layout: one disc per channel, viridis by reading. The colour
// scale follows the frame (0 .. max(frame peak, 10% of full scale), shown on a colour bar) so a
// light touch is visible; a body outline for free layouts, cells for grids.
void drawFrameMap(ImDrawList* dl, ImVec2 p0, ImVec2 p1, const SensorLayout& layout,
                  const std::vector<float>& pressure, float scale) {
  const int n = layout.channelCount();
  dl->AddRectFilled(p0, p1, palette::panel);
  dl->AddRect(p0, p1, palette::grid);
  if (n == 0) return;
  float minX = 1e9f, maxX = -1e9f, minY = 1e9f, maxY = -1e9f;
  for (const PressureChannel& c : layout.pressure) {
    minX = std::min(minX, c.position.x()), maxX = std::max(maxX, c.position.x());
    minY = std::min(minY, c.position.y()), maxY = std::max(maxY, c.position.y());
  }
  const bool degenerate = !(maxX - minX > 1e-6f) || !(maxY - minY > 1e-6f);
  const bool cells = degenerate || layout.isGrid();
  const int cols = layout.isGrid() ? layout.gridCols : int(std::ceil(std::sqrt(double(n))));
  const int rows = (n + cols - 1) / cols;
  const float bar = 46 * scale;  // colour bar and its labels on the right
  const float pad = 12 * scale;
  const float areaW = p1.x - p0.x - 2 * pad - bar, areaH = p1.y - p0.y - 2 * pad;
  // The layout's top view as the FSR map draws it (x right, y up), aspect ratio kept; free
  // layouts leave room for the body outline around the sensors.
  const float spanX = cells ? float(cols) : (maxX - minX),
              spanY = cells ? float(rows) : (maxY - minY);
  const float room = cells ? 0.0f : 0.1f * std::min(areaW, areaH);
  const float k = std::min((areaW - 2 * room) / spanX, (areaH - 2 * room) / spanY);
  const float w = spanX * k, h = spanY * k;
  const ImVec2 o(p0.x + pad + (areaW - w) / 2, p0.y + pad + (areaH - h) / 2);
  std::vector<ImVec2> at(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    if (cells) {
      at[size_t(i)] = ImVec2(o.x + (float(i % cols) + 0.5f) * w / float(cols),
                             o.y + (float(i / cols) + 0.5f) * h / float(rows));
    } else {
      const Eigen::Vector3f& q = layout.pressure[size_t(i)].position;
      at[size_t(i)] = ImVec2(o.x + (q.x() - minX) * k, o.y + (maxY - q.y()) * k);
    }
  }
  // Disc radius from the median distance to the nearest sensor, so discs do not overlap.
  std::vector<float> nearest(size_t(n), 1e9f);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j)
        nearest[size_t(i)] = std::min(
            nearest[size_t(i)],
            std::hypot(at[size_t(i)].x - at[size_t(j)].x, at[size_t(i)].y - at[size_t(j)].y));
  std::nth_element(nearest.begin(), nearest.begin() + n / 2, nearest.end());
  float r = std::clamp(n > 1 ? nearest[size_t(n / 2)] * 0.42f : w / 4, 2.5f, 16.0f * scale);
  if (cells) r = std::min(r, 0.45f * std::min(w / float(cols), h / float(rows)));
  if (!cells) {  // an ellipse around the sensors: the body seen from above
    const ImVec2 c(o.x + w / 2, o.y + h / 2);
    const float rx = std::min(w / 2 * 1.08f + r, w / 2 + room),
                ry = std::min(h / 2 * 1.08f + r, h / 2 + room);
    std::vector<ImVec2> outline;
    for (int t = 0; t < 72; ++t) {
      const double th = 2 * M_PI * t / 72;
      outline.push_back(ImVec2(c.x + float(std::cos(th)) * rx, c.y + float(std::sin(th)) * ry));
    }
    dl->AddConvexPolyFilled(outline.data(), int(outline.size()), IM_COL32(236, 232, 224, 255));
    dl->AddPolyline(outline.data(), int(outline.size()), palette::axis, ImDrawFlags_Closed,
                    1.5f * scale);
  }
  float peak = 0;
  for (float v : pressure)
    peak = std::max(peak, v);
  const float full = layout.pressureFullScale > 0 ? layout.pressureFullScale : 1.0f;
  peak = std::max(peak, 0.1f * full);
  for (int i = 0; i < n; ++i) {
    const float value = i < int(pressure.size()) ? pressure[size_t(i)] : 0.0f;
    const float t = std::clamp(value / peak, 0.0f, 1.0f);
    dl->AddCircleFilled(at[size_t(i)], r, colourViridis(t));
    dl->AddCircle(at[size_t(i)], r, IM_COL32(60, 60, 70, 160), 0, 1.0f);
  }
  char hi[32];
  std::snprintf(hi, sizeof hi, "%.0f", peak);
  const float barX = p1.x - bar + 6 * scale;
  drawColourBar(dl, ImVec2(barX, p0.y + pad), ImVec2(barX + 10 * scale, p1.y - pad), colourViridis,
                "0", hi, nullptr);
}

}  // namespace ta::views
