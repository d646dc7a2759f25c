// Loss tables, baselines, near misses and the confusion grid against hand-computed values
// (docs/method.md#losses check values), and the user loss-matrix CSV reader.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "core/evaluation/losses.hpp"
#include "io/atomic_file.hpp"
#include "io/loss_matrix_csv.hpp"

namespace {

using ta::Loss;

const std::vector<ta::Emotion>& grid() {
  static const auto e = ta::affectGridEmotions();
  return e;
}

void expectRow(const Loss& loss, int truth, const std::vector<double>& expected) {
  ASSERT_EQ(expected.size(), 9u);
  for (int j = 0; j < 9; ++j)
    EXPECT_NEAR(loss.matrix(truth, j), expected[size_t(j)], 5e-4)
        << loss.key << " true e" << truth + 1 << " decided e" << j + 1;
}

TEST(GridLosses, KeysAndShape) {
  const auto losses = ta::gridLosses(grid());
  ASSERT_EQ(losses.size(), 6u);
  const std::vector<std::string> keys{"LD", "LE", "LE2", "LC", "LV", "LA"};
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(losses[k].key, keys[k]);
    EXPECT_EQ(losses[k].matrix.rows(), 9);
    EXPECT_NEAR(losses[k].matrix.maxCoeff(), 1.0, 1e-12) << keys[k];
    EXPECT_NEAR(losses[k].matrix.diagonal().norm(), 0.0, 1e-12) << keys[k];
    EXPECT_TRUE(losses[k].symmetric()) << keys[k];
  }
}

TEST(GridLosses, Discrete) {
  const Loss l = ta::gridLoss("LD", grid());
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j)
      EXPECT_EQ(l.matrix(i, j), i == j ? 0.0 : 1.0);
}

TEST(GridLosses, EuclideanCheckValues) {
  const Loss l = ta::gridLoss("LE", grid());
  expectRow(l, 0, {0, .354, .707, .354, .5, .791, .707, .791, 1});
  expectRow(l, 1, {.354, 0, .354, .5, .354, .5, .791, .707, .791});
  expectRow(l, 4, {.5, .354, .5, .354, 0, .354, .5, .354, .5});
}

TEST(GridLosses, SquaredEuclideanCheckValues) {
  const Loss l = ta::gridLoss("LE2", grid());
  expectRow(l, 0, {0, .125, .5, .125, .25, .625, .5, .625, 1});
  expectRow(l, 1, {.125, 0, .125, .25, .125, .25, .625, .5, .625});
  expectRow(l, 4, {.25, .125, .25, .125, 0, .125, .25, .125, .25});
  // Not a metric: e1 -> e3 costs more than e1 -> e2 -> e3.
  EXPECT_GT(l.matrix(0, 2), l.matrix(0, 1) + l.matrix(1, 2));
}

TEST(GridLosses, CircumplexCheckValues) {
  const Loss l = ta::gridLoss("LC", grid());
  expectRow(l, 0, {0, .383, .707, .383, .5, .924, .707, .924, 1});
  expectRow(l, 1, {.383, 0, .383, .707, .5, .707, .924, 1, .924});
  expectRow(l, 4, {.5, .5, .5, .5, 0, .5, .5, .5, .5});
}

TEST(GridLosses, ValenceAndArousalCheckValues) {
  const Loss v = ta::gridLoss("LV", grid());
  expectRow(v, 0, {0, .5, 1, 0, .5, 1, 0, .5, 1});
  expectRow(v, 1, {.5, 0, .5, .5, 0, .5, .5, 0, .5});
  const Loss a = ta::gridLoss("LA", grid());
  expectRow(a, 0, {0, 0, 0, .5, .5, .5, 1, 1, 1});
  expectRow(a, 4, {.5, .5, .5, 0, 0, 0, .5, .5, .5});
}

TEST(GridLosses, UnknownKeyThrows) {
  EXPECT_THROW(ta::gridLoss("LX", grid()), std::invalid_argument);
}

TEST(GridLosses, RestrictKeepsScale) {
  const Loss l = ta::gridLoss("LE", grid());
  const Loss r = ta::restrictLoss(l, {2, 5, 8});  // positive valence column
  ASSERT_EQ(r.matrix.rows(), 3);
  EXPECT_NEAR(r.matrix(0, 2), 0.707, 5e-4);  // e3 -> e9: distance 2, not rescaled to 1
  EXPECT_NEAR(r.matrix(0, 1), 0.354, 5e-4);
}

