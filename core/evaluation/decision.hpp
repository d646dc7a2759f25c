#pragma once
// Decision rules on out-of-fold probabilities (argmax and minimum expected loss,
// docs/method.md#decision-rules) and emotion subsets (positive valence only, high arousal only,
// arbitrary lists).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/evaluation/losses.hpp"
#include "core/features/features.hpp"
#include "core/study.hpp"

namespace ta {

enum class DecisionRule {
  Argmax,               // argmax_i P(e_i | x); ties: lowest class
  MinimumExpectedLoss,  // argmin_j sum_i L(e_j; e_i) P(e_i | x); ties: lowest class
};

struct DecisionOptions {
  DecisionRule rule = DecisionRule::Argmax;
  std::string lossKey =
      "LD";  // the loss minimised by MinimumExpectedLoss (a grid key or a user loss)
};

// Decisions for every row of `probabilities` (n x C). `loss` is C x C, rows true, columns decided
// (only used by MinimumExpectedLoss). Rows that are all zero (untested samples) give -1.
std::vector<int> decide(const Eigen::MatrixXf& probabilities, DecisionRule rule,
                        const Eigen::MatrixXd& loss = {});

// Counts, rows true, columns decided; samples with decided < 0 or truth < 0 are skipped.
Eigen::MatrixXd confusionFromDecisions(const std::vector<int>& truth,
                                       const std::vector<int>& decided, int classCount);

double accuracyOf(const std::vector<int>& truth, const std::vector<int>& decided);

// One decision rule evaluated under every loss.
struct DecisionEvaluation {
  DecisionRule rule = DecisionRule::Argmax;
  std::string lossKey;  // the loss the rule minimised ("" for argmax)
  std::vector<int> decided;
  Eigen::MatrixXd confusion;
  double accuracy = 0;
  std::vector<LossTable> tables;  // one per loss given to evaluateDecision
};
DecisionEvaluation evaluateDecision(const Eigen::MatrixXf& probabilities,
                                    const std::vector<int>& truth, const DecisionOptions& options,
                                    const std::vector<Loss>& losses);

// A subset of a study's emotions. Empty `emotions` = all of them.
struct EmotionSubset {
  std::string name;           // e.g. "positive valence", shown in reports
  std::vector<int> emotions;  // indices into Study::emotions, ascending
  bool all() const { return emotions.empty(); }
};
EmotionSubset allEmotions();
EmotionSubset positiveValence(const std::vector<Emotion>& emotions);
EmotionSubset negativeValence(const std::vector<Emotion>& emotions);
EmotionSubset highArousal(const std::vector<Emotion>& emotions);
EmotionSubset lowArousal(const std::vector<Emotion>& emotions);
// "all", "positive-valence", "negative-valence", "high-arousal", "low-arousal", or a comma list
// of emotion codes/names ("e1,e3,pleased"). Throws InputError(where = "--subset") otherwise.
EmotionSubset parseEmotionSubset(const std::string& spec, const std::vector<Emotion>& emotions);

// The samples and classes of a subset, for retraining on it (the paper ran separate classifiers).
struct SubsetSelection {
  std::vector<int> trials;           // study trial index of each selected sample
  std::vector<int> labels;           // emotion label remapped to 0..classes-1
  std::vector<int> gestureLabels;    // the trial's gesture (study index, -1 if none)
  std::vector<int> participants;     // per selected sample
  std::vector<int> classEmotion;     // class k -> study emotion index
  std::vector<std::string> classes;  // emotion codes of the classes
  std::vector<Emotion> emotions;     // the subset's emotions, in class order
};
// Trials without an emotion label are never selected.
SubsetSelection selectEmotionSubset(const Study& study, const EmotionSubset& subset);

// Rows `rows` of x, in that order.
FeatureMatrix selectRows(const FeatureMatrix& x, const std::vector<int>& rows);

}  // namespace ta
