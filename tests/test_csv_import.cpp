// CSV import: the example study, the CSV dialects researchers' tools produce, and one test per
// kind of bad input, each checking that the message names file:line, the column and what was
// expected.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "io/csv_import.hpp"
#include "io/csv_reader.hpp"
#include "io/open_study.hpp"

namespace ta::io {
namespace {
namespace fs = std::filesystem;

const std::string kExample = std::string(TOUCHAFFECT_SOURCE_DIR) + "/tests/data/example";

// A scratch folder with a minimal valid study that each test breaks in one way.
class CsvImport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ta_csv_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write("manifest.csv",
          "trial_id,participant,emotion,gesture,file\n"
          "t1,P01,relaxed,STROKE,t1.csv\n"
          "t2,P02,e1,pat,t2.csv\n");
    write("t1.csv", trial(5, 0.02));
    write("t2.csv", trial(4, 0.02));
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string trial(int rows, double step, bool accel = true) {
    std::string s = accel ? "time,a,b,acc_x,acc_y,acc_z\n" : "time,a,b\n";
    for (int i = 0; i < rows; ++i) {
      s += std::to_string(i * step) + "," + std::to_string(10 + i) + "," + std::to_string(20 - i);
      if (accel) s += ",0.1,-0.2,0.98";
      s += "\n";
    }
    return s;
  }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  Study import(ImportOptions o = {}) { return importManifest(path("manifest.csv"), o); }

  // Runs the import and returns the message of the InputError it must throw.
  std::string importError(ImportOptions o = {}) {
    try {
      import(o);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected an InputError";
    return "";
  }

  fs::path dir_;
};

#define EXPECT_HAS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "message: " << (haystack)

TEST(CsvReader, HandlesQuotesCrlfBomAndTrailingBlankLines) {
  CsvReader r("x.csv",
              "\xEF\xBB\xBF"
              "a, \"b,c\" ,\"say \"\"hi\"\"\"\r\n"
              "\"multi\nline\",2,3\r\n"
              "4,5,6\r\n\r\n  \n");
  ASSERT_TRUE(r.next());
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], "a");
  EXPECT_EQ(r[1], "b,c");
  EXPECT_EQ(r[2], "say \"hi\"");
  ASSERT_TRUE(r.next());
  EXPECT_EQ(r.line(), 2);
  EXPECT_EQ(r[0], "multi\nline");
  EXPECT_EQ(r[2], "3");
  ASSERT_TRUE(r.next());
  EXPECT_EQ(r.line(), 4);  // the quoted newline counts
  EXPECT_EQ(r[2], "6");
  EXPECT_FALSE(r.next());
}

TEST(CsvReader, RejectsBlankLineInTheMiddleAndUnterminatedQuote) {
  CsvReader a("x.csv", "a,b\n\n1,2\n");
  ASSERT_TRUE(a.next());
  try {
    a.next();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "x.csv:2");
    EXPECT_HAS(e.what(), "blank line");
  }
  CsvReader b("y.csv", "a,\"b\n");
  EXPECT_THROW(b.next(), InputError);
}

// Every field is UTF-8 text: the first offending byte is named with the line and column.
TEST(CsvReader, RefusesInvalidUtf8AndControlCharacters) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {std::string("a,b\nx,y\0z\n", 10), "x.csv:2, column 2: control character 0x00 at byte 2"},
      {"a,b\nx,\"y\x1b\"\n", "x.csv:2, column 2: control character 0x1B"},
      {"a,b\nx\x7f,y\n", "x.csv:2, column 1: control character 0x7F"},
      {"a,b\nx,caf\xC3\n", "x.csv:2, column 2: invalid UTF-8 (byte 0xC3 at byte 4"},
      {"a,\xC0\xAF\n", "x.csv:1, column 2: invalid UTF-8 (byte 0xC0"},          // overlong '/'
      {"a,\xED\xA0\x80\n", "x.csv:1, column 2: invalid UTF-8 (byte 0xED"},      // a surrogate
      {"a,\xF4\x90\x80\x80\n", "x.csv:1, column 2: invalid UTF-8 (byte 0xF4"},  // > U+10FFFF
      {"a,\x80\n", "x.csv:1, column 2: invalid UTF-8 (byte 0x80"},
  };
  for (const auto& [text, message] : bad) {
    CsvReader r("x.csv", text);
    try {
      while (r.next()) {
      }
      ADD_FAILURE() << "accepted: " << message;
    } catch (const InputError& e) {
      EXPECT_HAS(e.what(), message);
    }
  }
  // Tabs, quoted line ends and every valid sequence length are text.
  CsvReader ok("x.csv", "caf\xC3\xA9,\xE2\x82\xAC,\xF0\x9F\x98\x80,\"a\tb\r\nc\"\n");
  ASSERT_TRUE(ok.next());
  EXPECT_EQ(ok.size(), 4u);
}

