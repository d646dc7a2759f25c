#include "views/demo_view.hpp"

#include <imgui.h>

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {

void DemoView::draw(const DemoFrame& frame, float scale) {
  ImGui::PushFont(fonts().title);
  ImGui::TextUnformatted(frame.caption.c_str());
  ImGui::PopFont();
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextUnformatted(frame.detail.c_str());
  if (!frame.hint.empty()) {
    const float w = ImGui::CalcTextSize(frame.hint.c_str()).x;
    ImGui::SameLine(ImGui::GetWindowContentRegionMax().x - w);
    ImGui::TextUnformatted(frame.hint.c_str());
  }
  ImGui::PopStyleColor();
  ImGui::Separator();
  live_.draw(frame.live.get(), nullptr, scale);
}

}  // namespace ta::views
