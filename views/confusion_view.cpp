#include "views/confusion_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "views/canvas_imgui.hpp"
#include "views/chart.hpp"
#include "views/glossary.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

ImU32 textOn(float p) {
  return p > 0.55f ? IM_COL32(255, 255, 255, 255) : palette::text;
}

// Whether a grid cell is large enough for its percentage in the small font.
bool numbersFit(float cell, float scale) {
  return cell > 17 * scale;
}

// An emotion's name as wide as `width` allows in the current font: the name, else the code and
// as much of the name as fits with an ellipsis, else the code (so neighbouring blocks' names
// never touch).
std::string fittedName(const Canvas& canvas, const Emotion& e, float width) {
  if (canvas.textSize(e.name).x <= width || e.code.empty()) return e.name;
  for (size_t n = e.name.size(); n >= 3; --n) {
    const std::string s = e.code + " " + e.name.substr(0, n - 1) + ".";
    if (canvas.textSize(s).x <= width) return s;
  }
  return e.code;
}

}  // namespace

// One Fig. 10 panel. `counts` (pooled only) gives counts in the tooltip.
void drawGridPanel(Canvas& canvas, ImVec2 min, float side, const ConfusionGrid& grid,
                   const std::vector<Emotion>& emotions, const Eigen::MatrixXd* counts,
                   const char* title, float scale, bool tooltips) {
  const float line = canvas.fontSize();
  canvas.textCentred({min.x + side / 2, min.y + line / 2}, palette::text, title, FontRole::Bold);
  const float top = min.y + line * 1.4f;
  const float gap = std::max(3.0f, side * 0.025f);
  // Room under each block for its emotion's name.
  const bool names = side > 200 * scale;
  const float labelH = names ? canvas.fontSize(FontRole::Small) + 2 : 0.0f;
  const float gapY = gap + labelH;
  const float block = std::min((side - 2 * gap) / 3, (side - 2 * gapY - labelH) / 3);
  const float cell = block / 3;
  // Emotion (class index) at a grid position.
  int at[3][3];
  for (auto& r : at)
    std::fill(std::begin(r), std::end(r), -1);
  for (int i = 0; i < int(emotions.size()); ++i) {
    const int r = gridRow(emotions[i]), c = gridCol(emotions[i]);
    if (r >= 0 && r < 3 && c >= 0 && c < 3) at[r][c] = i;
  }
  Point mouse;
  tooltips = tooltips && canvas.mouse(&mouse);
  for (int br = 0; br < 3; ++br)
    for (int bc = 0; bc < 3; ++bc) {
      const ImVec2 b0(min.x + bc * (block + gap), top + br * (block + gapY));
      const int truth = at[br][bc];
      for (int cr = 0; cr < 3; ++cr)
        for (int cc = 0; cc < 3; ++cc) {
          const double p = grid.cells(3 * br + cr, 3 * bc + cc);
          const ImVec2 c0(b0.x + cc * cell, b0.y + cr * cell);
          const ImVec2 c1(c0.x + cell, c0.y + cell);
          canvas.rectFilled(
              toPoint(c0), toPoint(c1),
              std::isfinite(p) ? colourBlues(float(p)) : IM_COL32(235, 235, 235, 255));
          if (numbersFit(cell, scale) && std::isfinite(p)) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "%.0f", 100 * p);
            canvas.pushFont(FontRole::Small);
            canvas.textCentred({(c0.x + c1.x) / 2, (c0.y + c1.y) / 2}, textOn(float(p)), buf);
            canvas.popFont();
          }
          if (tooltips && mouse.x >= c0.x && mouse.x < c1.x && mouse.y >= c0.y && mouse.y < c1.y) {
            canvas.rect(toPoint(c0), toPoint(c1), palette::accent, 2);
            const int decided = at[cr][cc];
            ImGui::BeginTooltip();
            if (truth >= 0 && decided >= 0) {
              ImGui::Text("true %s (%s)  ->  decided %s (%s)", emotions[truth].name.c_str(),
                          emotions[truth].code.c_str(), emotions[decided].name.c_str(),
                          emotions[decided].code.c_str());
              if (std::isfinite(p))
                ImGui::Text("P = %.3f", p);
              else
                ImGui::TextUnformatted("no samples of the true emotion");
              if (counts && truth < counts->rows() && decided < counts->cols())
                ImGui::Text("%.0f of %.0f samples", (*counts)(truth, decided),
                            counts->row(truth).sum());
            } else {
              ImGui::TextUnformatted("no emotion at this grid position");
            }
            ImGui::EndTooltip();
          }
        }
      canvas.rect(toPoint(b0), {b0.x + block, b0.y + block}, palette::axis);
      if (truth >= 0 && !std::isfinite(grid.cells(3 * br, 3 * bc))) {
        // A class without samples has no row to shade: say so in its block.
        canvas.pushFont(FontRole::Small);
        canvas.textCentred({b0.x + block / 2, b0.y + block / 2}, palette::muted,
                           block > 60 * scale ? "no samples" : "n/a");
        canvas.popFont();
        noteMessage("no samples of " + emotions[truth].name);
      }
      if (truth >= 0 && names) {
        canvas.pushFont(FontRole::Small);
        canvas.text({b0.x + 2, b0.y + block + 1}, palette::muted,
                    fittedName(canvas, emotions[truth], block + gap * 0.5f - 4));
        canvas.popFont();
      }
    }
  const float bottom = top + side;
  canvas.pushFont(FontRole::Small);
  canvas.textCentred({min.x + side / 2, bottom + line * 0.9f}, palette::muted,
                     "valence: negative  ->  positive");
  canvas.textVertical({min.x - line * 0.7f, top + side / 2}, palette::muted,
                      "arousal: low  ->  high");
  canvas.popFont();
}

