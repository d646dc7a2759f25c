// `touchaffect train`: the model bundle for live recognition, and `touchaffect early`: how early
// in a gesture the recognisers can tell (docs/live.md).
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/study_source.hpp"
#include "core/error.hpp"
#include "core/isa.hpp"
#include "core/live/recognizer.hpp"
#include "io/atomic_file.hpp"
#include "io/live_model.hpp"
#include "io/open_study.hpp"

namespace ta::app {
namespace {

struct TrainArgs {
  StudyChoice study;
  std::string out;
  int trees = 500;
  int mtry = 0;
  uint64_t seed = 1;
  int threads = 0;
  bool noGesture = false;
  std::string learner = "forest";
  bool noTune = false;
};

CommandRegistration trainReg{
    {"train", "Train the emotion + gesture recognisers on a whole study for `live`",
     [](CLI::App& sub) {
       auto a = std::make_shared<TrainArgs>();
       addStudyArgument(sub, a->study.path);
       sub.add_option("-o,--output", a->out, "Model bundle to write")->required();
       addTreesOption(sub, a->trees);
       addMtryOption(sub, a->mtry);
       addSeedOption(sub, a->seed);
       addThreadsOption(sub, a->threads);
       sub.add_flag("--no-gesture", a->noGesture, "Emotion recogniser only");
       addLearnerOption(sub, a->learner);
       sub.add_flag("--no-tune", a->noTune,
                    "The learner's default hyper-parameters (scikit-learn's defaults) untuned");
       addSimulatedStudyOptions(sub, a->study);
       sub.callback([a] {
         checkOutputFile(a->out, "-o", io::studyFiles(a->study.path));  // before the training
         const Study study = openChosenStudy(a->study);
         LiveTrainOptions o;
         o.learner = learnerChoice(a->learner);
         o.learner.tune = !a->noTune;
         o.forest.trees = a->trees;
         o.forest.mtry = a->mtry;
         o.forest.seed = a->seed;
         o.forest.threads = a->threads;
         o.features.threads = a->threads;
         o.gesture = !a->noGesture;
         const LiveModel m = trainLiveModel(study, o);
         io::saveLiveModel(m, a->out);
         std::cerr << "train: " << m.description << (m.hasGesture() ? ", with gestures" : "")
                   << (m.canFuse() ? " and survey priors" : "") << " -> " << a->out << "\n";
       });
     },
     59}};

struct EarlyArgs {
  StudyChoice study;
  int trees = 100;
  int folds = 10;
  uint64_t seed = 1;
  int threads = 0;
  std::vector<double> fractions = {0.1, 0.25, 0.5, 0.75, 1.0};
  std::string json;
};

CommandRegistration earlyReg{
    {"early", "Accuracy after 10/25/50/75/100% of each gesture (how early can it tell?)",
     [](CLI::App& sub) {
       auto a = std::make_shared<EarlyArgs>();
       addStudyArgument(sub, a->study.path);
       addTreesOption(sub, a->trees);
       addFoldsOption(sub, a->folds);
       addSeedOption(sub, a->seed);
       addThreadsOption(sub, a->threads);
       sub.add_option("--fractions", a->fractions, "Fractions of each trial seen")
           ->transform(numberIn(0.0, 1.0));
       addSimulatedStudyOptions(sub, a->study);
       sub.add_option("--json", a->json, "Also write the table as JSON to FILE");
       sub.callback([a] {
         checkOutputFile(a->json, "--json", io::studyFiles(a->study.path));
         const Study study = openChosenStudy(a->study);
         EarlyRecognitionOptions o;
         o.fractions = a->fractions;
         o.folds = a->folds;
         o.seed = a->seed;
         o.forest.trees = a->trees;
         o.forest.seed = a->seed;
         o.forest.threads = a->threads;
         o.features.threads = a->threads;
         const EarlyRecognitionResult r = earlyRecognition(study, o);
         std::cout << "# " << study.name << ": " << r.samples << " trials, " << a->folds
                   << "-fold CV, " << a->trees << " trees; forests trained on whole trials\n";
         std::cout << "seen\tmean_s\temotion_acc\tgesture_acc\n" << std::fixed;
         for (size_t i = 0; i < r.fractions.size(); ++i)
           std::cout << std::setprecision(0) << 100 * r.fractions[i] << "%\t"
                     << std::setprecision(2) << r.meanSecondsSeen[i] << "\t" << std::setprecision(3)
                     << r.emotionAccuracy[i] << "\t"
                     << (r.gestureAccuracy.empty() ? 0.0 : r.gestureAccuracy[i]) << "\n";
         std::cout << "chance\t-\t" << r.emotionChance << "\t" << r.gestureChance << "\n";
         if (!a->json.empty()) {
           nlohmann::json j;
           j["study"] = study.name;
           j["trials"] = r.samples;
           j["folds"] = a->folds;
           j["trees"] = a->trees;
           j["fractions"] = r.fractions;
           j["mean_seconds_seen"] = r.meanSecondsSeen;
           j["emotion_accuracy"] = r.emotionAccuracy;
           j["gesture_accuracy"] = r.gestureAccuracy;
           j["emotion_chance"] = r.emotionChance;
           j["gesture_chance"] = r.gestureChance;
           j["isa"] = isaName(isaLevel());
           io::writeFileAtomically(a->json, j.dump(2) + "\n");
         }
       });
     },
     62}};

}  // namespace
}  // namespace ta::app
