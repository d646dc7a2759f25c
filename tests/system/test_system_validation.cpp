// No silent wrong results: inputs that used to give nan, inf, an all-zero matrix or a success
// that was not one are refused with one error naming the input and what was expected, and what
// the tool writes it reads back.
#include <array>
#include <cstdint>
#include <cstring>

#include "tests/system/harness.hpp"

namespace ta::system_test {
namespace {

const fs::path kExample = fs::path(TOUCHAFFECT_SOURCE_DIR) / "tests" / "data" / "example";

// A copy of the example CSV study (8 trials, 2 participants) to mutate.
fs::path exampleCopy(const Scratch& s, const std::string& name = "study") {
  const fs::path dir = s / name;
  fs::copy(kExample, dir, fs::copy_options::recursive);
  return dir;
}

// The manifest's header and its first `rows` data rows only.
void keepManifestRows(const fs::path& dir, size_t rows) {
  const std::vector<std::string> all = lines(slurp(dir / "manifest.csv"));
  std::string text;
  for (size_t i = 0; i <= rows && i < all.size(); ++i)
    text += all[i] + "\n";
  spit(dir / "manifest.csv", text);
}

// Replaces the first occurrence of `from` in the file (which must hold it).
void replaceInFile(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = slurp(file);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << file << " lacks '" << from << "'";
  text.replace(at, from.size(), to);
  spit(file, text);
}

// `import` of a copied example study, its survey and layout named (so that stderr holds nothing
// but the error).
std::vector<std::string> importArgs(const fs::path& dir, const fs::path& output) {
  return {"import",   (dir / "manifest.csv").string(), "--survey", (dir / "survey.csv").string(),
          "--layout", (dir / "layout.csv").string(),   "-o",       output.string()};
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The model bundle's checksum (CRC-32, as core/live/stream_protocol computes it), written out here
// because the system tests link nothing of the product: a damaged bundle with a valid checksum.
uint32_t crc32(const std::string& bytes) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k)
        c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = ~0u;
  for (unsigned char b : bytes)
    c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return ~c;
}

std::string le32(uint32_t v) {
  std::string s;
  for (int i = 0; i < 4; ++i)
    s.push_back(char(uint8_t(v >> (8 * i))));
  return s;
}

// A gzip file of stored (uncompressed) deflate blocks: what gzip would decompress to `text`.
std::string gzipStored(const std::string& text) {
  std::string out("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\xff", 10);
  size_t at = 0;
  do {
    const size_t n = std::min<size_t>(65535, text.size() - at);
    const bool last = at + n == text.size();
    out.push_back(char(last ? 1 : 0));
    out.push_back(char(n & 0xFF)), out.push_back(char(n >> 8));
    out.push_back(char(~n & 0xFF)), out.push_back(char((~n >> 8) & 0xFF));
    out += text.substr(at, n);
    at += n;
  } while (at < text.size());
  return out + le32(crc32(text)) + le32(uint32_t(text.size()));
}

// The model bundle with its header JSON edited by `edit`, its length and checksum made valid
// again: only the content is wrong.
std::string editModelHeader(const std::string& bundle,
                            const std::function<void(std::string&)>& edit) {
  uint64_t n = 0;
  for (int i = 0; i < 8; ++i)
    n |= uint64_t(uint8_t(bundle[8 + size_t(i)])) << (8 * i);
  std::string header = bundle.substr(16, size_t(n));
  edit(header);
  std::string out = bundle.substr(0, 8);
  for (int i = 0; i < 8; ++i)
    out.push_back(char(uint8_t(uint64_t(header.size()) >> (8 * i))));
  out += header;
  out += bundle.substr(16 + size_t(n), bundle.size() - 4 - 16 - size_t(n));
  return out + le32(crc32(out));
}

// The first row of the gesture priors in a model header: "[p1,...,p9]".
std::pair<size_t, size_t> firstPriorRow(const std::string& header) {
  const std::string key = "\"emotion_given_gesture\":[";
  const size_t start = header.find(key);
  if (start == std::string::npos) return {std::string::npos, 0};
  const size_t open = start + key.size();
  return {open, header.find(']', open) - open + 1};
}

// ----------------------------------------------------------------------------------------------
// A protocol the study is too small for.

TEST(SystemValidation, LeaveOneParticipantOutOnOneParticipantNamesTheProtocol) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const std::string one = (s / "one.h5").string();
  expectSuccess(runTouchaffect({"simulate", "--participants", "1", "-q", "-o", one}, s.dir()));
  const Outcome r = expectRefusedLeavingNothing(
      {"cv", one, "--mode", "lopo", "--trees", "5", "-q"}, s.dir(),
      {"one.h5", "leave-one-participant-out", "at least 2 participants"});
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(SystemValidation, OneTrialStudyIsRefusedByCvReportAndScreenshot) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const fs::path dir = exampleCopy(s);
  keepManifestRows(dir, 1);
  for (const std::string mode : {"pooled", "individual"}) {
    const Outcome r = expectRefusedLeavingNothing(
        {"cv", dir.string(), "--mode", mode, "--trees", "5", "-q", "--json"}, s.dir(),
        {"study", mode == "pooled" ? "pooled 10-fold" : "per-participant 10-fold",
         "at least 10 labelled trials"});
    EXPECT_FALSE(contains(r.out, "null")) << r.out;
  }
  expectRefusedLeavingNothing({"report", dir.string(), "--trees", "5", "--quiet"}, s.dir(),
                              {"study", "pooled 10-fold cross-validation", "there is 1"});

