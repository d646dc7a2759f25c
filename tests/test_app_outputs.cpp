// Every command that writes files checks its destinations before the long work (simulating,
// importing, training, extracting): an unwritable destination is exit 1 with the path named, and
// nothing existing is touched. The ordering is shown by giving each command an input that would
// fail later (a missing study): the error must be about the output.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/cli/output_check.hpp"
#include "core/error.hpp"
#include "tests/command_runner.hpp"

namespace {
namespace fs = std::filesystem;

// sysfs takes no new files, not even from root (a chmod'ed directory would not stop root).
const std::string kUnwritableDir = "/sys";

using ta::testing::CommandResult;
using ta::testing::slurp;

class Outputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ta_out_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "out");
    out_ = dir_ / "out";
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string error(void (*check)(const std::string&, const std::string&),
                    const std::string& path) {
    try {
      check(path, "-o");
    } catch (const ta::InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected an InputError for " << path;
    return "";
  }

  size_t entries(const fs::path& dir) {
    size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir))
      ++n;
    return n;
  }

  bool binaryBuilt() const { return ta::testing::touchaffectBuilt(); }
  CommandResult run(const std::string& args) { return ta::testing::runTouchaffect(args, dir_); }

  fs::path dir_, out_;
};

#define EXPECT_HAS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "message: " << (haystack)

TEST_F(Outputs, FileChecks) {
  using ta::app::checkOutputFile;
  EXPECT_NO_THROW(checkOutputFile((out_ / "new.h5").string(), "-o"));
  EXPECT_NO_THROW(checkOutputFile("", "-o"));
  EXPECT_NO_THROW(checkOutputFile("-", "-o"));  // stdout
  std::ofstream(out_ / "existing.h5") << "previous";
  EXPECT_NO_THROW(checkOutputFile((out_ / "existing.h5").string(), "-o"));
  EXPECT_EQ(slurp(out_ / "existing.h5"), "previous");
  EXPECT_EQ(entries(out_), 1u);  // the probe is gone

  const std::string missing = (dir_ / "no_such_dir" / "x.h5").string();
  std::string m = error(checkOutputFile, missing);
  EXPECT_HAS(
      m, missing + ": the directory '" + (dir_ / "no_such_dir").string() + "' does not exist (-o)");
  m = error(checkOutputFile, out_.string());
  EXPECT_HAS(m, out_.string() + ": is a directory; expected a file to write");
  m = error(checkOutputFile, (out_ / "existing.h5" / "x.h5").string());
  EXPECT_HAS(m, "existing.h5' is not a directory");
  m = error(checkOutputFile, kUnwritableDir + "/x.h5");
  EXPECT_HAS(m, "/sys/x.h5: cannot write into the directory '/sys': ");
}

TEST_F(Outputs, DirectoryChecks) {
  using ta::app::checkOutputDirectory;
  EXPECT_NO_THROW(checkOutputDirectory(out_.string(), "--csv"));
  EXPECT_NO_THROW(checkOutputDirectory((out_ / "a" / "b").string(), "--csv"));
  EXPECT_FALSE(fs::exists(out_ / "a"));  // created by the writer later, not by the check
  EXPECT_EQ(entries(out_), 0u);
  std::ofstream(out_ / "file") << "x";
  std::string m = error(checkOutputDirectory, (out_ / "file").string());
  EXPECT_HAS(m, "exists and is not a directory");
  m = error(checkOutputDirectory, (out_ / "file" / "sub").string());
  EXPECT_HAS(m, "cannot be created: '" + (out_ / "file").string() + "' is not a directory");
  m = error(checkOutputDirectory, kUnwritableDir + "/tables/csv");
  EXPECT_HAS(m, "/sys/tables/csv: cannot be created in '/sys': ");
}

// Each command, given a missing study (or manifest, model, folder) AND an unwritable output,
// reports the output: it was checked first.
TEST_F(Outputs, EveryCommandChecksItsOutputFirst) {
  if (!binaryBuilt()) GTEST_SKIP() << "touchaffect executable not built";
  const std::string nope = "'" + (dir_ / "missing").string() + "'";
  const std::string bad = kUnwritableDir + "/out";
  struct Case {
    std::string args, named;
  };
  const Case cases[] = {
      {"simulate -q -o " + bad + ".h5", bad + ".h5"},
      {"features " + nope + " -o " + bad + ".csv", bad + ".csv"},
      {"report " + nope + " --csv " + bad, bad},
      {"train " + nope + " -o " + bad + ".model", bad + ".model"},
      {"early " + nope + " --json " + bad + ".json", bad + ".json"},
      {"import " + nope + " -o " + bad + ".h5", bad + ".h5"},
      {"import-haart " + nope + " -o " + bad + ".h5", bad + ".h5"},
      {"haart " + nope + " --json-out " + bad + ".json", bad + ".json"},
      {"live --model " + nope + " --stats-json " + bad + ".json", bad + ".json"},
      {"screenshot " + nope + " --out " + bad + "/shots", bad + "/shots"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const CommandResult r = run(c.args);
    EXPECT_EQ(r.code, 1);
    EXPECT_HAS(r.err, "error: " + c.named + ": cannot ");
    EXPECT_EQ(r.err.find("missing"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

TEST_F(Outputs, NothingExistingIsLost) {
  if (!binaryBuilt()) GTEST_SKIP() << "touchaffect executable not built";
  // A directory where the study file should go: refused, the directory and its file kept.
  fs::create_directories(out_ / "study.h5");
  std::ofstream(out_ / "study.h5" / "keep") << "mine";
  const std::string manifest =
      std::string(TOUCHAFFECT_SOURCE_DIR) + "/tests/data/example/manifest.csv";
  CommandResult r = run("import '" + manifest + "' -o '" + (out_ / "study.h5").string() + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "study.h5: is a directory; expected a file to write (-o)");
  EXPECT_EQ(slurp(out_ / "study.h5" / "keep"), "mine");
  // An existing file and a failing command: the file is untouched, no probe or temporary left.
  std::ofstream(out_ / "model.bin") << "previous model";
  r = run("train '" + (dir_ / "missing.h5").string() + "' -o '" + (out_ / "model.bin").string() +
          "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "missing.h5");
  EXPECT_EQ(slurp(out_ / "model.bin"), "previous model");
  EXPECT_EQ(entries(out_), 2u);
  // And a writable destination still works (the check does not get in the way).
  r = run("import '" + manifest + "' -o '" + (out_ / "ok.h5").string() + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(out_ / "ok.h5"));
  EXPECT_EQ(entries(out_), 3u);
}

}  // namespace
