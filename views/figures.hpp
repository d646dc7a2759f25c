#pragma once
// The charts that leave the app as figures (docs/app.md#charts-as-figures): each drawn by the same
// chart function as on screen, through a Canvas, at a paper's column width (3.5 in); as SVG
// (vector), as PNG (the screen's rasteriser, app/gui/figures) and with the numbers behind it as
// CSV.
#include <imgui.h>

#include <string>
#include <vector>

#include "core/evaluation/analysis.hpp"
#include "views/canvas.hpp"
#include "views/svg.hpp"

namespace ta::views {

inline constexpr double kColumnWidthInches = 3.5;

struct FigureSpec {
  std::string name;   // file stem: "fusion_curve"
  std::string view;   // the view it belongs to: "fusion"
  std::string title;  // "Fused affect accuracy against alpha (Fig. 12)"
};
const std::vector<FigureSpec>& figureSpecs();
// The figures of a view, in order ("features" -> importance_affect, importance_gesture, ...).
std::vector<std::string> figuresOfView(const std::string& view);
const FigureSpec* findFigure(const std::string& name);

// Layout size of a figure in pixels at UI scale `scale` (width = column width at 144 px/in).
ImVec2 figureSize(const std::string& name, float scale);

// Why the analysis has no such figure ("" when it has one).
std::string figureUnavailable(const std::string& name, const Analysis& analysis);

// The figure's title; naming `participant` when the analysis is their share of the results
// ("..., P07 only").
std::string figureTitle(const std::string& name, const std::string& participant = {});

// Draws the figure over [origin, origin + figureSize] (background included). The analysis must
// have it (figureUnavailable empty); `participant` as for figureTitle.
void drawFigure(Canvas& canvas, ImVec2 origin, const std::string& name, const Analysis& analysis,
                float scale, const std::string& participant = {});

// The SVG document of the figure, laid out with `metrics`.
std::string figureSvg(const std::string& name, const Analysis& analysis, float scale,
                      const SvgFontMetrics& metrics, const std::string& participant = {});
// The numbers behind the figure.
std::string figureCsv(const std::string& name, const Analysis& analysis);

}  // namespace ta::views
