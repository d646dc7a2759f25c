#include "views/features_view.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "views/canvas_imgui.hpp"
#include "views/chart.hpp"
#include "views/confused_pairs.hpp"
#include "views/explain_charts.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

// Class indices of the affect recogniser in affect-grid order (high arousal first, then valence
// negative to positive), the others after them.
std::vector<int> gridOrder(const std::vector<Emotion>& emotions) {
  std::vector<int> order(emotions.size());
  for (size_t i = 0; i < order.size(); ++i)
    order[i] = int(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const Emotion &x = emotions[size_t(a)], &y = emotions[size_t(b)];
    return std::make_pair(gridRow(x), gridCol(x)) < std::make_pair(gridRow(y), gridCol(y));
  });
  return order;
}

// The selected feature's values per class of a recogniser, classes in `order`.
std::vector<std::vector<float>> valuesPerClass(const Analysis& a, const CvResult& cv, int feature,
                                               const std::vector<int>& order) {
  std::vector<std::vector<float>> byClass(cv.classes.size());
  const FeatureMatrix& x = *a.trialFeatures;
  for (size_t s = 0; s < cv.truth.size() && s < a.sampleTrial.size(); ++s) {
    const int c = cv.truth[s];
    if (c >= 0 && size_t(c) < byClass.size())
      byClass[size_t(c)].push_back(x(a.sampleTrial[s], feature));
  }
  std::vector<std::vector<float>> out;
  for (int c : order)
    out.push_back(std::move(byClass[size_t(c)]));
  return out;
}

std::string pct(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100 * v);
  return buf;
}

std::string fmtNumber(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// "35.1% [33, 38]", "0.51 [0.47, 0.55]": the value and, when the analysis has it, its 95%
// interval over participants, rounded to fit the table's column.
// "[26, 44]" or "[0.17, 0.33]": the 95% interval of class c's metric, or "" without one.
std::string intervalText(const ClassIntervals* ci, std::vector<Interval> ClassIntervals::*metric,
                         size_t c, bool percent) {
  if (!ci || c >= (ci->*metric).size()) return {};
  const Interval& i = (ci->*metric)[c];
  if (!std::isfinite(i.lower) || !std::isfinite(i.upper)) return {};
  char buf[48];
  if (percent)
    std::snprintf(buf, sizeof buf, "[%.0f, %.0f]", 100 * i.lower, 100 * i.upper);
  else
    std::snprintf(buf, sizeof buf, "[%.2f, %.2f]", i.lower, i.upper);
  return buf;
}

// One metric of one class: its value and its interval, drawn together when the column is wide
// enough and the interval in a tooltip otherwise.
struct MetricCell {
  std::string value, interval;
  std::string joined() const { return interval.empty() ? value : value + " " + interval; }
};

}  // namespace

