// `touchaffect simulate [--seed N] [--participants P] [--scale K] [knobs...] -o STUDY.h5`:
// generate the simulated Haptic Creature study (docs/simulator.md) and save it.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/progress_bar.hpp"
#include "app/cli/study_source.hpp"
#include "app/live/stream_player.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/simulator/simulator.hpp"
#include "io/study_h5.hpp"

namespace ta::app {
namespace {

struct SimulateArgs {
  SimulatorOptions sim;
  std::string output;
  int compression = 0;
  bool quiet = false;
  StreamPlayOptions stream;  // --stream ADDRESS: play the trials live (docs/live.md)
};

void runSimulate(const SimulateArgs& args) {
  if (args.output.empty() && args.stream.address.empty())
    throw InputError("simulate", "-o STUDY.h5 and/or --stream ADDRESS");
  checkOutputFile(args.output, "-o");  // before minutes of simulation
  const auto start = std::chrono::steady_clock::now();
  Progress progress;
  Study study;
  {
    ProgressBar bar(progress, "simulating", !args.quiet);
    study = simulateStudy(args.sim, &progress);
  }
  const double simSeconds = secondsSince(start);
  if (!args.stream.address.empty()) {
    StreamPlayOptions play = args.stream;
    play.quiet = args.quiet;
    playStudy(study, play);
    if (args.output.empty()) return;
  }
  io::SaveOptions save;
  save.compression = args.compression;
  io::saveStudy(study, args.output, save);
  if (args.quiet) return;
  const StudySummary s = summarize(study);
  int64_t samples = 0;
  for (const Trial& t : study.trials)
    samples += t.samples();
  char line[256];
  std::cerr << study.name << ": " << s.participants << " participants, " << s.trials << " trials, "
            << samples << " samples x " << (s.channels + (s.accelerometer ? 3 : 0)) << " channels ("
            << s.channels << " FSRs" << (s.accelerometer ? " + accelerometer" : "") << ")\n";
  std::snprintf(line, sizeof line, "durations: mean %.1f s, sd %.1f s, range %.1f..%.1f s\n",
                s.meanDuration, s.sdDuration, s.minDuration, s.maxDuration);
  std::cerr << line << "trials per emotion:";
  for (size_t e = 0; e < study.emotions.size(); ++e)
    std::cerr << " " << study.emotions[e].code << "=" << s.trialsPerEmotion[e];
  std::snprintf(line, sizeof line, "\nsimulated in %.2f s; saved to %s\n", simSeconds,
                args.output.c_str());
  std::cerr << line;
}

CommandRegistration simulateReg{
    {"simulate", "Generate the simulated Haptic Creature study (a digital twin)",
     [](CLI::App& sub) {
       auto args = std::make_shared<SimulateArgs>();
       sub.add_option("-o,--output", args->output, "Study file to write (.h5)");
       sub.add_option("--stream", args->stream.address,
                      "Virtual robot: play the trials to udp://HOST:PORT, tcp://... or stdio");
       addStreamPlayOptions(sub, args->stream);
       addSimulatorOptions(sub, args->sim);
       sub.add_option("--compression", args->compression, "gzip level 0..9 for the signal datasets")
           ->transform(integerIn(0, 9));
       sub.add_flag("-q,--quiet", args->quiet, "No summary on stderr");
       sub.callback([args] { runSimulate(*args); });
     },
     20}};

}  // namespace
}  // namespace ta::app
