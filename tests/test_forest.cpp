// Random Forest: correctness, determinism, persistence and agreement with the peers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "core/forest/forest.hpp"
#include "core/random.hpp"
#include "core/thread_pool.hpp"
#include "io/forest_file.hpp"

namespace {

struct Data {
  ta::FeatureMatrix x;
  std::vector<int> y;
};

// `classes` Gaussian blobs in `p` dimensions; `spread` small = separable.
Data blobs(int n, int p, int classes, double spread, uint64_t seed) {
  ta::Rng rng(seed);
  Data d;
  d.x.resize(n, p);
  d.y.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    const int c = i % classes;
    d.y[size_t(i)] = c;
    for (int j = 0; j < p; ++j)
      d.x(i, j) = float((j % classes == c ? 3.0 : 0.0) + spread * rng.normal());
  }
  return d;
}

double accuracy(const std::vector<int>& a, const std::vector<int>& b) {
  int ok = 0;
  for (size_t i = 0; i < a.size(); ++i)
    ok += a[i] == b[i];
  return double(ok) / double(a.size());
}

TEST(Forest, SeparableDataIsLearnedPerfectly) {
  const Data train = blobs(300, 6, 3, 0.2, 1), test = blobs(150, 6, 3, 0.2, 2);
  ta::Forest forest;
  ta::ForestOptions o;
  o.trees = 50;
  forest.train(train.x, train.y, 3, o);
  EXPECT_EQ(forest.treeCount(), 50);
  EXPECT_EQ(forest.classCount(), 3);
  EXPECT_EQ(forest.featureCount(), 6);
  EXPECT_DOUBLE_EQ(accuracy(forest.predict(test.x), test.y), 1.0);
  EXPECT_DOUBLE_EQ(accuracy(forest.predict(train.x), train.y), 1.0);
  const Eigen::MatrixXf prob = forest.predictProbabilities(test.x);
  for (int i = 0; i < prob.rows(); ++i)
    EXPECT_NEAR(prob.row(i).sum(), 1.0f, 1e-5);
}

TEST(Forest, GrownToPurityFitsTrainingData) {
  // Noisy data, full depth: every distinct training row is classified by its own leaf.
  const Data d = blobs(200, 5, 4, 2.0, 3);
  ta::Forest forest;
  ta::ForestOptions o;
  o.trees = 100;
  forest.train(d.x, d.y, 4, o);
  EXPECT_GT(accuracy(forest.predict(d.x), d.y), 0.97);
  // Depth 1 stumps cannot do that.
  o.maxDepth = 1;
  ta::Forest stumps;
  stumps.train(d.x, d.y, 4, o);
  EXPECT_LT(accuracy(stumps.predict(d.x), d.y), 0.9);
}

TEST(Forest, IdenticalForAnyThreadCount) {
  const Data d = blobs(400, 10, 5, 1.5, 4);
  ta::ForestOptions o;
  o.trees = 64;
  o.seed = 9;
  o.computeOob = true;
  Eigen::MatrixXf reference;
  std::string bytes;
  for (int threads : {1, 2, 3}) {
    o.threads = threads;
    ta::Forest forest;
    forest.train(d.x, d.y, 5, o);
    const Eigen::MatrixXf prob = forest.predictProbabilities(d.x);
    if (threads == 1) {
      reference = prob;
      bytes = forest.serialize();
    } else {
      EXPECT_TRUE((prob.array() == reference.array()).all()) << threads;
      EXPECT_EQ(forest.serialize(), bytes) << threads;  // trees, importances, OOB error
    }
  }
  o.seed = 10;
  ta::Forest other;
  other.train(d.x, d.y, 5, o);
  EXPECT_NE(other.serialize(), bytes);
}

