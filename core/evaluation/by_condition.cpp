#include "core/evaluation/by_condition.hpp"

#include <cmath>
#include <map>
#include <set>

namespace ta {
namespace {

constexpr const char* kSplitColumn = "challenge_split";  // the HAART challenge's train/test split

struct Tally {
  int correct = 0, tested = 0;
  double accuracy() const { return tested ? double(correct) / tested : std::nan(""); }
};

// Correct and tested samples of `cv` per value of `column`.
std::map<std::string, Tally> tally(const Study& study, const std::vector<int>& sampleTrial,
                                   const CvResult* cv, const std::string& column) {
  std::map<std::string, Tally> out;
  if (!cv) return out;
  for (size_t k = 0; k < cv->decided.size() && k < sampleTrial.size(); ++k) {
    if (cv->decided[k] < 0) continue;
    const auto& c = study.trials[size_t(sampleTrial[k])].conditions;
    const auto it = c.find(column);
    Tally& t = out[it == c.end() ? kNoConditionValue : it->second];
    ++t.tested;
    t.correct += cv->decided[k] == cv->truth[k];
  }
  return out;
}

double accuracyOf(const std::map<std::string, Tally>& t, const std::string& value) {
  const auto it = t.find(value);
  return it == t.end() ? std::nan("") : it->second.accuracy();
}

}  // namespace

std::vector<ConditionBreakdown> breakDownByCondition(const Study& study,
                                                     const std::vector<int>& sampleTrial,
                                                     const CvResult* affectPooled,
                                                     const CvResult* affectIndividual,
                                                     const CvResult* gesturePooled) {
  std::set<std::string> columns;
  for (int trial : sampleTrial)
    for (const auto& kv : study.trials[size_t(trial)].conditions)
      if (kv.first != kSplitColumn) columns.insert(kv.first);
  std::vector<ConditionBreakdown> out;
  for (const std::string& column : columns) {
    std::map<std::string, int> samples;
    for (int trial : sampleTrial) {
      const auto& c = study.trials[size_t(trial)].conditions;
      const auto it = c.find(column);
      ++samples[it == c.end() ? kNoConditionValue : it->second];
    }
    const auto pooled = tally(study, sampleTrial, affectPooled, column);
    const auto individual = tally(study, sampleTrial, affectIndividual, column);
    const auto gestures = tally(study, sampleTrial, gesturePooled, column);
    ConditionBreakdown b;
    b.column = column;
    for (const auto& [value, n] : samples)
      b.values.push_back({value, n, accuracyOf(pooled, value), accuracyOf(individual, value),
                          accuracyOf(gestures, value)});
    out.push_back(std::move(b));
  }
  return out;
}

}  // namespace ta
