// `touchaffect screenshot [STUDY] --out DIR [--size WxH] [--view NAME...] [--format png|svg]
// [--figures]`: headless (EGL) rendering of every view to PNG, plus a dashboard of all views, or
// of the views' charts as figures at a paper's column width (PNG or SVG, with their CSV). No
// display needed.
#include <filesystem>
#include <iostream>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/gui/gui.hpp"
#include "app/gui/options.hpp"
#include "core/error.hpp"
#include "io/open_study.hpp"

namespace ta::app {
namespace {

CommandRegistration reg{
    {"screenshot", "Render every view to PNG without a display (EGL)",
     [](CLI::App& sub) {
       auto gui = std::make_shared<GuiCommandOptions>();
       auto shots = std::make_shared<ScreenshotOptions>();
       addStudyArgument(sub, gui->studyPath);
       sub.add_option("--out,-o", shots->outDir, "Output directory for the PNG files")->required();
       sub.add_option("--view", shots->views,
                      "Views to render: fsr_map, confusion, losses, fusion, features, training, "
                      "live, dashboard (default: all)");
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
       addAnalysisOptions(sub, gui->analysis);
       addDisplayOptions(sub, *gui);
       sub.callback([gui, shots] {
         ScreenshotOptions o = *shots;
         o.figures = o.figures || o.format == "svg";
         if (o.earlyFolds == 1) throw InputError("--early-folds", "0 or at least 2 folds");
         checkOutputDirectory(o.outDir, "--out");  // before the study, the training, the live demo
         std::vector<std::string> images = viewNames();  // VIEW.png each, and the dashboard
         images.push_back("dashboard");
         for (const std::string& image : images)
           checkNotAnInput((std::filesystem::path(o.outDir) / (image + ".png")).string(), "--out",
                           io::studyFiles(gui->studyPath));
         o.studyPath = gui->studyPath;
         o.width = gui->width;
         o.height = gui->height;
         o.scale = gui->scale > 0 ? gui->scale : 1.0f;
         o.analysis = gui->analysis;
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
       });
     },
     40}};

}  // namespace
}  // namespace ta::app
