// Golden-image tests of every view, rendered headless (EGL) on the fixed fixture study, plus the
// "never crash, show a message" cases. Goldens live in tests/golden/; regenerate them with
//   TOUCHAFFECT_UPDATE_GOLDEN=1 ./test_gui_views
// after a deliberate change, and look at them. On a mismatch the actual image and a diff image
// are written next to the test binary (golden_diff/), and the test names them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "app/gui.hpp"
#include "gui_fixture.hpp"
#include "io/png.hpp"

namespace ta {
namespace {

namespace fs = std::filesystem;
constexpr int kWidth = 1024, kHeight = 640;

const std::shared_ptr<const Study>& study() {
  static auto s = std::make_shared<const Study>(testing::fixtureStudy());
  return s;
}
const std::shared_ptr<const Analysis>& analysis() {
  static auto a = std::make_shared<const Analysis>(testing::fixtureAnalysis(*study()));
  return a;
}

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
                         ::testing::Values("fsr_map", "confusion", "losses", "fusion", "training",
                                           "dashboard"));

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
