#include "core/evaluation/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/random.hpp"

namespace ta {
namespace {

using Clock = std::chrono::steady_clock;

// The confusion counts of each participant's tested samples.
std::vector<Eigen::MatrixXd> perParticipantConfusion(const CvResult& r, int classes,
                                                     const std::vector<int>& people) {
  std::map<int, size_t> slot;
  for (size_t k = 0; k < people.size(); ++k)
    slot[people[k]] = k;
  std::vector<Eigen::MatrixXd> out(people.size(), Eigen::MatrixXd::Zero(classes, classes));
  for (size_t i = 0; i < r.truth.size(); ++i)
    if (r.decided[i] >= 0) out[slot.at(r.participant[i])](r.truth[i], r.decided[i]) += 1;
  return out;
}

double accuracyOf(const Eigen::MatrixXd& c) {
  const double n = c.sum();
  return n > 0 ? c.trace() / n : std::nan("");
}

double macroF1Of(const Eigen::MatrixXd& c) {
  double sum = 0;
  int counted = 0;
  for (Eigen::Index k = 0; k < c.rows(); ++k) {
    const double actual = c.row(k).sum();
    if (actual <= 0) continue;  // classes without samples stay out, as scikit-learn's labels=
    const double predicted = c.col(k).sum();
    const double pr = predicted > 0 ? c(k, k) / predicted : 0, rc = c(k, k) / actual;
    sum += pr + rc > 0 ? 2 * pr * rc / (pr + rc) : 0;
    ++counted;
  }
  return counted ? sum / counted : std::nan("");
}

struct Metrics {
  double accuracy, macroF1;
  std::vector<double> losses;
};

Metrics metricsOf(const Eigen::MatrixXd& c, const std::vector<Loss>& losses) {
  Metrics m{accuracyOf(c), macroF1Of(c), {}};
  const RowDistribution d = rowNormalise(c);
  for (const Loss& loss : losses)
    m.losses.push_back(expectedLoss(d, loss.matrix).average);
  return m;
}

double percentile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const size_t lo = size_t(std::floor(pos)), hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

// Percentile intervals (2.5%, 97.5%) of the metrics over bootstrap resamples of participants.
void bootstrapIntervals(const std::vector<Eigen::MatrixXd>& perParticipant,
                        const std::vector<Loss>& losses, int resamples, uint64_t seed,
                        LearnerComparison& out) {
  Eigen::MatrixXd total = Eigen::MatrixXd::Zero(perParticipant[0].rows(), perParticipant[0].cols());
  for (const auto& c : perParticipant)
    total += c;
  const Metrics point = metricsOf(total, losses);
  std::vector<double> acc, f1;
  std::vector<std::vector<double>> loss(losses.size());
  Rng rng(seed);
  const uint32_t n = uint32_t(perParticipant.size());
  for (int b = 0; b < resamples; ++b) {
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(total.rows(), total.cols());
    for (uint32_t k = 0; k < n; ++k)
      c += perParticipant[rng.below(n)];
    const Metrics m = metricsOf(c, losses);
    acc.push_back(m.accuracy);
    f1.push_back(m.macroF1);
    for (size_t l = 0; l < losses.size(); ++l)
      loss[l].push_back(m.losses[l]);
  }
  auto interval = [](double v, const std::vector<double>& s) {
    return Interval{v, percentile(s, 0.025), percentile(s, 0.975)};
  };
  out.accuracy = interval(point.accuracy, acc);
  out.macroF1 = interval(point.macroF1, f1);
  for (size_t l = 0; l < losses.size(); ++l)
    out.expectedLoss.push_back(interval(point.losses[l], loss[l]));
}

// Two-sided paired sign-flip test of the mean difference: exact over all 2^n flips for n <= 16,
// else `permutations` random flips (seeded), counting the observed one.
double signFlipPValue(const std::vector<double>& d, int permutations, uint64_t seed) {
  const size_t n = d.size();
  if (n == 0) return 1.0;
  double observed = 0;
  for (double v : d)
    observed += v;
  observed = std::abs(observed);
  const double eps = 1e-12 * std::max(1.0, observed);
  int64_t extreme = 0, total = 0;
  if (n <= 16) {
    for (uint32_t mask = 0; mask < (1u << n); ++mask) {
      double s = 0;
      for (size_t k = 0; k < n; ++k)
        s += (mask >> k & 1u) ? -d[k] : d[k];
      extreme += std::abs(s) >= observed - eps;
      ++total;
    }
    return double(extreme) / double(total);
  }
  Rng rng(seed);
  for (int p = 0; p < permutations; ++p) {
    double s = 0;
    for (size_t k = 0; k < n; ++k)
      s += rng.below(2) ? -d[k] : d[k];
    extreme += std::abs(s) >= observed - eps;
  }
  return double(extreme + 1) / double(permutations + 1);
}

void timeFullFit(const FeatureMatrix& x, const std::vector<int>& labels, int classes,
                 const std::vector<int>& participants, const CvOptions& cv,
                 LearnerComparison& out) {
  auto t = Clock::now();
  const FittedLearner fitted =
      fitLearner(x, labels, classes, participants, cv.learner, cv.forest, cv.forest.seed,
                 cv.learner.isForest() ? cv.forest.threads : 1);
  out.trainSeconds = secondsSince(t);
  t = Clock::now();
  (void)fitted.model->predictProbabilities(x);
  out.predictSeconds = secondsSince(t);
}

}  // namespace

CompareProblem compareProblem(const Study& study, const FeatureMatrix& trialFeatures, bool emotion,
                              const std::string& source) {
  if (emotion && study.emotions.empty())
    throw InputError(source, "the study has no emotion labels; try --label gesture");
  if (!emotion && study.gestures.empty()) throw InputError(source, "no gesture labels");
  if (trialFeatures.rows() != Eigen::Index(study.trials.size()))
    throw std::invalid_argument("compareProblem: one feature row per trial");
  CompareProblem p;
  std::vector<int> rows;
  for (size_t i = 0; i < study.trials.size(); ++i) {
    const int l = emotion ? study.trials[i].emotion : study.trials[i].gesture;
    if (l < 0) continue;
    rows.push_back(int(i));
    p.labels.push_back(l);
    p.participants.push_back(study.trials[i].participant);
  }
  if (rows.empty())
    throw InputError(
        source, std::string("no trials with a ") + (emotion ? "emotion" : "gesture") + " label");
  p.x.resize(Eigen::Index(rows.size()), trialFeatures.cols());
  for (size_t i = 0; i < rows.size(); ++i)
    p.x.row(Eigen::Index(i)) = trialFeatures.row(rows[i]);
  if (emotion) {
    for (const Emotion& e : study.emotions)
      p.classes.push_back(e.name);
    if (study.emotionsOnAffectGrid) p.losses = gridLosses(study.emotions);
  } else {
    p.classes = study.gestures;
  }
  return p;
}

Comparison compareLearners(const FeatureMatrix& x, const std::vector<int>& labels,
                           const std::vector<std::string>& classes,
                           const std::vector<int>& participants, const CompareOptions& options,
                           Progress* progress) {
  if (options.learners.empty()) throw std::invalid_argument("compareLearners: no learners");
  Comparison out;
  for (const Loss& l : options.losses)
    out.lossKeys.push_back(l.key);
  std::vector<double> referenceAccuracy;
  for (LearnerKind kind : options.learners) {
    if (progress)
      progress->beginStage(int(out.learners.size()) + 1, int(options.learners.size()),
                           learnerName(kind), 0);
    LearnerComparison lc;
    lc.kind = kind;
    CvOptions cv = options.cv;
    cv.learner.kind = kind;
    lc.description = cv.learner.describe(cv.forest);
    lc.cv = crossValidate(x, labels, classes, participants, cv, progress);
    std::vector<int> people;
    for (size_t i = 0; i < labels.size(); ++i)
      if (lc.cv.decided[i] >= 0) people.push_back(participants[i]);
    std::sort(people.begin(), people.end());
    people.erase(std::unique(people.begin(), people.end()), people.end());
    const auto perParticipant = perParticipantConfusion(lc.cv, int(classes.size()), people);
    out.participants = int(people.size());
    bootstrapIntervals(perParticipant, options.losses, options.bootstrap,
                       deriveSeed(options.seed, 0xb007u), lc);
    std::vector<double> accuracy;
    for (const auto& c : perParticipant)
      accuracy.push_back(accuracyOf(c));
    if (referenceAccuracy.empty()) {
      referenceAccuracy = accuracy;
    } else {
      std::vector<double> d;
      for (size_t k = 0; k < accuracy.size(); ++k)
        d.push_back(accuracy[k] - referenceAccuracy[k]);
      double mean = 0;
      for (double v : d)
        mean += v;
      lc.meanDifference = d.empty() ? 0 : mean / double(d.size());
      lc.pValue = signFlipPValue(d, options.permutations, deriveSeed(options.seed, 0x5f11u));
    }
    if (options.timeFullFit) timeFullFit(x, labels, int(classes.size()), participants, cv, lc);
    out.learners.push_back(std::move(lc));
  }
  return out;
}

}  // namespace ta
