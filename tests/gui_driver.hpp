#pragma once
// What the GUI tests that drive the app share: a frame with ImGui's mouse at a point, the
// messages a frame showed, and small simulated studies with a quick analysis's options.
#include <imgui.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "app/gui/gui.hpp"
#include "core/simulator/simulator.hpp"

namespace ta::testing {

// One interactive frame of `app` with the mouse at `at`, its left button down or not.
inline void pointerFrame(app::Platform& platform, app::App& app, ImVec2 at, bool down) {
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = at;
  io.MouseDown[0] = down;
  platform.beginFrame(0);
  app.frame("");
  platform.endFrame();
}

// Some message shown (views::messagesShown()) contains `part`.
inline bool contains(const std::vector<std::string>& messages, const std::string& part) {
  return std::any_of(messages.begin(), messages.end(),
                     [&](const std::string& m) { return m.find(part) != std::string::npos; });
}

// A simulated study of `participants` at `scale` of the default trials, on two threads.
inline std::shared_ptr<const Study> smallSimulatedStudy(int participants, double scale) {
  SimulatorOptions so;
  so.participants = participants;
  so.scale = scale;
  so.threads = 2;
  return std::make_shared<const Study>(simulateStudy(so));
}

}  // namespace ta::testing
