#include "core/evaluation/significance.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "core/evaluation/analysis.hpp"
#include "core/evaluation/statistics.hpp"
#include "core/evaluation/versus.hpp"
#include "core/random.hpp"

namespace ta {

const Interval* Significance::find(const std::string& key) const {
  for (const NamedInterval& i : intervals)
    if (i.key == key) return &i.interval;
  return nullptr;
}

const ClassIntervals* Significance::classIntervals(const std::string& key) const {
  for (const ClassIntervals& c : perClass)
    if (c.key == key) return &c;
  return nullptr;
}

namespace {

// The participants with samples, numbered 0..count-1 in increasing study index (the order the
// cross-validation averages them in, so the estimates repeat the analysis' numbers).
struct Participants {
  std::map<int, int> compact;  // study participant index -> 0..count-1
  int count() const { return int(compact.size()); }
  std::vector<int> of(const std::vector<int>& participant) const {
    std::vector<int> out(participant.size(), -1);
    for (size_t i = 0; i < participant.size(); ++i)
      if (auto it = compact.find(participant[i]); it != compact.end()) out[i] = it->second;
    return out;
  }
};

Participants participantsOf(const std::vector<int>& participant) {
  Participants p;
  for (int id : participant)
    p.compact.emplace(id, 0);
  int next = 0;
  for (auto& [id, index] : p.compact)
    index = next++;
  return p;
}

std::vector<double> accuracies(const ParticipantCounts& c) {
  std::vector<double> out(c.tested.size(), kNaN);
  for (size_t p = 0; p < out.size(); ++p)
    if (c.tested[p] > 0) out[p] = c.correct[p] / c.tested[p];
  return out;
}

// Per participant confusion counts (rows true, columns decided).
std::vector<Eigen::MatrixXd> confusions(const CvResult& r, const std::vector<int>& compact,
                                        int participants) {
  const int c = int(r.classes.size());
  std::vector<Eigen::MatrixXd> out(size_t(participants), Eigen::MatrixXd::Zero(c, c));
  for (size_t i = 0; i < r.truth.size(); ++i)
    if (compact[i] >= 0 && r.decided[i] >= 0)
      out[size_t(compact[i])](r.truth[i], r.decided[i]) += 1;
  return out;
}

// The pooled expected loss of a resample: the weighted sum of the confusions, row-normalised.
double pooledLoss(const std::vector<Eigen::MatrixXd>& perParticipant, const std::vector<double>& w,
                  const Eigen::MatrixXd& loss) {
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(loss.rows(), loss.cols());
  for (size_t p = 0; p < perParticipant.size(); ++p)
    if (w[p] > 0) sum += w[p] * perParticipant[p];
  return expectedLoss(rowNormalise(sum), loss).average;
}

// The individual expected loss of a resample: each row the weighted mean of the participants'
// row-normalised rows (over those with samples of that class), as the per-participant CV does.
double individualLoss(const std::vector<Eigen::MatrixXd>& perParticipant,
                      const std::vector<double>& w, const Eigen::MatrixXd& loss) {
  const Eigen::Index c = loss.rows();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(c, c);
  Eigen::VectorXd rows = Eigen::VectorXd::Zero(c);
  for (size_t p = 0; p < perParticipant.size(); ++p) {
    if (w[p] == 0) continue;
    const Eigen::MatrixXd& m = perParticipant[p];
    for (Eigen::Index r = 0; r < c; ++r)
      if (const double s = m.row(r).sum(); s > 0) {
        sum.row(r) += w[p] * (m.row(r) / s);
        rows[r] += w[p];
      }
  }
  Eigen::MatrixXd averaged = Eigen::MatrixXd::Zero(c, c);
  for (Eigen::Index r = 0; r < c; ++r)
    if (rows[r] > 0) averaged.row(r) = sum.row(r) / rows[r];
  return expectedLoss(rowNormalise(averaged), loss).average;
}

// Every number's interval; with options.resamples = 0 the estimates only (the seed runs).
class IntervalBuilder {
 public:
  IntervalBuilder(const Analysis& a, const BootstrapOptions& options)
      : a_(a),
        options_(options),
        people_(participantsOf(a.affectPooled ? a.affectPooled->participant
                                              : a.gesturePooled->participant)) {}

