// `touchaffect gui [STUDY]` and `touchaffect` with no command: the interactive app.
#include "app/gui/gui.hpp"

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <iostream>
#include <mutex>
#include <thread>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/study_source.hpp"
#include "app/gui/options.hpp"
#include "app/gui/settings.hpp"
#include "core/error.hpp"

namespace ta::app {
namespace {

// SIGINT/SIGTERM end the loop like closing the window (statistics and settings still written).
volatile std::sig_atomic_t signalled = 0;
void stopOnSignal(int) {
  signalled = 1;  // the loop sees it within its idle wait (app/gui/frame_pacer.hpp)
}

// Restored settings; an unreadable file is reported and the defaults used.
GuiSettings loadSettings(const std::string& path) {
  try {
    if (auto s = readSettings(path)) return *s;
  } catch (const std::exception& e) {
    std::cerr << "touchaffect: ignoring the settings: " << e.what() << "\n";
  }
  return {};
}

// The command line wins over the restored settings for what it names.
void mergeCommandLine(GuiSettings& s, const GuiCommandOptions& o) {
  if (o.given.trees) s.trees = o.analysis.forest.trees;
  if (o.given.mtry) s.mtry = o.analysis.forest.mtry;
  if (o.given.folds) s.folds = o.analysis.folds;
  if (o.given.individual) s.individual = o.analysis.individual;
  if (o.given.size || !o.restoreSize) s.width = o.width, s.height = o.height;
  if (!o.tab.empty()) s.tab = o.tab;
}

std::unique_ptr<Platform> openWindow(const GuiCommandOptions& options, const GuiSettings& s) {
  PlatformOptions po;
  po.width = s.width;
  po.height = s.height;
  po.scale = options.scale;
  // A display that answered a moment ago can refuse the next connection (a fresh or loaded X
  // server): a few attempts before giving up, then the error names the display's failure.
  for (int attempt = 1;; ++attempt) {
    try {
      return createWindowedPlatform(po);
    } catch (const std::exception& e) {
      if (attempt < 4) {
        std::this_thread::sleep_for(std::chrono::milliseconds(250 * attempt));
        continue;
      }
      throw std::runtime_error(std::string("cannot open the window: ") + e.what());
    }
  }
}

void printFrameStatistics(const App& app) {
  std::cerr << "frames: " << app.pacer().summary() << "\n";
  if (const Trainer* t = app.trainer())
    for (const Trainer::Run& r : t->runs())
      std::cerr << "analysis: " << r.trees << " trees a forest in " << r.seconds << " s\n";
}

// A recording the window starts by itself (demos, bench/gui_record.sh).
void addRecordOptions(CLI::App& sub, GuiCommandOptions& options) {
  RecordOptions& r = options.record;
  r.participant = "P01";
  r.quiet = true;
  auto* input = sub.add_option("--record-input", r.input,
                               "Start recording in the Record tab from this frame input "
                               "(serial://, osc.udp://, udp://, tcp://)");
  sub.add_option("--record-output", r.output, "The study file it records to")->needs(input);
  sub.add_option("--record-protocol", r.protocolPath, "Its protocol (default: the paper's)")
      ->needs(input);
  sub.add_option("--record-participant", r.participant, "Its participant id")
      ->needs(input)
      ->capture_default_str();
  sub.add_option("--record-prompts", r.prompts, "Announce its prompts to udp://HOST:PORT")
      ->needs(input);
  sub.add_option("--record-after", options.recordAfter, "Start it after this many seconds")
      ->needs(input)
      ->transform(numberIn(0, 3600, "s"));
}

int runGui(const GuiCommandOptions& options) {
  if (!options.record.input.empty() && options.record.output.empty())
    throw CLI::ValidationError("--record-input", "needs --record-output FILE");
  if (!displayAvailable()) {
    std::cerr << "touchaffect: no display (DISPLAY and WAYLAND_DISPLAY are unset or unusable), "
                 "so the app cannot open a window.\n"
                 "  Render every view to PNG instead:  touchaffect screenshot --out screenshots\n"
                 "  Or print the analysis:             touchaffect report\n";
    return 1;
  }
  const std::string settingsFile = options.keepSettings ? settingsPath() : "";
  GuiSettings settings = options.keepSettings ? loadSettings(settingsFile) : GuiSettings{};
  mergeCommandLine(settings, options);
  auto platform = openWindow(options, settings);
  // The window appears at once: the study loads (or is simulated, ~2 s) behind a loading panel,
  // then trains in the background; a load error shows in the views.
  App app(*platform, nullptr, "", options.analysis);
  app.applySettings(settings);
  app.setPreviewTrees(options.previewTrees);
  if (options.studyPath.empty())
    app.loadStudyAsync([] { return openStudyOrDefault(""); }, "the simulated default study", true);
  else
    app.openStudy(options.studyPath);
  if (!options.record.input.empty()) {
    app.recordPanel().scheduleStart(options.record, options.recordAfter);
    app.commands().push(views::SelectTabCommand{"record"});
  }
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
  signalled = 0;
  auto previousInt = std::signal(SIGINT, stopOnSignal);
  auto previousTerm = std::signal(SIGTERM, stopOnSignal);
  app.setStopFlag(&signalled);
  app.runLoop();
  std::signal(SIGINT, previousInt);
  std::signal(SIGTERM, previousTerm);
  {
    std::lock_guard lock(closeMutex);
    done = true;
  }
  closeCv.notify_all();
  if (closer.joinable()) closer.join();
  if (options.verbose) printFrameStatistics(app);
  if (!settingsFile.empty()) {
    try {
      writeSettings(settingsFile, app.collectSettings());
    } catch (const std::exception& e) {
      std::cerr << "touchaffect: the settings were not saved: " << e.what() << "\n";
    }
  }
  return 0;
}

CommandRegistration guiReg{
    {"gui", "Open the interactive app (needs a display)",
     [](CLI::App& sub) {
       auto options = std::make_shared<GuiCommandOptions>();
       addStudyArgument(sub, options->studyPath);
       addAnalysisOptions(sub, options->analysis);
       addDisplayOptions(sub, *options);
       sub.add_flag(
           "--verbose", options->verbose,
           "Print frame-time statistics (loading, training, idle, playing and recording frames "
           "apart) and each analysis' time on exit, also after SIGINT or SIGTERM");
       sub.add_flag("!--no-settings", options->keepSettings,
                    "Neither restore nor save the settings and view state "
                    "($XDG_CONFIG_HOME/touchaffect/gui.json)");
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
       addRecordOptions(sub, *options);
       sub.callback([options, &sub] {
         options->given.trees = sub.count("--trees") > 0;
         options->given.mtry = sub.count("--mtry") > 0;
         options->given.folds = sub.count("--folds") > 0;
         options->given.individual = sub.count("--no-individual") > 0;
         options->given.size = sub.count("--size") > 0;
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
