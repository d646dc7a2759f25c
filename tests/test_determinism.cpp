// Determinism: the same inputs and seed give bit-identical results for any thread count, and the
// same result when run again. Compared bitwise (memcmp of the float data), not with a tolerance:
// a result that changes in the last bit with the thread count is a race or an order dependence.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/evaluation/analysis.hpp"
#include "core/features/features.hpp"
#include "core/simulator/simulator.hpp"
#include "core/study.hpp"
#include "io/csv_import.hpp"
#include "io/haart.hpp"

namespace fs = std::filesystem;

namespace ta {
namespace {

template <typename Matrix>
::testing::AssertionResult sameBits(const Matrix& a, const Matrix& b, const std::string& what) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << what << ": shape " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  if (a.size() > 0 &&
      std::memcmp(a.data(), b.data(), sizeof(typename Matrix::Scalar) * size_t(a.size())) != 0)
    return ::testing::AssertionFailure() << what << ": values differ";
  return ::testing::AssertionSuccess();
}

// Bitwise, so NaN entries (classes without samples) compare equal to themselves.
bool sameDoubles(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}

// Everything a study holds, compared exactly.
::testing::AssertionResult sameStudy(const Study& a, const Study& b) {
  if (a.name != b.name || a.description != b.description)
    return ::testing::AssertionFailure() << "name/description differ";
  if (a.layout.channelCount() != b.layout.channelCount() ||
      a.layout.hasAccelerometer != b.layout.hasAccelerometer ||
      a.layout.gridRows != b.layout.gridRows || a.layout.gridCols != b.layout.gridCols)
    return ::testing::AssertionFailure() << "layouts differ";
  for (int c = 0; c < a.layout.channelCount(); ++c) {
    const auto &p = a.layout.pressure[c], &q = b.layout.pressure[c];
    if (p.name != q.name || p.region != q.region ||
        std::memcmp(p.position.data(), q.position.data(), sizeof(float) * 3) != 0)
      return ::testing::AssertionFailure() << "channel " << c << " differs";
  }
  if (a.gestures != b.gestures || a.participants != b.participants ||
      a.emotions.size() != b.emotions.size())
    return ::testing::AssertionFailure() << "vocabularies differ";
  if (a.survey.gestures != b.survey.gestures || a.survey.ratings != b.survey.ratings)
    return ::testing::AssertionFailure() << "surveys differ";
  if (a.trials.size() != b.trials.size())
    return ::testing::AssertionFailure()
           << a.trials.size() << " vs " << b.trials.size() << " trials";
  for (size_t i = 0; i < a.trials.size(); ++i) {
    const Trial &s = a.trials[i], &t = b.trials[i];
    if (s.id != t.id || s.participant != t.participant || s.emotion != t.emotion ||
        s.gesture != t.gesture || s.sampleRate != t.sampleRate || s.conditions != t.conditions)
      return ::testing::AssertionFailure() << "trial " << i << " labels differ";
    auto r = sameBits(s.pressure, t.pressure, "trial " + s.id + " pressure");
    if (!r) return r;
    r = sameBits(s.accel, t.accel, "trial " + s.id + " accel");
    if (!r) return r;
  }
  return ::testing::AssertionSuccess();
}

SimulatorOptions smallSimulation(int threads) {
  SimulatorOptions o;
  o.seed = 7;
  o.participants = 5;
  o.scale = 0.25;
  o.threads = threads;
  return o;
}

TEST(Determinism, SimulatedStudyIsIdenticalForAnyThreadCount) {
  const Study one = simulateStudy(smallSimulation(1));
  ASSERT_GT(one.trials.size(), 20u);
  EXPECT_TRUE(sameStudy(one, simulateStudy(smallSimulation(2))));
  EXPECT_TRUE(sameStudy(one, simulateStudy(smallSimulation(3))));
  EXPECT_TRUE(sameStudy(one, simulateStudy(smallSimulation(1))));  // and run to run
}

TEST(Determinism, SimulatedStudyDependsOnTheSeed) {
  // Guards the test above against comparing two constant outputs.
  SimulatorOptions other = smallSimulation(2);
  other.seed = 8;
  EXPECT_FALSE(sameStudy(simulateStudy(smallSimulation(2)), simulateStudy(other)));
}

TEST(Determinism, FeaturesAreIdenticalForAnyThreadCount) {
  const Study study = simulateStudy(smallSimulation(2));
  FeatureOptions o;
  o.threads = 1;
  const FeatureMatrix one = extractFeatures(study, o);
  ASSERT_EQ(size_t(one.rows()), study.trials.size());
  for (int threads : {2, 3, 1}) {
    o.threads = threads;
    EXPECT_TRUE(sameBits(one, extractFeatures(study, o), std::to_string(threads) + " threads"));
  }
  // Switched options go through the same parallel path.
  o.varianceDivisor = VarianceDivisor::Population;
  o.excludeDcBin = false;
  o.threads = 1;
  const FeatureMatrix variant = extractFeatures(study, o);
  o.threads = 2;
  EXPECT_TRUE(sameBits(variant, extractFeatures(study, o), "population variance, DC bin"));
}

TEST(Determinism, CsvImportIsIdenticalForAnyThreadCount) {
  const fs::path example = fs::path(TOUCHAFFECT_SOURCE_DIR) / "tests" / "data" / "example";
  io::ImportOptions o;
  o.surveyPath = (example / "survey.csv").string();
  o.layoutPath = (example / "layout.csv").string();
  o.threads = 1;
  const Study one = io::importManifest((example / "manifest.csv").string(), o);
  o.threads = 2;
  EXPECT_TRUE(sameStudy(one, io::importManifest((example / "manifest.csv").string(), o)));
  o.threads = 4;
  EXPECT_TRUE(sameStudy(one, io::importManifest((example / "manifest.csv").string(), o)));
}

// A small HAART-format folder: 12 recordings of 3 frames each.
fs::path writeHaartFixture() {
  const fs::path dir =
      fs::temp_directory_path() / ("ta_determinism_haart_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream manifest(dir / "manifest.csv");
  manifest << "file,participant,substrate,cover,gesture,challenge_split,n_frames\n";
  const char* gestures[] = {"notouch", "constant", "pat", "rub", "scratch", "stroke", "tickle"};
  for (int i = 0; i < 12; ++i) {
    const std::string name = "r" + std::to_string(i) + ".csv.gz";
    manifest << name << ",P" << (1 + i % 4) << ",foam,fur," << gestures[i % 7] << ","
             << (i % 4 < 2 ? "test" : "train") << ",3\n";
    std::string text;
    for (int line = 0; line < 30; ++line) {
      for (int c = 0; c < 10; ++c)
        text += (c ? "," : "") + std::to_string(1023 - (i * 31 + line * 7 + c * 13) % 500);
      text += "\n";
    }
    gzFile gz = gzopen((dir / name).c_str(), "wb");
    gzwrite(gz, text.data(), unsigned(text.size()));
    gzclose(gz);
  }
  return dir;
}

TEST(Determinism, HaartLoadIsIdenticalForAnyThreadCount) {
  const fs::path dir = writeHaartFixture();
  io::HaartOptions o;
  o.threads = 1;
  const Study one = io::loadHaart(dir.string(), o);
  ASSERT_EQ(one.trials.size(), 12u);
  o.threads = 2;
  EXPECT_TRUE(sameStudy(one, io::loadHaart(dir.string(), o)));
  o.threads = 5;
  EXPECT_TRUE(sameStudy(one, io::loadHaart(dir.string(), o)));
  fs::remove_all(dir);
}

// The whole report (analyzeStudy: pooled and individual affect CV, gesture CV with shared folds,
// loss tables, fusion sweep) on 1 and 2 threads.
TEST(Determinism, AnalysisIsIdenticalForAnyThreadCount) {
  const Study study = simulateStudy(smallSimulation(2));
  auto run = [&](int threads) {
    AnalysisOptions o;
    o.forest.trees = 12;
    o.forest.threads = threads;
    o.features.threads = threads;
    o.folds = 3;
    return analyzeStudy(study, o);
  };
  const Analysis a = run(1), b = run(2);
  ASSERT_TRUE(a.affectPooled && b.affectPooled);
  EXPECT_TRUE(sameBits(a.affectPooled->probabilities, b.affectPooled->probabilities, "affect"));
  EXPECT_EQ(a.affectPooled->fold, b.affectPooled->fold);
  ASSERT_TRUE(a.affectIndividual && b.affectIndividual);
  EXPECT_TRUE(
      sameBits(a.affectIndividual->probabilities, b.affectIndividual->probabilities, "individual"));
  EXPECT_TRUE(sameBits(a.affectIndividual->rowNormalised, b.affectIndividual->rowNormalised,
                       "individual row-normalised"));
  ASSERT_TRUE(a.gesturePooled && b.gesturePooled);
  EXPECT_TRUE(sameBits(a.gesturePooled->probabilities, b.gesturePooled->probabilities, "gesture"));
  ASSERT_EQ(a.sweep.has_value(), b.sweep.has_value());
  if (a.sweep) {
    EXPECT_TRUE(sameDoubles(a.sweep->recogniserAccuracy, b.sweep->recogniserAccuracy));
    EXPECT_TRUE(sameDoubles(a.sweep->oracleAccuracy, b.sweep->oracleAccuracy));
  }
  ASSERT_EQ(a.grid.has_value(), b.grid.has_value());
  if (a.grid) {
    ASSERT_EQ(a.grid->pooled.size(), b.grid->pooled.size());
    for (size_t i = 0; i < a.grid->pooled.size(); ++i)
      EXPECT_TRUE(
          sameDoubles(a.grid->pooled[i].classifier.perClass, b.grid->pooled[i].classifier.perClass))
          << a.grid->pooled[i].key;
  }
}

}  // namespace
}  // namespace ta
