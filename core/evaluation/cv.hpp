#pragma once
// Cross-validation protocols of docs/method.md#cross-validation: pooled, individual,
// leave-one-participant-out, and train-on-the-rest/test-on-these. Every probability is out-of-fold.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/forest/forest.hpp"
#include "core/learners/learner.hpp"

namespace ta {

enum class CvMode { Pooled, Individual, LeaveOneParticipantOut, HeldOutParticipants };

struct CvOptions {
  CvMode mode = CvMode::Pooled;
  int folds = 10;
  uint64_t seed = 1;  // fold assignment seed; the forest seed is forest.seed
  ForestOptions forest;
  LearnerChoice learner;  // the forest by default; the others run through learner_cv
  // Explicit fold per sample (e.g. emotion-stratified folds reused for the gesture recogniser
  // so fusion sees out-of-fold distributions from the same folds). Empty = stratify on labels.
  std::vector<int> foldOverride;
  std::vector<int> testParticipants;  // HeldOutParticipants: these are the test set
};

struct CvResult {
  std::vector<std::string> classes;
  std::vector<int> truth;         // per sample
  std::vector<int> decided;       // argmax of probabilities; -1 for samples not tested
  std::vector<int> fold;          // fold (or participant for LOPO) each sample was tested in
  std::vector<int> participant;   // per sample
  Eigen::MatrixXf probabilities;  // n x classes, out-of-fold vote fractions
  Eigen::MatrixXd confusion;      // counts, rows true, columns decided, summed over folds
  // Individual: the average over participants of their row-normalised confusion matrices
  // (rows with no samples skipped). Other modes: the row-normalised pooled confusion.
  Eigen::MatrixXd rowNormalised;
  double accuracy = 0;        // pooled/LOPO/held-out: overall; individual: mean over participants
  double pooledAccuracy = 0;  // over all tested samples, every mode
  std::vector<double> participantAccuracy;    // individual and LOPO: per participant (NaN if none)
  std::vector<double> precision, recall, f1;  // per class, from `confusion`
  double seconds = 0;
  std::vector<std::string> chosenParameters;  // learners other than the forest: per split
};

// Stratified k-fold: each stratum's samples shuffled (seeded) and dealt round-robin to folds.
std::vector<int> stratifiedFolds(const std::vector<int>& strata, int folds, uint64_t seed);

// Per participant: stratified folds within each participant's samples (for `individual`).
std::vector<int> stratifiedFoldsWithinGroups(const std::vector<int>& strata,
                                             const std::vector<int>& groups, int folds,
                                             uint64_t seed);

// The protocol, for messages: "pooled 10-fold cross-validation", "leave-one-participant-out", ...
std::string protocolName(const CvOptions& options);

// Why the protocol cannot run on these samples (a fold with nothing to train on or nothing to
// test, so some sample would never be tested), or "" when it can. The minimums: pooled k-fold,
// k labelled trials (one per fold); per-participant k-fold, k labelled trials of every participant
// that has any; leave-one-participant-out, 2 participants; held-out, a trial of a test participant
// and one of another participant. With explicit folds (foldOverride), 2 folds (per participant for
// the per-participant protocol). `participantIds` name the participants in the reason (their
// indices when empty).
std::string protocolUnavailable(const std::vector<int>& participants, const CvOptions& options,
                                const std::vector<std::string>& participantIds = {});

// Throws std::invalid_argument when protocolUnavailable(...) is not empty: callers check first
// and report the reason against their input.
CvResult crossValidate(const FeatureMatrix& x, const std::vector<int>& labels,
                       const std::vector<std::string>& classes,
                       const std::vector<int>& participants, const CvOptions& options,
                       Progress* progress = nullptr);

// The samples (rows of the per-sample vectors) of one participant, ascending.
std::vector<Eigen::Index> samplesOfParticipant(const CvResult& r, int participant);

// The result on one participant's samples only (in their order): the per-sample vectors and
// probabilities of those samples, with the confusion, accuracies and per-class scores recomputed.
// Every mode gives the participant's own row-normalised matrix (the individual mode's average
// over one participant is that participant's matrix). No sample of theirs: an empty result.
CvResult restrictToParticipant(const CvResult& r, int participant);

}  // namespace ta
