#pragma once
// The interactive app: one main loop that applies queued commands, advances playback and draws
// every view from the latest immutable analysis, windowed (GLFW) or headless (EGL screenshots).
#include <atomic>
#include <chrono>
#include <csignal>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/gui/ablation_runner.hpp"
#include "app/gui/compare_panel.hpp"
#include "app/gui/figure_export.hpp"
#include "app/gui/frame_pacer.hpp"
#include "app/gui/live_demo.hpp"
#include "app/gui/live_panel.hpp"
#include "app/gui/plan_panel.hpp"
#include "app/gui/record_panel.hpp"
#include "app/gui/settings.hpp"
#include "app/gui/study_browser.hpp"
#include "app/gui/trainer.hpp"
#include "app/gui/versus_panel.hpp"
#include "app/platform/platform.hpp"
#include "views/confusion_view.hpp"
#include "views/context.hpp"
#include "views/features_view.hpp"
#include "views/fsr_map_view.hpp"
#include "views/fusion_view.hpp"
#include "views/heatmap.hpp"
#include "views/live_view.hpp"
#include "views/loss_view.hpp"
#include "views/significance_view.hpp"
#include "views/training_view.hpp"

namespace ta::app {

// View names on the command line and in screenshot file names (NAME.png).
const std::vector<std::string>& viewNames();  // fsr_map, confusion, losses, fusion, training, live

class App {
 public:
  // `study` may be null (failed load: `studyError` says why; every view shows a message).
  App(Platform& platform, std::shared_ptr<const Study> study, std::string studyError,
      const AnalysisOptions& initial);
  ~App();

  // Loads the study on a worker thread while the window already draws (a "loading" panel with
  // elapsed time); then trains it when `retrain`. Load errors show in every view, as at startup.
  // `what` names the study in the loading panel.
  void loadStudyAsync(std::function<Study()> load, std::string what, bool retrain);
  bool loading() const { return loading_.valid(); }
  // The first analysis after loading uses this many trees (quick results on screen), then the
  // requested one starts; 0 or >= the requested trees: only the requested one.
  void setPreviewTrees(int trees) { previewTrees_ = trees; }

  views::CommandQueue& commands() { return commands_; }
  RecordPanel& recordPanel() { return record_; }     // the Record tab (tests, screenshots)
  ComparePanel& comparePanel() { return compare_; }  // the Compare tab (tests, screenshots)
  VersusPanel& versusPanel() { return versus_; }     // the Uncertainty tab's Compare... (same)
  Trainer* trainer() { return trainer_.get(); }
  const Trainer* trainer() const { return trainer_.get(); }
  // The Features view's background ablations (null until the first is asked for).
  const AblationRunner* ablations() const { return ablation_.get(); }
  const views::HeatmapRenderer* heatmap() const { return heatmap_.get(); }
  const views::UiState& ui() const { return ui_; }
  const views::FsrMapView& fsrMapView() const { return fsrMap_; }
  const views::FeaturesView& featuresView() const { return features_; }
  // The interactive layout's tab on screen (a view name, "all", "live").
  const std::string& currentTab() const { return currentTab_; }
  // Headless but answering the mouse (hover, clicks) as a window does: tests that drive ImGui's
  // mouse. Screenshots leave it off (no tooltips in the images).
  void setPointerInput(bool on) { pointerInput_ = on; }
  // Shows a precomputed analysis (headless rendering) until the trainer publishes one.
  void setAnalysis(std::shared_ptr<const Analysis> analysis);
  // Headless rendering of a failed analysis: the views show this failure while there is none.
  void setAnalysisError(std::string error) { injectedError_ = std::move(error); }
  // Shows a fixed live snapshot (headless export: a replayed session) in the "live" view instead
  // of the Live panel's own session.
  void setLive(std::shared_ptr<const views::LiveSnapshot> snapshot,
               std::shared_ptr<const EarlyRecognitionResult> early);

