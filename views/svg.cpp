#include "views/svg.hpp"

#include <cmath>
#include <cstdio>

namespace ta::views {
namespace {

int roleIndex(FontRole f) {
  switch (f) {
    case FontRole::Bold:
      return 1;
    case FontRole::Small:
      return 2;
    case FontRole::Title:
      return 3;
    default:
      return 0;
  }
}

bool bold(FontRole f) {
  return f == FontRole::Bold || f == FontRole::Title;
}

// Coordinates to 2 decimals, without trailing zeros: small files that diff well.
std::string n(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  while (!s.empty() && s.back() == '0')
    s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string hex(Colour c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", unsigned(c & 0xff), unsigned(c >> 8 & 0xff),
                unsigned(c >> 16 & 0xff));
  return buf;
}

std::string opacity(const char* attribute, Colour c) {
  const unsigned a = c >> 24 & 0xff;
  return a == 255 ? std::string() : std::string(" ") + attribute + "=\"" + n(a / 255.0) + "\"";
}

// DejaVu Sans advance widths in em for printable ASCII (bold is about 8% wider).
float asciiAdvance(unsigned char c) {
  if (c >= '0' && c <= '9') return 0.636f;
  if (c == ' ' || c == '.' || c == ',' || c == ':' || c == ';' || c == '!' || c == '|' || c == '\'')
    return 0.318f;
  if (c == 'i' || c == 'j' || c == 'l') return 0.278f;
  if (c == 'f' || c == 't' || c == 'r' || c == '(' || c == ')' || c == '[' || c == ']' || c == '-')
    return 0.39f;
  if (c == 'm') return 0.974f;
  if (c == 'w') return 0.818f;
  if (c == '%') return 0.95f;
  if (c == 'M' || c == 'W') return 0.9f;
  if (c >= 'A' && c <= 'Z') return 0.7f;
  if (c >= 'a' && c <= 'z') return 0.61f;
  return 0.64f;
}

}  // namespace

float estimatedTextWidth(const std::string& s, float size, bool isBold) {
  float em = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if ((c & 0xc0) == 0x80) continue;  // UTF-8 continuation: counted with its lead byte
    em += c < 0x80 ? asciiAdvance(c) : 0.64f;
  }
  return em * size * (2048.0f / 2384.0f) * (isBold ? 1.08f : 1.0f);
}

std::string xmlEscape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

SvgCanvas::SvgCanvas(float width, float height, double widthInches, SvgFontMetrics metrics)
    : width_(width), height_(height), widthInches_(widthInches), metrics_(std::move(metrics)) {}

FontRole SvgCanvas::resolve(FontRole font) const {
  return font == FontRole::Current ? fonts_.back() : font;
}

std::string SvgCanvas::fill(Colour c) const {
  return " fill=\"" + hex(c) + "\"" + opacity("fill-opacity", c);
}

std::string SvgCanvas::stroke(Colour c, float thickness) const {
  return " fill=\"none\" stroke=\"" + hex(c) + "\"" + opacity("stroke-opacity", c) +
         " stroke-width=\"" + n(thickness) + "\"";
}

void SvgCanvas::line(Point a, Point b, Colour c, float thickness) {
  body_ += "<line x1=\"" + n(a.x) + "\" y1=\"" + n(a.y) + "\" x2=\"" + n(b.x) + "\" y2=\"" +
           n(b.y) + "\"" + stroke(c, thickness) + "/>\n";
}

void SvgCanvas::rectFilled(Point a, Point b, Colour c) {
  const float x = std::min(a.x, b.x), y = std::min(a.y, b.y);
  body_ += "<rect x=\"" + n(x) + "\" y=\"" + n(y) + "\" width=\"" + n(std::abs(b.x - a.x)) +
           "\" height=\"" + n(std::abs(b.y - a.y)) + "\"" + fill(c) +
           " shape-rendering=\"crispEdges\"/>\n";
}