  // The screenshots show the failure and the command fails with it.
  const fs::path shots = s / "shots";
  const Outcome shot =
      runTouchaffect({"screenshot", dir.string(), "--out", shots.string(), "-q", "--trees", "5",
                      "--live-trees", "0", "--view", "confusion", "--view", "training"},
                     s.dir(), Limits{120});
  if (contains(shot.err, "EGL")) GTEST_SKIP() << "no headless renderer here: " << shot.err;
  expectCleanError(shot, {"pooled 10-fold cross-validation"});
  EXPECT_EQ(shot.code, 1);
  EXPECT_TRUE(fs::is_regular_file(shots / "confusion.png"));
  EXPECT_TRUE(fs::is_regular_file(shots / "training.png"));
}

TEST(SystemValidation, FewerFoldsLetTheSmallStudyRun) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const fs::path dir = exampleCopy(s);
  const Outcome r =
      runTouchaffect({"cv", dir.string(), "--folds", "4", "--trees", "5", "-q", "--json"}, s.dir());
  expectSuccess(r);
  EXPECT_TRUE(contains(r.out, "\"accuracy\":")) << r.out;
  EXPECT_FALSE(contains(r.out, "\"accuracy\":null")) << r.out;
}

TEST(SystemValidation, HeldOutParticipantsNeedSomeoneToTrainOn) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const fs::path dir = exampleCopy(s);
  expectRefusedLeavingNothing(
      {"cv", dir.string(), "--test-participants", "P01,P02", "--trees", "5", "-q"}, s.dir(),
      {"held-out", "outside the test set"});
}

TEST(SystemValidation, ReportAblationComparesWithTheFullModelAndNamesUnknownGroups) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const std::string small = (s / "small.h5").string();
  expectSuccess(runTouchaffect(
      {"simulate", "--participants", "3", "--scale", "0.2", "--seed", "2", "-q", "-o", small},
      s.dir()));
  const std::vector<std::string> quick = {"report",          small,
                                          "--trees",         "10",
                                          "--folds",         "3",
                                          "--quiet",         "--no-lopo",
                                          "--no-individual", "--no-importance"};
  std::vector<std::string> args = quick;
  args.insert(args.end(), {"--ablation", "accelerometer", "--json"});
  const Outcome json = runTouchaffect(args, s.dir());
  expectSuccess(json);
  EXPECT_TRUE(contains(json.out, "\"ablation\": [")) << json.out.substr(0, 400);
  EXPECT_TRUE(contains(json.out, "\"key\": \"group:accelerometer\"")) << json.err;
  args = quick;
  args.insert(args.end(), {"--ablation", "nose"});
  expectCleanError(runTouchaffect(args, s.dir()), {"--ablation", "nose", "group:pressure"});
}

TEST(SystemValidation, ReportSaysWhyThePerParticipantCvCannotRun) {
  TA_REQUIRE_BINARY();
  Scratch s;
  // 23 trials over 3 participants: enough for pooled 10-fold CV, not for 10 folds per person.
  const std::string small = (s / "small.h5").string();
  expectSuccess(runTouchaffect(
      {"simulate", "--participants", "3", "--scale", "0.1", "--seed", "2", "-q", "-o", small},
      s.dir()));
  const Outcome text = runTouchaffect({"report", small, "--trees", "5", "--quiet"}, s.dir());
  expectSuccess(text);
  EXPECT_TRUE(contains(text.out,
                       "Individual participants: not available: per-participant "
                       "10-fold cross-validation needs at least 10 labelled trials"))
      << text.out;
  EXPECT_FALSE(contains(text.out, "nan")) << text.out;
  const Outcome json =
      runTouchaffect({"report", small, "--trees", "5", "--quiet", "--json"}, s.dir());
  expectSuccess(json);
  EXPECT_TRUE(contains(json.out, "\"individual\": null")) << json.out.substr(0, 2000);
  EXPECT_TRUE(contains(json.out, "\"individual_absent_reason\": \"per-participant"))
      << json.out.substr(0, 2000);
}

