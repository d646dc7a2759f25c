#include "views/chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "views/canvas_imgui.hpp"
#include "views/context.hpp"
#include "views/style.hpp"

namespace ta::views {
namespace {

ImU32 lerpStops(const float (*stops)[3], int n, float t) {
  if (!std::isfinite(t)) return IM_COL32(200, 200, 200, 255);
  t = std::clamp(t, 0.0f, 1.0f) * float(n - 1);
  const int i = std::min(int(t), n - 2);
  const float f = t - float(i);
  auto ch = [&](int c) {
    return int(255.0f * (stops[i][c] + f * (stops[i + 1][c] - stops[i][c])));
  };
  return IM_COL32(ch(0), ch(1), ch(2), 255);
}

}  // namespace

ImU32 colourViridis(float t) {
  static const float stops[9][3] = {
      {0.267f, 0.005f, 0.329f}, {0.283f, 0.141f, 0.458f}, {0.254f, 0.265f, 0.530f},
      {0.207f, 0.372f, 0.553f}, {0.164f, 0.471f, 0.558f}, {0.128f, 0.567f, 0.551f},
      {0.135f, 0.659f, 0.518f}, {0.478f, 0.821f, 0.318f}, {0.993f, 0.906f, 0.144f}};
  return lerpStops(stops, 9, t);
}

ImU32 colourBlues(float t) {
  static const float stops[6][3] = {{0.99f, 0.99f, 1.00f}, {0.78f, 0.86f, 0.94f},
                                    {0.42f, 0.68f, 0.84f}, {0.19f, 0.51f, 0.74f},
                                    {0.03f, 0.32f, 0.61f}, {0.03f, 0.16f, 0.38f}};
  return lerpStops(stops, 6, t);
}

ImVec4 toVec4(ImU32 c) {
  return ImGui::ColorConvertU32ToFloat4(c);
}

std::vector<double> niceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return ticks;
}

