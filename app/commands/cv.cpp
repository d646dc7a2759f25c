// `touchaffect cv [STUDY] --label emotion|gesture --mode pooled|individual|lopo`: cross-validated
// accuracy of the Random Forest on the paper's features (docs/method.md#cross-validation), with a
// progress bar on stderr. Hidden: `--features-csv FILE [--fold-col COL]` runs on a feature table
// (the one `touchaffect features` writes, or make_synth.py's) with its stored folds, for
// bench/compare_peers.sh.
#include "core/evaluation/cv.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/progress_bar.hpp"
#include "app/cli/study_source.hpp"
#include "core/error.hpp"
#include "core/evaluation/permutation.hpp"
#include "core/features/features.hpp"
#include "core/isa.hpp"
#include "core/progress.hpp"
#include "io/features_csv.hpp"
#include "io/report_json.hpp"

namespace ta::app {
namespace {

constexpr int kMaxTreeDepth = 10000;
constexpr int kMaxMinNodeSize = 1000000;

struct CvArgs {
  std::string study;
  std::string label = "emotion";
  std::string mode = "pooled";
  int trees = 500;
  int mtry = 0;
  int folds = 10;
  uint64_t seed = 1;
  int threads = 0;
  int maxDepth = 0;
  int minNodeSize = 1;
  std::string testParticipants;
  bool json = false;
  bool quiet = false;
  std::string featuresCsv;
  std::string foldCol;
  int permutations = 0;
  std::string learner = "forest";
  bool noTune = false;
};

struct CvProblem {
  FeatureMatrix x;
  std::vector<int> labels, participants, folds;  // folds empty = stratify
  std::vector<std::string> classes, participantIds;
  double featureSeconds = 0;
  std::string source;
};

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// Keeps the rows with a label (trials without one cannot be scored).
CvProblem selectLabelled(CvProblem all) {
  CvProblem p = std::move(all);
  std::vector<int> keep;
  for (size_t i = 0; i < p.labels.size(); ++i)
    if (p.labels[i] >= 0) keep.push_back(int(i));
  if (keep.size() == p.labels.size()) return p;
  CvProblem out;
  out.x.resize(int64_t(keep.size()), p.x.cols());
  for (size_t i = 0; i < keep.size(); ++i) {
    out.x.row(int64_t(i)) = p.x.row(keep[i]);
    out.labels.push_back(p.labels[size_t(keep[i])]);
    out.participants.push_back(p.participants[size_t(keep[i])]);
    if (!p.folds.empty()) out.folds.push_back(p.folds[size_t(keep[i])]);
  }
  out.classes = p.classes;
  out.participantIds = p.participantIds;
  out.featureSeconds = p.featureSeconds;
  out.source = p.source;
  return out;
}

CvProblem fromFeatureCsv(const CvArgs& a) {
  const io::FeatureTable t = io::readFeaturesCsv(a.featuresCsv);
  CvProblem p;
  p.source = a.featuresCsv;
  p.x = t.x;
  p.labels = a.label == "emotion" ? t.emotion : t.gesture;
  p.participants = t.participant;
  int classes = 0, people = 0;
  for (int l : p.labels)
    classes = std::max(classes, l + 1);
  for (int q : p.participants)
    people = std::max(people, q + 1);
  for (int k = 0; k < classes; ++k)
    p.classes.push_back(std::to_string(k));
  for (int k = 0; k < people; ++k)
    p.participantIds.push_back(std::to_string(k));
  if (a.mode != "lopo") {
    // As the peers: fold / fold_<label> (pooled), pfold / pfold_<label> (individual).
    std::string col = a.foldCol;
    if (col.empty()) {
      col = a.mode == "individual" ? "pfold" : "fold";
      if (a.label != "emotion") col += "_" + a.label;
    }
    p.folds = io::foldColumn(t, col, a.featuresCsv);
  }
  return p;
}

CvProblem fromStudy(const CvArgs& a) {
  const Study study = openStudyOrDefault(a.study);
  CvProblem p;
  p.source = a.study.empty() ? study.name : a.study;
  FeatureOptions fo;
  fo.threads = a.threads;
  const auto t0 = std::chrono::steady_clock::now();
  p.x = extractFeatures(study, fo);
  p.featureSeconds = secondsSince(t0);
  for (const Trial& t : study.trials) {
    p.labels.push_back(a.label == "emotion" ? t.emotion : t.gesture);
    p.participants.push_back(t.participant);
  }
  if (a.label == "emotion") {
    if (study.emotions.empty()) throw InputError(p.source, "the study has no emotion labels");
    for (const Emotion& e : study.emotions)
      p.classes.push_back(e.name);
  } else {
    for (const std::string& g : study.gestures)
      p.classes.push_back(g);
  }
  p.participantIds = study.participants;
  return p;
}

void run(const CvArgs& a) {
  if (a.label != "emotion" && a.label != "gesture")
    throw InputError("--label", "expected emotion or gesture, got '" + a.label + "'");
  CvOptions o;
  if (!a.testParticipants.empty())
    o.mode = CvMode::HeldOutParticipants;
  else if (a.mode == "pooled")
    o.mode = CvMode::Pooled;
  else if (a.mode == "individual")
    o.mode = CvMode::Individual;
  else if (a.mode == "lopo")
    o.mode = CvMode::LeaveOneParticipantOut;
  else
    throw InputError("--mode", "expected pooled, individual or lopo, got '" + a.mode + "'");
  if (a.trees < 1) throw InputError("--trees", "expected at least 1 tree");
  if (a.folds < 2) throw InputError("--folds", "expected at least 2 folds");

  CvProblem p = selectLabelled(a.featuresCsv.empty() ? fromStudy(a) : fromFeatureCsv(a));
  if (p.labels.empty()) throw InputError(p.source, "no trials with a " + a.label + " label");
  if (!a.testParticipants.empty()) {
    for (const std::string& id : splitList(a.testParticipants)) {
      auto it = std::find(p.participantIds.begin(), p.participantIds.end(), id);
      if (it == p.participantIds.end())
        throw InputError("--test-participants", "unknown participant '" + id + "'");
      o.testParticipants.push_back(int(it - p.participantIds.begin()));
    }
  }
  o.folds = a.folds;
  o.seed = a.seed;
  o.foldOverride = p.folds;
  o.forest.trees = a.trees;
  o.forest.mtry = a.mtry;
  o.forest.seed = a.seed;
  o.forest.threads = a.threads;
  o.forest.maxDepth = a.maxDepth;
  o.forest.minNodeSize = a.minNodeSize;
  o.learner = learnerChoice(a.learner);
  o.learner.tune = !a.noTune;
  if (const std::string why = protocolUnavailable(p.participants, o, p.participantIds);
      !why.empty())
    throw InputError(p.source, why);

  Progress progress;
  CvResult r;
  {
    ProgressBar bar(progress, "cv " + a.label + " " + a.mode, !a.quiet);
    r = crossValidate(p.x, p.labels, p.classes, p.participants, o, &progress);
  }
  PermutationTest permuted;
  if (a.permutations > 0) {
    Progress permutationProgress;
    permutationProgress.addTotal(int64_t(a.permutations) * o.folds * a.trees);
    ProgressBar bar(permutationProgress, "permutations", !a.quiet);
    permuted = permutationTest(p.x, r, o, a.permutations, a.seed, &permutationProgress);
  }
  const int c = int(p.classes.size());
  if (a.json) {
    nlohmann::json j;
    j["source"] = p.source;
    j["label"] = a.label;
    j["mode"] = o.mode == CvMode::HeldOutParticipants ? "held-out" : a.mode;
    j["samples"] = p.labels.size();
    j["features"] = p.x.cols();
    j["trees"] = a.trees;
    j["mtry"] = a.mtry;
    j["folds"] = a.folds;
    j["seed"] = a.seed;
    if (!o.learner.isForest()) {
      j["learner"] = a.learner;
      j["chosen_parameters"] = r.chosenParameters;
    }
    j["accuracy"] = io::number(r.accuracy);
    j["pooled_accuracy"] = io::number(r.pooledAccuracy);
    j["labels"] = p.classes;
    j["confusion"] = io::matrixJson(r.confusion);
    j["row_normalised"] = io::matrixJson(r.rowNormalised);
    if (o.mode == CvMode::Individual) j["individual_confusion"] = io::matrixJson(r.rowNormalised);
    j["precision"] = r.precision;
    j["recall"] = r.recall;
    j["f1"] = r.f1;
    if (o.mode != CvMode::Pooled) {
      nlohmann::json per = nlohmann::json::object();
      for (size_t q = 0; q < r.participantAccuracy.size(); ++q)
        if (std::isfinite(r.participantAccuracy[q]))
          per[q < p.participantIds.size() ? p.participantIds[q] : std::to_string(q)] =
              r.participantAccuracy[q];
      j["participant_accuracy"] = per;
    }
    j["isa"] = isaName(isaLevel());
    j["timing"] = {{"features_s", p.featureSeconds}, {"cv_s", r.seconds}};
    if (permuted.ran())
      j["permutation_test"] = {{"permutations", permuted.null.size()},
                               {"p_value", permuted.pValue},
                               {"null_mean", permuted.nullMean},
                               {"null", permuted.null},
                               {"seconds", permuted.seconds},
                               {"seconds_per_permutation", permuted.seconds / a.permutations}};
    std::cout << j.dump() << "\n";
    return;
  }
  const char* modeName = o.mode == CvMode::HeldOutParticipants ? "held-out" : a.mode.c_str();
  std::printf("%s: %s, %s, %zu samples, %d features, %s\n", p.source.c_str(), a.label.c_str(),
              modeName, p.labels.size(), int(p.x.cols()),
              o.learner.isForest() ? (std::to_string(a.trees) + " trees").c_str()
                                   : o.learner.describe(o.forest).c_str());
  std::printf("accuracy %.4f", r.accuracy);
  if (o.mode == CvMode::Individual)
    std::printf(" (mean over participants; pooled %.4f)", r.pooledAccuracy);
  std::printf("   chance %.4f\n\n", 1.0 / c);
  std::printf("%-14s %9s %9s %9s %7s\n", "class", "precision", "recall", "f1", "n");
  for (int k = 0; k < c; ++k)
    std::printf("%-14s %9.3f %9.3f %9.3f %7d\n", p.classes[size_t(k)].c_str(),
                r.precision[size_t(k)], r.recall[size_t(k)], r.f1[size_t(k)],
                int(r.confusion.row(k).sum()));
  const bool normalised = o.mode == CvMode::Individual;
  std::printf("\nconfusion (%s; rows true, columns decided)\n",
              normalised ? "average of row-normalised per-participant matrices" : "counts");
  std::printf("%-14s", "");
  for (int k = 0; k < c; ++k)
    std::printf(" %5.5s", p.classes[size_t(k)].c_str());
  std::printf("\n");
  for (int rr = 0; rr < c; ++rr) {
    std::printf("%-14s", p.classes[size_t(rr)].c_str());
    for (int k = 0; k < c; ++k) {
      if (normalised)
        std::printf(" %5.2f", r.rowNormalised(rr, k));
      else
        std::printf(" %5d", int(r.confusion(rr, k)));
    }
    std::printf("\n");
  }
  std::printf("\ntime: features %.3f s, cross-validation %.3f s\n", p.featureSeconds, r.seconds);
  if (permuted.ran())
    std::printf(
        "permutation test (%d permutations, labels within participant): p = %.4g, null "
        "mean %.4f, %.2f s (%.3f s each)\n",
        a.permutations, permuted.pValue, permuted.nullMean, permuted.seconds,
        permuted.seconds / a.permutations);
}

CommandRegistration cvReg{
    {"cv", "Cross-validated Random Forest accuracy (pooled, individual, leave-one-participant-out)",
     [](CLI::App& sub) {
       auto a = std::make_shared<CvArgs>();
       addStudyArgument(sub, a->study);
       sub.add_option("--label", a->label, "emotion or gesture")->capture_default_str();
       sub.add_option("--mode", a->mode, "pooled, individual or lopo")->capture_default_str();
       addTreesOption(sub, a->trees);
       addMtryOption(sub, a->mtry);
       addFoldsOption(sub, a->folds);
       addSeedOption(sub, a->seed);
       addThreadsOption(sub, a->threads);
       addLearnerOption(sub, a->learner);
       sub.add_flag("--no-tune", a->noTune,
                    "The learner's default hyper-parameters (scikit-learn's defaults) untuned");
       sub.add_option("--max-depth", a->maxDepth, "Tree depth limit (0 = grow to purity)")
           ->transform(integerIn(0, kMaxTreeDepth));
       sub.add_option("--min-node-size", a->minNodeSize, "Nodes this small become leaves")
           ->transform(integerIn(1, kMaxMinNodeSize));
       sub.add_option("--test-participants", a->testParticipants,
                      "Train on the others, test once on these (comma-separated ids)");
       sub.add_option("--permutations", a->permutations,
                      "Permutation test against chance: the CV rerun this many times on the same "
                      "folds with labels permuted within participant (0 = none)")
           ->transform(integerIn(0, 1000000));
       sub.add_flag("--json", a->json, "Print one JSON object instead of the tables");
       sub.add_flag("-q,--quiet", a->quiet, "No progress bar");
       // For bench/compare_peers.sh: a feature table with stored folds instead of a study.
       sub.add_option("--features-csv", a->featuresCsv, "Feature table CSV")->group("");
       sub.add_option("--fold-col", a->foldCol, "Fold column of the feature table")->group("");
       sub.callback([a] { run(*a); });
     },
     50}};

}  // namespace
}  // namespace ta::app