void FeaturesView::draw(const ViewContext& ctx) {
  const Analysis* a = ctx.analysis.get();
  if (!a) {
    drawNoAnalysis("Features", ctx.training,
                   "Training... feature importance appears when it finishes.");
    return;
  }
  const Explanation& e = a->explanation;
  const FeatureImportance* imp = gestures_ && e.gestureImportance ? &*e.gestureImportance
                                 : e.affectImportance             ? &*e.affectImportance
                                 : e.gestureImportance            ? &*e.gestureImportance
                                                                  : nullptr;
  if (!imp || imp->ranking.empty()) {
    drawMessage("Feature importance is not available",
                e.importanceAbsentReason.empty() ? "The analysis has no importance forests."
                                                 : e.importanceAbsentReason);
    return;
  }
  const bool showingGestures = imp == (e.gestureImportance ? &*e.gestureImportance : nullptr);
  if (e.affectImportance && e.gestureImportance) {
    int which = showingGestures ? 1 : 0;
    ImGui::RadioButton("emotion recogniser", &which, 0);
    ImGui::SameLine();
    ImGui::RadioButton("gesture recogniser", &which, 1);
    gestures_ = which == 1;
  }
  static const char* const groupings[] = {"features", "by sensor", "by statistic", "every feature"};
  const float comboWidth = ImGui::CalcTextSize("by statistic").x + ImGui::GetFrameHeight() * 2;
  const ImGuiStyle& style = ImGui::GetStyle();
  if (e.affectImportance && e.gestureImportance)
    sameLineIfFits(comboWidth + style.ItemInnerSpacing.x + ImGui::CalcTextSize("bars").x);
  ImGui::SetNextItemWidth(comboWidth);
  ImGui::Combo("bars", &bars_, groupings, 4);
  const int feature =
      feature_ >= 0 && feature_ < int(imp->permutation.size()) ? feature_ : imp->ranking.front();
  char selected[256];
  std::snprintf(selected, sizeof selected, "selected: %s (%s, %s)",
                e.features[size_t(feature)].name.c_str(), e.features[size_t(feature)].group.c_str(),
                e.features[size_t(feature)].statistic.c_str());
  sameLineIfFits(ImGui::CalcTextSize(selected).x);
  ImGui::TextDisabled("%s", selected);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float s = ctx.scale;
  const bool wide = avail.x >= 900 * s;
  const float leftW = wide ? avail.x * 0.36f : avail.x;
  const float topH = wide ? avail.y * 0.58f : avail.y;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  DrawListCanvas canvas(dl, !ctx.screenshot);
  const ImVec2 o = ImGui::GetCursorScreenPos();
  // As many bars as have room for their names (a short pane shows the top ones only).
  const float nameLine = fonts().small ? fonts().small->FontSize : ImGui::GetFontSize();
  const int rows =
      std::clamp(int((topH - 4.5f * ImGui::GetTextLineHeightWithSpacing()) / nameLine), 3, 20);
  if (bars_ == kBySensor || bars_ == kByStatistic) {
    drawGroupedImportance(ctx, canvas, *imp, e.features, o, ImVec2(o.x + leftW, o.y + topH - 4 * s),
                          rows, showingGestures);
  } else if (bars_ == kEveryFeature) {
    drawEveryFeature(ctx, *imp, e.features, ImVec2(leftW, topH - 4 * s), feature, showingGestures);
    ImGui::SetCursorScreenPos(o);  // the other charts are placed from the same corner
  } else {
    drawFeatureImportance(ctx, canvas, *imp, e.features, o, ImVec2(o.x + leftW, o.y + topH - 4 * s),
                          rows, feature, showingGestures);
  }
  if (!wide) {
    ImGui::Dummy(ImVec2(avail.x, topH));
    return;
  }

  // The selected feature per emotion (affect-grid order) and per gesture.
  const float midX = o.x + leftW + 10 * s, midW = avail.x * 0.34f;
  if (a->affectPooled) {
    std::vector<std::string> labels;
    const std::vector<int> order = gridOrder(a->emotions);
    for (int c : order)
      labels.push_back(a->emotions[size_t(c)].code);
    drawBoxPlots(canvas, ImVec2(midX, o.y), ImVec2(midX + midW, o.y + topH / 2 - 4 * s),
                 valuesPerClass(*a, *a->affectPooled, feature, order), labels,
                 e.features[size_t(feature)].name, "Per emotion (affect-grid order)", s);
  }
  if (a->gesturePooled) {
    std::vector<int> order(a->gestureLabels.size());
    std::vector<std::string> labels;
    for (size_t g = 0; g < order.size(); ++g)
      order[g] = int(g), labels.push_back("");
    drawBoxPlots(canvas, ImVec2(midX, o.y + topH / 2), ImVec2(midX + midW, o.y + topH - 4 * s),
                 valuesPerClass(*a, *a->gesturePooled, feature, order), labels,
                 e.features[size_t(feature)].name, "Per gesture", s);
  }
  const float rightX = midX + midW + 10 * s;
  const int participant =
      drawParticipantChart(canvas, ImVec2(rightX, o.y), ImVec2(o.x + avail.x, o.y + topH - 4 * s),
                           e, ctx.ui ? ctx.ui->participant : -1, "Accuracy per participant", s);
  if (participant >= 0 && !ctx.screenshot) {
    const ParticipantResult& r = e.participants[size_t(participant)];
    ImGui::BeginTooltip();
    ImGui::Text("%s: individual %s, leave-one-out %s, in the pooled CV %s (%d trials)",
                r.id.c_str(), pct(r.individual).c_str(), pct(r.lopo).c_str(), pct(r.pooled).c_str(),
                r.samples);
    const bool chosen = ctx.ui && ctx.ui->participant == participant;
    ImGui::TextDisabled(chosen ? "click: show everyone again"
                               : "click: show only them in the FSR map, the confusion grid, the "
                                 "loss charts and fusion");
    ImGui::EndTooltip();
    if (ImGui::IsMouseClicked(0) && ctx.commands)
      ctx.commands->push(SetParticipantCommand{chosen ? -1 : participant});
  }
  ImGui::Dummy(ImVec2(avail.x, topH));
  drawTables(ctx, *a, avail.x * 0.34f, avail.y - topH - 4 * s);
  ImGui::SameLine();
  drawScatter(ctx, *a, feature, avail.x * 0.33f, avail.y - topH - 4 * s);
  ImGui::SameLine();
  drawParticipantImportance(*a, 0, avail.y - topH - 4 * s, s, ctx.screenshot);
}

