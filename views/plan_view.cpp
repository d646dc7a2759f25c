#include "views/plan_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

// The sweep's series: cells of one (trial scale, sensors), in increasing participants.
struct Series {
  std::string label;
  std::vector<const PlanCellResult*> cells;
};

std::vector<Series> seriesOf(const std::vector<PlanCellResult>& cells) {
  std::map<std::pair<double, int>, Series> by;
  for (const PlanCellResult& c : cells) {
    Series& s = by[{c.cell.trialScale, c.cell.sensors}];
    char label[64];
    std::snprintf(label, sizeof label, "trials x%.2g, %d sensors", c.cell.trialScale,
                  c.cell.sensors);
    s.label = label;
    s.cells.push_back(&c);
  }
  std::vector<Series> out;
  for (auto& [key, s] : by) {
    std::sort(s.cells.begin(), s.cells.end(), [](const PlanCellResult* a, const PlanCellResult* b) {
      return a->cell.participants < b->cell.participants;
    });
    out.push_back(std::move(s));
  }
  return out;
}

ImU32 seriesColour(size_t k) {
  return palette::losses[k % 5];
}

// One panel: `value(cell)` against participants, with an optional band [lower, upper].
template <typename Value, typename Band>
void panel(ImDrawList* dl, ImVec2 min, ImVec2 max, const std::vector<Series>& series, const Axis& x,
           Axis y, const char* title, float scale, Value value, Band band, bool withBand) {
  Chart chart(dl, min, max, x, std::move(y), scale, title);
  chart.drawAxes();
  for (size_t k = 0; k < series.size(); ++k) {
    std::vector<double> xs, ys;
    for (const PlanCellResult* c : series[k].cells) {
      xs.push_back(c->cell.participants);
      ys.push_back(value(*c));
    }
    if (withBand) {
      const ImU32 fill = (seriesColour(k) & 0x00FFFFFFu) | 0x38000000u;
      for (size_t i = 0; i + 1 < xs.size(); ++i) {
        const auto [lo0, hi0] = band(*series[k].cells[i]);
        const auto [lo1, hi1] = band(*series[k].cells[i + 1]);
        dl->AddQuadFilled(chart.toScreen(xs[i], lo0), chart.toScreen(xs[i], hi0),
                          chart.toScreen(xs[i + 1], hi1), chart.toScreen(xs[i + 1], lo1), fill);
      }
      for (size_t i = 0; i < xs.size(); ++i) {  // whiskers: a single cell shows its interval too
        const auto [lo, hi] = band(*series[k].cells[i]);
        dl->AddLine(chart.toScreen(xs[i], lo), chart.toScreen(xs[i], hi), seriesColour(k),
                    1.5f * scale);
      }
    }
    chart.polyline(xs, ys, seriesColour(k), 2.2f * scale, true);
  }
}

}  // namespace

void drawPlanChart(const PlanOptions& options, const std::vector<PlanCellResult>& cells,
                   float scale) {
  const std::vector<Series> series = seriesOf(cells);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 o = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  if (series.empty() || avail.x < 50 || avail.y < 50) {
    ImGui::TextUnformatted("No plan cells to show.");
    return;
  }
  int lo = cells.front().cell.participants, hi = lo;
  double accLo = 1, accHi = 0, widthHi = 0;
  for (const PlanCellResult& c : cells) {
    lo = std::min(lo, c.cell.participants), hi = std::max(hi, c.cell.participants);
    if (std::isfinite(c.accuracy.lower)) accLo = std::min(accLo, c.accuracy.lower);
    if (std::isfinite(c.accuracy.upper)) accHi = std::max(accHi, c.accuracy.upper);
    if (std::isfinite(c.accuracy.width())) widthHi = std::max(widthHi, c.accuracy.width());
  }
  const double pad = std::max(1, (hi - lo) / 20);
  const Axis x{double(lo - pad), double(hi + pad), "participants"};
  const float gap = 14 * scale, legendH = 26 * scale;
  const float w = (avail.x - 2 * gap) / 3, h = avail.y - legendH - 4;
  auto at = [&](int k) { return ImVec2(o.x + float(k) * (w + gap), o.y); };
  auto end = [&](int k) { return ImVec2(o.x + float(k) * (w + gap) + w, o.y + h); };
  panel(
      dl, at(0), end(0), series, x,
      Axis{std::floor(100 * accLo - 2), std::ceil(100 * accHi + 2), "affect accuracy", "%"},
      "Pooled accuracy and its 95% interval", scale,
      [](const PlanCellResult& c) { return 100 * c.accuracy.estimate; },
      [](const PlanCellResult& c) {
        return std::pair{100 * c.accuracy.lower, 100 * c.accuracy.upper};
      },
      true);
  panel(
      dl, at(1), end(1), series, x, Axis{0, std::ceil(100 * widthHi + 1), "width", " pts"},
      "Width of the 95% interval", scale,
      [](const PlanCellResult& c) { return 100 * c.accuracy.width(); },
      [](const PlanCellResult&) {
        return std::pair{0.0, 0.0};
      },
      false);
  char title[96];
  std::snprintf(title, sizeof title, "Power: fused beats direct by %.1f pts (alpha %.2g)",
                100 * options.difference, options.alpha);
  panel(
      dl, at(2), end(2), series, x, Axis{0, 100, "power", "%"}, title, scale,
      [](const PlanCellResult& c) { return 100 * c.power; },
      [](const PlanCellResult&) {
        return std::pair{0.0, 0.0};
      },
      false);
  std::vector<LegendItem> items;
  for (size_t k = 0; k < series.size(); ++k)
    items.push_back({series[k].label, seriesColour(k), true});
  ImGui::PushFont(fonts().small);
  drawLegend(dl, ImVec2(o.x + 6 * scale, o.y + h + 6 * scale), items, scale, avail.x);
  ImGui::PopFont();
  ImGui::Dummy(avail);
}

}  // namespace ta::views
