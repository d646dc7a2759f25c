// `touchaffect report [STUDY]`: the paper's whole analysis in the terminal (accuracies, the
// confusion on the affect grid, the six expected-loss tables with baselines, near misses, gesture
// confusions, the fusion curve), or as JSON (--json) or one CSV per table (--csv DIR).
// `--json --compare EXPECTED.json` also checks the numbers against an earlier report (docs/ci.md).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <iostream>
#include <thread>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/output_check.hpp"
#include "app/cli/report_ablation.hpp"
#include "app/cli/report_text.hpp"
#include "app/cli/study_source.hpp"
#include "core/error.hpp"
#include "core/evaluation/analysis.hpp"
#include "core/progress.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_reader.hpp"
#include "io/loss_matrix_csv.hpp"
#include "io/open_study.hpp"
#include "io/report_ablation.hpp"
#include "io/report_compare.hpp"
#include "io/report_csv.hpp"
#include "io/report_html.hpp"
#include "io/report_json.hpp"

namespace ta::app {
namespace {

struct ReportOptions {
  std::string study;
  int trees = 500;
  int mtry = 0;
  int folds = 10;
  uint64_t seed = 1;
  int threads = 0;
  bool json = false;
  std::string csvDir;
  std::string subset = "all";
  std::string decision = "argmax";
  std::string decisionLoss = "LE";
  std::vector<std::string> lossMatrices;
  std::string priorScaling = "shift";
  bool noIndividual = false;
  bool quiet = false;
  SignificanceOptions significance;         // --bootstrap, --permutations, --seeds
  std::string versusSubset, versusLearner;  // paired comparisons against a second run
  std::string learner = "forest";
  ExplainOptions explain;
  std::string html;     // a self-contained HTML page of the whole report
  std::string compare;  // an earlier `report --json` to compare with
  double tolerance = 0;
  std::vector<std::string> ablation;  // feature groups to retrain without
  std::string ablationTarget = "affect";
};

// The expected report, read before the analysis so that a bad file fails at once.
nlohmann::ordered_json readExpectedReport(const std::string& path) {
  const std::string text = io::readFile(path, io::kMaxInputBytes, "report JSON");
  try {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
    if (!j.is_object() || j.value("schema", "") != "touchaffect.report")
      throw InputError(path, "a `touchaffect report --json` result (schema touchaffect.report)");
    return j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("valid JSON (") + e.what() + ")");
  }
}

// The changes on stderr, at most a few per figure; throws (exit 1) when any number changed.
void reportChanges(const io::ReportComparison& c, const ReportOptions& o) {
  if (c.changes.empty()) {
    std::fprintf(stderr, "report: %lld numbers match %s within %g\n", (long long)c.numbersCompared,
                 o.compare.c_str(), o.tolerance);
    return;
  }
  std::string figures;
  for (const std::string& f : c.changedFigures) {
    figures += (figures.empty() ? "" : ", ") + f;
    int shown = 0;
    for (const io::ReportChange& ch : c.changes)
      if (io::figureOf(ch.path) == f && shown++ < 5)
        std::fprintf(stderr, "changed: %s: %s -> %s\n", ch.path.c_str(), ch.expected.c_str(),
                     ch.actual.c_str());
  }
  char tolerance[32];
  std::snprintf(tolerance, sizeof tolerance, "%g", o.tolerance);
  throw std::runtime_error(std::to_string(c.changes.size()) + " of " +
                           std::to_string(c.numbersCompared) + " numbers changed beyond " +
                           tolerance + " in " + std::to_string(c.changedFigures.size()) +
                           " figures: " + figures);
}

// Progress on stderr: a redrawn line on a terminal, a line per 10% otherwise (logs stay short).
void watch(const Progress& progress, std::future<Analysis>& done, bool quiet) {
  const bool tty = isatty(fileno(stderr));
  int lastDecile = -1;
  const auto start = std::chrono::steady_clock::now();
  while (done.wait_for(std::chrono::milliseconds(200)) != std::future_status::ready) {
    if (quiet) continue;
    const double f = progress.fraction();
    const double s = secondsSince(start);
    if (tty) {
      const int width = 30, n = int(f * width);
      std::fprintf(stderr, "\rtraining [%s%s] %5.1f%%  %lld/%lld trees  %.0f s",
                   std::string(size_t(n), '#').c_str(), std::string(size_t(width - n), ' ').c_str(),
                   100 * f, (long long)progress.done.load(), (long long)progress.total.load(), s);
    } else if (int(f * 10) > lastDecile) {
      lastDecile = int(f * 10);
      std::fprintf(stderr, "training: %d%% (%.0f s)\n", lastDecile * 10, s);
    }
  }
  if (tty && !quiet) std::fprintf(stderr, "\r%70s\r", "");
}

// The intervals, permutation tests and seeds of docs/report.md#intervals-and-tests.
void addSignificanceOptions(CLI::App& sub, SignificanceOptions& s) {
  sub.add_option("--bootstrap", s.bootstrap.resamples,
                 "bootstrap resamples over participants for the 95% intervals (0 = none)")
      ->transform(integerIn(0, 1000000))
      ->capture_default_str();
  sub.add_option("--permutations", s.permutations,
                 "permutation tests against chance: the whole CV rerun this many times per "
                 "recogniser, labels permuted within participant (0 = none)")
      ->transform(integerIn(0, 1000000))
      ->capture_default_str();
  sub.add_option("--seeds", s.seeds,
                 "forest seeds: the analysis rerun with seeds S..S+K-1, mean and spread")
      ->transform(integerIn(1, 1000))
      ->capture_default_str();
}

// The HTML page's context: the study's provenance and the command that reproduces the report.
io::HtmlReportContext htmlContext(const Study& study, const ReportOptions& o) {
  io::HtmlReportContext c;
  c.studyDescription = study.description;
  const StudySummary s = summarize(study);
  char durations[96];
  std::snprintf(durations, sizeof durations, "%.2f s mean (sd %.2f, %.2f to %.2f)", s.meanDuration,
                s.sdDuration, s.minDuration, s.maxDuration);
  c.studyFacts = {{"pressure channels", std::to_string(s.channels)},
                  {"accelerometer", s.accelerometer ? "yes" : "no"},
                  {"trial duration", durations},
                  {"survey ratings", std::to_string(s.surveyRatings) + " of " +
                                         std::to_string(s.surveyCells) + " cells"}};
  c.commandLine = "touchaffect report" + (o.study.empty() ? "" : " " + o.study) + " --trees " +
                  std::to_string(o.trees) + " --mtry " + std::to_string(o.mtry) + " --folds " +
                  std::to_string(o.folds) + " --seed " + std::to_string(o.seed) + " --subset " +
                  o.subset + " --decision " + o.decision + " --prior-scaling " + o.priorScaling +
                  (o.noIndividual ? " --no-individual" : "");
  c.version = TOUCHAFFECT_VERSION;
  return c;
}

// Retrains without each --ablation group, in order, with progress on stderr.
std::vector<AblationResult> runAblations(const Analysis& analysis, const ReportOptions& o) {
  std::vector<AblationResult> out;
  if (o.ablation.empty()) return out;
  const AblationTarget target =
      o.ablationTarget == "gestures" ? AblationTarget::Gestures : AblationTarget::Affect;
  const std::vector<FeatureGroupMask> masks =
      ablationMasks(analysis.explanation.features, o.ablation);
  for (size_t k = 0; k < masks.size(); ++k) {
    if (!o.quiet)
      std::fprintf(stderr, "ablation %zu/%zu: without %s\n", k + 1, masks.size(),
                   masks[k].title.c_str());
    out.push_back(
        ablate(analysis, masks[k], target, nullptr, analysis.options.significance.paired));
  }
  return out;
}

void runReport(const ReportOptions& o) {
  checkOutputDirectory(o.csvDir, "--csv");                    // before the analysis
  std::vector<std::string> inputs = io::studyFiles(o.study);  // none of them is written over
  const nlohmann::ordered_json expected =
      o.compare.empty() ? nlohmann::ordered_json() : readExpectedReport(o.compare);
  const Study study = openStudyOrDefault(o.study);
  AnalysisOptions a;
  a.forest.trees = o.trees;
  a.forest.mtry = o.mtry;
  a.forest.seed = o.seed;
  a.forest.threads = o.threads;
  a.learner = learnerChoice(o.learner);
  a.features.threads = o.threads;
  a.folds = o.folds;
  a.seed = o.seed;
  a.individual = !o.noIndividual;
  a.significance = o.significance;
  a.significance.bootstrap.seed = o.seed;
  a.significance.paired.bootstrap = a.significance.bootstrap;
  a.explain = o.explain;
  a.subset = parseEmotionSubset(o.subset, study.emotions);
  if (!o.versusSubset.empty())
    a.significance.versusSubset = subsetOption("--versus-subset", o.versusSubset, study.emotions);
  if (!o.versusLearner.empty()) a.significance.versusLearner = learnerChoice(o.versusLearner);
  a.priorScaling = o.priorScaling == "raw" ? PriorScaling::Raw : PriorScaling::ShiftToZero;
  if (o.decision == "min-loss") a.decision = {DecisionRule::MinimumExpectedLoss, o.decisionLoss};
  if (!o.lossMatrices.empty() && !study.emotionsOnAffectGrid)
    throw InputError("--loss-matrix", "the study's emotions are not the 9-emotion affect grid");
  std::vector<std::string> takenKeys;  // the built-in losses', then the user losses' so far
  for (const Loss& builtIn : gridLosses(study.emotions))
    takenKeys.push_back(builtIn.key);
  const size_t builtIns = takenKeys.size();
  for (size_t k = 0; k < o.lossMatrices.size(); ++k) {
    // Each extra loss: PATH or KEY=PATH.
    std::string key = "custom" + (o.lossMatrices.size() > 1 ? std::to_string(k + 1) : "");
    std::string path = o.lossMatrices[k];
    if (const auto eq = path.find('='); eq != std::string::npos && eq > 0) {
      key = path.substr(0, eq);
      path = path.substr(eq + 1);
    }
    inputs.push_back(path);
    const auto clash = std::find_if(takenKeys.begin(), takenKeys.end(), [&](const std::string& t) {
      return io::equalsIgnoreCase(t, key);
    });
    if (clash != takenKeys.end())
      throw InputError("--loss-matrix " + o.lossMatrices[k],
                       "the key '" + key + "' is taken by " +
                           (clash - takenKeys.begin() < std::ptrdiff_t(builtIns)
                                ? "a built-in loss (" + *clash + ")"
                                : "another --loss-matrix") +
                           "; name the matrix KEY=PATH with a key of its own");
    takenKeys.push_back(key);
    a.extraLosses.push_back(
        io::readLossMatrixCsv(path, {int(study.emotions.size()), true, key}, study.emotions));
  }
  if (!o.compare.empty()) inputs.push_back(o.compare);
  checkOutputFile(o.html, "--html", inputs);  // before the analysis
  // --ablation names the study's feature groups: checked before the analysis too.
  if (!o.ablation.empty())
    ablationMasks(describeFeatures(featureNames(study, a.features)), o.ablation);
  Progress progress;
  std::future<Analysis> result =
      std::async(std::launch::async, [&] { return analyzeStudy(study, a, &progress); });
  watch(progress, result, o.quiet);
  const Analysis analysis = result.get();
  const std::vector<AblationResult> ablations = runAblations(analysis, o);
  if (!o.html.empty()) {
    io::writeFileAtomically(o.html,
                            io::reportHtml(io::analysisJson(analysis), htmlContext(study, o)));
    if (!o.json) std::cout << o.html << "\n";
  }
  if (o.json) {
    nlohmann::ordered_json j = io::analysisJson(analysis);
    if (!ablations.empty()) j["ablation"] = io::ablationJson(ablations, study.participants);
    std::cout << io::toText(j) << std::flush;
    if (!o.compare.empty()) reportChanges(io::compareReports(expected, j, o.tolerance), o);
  } else if (!o.csvDir.empty()) {
    std::vector<std::pair<std::string, std::string>> extra;
    if (!ablations.empty()) extra.emplace_back("ablation.csv", io::ablationCsv(ablations));
    for (const auto& table : io::reportCsvTables(analysis))
      checkNotAnInput((std::filesystem::path(o.csvDir) / table.first).string(), "--csv", inputs);
    for (const std::string& path : io::writeReportCsv(analysis, o.csvDir, extra))
      std::cout << path << "\n";
  } else if (o.html.empty()) {
    std::cout << renderAnalysis(analysis) << (ablations.empty() ? "" : renderAblation(ablations));
  }
}

CommandRegistration reportReg{
    {"report",
     "The paper's whole analysis: accuracies, affect-grid confusion, expected losses, "
     "near misses, gesture confusions, fusion",
     [](CLI::App& sub) {
       auto o = std::make_shared<ReportOptions>();
       addStudyArgument(sub, o->study);
       addTreesOption(sub, o->trees);
       addMtryOption(sub, o->mtry);
       addLearnerOption(sub, o->learner);
       addFoldsOption(sub, o->folds);
       addSeedOption(sub, o->seed);
       addThreadsOption(sub, o->threads);
       auto* json =
           sub.add_flag("--json", o->json, "JSON (schema: docs/report.md) instead of text");
       sub.add_option("--csv", o->csvDir, "write one CSV per table into this directory")
           ->excludes(json);
       sub.add_option("--html", o->html,
                      "write the whole report as one self-contained HTML page (inline SVG "
                      "figures, tables, options and seeds)")
           ->excludes("--csv");
       auto* cmp = sub.add_option("--compare", o->compare,
                                  "with --json: compare every number with this earlier report; "
                                  "exit 1 listing the changed figures")
                       ->needs(json);
       sub.add_option("--tolerance", o->tolerance,
                      "largest |change| of a number that --compare accepts")
           ->default_val(o->tolerance)
           ->transform(numberIn(0, 1e9))
           ->needs(cmp);
       sub.add_option("--subset", o->subset,
                      "emotions to analyse: all, positive-valence, negative-valence, high-arousal, "
                      "low-arousal, or codes like e1,e3,e9 (retrained on the subset)")
           ->capture_default_str();
       sub.add_option("--decision", o->decision, "decision rule for the 'chosen' decision")
           ->check(CLI::IsMember({"argmax", "min-loss"}))
           ->capture_default_str();
       sub.add_option("--decision-loss", o->decisionLoss, "loss minimised by --decision min-loss")
           ->capture_default_str();
       sub.add_option("--loss-matrix", o->lossMatrices,
                      "extra loss matrix CSV (9x9, rows true), as PATH or KEY=PATH; repeatable");
       sub.add_option("--prior-scaling", o->priorScaling,
                      "survey prior: shift (rating-1, very unlikely = 0) or raw")
           ->check(CLI::IsMember({"shift", "raw"}))
           ->capture_default_str();
       sub.add_flag("--no-individual", o->noIndividual,
                    "skip the per-participant cross-validation");
       addExplainOptions(sub, o->explain);
       sub.add_option("--ablation", o->ablation,
                      "retrain without a feature group and compare with the full model over "
                      "participants: pressure, accelerometer, a statistic (variance, ...), "
                      "group:NAME, statistic:NAME, groups or all; repeatable (docs/report.md)")
           ->delimiter(',');
       sub.add_option("--ablation-target", o->ablationTarget, "the recogniser --ablation retrains")
           ->check(CLI::IsMember({"affect", "gestures"}))
           ->capture_default_str();
       sub.add_flag("--quiet", o->quiet, "no progress on stderr");
       addSignificanceOptions(sub, o->significance);
       sub.add_option("--versus-subset", o->versusSubset,
                      "paired comparison over participants with this emotion subset retrained on "
                      "its own trials (e.g. positive-valence; same names as --subset)");
       addLearnerOption(sub, o->versusLearner, "--versus-learner",
                        "paired comparison over participants with this learner on the same folds");
       sub.callback([o] { runReport(*o); });
     },
     50}};

}  // namespace
}  // namespace ta::app
