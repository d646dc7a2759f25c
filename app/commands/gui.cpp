// `touchaffect gui [STUDY]` and `touchaffect` with no command: the interactive app.
#include <chrono>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <thread>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/gui/gui.hpp"
#include "app/gui/options.hpp"
#include "app/cli/study_source.hpp"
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
  PlatformOptions po;
  po.width = options.width;
  po.height = options.height;
  po.scale = options.scale;
  auto platform = createWindowedPlatform(po);
  // The window appears at once: the study loads (or is simulated, ~2 s) behind a loading panel,
  // then trains in the background; a load error shows in the views.
  App app(*platform, nullptr, "", options.analysis);
  app.setPreviewTrees(options.previewTrees);
  const std::string path = options.studyPath;
  app.loadStudyAsync([path] { return openStudyOrDefault(path); },
                     path.empty() ? "the simulated default study" : path, true);
  if (!options.tab.empty()) app.commands().push(views::SelectTabCommand{options.tab});
  std::thread closer;
  std::mutex closeMutex;
  std::condition_variable closeCv;
  bool done = false;
  if (options.quitAfter > 0) {
    closer = std::thread([&] {
      std::unique_lock lock(closeMutex);
      if (!closeCv.wait_for(lock, std::chrono::duration<double>(options.quitAfter),
                            [&] { return done; }))
        app.commands().push(views::QuitCommand{});
    });
  }
  app.runLoop();
  {
    std::lock_guard lock(closeMutex);
    done = true;
  }
  closeCv.notify_all();
  if (closer.joinable()) closer.join();
  const App::FrameStats s = app.frameStats();
  if (options.verbose)
    std::cerr << "frames " << s.frames << ", mean " << s.meanMs << " ms, p95 " << s.p95Ms
              << " ms; while training: " << s.framesWhileTraining << " frames, mean "
              << s.meanMsWhileTraining << " ms, p95 " << s.p95MsWhileTraining << " ms\n";
  return 0;
}

CommandRegistration reg{
    {"gui", "Open the interactive app (needs a display)",
     [](CLI::App& sub) {
       auto options = std::make_shared<GuiCommandOptions>();
       addStudyArgument(sub, options->studyPath);
       addAnalysisOptions(sub, options->analysis);
       addDisplayOptions(sub, *options);
       sub.add_flag("--verbose", options->verbose, "Print frame-time statistics on exit");
       sub.add_option("--tab", options->tab,
                      "Tab to open: fsr_map, confusion, losses, fusion, all, "
                      "live")
           ->check(CLI::IsMember({"fsr_map", "confusion", "losses", "fusion", "all", "live"}));
       sub.add_option("--preview-trees", options->previewTrees,
                      "First a quick analysis with this many trees, then "
                      "--trees (0: no preview)")
           ->default_val(options->previewTrees)
           ->transform(integerIn(0, kMaxTrees));
       sub.add_option("--quit-after", options->quitAfter,
                      "Close the window after this many seconds")
           ->transform(numberIn(0, 1e7, "s"));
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
