#pragma once
// Command-line options shared by `gui` and `screenshot`.
#include <CLI/CLI.hpp>
#include <string>

#include "app/record/recorder.hpp"
#include "core/evaluation/analysis.hpp"

namespace ta::app {

struct GuiCommandOptions {
  std::string studyPath;
  AnalysisOptions analysis;
  int width = 1280, height = 800;
  float scale = 0;
  bool verbose = false;
  std::string tab;           // initial tab: fsr_map, confusion, losses, fusion, all, live
  double quitAfter = 0;      // > 0: close the window after this many seconds (scripted demos)
  int previewTrees = 50;     // gui: a quick first analysis with this many trees, then --trees
  bool keepSettings = true;  // gui: restore and save app/gui/settings.hpp
  bool restoreSize = true;   // gui: the restored window size unless --size is given
  // gui --record-input: a recording started in the Record tab after recordAfter seconds.
  RecordOptions record;
  double recordAfter = 0;
  struct Given {  // options given on the command line (they win over settings)
    bool trees = false, mtry = false, folds = false, individual = false, size = false;
  } given;
};

// --trees, --mtry, --seed, --folds, --threads, --learner, --no-individual.
void addAnalysisOptions(CLI::App& sub, AnalysisOptions& options);
// --size WxH, --scale.
void addDisplayOptions(CLI::App& sub, GuiCommandOptions& options);
// "1280x800" -> width, height; throws InputError(where = "--size").
void parseSize(const std::string& text, int& width, int& height);

}  // namespace ta::app
