#pragma once
// Running the demo (a player's virtual robot or a live stream) on a platform: in a window until a
// key or a click (or the window closes), or headless for a fixed number of frames (tests,
// `screenshot --animate SECONDS --view live`).
#include <functional>
#include <vector>

#include "app/demo/demo_player.hpp"
#include "app/platform/platform.hpp"
#include "io/png.hpp"

namespace ta::app {

// What the demo shows next, `seconds` of wall (or stream) time after the previous frame: the
// player's frame after advancing it, or a live session's latest snapshot.
using DemoSource = std::function<views::DemoFrame(double seconds)>;
DemoSource playerSource(DemoPlayer& player, double speed = 1);

// Windowed, in real time; returns the frames drawn.
int runDemoWindow(Platform& platform, const DemoSource& source);

// Headless: `frames` images `1/fps` apart, the first one after `1/fps`.
std::vector<io::Image> renderDemoFrames(Platform& platform, const DemoSource& source, int frames,
                                        double fps);

}  // namespace ta::app
