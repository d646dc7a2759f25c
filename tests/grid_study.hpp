#pragma once
// A study skeleton on a small pressure grid (HAART-like: taxels only, gestures, no emotions) for
// tests that build their own trials: the layout, the gestures and participants P1..Pn.
#include <string>
#include <vector>

#include "core/study.hpp"

namespace ta::testing {

inline Study gridStudy(int rows, int cols, std::vector<std::string> gestures, int participants) {
  Study s;
  s.layout.gridRows = rows;
  s.layout.gridCols = cols;
  for (int c = 0; c < rows * cols; ++c)
    s.layout.pressure.push_back(
        {"c" + std::to_string(c), "grid", Eigen::Vector3f(float(c % cols), float(c / cols), 0)});
  s.gestures = std::move(gestures);
  for (int p = 1; p <= participants; ++p)
    s.participants.push_back("P" + std::to_string(p));
  return s;
}

// Each trial's gesture, in trial order.
inline std::vector<int> gestureLabels(const Study& s) {
  std::vector<int> l;
  for (const Trial& t : s.trials)
    l.push_back(t.gesture);
  return l;
}

}  // namespace ta::testing