TEST(CsvReader, RefusesGzipDataAndDuplicateColumns) {
  try {
    CsvReader r("t.csv.gz", std::string("\x1f\x8b\x08\x00", 4));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "t.csv.gz: gzip-compressed data");
  }
  CsvReader r("m.csv", "trial_id,session,x,Session\n");
  ASSERT_TRUE(r.next());
  try {
    const CsvHeader h(r);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "m.csv:1, column 4: duplicate column 'Session' (also column 2)");
  }
}

TEST(CsvReader, ParsesNumbersStrictly) {
  EXPECT_EQ(parseDouble("1.5e2", "w"), 150.0);
  EXPECT_EQ(parseDouble("+3", "w"), 3.0);
  EXPECT_EQ(parseFloat("-0.25", "w"), -0.25f);
  EXPECT_EQ(parseInteger("4", "w"), 4);
  EXPECT_THROW(parseDouble("", "w"), InputError);
  EXPECT_THROW(parseDouble("1.5x", "w"), InputError);
  EXPECT_THROW(parseFloat("1e39", "w"), InputError);  // beyond float32
  EXPECT_THROW(parseFloat("inf", "w"), InputError);
  EXPECT_THROW(parseInteger("3.5", "w"), InputError);
}

TEST(ExampleStudy, ImportsCompletely) {
  ImportOptions o;
  o.surveyPath = kExample + "/survey.csv";
  o.layoutPath = kExample + "/layout.csv";
  const Study s = importManifest(kExample + "/manifest.csv", o);
  EXPECT_EQ(s.name, "example");
  ASSERT_EQ(s.trials.size(), 8u);
  EXPECT_EQ(s.participants, (std::vector<std::string>{"P01", "P02"}));
  EXPECT_EQ(s.layout.channelCount(), 4);
  EXPECT_TRUE(s.layout.hasAccelerometer);
  EXPECT_TRUE(s.emotionsOnAffectGrid);
  EXPECT_EQ(s.gestures.size(), 26u);
  EXPECT_NEAR(s.nominalSampleRate, 50.0, 1e-9);
  EXPECT_EQ(s.layout.pressure[1].name, "back_left");
  EXPECT_EQ(s.layout.pressure[1].region, "back");
  EXPECT_FLOAT_EQ(s.layout.pressure[1].position.x(), -0.05f);
  // Labels given by name, code and in any case map onto the vocabularies.
  EXPECT_EQ(s.trials[0].emotion, s.emotionIndex("relaxed"));
  EXPECT_EQ(s.trials[1].emotion, 0);  // "e1"
  EXPECT_EQ(s.trials[5].emotion, 0);  // "Distressed"
  EXPECT_EQ(s.gestures[size_t(s.trials[3].gesture)], "HOLD");
  EXPECT_EQ(s.gestures[size_t(s.trials[6].gesture)], "FINGER IDLY");
  EXPECT_EQ(s.trials[0].samples(), 150);
  EXPECT_NEAR(s.trials[0].duration(), 3.0, 1e-9);
  EXPECT_EQ(s.trials[0].accel.rows(), 150);
  EXPECT_EQ(s.trials[2].conditions.at("session"), "2");
  // The survey covers the 26 recorded gestures plus the 4 surveyed-only ones.
  EXPECT_EQ(s.survey.gestures.size(), 30u);
  EXPECT_EQ(s.survey.gestures, surveyGestures());
  EXPECT_EQ(s.survey.participants, 2);
  const StudySummary sum = summarize(s);
  EXPECT_EQ(sum.surveyRatings, 2 * 9 * 30);
  EXPECT_EQ(sum.surveyCells, 2 * 9 * 30);
}

