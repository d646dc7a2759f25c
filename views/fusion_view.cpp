#include "views/fusion_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "views/canvas_imgui.hpp"
#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {

namespace {

// The slider and the accuracies at the current alpha.
void drawAlphaControls(const ViewContext& ctx, const FusionSweep& sw, double alpha,
                       double recogniser, double oracle) {
  float value = float(alpha);
  ImGui::PushFont(fonts().bold);
  ImGui::TextUnformatted("alpha");
  ImGui::PopFont();
  ImGui::SameLine();
  ImGui::SetNextItemWidth(std::min(420 * ctx.scale, ImGui::GetContentRegionAvail().x * 0.5f));
  if (ImGui::SliderFloat("##alpha", &value, 0.0f, 1.0f, "%.2f"))
    ctx.commands->push(SetAlphaCommand{double(value)});
  ImGui::SameLine();
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextWrapped("1 = direct affect recognition, 0 = affect from gestures only");
  ImGui::PopStyleColor();
  char at[64], withRf[64], withOracle[64], direct[64];
  std::snprintf(at, sizeof at, "At alpha = %.2f:", alpha);
  std::snprintf(withRf, sizeof withRf, "with RF gestures %.1f%%", 100 * recogniser);
  std::snprintf(withOracle, sizeof withOracle, "with the gesture oracle %.1f%%", 100 * oracle);
  std::snprintf(direct, sizeof direct, "direct %.1f%%", 100 * sw.directAccuracy);
  textPhrases({std::string(at) + "  " + withRf, withOracle, direct});
  char bestRf[64], bestOracle[64];
  std::snprintf(bestRf, sizeof bestRf, "Best: RF gestures %.1f%% at alpha %.1f",
                100 * sw.bestAccuracyRecogniser, sw.bestAlphaRecogniser);
  std::snprintf(bestOracle, sizeof bestOracle, "oracle %.1f%% at alpha %.1f",
                100 * sw.bestAccuracyOracle, sw.bestAlphaOracle);
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  textPhrases({bestRf, bestOracle}, ";  ");
  ImGui::PopStyleColor();
}

}  // namespace

PlotArea drawFusionCurve(Canvas& canvas, ImVec2 min, ImVec2 max, const FusionSweep& sw,
                         double alpha, double rfAccuracy, double oracle, float scale) {
  double lo = 1, hi = 0;
  for (double v : sw.recogniserAccuracy)
    lo = std::min(lo, v), hi = std::max(hi, v);
  for (double v : sw.oracleAccuracy)
    lo = std::min(lo, v), hi = std::max(hi, v);
  lo = std::min(lo, rfAccuracy), hi = std::max(hi, std::max(rfAccuracy, oracle));
  const double pad = std::max(0.01, 0.1 * (hi - lo));
  Axis xa{0, 1, "alpha (weight of direct affect recognition)"};
  xa.ticks = {0, 0.2, 0.4, 0.6, 0.8, 1.0};
  Axis ya{100 * std::max(0.0, lo - pad), 100 * std::min(1.0, hi + pad), "accuracy", "%"};
  Chart chart(canvas, min, max, xa, ya, scale, "Fused affect accuracy against alpha (Fig. 12)");
  chart.drawAxes();
  std::vector<double> rec, orc;
  for (double v : sw.recogniserAccuracy)
    rec.push_back(100 * v);
  for (double v : sw.oracleAccuracy)
    orc.push_back(100 * v);
  const float direct = float(chart.yToScreen(100 * sw.directAccuracy));
  for (float x = chart.plotMin().x; x < chart.plotMax().x; x += 8 * scale)
    canvas.line({x, direct}, {std::min(x + 4 * scale, chart.plotMax().x), direct}, palette::direct,
                1.2f * scale);
  chart.polyline(sw.alphas, orc, palette::oracle, 2.2f * scale, true);
  chart.polyline(sw.alphas, rec, palette::recogniser, 2.2f * scale, true);
  const float cx = float(chart.xToScreen(alpha));
  canvas.line({cx, chart.plotMin().y}, {cx, chart.plotMax().y}, palette::accent, 1.5f * scale);
  canvas.circle(toPoint(chart.toScreen(alpha, 100 * rfAccuracy)), 6 * scale, palette::accent, 16,
                2 * scale);
  canvas.circle(toPoint(chart.toScreen(alpha, 100 * oracle)), 6 * scale, palette::accent, 16,
                2 * scale);
  canvas.pushFont(FontRole::Small);
  {
    const std::vector<LegendItem> items = {{"RF gesture recogniser", palette::recogniser, true},
                                           {"gesture oracle", palette::oracle, true},
                                           {"direct (alpha = 1)", palette::direct, true}};
    const float maxW = chart.plotMax().x - chart.plotMin().x - 12 * scale;
    const ImVec2 size = drawLegend(canvas, ImVec2(0, 0), items, scale, maxW, true);
    drawLegend(canvas,
               ImVec2(chart.plotMin().x + 6 * scale, chart.plotMax().y - size.y - 6 * scale), items,
               scale, maxW);
  }
  canvas.popFont();
  return {chart.plotMin(), chart.plotMax()};
}

