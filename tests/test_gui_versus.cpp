// The Uncertainty tab's Compare... panel (app/gui/versus_panel), driven headless as a researcher
// uses it: open the panel, pick the positive-valence preset, press Run; the comparison runs in
// the background and shows core/evaluation/versus's numbers, those `report --versus-subset` writes;
// Cancel leaves no result and a panel that runs again; a new analysis marks the result stale.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/gui/gui.hpp"
#include "command_runner.hpp"
#include "core/evaluation/versus.hpp"
#include "gui_driver.hpp"
#include "io/open_study.hpp"
#include "views/chart.hpp"

namespace ta {
namespace {

using namespace std::chrono_literals;

using testing::contains;

const std::shared_ptr<const Study>& smallStudy() {
  static const auto s = testing::smallSimulatedStudy(8, 0.5);
  return s;
}

AnalysisOptions smallOptions() {
  AnalysisOptions o;
  o.forest.trees = 20;
  o.forest.threads = 2;
  o.folds = 3;
  o.individual = false;
  o.gestures = false;
  o.explain.lopo = false;
  o.explain.importance = false;
  o.significance.bootstrap.resamples = 300;
  o.significance.paired.bootstrap = o.significance.bootstrap;
  return o;
}

const std::shared_ptr<const Analysis>& smallAnalysis() {
  static const auto a =
      std::make_shared<const Analysis>(analyzeStudy(*smallStudy(), smallOptions()));
  return a;
}

// The interactive app on the small study's analysis, on the Uncertainty tab, answering the mouse.
struct Headless {
  std::unique_ptr<app::Platform> platform;
  std::unique_ptr<app::App> app;
  explicit Headless(std::shared_ptr<const Analysis> analysis) {
    platform = app::createHeadlessPlatform(app::screenshotPlatformOptions(1280, 800, 1));
    app = std::make_unique<app::App>(*platform, smallStudy(), "", analysis->options);
    app->setAnalysis(std::move(analysis));
    app->setPointerInput(true);
    app->commands().push(views::SelectTabCommand{"significance"});
    for (int f = 0; f < 3; ++f)
      frame(ImVec2(-1, -1), false);
  }
  void frame(ImVec2 at, bool down) { testing::pointerFrame(*platform, *app, at, down); }
  // Hover, press, release on the panel's control `name`; false when it is not on screen.
  bool click(const std::string& name) {
    const std::optional<ImVec2> at = app->versusPanel().controlAt(name);
    if (!at) return false;
    frame(*at, false);
    frame(*at, true);
    frame(*at, false);
    frame(ImVec2(-1, -1), false);
    return true;
  }
  // Frames until the panel's run ends; the messages the last frame showed.
  std::vector<std::string> waitForRun() {
    const auto t0 = std::chrono::steady_clock::now();
    while (app->versusPanel().running() && std::chrono::steady_clock::now() - t0 < 120s) {
      frame(ImVec2(-1, -1), false);
      std::this_thread::sleep_for(5ms);
    }
    frame(ImVec2(-1, -1), false);
    frame(ImVec2(-1, -1), false);
    return views::messagesShown();
  }
};

Significance coreComparison(const Analysis& a, const EmotionSubset& subset) {
  SignificanceOptions o = a.options.significance;
  o.versusSubset = subset;
  Significance s;
  addVersusRuns(*smallStudy(), a, o, s, nullptr);
  return s;
}

TEST(GuiVersus, RunFromTheUncertaintyTabShowsTheSubsetComparisonOfCore) {
  Headless h(smallAnalysis());
  app::VersusPanel& panel = h.app->versusPanel();
  ASSERT_FALSE(panel.controlAt("run")) << "the panel opens closed";
  ASSERT_TRUE(h.click("header"));
  ASSERT_TRUE(h.click("positive valence"));
  ASSERT_TRUE(h.click("run"));
  EXPECT_TRUE(panel.running() || panel.result());
  const std::vector<std::string> shown = h.waitForRun();
  ASSERT_TRUE(panel.result()) << panel.message();
  EXPECT_EQ(panel.message(), "");
  EXPECT_EQ(panel.fraction(), 1.0);

  const Significance s = coreComparison(*smallAnalysis(), positiveValence(smallStudy()->emotions));
  const views::VersusSnapshot& r = *panel.result();
  ASSERT_EQ(r.comparisons.size(), 2u);
  ASSERT_EQ(s.comparisons.size(), 2u);
  EXPECT_EQ(r.title, "positive valence vs all emotions");
  EXPECT_EQ(r.other.interval.estimate, s.intervals[0].interval.estimate);
  EXPECT_EQ(r.other.interval.lower, s.intervals[0].interval.lower);
  EXPECT_EQ(r.other.interval.upper, s.intervals[0].interval.upper);
  EXPECT_EQ(r.base.interval.estimate, smallAnalysis()->affectPooled->accuracy);
  for (size_t k = 0; k < 2; ++k) {
    const PairedComparison &got = r.comparisons[k], &want = s.comparisons[k];
    EXPECT_EQ(got.name, want.name);
    EXPECT_EQ(got.meanDifference, want.meanDifference);
    EXPECT_EQ(got.difference.lower, want.difference.lower);
    EXPECT_EQ(got.difference.upper, want.difference.upper);
    EXPECT_EQ(got.pValue, want.pValue);
    EXPECT_EQ(got.positive, want.positive);
    EXPECT_EQ(got.negative, want.negative);
    // What the view shows is core's numbers, formatted.
    EXPECT_TRUE(contains(shown, views::versusComparisonText(want))) << want.name;
    // The chart's dots: one per participant, their mean the comparison's mean.
    ASSERT_EQ(r.pairs[k].a.size(), smallStudy()->participants.size());
    double sum = 0;
    for (size_t p = 0; p < r.pairs[k].a.size(); ++p)
      sum += r.pairs[k].a[p] - r.pairs[k].b[p];
    EXPECT_NEAR(sum / double(r.pairs[k].a.size()), want.meanDifference, 1e-12);
  }
  EXPECT_TRUE(contains(shown, views::versusAccuracyText(s.intervals[0])));
  EXPECT_FALSE(contains(shown, "comparison stale"));

  // A retrain with other settings: the comparison on screen is from the previous ones.
  auto other = std::make_shared<Analysis>(*smallAnalysis());
  other->options.forest.trees = 21;
  h.app->setAnalysis(other);
  h.frame(ImVec2(-1, -1), false);
  h.frame(ImVec2(-1, -1), false);
  EXPECT_TRUE(contains(views::messagesShown(), "comparison stale"));
}

TEST(GuiVersus, CancelLeavesNoResultAndAPanelThatRunsAgain) {
  auto slow = std::make_shared<Analysis>(*smallAnalysis());
  slow->options.forest.trees = 50000;  // the second run grows this many trees per fold
  Headless h(slow);
  app::VersusPanel& panel = h.app->versusPanel();
  ASSERT_TRUE(h.click("header"));
  ASSERT_TRUE(h.click("positive valence"));
  ASSERT_TRUE(h.click("run"));
  ASSERT_TRUE(panel.running()) << panel.message();
  std::this_thread::sleep_for(100ms);
  h.frame(ImVec2(-1, -1), false);
  EXPECT_GT(panel.fraction(), 0.0);
  EXPECT_LT(panel.fraction(), 1.0);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(h.click("cancel"));
  const std::vector<std::string> shown = h.waitForRun();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  EXPECT_FALSE(panel.running());
  EXPECT_FALSE(panel.result());
  EXPECT_EQ(panel.message(), "cancelled");
  EXPECT_TRUE(contains(shown, "cancelled"));
  EXPECT_TRUE(panel.controlAt("run"));
  EXPECT_FALSE(panel.controlAt("cancel"));

  // The same panel on the quick analysis: a full result, the cancel forgotten.
  panel.start(smallStudy(), smallAnalysis(), {positiveValence(smallStudy()->emotions), {}});
  panel.wait();
  ASSERT_TRUE(panel.result()) << panel.message();
  EXPECT_EQ(panel.message(), "");
}

// The panel's numbers are the report's: the same study, the report's settings, the JSON's numbers.
TEST(GuiVersus, TheNumbersAreThoseOfReportVersusSubset) {
  if (!testing::touchaffectBuilt()) GTEST_SKIP() << "touchaffect not built";
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ta_gui_versus_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "s.h5").string();
  ASSERT_EQ(
      testing::runTouchaffect("simulate --participants 6 --scale 0.3 -q -o '" + path + "'", dir)
          .code,
      0);
  const testing::CommandResult report = testing::runTouchaffect(
      "report '" + path +
          "' --trees 10 --folds 3 --no-individual --bootstrap 200 --quiet --json "
          "--versus-subset positive-valence",
      dir);
  ASSERT_EQ(report.code, 0) << report.err;
  const nlohmann::json j = nlohmann::json::parse(report.out)["significance"];

