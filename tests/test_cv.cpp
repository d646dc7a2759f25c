// Cross-validation protocols (docs/method.md#cross-validation) and fold stratification.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "core/error.hpp"
#include "core/evaluation/cv.hpp"
#include "core/random.hpp"

namespace {

struct Data {
  ta::FeatureMatrix x;
  std::vector<int> y, participant;
  std::vector<std::string> classes;
};

// `people` participants x `perPerson` samples, 3 classes; `spread` small = separable.
Data makeData(int people, int perPerson, double spread, uint64_t seed = 1) {
  ta::Rng rng(seed);
  Data d;
  d.classes = {"a", "b", "c"};
  const int n = people * perPerson;
  d.x.resize(n, 4);
  for (int i = 0; i < n; ++i) {
    const int c = int(rng.below(3));
    d.y.push_back(c);
    d.participant.push_back(i / perPerson);
    for (int j = 0; j < 4; ++j)
      d.x(i, j) = float((j == c ? 3.0 : 0.0) + spread * rng.normal());
  }
  return d;
}

ta::CvOptions quick(ta::CvMode mode) {
  ta::CvOptions o;
  o.mode = mode;
  o.forest.trees = 20;
  o.forest.threads = 2;
  return o;
}

TEST(Folds, StratifiedRoundRobin) {
  std::vector<int> strata;
  for (int i = 0; i < 103; ++i)
    strata.push_back(i % 7 == 0 ? 2 : (i % 3 == 0 ? 1 : 0));
  const std::vector<int> fold = ta::stratifiedFolds(strata, 10, 5);
  std::map<int, std::map<int, int>> perClass;  // class -> fold -> count
  std::map<int, int> perFold, classSize;
  for (size_t i = 0; i < fold.size(); ++i) {
    ASSERT_GE(fold[i], 0);
    ASSERT_LT(fold[i], 10);
    ++perClass[strata[i]][fold[i]];
    ++perFold[fold[i]];
    ++classSize[strata[i]];
  }
  for (auto& [cls, folds] : perClass)
    for (int f = 0; f < 10; ++f) {
      EXPECT_GE(folds[f], classSize[cls] / 10);
      EXPECT_LE(folds[f], (classSize[cls] + 9) / 10);
    }
  int lo = 1000, hi = 0;
  for (auto& [f, count] : perFold) {
    lo = std::min(lo, count);
    hi = std::max(hi, count);
  }
  EXPECT_LE(hi - lo, 1);  // dealing position carries over between classes
  EXPECT_EQ(ta::stratifiedFolds(strata, 10, 5), fold);
  EXPECT_NE(ta::stratifiedFolds(strata, 10, 6), fold);
}

TEST(Folds, WithinGroupsIsStratifiedPerGroup) {
  const Data d = makeData(4, 30, 1.0);
  const std::vector<int> fold = ta::stratifiedFoldsWithinGroups(d.y, d.participant, 5, 3);
  for (int p = 0; p < 4; ++p) {
    std::map<int, int> perFold;
    for (size_t i = 0; i < fold.size(); ++i)
      if (d.participant[i] == p) ++perFold[fold[i]];
    ASSERT_EQ(perFold.size(), 5u);
    for (auto& [f, count] : perFold)
      EXPECT_EQ(count, 6);
  }
}

TEST(CrossValidate, PooledSeparable) {
  const Data d = makeData(5, 40, 0.2);
  ta::Progress progress;
  const ta::CvResult r =
      ta::crossValidate(d.x, d.y, d.classes, d.participant, quick(ta::CvMode::Pooled), &progress);
  EXPECT_DOUBLE_EQ(r.accuracy, 1.0);
  EXPECT_DOUBLE_EQ(r.pooledAccuracy, 1.0);
  EXPECT_EQ(progress.total.load(), 10 * 20);
  EXPECT_EQ(progress.done.load(), 10 * 20);
  EXPECT_EQ(r.confusion.sum(), 200.0);
  const std::vector<int> folds = ta::stratifiedFolds(d.y, 10, 1);
  EXPECT_EQ(r.fold, folds);  // the exposed assignment is the one used
  for (int i = 0; i < 200; ++i) {
    EXPECT_NEAR(r.probabilities.row(i).sum(), 1.0f, 1e-5);
    EXPECT_EQ(r.decided[size_t(i)], d.y[size_t(i)]);
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(r.precision[size_t(k)], 1.0);
    EXPECT_DOUBLE_EQ(r.recall[size_t(k)], 1.0);
    EXPECT_DOUBLE_EQ(r.f1[size_t(k)], 1.0);
    EXPECT_DOUBLE_EQ(r.rowNormalised(k, k), 1.0);
  }
}

TEST(CrossValidate, MetricsAndOutOfFoldOnNoisyData) {
  const Data d = makeData(4, 50, 2.5);
  ta::CvOptions o = quick(ta::CvMode::Pooled);
  const ta::CvResult r = ta::crossValidate(d.x, d.y, d.classes, d.participant, o);
  EXPECT_GT(r.accuracy, 0.4);
  EXPECT_LT(r.accuracy, 0.999);
  EXPECT_NEAR(r.accuracy, r.confusion.trace() / r.confusion.sum(), 1e-12);
  for (int k = 0; k < 3; ++k) {
    const double tp = r.confusion(k, k);
    EXPECT_NEAR(r.precision[size_t(k)], tp / r.confusion.col(k).sum(), 1e-12);
    EXPECT_NEAR(r.recall[size_t(k)], tp / r.confusion.row(k).sum(), 1e-12);
    EXPECT_NEAR(r.rowNormalised.row(k).sum(), 1.0, 1e-12);
  }
  // Out-of-fold: the decision is the argmax of the stored probabilities.
  for (int i = 0; i < 200; ++i) {
    Eigen::Index best;
    r.probabilities.row(i).maxCoeff(&best);
    EXPECT_FLOAT_EQ(r.probabilities(i, best), r.probabilities(i, r.decided[size_t(i)]));
  }
}

// One thread; or several, sharing out the trees of one forest (few splits) or growing a whole
// forest per worker (many small splits): the same result.
TEST(CrossValidate, IdenticalForAnyThreadCount) {
  const Data d = makeData(3, 40, 2.0);
  for (ta::CvMode mode :
       {ta::CvMode::Pooled, ta::CvMode::Individual, ta::CvMode::LeaveOneParticipantOut}) {
    ta::CvOptions o = quick(mode);
    o.forest.threads = 1;
    const ta::CvResult a = ta::crossValidate(d.x, d.y, d.classes, d.participant, o);
    for (int threads : {2, 3}) {
      o.forest.threads = threads;
      const ta::CvResult b = ta::crossValidate(d.x, d.y, d.classes, d.participant, o);
      EXPECT_TRUE((a.probabilities.array() == b.probabilities.array()).all())
          << int(mode) << " on " << threads << " threads";
      EXPECT_EQ(a.decided, b.decided);
    }
  }
}

TEST(CrossValidate, FoldOverrideIsHonoured) {
  const Data d = makeData(3, 30, 1.0);
  ta::CvOptions o = quick(ta::CvMode::Pooled);
  for (int i = 0; i < 90; ++i)
    o.foldOverride.push_back(i % 3);
  const ta::CvResult r = ta::crossValidate(d.x, d.y, d.classes, d.participant, o);
  EXPECT_EQ(r.fold, o.foldOverride);
  // Two label sets on the same folds (affect and gesture recognisers for fusion).
  std::vector<int> other(d.y.rbegin(), d.y.rend());
  const ta::CvResult g = ta::crossValidate(d.x, other, d.classes, d.participant, o);
  EXPECT_EQ(g.fold, r.fold);
}

TEST(CrossValidate, IndividualAveragesParticipants) {
  const Data d = makeData(4, 30, 1.5);
  ta::CvOptions o = quick(ta::CvMode::Individual);
  o.folds = 5;
  const ta::CvResult r = ta::crossValidate(d.x, d.y, d.classes, d.participant, o);
  ASSERT_EQ(r.participantAccuracy.size(), 4u);
  double mean = 0;
  for (double a : r.participantAccuracy)
    mean += a / 4;
  EXPECT_NEAR(r.accuracy, mean, 1e-12);
  EXPECT_EQ(r.fold, ta::stratifiedFoldsWithinGroups(d.y, d.participant, 5, o.seed));
  for (int i = 0; i < 120; ++i)
    EXPECT_GE(r.decided[size_t(i)], 0);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(r.rowNormalised.row(k).sum(), 1.0, 1e-12);
  // Hand check of the averaged matrix: mean over participants of their normalised rows.
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(3, 3);
  Eigen::VectorXd rows = Eigen::VectorXd::Zero(3);
  for (int p = 0; p < 4; ++p) {
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(3, 3);
    for (int i = 0; i < 120; ++i)
      if (d.participant[size_t(i)] == p) m(d.y[size_t(i)], r.decided[size_t(i)]) += 1;
    for (int k = 0; k < 3; ++k)
      if (m.row(k).sum() > 0) {
        sum.row(k) += m.row(k) / m.row(k).sum();
        rows[k] += 1;
      }
  }
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(r.rowNormalised(k, j), sum(k, j) / rows[k], 1e-12);
}

TEST(CrossValidate, LeaveOneParticipantOutAndHeldOut) {
  const Data d = makeData(4, 25, 0.3);
  const ta::CvResult lopo = ta::crossValidate(d.x, d.y, d.classes, d.participant,
                                              quick(ta::CvMode::LeaveOneParticipantOut));
  EXPECT_EQ(lopo.fold, d.participant);
  EXPECT_DOUBLE_EQ(lopo.accuracy, 1.0);
  ta::CvOptions o = quick(ta::CvMode::HeldOutParticipants);
  o.testParticipants = {1, 3};
  ta::Progress progress;
  const ta::CvResult held = ta::crossValidate(d.x, d.y, d.classes, d.participant, o, &progress);
  EXPECT_EQ(progress.total.load(), 20);
  for (int i = 0; i < 100; ++i) {
    const bool isTest = d.participant[size_t(i)] == 1 || d.participant[size_t(i)] == 3;
    EXPECT_EQ(held.decided[size_t(i)] >= 0, isTest);
  }
  EXPECT_EQ(held.confusion.sum(), 50.0);
  EXPECT_TRUE(std::isnan(held.participantAccuracy[0]));
  EXPECT_DOUBLE_EQ(held.participantAccuracy[1], 1.0);
  o.testParticipants = {9};
  EXPECT_THROW(ta::crossValidate(d.x, d.y, d.classes, d.participant, o), std::invalid_argument);
}

TEST(CrossValidate, CancelStops) {
  const Data d = makeData(2, 30, 1.0);
  ta::Progress progress;
  progress.cancelRequested = true;
  EXPECT_THROW(
      ta::crossValidate(d.x, d.y, d.classes, d.participant, quick(ta::CvMode::Pooled), &progress),
      ta::Cancelled);
}

}  // namespace

