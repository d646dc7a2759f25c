#include "core/planner/learning_curve.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <set>

#include "core/error.hpp"
#include "core/evaluation/cv.hpp"
#include "core/evaluation/decision.hpp"
#include "core/features/features.hpp"
#include "core/random.hpp"

namespace ta {
namespace {

struct Samples {
  FeatureMatrix x;
  std::vector<int> labels, participants;  // participants: 0..count-1
  std::vector<std::string> classes;
  int count = 0;
};

Samples labelledSamples(const Study& study, const LearningCurveOptions& o, std::string& label) {
  Samples s;
  std::vector<int> trials, studyParticipant;
  const bool emotions = !study.emotions.empty();
  label = emotions ? "emotion" : "gesture";
  s.classes = emotions ? selectEmotionSubset(study, allEmotions()).classes : study.gestures;
  for (size_t t = 0; t < study.trials.size(); ++t) {
    const Trial& trial = study.trials[t];
    const int l = emotions ? trial.emotion : trial.gesture;
    if (l < 0 || trial.participant < 0) continue;
    trials.push_back(int(t));
    s.labels.push_back(l);
    studyParticipant.push_back(trial.participant);
  }
  std::map<int, int> compact;
  for (int p : studyParticipant)
    compact.emplace(p, 0);
  for (auto& [p, index] : compact)
    index = s.count++;
  for (int p : studyParticipant)
    s.participants.push_back(compact[p]);
  if (s.count < 3)
    throw InputError(study.name,
                     "a learning curve needs labelled trials of at least 3 "
                     "participants; there are " +
                         std::to_string(s.count));
  FeatureOptions fo;
  fo.threads = o.threads;
  s.x = selectRows(extractFeatures(study, fo), trials);
  return s;
}

// Rows of participant p, and of p's class k, a fraction of them (stratified, seeded).
std::vector<int> trainingRows(const Samples& s, const std::vector<int>& people, double fraction,
                              uint64_t seed) {
  std::map<std::pair<int, int>, std::vector<int>> byCell;  // (participant, class) -> rows
  const std::set<int> chosen(people.begin(), people.end());
  for (size_t i = 0; i < s.labels.size(); ++i)
    if (chosen.count(s.participants[i])) byCell[{s.participants[i], s.labels[i]}].push_back(int(i));
  std::vector<int> rows;
  Rng rng(seed);
  for (auto& [cell, cellRows] : byCell) {
    rng.shuffle(cellRows.begin(), cellRows.end());
    const size_t keep =
        std::max<size_t>(1, size_t(std::llround(fraction * double(cellRows.size()))));
    rows.insert(rows.end(), cellRows.begin(), cellRows.begin() + std::min(keep, cellRows.size()));
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

// One point: for every test group, a forest on `train(group)`'s rows tested on the group.
template <typename Train>
LearningCurvePoint point(const Samples& s, const std::vector<std::vector<int>>& groups,
                         const LearningCurveOptions& o, Train train, Progress* progress) {
  LearningCurvePoint pt;
  std::vector<int> decided(s.labels.size(), -1);
  for (size_t g = 0; g < groups.size(); ++g) {
    const std::set<int> test(groups[g].begin(), groups[g].end());
    std::vector<int> rows = train(g);
    pt.trainingSamples += double(rows.size()) / double(groups.size());
    for (size_t i = 0; i < s.labels.size(); ++i)
      if (test.count(s.participants[i])) rows.push_back(int(i));
    std::vector<int> labels, participants;
    for (int r : rows) {
      labels.push_back(s.labels[size_t(r)]);
      participants.push_back(s.participants[size_t(r)]);
    }
    CvOptions cv;
    cv.mode = CvMode::HeldOutParticipants;
    cv.testParticipants = groups[g];
    cv.forest.trees = o.trees;
    cv.forest.seed = deriveSeed(o.seed, g);
    cv.forest.threads = o.threads;
    Progress own;
    const CvResult r = crossValidate(selectRows(s.x, rows), labels, s.classes, participants, cv,
                                     progress ? &own : nullptr);
    if (progress) progress->advance(own.done.load());
    for (size_t k = 0; k < rows.size(); ++k)
      if (r.decided[k] >= 0) decided[size_t(rows[k])] = r.decided[k];
  }
  const ParticipantCounts counts = participantCounts(s.labels, decided, s.participants, s.count);
  BootstrapOptions b;
  b.resamples = o.resamples;
  b.seed = o.seed;
  pt.accuracy = bootstrapOverParticipants(
      s.count, [&](const std::vector<double>& w) { return weightedAccuracy(counts, w); }, b);
  return pt;
}

}  // namespace

LearningCurve learningCurve(const Study& study, const LearningCurveOptions& o, Progress* progress) {
  LearningCurve curve;
  const Samples s = labelledSamples(study, o, curve.label);
  curve.participants = s.count;
  const int groupCount = std::clamp(o.groups, 2, s.count);
  std::vector<int> order(size_t(s.count));
  std::iota(order.begin(), order.end(), 0);
  Rng rng(o.seed);
  rng.shuffle(order.begin(), order.end());
  std::vector<std::vector<int>> groups(static_cast<size_t>(groupCount));
  for (size_t k = 0; k < order.size(); ++k)
    groups[k % size_t(groupCount)].push_back(order[k]);
  const int others = s.count - int(groups.front().size());  // the fewest others of any group
  std::vector<int> steps = o.trainingParticipants;
  if (steps.empty()) {
    for (int m = 2; m < others; m *= 2)
      steps.push_back(m);
    steps.push_back(others);
  }
  if (progress)
    progress->addTotal(int64_t(steps.size() + o.trialFractions.size()) * groupCount * o.trees);
  const auto othersOf = [&](size_t g) {
    std::vector<int> out;
    for (size_t h = 0; h < groups.size(); ++h)
      if (h != g) out.insert(out.end(), groups[h].begin(), groups[h].end());
    std::sort(out.begin(), out.end());
    return out;
  };
  for (int m : steps) {
    const int take = std::clamp(m, 1, others);
    LearningCurvePoint pt = point(
        s, groups, o,
        [&](size_t g) {
          std::vector<int> pool = othersOf(g);
          Rng pick(deriveSeed(o.seed, uint64_t(1000 * (g + 1) + size_t(take))));
          pick.shuffle(pool.begin(), pool.end());
          pool.resize(size_t(take));
          return trainingRows(s, pool, 1.0, 0);
        },
        progress);
    pt.trainingParticipants = take;
    curve.byParticipants.push_back(pt);
  }
  for (double f : o.trialFractions) {
    if (!(f > 0 && f <= 1)) throw InputError("--trial-fractions", "fractions in (0, 1] expected");
    LearningCurvePoint pt = point(
        s, groups, o,
        [&](size_t g) { return trainingRows(s, othersOf(g), f, deriveSeed(o.seed, g + 7)); },
        progress);
    pt.trainingParticipants = others;
    pt.trialFraction = f;
    curve.byTrials.push_back(pt);
  }
  return curve;
}

}  // namespace ta
