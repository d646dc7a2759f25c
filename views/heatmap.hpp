#pragma once
// GPU heat map of the FSR map: renders shaders/heatmap_*.glsl into a texture that the view shows
// with ImGui::Image. UI thread only; needs a current OpenGL 3.3 context.
#include <imgui.h>

#include <vector>

namespace ta::views {

struct HeatmapSensor {
  float x = 0, y = 0;  // world (metres, top view)
  float value = 0;     // normalised 0..1
};

struct HeatmapRequest {
  int width = 256, height = 256;                 // texture size in pixels
  float xmin = 0, ymin = 0, xmax = 1, ymax = 1;  // world rectangle the texture covers
  float bodyCentreX = 0.5f, bodyCentreY = 0.5f, bodyHalfX = 0.5f, bodyHalfY = 0.5f;
  float bodyExponent = 2.5f;  // superellipse; 2 = ellipse, >= 20 = rectangle
  float sigma = 0.03f;        // Gaussian radius in metres
  float gamma = 1.0f;
  std::vector<HeatmapSensor> sensors;
};

class HeatmapRenderer {
 public:
  HeatmapRenderer();
  ~HeatmapRenderer();
  HeatmapRenderer(const HeatmapRenderer&) = delete;
  HeatmapRenderer& operator=(const HeatmapRenderer&) = delete;

  // Renders and returns the texture to draw with uv0 = (0, 1), uv1 = (1, 0) (GL rows are
  // bottom-up). Restores the framebuffer, viewport and program it changes.
  // A request equal to the previous one reuses its texture (no GL work): a paused trial costs
  // nothing per frame.
  ImTextureID render(const HeatmapRequest& request);
  bool ok() const { return program_ != 0; }
  int passes() const { return passes_; }  // shader passes actually run (tests, benchmarks)

 private:
  unsigned program_ = 0, vao_ = 0, fbo_ = 0, target_ = 0, sensorTexture_ = 0;
  int width_ = 0, height_ = 0;
  HeatmapRequest last_;
  bool haveLast_ = false;
  int passes_ = 0;
  int locSensors_ = -1, locCount_ = -1, locSigma_ = -1, locBounds_ = -1, locCentre_ = -1,
      locHalf_ = -1, locExponent_ = -1, locGamma_ = -1;
};

}  // namespace ta::views
