// The headless screenshot export (`touchaffect screenshot`): the views rendered by the app's own
// frame on an EGL platform, the figures as SVG, PNG and CSV.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <future>
#include <iostream>
#include <numeric>

#include "app/cli/common_options.hpp"
#include "app/cli/study_source.hpp"
#include "app/gui/figure_export.hpp"
#include "app/gui/gui.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/thread_pool.hpp"
#include "io/png.hpp"
#include "views/canvas_imgui.hpp"
#include "views/chart.hpp"
#include "views/figures.hpp"
#include "views/style.hpp"

namespace ta::app {
namespace {

using Clock = std::chrono::steady_clock;
}  // namespace

PlatformOptions screenshotPlatformOptions(int width, int height, float scale) {
  PlatformOptions po;
  po.width = width;
  po.height = height;
  po.scale = scale;
  po.fixedDeltaTime = 1.0f / 60.0f;
  return po;
}

std::vector<io::Image> renderViews(const RenderRequest& request) {
  auto platform = createHeadlessPlatform(
      screenshotPlatformOptions(request.width, request.height, request.scale));
  return renderViews(*platform, request);
}

std::vector<io::Image> renderViews(Platform& platform, const RenderRequest& request) {
  const size_t count = request.views.size();
  std::vector<io::Image> images(count);
  if (request.messages) request.messages->assign(count, {});
  App app(platform, request.study, request.studyError,
          request.analysis ? request.analysis->options : AnalysisOptions{});
  app.setAnalysis(request.analysis);
  app.setAnalysisError(request.analysisError);
  app.setLive(request.live, request.early);
  if (request.compare) app.comparePanel().show(request.compare);
  if (request.versus) app.versusPanel().show(request.versus, request.study);
  app.commands().push(views::SetAlphaCommand{request.alpha});
  if (request.participant >= 0)
    app.commands().push(views::SetParticipantCommand{request.participant});
  if (request.study && !request.study->trials.empty()) {
    const int trial = std::clamp(request.trial, 0, int(request.study->trials.size()) - 1);
    app.commands().push(views::SelectTrialCommand{trial});
    double time = request.time;
    if (time < 0) {  // the moment of peak total pressure shows the touch best
      const Trial& t = request.study->trials[trial];
      Eigen::Index best = 0;
      if (t.pressure.rows() > 0) t.pressure.rowwise().sum().maxCoeff(&best);
      time = t.sampleRate > 0 ? double(best) / t.sampleRate : 0.0;
    }
    app.commands().push(views::SetTimeCommand{time});
  }
  // While the live inputs are still being computed, every other view renders first (no view's
  // pixels depend on the order).
  bool liveAwaited = request.liveLater.valid();
  std::vector<size_t> order(count);
  std::iota(order.begin(), order.end(), size_t(0));
  if (liveAwaited)
    std::stable_partition(order.begin(), order.end(),
                          [&](size_t i) { return request.views[i] != "live"; });
  double renderSeconds = 0, waitSeconds = 0;
  int frameWidth = request.width, frameHeight = request.height;  // figures have sizes of their own
  for (size_t i : order) {
    const std::string& name = request.views[i];
    if (name == "live" && liveAwaited) {
      const auto t = Clock::now();
      const LiveInputs& live = request.liveLater.get();
      waitSeconds += secondsSince(t);
      app.setLive(live.live, live.early);
      liveAwaited = false;
    }
    const auto t = Clock::now();
    const ImVec2 size = isFigureFrame(name) ? views::figureSize(figureOfFrame(name), request.scale)
                                            : ImVec2(float(request.width), float(request.height));
    const int w = int(std::lround(size.x)), h = int(std::lround(size.y));
    if (w != frameWidth || h != frameHeight) platform.resize(frameWidth = w, frameHeight = h);
    // Two frames, only the second one rasterised: the first one's window focus and sizes differ
    // (ARCHITECTURE.md). A third changed no pixel of any view (goldens, default study).
    for (int f = 0; f < 2; ++f) {
      platform.beginFrame(0);
      app.frame(name);
      if (f < 1)
        platform.discardFrame();
      else
        platform.endFrame();
    }
    images[i] = platform.capture();
    if (request.figures && isFigureFrame(name) && request.analysis) {
      request.figures->resize(count);
      (*request.figures)[i] =
          app.figureFiles(figureOfFrame(name), request.analysis, request.scale, request.svgFigures);
    }
    renderSeconds += secondsSince(t);
    if (request.messages) (*request.messages)[i] = views::messagesShown();
  }
  if (request.stats) *request.stats = {renderSeconds, waitSeconds};
  return images;
}

namespace {
// CPU seconds of the whole process (all threads): what a step costs, whatever else the shared
// machine runs, unlike its wall time.
double processCpuSeconds() {
  return double(std::clock()) / CLOCKS_PER_SEC;
}

// The views asked for (every view and the dashboard when none), each checked; the output folder.
std::vector<std::string> checkedViewNames(const ScreenshotOptions& options) {
  std::vector<std::string> names = options.views;
  if (names.empty() && !options.figures) {
    names = viewNames();  // the comparison is computed on demand only: --view compare
    names.erase(std::find(names.begin(), names.end(), "compare"));
    names.push_back("dashboard");
  }
  for (const std::string& n : names)
    if (n != "dashboard" &&
        std::find(viewNames().begin(), viewNames().end(), n) == viewNames().end())
      throw InputError("--view", "unknown view '" + n +
                                     "'; expected fsr_map, confusion, losses, fusion, features, "
                                     "training, live, significance, compare or dashboard");
  std::error_code ec;
  std::filesystem::create_directories(options.outDir, ec);
  if (!std::filesystem::is_directory(options.outDir))
    throw std::runtime_error("cannot create the output directory " + options.outDir);
  return names;
}

// The analysis, or the reason it failed (the views render it, then the command fails with it).
struct Trained {
  std::shared_ptr<const Analysis> analysis;
  std::string error;
  std::exception_ptr failure;
};
Trained trainForScreenshots(const Study& study, const ScreenshotOptions& options) {
  Trained t;
  try {
    Progress progress;
    if (!options.quiet)
      std::cerr << "training " << plannedTrees(study, options.analysis) << " trees...\n";
    t.analysis = std::make_shared<const Analysis>(analyzeStudy(study, options.analysis, &progress));
  } catch (const Cancelled&) {
    throw;
  } catch (const std::exception& e) {
    t.error = e.what();
    t.failure = std::current_exception();
  }
  return t;
}

// What the views show: a trial the forest got right, of a clear touch (the first correctly
// classified one), at the best alpha.
RenderRequest screenshotRequest(const ScreenshotOptions& options,
                                const std::shared_ptr<const Study>& study, const Trained& trained,
                                const std::vector<std::string>& names, int participant) {
  RenderRequest rr;
  rr.participant = participant;
  rr.study = study;
  rr.analysis = trained.analysis;
  rr.analysisError = trained.error;
  rr.width = options.width;
  rr.height = options.height;
  rr.scale = options.scale;
  rr.views = names;
  const Analysis* analysis = trained.analysis.get();
  if (analysis && analysis->affectPooled) {
    const CvResult& cv = *analysis->affectPooled;
    for (size_t k = 0; k < cv.truth.size(); ++k)
      if (cv.decided[k] == cv.truth[k] && k < analysis->sampleTrial.size() &&
          (participant < 0 || cv.participant[k] == participant)) {
        rr.trial = analysis->sampleTrial[k];
        break;
      }
  }
  if (analysis && analysis->sweep) rr.alpha = analysis->sweep->bestAlphaRecogniser;
  return rr;
}

// The Live view: the virtual robot replays touches of a held-out participant through a live
// model, ending mid-touch on the trial the FSR map shows.
LiveInputs liveForScreenshots(const Study& study, const ScreenshotOptions& options,
                              const Analysis* analysis, int trial,
                              const std::vector<std::string>& names) {
  LiveInputs live;
  if (options.liveTrees <= 0 || std::find(names.begin(), names.end(), "live") == names.end())
    return live;
  LiveDemoOptions lo;
  lo.trees = options.liveTrees;
  lo.earlyTrees = options.liveTrees;
  lo.earlyFolds = options.earlyFolds;
  lo.lastTrial = trial;
  lo.seed = options.analysis.forest.seed;
  if (analysis && analysis->trialFeatures && options.analysis.features.sameFeaturesAs({}))
    lo.features = analysis->trialFeatures;  // the live demo's features are the defaults
  try {
    if (!options.quiet) std::cerr << "live view: training a live model and replaying touches...\n";
    LiveDemo demo = makeLiveDemo(study, lo);
    live = {demo.snapshot, demo.early};
    if (!demo.snapshot && !options.quiet)
      std::cerr << "touchaffect: no live demo: " << demo.why << "\n";
  } catch (const std::exception& e) {
    std::cerr << "touchaffect: live demo failed: " << e.what() << "\n";
  }
  return live;
}

// The Compare view: the comparison the tab computes on demand, with its default learners (all,
// the libraries' defaults) on the analysis' folds.
std::shared_ptr<const views::CompareSnapshot> compareForScreenshots(
    const std::shared_ptr<const Study>& study, const ScreenshotOptions& options,
    const Analysis* analysis, const std::vector<std::string>& names) {
  if (std::find(names.begin(), names.end(), "compare") == names.end()) return nullptr;
  if (!options.quiet) std::cerr << "compare view: cross-validating every learner...\n";
  ComparePanel panel;
  panel.start(study, analysis ? analysis->trialFeatures : nullptr,
              analysis ? analysis->options : options.analysis);
  panel.wait();
  if (!panel.result()) std::cerr << "touchaffect: no comparison: " << panel.message() << "\n";
  return panel.result();
}

// The study participant --participant names (-1 when it is empty).
int participantIndex(const Study& study, const std::string& id) {
  if (id.empty()) return -1;
  if (const int p = study.participantIndex(id); p >= 0) return p;
  std::string known;
  for (size_t p = 0; p < study.participants.size() && p < 4; ++p)
    known += (p ? ", " : "") + study.participants[p];
  if (study.participants.size() > 4) known += ", ... " + study.participants.back();
  throw InputError("--participant", "no participant '" + id + "' in the study (" + known + ")");
}

// The significance view's Compare... panel: the comparison --versus-subset / --versus-learner ask
// for, run as the panel runs it.
VersusRequest versusRequest(const Study& study, const ScreenshotOptions& options) {
  VersusRequest r;
  if (!options.versusSubset.empty())
    r.subset = subsetOption("--versus-subset", options.versusSubset, study.emotions);
  if (!options.versusLearner.empty()) {
    if (!parseLearner(options.versusLearner))
      throw InputError("--versus-learner", "one of " + learnerNameList());
    r.learner = learnerChoice(options.versusLearner);
  }
  return r;
}

std::shared_ptr<const views::VersusSnapshot> versusForScreenshots(
    const Study& study, const ScreenshotOptions& options, const VersusRequest& request,
    const Analysis* analysis, const std::vector<std::string>& names) {
  const bool shown = std::find(names.begin(), names.end(), "significance") != names.end();
  if (!shown || !analysis || (!request.subset && !request.learner)) return nullptr;
  if (!options.quiet) std::cerr << "significance view: the paired comparison's second run...\n";
  return runVersus(study, *analysis, request);
}

// The frames to render: the views, or with --figures the figures of their charts (those the
// analysis has; the others are named on stderr).
std::vector<std::string> framesToRender(const ScreenshotOptions& options,
                                        const std::vector<std::string>& names,
                                        const Analysis* analysis) {
  if (!options.figures) return names;
  std::vector<std::string> skipped;
  std::vector<std::string> frames = figureFrames(names, analysis, &skipped);
  if (!options.quiet)
    for (const std::string& why : skipped)
      std::cerr << "touchaffect: no figure " << why << "\n";
  return frames;
}

// Every frame as PNG (with --format svg, a figure as SVG instead); a figure's CSV beside it.
// zlib's compression is most of a PNG's time and each image is independent: on every core.
std::vector<std::string> writeScreenshots(const ScreenshotOptions& options,
                                          const std::vector<std::string>& frames,
                                          const std::vector<io::Image>& images,
                                          const std::vector<FigureFiles>& figures) {
  std::vector<std::string> files, pngs;
  std::vector<const io::Image*> pngImages;
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string& frame = frames[i];
    const bool figure = isFigureFrame(frame) && i < figures.size() && !figures[i].name.empty();
    const std::string name = figure ? figures[i].name : figureOfFrame(frame);  // NAME_P07: a share
    if (figure) {
      for (const std::string& path : writeFigureFiles(options.outDir, figures[i]))
        files.push_back(path);
      if (options.format == "svg") continue;
    }
    pngs.push_back((std::filesystem::path(options.outDir) / (name + ".png")).string());
    pngImages.push_back(&images[i]);
    files.push_back(pngs.back());
  }
  ThreadPool(options.analysis.forest.threads)
      .parallelFor(int64_t(pngs.size()),
                   [&](int64_t i, int) { io::writePng(pngs[size_t(i)], *pngImages[size_t(i)]); });
  return files;
}

}  // namespace

