#pragma once
// View 1, the live FSR map: the robot's body (top view) with its pressure sensors at their
// layout positions, shaded by the selected trial's pressure at the current time (GPU heat map),
// the top-3 variance sensors highlighted, sensor and accelerometer traces with a time cursor,
// transport controls and a trial browser with the forest's out-of-fold predictions.
#include <imgui.h>

#include <memory>
#include <string>
#include <vector>

#include "views/context.hpp"

namespace ta::views {

// The colour of a reading at `fraction` of the colour bar (0..1): the heat map's ramp, the
// sensors' discs and the bar itself.
ImU32 readingColour(float fraction);

class FsrMapView {
 public:
  void draw(const ViewContext& ctx);
  // The trial before (direction < 0) or after `trial` among the browser's filtered trials of
  // the last frame; -1 when there is none.
  int neighbour(int trial, int direction) const;
  // The browser's filtered trials of the last frame, ascending.
  const std::vector<int>& shownTrials() const { return filtered_; }
  struct Filters {
    int participant = -1, emotion = -1, gesture = -1;  // -1 = all
  };
  // Where the last frame drew each sensor (screen position) and its reading as a fraction of
  // the colour bar, and the bar's rectangle (0 at the bottom): what a pixel read-back checks.
  struct SensorDot {
    ImVec2 centre;
    float value = 0;
  };
  const std::vector<SensorDot>& sensorDots() const { return sensorDots_; }
  ImVec2 colourBarMin() const { return barMin_; }
  ImVec2 colourBarMax() const { return barMax_; }
  Filters filters() const { return {participantFilter_, emotionFilter_, gestureFilter_}; }
  void setFilters(const Filters& f) {
    participantFilter_ = f.participant, emotionFilter_ = f.emotion, gestureFilter_ = f.gesture;
  }

 private:
  void drawBrowser(const ViewContext& ctx, float width);
  void drawBrowserButton(const ViewContext& ctx);
  // The trials the browser's filters let through, ascending.
  std::vector<int> filteredTrials(const ViewContext& ctx) const;
  void drawMap(const ViewContext& ctx, ImVec2 size);
  void drawTraces(const ViewContext& ctx, ImVec2 size);
  void refreshCaches(const ViewContext& ctx);
  void collectConditions(const Study& study);
  std::string conditionOf(const Trial& trial, size_t key) const;

  int participantFilter_ = -1, emotionFilter_ = -1, gestureFilter_ = -1;
  int chosenParticipant_ = -1;   // the UI's participant last adopted as the filter
  std::vector<int> adoptedSet_;  // the UI's trial set (ShowTrialsCommand) last adopted
  bool onlyErrors_ = false;
  std::vector<int> filtered_;  // filteredTrials of this frame (the browser, previous/next)
  bool browserInline_ = true;
  std::vector<SensorDot> sensorDots_;
  ImVec2 barMin_, barMax_;
  std::vector<std::string> conditionKeys_;                 // the trials' condition columns
  std::vector<std::vector<std::string>> conditionValues_;  // per key, sorted
  std::vector<int> conditionFilter_;                       // per key: a value index, -1 = all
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
