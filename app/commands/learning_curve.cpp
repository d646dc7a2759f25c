// `touchaffect learning-curve [STUDY]`: accuracy against the number of training participants and
// the fraction of each participant's trials (docs/planner.md#learning-curves), with intervals.
#include "core/planner/learning_curve.hpp"

#include <cstdio>
#include <iostream>

#include "app/cli/command.hpp"
#include "app/cli/common_options.hpp"
#include "app/cli/progress_bar.hpp"
#include "app/cli/study_source.hpp"
#include "io/report_json.hpp"

namespace ta::app {
namespace {

struct CurveArgs {
  std::string study;
  LearningCurveOptions curve;
  bool json = false, quiet = false;
};

nlohmann::ordered_json pointJson(const LearningCurvePoint& p) {
  return {{"training_participants", p.trainingParticipants},
          {"trial_fraction", p.trialFraction},
          {"training_samples", p.trainingSamples},
          {"accuracy",
           {{"estimate", io::number(p.accuracy.estimate)},
            {"lower", io::number(p.accuracy.lower)},
            {"upper", io::number(p.accuracy.upper)}}}};
}

std::string row(const LearningCurvePoint& p) {
  char line[160];
  std::snprintf(line, sizeof line, "%12d %9.2f %9.0f %9.1f%%  [%.1f, %.1f]\n",
                p.trainingParticipants, p.trialFraction, p.trainingSamples,
                100 * p.accuracy.estimate, 100 * p.accuracy.lower, 100 * p.accuracy.upper);
  return line;
}

void runCurve(const CurveArgs& a) {
  const Study study = openStudyOrDefault(a.study);
  Progress progress;
  LearningCurve c;
  {
    ProgressBar bar(progress, "learning curve", !a.quiet);
    c = learningCurve(study, a.curve, &progress);
  }
  if (a.json) {
    nlohmann::ordered_json by = nlohmann::ordered_json::array(),
                           trials = nlohmann::ordered_json::array();
    for (const LearningCurvePoint& p : c.byParticipants)
      by.push_back(pointJson(p));
    for (const LearningCurvePoint& p : c.byTrials)
      trials.push_back(pointJson(p));
    std::cout << io::toText({{"schema", "touchaffect.learning_curve"},
                             {"schema_version", 1},
                             {"study", study.name},
                             {"label", c.label},
                             {"participants", c.participants},
                             {"groups", a.curve.groups},
                             {"trees", a.curve.trees},
                             {"seed", a.curve.seed},
                             {"by_participants", std::move(by)},
                             {"by_trials", std::move(trials)}});
    return;
  }
  std::printf("%s: %s recognition, %d participants in %d test groups, %d trees\n",
              study.name.c_str(), c.label.c_str(), c.participants, a.curve.groups, a.curve.trees);
  const char* header = "participants  fraction   samples  accuracy  95% interval\n";
  std::printf("\nTraining participants (all their trials):\n%s", header);
  for (const LearningCurvePoint& p : c.byParticipants)
    std::printf("%s", row(p).c_str());
  std::printf("\nTrials per participant (a fraction of every other participant's):\n%s", header);
  for (const LearningCurvePoint& p : c.byTrials)
    std::printf("%s", row(p).c_str());
}

CommandRegistration learningCurveReg{
    {"learning-curve",
     "Accuracy against the number of training participants and of trials per participant",
     [](CLI::App& sub) {
       auto a = std::make_shared<CurveArgs>();
       LearningCurveOptions& c = a->curve;
       addStudyArgument(sub, a->study);
       sub.add_option("--steps", c.trainingParticipants,
                      "training participants per point (list; default 2, 4, 8, ..., all others)")
           ->delimiter(',')
           ->transform(integerIn(1, kMaxParticipants));
       sub.add_option("--trial-fractions", c.trialFractions,
                      "fractions of each participant's trials (list)")
           ->delimiter(',')
           ->transform(numberIn(0.01, 1))
           ->capture_default_str();
       sub.add_option("--groups", c.groups, "test groups of participants")
           ->transform(integerIn(2, kMaxParticipants))
           ->capture_default_str();
       addTreesOption(sub, c.trees);
       addSeedOption(sub, c.seed);
       addThreadsOption(sub, c.threads);
       sub.add_option("--bootstrap", c.resamples, "bootstrap resamples of each interval")
           ->transform(integerIn(1, 1000000))
           ->capture_default_str();
       sub.add_flag("--json", a->json, "JSON instead of the tables");
       sub.add_flag("-q,--quiet", a->quiet, "no progress on stderr");
       sub.callback([a] { runCurve(*a); });
     },
     61}};

}  // namespace
}  // namespace ta::app
