// The Features view as a researcher uses it, driven headless (EGL) with ImGui's own mouse: a point
// of the two-feature scatter, hovered and clicked, opens its trial in the FSR map; and the
// scatter's figure carries the trials behind its points.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

#include "app/gui/gui.hpp"
#include "command_runner.hpp"
#include "core/evaluation/participant_share.hpp"
#include "gui_driver.hpp"
#include "gui_fixture.hpp"
#include "views/chart.hpp"
#include "views/confused_pairs.hpp"
#include "views/feature_scatter.hpp"
#include "views/figures.hpp"

namespace ta {
namespace {

constexpr auto& study = testing::sharedFixtureStudy;
constexpr auto& analysis = testing::sharedFixtureAnalysis;

struct Headless {
  std::unique_ptr<app::Platform> platform;
  std::unique_ptr<app::App> app;
  Headless() {
    platform = app::createHeadlessPlatform(app::screenshotPlatformOptions(1400, 860, 1));
    app = std::make_unique<app::App>(*platform, study(), "", analysis()->options);
    app->setAnalysis(analysis());
    app->setPointerInput(true);
  }
  // One interactive frame with the mouse at `at`, its left button down or not.
  void frame(ImVec2 at, bool down) { testing::pointerFrame(*platform, *app, at, down); }
};

// A point with no other point within 8 px (so the click cannot pick a neighbour), away from the
// legend at the chart's top.
int isolatedPoint(const std::vector<ImVec2>& at) {
  for (size_t i = at.size(); i-- > 0;) {
    bool alone = true;
    for (size_t j = 0; j < at.size() && alone; ++j)
      alone = j == i || std::hypot(at[i].x - at[j].x, at[i].y - at[j].y) > 8;
    if (alone) return int(i);
  }
  return -1;
}

TEST(GuiFeatures, ClickingAScatterPointOpensItsTrialInTheFsrMap) {
  Headless h;
  h.app->commands().push(views::SelectTabCommand{"features"});
  for (int f = 0; f < 3; ++f)
    h.frame(ImVec2(-1, -1), false);
  ASSERT_EQ(h.app->currentTab(), "features");
  const views::FeatureScatter& s = h.app->featuresView().scatter();
  const std::vector<ImVec2>& at = h.app->featuresView().scatterScreen();
  ASSERT_EQ(s.points.size(), analysis()->sampleTrial.size());
  ASSERT_EQ(at.size(), s.points.size());
  // The points are the trials' feature values, coloured by their emotion.
  const FeatureMatrix& x = *analysis()->trialFeatures;
  for (const views::ScatterPoint& p : s.points) {
    EXPECT_EQ(p.x, x(p.trial, s.featureX));
    EXPECT_EQ(p.cls, study()->trials[size_t(p.trial)].emotion);
  }
  const int k = isolatedPoint(at);
  ASSERT_GE(k, 0);
  const int trial = s.points[size_t(k)].trial;
  ASSERT_NE(trial, h.app->ui().playback.trial) << "pick a trial that is not already selected";
  h.frame(at[size_t(k)], false);  // hover
  h.frame(at[size_t(k)], true);   // press: the view pushes the commands
  h.frame(at[size_t(k)], false);  // applied at the start of this frame
  h.frame(ImVec2(-1, -1), false);
  EXPECT_EQ(h.app->ui().playback.trial, trial);
  EXPECT_EQ(h.app->currentTab(), "fsr_map");
}

TEST(GuiFeatures, ClickingBesideThePointsSelectsNothing) {
  Headless h;
  h.app->commands().push(views::SelectTabCommand{"features"});
  for (int f = 0; f < 3; ++f)
    h.frame(ImVec2(-1, -1), false);
  const int before = h.app->ui().playback.trial;
  h.frame(ImVec2(5, 5), true);  // the sidebar's corner
  h.frame(ImVec2(5, 5), false);
  h.frame(ImVec2(-1, -1), false);
  EXPECT_EQ(h.app->ui().playback.trial, before);
  EXPECT_EQ(h.app->currentTab(), "features");
}

TEST(GuiFeatures, TheScatterFigureHasEveryTrialBehindItsPoints) {
  const Analysis& a = *analysis();
  ASSERT_EQ(views::figureUnavailable("feature_scatter", a), "");
  const std::string csv = views::figureCsv("feature_scatter", a);
  const std::string& fx =
      a.explanation.features[size_t(a.explanation.affectImportance->ranking[0])].name;
  const std::string& fy =
      a.explanation.features[size_t(a.explanation.affectImportance->ranking[1])].name;
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "trial,participant,emotion,gesture," + fx + "," + fy);
  EXPECT_EQ(size_t(std::count(csv.begin(), csv.end(), '\n')), 1 + a.sampleTrial.size());
  // Trial 0 is P01's first trial; its row names its participant, emotion and gesture.
  const Trial& t0 = study()->trials[0];
  const std::string row0 = "\n0," + study()->participants[size_t(t0.participant)] + "," +
                           a.emotions[size_t(t0.emotion)].code + "," +
                           a.gestureLabels[size_t(t0.gesture)] + ",";
  EXPECT_NE(csv.find(row0), std::string::npos) << csv.substr(0, 300);
  // The vector figure draws one circle per trial (the pixel comparison of tests/test_gui_figures
  // does not suit hundreds of touching dots of nine colours; this counts them instead).
  const std::string svg = views::figureSvg("feature_scatter", a, 1, {});
  size_t circles = 0;
  for (size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1))
    ++circles;
  EXPECT_EQ(circles, a.sampleTrial.size());
  EXPECT_NE(svg.find(">" + fx + "<"), std::string::npos);  // the axes name the features
  // Without an importance ranking there is no pair of features to show.
  Analysis none = a;
  none.explanation.affectImportance.reset();
  none.explanation.gestureImportance.reset();
  EXPECT_NE(views::figureUnavailable("feature_scatter", none), "");
}

