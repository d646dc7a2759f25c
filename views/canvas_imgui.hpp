#pragma once
// The chart Canvas on an ImGui draw list: each call is the ImDrawList call the charts made before
// they drew through a Canvas, so the screen and its golden images are unchanged.
#include <imgui.h>

#include "views/canvas.hpp"
#include "views/svg.hpp"

namespace ta::views {

class DrawListCanvas final : public Canvas {
 public:
  // interactive: mouse() reports ImGui's mouse position (hover highlights).
  explicit DrawListCanvas(ImDrawList* dl, bool interactive = false)
      : dl_(dl), interactive_(interactive) {}

  void line(Point a, Point b, Colour c, float thickness = 1) override;
  void rectFilled(Point min, Point max, Colour c) override;
  void rect(Point min, Point max, Colour c, float thickness = 1) override;
  void polyline(const std::vector<Point>& points, Colour c, float thickness) override;
  void circleFilled(Point centre, float radius, Colour c, int segments = 0) override;
  void circle(Point centre, float radius, Colour c, int segments, float thickness) override;
  void text(Point topLeft, Colour c, const std::string& s,
            FontRole font = FontRole::Current) override;
  void textVertical(Point centre, Colour c, const std::string& s) override;
  Point textSize(const std::string& s, FontRole font = FontRole::Current) const override;
  float fontSize(FontRole font = FontRole::Current) const override;
  void pushFont(FontRole font) override;
  void popFont() override;
  bool mouse(Point* at) const override;

  ImDrawList* drawList() const { return dl_; }

 private:
  ImDrawList* dl_;
  bool interactive_;
};

// The ImGui font behind a role (Current: the font in use).
ImFont* fontFor(FontRole font);
// The screen's font metrics (sizes, ascents, advance widths), for an SVG laid out like the PNG.
SvgFontMetrics screenFontMetrics();

inline ImVec2 toImVec(Point p) {
  return ImVec2(p.x, p.y);
}
inline Point toPoint(ImVec2 p) {
  return {p.x, p.y};
}

}  // namespace ta::views
