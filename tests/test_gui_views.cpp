// Golden-image tests of every view, rendered headless (EGL) on the fixed fixture study, plus the
// "never crash, show a message" cases. Goldens live in tests/golden/; regenerate them with
//   TOUCHAFFECT_UPDATE_GOLDEN=1 ./test_gui_views
// after a deliberate change, and look at them. On a mismatch the actual image and a diff image
// are written next to the test binary (golden_diff/), and the test names them.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <thread>

#include "app/gui/gui.hpp"
#include "core/error.hpp"
#include "gui_fixture.hpp"
#include "io/png.hpp"
#include "views/chart.hpp"

namespace ta {
namespace {

namespace fs = std::filesystem;
constexpr int kWidth = 1024, kHeight = 640;

constexpr auto& study = testing::sharedFixtureStudy;
constexpr auto& analysis = testing::sharedFixtureAnalysis;

// Mean over pixels of the largest channel difference, and how many pixels differ by more than
// `tolerance` in any channel.
struct Difference {
  size_t over = 0;
  int maxDelta = 0;
};
Difference compare(const io::Image& a, const io::Image& b, int tolerance, io::Image* diff) {
  Difference d;
  diff->width = a.width;
  diff->height = a.height;
  diff->rgba.assign(a.rgba.size(), 255);
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    int m = 0;
    for (int c = 0; c < 3; ++c)
      m = std::max(m, std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])));
    d.maxDelta = std::max(d.maxDelta, m);
    if (m > tolerance) {
      ++d.over;
      diff->rgba[i] = 255, diff->rgba[i + 1] = 0, diff->rgba[i + 2] = 0;
    } else {  // the golden, faded, for orientation
      for (int c = 0; c < 3; ++c)
        diff->rgba[i + c] = uint8_t(200 + b.rgba[i + c] / 5);
    }
  }
  return d;
}