TEST(ExampleStudy, OpensFromFolderAndManifestWithSurveyBeside) {
  const Study a = openStudy(kExample);
  const Study b = openStudy(kExample + "/manifest.csv");
  EXPECT_EQ(a.trials.size(), 8u);
  EXPECT_FALSE(a.survey.empty());
  EXPECT_EQ(a.layout.pressure[0].region, "head");
  EXPECT_EQ(b.trials.size(), 8u);
  try {
    openStudy(kExample + "/make_example.py");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "expected a .h5 study file");
  }
  EXPECT_THROW(openStudy(kExample + "/missing.h5"), InputError);
  EXPECT_THROW(openStudy(std::string(TOUCHAFFECT_SOURCE_DIR) + "/docs"), InputError);
}

TEST_F(CsvImport, MinimalStudyLoads) {
  const Study s = import();
  ASSERT_EQ(s.trials.size(), 2u);
  EXPECT_EQ(s.trials[1].gesture, s.gestureIndex("PAT"));
  EXPECT_EQ(s.trials[0].pressure(4, 0), 14.0f);
  EXPECT_EQ(s.trials[0].pressure(4, 1), 16.0f);
  EXPECT_FLOAT_EQ(s.trials[0].accel(2, 2), 0.98f);
  EXPECT_NEAR(s.trials[0].sampleRate, 50.0, 1e-6);
  EXPECT_TRUE(s.survey.empty());
  // No layout file: distinct positions on a grid.
  EXPECT_NE(s.layout.pressure[0].position, s.layout.pressure[1].position);
}

TEST_F(CsvImport, CrlfBomQuotesAndTrailingBlankLines) {
  write("manifest.csv",
        "\xEF\xBB\xBF\"trial_id\",participant,emotion,gesture,file,note\r\n"
        "t1,P01,\"relaxed\",\"finger idly\",t1.csv,\"fur, thick \"\"soft\"\"\"\r\n"
        "t2,P02,e1,pat,t2.csv,\r\n\r\n\r\n");
  std::string t1 = trial(5, 0.02);
  std::string crlf;
  for (char c : t1)
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  write("t1.csv", "\xEF\xBB\xBF" + crlf + "\r\n");
  const Study s = import();
  ASSERT_EQ(s.trials.size(), 2u);
  EXPECT_EQ(s.trials[0].conditions.at("note"), "fur, thick \"soft\"");
  EXPECT_EQ(s.trials[1].conditions.count("note"), 0u);  // empty cell: no condition
  EXPECT_EQ(s.trials[0].samples(), 5);
  EXPECT_EQ(s.gestures[size_t(s.trials[0].gesture)], "FINGER IDLY");
}

TEST_F(CsvImport, ChannelsInAnotherColumnOrderAreReordered) {
  write("t2.csv", "acc_z,b,time,acc_x,a,acc_y\n0.9,7,0,0.1,3,0.2\n0.9,8,0.02,0.1,4,0.2\n");
  const Study s = import();
  EXPECT_EQ(s.trials[1].pressure(1, 0), 4.0f);  // channel a
  EXPECT_EQ(s.trials[1].pressure(1, 1), 8.0f);  // channel b
  EXPECT_FLOAT_EQ(s.trials[1].accel(0, 2), 0.9f);
}

TEST_F(CsvImport, DerivedVocabularyTakesTheLabelsFound) {
  write("manifest.csv",
        "trial_id,participant,emotion,gesture,file\n"
        "t1,P01,calm,wave,t1.csv\n"
        "t2,P02,relaxed,Stroke,t2.csv\n"
        "t3,P02,CALM,stroke,t1.csv\n");
  ImportOptions o;
  EXPECT_HAS(importError(o), "unknown emotion 'calm'");
  o.deriveVocabulary = true;
  const Study s = import(o);
  ASSERT_EQ(s.emotions.size(), 2u);
  EXPECT_EQ(s.emotions[0].name, "relaxed");  // known labels keep their vocabulary entry first
  EXPECT_EQ(s.emotions[0].valence, 1);
  EXPECT_EQ(s.emotions[1].name, "calm");
  EXPECT_FALSE(s.emotionsOnAffectGrid);
  EXPECT_EQ(s.gestures, (std::vector<std::string>{"STROKE", "wave"}));
  EXPECT_EQ(s.trials[2].emotion, 1);
  EXPECT_EQ(s.trials[2].gesture, 0);
}

