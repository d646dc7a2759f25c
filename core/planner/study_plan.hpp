#pragma once
// The study planner (docs/planner.md): on the digital twin, a sweep over the simulator's knobs a
// study designer chooses (participants, trials per emotion, sensor count). Each cell simulates a
// study, runs the pooled cross-validation of the affect and gesture recognisers and the fusion,
// and reports the accuracy with its bootstrap interval over participants, the interval's width,
// and the power of a paired test over participants to detect a given difference (fused beats
// direct by `difference`) at level `alpha`. A cell depends only on the options and its own
// knobs, so cells run anywhere, in any order, and merge into the same result bit for bit.
#include <cstdint>
#include <string>
#include <vector>

#include "core/evaluation/statistics.hpp"
#include "core/progress.hpp"

namespace ta {

struct PlanOptions {
  std::vector<int> participants = {10, 20, 30, 40, 50, 60};
  std::vector<double> trialScales = {1.0};  // the simulator's trials multiplier (1 = the paper's)
  std::vector<int> sensors = {56};
  int trees = 100;
  int folds = 10;
  uint64_t seed = 1;         // simulator, folds, forests and bootstrap of every cell
  double difference = 0.02;  // the difference the power is computed for (accuracy, 0.02 = 2 pts)
  double alpha = 0.05;       // the significance level of that test
  int resamples = 1000;      // bootstrap resamples of each cell's interval
  int threads = 0;           // results do not depend on it
};

// One point of the sweep.
struct PlanCell {
  int index = 0;  // position in planCells(): participants vary fastest, then scale, then sensors
  int participants = 0;
  double trialScale = 1;
  int sensors = 56;
};

struct PlanCellResult {
  PlanCell cell;
  int samples = 0;              // labelled trials analysed
  double trialsPerEmotion = 0;  // per participant and emotion, on average
  Interval accuracy;            // affect pooled, bootstrap over participants
  Interval fusedAccuracy;       // fused with RF gestures at the best alpha
  double bestAlpha = 1;
  Interval fusedMinusDirect;  // paired, over participants (accuracy points as fractions)
  double differenceSd = 0;    // sd over participants of fused - direct
  double power = 0;           // pairedPower(options.difference, differenceSd, n, alpha)
};

// Every cell of the sweep in a fixed order. Throws InputError for an empty or invalid sweep.
std::vector<PlanCell> planCells(const PlanOptions& options);

// One cell: simulate, analyse, summarise. Progress: one step per tree.
PlanCellResult runPlanCell(const PlanOptions& options, const PlanCell& cell,
                           Progress* progress = nullptr);

// The trees one cell trains (its progress total).
int64_t planCellTrees(const PlanOptions& options);

// "--cells K/N": the cells of part K (1-based) of N: those with index % N == K - 1.
std::vector<PlanCell> cellsOfPart(const std::vector<PlanCell>& cells, int part, int parts);

}  // namespace ta