  // One frame: apply commands, advance playback by the frame's time, draw. `only` = one view
  // name filling the frame ("" = the interactive layout; "dashboard" = every view at once).
  // Returns false when the platform asked to close or a QuitCommand arrived.
  bool frame(const std::string& only = {});
  // A figure of `analysis` as the app shows it: for the figures of the confusion, loss and fusion
  // views, a chosen participant's share, under their name (figureStem). The SVG only when `svg`.
  FigureFiles figureFiles(const std::string& figure,
                          const std::shared_ptr<const Analysis>& analysis, float scale, bool svg);
  // Where Save figures writes (default "figures", relative to the working directory).
  void setFiguresDir(std::string dir) { figuresDir_ = std::move(dir); }

  // Windowed main loop until the window closes. Never blocks on training. Frames are paced
  // (app/gui/frame_pacer.hpp): at once on events and new results, else at the activity's rate.
  void runLoop();
  // What the app is doing now (the pacing and the frame statistics follow it).
  Activity activity() const;
  // Ends runLoop at its next frame (from any thread).
  void requestStop();
  // runLoop also ends when `*flag` becomes non-zero (set by a signal handler; polled each frame
  // and at least every idle wait).
  void setStopFlag(const volatile std::sig_atomic_t* flag) { stopFlag_ = flag; }

  // Settings and view state kept between runs (app/gui/settings.hpp): restored before the
  // first frame, collected when the loop ends. `study` names the study opened (recent list).
  void applySettings(const GuiSettings& settings);
  GuiSettings collectSettings() const;
  // The last everyday action's outcome ("saved figure ...", an open error), in the status bar.
  const std::string& notice() const { return notice_; }
  // Opens a study in the running app (the Open dialog, a dropped file, Ctrl+O): loads it behind
  // the loading panel, then trains it with the current settings.
  void openStudy(const std::string& path);
  // Shows the Open dialog at the next frame (Ctrl+O, the "Open study" button), its browser in
  // `folder` (empty: the typed path's folder, else the study on screen's, else the working one).
  void showOpenDialog(std::string folder = {}) {
    openDialog_ = true;
    openFolder_ = std::move(folder);
  }
  const StudyBrowser& studyBrowser() const { return browser_; }
  const std::string& studyPath() const { return studyPath_; }

  // Frame-time statistics of the last runLoop, in milliseconds.
  struct FrameStats {
    int frames = 0;
    double meanMs = 0, maxMs = 0, p95Ms = 0;
    int framesWhileTraining = 0;
    double meanMsWhileTraining = 0, p95MsWhileTraining = 0;
  };
  FrameStats frameStats() const;
  const FramePacer& pacer() const { return pacer_; }

 private:
  void applyCommands();
  void ablate(const views::AblateCommand& command);
  void adoptStudy();
  void pollLoading();
  void drawLoading(const views::ViewContext& ctx);
  void drawInteractive(const views::ViewContext& ctx);
  void drawDashboard(const views::ViewContext& ctx);
  void drawSingle(const views::ViewContext& ctx, const std::string& name);
  void drawFigureFrame(const views::ViewContext& ctx, const std::string& figure);
  void saveFigures();  // SVG + CSV of every figure into figuresDir_
  void drawView(const views::ViewContext& ctx, const std::string& name);
  // What `view` draws: participantContext for the views of per-sample decisions (confusion,
  // losses, fusion), else `ctx`.
  views::ViewContext viewContext(const views::ViewContext& ctx, const std::string& view);
  // What a figure draws: viewContext of the view it belongs to (`ctx` for an unknown figure).
  views::ViewContext figureContext(const views::ViewContext& ctx, const std::string& figure);
  // `ctx` with the chosen participant's share of its analysis, for the views that show one
  // person's results (computed once per analysis and participant); `ctx` itself when everyone is
  // shown or the participant has no samples in the analysis.
  views::ViewContext participantContext(const views::ViewContext& ctx);
  void showTrials(const views::ShowTrialsCommand& c);  // the FSR map's trial set
  void drawStatusBar(const views::ViewContext& ctx);
  // Everyday features (app/gui/everyday.cpp): shortcuts, the Open dialog, saving a figure.
  void handleKeys(const views::ViewContext& ctx);
  void drawOpenDialog(const views::ViewContext& ctx);
  void drawOpenBrowser(const views::ViewContext& ctx);
  void openFromDialog(const std::string& path);
  std::string openDialogStart() const;
  void drawOverlays(const views::ViewContext& ctx);
  void noteViewWindow(const char* name);  // inside a view's child window: for Ctrl+S
  void saveFigureIfRequested();
  void openDroppedFiles();
  std::string statusLine(const views::ViewContext& ctx) const;

