#pragma once
// A small SVG writer behind the chart Canvas: every chart drawn through it becomes a vector
// figure (lines, rectangles, circles, polylines, text in DejaVu Sans) that opens in a browser and
// drops into a manuscript. Needs no window and no ImGui; text is laid out with the metrics it is
// given (the app passes the screen's font metrics, so the SVG's layout equals the PNG's).
#include <functional>
#include <string>
#include <vector>

#include "views/canvas.hpp"

namespace ta::views {

struct SvgFontMetrics {
  // Pixel size and ascent (top of the line box to the baseline) of Regular, Bold, Small, Title.
  float size[4] = {15, 15, 12.5f, 17};
  float ascent[4] = {11.95f, 11.95f, 9.96f, 13.55f};
  // The font's em over its line height (ascent + descent): sizes above are line heights (ImGui's
  // FontSize), SVG's font-size is the em. DejaVu Sans: 2048 / (1901 + 483).
  float emPerLineHeight = 2048.0f / 2384.0f;
  // Advance width of a string; empty = an estimate for DejaVu Sans (docs/app.md#charts-as-figures).
  std::function<float(const std::string&, FontRole)> width;
};

// An estimate of DejaVu Sans advance widths, for writers without the font's tables.
float estimatedTextWidth(const std::string& s, float size, bool bold);

class SvgCanvas final : public Canvas {
 public:
  // A figure of width x height layout units, shown at widthInches wide (height in proportion).
  SvgCanvas(float width, float height, double widthInches, SvgFontMetrics metrics = {});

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

  // A comment-free group title for what follows (e.g. the chart's name), as <title>.
  void title(const std::string& text);
  // The whole document.
  std::string document() const;

 private:
  FontRole resolve(FontRole font) const;
  std::string fill(Colour c) const;
  std::string stroke(Colour c, float thickness) const;
  std::string textElement(float x, float baseline, Colour c, const std::string& s, FontRole font,
                          const std::string& extra) const;

  float width_, height_;
  double widthInches_;
  SvgFontMetrics metrics_;
  std::vector<FontRole> fonts_{FontRole::Regular};
  std::string body_;
};

// Text escaped for XML character data and attribute values.
std::string xmlEscape(const std::string& s);

}  // namespace ta::views