  int participants() const { return people_.count(); }

  std::vector<NamedInterval> build() {
    if (a_.affectPooled) {
      add("affect_pooled", "affect pooled", countsOf(*a_.affectPooled));
      affectIndividual();
    }
    if (a_.gesturePooled) add("gesture_pooled", "gesture pooled", countsOf(*a_.gesturePooled));
    fusion();
    if (a_.grid) losses();
    return std::move(out_);
  }

  ParticipantCounts countsOf(const CvResult& r) const {
    return participantCounts(r.truth, r.decided, people_.of(r.participant), participants());
  }
  ParticipantCounts countsOf(const std::vector<int>& decided) const {
    const CvResult& r = *a_.affectPooled;
    return participantCounts(r.truth, decided, people_.of(r.participant), participants());
  }
  // The individual CV's per-participant accuracies, compacted.
  std::vector<double> individualAccuracies() const {
    std::vector<double> out(size_t(participants()), kNaN);
    const std::vector<double>& acc = a_.affectIndividual->participantAccuracy;
    for (const auto& [id, index] : people_.compact)
      if (id >= 0 && size_t(id) < acc.size()) out[size_t(index)] = acc[size_t(id)];
    return out;
  }

 private:
  void add(const std::string& key, const std::string& name, const ParticipantStatistic& stat) {
    NamedInterval n{key, name, {}};
    if (options_.resamples > 0)
      n.interval = bootstrapOverParticipants(participants(), stat, options_);
    else
      n.interval.estimate = stat(std::vector<double>(size_t(participants()), 1.0));
    out_.push_back(std::move(n));
  }
  void add(const std::string& key, const std::string& name, ParticipantCounts counts) {
    add(key, name,
        [c = std::move(counts)](const std::vector<double>& w) { return weightedAccuracy(c, w); });
  }

  void affectIndividual() {
    if (!a_.affectIndividual) return;
    add("affect_individual", "affect individual",
        [acc = individualAccuracies()](const std::vector<double>& w) {
          return weightedMean(acc, w);
        });
  }

  void fusion() {
    if (!a_.sweep) return;
    const FusionSweep& s = *a_.sweep;
    add("fused_rf_gestures", "fused (RF gestures, best alpha)",
        countsOf(fuse(a_.fusion, s.bestAlphaRecogniser, GestureSource::Recogniser).decided));
    add("fused_oracle_gestures", "fused (oracle gestures, best alpha)",
        countsOf(fuse(a_.fusion, s.bestAlphaOracle, GestureSource::Oracle).decided));
  }

  void losses() {
    const AffectGridResults& g = *a_.grid;
    const CvResult& pooled = *a_.affectPooled;
    const auto pooledConf = confusions(pooled, people_.of(pooled.participant), participants());
    for (const Loss& loss : g.losses)
      add("loss_" + loss.key + "_pooled", loss.key + " pooled",
          [&pooledConf, m = loss.matrix](const std::vector<double>& w) {
            return pooledLoss(pooledConf, w, m);
          });
    if (!a_.affectIndividual) return;
    const CvResult& ind = *a_.affectIndividual;
    const auto indConf = confusions(ind, people_.of(ind.participant), participants());
    for (const Loss& loss : g.losses)
      add("loss_" + loss.key + "_individual", loss.key + " individual",
          [&indConf, m = loss.matrix](const std::vector<double>& w) {
            return individualLoss(indConf, w, m);
          });
  }

