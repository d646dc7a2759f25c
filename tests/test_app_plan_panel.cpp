// The GUI's Plan tab (app/gui/plan_panel): the sweep runs in the background with progress, gives
// the planner's own results, reuses cached cells on a rerun, and stops when cancelled.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "app/gui/plan_panel.hpp"

namespace {

ta::PlanOptions tiny() {
  ta::PlanOptions o;
  o.participants = {4, 5};
  o.trialScales = {0.3};
  o.trees = 8;
  o.folds = 3;
  o.resamples = 100;
  o.threads = 2;
  return o;
}

void waitFor(const ta::app::PlanPanel& panel) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (panel.running() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_FALSE(panel.running());
}

TEST(PlanPanel, RunsInTheBackgroundAndCachesCells) {
  ta::app::PlanPanel panel;
  panel.start(tiny());
  waitFor(panel);
  const std::vector<ta::PlanCellResult> first = panel.results();
  ASSERT_EQ(first.size(), 2u) << panel.message();
  EXPECT_DOUBLE_EQ(panel.fraction(), 1.0);
  const ta::PlanCellResult direct = ta::runPlanCell(tiny(), ta::planCells(tiny())[1]);
  EXPECT_EQ(first[1].accuracy.estimate, direct.accuracy.estimate);
  EXPECT_EQ(first[1].accuracy.lower, direct.accuracy.lower);
  EXPECT_EQ(first[1].power, direct.power);
  const auto t = std::chrono::steady_clock::now();
  panel.start(tiny());  // every cell cached
  waitFor(panel);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(), 1.0);
  const std::vector<ta::PlanCellResult> second = panel.results();
  ASSERT_EQ(second.size(), 2u);
  EXPECT_EQ(second[0].accuracy.estimate, first[0].accuracy.estimate);
  EXPECT_NE(panel.message().find("done"), std::string::npos) << panel.message();
}

TEST(PlanPanel, CancelStopsTheRun) {
  ta::app::PlanPanel panel;
  ta::PlanOptions o = tiny();
  o.participants = {6, 7, 8, 9};
  o.trees = 200;
  panel.start(o);
  panel.cancel();
  waitFor(panel);
  EXPECT_EQ(panel.message(), "cancelled");
  EXPECT_LT(panel.results().size(), 4u);
}

}  // namespace
