#pragma once
// The analysis snapshot: everything the paper's results section shows, computed once and then
// immutable (the GUI holds std::shared_ptr<const Analysis>; the report command prints it).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/evaluation/by_condition.hpp"
#include "core/evaluation/cv.hpp"
#include "core/evaluation/decision.hpp"
#include "core/evaluation/explain.hpp"
#include "core/evaluation/fusion.hpp"
#include "core/evaluation/losses.hpp"
#include "core/evaluation/significance.hpp"
#include "core/features/features.hpp"
#include "core/forest/forest.hpp"
#include "core/progress.hpp"
#include "core/study.hpp"

namespace ta {

struct AnalysisOptions {
  ForestOptions forest;   // trees, mtry, seed, threads for every forest trained
  LearnerChoice learner;  // the forest by default; any learner of core/learners/
  int folds = 10;
  uint64_t seed = 1;  // fold assignment seed
  FeatureOptions features;
  EmotionSubset subset;           // empty = all emotions; otherwise retrained on the subset
  DecisionOptions decision;       // rule used for the "decision" section (argmax by default)
  std::vector<Loss> extraLosses;  // user losses (e.g. asymmetric), evaluated beside the six
  PriorScaling priorScaling = PriorScaling::ShiftToZero;
  double alphaStep = 0.1;
  bool individual = true;  // per-participant CV (31 x folds forests)
  bool gestures = true;    // gesture recogniser (needed for fusion)
  int topGestureConfusions = 12;
  SignificanceOptions significance;  // intervals, permutation tests, seeds (docs/report.md)
  // The protocol of the pooled recognisers (affect and gestures): pooled k-fold (the paper's),
  // leave-one-participant-out, or train on the others and test on `testParticipants`.
  CvMode protocol = CvMode::Pooled;
  std::vector<int> testParticipants;  // HeldOutParticipants: indices into Study::participants
  ExplainOptions explain;  // leave-one-participant-out, feature importance, confused pairs
};
// The protocol options of the pooled recognisers for `options` (mode, folds, seed, forest).
CvOptions pooledProtocol(const AnalysisOptions& options);

struct GestureConfusion {
  int truth = -1, decided = -1;  // gesture class indices
  double count = 0;
  double fractionOfTruth = 0;  // count / samples of the true gesture
};

struct AnalysisTimings {  // wall-clock seconds
  double features = 0, affectPooled = 0, affectIndividual = 0, gesturePooled = 0, evaluation = 0,
         total = 0, significance = 0, affectLopo = 0, importance = 0;
};

// The affect-grid parts: present only when the (subset of the) study's emotions are on the grid.
struct AffectGridResults {
  std::vector<Loss> losses;  // the six grid losses (restricted to the subset), then extraLosses
  std::vector<LossTable> pooled, individual;  // one per loss; individual empty if not computed
  std::vector<NearMiss> nearMissPooled, nearMissIndividual;
  // Subsets keep their emotions at their grid positions; the other cells are NaN.
  ConfusionGrid gridPooled, gridIndividual, gridPerfect;
  // Argmax and minimum expected loss under each loss, each evaluated under every loss (pooled).
  std::vector<DecisionEvaluation> decisions;
  DecisionEvaluation chosen;  // options.decision
  ConfusionGrid gridChosen;   // the pooled grid of `chosen`'s decisions (argmax: = gridPooled)
};

struct Analysis {
  AnalysisOptions options;
  std::string studyName;
  StudySummary summary;
  std::vector<std::string> emotionLabels;  // class names of the affect recogniser (codes)
  std::vector<Emotion> emotions;           // the classes' emotions (subset order)
  std::vector<std::string> gestureLabels;
  std::vector<std::string> featureNames;
  std::vector<int> sampleTrial;  // sample k of every CvResult -> study trial index
  // The features of every study trial (options.features), one row per trial: what the analysis
  // trained on (rows sampleTrial), kept for whatever else needs them (the live demo).
  std::shared_ptr<const FeatureMatrix> trialFeatures;
  std::string subsetName;

  // Affect recognition; absent (with a reason) when the study has no emotion labels.
  std::optional<CvResult> affectPooled, affectIndividual;
  std::string affectAbsentReason;
  // Why the per-participant cross-validation could not run (e.g. a participant with fewer
  // trials than folds); empty when it ran or was not requested.
  std::string affectIndividualAbsentReason;
  // Gesture recognition, same samples and same folds as affectPooled (or stratified on gestures
  // when there is no affect). Absent when the study has no gesture labels.
  std::optional<CvResult> gesturePooled;
  std::string gestureAbsentReason;
  std::vector<GestureConfusion> topGestureConfusions;
  // Leave-one-participant-out CV of the affect recogniser (options.explain.lopo).
  std::optional<CvResult> affectLopo;
  std::string affectLopoAbsentReason;

  std::optional<AffectGridResults> grid;
  std::string gridAbsentReason;

  // Fusion (needs affect, gestures, a survey): cache + alpha sweeps with the RF and the oracle.
  std::optional<GesturePriors> priors;
  FusionCache fusion;
  std::optional<FusionSweep> sweep;
  std::string fusionAbsentReason;

  // Intervals, permutation tests, paired comparisons and the seed spread of the numbers above.
  Significance significance;

  // Per-class metrics, per-participant accuracy, confused pairs, feature importance.
  Explanation explanation;

  // Accuracy per value of each condition column of the trials (empty: no conditions).
  std::vector<ConditionBreakdown> byCondition;

  AnalysisTimings timings;
};

// The `count` most frequent off-diagonal cells of `r`'s confusion (ties: the larger share of the
// true class first).
std::vector<GestureConfusion> topConfusions(const CvResult& r, int count);

// The affect-grid results of `a`'s affect recognisers (affectPooled must be present) under
// `losses`, restricted to the analysis' emotions, and a.options.decision: loss tables, near
// misses, the Fig. 10 grids and every decision rule.
AffectGridResults affectGridResults(const Analysis& a, std::vector<Loss> losses);

// Progress counts one step per tree over every forest trained (the total is set up front);
// throws Cancelled when progress->cancelled(). Throws InputError for an unusable study.
Analysis analyzeStudy(const Study& study, const AnalysisOptions& options,
                      Progress* progress = nullptr);

// The number of trees analyzeStudy trains for these options (its progress total).
int64_t plannedTrees(const Study& study, const AnalysisOptions& options);

}  // namespace ta
