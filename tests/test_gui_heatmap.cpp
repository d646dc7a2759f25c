// The FSR map's heat map (views/heatmap.*), rendered headless (EGL): the coarse field grid
// reproduces a per-pixel evaluation of the Gaussian field, the per-pixel evaluation matches the
// formula computed here on the CPU, and a request is re-rendered only when something changed.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "app/platform/platform.hpp"
#include "views/heatmap.hpp"

namespace ta {
namespace {

// A body like the default robot's: 56 sensors on an oval, ~3 cm apart, random readings.
views::HeatmapRequest request(int width, int height, uint32_t seed) {
  views::HeatmapRequest r;
  r.width = width, r.height = height;
  r.xmin = -0.20f, r.xmax = 0.20f, r.ymin = -0.28f, r.ymax = 0.28f;
  r.bodyCentreX = 0, r.bodyCentreY = 0, r.bodyHalfX = 0.18f, r.bodyHalfY = 0.26f;
  r.bodyExponent = 2.6f;
  r.sigma = 0.021f;
  uint32_t state = seed;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 24);
  };
  for (int i = 0; i < 56; ++i) {
    const int row = i / 7, col = i % 7;
    const float x = -0.135f + 0.045f * float(col) + (row % 2 ? 0.0225f : 0.0f) * 0.5f;
    const float y = -0.21f + 0.06f * float(row);
    // Mostly light touches, a few strong ones: peaks and flat areas both occur.
    const float v = next() < 0.2f ? next() : 0.1f * next();
    r.sensors.push_back({x, y, v});
  }
  return r;
}

std::vector<uint8_t> readTexture(ImTextureID id, int width, int height) {
  std::vector<uint8_t> rgba(size_t(width) * height * 4);
  GLint previous = 0;
  glGetIntegerv(GL_TEXTURE_BINDING_2D, &previous);
  glBindTexture(GL_TEXTURE_2D, GLuint(reinterpret_cast<intptr_t>(id)));
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  glBindTexture(GL_TEXTURE_2D, GLuint(previous));
  return rgba;
}

// shaders/heatmap_frag.glsl's colour map, for the CPU reference.
std::array<float, 3> heat(float t) {
  static const float c[5][3] = {{1.000f, 0.992f, 0.902f},
                                {0.996f, 0.851f, 0.463f},
                                {0.992f, 0.553f, 0.235f},
                                {0.890f, 0.102f, 0.110f},
                                {0.502f, 0.000f, 0.149f}};
  t = std::clamp(t, 0.0f, 1.0f) * 4;
  const int i = std::min(3, int(t));
  const float f = t - float(i);
  return {c[i][0] + f * (c[i + 1][0] - c[i][0]), c[i][1] + f * (c[i + 1][1] - c[i][1]),
          c[i][2] + f * (c[i + 1][2] - c[i][2])};
}

class GuiHeatmap : public ::testing::Test {
 protected:
  void SetUp() override {
    app::PlatformOptions po;
    po.width = 64, po.height = 64;
    po.fixedDeltaTime = 1.0f / 60;
    platform_ = app::createHeadlessPlatform(po);
    platform_->beginFrame(0);  // a current context inside a frame, as in the app
    renderer_ = std::make_unique<views::HeatmapRenderer>();
    ASSERT_TRUE(renderer_->ok());
  }
  void TearDown() override {
    renderer_.reset();
    platform_->endFrame();
    platform_.reset();
  }
  std::unique_ptr<app::Platform> platform_;
  std::unique_ptr<views::HeatmapRenderer> renderer_;
};

TEST(GuiHeatmapGrid, PitchIsASixthOfSigmaAndNeverFinerThanTheOutput) {
  views::HeatmapRequest r = request(255, 351, 1);
  const views::FieldGrid g = views::fieldGridFor(r);
  // 0.40 m x 0.56 m at 0.021 / 6 m: ceil(114.3) + 1 x ceil(160) + 1 texels.
  EXPECT_EQ(g.width, 116);
  EXPECT_EQ(g.height, 161);
  r.width = 40, r.height = 30;  // a small map: the output's own pixels
  EXPECT_EQ(views::fieldGridFor(r).width, 40);
  EXPECT_EQ(views::fieldGridFor(r).height, 30);
  r = request(255, 351, 1);
  r.fieldPitch = 0;  // per pixel
  EXPECT_EQ(views::fieldGridFor(r).width, 255);
  EXPECT_EQ(views::fieldGridFor(r).height, 351);
}