// Hand-made confusion: every class 10 samples on the diagonal, except e1 (6 right, 2 -> e2,
// 2 -> e9) and e5 (no samples).
Eigen::MatrixXd handConfusion() {
  Eigen::MatrixXd c = Eigen::MatrixXd::Identity(9, 9) * 10;
  c(0, 0) = 6;
  c(0, 1) = 2;
  c(0, 8) = 2;
  c(4, 4) = 0;
  return c;
}

TEST(ExpectedLoss, RowNormaliseFlagsEmptyRows) {
  const auto d = ta::rowNormalise(handConfusion());
  EXPECT_FALSE(d.hasSamples[4]);
  EXPECT_TRUE(d.hasSamples[0]);
  EXPECT_DOUBLE_EQ(d.p(0, 0), 0.6);
  EXPECT_DOUBLE_EQ(d.p(0, 8), 0.2);
  EXPECT_EQ(d.p.row(4).sum(), 0.0);
}

TEST(ExpectedLoss, ClassifierColumnHandComputed) {
  const auto d = ta::rowNormalise(handConfusion());
  const auto ld = ta::expectedLoss(d, ta::gridLoss("LD", grid()).matrix);
  EXPECT_NEAR(ld.perClass[0], 0.4, 1e-12);
  EXPECT_TRUE(std::isnan(ld.perClass[4]));
  EXPECT_EQ(ld.classesWithSamples, 8);
  EXPECT_NEAR(ld.average, 0.4 / 8, 1e-12);
  for (int i : {1, 2, 3, 5, 6, 7, 8})
    EXPECT_EQ(ld.perClass[size_t(i)], 0.0);

  const double kappa = 1.0 / (2.0 * std::sqrt(2.0));
  const auto le = ta::expectedLoss(d, ta::gridLoss("LE", grid()).matrix);
  // 0.2 * d(e1,e2) + 0.2 * d(e1,e9) = 0.2 * kappa * (1 + 2 sqrt 2)
  EXPECT_NEAR(le.perClass[0], 0.2 * kappa * (1 + 2 * std::sqrt(2.0)), 1e-12);
  const auto lv = ta::expectedLoss(d, ta::gridLoss("LV", grid()).matrix);
  EXPECT_NEAR(lv.perClass[0], 0.2 * 0.5 + 0.2 * 1.0, 1e-12);
  const auto la = ta::expectedLoss(d, ta::gridLoss("LA", grid()).matrix);
  EXPECT_NEAR(la.perClass[0], 0.2 * 0.0 + 0.2 * 1.0, 1e-12);
}

TEST(ExpectedLoss, BaselinesHandComputed) {
  const Eigen::MatrixXd c = handConfusion();
  const auto d = ta::rowNormalise(c);
  const Eigen::VectorXd counts = c.rowwise().sum();  // 10 each, e5 0: N = 80
  const double kappa = 1.0 / (2.0 * std::sqrt(2.0));
  const Eigen::MatrixXd ld = ta::gridLoss("LD", grid()).matrix;
  const Eigen::MatrixXd le = ta::gridLoss("LE", grid()).matrix;

  const auto cf = ta::classFrequencyBaseline(counts, ld, d.hasSamples);
  EXPECT_NEAR(cf.perClass[0], 7.0 / 8.0, 1e-12);  // decides one of the 7 other sampled classes
  EXPECT_NEAR(cf.perClass[4], 1.0, 1e-12);        // defined, but e5 is out of the average
  EXPECT_NEAR(cf.average, 7.0 / 8.0, 1e-12);

  // e1 under LE with class frequency 1/8 on e1..e4, e6..e9:
  const double rowSumNoE5 =
      kappa * (1 + 2 + 1 + std::sqrt(5.0) + 2 + std::sqrt(5.0) + 2 * std::sqrt(2.0));
  const auto cfe = ta::classFrequencyBaseline(counts, le, d.hasSamples);
  EXPECT_NEAR(cfe.perClass[0], rowSumNoE5 / 8.0, 1e-12);

  const auto ch = ta::chanceBaseline(ld, d.hasSamples);
  EXPECT_NEAR(ch.perClass[0], 8.0 / 9.0, 1e-12);
  const auto che = ta::chanceBaseline(le, d.hasSamples);
  EXPECT_NEAR(che.perClass[0], (rowSumNoE5 + kappa * std::sqrt(2.0)) / 9.0, 1e-12);
  EXPECT_NEAR(che.perClass[4], kappa * (4 * std::sqrt(2.0) + 4) / 9.0, 1e-12);

  const auto wc = ta::worstCaseBaseline(le, d.hasSamples);
  EXPECT_NEAR(wc.perClass[0], 1.0, 1e-12);
  EXPECT_NEAR(wc.perClass[1], kappa * std::sqrt(5.0), 1e-12);  // e2 -> e7 or e9
  EXPECT_NEAR(wc.perClass[4], 0.5, 1e-12);                     // centre: corners
  // Average over the 8 sampled classes: corners 1 (x4), edges sqrt5 kappa (x4 without e5).
  EXPECT_NEAR(wc.average, (4 * 1.0 + 4 * kappa * std::sqrt(5.0)) / 8.0, 1e-12);
}

