#include "app/gui/options.hpp"

#include <charconv>

#include "app/cli/common_options.hpp"
#include "core/error.hpp"

namespace ta::app {

void addAnalysisOptions(CLI::App& sub, AnalysisOptions& o) {
  addTreesOption(sub, o.forest.trees);
  addMtryOption(sub, o.forest.mtry);
  addSeedOption(sub, o.forest.seed)->each([&o](const std::string&) { o.seed = o.forest.seed; });
  addFoldsOption(sub, o.folds);
  addThreadsOption(sub, o.forest.threads);
  sub.add_option_function<std::string>(
         "--learner", [&o](const std::string& name) { o.learner = learnerChoice(name); },
         "Learner: " + learnerNameList() + " (docs/learners.md)")
      ->check(
          CLI::IsMember(std::vector<std::string>{"forest", "xgboost", "svm", "logistic", "knn"}));
  sub.add_flag("!--no-individual", o.individual, "Skip the per-participant cross-validation");
  sub.add_option("--permutations", o.significance.permutations,
                 "Permutation tests against chance (the Uncertainty view's null histograms)")
      ->transform(integerIn(0, 1000000));
  addExplainOptions(sub, o.explain);
}

void parseSize(const std::string& text, int& width, int& height) {
  const auto x = text.find('x');
  int w = 0, h = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (x == std::string::npos || std::from_chars(b, b + x, w).ptr != b + x ||
      std::from_chars(b + x + 1, e, h).ptr != e || w < 320 || h < 240 || w > 8192 || h > 8192)
    throw InputError("--size",
                     "expected WIDTHxHEIGHT between 320x240 and 8192x8192, got '" + text + "'");
  width = w;
  height = h;
}

void addDisplayOptions(CLI::App& sub, GuiCommandOptions& options) {
  sub.add_option_function<std::string>(
      "--size", [&options](const std::string& s) { parseSize(s, options.width, options.height); },
      "Window or image size, WIDTHxHEIGHT (default 1280x800)");
  sub.add_option("--scale", options.scale, "UI scale (default: the monitor's content scale)")
      ->transform(numberIn(0.5, 4.0));
}

}  // namespace ta::app
