#include "views/figures.hpp"

#include <cmath>
#include <cstdio>

#include "io/report_csv.hpp"
#include "io/report_explain.hpp"
#include "views/chart.hpp"
#include "views/confusion_view.hpp"
#include "views/explain_charts.hpp"
#include "views/feature_scatter.hpp"
#include "views/fusion_view.hpp"
#include "views/loss_view.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

std::string cell(double v) {
  return io::csvNumber(v);
}

std::string confusionCsv(const Analysis& a) {
  std::string out = "true,decided,probability,count\n";
  const CvResult& p = *a.affectPooled;
  for (size_t i = 0; i < a.emotions.size(); ++i) {
    const double row = p.confusion.row(Eigen::Index(i)).sum();
    for (size_t j = 0; j < a.emotions.size(); ++j) {
      const double c = p.confusion(Eigen::Index(i), Eigen::Index(j));
      out += a.emotions[i].code + "," + a.emotions[j].code + "," + cell(row > 0 ? c / row : NAN) +
             "," + cell(c) + "\n";
    }
  }
  return out;
}

std::string nearMissCsv(const Analysis& a) {
  std::string out =
      "loss,emotion,bar,classifier_decrease_percent,class_frequency_decrease_percent\n";
  for (const NearMiss& m : a.grid->nearMissPooled)
    for (size_t i = 0; i < a.emotions.size(); ++i)
      out += m.key + "," + a.emotions[i].code + "," + cell(m.bar[i]) + "," +
             cell(m.classifierDecrease[i]) + "," + cell(m.classFrequencyDecrease[i]) + "\n";
  return out;
}

std::string fusionCsv(const Analysis& a) {
  const FusionSweep& s = *a.sweep;
  std::string out = "alpha,accuracy_rf_gestures,accuracy_oracle_gestures,accuracy_direct\n";
  for (size_t i = 0; i < s.alphas.size(); ++i)
    out += cell(s.alphas[i]) + "," + cell(s.recogniserAccuracy[i]) + "," +
           cell(s.oracleAccuracy[i]) + "," + cell(s.directAccuracy) + "\n";
  return out;
}

std::string participantsCsv(const Analysis& a) {
  std::string out = "participant,samples,pooled,individual,lopo,pooled_overall\n";
  for (const ParticipantResult& p : a.explanation.participants)
    if (p.samples > 0)
      out += p.id + "," + std::to_string(p.samples) + "," + cell(p.pooled) + "," +
             cell(p.individual) + "," + cell(p.lopo) + "," + cell(a.explanation.pooledAccuracy) +
             "\n";
  return out;
}

const FeatureImportance* importanceOf(const std::string& name, const Analysis& a) {
  if (name == "importance_affect" && a.explanation.affectImportance)
    return &*a.explanation.affectImportance;
  if (name == "importance_gesture" && a.explanation.gestureImportance)
    return &*a.explanation.gestureImportance;
  return nullptr;
}

// The scatter figure: the two most important features of the affect recogniser (else the
// gesture one's), coloured by that recogniser's classes.
FeatureScatter scatterOf(const Analysis& a) {
  const Explanation& e = a.explanation;
  const bool affect = e.affectImportance && e.affectImportance->ranking.size() >= 2;
  const FeatureImportance* imp = affect                ? &*e.affectImportance
                                 : e.gestureImportance ? &*e.gestureImportance
                                                       : nullptr;
  if (!imp || imp->ranking.size() < 2) return {};
  return featureScatter(a, imp->ranking[0], imp->ranking[1], !affect);
}

std::string scatterCsv(const Analysis& a) {
  const FeatureScatter s = scatterOf(a);
  if (s.points.empty()) return {};
  return featureScatterCsv(s, a.explanation.features[size_t(s.featureX)].name,
                           a.explanation.features[size_t(s.featureY)].name);
}

}  // namespace

const std::vector<FigureSpec>& figureSpecs() {
  static const std::vector<FigureSpec> specs = {
      {"confusion_grid", "confusion", "Confusion on the affect grid, pooled (Fig. 10)"},
      {"near_miss", "losses", "Near misses, all participants pooled (Fig. 11)"},
      {"fusion_curve", "fusion", "Fused affect accuracy against alpha (Fig. 12)"},
      {"importance_affect", "features", "Feature importance, affect"},
      {"importance_gesture", "features", "Feature importance, gestures"},
      {"participants", "features", "Accuracy per participant"},
      {"feature_scatter", "features", "The two most important features by class"},
  };
  return specs;
}

std::vector<std::string> figuresOfView(const std::string& view) {
  std::vector<std::string> out;
  for (const FigureSpec& f : figureSpecs())
    if (f.view == view) out.push_back(f.name);
  return out;
}

const FigureSpec* findFigure(const std::string& name) {
  for (const FigureSpec& f : figureSpecs())
    if (f.name == name) return &f;
  return nullptr;
}