std::string formatTick(double value, double step) {
  char buf[32];
  const int decimals = step >= 1 ? 0 : std::min(4, int(std::ceil(-std::log10(step) - 1e-9)));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

void drawTextCentred(ImDrawList* dl, ImVec2 centre, ImU32 colour, const char* text, ImFont* font) {
  ImFont* f = font ? font : ImGui::GetFont();
  const float size = f->FontSize;
  const ImVec2 ts = f->CalcTextSizeA(size, FLT_MAX, 0, text);
  dl->AddText(f, size, ImVec2(std::floor(centre.x - ts.x / 2), std::floor(centre.y - ts.y / 2)),
              colour, text);
}

void drawTextVertical(ImDrawList* dl, ImVec2 centre, ImU32 colour, const char* text) {
  // Draw horizontally, then rotate the new vertices by 90 degrees about the centre.
  // AddText drops glyphs outside the clip rect before we rotate them: lay out unclipped.
  // Lay out at the display centre (glyphs left of x = 0 would be culled), then rotate into place.
  dl->PushClipRectFullScreen();
  const ImVec2 safe(std::floor(ImGui::GetIO().DisplaySize.x / 2),
                    std::floor(ImGui::GetIO().DisplaySize.y / 2));
  const int first = dl->VtxBuffer.Size;
  const ImVec2 ts = ImGui::CalcTextSize(text);
  dl->AddText(ImVec2(safe.x - ts.x / 2, safe.y - ts.y / 2), colour, text);
  dl->PopClipRect();
  for (int i = first; i < dl->VtxBuffer.Size; ++i) {
    ImVec2& p = dl->VtxBuffer[i].pos;
    const float dx = p.x - safe.x, dy = p.y - safe.y;
    p = ImVec2(centre.x + dy, centre.y - dx);
  }
}

Chart::Chart(ImDrawList* dl, ImVec2 outerMin, ImVec2 outerMax, Axis x, Axis y, float scale,
             const std::string& title)
    : own_(std::make_unique<DrawListCanvas>(dl)),
      canvas_(own_.get()),
      x_(std::move(x)),
      y_(std::move(y)),
      scale_(scale),
      title_(title) {
  layout(outerMin, outerMax);
}

Chart::Chart(Canvas& canvas, ImVec2 outerMin, ImVec2 outerMax, Axis x, Axis y, float scale,
             const std::string& title)
    : canvas_(&canvas), x_(std::move(x)), y_(std::move(y)), scale_(scale), title_(title) {
  layout(outerMin, outerMax);
}

Chart::~Chart() = default;

void Chart::layout(ImVec2 outerMin, ImVec2 outerMax) {
  outerMin_ = outerMin;
  outerMax_ = outerMax;
  const float line = canvas_->fontSize();
  // Left margin: the widest y tick label plus the rotated axis label.
  if (y_.ticks.empty())
    y_.ticks =
        niceTicks(y_.min, y_.max, std::clamp(int((outerMax.y - outerMin.y) / (45 * scale_)), 2, 6));
  if (x_.ticks.empty())
    x_.ticks =
        niceTicks(x_.min, x_.max, std::clamp(int((outerMax.x - outerMin.x) / (75 * scale_)), 2, 8));
  float widest = 0;
  const double ystep = y_.ticks.size() > 1 ? y_.ticks[1] - y_.ticks[0] : 1;
  for (double t : y_.showTicks ? y_.ticks : std::vector<double>{})
    widest = std::max(widest, canvas_->layoutWidth(formatTick(t, ystep) + y_.unit));
  min_ = ImVec2(outerMin.x + widest + 8 * scale_ + (y_.label.empty() ? 0 : line + 4 * scale_),
                outerMin.y + (title_.empty() ? 0.5f * line : 1.6f * line));
  max_ = ImVec2(outerMax.x - 10 * scale_,
                outerMax.y - line - 6 * scale_ - (x_.label.empty() ? 0 : line + 2 * scale_));
  if (max_.x < min_.x + 10) max_.x = min_.x + 10;
  if (max_.y < min_.y + 10) max_.y = min_.y + 10;
}

double Chart::xToScreen(double x) const {
  return min_.x + (x - x_.min) / (x_.max - x_.min) * (max_.x - min_.x);
}
double Chart::yToScreen(double y) const {
  return max_.y - (y - y_.min) / (y_.max - y_.min) * (max_.y - min_.y);
}
ImVec2 Chart::toScreen(double x, double y) const {
  return ImVec2(float(xToScreen(x)), float(yToScreen(y)));
}
bool Chart::hovered() const {
  return ImGui::IsMouseHoveringRect(min_, max_, false);
}

void Chart::drawAxes(const std::vector<std::string>& xCategories) {
  Canvas& c = *canvas_;
  const float line = c.fontSize();
  c.rectFilled(toPoint(min_), toPoint(max_), palette::panel);
  if (!title_.empty()) {
    // Centred over the plot, unless that would push it past the chart's own box; shortened to
    // the box so that neighbouring charts' titles never overlap.
    const float box = outerMax_.x - outerMin_.x;
    const std::string title = c.fitted(title_, box, FontRole::Bold);
    const float half = c.textSize(title, FontRole::Bold).x / 2;
    const float centre = std::clamp((min_.x + max_.x) / 2, outerMin_.x + half, outerMax_.x - half);
    c.textCentred({centre, min_.y - 0.9f * line}, palette::text, title, FontRole::Bold);
  }
  const double ystep = y_.ticks.size() > 1 ? y_.ticks[1] - y_.ticks[0] : 1;
  for (double t : y_.showTicks ? y_.ticks : std::vector<double>{}) {
    const float sy = std::round(float(yToScreen(t))) + 0.5f;
    if (y_.grid) c.line({min_.x, sy}, {max_.x, sy}, palette::grid, 1);
    c.line({min_.x - 4 * scale_, sy}, {min_.x, sy}, palette::axis, 1);
    const std::string s = formatTick(t, ystep) + y_.unit;
    c.text({min_.x - 6 * scale_ - c.layoutWidth(s), sy - line / 2}, palette::muted, s);
  }
  if (!xCategories.empty()) {
    for (size_t i = 0; i < xCategories.size(); ++i) {
      const float sx = float(xToScreen(double(i)));
      c.textCentred({sx, max_.y + 4 * scale_ + line / 2}, palette::text, xCategories[i]);
    }
  } else {
    const double xstep = x_.ticks.size() > 1 ? x_.ticks[1] - x_.ticks[0] : 1;
    for (double t : x_.ticks) {
      const float sx = std::round(float(xToScreen(t))) + 0.5f;
      if (x_.grid) c.line({sx, min_.y}, {sx, max_.y}, palette::grid, 1);
      c.line({sx, max_.y}, {sx, max_.y + 4 * scale_}, palette::axis, 1);
      c.textCentred({sx, max_.y + 5 * scale_ + line / 2}, palette::muted,
                    formatTick(t, xstep) + x_.unit);
    }
  }
  c.line({min_.x, min_.y}, {min_.x, max_.y}, palette::axis, 1);
  c.line({min_.x, max_.y}, {max_.x, max_.y}, palette::axis, 1);
  if (y_.min < 0 && y_.max > 0) {  // a zero line for signed quantities
    const float sy = std::round(float(yToScreen(0))) + 0.5f;
    c.line({min_.x, sy}, {max_.x, sy}, palette::axis, 1);
  }
  if (!x_.label.empty())
    c.textCentred({(min_.x + max_.x) / 2, max_.y + 7 * scale_ + 1.5f * line}, palette::text,
                  x_.label);
  if (!y_.label.empty()) {
    float widest = 0;
    for (double t : y_.ticks)
      widest = std::max(widest, c.layoutWidth(formatTick(t, ystep) + y_.unit));
    // At most half a line longer than the plot at each end, so that it never runs into the
    // title above or the x axis' label below.
    c.textVertical({min_.x - widest - 8 * scale_ - line / 2, (min_.y + max_.y) / 2}, palette::text,
                   c.fitted(y_.label, max_.y - min_.y + line));
  }
}

void Chart::polyline(const std::vector<double>& xs, const std::vector<double>& ys, ImU32 colour,
                     float thickness, bool markers) {
  std::vector<Point> pts;
  pts.reserve(xs.size());
  for (size_t i = 0; i < xs.size() && i < ys.size(); ++i)
    if (std::isfinite(ys[i])) pts.push_back(toPoint(toScreen(xs[i], ys[i])));
  if (pts.size() >= 2) canvas_->polyline(pts, colour, thickness);
  if (markers)
    for (const Point& p : pts)
      canvas_->circleFilled(p, 3.0f * scale_, colour, 12);
}

ImVec2 drawLegend(ImDrawList* dl, ImVec2 pos, const std::vector<LegendItem>& items, float scale,
                  float maxWidth) {
  DrawListCanvas canvas(dl);
  return drawLegend(canvas, pos, items, scale, maxWidth, dl == nullptr);
}

ImVec2 drawLegend(Canvas& canvas, ImVec2 pos, const std::vector<LegendItem>& items, float scale,
                  float maxWidth, bool measureOnly) {
  const float line = canvas.fontSize();
  const float box = line * 0.7f;
  if (!measureOnly && !items.empty()) {  // a background, so the legend reads over the data
    const ImVec2 size = drawLegend(canvas, pos, items, scale, maxWidth, true);
    const float pad = 3 * scale;
    canvas.rectFilled({pos.x - pad, pos.y - pad}, {pos.x + size.x + pad, pos.y + size.y + pad},
                      rgba(255, 255, 255, 225));
  }
  float x = pos.x, y = pos.y, widest = 0;
  for (const LegendItem& item : items) {
    const float sample = item.line ? 2 * box + 5 * scale : box + 5 * scale;
    const float w = sample + canvas.layoutWidth(item.label);
    if (maxWidth > 0 && x > pos.x && x + w > pos.x + maxWidth) {  // wrap
      x = pos.x;
      y += line;
    }
    const float cy = y + line / 2;
    widest = std::max(widest, x + w - pos.x);
    if (measureOnly) {
      x += w + 14 * scale;
      continue;
    }
    if (item.line) {
      canvas.line({x, cy}, {x + 2 * box, cy}, item.colour, 2.5f * scale);
      canvas.circleFilled({x + box, cy}, 3 * scale, item.colour);
    } else {
      canvas.rectFilled({x, cy - box / 2}, {x + box, cy + box / 2}, item.colour);
    }
    canvas.text({x + sample, y}, palette::text, item.label);
    x += w + 14 * scale;
  }
  return ImVec2(widest, y + line - pos.y);
}

void drawColourBar(ImDrawList* dl, ImVec2 min, ImVec2 max, ImU32 (*map)(float), const char* lo,
                   const char* hi, const char* label) {
  DrawListCanvas canvas(dl);
  drawColourBar(canvas, min, max, map, lo, hi, label);
}

void drawColourBar(Canvas& canvas, ImVec2 min, ImVec2 max, ImU32 (*map)(float), const char* lo,
                   const char* hi, const char* label) {
  const int steps = 32;
  const float h = (max.y - min.y) / steps;
  for (int i = 0; i < steps; ++i) {
    const float t = 1.0f - (i + 0.5f) / steps;
    canvas.rectFilled({min.x, min.y + i * h}, {max.x, min.y + (i + 1) * h + 1}, map(t));
  }
  canvas.rect(toPoint(min), toPoint(max), palette::axis);
  const float line = canvas.fontSize();
  canvas.text({max.x + 4, min.y - 2}, palette::muted, hi);
  canvas.text({max.x + 4, max.y - line + 2}, palette::muted, lo);
  if (label) canvas.textVertical({max.x + 4 + line, (min.y + max.y) / 2}, palette::text, label);
}

namespace {
std::vector<std::string>& messageLog() {
  static std::vector<std::string> log;  // UI thread only, like ImGui itself
  return log;
}
}  // namespace

void noteMessage(const std::string& text) {
  auto& log = messageLog();
  if (std::find(log.begin(), log.end(), text) == log.end()) log.push_back(text);
}
const std::vector<std::string>& messagesShown() {
  return messageLog();
}
void clearMessagesShown() {
  messageLog().clear();
}

void drawMessage(const char* title, const std::string& body) {
  noteMessage(std::string(title) + ": " + body);
  ImGui::PushFont(fonts().bold);
  ImGui::TextUnformatted(title);
  ImGui::PopFont();
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::muted));
  ImGui::TextWrapped("%s", body.c_str());
  ImGui::PopStyleColor();
}