TEST(ExpectedLoss, EmptyConfusionNeverDividesByZero) {
  const auto d = ta::rowNormalise(Eigen::MatrixXd::Zero(9, 9));
  const auto t = ta::lossTable(ta::gridLoss("LD", grid()), d, Eigen::VectorXd::Zero(9));
  EXPECT_EQ(t.classifier.classesWithSamples, 0);
  EXPECT_TRUE(std::isnan(t.classifier.average));
  EXPECT_TRUE(std::isnan(t.classFrequency.perClass[0]));
  EXPECT_TRUE(std::isnan(t.chance.average));
}

TEST(ExpectedLoss, PerfectClassifierIsZeroEverywhere) {
  const auto d = ta::rowNormalise(Eigen::MatrixXd::Identity(9, 9) * 3);
  for (const auto& t : ta::lossTables(ta::gridLosses(grid()), d, Eigen::VectorXd::Constant(9, 3)))
    EXPECT_EQ(t.classifier.average, 0.0) << t.key;
}

TEST(ExpectedLoss, ChanceLdIsEightNinths) {
  const auto d = ta::rowNormalise(Eigen::MatrixXd::Constant(9, 9, 1));
  const auto t = ta::lossTable(ta::gridLoss("LD", grid()), d, Eigen::VectorXd::Constant(9, 9));
  EXPECT_NEAR(t.classifier.average, 8.0 / 9.0, 1e-12);
  EXPECT_NEAR(t.chance.average, 8.0 / 9.0, 1e-12);
  EXPECT_NEAR(t.classFrequency.average, 8.0 / 9.0, 1e-12);
  EXPECT_NEAR(t.worstCase.average, 1.0, 1e-12);
}

TEST(NearMiss, HandComputed) {
  const Eigen::MatrixXd c = handConfusion();
  const auto tables =
      ta::lossTables(ta::gridLosses(grid()), ta::rowNormalise(c), c.rowwise().sum());
  const auto nm = ta::nearMissAnalysis(tables);
  ASSERT_EQ(nm.size(), 5u);
  EXPECT_EQ(nm[0].key, "LE");
  const double kappa = 1.0 / (2.0 * std::sqrt(2.0));
  const double rfLe = 0.2 * kappa * (1 + 2 * std::sqrt(2.0));
  const double dRf = 100 * (0.4 - rfLe) / 0.4;
  const double cfLe =
      kappa * (1 + 2 + 1 + std::sqrt(5.0) + 2 + std::sqrt(5.0) + 2 * std::sqrt(2.0)) / 8.0;
  const double dCf = 100 * (7.0 / 8.0 - cfLe) / (7.0 / 8.0);
  EXPECT_TRUE(nm[0].defined[0]);
  EXPECT_NEAR(nm[0].classifierDecrease[0], dRf, 1e-9);
  EXPECT_NEAR(nm[0].classFrequencyDecrease[0], dCf, 1e-9);
  EXPECT_NEAR(nm[0].bar[0], dRf - dCf, 1e-9);
  // Classes without errors (nothing to decrease) and without samples are undefined.
  EXPECT_FALSE(nm[0].defined[1]);
  EXPECT_TRUE(std::isnan(nm[0].bar[1]));
  EXPECT_FALSE(nm[0].defined[4]);
  // L_A: the e1 -> e2 error is free (same arousal), e1 -> e9 costs 1: d = 100 (0.4 - 0.2) / 0.4.
  EXPECT_EQ(nm[4].key, "LA");
  EXPECT_NEAR(nm[4].classifierDecrease[0], 50.0, 1e-9);
}

