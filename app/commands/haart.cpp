// `touchaffect haart [DIR] [--json]`: the HAART evaluations end to end (docs/haart.md).
//  (a) the Touch Challenge '15 split: every choice (feature set, windowing, trees, mtry) made by
//      leave-one-participant-out inside the training participants; one final test on P1, P2, P9;
//  (b) leave-one-participant-out over all 10 participants; (c) pooled stratified 10-fold CV;
// with the paper's pipeline as is beside ours, and the published challenge numbers.
#include "io/haart.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/progress_bar.hpp"
#include "app/commands/haart_importance.hpp"
#include "core/error.hpp"
#include "core/evaluation/model_selection.hpp"
#include "core/isa.hpp"
#include "core/progress.hpp"
#include "io/atomic_file.hpp"
#include "io/open_study.hpp"

namespace ta::app {
namespace {

struct HaartCommandOptions {
  std::string dir;
  std::string testParticipants;  // default: the manifest's challenge_split=test participants
  std::string jsonOut;
  bool json = false, quick = false, quiet = false, skipLopo = false, skipPooled = false;
  bool importance = false;    // which features the chosen pipeline relies on
  bool noForestGrid = false;  // only the --learners candidates
  int folds = 10;
  int threads = 0;
  uint64_t seed = 1;
  std::vector<std::string> sets;
  std::vector<double> windows, mtry;
  std::vector<int> trees;
  std::vector<std::string> learners;  // extra candidates: "svm", "forest+xgboost", ...
  RocketOptions rocket;               // the temporal model's transform ("rocket")
};

constexpr double kMaxWindowSeconds = 3600;
constexpr double kMinMtryFactor = 0.01, kMaxMtryFactor = 100;
// The temporal model's tuning grid (its logistic regression's C), alone and in ensembles.
constexpr double kRocketCosts[] = {0.01, 0.1};
constexpr int kMaxRocketFeatures = 1000;

struct Published {
  const char* who;
  const char* method;
  double accuracy;  // on the challenge test split (P1, P2, P9)
  const char* note;
};
const Published kPublished[] = {
    {"Ta et al. (best entry)", "SVM / Random Forest", 0.709, ""},
    {"Gaus et al.", "Random Forest + boosting", 0.67, ""},
    {"Balli Altuglu & Altun", "Random Forest + feature selection", 0.65, "reported as ~60-70%"},
};

std::string pct(double v) {
  if (!std::isfinite(v)) return "   -  ";
  char b[32];
  std::snprintf(b, sizeof b, "%5.1f%%", 100 * v);
  return b;
}

FeatureSet parseSet(const std::string& s) {
  if (s == "paper") return FeatureSet::Paper;
  if (s == "grid") return FeatureSet::Grid;
  if (s == "paper+grid" || s == "both") return FeatureSet::PaperAndGrid;
  throw InputError("--sets", "unknown feature set '" + s + "'; expected paper, grid or paper+grid");
}

// One --learners entry: a learner (every point of its tuning grid becomes a candidate) or an
// ensemble "a+b+..." of learners at their default hyper-parameters. "rocket" is the temporal
// model on the raw frames (core/temporal/).
std::vector<ModelSelectionOptions::Extra> parseLearnerCandidates(const std::string& s,
                                                                 const RocketOptions& rocket) {
  std::vector<LearnerKind> members;
  bool temporal = false;
  std::stringstream ss(s);
  std::string name;
  while (std::getline(ss, name, '+')) {
    const auto kind = parseLearner(name);
    if (name == "rocket") {
      if (temporal) throw InputError("--learners", "rocket twice in '" + s + "'");
      temporal = true;
      continue;
    }
    if (!kind)
      throw InputError("--learners", "unknown learner '" + name + "' in '" + s + "'; expected " +
                                         learnerNameList() +
                                         ", rocket (temporal), or several joined by +");
    members.push_back(*kind);
  }
  if (members.empty() && !temporal) throw InputError("--learners", "empty learner name");
  std::vector<ModelSelectionOptions::Extra> out;
  if (temporal) {  // alone or in an ensemble: one candidate per C of its logistic regression
    for (double c : kRocketCosts) {
      RocketOptions r = rocket;
      r.cost = c;
      out.push_back({members, HyperParameters{}, true, r});
    }
    return out;
  }
  if (members.size() == 1 && members[0] == LearnerKind::Forest) return out;  // the grid has them
  if (members.size() == 1) {
    for (const HyperParameters& h : tuningGrid(members[0]))
      out.push_back({members, h, false, RocketOptions{}});
  } else {
    out.push_back({members, HyperParameters{}, false, RocketOptions{}});
  }
  return out;
}

std::string defaultDir() {
  if (const char* env = std::getenv("TOUCHAFFECT_HAART")) return env;
  return "../shared/data/haart";
}

void printEvaluation(const Evaluation& e, const Study& study, std::ostream& out) {
  out << "\n## " << e.name << ": " << pct(e.accuracy) << " (" << e.trials.size() << " trials; "
      << e.config << ")\n";
  out << "per-gesture recall:";
  for (size_t c = 0; c < e.classes.size(); ++c)
    out << "  " << e.classes[c] << " " << pct(e.recall[c]);
  out << "\nconfusion (rows true, columns decided):\n";
  char b[64];
  std::snprintf(b, sizeof b, "%10s", "");
  out << b;
  for (const auto& c : e.classes) {
    std::snprintf(b, sizeof b, " %8.8s", c.c_str());
    out << b;
  }
  out << "\n";
  for (size_t r = 0; r < e.classes.size(); ++r) {
    std::snprintf(b, sizeof b, "%10.10s", e.classes[r].c_str());
    out << b;
    for (size_t c = 0; c < e.classes.size(); ++c) {
      std::snprintf(b, sizeof b, " %8.0f", e.confusion(Eigen::Index(r), Eigen::Index(c)));
      out << b;
    }
    out << "\n";
  }
  for (const char* cond : {"substrate", "cover"}) {
    auto it = e.byCondition.find(cond);
    if (it == e.byCondition.end()) continue;
    out << "by " << cond << ":";
    for (const auto& [value, ct] : it->second)
      out << "  " << value << " " << pct(double(ct.first) / ct.second) << " (" << ct.second << ")";
    out << "\n";
  }
  out << "by participant:";
  for (const auto& id : study.participants) {
    auto it = e.byParticipant.find(id);
    if (it != e.byParticipant.end())
      out << "  " << id << " " << pct(double(it->second.first) / it->second.second);
  }
  out << "\n";
}

nlohmann::json evaluationJson(const Evaluation& e) {
  nlohmann::json j;
  j["name"] = e.name;
  j["config"] = e.config;
  j["accuracy"] = e.accuracy;
  j["trials"] = e.trials.size();
  j["classes"] = e.classes;
  nlohmann::json recall = nlohmann::json::object();
  for (size_t c = 0; c < e.classes.size(); ++c)
    recall[e.classes[c]] =
        std::isfinite(e.recall[c]) ? nlohmann::json(e.recall[c]) : nlohmann::json();
  j["recall"] = recall;
  nlohmann::json conf = nlohmann::json::array();
  for (Eigen::Index r = 0; r < e.confusion.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < e.confusion.cols(); ++c)
      row.push_back(int(e.confusion(r, c)));
    conf.push_back(row);
  }
  j["confusion"] = conf;
  nlohmann::json cond = nlohmann::json::object();
  for (const auto& [name, values] : e.byCondition)
    for (const auto& [value, ct] : values)
      cond[name][value] = {{"accuracy", double(ct.first) / ct.second}, {"trials", ct.second}};
  j["by_condition"] = cond;
  nlohmann::json part = nlohmann::json::object();
  for (const auto& [id, ct] : e.byParticipant)
    part[id] = {{"accuracy", double(ct.first) / ct.second}, {"trials", ct.second}};
  j["by_participant"] = part;
  j["seconds"] = e.seconds;
  return j;
}

// Every trial's gesture label (the class to recognise).
std::vector<int> gestureLabels(const Study& study, const std::string& dir) {
  if (study.gestures.empty()) throw InputError(dir, "the study has no gesture labels");
  std::vector<int> labels;
  for (const Trial& t : study.trials) {
    if (t.gesture < 0) throw InputError(dir + ", trial '" + t.id + "'", "no gesture label");
    labels.push_back(t.gesture);
  }
  return labels;
}

// The test participants: --test-participants, else the challenge_split condition.
std::vector<int> testParticipantsOf(const Study& study, const HaartCommandOptions& a,
                                    const std::string& dir) {
  std::vector<int> testParticipants;
  if (!a.testParticipants.empty()) {
    std::stringstream ss(a.testParticipants);
    std::string id;
    while (std::getline(ss, id, ',')) {
      const int p = study.participantIndex(id);
      if (p < 0) throw InputError("--test-participants", "unknown participant '" + id + "'");
      testParticipants.push_back(p);
    }
    return testParticipants;
  }
  for (const Trial& t : study.trials) {
    auto it = t.conditions.find("challenge_split");
    if (it != t.conditions.end() && it->second == "test" &&
        std::find(testParticipants.begin(), testParticipants.end(), t.participant) ==
            testParticipants.end())
      testParticipants.push_back(t.participant);
  }
  std::sort(testParticipants.begin(), testParticipants.end());
  if (testParticipants.empty())
    throw InputError(dir, "no challenge_split=test trials; give --test-participants P1,P2,...");
  return testParticipants;
}

// The candidates of the model selection: the full grid, --quick's, or the user's.
ModelSelectionOptions selectionOptions(const HaartCommandOptions& a) {
  ModelSelectionOptions sel;
  sel.seed = a.seed;
  sel.threads = a.threads;
  if (a.quick) {
    sel.featureSets = {FeatureSet::Paper, FeatureSet::Grid};
    sel.windowSeconds = {0.0, 2.0};
    sel.trees = {100};
    sel.mtryFactors = {1.0};
  }
  if (!a.sets.empty()) {
    sel.featureSets.clear();
    for (const auto& s : a.sets)
      sel.featureSets.push_back(parseSet(s));
  }
  if (!a.windows.empty()) sel.windowSeconds = a.windows;
  if (!a.trees.empty()) sel.trees = a.trees;
  if (!a.mtry.empty()) sel.mtryFactors = a.mtry;
  for (const std::string& l : a.learners)
    for (const auto& extra : parseLearnerCandidates(l, a.rocket))
      sel.extras.push_back(extra);
  if (a.noForestGrid) {
    if (sel.extras.empty())
      throw InputError("--no-forest-grid", "needs --learners with a learner other than forest");
    sel.forestGrid = false;
  }
  return sel;
}

using Runs = std::vector<std::pair<std::string, Evaluation>>;

// Everything one `haart` run found, for the JSON and the text.
struct HaartRun {
  size_t trials = 0, trainTrials = 0;
  std::string testIds;
  double loadSeconds = 0, totalSeconds = 0;
  ModelSelection selection;
  PipelineConfig best;
  Runs ours, paperRuns;
  size_t classes = 0;
};

// The chosen pipeline and the paper's (top-3 taxels by variance x 8 features, whole trials, 500
// trees) on the challenge split, and on LOPO and pooled CV unless skipped.
void evaluatePipelines(const Study& study, const std::vector<int>& labels,
                       const std::vector<int>& testParticipants, const HaartCommandOptions& a,
                       FeatureCache& cache, HaartRun& r) {
  const std::vector<std::string>& classes = study.gestures;
  PipelineConfig paper;
  paper.features = FeatureSet::Paper;
  paper.trees = a.quick ? 100 : 500;
  Progress evalProgress;
  ProgressBar bar(evalProgress, "haart: evaluations", !a.quiet);
  r.ours.emplace_back("challenge", evaluateHeldOut(study, labels, classes, testParticipants, r.best,
                                                   cache, a.seed, a.threads, &evalProgress));
  r.paperRuns.emplace_back(
      "challenge", evaluateHeldOut(study, labels, classes, testParticipants, paper, cache, a.seed,
                                   a.threads, &evalProgress));
  if (!a.skipLopo) {
    r.ours.emplace_back("lopo", evaluateLopo(study, labels, classes, r.best, cache, a.seed,
                                             a.threads, &evalProgress));
    r.paperRuns.emplace_back("lopo", evaluateLopo(study, labels, classes, paper, cache, a.seed,
                                                  a.threads, &evalProgress));
  }
  if (!a.skipPooled) {
    r.ours.emplace_back("pooled", evaluatePooled(study, labels, classes, r.best, a.folds, cache,
                                                 a.seed, a.threads, &evalProgress));
    r.paperRuns.emplace_back("pooled", evaluatePooled(study, labels, classes, paper, a.folds, cache,
                                                      a.seed, a.threads, &evalProgress));
  }
}

nlohmann::json haartJson(const Study& study, const HaartRun& r) {
  nlohmann::json j;
  j["study"] = study.name;
  j["trials"] = r.trials;
  j["train_trials"] = r.trainTrials;
  j["test_participants"] = r.testIds;
  j["load_seconds"] = r.loadSeconds;
  j["seconds"] = r.totalSeconds;
  nlohmann::json cands = nlohmann::json::array();
  for (const auto& c : r.selection.candidates)
    cands.push_back({{"config", c.config.describe()},
                     {"inner_lopo_accuracy", c.accuracy},
                     {"participant_accuracy", c.participantAccuracy}});
  j["selection"] = {
      {"candidates", cands},
      {"best", r.best.describe()},
      {"best_inner_accuracy", r.selection.candidates[size_t(r.selection.bestIndex)].accuracy}};
  for (const auto& [k, e] : r.ours)
    j["ours"][k] = evaluationJson(e);
  for (const auto& [k, e] : r.paperRuns)
    j["paper_pipeline"][k] = evaluationJson(e);
  nlohmann::json pub = nlohmann::json::array();
  for (const auto& p : kPublished)
    pub.push_back(
        {{"who", p.who}, {"method", p.method}, {"accuracy", p.accuracy}, {"note", p.note}});
  j["published_challenge"] = pub;
  j["isa"] = isaName(isaLevel());
  return j;
}

void printHaart(const Study& study, const HaartRun& r, std::ostream& out) {
  out << "# HAART gesture recognition (" << study.trials.size() << " trials, "
      << study.participants.size() << " participants, loaded in ";
  char b[160];
  std::snprintf(b, sizeof b, "%.2f s)\n", r.loadSeconds);
  out << b;
  out << "\n## (a) model selection: leave-one-participant-out inside the " << r.trainTrials
      << " training trials (test participants " << r.testIds << " never read)\n";
  for (size_t i = 0; i < r.selection.candidates.size(); ++i) {
    const auto& c = r.selection.candidates[i];
    out << (int(i) == r.selection.bestIndex ? " * " : "   ") << pct(c.accuracy) << "  "
        << c.config.describe() << "\n";
  }
  out << "\n## results (accuracy)\n";
  std::snprintf(b, sizeof b, "%-52s %12s %10s %10s\n", "", "challenge", "LOPO", "pooled");
  out << b;
  auto row = [&](const std::string& name, const Runs& runs) {
    std::string cells[3] = {"-", "-", "-"};
    for (const auto& [k, e] : runs)
      cells[k == "challenge" ? 0 : k == "lopo" ? 1 : 2] = pct(e.accuracy);
    std::snprintf(b, sizeof b, "%-52.52s %12s %10s %10s\n", name.c_str(), cells[0].c_str(),
                  cells[1].c_str(), cells[2].c_str());
    out << b;
  };
  row("TouchAffect: " + r.best.describe(), r.ours);
  row("TouchAffect, paper pipeline as is (top-3 taxels x 8)", r.paperRuns);
  for (const auto& p : kPublished) {
    std::string name = std::string(p.who) + ", " + p.method;
    std::snprintf(b, sizeof b, "%-52.52s %12s %10s %10s%s\n", name.c_str(), pct(p.accuracy).c_str(),
                  "-", "-", *p.note ? (std::string("  (") + p.note + ")").c_str() : "");
    out << b;
  }
  out << "chance: " << pct(1.0 / double(r.classes)) << "\n";
  for (const auto& [k, e] : r.ours)
    printEvaluation(e, study, out);
  std::snprintf(b, sizeof b, "\ntotal %.1f s\n", r.totalSeconds);
  out << b;
}

void run(const HaartCommandOptions& a) {
  const std::string dir = a.dir.empty() ? defaultDir() : a.dir;
  checkOutputFile(a.jsonOut, "--json-out", io::studyFiles(dir));  // before the cross-validation
  const auto start = std::chrono::steady_clock::now();
  const auto since = [&start] { return secondsSince(start); };
  const Study study = io::openStudy(dir);
  HaartRun r;
  r.loadSeconds = since();
  const std::vector<int> labels = gestureLabels(study, dir);
  r.classes = study.gestures.size();
  r.trials = study.trials.size();

  const std::vector<int> testParticipants = testParticipantsOf(study, a, dir);
  std::vector<int> trainTrials;
  for (size_t i = 0; i < study.trials.size(); ++i)
    if (std::find(testParticipants.begin(), testParticipants.end(), study.trials[i].participant) ==
        testParticipants.end())
      trainTrials.push_back(int(i));
  r.trainTrials = trainTrials.size();

  FeatureCache cache(study);
  {
    Progress selProgress;
    ProgressBar bar(selProgress, "haart: model selection inside the training participants",
                    !a.quiet);
    r.selection = selectModel(study, labels, int(r.classes), trainTrials, selectionOptions(a),
                              cache, &selProgress);
  }
  r.best = r.selection.best();
  evaluatePipelines(study, labels, testParticipants, a, cache, r);
  r.totalSeconds = since();
  for (int p : testParticipants)
    r.testIds += (r.testIds.empty() ? "" : ",") + study.participants[size_t(p)];

  std::optional<HaartImportance> importance;
  if (a.importance) {
    Progress p;
    ProgressBar bar(p, "haart: feature importance", !a.quiet);
    importance = haartImportance(study, labels, int(r.classes), cache, r.best,
                                 {a.folds, r.best.trees, a.seed, a.threads}, &p);
  }
  if (a.json || !a.jsonOut.empty()) {
    nlohmann::json j = haartJson(study, r);
    if (importance) j["importance"] = haartImportanceJson(*importance);
    if (!a.jsonOut.empty()) io::writeFileAtomically(a.jsonOut, j.dump(2) + "\n");
    if (a.json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
  }
  printHaart(study, r, std::cout);
  if (importance) printHaartImportance(*importance, 20, std::cout);
}

CommandRegistration haartReg{
    {"haart", "HAART gesture recognition: the Touch Challenge '15 split, LOPO and pooled CV",
     [](CLI::App& sub) {
       auto o = std::make_shared<HaartCommandOptions>();
       sub.add_option("dir", o->dir,
                      "HAART folder or a study file imported from it (default: $TOUCHAFFECT_HAART "
                      "or ../shared/data/haart)");
       sub.add_option("--test-participants", o->testParticipants,
                      "Held-out participants, e.g. P1,P2,P9 (default: challenge_split=test)");
       sub.add_flag("--json", o->json, "Print one JSON object instead of tables");
       sub.add_option("--json-out", o->jsonOut, "Also write the JSON object to this file");
       sub.add_flag("--quick", o->quick, "A small candidate grid and 100 trees (for smoke tests)");
       sub.add_flag("--quiet", o->quiet, "No progress bar");
       sub.add_flag("--skip-lopo", o->skipLopo, "Skip (b) leave-one-participant-out");
       sub.add_flag("--skip-pooled", o->skipPooled, "Skip (c) pooled k-fold CV");
       sub.add_flag("--importance", o->importance,
                    "Also the feature importance of the chosen pipeline (docs/haart.md)");
       addFoldsOption(sub, o->folds);
       addSeedOption(sub, o->seed);
       addThreadsOption(sub, o->threads);
       sub.add_option("--sets", o->sets, "Candidate feature sets: paper grid paper+grid");
       sub.add_option("--windows", o->windows, "Candidate window lengths in s (0 = whole trial)")
           ->transform(numberIn(0, kMaxWindowSeconds, "s"));
       sub.add_option("--trees", o->trees, "Candidate tree counts")
           ->transform(integerIn(1, kMaxTrees));
       sub.add_option("--mtry", o->mtry, "Candidate mtry factors (x sqrt(p))")
           ->transform(numberIn(kMinMtryFactor, kMaxMtryFactor));
       sub.add_option("--learners", o->learners,
                      "Candidate learners beside the forests: " + learnerNameList() +
                          " (each over its tuning grid), rocket (the temporal model on the raw "
                          "frames; alone or with others, over C 0.01, 0.1), or an ensemble such as "
                          "forest+svm, forest+rocket");
       sub.add_flag("--no-forest-grid", o->noForestGrid,
                    "Try only the --learners candidates (--trees and --mtry still set the forest "
                    "of an ensemble)");
       sub.add_option("--rocket-features", o->rocket.featuresPerKernel,
                      "The temporal model's features per kernel (84 kernels)")
           ->transform(integerIn(1, kMaxRocketFeatures));
       sub.callback([o] { run(*o); });
     },
     60}};

}  // namespace
}  // namespace ta::app
