#include "core/evaluation/analysis.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "core/error.hpp"

namespace ta {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void checkCancelled(const Progress* progress) {
  if (progress && progress->cancelled()) throw Cancelled();
}

// Runs one stage (a crossValidate call) with its own Progress and mirrors it into the caller's:
// the caller's total is set once up front over all stages, whatever the engine does with totals,
// and a cancel request is forwarded into the stage.
class StageProgress {
 public:
  StageProgress(Progress* outer, int64_t planned) : outer_(outer), planned_(planned) {
    if (!outer_) return;
    base_ = outer_->done.load();
    watcher_ = std::thread([this] {
      std::unique_lock lock(mutex_);
      while (!stop_) {
        mirror();
        wake_.wait_for(lock, std::chrono::milliseconds(20));
      }
    });
  }
  ~StageProgress() {
    if (!outer_) return;
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    watcher_.join();
    // A finished stage counts whole (the engine may train fewer forests than planned, e.g. a
    // participant with fewer samples than folds); a cancelled one keeps what it did.
    if (std::uncaught_exceptions() == uncaught_)
      outer_->done.store(base_ + planned_);
    else
      mirror();
  }
  StageProgress(const StageProgress&) = delete;
  StageProgress& operator=(const StageProgress&) = delete;
  Progress* get() { return outer_ ? &stage_ : nullptr; }

 private:
  void mirror() {
    if (outer_->cancelled()) stage_.cancelRequested.store(true);
    outer_->done.store(base_ + std::min(stage_.done.load(), planned_));
  }

