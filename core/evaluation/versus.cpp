#include "core/evaluation/versus.hpp"

#include <algorithm>
#include <limits>
#include <set>

#include "core/error.hpp"
#include "core/evaluation/analysis.hpp"
#include "core/evaluation/statistics.hpp"

namespace ta {
namespace {

// The participants with tested samples in r, numbered 0..count-1 in increasing study index.
std::vector<int> compactParticipants(const CvResult& r, int participants) {
  std::vector<int> compact(size_t(participants), -1);
  for (size_t i = 0; i < r.participant.size(); ++i)
    if (r.decided[i] >= 0) compact[size_t(r.participant[i])] = 0;
  int next = 0;
  for (int& c : compact)
    if (c == 0) c = next++;
  return compact;
}

Interval pooledInterval(const CvResult& r, int participants, const BootstrapOptions& options) {
  const std::vector<int> compact = compactParticipants(r, participants);
  const int count =
      int(std::count_if(compact.begin(), compact.end(), [](int c) { return c >= 0; }));
  std::vector<int> of(r.participant.size());
  for (size_t i = 0; i < of.size(); ++i)
    of[i] = compact[size_t(r.participant[i])];
  const ParticipantCounts counts = participantCounts(r.truth, r.decided, of, count);
  const auto statistic = [&](const std::vector<double>& w) { return weightedAccuracy(counts, w); };
  if (options.resamples > 0) return bootstrapOverParticipants(count, statistic, options);
  Interval i;
  i.estimate = statistic(std::vector<double>(size_t(count), 1.0));
  return i;
}

// keep[k]: sample k's trial is one of `trials`.
std::vector<bool> samplesIn(const std::vector<int>& sampleTrial, const std::set<int>& trials) {
  std::vector<bool> keep(sampleTrial.size());
  for (size_t k = 0; k < keep.size(); ++k)
    keep[k] = trials.count(sampleTrial[k]) > 0;
  return keep;
}

// The pooled protocol's cross-validation of the subset's trials, features and folds of its own.
CvResult subsetRun(const Study& study, const Analysis& a, const EmotionSubset& subset,
                   std::vector<int>& sampleTrial, Progress* progress) {
  const std::string where = "--versus-subset " + subset.name;
  if (study.emotions.empty()) throw InputError(where, "the study has no emotion labels");
  const SubsetSelection s = selectEmotionSubset(study, subset);
  if (s.trials.empty()) throw InputError(where, "no trial has an emotion label in the subset");
  const CvOptions cv = pooledProtocol(a.options);
  if (const std::string why = protocolUnavailable(s.participants, cv, study.participants);
      !why.empty())
    throw InputError(where, why);
  sampleTrial = s.trials;
  return crossValidate(selectRows(*a.trialFeatures, s.trials), s.labels, s.classes, s.participants,
                       cv, progress);
}

// The base recogniser's cross-validation again with another learner, on the same folds.
CvResult learnerRun(const Analysis& a, const CvResult& base, const LearnerChoice& learner,
                    Progress* progress) {
  CvOptions cv = pooledProtocol(a.options);
  cv.learner = learner;
  if (cv.mode == CvMode::Pooled) cv.foldOverride = base.fold;
  return crossValidate(selectRows(*a.trialFeatures, a.sampleTrial), base.truth, base.classes,
                       base.participant, cv, progress);
}

// Runs one cross-validation, counting its trees into `progress` as they grow (the caller has set
// the total) and stopping when `progress` is cancelled.
template <typename Run>
CvResult counted(Progress* progress, Run run) {
  if (progress && progress->cancelled()) throw Cancelled();
  Progress own;
  own.parent = progress;
  return run(progress ? &own : nullptr);
}

}  // namespace

std::vector<double> accuracyByParticipant(const CvResult& r, int participants,
                                          const std::vector<bool>* keep) {
  std::vector<double> correct(size_t(participants), 0), tested(size_t(participants), 0);
  for (size_t k = 0; k < r.truth.size(); ++k) {
    if (r.decided[k] < 0 || (keep && !(*keep)[k])) continue;
    const size_t p = size_t(r.participant[k]);
    tested[p] += 1;
    correct[p] += r.decided[k] == r.truth[k];
  }
  std::vector<double> out(size_t(participants), kNaN);
  for (size_t p = 0; p < out.size(); ++p)
    if (tested[p] > 0) out[p] = correct[p] / tested[p];
  return out;
}

void addVersusComparison(const VersusRun& other, const VersusRun& base, int participants,
                         const SignificanceOptions& options, Significance& out,
                         std::vector<VersusPairs>* pairs) {
  out.intervals.push_back({other.key, other.name + " pooled",
                           pooledInterval(*other.result, participants, options.bootstrap)});
  const auto compare = [&](const std::string& name, std::vector<double> a, std::vector<double> b) {
    out.comparisons.push_back(pairedComparison(name, a, b, options.paired));
    if (pairs) pairs->push_back({name, std::move(a), std::move(b)});
  };
  const std::string name = other.name + " vs " + base.name;
  compare(name, accuracyByParticipant(*other.result, participants),
          accuracyByParticipant(*base.result, participants));
  const std::set<int> otherTrials(other.sampleTrial->begin(), other.sampleTrial->end());
  const std::set<int> baseTrials(base.sampleTrial->begin(), base.sampleTrial->end());
  if (otherTrials == baseTrials) return;
  const std::vector<bool> keepOther = samplesIn(*other.sampleTrial, baseTrials);
  const std::vector<bool> keepBase = samplesIn(*base.sampleTrial, otherTrials);
  if (std::none_of(keepBase.begin(), keepBase.end(), [](bool k) { return k; })) return;
  compare(name + ", same trials", accuracyByParticipant(*other.result, participants, &keepOther),
          accuracyByParticipant(*base.result, participants, &keepBase));
}

int versusRuns(const SignificanceOptions& options) {
  return int(options.versusSubset.has_value()) + int(options.versusLearner.has_value());
}

void addVersusRuns(const Study& study, const Analysis& a, const SignificanceOptions& options,
                   Significance& out, Progress* progress, std::vector<VersusPairs>* pairs) {
  const int participants = int(study.participants.size());
  if (options.versusSubset) {
    if (!a.affectPooled)
      throw InputError("--versus-subset", "the study has no emotion labels to take a subset of");
    std::vector<int> trials;
    const CvResult r = counted(progress, [&](Progress* p) {
      return subsetRun(study, a, *options.versusSubset, trials, p);
    });
    addVersusComparison({"versus_subset_pooled", options.versusSubset->name, &r, &trials},
                        {"affect_pooled", a.subsetName, &*a.affectPooled, &a.sampleTrial},
                        participants, options, out, pairs);
  }
  if (options.versusLearner) {
    const bool affect = a.affectPooled.has_value();
    const CvResult& base = affect ? *a.affectPooled : *a.gesturePooled;
    const CvResult r = counted(
        progress, [&](Progress* p) { return learnerRun(a, base, *options.versusLearner, p); });
    const std::string what = affect ? "" : " (gestures)";
    addVersusComparison({"versus_learner_pooled", learnerName(options.versusLearner->kind) + what,
                         &r, &a.sampleTrial},
                        {affect ? "affect_pooled" : "gesture_pooled",
                         learnerName(a.options.learner.kind) + what, &base, &a.sampleTrial},
                        participants, options, out, pairs);
  }
}

}  // namespace ta
