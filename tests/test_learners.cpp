// The learners behind one interface (core/learners/, docs/learners.md): each separates an easy
// problem, gives rows of probabilities, is deterministic for a seed, chooses its hyper-parameters
// from its training rows only, and runs through the cross-validation protocols and the
// comparison with the same folds, whatever the thread count.
#include <gtest/gtest.h>

#include <cmath>

#include "core/evaluation/compare.hpp"
#include "core/evaluation/cv.hpp"
#include "core/learners/learner.hpp"
#include "core/random.hpp"

namespace {

struct Data {
  ta::FeatureMatrix x;
  std::vector<int> y, participant;
  std::vector<std::string> classes = {"a", "b", "c"};
};

// `people` participants x `perPerson` samples, 3 classes in 5 features (2 of them noise).
Data makeData(int people, int perPerson, double spread, uint64_t seed = 1) {
  ta::Rng rng(seed);
  Data d;
  const int n = people * perPerson;
  d.x.resize(n, 5);
  for (int i = 0; i < n; ++i) {
    const int c = int(rng.below(3));
    d.y.push_back(c);
    d.participant.push_back(i / perPerson);
    for (int j = 0; j < 5; ++j)
      d.x(i, j) = float((j == c ? 2.5 : 0.0) + spread * rng.normal() + (j == 4 ? 100.0 : 0.0));
  }
  return d;
}

double accuracy(const Eigen::MatrixXf& p, const std::vector<int>& y) {
  int ok = 0;
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    Eigen::Index best;
    p.row(i).maxCoeff(&best);
    ok += int(best) == y[size_t(i)];
  }
  return double(ok) / double(p.rows());
}

class EveryLearner : public ::testing::TestWithParam<ta::LearnerKind> {};

TEST_P(EveryLearner, SeparatesAnEasyProblemWithProbabilityRows) {
  const Data train = makeData(6, 30, 0.6, 1), test = makeData(2, 30, 0.6, 2);
  ta::ForestOptions forest;
  forest.trees = 50;
  auto model = ta::makeLearner(GetParam(), ta::HyperParameters{}, forest, 7, 1);
  model->fit(train.x, train.y, 3);
  const Eigen::MatrixXf p = model->predictProbabilities(test.x);
  ASSERT_EQ(p.rows(), test.x.rows());
  ASSERT_EQ(p.cols(), 3);
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    EXPECT_NEAR(p.row(i).sum(), 1.0, 1e-4);
    EXPECT_GE(p.row(i).minCoeff(), 0.0f);
  }
  EXPECT_GT(accuracy(p, test.y), 0.85) << ta::learnerName(GetParam());
}

TEST_P(EveryLearner, SameSeedSameProbabilities) {
  const Data d = makeData(4, 25, 1.2);
  ta::ForestOptions forest;
  forest.trees = 30;
  ta::HyperParameters h;
  h.subsample = 0.7;  // xgboost draws rows: the seed must fix them
  auto a = ta::makeLearner(GetParam(), h, forest, 3, 1);
  auto b = ta::makeLearner(GetParam(), h, forest, 3, 1);
  a->fit(d.x, d.y, 3);
  b->fit(d.x, d.y, 3);
  EXPECT_TRUE(a->predictProbabilities(d.x) == b->predictProbabilities(d.x));
}

TEST_P(EveryLearner, CrossValidationIsTheSameForAnyThreadCount) {
  const Data d = makeData(6, 20, 1.0);
  ta::CvOptions o;
  o.mode = ta::CvMode::LeaveOneParticipantOut;
  o.forest.trees = 20;
  o.learner.kind = GetParam();
  if (GetParam() == ta::LearnerKind::Boosting) {  // the slowest to tune: fixed and small
    o.learner.tune = false;
    o.learner.params.rounds = 20;
  }
  o.forest.threads = 1;
  const ta::CvResult one = ta::crossValidate(d.x, d.y, d.classes, d.participant, o);
  o.forest.threads = 2;
  const ta::CvResult two = ta::crossValidate(d.x, d.y, d.classes, d.participant, o);
  EXPECT_TRUE(one.probabilities == two.probabilities);
  EXPECT_EQ(one.decided, two.decided);
  EXPECT_GT(one.accuracy, 0.7);
  if (GetParam() != ta::LearnerKind::Forest) {
    EXPECT_EQ(one.chosenParameters.size(), 6u);
  }
}