TEST_F(CsvImport, SurveyAndLayout) {
  write("survey.csv",
        "participant,emotion,gesture,rating\n"
        "P01,relaxed,STROKE,5\n"
        "P02,e1,SLAP,2\n"
        "P03,neutral,hug,3\n");  // surveyed but never recorded
  write("layout.csv", "channel,region,x,y\nb,back,0.1,0.2\nA,head,0.3,0.4\n");
  ImportOptions o;
  o.surveyPath = path("survey.csv");
  o.layoutPath = path("layout.csv");
  const Study s = import(o);
  EXPECT_EQ(s.participants.size(), 3u);
  EXPECT_EQ(s.survey.participants, 3);
  EXPECT_EQ(s.survey.rating(0, s.emotionIndex("relaxed"), s.gestureIndex("STROKE")), 5);
  EXPECT_EQ(s.survey.rating(1, 0, 26 + 3), 2);  // SLAP: a surveyed-only gesture
  EXPECT_EQ(s.survey.rating(2, 4, s.gestureIndex("HUG")), 3);
  EXPECT_EQ(s.survey.rating(0, 0, 0), 0);  // not rated
  EXPECT_EQ(s.layout.pressure[0].region, "head");
  EXPECT_FLOAT_EQ(s.layout.pressure[1].position.y(), 0.2f);
  EXPECT_FLOAT_EQ(s.layout.pressure[1].position.z(), 0.0f);
}

// ---- one test per kind of bad input ----

TEST_F(CsvImport, WrongColumnCount) {
  write("t1.csv", "time,a,b,acc_x,acc_y,acc_z\n0,1,2,0,0,1\n0.02,1,2,0,0\n");
  const std::string m = importError();
  EXPECT_HAS(m, "t1.csv:3");
  EXPECT_HAS(m, "expected 6 columns as in the header, got 5");
  write("t1.csv", trial(5, 0.02));
  write("manifest.csv", "trial_id,participant,emotion,gesture,file\nt1,P01,relaxed,STROKE\n");
  EXPECT_HAS(importError(), "manifest.csv:2: expected 5 columns");
}

TEST_F(CsvImport, NonNumericCell) {
  write("t2.csv", "time,a,b,acc_x,acc_y,acc_z\n0,1,2,0,0,1\n0.02,1,abc,0,0,1\n");
  const std::string m = importError();
  EXPECT_HAS(m, "t2.csv:3, column 3 (b)");
  EXPECT_HAS(m, "expected a number, got 'abc'");
}

TEST_F(CsvImport, NanOrInfCell) {
  write("t1.csv", "time,a,b,acc_x,acc_y,acc_z\n0,1,2,0,0,1\n0.02,1,2,NaN,0,1\n");
  std::string m = importError();
  EXPECT_HAS(m, "t1.csv:3, column 4 (acc_x)");
  EXPECT_HAS(m, "expected a finite number, got 'NaN'");
  write("t1.csv", "time,a,b,acc_x,acc_y,acc_z\n0,1,2,0,0,1\n0.02,-inf,2,0,0,1\n");
  m = importError();
  EXPECT_HAS(m, "t1.csv:3, column 2 (a)");
  EXPECT_HAS(m, "finite");
}

TEST_F(CsvImport, EmptyTrial) {
  write("t2.csv", "time,a,b,acc_x,acc_y,acc_z\n\n");
  const std::string m = importError();
  EXPECT_HAS(m, "t2.csv:2");
  EXPECT_HAS(m, "empty trial");
  write("t2.csv", "");
  EXPECT_HAS(importError(), "t2.csv:1: empty trial file");
}

TEST_F(CsvImport, NonPositiveSampleRate) {
  // Time standing still or running backwards gives no positive rate.
  write("t1.csv", "time,a,b,acc_x,acc_y,acc_z\n0,1,2,0,0,1\n0.02,1,2,0,0,1\n0.02,1,2,0,0,1\n");
  std::string m = importError();
  EXPECT_HAS(m, "t1.csv:4, column 1 (time)");
  EXPECT_HAS(m, "expected strictly increasing times");
  write("t1.csv", "time,a,b,acc_x,acc_y,acc_z\n1,1,2,0,0,1\n0.5,1,2,0,0,1\n");
  EXPECT_HAS(importError(), "t1.csv:3, column 1 (time)");
  write("t1.csv", "time,a,b,acc_x,acc_y,acc_z\n0,1,2,0,0,1\n");
  EXPECT_HAS(importError(), "at least 2 are needed to derive the sample rate");
}

