#include "views/versus_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

std::string format(const char* pattern, double a, double b, double c) {
  char text[96];
  std::snprintf(text, sizeof text, pattern, a, b, c);
  return text;
}

std::string percentInterval(const Interval& i) {
  if (!std::isfinite(i.lower) || !std::isfinite(i.upper))
    return format("%.1f%%", 100 * i.estimate, 0, 0);
  return format("%.1f%% [%.1f, %.1f]", 100 * i.estimate, 100 * i.lower, 100 * i.upper);
}

std::string pointsInterval(const PairedComparison& c) {
  if (!std::isfinite(c.difference.lower) || !std::isfinite(c.difference.upper))
    return format("%+.1f pts", 100 * c.meanDifference, 0, 0);
  return format("%+.1f pts [%+.1f, %+.1f]", 100 * c.meanDifference, 100 * c.difference.lower,
                100 * c.difference.upper);
}

std::string pText(double p) {
  if (!std::isfinite(p)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, p < 0.001 ? "%.1e" : "%.3f", p);
  return text;
}

// A table of text cells, one row per entry of `rows`.
void textTable(const char* id, const std::vector<const char*>& headers,
               const std::vector<std::vector<std::string>>& rows) {
  if (!ImGui::BeginTable(id, int(headers.size()),
                         ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit))
    return;
  for (const char* h : headers)
    ImGui::TableSetupColumn(h);
  ImGui::TableHeadersRow();
  for (const std::vector<std::string>& row : rows) {
    ImGui::TableNextRow();
    for (size_t k = 0; k < row.size(); ++k) {
      ImGui::TableSetColumnIndex(int(k));
      ImGui::TextUnformatted(row[k].c_str());
    }
  }
  ImGui::EndTable();
}

void accuracyTable(const VersusSnapshot& s) {
  std::vector<std::vector<std::string>> rows;
  for (const NamedInterval* n : {&s.other, &s.base}) {
    rows.push_back({n->name, percentInterval(n->interval)});
    noteMessage(versusAccuracyText(*n));
  }
  textTable("versus_accuracy", {"pooled accuracy", "estimate [95% interval]"}, rows);
}

void comparisonTable(const VersusSnapshot& s) {
  std::vector<std::vector<std::string>> rows;
  for (const PairedComparison& c : s.comparisons) {
    rows.push_back({c.name, pointsInterval(c),
                    std::isfinite(c.effectSize) ? format("%.2f", c.effectSize, 0, 0) : "-",
                    pText(c.pValue),
                    std::to_string(c.positive) + " / " + std::to_string(c.negative) + " of " +
                        std::to_string(c.participants),
                    pText(c.signTestP)});
    noteMessage(versusComparisonText(c));
  }
  textTable("versus_paired",
            {"paired over participants", "mean a - b [95% interval]", "d_z", "p", "better / worse",
             "sign test p"},
            rows);
}

