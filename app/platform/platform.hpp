#pragma once
// One small platform interface with two implementations (as polyscope does): a GLFW window with
// an OpenGL 3.3 core context, and a surfaceless EGL context rendering into a framebuffer object
// for headless screenshots. Both own the Dear ImGui context and its OpenGL 3 renderer. Only the
// thread that created a Platform may call it (GL and ImGui are single-threaded).
#include <memory>
#include <string>

#include "io/png.hpp"

namespace ta::app {

struct PlatformOptions {
  int width = 1280;  // window size in screen coordinates (headless: pixels)
  int height = 800;
  std::string title = "TouchAffect";
  float scale = 0;           // UI scale; 0 = the monitor's content scale (headless: 1)
  float fixedDeltaTime = 0;  // > 0: every frame advances by this (headless and tests: 1/60)
  bool vsync = true;
  bool fullscreen = false;  // windowed: the primary monitor at its current video mode
};

class Platform {
 public:
  virtual ~Platform() = default;
  virtual bool headless() const = 0;
  // UI scale for fonts and sizes (content scale of the monitor, or the requested one).
  virtual float scale() const = 0;
  // Polls (windowed: waits at most `waitSeconds` for an event, 0 = just poll), starts an ImGui
  // frame. Returns false when the user closed the window.
  virtual bool beginFrame(double waitSeconds) = 0;
  // Renders ImGui's draw data and presents it (windowed: swap; headless: into the FBO).
  virtual void endFrame() = 0;
  // Ends the ImGui frame without rendering it: a headless warm-up frame, whose layout the next
  // frame needs but whose pixels nobody reads.
  virtual void discardFrame() = 0;
  // Blocks until the GPU (llvmpipe: its rasteriser threads) has finished the frame, so a frame
  // time includes the rendering and not only the command submission.
  virtual void finish() = 0;
  // Wakes a beginFrame that is waiting for events; callable from any thread.
  virtual void wake() = 0;
  virtual void requestClose() = 0;
  // Reads back the last rendered frame, top row first.
  virtual io::Image capture() = 0;
  // Headless: changes the framebuffer size (per-view screenshots of other sizes).
  virtual void resize(int width, int height) = 0;
};

// True when a window can be opened (an X11 or Wayland display is set and GLFW initialises).
bool displayAvailable();

// Throw std::runtime_error when the context cannot be created, with the reason.
std::unique_ptr<Platform> createWindowedPlatform(const PlatformOptions& options);
std::unique_ptr<Platform> createHeadlessPlatform(const PlatformOptions& options);

}  // namespace ta::app