TEST(NearMiss, NeedsDiscreteTable) {
  const Eigen::MatrixXd c = handConfusion();
  auto tables =
      ta::lossTables({ta::gridLoss("LE", grid())}, ta::rowNormalise(c), c.rowwise().sum());
  EXPECT_THROW(ta::nearMissAnalysis(tables), std::invalid_argument);
}

TEST(ConfusionGrid, BlocksAtGridPositions) {
  const auto g = ta::confusionGrid(ta::rowNormalise(handConfusion()), grid(), "pooled");
  EXPECT_EQ(g.title, "pooled");
  EXPECT_DOUBLE_EQ(g.cells(0, 0), 0.6);    // e1 block (top-left), e1 cell
  EXPECT_DOUBLE_EQ(g.cells(0, 1), 0.2);    // e1 block, decided e2 (top-middle)
  EXPECT_DOUBLE_EQ(g.cells(2, 2), 0.2);    // e1 block, decided e9 (bottom-right)
  EXPECT_DOUBLE_EQ(g.cells(8, 8), 1.0);    // e9 block, e9 cell
  EXPECT_DOUBLE_EQ(g.cells(6, 8), 0.0);    // e9 block, decided e3
  EXPECT_TRUE(std::isnan(g.cells(4, 4)));  // e5 has no samples
  const auto p = ta::perfectConfusionGrid(grid());
  EXPECT_DOUBLE_EQ(p.cells(4, 4), 1.0);
  EXPECT_DOUBLE_EQ(p.cells(3, 3), 0.0);
  EXPECT_DOUBLE_EQ(p.cells.sum(), 9.0);
}

