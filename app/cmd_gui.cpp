// `touchaffect gui [STUDY]` and `touchaffect` with no command: the interactive app.
#include <iostream>

#include "app/command.hpp"
#include "app/gui.hpp"
#include "app/gui_options.hpp"
#include "app/study_source.hpp"
#include "core/error.hpp"

namespace ta::app {
namespace {

int runGui(const GuiCommandOptions& options) {
  if (!displayAvailable()) {
    std::cerr << "touchaffect: no display (DISPLAY and WAYLAND_DISPLAY are unset or unusable), "
                 "so the app cannot open a window.\n"
                 "  Render every view to PNG instead:  touchaffect screenshot --out screenshots\n"
                 "  Or print the analysis:             touchaffect report\n";
    return 1;
  }
  std::shared_ptr<const Study> study;
  std::string error;
  try {
    study = std::make_shared<const Study>(openStudyOrDefault(options.studyPath));
  } catch (const std::exception& e) {
    error = e.what();  // the app opens anyway and shows why there is nothing to see
    std::cerr << "touchaffect: " << error << "\n";
  }
  PlatformOptions po;
  po.width = options.width;
  po.height = options.height;
  po.scale = options.scale;
  auto platform = createWindowedPlatform(po);
  App app(*platform, study, error, options.analysis);
  if (study) app.commands().push(views::RetrainCommand{options.analysis});
  app.runLoop();
  const App::FrameStats s = app.frameStats();
  if (options.verbose)
    std::cerr << "frames " << s.frames << ", mean " << s.meanMs << " ms, p95 " << s.p95Ms
              << " ms; while training: " << s.framesWhileTraining << " frames, mean "
              << s.meanMsWhileTraining << " ms, p95 " << s.p95MsWhileTraining << " ms\n";
  return 0;
}

CommandRegistration reg{{"gui", "Open the interactive app (needs a display)",
                         [](CLI::App& sub) {
                           auto options = std::make_shared<GuiCommandOptions>();
                           sub.add_option("study", options->studyPath,
                                          "Study file or folder (default: the simulated study)");
                           addAnalysisOptions(sub, options->analysis);
                           addDisplayOptions(sub, *options);
                           sub.add_flag("--verbose", options->verbose,
                                        "Print frame-time statistics on exit");
                           sub.callback([options] {
                             const int rc = runGui(*options);
                             if (rc != 0) throw std::runtime_error("no display; see above");
                           });
                         },
                         10}};

// `touchaffect` alone opens the app; without a display it explains and exits with 1.
const bool defaultSet = [] {
  defaultAction() = [] { return runGui(GuiCommandOptions{}); };
  return true;
}();

}  // namespace
}  // namespace ta::app
