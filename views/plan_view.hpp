#pragma once
// The study plan's chart (docs/planner.md): against the number of participants, the accuracy
// with its 95% interval (a band), the interval's width, and the power to detect the planned
// difference; one line per (trial scale, sensors) series of the sweep.
#include <imgui.h>

#include <vector>

#include "core/planner/study_plan.hpp"

namespace ta::views {

// Draws into the current window's remaining content region.
void drawPlanChart(const PlanOptions& options, const std::vector<PlanCellResult>& cells,
                   float scale);

}  // namespace ta::views
