// Figures: every chart exported as SVG is the chart the PNG shows. The SVG is rasterised by a
// real browser (headless Chromium) and compared with the PNG the app renders of the same figure:
// the data marks of each colour (bars, curves, markers) must cover the same places, and the images
// must agree overall. A figure moved by 12 pixels fails the comparison (checked too). Skips
// without Chromium.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include "app/gui/gui.hpp"
#include "io/png.hpp"
#include "tests/gui_fixture.hpp"
#include "views/figures.hpp"
#include "views/style.hpp"

namespace ta {
namespace {

namespace fs = std::filesystem;

constexpr auto& study = testing::sharedFixtureStudy;
constexpr auto& analysis = testing::sharedFixtureAnalysis;

std::string chromium() {
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(c)) return c;
  return {};
}

struct Rendered {
  std::vector<io::Image> png;
  std::vector<std::string> svg;
};

Rendered renderFigures(const std::vector<std::string>& figures, float scale) {
  app::RenderRequest r;
  r.study = study();
  r.analysis = analysis();
  r.scale = scale;
  for (const std::string& f : figures)
    r.views.push_back("figure:" + f);
  Rendered out;
  std::vector<app::FigureFiles> files;
  r.figures = &files;
  r.svgFigures = true;
  out.png = app::renderViews(r);
  for (const app::FigureFiles& f : files)
    out.svg.push_back(f.svg);
  return out;
}

// Rasterises SVG documents (each at its pixel size) in one headless Chromium run: stacked on one
// page, then cut apart.
std::vector<io::Image> rasterise(const std::vector<std::string>& svgs,
                                 const std::vector<io::Image>& sizes, const fs::path& dir) {
  int width = 0, height = 0;
  std::string page = "<!DOCTYPE html><html><body style=\"margin:0;background:#fff\">";
  for (size_t i = 0; i < svgs.size(); ++i) {
    const std::string file = "figure" + std::to_string(i) + ".svg";
    std::ofstream(dir / file) << svgs[i];
    page += "<img src=\"" + file +
            "\" style=\"display:block;width:" + std::to_string(sizes[i].width) +
            "px;height:" + std::to_string(sizes[i].height) + "px\">";
    width = std::max(width, sizes[i].width);
    height += sizes[i].height;
  }
  std::ofstream(dir / "page.html") << page << "</body></html>";
  const fs::path shot = dir / "page.png";
  const std::string cmd =
      chromium() +
      " --headless --no-sandbox --disable-gpu --hide-scrollbars "
      "--force-device-scale-factor=1 --window-size=" +
      std::to_string(width) + "," + std::to_string(height) + " --screenshot=" + shot.string() +
      " file://" + (dir / "page.html").string() + " >" + (dir / "chromium.log").string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const io::Image all = io::readPng(shot.string());
  std::vector<io::Image> out;
  int y = 0;
  for (const io::Image& s : sizes) {
    io::Image part;
    part.width = s.width;
    part.height = s.height;
    for (int r = 0; r < s.height; ++r)
      for (int c = 0; c < s.width; ++c)
        for (int k = 0; k < 4; ++k)
          part.rgba.push_back(all.rgba[(size_t(y + r) * size_t(all.width) + size_t(c)) * 4 + k]);
    out.push_back(std::move(part));
    y += s.height;
  }
  return out;
}

struct Marks {  // the pixels of one data colour
  size_t count = 0;
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
};

// Hue in degrees and chroma of an RGB colour.
std::pair<double, int> hueChroma(int r, int g, int b) {
  const int hi = std::max({r, g, b}), lo = std::min({r, g, b}), c = hi - lo;
  if (c == 0) return {0, 0};
  double h = hi == r ? double(g - b) / c : hi == g ? 2 + double(b - r) / c : 4 + double(r - g) / c;
  return {std::fmod(60 * h + 360, 360), c};
}

// A data colour's pixels: its hue, enough chroma. Antialiased edges (the colour blended with the
// white background or a grey grid line) keep the hue, so both rasterisers' thin lines count.
Marks marks(const io::Image& im, views::Colour c) {
  const auto [hue, chroma] = hueChroma(int(c & 0xff), int(c >> 8 & 0xff), int(c >> 16 & 0xff));
  Marks m;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const uint8_t* p = &im.rgba[(size_t(y) * size_t(im.width) + size_t(x)) * 4];
      const auto [h, ch] = hueChroma(p[0], p[1], p[2]);
      const double dh = std::min(std::abs(h - hue), 360 - std::abs(h - hue));
      if (ch < std::max(40, chroma / 3) || dh > 10) continue;
      ++m.count;
      m.x0 = std::min(m.x0, x), m.y0 = std::min(m.y0, y);
      m.x1 = std::max(m.x1, x), m.y1 = std::max(m.y1, y);
    }
  return m;
}

