#include "views/explain_charts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "views/canvas_imgui.hpp"
#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

bool inside(Point p, ImVec2 a, ImVec2 b) {
  return p.x >= a.x && p.x < b.x && p.y >= a.y && p.y < b.y;
}

std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100 * v);
  return buf;
}

double quantile(std::vector<float> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const size_t i = size_t(pos);
  const double f = pos - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

}  // namespace

Colour groupColour(const std::string& group) {
  if (group == "pressure") return palette::recogniser;
  if (group == "accelerometer") return palette::oracle;
  if (group == "location") return palette::losses[2];
  if (group == "grid") return palette::losses[3];
  return palette::direct;
}

int drawImportanceChart(Canvas& canvas, ImVec2 min, ImVec2 max, const FeatureImportance& imp,
                        const std::vector<FeatureInfo>& features, int top, int selected,
                        const char* title, float scale, const char* axisLabel) {
  const int n = std::min<int>(top, int(imp.ranking.size()));
  if (n <= 0) return -1;
  canvas.pushFont(FontRole::Small);
  const float line = canvas.fontSize();
  float labelW = 0;
  for (int k = 0; k < n; ++k)
    labelW = std::max(labelW, canvas.layoutWidth(features[size_t(imp.ranking[size_t(k)])].name));
  canvas.popFont();
  double hi = 0;
  for (int k = 0; k < n; ++k) {
    const size_t f = size_t(imp.ranking[size_t(k)]);
    hi = std::max(hi, imp.permutation[f] + imp.permutationSpread[f]);
  }
  Axis xa{0, 100 * std::max(hi * 1.08, 1e-3), axisLabel};
  Axis ya{0, double(n)};
  ya.grid = false;
  ya.showTicks = false;  // the feature names take the place of the y tick labels
  Chart chart(canvas, ImVec2(min.x + labelW + 4 * scale, min.y), max, xa, ya, scale, title);
  chart.drawAxes();
  Point mouse;
  const bool hover = canvas.mouse(&mouse);
  int hovered = -1;
  const float rowH = (chart.plotMax().y - chart.plotMin().y) / float(n);
  canvas.pushFont(FontRole::Small);
  for (int k = 0; k < n; ++k) {
    const size_t f = size_t(imp.ranking[size_t(k)]);
    const float y0 = chart.plotMin().y + rowH * float(k), y1 = y0 + rowH;
    const float x0 = float(chart.xToScreen(0));
    const float x1 = float(chart.xToScreen(100 * std::max(0.0, imp.permutation[f])));
    const ImVec2 rowMin(min.x, y0), rowMax(chart.plotMax().x, y1);
    if (hover && inside(mouse, rowMin, rowMax)) hovered = int(f);
    if (int(f) == selected || int(f) == hovered)
      canvas.rectFilled({chart.plotMin().x, y0}, {chart.plotMax().x, y1}, palette::grid);
    canvas.rectFilled({x0, y0 + rowH * 0.15f}, {std::max(x1, x0 + 1), y1 - rowH * 0.15f},
                      groupColour(features[f].group));
    const double sd = imp.permutationSpread[f];
    if (sd > 0) {
      const float ym = (y0 + y1) / 2;
      const float a = float(chart.xToScreen(100 * std::max(0.0, imp.permutation[f] - sd)));
      const float b = float(chart.xToScreen(100 * (imp.permutation[f] + sd)));
      canvas.line({a, ym}, {b, ym}, palette::axis, 1);
      canvas.line({b, ym - rowH * 0.2f}, {b, ym + rowH * 0.2f}, palette::axis, 1);
    }
    if (rowH >= line * 0.8f) {
      const std::string& name = features[f].name;
      canvas.text(
          {chart.plotMin().x - 4 * scale - canvas.layoutWidth(name), (y0 + y1) / 2 - line / 2},
          palette::text, name);
    }
  }
  std::vector<LegendItem> legend;
  for (const char* g : {"pressure", "accelerometer", "location", "grid"})
    for (int k = 0; k < n; ++k)
      if (features[size_t(imp.ranking[size_t(k)])].group == g) {
        legend.push_back({g, groupColour(g)});
        break;
      }
  const ImVec2 size = drawLegend(canvas, ImVec2(0, 0), legend, scale, 0, true);
  drawLegend(canvas,
             ImVec2(chart.plotMax().x - size.x - 6 * scale, chart.plotMax().y - size.y - 4 * scale),
             legend, scale);
  canvas.popFont();
  return hovered;
}

