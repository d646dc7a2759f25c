#include "app/demo/demo_loop.hpp"

#include <imgui.h>

#include <algorithm>
#include <chrono>

#include "views/demo_view.hpp"
#include "views/style.hpp"

namespace ta::app {
namespace {

constexpr ImGuiWindowFlags kFullScreen =
    ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
    ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus |
    ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoTitleBar;

void drawDemo(views::DemoView& view, const views::DemoFrame& frame, float scale) {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
  ImGui::Begin("TouchAffect demo", nullptr, kFullScreen);
  view.draw(frame, scale);
  ImGui::End();
}

// Any key, character or mouse click ends the demo.
bool anyInput() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.InputQueueCharacters.Size > 0) return true;
  for (bool down : io.KeysDown)
    if (down) return true;
  for (int b = 0; b < 3; ++b)
    if (ImGui::IsMouseClicked(b)) return true;
  return false;
}

}  // namespace

DemoSource playerSource(DemoPlayer& player, double speed) {
  return [&player, speed](double seconds) {
    player.advance(seconds * speed);
    return player.frame();
  };
}

int runDemoWindow(Platform& platform, const DemoSource& source) {
  views::applyStyle(platform.scale());
  views::DemoView view;
  using Clock = std::chrono::steady_clock;
  auto last = Clock::now();
  int frames = 0;
  while (platform.beginFrame(0)) {
    const auto now = Clock::now();
    // A stalled frame (window dragged) does not make the stream jump ahead.
    const double dt = std::min(0.1, std::chrono::duration<double>(now - last).count());
    last = now;
    views::DemoFrame frame = source(dt);
    frame.hint = "press any key to quit";
    drawDemo(view, frame, platform.scale());
    const bool quit = anyInput();
    platform.endFrame();
    ++frames;
    if (quit) break;
  }
  return frames;
}

std::vector<io::Image> renderDemoFrames(Platform& platform, const DemoSource& source, int frames,
                                        double fps) {
  views::applyStyle(platform.scale());
  views::DemoView view;
  std::vector<io::Image> images;
  for (int k = 0; k < frames; ++k) {
    const views::DemoFrame frame = source(1 / fps);
    // The first frame lays the windows out (its sizes differ), unrasterised.
    if (k == 0) {
      platform.beginFrame(0);
      drawDemo(view, frame, platform.scale());
      platform.discardFrame();
    }
    platform.beginFrame(0);
    drawDemo(view, frame, platform.scale());
    platform.endFrame();
    images.push_back(platform.capture());
  }
  return images;
}

}  // namespace ta::app