int labelStride(float cell, float lineHeight) {
  if (cell <= 0) return 1;
  return std::max(1, int(std::ceil(lineHeight * 0.95f / cell)));
}

void drawConfusionMatrix(const char* id, const Eigen::MatrixXd& probabilities,
                         const Eigen::MatrixXd& counts, const std::vector<std::string>& labels,
                         ImVec2 size, float scale, bool tooltips) {
  const int n = int(probabilities.rows());
  if (n == 0) return;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::PushFont(n > 12 ? fonts().small : fonts().regular);
  float labelWidth = 0;
  for (const auto& l : labels)
    labelWidth = std::max(labelWidth, ImGui::CalcTextSize(l.c_str()).x);
  const float line = ImGui::GetTextLineHeight();
  const float side = std::max(
      40.0f, std::min(size.x - labelWidth - 3 * line - 60 * scale, size.y - labelWidth - 2 * line));
  const float cell = side / n;
  const ImVec2 m0(origin.x + labelWidth + 2 * line, origin.y + line * 0.5f);
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  int hr = -1, hc = -1;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double p = probabilities(r, c);
      const ImVec2 c0(m0.x + c * cell, m0.y + r * cell), c1(c0.x + cell, c0.y + cell);
      dl->AddRectFilled(c0, c1,
                        std::isfinite(p) ? colourBlues(float(p)) : IM_COL32(235, 235, 235, 255));
      if (cell > 30 * scale && std::isfinite(p)) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "%.0f", 100 * p);
        drawTextCentred(dl, ImVec2((c0.x + c1.x) / 2, (c0.y + c1.y) / 2), textOn(float(p)), buf);
      }
      if (tooltips && mouse.x >= c0.x && mouse.x < c1.x && mouse.y >= c0.y && mouse.y < c1.y)
        hr = r, hc = c;
    }
  dl->AddRect(m0, ImVec2(m0.x + side, m0.y + side), palette::axis);
  // Cells lower than a line of text: every k-th label, so that none overlaps; the hovered
  // cell's row and column are labelled too (in the accent colour) and the tooltip names both.
  const int every = labelStride(cell, line);
  for (int i = 0; i < n && i < int(labels.size()); ++i) {
    const bool hovered = i == hr || i == hc;
    if (i % every != 0 && !hovered) continue;
    const ImVec2 ts = ImGui::CalcTextSize(labels[i].c_str());
    if (i % every == 0 || i == hr)
      dl->AddText(ImVec2(m0.x - ts.x - 4, m0.y + (i + 0.5f) * cell - ts.y / 2),
                  i == hr ? palette::accent : palette::text, labels[i].c_str());
    if (i % every == 0 || i == hc)
      drawTextVertical(dl, ImVec2(m0.x + (i + 0.5f) * cell, m0.y + side + 4 + ts.x / 2),
                       i == hc ? palette::accent : palette::text, labels[i].c_str());
  }
  drawTextVertical(dl, ImVec2(origin.x + line * 0.5f, m0.y + side / 2), palette::muted, "true");
  char caption[64];
  if (every > 1)
    std::snprintf(caption, sizeof caption, "decided (every %s label; hover a cell)",
                  every == 2   ? "2nd"
                  : every == 3 ? "3rd"
                               : (std::to_string(every) + "th").c_str());
  else
    std::snprintf(caption, sizeof caption, "decided");
  drawTextCentred(dl, ImVec2(m0.x + side / 2, m0.y + side + labelWidth + line * 0.9f),
                  palette::muted, caption);
  drawColourBar(dl, ImVec2(m0.x + side + 12 * scale, m0.y),
                ImVec2(m0.x + side + 24 * scale, m0.y + std::min(side, 220 * scale)), colourBlues,
                "0", "1", "P(decided | true)");
  ImGui::PopFont();  // before the tooltip: a font pushed across windows unbalances draw lists
  if (hr >= 0) {
    const ImVec2 c0(m0.x + hc * cell, m0.y + hr * cell);
    dl->AddRect(c0, ImVec2(c0.x + cell, c0.y + cell), palette::accent, 0, 0, 2);
    ImGui::BeginTooltip();
    ImGui::Text("true %s -> decided %s", labels[hr].c_str(), labels[hc].c_str());
    ImGui::Text("P = %.3f", probabilities(hr, hc));
    if (counts.rows() == n)
      ImGui::Text("%.0f of %.0f samples", counts(hr, hc), counts.row(hr).sum());
    ImGui::EndTooltip();
  }
  ImGui::PushID(id);
  ImGui::Dummy(ImVec2(size.x, side + labelWidth + 2 * line));
  ImGui::PopID();
}

