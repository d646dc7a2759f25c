#include "core/evaluation/explain.hpp"

#include <cmath>
#include <limits>

#include "core/evaluation/analysis.hpp"
#include "core/evaluation/statistics.hpp"

namespace ta {
namespace {

RecogniserMetrics metricsOf(const std::string& key, const std::string& title,
                            const std::vector<std::string>& classes, const std::vector<int>& truth,
                            const std::vector<int>& decided, int topPairs) {
  RecogniserMetrics r;
  r.key = key;
  r.title = title;
  r.classes = classes;
  const int c = int(classes.size());
  r.metrics = classMetrics(confusionCounts(truth, decided, c));
  r.confusedPairs = mostConfusedPairs(truth, decided, c, topPairs);
  return r;
}

double at(const std::vector<double>& v, size_t i) {
  return i < v.size() ? v[i] : kNaN;
}

void addParticipants(Explanation& e, const Analysis& a, const std::vector<std::string>& ids) {
  const CvResult* pooled = a.affectPooled    ? &*a.affectPooled
                           : a.gesturePooled ? &*a.gesturePooled
                                             : nullptr;
  if (!pooled) return;
  e.pooledAccuracy = pooled->pooledAccuracy;
  e.participants.resize(ids.size());
  for (size_t p = 0; p < ids.size(); ++p) {
    ParticipantResult& r = e.participants[p];
    r.id = ids[p];
    r.pooled = at(pooled->participantAccuracy, p);
    r.individual = a.affectIndividual ? at(a.affectIndividual->participantAccuracy, p) : kNaN;
    r.lopo = a.affectLopo ? at(a.affectLopo->participantAccuracy, p) : kNaN;
  }
  for (int p : pooled->participant)
    if (p >= 0 && size_t(p) < e.participants.size()) ++e.participants[size_t(p)].samples;
}

}  // namespace

const RecogniserMetrics* Explanation::recogniser(const std::string& key) const {
  for (const RecogniserMetrics& r : recognisers)
    if (r.key == key) return &r;
  return nullptr;
}

int64_t plannedImportanceTrees(int folds, int participantsWithSamples, bool affect, bool gestures,
                               const ExplainOptions& options) {
  if (!options.importance) return 0;
  int64_t forests = 0;
  if (affect) forests += folds + participantsWithSamples;
  if (gestures) forests += folds;
  return forests * options.importanceTrees;
}

void addImportance(Explanation& e, const ImportanceInputs& in, ForestOptions forest,
                   const ExplainOptions& options, Progress* progress) {
  if (!options.importance) {
    e.importanceAbsentReason = "feature importance was not requested";
    return;
  }
  forest.trees = options.importanceTrees;
  if (in.affectLabels) {
    e.affectImportance =
        foldImportance(*in.x, *in.affectLabels, in.affectClasses, in.fold, forest, progress);
    e.participantImportance =
        participantImportance(*in.x, *in.affectLabels, in.affectClasses, *in.participants,
                              in.participantCount, forest, progress);
  }
  if (in.gestureLabels)
    e.gestureImportance =
        foldImportance(*in.x, *in.gestureLabels, in.gestureClasses, in.fold, forest, progress);
}

void addMetrics(Explanation& e, const Analysis& a, const std::vector<std::string>& ids) {
  e.features = describeFeatures(a.featureNames);
  const int top = a.options.explain.topConfusedPairs;
  const std::string folds = std::to_string(a.options.folds) + "-fold CV";
  if (a.affectPooled)
    e.recognisers.push_back(metricsOf("affect_pooled", "affect, pooled " + folds, a.emotionLabels,
                                      a.affectPooled->truth, a.affectPooled->decided, top));
  if (a.affectIndividual)
    e.recognisers.push_back(metricsOf("affect_individual", "affect, individual " + folds,
                                      a.emotionLabels, a.affectIndividual->truth,
                                      a.affectIndividual->decided, top));
  if (a.affectLopo)
    e.recognisers.push_back(metricsOf("affect_lopo", "affect, leave-one-participant-out",
                                      a.emotionLabels, a.affectLopo->truth, a.affectLopo->decided,
                                      top));
  if (a.gesturePooled)
    e.recognisers.push_back(metricsOf("gesture_pooled", "gestures, pooled " + folds,
                                      a.gestureLabels, a.gesturePooled->truth,
                                      a.gesturePooled->decided, top));
  if (a.sweep && !a.fusion.empty()) {
    const double alpha = a.sweep->bestAlphaRecogniser;
    char title[64];
    std::snprintf(title, sizeof title, "affect fused with gestures, alpha %.1f", alpha);
    e.recognisers.push_back(metricsOf("fused", title, a.emotionLabels, a.fusion.truth,
                                      fuse(a.fusion, alpha).decided, top));
  }
  addParticipants(e, a, ids);
}

}  // namespace ta
