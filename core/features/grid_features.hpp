#pragma once
// Features for dense pressure grids (HAART's 10x10), in the spirit of Cang et al. (ICMI 2015):
// per-frame series (frame sum, contact area, max taxel, pressure centroid x/y and its motion, ...)
// each summarised with the 8 signal features of docs/method.md#features, plus contact-rhythm,
// spectral, footprint and location features. docs/haart.md lists every column and why it is there.
//
// FeatureSet::Grid and FeatureSet::PaperAndGrid in core/features/features.hpp dispatch here. The
// functions also work on a study without a grid layout (a single row of channels is taken as a 1 x
// N grid).
#include <string>
#include <vector>

#include "core/features/features.hpp"
#include "core/study.hpp"

namespace ta {

// A taxel counts as "in contact" above this pressure (1023 - count). An untouched HAART grid reads
// 0..5 and the heaviest fur covers add up to ~15 at rest, so 15 separates touch from noise.
inline constexpr float kContactThreshold = 15.0f;

// Number of grid-feature columns for this study (constant for a study and options).
int gridFeatureCount(const Study& study, const FeatureOptions& options);

// Column names, in the order appendGridFeatures writes them, e.g. "grid_sum_mean".
std::vector<std::string> gridFeatureNames(const Study& study, const FeatureOptions& options);

// Writes gridFeatureCount(study, options) floats for one trial to out[0..count). Thread-safe:
// keeps no state between calls beyond thread-local scratch.
void appendGridFeatures(const Trial& trial, const Study& study, const FeatureOptions& options,
                        float* out);

// Grid geometry used by the features: rows x cols, channel = row * cols + col.
struct GridShape {
  int rows = 1;
  int cols = 1;
};
GridShape gridShapeOf(const Study& study);

}  // namespace ta
