#include "core/evaluation/cv.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <set>
#include <stdexcept>

#include "core/evaluation/learner_cv.hpp"
#include "core/evaluation/losses.hpp"
#include "core/progress.hpp"
#include "core/random.hpp"
#include "core/thread_pool.hpp"

namespace ta {

std::vector<int> stratifiedFolds(const std::vector<int>& strata, int folds, uint64_t seed) {
  if (folds < 1) throw std::invalid_argument("stratifiedFolds: folds must be >= 1");
  // As make_synth.py: each stratum's rows shuffled, dealt round-robin, the dealing position
  // carrying over from stratum to stratum (strata in increasing order), so every fold gets
  // floor/ceil of each stratum and fold sizes differ by at most 1.
  std::map<int, std::vector<int>> byStratum;
  for (size_t i = 0; i < strata.size(); ++i)
    byStratum[strata[i]].push_back(int(i));
  Rng rng(seed);
  std::vector<int> fold(strata.size(), 0);
  int position = 0;
  for (auto& [stratum, rows] : byStratum) {
    rng.shuffle(rows.begin(), rows.end());
    for (size_t j = 0; j < rows.size(); ++j)
      fold[size_t(rows[j])] = int((position + j) % folds);
    position = int((position + rows.size()) % folds);
  }
  return fold;
}

std::vector<int> stratifiedFoldsWithinGroups(const std::vector<int>& strata,
                                             const std::vector<int>& groups, int folds,
                                             uint64_t seed) {
  if (strata.size() != groups.size())
    throw std::invalid_argument("stratifiedFoldsWithinGroups: strata and groups differ in size");
  std::map<int, std::vector<int>> byGroup;
  for (size_t i = 0; i < groups.size(); ++i)
    byGroup[groups[i]].push_back(int(i));
  std::vector<int> fold(strata.size(), 0);
  for (const auto& [group, rows] : byGroup) {
    std::vector<int> sub;
    sub.reserve(rows.size());
    for (int r : rows)
      sub.push_back(strata[size_t(r)]);
    // Each group's folds depend only on (seed, group), not on the other groups.
    const std::vector<int> f = stratifiedFolds(sub, folds, deriveSeed(seed, uint64_t(group)));
    for (size_t j = 0; j < rows.size(); ++j)
      fold[size_t(rows[j])] = f[j];
  }
  return fold;
}

namespace {

struct Split {
  std::vector<int> train, test;
  int fold = 0;
  int group = 0;  // the rows its training rows are drawn from (crossValidate's `groups`)
};

std::string participantName(int p, const std::vector<std::string>& ids) {
  return p >= 0 && size_t(p) < ids.size() ? ids[size_t(p)] : "participant " + std::to_string(p);
}

std::string trials(int64_t n) {
  return std::to_string(n) + (n == 1 ? " labelled trial" : " labelled trials");
}

// Explicit folds: the protocol tests fold f on the others, so it needs 2 of them.
std::string explicitFoldsUnavailable(const std::vector<int>& folds, const std::string& protocol) {
  const std::set<int> distinct(folds.begin(), folds.end());
  if (distinct.size() >= 2) return "";
  return protocol + " needs at least 2 folds; all " + trials(int64_t(folds.size())) +
         " are in fold " + std::to_string(folds.empty() ? 0 : *distinct.begin());
}

}  // namespace

std::string protocolName(const CvOptions& options) {
  const std::string k =
      options.foldOverride.empty() ? std::to_string(options.folds) + "-fold " : "";
  switch (options.mode) {
    case CvMode::Pooled:
      return "pooled " + k + "cross-validation";
    case CvMode::Individual:
      return "per-participant " + k + "cross-validation";
    case CvMode::LeaveOneParticipantOut:
      return "leave-one-participant-out";
    case CvMode::HeldOutParticipants:
      return "held-out-participant testing";
  }
  return "cross-validation";
}

std::string protocolUnavailable(const std::vector<int>& participants, const CvOptions& options,
                                const std::vector<std::string>& participantIds) {
  const std::string protocol = protocolName(options);
  const int64_t n = int64_t(participants.size());
  std::map<int, int64_t> perParticipant;
  for (int p : participants)
    ++perParticipant[p];
  switch (options.mode) {
    case CvMode::Pooled:
      if (!options.foldOverride.empty())
        return explicitFoldsUnavailable(options.foldOverride, protocol);
      if (n < options.folds)
        return protocol + " needs at least " + trials(options.folds) + " (one per fold); there " +
               (n == 1 ? "is " : "are ") + std::to_string(n);
      return "";
    case CvMode::Individual:
      for (const auto& [p, count] : perParticipant) {
        if (!options.foldOverride.empty()) {
          std::vector<int> folds;
          for (int64_t i = 0; i < n; ++i)
            if (participants[size_t(i)] == p) folds.push_back(options.foldOverride[size_t(i)]);
          const std::string why = explicitFoldsUnavailable(folds, protocol);
          if (!why.empty()) return why + " (" + participantName(p, participantIds) + ")";
        } else if (count < options.folds) {
          return protocol + " needs at least " + trials(options.folds) +
                 " of every participant (one per fold); " + participantName(p, participantIds) +
                 " has " + std::to_string(count);
        }
      }
      if (perParticipant.empty()) return protocol + " needs labelled trials; there are none";
      return "";
    case CvMode::LeaveOneParticipantOut:
      if (perParticipant.size() < 2)
        return protocol + " needs labelled trials of at least 2 participants; there " +
               (perParticipant.size() == 1 ? "is 1" : "are 0");
      return "";
    case CvMode::HeldOutParticipants: {
      if (options.testParticipants.empty()) return protocol + " needs test participants";
      const std::set<int> test(options.testParticipants.begin(), options.testParticipants.end());
      int64_t tested = 0;
      for (int p : participants)
        tested += test.count(p) > 0;
      if (tested == 0)
        return protocol + " needs labelled trials of the test participants; they have none";
      if (tested == n)
        return protocol +
               " needs labelled trials of a participant outside the test set; there are none";
      return "";
    }
  }
  return "";
}

namespace {

void checkCvInputs(const FeatureMatrix& x, const std::vector<int>& labels, int c,
                   const std::vector<int>& participants, const CvOptions& options) {
  const int64_t n = x.rows();
  if (int64_t(labels.size()) != n || int64_t(participants.size()) != n)
    throw std::invalid_argument("crossValidate: labels/participants do not match the rows");
  if (c < 1) throw std::invalid_argument("crossValidate: no classes");
  for (int l : labels)
    if (l < 0 || l >= c) throw std::invalid_argument("crossValidate: label out of range");
  if (!options.foldOverride.empty() && int64_t(options.foldOverride.size()) != n)
    throw std::invalid_argument("crossValidate: foldOverride has the wrong size");
  if (options.folds < 2 && options.foldOverride.empty() &&
      (options.mode == CvMode::Pooled || options.mode == CvMode::Individual))
    throw std::invalid_argument("crossValidate: need at least 2 folds");
  if (const std::string why = protocolUnavailable(participants, options); !why.empty())
    throw std::invalid_argument("crossValidate: " + why);
}

// The train/test splits of the protocol, in a fixed order, and the groups of rows their
// training rows come from (all rows; per participant in the individual mode).
struct SplitPlan {
  std::vector<Split> splits;
  std::vector<std::vector<int>> groups;
};

SplitPlan planSplits(int64_t n, const std::vector<int>& labels,
                     const std::vector<int>& participants, const std::set<int>& people,
                     const CvOptions& options) {
  SplitPlan plan;
  std::vector<Split>& splits = plan.splits;
  std::vector<std::vector<int>>& groups = plan.groups;
  groups.assign(1, std::vector<int>(size_t(n)));
  std::iota(groups[0].begin(), groups[0].end(), 0);
  auto foldsFor = [&](bool withinParticipants) {
    if (!options.foldOverride.empty()) return options.foldOverride;
    return withinParticipants
               ? stratifiedFoldsWithinGroups(labels, participants, options.folds, options.seed)
               : stratifiedFolds(labels, options.folds, options.seed);
  };
  switch (options.mode) {
    case CvMode::Pooled: {
      const std::vector<int> fold = foldsFor(false);
      const int k = *std::max_element(fold.begin(), fold.end()) + 1;
      for (int f = 0; f < k; ++f) {
        Split s;
        s.fold = f;
        for (int64_t i = 0; i < n; ++i)
          (fold[size_t(i)] == f ? s.test : s.train).push_back(int(i));
        if (!s.test.empty() && !s.train.empty()) splits.push_back(std::move(s));
      }
      break;
    }
    case CvMode::Individual: {
      const std::vector<int> fold = foldsFor(true);
      const int k = *std::max_element(fold.begin(), fold.end()) + 1;
      groups.clear();
      for (int p : people) {
        std::vector<int> rows;
        for (int64_t i = 0; i < n; ++i)
          if (participants[size_t(i)] == p) rows.push_back(int(i));
        for (int f = 0; f < k; ++f) {
          Split s;
          s.fold = f;
          s.group = int(groups.size());
          for (int i : rows)
            (fold[size_t(i)] == f ? s.test : s.train).push_back(i);
          if (!s.test.empty() && !s.train.empty()) splits.push_back(std::move(s));
        }
        groups.push_back(std::move(rows));
      }
      break;
    }
    case CvMode::LeaveOneParticipantOut:
      for (int p : people) {
        Split s;
        s.fold = p;
        for (int64_t i = 0; i < n; ++i)
          (participants[size_t(i)] == p ? s.test : s.train).push_back(int(i));
        if (!s.test.empty() && !s.train.empty()) splits.push_back(std::move(s));
      }
      break;
    case CvMode::HeldOutParticipants: {
      const std::set<int> test(options.testParticipants.begin(), options.testParticipants.end());
      Split s;
      for (int64_t i = 0; i < n; ++i)
        (test.count(participants[size_t(i)]) ? s.test : s.train).push_back(int(i));
      splits.push_back(std::move(s));
      break;
    }
  }
  return plan;
}

// Each split's forest has its own seed stream, so splits are independent of one another and
// the result is the same however they are scheduled. The work is shared out in blocks of one
// forest's trees, split after split: enough blocks that the threads finish together (a pooled
// 10-fold CV on 2 threads, by whole forests, left one thread idle for most of the last one,
// ~8% of the run), and no more, since a block costs a workspace of its own. The per-participant
// mode's 310 forests of ~70 rows are a block each. A split's rows are binned by the first of
// its blocks to start, and dropped when its last block is done, so only about one forest per
// thread is held at a time. Each test row's votes, decision and fold go into `result`.
void growSplitForests(const FeatureMatrix& x, const std::vector<int>& labels, int c,
                      const SplitPlan& plan, const CvOptions& options, Progress* progress,
                      CvResult& result) {
  const std::vector<Split>& splits = plan.splits;
  const std::vector<std::vector<int>>& groups = plan.groups;
  const int threads = ThreadPool::resolveThreads(options.forest.threads);
  ThreadPool pool(threads);
  const int trees = options.forest.trees;
  constexpr int kBlocksPerThread = 48;
  const int blocks =
      std::clamp(int((int64_t(kBlocksPerThread) * threads + int64_t(splits.size()) - 1) /
                     std::max<int64_t>(1, int64_t(splits.size()))),
                 1, std::max(1, trees));
  if (progress) progress->addTotal(int64_t(splits.size()) * trees);
  // Each group's columns are sorted once: every split's forest bins its rows in one pass.
  std::vector<std::unique_ptr<SortedColumns>> sorted(groups.size());
  pool.parallelFor(int64_t(groups.size()), [&](int64_t g, int) {
    sorted[size_t(g)] = std::make_unique<SortedColumns>(x, groups[size_t(g)]);
  });
  struct SplitForest {
    std::once_flag built;
    std::unique_ptr<HeldOutForest> forest;
    std::atomic<int> blocksLeft{0};
  };
  std::vector<SplitForest> forests(splits.size());
  for (SplitForest& f : forests)
    f.blocksLeft = blocks;
  const auto build = [&](size_t si) {
    const Split& s = splits[si];
    FeatureMatrix xs(int64_t(s.test.size()), x.cols());
    std::vector<int> yt(s.train.size());
    for (size_t i = 0; i < s.train.size(); ++i)
      yt[i] = labels[size_t(s.train[i])];
    for (size_t i = 0; i < s.test.size(); ++i)
      xs.row(int64_t(i)) = x.row(s.test[i]);
    ForestOptions fo = options.forest;
    fo.seed = deriveSeed(options.forest.seed, si);
    forests[si].forest = std::make_unique<HeldOutForest>(*sorted[size_t(s.group)], s.train,
                                                         std::move(yt), c, fo, std::move(xs));
  };
  const auto record = [&](size_t si) {  // the split's test rows are its own
    const Split& s = splits[si];
    const Eigen::MatrixXi& votes = forests[si].forest->counts();
    for (size_t i = 0; i < s.test.size(); ++i) {
      const int row = s.test[i];
      int best = 0;
      for (int k = 0; k < c; ++k) {
        result.probabilities(row, k) = float(votes(int64_t(i), k)) / float(trees);
        if (votes(int64_t(i), k) > votes(int64_t(i), best)) best = k;
      }
      result.decided[size_t(row)] = best;
      result.fold[size_t(row)] = s.fold;
    }
    forests[si].forest.reset();
  };
  pool.parallelFor(int64_t(splits.size()) * blocks, [&](int64_t item, int) {
    const size_t si = size_t(item / blocks);
    const int block = int(item % blocks);
    SplitForest& f = forests[si];
    std::call_once(f.built, build, si);
    f.forest->growTrees(int(int64_t(trees) * block / blocks),
                        int(int64_t(trees) * (block + 1) / blocks), progress);
    if (f.blocksLeft.fetch_sub(1) == 1) record(si);
  });
}

// Metrics over the tested samples.
void scorePooled(const std::vector<int>& labels, int c, CvResult& result) {
  const int64_t n = int64_t(labels.size());
  result.confusion = Eigen::MatrixXd::Zero(c, c);
  int64_t tested = 0, correct = 0;
  for (int64_t i = 0; i < n; ++i) {
    const int d = result.decided[size_t(i)];
    if (d < 0) continue;
    result.confusion(labels[size_t(i)], d) += 1;
    ++tested;
    correct += d == labels[size_t(i)];
  }
  result.pooledAccuracy = tested > 0 ? double(correct) / double(tested) : std::nan("");
  result.precision.assign(size_t(c), 0.0);
  result.recall.assign(size_t(c), 0.0);
  result.f1.assign(size_t(c), 0.0);
  for (int k = 0; k < c; ++k) {
    const double tp = result.confusion(k, k);
    const double predicted = result.confusion.col(k).sum();
    const double actual = result.confusion.row(k).sum();
    const double pr = predicted > 0 ? tp / predicted : 0.0;
    const double rc = actual > 0 ? tp / actual : 0.0;
    result.precision[size_t(k)] = pr;
    result.recall[size_t(k)] = rc;
    result.f1[size_t(k)] = pr + rc > 0 ? 2 * pr * rc / (pr + rc) : 0.0;
  }
}

// Per participant (every mode: useful for LOPO and held-out too): the accuracies go into
// `result`; the confusion matrices are returned, indexed by participant.
std::vector<Eigen::MatrixXd> scorePerParticipant(const std::vector<int>& labels, int c,
                                                 const std::vector<int>& participants,
                                                 const std::set<int>& people, CvResult& result) {
  const int64_t n = int64_t(labels.size());
  const int maxParticipant = people.empty() ? -1 : *people.rbegin();
  std::vector<Eigen::MatrixXd> perParticipant;
  if (maxParticipant >= 0) {
    result.participantAccuracy.assign(size_t(maxParticipant + 1), std::nan(""));
    perParticipant.assign(size_t(maxParticipant + 1), Eigen::MatrixXd::Zero(c, c));
    std::vector<int64_t> ok(size_t(maxParticipant + 1), 0), all(size_t(maxParticipant + 1), 0);
    for (int64_t i = 0; i < n; ++i) {
      const int p = participants[size_t(i)], d = result.decided[size_t(i)];
      if (p < 0 || d < 0) continue;
      perParticipant[size_t(p)](labels[size_t(i)], d) += 1;
      ++all[size_t(p)];
      ok[size_t(p)] += d == labels[size_t(i)];
    }
    for (int p = 0; p <= maxParticipant; ++p)
      if (all[size_t(p)] > 0)
        result.participantAccuracy[size_t(p)] = double(ok[size_t(p)]) / double(all[size_t(p)]);
  }
  return perParticipant;
}

// docs/method.md#cross-validation: average of the row-normalised per-participant matrices, each
// row averaged over the participants that have samples of that class.
void averageOverParticipants(const std::vector<Eigen::MatrixXd>& perParticipant, int c,
                             CvResult& result) {
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(c, c);
  Eigen::VectorXd rows = Eigen::VectorXd::Zero(c);
  for (const Eigen::MatrixXd& m : perParticipant) {
    const Eigen::MatrixXd normalised = rowNormalise(m).p;
    for (int r = 0; r < c; ++r)
      if (m.row(r).sum() > 0) {
        sum.row(r) += normalised.row(r);
        rows[r] += 1;
      }
  }
  result.rowNormalised = Eigen::MatrixXd::Zero(c, c);
  for (int r = 0; r < c; ++r)
    if (rows[r] > 0) result.rowNormalised.row(r) = sum.row(r) / rows[r];
  double total = 0;
  int counted = 0;
  for (double a : result.participantAccuracy)
    if (!std::isnan(a)) {
      total += a;
      ++counted;
    }
  result.accuracy = counted > 0 ? total / counted : std::nan("");
}

}  // namespace

CvResult crossValidate(const FeatureMatrix& x, const std::vector<int>& labels,
                       const std::vector<std::string>& classes,
                       const std::vector<int>& participants, const CvOptions& options,
                       Progress* progress) {
  const auto started = std::chrono::steady_clock::now();
  const int64_t n = x.rows();
  const int c = int(classes.size());
  checkCvInputs(x, labels, c, participants, options);

  CvResult result;
  result.classes = classes;
  result.truth = labels;
  result.participant = participants;
  result.decided.assign(size_t(n), -1);
  result.fold.assign(size_t(n), -1);
  result.probabilities = Eigen::MatrixXf::Zero(n, c);

  const std::set<int> people(participants.begin(), participants.end());
  const SplitPlan plan = planSplits(n, labels, participants, people, options);
  if (options.learner.isForest()) {
    growSplitForests(x, labels, c, plan, options, progress, result);
  } else {
    std::vector<detail::LearnerSplit> splits;
    for (const Split& s : plan.splits)
      splits.push_back({&s.train, &s.test, s.fold});
    detail::fitSplitLearners(x, labels, c, participants, splits, options, progress, result);
  }

  scorePooled(labels, c, result);
  const std::vector<Eigen::MatrixXd> perParticipant =
      scorePerParticipant(labels, c, participants, people, result);
  if (options.mode == CvMode::Individual) {
    averageOverParticipants(perParticipant, c, result);
  } else {
    result.rowNormalised = rowNormalise(result.confusion).p;
    result.accuracy = result.pooledAccuracy;
  }
  result.seconds = secondsSince(started);
  return result;
}

std::vector<Eigen::Index> samplesOfParticipant(const CvResult& r, int participant) {
  std::vector<Eigen::Index> rows;
  for (size_t i = 0; i < r.participant.size(); ++i)
    if (r.participant[i] == participant) rows.push_back(Eigen::Index(i));
  return rows;
}

CvResult restrictToParticipant(const CvResult& r, int participant) {
  const std::vector<Eigen::Index> rows = samplesOfParticipant(r, participant);
  CvResult out;
  out.classes = r.classes;
  out.seconds = r.seconds;
  out.chosenParameters = r.chosenParameters;
  out.probabilities.resize(Eigen::Index(rows.size()), r.probabilities.cols());
  for (size_t k = 0; k < rows.size(); ++k) {
    const size_t i = size_t(rows[k]);
    out.truth.push_back(r.truth[i]);
    out.decided.push_back(r.decided[i]);
    out.fold.push_back(r.fold[i]);
    out.participant.push_back(participant);
    out.probabilities.row(Eigen::Index(k)) = r.probabilities.row(rows[k]);
  }
  const int c = int(r.classes.size());
  scorePooled(out.truth, c, out);
  scorePerParticipant(out.truth, c, out.participant, {participant}, out);
  out.rowNormalised = rowNormalise(out.confusion).p;
  out.accuracy = out.pooledAccuracy;
  return out;
}

}  // namespace ta
