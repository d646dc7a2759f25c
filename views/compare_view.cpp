#include "views/compare_view.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

std::string percentCell(const Interval& v) {
  if (!std::isfinite(v.estimate)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.1f [%.1f, %.1f]", 100 * v.estimate, 100 * v.lower, 100 * v.upper);
  return b;
}

std::string lossCell(const Interval& v) {
  if (!std::isfinite(v.estimate)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.3f [%.3f, %.3f]", v.estimate, v.lower, v.upper);
  return b;
}

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, s < 0.01 ? "%.4f" : s < 10 ? "%.2f" : "%.0f", s);
  return b;
}

// The accuracy axis shared by every row: 0 to a little above the best upper bound.
double axisTop(const Comparison& c) {
  double top = 0.1;
  for (const LearnerComparison& l : c.learners)
    for (const Interval* i : {&l.accuracy, &l.macroF1})
      if (std::isfinite(i->upper)) top = std::max(top, i->upper);
  return std::min(1.0, std::ceil(top * 10.0 + 0.5) / 10.0);
}

// One interval as a bar with whiskers on [0, top] in a cell `width` wide.
void intervalBar(const Interval& v, double top, float width, ImU32 colour, float scale) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 o = ImGui::GetCursorScreenPos();
  const float h = ImGui::GetTextLineHeight();
  const auto x = [&](double a) { return o.x + float(std::clamp(a / top, 0.0, 1.0)) * width; };
  dl->AddLine(ImVec2(o.x, o.y + h / 2), ImVec2(o.x + width, o.y + h / 2), palette::grid, scale);
  if (std::isfinite(v.estimate)) {
    dl->AddRectFilled(ImVec2(o.x, o.y + 4 * scale), ImVec2(x(v.estimate), o.y + h - 4 * scale),
                      colour);
    if (std::isfinite(v.lower) && std::isfinite(v.upper)) {
      dl->AddLine(ImVec2(x(v.lower), o.y + h / 2), ImVec2(x(v.upper), o.y + h / 2), palette::text,
                  1.5f * scale);
      for (double e : {v.lower, v.upper})
        dl->AddLine(ImVec2(x(e), o.y + 2 * scale), ImVec2(x(e), o.y + h - 2 * scale), palette::text,
                    1.5f * scale);
    }
  }
  ImGui::Dummy(ImVec2(width, h));
}

// The axis under the bars' column: ticks at nice steps of 0..top, in percent.
void axisRow(double top, float width, float scale) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 o = ImGui::GetCursorScreenPos();
  const std::vector<double> ticks = niceTicks(0, 100 * top, 5);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 10;
  for (double t : ticks) {
    const float x = o.x + float(t / (100 * top)) * width;
    dl->AddLine(ImVec2(x, o.y), ImVec2(x, o.y + 4 * scale), palette::axis, scale);
    const std::string s = formatTick(t, step) + "%";
    drawTextCentred(dl, ImVec2(x, o.y + 4 * scale + ImGui::GetTextLineHeight() / 2), palette::muted,
                    s.c_str());
  }
  ImGui::Dummy(ImVec2(width, ImGui::GetTextLineHeight() + 6 * scale));
}