TEST(Forest, OobErrorAndImportanceFindTheSignal) {
  // Feature 0 carries the class; features 1..5 are noise.
  ta::Rng rng(5);
  const int n = 400;
  ta::FeatureMatrix x(n, 6);
  std::vector<int> y(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    y[size_t(i)] = i % 2;
    x(i, 0) = float(y[size_t(i)] * 2.0 + rng.normal() * 0.5);
    for (int j = 1; j < 6; ++j)
      x(i, j) = float(rng.normal());
  }
  ta::ForestOptions o;
  o.trees = 100;
  o.computeOob = true;
  ta::Forest forest;
  forest.train(x, y, 2, o);
  EXPECT_LT(forest.oobError(), 0.15);
  const auto imp = forest.impurityImportance();
  const auto perm = forest.permutationImportance();
  ASSERT_EQ(imp.size(), 6u);
  ASSERT_EQ(perm.size(), 6u);
  for (int j = 1; j < 6; ++j) {
    EXPECT_GT(imp[0], 3 * imp[size_t(j)]);
    EXPECT_GT(perm[0], 5 * std::abs(perm[size_t(j)]));
  }
  ta::Forest noOob;
  o.computeOob = false;
  noOob.train(x, y, 2, o);
  EXPECT_TRUE(std::isnan(noOob.oobError()));
  EXPECT_TRUE(noOob.permutationImportance().empty());
}

TEST(Forest, ClassWeightsShiftDecisions) {
  const Data d = blobs(300, 4, 2, 3.0, 6);  // heavily overlapping
  ta::ForestOptions o;
  o.trees = 60;
  o.maxDepth = 3;  // shallow trees, so leaves are mixed and weights matter
  ta::Forest plain, weighted;
  plain.train(d.x, d.y, 2, o);
  o.classWeights = {1.0, 20.0};
  weighted.train(d.x, d.y, 2, o);
  auto countOnes = [](const std::vector<int>& v) { return std::count(v.begin(), v.end(), 1); };
  EXPECT_GT(countOnes(weighted.predict(d.x)), countOnes(plain.predict(d.x)) + 20);
}

TEST(Forest, CancellationAndProgress) {
  const Data d = blobs(200, 5, 2, 1.0, 7);
  ta::ForestOptions o;
  o.trees = 20;
  ta::Progress progress;
  ta::Forest forest;
  forest.train(d.x, d.y, 2, o, &progress);
  EXPECT_EQ(progress.done.load(), 20);
  EXPECT_EQ(progress.total.load(), 20);
  ta::Progress cancel;
  cancel.cancelRequested = true;
  EXPECT_THROW(forest.train(d.x, d.y, 2, o, &cancel), ta::Cancelled);
  EXPECT_EQ(forest.treeCount(), 20);  // the previous forest is kept
}

TEST(Forest, RejectsBadTrainingInput) {
  const Data d = blobs(20, 3, 2, 1.0, 8);
  ta::Forest forest;
  ta::ForestOptions o;
  o.trees = 3;
  std::vector<int> bad = d.y;
  bad[0] = 5;
  EXPECT_THROW(forest.train(d.x, bad, 2, o), std::invalid_argument);
  EXPECT_THROW(forest.train(d.x, std::vector<int>(3, 0), 2, o), std::invalid_argument);
  ta::FeatureMatrix nan = d.x;
  nan(2, 1) = std::nanf("");
  EXPECT_THROW(forest.train(nan, d.y, 2, o), std::invalid_argument);
}

