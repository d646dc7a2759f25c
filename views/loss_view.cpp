#include "views/loss_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "views/canvas_imgui.hpp"
#include "views/chart.hpp"
#include "views/glossary.hpp"
#include "views/style.hpp"

namespace ta::views {

void drawNearMissChart(Canvas& canvas, ImVec2 min, ImVec2 max, const std::vector<NearMiss>& bars,
                       const std::vector<Emotion>& emotions, const char* title, float scale,
                       bool tooltips) {
  static const char* keys[5] = {"LE", "LE2", "LC", "LV", "LA"};
  const NearMiss* series[5] = {};
  for (const NearMiss& nm : bars)
    for (int k = 0; k < 5; ++k)
      if (nm.key == keys[k]) series[k] = &nm;
  double lo = 0, hi = 10;
  for (const NearMiss* s : series)
    if (s)
      for (double v : s->bar)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  const double pad = 0.08 * (hi - lo);
  const int n = int(emotions.size());
  Axis xa{-0.5, n - 0.5};
  xa.grid = false;
  Axis ya{lo < 0 ? lo - pad : 0, hi + pad, "RF - freq. (points)"};
  Chart chart(canvas, min, max, xa, ya, scale, title);
  std::vector<std::string> cats;
  for (const Emotion& e : emotions)
    cats.push_back(e.code);
  chart.drawAxes(cats);
  const double groupWidth = 0.8, barWidth = groupWidth / 5;
  Point mouse;
  tooltips = tooltips && canvas.mouse(&mouse);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 5; ++k) {
      if (!series[k] || i >= int(series[k]->bar.size())) continue;
      const double v = series[k]->bar[i];
      const double x0 = i - groupWidth / 2 + k * barWidth;
      if (!std::isfinite(v)) {
        const ImVec2 p = chart.toScreen(x0 + barWidth / 2, 0);
        canvas.text({p.x - 3, p.y - 14 * scale}, palette::muted, "-", FontRole::Small);
        continue;
      }
      ImVec2 a = chart.toScreen(x0 + barWidth * 0.08, std::max(0.0, v));
      ImVec2 b = chart.toScreen(x0 + barWidth * 0.92, std::min(0.0, v));
      canvas.rectFilled(toPoint(a), toPoint(b), palette::losses[k]);
      if (tooltips && mouse.x >= a.x && mouse.x < b.x && mouse.y >= a.y - 2 && mouse.y < b.y + 2) {
        ImGui::BeginTooltip();
        ImGui::Text("%s %s, %s", emotions[i].code.c_str(), emotions[i].name.c_str(),
                    lossLabel(keys[k]).c_str());
        ImGui::Text("RF decrease vs L_D: %.1f%%", series[k]->classifierDecrease[i]);
        ImGui::Text("class-frequency decrease: %.1f%%", series[k]->classFrequencyDecrease[i]);
        ImGui::Text("bar: %+.1f points", v);
        ImGui::EndTooltip();
      }
    }
  std::vector<LegendItem> legend;
  for (int k = 0; k < 5; ++k)
    legend.push_back({lossLabel(keys[k]), palette::losses[k]});
  canvas.pushFont(FontRole::Small);
  drawLegend(canvas, ImVec2(chart.plotMin().x + 6 * scale, chart.plotMin().y + 4 * scale), legend,
             scale);
  canvas.popFont();
}

void LossView::draw(const ViewContext& ctx) {
  const Analysis* a = ctx.analysis.get();
  if (!a) {
    drawNoAnalysis("Loss charts", ctx.training, "Training... the charts appear when it finishes.");
    return;
  }
  if (!a->grid) {
    drawMessage("Loss charts need the 9-emotion affect grid",
                a->gridAbsentReason.empty()
                    ? "This study's emotions have no affect-grid coordinates."
                    : a->gridAbsentReason);
    return;
  }
  drawParticipantBanner(ctx);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  // Narrow (the dashboard's quarter): the charts only; the table needs room.
  const bool withTable = avail.x >= 760 * ctx.scale;
  const float tableWidth =
      withTable ? std::clamp(avail.x * 0.40f, 330 * ctx.scale, 520 * ctx.scale) : 0.0f;
  const float chartWidth =
      withTable ? avail.x - tableWidth - ImGui::GetStyle().ItemSpacing.x : avail.x;
  drawCharts(ctx, *a, ImVec2(chartWidth, avail.y));
  if (!withTable) return;
  ImGui::SameLine();
  ImGui::BeginChild("table", ImVec2(0, avail.y), false);
  drawTable(ctx, *a);
  ImGui::EndChild();
}

