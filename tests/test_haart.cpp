// HAART adapter: small fixtures written by the test itself, plus the real folder when present.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "core/error.hpp"
#include "io/haart.hpp"

namespace ta::io {
namespace {
namespace fs = std::filesystem;

void writeGzip(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  gzFile f = gzopen(path.string().c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(gzwrite(f, text.data(), unsigned(text.size())), int(text.size()));
  gzclose(f);
}

// Frame k: cell (r, c) reads 1023 - (k + r * 10 + c) so every value is traceable.
std::string recording(int frames, int offset = 0) {
  std::string s;
  for (int k = 0; k < frames; ++k)
    for (int r = 0; r < 10; ++r) {
      for (int c = 0; c < 10; ++c) {
        if (c) s += ',';
        s += std::to_string(1023 - ((offset + k + r * 10 + c) % 1000));
      }
      s += '\n';
    }
  return s;
}

class HaartFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ta_haart_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Two participants x 7 gestures (one substrate/cover each), 3 frames per recording; P10 is
  // listed before P2 so the numeric participant order is tested.
  void writeStudy(const std::function<void(std::string& manifest)>& edit = {}) {
    std::string manifest = "file,participant,substrate,cover,gesture,challenge_split,n_frames\n";
    int offset = 0;
    for (const char* p : {"P10", "P2"}) {
      for (const auto& g : haartGestures()) {
        const std::string file = std::string("raw/") + p + "/foamfur" + g + ".csv.gz";
        writeGzip(dir_ / file, recording(3, offset++));
        manifest += file + "," + p + ",foam,fur," + g + "," +
                    (std::string(p) == "P2" ? "test" : "train") + ",3\n";
      }
    }
    if (edit) edit(manifest);
    std::ofstream(dir_ / "manifest.csv") << manifest;
  }
  std::string errorOf(const std::function<void()>& fn) {
    try {
      fn();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path dir_;
};

TEST_F(HaartFixture, LoadsGridStudy) {
  writeStudy();
  ASSERT_TRUE(isHaartFolder(dir_.string()));
  const Study s = loadHaart(dir_.string());
  EXPECT_TRUE(s.layout.isGrid());
  EXPECT_EQ(s.layout.gridRows, 10);
  EXPECT_EQ(s.layout.gridCols, 10);
  ASSERT_EQ(s.layout.channelCount(), 100);
  EXPECT_EQ(s.layout.pressure[0].name, "r1c1");
  EXPECT_EQ(s.layout.pressure[12].name, "r2c3");
  EXPECT_EQ(s.layout.pressure[12].region, "grid");
  EXPECT_GT(s.layout.pressure[0].position.y(), s.layout.pressure[90].position.y());
  EXPECT_LT(s.layout.pressure[0].position.x(), s.layout.pressure[9].position.x());
  EXPECT_FALSE(s.layout.hasAccelerometer);
  EXPECT_TRUE(s.emotions.empty());
  EXPECT_FALSE(s.emotionsOnAffectGrid);
  EXPECT_EQ(s.gestures, haartGestures());
  EXPECT_EQ(s.participants, (std::vector<std::string>{"P2", "P10"}));
  ASSERT_EQ(s.trials.size(), 14u);
  const Trial& t = s.trials[1];  // P10 constant, offset 1
  EXPECT_EQ(t.id, "P10/foamfurconstant");
  EXPECT_EQ(s.participants[t.participant], "P10");
  EXPECT_EQ(s.gestures[t.gesture], "constant");
  EXPECT_EQ(t.emotion, -1);
  EXPECT_DOUBLE_EQ(t.sampleRate, 54.0);
  ASSERT_EQ(t.pressure.rows(), 3);
  ASSERT_EQ(t.pressure.cols(), 100);
  EXPECT_EQ(t.accel.size(), 0);
  // pressure = 1023 - count = offset + frame + row * 10 + col
  EXPECT_FLOAT_EQ(t.pressure(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(t.pressure(2, 37), 1.0f + 2 + 37);
  EXPECT_EQ(t.conditions.at("substrate"), "foam");
  EXPECT_EQ(t.conditions.at("cover"), "fur");
  EXPECT_EQ(t.conditions.at("challenge_split"), "train");
  EXPECT_EQ(s.trials[7].conditions.at("challenge_split"), "test");
}

TEST_F(HaartFixture, LongRecordingsKeepFirstFramesByDefault) {
  writeStudy([&](std::string& m) {
    writeGzip(dir_ / "raw/P2/long.csv.gz", recording(5));
    m += "raw/P2/long.csv.gz,P2,none,none,pat,test,5\n";
  });
  HaartOptions o;
  o.maxFrames = 4;
  const Study s = loadHaart(dir_.string(), o);
  EXPECT_EQ(s.trials.back().pressure.rows(), 4);
  EXPECT_EQ(s.trials.front().pressure.rows(), 3);
  o.maxFrames = 0;
  EXPECT_EQ(loadHaart(dir_.string(), o).trials.back().pressure.rows(), 5);
}

TEST_F(HaartFixture, SameResultOnAnyThreadCount) {
  writeStudy();
  HaartOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const Study a = loadHaart(dir_.string(), one), b = loadHaart(dir_.string(), two);
  ASSERT_EQ(a.trials.size(), b.trials.size());
  for (size_t i = 0; i < a.trials.size(); ++i)
    EXPECT_EQ(a.trials[i].pressure, b.trials[i].pressure);
}

TEST_F(HaartFixture, NotHaartWithoutItsColumns) {
  std::ofstream(dir_ / "manifest.csv") << "trial_id,participant,emotion,gesture,file\n";
  EXPECT_FALSE(isHaartFolder(dir_.string()));
  EXPECT_FALSE(isHaartFolder((dir_ / "nope").string()));
}

TEST(HaartParse, FrameCutShort) {
  std::string text = recording(2);
  text.resize(text.size() - 1);
  text.erase(text.rfind('\n') + 1);  // drop the last line: 19 lines
  try {
    parseHaartFrames(text, "x.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.csv:19"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cut short"), std::string::npos) << e.what();
  }
}

TEST(HaartParse, WrongColumnCount) {
  std::string text = recording(1);
  const size_t line3 = text.find('\n', text.find('\n') + 1) + 1;
  text.insert(text.find('\n', line3), ",5");
  try {
    parseHaartFrames(text, "x.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.csv:3: expected 10 columns, got 11"), std::string::npos)
        << e.what();
  }
  text = "1,2,3\n";
  EXPECT_THROW(parseHaartFrames(text, "x.csv"), InputError);
}

TEST(HaartParse, NonNumericAndOutOfRangeCells) {
  std::string text = recording(1);
  const size_t line2 = text.find('\n') + 1;
  const size_t c4 = line2 + 3 * 5;  // cells are 4 characters + comma on this line ("1013")
  std::string bad = text;
  bad.replace(c4, 4, "1x13");
  try {
    parseHaartFrames(bad, "x.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.csv:2, column 4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'1x13' is not an integer"), std::string::npos)
        << e.what();
  }
  bad = text;
  bad.replace(c4, 4, "1024");
  EXPECT_NE(std::string([&] {
              try {
                parseHaartFrames(bad, "x.csv");
              } catch (const InputError& e) {
                return std::string(e.what());
              }
              return std::string();
            }())
                .find("outside the 10-bit range"),
            std::string::npos);
  bad = text;
  bad.replace(c4, 4, "  -1");
  EXPECT_THROW(parseHaartFrames(bad, "x.csv"), InputError);
  bad = text;
  bad.replace(c4, 5, ",");  // empty cell
  EXPECT_THROW(parseHaartFrames(bad, "x.csv"), InputError);
}

TEST(HaartParse, CrlfAndTrailingBlankLinesAccepted) {
  std::string text = recording(2);
  std::string crlf;
  for (char c : text)
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  crlf += "\r\n\n";
  const SignalMatrix a = parseHaartFrames(text, "a"), b = parseHaartFrames(crlf, "b");
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.rows(), 2);
  std::string blankInside = text;
  blankInside.insert(text.find('\n') + 1, "\n");
  EXPECT_THROW(parseHaartFrames(blankInside, "c"), InputError);
  EXPECT_THROW(parseHaartFrames("", "empty"), InputError);
}

TEST_F(HaartFixture, ManifestRowWithoutFile) {
  writeStudy([](std::string& m) { m += "raw/P2/missing.csv.gz,P2,none,none,pat,test,3\n"; });
  const std::string e = errorOf([&] { loadHaart(dir_.string()); });
  EXPECT_NE(e.find("manifest.csv:16"), std::string::npos) << e;
  EXPECT_NE(e.find("no such file"), std::string::npos) << e;
  writeStudy([](std::string& m) { m += ",P2,none,none,pat,test,3\n"; });
  EXPECT_NE(errorOf([&] { loadHaart(dir_.string()); }).find("empty; expected the recording"),
            std::string::npos);
}

TEST_F(HaartFixture, UnknownGestureAndConditions) {
  writeStudy([](std::string& m) { m.replace(m.find("foam,fur,pat"), 12, "foam,fur,hug"); });
  std::string e = errorOf([&] { loadHaart(dir_.string()); });
  EXPECT_NE(e.find("unknown gesture 'hug'"), std::string::npos) << e;
  EXPECT_NE(e.find("manifest.csv:4"), std::string::npos) << e;
  writeStudy([](std::string& m) { m.replace(m.find("foam,fur"), 8, "sand,fur"); });
  EXPECT_NE(errorOf([&] { loadHaart(dir_.string()); }).find("unknown substrate 'sand'"),
            std::string::npos);
  writeStudy([](std::string& m) { m.replace(m.find(",train,"), 7, ",valid,"); });
  EXPECT_NE(errorOf([&] { loadHaart(dir_.string()); }).find("expected train or test"),
            std::string::npos);
}

TEST_F(HaartFixture, MissingManifestColumn) {
  writeStudy([](std::string& m) {
    m.replace(0, m.find('\n'), "file,participant,substrate,cover,gesture,n_frames");
  });
  EXPECT_NE(errorOf([&] { loadHaart(dir_.string()); }).find("challenge_split"), std::string::npos);
}

TEST_F(HaartFixture, FrameCountMustMatchManifest) {
  writeStudy([](std::string& m) { m.replace(m.find(",3\n"), 3, ",4\n"); });
  const std::string e = errorOf([&] { loadHaart(dir_.string()); });
  EXPECT_NE(e.find("n_frames"), std::string::npos) << e;
  EXPECT_NE(e.find("says 4 frames"), std::string::npos) << e;
}

TEST_F(HaartFixture, CorruptGzip) {
  writeStudy();
  const fs::path f = dir_ / "raw/P2/foamfurrub.csv.gz";
  std::string bytes;
  {
    std::ifstream in(f, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::string flipped = bytes;
  for (size_t i = 12; i < flipped.size() - 8; ++i)
    flipped[i] = char(flipped[i] ^ 0x5a);
  std::ofstream(f, std::ios::binary) << flipped;
  std::string e = errorOf([&] { loadHaart(dir_.string()); });
  EXPECT_NE(e.find("foamfurrub.csv.gz"), std::string::npos) << e;
  EXPECT_NE(e.find("corrupt gzip"), std::string::npos) << e;
  std::ofstream(f, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  e = errorOf([&] { loadHaart(dir_.string()); });
  EXPECT_NE(e.find("corrupt gzip"), std::string::npos) << e;
}

TEST_F(HaartFixture, ErrorInsideRecordingNamesFileLineColumn) {
  writeStudy();
  std::string text = recording(3);
  text.replace(text.find('\n') + 1, 4, "abcd");
  writeGzip(dir_ / "raw/P10/foamfurstroke.csv.gz", text);
  const std::string e = errorOf([&] { loadHaart(dir_.string()); });
  EXPECT_NE(e.find("foamfurstroke.csv.gz:2, column 1"), std::string::npos) << e;
}

// The commands end to end on a small fixture: import-haart writes a study file, and `haart`
// runs the three evaluations on the folder and on the imported file.
TEST_F(HaartFixture, CommandsEndToEnd) {
  const std::string exe = TOUCHAFFECT_BINARY;
  if (exe.empty()) GTEST_SKIP() << "touchaffect not built";
  std::string manifest = "file,participant,substrate,cover,gesture,challenge_split,n_frames\n";
  int offset = 0;
  for (const char* p : {"P1", "P2", "P3"})
    for (const auto& g : haartGestures()) {
      const std::string file = std::string("raw/") + p + "/nonenone" + g + ".csv.gz";
      writeGzip(dir_ / file, recording(30, 7 * offset++));
      manifest += file + "," + p + ",none,none," + g + "," +
                  (std::string(p) == "P1" ? "test" : "train") + ",30\n";
    }
  std::ofstream(dir_ / "manifest.csv") << manifest;
  const std::string h5 = (dir_ / "haart.h5").string();
  const std::string json = (dir_ / "out.json").string();
  ASSERT_EQ(
      std::system((exe + " import-haart " + dir_.string() + " -o " + h5 + " 2>/dev/null").c_str()),
      0);
  EXPECT_TRUE(fs::exists(h5));
  for (const std::string& source : {dir_.string(), h5}) {
    const std::string cmd = exe + " haart " + source +
                            " --quick --quiet --sets grid --windows 0 0.2 --trees 5 --folds 2 "
                            "--json-out " +
                            json + " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const std::string text = readGzipFile(json);  // plain text passes through zlib unchanged
    EXPECT_NE(text.find("\"challenge\""), std::string::npos);
    EXPECT_NE(text.find("\"lopo\""), std::string::npos);
    EXPECT_NE(text.find("\"pooled\""), std::string::npos);
    EXPECT_NE(text.find("\"test_participants\": \"P1\""), std::string::npos) << text.substr(0, 400);
  }
  // The temporal model as a candidate, alone and with the forest; a misspelt learner is refused.
  const std::string cmd = exe + " haart " + dir_.string() +
                          " --quiet --no-forest-grid --learners rocket forest+rocket --sets grid "
                          "--windows 0 --trees 5 --rocket-features 2 --skip-pooled --json-out " +
                          json + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string text = readGzipFile(json);
  EXPECT_NE(text.find("raw frames, rocket (84 kernels x 2 features, C 0.01)"), std::string::npos);
  EXPECT_NE(text.find("grid, whole trials, forest (5 trees, mtry 2.0 x sqrt(p)) + rocket"),
            std::string::npos)
      << text.substr(0, 1200);
  EXPECT_NE(text.find("\"challenge\""), std::string::npos);
  EXPECT_NE(std::system(
                (exe + " haart " + dir_.string() + " --quiet --learners forest+rockets 2>/dev/null")
                    .c_str()),
            0);
  // Bad input: exit code 1 with the file named.
  EXPECT_NE(std::system((exe + " haart " + (dir_ / "nope").string() + " 2>/dev/null").c_str()), 0);
}

// The real data set, when ../shared/data/haart (or $TOUCHAFFECT_HAART) exists.
std::string realHaartDir() {
  if (const char* env = std::getenv("TOUCHAFFECT_HAART")) return env;
  return TOUCHAFFECT_SOURCE_DIR "/../shared/data/haart";
}

TEST(HaartReal, LoadsTheChallengeSet) {
  const std::string dir = realHaartDir();
  if (!isHaartFolder(dir)) GTEST_SKIP() << "no HAART folder at " << dir;
  const auto start = std::chrono::steady_clock::now();
  const Study s = loadHaart(dir);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("loaded %zu HAART recordings in %.2f s\n", s.trials.size(), seconds);
  ASSERT_EQ(s.trials.size(), 829u);
  ASSERT_EQ(s.participants.size(), 10u);
  EXPECT_EQ(s.participants.front(), "P1");
  EXPECT_EQ(s.participants.back(), "P10");
  int train = 0;
  for (const Trial& t : s.trials) {
    EXPECT_EQ(t.pressure.rows(), 540) << t.id;
    train += t.conditions.at("challenge_split") == "train";
    EXPECT_GE(t.pressure.minCoeff(), 0.0f);
    EXPECT_LE(t.pressure.maxCoeff(), 1023.0f);
  }
  EXPECT_EQ(train, 578);
}

}  // namespace
}  // namespace ta::io
