// The app as a researcher uses it, driven headless (EGL) through the App and its command queue:
// the heat map's colours read back from the pixels, previous/next inside the browser's filter,
// one loss selection, staged and honest progress, stale results, the confusion grid under the
// decision rule, the Live view's end of stream, a gesture-only study, frame pacing, the settings
// file, and the interactive layout at the window sizes of docs/app.md.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "app/gui/frame_pacer.hpp"
#include "app/gui/gui.hpp"
#include "app/gui/settings.hpp"
#include "app/gui/study_browser.hpp"
#include "core/error.hpp"
#include "gui_driver.hpp"
#include "gui_fixture.hpp"
#include "io/atomic_file.hpp"
#include "io/study_browse.hpp"
#include "views/chart.hpp"
#include "views/confusion_view.hpp"
#include "views/glossary.hpp"
#include "views/training_view.hpp"

namespace ta {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr auto& study = testing::sharedFixtureStudy;
constexpr auto& analysis = testing::sharedFixtureAnalysis;

using testing::contains;

// A headless app on the fixture with its analysis, drawing `view` ("" = the interactive layout).
struct Headless {
  std::unique_ptr<app::Platform> platform;
  std::unique_ptr<app::App> app;
  explicit Headless(int width = 1280, int height = 800, float scale = 1) {
    platform = app::createHeadlessPlatform(app::screenshotPlatformOptions(width, height, scale));
    app = std::make_unique<app::App>(*platform, study(), "", analysis()->options);
    app->setAnalysis(analysis());
  }
  io::Image draw(const std::string& view, int frames = 2) {
    for (int f = 0; f < frames; ++f) {
      platform->beginFrame(0);
      app->frame(view);
      platform->endFrame();
    }
    return platform->capture();
  }
};

std::array<int, 3> pixel(const io::Image& image, ImVec2 at) {
  const int x = int(std::lround(at.x)), y = int(std::lround(at.y));
  const size_t i = (size_t(y) * size_t(image.width) + size_t(x)) * 4;
  return {image.rgba[i], image.rgba[i + 1], image.rgba[i + 2]};
}
int distance(std::array<int, 3> a, ImU32 c) {
  const int r = int(c & 0xff), g = int((c >> 8) & 0xff), b = int((c >> 16) & 0xff);
  return std::max({std::abs(a[0] - r), std::abs(a[1] - g), std::abs(a[2] - b)});
}

TEST(GuiDailyUse, EachSensorIsShownInTheColourOfItsReadingOnTheBar) {
  Headless h(1024, 640);
  const io::Image image = h.draw("fsr_map");
  const auto& dots = h.app->fsrMapView().sensorDots();
  ASSERT_EQ(dots.size(), size_t(study()->layout.channelCount()));
  const ImVec2 b0 = h.app->fsrMapView().colourBarMin(), b1 = h.app->fsrMapView().colourBarMax();
  ASSERT_GT(b1.y - b0.y, 40);
  int checked = 0;
  for (const auto& dot : dots) {
    // The disc's centre pixel is the reading's colour on the ramp...
    EXPECT_LE(distance(pixel(image, dot.centre), views::readingColour(dot.value)), 3)
        << "sensor at " << dot.centre.x << "," << dot.centre.y << " value " << dot.value;
    // ... and the colour bar, read at that reading's height, shows the same colour (within the
    // bar's 32 steps).
    if (dot.value > 0.05f && dot.value < 0.95f) {
      const float y = b1.y - dot.value * (b1.y - b0.y);
      const ImVec2 onBar((b0.x + b1.x) / 2, y);
      EXPECT_LE(distance(pixel(image, onBar), views::readingColour(dot.value)), 12)
          << "value " << dot.value;
      ++checked;
    }
  }
  EXPECT_GT(checked, 0) << "no sensor between 5% and 95% of the bar at this moment";
}

TEST(GuiDailyUse, PreviousAndNextStayInsideTheFilter) {
  Headless h;
  app::GuiSettings s;
  s.participantFilter = 1;  // P02
  h.app->applySettings(s);
  h.draw("");  // the interactive layout computes the browser's rows
  const views::FsrMapView& map = h.app->fsrMapView();
  // Trial 0 is P01's, outside the filter: next goes to P02's first trial, not to trial 1.
  const int next = map.neighbour(0, +1);
  ASSERT_GE(next, 0);
  EXPECT_EQ(study()->trials[size_t(next)].participant, 1);
  EXPECT_EQ(map.neighbour(next, -1), -1);  // nothing of P02 before its first trial
  int last = next;
  while (map.neighbour(last, +1) >= 0) {
    last = map.neighbour(last, +1);
    EXPECT_EQ(study()->trials[size_t(last)].participant, 1);
  }
  EXPECT_EQ(map.neighbour(last, +1), -1);
}

TEST(GuiDailyUse, OneLossSelectionWithOneNameEverywhere) {
  EXPECT_EQ(views::lossLabel("LE2"), "L_E\xc2\xb2");
  EXPECT_EQ(views::lossLabel("LD"), "L_D");
  EXPECT_EQ(views::lossLabel("mine"), "mine");
  for (const char* key : {"LD", "LE", "LE2", "LC", "LV", "LA"})
    EXPECT_GT(std::string(views::lossExplanation(key)).size(), 30u) << key;
  Headless h;
  h.app->commands().push(views::SelectLossCommand{"LC"});
  h.draw("losses");
  EXPECT_EQ(h.app->ui().lossKey, "LC");  // the sidebar reads the same selection
}

TEST(GuiDailyUse, ChangedSettingsMarkTheResultsStale) {
  AnalysisOptions a, b;
  EXPECT_FALSE(views::TrainingView::resultsDiffer(a, b));
  b.forest.trees = a.forest.trees + 1;
  EXPECT_TRUE(views::TrainingView::resultsDiffer(a, b));
  b = a;
  b.protocol = CvMode::LeaveOneParticipantOut;
  EXPECT_TRUE(views::TrainingView::resultsDiffer(a, b));
  b = a;
  b.decision.lossKey = "LE";  // argmax ignores the loss
  EXPECT_FALSE(views::TrainingView::resultsDiffer(a, b));
  b.decision.rule = DecisionRule::MinimumExpectedLoss;
  EXPECT_TRUE(views::TrainingView::resultsDiffer(a, b));
}

AnalysisOptions small(int trees) {
  AnalysisOptions o;
  o.forest.trees = trees;
  o.forest.threads = 1;
  o.folds = 3;
  return o;
}

TEST(GuiDailyUse, ProgressCountsTheStagesAndTheEvaluation) {
  Progress progress;
  const Analysis a = analyzeStudy(*study(), small(4), &progress);
  // Affect pooled, per participant, gestures, leave one participant out, feature importance,
  // evaluation.
  EXPECT_EQ(progress.stages.load(), 6);
  EXPECT_EQ(progress.stage.load(), 6);
  EXPECT_STREQ(progress.stageName.load(), "evaluation");
  EXPECT_DOUBLE_EQ(progress.stagedFraction(), 5.0 / 6);  // the evaluation reports no steps
  EXPECT_EQ(progress.done.load(), progress.total.load());
}

TEST(GuiDailyUse, ACancelledRunIsShownCancelledWhereItStopped) {
  app::Trainer trainer(study());
  trainer.request(small(2000));
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (trainer.status().treesDone == 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(5ms);
  const views::TrainingStatus running = trainer.status();
  EXPECT_TRUE(running.running);
  EXPECT_GE(running.stageIndex, 1);
  EXPECT_FALSE(running.stage.empty());
  trainer.cancel();
  ASSERT_TRUE(trainer.waitIdle(20s));
  const views::TrainingStatus st = trainer.status();
  EXPECT_TRUE(st.cancelled);
  EXPECT_LT(st.cancelledAt, 1.0);
  EXPECT_EQ(trainer.latest(), nullptr);
}

TEST(GuiDailyUse, TheConfusionGridFollowsTheDecisionRule) {
  AnalysisOptions o = small(6);
  o.decision = {DecisionRule::MinimumExpectedLoss, "LE"};
  auto a = std::make_shared<const Analysis>(analyzeStudy(*study(), o));
  ASSERT_TRUE(a->grid);
  app::RenderRequest r;
  r.study = study();
  r.analysis = a;
  r.views = {"confusion"};
  std::vector<std::vector<std::string>> messages;
  r.messages = &messages;
  app::renderViews(r);
  char title[64];
  std::snprintf(title, sizeof title, "Pooled, min expected L_E (%.1f%%)",
                100 * a->grid->chosen.accuracy);
  EXPECT_TRUE(contains(messages[0], title)) << title;
  // The grid drawn is the chosen rule's: its diagonal agrees with the chosen accuracy's counts.
  const Eigen::MatrixXd& c = a->grid->chosen.confusion;
  EXPECT_NEAR(c.diagonal().sum() / c.sum(), a->grid->chosen.accuracy, 1e-9);
}

TEST(GuiDailyUse, AnEndedStreamIsFinalNotUpdating) {
  views::LiveSnapshot s = *testing::fixtureLiveSnapshot(*study(), 0);
  s.estimate.valid = true;
  s.estimate.final = false;  // the touch was still open when the stream ended
  s.estimate.frames = 41;
  s.ended = true;
  s.endOfStreamFrames = 1;
  s.status = "listening on udp://127.0.0.1:9750";
  Headless h;
  h.app->setLive(std::make_shared<const views::LiveSnapshot>(s), nullptr);
  h.draw("live");
  const auto m = views::messagesShown();
  EXPECT_TRUE(contains(m, "(final)"));
  EXPECT_FALSE(contains(m, "(updating)"));
  EXPECT_TRUE(contains(m, "stream ended"));
}

Study gestureOnlyStudy() {
  Study s = testing::fixtureStudy();
  s.emotions.clear();
  s.emotionsOnAffectGrid = false;
  s.survey = {};
  for (size_t i = 0; i < s.trials.size(); ++i) {
    Trial& t = s.trials[i];
    t.emotion = -1;
    t.conditions = {{"substrate", i % 2 ? "foam" : "table"}, {"cover", "fur"}};
  }
  return s;
}

TEST(GuiDailyUse, AGestureOnlyStudyShowsItsConditionsAndOffersParticipantProtocols) {
  auto s = std::make_shared<const Study>(gestureOnlyStudy());
  AnalysisOptions o = small(4);
  o.protocol = CvMode::LeaveOneParticipantOut;
  o.explain.importance = false;  // only the protocol's forests
  Progress progress;
  auto a = std::make_shared<const Analysis>(analyzeStudy(*s, o, &progress));
  ASSERT_TRUE(a->gesturePooled);
  EXPECT_FALSE(a->affectPooled);
  EXPECT_EQ(progress.total.load(), 3 * 4);  // one forest per left-out participant
  // Every trial is tested once, by the forest that did not see its participant.
  for (size_t k = 0; k < a->gesturePooled->fold.size(); ++k)
    EXPECT_EQ(a->gesturePooled->fold[k], a->gesturePooled->participant[k]);

  o.protocol = CvMode::HeldOutParticipants;
  o.testParticipants = {2};
  const Analysis split = analyzeStudy(*s, o);
  ASSERT_TRUE(split.gesturePooled);
  for (size_t k = 0; k < split.gesturePooled->decided.size(); ++k)
    EXPECT_EQ(split.gesturePooled->decided[k] >= 0, split.gesturePooled->participant[k] == 2);

  app::RenderRequest r;
  r.study = s;
  r.analysis = a;
  r.views = {"fsr_map"};
  std::vector<std::vector<std::string>> messages;
  r.messages = &messages;
  const auto images = app::renderViews(r);
  ASSERT_EQ(images.size(), 1u);
  EXPECT_TRUE(contains(messages[0], "cover fur")) << "the title names the conditions";
  EXPECT_FALSE(contains(messages[0], " -  -  -")) << "no empty emotion in the title";
}

TEST(GuiDailyUse, TheLayoutHoldsAtEveryWindowSize) {
  struct Size {
    int w, h;
    float scale;
  };
  for (Size size : {Size{800, 500, 1}, Size{1024, 640, 1}, Size{1280, 800, 1}, Size{1920, 1080, 1},
                    Size{1280, 800, 2}}) {
    SCOPED_TRACE(std::to_string(size.w) + "x" + std::to_string(size.h) + " scale " +
                 std::to_string(size.scale));
    Headless h(size.w, size.h, size.scale);
    const io::Image image = h.draw("", 3);
    EXPECT_EQ(image.width, size.w);
    const auto m = views::messagesShown();
    // The trial browser is beside the map or behind its button, never silently gone.
    EXPECT_TRUE(contains(m, "54 of 54")) << "the browser (or its button) with its count";
  }
}

TEST(GuiDailyUse, FramesArePacedByActivity) {
  app::PacingOptions o;
  o.maxFps = 1000;  // no sleeping in this test
  app::FramePacer pacer(o);
  EXPECT_DOUBLE_EQ(pacer.beforeFrame(app::Activity::Idle), o.idleSeconds);
  EXPECT_DOUBLE_EQ(pacer.beforeFrame(app::Activity::Training), 1.0 / o.trainingFps);
  EXPECT_DOUBLE_EQ(pacer.beforeFrame(app::Activity::Loading), 1.0 / o.busyFps);
  // An event (the wait ended early): the next frames follow at once, then the pace resumes.
  pacer.afterWait(0.01, 0.5);
  for (int i = 0; i < o.framesAfterEvent; ++i)
    EXPECT_EQ(pacer.beforeFrame(app::Activity::Idle), 0.0);
  EXPECT_DOUBLE_EQ(pacer.beforeFrame(app::Activity::Idle), o.idleSeconds);
  pacer.record(app::Activity::Loading, 4);
  pacer.record(app::Activity::Idle, 2);
  EXPECT_EQ(pacer.stats(app::Activity::Loading).frames, 1);
  EXPECT_EQ(pacer.stats().frames, 2);
  EXPECT_NE(pacer.summary().find("loading: 1 frames, mean 4.00 ms"), std::string::npos);
  // The cap: two frames in a row are at least 1/maxFps apart.
  app::PacingOptions capped;
  capped.maxFps = 50;
  app::FramePacer slow(capped);
  slow.beforeFrame(app::Activity::Playing);
  const auto t = std::chrono::steady_clock::now();
  slow.beforeFrame(app::Activity::Playing);
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(), 0.018);
}

TEST(GuiDailyUse, SettingsRoundTripAndABadFileNamesItself) {
  const fs::path dir = fs::temp_directory_path() / ("ta_settings_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string path = (dir / "touchaffect" / "gui.json").string();
  EXPECT_FALSE(app::readSettings(path).has_value());
  app::GuiSettings s;
  s.tab = "losses";
  s.alpha = 0.35;
  s.trees = 120;
  s.width = 1024;
  s.height = 640;
  s.participantFilter = 2;
  app::rememberStudy(s, "/data/a.h5");
  app::rememberStudy(s, "/data/b.h5");
  app::rememberStudy(s, "/data/a.h5");
  app::writeSettings(path, s);
  const auto back = app::readSettings(path);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->tab, "losses");
  EXPECT_DOUBLE_EQ(back->alpha, 0.35);
  EXPECT_EQ(back->trees, 120);
  EXPECT_EQ(back->width, 1024);
  EXPECT_EQ(back->participantFilter, 2);
  EXPECT_EQ(back->recentStudies, (std::vector<std::string>{"/data/a.h5", "/data/b.h5"}));
  io::writeFileAtomically(path, "{\"trees\": \"many\"}");
  try {
    app::readSettings(path);
    ADD_FAILURE() << "a wrong type was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("trees"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// A folder of the kinds the Open dialog tells apart.
fs::path browseTree() {
  const fs::path root = fs::temp_directory_path() / ("ta_browse_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "sub" / "deeper");
  fs::create_directories(root / "study");
  io::writeFileAtomically((root / "study" / "manifest.csv").string(), "file\n");
  io::writeFileAtomically((root / "a.h5").string(), std::string(2500, 'x'));
  io::writeFileAtomically((root / "Z.CSV").string(), "participant\n");
  io::writeFileAtomically((root / "notes.txt").string(), "not a study\n");
  io::writeFileAtomically((root / ".hidden.h5").string(), "x");
  io::writeFileAtomically((root / "sub" / "b.hdf5").string(), "x");
  return fs::canonical(root);
}

std::vector<std::string> names(const io::StudyListing& l) {
  std::vector<std::string> n;
  for (const auto& e : l.entries)
    n.push_back(e.name);
  return n;
}

TEST(GuiDailyUse, TheOpenDialogListsFoldersAndStudyFilesAndNavigates) {
  const fs::path root = browseTree();
  const io::StudyListing l = io::listStudyDirectory(root.string());
  EXPECT_TRUE(l.error.empty()) << l.error;
  EXPECT_EQ(l.directory, root.string());
  // Folders first (a folder with manifest.csv is a study), then study files; by name.
  EXPECT_EQ(names(l), (std::vector<std::string>{"study", "sub", "a.h5", "Z.CSV"}));
  EXPECT_EQ(l.entries[0].kind, io::StudyEntry::Kind::StudyFolder);
  EXPECT_EQ(l.entries[1].kind, io::StudyEntry::Kind::Folder);
  EXPECT_EQ(l.entries[2].kind, io::StudyEntry::Kind::StudyFile);
  EXPECT_EQ(l.entries[2].bytes, 2500u);
  EXPECT_EQ(l.skipped, 2u);  // notes.txt and the hidden file
  EXPECT_FALSE(io::listStudyDirectory((root / "gone").string()).error.empty());

  app::StudyBrowser b;
  b.open((root / "a.h5").string());  // a file: its folder, the file selected
  EXPECT_EQ(b.directory(), root.string());
  ASSERT_TRUE(b.selection());
  EXPECT_EQ(b.selection()->name, "a.h5");
  EXPECT_EQ(b.activate(), (root / "a.h5").string());  // a study file is chosen
  b.select(1);
  EXPECT_FALSE(b.activate().has_value());  // a plain folder is entered
  EXPECT_EQ(b.directory(), (root / "sub").string());
  EXPECT_EQ(names(b.listing()), (std::vector<std::string>{"deeper", "b.hdf5"}));
  b.up();
  EXPECT_EQ(b.directory(), root.string());
  EXPECT_EQ(b.selection()->name, "sub");  // back where we came from
  b.move(-5);
  EXPECT_EQ(b.activate(), (root / "study").string());  // a study folder opens as a study
  b.move(+100);
  EXPECT_EQ(b.selected(), 3);
  fs::remove_all(root);
}

// The GLFW backend's key indices (the EGL platform maps none: the test maps them as GLFW does).
constexpr int kDown = 264, kUp = 265, kRight = 262, kLeft = 263, kEnter = 257, kBackspace = 259;

void mapKeys() {
  ImGuiIO& io = ImGui::GetIO();
  io.KeyMap[ImGuiKey_DownArrow] = kDown;
  io.KeyMap[ImGuiKey_UpArrow] = kUp;
  io.KeyMap[ImGuiKey_RightArrow] = kRight;
  io.KeyMap[ImGuiKey_LeftArrow] = kLeft;
  io.KeyMap[ImGuiKey_Enter] = kEnter;
  io.KeyMap[ImGuiKey_Backspace] = kBackspace;
}

void press(Headless& h, int key) {
  ImGui::GetIO().KeysDown[key] = true;
  h.draw("", 1);
  ImGui::GetIO().KeysDown[key] = false;
  h.draw("", 1);
}

TEST(GuiDailyUse, TheOpenDialogIsUsableFromTheKeyboard) {
  const fs::path root = browseTree();
  Headless h(1024, 640);
  mapKeys();
  const int trial = h.app->ui().playback.trial;
  h.app->showOpenDialog(root.string());
  h.draw("", 2);
  const app::StudyBrowser& b = h.app->studyBrowser();
  EXPECT_EQ(b.directory(), root.string());
  EXPECT_EQ(b.selected(), 0);
  press(h, kDown);
  EXPECT_EQ(b.selection()->name, "sub");
  press(h, kRight);  // into sub/
  EXPECT_EQ(b.directory(), (root / "sub").string());
  press(h, kBackspace);  // and back up
  EXPECT_EQ(b.directory(), root.string());
  EXPECT_EQ(b.selection()->name, "sub");
  press(h, kLeft);  // up again: the temporary folder's parent, with it selected
  EXPECT_EQ(b.directory(), root.parent_path().string());
  EXPECT_EQ(b.selection()->name, root.filename().string());
  press(h, kEnter);  // a plain folder: entered
  EXPECT_EQ(b.directory(), root.string());
  press(h, kDown);
  press(h, kDown);
  press(h, kDown);
  EXPECT_EQ(b.selection()->name, "Z.CSV");
  press(h, kUp);
  EXPECT_EQ(b.selection()->name, "a.h5");
  EXPECT_EQ(h.app->ui().playback.trial, trial) << "the arrows were the dialog's, not the trials'";
  EXPECT_EQ(h.app->studyPath(), "");
  press(h, kEnter);  // opens a.h5 (not a study: the load fails and says so)
  EXPECT_EQ(h.app->studyPath(), (root / "a.h5").string());
  for (int i = 0; i < 200 && h.app->loading(); ++i) {
    std::this_thread::sleep_for(10ms);
    h.draw("", 1);
  }
  EXPECT_FALSE(h.app->loading());
  h.draw("", 2);
  EXPECT_TRUE(contains(views::messagesShown(), "a.h5")) << "the failed study names itself";
  fs::remove_all(root);
}

// The 26x26 gesture matrix in a small pane: every k-th label, so that no two overlap.
TEST(GuiDailyUse, MatrixLabelsNeverOverlap) {
  const float line = 14;
  for (float cell : {3.0f, 5.5f, 7.0f, 10.0f, 13.3f, 14.0f, 30.0f}) {
    const int k = views::labelStride(cell, line);
    EXPECT_GE(k * cell, line * 0.95f) << "cell " << cell;  // labels k cells apart do not touch
    EXPECT_LT((k - 1) * cell, line * 0.95f) << "cell " << cell;  // and no sparser than needed
  }
  EXPECT_EQ(views::labelStride(30, line), 1);
  EXPECT_EQ(views::labelStride(0, line), 1);
}

}  // namespace
}  // namespace ta
