#include "core/evaluation/ablation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "core/error.hpp"
#include "core/evaluation/decision.hpp"
#include "core/progress.hpp"

namespace ta {
namespace {

const std::optional<CvResult>& resultOf(const Analysis& a, AblationTarget target) {
  return target == AblationTarget::Affect ? a.affectPooled : a.gesturePooled;
}

FeatureGroupMask maskOf(const std::vector<FeatureInfo>& features, const std::string& key,
                        const std::string& title,
                        bool (*match)(const FeatureInfo&, const std::string&),
                        const std::string& value) {
  FeatureGroupMask m{key, title, std::vector<bool>(features.size(), false), 0};
  for (size_t f = 0; f < features.size(); ++f)
    if (match(features[f], value)) m.drop[f] = true, ++m.dropped;
  return m;
}

bool inGroup(const FeatureInfo& f, const std::string& g) {
  return f.group == g;
}
bool ofStatistic(const FeatureInfo& f, const std::string& s) {
  return f.statistic == s;
}

// The columns that are kept, in order.
FeatureMatrix keptColumns(const FeatureMatrix& x, const std::vector<bool>& drop) {
  std::vector<Eigen::Index> keep;
  for (size_t f = 0; f < drop.size(); ++f)
    if (!drop[f]) keep.push_back(Eigen::Index(f));
  FeatureMatrix out(x.rows(), Eigen::Index(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k)
    out.col(Eigen::Index(k)) = x.col(keep[k]);
  return out;
}

// Accuracy of every participant on their tested samples (NaN for one with none).
std::vector<double> perParticipant(const CvResult& cv, size_t participants) {
  std::vector<double> right(participants, 0), tested(participants, 0);
  for (size_t k = 0; k < cv.truth.size(); ++k) {
    const int p = cv.participant[k];
    if (p < 0 || size_t(p) >= participants || cv.decided[k] < 0) continue;
    tested[size_t(p)] += 1;
    right[size_t(p)] += cv.decided[k] == cv.truth[k];
  }
  std::vector<double> out(participants, std::nan(""));
  for (size_t p = 0; p < participants; ++p)
    if (tested[p] > 0) out[p] = right[p] / tested[p];
  return out;
}

int distinctFolds(const std::vector<int>& fold) {
  std::set<int> folds;
  for (int f : fold)
    if (f >= 0) folds.insert(f);
  return int(folds.size());
}

}  // namespace

std::vector<FeatureGroupMask> ablationGroups(const std::vector<FeatureInfo>& features) {
  std::vector<FeatureGroupMask> out;
  std::vector<std::string> groups, statistics;
  for (const FeatureInfo& f : features) {
    if (std::find(groups.begin(), groups.end(), f.group) == groups.end()) groups.push_back(f.group);
    if (std::find(statistics.begin(), statistics.end(), f.statistic) == statistics.end())
      statistics.push_back(f.statistic);
  }
  for (const std::string& g : groups)
    out.push_back(maskOf(features, "group:" + g, g, inGroup, g));
  for (const std::string& s : statistics) {
    FeatureGroupMask m = maskOf(features, "statistic:" + s, "every *." + s, ofStatistic, s);
    if (m.dropped > 1) out.push_back(std::move(m));
  }
  return out;
}

FeatureGroupMask ablationGroup(const std::vector<FeatureInfo>& features, const std::string& key) {
  std::string known;
  for (FeatureGroupMask& m : ablationGroups(features)) {
    if (m.key == key) return std::move(m);
    known += (known.empty() ? "" : ", ") + m.key;
  }
  throw InputError("--ablation", "no feature group '" + key + "'; expected one of: " + known);
}

std::string ablationUnavailable(const Analysis& a, const std::vector<bool>& drop,
                                AblationTarget target) {
  const std::optional<CvResult>& cv = resultOf(a, target);
  if (!cv)
    return target == AblationTarget::Affect ? "the analysis has no affect recogniser"
                                            : "the analysis has no gesture recogniser";
  if (!a.trialFeatures || a.sampleTrial.size() != cv->truth.size())
    return "the analysis has no features of its samples";
  if (drop.size() != size_t(a.trialFeatures->cols()))
    return "the mask has " + std::to_string(drop.size()) + " columns, the features " +
           std::to_string(a.trialFeatures->cols());
  if (std::count(drop.begin(), drop.end(), false) == 0)
    return "leaving out every feature leaves nothing to train on";
  return {};
}

int64_t plannedAblationTrees(const Analysis& a, AblationTarget target) {
  const std::optional<CvResult>& cv = resultOf(a, target);
  return cv ? int64_t(distinctFolds(cv->fold)) * a.options.forest.trees : 0;
}

AblationResult ablate(const Analysis& a, const FeatureGroupMask& group, AblationTarget target,
                      Progress* progress, const PairedOptions& paired) {
  if (const std::string why = ablationUnavailable(a, group.drop, target); !why.empty())
    throw InputError("ablation of " + group.key, why);
  const auto start = std::chrono::steady_clock::now();
  const CvResult& full = *resultOf(a, target);
  AblationResult r;
  r.key = group.key, r.title = group.title, r.target = target;
  r.featuresDropped = group.dropped;
  r.featuresKept = int(group.drop.size()) - group.dropped;
  const FeatureMatrix x = keptColumns(selectRows(*a.trialFeatures, a.sampleTrial), group.drop);
  CvOptions cv = pooledProtocol(a.options);
  // The analysis' own folds (the gesture recogniser's are the affect one's).
  if (cv.mode == CvMode::Pooled) cv.foldOverride = full.fold;
  if (progress) progress->total.store(plannedAblationTrees(a, target));
  const CvResult without =
      crossValidate(x, full.truth, full.classes, full.participant, cv, progress);
  if (progress && progress->cancelled()) throw Cancelled();
  r.fullAccuracy = full.pooledAccuracy;
  r.ablatedAccuracy = without.pooledAccuracy;
  const size_t participants = a.explanation.participants.size();
  r.fullPerParticipant = perParticipant(full, participants);
  r.ablatedPerParticipant = perParticipant(without, participants);
  r.change = pairedComparison("without " + group.title + " vs all features",
                              r.ablatedPerParticipant, r.fullPerParticipant, paired);
  r.seconds = secondsSince(start);
  return r;
}

}  // namespace ta
