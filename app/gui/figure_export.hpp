#pragma once
// Figures out of the app (docs/app.md#charts-as-figures): the charts of the chosen views at a
// paper's column width as PNG (rendered headless like the views) and SVG (the same chart code
// through the SVG canvas, laid out with the screen's font metrics), with the numbers behind each as
// CSV.
#include <string>
#include <vector>

#include "core/evaluation/analysis.hpp"

namespace ta::app {

// "figure:NAME" frames render a figure alone, at its own size.
inline constexpr const char* kFigurePrefix = "figure:";
bool isFigureFrame(const std::string& name);
std::string figureOfFrame(const std::string& name);  // "figure:fusion_curve" -> "fusion_curve"

// The figure frames of the given views (empty = every view) the analysis has; the figures it
// lacks are listed in `skipped` with the reason.
std::vector<std::string> figureFrames(const std::vector<std::string>& views,
                                      const Analysis* analysis,
                                      std::vector<std::string>* skipped = nullptr);

// A figure's file stem: its name, or NAME_PARTICIPANT for a participant's share (characters
// other than letters, digits, '-' and '_' written as '_'): "confusion_grid_P07".
std::string figureStem(const std::string& figure, const std::string& participant);

// The files of one figure (FIGURE.svg and/or FIGURE.png's path, FIGURE.csv) in `dir`.
struct FigureFiles {
  std::string name, svg, csv;  // svg: the document (empty unless asked for)
};
// Writes dir/NAME.svg (when svg is not empty) and dir/NAME.csv, atomically; returns the paths.
std::vector<std::string> writeFigureFiles(const std::string& dir, const FigureFiles& files);

}  // namespace ta::app
