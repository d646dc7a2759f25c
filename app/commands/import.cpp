// `touchaffect import MANIFEST.csv [--survey SURVEY.csv] [--layout LAYOUT.csv] -o STUDY.h5`:
// CSV recordings (docs/formats.md) -> a validated native study file, written atomically.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "io/csv_import.hpp"
#include "io/open_study.hpp"
#include "io/study_h5.hpp"

namespace ta::app {
namespace {

struct ImportCommandOptions {
  std::string manifest, survey, layout, output, name;
  bool noSurvey = false, noLayout = false, derive = false;
  int compression = 0;
};

// survey.csv / layout.csv beside the manifest are used unless a path or --no-... is given.
std::optional<std::string> besideManifest(const std::string& manifest, const char* file) {
  const auto p = std::filesystem::path(manifest).parent_path() / file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) return std::nullopt;
  std::cerr << "import: using " << p.string() << "\n";
  return p.string();
}

CommandRegistration importReg{
    {"import", "Import CSV recordings (manifest, trial files, survey) into a study file",
     [](CLI::App& sub) {
       auto o = std::make_shared<ImportCommandOptions>();
       sub.add_option("manifest", o->manifest,
                      "Manifest CSV: trial_id,participant,emotion,gesture,file[,conditions...]")
           ->required();
       sub.add_option("--survey", o->survey,
                      "Survey CSV: participant,emotion,gesture,rating (default: survey.csv beside "
                      "the manifest, if present)");
       sub.add_option("--layout", o->layout,
                      "Sensor layout CSV: channel,region,x,y[,z] (default: layout.csv beside the "
                      "manifest, if present; else positions on a grid)");
       sub.add_flag("--no-survey", o->noSurvey, "Do not pick up survey.csv beside the manifest");
       sub.add_flag("--no-layout", o->noLayout, "Do not pick up layout.csv beside the manifest");
       sub.add_flag("--derive-vocabulary", o->derive,
                    "Take the emotion and gesture vocabularies from the labels found instead of "
                    "the 9 affect-grid emotions and the 26 paper gestures");
       sub.add_option("--name", o->name, "Study name (default: the manifest's folder name)");
       sub.add_option("--compress", o->compression,
                      "gzip level 0..9 for the signals (0 = none, loads fastest)")
           ->transform(integerIn(0, 9));
       sub.add_option("-o,--output", o->output, "Study file to write (.h5)")->required();
       sub.callback([o] {
         std::vector<std::string> inputs = io::studyFiles(o->manifest);  // with those beside it
         inputs.insert(inputs.end(), {o->survey, o->layout});
         checkOutputFile(o->output, "-o", inputs);  // before reading every trial
         io::ImportOptions options;
         if (!o->survey.empty())
           options.surveyPath = o->survey;
         else if (!o->noSurvey)
           options.surveyPath = besideManifest(o->manifest, "survey.csv");
         if (!o->layout.empty())
           options.layoutPath = o->layout;
         else if (!o->noLayout)
           options.layoutPath = besideManifest(o->manifest, "layout.csv");
         options.deriveVocabulary = o->derive;
         options.name = o->name;
         const Study study = io::importManifest(o->manifest, options);
         io::saveStudy(study, o->output, io::SaveOptions{o->compression});
         const StudySummary s = summarize(study);
         std::fprintf(stderr,
                      "import: %d trials, %d participants, %d pressure channels%s, %.4g Hz, "
                      "%d survey ratings -> %s\n",
                      s.trials, s.participants, s.channels,
                      s.accelerometer ? " + accelerometer" : "", study.nominalSampleRate,
                      s.surveyRatings, o->output.c_str());
       });
     },
     20}};

}  // namespace
}  // namespace ta::app