class LossCsv : public ::testing::Test {
 protected:
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(std::filesystem::path(path("x")).parent_path(), ec);
  }
  std::string path(const std::string& name) {
    // Per test and process: ctest runs the tests of this file in parallel.
    const auto dir = std::filesystem::temp_directory_path() /
                     ("ta_test_losses_" +
                      std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                      "_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return (dir / name).string();
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = path(name);
    ta::io::writeFileAtomically(p, text);
    return p;
  }
  static std::string rows(int n, const std::string& cell) {
    std::string s;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < 9; ++j)
        s += (j ? "," : "") + cell;
      s += "\n";
    }
    return s;
  }
  std::string errorOf(const std::string& p) {
    try {
      ta::io::readLossMatrixCsv(p);
    } catch (const ta::InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(LossCsv, AsymmetricNormalisedWithHeaderAndLabels) {
  std::string text =
      "# therapy loss: missing a negative emotion costs most\n,e1,e2,e3,e4,e5,e6,e7,e8,e9\n";
  for (int i = 0; i < 9; ++i) {
    text += "e" + std::to_string(i + 1);
    for (int j = 0; j < 9; ++j)
      text += "," + std::to_string(i == j ? 0 : (i < 3 ? 4 : 2));
    text += "\r\n";
  }
  const Loss l = ta::io::readLossMatrixCsv(write("asym.csv", text), {9, true, "therapy"});
  EXPECT_EQ(l.key, "therapy");
  EXPECT_DOUBLE_EQ(l.matrix(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(l.matrix(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(l.matrix(5, 0), 0.5);
  EXPECT_DOUBLE_EQ(l.matrix(0, 5), 1.0);
  EXPECT_FALSE(l.symmetric());
  const Loss raw = ta::io::readLossMatrixCsv(path("asym.csv"), {9, false, ""});
  EXPECT_DOUBLE_EQ(raw.matrix(0, 1), 4.0);
  EXPECT_EQ(raw.key, "custom");
}

TEST_F(LossCsv, ErrorsNameLineAndColumn) {
  std::string text = rows(9, "1");
  text.replace(text.find('\n') + 1 + 4, 1, "x");  // line 2, the third cell
  const std::string bad = write("bad.csv", text);
  EXPECT_NE(errorOf(bad).find("bad.csv:2:5"), std::string::npos) << errorOf(bad);
  EXPECT_NE(errorOf(bad).find("expected a number"), std::string::npos);

  std::string neg = rows(9, "1");
  neg.replace(0, 1, "-1");
  EXPECT_NE(errorOf(write("neg.csv", neg)).find("neg.csv:1:1: expected a non-negative"),
            std::string::npos)
      << errorOf(path("neg.csv"));
  std::string inf = rows(9, "1");
  inf.replace(2, 1, "inf");
  EXPECT_NE(errorOf(write("inf.csv", inf)).find("inf.csv:1:3: expected a finite"),
            std::string::npos)
      << errorOf(path("inf.csv"));
  EXPECT_NE(errorOf(write("short.csv", rows(8, "1"))).find("expected 9 rows"), std::string::npos);
  EXPECT_NE(errorOf(write("long.csv", rows(10, "1"))).find("long.csv:10:1"), std::string::npos);
  EXPECT_NE(errorOf(write("wide.csv", rows(9, "1,1"))).find("found 18"), std::string::npos);
  EXPECT_NE(errorOf(write("zero.csv", rows(9, "0"))).find("cannot be normalised"),
            std::string::npos);
  EXPECT_NE(errorOf(path("missing.csv")).find("missing.csv"), std::string::npos);
  EXPECT_NE(errorOf(write("empty.csv", "")).find("found 0"), std::string::npos);
}

// With the classes given, the header and the label column say which class each column and row
// is: the matrix comes back in the classes' order, whatever order the file has.
TEST_F(LossCsv, LabelsOrderTheRowsAndColumns) {
  const std::vector<ta::Emotion> emotions = ta::affectGridEmotions();
  std::string forward = ",e1,e2,e3,e4,e5,e6,e7,e8,e9\n", reversed = ",relaxed,E8";
  for (int j = 6; j >= 0; --j)
    reversed += ",e" + std::to_string(j + 1);
  reversed += "\n";
  auto cell = [](int i, int j) { return std::to_string(10 * i + j); };
  for (int i = 0; i < 9; ++i) {
    forward += "e" + std::to_string(i + 1);
    for (int j = 0; j < 9; ++j)
      forward += "," + cell(i, j);
    forward += "\n";
  }
  for (int i = 8; i >= 0; --i) {
    reversed += emotions[size_t(i)].name;
    for (int j = 8; j >= 0; --j)
      reversed += "," + cell(i, j);
    reversed += "\n";
  }
  const Eigen::MatrixXd a = ta::io::readConfusionCsv(write("f.csv", forward), 9, emotions);
  const Eigen::MatrixXd b = ta::io::readConfusionCsv(write("r.csv", reversed), 9, emotions);
  EXPECT_EQ(a, b);
  EXPECT_DOUBLE_EQ(b(8, 0), 80.0);  // true e9, decided e1
  // Without the classes the labels are not read (the file's order is taken as given).
  EXPECT_DOUBLE_EQ(ta::io::readConfusionCsv(path("r.csv"))(0, 0), 88.0);

  std::string unknown = forward;
  unknown.replace(unknown.find("e5"), 2, "e10");
  EXPECT_THROW(ta::io::readConfusionCsv(write("u.csv", unknown), 9, emotions), ta::InputError);
  std::string twice = forward;
  twice.replace(twice.find("e5"), 2, "e4");
  try {
    ta::io::readLossMatrixCsv(write("t.csv", twice), {}, emotions);
    ADD_FAILURE() << "accepted";
  } catch (const ta::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv:1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("names e4 again"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ta::io::readConfusionCsv(write("big.csv", rows(9, "1e308")), 9, emotions),
               ta::InputError);
}

TEST_F(LossCsv, ConfusionCountsAcceptsBom) {
  const std::string p = write("conf.csv", "\xEF\xBB\xBF" + rows(9, "2"));
  const Eigen::MatrixXd c = ta::io::readConfusionCsv(p);
  EXPECT_DOUBLE_EQ(c.sum(), 162.0);
  EXPECT_THROW(ta::io::readConfusionCsv(p, 3), ta::InputError);
}

}  // namespace
