#include "core/evaluation/analysis.hpp"

#include <algorithm>
#include <chrono>
#include <exception>

#include "core/error.hpp"
#include "core/progress.hpp"

namespace ta {
namespace {

using Clock = std::chrono::steady_clock;

void checkCancelled(const Progress* progress) {
  if (progress && progress->cancelled()) throw Cancelled();
}

// Runs one stage (a crossValidate call) with its own Progress, a part of the caller's: the
// caller's total is set once up front over all stages, whatever the engine does with totals; the
// stage's trees count into the caller's as they grow, and a cancel of the caller reaches it.
class StageProgress {
 public:
  StageProgress(Progress* outer, int64_t planned, int index, int count, const char* name)
      : outer_(outer), planned_(planned) {
    if (!outer_) return;
    outer_->beginStage(index, count, name, planned);
    base_ = outer_->done.load();
    stage_.parent = outer_;
  }
  ~StageProgress() {
    // A finished stage counts whole (the engine may train fewer forests than planned, e.g. a
    // participant with fewer samples than folds); a cancelled one keeps what it did.
    if (outer_ && std::uncaught_exceptions() == uncaught_) {
      outer_->done.store(base_ + planned_);
      outer_->stageDone.store(planned_);
    }
  }
  StageProgress(const StageProgress&) = delete;
  StageProgress& operator=(const StageProgress&) = delete;
  Progress* get() { return outer_ ? &stage_ : nullptr; }

