// `touchaffect screenshot [STUDY] --out DIR [--size WxH] [--view NAME...] [--format png|svg]
// [--figures]`: headless (EGL) rendering of every view to PNG, plus a dashboard of all views, or
// of the views' charts as figures at a paper's column width (PNG or SVG, with their CSV). No
// display needed. `--compare EXPECTED_DIR` then checks each view against an expected image
// (docs/ci.md); `--animate SECONDS --view fsr_map|live` writes an animated GIF of that view
// instead.
#include <filesystem>
#include <iostream>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/gui/gui.hpp"
#include "app/gui/options.hpp"
#include "app/share/animate.hpp"
#include "app/share/view_compare.hpp"
#include "core/error.hpp"
#include "io/open_study.hpp"

namespace ta::app {
namespace {

// The expected images must exist and must not be the output directory (a render would replace
// what it is compared with).
void checkExpectedDirectory(const std::string& expected, const std::string& out) {
  std::error_code ec;
  if (!std::filesystem::is_directory(expected))
    throw InputError(expected, "a directory of expected PNG images (--compare)");
  if (std::filesystem::equivalent(expected, out, ec))
    throw InputError("--compare " + expected, "a directory other than --out");
}

void writeAnimation(const ScreenshotOptions& o, const AnimateOptions& animate) {
  const AnimateResult r = renderAnimation(o, animate);
  std::cout << r.file << "\n";
  if (!o.quiet)
    std::fprintf(stderr,
                 "screenshot: %d frames at %g fps, %d colours, %d frames stored, %.0f KB, "
                 "%.1f s\n",
                 r.frames, animate.fps, r.gif.colours, r.gif.framesStored,
                 double(r.gif.bytes) / 1024.0, r.seconds);
}

void reportComparison(const std::vector<std::string>& files, const std::string& outDir,
                      ViewCompareOptions options) {
  options.outDir = outDir;
  const ViewCompareResult c = compareViews(files, options);
  std::cout << c.summaryPath << "\n";
  for (const std::string& f : c.diffFiles)
    std::cout << f << "\n";
  if (c.changed.empty()) {
    std::fprintf(stderr, "screenshot: %d views match %s\n", c.compared,
                 options.expectedDir.c_str());
    return;
  }
  std::string names;
  for (const std::string& v : c.changed)
    names += (names.empty() ? "" : ", ") + v;
  throw std::runtime_error(std::to_string(c.changed.size()) + " of " + std::to_string(c.compared) +
                           " views changed beyond the tolerance (" + names + "); see " +
                           c.summaryPath);
}

CommandRegistration screenshotReg{
    {"screenshot", "Render every view to PNG without a display (EGL)",
     [](CLI::App& sub) {
       auto gui = std::make_shared<GuiCommandOptions>();
       auto shots = std::make_shared<ScreenshotOptions>();
       addStudyArgument(sub, gui->studyPath);
       sub.add_option("--out,-o", shots->outDir, "Output directory for the PNG files")->required();
       sub.add_option(
           "--view", shots->views,
           "Views to render: fsr_map, confusion, losses, fusion, features, training, live, "
           "significance, dashboard (default: all)");
       sub.add_option("--live-trees", shots->liveTrees,
                      "Trees of the live view's replayed session and its early-recognition CV "
                      "(0: no live demo)")
           ->default_val(shots->liveTrees)
           ->transform(integerIn(0, kMaxTrees));
       sub.add_option("--early-folds", shots->earlyFolds,
                      "Folds of the live view's early-recognition chart (0: no chart)")
           ->default_val(shots->earlyFolds)
           ->transform(integerIn(0, kMaxFolds));
       sub.add_option("--format", shots->format,
                      "png: images of the views; svg: each view's charts as vector figures at a "
                      "paper's column width (3.5 in), FIGURE.svg with FIGURE.csv")
           ->check(CLI::IsMember({"png", "svg"}))
           ->capture_default_str();
       sub.add_flag("--figures", shots->figures,
                    "Write the views' charts as figures at column width (FIGURE.png or .svg, and "
                    "FIGURE.csv) instead of the views");
       sub.add_flag("-q,--quiet", shots->quiet, "No progress or timings on stderr");
       auto compare = std::make_shared<ViewCompareOptions>();
       auto* cmp = sub.add_option("--compare", compare->expectedDir,
                                  "Compare each view with EXPECTED_DIR/NAME.png; write "
                                  "NAME.diff.png and compare.json; exit 1 when one changed");
       sub.add_option("--tolerance", compare->tolerance,
                      "Fraction of a view's pixels allowed to change (--compare)")
           ->default_val(compare->tolerance)
           ->transform(numberIn(0, 1))
           ->needs(cmp);
       sub.add_option("--channel-threshold", compare->channelThreshold,
                      "A pixel changed when a channel moved by more than this (--compare)")
           ->default_val(compare->channelThreshold)
           ->transform(integerIn(0, 255))
           ->needs(cmp);
       auto animate = std::make_shared<AnimateOptions>();
       auto* anim = sub.add_option("--animate", animate->seconds,
                                   "Write VIEW.gif: SECONDS of a trial's playback (--view "
                                   "fsr_map) or of the live demo (--view live)")
                        ->transform(numberIn(0.1, 600, "s"))
                        ->excludes(cmp);
       sub.add_option("--fps", animate->fps, "Frames per second of --animate")
           ->default_val(animate->fps)
           ->transform(numberIn(1, 50))
           ->needs(anim);
       sub.add_option("--versus-subset", shots->versusSubset,
                      "The significance view's Compare... panel: this emotion subset retrained on "
                      "its own trials against the analysis (as report's --versus-subset)");
       addLearnerOption(sub, shots->versusLearner, "--versus-learner",
                        "The significance view's Compare... panel: this learner on the same folds "
                        "(as report's --versus-learner)");
       sub.add_option("--participant", shots->participant,
                      "Show this participant (by id), as a click on the Features view's "
                      "per-participant chart: their trials and their share of the results");
       addAnalysisOptions(sub, gui->analysis);
       addDisplayOptions(sub, *gui);
       sub.callback([gui, shots, compare, animate, anim] {
         ScreenshotOptions o = *shots;
         o.figures = o.figures || o.format == "svg";
         if (o.earlyFolds == 1) throw InputError("--early-folds", "0 or at least 2 folds");
         checkOutputDirectory(o.outDir, "--out");  // before the study, the training, the live demo
         std::vector<std::string> images = viewNames();  // VIEW.png each, and the dashboard
         images.push_back("dashboard");
         const bool animated = anim->count() > 0;
         if (animated && (o.views.size() != 1 || (o.views[0] != "fsr_map" && o.views[0] != "live")))
           throw InputError("--animate", "exactly one --view: fsr_map or live");
         if (animated) images = {o.views[0] + ".gif"};
         std::vector<std::string> outputs;
         for (const std::string& image : images)
           outputs.push_back(
               (std::filesystem::path(o.outDir) / (animated ? image : image + ".png")).string());
         if (!compare->expectedDir.empty()) {
           checkExpectedDirectory(compare->expectedDir, o.outDir);
           for (const std::string& f : compareOutputs(o.outDir, images))
             outputs.push_back(f);
         }
         for (const std::string& f : outputs)
           checkNotAnInput(f, "--out", io::studyFiles(gui->studyPath));
         o.studyPath = gui->studyPath;
         o.width = gui->width;
         o.height = gui->height;
         o.scale = gui->scale > 0 ? gui->scale : 1.0f;
         o.analysis = gui->analysis;
         if (animated) return writeAnimation(o, *animate);
         const ScreenshotReport r = renderScreenshots(o);
         for (const std::string& f : r.files)
           std::cout << f << "\n";
         if (!o.quiet)
           std::fprintf(stderr,
                        "screenshot: study %.2f s, training+evaluation %.2f s, live demo %.2f s, "
                        "rendering %.2f s (%zu images, beside the live demo; renderer start-up "
                        "%.2f s, beside the study), total %.2f s\n",
                        r.studySeconds, r.trainSeconds, r.liveSeconds, r.renderSeconds,
                        r.files.size(), r.rendererStartSeconds, r.totalSeconds);
         if (!compare->expectedDir.empty()) reportComparison(r.files, o.outDir, *compare);
       });
     },
     40}};

}  // namespace
}  // namespace ta::app
