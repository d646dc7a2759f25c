#pragma once
// The interactive app: one main loop that applies queued commands, advances playback and draws
// every view from the latest immutable analysis, windowed (GLFW) or headless (EGL screenshots).
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "app/gui_trainer.hpp"
#include "app/live_panel.hpp"
#include "app/platform.hpp"
#include "views/confusion_view.hpp"
#include "views/context.hpp"
#include "views/fsr_map_view.hpp"
#include "views/fusion_view.hpp"
#include "views/heatmap.hpp"
#include "views/loss_view.hpp"
#include "views/training_view.hpp"

namespace ta::app {

// View names on the command line and in screenshot file names (NAME.png).
const std::vector<std::string>& viewNames();  // fsr_map, confusion, losses, fusion, training

class App {
 public:
  // `study` may be null (failed load: `studyError` says why; every view shows a message).
  App(Platform& platform, std::shared_ptr<const Study> study, std::string studyError,
      const AnalysisOptions& initial);
  ~App();

  views::CommandQueue& commands() { return commands_; }
  Trainer* trainer() { return trainer_.get(); }
  const views::UiState& ui() const { return ui_; }
  // Shows a precomputed analysis (headless rendering) until the trainer publishes one.
  void setAnalysis(std::shared_ptr<const Analysis> analysis);

  // One frame: apply commands, advance playback by the frame's time, draw. `only` = one view
  // name filling the frame ("" = the interactive layout; "dashboard" = every view at once).
  // Returns false when the platform asked to close or a QuitCommand arrived.
  bool frame(const std::string& only = {});

  // Windowed main loop until the window closes. Never blocks on training.
  void runLoop();

  // Frame-time statistics of the last runLoop, in milliseconds.
  struct FrameStats {
    int frames = 0;
    double meanMs = 0, maxMs = 0, p95Ms = 0;
    int framesWhileTraining = 0;
    double meanMsWhileTraining = 0, p95MsWhileTraining = 0;
  };
  FrameStats frameStats() const;

 private:
  void applyCommands();
  void drawInteractive(const views::ViewContext& ctx);
  void drawDashboard(const views::ViewContext& ctx);
  void drawSingle(const views::ViewContext& ctx, const std::string& name);
  void drawView(const views::ViewContext& ctx, const std::string& name);
  void drawStatusBar(const views::ViewContext& ctx);

  Platform& platform_;
  std::shared_ptr<const Study> study_;
  std::string studyError_;
  views::CommandQueue commands_;
  views::UiState ui_;
  std::unique_ptr<Trainer> trainer_;
  std::shared_ptr<const Analysis> injected_;
  std::unique_ptr<views::HeatmapRenderer> heatmap_;
  std::string heatmapError_;
  views::FsrMapView fsrMap_;
  views::ConfusionView confusion_;
  views::LossView losses_;
  views::FusionView fusion_;
  views::TrainingView training_;
  LivePanel live_;  // Live mode (issue 9): app/live_panel.hpp
  bool quit_ = false;
  int tab_ = 0;
  std::chrono::steady_clock::time_point lastFrame_;
  std::vector<double> frameMs_, trainingFrameMs_;
};

struct ScreenshotOptions {
  std::string studyPath;  // empty = simulated default study
  std::string outDir;
  int width = 1280, height = 800;
  float scale = 1;
  std::vector<std::string> views;  // empty = every view and the dashboard
  AnalysisOptions analysis;
  bool quiet = false;
};
struct ScreenshotReport {
  std::vector<std::string> files;
  double studySeconds = 0, trainSeconds = 0, renderSeconds = 0, totalSeconds = 0;
};
// Loads or simulates the study, trains synchronously, renders each view headless and writes
// NAME.png files (and dashboard.png) into outDir atomically.
ScreenshotReport renderScreenshots(const ScreenshotOptions& options);

// The render part only, for a given study and analysis (golden tests, benchmarks).
struct RenderRequest {
  std::shared_ptr<const Study> study;
  std::shared_ptr<const Analysis> analysis;  // may be null
  std::string studyError;
  int width = 1280, height = 800;
  float scale = 1;
  std::vector<std::string> views;  // names, "dashboard" allowed
  int trial = 0;
  double time = -1;  // < 0: the moment of peak total pressure of the trial
  double alpha = 0.7;
};
// Returns one image per requested view, in order.
std::vector<io::Image> renderViews(const RenderRequest& request);

}  // namespace ta::app
