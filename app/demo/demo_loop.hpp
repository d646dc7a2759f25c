#pragma once
// Running the demo on a platform: in a window until a key or a click (or the window closes), or
// headless for a fixed number of frames (tests, `screenshot --animate SECONDS --view live`).
#include <vector>

#include "app/demo/demo_player.hpp"
#include "app/platform/platform.hpp"
#include "io/png.hpp"

namespace ta::app {

// Windowed: the stream plays in real time times `speed`; returns the frames drawn.
int runDemoWindow(Platform& platform, DemoPlayer& player, double speed);

// Headless: `frames` images `1/fps` of stream time apart (times `speed`), the first one after
// `1/fps` of play.
std::vector<io::Image> renderDemoFrames(Platform& platform, DemoPlayer& player, int frames,
                                        double fps, double speed = 1);

}  // namespace ta::app