  Platform& platform_;
  std::shared_ptr<const Study> study_;
  std::string studyError_;
  views::CommandQueue commands_;
  views::UiState ui_;
  std::unique_ptr<Trainer> trainer_;
  std::unique_ptr<AblationRunner> ablation_;
  std::shared_ptr<const Analysis> injected_;
  std::shared_ptr<const Analysis> share_;  // participantContext's cache: share of shareOf_
  std::shared_ptr<const Analysis> shareOf_;
  int shareParticipant_ = -1;
  std::string injectedError_;
  std::unique_ptr<views::HeatmapRenderer> heatmap_;
  std::string heatmapError_;
  views::FsrMapView fsrMap_;
  views::ConfusionView confusion_;
  views::LossView losses_;
  views::FusionView fusion_;
  views::SignificanceView significance_;
  views::FeaturesView features_;
  std::string figuresDir_ = "figures";  // relative to the working directory
  views::TrainingView training_;
  PlanPanel plan_;            // the Plan tab: app/gui/plan_panel.hpp
  ComparePanel compare_;      // the Compare tab: app/gui/compare_panel.hpp
  VersusPanel versus_;        // the Uncertainty tab's Compare...: app/gui/versus_panel.hpp
  LivePanel live_;            // Live mode: app/gui/live_panel.hpp
  RecordPanel record_;        // Record tab: app/gui/record_panel.hpp
  views::LiveView liveView_;  // draws an injected snapshot (setLive)
  std::shared_ptr<const views::LiveSnapshot> injectedLive_;
  std::shared_ptr<const EarlyRecognitionResult> injectedEarly_;
  bool quit_ = false;
  std::future<std::shared_ptr<const Study>> loading_;
  std::string loadingWhat_;
  bool retrainWhenLoaded_ = false;
  int previewTrees_ = 0;
  int previewGeneration_ = 0;  // the trainer generation that published the preview
  std::optional<AnalysisOptions> afterPreview_;  // the full analysis, requested after the preview
  std::chrono::steady_clock::time_point loadingSince_;
  std::string selectTab_;  // SelectTabCommand, applied in the next interactive frame
  std::chrono::steady_clock::time_point lastFrame_;
  FramePacer pacer_;
  GuiSettings settings_;   // the restored settings; recent studies updated as studies open
  std::string studyPath_;  // the study on screen ("" = the simulated default)
  std::string currentTab_ = "fsr_map";
  bool pointerInput_ = false;
  bool helpOpen_ = false, openDialog_ = false, saveFigure_ = false;
  char openPath_[1024] = "";
  StudyBrowser browser_;          // the Open dialog's folders and study files
  std::string browserSynced_;     // the browser selection last copied into openPath_
  bool openDialogShown_ = false;  // the Open dialog is on screen (it has the keys)
  std::string openFolder_;        // where the next Open dialog's browser starts ("" = default)
  struct ViewRect {
    std::string name;
    ImVec2 min, max;
  };
  ViewRect hoveredView_;  // the view under the mouse this frame
  std::string notice_;
  int figures_ = 0;
  std::atomic<bool> stopRequested_{false};
  const volatile std::sig_atomic_t* stopFlag_ = nullptr;
};

struct ScreenshotOptions {
  std::string studyPath;  // empty = simulated default study
  std::string outDir;
  int width = 1280, height = 800;
  float scale = 1;
  std::vector<std::string> views;  // empty = every view and the dashboard
  AnalysisOptions analysis;
  int liveTrees = 100;  // forests of the live view's replayed session (0: no live demo)
  int earlyFolds = 5;   // the live view's early-recognition chart (0: none)
  bool quiet = false;
  // "png" or "svg". figures (implied by svg): the charts of the views at column width
  // (FIGURE.png or FIGURE.svg, with FIGURE.csv) instead of the views (app/gui/figure_export).
  std::string format = "png";
  bool figures = false;
  // The significance view's Compare... panel shows this comparison, spelled as report's
  // --versus-subset / --versus-learner (neither: the panel closed).
  std::string versusSubset, versusLearner;
  // The views show this participant (by id), as a click on the Features view's per-participant
  // chart does: their trials in the FSR map, their share in the confusion, loss and fusion views.
  std::string participant;
};
struct ScreenshotReport {
  std::vector<std::string> files;
  double studySeconds = 0, trainSeconds = 0, liveSeconds = 0, totalSeconds = 0;
  double renderSeconds = 0;         // drawing the views (beside the live demo)
  double rendererStartSeconds = 0;  // creating the EGL context (beside the study)
};
// Loads or simulates the study, trains synchronously, renders each view headless and writes
// NAME.png files (and dashboard.png) into outDir atomically. The renderer runs on a thread of its
// own: it starts beside the study and draws the views beside the live demo.
ScreenshotReport renderScreenshots(const ScreenshotOptions& options);

// What the "live" view shows headless: a replayed session and its early-recognition chart.
struct LiveInputs {
  std::shared_ptr<const views::LiveSnapshot> live;      // may be null
  std::shared_ptr<const EarlyRecognitionResult> early;  // may be null
};
// Where a render's time went (wall seconds), when RenderRequest::stats asks.
struct RenderStats {
  double renderSeconds = 0;  // drawing and reading back the frames
  double waitSeconds = 0;    // waiting for liveLater
};

// The render part only, for a given study and analysis (golden tests, benchmarks).
struct RenderRequest {
  std::shared_ptr<const Study> study;
  std::shared_ptr<const Analysis> analysis;             // may be null
  std::shared_ptr<const views::LiveSnapshot> live;      // the "live" view's session (may be null)
  std::shared_ptr<const EarlyRecognitionResult> early;  // its early-recognition chart (may be null)
  std::shared_ptr<const views::CompareSnapshot> compare;  // the "compare" view's (may be null)
  std::shared_ptr<const views::VersusSnapshot> versus;    // the "significance" view's Compare...
  // When valid, replaces live and early, which are still being computed: the views that do not
  // show them render first, then the "live" view waits for them.
  std::shared_future<LiveInputs> liveLater;
  RenderStats* stats = nullptr;
  std::string studyError;
  std::string analysisError;  // why `analysis` is null (the analysis failed), shown by the views
  int width = 1280, height = 800;
  float scale = 1;
  std::vector<std::string> views;  // names, "dashboard" allowed
  int trial = 0;
  double time = -1;  // < 0: the moment of peak total pressure of the trial
  double alpha = 0.7;
  int participant = -1;  // the participant shown (views::SetParticipantCommand), -1: everyone
  // When set: per requested view, the messages it showed (views::messagesShown()).
  std::vector<std::vector<std::string>>* messages = nullptr;
  // When set: per requested view, the files of a figure frame ("figure:NAME", App::figureFiles;
  // with the SVG when `svgFigures`), else empty.
  std::vector<FigureFiles>* figures = nullptr;
  bool svgFigures = false;
};
// The headless platform the screenshots use: that size and scale, a fixed 1/60 s per frame.
PlatformOptions screenshotPlatformOptions(int width, int height, float scale);
// Returns one image per requested view, in order. The first form creates a headless platform.
std::vector<io::Image> renderViews(const RenderRequest& request);
std::vector<io::Image> renderViews(Platform& platform, const RenderRequest& request);

}  // namespace ta::app
