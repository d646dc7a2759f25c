// `touchaffect features [STUDY] -o features.csv`: the paper's 48 features of every trial plus the
// fold columns `cv` uses with the same --folds/--seed, in the layout ../shared/bench reads
// (participant, emotion, gesture, fold, fold_gesture, pfold, pfold_gesture, f0..f47).
#include "core/features/features.hpp"

#include <chrono>
#include <iostream>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/study_source.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "io/features_csv.hpp"
#include "io/open_study.hpp"

namespace ta::app {
namespace {

struct FeaturesArgs {
  std::string study;
  std::string out;
  int folds = 10;
  uint64_t seed = 1;
  int threads = 0;
  bool names = false;
};

CommandRegistration featuresReg{
    {"features", "Export the paper's features and the cv folds as CSV (the peers' input)",
     [](CLI::App& sub) {
       auto a = std::make_shared<FeaturesArgs>();
       addStudyArgument(sub, a->study);
       sub.add_option("-o,--output", a->out, "CSV file to write (default: stdout)");
       addFoldsOption(sub, a->folds);
       addSeedOption(sub, a->seed);
       addThreadsOption(sub, a->threads);
       sub.add_flag("--names", a->names, "Print the feature names (f0 = first) and exit");
       sub.callback([a] {
         if (a->folds < 2) throw InputError("--folds", "expected at least 2 folds");
         if (!a->names) checkOutputFile(a->out, "-o", io::studyFiles(a->study));
         const Study study = openStudyOrDefault(a->study);
         FeatureOptions fo;
         fo.threads = a->threads;
         if (a->names) {
           const auto names = featureNames(study, fo);
           for (size_t j = 0; j < names.size(); ++j)
             std::cout << "f" << j << "\t" << names[j] << "\n";
           return;
         }
         const auto t0 = std::chrono::steady_clock::now();
         const FeatureMatrix x = extractFeatures(study, fo);
         const double seconds = secondsSince(t0);
         const io::FeatureTable table = io::featureTable(study, x, a->folds, a->seed);
         if (a->out.empty() || a->out == "-") {
           std::cout << io::featuresCsv(table);
         } else {
           io::writeFeaturesCsv(a->out, table);
           std::cerr << "wrote " << a->out << ": " << table.rows() << " rows, " << x.cols()
                     << " features (" << seconds << " s)\n";
         }
       });
     },
     51}};

}  // namespace
}  // namespace ta::app