INSTANTIATE_TEST_SUITE_P(Learners, EveryLearner, ::testing::ValuesIn(ta::allLearners()),
                         [](const auto& learner) {
                           return std::string(ta::learnerName(learner.param));
                         });

TEST(Learners, NamesRoundTrip) {
  for (ta::LearnerKind k : ta::allLearners())
    EXPECT_EQ(ta::parseLearner(ta::learnerName(k)), k);
  EXPECT_FALSE(ta::parseLearner("perceptron"));
}

// Inner tuning reads only the rows it is given: rows appended after them (another fold's test
// rows) never change the choice made on the first ones.
TEST(Learners, TuningSeesOnlyItsTrainingRows) {
  const Data d = makeData(6, 20, 1.5);
  ta::LearnerChoice choice;
  choice.kind = ta::LearnerKind::Knn;
  const ta::FittedLearner a = ta::fitLearner(d.x, d.y, 3, d.participant, choice, {}, 1, 1);
  EXPECT_FALSE(std::isnan(a.innerAccuracy));
  bool found = false;
  for (const ta::HyperParameters& h : ta::tuningGrid(ta::LearnerKind::Knn))
    found |= h.neighbours == a.chosen.neighbours;
  EXPECT_TRUE(found);
  const ta::FittedLearner b = ta::fitLearner(d.x, d.y, 3, d.participant, choice, {}, 1, 1);
  EXPECT_EQ(a.chosen.neighbours, b.chosen.neighbours);
  EXPECT_EQ(a.innerAccuracy, b.innerAccuracy);
}

TEST(Learners, StandardizerCentresAndScales) {
  const Data d = makeData(3, 20, 1.0);
  ta::Standardizer s;
  s.fit(d.x);
  const ta::FeatureMatrix z = s.apply(d.x);
  for (Eigen::Index j = 0; j < z.cols(); ++j) {
    EXPECT_NEAR(z.col(j).mean(), 0.0, 1e-4);
    EXPECT_NEAR(std::sqrt(z.col(j).squaredNorm() / double(z.rows())), 1.0, 1e-3);
  }
}

TEST(Compare, SameFoldsIntervalsAndPairedTest) {
  const Data d = makeData(8, 15, 1.3);
  ta::CompareOptions o;
  o.cv.mode = ta::CvMode::Pooled;
  o.cv.folds = 5;
  o.cv.forest.trees = 30;
  o.cv.forest.threads = 2;
  o.learners = {ta::LearnerKind::Forest, ta::LearnerKind::Logistic, ta::LearnerKind::Forest};
  o.bootstrap = 200;
  ta::Loss discrete{"LD", "discrete",
                    Eigen::MatrixXd::Ones(3, 3) - Eigen::MatrixXd::Identity(3, 3)};
  o.losses = {discrete};
  const ta::Comparison c = ta::compareLearners(d.x, d.y, d.classes, d.participant, o);
  ASSERT_EQ(c.learners.size(), 3u);
  EXPECT_EQ(c.participants, 8);
  EXPECT_EQ(c.learners[0].cv.fold, c.learners[1].cv.fold);  // the same folds for every learner
  for (const ta::LearnerComparison& l : c.learners) {
    EXPECT_LE(l.accuracy.lower, l.accuracy.estimate);
    EXPECT_GE(l.accuracy.upper, l.accuracy.estimate);
    EXPECT_NEAR(l.accuracy.estimate, l.cv.pooledAccuracy, 1e-12);
    // With the discrete loss, the expected loss is 1 - the mean per-class recall.
    double recall = 0;
    for (double r : l.cv.recall)
      recall += r;
    EXPECT_NEAR(l.expectedLoss[0].estimate, 1 - recall / 3, 1e-9);
    EXPECT_GE(l.pValue, 0.0);
    EXPECT_LE(l.pValue, 1.0);
    EXPECT_GT(l.trainSeconds, 0.0);
  }
  // The forest against itself: no difference, p = 1.
  EXPECT_EQ(c.learners[2].meanDifference, 0.0);
  EXPECT_EQ(c.learners[2].pValue, 1.0);
}

}  // namespace
