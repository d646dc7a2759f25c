#include "views/ablation_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

void drawResults(const std::vector<AblationResult>& results) {
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersOuter |
                                ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingStretchProp;
  if (!ImGui::BeginTable("ablations", 5, flags, ImVec2(0, ImGui::GetContentRegionAvail().y)))
    return;
  ImGui::TableSetupScrollFreeze(0, 1);
  for (const char* h : {"left out", "full", "without", "change", "95% interval"})
    ImGui::TableSetupColumn(h);
  ImGui::TableHeadersRow();
  for (auto it = results.rbegin(); it != results.rend(); ++it) {
    const AblationResult& r = *it;
    const PairedComparison& c = r.change;
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::Text("%s%s", r.title.c_str(), r.target == AblationTarget::Gestures ? " (gestures)" : "");
    ImGui::TableNextColumn();
    ImGui::Text("%.1f%%", 100 * r.fullAccuracy);
    ImGui::TableNextColumn();
    ImGui::Text("%.1f%%", 100 * r.ablatedAccuracy);
    ImGui::TableNextColumn();
    // Red when the interval lies below zero: the group carries information the others lack.
    const bool costs = c.difference.upper < 0;
    if (costs) ImGui::PushStyleColor(ImGuiCol_Text, palette::accent);
    ImGui::Text("%+.1f pts", 100 * c.meanDifference);
    if (costs) ImGui::PopStyleColor();
    ImGui::TableNextColumn();
    ImGui::Text("[%+.1f, %+.1f]", 100 * c.difference.lower, 100 * c.difference.upper);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%d of %d participants worse, %d better; p = %.3g (paired, sign flips)",
                        c.negative, c.participants, c.positive, c.pValue);
  }
  ImGui::EndTable();
}

}  // namespace

void AblationPanel::draw(const ViewContext& ctx, const Analysis& a, bool gestures) {
  const std::vector<FeatureGroupMask> groups = ablationGroups(a.explanation.features);
  if (groups.empty()) {
    ImGui::TextDisabled("no feature groups");
    return;
  }
  group_ = std::clamp(group_, 0, int(groups.size()) - 1);
  const FeatureGroupMask& g = groups[size_t(group_)];
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.45f);
  if (ImGui::BeginCombo("##ablation_group", g.title.c_str())) {
    for (int i = 0; i < int(groups.size()); ++i) {
      const std::string label =
          groups[size_t(i)].title + " (" + std::to_string(groups[size_t(i)].dropped) + ")";
      if (ImGui::Selectable(label.c_str(), i == group_)) group_ = i;
    }
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  const AblationStatus& st = ctx.ablation;
  const std::string why =
      ablationUnavailable(a, g.drop, gestures ? AblationTarget::Gestures : AblationTarget::Affect);
  if (!why.empty()) ImGui::BeginDisabled();
  if (ImGui::Button("Retrain without") && ctx.commands)
    ctx.commands->push(AblateCommand{g.key, gestures});
  if (!why.empty()) {
    ImGui::EndDisabled();
    ImGui::TextDisabled("%s", why.c_str());
  }
  if (st.running) {
    ImGui::SameLine();
    if (ImGui::SmallButton("Cancel##ablation") && ctx.commands)
      ctx.commands->push(CancelAblationCommand{});
    const std::string label = "without " + st.runningTitle;
    ImGui::ProgressBar(float(st.fraction), ImVec2(-1, 0), label.c_str());
  } else if (!st.message.empty()) {
    ImGui::TextDisabled("%s", st.message.c_str());
  }
  if (st.of.get() == &a && !st.results.empty())
    drawResults(st.results);
  else if (!st.running)
    ImGui::TextWrapped(
        "Retrain the %s recogniser without a group of features, on the same folds, and compare "
        "each participant's accuracy with the full model's.",
        gestures ? "gesture" : "emotion");
}

}  // namespace ta::views