// ----------------------------------------------------------------------------------------------
// Samples too large for finite features.

TEST(SystemValidation, OverflowingSamplesAreRefusedAtImportNamingTheCell) {
  TA_REQUIRE_BINARY();
  for (const std::string value : {"1e30", "3.4028235e38", "-2e12"}) {
    SCOPED_TRACE(value);
    Scratch s;
    const fs::path dir = exampleCopy(s);
    // Line 4 of P01-02.csv: time, head, back_left, back_right, belly, acc_x, ...
    std::vector<std::string> rows = lines(slurp(dir / "trials" / "P01-02.csv"));
    std::string text;
    for (size_t i = 0; i < rows.size(); ++i) {
      std::string row = rows[i];
      if (i == 3) {
        size_t comma = 0;
        for (int k = 0; k < 5; ++k)
          comma = row.find(',', comma) + 1;
        row = row.substr(0, comma) + value + row.substr(row.find(',', comma));
      }
      text += row + "\n";
    }
    spit(dir / "trials" / "P01-02.csv", text);
    expectRefusedLeavingNothing(importArgs(dir, s / "s.h5"), s.dir(),
                                {"P01-02.csv:4, column 6 (acc_x)", "beyond +-1e+12"});
  }
}

TEST(SystemValidation, OverflowingSamplesInAStudyFileNameTrialAndChannel) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const fs::path dir = exampleCopy(s);
  replaceInFile(dir / "trials" / "P01-02.csv", "0.04,4,", "0.04,987654.25,");
  const fs::path study = s / "s.h5";
  expectSuccess(runTouchaffect(
      {"import", (dir / "manifest.csv").string(), "--compress", "0", "-o", study.string()},
      s.dir()));
  // The sentinel's float32 bytes, overwritten with 1e30's: a study file another tool could write.
  const float sentinel = 987654.25f, huge = 1e30f;
  std::string from(4, '\0'), to(4, '\0');
  std::memcpy(from.data(), &sentinel, 4);
  std::memcpy(to.data(), &huge, 4);
  std::string bytes = slurp(study);
  const size_t at = bytes.find(from);
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 4, to);
  spit(study, bytes);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"info", study.string()},
        {"features", study.string(), "-o", (s / "f.csv").string()},
        {"cv", study.string(), "--folds", "4", "--trees", "5", "-q"}})
    expectRefusedLeavingNothing(args, s.dir(),
                                {"s.h5", "trial 'P01-02'", "channel 'head'", "1e+30"});
}

TEST(SystemValidation, SamplesAtTheBoundGiveFiniteFeatures) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const fs::path dir = exampleCopy(s);
  replaceInFile(dir / "trials" / "P01-02.csv", "0.04,4,", "0.04,1e12,");
  replaceInFile(dir / "trials" / "P01-02.csv", "0.06,9,", "0.06,-1e12,");
  const std::string study = (s / "s.h5").string(), features = (s / "f.csv").string();
  expectSuccess(runTouchaffect({"import", (dir / "manifest.csv").string(), "-o", study}, s.dir()));
  expectSuccess(runTouchaffect({"features", study, "-o", features}, s.dir()));
  const std::string table = slurp(features);
  EXPECT_FALSE(contains(table, "inf")) << table.substr(0, 400);
  EXPECT_FALSE(contains(table, "nan")) << table.substr(0, 400);
}

// ----------------------------------------------------------------------------------------------
// Ids and text: what import writes, load reads.

TEST(SystemValidation, ControlCharactersInIdsAreRefusedAtTheirCell) {
  TA_REQUIRE_BINARY();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"P01-02,", std::string("P01-02\0x,", 9)},  // a NUL inside the trial id
      {"P01-03,", "P01-03\x07,"},                 // a bell
      {",P02,excited", ",P02\x1b,excited"},       // an escape in the participant
  };
  for (const auto& [from, to] : cases) {
    Scratch s;
    const fs::path dir = exampleCopy(s);
    replaceInFile(dir / "manifest.csv", from, to);
    const Outcome r = expectRefusedLeavingNothing(
        importArgs(dir, s / "s.h5"), s.dir(), {"manifest.csv:", ", column ", "control character"});
    EXPECT_TRUE(contains(r.err, from[0] == ',' ? "column 2" : "column 1")) << r.err;
  }
}

