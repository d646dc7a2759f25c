// `touchaffect import-haart DIR -o haart.h5`: a HAART folder (manifest.csv + gzip'd 10x10 frames)
// -> a native study file, written atomically. `openStudy(DIR)` also opens the folder directly.
#include <chrono>
#include <cstdio>
#include <memory>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "core/progress.hpp"
#include "io/haart.hpp"
#include "io/open_study.hpp"
#include "io/study_h5.hpp"

namespace ta::app {
namespace {

constexpr int kMaxFramesPerRecording = 100000000;

struct ImportHaartOptions {
  std::string dir, output;
  int maxFrames = 540;
  int threads = 0;
  int compression = 0;
};

CommandRegistration importHaartReg{
    {"import-haart", "Import the HAART touch-gesture data set (raw 10x10 grid) into a study file",
     [](CLI::App& sub) {
       auto o = std::make_shared<ImportHaartOptions>();
       sub.add_option("dir", o->dir, "HAART folder holding manifest.csv and raw/P*/...csv.gz")
           ->required();
       sub.add_option("-o,--output", o->output, "Study file to write (.h5)")->required();
       sub.add_option("--max-frames", o->maxFrames,
                      "Frames kept per recording (0 = all; default 540 = 10 s, as the creator's "
                      "scripts read the three longer files)")
           ->transform(integerIn(0, kMaxFramesPerRecording));
       addThreadsOption(sub, o->threads);
       sub.add_option("--compress", o->compression, "gzip level 0..9 for the signals in the .h5")
           ->transform(integerIn(0, 9));
       sub.callback([o] {
         checkOutputFile(o->output, "-o",
                         io::studyFiles(o->dir));  // before decompressing the data set
         const auto start = std::chrono::steady_clock::now();
         io::HaartOptions options;
         options.maxFrames = o->maxFrames;
         options.threads = o->threads;
         const Study study = io::loadHaart(o->dir, options);
         const double loaded = secondsSince(start);
         io::saveStudy(study, o->output, io::SaveOptions{o->compression});
         std::fprintf(stderr,
                      "import-haart: %zu recordings, %zu participants, %d channels (%dx%d grid), "
                      "%.0f Hz, loaded in %.2f s -> %s\n",
                      study.trials.size(), study.participants.size(), study.layout.channelCount(),
                      study.layout.gridRows, study.layout.gridCols, study.nominalSampleRate, loaded,
                      o->output.c_str());
       });
     },
     21}};

}  // namespace
}  // namespace ta::app
