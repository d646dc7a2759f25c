#include "core/planner/study_plan.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/evaluation/analysis.hpp"
#include "core/simulator/simulator.hpp"

namespace ta {

std::vector<PlanCell> planCells(const PlanOptions& o) {
  if (o.participants.empty() || o.trialScales.empty() || o.sensors.empty())
    throw InputError("plan", "the sweep needs at least one value of every knob");
  for (int p : o.participants)
    if (p < 2) throw InputError("--participants", "at least 2 participants per cell expected");
  for (double s : o.trialScales)
    if (!(s > 0)) throw InputError("--trial-scales", "a positive trials multiplier expected");
  for (int s : o.sensors)
    if (s < 1) throw InputError("--sensors", "at least 1 sensor expected");
  std::vector<PlanCell> cells;
  for (int sensors : o.sensors)
    for (double scale : o.trialScales)
      for (int participants : o.participants)
        cells.push_back({int(cells.size()), participants, scale, sensors});
  return cells;
}

std::vector<PlanCell> cellsOfPart(const std::vector<PlanCell>& cells, int part, int parts) {
  if (parts < 1 || part < 1 || part > parts)
    throw InputError("--cells", "K/N with 1 <= K <= N expected");
  std::vector<PlanCell> out;
  for (const PlanCell& c : cells)
    if (c.index % parts == part - 1) out.push_back(c);
  return out;
}

namespace {

AnalysisOptions cellAnalysis(const PlanOptions& o) {
  AnalysisOptions a;
  a.forest.trees = o.trees;
  a.forest.seed = o.seed;
  a.forest.threads = o.threads;
  a.features.threads = o.threads;
  a.folds = o.folds;
  a.seed = o.seed;
  a.individual = false;
  a.significance.bootstrap.resamples = o.resamples;
  a.significance.bootstrap.seed = o.seed;
  a.significance.paired.bootstrap = a.significance.bootstrap;
  return a;
}

}  // namespace

int64_t planCellTrees(const PlanOptions& o) {
  return 2 * int64_t(o.folds) * o.trees;  // affect and gesture pooled CVs
}

PlanCellResult runPlanCell(const PlanOptions& o, const PlanCell& cell, Progress* progress) {
  SimulatorOptions sim;
  sim.seed = o.seed;
  sim.participants = cell.participants;
  sim.scale = cell.trialScale;
  sim.sensorCount = cell.sensors;
  sim.threads = o.threads;
  const Study study = simulateStudy(sim);
  const Analysis a = analyzeStudy(study, cellAnalysis(o), progress);

  PlanCellResult r;
  r.cell = cell;
  r.samples = int(a.sampleTrial.size());
  r.trialsPerEmotion =
      double(r.samples) / double(cell.participants * std::max<size_t>(1, a.emotions.size()));
  const Significance& s = a.significance;
  if (const Interval* i = s.find("affect_pooled")) r.accuracy = *i;
  if (const Interval* i = s.find("fused_rf_gestures")) r.fusedAccuracy = *i;
  if (a.sweep) r.bestAlpha = a.sweep->bestAlphaRecogniser;
  for (const PairedComparison& c : s.comparisons)
    if (c.name == "fused (RF gestures) vs direct") {
      r.fusedMinusDirect = c.difference;
      r.fusedMinusDirect.estimate = c.meanDifference;
      r.differenceSd = c.sdDifference;
      r.power = pairedPower(o.difference, c.sdDifference, c.participants, o.alpha);
    }
  return r;
}

}  // namespace ta