// Share of pixels whose colours differ by more than 96 in some channel (text antialiasing and
// hinting differ between the two rasterisers; shapes do not).
double differing(const io::Image& a, const io::Image& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    int d = 0;
    for (int k = 0; k < 3; ++k)
      d = std::max(d, std::abs(int(a.rgba[i + k]) - int(b.rgba[i + k])));
    n += d > 96;
  }
  return double(n) / double(a.rgba.size() / 4);
}

// The same figure: every data colour's marks agree in extent (5 px) and amount (within a factor
// 2: the two rasterisers antialias thin lines differently), and few pixels differ.
::testing::AssertionResult sameFigure(const io::Image& png, const io::Image& svg) {
  if (png.width != svg.width || png.height != svg.height)
    return ::testing::AssertionFailure() << "sizes differ";
  std::vector<views::Colour> colours = {views::palette::recogniser, views::palette::oracle,
                                        views::palette::accent};
  for (views::Colour c : views::palette::losses)
    colours.push_back(c);
  int compared = 0;
  for (views::Colour c : colours) {
    const Marks a = marks(png, c), b = marks(svg, c);
    if (a.count < 30 && b.count < 30) continue;
    ++compared;
    const double ratio = double(std::min(a.count, b.count)) / double(std::max(a.count, b.count));
    if (ratio < 0.5 || std::abs(a.x0 - b.x0) > 5 || std::abs(a.x1 - b.x1) > 5 ||
        std::abs(a.y0 - b.y0) > 5 || std::abs(a.y1 - b.y1) > 5)
      return ::testing::AssertionFailure()
             << "colour " << std::hex << c << std::dec << ": png " << a.count << " px in [" << a.x0
             << "," << a.y0 << "]-[" << a.x1 << "," << a.y1 << "], svg " << b.count << " px in ["
             << b.x0 << "," << b.y0 << "]-[" << b.x1 << "," << b.y1 << "]";
  }
  if (compared == 0) return ::testing::AssertionFailure() << "no data marks to compare";
  const double d = differing(png, svg);
  if (d > 0.02) return ::testing::AssertionFailure() << 100 * d << "% of the pixels differ";
  return ::testing::AssertionSuccess() << compared << " colours, " << 100 * d << "% differ";
}

TEST(Figures, SvgRasterisedByABrowserMatchesThePng) {
  if (chromium().empty()) GTEST_SKIP() << "chromium is not installed";
  const std::vector<std::string> names = {"fusion_curve", "near_miss", "importance_affect",
                                          "participants", "confusion_grid"};
  const Rendered r = renderFigures(names, 1.0f);
  ASSERT_EQ(r.svg.size(), names.size());
  const fs::path dir = fs::absolute("figures_test");
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The first one again, moved 12 px to the right: the comparison must tell.
  std::vector<std::string> svgs = r.svg;
  std::vector<io::Image> sizes = r.png;
  svgs.push_back(std::regex_replace(r.svg[0], std::regex("(<svg [^>]*>)"),
                                    "$1<g transform=\"translate(12 0)\">"));
  svgs.back() = std::regex_replace(svgs.back(), std::regex("</svg>"), "</g></svg>");
  sizes.push_back(r.png[0]);
  const std::vector<io::Image> raster = rasterise(svgs, sizes, dir);
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(r.png[i].width, int(std::lround(views::figureSize(names[i], 1).x)));
    EXPECT_NE(r.svg[i].find("<svg"), std::string::npos);
    io::writePng((dir / (names[i] + "_png.png")).string(), r.png[i]);
    io::writePng((dir / (names[i] + "_svg.png")).string(), raster[i]);
    EXPECT_TRUE(sameFigure(r.png[i], raster[i])) << names[i] << " (see " << dir << ")";
  }
  EXPECT_FALSE(sameFigure(r.png[0], raster.back())) << "a figure moved by 12 px passed";
}

TEST(Figures, EveryFigureHasItsNumbersAndAnSvgAtColumnWidth) {
  for (const views::FigureSpec& f : views::figureSpecs()) {
    ASSERT_EQ(views::figureUnavailable(f.name, *analysis()), "") << f.name;
    const std::string csv = views::figureCsv(f.name, *analysis());
    EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 3) << f.name;
  }
  const Rendered r = renderFigures({"fusion_curve"}, 2.0f);
  // 3.5 in wide, in the layout's units at scale 2 (1008 px).
  EXPECT_NE(r.svg[0].find("width=\"3.5in\""), std::string::npos);
  EXPECT_NE(r.svg[0].find("viewBox=\"0 0 1008 "), std::string::npos);
  EXPECT_EQ(r.png[0].width, 1008);
  // The numbers on the chart are the analysis' own.
  EXPECT_NE(r.svg[0].find("Fig. 12"), std::string::npos);
  Analysis none = *analysis();
  none.sweep.reset();
  EXPECT_NE(views::figureUnavailable("fusion_curve", none), "");
}

}  // namespace
}  // namespace ta
