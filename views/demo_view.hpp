#pragma once
// The demo (`touchaffect demo`): a caption band saying what the viewer sees, above the Live view
// of the virtual robot's touches (the body map lighting up, the affect grid deciding as the touch
// happens). Draws only from an immutable DemoFrame.
#include <memory>
#include <string>

#include "views/live_view.hpp"

namespace ta::views {

struct DemoFrame {
  std::shared_ptr<const LiveSnapshot> live;
  std::string caption;  // one short sentence: what happens now
  std::string detail;   // a second, quieter line (the truth, the running tally)
  std::string hint;     // e.g. "press any key to quit"
};

class DemoView {
 public:
  // Fills the current ImGui window.
  void draw(const DemoFrame& frame, float scale);

 private:
  LiveView live_;
};

}  // namespace ta::views
