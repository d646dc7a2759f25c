// The study planner and learning curves (docs/planner.md): cells in a fixed order, parts that
// merge into the same bytes as one run (through the real binary, as a cluster would run it), a
// cache that gives the same plan, merge errors that name the part, and learning curves that rise
// with the training data.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "command_runner.hpp"
#include "core/error.hpp"
#include "core/planner/learning_curve.hpp"
#include "core/planner/study_plan.hpp"
#include "core/simulator/simulator.hpp"
#include "io/plan_json.hpp"

namespace {

namespace fs = std::filesystem;
using ta::testing::runTouchaffect;
using ta::testing::slurp;

TEST(Plan, CellsInOrderAndParts) {
  ta::PlanOptions o;
  o.participants = {10, 20, 30};
  o.trialScales = {0.5, 1};
  o.sensors = {56};
  const std::vector<ta::PlanCell> cells = ta::planCells(o);
  ASSERT_EQ(cells.size(), 6u);
  EXPECT_EQ(cells[1].participants, 20);
  EXPECT_EQ(cells[3].trialScale, 1.0);
  EXPECT_EQ(cells[5].index, 5);
  const auto part = ta::cellsOfPart(cells, 2, 4);
  ASSERT_EQ(part.size(), 2u);
  EXPECT_EQ(part[0].index, 1);
  EXPECT_EQ(part[1].index, 5);
  EXPECT_THROW(ta::cellsOfPart(cells, 5, 4), ta::InputError);
  o.participants = {1};
  EXPECT_THROW(ta::planCells(o), ta::InputError);
}

class PlanCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!ta::testing::touchaffectBuilt()) GTEST_SKIP() << "touchaffect not built";
    dir_ = fs::temp_directory_path() / ("ta_plan_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return "'" + (dir_ / name).string() + "'"; }
  ta::testing::CommandResult plan(const std::string& args) {
    return runTouchaffect(
        "plan --participants 4,5,6 --trial-scales 0.3 --trees 8 --folds 3 "
        "--bootstrap 100 --threads 2 -q " +
            args,
        dir_);
  }
  fs::path dir_;
};

TEST_F(PlanCommand, PartsMergeIntoTheSameBytesAsOneRun) {
  ASSERT_EQ(plan("-o " + path("whole.json")).code, 0);
  ASSERT_EQ(plan("--cells 1/2 -o " + path("a.json")).code, 0);
  ASSERT_EQ(plan("--cells 2/2 -o " + path("b.json")).code, 0);
  const auto merged = runTouchaffect(
      "plan -q --merge " + path("b.json") + " " + path("a.json") + " -o " + path("merged.json"),
      dir_);
  ASSERT_EQ(merged.code, 0) << merged.err;
  const std::string whole = slurp(dir_ / "whole.json");
  EXPECT_EQ(slurp(dir_ / "merged.json"), whole);
  const ta::io::PlanFile p = ta::io::parsePlanFile(whole, "whole.json");
  ASSERT_EQ(p.cells.size(), 3u);
  for (const ta::PlanCellResult& c : p.cells) {
    EXPECT_LT(c.accuracy.lower, c.accuracy.estimate);
    EXPECT_GT(c.accuracy.upper, c.accuracy.estimate);
    EXPECT_GE(c.power, 0.0);
    EXPECT_LE(c.power, 1.0);
  }
  // A part missing, or given twice: an error naming it.
  const auto missing = runTouchaffect("plan -q --merge " + path("a.json"), dir_);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("is in no part"), std::string::npos) << missing.err;
  const auto twice =
      runTouchaffect("plan -q --merge " + path("a.json") + " " + path("a.json"), dir_);
  EXPECT_EQ(twice.code, 1);
  EXPECT_NE(twice.err.find("given twice"), std::string::npos) << twice.err;
  // A part of another plan.
  ASSERT_EQ(runTouchaffect("plan --participants 4 --trial-scales 0.3 --trees 9 --folds 3 "
                           "--bootstrap 100 -q -o " +
                               path("other.json"),
                           dir_)
                .code,
            0);
  const auto other =
      runTouchaffect("plan -q --merge " + path("b.json") + " " + path("other.json"), dir_);
  EXPECT_EQ(other.code, 1);
  EXPECT_NE(other.err.find("another plan"), std::string::npos) << other.err;
}

TEST_F(PlanCommand, CachedCellsGiveTheSamePlan) {
  ASSERT_EQ(plan("--cache " + path("cache") + " -o " + path("first.json")).code, 0);
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "cache"))
    entries += e.path().extension() == ".json";
  EXPECT_EQ(entries, 3u);
  ASSERT_EQ(plan("--cache " + path("cache") + " -o " + path("second.json")).code, 0);
  EXPECT_EQ(slurp(dir_ / "second.json"), slurp(dir_ / "first.json"));
}

TEST(LearningCurve, RisesWithTrainingParticipants) {
  ta::SimulatorOptions sim;
  sim.participants = 9;
  sim.scale = 0.5;
  sim.threads = 2;
  const ta::Study study = ta::simulateStudy(sim);
  ta::LearningCurveOptions o;
  o.trainingParticipants = {1, 6};
  o.trialFractions = {0.2, 1.0};
  o.groups = 3;
  o.trees = 20;
  o.threads = 2;
  o.resamples = 200;
  const ta::LearningCurve c = ta::learningCurve(study, o);
  ASSERT_EQ(c.byParticipants.size(), 2u);
  ASSERT_EQ(c.byTrials.size(), 2u);
  EXPECT_EQ(c.participants, 9);
  EXPECT_LT(c.byParticipants[0].trainingSamples, c.byParticipants[1].trainingSamples);
  EXPECT_LT(c.byParticipants[0].accuracy.estimate, c.byParticipants[1].accuracy.estimate);
  EXPECT_LT(c.byTrials[0].trainingSamples, c.byTrials[1].trainingSamples);
  for (const auto& p : c.byTrials) {
    EXPECT_LE(p.accuracy.lower, p.accuracy.estimate);
    EXPECT_GE(p.accuracy.upper, p.accuracy.estimate);
  }
}

}  // namespace
