#pragma once
// The incoming frame on a sensor layout (the Live and Record views): one disc per channel on the
// body seen from above (cells for grids), viridis by reading; the colour scale follows the frame
// (0 .. max(frame peak, 10% of full scale), shown on a colour bar) so a light touch is visible.
#include <imgui.h>

#include <vector>

#include "core/study.hpp"

namespace ta::views {

void drawFrameMap(ImDrawList* dl, ImVec2 p0, ImVec2 p1, const SensorLayout& layout,
                  const std::vector<float>& pressure, float scale);

}  // namespace ta::views