// Training on rows of presorted columns (cross-validation) is training on those rows copied out:
// the same trees, for values with ties, signed zeros and more distinct values than bins; the
// held-out votes of its trees grown in blocks, on two threads, are the trained forest's votes.
TEST(Forest, TrainingOnSortedColumnsIsTrainingOnTheRowsCopiedOut) {
  Data d = blobs(700, 5, 3, 1.0, 21);
  for (int i = 0; i < 700; ++i) {
    d.x(i, 1) = float(i % 7) - 3.0f;                // ties
    d.x(i, 2) = i % 3 == 0 ? -0.0f : float(i % 5);  // -0 and +0 are one value
  }
  std::vector<int> group;  // every row but a few, and not in order of value
  for (int i = 0; i < 700; ++i)
    if (i % 11) group.push_back(i);
  const ta::SortedColumns sorted(d.x, group);
  ta::ForestOptions o;
  o.trees = 20;
  o.threads = 1;
  o.computeOob = true;
  ta::ThreadPool pool(1);
  for (int fold = 0; fold < 3; ++fold) {
    std::vector<int> rows, labels;
    for (int i : group)
      if (i % 3 != fold) {
        rows.push_back(i);
        labels.push_back(d.y[size_t(i)]);
      }
    ta::FeatureMatrix copied(Eigen::Index(rows.size()), d.x.cols());
    for (size_t k = 0; k < rows.size(); ++k)
      copied.row(Eigen::Index(k)) = d.x.row(rows[k]);
    ta::Forest fromCopy, fromSorted;
    fromCopy.train(copied, labels, 3, o, nullptr, pool);
    ta::ThreadPool two(2);
    fromSorted.train(sorted, rows, labels, 3, o, nullptr, two);
    EXPECT_EQ(fromSorted.serialize(), fromCopy.serialize()) << "fold " << fold;
    // The same trees grown in blocks for their votes on every row, on two threads at once and
    // out of order: the votes of the trained forest.
    ta::HeldOutForest blocks(sorted, rows, labels, 3, o, d.x);
    std::thread late([&] { blocks.growTrees(13, 20, nullptr); });
    blocks.growTrees(5, 13, nullptr);
    blocks.growTrees(0, 5, nullptr);
    late.join();
    EXPECT_EQ(blocks.counts(), fromCopy.voteCounts(d.x)) << "fold " << fold;
  }
  // Rows outside the sorted ones, or repeated, are refused.
  std::vector<int> labels(2, 0);
  ta::Forest f;
  EXPECT_THROW(f.train(sorted, {11, 12}, labels, 3, o, nullptr, pool), std::invalid_argument);
  EXPECT_THROW(f.train(sorted, {12, 12}, labels, 3, o, nullptr, pool), std::invalid_argument);
  ta::FeatureMatrix nan = d.x;
  nan(4, 0) = std::nanf("");
  EXPECT_THROW(ta::SortedColumns(nan, group), std::invalid_argument);
}

class ForestFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const Data d = blobs(150, 4, 3, 1.0, 9);
    x_ = d.x;
    ta::ForestOptions o;
    o.trees = 12;
    o.computeOob = true;
    forest_.train(d.x, d.y, 3, o);
    bytes_ = forest_.serialize();
    dir_ =
        std::filesystem::temp_directory_path() / ("ta_forest_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void expectRejected(const std::string& bytes, const std::string& fragment) {
    try {
      ta::Forest::deserialize(bytes, "model.taf");
      ADD_FAILURE() << "accepted, expected: " << fragment;
    } catch (const ta::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_EQ(e.where(), "model.taf");
    }
  }
  // Rewrites a field and fixes up the checksum, so the structural checks are what rejects it.
  std::string patched(size_t offset, uint32_t value) {
    std::string b = bytes_;
    std::memcpy(b.data() + offset, &value, 4);
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i + 8 < b.size(); ++i) {
      h ^= uint8_t(b[i]);
      h *= 0x100000001b3ull;
    }
    std::memcpy(b.data() + b.size() - 8, &h, 8);
    return b;
  }
  ta::FeatureMatrix x_;
  ta::Forest forest_;
  std::string bytes_;
  std::filesystem::path dir_;
};