TEST_F(CsvImport, InconsistentSampleRate) {
  // Within a trial: one step 5% longer than the others.
  write("t1.csv",
        "time,a,b,acc_x,acc_y,acc_z\n0,1,2,0,0,1\n0.02,1,2,0,0,1\n0.04,1,2,0,0,1\n"
        "0.063,1,2,0,0,1\n0.083,1,2,0,0,1\n");
  std::string m = importError();
  EXPECT_HAS(m, "t1.csv:5, column 1 (time)");
  EXPECT_HAS(m, "inconsistent sample rate");
  // Jitter within 1% is accepted.
  write("t1.csv", "time,a,b,acc_x,acc_y,acc_z\n0,1,2,0,0,1\n0.02001,1,2,0,0,1\n0.04,1,2,0,0,1\n");
  EXPECT_NO_THROW(import());
  // Between trials: 100 Hz against the first trial's 50 Hz.
  write("t2.csv", trial(4, 0.01));
  m = importError();
  EXPECT_HAS(m, "t2.csv");
  EXPECT_HAS(m, "inconsistent sample rate: 100 Hz");
}

TEST_F(CsvImport, UnknownEmotionLabel) {
  write("manifest.csv",
        "trial_id,participant,emotion,gesture,file\nt1,P01,relaxed,STROKE,t1.csv\n"
        "t2,P02,angry,pat,t2.csv\n");
  const std::string m = importError();
  EXPECT_HAS(m, "manifest.csv:3, column 3 (emotion)");
  EXPECT_HAS(m, "unknown emotion 'angry'; expected one of: distressed (e1)");
}

TEST_F(CsvImport, UnknownGestureLabel) {
  write("manifest.csv", "trial_id,participant,emotion,gesture,file\nt1,P01,relaxed,wave,t1.csv\n");
  const std::string m = importError();
  EXPECT_HAS(m, "manifest.csv:2, column 4 (gesture)");
  EXPECT_HAS(m, "unknown gesture 'wave'; expected one of: CONTACT");
}

TEST_F(CsvImport, ManifestRowPointsToMissingFile) {
  write("manifest.csv",
        "trial_id,participant,emotion,gesture,file\nt1,P01,relaxed,STROKE,t1.csv\n"
        "t2,P02,e1,pat,nowhere/t9.csv\n");
  const std::string m = importError();
  EXPECT_HAS(m, "manifest.csv:3, column 5 (file)");
  EXPECT_HAS(m, "trial file 'nowhere/t9.csv' not found");
}

TEST_F(CsvImport, DuplicateTrialId) {
  write("manifest.csv",
        "trial_id,participant,emotion,gesture,file\nt1,P01,relaxed,STROKE,t1.csv\n"
        "t1,P02,e1,pat,t2.csv\n");
  const std::string m = importError();
  EXPECT_HAS(m, "manifest.csv:3, column 1 (trial_id)");
  EXPECT_HAS(m, "duplicate trial id 't1' (first on line 2)");
}

TEST_F(CsvImport, RatingOutsideOneToFive) {
  write("survey.csv", "participant,emotion,gesture,rating\nP01,relaxed,STROKE,5\nP01,e2,PAT,6\n");
  ImportOptions o;
  o.surveyPath = path("survey.csv");
  std::string m = importError(o);
  EXPECT_HAS(m, "survey.csv:3, column 4 (rating)");
  EXPECT_HAS(m, "rating 6 outside 1..5");
  write("survey.csv", "participant,emotion,gesture,rating\nP01,relaxed,STROKE,0\n");
  EXPECT_HAS(importError(o), "outside 1..5");
  write("survey.csv", "participant,emotion,gesture,rating\nP01,relaxed,STROKE,4.5\n");
  EXPECT_HAS(importError(o), "expected an integer, got '4.5'");
  write("survey.csv",
        "participant,emotion,gesture,rating\nP01,relaxed,STROKE,4\nP01,e9,stroke,2\n");
  EXPECT_HAS(importError(o), "survey.csv:3: duplicate rating");
  write("survey.csv", "participant,emotion,gesture,rating\nP01,relaxed,WAVE,4\n");
  EXPECT_HAS(importError(o), "survey.csv:2, column 3 (gesture): unknown gesture 'WAVE'");
}

