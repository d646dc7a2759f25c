// `touchaffect compare [STUDY]`: every learner under one protocol and the same folds
// (docs/learners.md): accuracy, macro-F1 and the six expected losses with intervals over
// participants, a paired test against the forest, and training and prediction times.
#include "core/evaluation/compare.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/progress_bar.hpp"
#include "app/cli/study_source.hpp"
#include "core/error.hpp"
#include "core/isa.hpp"
#include "io/atomic_file.hpp"
#include "io/open_study.hpp"
#include "io/report_json.hpp"

namespace ta::app {
namespace {

constexpr int kMaxBootstrap = 100000;

struct CompareArgs {
  std::string study;
  std::string label = "emotion";
  std::string mode = "pooled";
  std::string features = "paper";
  std::vector<std::string> learners;
  int trees = 500;
  int folds = 10;
  uint64_t seed = 1;
  int threads = 0;
  int bootstrap = 1000;
  bool json = false, quiet = false, noTune = false;
  std::string jsonOut;
};

struct Problem : CompareProblem {
  std::string source;
};

FeatureSet featureSetOf(const std::string& s) {
  if (s == "paper") return FeatureSet::Paper;
  if (s == "grid") return FeatureSet::Grid;
  if (s == "paper+grid") return FeatureSet::PaperAndGrid;
  throw InputError("--features", "expected paper, grid or paper+grid, got '" + s + "'");
}

// The labelled trials' features, labels and participants, and the grid losses for emotions.
Problem loadProblem(const CompareArgs& a) {
  const Study study = openStudyOrDefault(a.study);
  Problem p;
  p.source = a.study.empty() ? study.name : a.study;
  FeatureOptions fo;
  fo.set = featureSetOf(a.features);
  fo.threads = a.threads;
  static_cast<CompareProblem&>(p) =
      compareProblem(study, extractFeatures(study, fo), a.label == "emotion", p.source);
  return p;
}

std::string cell(const Interval& v, double scale) {
  if (!std::isfinite(v.estimate)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, scale > 1 ? "%.1f [%.1f, %.1f]" : "%.3f [%.3f, %.3f]",
                scale * v.estimate, scale * v.lower, scale * v.upper);
  return b;
}

nlohmann::ordered_json intervalJson(const Interval& v) {
  return {{"value", io::number(v.estimate)},
          {"low", io::number(v.lower)},
          {"high", io::number(v.upper)}};
}

nlohmann::ordered_json comparisonJson(const Comparison& c, const Problem& p, const CompareArgs& a,
                                      const CvOptions& cv) {
  nlohmann::ordered_json j;
  j["source"] = p.source;
  j["label"] = a.label;
  j["protocol"] = protocolName(cv);
  j["features"] = a.features;
  j["samples"] = p.labels.size();
  j["participants"] = c.participants;
  j["bootstrap"] = a.bootstrap;
  j["seed"] = a.seed;
  j["tuned"] = !a.noTune;
  j["loss_keys"] = c.lossKeys;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const LearnerComparison& l : c.learners) {
    nlohmann::ordered_json r;
    r["learner"] = learnerName(l.kind);
    r["description"] = l.description;
    r["accuracy"] = intervalJson(l.accuracy);
    r["macro_f1"] = intervalJson(l.macroF1);
    nlohmann::ordered_json losses = nlohmann::ordered_json::object();
    for (size_t k = 0; k < c.lossKeys.size(); ++k)
      losses[c.lossKeys[k]] = intervalJson(l.expectedLoss[k]);
    r["expected_loss"] = losses;
    r["vs_reference"] = {{"mean_accuracy_difference", l.meanDifference}, {"p_value", l.pValue}};
    r["cv_seconds"] = l.cv.seconds;
    r["train_seconds"] = l.trainSeconds;
    r["predict_seconds"] = l.predictSeconds;
    r["chosen_parameters"] = l.cv.chosenParameters;
    rows.push_back(r);
  }
  j["learners"] = rows;
  j["isa"] = isaName(isaLevel());
  return j;
}

void printComparison(const Comparison& c, const Problem& p, const CompareArgs& a,
                     const CvOptions& cv) {
  std::printf(
      "%s: %s, %s, %zu samples, %d participants, %s features; intervals: 95%% "
      "bootstrap over participants (%d resamples)\n\n",
      p.source.c_str(), a.label.c_str(), protocolName(cv).c_str(), p.labels.size(), c.participants,
      a.features.c_str(), a.bootstrap);
  std::printf("%-10s %-22s %-22s %-18s %8s %9s %9s %9s\n", "learner", "accuracy %", "macro-F1 %",
              "vs forest (p)", "cv s", "train s", "predict s", "");
  for (const LearnerComparison& l : c.learners) {
    char vs[64] = "-";
    if (&l != &c.learners.front())
      std::snprintf(vs, sizeof vs, "%+.1f (p %.3f)", 100 * l.meanDifference, l.pValue);
    std::printf("%-10s %-22s %-22s %-18s %8.2f %9.3f %9.4f\n", learnerName(l.kind),
                cell(l.accuracy, 100).c_str(), cell(l.macroF1, 100).c_str(), vs, l.cv.seconds,
                l.trainSeconds, l.predictSeconds);
  }
  if (!c.lossKeys.empty()) {
    std::printf("\nexpected loss (mean over emotions; lower is better)\n%-10s", "learner");
    for (const std::string& k : c.lossKeys)
      std::printf(" %-21s", k.c_str());
    std::printf("\n");
    for (const LearnerComparison& l : c.learners) {
      std::printf("%-10s", learnerName(l.kind));
      for (const Interval& v : l.expectedLoss)
        std::printf(" %-21s", cell(v, 1).c_str());
      std::printf("\n");
    }
  }
  std::printf(
      "\nvs forest: mean over participants of the accuracy difference, paired sign-flip "
      "test; hyper-parameters %s:\n",
      a.noTune ? "the libraries' defaults" : "chosen by inner CV on each training fold");
  for (const LearnerComparison& l : c.learners)
    if (!l.cv.chosenParameters.empty())
      std::printf("  %-9s e.g. %s (fold 1)\n", learnerName(l.kind),
                  l.cv.chosenParameters.front().c_str());
}

void run(const CompareArgs& a) {
  if (a.label != "emotion" && a.label != "gesture")
    throw InputError("--label", "expected emotion or gesture, got '" + a.label + "'");
  checkOutputFile(a.jsonOut, "--json-out", io::studyFiles(a.study));
  CompareOptions o;
  if (a.mode == "pooled")
    o.cv.mode = CvMode::Pooled;
  else if (a.mode == "lopo")
    o.cv.mode = CvMode::LeaveOneParticipantOut;
  else if (a.mode == "individual")
    o.cv.mode = CvMode::Individual;
  else
    throw InputError("--mode", "expected pooled, individual or lopo, got '" + a.mode + "'");
  featureSetOf(a.features);
  const Problem p = loadProblem(a);
  o.cv.folds = a.folds;
  o.cv.seed = a.seed;
  o.cv.forest.trees = a.trees;
  o.cv.forest.seed = a.seed;
  o.cv.forest.threads = a.threads;
  o.seed = a.seed;
  o.bootstrap = a.bootstrap;
  o.cv.learner.tune = !a.noTune;
  o.losses = p.losses;
  for (const std::string& name : a.learners)
    o.learners.push_back(*parseLearner(name));
  if (o.learners.empty()) o.learners = allLearners();
  if (const std::string why = protocolUnavailable(p.participants, o.cv); !why.empty())
    throw InputError(p.source, why);
  Progress progress;
  Comparison c;
  {
    ProgressBar bar(progress, "compare " + std::to_string(o.learners.size()) + " learners",
                    !a.quiet && !a.json);
    c = compareLearners(p.x, p.labels, p.classes, p.participants, o, &progress);
  }
  const nlohmann::ordered_json j = comparisonJson(c, p, a, o.cv);
  if (!a.jsonOut.empty()) io::writeFileAtomically(a.jsonOut, j.dump(2) + "\n");
  if (a.json)
    std::cout << j.dump(2) << "\n";
  else
    printComparison(c, p, a, o.cv);
}

CommandRegistration compareReg{
    {"compare",
     "Learners side by side on the same folds: accuracy, macro-F1, expected losses, paired test",
     [](CLI::App& sub) {
       auto a = std::make_shared<CompareArgs>();
       addStudyArgument(sub, a->study);
       sub.add_option("--label", a->label, "emotion or gesture")->capture_default_str();
       sub.add_option("--mode", a->mode, "pooled, individual or lopo")->capture_default_str();
       sub.add_option("--features", a->features, "paper, grid or paper+grid")
           ->capture_default_str();
       std::vector<std::string> names;
       for (LearnerKind kind : allLearners())
         names.push_back(learnerName(kind));
       sub.add_option(
              "--learners", a->learners,
              "Learners to compare, the first the reference (default: " + learnerNameList() + ")")
           ->check(CLI::IsMember(names));
       addTreesOption(sub, a->trees);
       addFoldsOption(sub, a->folds);
       addSeedOption(sub, a->seed);
       addThreadsOption(sub, a->threads);
       sub.add_option("--bootstrap", a->bootstrap, "Bootstrap resamples of the participants")
           ->transform(integerIn(1, kMaxBootstrap))
           ->capture_default_str();
       sub.add_flag("--no-tune", a->noTune,
                    "Every learner with its library's default hyper-parameters, untuned");
       sub.add_flag("--json", a->json, "Print one JSON object instead of the tables");
       sub.add_option("--json-out", a->jsonOut, "Also write the JSON object to this file");
       sub.add_flag("-q,--quiet", a->quiet, "No progress bar");
       sub.callback([a] { run(*a); });
     },
     52}};

}  // namespace
}  // namespace ta::app
