#define GL_GLEXT_PROTOTYPES 1
#include "views/heatmap.hpp"

#include <GL/glcorearb.h>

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

}  // namespace

HeatmapRenderer::HeatmapRenderer() {
  const GLuint vs = compile(GL_VERTEX_SHADER, kShader_heatmap_vert);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, kShader_heatmap_frag);
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(program_, sizeof log, nullptr, log);
    glDeleteProgram(program_);
    program_ = 0;
    throw std::runtime_error(std::string("heat-map shader does not link: ") + log);
  }
  locSensors_ = glGetUniformLocation(program_, "sensors");
  locCount_ = glGetUniformLocation(program_, "sensorCount");
  locSigma_ = glGetUniformLocation(program_, "sigma");
  locBounds_ = glGetUniformLocation(program_, "bounds");
  locCentre_ = glGetUniformLocation(program_, "bodyCentre");
  locHalf_ = glGetUniformLocation(program_, "bodyHalfSize");
  locExponent_ = glGetUniformLocation(program_, "bodyExponent");
  locGamma_ = glGetUniformLocation(program_, "gamma");
  glGenVertexArrays(1, &vao_);
  glGenTextures(1, &sensorTexture_);
  glBindTexture(GL_TEXTURE_2D, sensorTexture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

HeatmapRenderer::~HeatmapRenderer() {
  if (program_) glDeleteProgram(program_);
  if (vao_) glDeleteVertexArrays(1, &vao_);
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  if (target_) glDeleteTextures(1, &target_);
  if (sensorTexture_) glDeleteTextures(1, &sensorTexture_);
}

namespace {
bool sameRequest(const HeatmapRequest& a, const HeatmapRequest& b) {
  if (a.width != b.width || a.height != b.height || a.xmin != b.xmin || a.ymin != b.ymin ||
      a.xmax != b.xmax || a.ymax != b.ymax || a.bodyCentreX != b.bodyCentreX ||
      a.bodyCentreY != b.bodyCentreY || a.bodyHalfX != b.bodyHalfX || a.bodyHalfY != b.bodyHalfY ||
      a.bodyExponent != b.bodyExponent || a.sigma != b.sigma || a.gamma != b.gamma ||
      a.sensors.size() != b.sensors.size())
    return false;
  for (size_t i = 0; i < a.sensors.size(); ++i)
    if (a.sensors[i].x != b.sensors[i].x || a.sensors[i].y != b.sensors[i].y ||
        a.sensors[i].value != b.sensors[i].value)
      return false;
  return true;
}
}  // namespace

ImTextureID HeatmapRenderer::render(const HeatmapRequest& r) {
  if (!program_ || r.width < 1 || r.height < 1) return nullptr;
  if (haveLast_ && sameRequest(r, last_))
    return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(target_));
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

  if (r.width != width_ || r.height != height_ || !fbo_) {
    if (!fbo_) glGenFramebuffers(1, &fbo_);
    if (!target_) glGenTextures(1, &target_);
    glBindTexture(GL_TEXTURE_2D, target_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, r.width, r.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target_, 0);
    width_ = r.width;
    height_ = r.height;
  }

  std::vector<float> texels(std::max<size_t>(1, r.sensors.size()) * 4, 0.0f);
  for (size_t i = 0; i < r.sensors.size(); ++i) {
    texels[i * 4 + 0] = r.sensors[i].x;
    texels[i * 4 + 1] = r.sensors[i].y;
    texels[i * 4 + 2] = r.sensors[i].value;
  }
  glBindTexture(GL_TEXTURE_2D, sensorTexture_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, GLsizei(texels.size() / 4), 1, 0, GL_RGBA, GL_FLOAT,
               texels.data());

  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, r.width, r.height);
  glDisable(GL_BLEND);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
  glUseProgram(program_);
  glUniform1i(locSensors_, 0);
  glUniform1i(locCount_, GLint(r.sensors.size()));
  glUniform1f(locSigma_, r.sigma);
  glUniform4f(locBounds_, r.xmin, r.ymin, r.xmax, r.ymax);
  glUniform2f(locCentre_, r.bodyCentreX, r.bodyCentreY);
  glUniform2f(locHalf_, r.bodyHalfX, r.bodyHalfY);
  glUniform1f(locExponent_, r.bodyExponent);
  glUniform1f(locGamma_, r.gamma);
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);

  glBindVertexArray(GLuint(prevVao));
  glUseProgram(GLuint(prevProgram));
  glBindTexture(GL_TEXTURE_2D, GLuint(prevTexture));
  glActiveTexture(GLenum(prevActive));
  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(prevFbo));
  glViewport(prevViewport[0], prevViewport[1], prevViewport[2], prevViewport[3]);
  if (blend) glEnable(GL_BLEND);
  if (scissor) glEnable(GL_SCISSOR_TEST);
  return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(target_));
}

}  // namespace ta::views