TEST_F(CsvImport, MissingHeaderColumn) {
  write("manifest.csv", "trial_id,participant,emotion,file\nt1,P01,relaxed,t1.csv\n");
  EXPECT_HAS(importError(), "manifest.csv:1: missing header column 'gesture'");
  write("manifest.csv",
        "trial_id,participant,emotion,gesture,file\nt1,P01,relaxed,STROKE,t1.csv\n");
  write("t1.csv", "a,b\n1,2\n");
  EXPECT_HAS(importError(), "t1.csv:1: missing header column 'time'");
  write("t1.csv", "time,a,b,acc_x,acc_y\n0,1,2,3,4\n");
  EXPECT_HAS(importError(), "missing header column 'acc_z'");
  write("t1.csv", trial(5, 0.02));
  write("survey.csv", "participant,emotion,rating\n");
  ImportOptions o;
  o.surveyPath = path("survey.csv");
  EXPECT_HAS(importError(o), "survey.csv:1: missing header column 'gesture'");
}

TEST_F(CsvImport, TrialsMustAgreeOnTheChannelSet) {
  write("t2.csv", "time,a,c,acc_x,acc_y,acc_z\n0,1,2,0,0,1\n0.02,1,2,0,0,1\n");
  std::string m = importError();
  EXPECT_HAS(m, "t2.csv:1");
  EXPECT_HAS(m, "pressure channel 'c' is not in the first trial");
  write("t2.csv", trial(4, 0.02, /*accel=*/false));
  EXPECT_HAS(importError(), "lacks accelerometer columns");
  write("t2.csv", "time,a,acc_x,acc_y,acc_z\n0,1,0,0,1\n0.02,1,0,0,1\n");
  EXPECT_HAS(importError(), "has 1 pressure channels");
}

TEST_F(CsvImport, LayoutMustNameEveryChannelOnce) {
  ImportOptions o;
  o.layoutPath = path("layout.csv");
  write("layout.csv", "channel,region,x,y,z\na,head,0,0,0\n");
  EXPECT_HAS(importError(o), "no row for channel 'b'");
  write("layout.csv", "channel,region,x,y,z\na,head,0,0,0\nb,back,0,0,0\nzz,back,0,0,0\n");
  EXPECT_HAS(importError(o), "layout.csv:4, column 1 (channel): channel 'zz' is not a pressure");
  write("layout.csv", "channel,region,x,y,z\na,head,0,0,0\na,back,0,0,0\n");
  EXPECT_HAS(importError(o), "duplicate channel 'a' (also on line 2)");
  write("layout.csv", "channel,region,x,y,z\na,head,0,left,0\nb,back,0,0,0\n");
  EXPECT_HAS(importError(o), "layout.csv:2, column 4 (y): expected a number");
}

TEST_F(CsvImport, UnterminatedQuoteAndBlankLineInTheMiddle) {
  write("t1.csv", "time,a,b,acc_x,acc_y,acc_z\n0,1,2,0,0,1\n\n0.02,1,2,0,0,1\n");
  EXPECT_HAS(importError(), "t1.csv:3: blank line in the middle");
  write("t1.csv", trial(5, 0.02));
  write("manifest.csv",
        "trial_id,participant,emotion,gesture,file\n\"t1,P01,relaxed,STROKE,t1.csv\n");
  EXPECT_HAS(importError(), "unterminated quoted field");
}

TEST_F(CsvImport, ParallelParsingReportsTheEarliestBadRow) {
  std::string manifest = "trial_id,participant,emotion,gesture,file\n";
  for (int i = 0; i < 40; ++i) {
    const std::string id = "x" + std::to_string(i);
    manifest += id + ",P01,relaxed,STROKE," + id + ".csv\n";
    write(id + ".csv", i == 17 || i == 30 ? "time,a,b,acc_x,acc_y,acc_z\n" : trial(5, 0.02));
  }
  write("manifest.csv", manifest);
  ImportOptions o;
  o.threads = 4;
  EXPECT_HAS(importError(o), "x17.csv");
}

}  // namespace
}  // namespace ta::io
