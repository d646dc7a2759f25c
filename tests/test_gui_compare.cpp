// The GUI's Compare tab (app/gui/compare_panel): the comparison runs in the background with
// progress that only moves forward, ends with what compareLearners gives on the same folds, and
// stops on Cancel.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "app/gui/compare_panel.hpp"
#include "core/simulator/simulator.hpp"
#include "gui_driver.hpp"

namespace ta {
namespace {

const std::shared_ptr<const Study>& smallStudy() {
  static const auto s = testing::smallSimulatedStudy(4, 0.5);
  return s;
}

AnalysisOptions smallOptions() {
  AnalysisOptions o;
  o.forest.trees = 20;
  o.forest.threads = 2;
  o.folds = 4;
  return o;
}

TEST(GuiCompare, RunsInTheBackgroundWithForwardProgressAndTheComparisonsNumbers) {
  app::ComparePanel panel;
  panel.settings().learners = {LearnerKind::Forest, LearnerKind::Logistic, LearnerKind::Knn};
  panel.start(smallStudy(), nullptr, smallOptions());
  double last = 0;
  int polls = 0;
  while (panel.running()) {
    const double f = panel.fraction();
    EXPECT_GE(f, last - 1e-12);
    EXPECT_LE(f, 1.0);
    last = f;
    ++polls;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  panel.wait();
  EXPECT_EQ(panel.fraction(), 1.0);
  ASSERT_TRUE(panel.result()) << panel.message();
  const views::CompareSnapshot& s = *panel.result();
  ASSERT_EQ(s.comparison.learners.size(), 3u);
  EXPECT_EQ(s.comparison.lossKeys.size(), 6u);
  EXPECT_EQ(s.label, "emotions");
  EXPECT_FALSE(s.tuned);

  // The same as compareLearners on the analysis' pooled folds.
  const CompareProblem p =
      compareProblem(*smallStudy(), extractFeatures(*smallStudy(), FeatureOptions{}), true, "s");
  CompareOptions o;
  o.cv = pooledProtocol(smallOptions());
  o.cv.learner.tune = false;
  o.learners = panel.settings().learners;
  o.losses = p.losses;
  const Comparison c = compareLearners(p.x, p.labels, p.classes, p.participants, o);
  EXPECT_EQ(s.samples, int(p.labels.size()));
  for (size_t k = 0; k < c.learners.size(); ++k) {
    EXPECT_EQ(s.comparison.learners[k].kind, c.learners[k].kind);
    EXPECT_DOUBLE_EQ(s.comparison.learners[k].accuracy.estimate, c.learners[k].accuracy.estimate);
    EXPECT_DOUBLE_EQ(s.comparison.learners[k].pValue, c.learners[k].pValue);
  }
}

TEST(GuiCompare, CancelStopsARun) {
  app::ComparePanel panel;
  panel.settings().learners = {LearnerKind::Forest, LearnerKind::Svm};
  panel.settings().tune = true;
  AnalysisOptions o = smallOptions();
  o.forest.trees = 2000;  // long enough to be caught running
  panel.start(smallStudy(), nullptr, o);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  panel.cancel();
  const auto t0 = std::chrono::steady_clock::now();
  panel.wait();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  EXPECT_FALSE(panel.result());
  EXPECT_EQ(panel.message(), "cancelled");
}

}  // namespace
}  // namespace ta
