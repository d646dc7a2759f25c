#pragma once
// The drawing interface every chart draws through, so that one chart function is the one source
// of its geometry for the screen (views/canvas_imgui: an ImGui draw list) and for vector figures
// (views/svg: an SVG document). No ImGui here: code that writes figures without a window (an HTML
// report) uses it with the SVG canvas alone.
#include <cstdint>
#include <string>
#include <vector>

namespace ta::views {

// 0xAABBGGRR, the layout of ImGui's ImU32 (IM_COL32(r, g, b, a)).
using Colour = uint32_t;
constexpr Colour rgba(int r, int g, int b, int a = 255) {
  return Colour(uint32_t(a) << 24 | uint32_t(b) << 16 | uint32_t(g) << 8 | uint32_t(r));
}

struct Point {
  float x = 0, y = 0;
};

// The UI's four fonts (views/style.hpp) and the one in use (pushFont).
enum class FontRole { Current, Regular, Bold, Small, Title };

class Canvas {
 public:
  virtual ~Canvas() = default;
  virtual void line(Point a, Point b, Colour c, float thickness = 1) = 0;
  virtual void rectFilled(Point min, Point max, Colour c) = 0;
  virtual void rect(Point min, Point max, Colour c, float thickness = 1) = 0;
  virtual void polyline(const std::vector<Point>& points, Colour c, float thickness) = 0;
  // segments 0: as many as the radius needs (ImGui's rule).
  virtual void circleFilled(Point centre, float radius, Colour c, int segments = 0) = 0;
  virtual void circle(Point centre, float radius, Colour c, int segments, float thickness) = 0;
  // Text whose line box has its top-left corner at `topLeft`.
  virtual void text(Point topLeft, Colour c, const std::string& s,
                    FontRole font = FontRole::Current) = 0;
  // Text rotated 90 degrees counter-clockwise, its line box centred on `centre`.
  virtual void textVertical(Point centre, Colour c, const std::string& s) = 0;
  // Width and line height of `s` (unrounded).
  virtual Point textSize(const std::string& s, FontRole font = FontRole::Current) const = 0;
  virtual float fontSize(FontRole font = FontRole::Current) const = 0;
  virtual void pushFont(FontRole font) = 0;
  virtual void popFont() = 0;
  // The mouse position, or none (a figure being written): charts highlight what it is over.
  virtual bool mouse(Point* at) const {
    (void)at;
    return false;
  }

  // Text centred on `centre` (floored to whole pixels, as the screen draws it).
  void textCentred(Point centre, Colour c, const std::string& s, FontRole font = FontRole::Current);
  // The width ImGui's layout uses for `s` in the current font: rounded up to a whole pixel.
  float layoutWidth(const std::string& s) const;
  // `s` if it is at most `width` wide in `font`, else its longest start that fits with "...".
  std::string fitted(const std::string& s, float width, FontRole font = FontRole::Current) const;
};

}  // namespace ta::views