void LossView::drawCharts(const ViewContext& ctx, const Analysis& a, ImVec2 size) {
  const AffectGridResults& g = *a.grid;
  const bool tooltips = !ctx.screenshot && ImGui::IsWindowHovered(ImGuiHoveredFlags_ChildWindows);
  ImGui::BeginChild("charts", size, false, ImGuiWindowFlags_NoScrollbar);
  DrawListCanvas canvas(ImGui::GetWindowDrawList(), true);
  const ImVec2 o = ImGui::GetCursorScreenPos();
  const bool indiv = !g.nearMissIndividual.empty();
  const float h = indiv ? size.y / 2 : size.y;
  const std::string& who = ctx.participantShown;
  drawNearMissChart(canvas, o, ImVec2(o.x + size.x, o.y + h - 4 * ctx.scale), g.nearMissPooled,
                    a.emotions,
                    who.empty() ? "Near misses, all participants pooled"
                                : ("Near misses, " + who + ", pooled models").c_str(),
                    ctx.scale, tooltips);
  if (indiv)
    drawNearMissChart(canvas, ImVec2(o.x, o.y + h), ImVec2(o.x + size.x, o.y + size.y - 4),
                      g.nearMissIndividual, a.emotions,
                      who.empty() ? "Near misses, individual participants"
                                  : ("Near misses, " + who + "'s own model").c_str(),
                      ctx.scale, tooltips);
  ImGui::Dummy(ImVec2(size.x, size.y - 8));
  ImGui::EndChild();
}

// The loss of the table is the sidebar's loss (one selection, SelectLossCommand).
int LossView::drawLossChoice(const ViewContext& ctx, const AffectGridResults& g) {
  int chosen = 0;
  for (int i = 0; i < int(g.losses.size()); ++i)
    if (g.losses[i].key == ctx.ui->lossKey) chosen = i;
  auto label = [&](int i) { return lossLabel(g.losses[i].key) + "  " + g.losses[i].name; };
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.6f);
  if (ImGui::BeginCombo("loss", label(chosen).c_str())) {
    for (int i = 0; i < int(g.losses.size()); ++i) {
      if (ImGui::Selectable(label(i).c_str(), i == chosen))
        ctx.commands->push(SelectLossCommand{g.losses[i].key});
      explainLastItem(lossExplanation(g.losses[i].key));
    }
    ImGui::EndCombo();
  }
  explainLastItem(lossExplanation(g.losses[chosen].key));
  return chosen;
}

void LossView::drawTable(const ViewContext& ctx, const Analysis& a) {
  const AffectGridResults& g = *a.grid;
  ImGui::PushFont(fonts().bold);
  ImGui::TextUnformatted("Expected loss per emotion");
  ImGui::PopFont();
  if (g.losses.empty() || g.pooled.empty()) {
    ImGui::TextDisabled("no loss tables");
    return;
  }
  const int chosen = drawLossChoice(ctx, g);
  const LossTable& pt = g.pooled[std::min<size_t>(size_t(chosen), g.pooled.size() - 1)];
  const LossTable* it =
      g.individual.size() > size_t(chosen) ? &g.individual[size_t(chosen)] : nullptr;
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerH |
                                ImGuiTableFlags_BordersOuter | ImGuiTableFlags_SizingStretchSame;
  if (ImGui::BeginTable("losses", 6, flags)) {
    ImGui::TableSetupColumn("emotion", ImGuiTableColumnFlags_WidthStretch, 2.2f);
    ImGui::TableSetupColumn("pooled");
    ImGui::TableSetupColumn("indiv.");
    ImGui::TableSetupColumn("freq.");
    ImGui::TableSetupColumn("chance");
    ImGui::TableSetupColumn("worst");
    ImGui::TableHeadersRow();
    auto cell = [](double v, bool defined, bool best) {
      ImGui::TableNextColumn();
      if (!defined || !std::isfinite(v)) {
        ImGui::TextDisabled("n/a");
        noteMessage("n/a");
        return;
      }
      if (best) ImGui::PushFont(fonts().bold);
      ImGui::Text("%.3f", v);
      if (best) ImGui::PopFont();
    };
    const int n = int(pt.classifier.perClass.size());
    for (int i = 0; i <= n; ++i) {
      const bool avg = i == n;
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      if (avg)
        ImGui::TextUnformatted("average");
      else
        ImGui::Text("%s %s", a.emotions[i].code.c_str(), a.emotions[i].name.c_str());
      auto get = [&](const ExpectedLosses& e) { return avg ? e.average : e.perClass[i]; };
      auto has = [&](const ExpectedLosses& e) {
        return avg ? e.classesWithSamples > 0 : (i < int(e.hasSamples.size()) && e.hasSamples[i]);
      };
      const double rf = get(pt.classifier);
      const double cf = get(pt.classFrequency);
      cell(rf, has(pt.classifier), std::isfinite(rf) && rf < cf);
      if (it)
        cell(get(it->classifier), has(it->classifier), false);
      else
        cell(NAN, false, false);
      cell(cf, has(pt.classifier), false);
      cell(get(pt.chance), has(pt.classifier), false);
      cell(get(pt.worstCase), has(pt.classifier), false);
    }
    ImGui::EndTable();
  }
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextWrapped(
      "Expected loss L_i = sum_j L(e_j; e_i) P(e_j; e_i); 0 is perfect, 1 the largest loss. "
      "Columns: the forest pooled and individual, then the baselines class frequency, chance "
      "and worst case. "
      "Bold: the forest beats the class-frequency baseline. Bars on the left: how much more the "
      "forest's errors shrink under a graded loss than the baseline's do; high bars mean its "
      "mistakes are near misses on the affect grid.");
  ImGui::PopStyleColor();
}

}  // namespace ta::views
