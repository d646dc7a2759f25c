// Figures as CI checks: `screenshot --compare` and `report --json --compare`, run as a user runs
// them on a small simulated study. One trial's emotion label flipped must be caught (exit 1, the
// changed views and figures named, a diff image and a JSON summary); an unchanged re-run passes.
// Also the two measures themselves (io/image_compare, io/report_compare).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "io/atomic_file.hpp"
#include "io/image_compare.hpp"
#include "io/png.hpp"
#include "io/report_compare.hpp"
#include "io/study_h5.hpp"
#include "tests/command_runner.hpp"

namespace {
namespace fs = std::filesystem;
using ta::testing::CommandResult;
using ta::testing::slurp;

ta::io::Image solid(int w, int h, uint8_t v) {
  ta::io::Image im;
  im.width = w;
  im.height = h;
  im.rgba.assign(size_t(w) * h * 4, v);
  return im;
}

TEST(ImageCompare, CountsPixelsOverTheChannelThreshold) {
  ta::io::Image a = solid(10, 10, 100), b = a;
  b.pixel(3, 4)[1] = 100 + 30;  // over 24
  b.pixel(5, 5)[0] = 100 + 20;  // under
  const ta::io::ImageComparison c = ta::io::compareImages(a, b);
  EXPECT_TRUE(c.sameSize);
  EXPECT_EQ(c.changedPixels, 1);
  EXPECT_DOUBLE_EQ(c.changedFraction, 0.01);
  EXPECT_EQ(c.maxChannelDelta, 30);
  EXPECT_EQ(c.diff.pixel(3, 4)[0], 255);  // magenta
  EXPECT_EQ(c.diff.pixel(3, 4)[1], 0);
  EXPECT_EQ(ta::io::compareImages(a, solid(10, 11, 100)).changedFraction, 1.0);
  EXPECT_EQ(ta::io::compareImages(a, a).changedPixels, 0);
}

TEST(ReportCompare, NumbersBeyondTheToleranceAndAnyOtherDifferenceAreChanges) {
  using json = nlohmann::ordered_json;
  const json e = {{"affect", {{"pooled", {{"accuracy", 0.35}, {"seconds", 1.0}}}}},
                  {"fusion", {{"sweep", {0.1, 0.2}}}},
                  {"timings_seconds", {{"total", 3.0}}}};
  json a = e;
  a["affect"]["pooled"]["seconds"] = 9.0;  // run times are not results
  a["timings_seconds"]["total"] = 1.0;
  a["importance"] = {{"x", 1}};  // a field the schema gained
  EXPECT_TRUE(ta::io::compareReports(e, a, 0).changes.empty());
  a["affect"]["pooled"]["accuracy"] = 0.3505;
  EXPECT_TRUE(ta::io::compareReports(e, a, 0.001).changes.empty());
  const ta::io::ReportComparison c = ta::io::compareReports(e, a, 0.0001);
  ASSERT_EQ(c.changes.size(), 1u);
  EXPECT_EQ(c.changes[0].path, "affect.pooled.accuracy");
  EXPECT_EQ(c.changedFigures, std::vector<std::string>{"affect.pooled"});
  a["fusion"]["sweep"] = {0.1};
  EXPECT_EQ(ta::io::compareReports(e, a, 1).changedFigures, std::vector<std::string>{"fusion"});
  EXPECT_EQ(ta::io::figureOf("grid.losses.pooled.LE"), "grid.losses");
  EXPECT_EQ(ta::io::figureOf("fusion.sweep[3].alpha"), "fusion");
}

class ShareCompare : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!ta::testing::touchaffectBuilt()) return;
    dir_ = fs::temp_directory_path() / ("ta_share_compare_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    run("simulate --participants 4 --seed 5 -q -o '" + (dir_ / "study.h5").string() + "'");
    // The planted change: one trial's emotion label flipped to another emotion.
    ta::Study s = ta::io::loadStudy((dir_ / "study.h5").string());
    ta::Trial& t = s.trials[7];
    t.emotion = (t.emotion + 4) % int(s.emotions.size());
    ta::io::saveStudy(s, (dir_ / "flipped.h5").string());
  }
  static void TearDownTestSuite() {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  void SetUp() override {
    if (!ta::testing::touchaffectBuilt()) GTEST_SKIP() << "touchaffect executable not built";
  }
  static CommandResult run(const std::string& args) {
    return ta::testing::runTouchaffect(args, dir_);
  }
  static std::string shots(const std::string& study, const std::string& out,
                           const std::string& extra = "") {
    return "screenshot '" + (dir_ / study).string() + "' --out '" + (dir_ / out).string() +
           "' --view confusion --view losses --view fusion --size 640x400 --trees 30 "
           "--live-trees 0 -q " +
           extra;
  }
  static std::string report(const std::string& study, const std::string& extra = "") {
    return "report '" + (dir_ / study).string() + "' --json --trees 30 --quiet " + extra;
  }
  static inline fs::path dir_;
};