void ConfusionView::draw(const ViewContext& ctx) {
  const Analysis* a = ctx.analysis.get();
  if (!a) {
    drawNoAnalysis("Confusion grid", ctx.training,
                   "Training... the matrices appear when it finishes.");
    return;
  }
  drawParticipantBanner(ctx);
  drawModeChoice(*a);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const bool tooltips = !ctx.screenshot && ImGui::IsWindowHovered(ImGuiHoveredFlags_ChildWindows);
  if (mode_ == Mode::Grid && a->grid)
    drawGrids(ctx, *a, avail, tooltips);
  else if (mode_ == Mode::FlatAffect && a->affectPooled)
    drawFlatAffect(ctx, *a, avail, tooltips);
  else if (a->gesturePooled)
    drawFlatGesture(ctx, *a, avail, tooltips);
  else
    drawMessage("No confusion matrix", a->affectAbsentReason +
                                           (a->gestureAbsentReason.empty() ? "" : "; ") +
                                           a->gestureAbsentReason);
}

void ConfusionView::drawModeChoice(const Analysis& a) {
  const bool haveGrid = a.grid.has_value();
  const bool haveAffect = a.affectPooled.has_value();
  const bool haveGesture = a.gesturePooled.has_value();
  int mode = int(mode_);
  if (!haveGrid && mode == int(Mode::Grid))
    mode = haveAffect ? int(Mode::FlatAffect) : int(Mode::FlatGesture);
  // Only what the study has: a gesture-only study (HAART) shows its gestures alone.
  if (haveGrid) {
    ImGui::RadioButton("affect grid (Fig. 10)", &mode, int(Mode::Grid));
    ImGui::SameLine();
  }
  if (haveAffect) {
    ImGui::RadioButton("emotions, flat", &mode, int(Mode::FlatAffect));
    ImGui::SameLine();
  }
  if (haveGesture) ImGui::RadioButton("gestures, flat", &mode, int(Mode::FlatGesture));
  if (haveGrid || mode != int(Mode::Grid)) mode_ = Mode(mode);
  if (!haveGrid && haveAffect) {
    ImGui::SameLine();
    ImGui::TextDisabled("(%s)", a.gridAbsentReason.empty() ? "no 9-emotion affect grid"
                                                           : a.gridAbsentReason.c_str());
  }
}