ImportanceRows groupedImportanceRows(const std::vector<FeatureInfo>& features,
                                     const FeatureImportance& importance, FeatureGrouping by) {
  ImportanceRows out;
  const std::vector<GroupImportance> groups = groupImportance(features, importance, by);
  for (const GroupImportance& g : groups) {
    FeatureInfo row;
    row.name = g.name + " (" + std::to_string(g.features) + ")";
    if (by == FeatureGrouping::Group) row.group = g.name;
    if (by == FeatureGrouping::Sensor)
      for (const FeatureInfo& f : features)
        if (f.sensor == g.name) row.group = f.group;
    out.rows.push_back(row);
    out.importance.permutation.push_back(g.permutation);
    out.importance.impurity.push_back(g.impurity);
  }
  out.importance.forests = importance.forests;
  out.importance.trees = importance.trees;
  out.importance.permutationSpread.assign(groups.size(), 0.0);
  out.importance.impuritySpread.assign(groups.size(), 0.0);
  out.importance.ranking.resize(groups.size());
  std::iota(out.importance.ranking.begin(), out.importance.ranking.end(), 0);  // already sorted
  return out;
}

int drawParticipantChart(Canvas& canvas, ImVec2 min, ImVec2 max, const Explanation& e, int selected,
                         const char* title, float scale) {
  std::vector<int> order;
  for (size_t p = 0; p < e.participants.size(); ++p)
    if (e.participants[p].samples > 0) order.push_back(int(p));
  if (order.empty()) return -1;
  auto key = [&](int p) {
    const ParticipantResult& r = e.participants[size_t(p)];
    return std::isfinite(r.individual) ? r.individual : std::isfinite(r.lopo) ? r.lopo : r.pooled;
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) > key(b); });
  const int n = int(order.size());
  Axis xa{-0.5, n - 0.5};
  xa.grid = false;
  Axis ya{0, 100, "accuracy", "%"};
  Chart chart(canvas, min, max, xa, ya, scale, title);
  const float slot = (chart.plotMax().x - chart.plotMin().x) / float(n);
  std::vector<std::string> ids;
  canvas.pushFont(FontRole::Small);
  bool fit = true;
  for (int p : order) {
    ids.push_back(e.participants[size_t(p)].id);
    fit = fit && canvas.layoutWidth(ids.back()) < slot - 2;
  }
  canvas.popFont();
  canvas.pushFont(FontRole::Small);
  chart.drawAxes(fit ? ids : std::vector<std::string>(size_t(n), ""));
  canvas.popFont();
  Point mouse;
  const bool hover = canvas.mouse(&mouse);
  int hovered = -1;
  for (int k = 0; k < n; ++k) {
    const ParticipantResult& r = e.participants[size_t(order[size_t(k)])];
    const ImVec2 a = chart.toScreen(k - 0.5, 100), b = chart.toScreen(k + 0.5, 0);
    if (hover && inside(mouse, a, b)) hovered = order[size_t(k)];
    if (order[size_t(k)] == selected || order[size_t(k)] == hovered)
      canvas.rectFilled(toPoint(a), toPoint(b), palette::grid);
    if (std::isfinite(r.individual))
      canvas.rectFilled(toPoint(chart.toScreen(k - 0.4, 100 * r.individual)),
                        toPoint(chart.toScreen(k - 0.02, 0)), palette::recogniser);
    if (std::isfinite(r.lopo))
      canvas.rectFilled(toPoint(chart.toScreen(k + 0.02, 100 * r.lopo)),
                        toPoint(chart.toScreen(k + 0.4, 0)), palette::oracle);
  }
  const float pooled = float(chart.yToScreen(100 * e.pooledAccuracy));
  for (float x = chart.plotMin().x; x < chart.plotMax().x; x += 8 * scale)
    canvas.line({x, pooled}, {std::min(x + 4 * scale, chart.plotMax().x), pooled}, palette::accent,
                1.5f * scale);
  canvas.pushFont(FontRole::Small);
  const std::vector<LegendItem> legend = {
      {"individual models", palette::recogniser},
      {"leave-one-participant-out", palette::oracle},
      {"pooled " + percent(e.pooledAccuracy), palette::accent, true}};
  drawLegend(canvas, ImVec2(chart.plotMin().x + 6 * scale, chart.plotMin().y + 4 * scale), legend,
             scale, chart.plotMax().x - chart.plotMin().x - 12 * scale);
  canvas.popFont();
  return hovered;
}