  Progress* outer_;
  int64_t planned_;
  int64_t base_ = 0;
  int uncaught_ = std::uncaught_exceptions();
  Progress stage_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread watcher_;
};

struct Plan {
  SubsetSelection selection;
  bool affect = false, gestures = false, individual = false, lopo = false;
  int participantsWithSamples = 0;
  std::string affectAbsent, gestureAbsent, individualAbsent, lopoAbsent;
};

void planLopo(Plan& plan, const AnalysisOptions& options, const Study& study) {
  if (!plan.affect) {
    plan.lopoAbsent = plan.affectAbsent;
  } else if (!options.explain.lopo) {
    plan.lopoAbsent = "leave-one-participant-out was not requested";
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

AffectGridResults gridResults(const Analysis& a, const AnalysisOptions& options,
                              const std::vector<int>& classEmotion, const Study& study) {
  AffectGridResults g;
  for (const Loss& loss : gridLosses(study.emotions))
    g.losses.push_back(restrictLoss(loss, classEmotion));
  const int c = int(classEmotion.size());
  for (const Loss& extra : options.extraLosses) {
    if (extra.matrix.rows() == c && extra.matrix.cols() == c) {
      g.losses.push_back(extra);
    } else if (extra.matrix.rows() == int(study.emotions.size()) &&
               extra.matrix.cols() == int(study.emotions.size())) {
      g.losses.push_back(restrictLoss(extra, classEmotion));  // a full 9x9 loss on a subset
    } else {
      throw InputError(extra.key, "loss matrix is " + std::to_string(extra.matrix.rows()) + "x" +
                                      std::to_string(extra.matrix.cols()) + ", expected " +
                                      std::to_string(c) + "x" + std::to_string(c));
    }
  }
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
  g.chosen = evaluateDecision(pooled.probabilities, pooled.truth, options.decision, g.losses);
  return g;
}

// Every part of the analysis stands on the pooled cross-validation (affect, or gestures in a
// gesture-only study): a study too small for it cannot be analysed.
void checkPooledProtocol(const Study& study, const AnalysisOptions& options, const Plan& plan) {
  if (!plan.affect && !plan.gestures) return;
  CvOptions cv;
  cv.mode = CvMode::Pooled;
  cv.folds = options.folds;
  if (const std::string why = protocolUnavailable(plan.selection.participants, cv); !why.empty())
    throw InputError(study.name, why);
}

// Leave-one-participant-out and the importance forests, after the recognisers.
void explainStages(Analysis& a, const Study& study, const FeatureMatrix& x, const Plan& plan,
                   Progress* progress) {
  const AnalysisOptions& options = a.options;
  a.affectLopoAbsentReason = plan.lopoAbsent;
  if (plan.lopo) {
    const auto t = Clock::now();
    CvOptions cv;
    cv.mode = CvMode::LeaveOneParticipantOut;
    cv.seed = options.seed;
    cv.forest = options.forest;
    {
      StageProgress stage(progress, int64_t(plan.participantsWithSamples) * options.forest.trees);
      a.affectLopo = crossValidate(x, plan.selection.labels, plan.selection.classes,
                                   plan.selection.participants, cv, stage.get());
    }
    a.timings.affectLopo = since(t);
    checkCancelled(progress);
  }
  const CvResult* pooled = a.affectPooled    ? &*a.affectPooled
                           : a.gesturePooled ? &*a.gesturePooled
                                             : nullptr;
  if (!pooled) return;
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
  in.fold = pooled->fold;
  in.participants = &plan.selection.participants;
  in.participantCount = int(study.participants.size());
  {
    StageProgress stage(
        progress, plannedImportanceTrees(options.folds, plan.participantsWithSamples, plan.affect,
                                         plan.gestures, options.explain));
    addImportance(a.explanation, in, options.forest, options.explain, stage.get());
  }
  a.timings.importance = since(t);
  checkCancelled(progress);
}

}  // namespace

int64_t plannedTrees(const Study& study, const AnalysisOptions& options) {
  const Plan plan = makePlan(study, options);
  const int64_t perCv = int64_t(options.folds) * options.forest.trees;
  int64_t trees = 0;
  if (plan.affect) trees += perCv;
  if (plan.individual) trees += perCv * plan.participantsWithSamples;
  if (plan.gestures) trees += perCv;
  if (plan.lopo) trees += int64_t(plan.participantsWithSamples) * options.forest.trees;
  trees += plannedImportanceTrees(options.folds, plan.participantsWithSamples, plan.affect,
                                  plan.gestures, options.explain);
  return trees;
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
  a.timings.features = since(t);
  checkCancelled(progress);

  CvOptions cv;
  cv.folds = options.folds;
  cv.seed = options.seed;
  cv.forest = options.forest;
  if (plan.affect) {
    t = Clock::now();
    cv.mode = CvMode::Pooled;
    {
      StageProgress stage(progress, perCv);
      a.affectPooled = crossValidate(x, plan.selection.labels, plan.selection.classes,
                                     plan.selection.participants, cv, stage.get());
    }
    a.timings.affectPooled = since(t);
    checkCancelled(progress);
  }
  if (plan.individual) {
    t = Clock::now();
    cv.mode = CvMode::Individual;
    {
      StageProgress stage(progress, perCv * plan.participantsWithSamples);
      a.affectIndividual = crossValidate(x, plan.selection.labels, plan.selection.classes,
                                         plan.selection.participants, cv, stage.get());
    }
    a.timings.affectIndividual = since(t);
    checkCancelled(progress);
  }
  if (plan.gestures) {
    t = Clock::now();
    cv.mode = CvMode::Pooled;
    // Same folds as the affect recogniser, so both distributions of a sample are out-of-fold.
    if (a.affectPooled) cv.foldOverride = a.affectPooled->fold;
    {
      StageProgress stage(progress, perCv);
      a.gesturePooled = crossValidate(x, plan.selection.gestureLabels, study.gestures,
                                      plan.selection.participants, cv, stage.get());
    }
    a.timings.gesturePooled = since(t);
    a.topGestureConfusions = topConfusions(*a.gesturePooled, options.topGestureConfusions);
    checkCancelled(progress);
  }

  explainStages(a, study, x, plan, progress);

  t = Clock::now();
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
  a.timings.evaluation = since(t);
  a.timings.total = since(t0);
  return a;
}

}  // namespace ta