void accuracyTable(const CompareSnapshot& s, float scale) {
  const Comparison& c = s.comparison;
  const double top = axisTop(c);
  const float barWidth = std::max(120.0f * scale, ImGui::GetContentRegionAvail().x * 0.18f);
  constexpr ImGuiTableFlags flags =
      ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_BordersInnerV;
  if (!ImGui::BeginTable("compare", 8, flags)) return;
  ImGui::TableSetupColumn("learner");
  ImGui::TableSetupColumn("accuracy % [95%]");
  ImGui::TableSetupColumn("accuracy, macro-F1", ImGuiTableColumnFlags_WidthFixed, barWidth);
  ImGui::TableSetupColumn("macro-F1 % [95%]");
  ImGui::TableSetupColumn("vs forest (p)");
  ImGui::TableSetupColumn("CV s");
  ImGui::TableSetupColumn("fit s");
  ImGui::TableSetupColumn("predict s");
  ImGui::TableHeadersRow();
  for (size_t k = 0; k < c.learners.size(); ++k) {
    const LearnerComparison& l = c.learners[k];
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::TextUnformatted(l.description.c_str());
    ImGui::TableSetColumnIndex(1);
    ImGui::TextUnformatted(percentCell(l.accuracy).c_str());
    ImGui::TableSetColumnIndex(2);
    intervalBar(l.accuracy, top, barWidth, k == 0 ? palette::recogniser : palette::oracle, scale);
    intervalBar(l.macroF1, top, barWidth, palette::direct, scale);
    ImGui::TableSetColumnIndex(3);
    ImGui::TextUnformatted(percentCell(l.macroF1).c_str());
    ImGui::TableSetColumnIndex(4);
    if (k == 0) {
      ImGui::TextDisabled("reference");
    } else {
      char vs[64];
      std::snprintf(vs, sizeof vs, "%+.1f pts (p %s%.3f)", 100 * l.meanDifference,
                    l.pValue < 0.001 ? "< " : "", std::max(l.pValue, 0.001));
      ImGui::PushStyleColor(ImGuiCol_Text, l.pValue < 0.05
                                               ? toVec4(palette::accent)
                                               : ImGui::GetStyle().Colors[ImGuiCol_Text]);
      ImGui::TextUnformatted(vs);
      ImGui::PopStyleColor();
    }
    ImGui::TableSetColumnIndex(5);
    ImGui::TextUnformatted(seconds(l.cv.seconds).c_str());
    ImGui::TableSetColumnIndex(6);
    ImGui::TextUnformatted(seconds(l.trainSeconds).c_str());
    ImGui::TableSetColumnIndex(7);
    ImGui::TextUnformatted(seconds(l.predictSeconds).c_str());
  }
  ImGui::TableNextRow();
  ImGui::TableSetColumnIndex(2);
  axisRow(top, barWidth, scale);
  ImGui::EndTable();
}

void lossTable(const Comparison& c) {
  if (c.lossKeys.empty()) return;
  ImGui::Spacing();
  ImGui::TextUnformatted("Expected loss, mean over emotions (lower is better), 95% intervals");
  const int columns = 1 + int(c.lossKeys.size());
  if (!ImGui::BeginTable("losses", columns, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit))
    return;
  ImGui::TableSetupColumn("learner");
  for (const std::string& k : c.lossKeys)
    ImGui::TableSetupColumn(k.c_str());
  ImGui::TableHeadersRow();
  for (const LearnerComparison& l : c.learners) {
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::TextUnformatted(learnerName(l.kind));
    for (size_t k = 0; k < l.expectedLoss.size(); ++k) {
      ImGui::TableSetColumnIndex(int(k) + 1);
      ImGui::TextUnformatted(lossCell(l.expectedLoss[k]).c_str());
    }
  }
  ImGui::EndTable();
}

}  // namespace

void drawComparison(const CompareSnapshot& s, float scale) {
  const Comparison& c = s.comparison;
  if (c.learners.empty()) return;
  ImGui::TextWrapped(
      "%s: %s, %s, %d samples, %d participants; %s. Intervals: 95%% bootstrap over participants; "
      "vs forest: mean per-participant accuracy difference, paired sign-flip test. %.0f s in all.",
      s.study.c_str(), s.label.c_str(), s.protocol.c_str(), s.samples, c.participants,
      s.tuned ? "hyper-parameters chosen by inner CV inside each training fold"
              : "the libraries' default hyper-parameters",
      s.seconds);
  ImGui::Spacing();
  accuracyTable(s, scale);
  lossTable(c);
}

}  // namespace ta::views