// The decided emotions follow the decision rule the analysis was run with (argmax or minimum
// expected loss): the pooled panel and its accuracy are those of that rule.
void ConfusionView::drawGrids(const ViewContext& ctx, const Analysis& a, ImVec2 avail,
                              bool tooltips) {
  const AffectGridResults& g = *a.grid;
  const bool minLoss = a.options.decision.rule == DecisionRule::MinimumExpectedLoss;
  const ConfusionGrid& pooledGrid = minLoss ? g.gridChosen : g.gridPooled;
  const Eigen::MatrixXd& pooledCounts = minLoss ? g.chosen.confusion : a.affectPooled->confusion;
  const double pooledAccuracy = minLoss ? g.chosen.accuracy : a.affectPooled->accuracy;
  // One participant's share: their decisions from the pooled models and their own model.
  const std::string& who = ctx.participantShown;
  const std::string pooledName = who.empty() ? "Pooled" : who + ", pooled";
  char t1[96], t2[96];
  if (minLoss)
    std::snprintf(t1, sizeof t1, "%s, min expected %s (%.1f%%)", pooledName.c_str(),
                  lossLabel(a.options.decision.lossKey).c_str(), 100 * pooledAccuracy);
  else
    std::snprintf(t1, sizeof t1, "%s (accuracy %.1f%%)", pooledName.c_str(), 100 * pooledAccuracy);
  if (a.affectIndividual)
    std::snprintf(t2, sizeof t2, "%s, argmax (%.1f%%)",
                  who.empty() ? "Individual average" : "Own model",
                  100 * a.affectIndividual->accuracy);
  else
    std::snprintf(t2, sizeof t2, "Individual (not computed)");
  noteMessage(t1);
  const float line = ImGui::GetTextLineHeight();
  const float barSpace = 70 * ctx.scale;
  const float gap = 2.2f * line;
  // Wide: the pooled panel large, the individual and perfect ones beside it, stacked; narrow
  // (the dashboard's quarter): the pooled panel only, large enough to read.
  const bool all = avail.x >= 640 * ctx.scale;
  const float room = avail.x - barSpace - (all ? 2 : 1) * gap;
  const float big = std::max(60.0f, std::min(all ? room * 0.64f : room, avail.y - 4.0f * line));
  const float small = std::max(40.0f, std::min(room - big, (big - 2.8f * line) / 2));
  const ImVec2 o = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  DrawListCanvas canvas(dl, true);
  drawGridPanel(canvas, ImVec2(o.x + gap, o.y), big, pooledGrid, a.emotions, &pooledCounts, t1,
                ctx.scale, tooltips);
  float right = o.x + gap + big;
  if (all) {
    const float x = o.x + 2 * gap + big;
    if (a.affectIndividual)
      drawGridPanel(canvas, ImVec2(x, o.y), small, g.gridIndividual, a.emotions, nullptr, t2,
                    ctx.scale, tooltips);
    else
      drawTextCentred(dl, ImVec2(x + small / 2, o.y + small / 2), palette::muted,
                      a.affectIndividualAbsentReason.empty()
                          ? "individual CV was not run"
                          : a.affectIndividualAbsentReason.c_str());
    drawGridPanel(canvas, ImVec2(x, o.y + small + 2.8f * line), small, g.gridPerfect, a.emotions,
                  nullptr, "Perfect classifier", ctx.scale, tooltips);
    right = x + small;
  }
  const float top = o.y + line * 1.4f;
  drawColourBar(dl, ImVec2(right + 14 * ctx.scale, top),
                ImVec2(right + 26 * ctx.scale, top + big * 0.8f), colourBlues, "0", "1",
                "P(decided | true)");
  ImGui::Dummy(ImVec2(avail.x, big + 3.2f * line));
  const bool numbers = numbersFit(big / 9.5f, ctx.scale);
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextWrapped(
      "Each block is a true emotion at its place on the affect grid (valence left to right, "
      "arousal bottom to top); its 9 cells are the decided emotions at their places, shaded by "
      "the fraction of that emotion's samples%s. Dark cells off the block's own position near "
      "it are near misses.",
      numbers ? " (numbers in %)" : "");
  ImGui::PopStyleColor();
}

void ConfusionView::drawFlatAffect(const ViewContext& ctx, const Analysis& a, ImVec2 avail,
                                   bool tooltips) {
  const CvResult& cv = *a.affectPooled;
  std::vector<std::string> labels;
  for (const Emotion& e : a.emotions)
    labels.push_back(e.code + " " + e.name);
  const bool both = a.affectIndividual.has_value();
  ImGui::BeginGroup();
  ImGui::Text("%s, accuracy %.1f%%",
              ctx.participantShown.empty() ? "Pooled" : (ctx.participantShown + ", pooled").c_str(),
              100 * cv.accuracy);
  drawConfusionMatrix("pooled", cv.rowNormalised, cv.confusion, labels,
                      ImVec2(both ? avail.x / 2 : avail.x, avail.y - 2 * ImGui::GetFrameHeight()),
                      ctx.scale, tooltips);
  ImGui::EndGroup();
  if (!both) return;
  ImGui::SameLine();
  ImGui::BeginGroup();
  ImGui::Text("%s, accuracy %.1f%%",
              ctx.participantShown.empty() ? "Individual average" : "Own model",
              100 * a.affectIndividual->accuracy);
  drawConfusionMatrix("individual", a.affectIndividual->rowNormalised, {}, labels,
                      ImVec2(avail.x / 2, avail.y - 2 * ImGui::GetFrameHeight()), ctx.scale,
                      tooltips);
  ImGui::EndGroup();
}

void ConfusionView::drawFlatGesture(const ViewContext& ctx, const Analysis& a, ImVec2 avail,
                                    bool tooltips) {
  const CvResult& cv = *a.gesturePooled;
  ImGui::Text("Gestures, pooled, accuracy %.1f%% (chance %.1f%%)", 100 * cv.accuracy,
              100.0 / std::max<size_t>(1, cv.classes.size()));
  drawConfusionMatrix("gesture", cv.rowNormalised, cv.confusion, cv.classes,
                      ImVec2(avail.x, avail.y - ImGui::GetFrameHeight()), ctx.scale, tooltips);
}

}  // namespace ta::views
