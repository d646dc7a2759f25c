#pragma once
// Command-line options shared by several commands, declared once with one help text and one
// range, and the range validators every numeric option uses. A value outside its range (or not a
// finite number: nan, inf) is a usage error naming the option and the range, found at parse time.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "app/live/stream_player.hpp"
#include "core/evaluation/decision.hpp"
#include "core/evaluation/explain.hpp"
#include "core/learners/learner.hpp"
#include "core/simulator/simulator.hpp"
#include "core/study.hpp"

namespace ta::app {

// A decimal integer in [lo, hi]. The value is passed on in its plain decimal form, so CLI11 never
// reads "010" as octal or saturates a value it cannot hold.
CLI::Validator integerIn(int64_t lo, int64_t hi);
// A 64-bit seed: a decimal integer in 0..18446744073709551615.
CLI::Validator seedRange();
// A finite decimal number in [lo, hi] (nan and inf are refused). `unit` (e.g. "s") ends the range
// in messages.
CLI::Validator numberIn(double lo, double hi, const std::string& unit = "");

// The limits of the shared options (the core checks its own parameters against the same).
inline constexpr int kMaxTrees = 100000;
inline constexpr int kMaxMtry = 100000;
inline constexpr int kMaxFolds = 1000;
inline constexpr int kMaxParticipants = 10000;

CLI::Option* addTreesOption(CLI::App& sub, int& trees);
CLI::Option* addMtryOption(CLI::App& sub, int& mtry);
CLI::Option* addFoldsOption(CLI::App& sub, int& folds);
CLI::Option* addSeedOption(CLI::App& sub, uint64_t& seed);
CLI::Option* addThreadsOption(CLI::App& sub, int& threads);
// --learner forest|xgboost|svm|logistic|knn (docs/learners.md); another name is a usage error.
// `name` and `what` let another option name a learner (report's --versus-learner).
CLI::Option* addLearnerOption(CLI::App& sub, std::string& learner,
                              const std::string& name = "--learner",
                              const std::string& what = "Learner");
// The choice a valid --learner names (hyper-parameters tuned inside each training fold).
LearnerChoice learnerChoice(const std::string& learner);
// An emotion subset given to option `name` (--subset's spellings: a preset or a list of codes),
// a bad one an InputError named for that option (report's and screenshot's --versus-subset).
EmotionSubset subsetOption(const std::string& name, const std::string& spec,
                           const std::vector<Emotion>& emotions);
// --no-lopo, --no-importance, --importance-trees: the explanation parts of the analysis.
void addExplainOptions(CLI::App& sub, ExplainOptions& explain);

// The virtual robot's pace: --speed and --count (`stream`, `simulate --stream`).
void addStreamPlayOptions(CLI::App& sub, StreamPlayOptions& play);

// Where a command's study comes from: the `study` positional (a file; none = the simulated
// study), and, for that simulated study, --sim-seed and --participants.
struct StudyChoice {
  std::string path;
  uint64_t simSeed = 1;
  int participants = 0;  // 0 = the simulator's default
};
CLI::Option* addStudyArgument(CLI::App& sub, std::string& path);
// --participants, and the simulator seed under `seedName` (`stream` calls it --seed).
void addSimulatedStudyOptions(CLI::App& sub, StudyChoice& choice,
                              const std::string& seedName = "--sim-seed");
// The study file, or the simulated study of choice.simSeed / choice.participants.
ta::Study openChosenStudy(const StudyChoice& choice);

}  // namespace ta::app
