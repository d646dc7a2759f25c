#include "views/significance_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

bool isAccuracy(const NamedInterval& n) {
  return n.key.rfind("loss_", 0) != 0;
}

// One row: name, estimate [lower, upper], and the interval drawn on a 0..1 scale.
void intervalRow(const NamedInterval& n, float barWidth, float scale) {
  const Interval& i = n.interval;
  const bool percent = isAccuracy(n);
  char text[96];
  if (percent)
    std::snprintf(text, sizeof text, "%.1f%% [%.1f, %.1f]", 100 * i.estimate, 100 * i.lower,
                  100 * i.upper);
  else
    std::snprintf(text, sizeof text, "%.3f [%.3f, %.3f]", i.estimate, i.lower, i.upper);
  ImGui::TableNextRow();
  ImGui::TableSetColumnIndex(0);
  ImGui::TextUnformatted(n.name.c_str());
  ImGui::TableSetColumnIndex(1);
  ImGui::TextUnformatted(text);
  ImGui::TableSetColumnIndex(2);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 o = ImGui::GetCursorScreenPos();
  const float h = ImGui::GetTextLineHeight();
  const auto x = [&](double v) { return o.x + float(std::clamp(v, 0.0, 1.0)) * barWidth; };
  dl->AddLine(ImVec2(o.x, o.y + h / 2), ImVec2(o.x + barWidth, o.y + h / 2), palette::grid,
              1 * scale);
  if (std::isfinite(i.lower) && std::isfinite(i.upper))
    dl->AddRectFilled(ImVec2(x(i.lower), o.y + 3 * scale), ImVec2(x(i.upper), o.y + h - 3 * scale),
                      percent ? palette::recogniser : palette::oracle);
  dl->AddLine(ImVec2(x(i.estimate), o.y), ImVec2(x(i.estimate), o.y + h), palette::text, 2 * scale);
  ImGui::Dummy(ImVec2(barWidth, h));
}

void intervalsTable(const Significance& s, float scale) {
  const float barWidth = std::max(80.0f, ImGui::GetContentRegionAvail().x * 0.35f);
  if (!ImGui::BeginTable("intervals", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit))
    return;
  ImGui::TableSetupColumn("number");
  ImGui::TableSetupColumn("estimate [95% interval]");
  ImGui::TableSetupColumn("on 0..1", ImGuiTableColumnFlags_WidthFixed, barWidth);
  ImGui::TableHeadersRow();
  for (const NamedInterval& n : s.intervals)
    intervalRow(n, barWidth, scale);
  ImGui::EndTable();
}

void comparisonsTable(const Significance& s) {
  if (s.comparisons.empty()) return;
  if (!ImGui::BeginTable("paired", 5, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit))
    return;
  for (const char* h : {"paired over participants", "mean a - b", "95% interval", "d_z", "p"})
    ImGui::TableSetupColumn(h);
  ImGui::TableHeadersRow();
  for (const PairedComparison& c : s.comparisons) {
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::TextUnformatted(c.name.c_str());
    ImGui::TableSetColumnIndex(1);
    ImGui::Text("%+.1f pts", 100 * c.meanDifference);
    ImGui::TableSetColumnIndex(2);
    ImGui::Text("[%+.1f, %+.1f]", 100 * c.difference.lower, 100 * c.difference.upper);
    ImGui::TableSetColumnIndex(3);
    if (std::isfinite(c.effectSize))
      ImGui::Text("%.2f", c.effectSize);
    else
      ImGui::TextUnformatted("-");
    ImGui::TableSetColumnIndex(4);
    ImGui::Text(c.pValue < 0.001 ? "%.1e" : "%.3f", c.pValue);
  }
  ImGui::EndTable();
}

// The null accuracies as a histogram, the observed accuracy as a red line.
void nullHistogram(const PermutationTest& t, float width, float height, float scale) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 o = ImGui::GetCursorScreenPos();
  const auto [lo, hi] = std::minmax_element(t.null.begin(), t.null.end());
  const double xmin = std::min(*lo, t.observed) - 0.02, xmax = std::max(*hi, t.observed) + 0.02;
  constexpr int kBins = 30;
  std::vector<int> counts(kBins, 0);
  for (double v : t.null)
    ++counts[size_t(std::clamp(int((v - xmin) / (xmax - xmin) * kBins), 0, kBins - 1))];
  const int top = std::max(1, *std::max_element(counts.begin(), counts.end()));
  char title[128];
  std::snprintf(title, sizeof title, "%s: null of %zu permutations, p = %.3g", t.recogniser.c_str(),
                t.null.size(), t.pValue);
  Chart chart(dl, o, ImVec2(o.x + width, o.y + height),
              Axis{100 * xmin, 100 * xmax, "accuracy", "%"}, Axis{0, double(top), "permutations"},
              scale, title);
  chart.drawAxes();
  const double step = (xmax - xmin) / kBins;
  for (int b = 0; b < kBins; ++b)
    if (counts[size_t(b)] > 0)
      dl->AddRectFilled(chart.toScreen(100 * (xmin + b * step), counts[size_t(b)]),
                        chart.toScreen(100 * (xmin + (b + 1) * step), 0), palette::direct);
  const float x = float(chart.xToScreen(100 * t.observed));
  dl->AddLine(ImVec2(x, chart.plotMin().y), ImVec2(x, chart.plotMax().y), palette::accent,
              2 * scale);
  ImGui::Dummy(ImVec2(width, height));
}

}  // namespace

void SignificanceView::draw(const ViewContext& ctx) {
  const Analysis* a = ctx.analysis.get();
  if (!a) {
    drawNoAnalysis("Uncertainty", ctx.training,
                   "Training... the intervals appear when it finishes.");
    return;
  }
  const Significance& s = a->significance;
  if (s.intervals.empty()) {
    drawMessage("No intervals", "The analysis ran without bootstrap resamples (--bootstrap 0).");
    return;
  }
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextWrapped(
      "95%% intervals: percentile bootstrap over the %d participants (%d resamples); the bar "
      "spans the interval, the line marks the estimate.",
      s.participants, s.options.bootstrap.resamples);
  ImGui::PopStyleColor();
  intervalsTable(s, ctx.scale);
  ImGui::Spacing();
  comparisonsTable(s);
  if (s.permutationTests.empty()) return;
  ImGui::Spacing();
  const float spacing = ImGui::GetStyle().ItemSpacing.x;
  const float n = float(s.permutationTests.size());
  const float w = (ImGui::GetContentRegionAvail().x - spacing * (n - 1)) / n;
  const float h = std::max(96 * ctx.scale, ImGui::GetContentRegionAvail().y - 4);
  for (size_t k = 0; k < s.permutationTests.size(); ++k) {
    if (k > 0) ImGui::SameLine();
    nullHistogram(s.permutationTests[k], w, h, ctx.scale);
  }
}

}  // namespace ta::views