  // The analysis the GUI shows for the report's settings (--trees 10 --folds 3 --no-individual
  // --bootstrap 200; seed 1).
  const Study study = io::openStudy(path);
  AnalysisOptions o;
  o.forest.trees = 10;
  o.folds = 3;
  o.individual = false;
  o.significance.bootstrap.resamples = 200;
  o.significance.paired.bootstrap = o.significance.bootstrap;
  const Analysis a = analyzeStudy(study, o);
  ASSERT_EQ(a.significance.find("affect_pooled")->lower,
            j["intervals"]["affect_pooled"]["lower"].get<double>());

  const auto r = app::runVersus(study, a, {positiveValence(study.emotions), {}});
  const nlohmann::json& other = j["intervals"]["versus_subset_pooled"];
  EXPECT_EQ(r->other.interval.estimate, other["estimate"].get<double>());
  EXPECT_EQ(r->other.interval.lower, other["lower"].get<double>());
  EXPECT_EQ(r->other.interval.upper, other["upper"].get<double>());
  EXPECT_EQ(r->base.interval.upper, j["intervals"]["affect_pooled"]["upper"].get<double>());
  size_t matched = 0;
  for (const PairedComparison& c : r->comparisons)
    for (const nlohmann::json& jc : j["paired_comparisons"]) {
      if (jc["comparison"] != c.name) continue;
      ++matched;
      EXPECT_EQ(c.participants, jc["participants"].get<int>());
      EXPECT_EQ(c.meanDifference, jc["mean_difference"].get<double>());
      EXPECT_EQ(c.difference.lower, jc["difference_interval"]["lower"].get<double>());
      EXPECT_EQ(c.difference.upper, jc["difference_interval"]["upper"].get<double>());
      EXPECT_EQ(c.effectSize, jc["effect_size_dz"].get<double>());
      EXPECT_EQ(c.pValue, jc["p_value"].get<double>());
      EXPECT_EQ(c.positive, jc["positive"].get<int>());
      EXPECT_EQ(c.negative, jc["negative"].get<int>());
      EXPECT_EQ(c.signTestP, jc["sign_test_p_value"].get<double>());
    }
  EXPECT_EQ(matched, 2u);

  // The headless export shows the panel with a comparison; a bad subset fails before training.
  const std::string shots = "screenshot '" + path + "' -o '" + (dir / "shots").string() +
                            "' --view significance --trees 10 --folds 3 --no-individual "
                            "--live-trees 0 -q ";
  const testing::CommandResult shot =
      testing::runTouchaffect(shots + "--versus-subset positive-valence", dir);
  EXPECT_EQ(shot.code, 0) << shot.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "shots" / "significance.png"));
  const testing::CommandResult bad = testing::runTouchaffect(shots + "--versus-subset e1,e99", dir);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("--versus-subset"), std::string::npos) << bad.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ta
