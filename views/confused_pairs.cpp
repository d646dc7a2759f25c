#include "views/confused_pairs.hpp"

#include <imgui.h>

#include <cstdio>

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {

std::vector<int> trialsOfPair(const Analysis& a, const ConfusedPair& pair) {
  std::vector<int> trials;
  for (int k : pair.samples)
    if (k >= 0 && k < int(a.sampleTrial.size())) trials.push_back(a.sampleTrial[size_t(k)]);
  return trials;
}

void drawConfusedPairs(const ViewContext& ctx, const Analysis& a, const RecogniserMetrics& r) {
  if (r.confusedPairs.empty()) {
    ImGui::TextDisabled("no confusions: every tested trial was recognised");
    return;
  }
  if (!beginStretchTable("confused_pairs",
                         {{"pair", 2.0f}, {"a as b", 1.0f}, {"b as a", 1.0f}, {"of errors", 1.2f}},
                         ImGui::GetContentRegionAvail().y))
    return;
  for (const ConfusedPair& p : r.confusedPairs) {
    if (p.a < 0 || p.b < 0 || p.a >= int(r.classes.size()) || p.b >= int(r.classes.size()))
      continue;
    const std::string name = r.classes[size_t(p.a)] + " <-> " + r.classes[size_t(p.b)];
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    const bool clicked =
        ImGui::Selectable(name.c_str(), false, ImGuiSelectableFlags_SpanAllColumns);
    if (ImGui::IsItemHovered() && !ctx.screenshot)
      ImGui::SetTooltip(
          "%s: %.0f trials of %s decided %s, %.0f of %s decided %s\nclick: show "
          "these trials in the FSR map",
          r.title.c_str(), p.aAsB, r.classes[size_t(p.a)].c_str(), r.classes[size_t(p.b)].c_str(),
          p.bAsA, r.classes[size_t(p.b)].c_str(), r.classes[size_t(p.a)].c_str());
    if (clicked && ctx.commands)
      ctx.commands->push(ShowTrialsCommand{name + " (" + r.title + ")", trialsOfPair(a, p)});
    ImGui::TableNextColumn();
    ImGui::Text("%.0f", p.aAsB);
    ImGui::TableNextColumn();
    ImGui::Text("%.0f", p.bAsA);
    ImGui::TableNextColumn();
    char share[32];
    std::snprintf(share, sizeof share, "%.1f%%", 100 * p.shareOfErrors);
    ImGui::TextUnformatted(share);
    noteMessage(name + " " + share);
  }
  ImGui::EndTable();
}

}  // namespace ta::views
