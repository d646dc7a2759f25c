#pragma once
// The feature table that ../shared/bench reads: one row per trial with
// participant, emotion, gesture, fold, fold_gesture, pfold, pfold_gesture, f0..f{p-1}.
// The fold columns are the ones `touchaffect cv` uses with the same --folds/--seed, so the peers
// (ranger, scikit-learn) run on exactly our features and folds.
#include <string>
#include <vector>

#include "core/features/features.hpp"
#include "core/study.hpp"

namespace ta::io {

struct FeatureTable {
  std::vector<int> participant, emotion, gesture;  // -1 = unlabelled
  std::vector<int> fold, foldGesture;              // pooled CV folds (stratified on the label)
  std::vector<int> pfold, pfoldGesture;            // within-participant folds
  FeatureMatrix x;
  int rows() const { return int(participant.size()); }
};

// Features of every trial plus the fold assignments cv uses (stratifiedFolds on emotion and on
// gesture; stratifiedFoldsWithinGroups per participant), for `folds` and `seed`.
FeatureTable featureTable(const Study& study, const FeatureMatrix& x, int folds, uint64_t seed);

// CSV text; floats with 9 significant digits (exact round trip of float32).
std::string featuresCsv(const FeatureTable& table);
void writeFeaturesCsv(const std::string& path, const FeatureTable& table);  // atomic

// Reads a table in that layout (any column order; feature columns are those named f<digits>, in
// numeric order; fold columns may be missing and are then -1). InputError names file:line and
// column for anything malformed.
FeatureTable readFeaturesCsv(const std::string& path);
// The fold column of that name ("fold", "fold_gesture", "pfold", "pfold_gesture").
const std::vector<int>& foldColumn(const FeatureTable& table, const std::string& name,
                                   const std::string& source);

}  // namespace ta::io