// Bars of single features: hovering names one, clicking selects it for the distributions.
void FeaturesView::drawFeatureImportance(const ViewContext& ctx, Canvas& canvas,
                                         const FeatureImportance& imp,
                                         const std::vector<FeatureInfo>& features, ImVec2 min,
                                         ImVec2 max, int rows, int feature, bool gestures) {
  const int hovered = drawImportanceChart(
      canvas, min, max, imp, features, rows, feature,
      gestures ? "Feature importance, gestures" : "Feature importance, emotions", ctx.scale);
  if (hovered >= 0 && ImGui::IsMouseClicked(0) && ImGui::IsWindowHovered()) feature_ = hovered;
  if (hovered < 0 || ctx.screenshot) return;
  ImGui::BeginTooltip();
  ImGui::Text("%s: permutation %.4f (sd %.4f), impurity %.2f",
              features[size_t(hovered)].name.c_str(), imp.permutation[size_t(hovered)],
              imp.permutationSpread[size_t(hovered)], imp.impurity[size_t(hovered)]);
  ImGui::TextDisabled("click: show its distribution");
  ImGui::EndTooltip();
}

// Every feature's bar, in a pane that scrolls when they do not fit (a line of the small font each).
void FeaturesView::drawEveryFeature(const ViewContext& ctx, const FeatureImportance& imp,
                                    const std::vector<FeatureInfo>& features, ImVec2 size,
                                    int feature, bool gestures) {
  const float nameLine = fonts().small ? fonts().small->FontSize : ImGui::GetFontSize();
  const int n = int(imp.ranking.size());
  const float height =
      std::max(size.y, float(n) * nameLine * 1.1f + 4.5f * ImGui::GetTextLineHeightWithSpacing());
  ImGui::BeginChild("every_feature", size, false);
  const float width = ImGui::GetContentRegionAvail().x;
  const ImVec2 o = ImGui::GetCursorScreenPos();
  DrawListCanvas canvas(ImGui::GetWindowDrawList(), !ctx.screenshot && ImGui::IsWindowHovered());
  drawFeatureImportance(ctx, canvas, imp, features, o, ImVec2(o.x + width, o.y + height), n,
                        feature, gestures);
  ImGui::Dummy(ImVec2(width, height));
  ImGui::EndChild();
}

// Bars of sensors or statistics: each the summed importance of its features.
void FeaturesView::drawGroupedImportance(const ViewContext& ctx, Canvas& canvas,
                                         const FeatureImportance& imp,
                                         const std::vector<FeatureInfo>& features, ImVec2 min,
                                         ImVec2 max, int rows, bool gestures) {
  const bool bySensor = bars_ == kBySensor;
  const ImportanceRows g = groupedImportanceRows(
      features, imp, bySensor ? FeatureGrouping::Sensor : FeatureGrouping::Statistic);
  char title[64];
  std::snprintf(title, sizeof title, "Importance by %s, %s", bySensor ? "sensor" : "statistic",
                gestures ? "gestures" : "emotions");
  const int hovered =
      drawImportanceChart(canvas, min, max, g.importance, g.rows, rows, -1, title, ctx.scale,
                          "summed accuracy drop of its features (points)");
  if (hovered < 0 || ctx.screenshot) return;
  ImGui::BeginTooltip();
  ImGui::Text("%s: summed permutation importance %.4f, impurity %.2f",
              g.rows[size_t(hovered)].name.c_str(), g.importance.permutation[size_t(hovered)],
              g.importance.impurity[size_t(hovered)]);
  ImGui::TextDisabled("bars: features to pick one of them");
  ImGui::EndTooltip();
}

