#pragma once
// Paired comparisons of the analysis against a second run on the same participants
// (docs/report.md#intervals-and-tests): another emotion subset, retrained on its own trials (the
// paper's separate subset classifiers), or another learner on the same folds. Each run is one
// more cross-validation of the pooled protocol; the comparisons pair the participants' accuracies.
#include <vector>

#include "core/evaluation/cv.hpp"
#include "core/evaluation/significance.hpp"

namespace ta {

struct Analysis;
struct Study;

// Per participant 0..participants-1: the accuracy of r's decisions on its tested samples, counting
// only the samples k with keep[k] when `keep` is given; NaN for a participant with none.
std::vector<double> accuracyByParticipant(const CvResult& r, int participants,
                                          const std::vector<bool>* keep = nullptr);

// The pooled-accuracy interval of `r` over its participants (named `key`, `name`) and its paired
// comparisons: "NAME vs BASE" (each on its own samples) and, when the two runs share only some
// trials, "NAME vs BASE, same trials". sampleTrial maps each run's samples to study trials.
struct VersusRun {
  std::string key, name;
  const CvResult* result = nullptr;
  const std::vector<int>* sampleTrial = nullptr;
};
// The per-participant accuracies one comparison paired (a = the other run, b = the base; NaN for
// a participant without samples in either): what the GUI's paired chart draws.
struct VersusPairs {
  std::string comparison;  // PairedComparison::name
  std::vector<double> a, b;
};
// `pairs`, when given, receives one entry per comparison appended to out.comparisons.
void addVersusComparison(const VersusRun& other, const VersusRun& base, int participants,
                         const SignificanceOptions& options, Significance& out,
                         std::vector<VersusPairs>* pairs = nullptr);

// Runs what options.versusSubset and options.versusLearner ask for (one cross-validation each)
// and appends their intervals and comparisons to `out`. Progress: the trees, when each run is
// done. Throws InputError naming the option when the run cannot be made on this study.
void addVersusRuns(const Study& study, const Analysis& analysis, const SignificanceOptions& options,
                   Significance& out, Progress* progress,
                   std::vector<VersusPairs>* pairs = nullptr);

// The number of extra cross-validations options ask for.
int versusRuns(const SignificanceOptions& options);

}  // namespace ta