void drawBoxPlots(Canvas& canvas, ImVec2 min, ImVec2 max,
                  const std::vector<std::vector<float>>& values,
                  const std::vector<std::string>& labels, const std::string& axisLabel,
                  const char* title, float scale) {
  const int n = int(values.size());
  if (n == 0) return;
  double lo = INFINITY, hi = -INFINITY;
  struct Box {
    double q1, med, q3, wlo, whi;
  };
  std::vector<Box> boxes(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const auto& v = values[size_t(k)];
    Box& b = boxes[size_t(k)];
    b = {quantile(v, 0.25), quantile(v, 0.5), quantile(v, 0.75), 0, 0};
    const double iqr = b.q3 - b.q1;
    b.wlo = b.q1, b.whi = b.q3;
    for (float x : v) {
      if (x >= b.q1 - 1.5 * iqr) b.wlo = std::min(b.wlo, double(x));
      if (x <= b.q3 + 1.5 * iqr) b.whi = std::max(b.whi, double(x));
    }
    if (!v.empty()) lo = std::min(lo, b.wlo), hi = std::max(hi, b.whi);
  }
  if (!(hi > lo)) hi = lo + 1;
  const double pad = 0.06 * (hi - lo);
  Axis xa{-0.5, n - 0.5};
  xa.grid = false;
  Chart chart(canvas, min, max, xa, Axis{lo - pad, hi + pad, axisLabel}, scale, title);
  canvas.pushFont(n > 12 ? FontRole::Small : FontRole::Current);
  chart.drawAxes(labels);
  canvas.popFont();
  for (int k = 0; k < n; ++k) {
    const Box& b = boxes[size_t(k)];
    if (values[size_t(k)].empty()) continue;
    const float cx = float(chart.xToScreen(k));
    canvas.line(toPoint(chart.toScreen(k, b.wlo)), toPoint(chart.toScreen(k, b.q1)), palette::axis,
                1);
    canvas.line(toPoint(chart.toScreen(k, b.q3)), toPoint(chart.toScreen(k, b.whi)), palette::axis,
                1);
    canvas.rectFilled(toPoint(chart.toScreen(k - 0.32, b.q3)),
                      toPoint(chart.toScreen(k + 0.32, b.q1)), colourBlues(0.35f));
    canvas.rect(toPoint(chart.toScreen(k - 0.32, b.q3)), toPoint(chart.toScreen(k + 0.32, b.q1)),
                palette::axis);
    const float my = float(chart.yToScreen(b.med));
    canvas.line({cx - float(chart.xToScreen(0.32) - chart.xToScreen(0)), my},
                {cx + float(chart.xToScreen(0.32) - chart.xToScreen(0)), my}, palette::text,
                2 * scale);
  }
}

}  // namespace ta::views
