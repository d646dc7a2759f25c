#define GL_GLEXT_PROTOTYPES 1
#include "views/heatmap.hpp"

#include <GL/glcorearb.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "embedded_shaders.hpp"

namespace ta::views {
namespace {

GLuint compile(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw std::runtime_error(std::string("heat-map shader does not compile: ") + log);
  }
  return shader;
}

GLuint link(const char* vertex, const char* fragment) {
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex);
  GLuint fs = 0;
  try {
    fs = compile(GL_FRAGMENT_SHADER, fragment);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    glDeleteProgram(program);
    throw std::runtime_error(std::string("heat-map shader does not link: ") + log);
  }
  return program;
}

bool sameGeometry(const HeatmapRequest& a, const HeatmapRequest& b) {
  if (a.width != b.width || a.height != b.height || a.xmin != b.xmin || a.ymin != b.ymin ||
      a.xmax != b.xmax || a.ymax != b.ymax || a.bodyCentreX != b.bodyCentreX ||
      a.bodyCentreY != b.bodyCentreY || a.bodyHalfX != b.bodyHalfX || a.bodyHalfY != b.bodyHalfY ||
      a.bodyExponent != b.bodyExponent || a.sigma != b.sigma || a.gamma != b.gamma ||
      a.fieldPitch != b.fieldPitch || a.sensors.size() != b.sensors.size())
    return false;
  for (size_t i = 0; i < a.sensors.size(); ++i)
    if (a.sensors[i].x != b.sensors[i].x || a.sensors[i].y != b.sensors[i].y) return false;
  return true;
}
bool sameValues(const HeatmapRequest& a, const HeatmapRequest& b) {
  for (size_t i = 0; i < a.sensors.size(); ++i)
    if (a.sensors[i].value != b.sensors[i].value) return false;
  return true;
}

ImTextureID textureId(unsigned texture) {
  return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture));
}

}  // namespace

FieldGrid fieldGridFor(const HeatmapRequest& r) {
  // Bilinear interpolation of a Gaussian of radius s sampled every h is off by up to about
  // h^2 / (8 s^2) of its height along each axis: at h = s/6 the colours stay within 7/255 of a
  // per-pixel evaluation (tests/test_gui_heatmap.cpp), as close as a half-resolution per-pixel
  // rendering magnified by ImGui.
  if (r.fieldPitch <= 0) return {r.width, r.height};
  const double pitch = std::max(1e-9, double(r.sigma) * double(r.fieldPitch));
  auto cells = [&](double extent, int limit) {
    const double n = std::ceil(std::abs(extent) / pitch) + 1;
    return std::clamp(n < double(limit) ? int(n) : limit, std::min(2, limit), limit);
  };
  return {cells(r.xmax - r.xmin, r.width), cells(r.ymax - r.ymin, r.height)};
}

HeatmapRenderer::HeatmapRenderer() {
  field_.program = link(kShader_heatmap_vert, kShader_heatmap_field_frag);
  try {
    colour_.program = link(kShader_heatmap_vert, kShader_heatmap_frag);
  } catch (...) {
    glDeleteProgram(field_.program);
    field_.program = 0;
    throw;
  }
  locSensors_ = glGetUniformLocation(field_.program, "sensors");
  locCount_ = glGetUniformLocation(field_.program, "sensorCount");
  locSigma_ = glGetUniformLocation(field_.program, "sigma");
  locFieldBounds_ = glGetUniformLocation(field_.program, "bounds");
  locField_ = glGetUniformLocation(colour_.program, "field");
  locBounds_ = glGetUniformLocation(colour_.program, "bounds");
  locCentre_ = glGetUniformLocation(colour_.program, "bodyCentre");
  locHalf_ = glGetUniformLocation(colour_.program, "bodyHalfSize");
  locExponent_ = glGetUniformLocation(colour_.program, "bodyExponent");
  locGamma_ = glGetUniformLocation(colour_.program, "gamma");
  glGenVertexArrays(1, &vao_);
  GLint prevTexture = 0;
  glGetIntegerv(GL_TEXTURE_BINDING_2D, &prevTexture);
  glGenTextures(1, &sensorTexture_);
  glBindTexture(GL_TEXTURE_2D, sensorTexture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, GLuint(prevTexture));
}

HeatmapRenderer::~HeatmapRenderer() {
  for (Pass* p : {&field_, &colour_}) {
    if (p->program) glDeleteProgram(p->program);
    if (p->fbo) glDeleteFramebuffers(1, &p->fbo);
    if (p->texture) glDeleteTextures(1, &p->texture);
  }
  if (vao_) glDeleteVertexArrays(1, &vao_);
  if (sensorTexture_) glDeleteTextures(1, &sensorTexture_);
}