// Per participant (y, in study order) its difference a - b in points (x); the interval of the
// mean a shaded band, the mean a line, zero a dark line.
// Hovering a dot names its participant and both accuracies.
void pairedChart(const PairedComparison& c, const VersusPairs& pairs,
                 const std::vector<std::string>& names, ImVec2 size, float scale) {
  std::vector<double> ys, xs;
  for (size_t p = 0; p < pairs.a.size() && p < pairs.b.size(); ++p)
    if (std::isfinite(pairs.a[p]) && std::isfinite(pairs.b[p])) {
      ys.push_back(double(p + 1));
      xs.push_back(100 * (pairs.a[p] - pairs.b[p]));
    }
  double lo = 0, hi = 0;
  for (double x : xs)
    lo = std::min(lo, x), hi = std::max(hi, x);
  if (std::isfinite(c.difference.lower)) lo = std::min(lo, 100 * c.difference.lower);
  if (std::isfinite(c.difference.upper)) hi = std::max(hi, 100 * c.difference.upper);
  const double pad = std::max(1.0, 0.08 * (hi - lo));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 o = ImGui::GetCursorScreenPos();
  Chart chart(dl, o, ImVec2(o.x + size.x, o.y + size.y), Axis{lo - pad, hi + pad, "a - b", " pts"},
              Axis{0, double(pairs.a.size()) + 1, "participant"}, scale, c.name);
  chart.drawAxes();
  const float top = chart.plotMin().y, bottom = chart.plotMax().y;
  const auto x = [&](double v) { return float(chart.xToScreen(v)); };
  if (std::isfinite(c.difference.lower) && std::isfinite(c.difference.upper))
    dl->AddRectFilled(ImVec2(x(100 * c.difference.lower), top),
                      ImVec2(x(100 * c.difference.upper), bottom),
                      (palette::recogniser & 0x00FFFFFFu) | (70u << 24));
  dl->AddLine(ImVec2(x(0), top), ImVec2(x(0), bottom), palette::axis, 1.5f * scale);
  if (std::isfinite(c.meanDifference))
    dl->AddLine(ImVec2(x(100 * c.meanDifference), top), ImVec2(x(100 * c.meanDifference), bottom),
                palette::recogniser, 2 * scale);
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  int hovered = -1;
  for (size_t k = 0; k < xs.size(); ++k) {
    const ImU32 colour = xs[k] > 0   ? palette::recogniser
                         : xs[k] < 0 ? palette::accent
                                     : palette::direct;
    const ImVec2 at = chart.toScreen(xs[k], ys[k]);
    dl->AddCircleFilled(at, 3.2f * scale, colour);
    if (std::hypot(mouse.x - at.x, mouse.y - at.y) < 5 * scale) hovered = int(ys[k]) - 1;
  }
  ImGui::Dummy(size);
  if (hovered >= 0 && ImGui::IsItemHovered()) {
    const size_t p = size_t(hovered);
    ImGui::SetTooltip("%s: a %.1f%%, b %.1f%%, a - b %+.1f pts",
                      p < names.size() ? names[p].c_str() : "participant", 100 * pairs.a[p],
                      100 * pairs.b[p], 100 * (pairs.a[p] - pairs.b[p]));
  }
}

}  // namespace

std::string versusAccuracyText(const NamedInterval& n) {
  return n.name + ": " + percentInterval(n.interval);
}

std::string versusComparisonText(const PairedComparison& c) {
  std::string text = c.name + ": " + pointsInterval(c);
  if (std::isfinite(c.effectSize)) text += format(", d_z %.2f", c.effectSize, 0, 0);
  return text + ", p " + pText(c.pValue) + ", " + std::to_string(c.positive) + " better / " +
         std::to_string(c.negative) + " worse";
}

void drawVersus(const VersusSnapshot& s, bool stale, float scale, float chartHeight) {
  if (stale) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.70f, 0.42f, 0.02f, 1));
    ImGui::TextWrapped(
        "Settings changed: this comparison is from the previous settings until you run it again.");
    ImGui::PopStyleColor();
    noteMessage("comparison stale");
  }
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextWrapped(
      "%s: pooled protocol, %d trees, %d-fold CV, seed %llu; 95%% intervals over participants "
      "(%d resamples); a = %s, b = %s; the second run took %.1f s.",
      s.title.c_str(), s.options.forest.trees, s.options.folds,
      static_cast<unsigned long long>(s.options.forest.seed), s.resamples, s.other.name.c_str(),
      s.base.name.c_str(), s.seconds);
  ImGui::PopStyleColor();
  accuracyTable(s);
  ImGui::Spacing();
  comparisonTable(s);
  const size_t n = std::min(s.comparisons.size(), s.pairs.size());
  if (n == 0) return;
  ImGui::Spacing();
  const float spacing = ImGui::GetStyle().ItemSpacing.x;
  const float w = (ImGui::GetContentRegionAvail().x - spacing * float(n - 1)) / float(n);
  const float h =
      chartHeight > 0 ? chartHeight : std::max(140 * scale, ImGui::GetContentRegionAvail().y - 4);
  for (size_t k = 0; k < n; ++k) {
    if (k > 0) ImGui::SameLine();
    pairedChart(s.comparisons[k], s.pairs[k], s.participants, ImVec2(w, h), scale);
  }
}

}  // namespace ta::views