void FeaturesView::drawTables(const ViewContext& ctx, const Analysis& a, float width,
                              float height) {
  ImGui::BeginChild("per_class", ImVec2(width, height), false);
  if (ImGui::BeginTabBar("explain_tables")) {
    if (ImGui::BeginTabItem("Per class")) {
      drawClassTable(a, width);
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("Confused pairs")) {
      if (const RecogniserMetrics* r = drawRecogniserChoice(a.explanation, width))
        drawConfusedPairs(ctx, a, *r);
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("Ablation")) {
      const Explanation& e = a.explanation;
      ablation_.draw(ctx, a, gestures_ && e.gestureImportance);
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  ImGui::EndChild();
}

// The recogniser the per-class and confused-pairs tabs show (one choice for both); null when the
// analysis has none.
const RecogniserMetrics* FeaturesView::drawRecogniserChoice(const Explanation& e, float width) {
  if (e.recognisers.empty()) {
    ImGui::TextDisabled("no recogniser");
    return nullptr;
  }
  recogniser_ = std::clamp(recogniser_, 0, int(e.recognisers.size()) - 1);
  ImGui::SetNextItemWidth(width * 0.6f);
  if (ImGui::BeginCombo("recogniser", e.recognisers[size_t(recogniser_)].title.c_str())) {
    for (int i = 0; i < int(e.recognisers.size()); ++i)
      if (ImGui::Selectable(e.recognisers[size_t(i)].title.c_str(), i == recogniser_))
        recogniser_ = i;
    ImGui::EndCombo();
  }
  return &e.recognisers[size_t(recogniser_)];
}

void FeaturesView::drawClassTable(const Analysis& a, float width) {
  const RecogniserMetrics* chosen = drawRecogniserChoice(a.explanation, width);
  if (!chosen) return;
  const RecogniserMetrics& r = *chosen;
  ImGui::TextWrapped("accuracy %s   macro-F1 %.3f   balanced accuracy %s   kappa %.3f",
                     pct(r.metrics.accuracy).c_str(), r.metrics.macroF1,
                     pct(r.metrics.balancedAccuracy).c_str(), r.metrics.kappa);
  const ClassMetrics& m = r.metrics;
  const ClassIntervals* ci = a.significance.classIntervals(r.key);
  std::vector<std::array<MetricCell, 3>> rows(r.classes.size());
  for (size_t c = 0; c < rows.size(); ++c) {
    rows[c][0] = {pct(m.precision[c]), intervalText(ci, &ClassIntervals::precision, c, true)};
    rows[c][1] = {pct(m.recall[c]), intervalText(ci, &ClassIntervals::recall, c, true)};
    if (std::isfinite(m.f1[c]))
      rows[c][2] = {fmtNumber(m.f1[c], ci ? 2 : 3),
                    intervalText(ci, &ClassIntervals::f1, c, false)};
    else
      rows[c][2] = {"-", {}};
  }
  // Intervals beside the values when every column can hold its widest text, else on hover.
  float needed = ImGui::CalcTextSize("class  samples  ").x;
  for (size_t k = 0; k < 3; ++k) {
    float widest = 0;
    for (const auto& row : rows)
      widest = std::max(widest, ImGui::CalcTextSize(row[k].joined().c_str()).x);
    needed += widest + 2 * ImGui::GetStyle().CellPadding.x;
  }
  const bool inline_intervals = needed <= width;
  if (!inline_intervals && ci) ImGui::TextDisabled("hover a value for its 95%% interval");
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersOuter |
                                ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingStretchSame;
  if (ImGui::BeginTable("classes", 5, flags, ImVec2(0, ImGui::GetContentRegionAvail().y))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    // The class and its samples as wide as they need; the metrics (with their intervals) share
    // the rest in proportion to their text ("35.4% [26, 44]", "0.25 [0.17, 0.33]").
    ImGui::TableSetupColumn("class", ImGuiTableColumnFlags_WidthFixed);
    ImGui::TableSetupColumn("samples", ImGuiTableColumnFlags_WidthFixed);
    ImGui::TableSetupColumn("precision", ImGuiTableColumnFlags_WidthStretch, 14);
    ImGui::TableSetupColumn("recall", ImGuiTableColumnFlags_WidthStretch, 14);
    ImGui::TableSetupColumn("F1", ImGuiTableColumnFlags_WidthStretch, 17);
    ImGui::TableHeadersRow();
    for (size_t c = 0; c < rows.size(); ++c) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(r.classes[c].c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%.0f", m.support[c]);
      for (const MetricCell& cell : rows[c]) {
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(inline_intervals ? cell.joined().c_str() : cell.value.c_str());
        if (!inline_intervals && !cell.interval.empty() && ImGui::IsItemHovered())
          ImGui::SetTooltip("95%% interval %s", cell.interval.c_str());
      }
    }
    ImGui::EndTable();
  }
}

// The next most important feature after `x` in the ranking.
static int otherFeature(const FeatureImportance& imp, int x) {
  for (int f : imp.ranking)
    if (f != x) return f;
  return x;
}

static bool featureCombo(const char* label, int* feature,
                         const std::vector<FeatureInfo>& features) {
  bool changed = false;
  if (ImGui::BeginCombo(label, features[size_t(*feature)].name.c_str())) {
    for (int f = 0; f < int(features.size()); ++f)
      if (ImGui::Selectable(features[size_t(f)].name.c_str(), f == *feature))
        *feature = f, changed = true;
    ImGui::EndCombo();
  }
  return changed;
}

void FeaturesView::drawScatter(const ViewContext& ctx, const Analysis& a, int feature, float width,
                               float height) {
  const Explanation& e = a.explanation;
  const FeatureImportance* imp = gestures_ && e.gestureImportance ? &*e.gestureImportance
                                 : e.affectImportance             ? &*e.affectImportance
                                                                  : &*e.gestureImportance;
  const int n = int(e.features.size());
  int fx = scatterX_ >= 0 && scatterX_ < n ? scatterX_ : feature;
  int fy = scatterY_ >= 0 && scatterY_ < n ? scatterY_ : otherFeature(*imp, fx);
  ImGui::BeginChild("scatter", ImVec2(width, height), false);
  const float s = ctx.scale;
  ImGui::SetNextItemWidth(width * 0.5f - 24 * s);
  if (featureCombo("x##scatter", &fx, e.features)) scatterX_ = fx;
  ImGui::SameLine();
  ImGui::SetNextItemWidth(width * 0.5f - 24 * s);
  if (featureCombo("y##scatter", &fy, e.features)) scatterY_ = fy;
  const bool byGesture = imp == (e.gestureImportance ? &*e.gestureImportance : nullptr);
  if (scatter_.featureX != fx || scatter_.featureY != fy || scatter_.byGesture != byGesture ||
      scatter_.points.empty())
    scatter_ = featureScatter(a, fx, fy, byGesture);
  const ImVec2 o = ImGui::GetCursorScreenPos(), avail = ImGui::GetContentRegionAvail();
  DrawListCanvas canvas(ImGui::GetWindowDrawList(), !ctx.screenshot);
  const int hovered = drawFeatureScatter(
      canvas, o, ImVec2(o.x + avail.x, o.y + avail.y), scatter_, e.features[size_t(fx)].name,
      e.features[size_t(fy)].name, -1,
      byGesture ? "Two features by gesture" : "Two features by emotion", s, &scatterScreen_);
  if (hovered >= 0 && !ctx.screenshot && ImGui::IsWindowHovered()) {
    const ScatterPoint& p = scatter_.points[size_t(hovered)];
    const std::string none = "-";
    auto name = [&](const std::vector<std::string>& v, int i) -> const std::string& {
      return i >= 0 && size_t(i) < v.size() ? v[size_t(i)] : none;
    };
    ImGui::BeginTooltip();
    ImGui::Text("trial %d: %s, emotion %s, gesture %s", p.trial,
                name(scatter_.participants, p.participant).c_str(),
                name(scatter_.emotions, p.emotion).c_str(),
                name(scatter_.gestures, p.gesture).c_str());
    ImGui::Text("%s = %.4g, %s = %.4g", e.features[size_t(fx)].name.c_str(), p.x,
                e.features[size_t(fy)].name.c_str(), p.y);
    ImGui::TextDisabled("click: open this trial in the FSR map");
    ImGui::EndTooltip();
    if (ImGui::IsMouseClicked(0) && ctx.commands) {
      ctx.commands->push(SelectTrialCommand{p.trial});
      ctx.commands->push(SelectTabCommand{"fsr_map"});
    }
  }
  ImGui::Dummy(avail);
  ImGui::EndChild();
}

void FeaturesView::drawParticipantImportance(const Analysis& a, float width, float height,
                                             float scale, bool screenshot) {
  const Explanation& e = a.explanation;
  ImGui::BeginChild("participant_importance", ImVec2(width, height), false);
  ImGui::PushFont(fonts().bold);
  ImGui::TextUnformatted("Importance per participant (individual models)");
  ImGui::PopFont();
  if (!e.affectImportance || e.participantImportance.permutation.empty()) {
    ImGui::TextDisabled("not available");
    ImGui::EndChild();
    return;
  }
  // Rows: participants; columns: the 10 features most important over everyone.
  const int cols = std::min<int>(10, int(e.affectImportance->ranking.size()));
  std::vector<int> rows;
  double hi = 1e-9;
  for (size_t p = 0; p < e.participantImportance.permutation.size(); ++p)
    if (!e.participantImportance.permutation[p].empty()) {
      rows.push_back(int(p));
      for (int k = 0; k < cols; ++k)
        hi = std::max(
            hi,
            e.participantImportance.permutation[p][size_t(e.affectImportance->ranking[size_t(k)])]);
    }
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 o = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  ImGui::PushFont(fonts().small);
  const float labelW = 48 * scale, line = ImGui::GetTextLineHeight();
  // Column labels written upwards, as tall as the longest name (at most 40% of the pane).
  float headH = line;
  for (int k = 0; k < cols; ++k)
    headH = std::max(
        headH,
        ImGui::CalcTextSize(e.features[size_t(e.affectImportance->ranking[size_t(k)])].name.c_str())
                .x +
            4 * scale);
  headH = std::min(headH, avail.y * 0.4f);
  const float cw = (avail.x - labelW) / float(std::max(1, cols));
  const float rh = std::max(2.0f, (avail.y - headH) / float(std::max<size_t>(1, rows.size())));
  for (int k = 0; k < cols; ++k) {
    const std::string& name = e.features[size_t(e.affectImportance->ranking[size_t(k)])].name;
    const float x = o.x + labelW + (float(k) + 0.5f) * cw;
    std::string shown = name;  // shortened to the header's height (the tooltip has it whole)
    if (ImGui::CalcTextSize(shown.c_str()).x > headH - 4 * scale) {
      while (shown.size() > 3 && ImGui::CalcTextSize((shown + "..").c_str()).x > headH - 4 * scale)
        shown.pop_back();
      shown += "..";
    }
    const float w = ImGui::CalcTextSize(shown.c_str()).x;
    drawTextVertical(dl, ImVec2(x, o.y + headH - 2 * scale - w / 2), palette::text, shown.c_str());
  }
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  for (size_t r = 0; r < rows.size(); ++r) {
    const float y = o.y + headH + float(r) * rh;
    if (rh >= line)
      dl->AddText(ImVec2(o.x, y), palette::muted, e.participants[size_t(rows[r])].id.c_str());
    for (int k = 0; k < cols; ++k) {
      const int f = e.affectImportance->ranking[size_t(k)];
      const double v = e.participantImportance.permutation[size_t(rows[r])][size_t(f)];
      const ImVec2 c0(o.x + labelW + float(k) * cw, y), c1(c0.x + cw - 1, y + rh - 1);
      dl->AddRectFilled(c0, c1, colourViridis(float(std::max(0.0, v) / hi)));
      if (!screenshot && ImGui::IsWindowHovered() && mouse.x >= c0.x && mouse.x < c1.x &&
          mouse.y >= c0.y && mouse.y < c1.y)
        ImGui::SetTooltip("%s, %s: permutation importance %.4f",
                          e.participants[size_t(rows[r])].id.c_str(),
                          e.features[size_t(f)].name.c_str(), v);
    }
  }
  ImGui::PopFont();
  ImGui::Dummy(avail);
  ImGui::EndChild();
}

}  // namespace ta::views
