#pragma once
// `touchaffect screenshot --animate SECONDS --view fsr_map|live`: an animated GIF (io/gif.hpp) of
// a trial's playback on the FSR map, or of the live demo (app/demo: the virtual robot's touches
// recognised as they happen, with captions), rendered headless.
#include <string>

#include "app/gui/gui.hpp"
#include "io/gif.hpp"

namespace ta::app {

struct AnimateOptions {
  double seconds = 8;
  double fps = 10;
  int touches = 9;  // live: touches of the held-out participant the demo plays
};

struct AnimateResult {
  std::string file;  // OUT/VIEW.gif
  int frames = 0;
  io::GifStats gif;
  double seconds = 0;  // wall time of the whole capture
};

// `shots.views` holds exactly one of fsr_map and live; the study, size, scale, trees (fsr_map:
// the analysis behind the trial browser) and live trees come from `shots`.
AnimateResult renderAnimation(const ScreenshotOptions& shots, const AnimateOptions& options);

}  // namespace ta::app