// The picture of the coarse grid is the per-pixel picture: no visible difference.
TEST_F(GuiHeatmap, CoarseGridMatchesThePerPixelField) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    views::HeatmapRequest r = request(255, 351, seed);
    const auto coarse = readTexture(renderer_->render(r), r.width, r.height);
    const views::FieldGrid g = renderer_->lastFieldGrid();
    // The point: far fewer Gaussian evaluations than pixels (the real map's sigma is 1.6x this
    // test's, so there the grid is ~1/8 of the pixels).
    EXPECT_LT(g.width * g.height * 4, r.width * r.height);
    r.fieldPitch = 0;
    const auto exact = readTexture(renderer_->render(r), r.width, r.height);
    int worst = 0;
    size_t inside = 0;
    for (size_t i = 0; i < exact.size(); i += 4) {
      EXPECT_EQ(coarse[i + 3], exact[i + 3]) << "mask differs at pixel " << i / 4;
      if (exact[i + 3] == 0) continue;
      ++inside;
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(int(coarse[i + c]) - int(exact[i + c])));
    }
    EXPECT_GT(inside, exact.size() / 4 / 2);  // the body fills most of the texture
    // Of 255; the previous half-resolution rendering, magnified, was 4-7 off on these fields.
    EXPECT_LE(worst, 7) << "seed " << seed;
  }
}

// The per-pixel evaluation is the documented field: v = sum w v / max(sum w, 1), Gaussian w.
TEST_F(GuiHeatmap, PerPixelFieldIsTheGaussianWeightedAverage) {
  views::HeatmapRequest r = request(120, 168, 7);
  r.fieldPitch = 0;
  const auto exact = readTexture(renderer_->render(r), r.width, r.height);
  int worst = 0, checked = 0;
  for (int y = 2; y < r.height; y += 7)
    for (int x = 3; x < r.width; x += 5) {
      const size_t i = (size_t(y) * r.width + x) * 4;
      if (exact[i + 3] != 255) continue;  // inside the body only (no edge blending)
      const float px = r.xmin + (float(x) + 0.5f) / float(r.width) * (r.xmax - r.xmin);
      const float py = r.ymin + (float(y) + 0.5f) / float(r.height) * (r.ymax - r.ymin);
      double ws = 0, vs = 0;
      for (const auto& s : r.sensors) {
        const double d2 = double(px - s.x) * (px - s.x) + double(py - s.y) * (py - s.y);
        const double w = std::exp(-d2 / (2.0 * r.sigma * r.sigma));
        ws += w, vs += w * s.value;
      }
      const auto rgb = heat(float(vs / std::max(ws, 1.0)));
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(int(exact[i + c]) - int(std::lround(255 * rgb[c]))));
      ++checked;
    }
  EXPECT_GT(checked, 300);
  EXPECT_LE(worst, 2);
}

TEST_F(GuiHeatmap, RendersOnlyWhenTheRequestChanges) {
  views::HeatmapRequest r = request(100, 140, 4);
  renderer_->render(r);
  const int first = renderer_->passes();
  renderer_->render(r);
  EXPECT_EQ(renderer_->passes(), first);  // the same readings: the texture is reused
  r.sensors[10].value += 0.25f;
  renderer_->render(r);
  EXPECT_EQ(renderer_->passes(), first + 1);  // a new reading
  r.sigma *= 1.5f;
  renderer_->render(r);
  EXPECT_EQ(renderer_->passes(), first + 2);  // new geometry
  r.width = 60;
  const auto texture = readTexture(renderer_->render(r), 60, r.height);
  EXPECT_EQ(renderer_->passes(), first + 3);
  EXPECT_GT(*std::max_element(texture.begin(), texture.end()), 0);  // resized and drawn
}

}  // namespace
}  // namespace ta
