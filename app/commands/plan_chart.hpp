#pragma once
// The plan's chart rendered headless (EGL) to a PNG, written atomically.
#include <string>

#include "io/plan_json.hpp"

namespace ta::app {

void renderPlanChart(const io::PlanFile& plan, const std::string& pngPath, int width = 1500,
                     int height = 480);

}  // namespace ta::app
