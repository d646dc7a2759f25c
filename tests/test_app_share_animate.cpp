// A demo that runs itself and animated captures: the GIF writer (palette, changed rectangles,
// merged frames) read back frame by frame; the demo player deciding touches as they happen, with
// captions, and looping; `touchaffect demo --frames` and `screenshot --animate` as a user runs
// them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

#include "app/demo/demo_player.hpp"
#include "core/error.hpp"
#include "core/simulator/simulator.hpp"
#include "io/gif.hpp"
#include "io/png.hpp"
#include "tests/command_runner.hpp"

namespace {
namespace fs = std::filesystem;
using ta::io::Image;

Image blocks(int shift) {
  Image im;
  im.width = 64;
  im.height = 32;
  im.rgba.resize(size_t(64) * 32 * 4);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) {
      uint8_t* p = im.pixel(x, y);
      const bool on = x >= shift && x < shift + 10 && y >= 8 && y < 24;
      p[0] = on ? 200 : 20, p[1] = on ? 40 : 120, p[2] = on ? 60 : 220, p[3] = 255;
    }
  return im;
}

class ShareDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ta_share_anim_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

using Gif = ShareDir;

TEST_F(Gif, FramesReadBackAsWrittenWithIdenticalOnesMerged) {
  const std::vector<Image> frames = {blocks(0), blocks(5), blocks(5), blocks(20)};
  const std::string path = (dir_ / "a.gif").string();
  ta::io::GifOptions o;
  o.fps = 4;
  const ta::io::GifStats s = ta::io::writeGif(path, frames, o);
  EXPECT_EQ(s.framesStored, 3);  // the repeated frame lengthens the one before
  EXPECT_EQ(s.bytes, fs::file_size(path));
  EXPECT_LE(s.colours, 255);
  const ta::io::GifFrames back = ta::io::readGif(path);
  ASSERT_EQ(back.frames.size(), 3u);
  EXPECT_EQ(back.delaysCs, (std::vector<int>{25, 50, 25}));
  const Image* expected[] = {&frames[0], &frames[1], &frames[3]};
  for (size_t k = 0; k < 3; ++k)
    EXPECT_EQ(back.frames[k].rgba, expected[k]->rgba) << "frame " << k;
}

TEST_F(Gif, RefusesMismatchedFramesAndReadsNoGarbage) {
  Image small = blocks(0);
  small.width = 32;
  EXPECT_THROW(ta::io::writeGif((dir_ / "b.gif").string(), {blocks(0), small}),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir_ / "b.gif"));
  ta::io::writePng((dir_ / "c.png").string(), blocks(0));
  EXPECT_THROW(ta::io::readGif((dir_ / "c.png").string()), ta::InputError);
}

TEST(DemoPlayer, DecidesTouchesAsTheyHappenWithCaptionsAndLoops) {
  ta::SimulatorOptions so;
  so.participants = 3;
  auto study = std::make_shared<const ta::Study>(ta::simulateStudy(so));
  auto player = ta::app::makeDemoPlayer(study, 20, 2, 1);
  std::set<std::string> kinds;
  int withProbabilities = 0;
  for (int k = 0; k < 40 * 10; ++k) {  // 40 s of stream at 10 frames a second
    player->advance(0.1);
    const ta::views::DemoFrame f = player->frame();
    ASSERT_TRUE(f.live);
    kinds.insert(f.caption.substr(0, f.caption.find_first_of(" ,:")));
    if (f.live->estimate.valid && f.live->estimate.touching) ++withProbabilities;
  }
  EXPECT_TRUE(kinds.count("Waiting")) << "no rest";
  EXPECT_TRUE(kinds.count("Touch")) << "no running decision";
  EXPECT_TRUE(kinds.count("Decided")) << "no final decision";
  EXPECT_GT(withProbabilities, 20);
  // Two touches of a few seconds each and 2 s rests: 40 s plays them several times over.
  EXPECT_GT(player->touchesDecided(), 2);
  EXPECT_NEAR(player->streamSeconds(), 40.0, 1e-6);
  EXPECT_NE(player->frame().detail.find("touches recognised"), std::string::npos);
}

using ShareCommands = ShareDir;

TEST_F(ShareCommands, DemoRendersFramesHeadlessAndAnimateWritesAGif) {
  if (!ta::testing::touchaffectBuilt()) GTEST_SKIP() << "touchaffect executable not built";
  const std::string study = (dir_ / "s.h5").string();
  ASSERT_EQ(
      ta::testing::runTouchaffect("simulate --participants 3 -q -o '" + study + "'", dir_).code, 0);
  const ta::testing::CommandResult demo = ta::testing::runTouchaffect(
      "demo '" + study + "' --trees 10 --frames 3 --fps 2 --size 640x400 --out '" +
          (dir_ / "demo").string() + "'",
      dir_);
  ASSERT_EQ(demo.code, 0) << demo.err;
  const Image last = ta::io::readPng((dir_ / "demo" / "demo_0002.png").string());
  EXPECT_EQ(last.width, 640);
  EXPECT_NE(ta::io::readPng((dir_ / "demo" / "demo_0000.png").string()).rgba, last.rgba);

  // A live stream instead of the virtual robot: frames on stdin from `touchaffect stream`.
  const std::string exe = std::string("'") + TOUCHAFFECT_BINARY + "'";
  const std::string model = (dir_ / "m.bin").string();
  ASSERT_EQ(
      ta::testing::runTouchaffect("train '" + study + "' --trees 10 -o '" + model + "'", dir_).code,
      0);
  const std::string piped =
      exe + " stream '" + study + "' --count 2 --speed 0 --quiet --to stdio | " + exe +
      " demo --listen stdio --model '" + model + "' --frames 4 --fps 4 --size 640x400 --out '" +
      (dir_ / "live").string() + "' >/dev/null 2>&1";
  EXPECT_EQ(std::system(piped.c_str()), 0);
  EXPECT_TRUE(fs::exists(dir_ / "live" / "demo_0003.png"));

  const ta::testing::CommandResult anim = ta::testing::runTouchaffect(
      "screenshot '" + study +
          "' --animate 2 --fps 4 --view live --live-trees 10 --size 640x400 "
          "--out '" +
          (dir_ / "gif").string() + "'",
      dir_);
  ASSERT_EQ(anim.code, 0) << anim.err;
  const ta::io::GifFrames g = ta::io::readGif((dir_ / "gif" / "live.gif").string());
  ASSERT_FALSE(g.frames.empty());
  EXPECT_EQ(g.frames[0].width, 640);
  int total = 0;
  for (int d : g.delaysCs)
    total += d;
  EXPECT_EQ(total, 200);  // 2 s
  const ta::testing::CommandResult wrong = ta::testing::runTouchaffect(
      "screenshot '" + study + "' --animate 2 --view confusion --out '" + (dir_ / "x").string() +
          "'",
      dir_);
  EXPECT_EQ(wrong.code, 1);
  EXPECT_NE(wrong.err.find("fsr_map or live"), std::string::npos) << wrong.err;
}

}  // namespace
