#include "core/evaluation/class_intervals.hpp"

#include <Eigen/Core>
#include <cmath>
#include <map>

#include "core/evaluation/analysis.hpp"
#include "core/evaluation/class_metrics.hpp"

namespace ta {
namespace {

// Each participant's confusion counts (rows true, columns decided), participants in increasing id.
std::vector<Eigen::MatrixXd> participantConfusions(const std::vector<int>& truth,
                                                   const std::vector<int>& decided,
                                                   const std::vector<int>& participant,
                                                   int classes) {
  std::map<int, size_t> slot;
  for (size_t i = 0; i < participant.size(); ++i)
    if (decided[i] >= 0) slot.emplace(participant[i], 0);
  size_t next = 0;
  for (auto& [id, index] : slot)
    index = next++;
  std::vector<Eigen::MatrixXd> out(slot.size(), Eigen::MatrixXd::Zero(classes, classes));
  for (size_t i = 0; i < truth.size(); ++i)
    if (decided[i] >= 0 && truth[i] >= 0 && truth[i] < classes && decided[i] < classes)
      out[slot.at(participant[i])](truth[i], decided[i]) += 1;
  return out;
}

// The draws of one metric of one class, NaN draws left out (as bootstrapOverParticipants does).
struct Draws {
  std::vector<std::vector<double>> precision, recall, f1;  // [class][resample]
  explicit Draws(size_t classes) : precision(classes), recall(classes), f1(classes) {}
  void add(const ClassMetrics& m) {
    for (size_t k = 0; k < precision.size(); ++k) {
      if (!std::isnan(m.precision[k])) precision[k].push_back(m.precision[k]);
      if (!std::isnan(m.recall[k])) recall[k].push_back(m.recall[k]);
      if (!std::isnan(m.f1[k])) f1[k].push_back(m.f1[k]);
    }
  }
};

Interval intervalOf(double estimate, const std::vector<double>& draws, double level) {
  const double tail = (1 - level) / 2;
  return {estimate, quantile(draws, tail), quantile(draws, 1 - tail)};
}

}  // namespace

ClassIntervals classIntervals(const std::string& key, const std::vector<std::string>& classes,
                              const std::vector<int>& truth, const std::vector<int>& decided,
                              const std::vector<int>& participant,
                              const BootstrapOptions& options) {
  ClassIntervals out;
  out.key = key;
  out.classes = classes;
  const int c = int(classes.size());
  const std::vector<Eigen::MatrixXd> people = participantConfusions(truth, decided, participant, c);
  const auto weighted = [&](const std::vector<double>& w) {
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(c, c);
    for (size_t p = 0; p < people.size(); ++p)
      if (w[p] > 0) sum += w[p] * people[p];
    return classMetrics(sum);
  };
  const ClassMetrics estimate = weighted(std::vector<double>(people.size(), 1.0));
  Draws draws{size_t(c)};
  for (int r = 0; r < options.resamples && !people.empty(); ++r)
    draws.add(weighted(bootstrapWeights(int(people.size()), r, options.seed)));
  for (size_t k = 0; k < size_t(c); ++k) {
    out.precision.push_back(intervalOf(estimate.precision[k], draws.precision[k], options.level));
    out.recall.push_back(intervalOf(estimate.recall[k], draws.recall[k], options.level));
    out.f1.push_back(intervalOf(estimate.f1[k], draws.f1[k], options.level));
  }
  return out;
}

std::vector<ClassIntervals> analysisClassIntervals(const Analysis& a,
                                                   const BootstrapOptions& options) {
  std::vector<ClassIntervals> out;
  if (options.resamples < 1) return out;
  const auto add = [&](const std::string& key, const std::vector<int>& truth,
                       const std::vector<int>& decided, const std::vector<int>& participant) {
    if (const RecogniserMetrics* r = a.explanation.recogniser(key))
      out.push_back(classIntervals(key, r->classes, truth, decided, participant, options));
  };
  if (a.affectPooled)
    add("affect_pooled", a.affectPooled->truth, a.affectPooled->decided,
        a.affectPooled->participant);
  if (a.affectIndividual)
    add("affect_individual", a.affectIndividual->truth, a.affectIndividual->decided,
        a.affectIndividual->participant);
  if (a.affectLopo)
    add("affect_lopo", a.affectLopo->truth, a.affectLopo->decided, a.affectLopo->participant);
  if (a.gesturePooled)
    add("gesture_pooled", a.gesturePooled->truth, a.gesturePooled->decided,
        a.gesturePooled->participant);
  if (a.sweep && !a.fusion.empty() && a.affectPooled)
    add("fused", a.fusion.truth, fuse(a.fusion, a.sweep->bestAlphaRecogniser).decided,
        a.affectPooled->participant);
  return out;
}

}  // namespace ta