  const Analysis& a_;
  BootstrapOptions options_;
  Participants people_;
  std::vector<NamedInterval> out_;
};

std::vector<PairedComparison> comparisons(const Analysis& a, const IntervalBuilder& b,
                                          const PairedOptions& options) {
  std::vector<PairedComparison> out;
  if (!a.affectPooled) return out;
  const std::vector<double> direct = accuracies(b.countsOf(*a.affectPooled));
  if (a.sweep) {
    const auto fused = [&](double alpha, GestureSource source) {
      return accuracies(b.countsOf(fuse(a.fusion, alpha, source).decided));
    };
    out.push_back(pairedComparison("fused (RF gestures) vs direct",
                                   fused(a.sweep->bestAlphaRecogniser, GestureSource::Recogniser),
                                   direct, options));
    out.push_back(pairedComparison("fused (oracle gestures) vs direct",
                                   fused(a.sweep->bestAlphaOracle, GestureSource::Oracle), direct,
                                   options));
  }
  if (a.affectIndividual)
    out.push_back(
        pairedComparison("individual vs pooled", b.individualAccuracies(), direct, options));
  return out;
}

std::vector<PermutationTest> permutationTests(const Analysis& a, const SignificanceOptions& o,
                                              Progress* progress) {
  std::vector<PermutationTest> out;
  if (o.permutations <= 0) return out;
  const FeatureMatrix x = selectRows(*a.trialFeatures, a.sampleTrial);
  CvOptions cv;
  cv.folds = a.options.folds;
  cv.seed = a.options.seed;
  cv.forest = a.options.forest;
  const auto run = [&](const CvResult& r, CvMode mode, const std::string& name, uint64_t stream) {
    cv.mode = mode;
    PermutationTest t =
        permutationTest(x, r, cv, o.permutations, deriveSeed(o.bootstrap.seed, stream), progress);
    t.recogniser = name;
    out.push_back(std::move(t));
  };
  if (a.affectPooled) run(*a.affectPooled, CvMode::Pooled, "affect pooled", 1);
  if (a.affectIndividual) run(*a.affectIndividual, CvMode::Individual, "affect individual", 2);
  if (a.gesturePooled) run(*a.gesturePooled, CvMode::Pooled, "gesture pooled", 3);
  return out;
}

std::vector<SeedSummary> seedSpread(const Study& study, const Analysis& a,
                                    const std::vector<NamedInterval>& first, int seeds,
                                    Progress* progress) {
  std::vector<SeedSummary> out;
  if (seeds <= 1) return out;
  for (const NamedInterval& n : first)
    out.push_back({n.key, n.name, {n.interval.estimate}});
  AnalysisOptions options = a.options;
  options.significance = {};
  options.significance.bootstrap.resamples = 0;
  for (int k = 1; k < seeds; ++k) {
    options.forest.seed = a.options.forest.seed + uint64_t(k);
    const Analysis run = analyzeStudy(study, options, progress);
    const std::vector<NamedInterval> estimates =
        IntervalBuilder(run, options.significance.bootstrap).build();
    for (SeedSummary& summary : out) {
      const auto same = std::find_if(estimates.begin(), estimates.end(),
                                     [&](const NamedInterval& e) { return e.key == summary.key; });
      summary.values.push_back(same != estimates.end() ? same->interval.estimate : kNaN);
    }
  }
  for (SeedSummary& s : out) {
    s.mean = mean(s.values);
    s.sd = standardDeviation(s.values);
    s.min = *std::min_element(s.values.begin(), s.values.end());
    s.max = *std::max_element(s.values.begin(), s.values.end());
  }
  return out;
}

}  // namespace

Significance computeSignificance(const Study& study, const Analysis& analysis,
                                 const SignificanceOptions& options, Progress* progress) {
  Significance s;
  s.options = options;
  if (!analysis.affectPooled && !analysis.gesturePooled) return s;
  IntervalBuilder builder(analysis, options.bootstrap);
  s.participants = builder.participants();
  s.intervals = builder.build();
  s.comparisons = comparisons(analysis, builder, options.paired);
  s.perClass = analysisClassIntervals(analysis, options.bootstrap);
  s.permutationTests = permutationTests(analysis, options, progress);
  addVersusRuns(study, analysis, options, s, progress);
  s.seeds = seedSpread(study, analysis, s.intervals, options.seeds, progress);
  return s;
}

int64_t significanceTrees(int64_t analysisTrees, int64_t pooledTrees, int64_t individualTrees,
                          int64_t gestureTrees, const SignificanceOptions& options) {
  const int64_t permuted =
      int64_t(std::max(0, options.permutations)) * (pooledTrees + individualTrees + gestureTrees);
  const int64_t versus =
      int64_t(versusRuns(options)) * (pooledTrees > 0 ? pooledTrees : gestureTrees);
  return permuted + versus + int64_t(std::max(0, options.seeds - 1)) * analysisTrees;
}

}  // namespace ta
