#include "views/feature_scatter.hpp"

#include <algorithm>
#include <cmath>

#include "io/report_csv.hpp"
#include "views/canvas_imgui.hpp"
#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

// The range of `v` with a margin, never empty.
Axis axisOf(const std::vector<float>& v, const std::string& label) {
  float lo = INFINITY, hi = -INFINITY;
  for (float x : v)
    if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  if (!(hi >= lo)) lo = 0, hi = 1;
  if (!(hi > lo)) lo -= 0.5f, hi += 0.5f;
  const double pad = 0.05 * (double(hi) - double(lo));
  return Axis{double(lo) - pad, double(hi) + pad, label};
}

int classOf(const std::optional<CvResult>& cv, size_t sample) {
  return cv && sample < cv->truth.size() ? cv->truth[sample] : -1;
}

const std::string& nameOr(const std::vector<std::string>& names, int i, const std::string& none) {
  return i >= 0 && size_t(i) < names.size() ? names[size_t(i)] : none;
}

}  // namespace

FeatureScatter featureScatter(const Analysis& a, int fx, int fy, bool byGesture) {
  FeatureScatter s;
  s.featureX = fx, s.featureY = fy, s.byGesture = byGesture;
  const std::optional<CvResult>& by = byGesture ? a.gesturePooled : a.affectPooled;
  if (!by || !a.trialFeatures) return s;
  const FeatureMatrix& x = *a.trialFeatures;
  if (fx < 0 || fy < 0 || fx >= int(x.cols()) || fy >= int(x.cols())) return s;
  s.classes = by->classes;
  for (const Emotion& e : a.emotions)
    s.emotions.push_back(e.code);
  s.gestures = a.gestureLabels;
  for (const ParticipantResult& p : a.explanation.participants)
    s.participants.push_back(p.id);
  for (size_t k = 0; k < by->truth.size() && k < a.sampleTrial.size(); ++k) {
    const int trial = a.sampleTrial[k];
    if (trial < 0 || trial >= int(x.rows())) continue;
    ScatterPoint p;
    p.trial = trial;
    p.participant = k < by->participant.size() ? by->participant[k] : -1;
    p.emotion = classOf(a.affectPooled, k);
    p.gesture = classOf(a.gesturePooled, k);
    p.cls = by->truth[k];
    p.x = x(trial, fx), p.y = x(trial, fy);
    if (std::isfinite(p.x) && std::isfinite(p.y)) s.points.push_back(p);
  }
  return s;
}

Colour classColour(int k) {
  // Tableau's ten categorical colours; more classes repeat them (the tooltip names the trial).
  static constexpr Colour ten[10] = {rgba(31, 119, 180),  rgba(255, 127, 14),  rgba(44, 160, 44),
                                     rgba(214, 39, 40),   rgba(148, 103, 189), rgba(140, 86, 75),
                                     rgba(227, 119, 194), rgba(127, 127, 127), rgba(188, 189, 34),
                                     rgba(23, 190, 207)};
  return ten[size_t(std::max(0, k)) % 10];
}

int drawFeatureScatter(Canvas& canvas, ImVec2 min, ImVec2 max, const FeatureScatter& s,
                       const std::string& xName, const std::string& yName, int highlight,
                       const char* title, float scale, std::vector<ImVec2>* screen) {
  std::vector<float> xs, ys;
  for (const ScatterPoint& p : s.points)
    xs.push_back(p.x), ys.push_back(p.y);
  Chart chart(canvas, min, max, axisOf(xs, xName), axisOf(ys, yName), scale, title);
  chart.drawAxes();
  const float r = std::max(1.5f, 2.2f * scale);
  if (screen) screen->clear();
  for (const ScatterPoint& p : s.points) {
    const ImVec2 at = chart.toScreen(p.x, p.y);
    canvas.circleFilled(toPoint(at), r, classColour(p.cls), 8);
    if (screen) screen->push_back(at);
  }
  Point mouse;
  int hovered = -1;
  if (canvas.mouse(&mouse) && mouse.x >= chart.plotMin().x && mouse.x <= chart.plotMax().x &&
      mouse.y >= chart.plotMin().y && mouse.y <= chart.plotMax().y) {
    float best = (6 * scale) * (6 * scale);
    for (size_t i = 0; i < s.points.size(); ++i) {
      const ImVec2 at = chart.toScreen(s.points[i].x, s.points[i].y);
      const float d = (at.x - mouse.x) * (at.x - mouse.x) + (at.y - mouse.y) * (at.y - mouse.y);
      if (d <= best) best = d, hovered = int(i);
    }
  }
  for (int i : {highlight, hovered})
    if (i >= 0 && size_t(i) < s.points.size())
      canvas.circle(toPoint(chart.toScreen(s.points[size_t(i)].x, s.points[size_t(i)].y)),
                    r + 2.5f * scale, palette::text, 12, 1.5f * scale);
  if (s.classes.size() <= 10) {
    std::vector<LegendItem> legend;
    for (size_t c = 0; c < s.classes.size(); ++c)
      legend.push_back({s.classes[c], classColour(int(c))});
    canvas.pushFont(FontRole::Small);
    drawLegend(canvas, ImVec2(chart.plotMin().x + 4 * scale, chart.plotMin().y + 3 * scale), legend,
               scale, chart.plotMax().x - chart.plotMin().x - 8 * scale);
    canvas.popFont();
  }
  return hovered;
}

std::string featureScatterCsv(const FeatureScatter& s, const std::string& xName,
                              const std::string& yName) {
  std::string out = "trial,participant,emotion,gesture," + xName + "," + yName + "\n";
  const std::string none;
  for (const ScatterPoint& p : s.points)
    out += std::to_string(p.trial) + "," + nameOr(s.participants, p.participant, none) + "," +
           nameOr(s.emotions, p.emotion, none) + "," + nameOr(s.gestures, p.gesture, none) + "," +
           io::csvNumber(p.x) + "," + io::csvNumber(p.y) + "\n";
  return out;
}

}  // namespace ta::views