namespace {

// What each protocol needs of the study, and the reason named when it does not have it.
TEST(ProtocolUnavailable, NamesTheProtocolAndWhatIsMissing) {
  ta::CvOptions o;
  o.folds = 10;
  const std::vector<int> nine(9, 0), ten(10, 0);
  EXPECT_EQ(ta::protocolUnavailable(ten, o), "");
  EXPECT_EQ(ta::protocolUnavailable(nine, o),
            "pooled 10-fold cross-validation needs at least 10 labelled trials (one per fold); "
            "there are 9");
  EXPECT_EQ(ta::protocolUnavailable({0}, o).substr(0, 31), "pooled 10-fold cross-validation");

  o.mode = ta::CvMode::Individual;
  std::vector<int> people(20, 0);
  std::fill(people.begin() + 12, people.end(), 1);  // P2 has 8
  EXPECT_EQ(ta::protocolUnavailable(people, o, {"P1", "P2"}),
            "per-participant 10-fold cross-validation needs at least 10 labelled trials of every "
            "participant (one per fold); P2 has 8");
  o.folds = 8;
  EXPECT_EQ(ta::protocolUnavailable(people, o, {"P1", "P2"}), "");

  o.mode = ta::CvMode::LeaveOneParticipantOut;
  EXPECT_EQ(ta::protocolUnavailable(ten, o),
            "leave-one-participant-out needs labelled trials of at least 2 participants; there "
            "is 1");
  EXPECT_EQ(ta::protocolUnavailable(people, o), "");

  o.mode = ta::CvMode::HeldOutParticipants;
  o.testParticipants = {0, 1};
  EXPECT_NE(ta::protocolUnavailable(people, o).find("outside the test set"), std::string::npos);
  o.testParticipants = {2};
  EXPECT_NE(ta::protocolUnavailable(people, o).find("test participants; they have none"),
            std::string::npos);
  o.testParticipants = {1};
  EXPECT_EQ(ta::protocolUnavailable(people, o), "");

  // Explicit folds: two of them (per participant, per participant).
  o.mode = ta::CvMode::Pooled;
  o.foldOverride.assign(20, 3);
  EXPECT_EQ(ta::protocolUnavailable(people, o),
            "pooled cross-validation needs at least 2 folds; all 20 labelled trials are in fold 3");
  o.foldOverride[0] = 1;
  EXPECT_EQ(ta::protocolUnavailable(people, o), "");
  o.mode = ta::CvMode::Individual;
  EXPECT_NE(ta::protocolUnavailable(people, o, {"P1", "P2"}).find("(P2)"), std::string::npos);
}

// crossValidate refuses what protocolUnavailable names, instead of an all-untested result.
TEST(ProtocolUnavailable, CrossValidateRefusesInsteadOfNan) {
  const Data d = makeData(1, 30, 0.3);
  EXPECT_THROW(ta::crossValidate(d.x, d.y, d.classes, d.participant,
                                 quick(ta::CvMode::LeaveOneParticipantOut)),
               std::invalid_argument);
  ta::CvOptions o = quick(ta::CvMode::Pooled);
  o.folds = 31;
  EXPECT_THROW(ta::crossValidate(d.x, d.y, d.classes, d.participant, o), std::invalid_argument);
  o.folds = 30;  // one trial per fold: every trial is tested
  const ta::CvResult r = ta::crossValidate(d.x, d.y, d.classes, d.participant, o);
  EXPECT_EQ(r.confusion.sum(), 30.0);
  EXPECT_TRUE(std::isfinite(r.accuracy));
}

}  // namespace