ScreenshotReport renderScreenshots(const ScreenshotOptions& options) {
  ScreenshotReport report;
  const auto t0 = Clock::now();
  const double c0 = processCpuSeconds();
  const std::vector<std::string> names = checkedViewNames(options);

  // The renderer starts at once, on its own thread: loading Mesa and LLVM and creating the EGL
  // context (one core, ~0.2 s) overlap the study, and the views render while the live demo
  // computes. The promises are declared after the future, so that if anything below throws they
  // break first (the renderer stops waiting) and the future's destructor then joins the thread.
  const PlatformOptions po =
      screenshotPlatformOptions(options.width, options.height, options.scale);
  RenderStats renderStats;
  double platformSeconds = 0;
  std::future<std::vector<io::Image>> rendering;
  std::promise<RenderRequest> renderInputs;
  std::promise<LiveInputs> liveInputs;
  rendering = std::async(std::launch::async, [po, &renderStats, &platformSeconds,
                                              inputs = renderInputs.get_future()]() mutable {
    const auto t = Clock::now();
    auto platform = createHeadlessPlatform(po);
    platformSeconds = secondsSince(t);
    RenderRequest request = inputs.get();
    request.stats = &renderStats;
    return renderViews(*platform, request);
  });
  // The renderer can only have finished early by failing (no EGL): fail before the training.
  auto rethrowRendererFailure = [&rendering] {
    if (rendering.wait_for(std::chrono::seconds(0)) == std::future_status::ready) rendering.get();
  };

  auto study = std::make_shared<const Study>(openStudyOrDefault(options.studyPath));
  report.studySeconds = secondsSince(t0);
  const VersusRequest versus = versusRequest(*study, options);  // a bad spelling before training
  const int participant = participantIndex(*study, options.participant);
  const double c1 = processCpuSeconds();
  rethrowRendererFailure();

  const auto t1 = Clock::now();
  const Trained trained = trainForScreenshots(*study, options);
  report.trainSeconds = secondsSince(t1);
  const double c2 = processCpuSeconds();
  rethrowRendererFailure();

  const std::vector<std::string> frames = framesToRender(options, names, trained.analysis.get());
  RenderRequest rr = screenshotRequest(options, study, trained, frames, participant);
  std::vector<FigureFiles> figures;
  rr.figures = &figures;
  rr.svgFigures = options.format == "svg";
  rr.liveLater = liveInputs.get_future().share();
  rr.compare = compareForScreenshots(study, options, trained.analysis.get(), names);
  rr.versus = versusForScreenshots(*study, options, versus, trained.analysis.get(), names);
  const int liveTrial = rr.trial;
  renderInputs.set_value(std::move(rr));

  // The other views render while the live demo computes.
  const auto tl = Clock::now();
  liveInputs.set_value(
      liveForScreenshots(*study, options, trained.analysis.get(), liveTrial, names));
  report.liveSeconds = secondsSince(tl);

  const std::vector<io::Image> images = rendering.get();
  report.renderSeconds = renderStats.renderSeconds;
  report.rendererStartSeconds = platformSeconds;
  report.files = writeScreenshots(options, frames, images, figures);
  report.totalSeconds = secondsSince(t0);
  if (!options.quiet) {
    const double c3 = processCpuSeconds();
    std::fprintf(stderr,
                 "screenshot CPU (all threads): study %.2f s, training+evaluation %.2f s, live "
                 "demo+rendering+PNG %.2f s, total %.2f s\n",
                 c1 - c0, c2 - c1, c3 - c2, c3 - c0);
  }
  if (trained.failure) std::rethrow_exception(trained.failure);
  return report;
}

}  // namespace ta::app
