// `touchaffect train`: the model bundle for live recognition, and `touchaffect early`: how early
// in a gesture the recognisers can tell (docs/live.md).
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/command.hpp"
#include "app/output_check.hpp"
#include "app/study_source.hpp"
#include "core/error.hpp"
#include "core/live_recognizer.hpp"
#include "io/atomic_file.hpp"
#include "io/live_model.hpp"
#include "io/open_study.hpp"

namespace ta::app {
namespace {

struct TrainArgs {
  std::string study;
  std::string out;
  int trees = 500;
  int mtry = 0;
  uint64_t seed = 1;
  int threads = 0;
  bool noGesture = false;
  uint64_t simSeed = 1;
  int participants = 0;
};

Study loadStudy(const std::string& path, uint64_t simSeed, int participants) {
  SimulatorOptions so;
  so.seed = simSeed;
  if (participants > 0) so.participants = participants;
  return openStudyOrDefault(path, so);
}

CommandRegistration trainReg{
    {"train", "Train the emotion + gesture forests on a whole study for `live`",
     [](CLI::App& sub) {
       auto a = std::make_shared<TrainArgs>();
       sub.add_option("study", a->study, "Study file (default: the simulated study)");
       sub.add_option("-o,--output", a->out, "Model bundle to write")->required();
       sub.add_option("--trees", a->trees, "Trees per forest")->capture_default_str();
       sub.add_option("--mtry", a->mtry, "Features tried per split (0 = sqrt(p))");
       sub.add_option("--seed", a->seed, "Forest seed");
       sub.add_option("--threads", a->threads, "Threads (0 = all cores)");
       sub.add_flag("--no-gesture", a->noGesture, "Emotion recogniser only");
       sub.add_option("--sim-seed", a->simSeed, "Seed of the simulated study");
       sub.add_option("--participants", a->participants, "Simulated participants (0 = default)");
       sub.callback([a] {
         checkOutputFile(a->out, "-o", io::studyFiles(a->study));  // before the training
         const Study study = loadStudy(a->study, a->simSeed, a->participants);
         LiveTrainOptions o;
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
  std::string study;
  int trees = 100;
  int folds = 10;
  uint64_t seed = 1;
  int threads = 0;
  uint64_t simSeed = 1;
  int participants = 0;
  std::vector<double> fractions = {0.1, 0.25, 0.5, 0.75, 1.0};
  std::string json;
};

CommandRegistration earlyReg{
    {"early", "Accuracy after 10/25/50/75/100% of each gesture (how early can it tell?)",
     [](CLI::App& sub) {
       auto a = std::make_shared<EarlyArgs>();
       sub.add_option("study", a->study, "Study file (default: the simulated study)");
       sub.add_option("--trees", a->trees, "Trees per forest")->capture_default_str();
       sub.add_option("--folds", a->folds, "Cross-validation folds")->capture_default_str();
       sub.add_option("--seed", a->seed, "Fold and forest seed");
       sub.add_option("--threads", a->threads, "Threads (0 = all cores)");
       sub.add_option("--fractions", a->fractions, "Fractions of each trial seen")
           ->check(CLI::Range(0.0, 1.0));
       sub.add_option("--sim-seed", a->simSeed, "Seed of the simulated study");
       sub.add_option("--participants", a->participants, "Simulated participants (0 = default)");
       sub.add_option("--json", a->json, "Also write the table as JSON to FILE");
       sub.callback([a] {
         checkOutputFile(a->json, "--json", io::studyFiles(a->study));
         const Study study = loadStudy(a->study, a->simSeed, a->participants);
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
           io::writeFileAtomically(a->json, j.dump(2) + "\n");
         }
       });
     },
     62}};

}  // namespace
}  // namespace ta::app
