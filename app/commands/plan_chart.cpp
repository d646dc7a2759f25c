#include "app/commands/plan_chart.hpp"

#include "app/platform/platform.hpp"
#include "io/png.hpp"
#include "views/plan_view.hpp"
#include "views/style.hpp"

namespace ta::app {

void renderPlanChart(const io::PlanFile& plan, const std::string& pngPath, int width, int height) {
  PlatformOptions po;
  po.width = width;
  po.height = height;
  po.scale = 1;
  po.fixedDeltaTime = 1.0f / 60.0f;
  auto platform = createHeadlessPlatform(po);
  views::applyStyle(platform->scale());
  // Two frames, the second rasterised: the first one's window sizes are not settled yet.
  for (int f = 0; f < 2; ++f) {
    platform->beginFrame(0);
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(float(width), float(height)));
    ImGui::Begin(
        "plan", nullptr,
        ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
    views::drawPlanChart(plan.options, plan.cells, platform->scale());
    ImGui::End();
    if (f == 0)
      platform->discardFrame();
    else
      platform->endFrame();
  }
  io::writePng(pngPath, platform->capture());
}

}  // namespace ta::app
