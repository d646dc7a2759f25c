#pragma once
// Choosing a recognition pipeline (feature set, windowing, trees, mtry) by cross-validation inside
// the training participants only, and the three HAART evaluations built on it: held-out
// participants (the Touch Challenge '15 split), leave-one-participant-out, pooled k-fold.
//
// A pipeline may cut each trial into overlapping windows: every window becomes a training row with
// its trial's label, and a tested trial's distribution is the mean of its windows' vote fractions.
// Windows of one trial always stay on the same side of a split.
#include <Eigen/Core>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/features/features.hpp"
#include "core/forest/forest.hpp"
#include "core/learners/learner.hpp"
#include "core/progress.hpp"
#include "core/study.hpp"
#include "core/temporal/temporal_model.hpp"

namespace ta {

struct PipelineConfig {
  FeatureSet features = FeatureSet::Grid;
  double windowSeconds = 0;  // 0 = one feature row per whole trial
  double hopSeconds = 0;     // window step; 0 = half the window
  int trees = 300;
  double mtryFactor = 1.0;  // mtry = round(mtryFactor * sqrt(p)), clamped to 1..p
  // The learner(s): one, or several whose probabilities are averaged (an ensemble). The forest
  // uses trees and mtryFactor; the others their params (no inner tuning: the candidates are).
  std::vector<LearnerKind> learners = {LearnerKind::Forest};
  HyperParameters params;
  // The temporal model on the raw frames (core/temporal/) as one more member, on whole trials;
  // alone when learners is empty.
  bool temporal = false;
  RocketOptions rocket;
  std::string describe() const;  // e.g. "grid, 2 s windows (1 s hop), 300 trees, mtry 12"
  int mtryFor(int featureCount) const;
  int members() const { return int(learners.size()) + (temporal ? 1 : 0); }
};

// Feature rows of every window of every trial for one (feature set, windowing).
struct WindowedFeatures {
  FeatureMatrix x;
  std::vector<int> trialOfRow;
  std::vector<std::vector<int>> rowsOfTrial;
  std::vector<std::string> names;
  // Every trial's per-frame channels, for a pipeline with the temporal model (else null).
  const std::vector<ChannelSeries>* series = nullptr;
};
WindowedFeatures windowedFeatures(const Study& study, FeatureSet set, double windowSeconds,
                                  double hopSeconds, const FeatureOptions& base = {});

// Computes each (feature set, windowing) once and shares it between candidates and evaluations.
class FeatureCache {
 public:
  FeatureCache(const Study& study, FeatureOptions base = {}) : study_(study), base_(base) {}
  const WindowedFeatures& get(const PipelineConfig& config);

 private:
  const Study& study_;
  FeatureOptions base_;
  std::vector<ChannelSeries> series_;  // computed on the first temporal pipeline
  bool haveSeries_ = false;
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<WindowedFeatures>> cache_;
};

// Trains on the windows of trainTrials and returns one row of class probabilities per test trial
// (the mean of its windows' vote fractions; with the temporal model, the mean of that and the
// temporal model's probabilities, weighted by the members).
Eigen::MatrixXf trainAndPredict(const WindowedFeatures& features, const std::vector<int>& labels,
                                int classCount, const std::vector<int>& trainTrials,
                                const std::vector<int>& testTrials, const PipelineConfig& config,
                                uint64_t seed, int threads, Progress* progress = nullptr);

struct ModelSelectionOptions {
  std::vector<FeatureSet> featureSets = {FeatureSet::Paper, FeatureSet::Grid,
                                         FeatureSet::PaperAndGrid};
  std::vector<double> windowSeconds = {0.0, 2.0};
  std::vector<int> trees = {300};
  std::vector<double> mtryFactors = {1.0, 2.0};
  // Candidates beside the forests (each with the feature sets and windows above): one learner
  // with fixed hyper-parameters, or an ensemble (docs/learners.md).
  struct Extra {
    std::vector<LearnerKind> learners;
    HyperParameters params;
    bool temporal = false;  // with the temporal model (alone: tried once, on whole trials)
    RocketOptions rocket;
  };
  std::vector<Extra> extras;
  bool forestGrid = true;  // false: only the extras (trees and mtry still serve their forests)
  uint64_t seed = 1;
  int threads = 0;
};

struct CandidateScore {
  PipelineConfig config;
  double accuracy = 0;                      // over every inner held-out trial
  std::vector<double> participantAccuracy;  // per inner fold (training participant)
};

struct ModelSelection {
  std::vector<CandidateScore> candidates;  // in the order tried
  int bestIndex = -1;                      // highest accuracy; ties: first tried (simplest)
  const PipelineConfig& best() const { return candidates.at(size_t(bestIndex)).config; }
};

// Leave-one-participant-out over the participants of trainTrials only, for every candidate of
// the grid. Nothing outside trainTrials is read.
ModelSelection selectModel(const Study& study, const std::vector<int>& labels, int classCount,
                           const std::vector<int>& trainTrials,
                           const ModelSelectionOptions& options, FeatureCache& cache,
                           Progress* progress = nullptr);

// Trial-level out-of-sample results of one evaluation.
struct Evaluation {
  std::string name;
  std::string config;  // PipelineConfig::describe()
  std::vector<std::string> classes;
  std::vector<int> trials;          // tested trial indices
  std::vector<int> truth, decided;  // per tested trial
  Eigen::MatrixXf probabilities;    // per tested trial
  Eigen::MatrixXd confusion;        // rows true, columns decided
  double accuracy = 0;
  std::vector<double> recall;  // per class (NaN without samples)
  // condition name -> value -> {correct, total}, e.g. "cover" -> "fur" -> {40, 60}
  std::map<std::string, std::map<std::string, std::pair<int, int>>> byCondition;
  std::map<std::string, std::pair<int, int>> byParticipant;  // id -> {correct, total}
  double seconds = 0;
};

Evaluation summarizeEvaluation(const Study& study, const std::vector<std::string>& classes,
                               const std::vector<int>& labels, const std::vector<int>& trials,
                               const Eigen::MatrixXf& probabilities);

// Train on every trial not of testParticipants (participant indices), test once on theirs.
Evaluation evaluateHeldOut(const Study& study, const std::vector<int>& labels,
                           const std::vector<std::string>& classes,
                           const std::vector<int>& testParticipants, const PipelineConfig& config,
                           FeatureCache& cache, uint64_t seed, int threads,
                           Progress* progress = nullptr);
Evaluation evaluateLopo(const Study& study, const std::vector<int>& labels,
                        const std::vector<std::string>& classes, const PipelineConfig& config,
                        FeatureCache& cache, uint64_t seed, int threads,
                        Progress* progress = nullptr);
// Stratified k-fold over trials (all windows of a trial in its fold).
Evaluation evaluatePooled(const Study& study, const std::vector<int>& labels,
                          const std::vector<std::string>& classes, const PipelineConfig& config,
                          int folds, FeatureCache& cache, uint64_t seed, int threads,
                          Progress* progress = nullptr);

}  // namespace ta
