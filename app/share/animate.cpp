#include "app/share/animate.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "app/cli/study_source.hpp"
#include "app/demo/demo_loop.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"

namespace ta::app {
namespace {

// The first trial the pooled forest got right (a clear touch), as the still export shows.
int clearTrial(const Analysis& analysis) {
  if (!analysis.affectPooled) return 0;
  const CvResult& cv = *analysis.affectPooled;
  for (size_t k = 0; k < cv.truth.size() && k < analysis.sampleTrial.size(); ++k)
    if (cv.decided[k] == cv.truth[k]) return analysis.sampleTrial[k];
  return 0;
}

// The trial's playback from its start, looping when SECONDS is longer than the trial.
std::vector<io::Image> animateFsrMap(Platform& platform, std::shared_ptr<const Study> study,
                                     const ScreenshotOptions& shots, int frames, double fps) {
  if (!shots.quiet) std::cerr << "animate: training the analysis behind the trial browser...\n";
  auto analysis = std::make_shared<const Analysis>(analyzeStudy(*study, shots.analysis));
  App app(platform, study, "", analysis->options);
  app.setAnalysis(analysis);
  const int trial = clearTrial(*analysis);
  app.commands().push(views::SelectTrialCommand{trial});
  const Trial& t = study->trials[size_t(trial)];
  const double duration = t.sampleRate > 0 ? double(t.pressure.rows()) / t.sampleRate : 1.0;
  std::vector<io::Image> images;
  for (int k = 0; k < frames; ++k) {
    app.commands().push(views::SetTimeCommand{std::fmod(double(k) / fps, duration)});
    if (k == 0) {  // lay the windows out once (the first frame's sizes differ)
      platform.beginFrame(0);
      app.frame("fsr_map");
      platform.discardFrame();
      app.commands().push(views::SetTimeCommand{0});
    }
    platform.beginFrame(0);
    app.frame("fsr_map");
    platform.endFrame();
    images.push_back(platform.capture());
  }
  return images;
}

}  // namespace

AnimateResult renderAnimation(const ScreenshotOptions& shots, const AnimateOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (shots.views.size() != 1 || (shots.views[0] != "fsr_map" && shots.views[0] != "live"))
    throw InputError("--animate", "exactly one --view: fsr_map or live");
  const std::string view = shots.views[0];
  auto study = std::make_shared<const Study>(openStudyOrDefault(shots.studyPath));
  if (study->trials.empty()) throw InputError(study->name, "at least one trial to animate");
  auto platform =
      createHeadlessPlatform(screenshotPlatformOptions(shots.width, shots.height, shots.scale));
  const int frames = std::max(1, int(std::lround(options.seconds * options.fps)));
  std::vector<io::Image> images;
  if (view == "fsr_map") {
    images = animateFsrMap(*platform, study, shots, frames, options.fps);
  } else {
    if (!shots.quiet) std::cerr << "animate: training the demo's live model...\n";
    auto player = makeDemoPlayer(study, std::max(1, shots.liveTrees), options.touches,
                                 shots.analysis.forest.seed);
    images = renderDemoFrames(*platform, playerSource(*player), frames, options.fps);
  }
  AnimateResult r;
  std::filesystem::create_directories(shots.outDir);
  r.file = (std::filesystem::path(shots.outDir) / (view + ".gif")).string();
  io::GifOptions go;
  go.fps = options.fps;
  r.gif = io::writeGif(r.file, images, go);
  r.frames = int(images.size());
  r.seconds = secondsSince(t0);
  return r;
}

}  // namespace ta::app