namespace {

// Fig. 12 on screen; the sweep's values nearest the mouse in a tooltip.
void drawAccuracyCurves(const ViewContext& ctx, const FusionSweep& sw, double alpha,
                        double recogniser, double oracle, ImVec2 o, ImVec2 size) {
  DrawListCanvas canvas(ImGui::GetWindowDrawList());
  const PlotArea plot = drawFusionCurve(canvas, o, ImVec2(o.x + size.x, o.y + size.y), sw, alpha,
                                        recogniser, oracle, ctx.scale);
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  if (ctx.screenshot || sw.alphas.empty() || !ImGui::IsWindowHovered() || mouse.x < plot.min.x ||
      mouse.x > plot.max.x || mouse.y < plot.min.y || mouse.y > plot.max.y)
    return;
  const double at = (mouse.x - plot.min.x) / std::max(1.0f, plot.max.x - plot.min.x);
  size_t k = 0;
  for (size_t i = 1; i < sw.alphas.size(); ++i)
    if (std::abs(sw.alphas[i] - at) < std::abs(sw.alphas[k] - at)) k = i;
  ImGui::BeginTooltip();
  ImGui::Text("alpha %.2f", sw.alphas[k]);
  ImGui::Text("RF gestures %.1f%%, oracle %.1f%%, direct %.1f%%", 100 * sw.recogniserAccuracy[k],
              100 * sw.oracleAccuracy[k], 100 * sw.directAccuracy);
  ImGui::EndTooltip();
}

// Per-emotion recall at this alpha against direct recognition: where fusion helps.
void drawRecallBars(const ViewContext& ctx, const Analysis& a, const FusionResult& fused, ImVec2 o,
                    ImVec2 size) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const int classes = int(a.emotions.size());
  std::vector<double> fusedRecall(classes, 0), directRecall(classes, 0), count(classes, 0);
  const FusionResult d = fuse(a.fusion, 1.0, GestureSource::Recogniser);
  for (size_t k = 0; k < a.fusion.truth.size(); ++k) {
    const int t = a.fusion.truth[k];
    if (t < 0 || t >= classes || fused.decided[k] < 0) continue;
    count[t] += 1;
    fusedRecall[t] += fused.decided[k] == t;
    directRecall[t] += d.decided[k] == t;
  }
  Axis bx{-0.5, classes - 0.5};
  bx.grid = false;
  double top = 10;
  for (int e = 0; e < classes; ++e)
    if (count[e] > 0) {
      fusedRecall[e] *= 100 / count[e], directRecall[e] *= 100 / count[e];
      top = std::max(top, std::max(fusedRecall[e], directRecall[e]));
    }
  Axis by{0, std::min(100.0, top * 1.15), "recall", "%"};
  Chart bars(dl, o, ImVec2(o.x + size.x, o.y + size.y), bx, by, ctx.scale,
             "Recall per emotion at this alpha");
  std::vector<std::string> cats;
  for (const Emotion& e : a.emotions)
    cats.push_back(e.code);
  bars.drawAxes(cats);
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  const bool hover = !ctx.screenshot && ImGui::IsWindowHovered();
  for (int e = 0; e < classes; ++e) {
    if (count[e] == 0) continue;
    dl->AddRectFilled(bars.toScreen(e - 0.38, directRecall[e]), bars.toScreen(e - 0.02, 0),
                      palette::direct);
    dl->AddRectFilled(bars.toScreen(e + 0.02, fusedRecall[e]), bars.toScreen(e + 0.38, 0),
                      palette::recogniser);
    const ImVec2 g0 = bars.toScreen(e - 0.45, by.max), g1 = bars.toScreen(e + 0.45, 0);
    if (hover && mouse.x >= g0.x && mouse.x < g1.x && mouse.y >= g0.y && mouse.y < g1.y) {
      ImGui::BeginTooltip();
      ImGui::Text("%s %s: direct %.1f%%, fused %.1f%% (%.0f trials)", a.emotions[e].code.c_str(),
                  a.emotions[e].name.c_str(), directRecall[e], fusedRecall[e], count[e]);
      ImGui::EndTooltip();
    }
  }
  ImGui::PushFont(fonts().small);
  drawLegend(dl, ImVec2(bars.plotMin().x + 6 * ctx.scale, bars.plotMin().y + 4 * ctx.scale),
             {{"direct", palette::direct}, {"fused (RF gestures)", palette::recogniser}},
             ctx.scale);
  ImGui::PopFont();
}

}  // namespace

void FusionView::draw(const ViewContext& ctx) {
  const Analysis* a = ctx.analysis.get();
  if (!a) {
    drawNoAnalysis("Fusion", ctx.training,
                   "Training... the fusion curves appear when it finishes.");
    return;
  }
  if (a->fusion.empty() || !a->sweep) {
    drawMessage("Fusion is not available",
                a->fusionAbsentReason.empty()
                    ? "Fusion needs affect and gesture labels and a survey of gesture ratings."
                    : a->fusionAbsentReason);
    return;
  }
  drawParticipantBanner(ctx);
  const FusionSweep& sw = *a->sweep;
  const double alpha = std::clamp(ctx.ui->alpha, 0.0, 1.0);
  // Re-fused from the cache at the current alpha: O(n E), cheap enough for every frame.
  const FusionResult rf = fuse(a->fusion, alpha, GestureSource::Recogniser);
  const double oracle = fusedAccuracy(a->fusion, alpha, GestureSource::Oracle);
  drawAlphaControls(ctx, sw, alpha, rf.accuracy, oracle);

  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const bool recall = avail.x >= 700 * ctx.scale;  // narrow: the curves only
  const float chartW = recall ? avail.x * 0.58f : avail.x;
  const ImVec2 o = ImGui::GetCursorScreenPos();
  drawAccuracyCurves(ctx, sw, alpha, rf.accuracy, oracle, o, ImVec2(chartW, avail.y - 4));
  if (recall)
    drawRecallBars(ctx, *a, rf, ImVec2(o.x + chartW + 12 * ctx.scale, o.y),
                   ImVec2(avail.x - chartW - 12 * ctx.scale, avail.y - 4));
  ImGui::Dummy(ImVec2(avail.x, avail.y - 4));
}

}  // namespace ta::views