// A participant chosen (what a click on the per-participant chart pushes) filters the confusion
// grid, the loss charts and fusion to their share of the results, with a banner; everyone again
// when the choice is cleared.
TEST(GuiFeatures, AChosenParticipantFiltersTheConfusionLossAndFusionViews) {
  Headless h;
  const int p = 1;
  const std::string& id = study()->participants[size_t(p)];
  const Analysis share = participantShare(*analysis(), p, id);
  auto shown = [&](const char* tab) {
    h.app->commands().push(views::SelectTabCommand{tab});
    h.frame(ImVec2(-1, -1), false);
    h.frame(ImVec2(-1, -1), false);
    return views::messagesShown();
  };
  h.app->commands().push(views::SetParticipantCommand{p});
  char title[64];
  std::snprintf(title, sizeof title, "%s, pooled (accuracy %.1f%%)", id.c_str(),
                100 * share.affectPooled->accuracy);
  const std::string banner = "Showing " + id + " only";
  const auto confusion = shown("confusion");
  EXPECT_TRUE(testing::contains(confusion, banner));
  EXPECT_TRUE(testing::contains(confusion, title)) << title;
  EXPECT_TRUE(testing::contains(shown("losses"), banner));
  EXPECT_TRUE(testing::contains(shown("fusion"), banner));

  h.app->commands().push(views::SetParticipantCommand{-1});
  const auto everyone = shown("confusion");
  EXPECT_FALSE(testing::contains(everyone, banner));
  std::snprintf(title, sizeof title, "Pooled (accuracy %.1f%%)",
                100 * analysis()->affectPooled->accuracy);
  EXPECT_TRUE(testing::contains(everyone, title)) << title;
}

