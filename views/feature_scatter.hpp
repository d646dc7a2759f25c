#pragma once
// Two features against each other, one point per trial of the analysis, coloured by its class
// (emotion or gesture): the Features view's scatter and its figure. Hovering finds the trial
// nearest the mouse; the view opens it in the FSR map.
#include <imgui.h>

#include <string>
#include <vector>

#include "core/evaluation/analysis.hpp"
#include "views/canvas.hpp"

namespace ta::views {

struct ScatterPoint {
  int trial = -1;                  // study trial index
  int participant = -1;            // study participant index
  int emotion = -1, gesture = -1;  // class indices of the affect and gesture recognisers (-1)
  int cls = -1;                    // index into FeatureScatter::classes (emotion or gesture)
  float x = 0, y = 0;
};
struct FeatureScatter {
  int featureX = -1, featureY = -1;  // feature columns
  bool byGesture = false;            // coloured by gesture instead of emotion
  std::vector<std::string> classes;  // class codes of the colouring ("HA-N", "PAT")
  std::vector<std::string> emotions, gestures, participants;  // codes and ids of the points
  std::vector<ScatterPoint> points;
};

// The analysis' samples (its trials) at features fx, fy, classed by emotion (affect pooled CV) or
// by gesture (gesture pooled CV). Empty points when that recogniser or the features are absent.
FeatureScatter featureScatter(const Analysis& a, int fx, int fy, bool gestures);

// The colour of class k of n in the scatter.
Colour classColour(int k);

// Draws the points over [min, max] with axes named by `names` (readable feature names) and a
// legend of the classes (when they fit). `highlight` (a point index, -1) is drawn ringed. Returns
// the point nearest the mouse within a few pixels (-1). `screen` (optional) receives every
// point's position.
int drawFeatureScatter(Canvas& canvas, ImVec2 min, ImVec2 max, const FeatureScatter& scatter,
                       const std::string& xName, const std::string& yName, int highlight,
                       const char* title, float scale, std::vector<ImVec2>* screen = nullptr);

// The numbers behind the scatter: trial, participant, emotion, gesture, x, y (named by feature).
std::string featureScatterCsv(const FeatureScatter& scatter, const std::string& xName,
                              const std::string& yName);

}  // namespace ta::views
