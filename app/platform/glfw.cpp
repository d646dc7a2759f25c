// Windowed platform: GLFW + OpenGL 3.3 core + Dear ImGui's GLFW and OpenGL 3 backends.
#define GLFW_INCLUDE_NONE
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "app/platform/platform.hpp"

namespace ta::app {
namespace {

std::string lastGlfwError;
void onGlfwError(int, const char* description) {
  lastGlfwError = description ? description : "";
}

class GlfwPlatform final : public Platform {
 public:
  explicit GlfwPlatform(const PlatformOptions& options) : options_(options) {
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit()) throw std::runtime_error("GLFW: cannot initialise (" + lastGlfwError + ")");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_TRUE);  // HiDPI: window grows with content scale
    GLFWmonitor* monitor = options.fullscreen ? glfwGetPrimaryMonitor() : nullptr;
    const GLFWvidmode* mode = monitor ? glfwGetVideoMode(monitor) : nullptr;
    window_ =
        glfwCreateWindow(mode ? mode->width : options.width, mode ? mode->height : options.height,
                         options.title.c_str(), mode ? monitor : nullptr, nullptr);
    if (!window_) {
      glfwTerminate();
      throw std::runtime_error("GLFW: cannot open an OpenGL 3.3 window (" + lastGlfwError + ")");
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(options.vsync ? 1 : 0);
    float sx = 1, sy = 1;
    glfwGetWindowContentScale(window_, &sx, &sy);
    scale_ = options.scale > 0 ? options.scale : std::max(1.0f, std::max(sx, sy));

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // the layout is computed from the window size every frame
    io.ConfigFlags |= ImGuiConfigFlags_NavEnableKeyboard;
    ImGui_ImplGlfw_InitForOpenGL(window_, true);
    if (!ImGui_ImplOpenGL3_Init("#version 330 core"))
      throw std::runtime_error("ImGui: OpenGL 3 renderer initialisation failed");
  }

  ~GlfwPlatform() override {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window_);
    glfwTerminate();
  }

  bool headless() const override { return false; }
  float scale() const override { return scale_; }

  bool beginFrame(double waitSeconds) override {
    if (waitSeconds > 0)
      glfwWaitEventsTimeout(waitSeconds);
    else
      glfwPollEvents();
    if (glfwWindowShouldClose(window_)) return false;
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    if (options_.fixedDeltaTime > 0) ImGui::GetIO().DeltaTime = options_.fixedDeltaTime;
    ImGui::NewFrame();
    return true;
  }

  void endFrame() override {
    ImGui::Render();
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, w, h);
    // The clear is the window background: the app's full-screen windows draw none (one blended
    // full-screen layer less per frame, bench/bench_frame).
    const ImVec4 bg = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
    glClearColor(bg.x, bg.y, bg.z, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    glfwSwapBuffers(window_);
  }

  void discardFrame() override { ImGui::EndFrame(); }

  void finish() override { glFinish(); }

  void wake() override { glfwPostEmptyEvent(); }
  void requestClose() override { glfwSetWindowShouldClose(window_, GLFW_TRUE); }

  io::Image capture() override {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    io::Image image;
    image.width = w;
    image.height = h;
    image.rgba.resize(size_t(w) * h * 4);
    glFinish();
    glReadBuffer(GL_FRONT);  // after swap the frame just drawn is the front buffer
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
    glReadBuffer(GL_BACK);
    io::flipRowsVertically(image);
    return image;
  }

  void resize(int width, int height) override { glfwSetWindowSize(window_, width, height); }

 private:
  PlatformOptions options_;
  GLFWwindow* window_ = nullptr;
  float scale_ = 1;
};

}  // namespace

bool displayAvailable() {
  // GLFW 3.3 cannot initialise without a display (and prints errors): check the environment first.
  const char* x = std::getenv("DISPLAY");
  const char* wl = std::getenv("WAYLAND_DISPLAY");
  if ((!x || !*x) && (!wl || !*wl)) return false;
  glfwSetErrorCallback(onGlfwError);
  if (!glfwInit()) return false;
  glfwTerminate();
  return true;
}

std::unique_ptr<Platform> createWindowedPlatform(const PlatformOptions& options) {
  return std::make_unique<GlfwPlatform>(options);
}

}  // namespace ta::app
