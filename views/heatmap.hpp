#pragma once
// GPU heat map of the FSR map: renders shaders/heatmap_*.glsl into a texture that the view shows
// with ImGui::Image. UI thread only; needs a current OpenGL 3.3 context.
//
// Two passes: the field pass evaluates the Gaussian interpolation between the sensors on a
// coarse grid (a texel every sigma/6; every texel loops over all sensors), the colour pass
// magnifies it bilinearly at the requested (on-screen) resolution and applies the colour map and
// the body mask per pixel. The field is smooth at that scale, so the picture matches a per-pixel
// evaluation (within 7/255, tests/test_gui_heatmap.cpp) for ~1/8 of its Gaussian evaluations
// (half those of a per-pixel pass at half resolution; bench/bench_frame BM_Heatmap).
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
  // Spacing of the field grid in units of sigma; <= 0 evaluates the field at every output pixel
  // (the reference the tests and bench/bench_frame compare the coarse grid with).
  float fieldPitch = 1.0f / 6;
  std::vector<HeatmapSensor> sensors;
};

// Size of the field grid for a request: texels at most fieldPitch * sigma apart, never more
// than the output texture has (then the field is evaluated per output pixel).
struct FieldGrid {
  int width = 0, height = 0;
};
FieldGrid fieldGridFor(const HeatmapRequest& request);

class HeatmapRenderer {
 public:
  HeatmapRenderer();
  ~HeatmapRenderer();
  HeatmapRenderer(const HeatmapRenderer&) = delete;
  HeatmapRenderer& operator=(const HeatmapRenderer&) = delete;

  // Renders and returns the texture to draw with uv0 = (0, 1), uv1 = (1, 0) (GL rows are
  // bottom-up). Restores the framebuffer, viewport, program and texture bindings it changes.
  // A request equal to the previous one reuses its texture (no GL work): a paused trial costs
  // nothing per frame.
  ImTextureID render(const HeatmapRequest& request);
  bool ok() const { return field_.program != 0 && colour_.program != 0; }
  int passes() const { return passes_; }  // renders that ran the shaders (tests, benchmarks)
  FieldGrid lastFieldGrid() const { return {field_.width, field_.height}; }
  // The request last rendered (bench/bench_frame replays the FSR map's own).
  const HeatmapRequest& lastRequest() const { return last_; }

 private:
  // A program with the framebuffer and texture it renders into.
  struct Pass {
    unsigned program = 0, fbo = 0, texture = 0;
    int width = 0, height = 0;
    bool complete = false;  // the framebuffer can be rendered into
  };
  // (Re)allocates the pass's texture if the size changed; false if it cannot be rendered into.
  bool resize(Pass& pass, int width, int height, unsigned internalFormat);
  void draw(const HeatmapRequest& request);  // both passes; targets bound and sized

  Pass field_, colour_;
  unsigned vao_ = 0, sensorTexture_ = 0;
  int sensorCapacity_ = 0;  // texels allocated in sensorTexture_
  HeatmapRequest last_;
  bool haveLast_ = false;
  int passes_ = 0;
  int locSensors_ = -1, locCount_ = -1, locSigma_ = -1, locFieldBounds_ = -1;
  int locField_ = -1, locBounds_ = -1, locCentre_ = -1, locHalf_ = -1, locExponent_ = -1,
      locGamma_ = -1;
};

}  // namespace ta::views