TEST(SystemValidation, InvalidUtf8IsRefusedInEveryCsvFile) {
  TA_REQUIRE_BINARY();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"manifest.csv", "relaxed"},    // a label
      {"survey.csv", "distressed"},   // a survey label
      {"trials/P01-01.csv", "head"},  // a channel name
  };
  for (const auto& [file, word] : cases) {
    SCOPED_TRACE(file);
    Scratch s;
    const fs::path dir = exampleCopy(s);
    replaceInFile(dir / file, word, word + "\xC3(");  // a lead byte without its continuation
    expectRefusedLeavingNothing(importArgs(dir, s / "s.h5"), s.dir(),
                                {fs::path(file).filename().string() + ":", "invalid UTF-8"});
  }
}

TEST(SystemValidation, ValidUtf8LabelsRoundTrip) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const fs::path dir = exampleCopy(s);
  replaceInFile(dir / "manifest.csv", "P01-01,", "P01-01-caf\xC3\xA9,");
  const std::string study = (s / "s.h5").string();
  expectSuccess(runTouchaffect({"import", (dir / "manifest.csv").string(), "-o", study}, s.dir()));
  expectSuccess(runTouchaffect({"info", study}, s.dir()));
}

TEST(SystemValidation, DuplicateManifestColumnNamesBothPositions) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const fs::path dir = exampleCopy(s);
  std::vector<std::string> rows = lines(slurp(dir / "manifest.csv"));
  std::string text = rows[0] + ",Session\n";
  for (size_t i = 1; i < rows.size(); ++i)
    text += rows[i] + ",2\n";
  spit(dir / "manifest.csv", text);
  expectRefusedLeavingNothing(
      importArgs(dir, s / "s.h5"), s.dir(),
      {"manifest.csv:1, column 7", "duplicate column 'Session'", "also column 6"});
}

TEST(SystemValidation, GzipTrialInACsvStudyIsNamedAsSuch) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const fs::path dir = exampleCopy(s);
  spit(dir / "trials" / "P01-01.csv.gz", gzipStored(slurp(dir / "trials" / "P01-01.csv")));
  replaceInFile(dir / "manifest.csv", "trials/P01-01.csv", "trials/P01-01.csv.gz");
  expectRefusedLeavingNothing(importArgs(dir, s / "s.h5"), s.dir(),
                              {"P01-01.csv.gz", "gzip-compressed", "decompress"});
}

TEST(SystemValidation, PlainHaartRecordingNamedGzIsReadAsText) {
  TA_REQUIRE_BINARY();
  Scratch s;
  std::string frames;  // two 10x10 frames of counts
  for (int line = 0; line < 20; ++line) {
    for (int c = 0; c < 10; ++c)
      frames += (c ? "," : "") + std::to_string(1023 - (line * 37 + c * 11) % 400);
    frames += "\n";
  }
  const std::string manifest =
      "file,participant,substrate,cover,gesture,challenge_split,n_frames\n"
      "raw/P1/a.csv.gz,P1,none,none,pat,train,2\n";
  for (const std::string kind : {"gzip", "plain"}) {
    fs::create_directories(s / kind / "raw" / "P1");
    spit(s / kind / "manifest.csv", manifest);
    spit(s / kind / "raw" / "P1" / "a.csv.gz", kind == "gzip" ? gzipStored(frames) : frames);
    expectSuccess(runTouchaffect(
        {"features", (s / kind).string(), "-o", (s / (kind + ".csv")).string()}, s.dir()));
  }
  EXPECT_EQ(slurp(s / "gzip.csv"), slurp(s / "plain.csv"));
}

// ----------------------------------------------------------------------------------------------
// Model bundles whose checksum is right and whose probabilities are not.

