// GUI smoke test: opens the real GLFW window (under xvfb-run when there is no display), drives a
// retrain and an alpha change through the app's own command queue, and exits cleanly.
// Skipped when there is neither a display nor xvfb-run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

#include "app/gui/gui.hpp"
#include "gui_fixture.hpp"

namespace ta {
namespace {

using namespace std::chrono_literals;

// The child's exit status when the virtual X server could not be opened.
constexpr int kNoXServer = 75;

bool haveDisplay() {
  const char* d = std::getenv("DISPLAY");
  return d && *d;
}

std::string self() {
  return std::filesystem::read_symlink("/proc/self/exe").string();
}

AnalysisOptions smallOptions(int trees) {
  AnalysisOptions o;
  o.forest.trees = trees;
  o.forest.threads = 1;
  o.folds = 3;
  return o;
}

template <class Pred>
bool waitFor(Pred pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(10ms);
  }
  return true;
}

TEST(GuiSmoke, WindowRetrainAlphaQuit) {
  if (!haveDisplay()) {
    if (std::getenv("TOUCHAFFECT_SMOKE_CHILD")) GTEST_FAIL() << "xvfb-run gave no DISPLAY";
    if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0)
      GTEST_SKIP() << "no display and no xvfb-run";
    // Re-run just this test inside a virtual X server. A server that could not be reached
    // (seen once in CI: "X11: Failed to open display :99" from a fresh xvfb-run) is retried.
    const std::string cmd = "TOUCHAFFECT_SMOKE_CHILD=1 xvfb-run -a -s '-screen 0 1280x800x24' '" +
                            self() + "' --gtest_filter=GuiSmoke.WindowRetrainAlphaQuit";
    int rc = 0;
    for (int attempt = 0; attempt < 3; ++attempt) {
      rc = std::system(cmd.c_str());
      if (!WIFEXITED(rc) || WEXITSTATUS(rc) != kNoXServer) break;
    }
    ASSERT_TRUE(WIFEXITED(rc)) << cmd;
    EXPECT_EQ(WEXITSTATUS(rc), 0) << cmd;
    return;
  }
  const bool child = std::getenv("TOUCHAFFECT_SMOKE_CHILD") != nullptr;
  // Asked once: a second connection to a fresh (or loaded) Xvfb can fail where the first did not.
  const bool displayWorks = app::displayAvailable();
  if (child && !displayWorks) {
    std::fprintf(stderr, "no X server to open a window in\n");
    std::_Exit(kNoXServer);  // the parent tries a new xvfb-run
  }
  ASSERT_TRUE(displayWorks);
  app::PlatformOptions po;
  po.vsync = false;
  po.scale = 1;
  std::unique_ptr<app::Platform> platform;
  try {
    platform = app::createWindowedPlatform(po);
  } catch (const std::exception& e) {
    if (!child) throw;
    std::fprintf(stderr, "no X server to open a window in: %s\n", e.what());
    std::_Exit(kNoXServer);  // the parent tries a new xvfb-run
  }
  auto study = std::make_shared<const Study>(testing::fixtureStudy());
  app::App app(*platform, study, "", smallOptions(10));

  bool sawTraining = false;
  std::thread driver([&] {
    // A slow request superseded by a fast one: the fast one's result must be what is shown.
    app.commands().push(views::RetrainCommand{smallOptions(400)});
    waitFor([&] { return app.trainer()->status().running; }, 5s);
    sawTraining = app.trainer()->status().running;
    app.commands().push(views::RetrainCommand{smallOptions(12)});
    // The slow request may still finish first (its result shown until the fast one's arrives):
    // wait for the fast one's, then check below, after more frames, that it is still the one.
    waitFor(
        [&] {
          const auto latest = app.trainer()->latest();
          return latest != nullptr && latest->options.forest.trees == 12 && !app.trainer()->busy();
        },
        60s);
    app.commands().push(views::SetAlphaCommand{0.25});
    app.commands().push(views::SelectTrialCommand{5});
    app.commands().push(views::SetPlayingCommand{true});
    std::this_thread::sleep_for(300ms);  // some frames with the new state and playback
    app.commands().push(views::QuitCommand{});
  });
  app.runLoop();
  driver.join();

  EXPECT_TRUE(sawTraining);
  ASSERT_NE(app.trainer()->latest(), nullptr);
  EXPECT_EQ(app.trainer()->latest()->options.forest.trees, 12);  // superseded request dropped
  EXPECT_DOUBLE_EQ(app.ui().alpha, 0.25);
  EXPECT_EQ(app.ui().playback.trial, 5);
  const app::App::FrameStats s = app.frameStats();
  EXPECT_GT(s.frames, 3);
  std::printf("frames %d, mean %.2f ms, p95 %.2f ms; while training %d frames, mean %.2f ms\n",
              s.frames, s.meanMs, s.p95Ms, s.framesWhileTraining, s.meanMsWhileTraining);
}

}  // namespace
}  // namespace ta
