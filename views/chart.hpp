#pragma once
// Chart drawing with ImDrawList (Debian's imgui 1.86 has no ImPlot): axes with "nice" ticks,
// labels (including rotated y labels), legends, colour maps and colour bars.
#include <imgui.h>

#include <memory>
#include <string>
#include <vector>

#include "views/canvas.hpp"

namespace ta::views {

class DrawListCanvas;

// Colour maps on t in [0, 1] (clamped). NaN -> a neutral grey hatch colour.
ImU32 colourViridis(float t);
ImU32 colourBlues(float t);  // white -> dark blue, for probabilities (like the paper's grey scale)
ImVec4 toVec4(ImU32 c);

// Ticks: about `target` round values covering [lo, hi].
std::vector<double> niceTicks(double lo, double hi, int target = 5);
std::string formatTick(double value, double step);

struct Axis {
  Axis(double lo = 0, double hi = 1, std::string text = {}, std::string suffix = {})
      : min(lo), max(hi), label(std::move(text)), unit(std::move(suffix)) {}
  double min = 0, max = 1;
  std::string label;
  std::string unit;           // appended to tick labels, e.g. "%"
  std::vector<double> ticks;  // empty = niceTicks
  bool grid = true;
  bool showTicks = true;  // false: no ticks and no room for their labels (a chart's own labels)
};

// A plot area inside `outer` leaving margins for tick labels and axis labels, drawn through a
// Canvas (the screen's draw list, or an SVG figure).
class Chart {
 public:
  Chart(ImDrawList* dl, ImVec2 outerMin, ImVec2 outerMax, Axis x, Axis y, float scale,
        const std::string& title = {});
  Chart(Canvas& canvas, ImVec2 outerMin, ImVec2 outerMax, Axis x, Axis y, float scale,
        const std::string& title = {});
  ~Chart();
  Chart(const Chart&) = delete;
  Chart& operator=(const Chart&) = delete;
  ImVec2 toScreen(double x, double y) const;
  double xToScreen(double x) const;
  double yToScreen(double y) const;
  ImVec2 plotMin() const { return min_; }
  ImVec2 plotMax() const { return max_; }
  // Draw axes, grid, ticks and labels. Category axes: pass labels (drawn centered at 0..n-1).
  void drawAxes(const std::vector<std::string>& xCategories = {});
  void polyline(const std::vector<double>& xs, const std::vector<double>& ys, ImU32 colour,
                float thickness, bool markers);
  Canvas& canvas() const { return *canvas_; }
  bool hovered() const;

 private:
  void layout(ImVec2 outerMin, ImVec2 outerMax);

  std::unique_ptr<DrawListCanvas> own_;
  Canvas* canvas_;
  ImVec2 min_, max_;
  Axis x_, y_;
  float scale_;
  std::string title_;
  ImVec2 outerMin_{}, outerMax_{};  // the box the chart was laid out in
};

// Text rotated 90 degrees counter-clockwise, centred on `centre`.
void drawTextVertical(ImDrawList* dl, ImVec2 centre, ImU32 colour, const char* text);
void drawTextCentred(ImDrawList* dl, ImVec2 centre, ImU32 colour, const char* text,
                     ImFont* font = nullptr);

struct LegendItem {
  std::string label;
  ImU32 colour;
  bool line = false;  // a line sample instead of a filled square
};
// Horizontal legend starting at `pos`; returns its size.
// Items that would pass `maxWidth` (> 0) wrap onto the next line, so a legend stays inside its
// chart in small panes. With dl == nullptr it only measures.
ImVec2 drawLegend(ImDrawList* dl, ImVec2 pos, const std::vector<LegendItem>& items, float scale,
                  float maxWidth = 0);
// The same on any canvas; measureOnly draws nothing.
ImVec2 drawLegend(Canvas& canvas, ImVec2 pos, const std::vector<LegendItem>& items, float scale,
                  float maxWidth = 0, bool measureOnly = false);

// A vertical colour bar with min/max labels.
void drawColourBar(ImDrawList* dl, ImVec2 min, ImVec2 max, ImU32 (*map)(float), const char* lo,
                   const char* hi, const char* label);
void drawColourBar(Canvas& canvas, ImVec2 min, ImVec2 max, ImU32 (*map)(float), const char* lo,
                   const char* hi, const char* label);

// Text in a bordered box filling the area: "no data because ..." messages of the views.
void drawMessage(const char* title, const std::string& body);

struct TrainingStatus;
struct ViewContext;
// What a view shows while it has no analysis: the training under way (`whileTraining`), the
// failure of the last one, or how to start one.
void drawNoAnalysis(const char* title, const TrainingStatus& training, const char* whileTraining);

// A line above a view drawing one participant's share of the results (ctx.participantShown),
// with a button that shows everyone again; nothing when the view shows everyone.
void drawParticipantBanner(const ViewContext& ctx);

// The messages (drawMessage titles and bodies, outcome lines, "n/a" cells) shown since the last
// clear, each once: the app clears it every frame, tests read which UI state was shown.
void noteMessage(const std::string& text);
const std::vector<std::string>& messagesShown();
void clearMessagesShown();

}  // namespace ta::views
