// `touchaffect demo [STUDY]`: a demo that runs itself. The virtual robot plays a held-out
// participant's touches, the body map lights up and the affect grid decides as each touch happens,
// with short captions; loops until a key. Needs no robot, network or data (the simulated study by
// default), or shows a robot's live stream (--listen ADDR --model M). Full screen with
// --fullscreen; headless, `--frames N --out DIR` renders N frames.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/study_source.hpp"
#include "app/demo/demo_loop.hpp"
#include "app/gui/gui.hpp"
#include "app/gui/options.hpp"
#include "app/live/session.hpp"
#include "core/error.hpp"
#include "io/live_model.hpp"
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
  std::string listen;  // a live stream instead of the virtual robot (needs --model)
  std::string model;
};

void renderHeadless(const DemoSource& source, const DemoOptions& o) {
  auto platform = createHeadlessPlatform(screenshotPlatformOptions(
      o.display.width, o.display.height, o.display.scale > 0 ? o.display.scale : 1.0f));
  const std::vector<io::Image> images = renderDemoFrames(*platform, source, o.frames, o.fps);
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
  // The source: a robot's (or any) live stream through a LiveSession, or the virtual robot.
  std::unique_ptr<LiveSession> session;
  std::unique_ptr<DemoPlayer> player;
  DemoSource source;
  if (!o.listen.empty()) {
    auto model = std::make_shared<const LiveModel>(io::loadLiveModel(o.model));
    session = std::make_unique<LiveSession>(model, o.listen);
    source = [&session, headless](double seconds) {
      // Headless frames are taken at the stream's pace, as a window would show them.
      if (headless) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
      std::shared_ptr<const views::LiveSnapshot> s = session->snapshot();
      return views::DemoFrame{
          s, s ? demoCaption(*s) : "Waiting for the stream", s ? s->status : std::string(), {}};
    };
  } else {
    std::cerr << "demo: preparing the study and a " << o.trees << "-tree live model...\n";
    auto study = std::make_shared<const Study>(openStudyOrDefault(o.display.studyPath));
    player = makeDemoPlayer(study, o.trees, o.touches, o.seed);
    source = playerSource(*player, o.speed);
  }
  if (headless) return renderHeadless(source, o);
  PlatformOptions po;
  po.width = o.display.width;
  po.height = o.display.height;
  po.scale = o.display.scale;
  po.fullscreen = o.fullscreen;
  po.title = "TouchAffect demo";
  auto platform = createWindowedPlatform(po);
  runDemoWindow(*platform, source);
  if (player)
    std::cerr << "demo: " << player->touchesRight() << " of " << player->touchesDecided()
              << " touches recognised\n";
}

CommandRegistration demoReg{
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
       auto* listen =
           sub.add_option("--listen", o->listen,
                          "Show a live stream instead of the virtual robot: udp://HOST:PORT, "
                          "tcp://HOST:PORT or stdio (docs/live.md)");
       sub.add_option("--model", o->model, "The live model for --listen (touchaffect train)")
           ->needs(listen);
       listen->needs("--model");
       addDisplayOptions(sub, o->display);
       sub.callback([o] { runDemo(*o); });
     },
     45}};

}  // namespace
}  // namespace ta::app