 private:
  Progress* outer_;
  int64_t planned_;
  int64_t base_ = 0;
  int uncaught_ = std::uncaught_exceptions();
  Progress stage_;
};

struct Plan {
  SubsetSelection selection;
  bool affect = false, gestures = false, individual = false;
  bool lopo = false;          // a leave-one-participant-out CV of the affect recogniser to run
  bool lopoIsPooled = false;  // the pooled protocol is leave-one-participant-out: reuse it
  int participantsWithSamples = 0;
  std::string affectAbsent, gestureAbsent, individualAbsent, lopoAbsent;
};

void planLopo(Plan& plan, const AnalysisOptions& options, const Study& study) {
  if (!plan.affect) {
    plan.lopoAbsent = plan.affectAbsent;
  } else if (!options.explain.lopo) {
    plan.lopoAbsent = "leave-one-participant-out was not requested";
  } else if (options.protocol == CvMode::LeaveOneParticipantOut) {
    plan.lopoIsPooled = true;
    return;
  } else {
    CvOptions cv;
    cv.mode = CvMode::LeaveOneParticipantOut;
    plan.lopoAbsent = protocolUnavailable(plan.selection.participants, cv, study.participants);
  }
  plan.lopo = plan.lopoAbsent.empty();
}

Plan makePlan(const Study& study, const AnalysisOptions& options) {
  Plan plan;
  if (study.emotions.empty()) {
    plan.affectAbsent = "the study has no emotion labels (gesture labels only)";
    // Gesture-only study: every trial with a gesture label.
    for (size_t t = 0; t < study.trials.size(); ++t) {
      if (study.trials[t].gesture < 0) continue;
      plan.selection.trials.push_back(int(t));
      plan.selection.gestureLabels.push_back(study.trials[t].gesture);
      plan.selection.participants.push_back(study.trials[t].participant);
    }
  } else {
    plan.selection = selectEmotionSubset(study, options.subset);
    plan.affect = !plan.selection.trials.empty();
    if (!plan.affect) plan.affectAbsent = "no trial has an emotion label in the chosen emotions";
  }
  const auto& g = plan.selection.gestureLabels;
  if (!options.gestures)
    plan.gestureAbsent = "gesture recognition was not requested";
  else if (study.gestures.empty())
    plan.gestureAbsent = "the study has no gesture labels";
  else if (g.empty() || std::any_of(g.begin(), g.end(), [](int x) { return x < 0; }))
    plan.gestureAbsent = "some trials have no gesture label";
  else
    plan.gestures = true;
  plan.individual = plan.affect && options.individual;
  if (plan.individual) {
    CvOptions cv;
    cv.mode = CvMode::Individual;
    cv.folds = options.folds;
    plan.individualAbsent =
        protocolUnavailable(plan.selection.participants, cv, study.participants);
    plan.individual = plan.individualAbsent.empty();
  }
  std::vector<bool> seen(study.participants.size(), false);
  for (int p : plan.selection.participants)
    if (p >= 0 && size_t(p) < seen.size()) seen[size_t(p)] = true;
  plan.participantsWithSamples = int(std::count(seen.begin(), seen.end(), true));
  planLopo(plan, options, study);
  return plan;
}

AffectGridResults gridResults(const Analysis& a, const AnalysisOptions& options,
                              const std::vector<int>& classEmotion, const Study& study) {
  std::vector<Loss> losses;
  for (const Loss& loss : gridLosses(study.emotions))
    losses.push_back(restrictLoss(loss, classEmotion));
  const int c = int(classEmotion.size());
  for (const Loss& extra : options.extraLosses) {
    if (extra.matrix.rows() == c && extra.matrix.cols() == c) {
      losses.push_back(extra);
    } else if (extra.matrix.rows() == int(study.emotions.size()) &&
               extra.matrix.cols() == int(study.emotions.size())) {
      losses.push_back(restrictLoss(extra, classEmotion));  // a full 9x9 loss on a subset
    } else {
      throw InputError(extra.key, "loss matrix is " + std::to_string(extra.matrix.rows()) + "x" +
                                      std::to_string(extra.matrix.cols()) + ", expected " +
                                      std::to_string(c) + "x" + std::to_string(c));
    }
  }
  return affectGridResults(a, std::move(losses));
}

// Every part of the analysis stands on the pooled cross-validation (affect, or gestures in a
// gesture-only study): a study too small for it cannot be analysed.
void checkPooledProtocol(const Study& study, const AnalysisOptions& options, const Plan& plan) {
  if (!plan.affect && !plan.gestures) return;
  const CvOptions cv = pooledProtocol(options);
  if (const std::string why = protocolUnavailable(plan.selection.participants, cv); !why.empty())
    throw InputError(study.name, why);
}

// Forests one pooled recogniser trains under the protocol.
int64_t pooledForests(const AnalysisOptions& options, const Plan& plan) {
  switch (options.protocol) {
    case CvMode::LeaveOneParticipantOut:
      return plan.participantsWithSamples;
    case CvMode::HeldOutParticipants:
      return 1;
    default:
      return options.folds;
  }
}

// The stages of the analysis that train forests, in order, and the evaluation after them.
struct Stages {
  int index = 0, count = 0;
};

// The folds the importance forests are grown on: the pooled k-fold folds, or, under the other
// protocols, stratified k folds of the same samples (importance is out-of-bag, the folds give
// its spread).
std::vector<int> importanceFolds(const Analysis& a, const Plan& plan, const CvResult& pooled) {
  if (a.options.protocol == CvMode::Pooled) return pooled.fold;
  const std::vector<int>& strata =
      a.affectPooled ? plan.selection.labels : plan.selection.gestureLabels;
  return stratifiedFolds(strata, a.options.folds, a.options.seed);
}

// Leave-one-participant-out (reused when it is the pooled protocol) and the importance forests,
// after the recognisers.
void explainStages(Analysis& a, const Study& study, const FeatureMatrix& x, const Plan& plan,
                   Stages& stages, Progress* progress) {
  const AnalysisOptions& options = a.options;
  a.affectLopoAbsentReason = plan.lopoAbsent;
  if (plan.lopoIsPooled) a.affectLopo = a.affectPooled;
  if (plan.lopo) {
    const auto t = Clock::now();
    CvOptions cv = pooledProtocol(options);
    cv.mode = CvMode::LeaveOneParticipantOut;
    {
      StageProgress stage(progress, int64_t(plan.participantsWithSamples) * options.forest.trees,
                          ++stages.index, stages.count, "affect, leave one participant out");
      a.affectLopo = crossValidate(x, plan.selection.labels, plan.selection.classes,
                                   plan.selection.participants, cv, stage.get());
    }
    a.timings.affectLopo = secondsSince(t);
    checkCancelled(progress);
  }
  const CvResult* pooled = a.affectPooled    ? &*a.affectPooled
                           : a.gesturePooled ? &*a.gesturePooled
                                             : nullptr;
  if (!pooled) return;
  if (!options.explain.importance) {
    addImportance(a.explanation, {}, options.forest, options.explain);  // records why not
    return;
  }
  const auto t = Clock::now();
  ImportanceInputs in;
  in.x = &x;
  if (a.affectPooled) {
    in.affectLabels = &plan.selection.labels;
    in.affectClasses = int(plan.selection.classes.size());
  }
  if (a.gesturePooled) {
    in.gestureLabels = &plan.selection.gestureLabels;
    in.gestureClasses = int(study.gestures.size());
  }
  in.fold = importanceFolds(a, plan, *pooled);
  in.participants = &plan.selection.participants;
  in.participantCount = int(study.participants.size());
  {
    StageProgress stage(progress,
                        plannedImportanceTrees(options.folds, plan.participantsWithSamples,
                                               plan.affect, plan.gestures, options.explain),
                        ++stages.index, stages.count, "feature importance");
    addImportance(a.explanation, in, options.forest, options.explain, stage.get());
  }
  a.timings.importance = secondsSince(t);
  checkCancelled(progress);
}

}  // namespace

namespace {

// The trees of the significance stage (permutations, extra seeds) for this plan.
int64_t plannedSignificanceTrees(const Plan& plan, const AnalysisOptions& options) {
  const int64_t perCv = int64_t(options.folds) * options.forest.trees;
  const int64_t pooled = plan.affect ? perCv : 0, gestures = plan.gestures ? perCv : 0;
  const int64_t individual = plan.individual ? perCv * plan.participantsWithSamples : 0;
  return significanceTrees(pooled + individual + gestures, pooled, individual, gestures,
                           options.significance);
}

}  // namespace

std::vector<GestureConfusion> topConfusions(const CvResult& r, int count) {
  std::vector<GestureConfusion> all;
  const Eigen::MatrixXd& c = r.confusion;
  for (Eigen::Index i = 0; i < c.rows(); ++i) {
    const double rowSum = c.row(i).sum();
    for (Eigen::Index j = 0; j < c.cols(); ++j)
      if (i != j && c(i, j) > 0) all.push_back({int(i), int(j), c(i, j), c(i, j) / rowSum});
  }
  std::stable_sort(
      all.begin(), all.end(), [](const GestureConfusion& a, const GestureConfusion& b) {
        return a.count != b.count ? a.count > b.count : a.fractionOfTruth > b.fractionOfTruth;
      });
  if (int(all.size()) > count) all.resize(size_t(std::max(0, count)));
  return all;
}

AffectGridResults affectGridResults(const Analysis& a, std::vector<Loss> losses) {
  AffectGridResults g;
  g.losses = std::move(losses);
  const CvResult& pooled = *a.affectPooled;
  const RowDistribution pooledDist = rowNormalise(pooled.confusion);
  const Eigen::VectorXd counts = pooled.confusion.rowwise().sum();
  g.pooled = lossTables(g.losses, pooledDist, counts);
  g.nearMissPooled = nearMissAnalysis(g.pooled);
  g.gridPooled = confusionGrid(pooledDist, a.emotions, "all participants (pooled)");
  g.gridPerfect = perfectConfusionGrid(a.emotions);
  if (a.affectIndividual) {
    // The averaged row-normalised matrix already has rows summing to 1; rowNormalise only flags
    // emotions no participant had. Class frequency stays the pooled N_j / N.
    const RowDistribution indDist = rowNormalise(a.affectIndividual->rowNormalised);
    g.individual = lossTables(g.losses, indDist, counts);
    g.nearMissIndividual = nearMissAnalysis(g.individual);
    g.gridIndividual = confusionGrid(indDist, a.emotions, "individual participants (average)");
  }
  g.decisions.push_back(evaluateDecision(pooled.probabilities, pooled.truth, {}, g.losses));
  for (const Loss& loss : g.losses) {
    if (loss.key == "LD") continue;  // minimum expected L_D loss is argmax
    g.decisions.push_back(evaluateDecision(pooled.probabilities, pooled.truth,
                                           {DecisionRule::MinimumExpectedLoss, loss.key},
                                           g.losses));
  }
  g.chosen = evaluateDecision(pooled.probabilities, pooled.truth, a.options.decision, g.losses);
  g.gridChosen = confusionGrid(rowNormalise(g.chosen.confusion), a.emotions,
                               "all participants (pooled), the chosen decision rule");
  return g;
}

CvOptions pooledProtocol(const AnalysisOptions& options) {
  CvOptions cv;
  cv.mode = options.protocol == CvMode::Individual ? CvMode::Pooled : options.protocol;
  cv.folds = options.folds;
  cv.seed = options.seed;
  cv.forest = options.forest;
  cv.testParticipants = options.testParticipants;
  cv.learner = options.learner;
  return cv;
}

int64_t plannedTrees(const Study& study, const AnalysisOptions& options) {
  const Plan plan = makePlan(study, options);
  const int64_t perCv = int64_t(options.folds) * options.forest.trees;
  const int64_t perPooled = pooledForests(options, plan) * options.forest.trees;
  int64_t trees = 0;
  if (plan.affect) trees += perPooled;
  if (plan.individual) trees += perCv * plan.participantsWithSamples;
  if (plan.gestures) trees += perPooled;
  if (plan.lopo) trees += int64_t(plan.participantsWithSamples) * options.forest.trees;
  trees += plannedImportanceTrees(options.folds, plan.participantsWithSamples, plan.affect,
                                  plan.gestures, options.explain);
  return trees + plannedSignificanceTrees(plan, options);
}

Analysis analyzeStudy(const Study& study, const AnalysisOptions& options, Progress* progress) {
  const auto t0 = Clock::now();
  if (options.folds < 2) throw InputError("--folds", "expected at least 2 folds");
  if (options.forest.trees < 1) throw InputError("--trees", "expected at least 1 tree");
  if (!(options.alphaStep > 0 && options.alphaStep <= 1))
    throw InputError("--alpha-step", "expected a step in (0, 1]");

  Analysis a;
  a.options = options;
  a.studyName = study.name;
  a.summary = summarize(study);
  a.gestureLabels = study.gestures;
  Plan plan = makePlan(study, options);
  if (plan.selection.trials.empty())
    throw InputError(study.name, "the study has no labelled trials to analyse");
  a.sampleTrial = plan.selection.trials;
  a.emotions = plan.selection.emotions;
  a.emotionLabels = plan.selection.classes;
  a.subsetName = options.subset.all() ? "all emotions" : options.subset.name;
  a.affectAbsentReason = plan.affectAbsent;
  a.gestureAbsentReason = plan.gestureAbsent;
  a.affectIndividualAbsentReason = plan.individualAbsent;
  checkPooledProtocol(study, options, plan);

  const int64_t perCv = int64_t(options.folds) * options.forest.trees;
  if (progress) progress->addTotal(plannedTrees(study, options));

  auto t = Clock::now();
  a.featureNames = featureNames(study, options.features);
  a.trialFeatures = std::make_shared<const FeatureMatrix>(extractFeatures(study, options.features));
  const FeatureMatrix x = selectRows(*a.trialFeatures, plan.selection.trials);
  a.timings.features = secondsSince(t);
  checkCancelled(progress);

  // Progress in stages: each cross-validation, the evaluation (losses, decisions, fusion), then,
  // when it trains forests (permutations, extra seeds), the significance stage.
  const int64_t extraTrees = plannedSignificanceTrees(plan, options);
  const bool importance = (plan.affect || plan.gestures) && options.explain.importance;
  const int evaluationStage = int(plan.affect) + int(plan.individual) + int(plan.gestures) +
                              int(plan.lopo) + int(importance) + 1;
  Stages stages;
  stages.count = evaluationStage + int(extraTrees > 0);
  const CvOptions pooled = pooledProtocol(options);
  const int64_t perPooled = pooledForests(options, plan) * options.forest.trees;
  const bool kFold = pooled.mode == CvMode::Pooled;
  CvOptions cv = pooled;
  cv.learner = options.learner;
  if (plan.affect) {
    t = Clock::now();
    {
      StageProgress stage(progress, perPooled, ++stages.index, stages.count,
                          kFold ? "affect, pooled CV" : "affect, by participant");
      a.affectPooled = crossValidate(x, plan.selection.labels, plan.selection.classes,
                                     plan.selection.participants, cv, stage.get());
    }
    a.timings.affectPooled = secondsSince(t);
    checkCancelled(progress);
  }
  if (plan.individual) {
    t = Clock::now();
    cv.mode = CvMode::Individual;
    {
      StageProgress stage(progress, perCv * plan.participantsWithSamples, ++stages.index,
                          stages.count, "affect, per-participant CV");
      a.affectIndividual = crossValidate(x, plan.selection.labels, plan.selection.classes,
                                         plan.selection.participants, cv, stage.get());
    }
    a.timings.affectIndividual = secondsSince(t);
    checkCancelled(progress);
  }
  if (plan.gestures) {
    t = Clock::now();
    cv = pooled;
    // Same folds as the affect recogniser, so both distributions of a sample are out-of-fold
    // (the other protocols split by participant, the same for both).
    if (a.affectPooled && kFold) cv.foldOverride = a.affectPooled->fold;
    {
      StageProgress stage(progress, perPooled, ++stages.index, stages.count,
                          kFold ? "gestures, pooled CV" : "gestures, by participant");
      a.gesturePooled = crossValidate(x, plan.selection.gestureLabels, study.gestures,
                                      plan.selection.participants, cv, stage.get());
    }
    a.timings.gesturePooled = secondsSince(t);
    a.topGestureConfusions = topConfusions(*a.gesturePooled, options.topGestureConfusions);
    checkCancelled(progress);
  }

  explainStages(a, study, x, plan, stages, progress);
  a.byCondition =
      breakDownByCondition(study, a.sampleTrial, a.affectPooled ? &*a.affectPooled : nullptr,
                           a.affectIndividual ? &*a.affectIndividual : nullptr,
                           a.gesturePooled ? &*a.gesturePooled : nullptr);

  t = Clock::now();
  if (progress) progress->beginStage(evaluationStage, stages.count, "evaluation", 0);
  if (!a.affectPooled)
    a.gridAbsentReason = plan.affectAbsent;
  else if (!study.emotionsOnAffectGrid)
    a.gridAbsentReason = "the study's emotions are not the 9 emotions of the affect grid";
  else
    a.grid = gridResults(a, options, plan.selection.classEmotion, study);

  if (!a.affectPooled)
    a.fusionAbsentReason = plan.affectAbsent;
  else if (!a.gesturePooled)
    a.fusionAbsentReason = plan.gestureAbsent;
  else if (study.survey.empty())
    a.fusionAbsentReason = "the study has no survey ratings (the gesture priors come from them)";
  else {
    try {
      a.priors = surveyPriors(study, plan.selection.classEmotion, options.priorScaling);
      a.fusion = buildFusionCache(a.affectPooled->probabilities, a.gesturePooled->probabilities,
                                  a.affectPooled->truth, plan.selection.gestureLabels, *a.priors);
      a.sweep = sweepAlpha(a.fusion, options.alphaStep);
    } catch (const InputError& e) {
      a.priors.reset();
      a.fusion = {};
      a.fusionAbsentReason = e.what();
    }
  }
  addMetrics(a.explanation, a, study.participants);
  a.timings.evaluation = secondsSince(t);

  t = Clock::now();
  if (extraTrees > 0) {
    StageProgress stage(progress, extraTrees, stages.count, stages.count, "significance");
    a.significance = computeSignificance(study, a, options.significance, stage.get());
  } else {
    a.significance = computeSignificance(study, a, options.significance, nullptr);
  }
  a.timings.significance = secondsSince(t);
  a.timings.total = secondsSince(t0);
  return a;
}

}  // namespace ta
