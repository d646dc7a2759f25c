// `touchaffect demo [STUDY]`: a demo that runs itself. The virtual robot plays a held-out
// participant's touches, the body map lights up and the affect grid decides as each touch happens,
// with short captions; loops until a key. Needs no robot, network or data (the simulated study by
// default). Full screen with --fullscreen; headless, `--frames N --out DIR` renders N frames.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/study_source.hpp"
#include "app/demo/demo_loop.hpp"
#include "app/gui/gui.hpp"
#include "app/gui/options.hpp"
#include "core/error.hpp"
#include "io/open_study.hpp"
#include "io/png.hpp"

namespace ta::app {
namespace {

struct DemoOptions {
  GuiCommandOptions display;
  int trees = 50;
  int touches = 9;
  uint64_t seed = 1;
  double speed = 1;
  bool fullscreen = false;
  int frames = 0;
  double fps = 10;
  std::string outDir;
};

void renderHeadless(DemoPlayer& player, const DemoOptions& o) {
  auto platform = createHeadlessPlatform(screenshotPlatformOptions(
      o.display.width, o.display.height, o.display.scale > 0 ? o.display.scale : 1.0f));
  const std::vector<io::Image> images =
      renderDemoFrames(*platform, player, o.frames, o.fps, o.speed);
  for (size_t k = 0; k < images.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "demo_%04zu.png", k);
    const std::string path = (std::filesystem::path(o.outDir) / name).string();
    io::writePng(path, images[k]);
    std::cout << path << "\n";
  }
}

void runDemo(const DemoOptions& o) {
  const bool headless = o.frames > 0;
  if (headless) {
    checkOutputDirectory(o.outDir, "--out");
    std::filesystem::create_directories(o.outDir);
  } else if (!displayAvailable()) {
    throw InputError("demo",
                     "a display (DISPLAY or WAYLAND_DISPLAY) for the window; headless, "
                     "render frames with --frames N --out DIR");
  }
  std::cerr << "demo: preparing the study and a " << o.trees << "-tree live model...\n";
  auto study = std::make_shared<const Study>(openStudyOrDefault(o.display.studyPath));
  std::unique_ptr<DemoPlayer> player = makeDemoPlayer(study, o.trees, o.touches, o.seed);
  if (headless) return renderHeadless(*player, o);
  PlatformOptions po;
  po.width = o.display.width;
  po.height = o.display.height;
  po.scale = o.display.scale;
  po.fullscreen = o.fullscreen;
  po.title = "TouchAffect demo";
  auto platform = createWindowedPlatform(po);
  runDemoWindow(*platform, *player, o.speed);
  std::cerr << "demo: " << player->touchesRight() << " of " << player->touchesDecided()
            << " touches recognised\n";
}

CommandRegistration reg{
    {"demo", "A demo that runs itself: the virtual robot's touches recognised live, with captions",
     [](CLI::App& sub) {
       auto o = std::make_shared<DemoOptions>();
       addStudyArgument(sub, o->display.studyPath);
       sub.add_option("--trees", o->trees, "Trees per forest of the demo's live model")
           ->default_val(o->trees)
           ->transform(integerIn(1, kMaxTrees));
       sub.add_option("--touches", o->touches, "Touches of the held-out participant to loop over")
           ->default_val(o->touches)
           ->transform(integerIn(1, 1000));
       addSeedOption(sub, o->seed);
       sub.add_option("--speed", o->speed, "Playback speed (1 = the robot's own pace)")
           ->default_val(o->speed)
           ->transform(numberIn(0.1, 100));
       sub.add_flag("--fullscreen", o->fullscreen, "Full screen on the primary monitor");
       auto* frames =
           sub.add_option("--frames", o->frames, "Headless: render this many frames, then stop")
               ->transform(integerIn(1, 100000));
       sub.add_option("--fps", o->fps, "Headless: frames per second of stream time")
           ->default_val(o->fps)
           ->transform(numberIn(1, 120));
       sub.add_option("--out,-o", o->outDir, "Headless: directory for demo_NNNN.png")
           ->needs(frames);
       frames->needs("--out");
       addDisplayOptions(sub, o->display);
       sub.callback([o] { runDemo(*o); });
     },
     45}};

}  // namespace
}  // namespace ta::app