TEST_F(ShareCompare, ScreenshotCompareCatchesAFlippedLabelAndPassesAnUnchangedRun) {
  ASSERT_EQ(run(shots("study.h5", "expected")).code, 0);
  const CommandResult same =
      run(shots("study.h5", "same", "--compare '" + (dir_ / "expected").string() + "'"));
  EXPECT_EQ(same.code, 0) << same.err;
  EXPECT_NE(same.err.find("3 views match"), std::string::npos) << same.err;
  const auto summary = nlohmann::json::parse(slurp(dir_ / "same" / "compare.json"));
  EXPECT_TRUE(summary["changed"].empty());
  EXPECT_EQ(summary["views"][0]["changed_pixels"], 0);
  EXPECT_FALSE(fs::exists(dir_ / "same" / "confusion.diff.png"));

  const CommandResult flipped =
      run(shots("flipped.h5", "flipped", "--compare '" + (dir_ / "expected").string() + "'"));
  EXPECT_EQ(flipped.code, 1);
  EXPECT_NE(flipped.err.find("confusion"), std::string::npos) << flipped.err;
  const auto changed = nlohmann::json::parse(slurp(dir_ / "flipped" / "compare.json"));
  ASSERT_FALSE(changed["changed"].empty());
  EXPECT_EQ(changed["views"][0]["view"], "confusion");
  EXPECT_EQ(changed["views"][0]["status"], "changed");
  EXPECT_GT(changed["views"][0]["changed_fraction"].get<double>(), 0.0005);
  const ta::io::Image diff = ta::io::readPng((dir_ / "flipped" / "confusion.diff.png").string());
  EXPECT_EQ(diff.width, 640);
  EXPECT_EQ(diff.height, 400);
}

TEST_F(ShareCompare, ScreenshotCompareRefusesItsOwnOutputAndAMissingDirectory) {
  const std::string out = (dir_ / "own").string();
  fs::create_directories(out);
  const CommandResult own = run(shots("study.h5", "own", "--compare '" + out + "'"));
  EXPECT_EQ(own.code, 1);
  EXPECT_NE(own.err.find("other than --out"), std::string::npos) << own.err;
  const CommandResult missing = run(shots("study.h5", "x", "--compare '" + out + "/nope'"));
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("nope"), std::string::npos) << missing.err;
  EXPECT_EQ(run(shots("study.h5", "x", "--tolerance 0.1")).code, 2);  // needs --compare
}

TEST_F(ShareCompare, ReportCompareListsTheFiguresAFlippedLabelChanged) {
  const CommandResult base = run(report("study.h5"));
  ASSERT_EQ(base.code, 0) << base.err;
  ta::io::writeFileAtomically((dir_ / "expected.json").string(), base.out);
  const std::string cmp = "--compare '" + (dir_ / "expected.json").string() + "'";
  const CommandResult same = run(report("study.h5", cmp));
  EXPECT_EQ(same.code, 0) << same.err;
  EXPECT_NE(same.err.find("numbers match"), std::string::npos) << same.err;

  const CommandResult flipped = run(report("flipped.h5", cmp + " --tolerance 0.001"));
  EXPECT_EQ(flipped.code, 1);
  EXPECT_NE(flipped.err.find("affect.pooled"), std::string::npos) << flipped.err;
  EXPECT_NE(flipped.err.find("changed: "), std::string::npos) << flipped.err;
  EXPECT_NE(flipped.err.find("figures: "), std::string::npos) << flipped.err;

  ta::io::writeFileAtomically((dir_ / "bad.json").string(), "{\"schema\": 3");
  const CommandResult bad =
      run(report("study.h5", "--compare '" + (dir_ / "bad.json").string() + "'"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("bad.json"), std::string::npos) << bad.err;
  EXPECT_EQ(run(report("study.h5", "--tolerance -1 " + cmp)).code, 2);
}

}  // namespace
