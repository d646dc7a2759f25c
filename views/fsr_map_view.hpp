#pragma once
// View 1, the live FSR map: the robot's body (top view) with its pressure sensors at their
// layout positions, shaded by the selected trial's pressure at the current time (GPU heat map),
// the top-3 variance sensors highlighted, sensor and accelerometer traces with a time cursor,
// transport controls and a trial browser with the forest's out-of-fold predictions.
#include <imgui.h>

#include <memory>
#include <vector>

#include "views/context.hpp"

namespace ta::views {

class FsrMapView {
 public:
  void draw(const ViewContext& ctx);

 private:
  void drawBrowser(const ViewContext& ctx, float width);
  void drawMap(const ViewContext& ctx, ImVec2 size);
  void drawTraces(const ViewContext& ctx, ImVec2 size);
  void refreshCaches(const ViewContext& ctx);

  int participantFilter_ = -1, emotionFilter_ = -1, gestureFilter_ = -1;
  int chosenParticipant_ = -1;  // the UI's participant last adopted as the filter
  bool onlyErrors_ = false;
  // Caches keyed by the snapshot they were computed from.
  const Study* cachedStudy_ = nullptr;
  std::shared_ptr<const Analysis> cachedAnalysis_;
  int cachedTrial_ = -1;
  std::vector<int> sampleOfTrial_;  // trial -> sample index of the analysis, -1 if not analysed
  std::vector<int> top3_;
  std::vector<float> layoutX_, layoutY_;  // usable 2-D positions (synthesised if degenerate)
  float trialPeak_ = 1;
};

}  // namespace ta::views
