#include "views/canvas_imgui.hpp"

#include "views/chart.hpp"
#include "views/style.hpp"

namespace ta::views {

ImFont* fontFor(FontRole font) {
  switch (font) {
    case FontRole::Regular:
      return fonts().regular;
    case FontRole::Bold:
      return fonts().bold;
    case FontRole::Small:
      return fonts().small;
    case FontRole::Title:
      return fonts().title;
    default:
      return ImGui::GetFont();
  }
}

void DrawListCanvas::line(Point a, Point b, Colour c, float thickness) {
  dl_->AddLine(toImVec(a), toImVec(b), c, thickness);
}

void DrawListCanvas::rectFilled(Point min, Point max, Colour c) {
  dl_->AddRectFilled(toImVec(min), toImVec(max), c);
}

void DrawListCanvas::rect(Point min, Point max, Colour c, float thickness) {
  dl_->AddRect(toImVec(min), toImVec(max), c, 0, 0, thickness);
}

void DrawListCanvas::polyline(const std::vector<Point>& points, Colour c, float thickness) {
  std::vector<ImVec2> pts;
  pts.reserve(points.size());
  for (const Point& p : points)
    pts.push_back(toImVec(p));
  dl_->AddPolyline(pts.data(), int(pts.size()), c, 0, thickness);
}

void DrawListCanvas::circleFilled(Point centre, float radius, Colour c, int segments) {
  dl_->AddCircleFilled(toImVec(centre), radius, c, segments);
}

void DrawListCanvas::circle(Point centre, float radius, Colour c, int segments, float thickness) {
  dl_->AddCircle(toImVec(centre), radius, c, segments, thickness);
}

void DrawListCanvas::text(Point topLeft, Colour c, const std::string& s, FontRole font) {
  if (font == FontRole::Current) {
    dl_->AddText(toImVec(topLeft), c, s.c_str());
    return;
  }
  ImFont* f = fontFor(font);
  dl_->AddText(f, f->FontSize, toImVec(topLeft), c, s.c_str());
}

void DrawListCanvas::textVertical(Point centre, Colour c, const std::string& s) {
  drawTextVertical(dl_, toImVec(centre), c, s.c_str());
}

Point DrawListCanvas::textSize(const std::string& s, FontRole font) const {
  ImFont* f = fontFor(font);
  return toPoint(f->CalcTextSizeA(f->FontSize, FLT_MAX, 0, s.c_str()));
}

float DrawListCanvas::fontSize(FontRole font) const {
  return font == FontRole::Current ? ImGui::GetTextLineHeight() : fontFor(font)->FontSize;
}

void DrawListCanvas::pushFont(FontRole font) {
  ImGui::PushFont(fontFor(font));
}

void DrawListCanvas::popFont() {
  ImGui::PopFont();
}

bool DrawListCanvas::mouse(Point* at) const {
  if (!interactive_) return false;
  if (at) *at = toPoint(ImGui::GetIO().MousePos);
  return true;
}

SvgFontMetrics screenFontMetrics() {
  SvgFontMetrics m;
  const FontRole roles[4] = {FontRole::Regular, FontRole::Bold, FontRole::Small, FontRole::Title};
  for (int k = 0; k < 4; ++k) {
    m.size[k] = fontFor(roles[k])->FontSize;
    m.ascent[k] = fontFor(roles[k])->Ascent;
  }
  m.width = [](const std::string& s, FontRole role) {
    ImFont* f = fontFor(role);
    return f->CalcTextSizeA(f->FontSize, FLT_MAX, 0, s.c_str()).x;
  };
  return m;
}

}  // namespace ta::views