void SvgCanvas::rect(Point a, Point b, Colour c, float thickness) {
  // ImGui strokes a rectangle half a pixel inside its corners.
  const float x = std::min(a.x, b.x) + 0.5f, y = std::min(a.y, b.y) + 0.5f;
  body_ += "<rect x=\"" + n(x) + "\" y=\"" + n(y) + "\" width=\"" +
           n(std::max(0.0f, std::abs(b.x - a.x) - 1)) + "\" height=\"" +
           n(std::max(0.0f, std::abs(b.y - a.y) - 1)) + "\"" + stroke(c, thickness) + "/>\n";
}

void SvgCanvas::polyline(const std::vector<Point>& points, Colour c, float thickness) {
  if (points.size() < 2) return;
  std::string pts;
  for (const Point& p : points)
    pts += (pts.empty() ? "" : " ") + n(p.x) + "," + n(p.y);
  body_ +=
      "<polyline points=\"" + pts + "\"" + stroke(c, thickness) + " stroke-linejoin=\"round\"/>\n";
}

void SvgCanvas::circleFilled(Point centre, float radius, Colour c, int) {
  body_ += "<circle cx=\"" + n(centre.x) + "\" cy=\"" + n(centre.y) + "\" r=\"" + n(radius) + "\"" +
           fill(c) + "/>\n";
}

void SvgCanvas::circle(Point centre, float radius, Colour c, int, float thickness) {
  body_ += "<circle cx=\"" + n(centre.x) + "\" cy=\"" + n(centre.y) + "\" r=\"" + n(radius) + "\"" +
           stroke(c, thickness) + "/>\n";
}

std::string SvgCanvas::textElement(float x, float baseline, Colour c, const std::string& s,
                                   FontRole font, const std::string& extra) const {
  const int k = roleIndex(font);
  return "<text x=\"" + n(x) + "\" y=\"" + n(baseline) + "\" font-size=\"" +
         n(metrics_.size[k] * metrics_.emPerLineHeight) + "\"" +
         (bold(font) ? " font-weight=\"bold\"" : "") + fill(c) + extra + ">" + xmlEscape(s) +
         "</text>\n";
}

void SvgCanvas::text(Point topLeft, Colour c, const std::string& s, FontRole font) {
  if (s.empty()) return;
  const FontRole f = resolve(font);
  // xml:space keeps runs of spaces as the screen shows them.
  body_ += textElement(topLeft.x, topLeft.y + metrics_.ascent[roleIndex(f)], c, s, f,
                       " xml:space=\"preserve\"");
}

void SvgCanvas::textVertical(Point centre, Colour c, const std::string& s) {
  if (s.empty()) return;
  const FontRole f = resolve(FontRole::Current);
  const int k = roleIndex(f);
  const float baseline = centre.y - metrics_.size[k] / 2 + metrics_.ascent[k];
  const std::string rotate =
      " text-anchor=\"middle\" transform=\"rotate(-90 " + n(centre.x) + " " + n(centre.y) + ")\"";
  body_ += textElement(centre.x, baseline, c, s, f, rotate);
}

Point SvgCanvas::textSize(const std::string& s, FontRole font) const {
  const FontRole f = resolve(font);
  const float size = metrics_.size[roleIndex(f)];
  const float w = metrics_.width ? metrics_.width(s, f) : estimatedTextWidth(s, size, bold(f));
  return {w, size};
}

float SvgCanvas::fontSize(FontRole font) const {
  return metrics_.size[roleIndex(resolve(font))];
}

void SvgCanvas::pushFont(FontRole font) {
  fonts_.push_back(resolve(font));
}

void SvgCanvas::popFont() {
  if (fonts_.size() > 1) fonts_.pop_back();
}

void SvgCanvas::title(const std::string& text) {
  body_ += "<title>" + xmlEscape(text) + "</title>\n";
}

std::string SvgCanvas::document() const {
  const double heightInches = widthInches_ * height_ / width_;
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
         n(widthInches_) + "in\" height=\"" + n(heightInches) + "in\" viewBox=\"0 0 " + n(width_) +
         " " + n(height_) + "\" font-family=\"DejaVu Sans, Verdana, sans-serif\">\n" + body_ +
         "</svg>\n";
}

}  // namespace ta::views
