#pragma once
// Why recognition succeeds or fails (docs/report.md#explaining-the-results): per-class metrics of
// every recogniser, accuracy per participant, the most confused pairs, and which features the
// recognisers rely on. Part of the analysis snapshot (Analysis::explanation).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/evaluation/class_metrics.hpp"
#include "core/evaluation/importance.hpp"
#include "core/features/features.hpp"
#include "core/forest/forest.hpp"
#include "core/progress.hpp"

namespace ta {

struct Analysis;

struct ExplainOptions {
  bool lopo = true;          // leave-one-participant-out CV of the affect recogniser
  bool importance = true;    // feature importance (fold forests, per-participant forests)
  int importanceTrees = 50;  // trees of each importance forest
  int topConfusedPairs = 10;
};

struct RecogniserMetrics {
  std::string
      key;  // "affect_pooled", "affect_individual", "affect_lopo", "gesture_pooled", "fused"
  std::string title;  // "affect, pooled 10-fold CV", ...
  std::vector<std::string> classes;
  ClassMetrics metrics;
  // Samples index the analysis' samples (Analysis::sampleTrial maps them to trials).
  std::vector<ConfusedPair> confusedPairs;
};

struct ParticipantResult {
  std::string id;
  int samples = 0;
  double pooled = 0, individual = 0, lopo = 0;  // accuracy on their samples; NaN if not computed
};

struct Explanation {
  std::vector<FeatureInfo> features;  // per feature column
  std::vector<RecogniserMetrics> recognisers;
  std::vector<ParticipantResult> participants;  // index = study participant
  double pooledAccuracy = 0;                    // the pooled affect accuracy, to mark on charts
  std::optional<FeatureImportance> affectImportance, gestureImportance;
  ParticipantImportance participantImportance;  // affect, individual models
  std::string importanceAbsentReason;

  const RecogniserMetrics* recogniser(const std::string& key) const;
};

// What the importance forests are grown on: the analysis' samples, the pooled folds.
struct ImportanceInputs {
  const FeatureMatrix* x = nullptr;
  const std::vector<int>* affectLabels = nullptr;  // null: no affect recogniser
  int affectClasses = 0;
  const std::vector<int>* gestureLabels = nullptr;  // null: no gesture recogniser
  int gestureClasses = 0;
  std::vector<int> fold;  // pooled fold of every sample
  const std::vector<int>* participants = nullptr;
  int participantCount = 0;
};

// Trees the importance forests grow (the progress total of addImportance): a forest per fold for
// each recogniser, and one per participant with samples for the affect recogniser.
int64_t plannedImportanceTrees(int folds, int participantsWithSamples, bool affect, bool gestures,
                               const ExplainOptions& options);

// Fold importance of the affect and gesture recognisers and per-participant importance of the
// affect recogniser (`forest` gives mtry, seed, threads; options the trees).
void addImportance(Explanation& e, const ImportanceInputs& in, ForestOptions forest,
                   const ExplainOptions& options, Progress* progress = nullptr);

// The metrics of every recogniser the analysis has and the per-participant accuracies.
void addMetrics(Explanation& e, const Analysis& a, const std::vector<std::string>& participantIds);

}  // namespace ta
