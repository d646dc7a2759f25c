// Headless platform: Mesa's surfaceless EGL platform (no X server), an OpenGL 3.3 core context
// and a framebuffer object. Recipe from docs/ARCHITECTURE.md, proven on llvmpipe.
#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <cstring>
#include <stdexcept>

#include "app/platform/platform.hpp"

namespace ta::app {
namespace {

#ifndef EGL_PLATFORM_SURFACELESS_MESA
#define EGL_PLATFORM_SURFACELESS_MESA 0x31DD
#endif

class EglPlatform final : public Platform {
 public:
  explicit EglPlatform(const PlatformOptions& options) : options_(options) {
    auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!getPlatformDisplay) throw std::runtime_error("EGL: eglGetPlatformDisplayEXT is missing");
    display_ = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, &major, &minor))
      throw std::runtime_error("EGL: cannot initialise the surfaceless Mesa display");
    if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error("EGL: OpenGL API unavailable");
    const EGLint configAttribs[] = {EGL_RED_SIZE,
                                    8,
                                    EGL_GREEN_SIZE,
                                    8,
                                    EGL_BLUE_SIZE,
                                    8,
                                    EGL_ALPHA_SIZE,
                                    8,
                                    EGL_RENDERABLE_TYPE,
                                    EGL_OPENGL_BIT,
                                    EGL_SURFACE_TYPE,
                                    EGL_PBUFFER_BIT,
                                    EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (!eglChooseConfig(display_, configAttribs, &config, 1, &count) || count < 1) {
      // The surfaceless platform may offer configs without a surface type.
      const EGLint relaxed[] = {EGL_RED_SIZE,  8, EGL_GREEN_SIZE,      8,
                                EGL_BLUE_SIZE, 8, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                EGL_NONE};
      if (!eglChooseConfig(display_, relaxed, &config, 1, &count) || count < 1)
        throw std::runtime_error("EGL: no RGBA8 OpenGL config");
    }
    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                     3,
                                     EGL_CONTEXT_MINOR_VERSION,
                                     3,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                     EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, contextAttribs);
    if (context_ == EGL_NO_CONTEXT)
      throw std::runtime_error("EGL: cannot create a 3.3 core context");
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw std::runtime_error("EGL: cannot make the context current without a surface");
    createFramebuffer(options.width, options.height);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // output must not depend on a saved layout
    io.LogFilename = nullptr;
    io.DisplayFramebufferScale = ImVec2(1, 1);
    io.BackendPlatformName = "touchaffect_egl";
    if (!ImGui_ImplOpenGL3_Init("#version 330 core"))
      throw std::runtime_error("ImGui: OpenGL 3 renderer initialisation failed");
  }

  ~EglPlatform() override {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
    destroyFramebuffer();
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }

  bool headless() const override { return true; }
  float scale() const override { return options_.scale > 0 ? options_.scale : 1.0f; }

  bool beginFrame(double) override {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(float(width_), float(height_));
    io.DeltaTime = options_.fixedDeltaTime > 0 ? options_.fixedDeltaTime : 1.0f / 60.0f;
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui::NewFrame();
    return !closeRequested_;
  }

  void endFrame() override {
    ImGui::Render();
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, width_, height_);
    // The clear is the window background: the app's full-screen windows draw none (one blended
    // full-screen layer less per frame, bench/bench_frame).
    const ImVec4 bg = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
    glClearColor(bg.x, bg.y, bg.z, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }

  void discardFrame() override { ImGui::EndFrame(); }

  void finish() override { glFinish(); }

  void wake() override {}
  void requestClose() override { closeRequested_ = true; }

  io::Image capture() override {
    io::Image image;
    image.width = width_;
    image.height = height_;
    image.rgba.resize(size_t(width_) * height_ * 4);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFinish();
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
    io::flipRowsVertically(image);
    return image;
  }

  void windowSize(int& width, int& height) const override {
    width = width_;
    height = height_;
  }

  void resize(int width, int height) override {
    if (width == width_ && height == height_) return;
    destroyFramebuffer();
    createFramebuffer(width, height);
  }

 private:
  void createFramebuffer(int width, int height) {
    if (width < 16 || height < 16 || width > 16384 || height > 16384)
      throw std::runtime_error("headless size must be between 16x16 and 16384x16384");
    width_ = width;
    height_ = height;
    glGenFramebuffers(1, &fbo_);
    glGenRenderbuffers(1, &colour_);
    glBindRenderbuffer(GL_RENDERBUFFER, colour_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("EGL: the framebuffer object is incomplete");
  }
  void destroyFramebuffer() {
    if (fbo_) glDeleteFramebuffers(1, &fbo_);
    if (colour_) glDeleteRenderbuffers(1, &colour_);
    fbo_ = colour_ = 0;
  }

  PlatformOptions options_;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  GLuint fbo_ = 0, colour_ = 0;
  int width_ = 0, height_ = 0;
  bool closeRequested_ = false;
};

}  // namespace

std::unique_ptr<Platform> createHeadlessPlatform(const PlatformOptions& options) {
  return std::make_unique<EglPlatform>(options);
}

}  // namespace ta::app
