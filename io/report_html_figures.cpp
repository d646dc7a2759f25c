#include "io/report_html_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/svg_writer.hpp"

namespace ta::io {
namespace {

using json = nlohmann::ordered_json;

// White to dark blue, as the app's confusion view.
std::string blues(double p) {
  if (!std::isfinite(p)) return "#eeeeee";
  p = std::clamp(p, 0.0, 1.0);
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", int(247 - p * (247 - 8)), int(251 - p * (251 - 48)),
                int(255 - p * (255 - 107)));
  return b;
}

std::string pct(double p) {
  char b[16];
  std::snprintf(b, sizeof b, "%.0f%%", 100 * p);
  return b;
}

double value(const json& v) {
  return v.is_number() ? v.get<double>() : std::nan("");
}

const char* kSeries[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#d62728"};

// Axis with ticks at `step` from lo to hi, left of a plot area [x, x+w] x [y, y+h].
void valueAxis(SvgWriter& s, double x, double y, double w, double h, double lo, double hi,
               double step, bool percent) {
  for (double v = lo; v <= hi + 1e-9; v += step) {
    const double yy = y + h - (v - lo) / (hi - lo) * h;
    s.line(x, yy, x + w, yy, "#e4e4e4");
    char b[16];
    std::snprintf(b, sizeof b, percent ? "%.0f%%" : "%.0f", percent ? 100 * v : v);
    s.text(x - 4, yy + 4, b, "end", 10, "#555");
  }
  s.line(x, y, x, y + h, "#888");
}

}  // namespace

std::string confusionGridSvg(const json& grid, const json& emotions) {
  const json& cells = grid.value("cells", json());
  if (!cells.is_array() || cells.size() != 9) return {};
  const double cell = 22, gap = 10, left = 30, top = 24, block = 3 * cell;
  SvgWriter s(left + 3 * block + 2 * gap + 10, top + 3 * (block + 14 + gap) + 6,
              grid.value("title", "confusion grid"));
  s.text(left, 14, grid.value("title", ""), "start", 12);
  // The emotion at each grid place (row 0 = high arousal, column 0 = negative valence).
  std::string name[3][3];
  for (const json& e : emotions)
    name[1 - e.value("arousal", 0)][e.value("valence", 0) + 1] = e.value("name", "");
  for (int br = 0; br < 3; ++br)
    for (int bc = 0; bc < 3; ++bc) {
      const double bx = left + bc * (block + gap), by = top + br * (block + 14 + gap);
      for (int cr = 0; cr < 3; ++cr)
        for (int cc = 0; cc < 3; ++cc) {
          const double p = value(cells[size_t(3 * br + cr)][size_t(3 * bc + cc)]);
          s.rect(bx + cc * cell, by + cr * cell, cell, cell, blues(p),
                 name[br][bc] + " decided as " + name[cr][cc] + ": " +
                     (std::isfinite(p) ? pct(p) : "n/a"),
                 "#ffffff");
        }
      s.text(bx + block / 2, by + block + 11, name[br][bc], "middle", 10, "#555");
    }
  s.text(12, top + 1.5 * block + gap, "arousal: low -> high", "middle", 10, "#555", -90);
  return s.finish();
}

std::string confusionMatrixSvg(const json& m, const json& labels, const std::string& title) {
  if (!m.is_array() || m.empty()) return {};
  const size_t n = m.size();
  const double cell = n > 12 ? 14 : 30, left = 100, top = 24;
  SvgWriter s(left + double(n) * cell + 10, top + double(n) * cell + 90, title);
  s.text(left, 14, title, "start", 12);
  auto label = [&](size_t i) {
    return i < labels.size() && labels[i].is_string() ? labels[i].get<std::string>()
                                                      : std::to_string(i);
  };
  for (size_t i = 0; i < n; ++i) {
    s.text(left - 4, top + (double(i) + 0.7) * cell, label(i), "end", 10, "#444");
    s.text(left + (double(i) + 0.6) * cell, top + double(n) * cell + 6, label(i), "end", 10, "#444",
           -60);
    for (size_t j = 0; j < n && j < m[i].size(); ++j) {
      const double p = value(m[i][j]);
      s.rect(left + double(j) * cell, top + double(i) * cell, cell, cell, blues(p),
             label(i) + " decided as " + label(j) + ": " + (std::isfinite(p) ? pct(p) : "n/a"));
    }
  }
  return s.finish();
}

std::string nearMissSvg(const json& nearMiss, const std::string& title) {
  if (!nearMiss.is_object() || nearMiss.empty()) return {};
  std::vector<std::string> keys;
  double lo = 0, hi = 0;
  size_t emotions = 0;
  for (auto it = nearMiss.begin(); it != nearMiss.end(); ++it) {
    keys.push_back(it.key());
    emotions = std::max(emotions, it->size());
    for (const json& row : *it) {
      const double b = value(row.value("bar", json()));
      if (std::isfinite(b)) lo = std::min(lo, b), hi = std::max(hi, b);
    }
  }
  lo = std::floor(lo / 10) * 10, hi = std::max(10.0, std::ceil(hi / 10) * 10);
  const double left = 50, top = 40, h = 200, group = 16 + 7 * double(keys.size());
  const double w = group * double(emotions);
  SvgWriter s(left + w + 20, top + h + 40, title);
  s.text(left, 14, title, "start", 12);
  for (size_t k = 0; k < keys.size(); ++k) {
    s.rect(left + 70 * double(k), 22, 10, 10, kSeries[k % 6]);
    s.text(left + 70 * double(k) + 14, 31, keys[k], "start", 10);
  }
  valueAxis(s, left, top, w, h, lo, hi, hi - lo > 60 ? 20 : 10, false);
  const double zero = top + h - (0 - lo) / (hi - lo) * h;
  for (size_t e = 0; e < emotions; ++e) {
    std::string code;
    for (size_t k = 0; k < keys.size(); ++k) {
      const json& row = nearMiss[keys[k]][e];
      code = row.value("emotion", "");
      const double b = value(row.value("bar", json()));
      if (!std::isfinite(b)) continue;
      const double y = top + h - (b - lo) / (hi - lo) * h;
      char t[64];
      std::snprintf(t, sizeof t, "%s %s: %.1f points", code.c_str(), keys[k].c_str(), b);
      s.rect(left + group * double(e) + 8 + 7 * double(k), std::min(y, zero), 6,
             std::max(0.5, std::fabs(zero - y)), kSeries[k % 6], t);
    }
    s.text(left + group * (double(e) + 0.5), top + h + 16, code, "middle", 10);
  }
  s.line(left, zero, left + w, zero, "#444");
  s.text(14, top + h / 2, "RF - class frequency (points)", "middle", 10, "#555", -90);
  return s.finish();
}

std::string fusionSvg(const json& fusion) {
  if (!fusion.is_object() || !fusion.contains("sweep")) return {};
  const json& sweep = fusion["sweep"];
  double lo = 1, hi = 0;
  for (const json& p : sweep)
    for (const char* k : {"accuracy_rf_gestures", "accuracy_oracle_gestures"})
      lo = std::min(lo, value(p[k])), hi = std::max(hi, value(p[k]));
  const double direct = value(fusion.value("direct_accuracy", json()));
  lo = std::floor(std::min(lo, direct) * 20) / 20, hi = std::ceil(std::max(hi, direct) * 20) / 20;
  if (hi <= lo) hi = lo + 0.05;
  const double left = 50, top = 40, w = 360, h = 200;
  SvgWriter s(left + w + 20, top + h + 40, "fused affect accuracy against alpha");
  s.text(left, 14, "Fused affect accuracy against alpha (Fig. 12)", "start", 12);
  valueAxis(s, left, top, w, h, lo, hi, 0.05, true);
  auto X = [&](double a) { return left + a * w; };
  auto Y = [&](double v) { return top + h - (v - lo) / (hi - lo) * h; };
  const char* names[] = {"RF gestures", "gesture oracle"};
  const char* keys[] = {"accuracy_rf_gestures", "accuracy_oracle_gestures"};
  for (int c = 0; c < 2; ++c) {
    std::vector<std::pair<double, double>> pts;
    for (const json& p : sweep)
      pts.emplace_back(X(value(p["alpha"])), Y(value(p[keys[c]])));
    s.polyline(pts, kSeries[c]);
    for (const json& p : sweep)
      s.circle(X(value(p["alpha"])), Y(value(p[keys[c]])), 3, kSeries[c],
               std::string(names[c]) + ", alpha " + SvgWriter::num(value(p["alpha"])) + ": " +
                   pct(value(p[keys[c]])));
    s.rect(left + 10 + 120 * c, 22, 10, 10, kSeries[c]);
    s.text(left + 24 + 120 * c, 31, names[c], "start", 10);
  }
  s.line(X(0), Y(direct), X(1), Y(direct), "#777", 1.5, true);
  s.text(left + 264, 31, "direct (alpha = 1)", "start", 10, "#555");
  for (int t = 0; t <= 10; t += 2)
    s.text(X(t / 10.0), top + h + 16, SvgWriter::num(t / 10.0), "middle", 10);
  s.text(left + w / 2, top + h + 34, "alpha (weight of direct affect recognition)", "middle", 10);
  return s.finish();
}

std::string participantSvg(const json& accuracies, double chance, const std::string& title) {
  if (!accuracies.is_array() || accuracies.empty()) return {};
  const double left = 50, top = 30, h = 160, bar = 14;
  const double w = bar * double(accuracies.size());
  SvgWriter s(left + w + 20, top + h + 30, title);
  s.text(left, 14, title, "start", 12);
  valueAxis(s, left, top, w, h, 0, 1, 0.25, true);
  for (size_t i = 0; i < accuracies.size(); ++i) {
    const double a = value(accuracies[i]);
    if (!std::isfinite(a)) continue;
    s.rect(left + bar * double(i) + 2, top + h - a * h, bar - 4, a * h, kSeries[0],
           "participant " + std::to_string(i + 1) + ": " + pct(a));
    if (i % 5 == 0)
      s.text(left + bar * (double(i) + 0.5), top + h + 14, std::to_string(i + 1), "middle", 9);
  }
  if (chance > 0)
    s.line(left, top + h - chance * h, left + w, top + h - chance * h, "#d62728", 1, true);
  return s.finish();
}

}  // namespace ta::io
