#pragma once
// A minimal SVG writer for the HTML report's figures (io/report_html_figures): rectangles, lines,
// polylines, circles and text in user units, escaped, with numbers at a fixed precision so the
// same figure gives the same bytes. Hand-written because the report needs only these few
// elements and no Debian library writes SVG without pulling in a drawing stack (cairo's SVG
// surface would turn text into glyph paths and multiply the size).
#include <cstdio>
#include <string>
#include <vector>

namespace ta::io {

class SvgWriter {
 public:
  // `label` becomes the figure's accessible name (role="img", aria-label).
  SvgWriter(double width, double height, const std::string& label) {
    out_ =
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"figure\" role=\"img\" viewBox=\"0 0 " +
        num(width) + " " + num(height) + "\" width=\"" + num(width) + "\" height=\"" + num(height) +
        "\" aria-label=\"" + escape(label) + "\">";
  }

  void rect(double x, double y, double w, double h, const std::string& fill,
            const std::string& title = {}, const std::string& stroke = {}) {
    out_ += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(w) + "\" height=\"" +
            num(h) + "\" fill=\"" + fill + "\"" +
            (stroke.empty() ? "" : " stroke=\"" + stroke + "\"");
    closeWithTitle(title, "rect");
  }
  void line(double x1, double y1, double x2, double y2, const std::string& stroke, double width = 1,
            bool dashed = false) {
    out_ += "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" +
            num(y2) + "\" stroke=\"" + stroke + "\" stroke-width=\"" + num(width) + "\"" +
            (dashed ? " stroke-dasharray=\"5 4\"" : "") + "/>";
  }
  void polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke,
                double width = 2, bool dashed = false) {
    std::string p;
    for (const auto& [x, y] : points)
      p += (p.empty() ? "" : " ") + num(x) + "," + num(y);
    out_ += "<polyline fill=\"none\" points=\"" + p + "\" stroke=\"" + stroke +
            "\" stroke-width=\"" + num(width) + "\"" + (dashed ? " stroke-dasharray=\"6 4\"" : "") +
            "/>";
  }
  void circle(double cx, double cy, double r, const std::string& fill,
              const std::string& title = {}) {
    out_ += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"" + num(r) + "\" fill=\"" +
            fill + "\"";
    closeWithTitle(title, "circle");
  }
  // anchor: start, middle, end. rotate: degrees about (x, y).
  void text(double x, double y, const std::string& s, const std::string& anchor = "start",
            double size = 11, const std::string& fill = "#222", double rotate = 0) {
    out_ +=
        "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" + num(size) +
        "\" text-anchor=\"" + anchor + "\" fill=\"" + fill + "\"" +
        (rotate != 0 ? " transform=\"rotate(" + num(rotate) + " " + num(x) + " " + num(y) + ")\""
                     : "") +
        ">" + escape(s) + "</text>";
  }

  std::string finish() { return out_ + "</svg>"; }

  static std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", v);
    std::string s = b;
    if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
    return s == "-0" ? "0" : s;
  }
  static std::string escape(const std::string& s) {
    std::string o;
    for (char c : s) {
      if (c == '<')
        o += "&lt;";
      else if (c == '>')
        o += "&gt;";
      else if (c == '&')
        o += "&amp;";
      else if (c == '"')
        o += "&quot;";
      else
        o += c;
    }
    return o;
  }

 private:
  void closeWithTitle(const std::string& title, const char* element) {
    if (title.empty()) {
      out_ += "/>";
      return;
    }
    out_ += "><title>" + escape(title) + "</title></" + element + ">";
  }
  std::string out_;
};

}  // namespace ta::io