ImVec2 figureSize(const std::string& name, float scale) {
  const float w = float(kColumnWidthInches * 144) * scale;
  if (name == "confusion_grid") return ImVec2(w, 470 * scale);
  if (name.rfind("importance", 0) == 0) return ImVec2(w, 440 * scale);
  if (name == "feature_scatter") return ImVec2(w, 420 * scale);
  return ImVec2(w, 340 * scale);
}

std::string figureUnavailable(const std::string& name, const Analysis& a) {
  if (!findFigure(name)) return "no figure named '" + name + "'";
  if ((name == "confusion_grid" || name == "near_miss") && !a.grid)
    return a.gridAbsentReason.empty() ? "no affect-grid analysis" : a.gridAbsentReason;
  if (name == "fusion_curve" && (!a.sweep || a.fusion.empty()))
    return a.fusionAbsentReason.empty() ? "no fusion" : a.fusionAbsentReason;
  if (name.rfind("importance", 0) == 0 && !importanceOf(name, a))
    return a.explanation.importanceAbsentReason.empty() ? "no feature importance for it"
                                                        : a.explanation.importanceAbsentReason;
  if (name == "participants" && (a.explanation.participants.empty() || !a.affectPooled))
    return "no per-participant accuracy (the study has no emotion labels)";
  if (name == "feature_scatter" && scatterOf(a).points.empty())
    return a.explanation.importanceAbsentReason.empty()
               ? "no feature ranking to choose the two features from"
               : a.explanation.importanceAbsentReason;
  return {};
}

std::string figureTitle(const std::string& name, const std::string& participant) {
  const std::string title = findFigure(name)->title;
  return participant.empty() ? title : title + ", " + participant + " only";
}

void drawFigure(Canvas& canvas, ImVec2 o, const std::string& name, const Analysis& a, float scale,
                const std::string& participant) {
  const ImVec2 size = figureSize(name, scale);
  const ImVec2 end(o.x + size.x, o.y + size.y);
  canvas.rectFilled({o.x, o.y}, {end.x, end.y}, palette::panel);
  const ImVec2 pad(6 * scale, 4 * scale);
  const ImVec2 min(o.x + pad.x, o.y + pad.y), max(end.x - pad.x, end.y - pad.y);
  const std::string title = figureTitle(name, participant);
  if (name == "confusion_grid") {
    const float line = canvas.fontSize();
    const float gap = 2.2f * line, bar = 70 * scale;
    const float side = std::min(max.x - min.x - gap - bar, max.y - min.y - 3.6f * line);
    drawGridPanel(canvas, ImVec2(min.x + gap, min.y), side, a.grid->gridPooled, a.emotions,
                  &a.affectPooled->confusion, title.c_str(), scale, false);
    const float top = min.y + line * 1.4f, right = min.x + gap + side;
    drawColourBar(canvas, ImVec2(right + 14 * scale, top),
                  ImVec2(right + 26 * scale, top + side * 0.8f), colourBlues, "0", "1",
                  "P(decided | true)");
  } else if (name == "near_miss") {
    drawNearMissChart(canvas, min, max, a.grid->nearMissPooled, a.emotions, title.c_str(), scale,
                      false);
  } else if (name == "fusion_curve") {
    const FusionSweep& s = *a.sweep;
    drawFusionCurve(canvas, min, max, s, s.bestAlphaRecogniser, s.bestAccuracyRecogniser,
                    fusedAccuracy(a.fusion, s.bestAlphaRecogniser, GestureSource::Oracle), scale);
  } else if (const FeatureImportance* imp = importanceOf(name, a)) {
    drawImportanceChart(canvas, min, max, *imp, a.explanation.features, 20, -1, title.c_str(),
                        scale);
  } else if (name == "participants") {
    drawParticipantChart(canvas, min, max, a.explanation, -1, title.c_str(), scale);
  } else if (name == "feature_scatter") {
    const FeatureScatter s = scatterOf(a);
    drawFeatureScatter(canvas, min, max, s, a.explanation.features[size_t(s.featureX)].name,
                       a.explanation.features[size_t(s.featureY)].name, -1, title.c_str(), scale);
  }
}

std::string figureSvg(const std::string& name, const Analysis& a, float scale,
                      const SvgFontMetrics& metrics, const std::string& participant) {
  const ImVec2 size = figureSize(name, scale);
  SvgCanvas svg(size.x, size.y, kColumnWidthInches, metrics);
  svg.title(figureTitle(name, participant));
  drawFigure(svg, ImVec2(0, 0), name, a, scale, participant);
  return svg.document();
}

std::string figureCsv(const std::string& name, const Analysis& a) {
  if (name == "confusion_grid") return confusionCsv(a);
  if (name == "near_miss") return nearMissCsv(a);
  if (name == "fusion_curve") return fusionCsv(a);
  if (name == "participants") return participantsCsv(a);
  if (name == "feature_scatter") return scatterCsv(a);
  if (const FeatureImportance* imp = importanceOf(name, a))
    return io::importanceCsv(*imp, a.explanation.features);
  return {};
}

}  // namespace ta::views
