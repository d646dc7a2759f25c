#include "app/cli/common_options.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

#include "app/cli/study_source.hpp"
#include "core/error.hpp"

namespace ta::app {
namespace {

constexpr int kMaxThreads = 1024;
constexpr double kMaxStreamSpeed = 10000;
constexpr int kMaxTrialCount = 1000000000;

// The number as the user wrote it, for messages.
std::string asWritten(const std::string& text) {
  return "'" + text + "'";
}

std::string plain(double v) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

// Decimal digits with an optional sign; false for anything else (hex, octal prefixes are digits
// here: "010" is ten) or a value beyond int64_t / uint64_t.
template <typename T>
bool parseDecimal(std::string_view s, T& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return !s.empty() && ec == std::errc() && ptr == s.data() + s.size();
}

bool parseNumber(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (s.empty() || ptr != s.data() + s.size()) return false;
  if (ec == std::errc::result_out_of_range) {
    // Beyond a double (out of every range here) or below its smallest subnormal (0 in effect):
    // strtod tells which, with its usual rounding.
    out = std::strtod(std::string(s).c_str(), nullptr);
    return true;
  }
  return ec == std::errc();
}

}  // namespace

CLI::Validator integerIn(int64_t lo, int64_t hi) {
  const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        int64_t v = 0;
        if (!parseDecimal(text, v) || v < lo || v > hi)
          return "expected an integer in " + range + ", got " + asWritten(text);
        text = std::to_string(v);
        return {};
      },
      range);
}

CLI::Validator seedRange() {
  const std::string range = "0.." + std::to_string(std::numeric_limits<uint64_t>::max());
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        uint64_t v = 0;
        if (!parseDecimal(text, v))
          return "expected an integer in " + range + ", got " + asWritten(text);
        text = std::to_string(v);
        return {};
      },
      range);
}

CLI::Validator numberIn(double lo, double hi, const std::string& unit) {
  const std::string range = plain(lo) + ".." + plain(hi) + (unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        double v = 0;
        if (!parseNumber(text, v) || !std::isfinite(v) || v < lo || v > hi)
          return "expected a number in " + range + ", got " + asWritten(text);
        text = plain(v);
        return {};
      },
      range);
}

CLI::Option* addTreesOption(CLI::App& sub, int& trees) {
  return sub.add_option("--trees", trees, "Trees per forest")
      ->transform(integerIn(1, kMaxTrees))
      ->capture_default_str();
}

CLI::Option* addMtryOption(CLI::App& sub, int& mtry) {
  return sub.add_option("--mtry", mtry, "Features tried per split (0 = floor(sqrt p))")
      ->transform(integerIn(0, kMaxMtry))
      ->capture_default_str();
}

CLI::Option* addFoldsOption(CLI::App& sub, int& folds) {
  return sub.add_option("--folds", folds, "Cross-validation folds")
      ->transform(integerIn(2, kMaxFolds))
      ->capture_default_str();
}

CLI::Option* addSeedOption(CLI::App& sub, uint64_t& seed) {
  return sub.add_option("--seed", seed, "Seed of the folds and forests (same seed, same result)")
      ->transform(seedRange())
      ->capture_default_str();
}

CLI::Option* addThreadsOption(CLI::App& sub, int& threads) {
  return sub
      .add_option("--threads", threads,
                  "Threads (0 = all cores; more than the cores run as many as the cores)")
      ->transform(integerIn(0, kMaxThreads))
      ->capture_default_str();
}

CLI::Option* addLearnerOption(CLI::App& sub, std::string& learner, const std::string& name,
                              const std::string& what) {
  std::vector<std::string> names;
  for (LearnerKind kind : allLearners())
    names.push_back(learnerName(kind));
  return sub
      .add_option(name, learner,
                  what + ": " + learnerNameList() +
                      " (hyper-parameters of the others chosen by inner CV on each training fold)")
      ->check(CLI::IsMember(names))
      ->capture_default_str();
}

LearnerChoice learnerChoice(const std::string& learner) {
  LearnerChoice choice;
  if (const auto kind = parseLearner(learner)) choice.kind = *kind;
  return choice;
}

EmotionSubset subsetOption(const std::string& name, const std::string& spec,
                           const std::vector<Emotion>& emotions) {
  try {
    return parseEmotionSubset(spec, emotions);
  } catch (const InputError& e) {
    throw InputError(name, std::string(e.what()).substr(e.where().size() + 2));
  }
}

void addExplainOptions(CLI::App& sub, ExplainOptions& explain) {
  sub.add_flag("!--no-lopo", explain.lopo, "Skip the leave-one-participant-out cross-validation");
  sub.add_flag("!--no-importance", explain.importance, "Skip the feature importance forests");
  sub.add_option("--importance-trees", explain.importanceTrees,
                 "Trees of each feature-importance forest (one per fold and per participant)")
      ->transform(integerIn(1, kMaxTrees))
      ->capture_default_str();
}

void addStreamPlayOptions(CLI::App& sub, StreamPlayOptions& play) {
  sub.add_option("--speed", play.speed,
                 "Stream speed: 1 = real time, 10 = ten times faster, 0 = as fast as possible")
      ->transform(numberIn(0, kMaxStreamSpeed))
      ->capture_default_str();
  sub.add_option("--count", play.count, "Trials to stream (0 = all)")
      ->transform(integerIn(0, kMaxTrialCount));
  sub.add_flag("--no-truth{false}", play.truth,
               "Frames without the trials' true labels (as a real robot sends them)");
}

CLI::Option* addStudyArgument(CLI::App& sub, std::string& path) {
  return sub.add_option("study", path, "Study file or folder (default: the simulated study)");
}

void addSimulatedStudyOptions(CLI::App& sub, StudyChoice& choice, const std::string& seedName) {
  sub.add_option(seedName, choice.simSeed, "Seed of the simulated study (without a study file)")
      ->transform(seedRange())
      ->capture_default_str();
  sub.add_option("--participants", choice.participants,
                 "Participants of the simulated study (0 = the default)")
      ->transform(integerIn(0, kMaxParticipants));
}

ta::Study openChosenStudy(const StudyChoice& choice) {
  SimulatorOptions so;
  so.seed = choice.simSeed;
  if (choice.participants > 0) so.participants = choice.participants;
  return openStudyOrDefault(choice.path, so);
}

}  // namespace ta::app