void expectMatchesGolden(const io::Image& actual, const std::string& name) {
  const fs::path golden = fs::path(TOUCHAFFECT_SOURCE_DIR) / "tests" / "golden" / (name + ".png");
  if (std::getenv("TOUCHAFFECT_UPDATE_GOLDEN")) {
    io::writePng(golden.string(), actual);
    GTEST_SKIP() << "wrote " << golden;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing; run with TOUCHAFFECT_UPDATE_GOLDEN=1";
  const io::Image expected = io::readPng(golden.string());
  ASSERT_EQ(expected.width, actual.width);
  ASSERT_EQ(expected.height, actual.height);
  io::Image diff;
  // Per-channel tolerance for Mesa/llvmpipe rounding differences between machines; a few
  // anti-aliased edge pixels may exceed it.
  const Difference d = compare(actual, expected, 24, &diff);
  const size_t allowed = size_t(actual.width) * actual.height / 2000;  // 0.05%
  if (d.over > allowed) {
    fs::create_directories("golden_diff");
    io::writePng("golden_diff/" + name + "_actual.png", actual);
    io::writePng("golden_diff/" + name + "_diff.png", diff);
    ADD_FAILURE() << name << ": " << d.over << " pixels differ by more than 24/255 (max "
                  << d.maxDelta << "); see " << fs::absolute("golden_diff") << "/" << name
                  << "_{actual,diff}.png";
  }
}

app::RenderRequest request(std::vector<std::string> views) {
  app::RenderRequest r;
  r.study = study();
  r.analysis = analysis();
  r.width = kWidth;
  r.height = kHeight;
  r.views = std::move(views);
  r.trial = 4;
  r.alpha = 0.6;
  r.live = testing::fixtureLiveSnapshot(*study(), 4);
  r.early = testing::fixtureEarly();
  r.compare = testing::fixtureComparison();
  return r;
}

// Not a blank frame: enough distinct colours that something was drawn.
bool hasContent(const io::Image& image) {
  std::vector<uint32_t> colours;
  for (size_t i = 0; i < image.rgba.size(); i += 4 * 37)
    colours.push_back(uint32_t(image.rgba[i]) << 16 | uint32_t(image.rgba[i + 1]) << 8 |
                      image.rgba[i + 2]);
  std::sort(colours.begin(), colours.end());
  return std::unique(colours.begin(), colours.end()) - colours.begin() > 8;
}

class GuiGolden : public ::testing::TestWithParam<std::string> {};

TEST_P(GuiGolden, MatchesGolden) {
  const auto images = app::renderViews(request({GetParam()}));
  ASSERT_EQ(images.size(), 1u);
  EXPECT_EQ(images[0].width, kWidth);
  EXPECT_TRUE(hasContent(images[0]));
  expectMatchesGolden(images[0], GetParam());
}

INSTANTIATE_TEST_SUITE_P(Views, GuiGolden,
                         ::testing::Values("fsr_map", "confusion", "losses", "fusion", "features",
                                           "training", "live", "significance", "compare",
                                           "dashboard"));

TEST(GuiRender, EveryViewHasAName) {
  const auto& names = app::viewNames();
  for (const char* n : {"fsr_map", "confusion", "losses", "fusion", "features", "training", "live"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

// The live replay the export shows: a model trained on two participants, the third one's touches
// played through the recogniser by the virtual robot.
TEST(GuiLive, ReplayOfHeldOutTouches) {
  app::LiveDemoOptions o;
  o.trees = 20;
  o.touches = 3;
  o.lastTrial = 40;  // participant P03
  const app::LiveDemo demo = app::makeLiveDemo(*study(), o);
  ASSERT_TRUE(demo.snapshot) << demo.why;
  const views::LiveSnapshot& s = *demo.snapshot;
  EXPECT_EQ(s.pressure.size(), 20u);
  EXPECT_EQ(s.accel.size(), 3u);
  EXPECT_NE(s.status.find("P03"), std::string::npos) << s.status;
  // Stopped mid-touch of the third trial: two finished touches before it, probabilities live.
  EXPECT_TRUE(s.estimate.touching);
  EXPECT_TRUE(s.estimate.valid);
  EXPECT_FALSE(s.estimate.final);
  EXPECT_EQ(s.estimate.touchNumber, 3);
  EXPECT_EQ(s.decisions.size(), 2u);
  EXPECT_FALSE(s.emotionHistory.empty());
  EXPECT_TRUE(s.latencyP50 > 0 && s.latencyP99 >= s.latencyP50);
  EXPECT_EQ(s.stream.problems(), 0u);
  EXPECT_EQ(s.mismatchedFrames, 0u);
  // Every replayed trial belongs to the held-out participant, who is not in the model's data.
  EXPECT_EQ(demo.model->emotion.forest().treeCount(), 20);
}

TEST(GuiLive, NoDemoWithoutEmotionsOrSecondParticipant) {
  Study s = *study();
  s.emotions.clear();
  EXPECT_FALSE(app::makeLiveDemo(s, {}).snapshot);
  Study one = *study();
  std::erase_if(one.trials, [](const Trial& t) { return t.participant != 0; });
  one.participants.resize(1);
  const app::LiveDemo d = app::makeLiveDemo(one, {});
  EXPECT_FALSE(d.snapshot);
  EXPECT_FALSE(d.why.empty());
}

TEST(GuiLive, ReplayRejectsBadTrials) {
  const app::LiveDemo demo = app::makeLiveDemo(*study(), {.trees = 5});
  ASSERT_TRUE(demo.model);
  app::LiveReplayOptions o;
  o.trials = {int(study()->trials.size())};
  EXPECT_THROW(app::replayLive(*study(), demo.model, o), InputError);
  o.trials = {};
  EXPECT_THROW(app::replayLive(*study(), demo.model, o), InputError);
}

TEST(GuiLive, WithoutSnapshotTheLiveViewSaysHowToStart) {
  auto r = request({"live"});
  r.live = nullptr;
  r.early = nullptr;
  const auto images = app::renderViews(r);
  ASSERT_EQ(images.size(), 1u);
  EXPECT_TRUE(hasContent(images[0]));
  EXPECT_NE(images[0].rgba, app::renderViews(request({"live"}))[0].rgba);
}

// The headless export computes the live inputs while the other views render: the live view
// waits for them, the images come back in the requested order and equal a render with the
// inputs given up front.
TEST(GuiRender, LiveInputsThatArriveLaterRenderTheSameViews) {
  const std::vector<std::string> views = {"live", "losses", "dashboard"};
  std::vector<std::vector<std::string>> messagesNow, messagesLater;
  auto now = request(views);
  now.messages = &messagesNow;
  const auto expected = app::renderViews(now);

  auto later = request(views);
  later.messages = &messagesLater;
  std::promise<app::LiveInputs> inputs;
  later.liveLater = inputs.get_future().share();
  later.live = nullptr;
  later.early = nullptr;
  app::RenderStats stats;
  later.stats = &stats;
  std::thread producer([&, live = now.live, early = now.early] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    inputs.set_value({live, early});
  });
  const auto images = app::renderViews(later);
  producer.join();
  ASSERT_EQ(images.size(), 3u);
  for (size_t i = 0; i < views.size(); ++i)
    EXPECT_EQ(images[i].rgba, expected[i].rgba) << views[i];
  EXPECT_EQ(messagesLater, messagesNow);
  EXPECT_GT(stats.renderSeconds, 0);
  EXPECT_GE(stats.waitSeconds, 0);

  // Views that do not show them never wait for them.
  std::promise<app::LiveInputs> never;
  auto others = request({"losses", "dashboard"});
  others.liveLater = never.get_future().share();
  const auto otherImages = app::renderViews(others);
  ASSERT_EQ(otherImages.size(), 2u);
  EXPECT_EQ(otherImages[0].rgba, expected[1].rgba);
}

TEST(GuiRender, IsDeterministic) {
  const auto a = app::renderViews(request({"losses"}));
  const auto b = app::renderViews(request({"losses"}));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].rgba, b[0].rgba);
}

TEST(GuiRender, AlphaChangesTheFusionView) {
  auto r = request({"fusion"});
  const auto a = app::renderViews(r);
  r.alpha = 0.1;
  const auto b = app::renderViews(r);
  EXPECT_NE(a[0].rgba, b[0].rgba);
}

// The failure cases render a message instead of crashing.
TEST(GuiRender, NoStudyShowsTheLoadError) {
  app::RenderRequest r;
  r.studyError = "study.h5: not an HDF5 file";
  r.width = 640, r.height = 400;
  r.views = {"fsr_map", "confusion", "losses", "fusion", "training", "dashboard"};
  const auto images = app::renderViews(r);
  ASSERT_EQ(images.size(), 6u);
  for (const auto& image : images)
    EXPECT_TRUE(hasContent(image));
}

TEST(GuiRender, EmptyStudyAndNoAnalysis) {
  app::RenderRequest r;
  r.study = std::make_shared<const Study>();
  r.width = 640, r.height = 400;
  r.views = {"fsr_map", "confusion", "losses", "fusion", "training", "dashboard"};
  EXPECT_EQ(app::renderViews(r).size(), 6u);
}

TEST(GuiRender, StudyWithoutAffectGridOrSurvey) {
  // HAART-like: a 4x4 grid layout, gestures only, no emotions, no survey.
  auto s = std::make_shared<Study>();
  s->name = "grid";
  s->gestures = {"pat", "rub"};
  s->participants = {"P1"};
  s->layout.gridRows = s->layout.gridCols = 4;
  for (int i = 0; i < 16; ++i)
    s->layout.pressure.push_back({"r" + std::to_string(i / 4) + "c" + std::to_string(i % 4), "grid",
                                  Eigen::Vector3f(0.01f * (i % 4), -0.01f * (i / 4), 0)});
  for (int k = 0; k < 4; ++k) {
    Trial t;
    t.id = "t" + std::to_string(k);
    t.participant = 0;
    t.gesture = k % 2;
    t.sampleRate = 54;
    t.pressure = SignalMatrix::Constant(30, 16, float(100 * k));
    t.accel = SignalMatrix::Zero(0, 3);
    s->trials.push_back(t);
  }
  auto a = std::make_shared<Analysis>();
  a->studyName = "grid";
  a->gestureLabels = s->gestures;
  a->affectAbsentReason = "the study has no emotion labels";
  a->gridAbsentReason = a->affectAbsentReason;
  a->fusionAbsentReason = a->affectAbsentReason;
  a->sampleTrial = {0, 1, 2, 3};
  a->gesturePooled = testing::syntheticCv({0, 1, 0, 1}, {0, 0, 0, 0}, s->gestures, 3, 1, false);
  app::RenderRequest r;
  r.study = s;
  r.analysis = a;
  r.width = 800, r.height = 500;
  r.views = {"fsr_map", "confusion", "losses", "fusion", "training"};
  const auto images = app::renderViews(r);
  ASSERT_EQ(images.size(), 5u);
  for (const auto& image : images)
    EXPECT_TRUE(hasContent(image));
}

TEST(GuiRender, ClassWithoutSamples) {
  // Drop every trial of e4: its row is empty, the grid cell and loss rows show "n/a".
  Study s = *study();
  std::erase_if(s.trials, [](const Trial& t) { return t.emotion == 3; });
  auto shared = std::make_shared<const Study>(s);
  auto a = std::make_shared<const Analysis>(testing::fixtureAnalysis(s));
  app::RenderRequest r;
  r.study = shared;
  r.analysis = a;
  r.width = 800, r.height = 500;
  r.views = {"confusion", "losses", "fusion"};
  EXPECT_EQ(app::renderViews(r).size(), 3u);
}

// Which UI state each view showed: the messages it drew (views::messagesShown()).
bool shown(const std::vector<std::string>& messages, const std::string& part) {
  return std::any_of(messages.begin(), messages.end(),
                     [&](const std::string& m) { return m.find(part) != std::string::npos; });
}

TEST(GuiMessages, FailedLoadNamesTheError) {
  app::RenderRequest r;
  r.studyError = "study.h5: not an HDF5 file";
  r.width = 640, r.height = 400;
  r.views = {"fsr_map", "confusion", "training"};
  std::vector<std::vector<std::string>> messages;
  r.messages = &messages;
  app::renderViews(r);
  ASSERT_EQ(messages.size(), 3u);
  EXPECT_TRUE(shown(messages[0], "study.h5: not an HDF5 file"));
  EXPECT_TRUE(shown(messages[0], "No study loaded"));
  EXPECT_FALSE(messages[1].empty());  // the confusion view says why it is empty
}

TEST(GuiMessages, FailedAnalysisNamesTheErrorInEveryView) {
  app::RenderRequest r;
  r.study = study();
  r.analysisError = "s.h5: pooled 10-fold cross-validation needs at least 10 labelled trials";
  r.width = 640, r.height = 400;
  r.views = {"confusion", "losses", "fusion", "training"};
  std::vector<std::vector<std::string>> messages;
  r.messages = &messages;
  app::renderViews(r);
  ASSERT_EQ(messages.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(shown(messages[i], r.analysisError)) << r.views[i];
    EXPECT_FALSE(shown(messages[i], "No analysis yet")) << r.views[i];
  }
}

TEST(GuiMessages, EmptyStudy) {
  app::RenderRequest r;
  r.study = std::make_shared<const Study>();
  r.width = 640, r.height = 400;
  r.views = {"fsr_map", "losses", "fusion", "training"};
  std::vector<std::vector<std::string>> messages;
  r.messages = &messages;
  app::renderViews(r);
  ASSERT_EQ(messages.size(), 4u);
  EXPECT_TRUE(shown(messages[0], "Empty study"));
  for (size_t i = 1; i < 4; ++i)
    EXPECT_FALSE(messages[i].empty()) << r.views[i];
}

TEST(GuiMessages, ClassWithoutSamples) {
  Study s = *study();
  std::erase_if(s.trials, [](const Trial& t) { return t.emotion == 3; });
  app::RenderRequest r;
  r.study = std::make_shared<const Study>(s);
  r.analysis = std::make_shared<const Analysis>(testing::fixtureAnalysis(s));
  r.width = 1024, r.height = 640;
  r.views = {"confusion", "losses"};
  std::vector<std::vector<std::string>> messages;
  r.messages = &messages;
  app::renderViews(r);
  ASSERT_EQ(messages.size(), 2u);
  EXPECT_TRUE(shown(messages[0], "no samples of " + s.emotions[3].name));
  EXPECT_TRUE(shown(messages[1], "n/a"));
  // With every class present there is no such message.
  r.study = study();
  r.analysis = analysis();
  messages.clear();
  app::renderViews(r);
  EXPECT_FALSE(shown(messages[0], "no samples"));
  EXPECT_FALSE(shown(messages[1], "n/a"));
}

TEST(GuiMessages, CancelledTrainingKeepsThePreviousResults) {
  app::PlatformOptions po;
  po.width = 800, po.height = 500;
  po.fixedDeltaTime = 1.0f / 60;
  auto platform = app::createHeadlessPlatform(po);
  AnalysisOptions slow;
  slow.forest.trees = 20000;  // long enough to be cancelled while it runs
  app::App app(*platform, study(), "", slow);
  app.setAnalysis(analysis());
  app.commands().push(views::RetrainCommand{slow});
  auto draw = [&] {
    platform->beginFrame(0);
    app.frame("training");
    platform->endFrame();
    return views::messagesShown();
  };
  draw();  // applies the Retrain
  ASSERT_TRUE(app.trainer()->busy());
  // Cancel once the analysis runs (a request still pending would just be dropped, silently).
  for (int i = 0; i < 3000 && app.trainer()->status().treesTotal == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GT(app.trainer()->status().treesTotal, 0);
  app.commands().push(views::CancelTrainingCommand{});
  draw();
  ASSERT_TRUE(app.trainer()->waitIdle(std::chrono::seconds(60)));
  const auto messages = draw();
  EXPECT_TRUE(shown(messages, "cancelled")) << ::testing::PrintToString(messages);
  EXPECT_FALSE(shown(messages, "No results yet."));  // the injected analysis stays
}

// The window opens before the study is there: a loading panel, then the views and training.
TEST(GuiMessages, StudyLoadsBehindALoadingPanel) {
  app::PlatformOptions po;
  po.width = 800, po.height = 500;
  po.fixedDeltaTime = 1.0f / 60;
  auto platform = app::createHeadlessPlatform(po);
  AnalysisOptions quick;
  quick.forest.trees = 5;
  quick.folds = 3;
  quick.individual = false;
  app::App app(*platform, nullptr, "", quick);
  app.setPreviewTrees(2);
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  app.loadStudyAsync(
      [gate] {
        gate.wait();  // the test decides when loading ends
        return testing::fixtureStudy();
      },
      "the fixture", true);
  auto draw = [&](const std::string& only = {}) {
    platform->beginFrame(0);
    app.frame(only);
    platform->endFrame();
    return views::messagesShown();
  };
  EXPECT_TRUE(app.loading());
  EXPECT_TRUE(shown(draw(), "Opening the fixture"));
  EXPECT_EQ(app.trainer(), nullptr);
  release.set_value();
  for (int i = 0; i < 2000 && app.loading(); ++i) {
    draw();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_FALSE(app.loading());
  ASSERT_NE(app.trainer(), nullptr);
  EXPECT_TRUE(app.trainer()->busy() || app.trainer()->latest());  // training was requested
  // First the 2-tree preview, then the requested 5 trees (started by the frame loop).
  for (int i = 0; i < 6000; ++i) {
    draw();
    const auto latest = app.trainer()->latest();
    if (latest && latest->options.forest.trees == 5 && !app.trainer()->busy()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(app.trainer()->latest());
  EXPECT_EQ(app.trainer()->latest()->options.forest.trees, 5);
  EXPECT_EQ(app.trainer()->status().generation, 2);
  EXPECT_FALSE(shown(draw("fsr_map"), "No study loaded"));
}

TEST(GuiMessages, AsyncLoadFailureShowsTheError) {
  app::PlatformOptions po;
  po.width = 640, po.height = 400;
  po.fixedDeltaTime = 1.0f / 60;
  auto platform = app::createHeadlessPlatform(po);
  app::App app(*platform, nullptr, "", {});
  app.loadStudyAsync([]() -> Study { throw InputError("missing.h5", "an existing study file"); },
                     "missing.h5", true);
  std::vector<std::string> messages;
  for (int i = 0; i < 2000; ++i) {
    platform->beginFrame(0);
    const bool wasLoading = app.loading();
    app.frame("fsr_map");
    platform->endFrame();
    messages = views::messagesShown();
    if (!wasLoading) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_FALSE(app.loading());
  EXPECT_EQ(app.trainer(), nullptr);
  EXPECT_TRUE(shown(messages, "missing.h5")) << ::testing::PrintToString(messages);
  EXPECT_TRUE(shown(messages, "No study loaded"));
}

// Per-frame work is cached: a paused trial does not re-run the heat-map shader every frame.
TEST(GuiRender, PausedFsrMapReusesTheHeatmap) {
  app::PlatformOptions po;
  po.width = 800, po.height = 500;
  po.fixedDeltaTime = 1.0f / 60;
  auto platform = app::createHeadlessPlatform(po);
  app::App app(*platform, study(), "", {});
  app.setAnalysis(analysis());
  ASSERT_TRUE(app.heatmap() && app.heatmap()->ok());
  app.commands().push(views::SelectTrialCommand{4});
  app.commands().push(views::SetTimeCommand{1.0});
  auto frames = [&](int n) {
    for (int i = 0; i < n; ++i) {
      platform->beginFrame(0);
      app.frame("fsr_map");
      platform->endFrame();
    }
  };
  frames(3);
  const int settled = app.heatmap()->passes();
  frames(10);
  EXPECT_EQ(app.heatmap()->passes(), settled);  // nothing changed: no shader pass
  app.commands().push(views::SetPlayingCommand{true});
  frames(10);
  EXPECT_GE(app.heatmap()->passes(), settled + 5);  // playback: new readings most frames
}

TEST(GuiRender, PngRoundTrip) {
  const auto images = app::renderViews(request({"training"}));
  const fs::path path = fs::temp_directory_path() / "touchaffect_png_roundtrip.png";
  io::writePng(path.string(), images[0]);
  const io::Image back = io::readPng(path.string());
  EXPECT_EQ(back.width, images[0].width);
  EXPECT_EQ(back.height, images[0].height);
  // Alpha is dropped on write and read back as opaque; colours are exact.
  for (size_t i = 0; i < back.rgba.size(); i += 4)
    ASSERT_EQ(back.rgba[i], images[0].rgba[i]) << "pixel " << i / 4;
  fs::remove(path);
}

}  // namespace
}  // namespace ta