TEST(SystemValidation, ModelPriorsMustBeDistributions) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  const std::string bundle = slurp(c.model);
  const auto [at, size] = firstPriorRow(bundle.substr(16));
  ASSERT_NE(at, std::string::npos) << "the corpus model has no gesture priors";
  const std::vector<std::pair<std::string, std::vector<std::string>>> rows = {
      {"[-24.8,1,1,1,1,1,1,1,18.8]", {"row 1", "column 1", "-24.8", "not a probability"}},
      {"[1e300,0,0,0,0,0,0,0,0]", {"row 1", "1e+300", "not a probability"}},
      {"[0.2,0.2,0.2,0.2,0.2,0.2,0.2,0.2,0.2]", {"row 1", "sum to 1.8"}},
  };
  for (const auto& [row, mentions] : rows) {
    SCOPED_TRACE(row);
    Scratch s;
    spit(s / "m.tam", editModelHeader(bundle, [&, at = at, size = size](std::string& h) {
           h.replace(at, size, row);
         }));
    std::vector<std::string> all = mentions;
    all.push_back("m.tam");
    all.push_back("emotion_given_gesture");
    expectRefusedLeavingNothing({"live", "--model", (s / "m.tam").string(), "--listen", "stdio"},
                                s.dir(), all);
  }
  // The unedited bundle, re-checksummed the same way, is accepted: the edits are what is refused.
  Scratch s;
  spit(s / "m.tam", editModelHeader(bundle, [](std::string&) {}));
  EXPECT_EQ(slurp(s / "m.tam"), bundle);
}

// ----------------------------------------------------------------------------------------------
// Confusion and loss matrices: labels are read, clashes refused.

std::string matrixCsv(const std::vector<int>& order, const std::vector<int>& columns,
                      const std::function<std::string(int, int)>& cell) {
  std::string text = "true";
  for (int c : columns)
    text += ",e" + std::to_string(c + 1);
  text += "\n";
  for (int r : order) {
    text += "e" + std::to_string(r + 1);
    for (int c : columns)
      text += "," + cell(r, c);
    text += "\n";
  }
  return text;
}

TEST(SystemValidation, ConfusionLabelsOrderTheMatrix) {
  TA_REQUIRE_BINARY();
  Scratch s;
  const auto count = [](int r, int c) { return std::to_string(r == c ? 10 + r : (r + 2 * c) % 5); };
  const std::vector<int> forward = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  const std::vector<int> reversed = {8, 7, 6, 5, 4, 3, 2, 1, 0};
  spit(s / "forward.csv", matrixCsv(forward, forward, count));
  spit(s / "reversed.csv", matrixCsv(reversed, reversed, count));
  const Outcome a =
      runTouchaffect({"evaluate", "--confusion", (s / "forward.csv").string(), "--json"}, s.dir());
  const Outcome b =
      runTouchaffect({"evaluate", "--confusion", (s / "reversed.csv").string(), "--json"}, s.dir());
  expectSuccess(a);
  expectSuccess(b);
  std::string bSame = b.out;
  bSame.replace(bSame.find("reversed.csv"), 12, "forward.csv");
  EXPECT_EQ(a.out, bSame);

  std::string unknown = matrixCsv(forward, forward, count);
  unknown.replace(unknown.find(",e9"), 3, ",joy");
  spit(s / "unknown.csv", unknown);
  expectRefusedLeavingNothing({"evaluate", "--confusion", (s / "unknown.csv").string()}, s.dir(),
                              {"unknown.csv:1:", "'joy'", "names no class"});
  std::vector<int> twice = forward;
  twice[8] = 0;
  spit(s / "twice.csv", matrixCsv(twice, forward, count));
  expectRefusedLeavingNothing({"evaluate", "--confusion", (s / "twice.csv").string()}, s.dir(),
                              {"twice.csv:10:1", "'e1'", "again"});
  spit(s / "huge.csv", matrixCsv(forward, forward, [](int, int) { return std::string("1e308"); }));
  expectRefusedLeavingNothing({"evaluate", "--confusion", (s / "huge.csv").string()}, s.dir(),
                              {"huge.csv", "add up to more than"});
}

TEST(SystemValidation, UserLossMatrixCannotTakeABuiltInKey) {
  TA_REQUIRE_BINARY();
  const Corpus& c = corpus();
  Scratch s;
  const auto loss = [](int r, int col) { return std::string(r == col ? "0" : "1"); };
  const std::vector<int> order = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  spit(s / "L.csv", matrixCsv(order, order, loss));
  const std::string l = (s / "L.csv").string();
  expectRefusedLeavingNothing(
      {"report", c.study.string(), "--trees", "5", "--quiet", "--loss-matrix", "LD=" + l}, s.dir(),
      {"--loss-matrix LD=", "built-in loss (LD)"});
  expectRefusedLeavingNothing({"report", c.study.string(), "--trees", "5", "--quiet",
                               "--loss-matrix", "mine=" + l, "--loss-matrix", "MINE=" + l},
                              s.dir(), {"'MINE'", "another --loss-matrix"});
}

}  // namespace
}  // namespace ta::system_test