bool HeatmapRenderer::resize(Pass& pass, int width, int height, unsigned internalFormat) {
  if (pass.fbo && pass.width == width && pass.height == height) return pass.complete;
  if (!pass.fbo) glGenFramebuffers(1, &pass.fbo);
  if (!pass.texture) glGenTextures(1, &pass.texture);
  glBindTexture(GL_TEXTURE_2D, pass.texture);
  glTexImage2D(GL_TEXTURE_2D, 0, GLint(internalFormat), width, height, 0,
               internalFormat == GL_R16F ? GL_RED : GL_RGBA,
               internalFormat == GL_R16F ? GL_FLOAT : GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindFramebuffer(GL_FRAMEBUFFER, pass.fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, pass.texture, 0);
  pass.width = width;
  pass.height = height;
  // A size or format the driver cannot render into: no picture rather than garbage.
  pass.complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  return pass.complete;
}

ImTextureID HeatmapRenderer::render(const HeatmapRequest& r) {
  if (!ok() || r.width < 1 || r.height < 1) return nullptr;
  if (haveLast_ && sameGeometry(r, last_) && sameValues(r, last_))
    return textureId(colour_.texture);
  last_ = r;
  haveLast_ = true;
  ++passes_;
  GLint prevFbo = 0, prevProgram = 0, prevVao = 0, prevTexture = 0, prevActive = 0;
  GLint prevViewport[4] = {};
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prevFbo);
  glGetIntegerv(GL_CURRENT_PROGRAM, &prevProgram);
  glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &prevVao);
  glGetIntegerv(GL_ACTIVE_TEXTURE, &prevActive);
  glActiveTexture(GL_TEXTURE0);
  glGetIntegerv(GL_TEXTURE_BINDING_2D, &prevTexture);
  glGetIntegerv(GL_VIEWPORT, prevViewport);
  const GLboolean blend = glIsEnabled(GL_BLEND);
  const GLboolean scissor = glIsEnabled(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_SCISSOR_TEST);
  glBindVertexArray(vao_);

  const FieldGrid grid = fieldGridFor(r);
  const bool targets = resize(field_, grid.width, grid.height, GL_R16F) &&
                       resize(colour_, r.width, r.height, GL_RGBA8);
  if (targets) draw(r);

  glBindVertexArray(GLuint(prevVao));
  glUseProgram(GLuint(prevProgram));
  glBindTexture(GL_TEXTURE_2D, GLuint(prevTexture));
  glActiveTexture(GLenum(prevActive));
  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(prevFbo));
  glViewport(prevViewport[0], prevViewport[1], prevViewport[2], prevViewport[3]);
  if (blend) glEnable(GL_BLEND);
  if (scissor) glEnable(GL_SCISSOR_TEST);
  if (!targets) {
    haveLast_ = false;  // retried with the next request
    return nullptr;
  }
  return textureId(colour_.texture);
}

void HeatmapRenderer::draw(const HeatmapRequest& r) {
  // Field pass: only the sensors' values change while a trial plays.
  std::vector<float> texels(std::max<size_t>(1, r.sensors.size()) * 4, 0.0f);
  for (size_t i = 0; i < r.sensors.size(); ++i) {
    texels[i * 4 + 0] = r.sensors[i].x;
    texels[i * 4 + 1] = r.sensors[i].y;
    texels[i * 4 + 2] = r.sensors[i].value;
  }
  glBindTexture(GL_TEXTURE_2D, sensorTexture_);
  const int count = int(texels.size() / 4);
  if (count == sensorCapacity_) {  // same storage: no reallocation in the driver
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, count, 1, GL_RGBA, GL_FLOAT, texels.data());
  } else {
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, count, 1, 0, GL_RGBA, GL_FLOAT, texels.data());
    sensorCapacity_ = count;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, field_.fbo);
  glViewport(0, 0, field_.width, field_.height);
  glUseProgram(field_.program);
  glUniform1i(locSensors_, 0);
  glUniform1i(locCount_, GLint(r.sensors.size()));
  glUniform1f(locSigma_, r.sigma);
  // Texel centres of the grid land on the same world points as in the colour pass's texture.
  glUniform4f(locFieldBounds_, r.xmin, r.ymin, r.xmax, r.ymax);
  glDrawArrays(GL_TRIANGLES, 0, 3);

  // Colour pass at the output resolution.
  glBindFramebuffer(GL_FRAMEBUFFER, colour_.fbo);
  glViewport(0, 0, colour_.width, colour_.height);  // every pixel written: no clear needed
  glUseProgram(colour_.program);
  glBindTexture(GL_TEXTURE_2D, field_.texture);
  glUniform1i(locField_, 0);
  glUniform4f(locBounds_, r.xmin, r.ymin, r.xmax, r.ymax);
  glUniform2f(locCentre_, r.bodyCentreX, r.bodyCentreY);
  glUniform2f(locHalf_, r.bodyHalfX, r.bodyHalfY);
  glUniform1f(locExponent_, r.bodyExponent);
  glUniform1f(locGamma_, r.gamma);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

}  // namespace ta::views