void drawParticipantBanner(const ViewContext& ctx) {
  if (ctx.participantShown.empty()) return;
  const std::string text = "Showing " + ctx.participantShown +
                           " only: their trials' out-of-fold decisions, from the same models";
  const std::string shortText = "Showing " + ctx.participantShown + " only";
  ImGui::PushStyleColor(ImGuiCol_Text, toVec4(palette::recogniser));
  ImGui::PushFont(fonts().bold);
  const float room = ImGui::GetContentRegionAvail().x - ImGui::CalcTextSize("Everyone").x -
                     4 * ImGui::GetStyle().ItemSpacing.x;
  ImGui::TextUnformatted(ImGui::CalcTextSize(text.c_str()).x <= room ? text.c_str()
                                                                     : shortText.c_str());
  ImGui::PopFont();
  ImGui::PopStyleColor();
  noteMessage(text);
  if (!ctx.commands) return;
  ImGui::SameLine();
  if (ImGui::SmallButton("Everyone")) ctx.commands->push(SetParticipantCommand{-1});
}

void drawNoAnalysis(const char* title, const TrainingStatus& training, const char* whileTraining) {
  if (training.running)
    drawMessage(title, whileTraining);
  else if (training.failed)
    drawMessage("Analysis failed", training.message);
  else
    drawMessage(title, "No analysis yet: press Retrain in the training panel.");
}

}  // namespace ta::views