// Save figures while a participant is shown: the confusion, loss and fusion figures are their share
// (titled and named after them), saved beside everyone's figures of the other views.
TEST(GuiFeatures, SaveFiguresWritesAChosenParticipantsShareUnderTheirName) {
  namespace fs = std::filesystem;
  Headless h;
  const fs::path dir = fs::temp_directory_path() / ("ta-figures-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  h.app->setFiguresDir(dir.string());  // not there yet: Save figures makes it
  const int p = 1;
  const std::string& id = study()->participants[size_t(p)];
  const Analysis share = participantShare(*analysis(), p, id);
  h.app->commands().push(views::SetParticipantCommand{p});
  h.app->commands().push(views::SaveFiguresCommand{});
  h.frame(ImVec2(-1, -1), false);
  h.frame(ImVec2(-1, -1), false);
  for (const char* figure : {"confusion_grid", "near_miss", "fusion_curve"}) {
    const fs::path stem = dir / (std::string(figure) + "_" + id);
    EXPECT_EQ(testing::slurp(stem.string() + ".csv"), views::figureCsv(figure, share)) << figure;
    EXPECT_NE(views::figureCsv(figure, share), views::figureCsv(figure, *analysis())) << figure;
    EXPECT_NE(testing::slurp(stem.string() + ".svg").find(id + " only"), std::string::npos)
        << figure;
    EXPECT_FALSE(fs::exists(dir / (std::string(figure) + ".csv"))) << figure;
  }
  EXPECT_EQ(testing::slurp(dir / "participants.csv"),
            views::figureCsv("participants", *analysis()));
  EXPECT_FALSE(fs::exists(dir / ("participants_" + id + ".csv")));
  fs::remove_all(dir);
}

// A confused pair (what a row of the Confused pairs tab pushes) shows its trials alone in the FSR
// map, the first of them on screen; "Show all trials" (an empty set) lifts it.
TEST(GuiFeatures, AConfusedPairShowsItsTrialsAloneInTheFsrMap) {
  Headless h;
  const RecogniserMetrics* r = analysis()->explanation.recogniser("affect_pooled");
  ASSERT_TRUE(r);
  ASSERT_FALSE(r->confusedPairs.empty());
  const ConfusedPair& pair = r->confusedPairs.front();
  std::vector<int> trials = views::trialsOfPair(*analysis(), pair);
  ASSERT_EQ(trials.size(), size_t(pair.count));
  for (int t : trials) {  // each is one of the pair mistaken for the other
    const int truth = study()->trials[size_t(t)].emotion;
    EXPECT_TRUE(truth == pair.a || truth == pair.b);
  }
  h.app->commands().push(views::ShowTrialsCommand{"the pair", trials});
  h.frame(ImVec2(-1, -1), false);
  h.frame(ImVec2(-1, -1), false);
  EXPECT_EQ(h.app->currentTab(), "fsr_map");
  std::sort(trials.begin(), trials.end());
  EXPECT_EQ(h.app->fsrMapView().shownTrials(), trials);
  EXPECT_EQ(h.app->ui().playback.trial, trials.front());
  EXPECT_TRUE(testing::contains(views::messagesShown(),
                                "Only the pair: " + std::to_string(trials.size()) + " trials"));
  h.app->commands().push(views::ShowTrialsCommand{});
  h.frame(ImVec2(-1, -1), false);
  h.frame(ImVec2(-1, -1), false);
  EXPECT_EQ(h.app->fsrMapView().shownTrials().size(), study()->trials.size());
}

// The Ablation tab's button pushes this command; the app retrains in the background and the
// view's status carries the result, compared with the analysis on screen.
TEST(GuiFeatures, AblationRunsInTheBackgroundBesideTheFullModel) {
  Headless h;
  h.app->commands().push(views::SelectTabCommand{"features"});
  h.frame(ImVec2(-1, -1), false);
  h.app->commands().push(views::AblateCommand{"group:accelerometer", false});
  h.app->commands().push(views::AblateCommand{"statistic:variance", false});
  h.frame(ImVec2(-1, -1), false);
  ASSERT_NE(h.app->ablations(), nullptr);
  ASSERT_TRUE(h.app->ablations()->waitIdle(std::chrono::seconds(60)));
  h.frame(ImVec2(-1, -1), false);
  const views::AblationStatus st = h.app->ablations()->status();
  EXPECT_FALSE(st.running);
  EXPECT_EQ(st.message, "");
  EXPECT_EQ(st.of, analysis());
  ASSERT_EQ(st.results.size(), 2u);
  EXPECT_EQ(st.results[0].key, "group:accelerometer");
  EXPECT_EQ(st.results[1].key, "statistic:variance");
  for (const AblationResult& r : st.results) {
    EXPECT_EQ(r.fullAccuracy, analysis()->affectPooled->pooledAccuracy);
    EXPECT_GT(r.featuresDropped, 0);
    EXPECT_EQ(r.change.participants, 3);
    EXPECT_TRUE(std::isfinite(r.ablatedAccuracy));
  }
  // An unknown group is a notice, not a crash.
  h.app->commands().push(views::AblateCommand{"group:nose", false});
  h.frame(ImVec2(-1, -1), false);
  EXPECT_NE(h.app->notice().find("group:nose"), std::string::npos) << h.app->notice();
}

}  // namespace
}  // namespace ta