TEST_F(ForestFile, RoundTripGivesIdenticalPredictions) {
  const std::string path = (dir_ / "model.taf").string();
  ta::io::saveForest(forest_, path);
  const ta::Forest loaded = ta::io::loadForest(path);
  EXPECT_TRUE(
      (loaded.predictProbabilities(x_).array() == forest_.predictProbabilities(x_).array()).all());
  EXPECT_EQ(loaded.serialize(), bytes_);
  EXPECT_EQ(loaded.permutationImportance(), forest_.permutationImportance());
  EXPECT_DOUBLE_EQ(loaded.oobError(), forest_.oobError());
  // No temporary left beside it.
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir_))
    files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST_F(ForestFile, CorruptFilesAreRejected) {
  expectRejected(bytes_.substr(0, bytes_.size() / 2), "checksum");
  expectRejected(bytes_.substr(0, 10), "truncated");
  expectRejected("", "magic");
  expectRejected("PK\x03\x04 this is a zip file, not a forest", "magic");
  std::string flipped = bytes_;
  flipped[bytes_.size() / 2] ^= 0x10;
  expectRejected(flipped, "checksum");
  expectRejected(patched(8, 99), "newer");            // future version
  expectRejected(patched(12, 0), "class count");      // no classes
  expectRejected(patched(20, 0xFFFFFFF0u), "trees");  // huge tree count, nothing allocated
  // First tree's node count (after header 8+4*4+8+4 and 2 x 4 doubles of importances).
  const size_t firstTree = 8 + 4 + 4 + 4 + 4 + 8 + 4 + 4 * 8 * 2;
  expectRejected(patched(firstTree, 0x7FFFFFFF), "node count");
  EXPECT_THROW(ta::io::loadForest((dir_ / "missing.taf").string()), ta::InputError);
}

// The same CSV and folds as ../shared/bench: our pooled 10-fold accuracy must agree with the
// peers' measured one (RESULTS.md: ranger 0.514, scikit-learn 0.510 emotion; 0.546 / 0.551
// gesture, 500 trees, mtry 7). Needs the CSV written by make_synth.py; skipped without it.
TEST(Forest, AgreesWithPeerAccuracyOnSharedCsv) {
  const char* env = std::getenv("TOUCHAFFECT_SYNTH_CSV");
  std::string path = env ? env : "/tmp/touchaffect-synth-42.csv";
  if (!std::filesystem::exists(path)) {
    // ../shared beside the checkout (as in CI).
    const std::string gen = std::string(TOUCHAFFECT_SOURCE_DIR) + "/../shared/bench/make_synth.py";
    if (!std::filesystem::exists(gen) || !std::filesystem::exists("/usr/bin/python3"))
      GTEST_SKIP() << "no make_synth.py";
    // Written beside the target and renamed: a concurrent or interrupted run never sees half.
    const std::string partial = path + ".partial." + std::to_string(getpid());
    if (std::system(
            ("/usr/bin/python3 '" + gen + "' --seed 42 --out '" + partial + "' >/dev/null 2>&1")
                .c_str()) != 0) {
      std::filesystem::remove(partial);
      GTEST_SKIP() << "make_synth.py failed (needs numpy)";
    }
    std::filesystem::rename(partial, path);
  }
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<float>> rows;
  std::vector<int> emotion, fold;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ','))
      v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 55u);
    emotion.push_back(int(v[1]));
    fold.push_back(int(v[3]));
    rows.emplace_back(v.begin() + 7, v.end());
  }
  const int n = int(rows.size());
  int correct = 0;
  for (int k = 0; k < 10; ++k) {
    std::vector<int> tr, te;
    for (int i = 0; i < n; ++i)
      (fold[size_t(i)] == k ? te : tr).push_back(i);
    ta::FeatureMatrix xt(int64_t(tr.size()), 48), xs(int64_t(te.size()), 48);
    std::vector<int> yt;
    for (size_t i = 0; i < tr.size(); ++i) {
      for (int j = 0; j < 48; ++j)
        xt(int64_t(i), j) = rows[size_t(tr[i])][size_t(j)];
      yt.push_back(emotion[size_t(tr[i])]);
    }
    for (size_t i = 0; i < te.size(); ++i)
      for (int j = 0; j < 48; ++j)
        xs(int64_t(i), j) = rows[size_t(te[i])][size_t(j)];
    ta::Forest forest;
    ta::ForestOptions o;
    o.trees = 200;  // fewer than the peers' 500 to keep the test fast; accuracy has converged
    o.mtry = 7;
    o.threads = 2;
    forest.train(xt, yt, 9, o);
    const std::vector<int> pred = forest.predict(xs);
    for (size_t i = 0; i < te.size(); ++i)
      correct += pred[i] == emotion[size_t(te[i])];
  }
  const double acc = double(correct) / n;
  EXPECT_NEAR(acc, 0.512, 0.02) << "peers: ranger 0.514, scikit-learn 0.510";
}

}  // namespace
